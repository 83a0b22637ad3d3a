# Reference values for tests/spectrum.rs, made with scipy 1.17.1 (numpy 2.4):
#   python3 tests/data/welch_reference.py ../shared/eval-data/real/preprocessed/adis16405_imu1_gyroX_preprocessed_10hz.csv.gz > tests/data/welch_reference.json
# The synthetic series is a formula both sides compute; the ADIS16405 series is read from
# ../shared. Not a dependency of gyrolab: only its printed numbers are kept.
import sys, json, numpy as np, scipy
from scipy.signal import welch

def synthetic(n):
    i = np.arange(n, dtype=float)
    # a sinusoid, a chirp and a deterministic pseudo-noise (no RNG to agree on)
    return np.sin(0.3 * i) + 0.5 * np.cos(1e-4 * i * i) + 0.2 * np.sin(i * i * 0.7 + 0.1 * i) + 1e-3 * i

cases = [
    ("hann", 256, 128, "constant"),
    ("hamming", 1000, 250, "linear"),
    ("blackman", 512, 0, False),
    ("boxcar", 333, 111, "constant"),
]
out = {"scipy": scipy.__version__, "numpy": np.__version__, "series": []}
for name, x, fs in [("synthetic", synthetic(20000), 10.0),
                    ("adis16405_10hz", np.loadtxt(sys.argv[1], comments="#"), 10.0)]:
    rows = []
    for win, seg, over, det in cases:
        f, p = welch(x, fs=fs, window=win, nperseg=seg, noverlap=over, detrend=det,
                     return_onesided=True, scaling="density", average="mean")
        rows.append({"window": win, "segment": seg, "overlap": over,
                     "detrend": det if det else "none", "freq_hz": f.tolist(), "psd": p.tolist()})
    out["series"].append({"name": name, "n": len(x), "rate_hz": fs, "cases": rows})
print(json.dumps(out))
