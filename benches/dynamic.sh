#!/usr/bin/env bash
# The dynamic Allan deviation against allantools.oadev on each window in a Python loop (issue 33),
# whole processes, side by side; then gyrolab alone at 1/4, 1/2 and all of the samples with the
# same window and 600 windows, for the scaling.
#   bash benches/dynamic.sh [SAMPLES]     (default 10^7; WINDOWS=600)
# Needs: python3 with numpy and allantools (pip install allantools==2024.6 numpy), GNU time.
set -euo pipefail
cd "$(dirname "$0")/.."
N=${1:-10000000}
J=${WINDOWS:-600}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cargo build --release --quiet --no-default-features
bin=${CARGO_TARGET_DIR:-target}/release/gyrolab

python3 - "$work/big.npy" "$N" <<'PY'
import sys, numpy as np
np.save(sys.argv[1], np.random.default_rng(0).standard_normal(int(sys.argv[2])))
PY
cat > "$work/at_dyn.py" <<'PY'
import sys, numpy as np, allantools
x = np.load(sys.argv[1]); w = int(sys.argv[2]); s = int(sys.argv[3])
k = 0
for a in range(0, len(x) - w + 1, s):
    allantools.oadev(x[a:a + w], rate=1.0, data_type='freq', taus='octave')
    k += 1
print(k, "windows")
PY
timed() { # label, command...: "label seconds peakKB"
  /usr/bin/time -f "%e %M" -o "$work/t" "${@:2}" > "$work/out"
  read -r s m < "$work/t"
  echo "$1 $s $m"
}
# W = N/8 samples (gyrolab's default window), S so that J windows fit
W=$((N / 8)); S=$(((N - W) / (J - 1)))
echo "== $N samples at 1 Hz, $J windows of $W samples every $S, octave taus (allantools.oadev $(python3 -c 'import allantools; print(allantools.__version__)'))"
g=$(timed gyrolab "$bin" dynamic "$work/big.npy" --rate 1 --window "$W" --step "$S" --json)
rows=$(python3 -c "import json,sys; print(len(json.load(open('$work/out'))['dynamic']['t_center_s']))")
echo "$g ($rows windows)"
a=$(timed allantools python3 "$work/at_dyn.py" "$work/big.npy" "$W" "$S")
echo "$a ($(cat "$work/out"))"
awk -v g="$g" -v a="$a" 'BEGIN{split(g,G," ");split(a,A," "); printf "speed-up %.1fx\n", A[2]/G[2]}'
echo "== scaling: the same window, $J windows over 1/4, 1/2, 1 of the samples"
for f in 4 2 1; do
  n=$((N / f))
  python3 - "$work/part.npy" "$work/big.npy" "$n" <<'PY'
import sys, numpy as np
np.save(sys.argv[1], np.load(sys.argv[2])[: int(sys.argv[3])])
PY
  s=$(((n - W) / (J - 1)))
  timed "gyrolab-$n" "$bin" dynamic "$work/part.npy" --rate 1 --window "$W" --step "$s" --json
done
