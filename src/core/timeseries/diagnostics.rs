//! Residual diagnostics of a fitted ARMA model: is what the model leaves over white and normal,
//! and are its AR and MA parts redundant?
//!
//! * **Standardised residuals** e_t = v_t / √(F_t σ̂²): the one-step innovations of the exact
//!   likelihood's Kalman filter divided by their predicted standard deviation (statsmodels'
//!   `standardized_forecasts_error`). Under the model they are independent N(0, 1).
//! * **Ljung–Box** Q(L) = n(n + 2) Σ_{k≤L} r_k²/(n − k) of the innovations at every lag L = 1…lags,
//!   its p-value from χ² with L − (p + q) degrees of freedom, none where L ≤ p + q (the statistic
//!   has no degrees of freedom left) — as statsmodels' `acorr_ljungbox(resid, lags=L,
//!   model_df=p+q)`.
//! * **Jarque–Bera** JB = n/6 (S² + (K − 3)²/4) of the standardised residuals, S and K the sample
//!   skewness and kurtosis (biased moments), p from χ²(2) — as statsmodels' `jarque_bera`.
//! * **Roots** of the lag polynomials φ(z) = 1 − φ₁z − … − φ_p z^p and θ(z) = 1 + θ₁z + … + θ_q z^q
//!   (statsmodels' `arroots`, `maroots`; numpy.roots of the same coefficients): the model is
//!   stationary when every AR root lies outside the unit circle, invertible when every MA root
//!   does. They are found as the eigenvalues of the companion matrices, whose eigenvalues are the
//!   *inverse* roots λ = 1/z (the points drawn inside the unit circle).
//! * **Cancelling pairs**: an AR factor (1 − λz) and an MA factor (1 − μz) with |λ − μ| <
//!   [`CANCEL_DISTANCE`] nearly cancel, so the ARMA(p, q) behaves like an ARMA(p − 1, q − 1) with
//!   two extra, poorly determined parameters. The paper's ARMA(2, 1) of eq. 14 (φ = 0.0424, 0.0664;
//!   θ = 0.2441) has λ = −0.237 against μ = −0.244: such a pair.

use crate::core::timeseries::arma::{ArmaFit, ljung_box_by_lag};
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};
use statrs::distribution::{ChiSquared, ContinuousCDF, Normal};

/// Quantiles drawn on the Q–Q plot between its tails.
pub const QQ_POINTS: usize = 1000;
/// Points of each tail of the Q–Q plot drawn one by one.
pub const QQ_TAIL: usize = 25;

/// Inverse roots closer than this (in the complex plane) are flagged as a cancelling pair.
pub const CANCEL_DISTANCE: f64 = 0.1;

/// One lag of the Ljung–Box table.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, schemars::JsonSchema)]
pub struct LjungBoxLag {
    pub lag: usize,
    pub q: f64,
    /// None where lag ≤ p + q
    pub p: Option<f64>,
}

/// The Jarque–Bera test of the standardised residuals.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, schemars::JsonSchema)]
pub struct JarqueBera {
    pub stat: f64,
    pub p: f64,
    pub skew: f64,
    /// the kurtosis (3 for a normal law), not the excess
    pub kurtosis: f64,
}

/// A root z of a lag polynomial.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, schemars::JsonSchema)]
pub struct Root {
    pub re: f64,
    pub im: f64,
}

impl Root {
    pub fn modulus(&self) -> f64 {
        self.re.hypot(self.im)
    }
    /// 1/z, the point drawn in the unit circle
    pub fn inverse(&self) -> Root {
        let d = self.re * self.re + self.im * self.im;
        // + 0.0: a real root's imaginary part is +0, never −0
        Root {
            re: self.re / d + 0.0,
            im: -self.im / d + 0.0,
        }
    }
}

/// An AR and an MA root whose factors nearly cancel.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, schemars::JsonSchema)]
pub struct CancellingPair {
    pub ar: Root,
    pub ma: Root,
    /// |1/z_ar − 1/z_ma|
    pub distance: f64,
}

/// Every diagnostic of one fitted model.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, schemars::JsonSchema)]
pub struct Diagnostics {
    pub p: usize,
    pub q: usize,
    /// residuals used (the modelling series' length)
    pub n: usize,
    pub ljung_box: Vec<LjungBoxLag>,
    /// None with fewer than 8 residuals
    pub jarque_bera: Option<JarqueBera>,
    pub ar_roots: Vec<Root>,
    pub ma_roots: Vec<Root>,
    pub stationary: bool,
    pub invertible: bool,
    pub cancelling_pairs: Vec<CancellingPair>,
}

