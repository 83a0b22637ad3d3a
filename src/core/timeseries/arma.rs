//! ARMA(p, q) models by exact Gaussian maximum likelihood, the AIC table — the paper's section 4.1.
//!
//! ## Convention
//! x_t = Σ_{i=1..p} φ_i x_{t−i} + ε_t + Σ_{j=1..q} θ_j ε_{t−j}, ε_t white with variance σ², no mean
//! term (the series is zero-mean after preprocessing). φ is AR, θ is MA — the paper names them the
//! other way round (its θ are AR and its φ MA); its ARMA(2,1) of eq. 14 is here φ = (0.0424,
//! 0.0664), θ = 0.2441, σ² = 0.0029.
//!
//! ## Method
//! * State space (Harvey): α_t of size r = max(p, q + 1), T with φ in its first column and ones on
//!   the superdiagonal, R = (1, θ₁, …, θ_{r−1})ᵀ, Z = (1, 0, …); x_t = Z α_t. The Kalman filter,
//!   started from the stationary covariance (the discrete Lyapunov equation, solved exactly), gives
//!   the one-step innovations v_t and their variances F_t σ², so the likelihood is exact, as in
//!   statsmodels' `ARIMA(…, trend='n')`. σ² is concentrated out: σ̂² = (1/n) Σ v_t²/F_t, and
//!   log L = −½ (n log 2π + n log σ̂² + Σ log F_t + n). Once F_t has converged (to 1e-13), the
//!   filter runs with its steady-state gain, which changes nothing but the time.
//! * Stationarity and invertibility are enforced by optimising over unconstrained u mapped to
//!   partial autocorrelations y = u/√(1 + u²) ∈ (−1, 1) and on through the Durbin–Levinson
//!   recursion (Monahan 1984; the same map as statsmodels): AR from the first p, MA (with its sign
//!   flipped) from the last q.
//! * Nelder–Mead (argmin) from several starts: Hannan–Rissanen estimates, zero, and the optimum of
//!   each nested model (p−1, q) and (p, q−1) extended by a zero coefficient. Since Nelder–Mead
//!   never returns a point worse than its starting vertex, the maximised log-likelihood never
//!   decreases along nested models — statsmodels 0.15, which starts each fit afresh, can lose
//!   hundreds of log-likelihood units on real gyro data that way.
//! * AIC = −2 log L + 2k, k = p + q + 1 (σ² counted, as statsmodels and R); BIC = −2 log L + k ln n;
//!   AICc = AIC + 2k(k + 1)/(n − k − 1). Residual whiteness: Ljung–Box Q at 10 lags with p + q
//!   degrees of freedom removed (as `acorr_ljungbox(resid, lags=[10], model_df=p+q)`).
//!
//! The paper's table 2 reports AIC values near −5.74 that no usual normalisation of its
//! σ² = 0.0029 reproduces (ln 0.0029 = −5.84); gyrolab reports the standard AIC and does not try.
//!
//! ## References
//! * A. C. Harvey, *Forecasting, structural time series models and the Kalman filter* (1989), §3.4.
//! * J. F. Monahan, "A note on enforcing stationarity in autoregressive-moving average models",
//!   Biometrika 71 (1984).
//! * E. J. Hannan, J. Rissanen, "Recursive estimation of mixed autoregressive-moving average
//!   order", Biometrika 69 (1982).

use crate::core::cancel::{Cancel, cancelled};
use crate::core::timeseries::correlation;
use argmin::core::{CostFunction, Executor, State, TerminationReason, TerminationStatus};
use argmin::solver::neldermead::NelderMead;
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};
use statrs::distribution::{ChiSquared, ContinuousCDF};

/// A fitted ARMA(p, q).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, schemars::JsonSchema)]
pub struct ArmaFit {
    pub p: usize,
    pub q: usize,
    /// φ_1..φ_p
    pub ar: Vec<f64>,
    /// θ_1..θ_q
    pub ma: Vec<f64>,
    /// innovation variance (units²)
    pub sigma2: f64,
    pub loglik: f64,
    pub aic: f64,
    pub bic: f64,
    pub aicc: f64,
    pub converged: bool,
    pub evaluations: u64,
    pub ljung_box_q: Option<f64>,
    pub ljung_box_p: Option<f64>,
    /// AR/MA root pairs that nearly cancel ([`crate::core::timeseries::diagnostics::cancelling_pairs`])
    #[serde(default)]
    pub cancelling_pairs: usize,
    /// one-step innovations v_t (units), for the residual ACF
    #[serde(skip)]
    pub residuals: Vec<f64>,
    /// their variances F_t in units of σ², one per residual (an older fit may hold only those
    /// while the filter converges: the last then holds for every later t)
    #[serde(skip)]
    pub residual_f: Vec<f64>,
    /// the index in `residuals` where each kept range's begin ([`loglik_ranges`]; `[0]` or
    /// empty for a series without gaps)
    #[serde(skip)]
    pub residual_starts: Vec<usize>,
}

