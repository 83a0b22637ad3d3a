# Reference values for tests/time_series.rs (residual diagnostics), made with statsmodels 0.15.0
# (numpy 2.4, scipy 1.17): for each ARMA model fitted by statsmodels in
# tests/data/statsmodels_adis16405_10hz.json, the innovations at those coefficients
# (ARIMA(...).filter(params).resid), their Ljung–Box Q and p by lag (acorr_ljungbox, lags=20,
# model_df=p+q), the Jarque–Bera test of the standardised forecast errors, and numpy.roots of the
# lag polynomials. statsmodels' filter switches to its steady state once the change in the
# forecast-error covariance falls below an absolute 1e-19 (`ssm.tolerance`): with σ² ≈ 1e-4 and
# the near-unit-root ARMA(1,1) (φ = 0.9993) that happens too early (its innovations drift by 1e-5
# from a plain Kalman filter from t = 946 on), so the tolerance is set to 0 here:
#   python3 tests/data/diagnostics_reference.py ../shared/eval-data/real/preprocessed/adis16405_imu1_gyroX_preprocessed_10hz.csv.gz > tests/data/diagnostics_reference.json
# Not a dependency of gyrolab: only its printed numbers are kept.
import sys, json, warnings, numpy as np, statsmodels
from statsmodels.tsa.arima.model import ARIMA
from statsmodels.stats.diagnostic import acorr_ljungbox
from statsmodels.stats.stattools import jarque_bera
warnings.simplefilter("ignore")
y = np.loadtxt(sys.argv[1], comments="#")
fits = json.load(open("tests/data/statsmodels_adis16405_10hz.json"))["fits"]
def nan_none(v):
    return None if not np.isfinite(v) else float(v)
def roots(c):
    # numpy.roots takes the highest power first; c = [c1..ck] of 1 + c1 z + ... + ck z^k
    r = np.roots(np.r_[c[::-1], 1.0]) if len(c) else np.array([])
    return [{"re": float(z.real), "im": float(z.imag)} for z in sorted(r, key=lambda z: (z.real, z.imag))]
out = {"statsmodels": statsmodels.__version__, "numpy": np.__version__, "n": len(y), "models": []}
for f in fits:
    p, q = f["p"], f["q"]
    mod = ARIMA(y, order=(p, 0, q), trend="n")
    mod.ssm.tolerance = 0
    res = mod.filter(np.r_[f["ar"], f["ma"], f["sigma2"]])
    lb = acorr_ljungbox(res.resid, lags=20, model_df=p + q)
    std = res.standardized_forecasts_error[0]
    jb, jbp, skew, kurt = jarque_bera(std)
    out["models"].append({
        "p": p, "q": q, "ar": f["ar"], "ma": f["ma"], "sigma2": f["sigma2"],
        "resid_head": res.resid[:5].tolist(), "std_head": std[:5].tolist(),
        "lb_q": lb["lb_stat"].tolist(), "lb_p": [nan_none(v) for v in lb["lb_pvalue"]],
        "jb": {"stat": float(jb), "p": float(jbp), "skew": float(skew), "kurtosis": float(kurt)},
        "ar_roots": roots([-a for a in f["ar"]]), "ma_roots": roots(list(f["ma"])),
    })
print(json.dumps(out))
