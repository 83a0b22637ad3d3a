//! Equivalent degrees of freedom of Allan-type variances by Greenhall's algorithm, and the
//! chi-square confidence interval built on it.
//!
//! This is the method Stable32 uses: C. A. Greenhall and W. J. Riley, "Uncertainty of stability
//! variances based on finite differences", 35th PTTI meeting (2003), eqs. 7–13 and tables 1–3.
//! Noise type α is the exponent of the fractional-frequency (here: rate) PSD, S_y(f) ∝ f^α:
//! +2 white phase (white angle: quantization), +1 flicker phase, 0 white rate (angle random walk),
//! −1 flicker rate (bias instability), −2 random-walk rate (rate random walk). `d` = 2 for the Allan
//! variance. N is the number of *phase* points, i.e. rate samples + 1.
//!
//! ## References
//! * Greenhall & Riley (2003), above.
//! * NIST SP 1065, "Handbook of Frequency Stability Analysis" (Riley 2008), eq. 45 for the interval.

use statrs::distribution::{ChiSquared, ContinuousCDF};

const J_MAX: f64 = 100.0;

fn sw(t: f64, alpha: i32) -> f64 {
    match alpha {
        2 => -t.abs(),
        1 => {
            if t == 0.0 {
                0.0
            } else {
                t * t * t.abs().ln()
            }
        }
        0 => t.abs().powi(3),
        -1 => {
            if t == 0.0 {
                0.0
            } else {
                t.powi(4) * t.abs().ln()
            }
        }
        -2 => t.abs().powi(5),
        -3 => {
            if t == 0.0 {
                0.0
            } else {
                t.powi(6) * t.abs().ln()
            }
        }
        _ => t.abs().powi(7),
    }
}

/// Eq. 8; `f = None` is F = ∞.
fn sx(t: f64, f: Option<f64>, alpha: i32) -> f64 {
    match f {
        None => sw(t, alpha + 2),
        Some(f) => f * f * (2.0 * sw(t, alpha) - sw(t - 1.0 / f, alpha) - sw(t + 1.0 / f, alpha)),
    }
}

/// Eq. 9: the d-th difference's kernel (binomial weights), d = 1, 2, 3.
fn sz_d(t: f64, f: Option<f64>, alpha: i32, d: u32) -> f64 {
    let w: &[f64] = match d {
        1 => &[2.0, -1.0],
        2 => &[6.0, -4.0, 1.0],
        _ => &[20.0, -15.0, 6.0, -1.0],
    };
    let mut s = w[0] * sx(t, f, alpha);
    for (k, c) in w.iter().enumerate().skip(1) {
        let k = k as f64;
        s += c * (sx(t - k, f, alpha) + sx(t + k, f, alpha));
    }
    s
}

fn sz(t: f64, f: Option<f64>, alpha: i32) -> f64 {
    sz_d(t, f, alpha, 2)
}

/// Eq. 10.
fn basic_sum_d(j: f64, m: f64, s: f64, f: Option<f64>, alpha: i32, d: u32) -> f64 {
    let first = sz_d(0.0, f, alpha, d).powi(2);
    let second = (1.0 - j / m) * sz_d(j / s, f, alpha, d).powi(2);
    let mut third = 0.0;
    let mut i = 1.0;
    while i < j {
        third += 2.0 * (1.0 - i / m) * sz_d(i / s, f, alpha, d).powi(2);
        i += 1.0;
    }
    first + second + third
}

fn basic_sum(j: f64, m: f64, s: f64, f: Option<f64>, alpha: i32) -> f64 {
    basic_sum_d(j, m, s, f, alpha, 2)
}

/// Table 2 of Greenhall & Riley for d = 2 (unmodified variances), (a0, a1).
fn table2(alpha: i32) -> (f64, f64) {
    match alpha {
        2 => (35.0 / 18.0, 1.0),
        1 => (790.0, 410.0),
        0 => (2.0 / 3.0, 1.0 / 3.0),
        -1 => (0.852, 0.375),
        _ => (1.079, 0.368),
    }
}

/// Table 1 of Greenhall & Riley (modified variances, F = 1), (a0, a1) for d = 1, 2, 3; None
/// where the table has no entry.
fn table1(alpha: i32, d: u32) -> Option<(f64, f64)> {
    let row: [(f64, f64); 3] = match alpha {
        2 => [
            (2.0 / 3.0, 1.0 / 3.0),
            (7.0 / 9.0, 1.0 / 2.0),
            (22.0 / 25.0, 2.0 / 3.0),
        ],
        1 => [(0.840, 0.345), (0.997, 0.616), (1.141, 0.843)],
        0 => [(1.079, 0.368), (1.033, 0.607), (1.184, 0.848)],
        -1 => [(f64::NAN, 0.0), (1.048, 0.534), (1.180, 0.816)],
        -2 => [(f64::NAN, 0.0), (1.302, 0.535), (1.175, 0.777)],
        -3 => [(f64::NAN, 0.0), (f64::NAN, 0.0), (1.194, 0.703)],
        _ => [(f64::NAN, 0.0), (f64::NAN, 0.0), (1.489, 0.702)],
    };
    let v = row[(d.clamp(1, 3) - 1) as usize];
    v.0.is_finite().then_some(v)
}