impl ArmaFit {
    pub fn order(&self) -> Order {
        Order::new(self.p, self.q)
    }
    pub fn model(&self) -> ArmaModel {
        ArmaModel {
            ar: self.ar.clone(),
            ma: self.ma.clone(),
            sigma2: self.sigma2,
        }
    }
}

/// ARMA coefficients and innovation variance.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, schemars::JsonSchema)]
pub struct ArmaModel {
    pub ar: Vec<f64>,
    pub ma: Vec<f64>,
    pub sigma2: f64,
}

/// The model's theoretical autocorrelations ρ_0..ρ_lags (ρ_0 = 1), from its exact
/// autocovariances; None where the AR part is not stationary.
pub fn model_acf(m: &ArmaModel, lags: usize) -> Option<Vec<f64>> {
    let g = autocovariances(m, lags)?;
    let g0 = g[0];
    (g0.is_finite() && g0 > 0.0).then(|| g.iter().map(|v| v / g0).collect())
}

/// The model's theoretical partial autocorrelations (index 0 = 1): Durbin–Levinson on
/// [`model_acf`].
pub fn model_pacf(m: &ArmaModel, lags: usize) -> Option<Vec<f64>> {
    model_acf(m, lags).map(|r| crate::core::timeseries::correlation::durbin_levinson(&r))
}

/// The Allan variance the model implies for averages of m samples, each m in `ms`, in closed
/// form from its autocovariances γ: σ²(m) = (1/m²) Σ_{|j|<m} (m − |j|) (γ_|j| − γ_{m+j}) — half the
/// expected squared difference of two adjacent m-sample means (Var of a mean minus the covariance
/// of neighbouring means). In the series' units² (the modelling series' rate units); τ = m/fs.
/// None where the AR part is not stationary.
pub fn model_avar(m: &ArmaModel, ms: &[usize]) -> Option<Vec<f64>> {
    let top = ms.iter().copied().max().unwrap_or(0);
    let g = autocovariances(m, 2 * top.max(1))?;
    Some(
        ms.iter()
            .map(|&mm| {
                if mm == 0 {
                    return f64::NAN;
                }
                let mf = mm as f64;
                let mut s = 0.0;
                for j in -(mm as i64 - 1)..=(mm as i64 - 1) {
                    let w = mf - j.abs() as f64;
                    s += w * (g[j.unsigned_abs() as usize] - g[(mm as i64 + j) as usize]);
                }
                s / (mf * mf)
            })
            .collect(),
    )
}

/// The AIC/BIC table over p = 0..P, q = 0..Q.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ArmaGrid {
    pub fits: Vec<ArmaFit>,
    pub best_aic: Order,
    pub best_bic: Order,
    pub n: usize,
}

impl ArmaGrid {
    pub fn get(&self, o: Order) -> Option<&ArmaFit> {
        self.fits.iter().find(|f| f.order() == o)
    }
}

/// Errors of ARMA estimation.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ArmaError {
    #[error("{n} samples are too few for ARMA({p},{q}) (need at least {need})")]
    TooShort {
        n: usize,
        p: usize,
        q: usize,
        need: usize,
    },
    #[error("the series is constant: no ARMA model can be fitted")]
    Constant,
    #[error("ARMA orders above 10 are not supported (asked for {0})")]
    OrderTooHigh(usize),
    #[error("cancelled")]
    Cancelled,
}

/// An ARMA order (p AR coefficients, q MA coefficients).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, Hash, schemars::JsonSchema,
)]
pub struct Order {
    pub p: usize,
    pub q: usize,
}

impl Order {
    pub fn new(p: usize, q: usize) -> Self {
        Order { p, q }
    }
}

impl std::fmt::Display for Order {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{},{}", self.p, self.q)
    }
}

/// "P,Q"
impl std::str::FromStr for Order {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let (p, q) = s
            .split_once(',')
            .ok_or_else(|| format!("'{s}': expected P,Q"))?;
        let n = |v: &str| {
            v.trim()
                .parse::<usize>()
                .map_err(|_| format!("'{v}' is not an order"))
        };
        Ok(Order { p: n(p)?, q: n(q)? })
    }
}

/// Partial autocorrelations (|y| < 1) → AR coefficients of a stationary polynomial.
pub fn pacf_to_ar(y: &[f64]) -> Vec<f64> {
    let p = y.len();
    let mut phi = vec![0.0; p];
    let mut prev = vec![0.0; p];
    for k in 0..p {
        phi[k] = y[k];
        for j in 0..k {
            phi[j] = prev[j] - y[k] * prev[k - 1 - j];
        }
        prev[..=k].copy_from_slice(&phi[..=k]);
    }
    phi
}

