//! The digital-filter baseline the paper compares the Kalman filter with (its section 5 does not
//! say which filter it used): a Butterworth low-pass, applied forward and backward (zero phase,
//! like `scipy.signal.filtfilt`), and a centred moving average.
//!
//! The Butterworth filter of order n (default 2) is designed by the bilinear transform with
//! pre-warping, as cascaded second-order sections (plus one first-order section for odd n), in
//! transposed direct form II. Zero phase: the series is extended at both ends by odd reflection
//! (3 × (2 × sections + 1) samples, scipy's default pad length for one section), each pass starts
//! from the steady state for its first sample, and the passes run forward then backward. The
//! magnitude response of the whole is |H(f)|², so it is 1/2 at the cut-off.

use serde::{Deserialize, Serialize};

/// One second-order (or, with b2 = a2 = 0, first-order) section.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Section {
    pub b: [f64; 3],
    /// a1, a2 (a0 = 1)
    pub a: [f64; 2],
}

/// Errors of the low-pass design.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum LowpassError {
    #[error("cut-off {fc} Hz must lie strictly between 0 and the Nyquist frequency {nyq} Hz")]
    BadCutoff { fc: f64, nyq: f64 },
    #[error("filter order must be 1..=8, got {0}")]
    BadOrder(usize),
    #[error("moving-average length must be at least 1, got {0}")]
    BadLength(usize),
    #[error("cancelled")]
    Cancelled,
}

/// Butterworth low-pass sections for cut-off `fc` (Hz) at sample rate `fs` (Hz).
pub fn butterworth(order: usize, fc: f64, fs: f64) -> Result<Vec<Section>, LowpassError> {
    if !(1..=8).contains(&order) {
        return Err(LowpassError::BadOrder(order));
    }
    let nyq = fs / 2.0;
    if !(fc > 0.0 && fc < nyq && fc.is_finite()) {
        return Err(LowpassError::BadCutoff { fc, nyq });
    }
    let k = 2.0 * fs;
    let wc = k * (std::f64::consts::PI * fc / fs).tan();
    let mut out = Vec::new();
    for i in 0..order / 2 {
        // analog pole pair: s = wc·exp(iπ(2i + 1 + n)/(2n)); a = −2 Re(p)/wc
        let theta = std::f64::consts::PI * (2 * i + 1 + order) as f64 / (2 * order) as f64;
        let a = -2.0 * theta.cos();
        let d = k * k + a * wc * k + wc * wc;
        let g = wc * wc / d;
        out.push(Section {
            b: [g, 2.0 * g, g],
            a: [
                (2.0 * wc * wc - 2.0 * k * k) / d,
                (k * k - a * wc * k + wc * wc) / d,
            ],
        });
    }
    if order % 2 == 1 {
        let d = k + wc;
        out.push(Section {
            b: [wc / d, wc / d, 0.0],
            a: [(wc - k) / d, 0.0],
        });
    }
    Ok(out)
}

/// One pass of a section (DF-II transposed) starting from the steady state for `x[0]`.
fn section_pass(sec: &Section, x: &mut [f64]) {
    let [b0, b1, b2] = sec.b;
    let [a1, a2] = sec.a;
    let Some(&u) = x.first() else { return };
    // steady state for constant input u (unit DC gain for a low-pass section)
    let gain = (b0 + b1 + b2) / (1.0 + a1 + a2);
    let yss = gain * u;
    let mut z2 = b2 * u - a2 * yss;
    let mut z1 = b1 * u - a1 * yss + z2;
    for v in x.iter_mut() {
        let xin = *v;
        let y = b0 * xin + z1;
        z1 = b1 * xin - a1 * y + z2;
        z2 = b2 * xin - a2 * y;
        *v = y;
    }
}

/// Zero-phase (forward–backward) filtering by the cascade `sections`.
pub fn filtfilt(sections: &[Section], x: &[f64]) -> Vec<f64> {
    filtfilt_cancellable(sections, x, None).unwrap_or_default()
}

/// As [`filtfilt`], checking `cancel` before each of the 2 × sections passes (each one sweep of
/// the series); `None` once cancelled.
pub fn filtfilt_cancellable(
    sections: &[Section],
    x: &[f64],
    cancel: Option<&crate::core::cancel::Cancel>,
) -> Option<Vec<f64>> {
    let n = x.len();
    if n == 0 {
        return Some(Vec::new());
    }
    let pad = (3 * (2 * sections.len() + 1)).min(n - 1);
    let mut ext = Vec::with_capacity(n + 2 * pad);
    for i in (1..=pad).rev() {
        ext.push(2.0 * x[0] - x[i]);
    }
    ext.extend_from_slice(x);
    for i in 1..=pad {
        ext.push(2.0 * x[n - 1] - x[n - 1 - i]);
    }
    let live = || !crate::core::cancel::cancelled(cancel);
    for s in sections {
        live().then_some(())?;
        section_pass(s, &mut ext);
    }
    ext.reverse();
    for s in sections {
        live().then_some(())?;
        section_pass(s, &mut ext);
    }
    ext.reverse();
    Some(ext[pad..pad + n].to_vec())
}

