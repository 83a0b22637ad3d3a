#!/usr/bin/env bash
# An 8 h, 200 Hz six-axis IMU recording (5.76·10⁶ sensor_msgs/Imu messages) as a ROS 1 bag and
# its MCAP conversion, both written by the rosbags package (scripts/make_large_bag.py), read and
# analysed whole: `gyrolab allan FILE --channels all --json` (the six axes' overlapping octave
# Allan deviations with intervals, fits and read-offs), whole processes, best of 3, wall time and
# peak RSS against the six output columns (6 × n × 8 bytes). Then, once each, what a Python user
# does today: rosbags' AnyReader into numpy, allantools.oadev on each axis (no fits).
#   bash benches/large_bag.sh [HOURS]      (default 8; BAG_DIR=DIR keeps the files between runs;
#                                          REFERENCE=0 skips the Python side, ~10 min a file)
# Needs: python3 with numpy, rosbags and allantools (pip install rosbags==0.11.9 numpy
# allantools==2024.6), GNU time.
set -euo pipefail
cd "$(dirname "$0")/.."
H=${1:-8}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
dir=${BAG_DIR:-$work/bag}
cargo build --release --quiet --no-default-features
bin=${CARGO_TARGET_DIR:-target}/release/gyrolab
if [ ! -f "$dir/imu.bag" ] || [ ! -f "$dir/imu_mcap/imu_mcap.mcap" ]; then
  python3 scripts/make_large_bag.py "$dir" --hours "$H" --rate 200 > /dev/null 2>&1
fi
n=$(python3 -c "print(round($H * 3600 * 200))")
cols=$((n * 6 * 8))
echo "== $H h at 200 Hz: $n messages; six columns $((cols / 1000000)) MB (rosbags $(python3 -c 'import importlib.metadata as m; print(m.version("rosbags"))'), allantools $(python3 -c 'import allantools; print(allantools.__version__)'))"
cat > "$work/ref.py" <<'PY'
import sys, numpy as np, allantools
from pathlib import Path
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore
t, v = [], []
with AnyReader([Path(sys.argv[1])], default_typestore=get_typestore(Stores.ROS1_NOETIC)) as r:
    conns = [c for c in r.connections if c.msgtype == "sensor_msgs/msg/Imu"]
    for c, _, raw in r.messages(connections=conns):
        m = r.deserialize(raw, c.msgtype)
        g, a = m.angular_velocity, m.linear_acceleration
        t.append(m.header.stamp.sec * 10**9 + m.header.stamp.nanosec)
        v.append((g.x, g.y, g.z, a.x, a.y, a.z))
x = np.array(v)
rate = 1e9 / np.median(np.diff(np.array(t, dtype=np.int64)))
for k in range(6):
    allantools.oadev(x[:, k], rate=rate, data_type="freq", taus="octave")
print(len(x), "messages")
PY
for f in "$dir/imu.bag" "$dir/imu_mcap/imu_mcap.mcap"; do
  size=$(stat -c %s "$f")
  best=""; rss=""
  for _ in 1 2 3; do
    /usr/bin/time -f "%e %M" -o "$work/t" "$bin" allan "$f" --channels all --json > "$work/out.json"
    read -r s m < "$work/t"
    if [ -z "$best" ] || awk -v a="$s" -v b="$best" 'BEGIN{exit !(a<b)}'; then best=$s; rss=$m; fi
  done
  axes=$(python3 -c "import json; print(len(json.load(open('$work/out.json'))['channels']))")
  echo "gyrolab $(basename "$f") ($((size / 1000000)) MB, $axes axes): best ${best} s, peak ${rss} kB = $(awk -v r="$rss" -v c="$cols" 'BEGIN{printf "%.2f", r*1024/c}')x the six columns"
  if [ "${REFERENCE:-1}" = 1 ]; then
    src=$f; [ "${f##*.}" = mcap ] && src=$(dirname "$f")
    /usr/bin/time -f "%e %M" -o "$work/t" python3 "$work/ref.py" "$src" > /dev/null
    read -r s m < "$work/t"
    echo "rosbags + allantools $(basename "$f"): ${s} s, peak ${m} kB; ratio $(awk -v a="$s" -v b="$best" 'BEGIN{printf "%.1f", a/b}')x"
  fi
done