/// AR coefficients → partial autocorrelations (the step-down recursion); None if not stationary.
pub fn ar_to_pacf(phi: &[f64]) -> Option<Vec<f64>> {
    let p = phi.len();
    let mut a = phi.to_vec();
    let mut out = vec![0.0; p];
    for k in (0..p).rev() {
        let r = a[k];
        if r.is_nan() || r.abs() >= 1.0 {
            return None;
        }
        out[k] = r;
        let d = 1.0 - r * r;
        let prev: Vec<f64> = (0..k).map(|j| (a[j] + r * a[k - 1 - j]) / d).collect();
        a[..k].copy_from_slice(&prev);
    }
    Some(out)
}

fn to_unconstrained(y: f64) -> f64 {
    y / (1.0 - y * y).sqrt()
}

fn to_constrained(u: f64) -> f64 {
    u / (1.0 + u * u).sqrt()
}

/// Unconstrained parameters → (φ, θ).
pub fn unpack(u: &[f64], p: usize, q: usize) -> (Vec<f64>, Vec<f64>) {
    let ya: Vec<f64> = u[..p].iter().map(|v| to_constrained(*v)).collect();
    let ym: Vec<f64> = u[p..p + q].iter().map(|v| to_constrained(*v)).collect();
    let ar = pacf_to_ar(&ya);
    let ma: Vec<f64> = pacf_to_ar(&ym).iter().map(|v| -v).collect();
    (ar, ma)
}

/// (φ, θ) → unconstrained parameters; None if not stationary or not invertible.
pub fn pack(ar: &[f64], ma: &[f64]) -> Option<Vec<f64>> {
    let ya = ar_to_pacf(ar)?;
    let neg: Vec<f64> = ma.iter().map(|v| -v).collect();
    let ym = ar_to_pacf(&neg)?;
    Some(ya.iter().chain(&ym).map(|y| to_unconstrained(*y)).collect())
}

/// Harvey's state space of an ARMA model: (T, R) with r = max(p, q + 1).
pub fn state_space(ar: &[f64], ma: &[f64]) -> (DMatrix<f64>, DVector<f64>) {
    let r = ar.len().max(ma.len() + 1);
    let mut t = DMatrix::<f64>::zeros(r, r);
    for (i, phi) in ar.iter().enumerate() {
        t[(i, 0)] = *phi;
    }
    for i in 0..r - 1 {
        t[(i, i + 1)] = 1.0;
    }
    let mut rv = DVector::<f64>::zeros(r);
    rv[0] = 1.0;
    for (j, th) in ma.iter().enumerate() {
        rv[j + 1] = *th;
    }
    (t, rv)
}

/// The solution P of the discrete Lyapunov equation P = A P Aᵀ + Q (the stationary covariance of
/// x_{t+1} = A x_t + w_t, Var w = Q), solved exactly through vec(P); None if A is not stable.
pub fn discrete_lyapunov(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let r = a.nrows();
    let lhs = DMatrix::<f64>::identity(r * r, r * r) - a.kronecker(a);
    let b = DVector::from_iterator(r * r, q.iter().copied()); // column-major vec
    let x = lhs.lu().solve(&b)?;
    Some(DMatrix::from_column_slice(r, r, x.as_slice()))
}

/// The stationary state covariance P = T P Tᵀ + R Rᵀ (σ² = 1).
pub fn stationary_covariance(t: &DMatrix<f64>, rv: &DVector<f64>) -> Option<DMatrix<f64>> {
    discrete_lyapunov(t, &(rv * rv.transpose()))
}

/// Autocovariances γ_0..γ_L of an ARMA model.
pub fn autocovariances(m: &ArmaModel, lags: usize) -> Option<Vec<f64>> {
    let (t, rv) = state_space(&m.ar, &m.ma);
    let p0 = stationary_covariance(&t, &rv)?;
    let mut cur = p0.clone();
    let mut out = Vec::with_capacity(lags + 1);
    for _ in 0..=lags {
        out.push(cur[(0, 0)] * m.sigma2);
        cur = &t * cur;
    }
    Some(out)
}

/// Result of one likelihood evaluation.
#[derive(Debug, Clone)]
pub struct Likelihood {
    pub loglik: f64,
    pub sigma2: f64,
    /// one-step innovations v_t
    pub innovations: Vec<f64>,
    /// their variances F_t (in units of σ²), one per innovation. Only with `keep`.
    pub innovation_f: Vec<f64>,
    /// the index in `innovations` of each kept range's first
    pub range_starts: Vec<usize>,
}

/// Exact concentrated Gaussian log-likelihood of `y` under ARMA(φ, θ) (σ² profiled out).
/// With `keep` the innovations are returned too.
pub fn loglik(y: &[f64], ar: &[f64], ma: &[f64], keep: bool) -> Option<Likelihood> {
    loglik_ranges(&[y], ar, ma, keep)
}

