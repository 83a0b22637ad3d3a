#!/usr/bin/env bash
# Side-by-side whole-process timings of gyrolab against the Python reference tools, in one run.
#   bash benches/compare_allantools.sh [SAMPLES]      (FAMILY=0 skips the MDEV/TDEV/HDEV/OHDEV part)
# Needs: python3 with numpy, pandas, allantools (pip install allantools==2024.6 numpy pandas),
# GNU time (/usr/bin/time), and ../shared/eval-data for the CSV comparison.
set -euo pipefail
cd "$(dirname "$0")/.."
N=${1:-50000000}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cargo build --release --quiet
bin=target/release/gyrolab

python3 - "$work/big.npy" "$N" <<'PY'
import sys, numpy as np
np.save(sys.argv[1], np.random.default_rng(0).standard_normal(int(sys.argv[2])))
PY
cat > "$work/at_npy.py" <<'PY'
import sys, numpy as np, allantools
x = np.load(sys.argv[1])
r = allantools.oadev(x, rate=1.0, data_type='freq', taus='octave')
print(len(r[0]), "taus")
PY
cat > "$work/at_family.py" <<'PY'
import sys, numpy as np, allantools
x = np.load(sys.argv[1])
r = getattr(allantools, sys.argv[2])(x, rate=1.0, data_type='freq', taus='octave')
print(len(r[0]), "taus")
PY
cat > "$work/at_csv.py" <<'PY'
import sys, pandas as pd, allantools
df = pd.read_csv(sys.argv[1])
r = allantools.oadev(df['gyro_x_dps'].values, rate=100.0, data_type='freq', taus='octave')
print(len(r[0]), "taus")
PY

measure() { # label, command...: prints "label seconds peakKB"
  local label=$1; shift
  local best=999999 mem=0
  for _ in 1 2 3; do
    /usr/bin/time -f "%e %M" -o "$work/t" "$@" > /dev/null
    read -r s m < "$work/t"
    if awk "BEGIN{exit !($s < $best)}"; then best=$s; mem=$m; fi
  done
  echo "$label $best $mem"
}

echo "== .npy, $N float64 samples ($(du -m "$work/big.npy" | cut -f1) MB), overlapping ADEV, octave taus, best of 3"
g=$(measure gyrolab "$bin" allan "$work/big.npy" --rate 1 --json)
a=$(measure allantools python3 "$work/at_npy.py" "$work/big.npy")
echo "$g"; echo "$a"
awk -v g="$g" -v a="$a" -v n="$N" 'BEGIN{split(g,G," ");split(a,A," ");
  printf "speed-up %.1fx; peak memory gyrolab %.2fx the array, allantools %.2fx\n", A[2]/G[2], G[3]*1024/(8*n), A[3]*1024/(8*n)}'

if [ "${FAMILY:-1}" != 0 ]; then
  # the family's other members, each alone (`--estimator mdev`: no OADEV beside it, as
  # allantools computes just the one), with its intervals and noise terms
  echo "== the same file, the Allan family's other members alone, octave taus, best of 3"
  for est in mdev tdev ohdev hdev; do
    g=$(measure "gyrolab-$est" "$bin" allan "$work/big.npy" --rate 1 --estimator "$est" --json)
    a=$(measure "allantools-$est" python3 "$work/at_family.py" "$work/big.npy" "$est")
    echo "$g"; echo "$a"
    awk -v g="$g" -v a="$a" -v n="$N" 'BEGIN{split(g,G," ");split(a,A," ");
      printf "speed-up %.1fx; peak memory gyrolab %.2fx the array, allantools %.2fx\n", A[2]/G[2], G[3]*1024/(8*n), A[3]*1024/(8*n)}'
  done
  o=$(measure "gyrolab-oadev+ohdev" "$bin" allan "$work/big.npy" --rate 1 --estimator oadev,ohdev --json)
  echo "$o (both in one run)"
fi

csv=../shared/eval-data/real/adis16405_imu1.csv.gz
if [ -f "$csv" ]; then
  gunzip -c "$csv" > "$work/adis.csv"
  echo "== ADIS16405 CSV (10^6 rows x 7 columns, gunzipped), one column"
  g=$(measure gyrolab "$bin" allan "$work/adis.csv" --column gyro_x_dps --json)
  a=$(measure pandas+allantools python3 "$work/at_csv.py" "$work/adis.csv")
  echo "$g"; echo "$a"
  awk -v g="$g" -v a="$a" 'BEGIN{split(g,G," ");split(a,A," "); printf "speed-up %.1fx\n", A[2]/G[2]}'
else
  echo "note: $csv absent; CSV comparison skipped"
fi
