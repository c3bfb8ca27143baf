#!/usr/bin/env bash
# The cost of output records (issue 14, BENCHMARKS.md): a 0.5t tetrapod of 101 particles
# dropped onto a floor at a fixed dt of 5e-6 s, run once with 100,001 time-series records and
# once with 11, at two spacings: a record every 2 steps (1 s simulated) and every 10 steps
# (5 s). Frames only at the start and end. Pairs interleaved; prints the wall times (and the
# CPU times, user + system, less disturbed by other load on a shared machine) and the medians,
# and the records' share that each 100,001-record run measured within itself (its summary's
# `records`: the records' own work timed, and the extra time of the steps that evaluated their
# energy terms against the other steps of the same run), which a machine whose speed drifts
# between runs does not disturb.
# Usage: scripts/records-bench.sh [PAIRS [SPACINGS]]   (default 3, "2 10"; needs a release
# build)
set -euo pipefail
cd "$(dirname "$0")/.."
pairs="${1:-3}"
spacings="${2:-2 10}"
bin=./target/release/breakwater
# The CPU times come from GNU time, not installed on a fresh Debian.
[ -x /usr/bin/time ] || { echo "needs /usr/bin/time: apt-get install -y time" >&2; exit 2; }
[ -x "$bin" ] || { echo "needs a release build: cargo build --release" >&2; exit 2; }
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
wall() { # scene file -> "wall cpu" seconds of the whole run
    rm -rf "$dir/out"
    local t0 t1
    t0=$(date +%s.%N)
    /usr/bin/time -f "%U %S" -o "$dir/cpu" "$bin" run "$1" --out "$dir/out" --threads 1 > /dev/null \
        || { echo "the run of $1 failed" >&2; exit 1; }
    t1=$(date +%s.%N)
    echo "$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f", b - a }') $(awk '{ printf "%.2f", $1 + $2 }' "$dir/cpu") $(in_run_share)"
}
in_run_share() { # the records' share of the last run, measured within it [%]
    python3 -c 'import json, sys; r = json.load(open(sys.argv[1]))["records"]
print("%.2f" % (100 * (r["record_seconds"] + r["energy_seconds"]) / r["run_seconds"]))' "$dir/out/summary.json"
}
median() { sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
cost() { # file of "wall cpu" lines, column -> median
    awk -v c="$2" '{print $c}' "$1" | median
}
for n in $spacings; do
    # 100,000 records n steps of 5e-6 s apart; 11 records over the same run.
    end=$(awk -v n="$n" 'BEGIN { printf "%.6g", 100000 * n * 5e-6 }')
    many=$(awk -v n="$n" 'BEGIN { printf "%.6e", n * 5e-6 }')
    few=$(awk -v e="$end" 'BEGIN { printf "%.6g", e / 10 }')
    scene "$end" "$many" > "$dir/many.toml"
    scene "$end" "$few" > "$dir/few.toml"
    : > "$dir/many.txt"; : > "$dir/few.txt"
    for p in $(seq 1 "$pairs"); do
        a=$(wall "$dir/many.toml"); b=$(wall "$dir/few.toml")
        echo "$a" >> "$dir/many.txt"; echo "$b" >> "$dir/few.txt"
        echo "a record every $n steps ($end s), pair $p: 100,001 records $a, 11 records $b (wall s, cpu s, in-run share %)"
    done
    for c in 1 2; do
        what=$([ "$c" = 1 ] && echo wall || echo cpu)
        ma=$(cost "$dir/many.txt" $c); mb=$(cost "$dir/few.txt" $c)
        echo "a record every $n steps, $what: medians $ma s and $mb s; the records cost $(awk -v a="$ma" -v b="$mb" 'BEGIN { printf "%.1f", 100 * (a - b) / a }') % of the run"
    done
    echo "a record every $n steps, measured within each 100,001-record run: median $(cost "$dir/many.txt" 3) % (runs: $(awk '{print $3}' "$dir/many.txt" | tr '\n' ' '))"
done
rm -rf "$dir"