/// The exact concentrated Gaussian log-likelihood of a series in kept ranges: each range (a run
/// on its time grid, NaN at a dropped cell) starts from the stationary state of its own — the
/// ranges are independent stretches of one process, as a gap long against the model's memory
/// makes them — and a dropped cell inside a range is a missing observation the filter predicts
/// across (no update, Harvey 1989 §3.4.7). The log-likelihood is the sum over ranges of
/// −½(log F_t + v_t²/(σ²F_t) + log 2πσ²) over the present samples, with one σ² for all of them
/// profiled out. The innovations are those of the present samples in order; `range_starts` says
/// where each range's begin.
pub fn loglik_ranges(ranges: &[&[f64]], ar: &[f64], ma: &[f64], keep: bool) -> Option<Likelihood> {
    let (t, rv) = state_space(ar, ma);
    let r = t.nrows();
    let p0 = stationary_covariance(&t, &rv)?;
    // dense small arrays for speed
    let tm: Vec<f64> = (0..r * r).map(|i| t[(i / r, i % r)]).collect(); // row-major
    let rr: Vec<f64> = (0..r * r).map(|i| rv[i / r] * rv[i % r]).collect();
    let p0: Vec<f64> = (0..r * r).map(|i| p0[(i / r, i % r)]).collect();
    let mut p = p0.clone();
    let mut a = vec![0.0; r];
    let mut k = vec![0.0; r];
    let mut tmp = vec![0.0; r * r];
    let mut phi = ar.to_vec();
    phi.resize(r, 0.0);
    let mut sum_logf = 0.0;
    let mut sum_v2f = 0.0;
    let total: usize = ranges.iter().map(|y| y.len()).sum();
    let mut innov = if keep {
        Vec::with_capacity(total)
    } else {
        Vec::new()
    };
    let mut innov_f = Vec::new();
    let mut range_starts = Vec::new();
    let mut n_obs = 0usize;
    for y in ranges {
        range_starts.push(n_obs);
        a.iter_mut().for_each(|v| *v = 0.0);
        p.copy_from_slice(&p0);
        let mut prev_f = f64::NAN;
        // the steady state: F and the gain constant, the predicted P is `p`
        let mut steady: Option<(f64, f64)> = None;
        let (mut s_steady, mut n_steady) = (0.0, 0usize);
        for &yt in y.iter() {
            if !yt.is_finite() {
                // a dropped cell: predict across it
                if let Some((f, logf)) = steady.take() {
                    sum_logf += logf * n_steady as f64;
                    sum_v2f += s_steady / f;
                    (s_steady, n_steady) = (0.0, 0);
                }
                predict_state(&phi, &mut a);
                propagate_covariance(&tm, &mut p, &rr, &mut tmp);
                prev_f = f64::NAN;
                continue;
            }
            n_obs += 1;
            if let Some((f, _)) = steady {
                let v = yt - a[0];
                if keep {
                    innov.push(v);
                    innov_f.push(f);
                }
                s_steady += v * v;
                n_steady += 1;
                for i in 0..r {
                    a[i] += k[i] * v;
                }
                predict_state(&phi, &mut a);
                continue;
            }
            let f = p[0];
            if !(f.is_finite() && f > 0.0) {
                return None;
            }
            let v = yt - a[0];
            if keep {
                innov.push(v);
                innov_f.push(f);
            }
            sum_logf += f.ln();
            sum_v2f += v * v / f;
            for i in 0..r {
                k[i] = p[i * r] / f; // column 0 of P (symmetric)
            }
            // updated state and covariance
            for i in 0..r {
                a[i] += k[i] * v;
            }
            for i in 0..r {
                for j in 0..r {
                    p[i * r + j] -= k[i] * k[j] * f;
                }
            }
            // predict: a = T a, P = T P Tᵀ + R Rᵀ (T a = φ a₀ + shifted a)
            predict_state(&phi, &mut a);
            propagate_covariance(&tm, &mut p, &rr, &mut tmp);
            let f_new = p[0];
            if (f_new - prev_f).abs() < 1e-13 * f_new {
                if !(f_new.is_finite() && f_new > 0.0) {
                    return None;
                }
                for i in 0..r {
                    k[i] = p[i * r] / f_new;
                }
                steady = Some((f_new, f_new.ln()));
            }
            prev_f = f_new;
        }
        if let Some((f, logf)) = steady {
            sum_logf += logf * n_steady as f64;
            sum_v2f += s_steady / f;
        }
    }
    let nf = n_obs as f64;
    let sigma2 = sum_v2f / nf;
    if !(sigma2.is_finite() && sigma2 > 0.0) {
        return None;
    }
    let ll = -0.5 * (nf * (2.0 * std::f64::consts::PI).ln() + nf * sigma2.ln() + sum_logf + nf);
    Some(Likelihood {
        loglik: ll,
        sigma2,
        innovations: innov,
        innovation_f: innov_f,
        range_starts,
    })
}