/// Table 2 (unmodified variances, F = m), (a0, a1) for d = 1, 2, 3.
fn table2_d(alpha: i32, d: u32) -> Option<(f64, f64)> {
    let row: [(f64, f64); 3] = match alpha {
        2 => [(1.5, 0.5), (35.0 / 18.0, 1.0), (231.0 / 100.0, 1.5)],
        1 => [(78.6, 25.2), (790.0, 410.0), (9950.0, 6520.0)],
        0 => [
            (2.0 / 3.0, 1.0 / 6.0),
            (2.0 / 3.0, 1.0 / 3.0),
            (7.0 / 9.0, 0.5),
        ],
        -1 => [(f64::NAN, 0.0), (0.852, 0.375), (0.997, 0.617)],
        -2 => [(f64::NAN, 0.0), (1.079, 0.368), (1.033, 0.607)],
        -3 => [(f64::NAN, 0.0), (f64::NAN, 0.0), (1.053, 0.553)],
        _ => [(f64::NAN, 0.0), (f64::NAN, 0.0), (1.302, 0.535)],
    };
    let v = row[(d.clamp(1, 3) - 1) as usize];
    v.0.is_finite().then_some(v)
}

/// Greenhall & Riley's algorithm in full: the EDF of a variance built on d-th differences
/// (d = 2: Allan, d = 3: Hadamard), modified (F = 1: MVAR, TVAR) or not (F = m), overlapping
/// (stride S = m) or not (S = 1), at averaging factor `m` with `n_phase` phase points, for noise
/// type `alpha` (clamped to the range the variance converges for, α > 1 − 2d). None where the
/// algorithm has no case.
pub fn edf_greenhall_d(
    alpha: i32,
    d: u32,
    m: usize,
    n_phase: usize,
    modified: bool,
    overlapping: bool,
) -> Option<f64> {
    let d = d.clamp(1, 3);
    let df = d as f64;
    let alpha = alpha.clamp(2 - 2 * d as i32, 2);
    let mf = m as f64;
    let n = n_phase as f64;
    let f = if modified { 1.0 } else { mf };
    let s = if overlapping { mf } else { 1.0 };
    let l = mf / f + mf * df;
    if n < l {
        return None;
    }
    let big_m = 1.0 + (s * (n - l) / mf).floor();
    let j = big_m.min((df + 1.0) * s);
    let r = big_m / s;
    let inv = if modified {
        if j <= J_MAX {
            basic_sum_d(j, big_m, s, Some(1.0), alpha, d)
                / (sz_d(0.0, Some(1.0), alpha, d).powi(2) * big_m)
        } else if r > df + 1.0 {
            let (a0, a1) = table1(alpha, d)?;
            (a0 - a1 / r) / r
        } else {
            let mp = J_MAX / r;
            basic_sum_d(J_MAX, J_MAX, mp, Some(1.0), alpha, d)
                / (sz_d(0.0, Some(1.0), alpha, d).powi(2) * J_MAX)
        }
    } else if alpha <= 0 {
        if j <= J_MAX {
            let fp = (mf * (df + 1.0) <= J_MAX).then_some(mf);
            basic_sum_d(j, big_m, s, fp, alpha, d) / (sz_d(0.0, fp, alpha, d).powi(2) * big_m)
        } else if r > df + 1.0 {
            let (a0, a1) = table2_d(alpha, d)?;
            (a0 - a1 / r) / r
        } else {
            let mp = J_MAX / r;
            basic_sum_d(J_MAX, J_MAX, mp, None, alpha, d)
                / (sz_d(0.0, None, alpha, d).powi(2) * J_MAX)
        }
    } else if alpha == 1 {
        let (b0, b1) = [(6.0, 4.0), (15.23, 12.0), (47.8, 40.0)][(d - 1) as usize];
        if j <= J_MAX {
            basic_sum_d(j, big_m, s, Some(mf), 1, d) / (sz_d(0.0, Some(mf), 1, d).powi(2) * big_m)
        } else if r > df + 1.0 {
            let (a0, a1) = table2_d(1, d)?;
            (a0 - a1 / r) / ((b0 + b1 * mf.ln()).powi(2) * r)
        } else {
            let mp = J_MAX / r;
            basic_sum_d(J_MAX, J_MAX, mp, Some(mp), 1, d) / ((b0 + b1 * mf.ln()).powi(2) * J_MAX)
        }
    } else {
        if r.ceil() <= df {
            return None;
        }
        // binom(4d, 2d) / binom(2d, d)²
        let a0 = [1.5, 70.0 / 36.0, 924.0 / 400.0][(d - 1) as usize];
        (a0 - (df / 2.0) / r) / big_m
    };
    let edf = 1.0 / inv;
    (edf.is_finite() && edf > 0.0).then_some(edf)
}

