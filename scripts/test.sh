#!/usr/bin/env bash
# The tests: the FMUs of fmus/ built from source (scripts/build-fmus.sh), FMPy from PyPI in
# target/fmpy (the standard FMI tool the FMU tests check them with), then cargo test.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build-fmus.sh
if ! target/fmpy/bin/fmpy --help >/dev/null 2>&1; then
    rm -rf target/fmpy
    python3 -m venv target/fmpy
    target/fmpy/bin/pip install -q "fmpy==0.3.32"
fi
cargo test --release "$@"