/// P ← A P Aᵀ + Q for r × r matrices stored row-major (`tmp` is scratch of the same size): the
/// covariance prediction shared by the likelihood and the Kalman filter.
pub(crate) fn propagate_covariance(a: &[f64], p: &mut [f64], q: &[f64], tmp: &mut [f64]) {
    let r = (a.len() as f64).sqrt() as usize;
    for i in 0..r {
        for j in 0..r {
            tmp[i * r + j] = (0..r).map(|l| a[i * r + l] * p[l * r + j]).sum();
        }
    }
    for i in 0..r {
        for j in 0..r {
            p[i * r + j] =
                (0..r).map(|l| tmp[i * r + l] * a[j * r + l]).sum::<f64>() + q[i * r + j];
        }
    }
}

/// a ← T a for Harvey's T: (T a)_i = φ_i a₀ + a_{i+1}.
#[inline]
fn predict_state(phi: &[f64], a: &mut [f64]) {
    let r = a.len();
    let a0 = a[0];
    for i in 0..r - 1 {
        a[i] = phi[i] * a0 + a[i + 1];
    }
    a[r - 1] = phi[r - 1] * a0;
}

struct NegLogLik<'a> {
    ranges: &'a [&'a [f64]],
    p: usize,
    q: usize,
    evaluations: std::cell::Cell<u64>,
    cancel: Option<&'a Cancel>,
}

impl CostFunction for &NegLogLik<'_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, u: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        self.evaluations.set(self.evaluations.get() + 1);
        // argmin's Nelder–Mead unwraps the cost's errors: a cancelled fit sees +∞ everywhere,
        // which ends it in microseconds per iteration, and the caller reports the cancel
        if cancelled(self.cancel) {
            return Ok(f64::INFINITY);
        }
        if u.iter().any(|v| !v.is_finite() || v.abs() > 1e6) {
            return Ok(f64::INFINITY);
        }
        let (ar, ma) = unpack(u, self.p, self.q);
        Ok(loglik_ranges(self.ranges, &ar, &ma, false)
            .map(|l| -l.loglik)
            .unwrap_or(f64::INFINITY))
    }
}

/// Yule–Walker AR(m) coefficients from the ACF (Levinson's recursion).
fn yule_walker(y: &[f64], m: usize) -> Option<Vec<f64>> {
    let r = correlation::acf(y, m).ok()?;
    Some(correlation::levinson(&r).1)
}

/// Hannan–Rissanen start: long AR by Yule–Walker, then OLS on lagged values and residuals.
pub fn hannan_rissanen(y: &[f64], p: usize, q: usize) -> Option<(Vec<f64>, Vec<f64>)> {
    let n = y.len();
    if p + q == 0 {
        return Some((vec![], vec![]));
    }
    let (resid, start) = if q > 0 {
        let m = (2 * (p + q)).max(20).min(n / 10).max(p + q + 1);
        let a = yule_walker(y, m)?;
        let mut e = vec![0.0; n];
        for t in m..n {
            e[t] = y[t] - (0..m).map(|i| a[i] * y[t - 1 - i]).sum::<f64>();
        }
        (e, m + q)
    } else {
        (vec![0.0; n], p)
    };
    let k = p + q;
    let rows = n.checked_sub(start)?;
    if rows <= k {
        return None;
    }
    let mut xtx = DMatrix::<f64>::zeros(k, k);
    let mut xty = DVector::<f64>::zeros(k);
    let mut row = vec![0.0; k];
    for t in start..n {
        for i in 0..p {
            row[i] = y[t - 1 - i];
        }
        for j in 0..q {
            row[p + j] = resid[t - 1 - j];
        }
        for a in 0..k {
            xty[a] += row[a] * y[t];
            for b in 0..k {
                xtx[(a, b)] += row[a] * row[b];
            }
        }
    }
    let beta = xtx.lu().solve(&xty)?;
    Some((beta.as_slice()[..p].to_vec(), beta.as_slice()[p..].to_vec()))
}

/// Ljung–Box Q of `resid` at `lags` lags and its p-value with `model_df` degrees of freedom
/// removed (as statsmodels' `acorr_ljungbox(resid, lags=[lags], model_df=model_df)`).
pub fn ljung_box(resid: &[f64], lags: usize, model_df: usize) -> (Option<f64>, Option<f64>) {
    match ljung_box_by_lag(resid, lags, model_df).pop() {
        Some((q, p)) => (Some(q), p),
        None => (None, None),
    }
}

/// Ljung–Box (Q, p) at every lag 1…`lags`, p None where the lag is ≤ `model_df` (as
/// statsmodels' `acorr_ljungbox(resid, lags=lags, model_df=model_df)`); empty where the ACF
/// cannot be formed.
pub fn ljung_box_by_lag(resid: &[f64], lags: usize, model_df: usize) -> Vec<(f64, Option<f64>)> {
    let Ok(r) = correlation::acf(resid, lags) else {
        return vec![];
    };
    let n = resid.len() as f64;
    let mut sum = 0.0;
    (1..=lags.min(r.len().saturating_sub(1)))
        .map(|k| {
            sum += r[k] * r[k] / (n - k as f64);
            let qstat = sum * n * (n + 2.0);
            let p = (k > model_df)
                .then(|| ChiSquared::new((k - model_df) as f64).ok())
                .flatten()
                .map(|c| c.sf(qstat));
            (qstat, p)
        })
        .collect()
}

