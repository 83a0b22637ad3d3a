//! Autocorrelation and partial autocorrelation — the paper's section 4.1 (figs. 4–5), used to
//! identify the time-series model; and decimation by block means for modelling.
//!
//! Conventions, chosen to match statsmodels so results can be checked against it:
//! * ACF as `statsmodels.tsa.stattools.acf(x, nlags=L)`: mean removed, autocovariance with 1/n,
//!   r_k = c_k / c_0; index 0 is lag 0 (= 1).
//! * PACF as `pacf(x, nlags=L, method='ywadjusted')`: Durbin–Levinson on the autocovariance with
//!   1/(n − k). On short or non-stationary series it can exceed 1 in magnitude; it is reported as
//!   computed (the GUI clips the plot and marks the point).
//! * Bands: ±1.96/√n for both (white-noise null); Bartlett's band for the ACF,
//!   ±1.96 √((1 + 2 Σ_{j<k} r_j²)/n) at lag k (an MA(k−1) null, as statsmodels' `acf(alpha=0.05)`).

use serde::{Deserialize, Serialize};

/// ACF, PACF and their bands up to a lag count.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, schemars::JsonSchema)]
pub struct Correlogram {
    pub acf: Vec<f64>,
    pub pacf: Vec<f64>,
    /// 1.96/√n
    pub band: f64,
    /// Bartlett's band for the ACF at each lag (0 at lag 0)
    pub bartlett: Vec<f64>,
    pub n: usize,
}

/// Errors of the correlation analysis.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum CorrelationError {
    #[error("{n} samples are too few for {lags} lags (need more than twice the lags)")]
    TooShort { n: usize, lags: usize },
    #[error("the series is constant: its autocorrelation is undefined")]
    Constant,
}

fn demeaned(x: &[f64]) -> Vec<f64> {
    let m = crate::core::allan::mean(x);
    x.iter().map(|v| v - m).collect()
}

/// Autocovariances c_0..c_L of the demeaned series, Σ_t z_t z_{t+k} (not yet divided).
fn lagged_sums(z: &[f64], lags: usize) -> Vec<f64> {
    (0..=lags)
        .map(|k| {
            z[..z.len() - k]
                .iter()
                .zip(&z[k..])
                .map(|(a, b)| a * b)
                .sum()
        })
        .collect()
}

/// Σ_t z_t z_{t+k} of the demeaned series for k = 0..lags, after checking the length and that
/// the series is not constant.
fn checked_sums(x: &[f64], lags: usize) -> Result<Vec<f64>, CorrelationError> {
    let n = x.len();
    if n <= 2 * lags || n < 3 {
        return Err(CorrelationError::TooShort { n, lags });
    }
    let s = lagged_sums(&demeaned(x), lags);
    if s[0] <= 0.0 {
        return Err(CorrelationError::Constant);
    }
    Ok(s)
}

fn acf_from_sums(s: &[f64]) -> Vec<f64> {
    s.iter().map(|c| c / s[0]).collect()
}

/// PACF (ywadjusted) from the lagged sums of a series of length n.
fn pacf_from_sums(s: &[f64], n: usize) -> Vec<f64> {
    let c: Vec<f64> = s
        .iter()
        .enumerate()
        .map(|(k, v)| v / (n - k) as f64)
        .collect();
    let r: Vec<f64> = c.iter().map(|v| v / c[0]).collect();
    durbin_levinson(&r)
}

/// The ACF (1/n autocovariance) up to `lags`.
pub fn acf(x: &[f64], lags: usize) -> Result<Vec<f64>, CorrelationError> {
    Ok(acf_from_sums(&checked_sums(x, lags)?))
}

