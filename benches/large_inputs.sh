#!/usr/bin/env bash
# Peak memory on large inputs, measured with GNU time -v (not a timed test):
#   bash benches/large_inputs.sh
# 1. a 10⁸-sample float64 .npy (800 MB): `allan` (overlapping octave Allan with intervals and the
#    fits); peak RSS as a multiple of the array.
# 2. a ~1 GB CSV (t_s, rate): `allan --column rate`; peak RSS against the samples kept.
set -euo pipefail
cd "$(dirname "$0")/.."
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cargo build --release --quiet --no-default-features
bin=target/release/gyrolab
python3 -c "
import numpy as np
np.save('$work/big.npy', np.random.default_rng(1).standard_normal(100_000_000))
"
/usr/bin/time -v "$bin" allan "$work/big.npy" --rate 100 --json > /dev/null 2> "$work/t1"
rss=$(awk '/Maximum resident/ {print $6}' "$work/t1")
wall=$(awk '/Elapsed/ {print $8}' "$work/t1")
echo "10^8-sample .npy: wall $wall, peak RSS $rss kB = $(awk -v r="$rss" 'BEGIN{printf "%.2f", r*1024/8e8}')x the 800 MB array"
rm "$work/big.npy"
"$bin" simulate --out "$work/big.csv" --rate 1000 --duration 40000 --n 0.01 > /dev/null
size=$(stat -c %s "$work/big.csv")
/usr/bin/time -v "$bin" allan "$work/big.csv" --column rate --json > /dev/null 2> "$work/t2"
rss=$(awk '/Maximum resident/ {print $6}' "$work/t2")
wall=$(awk '/Elapsed/ {print $8}' "$work/t2")
echo "CSV of $((size / 1000000)) MB, 4*10^7 rows: wall $wall, peak RSS $rss kB; samples kept (rate + time) = 640 MB"
