//! Preprocessing — the paper's section 3.1: outlier deletion by the 3σ (Pauta) criterion,
//! removal of a least-squares polynomial trend (eq. 9–12), and zero mean.
//!
//! * **Outliers:** samples with |w_i − w̄| > 3σ, σ computed with 1/N, are deleted, once (not
//!   iterated). The paper prints the criterion as |w_i| > 3σ; it evidently means the deviation
//!   from the mean, since a gyro's bias would otherwise decide what is an outlier.
//! * **Trend:** a polynomial of order m (default 1) in t, seconds from the first sample, fitted to
//!   the kept samples at their original times. The paper's eq. 12 solves the raw normal equations
//!   in powers of t, whose condition number for N = 10⁶ and m ≥ 3 exceeds 10³⁰; gyrolab fits in the
//!   scaled abscissa u = 2(t − t_mid)/span ∈ [−1, 1] by Householder QR and converts the result to
//!   coefficients of t, lowest order first, in native units/sʲ.
//! * **Zero mean:** the residual mean is subtracted (it is zero up to rounding after a fit with an
//!   intercept; kept for the m = 0 … no-trend path).
//!
//! Detrending removes the rate ramp R (and part of the rate random walk) by construction: that is
//! why gyrolab's Allan analysis runs on the raw series by default and uses this only for the
//! time-series modelling branch, or when asked (`--remove-outliers` removes outliers alone).

pub mod motion;

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// The result of preprocessing.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Preprocessed {
    /// the cleaned series (rate units, zero mean)
    pub samples: Vec<f64>,
    /// for each cleaned sample, its index in the original series
    pub kept: Vec<usize>,
    /// original indices of the deleted outliers
    pub outlier_indices: Vec<usize>,
    pub trend_order: usize,
    /// trend coefficients of t (s from the first sample), lowest order first, units/sʲ
    pub trend_coefficients: Vec<f64>,
    /// the mean subtracted after the trend (≈ 0)
    pub mean_removed: f64,
    /// each original sample's time (s from the first sample) where the series has gaps
    /// ([`preprocess_at`]); empty: sample i at i / rate
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub times_s: Vec<f64>,
}

/// Errors of preprocessing.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum PreprocessError {
    #[error("{n} samples are too few for a trend of order {order} (need at least {need})")]
    TooShort { n: usize, order: usize, need: usize },
    #[error("trend order {0} is too high (at most 10)")]
    OrderTooHigh(usize),
    #[error("the trend fit is singular")]
    Singular,
}

/// Indices of the samples that pass the 3σ criterion (σ with 1/N), and those that do not.
pub fn three_sigma(y: &[f64]) -> (Vec<usize>, Vec<usize>) {
    let mu = crate::core::allan::mean(y);
    let var = y.iter().map(|v| (v - mu) * (v - mu)).sum::<f64>() / y.len().max(1) as f64;
    let lim = 3.0 * var.sqrt();
    let mut keep = Vec::with_capacity(y.len());
    let mut out = Vec::new();
    for (i, v) in y.iter().enumerate() {
        if (v - mu).abs() > lim {
            out.push(i);
        } else {
            keep.push(i);
        }
    }
    (keep, out)
}

/// Least-squares polynomial of order `order` through (t_i, y_i), as coefficients of t.
pub fn fit_polynomial(t: &[f64], y: &[f64], order: usize) -> Result<Vec<f64>, PreprocessError> {
    if order > 10 {
        return Err(PreprocessError::OrderTooHigh(order));
    }
    let n = t.len();
    if n < order + 2 {
        return Err(PreprocessError::TooShort {
            n,
            order,
            need: order + 2,
        });
    }
    let (t0, t1) = t
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(*v), b.max(*v))
        });
    let mid = 0.5 * (t0 + t1);
    let half = if t1 > t0 { 0.5 * (t1 - t0) } else { 1.0 };
    let a = DMatrix::<f64>::from_fn(n, order + 1, |i, j| ((t[i] - mid) / half).powi(j as i32));
    let b = DVector::<f64>::from_column_slice(y);
    let qr = a.qr();
    let qtb = qr.q().transpose() * b;
    let r = qr.r();
    let cu = r
        .solve_upper_triangular(&qtb)
        .ok_or(PreprocessError::Singular)?;
    // p(t) = Σ c_j ((t − mid)/half)^j = Σ c_j half^−j Σ_k binom(j,k) t^k (−mid)^(j−k)
    let mut ct = vec![0.0; order + 1];
    for (j, cj) in cu.iter().enumerate() {
        let scale = cj / half.powi(j as i32);
        let mut binom = 1.0;
        for (k, ck) in ct.iter_mut().enumerate().take(j + 1) {
            if k > 0 {
                binom = binom * (j - k + 1) as f64 / k as f64;
            }
            *ck += scale * binom * (-mid).powi((j - k) as i32);
        }
    }
    Ok(ct)
}

/// Evaluates Σ c_j t^j.
pub fn polyval(c: &[f64], t: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, cj| acc * t + cj)
}