/// EDF of the (overlapping or not) Allan variance at averaging factor `m` for noise type `alpha`
/// (clamped to −2..=2, where the algorithm is defined for d = 2) and `n_phase` phase points.
/// Returns None where the algorithm has no case (white phase with too few samples).
pub fn edf_greenhall(alpha: i32, m: usize, n_phase: usize, overlapping: bool) -> Option<f64> {
    let alpha = alpha.clamp(-2, 2);
    let d = 2.0;
    let mf = m as f64;
    let n = n_phase as f64;
    let f = mf; // unmodified variance: F = m
    let s = if overlapping { mf } else { 1.0 };
    let l = mf / f + mf * d;
    if n <= l {
        return None;
    }
    let big_m = 1.0 + (s * (n - l) / mf).floor();
    let j = big_m.min((d + 1.0) * s);
    let r = big_m / s;
    let inv = if alpha <= 0 {
        if j <= J_MAX {
            let fp = if mf * (d + 1.0) <= J_MAX {
                Some(mf)
            } else {
                None
            };
            basic_sum(j, big_m, s, fp, alpha) / (sz(0.0, fp, alpha).powi(2) * big_m)
        } else if r > d + 1.0 {
            let (a0, a1) = table2(alpha);
            (a0 - a1 / r) / r
        } else {
            let mp = J_MAX / r;
            basic_sum(J_MAX, J_MAX, mp, None, alpha) / (sz(0.0, None, alpha).powi(2) * J_MAX)
        }
    } else if alpha == 1 {
        let (b0, b1) = (15.23, 12.0); // table 3, d = 2
        if j <= J_MAX {
            basic_sum(j, big_m, s, Some(mf), 1) / (sz(0.0, Some(mf), 1).powi(2) * big_m)
        } else if r > d + 1.0 {
            let (a0, a1) = table2(1);
            (a0 - a1 / r) / ((b0 + b1 * mf.ln()).powi(2) * r)
        } else {
            let mp = J_MAX / r;
            basic_sum(J_MAX, J_MAX, mp, Some(mp), 1) / ((b0 + b1 * mf.ln()).powi(2) * J_MAX)
        }
    } else {
        // alpha = 2, white phase
        if r.ceil() <= d {
            return None;
        }
        let a0 = 70.0 / 36.0; // binom(8,4) / binom(4,2)²
        let a1 = d / 2.0;
        (a0 - a1 / r) / big_m
    };
    let edf = 1.0 / inv;
    (edf.is_finite() && edf > 0.0).then_some(edf)
}

/// The chi-square interval of a deviation for `edf` degrees of freedom at confidence `ci`
/// (0.683 for 1σ): NIST SP 1065 eq. 45.
pub fn chi2_interval(dev: f64, edf: f64, ci: f64) -> (f64, f64) {
    let lo_p = (1.0 - ci) / 2.0;
    let Ok(chi) = ChiSquared::new(edf) else {
        return (f64::NAN, f64::NAN);
    };
    let chi_l = chi.inverse_cdf(lo_p);
    let chi_h = chi.inverse_cdf(1.0 - lo_p);
    (dev * (edf / chi_h).sqrt(), dev * (edf / chi_l).sqrt())
}

/// The 1σ confidence level, erf(1/√2).
pub const ONE_SIGMA: f64 = 0.682_689_492_137_085_9;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_general_algorithm_reduces_to_the_allan_one() {
        for alpha in -2..=2 {
            for m in [1usize, 2, 7, 40, 300] {
                for n in [50usize, 1001, 20_000] {
                    for ov in [false, true] {
                        let a = edf_greenhall(alpha, m, n, ov);
                        let b = edf_greenhall_d(alpha, 2, m, n, false, ov);
                        match (a, b) {
                            (Some(a), Some(b)) => assert!((a / b - 1.0).abs() < 1e-12),
                            // the Allan one also refuses N = L exactly
                            (None, _) => {}
                            (a, b) => panic!("α={alpha} m={m} n={n}: {a:?} vs {b:?}"),
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn overlapping_equals_non_overlapping_at_m1() {
        for alpha in -2..=2 {
            let a = edf_greenhall(alpha, 1, 1001, true);
            let b = edf_greenhall(alpha, 1, 1001, false);
            assert_eq!(a, b, "α={alpha}");
        }
        // overlapping never has fewer degrees of freedom than non-overlapping
        for m in [2usize, 8, 50, 200] {
            let a = edf_greenhall(0, m, 10_001, true).unwrap();
            let b = edf_greenhall(0, m, 10_001, false).unwrap();
            assert!(a >= b, "m={m}: {a} < {b}");
        }
    }

    #[test]
    fn interval_brackets_the_value() {
        let (lo, hi) = chi2_interval(1.0, 10.0, ONE_SIGMA);
        assert!(lo < 1.0 && hi > 1.0);
        // Large edf: relative half-width ≈ 1/√(2 edf)
        let (lo, hi) = chi2_interval(1.0, 1e6, ONE_SIGMA);
        assert!(((hi - lo) / 2.0 - 1.0 / (2e6f64).sqrt()).abs() < 1e-5);
    }
}
