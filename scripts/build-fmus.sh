#!/usr/bin/env bash
# Builds the FMUs of fmus/ from source into target/fmu/ (goda_wave.fmu: FMI 3.0; caisson.fmu:
# FMI 2.0). The tests and the README's co-simulation example use them; none is committed.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p goda_wave -p caisson -p fmu-bundle
target/release/fmu-bundle target/fmu