/// Fits one ARMA(p, q) from the given unconstrained starts (plus Hannan–Rissanen and zero).
pub fn fit_arma(
    y: &[f64],
    p: usize,
    q: usize,
    extra_starts: &[Vec<f64>],
) -> Result<ArmaFit, ArmaError> {
    fit_arma_cancellable(y, p, q, extra_starts, None)
}

/// As [`fit_arma`], checking `cancel` at every likelihood evaluation.
pub fn fit_arma_cancellable(
    y: &[f64],
    p: usize,
    q: usize,
    extra_starts: &[Vec<f64>],
    cancel: Option<&Cancel>,
) -> Result<ArmaFit, ArmaError> {
    fit_arma_ranges(&[y], p, q, extra_starts, cancel)
}

/// As [`fit_arma_cancellable`] on a series in kept ranges (each on its time grid, NaN at a
/// dropped cell): the likelihood is [`loglik_ranges`]'s, the AIC counts the present samples.
/// The Hannan–Rissanen start is taken from the present samples joined (a start only).
pub fn fit_arma_ranges(
    ranges: &[&[f64]],
    p: usize,
    q: usize,
    extra_starts: &[Vec<f64>],
    cancel: Option<&Cancel>,
) -> Result<ArmaFit, ArmaError> {
    if p > 10 || q > 10 {
        return Err(ArmaError::OrderTooHigh(p.max(q)));
    }
    let joined: Vec<f64>;
    let y: &[f64] = if ranges.len() == 1 && ranges[0].iter().all(|v| v.is_finite()) {
        ranges[0]
    } else {
        joined = ranges
            .iter()
            .flat_map(|r| r.iter().copied().filter(|v| v.is_finite()))
            .collect();
        &joined
    };
    let n = y.len();
    let need = 10 * (p + q + 1) + 10;
    if n < need {
        return Err(ArmaError::TooShort { n, p, q, need });
    }
    if y.iter().all(|v| *v == y[0]) {
        return Err(ArmaError::Constant);
    }
    let k = p + q;
    let mut evaluations = 0u64;
    let (best_u, converged) = if k == 0 {
        (vec![], true)
    } else {
        let mut starts: Vec<Vec<f64>> = extra_starts
            .iter()
            .filter(|s| s.len() == k)
            .cloned()
            .collect();
        if let Some((a, m)) = hannan_rissanen(y, p, q)
            && let Some(u) = pack(&a, &m)
        {
            starts.push(u);
        }
        starts.push(vec![0.0; k]);
        let problem = NegLogLik {
            ranges,
            p,
            q,
            evaluations: std::cell::Cell::new(0),
            cancel,
        };
        // rank the starts by their own likelihood; optimise from the best two
        let mut ranked: Vec<(f64, Vec<f64>)> = starts
            .into_iter()
            .map(|s| ((&problem).cost(&s).unwrap_or(f64::INFINITY), s))
            .filter(|(c, _)| c.is_finite())
            .collect();
        ranked.sort_by(|a, b| a.0.total_cmp(&b.0));
        ranked.dedup_by(|a, b| a.1 == b.1);
        let mut best: Option<(Vec<f64>, f64, bool)> = None;
        for (c0, s) in ranked.into_iter().take(2) {
            let mut simplex = vec![s.clone()];
            for i in 0..k {
                let mut v = s.clone();
                v[i] += if v[i].abs() > 0.5 {
                    0.1 * v[i].abs()
                } else {
                    0.1
                };
                simplex.push(v);
            }
            let Ok(solver) = NelderMead::new(simplex).with_sd_tolerance(1e-7) else {
                continue;
            };
            let res = Executor::new(&problem, solver)
                .configure(|st| st.max_iters(4000))
                .run();
            let Ok(res) = res else { continue };
            let st = res.state();
            let conv = matches!(
                st.get_termination_status(),
                TerminationStatus::Terminated(TerminationReason::SolverConverged)
            );
            let (u, c) = match st.get_best_param() {
                Some(u) => (u.clone(), st.get_best_cost()),
                None => (s.clone(), c0),
            };
            let (u, c) = if c <= c0 { (u, c) } else { (s.clone(), c0) };
            if best.as_ref().is_none_or(|b| c < b.1) {
                best = Some((u, c, conv));
            }
        }
        evaluations = problem.evaluations.get();
        if cancelled(cancel) {
            return Err(ArmaError::Cancelled);
        }
        match best {
            Some((u, _, conv)) => (u, conv),
            None => (vec![0.0; k], false),
        }
    };
    let (ar, ma) = unpack(&best_u, p, q);
    let l = loglik_ranges(ranges, &ar, &ma, true).ok_or(ArmaError::Constant)?;
    let nf = n as f64;
    let kk = (k + 1) as f64;
    let aic = -2.0 * l.loglik + 2.0 * kk;
    let bic = -2.0 * l.loglik + kk * nf.ln();
    let aicc = aic + 2.0 * kk * (kk + 1.0) / (nf - kk - 1.0);
    let (lbq, lbp) = ljung_box(&l.innovations, 10, k);
    let (zar, zma) = crate::core::timeseries::diagnostics::roots(&ar, &ma);
    let cancelling_pairs = crate::core::timeseries::diagnostics::cancelling_pairs(&zar, &zma).len();
    Ok(ArmaFit {
        p,
        q,
        ar,
        ma,
        sigma2: l.sigma2,
        loglik: l.loglik,
        aic,
        bic,
        aicc,
        converged,
        evaluations,
        ljung_box_q: lbq,
        ljung_box_p: lbp,
        cancelling_pairs,
        residuals: l.innovations,
        residual_f: l.innovation_f,
        residual_starts: l.range_starts,
    })
}