/// The paper's section 3.1: 3σ outlier deletion, polynomial trend of `trend_order`, zero mean.
pub fn preprocess(
    y: &[f64],
    rate_hz: f64,
    trend_order: usize,
) -> Result<Preprocessed, PreprocessError> {
    preprocess_times(y, |i| i as f64 / rate_hz, trend_order, Vec::new())
}

/// As [`preprocess`] for a series with gaps: sample i taken at `times_s[i]` (s from the first
/// sample: its grid position over the rate, [`crate::core::segments::Segments::positions`]), so
/// that the trend is a function of time, not of the sample count.
pub fn preprocess_at(
    y: &[f64],
    times_s: Vec<f64>,
    trend_order: usize,
) -> Result<Preprocessed, PreprocessError> {
    let t = times_s.clone();
    preprocess_times(
        y,
        |i| t.get(i).copied().unwrap_or(f64::NAN),
        trend_order,
        times_s,
    )
}

fn preprocess_times(
    y: &[f64],
    time: impl Fn(usize) -> f64,
    trend_order: usize,
    times_s: Vec<f64>,
) -> Result<Preprocessed, PreprocessError> {
    let (kept, outlier_indices) = three_sigma(y);
    let t: Vec<f64> = kept.iter().map(|&i| time(i)).collect();
    let vals: Vec<f64> = kept.iter().map(|&i| y[i]).collect();
    let coef = fit_polynomial(&t, &vals, trend_order)?;
    // evaluate the trend in the scaled form for accuracy: recompute directly from coefficients is
    // fine for order ≤ 10 at these magnitudes since residuals are formed in f64 per sample.
    let mut samples: Vec<f64> = vals
        .iter()
        .zip(&t)
        .map(|(v, ti)| v - polyval(&coef, *ti))
        .collect();
    let mu = crate::core::allan::mean(&samples);
    samples.iter_mut().for_each(|v| *v -= mu);
    Ok(Preprocessed {
        samples,
        kept,
        outlier_indices,
        trend_order,
        trend_coefficients: coef,
        mean_removed: mu,
        times_s,
    })
}

impl Preprocessed {
    /// Applies the same transformation (sample selection, trend, mean) to another series of the
    /// original length, e.g. a simulator's true rate.
    pub fn apply_to(&self, other: &[f64], rate_hz: f64) -> Vec<f64> {
        self.kept
            .iter()
            .map(|&i| {
                let t = self.times_s.get(i).copied().unwrap_or(i as f64 / rate_hz);
                other.get(i).copied().unwrap_or(f64::NAN)
                    - polyval(&self.trend_coefficients, t)
                    - self.mean_removed
            })
            .collect()
    }

    /// No preprocessing: the series with its mean removed (`--no-preprocess`).
    pub fn mean_only(y: &[f64]) -> Preprocessed {
        let mu = crate::core::allan::mean(y);
        Preprocessed {
            samples: y.iter().map(|v| v - mu).collect(),
            kept: (0..y.len()).collect(),
            outlier_indices: Vec::new(),
            trend_order: 0,
            trend_coefficients: Vec::new(),
            mean_removed: mu,
            times_s: Vec::new(),
        }
    }
}

/// Outlier deletion alone (the Allan branch's `--remove-outliers`).
pub fn remove_outliers(y: &[f64]) -> (Vec<f64>, Vec<usize>) {
    let (keep, out) = three_sigma(y);
    (keep.iter().map(|&i| y[i]).collect(), out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_a_cubic_on_a_million_points() {
        // A known cubic in t (s) over 10⁶ samples at 100 Hz; the raw normal equations of eq. 12
        // would be hopeless here (t³ up to 10¹² next to 1).
        let fs = 100.0;
        let c = [0.3, -2e-4, 5e-8, -3e-12];
        let n = 1_000_000;
        let t: Vec<f64> = (0..n).map(|i| i as f64 / fs).collect();
        let y: Vec<f64> = t.iter().map(|&ti| polyval(&c, ti)).collect();
        let got = fit_polynomial(&t, &y, 3).unwrap();
        for (g, w) in got.iter().zip(&c) {
            assert!((g / w - 1.0).abs() < 1e-6, "{g} vs {w}");
        }
    }

    #[test]
    fn three_sigma_removes_spikes_and_maps_indices() {
        let mut rng = crate::core::simulate::Rng::new(9);
        let mut y: Vec<f64> = (0..10_000).map(|_| 5.0 + rng.normal()).collect();
        y[123] = 50.0;
        y[4567] = -40.0;
        let p = preprocess(&y, 10.0, 1).unwrap();
        assert!(p.outlier_indices.contains(&123) && p.outlier_indices.contains(&4567));
        assert_eq!(p.samples.len() + p.outlier_indices.len(), y.len());
        assert!(!p.kept.contains(&123));
        assert!(crate::core::allan::mean(&p.samples).abs() < 1e-12);
        // the trend's intercept is the bias, its slope ~0
        assert!((p.trend_coefficients[0] - 5.0).abs() < 0.05);
    }
}