/// v_t / √(F_t σ̂²) for the fit's innovations.
pub fn standardised_residuals(fit: &ArmaFit) -> Vec<f64> {
    let last = fit.residual_f.last().copied().unwrap_or(1.0);
    let s2 = fit.sigma2;
    fit.residuals
        .iter()
        .enumerate()
        .map(|(t, v)| {
            let f = fit.residual_f.get(t).copied().unwrap_or(last);
            v / (f * s2).sqrt()
        })
        .collect()
}

/// The Q–Q plot's points: (normal quantile, sorted residual) at Hazen's positions, every point
/// of each tail and [`QQ_POINTS`] evenly spaced ranks between.
pub fn qq_points(e: &[f64]) -> Vec<[f64; 2]> {
    let mut s: Vec<f64> = e.iter().copied().filter(|v| v.is_finite()).collect();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    if n == 0 {
        return vec![];
    }
    let Ok(norm) = Normal::new(0.0, 1.0) else {
        return vec![];
    };
    let mut idx: Vec<usize> = (0..n.min(QQ_TAIL)).collect();
    if n > 2 * QQ_TAIL {
        let inner = n - 2 * QQ_TAIL;
        idx.extend((0..QQ_POINTS.min(inner)).map(|k| QQ_TAIL + k * inner / QQ_POINTS.min(inner)));
    }
    idx.extend(n.saturating_sub(QQ_TAIL).max(n.min(QQ_TAIL))..n);
    idx.dedup();
    idx.into_iter()
        .map(|i| {
            let pos = (i as f64 + 0.5) / n as f64;
            [norm.inverse_cdf(pos), s[i]]
        })
        .collect()
}

/// Jarque–Bera of `x` (None with fewer than 8 values or no spread).
pub fn jarque_bera(x: &[f64]) -> Option<JarqueBera> {
    let n = x.len();
    if n < 8 {
        return None;
    }
    let nf = n as f64;
    let mean = x.iter().sum::<f64>() / nf;
    let (mut m2, mut m3, mut m4) = (0.0, 0.0, 0.0);
    for v in x {
        let d = v - mean;
        let d2 = d * d;
        m2 += d2;
        m3 += d2 * d;
        m4 += d2 * d2;
    }
    m2 /= nf;
    m3 /= nf;
    m4 /= nf;
    if !(m2 > 0.0 && m2.is_finite()) {
        return None;
    }
    let skew = m3 / m2.powf(1.5);
    let kurtosis = m4 / (m2 * m2);
    let stat = nf / 6.0 * (skew * skew + (kurtosis - 3.0).powi(2) / 4.0);
    let p = ChiSquared::new(2.0).ok()?.sf(stat);
    Some(JarqueBera {
        stat,
        p,
        skew,
        kurtosis,
    })
}

/// The roots z of 1 + c₁z + … + c_k z^k (trailing zero coefficients lower the degree), from the
/// eigenvalues λ of the companion matrix of λ^k + c₁λ^{k−1} + … + c_k, z = 1/λ.
pub fn lag_polynomial_roots(c: &[f64]) -> Vec<Root> {
    let k = c.iter().rposition(|v| *v != 0.0).map_or(0, |i| i + 1);
    if k == 0 || c[..k].iter().any(|v| !v.is_finite()) {
        return vec![];
    }
    let mut a = DMatrix::<f64>::zeros(k, k);
    for j in 0..k {
        a[(0, j)] = -c[j];
    }
    for i in 1..k {
        a[(i, i - 1)] = 1.0;
    }
    let mut roots: Vec<Root> = a
        .complex_eigenvalues()
        .iter()
        .map(|l| Root { re: l.re, im: l.im }.inverse())
        .collect();
    sort_roots(&mut roots);
    roots
}

/// Ascending real part, then imaginary part: one order to compare roots in.
pub fn sort_roots(r: &mut [Root]) {
    r.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
}

/// The AR roots (of 1 − φ₁z − …) and the MA roots (of 1 + θ₁z + …) of a model.
pub fn roots(ar: &[f64], ma: &[f64]) -> (Vec<Root>, Vec<Root>) {
    let neg: Vec<f64> = ar.iter().map(|v| -v).collect();
    (lag_polynomial_roots(&neg), lag_polynomial_roots(ma))
}