/// Every ARMA(p, q) for p in `ps`, q in `qs` (ascending ranges), each started also from its
/// nested neighbours' optima, with the best by AIC and BIC.
pub fn arma_grid(
    y: &[f64],
    ps: std::ops::RangeInclusive<usize>,
    qs: std::ops::RangeInclusive<usize>,
) -> Result<ArmaGrid, ArmaError> {
    arma_grid_cancellable(y, ps, qs, None)
}

/// As [`arma_grid`], checking `cancel` between fits and at every likelihood evaluation.
pub fn arma_grid_cancellable(
    y: &[f64],
    ps: std::ops::RangeInclusive<usize>,
    qs: std::ops::RangeInclusive<usize>,
    cancel: Option<&Cancel>,
) -> Result<ArmaGrid, ArmaError> {
    arma_grid_ranges(&[y], ps, qs, cancel)
}

/// As [`arma_grid_cancellable`] on a series in kept ranges ([`fit_arma_ranges`]).
pub fn arma_grid_ranges(
    ranges: &[&[f64]],
    ps: std::ops::RangeInclusive<usize>,
    qs: std::ops::RangeInclusive<usize>,
    cancel: Option<&Cancel>,
) -> Result<ArmaGrid, ArmaError> {
    let mut fits: Vec<ArmaFit> = Vec::new();
    for p in ps.clone() {
        for q in qs.clone() {
            if cancelled(cancel) {
                return Err(ArmaError::Cancelled);
            }
            let mut starts = Vec::new();
            // nested optima extended by a zero coefficient (φ_p = 0 or θ_q = 0)
            let nested = [(p.checked_sub(1), Some(q)), (Some(p), q.checked_sub(1))];
            for (np, nq) in nested {
                let (Some(np), Some(nq)) = (np, nq) else {
                    continue;
                };
                if let Some(f) = fits.iter().find(|f| f.p == np && f.q == nq) {
                    let mut ar = f.ar.clone();
                    ar.resize(p, 0.0);
                    let mut ma = f.ma.clone();
                    ma.resize(q, 0.0);
                    if let Some(u) = pack(&ar, &ma) {
                        starts.push(u);
                    }
                }
            }
            fits.push(fit_arma_ranges(ranges, p, q, &starts, cancel)?);
        }
    }
    let by = |key: fn(&ArmaFit) -> f64| {
        fits.iter()
            .min_by(|a, b| key(a).total_cmp(&key(b)))
            .map(ArmaFit::order)
            .unwrap_or_default()
    };
    let best_aic = by(|f| f.aic);
    let best_bic = by(|f| f.bic);
    Ok(ArmaGrid {
        fits,
        best_aic,
        best_bic,
        n: ranges
            .iter()
            .map(|r| r.iter().filter(|v| v.is_finite()).count())
            .sum(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transforms_round_trip() {
        let ar = [1.5, -0.56];
        let u = pack(&ar, &[-0.5]).unwrap();
        let (a, m) = unpack(&u, 2, 1);
        assert!((a[0] - 1.5).abs() < 1e-12 && (a[1] + 0.56).abs() < 1e-12);
        assert!((m[0] + 0.5).abs() < 1e-12);
        assert!(
            pack(&[1.2], &[]).is_none(),
            "AR(1) with φ = 1.2 is not stationary"
        );
        assert!(
            pack(&[], &[1.5]).is_none(),
            "MA(1) with θ = 1.5 is not invertible"
        );
    }

    #[test]
    fn autocovariances_of_ar1_and_ma1() {
        let g = autocovariances(
            &ArmaModel {
                ar: vec![0.6],
                ma: vec![],
                sigma2: 2.0,
            },
            2,
        )
        .unwrap();
        let g0 = 2.0 / (1.0 - 0.36);
        assert!((g[0] - g0).abs() < 1e-12 && (g[1] - 0.6 * g0).abs() < 1e-12);
        let g = autocovariances(
            &ArmaModel {
                ar: vec![],
                ma: vec![0.4],
                sigma2: 1.0,
            },
            2,
        )
        .unwrap();
        assert!((g[0] - 1.16).abs() < 1e-12 && (g[1] - 0.4).abs() < 1e-12 && g[2].abs() < 1e-12);
    }

    /// The Kalman likelihood against the direct multivariate normal density on a short series.
    #[test]
    fn likelihood_equals_the_direct_gaussian_density() {
        let mut rng = crate::core::simulate::Rng::new(21);
        let y: Vec<f64> = (0..40).map(|_| rng.normal()).collect();
        let (ar, ma) = (vec![0.5, -0.2], vec![0.3]);
        let m = ArmaModel {
            ar: ar.clone(),
            ma: ma.clone(),
            sigma2: 1.0,
        };
        let g = autocovariances(&m, y.len()).unwrap();
        let n = y.len();
        let cov = DMatrix::from_fn(n, n, |i, j| g[i.abs_diff(j)]);
        let chol = cov.cholesky().unwrap();
        let yv = DVector::from_column_slice(&y);
        let sol = chol.solve(&yv);
        let quad = yv.dot(&sol); // yᵀ Γ⁻¹ y with σ² = 1
        let logdet: f64 = 2.0 * chol.l().diagonal().iter().map(|d| d.ln()).sum::<f64>();
        // concentrate σ²: σ̂² = quad/n, log L = −½(n log 2π + n log σ̂² + logdet + n)
        let s2 = quad / n as f64;
        let direct = -0.5
            * (n as f64 * (2.0 * std::f64::consts::PI).ln()
                + n as f64 * s2.ln()
                + logdet
                + n as f64);
        let kal = loglik(&y, &ar, &ma, false).unwrap();
        assert!(
            (kal.loglik - direct).abs() < 1e-9,
            "{} vs {direct}",
            kal.loglik
        );
        assert!((kal.sigma2 - s2).abs() < 1e-12);
    }

    /// Kept ranges: the likelihood over two ranges, one with dropped cells, equals the direct
    /// Gaussian density of the present samples — each range's covariance from the model's
    /// autocovariances at the present samples' grid positions, the ranges independent — with
    /// one σ² concentrated out, to 1e-9.
    #[test]
    fn likelihood_over_kept_ranges_is_the_sum_of_their_gaussian_densities() {
        let mut rng = crate::core::simulate::Rng::new(22);
        let mut a: Vec<f64> = (0..35).map(|_| rng.normal()).collect();
        let b: Vec<f64> = (0..28).map(|_| rng.normal() + 0.3).collect();
        a[7] = f64::NAN;
        a[20] = f64::NAN;
        a[21] = f64::NAN;
        let (ar, ma) = (vec![0.6, -0.25], vec![0.4]);
        let m = ArmaModel {
            ar: ar.clone(),
            ma: ma.clone(),
            sigma2: 1.0,
        };
        let g = autocovariances(&m, 40).unwrap();
        let (mut quad, mut logdet, mut n) = (0.0, 0.0, 0usize);
        for y in [&a, &b] {
            let at: Vec<usize> = (0..y.len()).filter(|i| y[*i].is_finite()).collect();
            let cov = DMatrix::from_fn(at.len(), at.len(), |i, j| g[at[i].abs_diff(at[j])]);
            let chol = cov.cholesky().unwrap();
            let yv = DVector::from_iterator(at.len(), at.iter().map(|i| y[*i]));
            quad += yv.dot(&chol.solve(&yv));
            logdet += 2.0 * chol.l().diagonal().iter().map(|d| d.ln()).sum::<f64>();
            n += at.len();
        }
        let nf = n as f64;
        let s2 = quad / nf;
        let direct = -0.5 * (nf * (2.0 * std::f64::consts::PI).ln() + nf * s2.ln() + logdet + nf);
        let kal = loglik_ranges(&[&a, &b], &ar, &ma, true).unwrap();
        assert!(
            (kal.loglik - direct).abs() < 1e-9,
            "{} vs {direct}",
            kal.loglik
        );
        assert!((kal.sigma2 - s2).abs() < 1e-12);
        assert_eq!(kal.innovations.len(), n);
        assert_eq!(kal.innovation_f.len(), n);
        assert_eq!(kal.range_starts, vec![0, 32]);
        // the ranges joined end to end (the bridged series) is another likelihood
        let joined: Vec<f64> = a
            .iter()
            .chain(&b)
            .copied()
            .filter(|v| v.is_finite())
            .collect();
        let bridged = loglik(&joined, &ar, &ma, false).unwrap();
        assert!((bridged.loglik - direct).abs() > 1e-3);
    }
}