/// Levinson's recursion on autocorrelations r_0..r_L (r_0 = 1): the partial autocorrelations
/// (index 0 = 1) and the Yule–Walker AR(L) coefficients φ_1..φ_L.
pub fn levinson(r: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let lags = r.len() - 1;
    let mut pacf = vec![1.0; lags + 1];
    let mut phi = vec![0.0; lags + 1];
    let mut prev = vec![0.0; lags + 1];
    let mut v = 1.0;
    for k in 1..=lags {
        let num = r[k] - (1..k).map(|j| prev[j] * r[k - j]).sum::<f64>();
        let a = if v != 0.0 { num / v } else { 0.0 };
        phi[k] = a;
        for j in 1..k {
            phi[j] = prev[j] - a * prev[k - j];
        }
        v *= 1.0 - a * a;
        pacf[k] = a;
        prev[..=k].copy_from_slice(&phi[..=k]);
    }
    (pacf, phi[1..].to_vec())
}

/// Durbin–Levinson: partial autocorrelations from autocorrelations r_0..r_L (r_0 = 1).
pub fn durbin_levinson(r: &[f64]) -> Vec<f64> {
    levinson(r).0
}

/// The PACF as statsmodels' `ywadjusted`: Durbin–Levinson on the 1/(n − k) autocovariance.
pub fn pacf(x: &[f64], lags: usize) -> Result<Vec<f64>, CorrelationError> {
    Ok(pacf_from_sums(&checked_sums(x, lags)?, x.len()))
}

/// ACF, PACF and bands together.
pub fn correlogram(x: &[f64], lags: usize) -> Result<Correlogram, CorrelationError> {
    let sums = checked_sums(x, lags)?;
    let a = acf_from_sums(&sums);
    let p = pacf_from_sums(&sums, x.len());
    let n = x.len() as f64;
    let mut bartlett = vec![0.0; lags + 1];
    let mut cum = 0.0;
    for k in 1..=lags {
        bartlett[k] = 1.96 * ((1.0 + 2.0 * cum) / n).sqrt();
        cum += a[k] * a[k];
    }
    Ok(Correlogram {
        acf: a,
        pacf: p,
        band: 1.96 / n.sqrt(),
        bartlett,
        n: x.len(),
    })
}

/// Block means of `k` samples (an incomplete last block is dropped).
pub fn decimate(x: &[f64], k: usize) -> Vec<f64> {
    if k <= 1 {
        return x.to_vec();
    }
    x.chunks_exact(k)
        .map(|c| c.iter().sum::<f64>() / k as f64)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ar1_acf_and_pacf() {
        let mut rng = crate::core::simulate::Rng::new(5);
        let mut x = vec![0.0; 50_000];
        for t in 1..x.len() {
            x[t] = 0.7 * x[t - 1] + rng.normal();
        }
        let c = correlogram(&x, 10).unwrap();
        assert!((c.acf[1] - 0.7).abs() < 0.02);
        assert!((c.acf[2] - 0.49).abs() < 0.03);
        assert!((c.pacf[1] - 0.7).abs() < 0.02);
        for k in 2..=10 {
            assert!(c.pacf[k].abs() < 3.0 * c.band, "lag {k}: {}", c.pacf[k]);
        }
        assert!(c.acf.iter().all(|v| v.abs() <= 1.0));
    }

    #[test]
    fn durbin_levinson_of_known_ar2() {
        // AR(2) φ = (0.5, 0.3): r1 = φ1/(1−φ2), r2 = φ1 r1 + φ2; PACF(2) = φ2, PACF(3) = 0
        let r1 = 0.5 / 0.7;
        let r2 = 0.5 * r1 + 0.3;
        let r3 = 0.5 * r2 + 0.3 * r1;
        let p = durbin_levinson(&[1.0, r1, r2, r3]);
        assert!((p[1] - r1).abs() < 1e-14);
        assert!((p[2] - 0.3).abs() < 1e-14);
        assert!(p[3].abs() < 1e-14);
    }

    #[test]
    fn errors() {
        assert!(matches!(
            acf(&[1.0; 100], 5),
            Err(CorrelationError::Constant)
        ));
        assert!(matches!(
            acf(&[1.0, 2.0], 5),
            Err(CorrelationError::TooShort { .. })
        ));
        assert_eq!(decimate(&[1.0, 2.0, 3.0, 4.0, 5.0], 2), vec![1.5, 3.5]);
    }
}
