#!/usr/bin/env bash
# The cost of output records (issue 14, BENCHMARKS.md): a 0.5t tetrapod of 101 particles
# dropped onto a floor at a fixed dt of 5e-6 s, run once with 100,001 time-series records and
# once with 11, at two spacings: a record every 2 steps (1 s simulated) and every 10 steps
# (5 s). Frames only at the start and end. Pairs interleaved; prints the wall times and the
# medians. Usage: scripts/records-bench.sh [PAIRS]   (default 3; needs a release build)
set -euo pipefail
cd "$(dirname "$0")/.."
pairs="${1:-3}"
bin=./target/release/breakwater
dir="$(mktemp -d)"
scene() { # end output_interval
    cat <<TOML
title = "records"
[time]
end = $1
fixed_dt = 5e-6
output_interval = $2
frame_interval = $1
[[bodies]]
shape = "tetrapod"
type = "0.5t"
particles = 100
position = [0.0, 0.0, 0.0]
lowest_surface = 0.002
velocity = [0.0, 0.0, -2.0]
[[planes]]
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
TOML
}
wall() { # scene file -> wall seconds of the whole run
    rm -rf "$dir/out"
    local t0 t1
    t0=$(date +%s.%N)
    "$bin" run "$1" --out "$dir/out" --threads 1 > /dev/null
    t1=$(date +%s.%N)
    echo "$t1 - $t0" | bc
}
median() { sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
for spec in "1.0 1e-5 0.1" "5.0 5e-5 0.5"; do
    read -r end many few <<< "$spec"
    scene "$end" "$many" > "$dir/many.toml"
    scene "$end" "$few" > "$dir/few.toml"
    : > "$dir/many.txt"; : > "$dir/few.txt"
    for p in $(seq 1 "$pairs"); do
        a=$(wall "$dir/many.toml"); b=$(wall "$dir/few.toml")
        echo "$a" >> "$dir/many.txt"; echo "$b" >> "$dir/few.txt"
        echo "end $end s, pair $p: 100,001 records $a s, 11 records $b s"
    done
    ma=$(median < "$dir/many.txt"); mb=$(median < "$dir/few.txt")
    echo "end $end s: medians $ma s and $mb s; the records cost $(echo "scale=1; 100 * ($ma - $mb) / $ma" | bc) % of the run (min..max $(sort -g "$dir/many.txt" | head -1)..$(sort -g "$dir/many.txt" | tail -1) s and $(sort -g "$dir/few.txt" | head -1)..$(sort -g "$dir/few.txt" | tail -1) s)"
done
rm -rf "$dir"
