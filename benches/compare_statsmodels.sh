#!/usr/bin/env bash
# The 3 × 3 ARMA grid (p 1..3, q 0..2) on the 10 Hz ADIS16405 series, gyrolab and statsmodels
# side by side in one run:  bash benches/compare_statsmodels.sh
# Needs python3 with statsmodels (pip install statsmodels) and ../shared/eval-data.
set -euo pipefail
cd "$(dirname "$0")/.."
f=../shared/eval-data/real/preprocessed/adis16405_imu1_gyroX_preprocessed_10hz.csv.gz
[ -f "$f" ] || { echo "note: $f absent"; exit 0; }
cargo build --release --quiet --example arma_grid
echo "== gyrolab (whole process)"
/usr/bin/time -f "gyrolab wall %e s" target/release/examples/arma_grid "$f" 10 1 3 2
echo "== statsmodels (whole process)"
/usr/bin/time -f "statsmodels wall %e s" python3 - "$f" <<'PY'
import sys, time, warnings, numpy as np
from statsmodels.tsa.arima.model import ARIMA
warnings.simplefilter("ignore")
y = np.loadtxt(sys.argv[1], comments="#")
t = time.time()
for p in range(1, 4):
    for q in range(0, 3):
        r = ARIMA(y, order=(p, 0, q), trend="n").fit()
        print(f"({p},{q}) AIC {r.aic:.3f}")
print(f"grid {time.time() - t:.3f} s")
PY