/// AR/MA root pairs whose inverse roots lie within [`CANCEL_DISTANCE`], each root in at most one
/// pair (closest first).
pub fn cancelling_pairs(ar: &[Root], ma: &[Root]) -> Vec<CancellingPair> {
    let mut cand: Vec<(f64, usize, usize)> = vec![];
    for (i, a) in ar.iter().enumerate() {
        for (j, m) in ma.iter().enumerate() {
            let (la, lm) = (a.inverse(), m.inverse());
            let d = (la.re - lm.re).hypot(la.im - lm.im);
            if d < CANCEL_DISTANCE {
                cand.push((d, i, j));
            }
        }
    }
    cand.sort_by(|x, y| x.0.total_cmp(&y.0));
    let (mut used_a, mut used_m) = (vec![false; ar.len()], vec![false; ma.len()]);
    let mut out = vec![];
    for (d, i, j) in cand {
        if !used_a[i] && !used_m[j] {
            used_a[i] = true;
            used_m[j] = true;
            out.push(CancellingPair {
                ar: ar[i],
                ma: ma[j],
                distance: d,
            });
        }
    }
    out
}

/// The diagnostics of `fit` with Ljung–Box at lags 1…`lags`; `standardised` are its
/// [`standardised_residuals`] (made once by the caller, who also draws them).
pub fn diagnose(fit: &ArmaFit, lags: usize, standardised: &[f64]) -> Diagnostics {
    let df = fit.p + fit.q;
    let ljung_box = ljung_box_by_lag(&fit.residuals, lags, df)
        .into_iter()
        .enumerate()
        .map(|(i, (q, p))| LjungBoxLag { lag: i + 1, q, p })
        .collect();
    let (ar_roots, ma_roots) = roots(&fit.ar, &fit.ma);
    let outside = |r: &[Root]| r.iter().all(|z| z.modulus() > 1.0);
    Diagnostics {
        p: fit.p,
        q: fit.q,
        n: fit.residuals.len(),
        ljung_box,
        jarque_bera: jarque_bera(standardised),
        stationary: outside(&ar_roots),
        invertible: outside(&ma_roots),
        cancelling_pairs: cancelling_pairs(&ar_roots, &ma_roots),
        ar_roots,
        ma_roots,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roots_of_known_polynomials() {
        // 1 − 0.5z: z = 2; (1 − 0.5z)(1 + 0.25z) = 1 − 0.25z − 0.125z²: z = 2, −4
        let (ar, _) = roots(&[0.5], &[]);
        assert!((ar[0].re - 2.0).abs() < 1e-12 && ar[0].im == 0.0);
        let (ar, _) = roots(&[0.25, 0.125], &[]);
        assert!((ar[0].re + 4.0).abs() < 1e-12 && (ar[1].re - 2.0).abs() < 1e-12);
        // 1 + z²: z = ±i
        let (_, ma) = roots(&[], &[0.0, 1.0]);
        assert_eq!(ma.len(), 2);
        assert!(
            ma.iter()
                .all(|z| z.re.abs() < 1e-12 && (z.im.abs() - 1.0).abs() < 1e-12)
        );
        // a zero last coefficient lowers the degree
        assert_eq!(roots(&[0.5, 0.0], &[]).0.len(), 1);
    }

    #[test]
    fn the_papers_arma21_nearly_cancels() {
        // eq. 14 in gyrolab's convention (see arma's module doc)
        let (ar, ma) = roots(&[0.0424, 0.0664], &[0.2441]);
        let pairs = cancelling_pairs(&ar, &ma);
        assert_eq!(pairs.len(), 1);
        assert!(pairs[0].distance < 0.01, "{pairs:?}");
        // an AR(1) and MA(1) far apart do not
        let (ar, ma) = roots(&[0.9], &[-0.2]);
        assert!(cancelling_pairs(&ar, &ma).is_empty());
    }

    #[test]
    fn jarque_bera_of_a_symmetric_two_point_law() {
        // ±1 equally often: skew 0, kurtosis 1, JB = n/6 · 4/4 = n/6
        let x: Vec<f64> = (0..600)
            .map(|i| if i % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        let jb = jarque_bera(&x).unwrap();
        assert!(jb.skew.abs() < 1e-12 && (jb.kurtosis - 1.0).abs() < 1e-12);
        assert!((jb.stat - 100.0).abs() < 1e-9);
        assert!((jb.p - (-50.0f64).exp()).abs() < 1e-30);
    }

    #[test]
    fn qq_points_of_normal_quantiles_lie_on_the_line() {
        let norm = Normal::new(0.0, 1.0).unwrap();
        let n = 5000;
        let e: Vec<f64> = (0..n)
            .rev()
            .map(|i| norm.inverse_cdf((i as f64 + 0.5) / n as f64))
            .collect();
        let pts = qq_points(&e);
        assert_eq!(pts.len(), QQ_POINTS + 2 * QQ_TAIL);
        assert!(pts.iter().all(|p| (p[0] - p[1]).abs() < 1e-9));
        assert!(pts.windows(2).all(|w| w[1][0] > w[0][0]));
        // short series: every point once
        assert_eq!(qq_points(&e[..30]).len(), 30);
    }
}
