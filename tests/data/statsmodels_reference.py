# Reference values for tests/time_series.rs, made with statsmodels 0.15.0 (numpy 2.4, scipy 1.17):
#   python3 tests/data/statsmodels_reference.py ../shared/eval-data/real/preprocessed/<file>.csv.gz > tests/data/statsmodels_<name>.json
# Not a dependency of gyrolab: only its printed numbers are kept.
import sys, json, time, warnings, numpy as np
from statsmodels.tsa.stattools import acf, pacf
from statsmodels.tsa.arima.model import ARIMA
from statsmodels.stats.diagnostic import acorr_ljungbox
warnings.simplefilter("ignore")
f = sys.argv[1]
y = np.loadtxt(f, comments="#")
out = {"file": f, "n": len(y)}
out["acf"] = acf(y, nlags=40, fft=False).tolist()
out["pacf"] = pacf(y, nlags=40, method="ywadjusted").tolist()
fits = []
t0 = time.time()
for p in range(0, 4):
    for q in range(0, 3):
        t = time.time()
        r = ARIMA(y, order=(p, 0, q), trend="n").fit()
        lb = acorr_ljungbox(r.resid, lags=[10], model_df=p + q)
        fits.append({"p": p, "q": q, "ar": r.arparams.tolist(), "ma": r.maparams.tolist(),
                     "sigma2": float(r.params[-1]), "loglik": float(r.llf), "aic": float(r.aic),
                     "bic": float(r.bic), "lb_p": float(lb["lb_pvalue"].iloc[0]), "secs": time.time() - t})
        print(p, q, fits[-1]["aic"], fits[-1]["secs"], file=sys.stderr)
out["fits"] = fits
out["grid_secs"] = time.time() - t0
print(json.dumps(out))
