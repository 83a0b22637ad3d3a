# Reference values for tests/spectrum.rs's Welch over kept ranges, made with scipy (its version
# is printed into the output):
#   python3 tests/data/welch_ranges_reference.py > tests/data/welch_ranges_reference.json
# The series is the synthetic formula of welch_reference.py (both sides compute it). Each kept
# range is given to scipy.signal.welch alone; the ranges' PSDs are averaged with the number of
# segments scipy used in each as weights ((len - noverlap) // (nperseg - noverlap), the shape of
# scipy's segment view), which is the equal-weight mean over every segment used. A range shorter
# than a segment is not given to scipy (it holds none). Not a dependency of gyrolab.
import json, numpy as np, scipy
from scipy.signal import welch

def synthetic(n):
    i = np.arange(n, dtype=float)
    return np.sin(0.3 * i) + 0.5 * np.cos(1e-4 * i * i) + 0.2 * np.sin(i * i * 0.7 + 0.1 * i) + 1e-3 * i

x = synthetic(20000)
fs = 10.0
ranges = [(0, 5000), (5300, 5420), (6000, 13000), (13010, 13100), (14000, 20000)]
cases = [
    ("hann", 256, 128, "constant"),
    ("hamming", 1000, 250, "linear"),
    ("blackman", 512, 0, False),
]
out = {"scipy": scipy.__version__, "numpy": np.__version__, "n": len(x), "rate_hz": fs,
       "ranges": ranges, "cases": []}
for win, seg, over, det in cases:
    acc, k = None, 0
    per_range = []
    for a, b in ranges:
        if b - a < seg:
            per_range.append(0)
            continue
        f, p = welch(x[a:b], fs=fs, window=win, nperseg=seg, noverlap=over, detrend=det,
                     return_onesided=True, scaling="density", average="mean")
        kr = (b - a - over) // (seg - over)
        per_range.append(int(kr))
        acc = p * kr if acc is None else acc + p * kr
        k += kr
    out["cases"].append({"window": win, "segment": seg, "overlap": over,
                         "detrend": det if det else "none", "segments_per_range": per_range,
                         "freq_hz": f.tolist(), "psd": (acc / k).tolist()})
print(json.dumps(out))
