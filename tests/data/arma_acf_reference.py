# Reference values for tests/time_series.rs (model ACF/PACF), made with statsmodels 0.15.0
# (numpy 2.4, scipy 1.17): the theoretical ACF and PACF of each ARMA model fitted by statsmodels in
# tests/data/statsmodels_adis16405_10hz.json (its 4×3 grid), 40 lags:
#   python3 tests/data/arma_acf_reference.py > tests/data/arma_acf_reference.json
# Not a dependency of gyrolab: only its printed numbers are kept.
import json, numpy as np, statsmodels
from statsmodels.tsa.arima_process import ArmaProcess
fits = json.load(open("tests/data/statsmodels_adis16405_10hz.json"))["fits"]
out = {"statsmodels": statsmodels.__version__, "models": []}
for f in fits:
    proc = ArmaProcess(np.r_[1, -np.array(f["ar"])], np.r_[1, np.array(f["ma"])])
    out["models"].append({"p": f["p"], "q": f["q"], "ar": f["ar"], "ma": f["ma"],
                          "acf": proc.acf(41).tolist(), "pacf": proc.pacf(41).tolist()})
print(json.dumps(out))
