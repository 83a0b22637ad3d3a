#!/usr/bin/env bash
# Six IMU axes of 10^7 samples each, analysed together (`gyrolab bench --channels`: overlapping
# octave Allan deviation with intervals, the five-term fit and the slope read-off of every axis),
# with two threads against the same run limited to one (RAYON_NUM_THREADS=1):
#   bash benches/six_axes.sh
# The analysis time excludes loading (reported apart). Needs numpy for the test file.
set -euo pipefail
cd "$(dirname "$0")/.."
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cargo build --release --quiet --no-default-features
bin=target/release/gyrolab
python3 -c "
import numpy as np
rng = np.random.default_rng(7)
n = 10_000_000
cols = [0.01 * rng.standard_normal(n) + 1e-5 * np.cumsum(rng.standard_normal(n)) for _ in range(6)]
np.save('$work/six.npy', np.ascontiguousarray(np.stack(cols, axis=1)))
"
one=$(RAYON_NUM_THREADS=1 "$bin" bench "$work/six.npy" --rate 100 --channels 0,1,2,3,4,5 --repeat 3)
two=$(RAYON_NUM_THREADS=2 "$bin" bench "$work/six.npy" --rate 100 --channels 0,1,2,3,4,5 --repeat 3)
echo "$one"
echo "$two"
t1=$(echo "$one" | sed -E 's/.*best ([0-9.]+) s \(load.*/\1/')
t2=$(echo "$two" | sed -E 's/.*best ([0-9.]+) s \(load.*/\1/')
echo "speed-up with 2 threads: $(awk -v a="$t1" -v b="$t2" 'BEGIN{printf "%.2f", a/b}')x"
