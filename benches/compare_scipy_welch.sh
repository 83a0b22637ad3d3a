#!/usr/bin/env bash
# Welch's PSD of 10^7 float64 samples from .npy (segment 2^16, Hann, half overlap, mean removed),
# gyrolab and scipy.signal.welch side by side, whole processes, best of 3:
#   bash benches/compare_scipy_welch.sh
# Needs python3 with numpy and scipy (pip install numpy scipy); not a dependency of gyrolab.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
tmp=$(mktemp -d)
f="$tmp/x.npy"
target/release/gyrolab simulate --out "$f" --rate 100 --duration 100000 --n 0.01 --b 0.001 --seed 5 > /dev/null
python3 -c "import scipy, numpy; print('scipy', scipy.__version__, 'numpy', numpy.__version__)"
best() { # best wall time of 3 runs of "$@"
  local b=999
  for _ in 1 2 3; do
    local s e
    s=$(date +%s.%N); "$@" > /dev/null; e=$(date +%s.%N)
    b=$(python3 -c "print(min($b, $e - $s))")
  done
  echo "$b"
}
g=$(best target/release/gyrolab psd "$f" --rate 100 --segment 65536 --json)
p=$(best python3 -c "
import sys, numpy as np, json
from scipy.signal import welch
x = np.load('$f')
f, s = welch(x, fs=100.0, window='hann', nperseg=65536, noverlap=32768, detrend='constant')
json.dump({'freq_hz': f.tolist(), 'psd': s.tolist()}, sys.stdout)
")
echo "gyrolab psd: ${g} s; scipy.signal.welch: ${p} s; ratio $(python3 -c "print(round($p / $g, 2))")"
/usr/bin/time -f "gyrolab peak RSS %M kB" target/release/gyrolab psd "$f" --rate 100 --segment 65536 --json > /dev/null
rm -rf "$tmp"