/// Butterworth low-pass, zero phase.
pub fn lowpass(x: &[f64], order: usize, fc: f64, fs: f64) -> Result<Vec<f64>, LowpassError> {
    lowpass_cancellable(x, order, fc, fs, None)
}

/// As [`lowpass`], stopping between passes once `cancel` is set.
pub fn lowpass_cancellable(
    x: &[f64],
    order: usize,
    fc: f64,
    fs: f64,
    cancel: Option<&crate::core::cancel::Cancel>,
) -> Result<Vec<f64>, LowpassError> {
    filtfilt_cancellable(&butterworth(order, fc, fs)?, x, cancel).ok_or(LowpassError::Cancelled)
}

/// Centred moving average of `len` samples (shorter windows at the ends).
pub fn moving_average(x: &[f64], len: usize) -> Result<Vec<f64>, LowpassError> {
    if len == 0 {
        return Err(LowpassError::BadLength(len));
    }
    let n = x.len();
    let mut c = Vec::with_capacity(n + 1);
    c.push(0.0);
    for v in x {
        c.push(c[c.len() - 1] + v);
    }
    let h = len / 2;
    Ok((0..n)
        .map(|i| {
            let lo = i.saturating_sub(h);
            let hi = (i + len - h).min(n);
            (c[hi] - c[lo]) / (hi - lo) as f64
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cancelled_low_pass_stops() {
        let x: Vec<f64> = (0..1000).map(|i| (i as f64 * 0.1).sin()).collect();
        let c = crate::core::cancel::Cancel::new();
        assert_eq!(
            lowpass_cancellable(&x, 4, 1.0, 10.0, Some(&c)),
            lowpass(&x, 4, 1.0, 10.0)
        );
        c.cancel();
        assert_eq!(
            lowpass_cancellable(&x, 4, 1.0, 10.0, Some(&c)),
            Err(LowpassError::Cancelled)
        );
    }

    fn amplitude_ratio(f: f64, fc: f64, fs: f64, order: usize) -> f64 {
        let n = 20_000;
        let x: Vec<f64> = (0..n)
            .map(|i| (2.0 * std::f64::consts::PI * f * i as f64 / fs).sin())
            .collect();
        let y = lowpass(&x, order, fc, fs).unwrap();
        let mid = n / 4..3 * n / 4;
        let rms = |v: &[f64]| (v.iter().map(|a| a * a).sum::<f64>() / v.len() as f64).sqrt();
        rms(&y[mid.clone()]) / rms(&x[mid])
    }

    #[test]
    fn magnitude_is_butterworths_squared() {
        let (fc, fs) = (5.0, 100.0);
        for order in [1usize, 2, 3, 4] {
            // |H|² at the cut-off is 1/2 for a zero-phase Butterworth of any order
            let at_fc = amplitude_ratio(fc, fc, fs, order);
            assert!((at_fc - 0.5).abs() < 0.01, "order {order}: {at_fc}");
            assert!((amplitude_ratio(0.5, fc, fs, order) - 1.0).abs() < 0.01);
            assert!(amplitude_ratio(30.0, fc, fs, order) < 0.05);
        }
    }

    #[test]
    fn zero_phase_and_constant_preserved() {
        let fs = 50.0;
        let x: Vec<f64> = (0..5000)
            .map(|i| (2.0 * std::f64::consts::PI * 0.3 * i as f64 / fs).sin())
            .collect();
        let y = lowpass(&x, 2, 5.0, fs).unwrap();
        // no delay: the filtered sine lines up with the input
        let err: f64 = x[500..4500]
            .iter()
            .zip(&y[500..4500])
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-3, "{err}");
        let c = lowpass(&[3.0; 100], 2, 1.0, 10.0).unwrap();
        assert!(c.iter().all(|v| (v - 3.0).abs() < 1e-12));
        assert!(lowpass(&x, 2, 30.0, fs).is_err());
    }

    #[test]
    fn moving_average_is_centred() {
        let y = moving_average(&[1.0, 2.0, 3.0, 4.0, 5.0], 3).unwrap();
        assert_eq!(y, vec![1.5, 2.0, 3.0, 4.0, 4.5]);
    }
}
