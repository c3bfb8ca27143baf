#!/usr/bin/env bash
# On a machine with a real GPU (NVIDIA/AMD/Intel through Vulkan): build, run the CPU-GPU
# parity tests, then the free-fall benchmark on both backends, and print a short table last.
# Usage: scripts/gpu-bench.sh [STEPS]   (default 300 timed steps per measurement)
set -euo pipefail
cd "$(dirname "$0")/.."
steps="${1:-300}"
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
chmod 700 "$XDG_RUNTIME_DIR" 2>/dev/null || true
if ! ldconfig -p 2>/dev/null | grep -q libvulkan.so.1; then
    echo "libvulkan1 is missing: apt-get install -y libvulkan1 (and the GPU's Vulkan driver)" >&2
fi
command -v nvidia-smi >/dev/null && nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader || true
cargo build --release 2>&1 | tail -1
echo "== parity: GPU against CPU (f64 to 1e-11, identical failed/broken sets; f32 within stated bounds; laws in ulps)"
BREAKWATER_REQUIRE_GPU=1 cargo test --release --test gpu_parity --test gpu_laws --test simulator -- --nocapture 2>&1 | grep -E "adapter|steps|worst ulps|test result|panicked|FAILED" | sort -u
out="$(mktemp -d)"
echo "== benchmark: free fall of 1, 8, 34, 64 80t blocks, CPU on 1 thread against the GPU"
./target/release/breakwater bench freefall --blocks 1,8,34,64 --backend cpu,gpu --precision f64,f32 \
    --threads 1 --steps "$steps" --repeat 3 | tee "$out/bench.txt"
./target/release/breakwater bench freefall --blocks 64 --backend cpu,gpu --precision f64 --threads 1 \
    --steps "$steps" --repeat 3 --load | tee "$out/bench_load.txt"
./target/release/breakwater bench freefall --blocks 64 --backend cpu --precision f64 --threads "$(nproc)" \
    --steps "$steps" --repeat 1 | tee "$out/bench_all_cores.txt"
echo
echo "== summary (acceleration rate = CPU time / GPU time per stage; paper: 25x total in f64)"
sed -n '/acceleration rate/,$p' "$out/bench.txt"
