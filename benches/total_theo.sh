#!/usr/bin/env bash
# Issue 14's speed targets, whole processes side by side (best of 3 for gyrolab, one run for
# allantools where it takes minutes):
#   1. Thêo1 at octave τ on 2·10⁴ samples: gyrolab against allantools.theo1 (target ≥ 5000×);
#   2. Thêo1 at octave τ on 10⁴ … 10⁷ samples: how gyrolab's time grows (target < 5 s at 10⁶);
#   3. TOTDEV at octave τ on 5·10⁷ samples: gyrolab against allantools.totdev (target ≥ 10×).
#   bash benches/total_theo.sh            (SKIP_SLOW=1 skips allantools' Thêo1, about 2 min)
# Needs python3 with numpy and allantools (pip install allantools==2024.6 numpy), GNU time.
set -euo pipefail
cd "$(dirname "$0")/.."
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cargo build --release --quiet
bin=target/release/gyrolab
python3 -c "import allantools; print('allantools', allantools.__version__)"

# white FM rates (frequency data), seeded
make() { python3 -c "import sys, numpy as np; np.save(sys.argv[1], np.random.default_rng(1).standard_normal(int(sys.argv[2])))" "$1" "$2"; }
cat > "$work/at.py" <<'PY'
import sys, numpy as np, allantools
y = np.load(sys.argv[1])
r = getattr(allantools, sys.argv[2])(y, rate=1.0, data_type='freq', taus='octave')
print(len(r[0]), "taus")
PY
measure() { # label, runs, command...: prints "label seconds peakKB"
  local label=$1 runs=$2; shift 2
  local best=999999 mem=0
  for _ in $(seq "$runs"); do
    /usr/bin/time -f "%e %M" -o "$work/t" "$@" > /dev/null
    read -r s m < "$work/t"
    if awk "BEGIN{exit !($s < $best)}"; then best=$s; mem=$m; fi
  done
  echo "$label $best $mem"
}

make "$work/y2e4.npy" 20000
echo "== Thêo1, octave τ, 2·10⁴ samples"
g=$(measure gyrolab 3 "$bin" allan "$work/y2e4.npy" --rate 1 --estimator theo1 --json)
echo "$g"
if [ "${SKIP_SLOW:-0}" != 1 ]; then
  a=$(measure allantools 1 python3 "$work/at.py" "$work/y2e4.npy" theo1)
  echo "$a"
  awk -v g="$g" -v a="$a" 'BEGIN{split(g,G," ");split(a,A," "); printf "speed-up %.0fx\n", A[2]/G[2]}'
fi

echo "== Thêo1, octave τ, gyrolab alone: time against samples"
for n in 10000 100000 1000000 10000000; do
  make "$work/y.npy" "$n"
  measure "gyrolab-$n" 3 "$bin" allan "$work/y.npy" --rate 1 --estimator theo1 --json
done

echo "== TOTDEV, octave τ, 5·10⁷ samples"
make "$work/big.npy" 50000000
g=$(measure gyrolab 3 "$bin" allan "$work/big.npy" --rate 1 --estimator totdev --json)
a=$(measure allantools 1 python3 "$work/at.py" "$work/big.npy" totdev)
echo "$g"; echo "$a"
awk -v g="$g" -v a="$a" 'BEGIN{split(g,G," ");split(a,A," "); printf "speed-up %.1fx\n", A[2]/G[2]}'
