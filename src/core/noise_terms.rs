//! The five noise terms Q, N, B, K, R from an Allan deviation curve, two ways.
//!
//! ## The paper's least-squares fit (eq. 3–5, table 1)
//! σ²(τ) = Σ_{n=−2..2} C_n τⁿ (the paper writes C_n as B_n²), with C_n ≥ 0, minimising the squared
//! *relative* residuals Σ w_i ((Σ_n C_n τ_iⁿ − σ̂²_i)/σ̂²_i)² — relative, because the curve spans
//! decades and an absolute fit would see only its largest values. w_i = 1 by default, or
//! w_i = EDF_i/2 (the inverse relative variance of σ̂²_i) with `edf_weighted`. With five unknowns the
//! non-negative least squares is solved exactly by trying every active set (32 small SVD solves).
//! Table 1 then gives Q = √(C₋₂/3), N = √C₋₁, B = √C₀/0.6643, K = √(3C₁), R = √(2C₂).
//! Interval: the 1σ standard error of each C_n from the sandwich covariance
//! (AᵀWA)⁻¹AᵀWΣWA(AᵀWA)⁻¹ with Σ = diag(2/EDF_i), mapped through the square root; it treats the
//! points as independent, which overlapping estimates at neighbouring τ are not, so it is a lower
//! bound on the real uncertainty.
//!
//! ## The slope read-off (IEEE Std 952-1997 annex C; MATLAB Navigation Toolbox `allanvar` example)
//! On the log-log curve, the segment whose slope is closest to −1/2 gives the line
//! log σ = −½ log τ + b through its first point; N is that line at τ = 1 s. K likewise from the
//! +1/2 segment, read at τ = 3 s. B = min σ / 0.6643. Each interval is the same construction through
//! the chi-square interval of the point used.

use crate::core::allan::AllanCurve;
use crate::core::units::{BIAS_INSTABILITY_FACTOR, RateUnit, Term, sig};
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// A value in some unit.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Converted {
    pub value: Option<f64>,
    pub unit: String,
}

/// One noise term as reported: native value with its interval and conversions.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct TermEstimate {
    pub term: Term,
    /// value in native units (None where it cannot be computed; see warnings)
    pub value: Option<f64>,
    pub lo: Option<f64>,
    pub hi: Option<f64>,
    pub unit: String,
    pub paper: Converted,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kalibr: Option<Converted>,
    /// τ (s) at which the term's line reads the value (see [`Term::read_tau_s`])
    pub read_tau_s: f64,
    /// τ range (s) of the analysed curve where this term dominates (fit), or the slope region
    /// used (read-off)
    pub tau_range_s: Option<(f64, f64)>,
    pub warnings: Vec<String>,
}

impl TermEstimate {
    fn new(term: Term, value: Option<f64>, lo: Option<f64>, hi: Option<f64>, u: RateUnit) -> Self {
        let fin = |v: Option<f64>| v.filter(|x| x.is_finite());
        let (value, lo, hi) = (fin(value), fin(lo), fin(hi));
        TermEstimate {
            term,
            value,
            lo,
            hi,
            unit: u.term_unit(term),
            paper: Converted {
                value: value.map(|v| term.to_paper(v, u)),
                unit: term.paper_unit().into(),
            },
            kalibr: term.kalibr().map(|(_, unit)| Converted {
                value: value.and_then(|v| term.to_kalibr(v, u)),
                unit: unit.into(),
            }),
            read_tau_s: term.read_tau_s(),
            tau_range_s: None,
            warnings: Vec::new(),
        }
    }

    /// A term known exactly (a simulator's truth): lo = hi = value.
    pub fn exact(term: Term, value: f64, u: RateUnit) -> Self {
        TermEstimate::new(term, Some(value), Some(value), Some(value), u)
    }

    /// The term's Allan-deviation line at τ (native units), for plotting.
    pub fn line(&self, tau_s: f64) -> Option<f64> {
        self.value.map(|v| self.term.adev_line(v, tau_s))
    }
}

/// The five-term least-squares fit.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TermFit {
    /// C_{−2..2} in native units² · s^n
    pub coefficients: [f64; 5],
    /// 1σ standard errors of the coefficients
    pub coefficient_sd: [Option<f64>; 5],
    pub edf_weighted: bool,
    pub points_used: usize,
    pub terms: Vec<TermEstimate>,
}

impl TermFit {
    /// The fitted model's Allan deviation at τ: √(Σ C_n τⁿ).
    pub fn model_adev(&self, tau_s: f64) -> f64 {
        self.coefficients
            .iter()
            .zip(-2..=2)
            .map(|(c, n)| c * tau_s.powi(n))
            .sum::<f64>()
            .sqrt()
    }

    pub fn get(&self, t: Term) -> &TermEstimate {
        &self.terms[idx(t)]
    }
}

fn idx(t: Term) -> usize {
    (t.tau_exponent() + 2) as usize
}

/// Errors of the noise-term analysis.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum NoiseTermError {
    #[error("the Allan curve has only {0} usable point(s); the five-term fit needs at least 3")]
    TooFewPoints(usize),
}

/// Least-squares solve of A c = b restricted to the columns in `set`; returns the full-length
/// solution (zeros elsewhere) and the residual sum of squares.
fn solve_subset(a: &DMatrix<f64>, b: &DVector<f64>, set: &[usize]) -> Option<(Vec<f64>, f64)> {
    let sub = a.select_columns(set.iter());
    let norms: Vec<f64> = (0..sub.ncols()).map(|j| sub.column(j).norm()).collect();
    if norms.iter().any(|n| !(n.is_finite() && *n > 0.0)) {
        return None;
    }
    let mut scaled = sub.clone();
    for (j, n) in norms.iter().enumerate() {
        scaled.column_mut(j).scale_mut(1.0 / n);
    }
    let svd = scaled.svd(true, true);
    let smax = svd.singular_values.max();
    let sol = svd.solve(b, smax * 1e-12).ok()?;
    let mut full = vec![0.0; a.ncols()];
    for (j, &col) in set.iter().enumerate() {
        full[col] = sol[j] / norms[j];
    }
    let c = DVector::from_vec(full.clone());
    let rss = (a * c - b).norm_squared();
    Some((full, rss))
}

/// Sandwich covariance of the LS estimate over columns `set`; returns standard errors.
fn sandwich_sd(
    a: &DMatrix<f64>,
    sigma: &DVector<f64>,
    w: &DVector<f64>,
    set: &[usize],
) -> Option<Vec<f64>> {
    // a already has rows multiplied by √w; undo that for the sandwich's middle term.
    let sub = a.select_columns(set.iter());
    let norms: Vec<f64> = (0..sub.ncols()).map(|j| sub.column(j).norm()).collect();
    let mut s = sub.clone();
    for (j, n) in norms.iter().enumerate() {
        s.column_mut(j).scale_mut(1.0 / n);
    }
    let ata = s.transpose() * &s;
    let inv = ata.try_inverse()?;
    // Row i of `a` is √w_i x_i and its noise is √w_i δ_i with Var δ_i = σ_i (= 2/EDF_i).
    let mut mid = DMatrix::<f64>::zeros(set.len(), set.len());
    for i in 0..s.nrows() {
        let row = s.row(i);
        mid += row.transpose() * row * (w[i] * sigma[i]);
    }
    let cov = &inv * mid * &inv;
    let sd: Vec<f64> = (0..set.len())
        .map(|j| cov[(j, j)].max(0.0).sqrt() / norms[j])
        .collect();
    sd.iter().all(|v| v.is_finite()).then_some(sd)
}

/// The paper's five-term fit of the Allan variance.
pub fn fit_terms(curve: &AllanCurve, edf_weighted: bool) -> Result<TermFit, NoiseTermError> {
    let pts: Vec<_> = curve
        .points
        .iter()
        .filter(|p| p.adev.is_finite() && p.adev > 0.0)
        .collect();
    if pts.len() < 3 {
        return Err(NoiseTermError::TooFewPoints(pts.len()));
    }
    let rows = pts.len();
    let mut a = DMatrix::<f64>::zeros(rows, 5);
    let mut b = DVector::<f64>::zeros(rows);
    let mut sigma = DVector::<f64>::zeros(rows);
    let mut w = DVector::<f64>::zeros(rows);
    for (i, p) in pts.iter().enumerate() {
        let var = p.adev * p.adev;
        let edf = p.edf.unwrap_or(p.terms as f64).max(1.0);
        let wi = if edf_weighted { edf / 2.0 } else { 1.0 };
        let sw = wi.sqrt();
        for (j, n) in (-2..=2).enumerate() {
            a[(i, j)] = sw * p.tau.powi(n) / var;
        }
        b[i] = sw;
        sigma[i] = 2.0 / edf;
        w[i] = wi;
    }
    // Exact NNLS by active-set enumeration.
    let mut best: Option<(Vec<f64>, f64, Vec<usize>)> = None;
    for mask in 1u32..32 {
        let set: Vec<usize> = (0..5).filter(|j| mask & (1 << j) != 0).collect();
        if set.len() > rows {
            continue;
        }
        if let Some((c, rss)) = solve_subset(&a, &b, &set)
            && c.iter().all(|v| *v >= 0.0)
            && best.as_ref().is_none_or(|(_, r, _)| rss < *r)
        {
            best = Some((c, rss, set));
        }
    }
    let (c, _, active) = best.unwrap_or((vec![0.0; 5], f64::INFINITY, vec![]));
    let coefficients = [c[0], c[1], c[2], c[3], c[4]];
    // Standard errors: the active set, and for inactive terms the full model.
    let mut coefficient_sd = [None; 5];
    if let Some(sd) = sandwich_sd(&a, &sigma, &w, &active) {
        for (j, &col) in active.iter().enumerate() {
            coefficient_sd[col] = Some(sd[j]);
        }
    }
    let all: Vec<usize> = (0..5).collect();
    let full_sd = if rows >= 5 {
        sandwich_sd(&a, &sigma, &w, &all)
    } else {
        None
    };
    for j in 0..5 {
        if coefficient_sd[j].is_none() {
            coefficient_sd[j] = full_sd.as_ref().map(|s| s[j]);
        }
    }
    // Dominance ranges over the analysed τ.
    let mut ranges: [Option<(f64, f64)>; 5] = [None; 5];
    for p in &pts {
        let contrib: Vec<f64> = (-2..=2)
            .enumerate()
            .map(|(j, n)| coefficients[j] * p.tau.powi(n))
            .collect();
        let (jmax, vmax) =
            contrib.iter().enumerate().fold(
                (0, f64::MIN),
                |acc, (j, v)| if *v > acc.1 { (j, *v) } else { acc },
            );
        if vmax > 0.0 {
            let r = &mut ranges[jmax];
            *r = Some(match *r {
                None => (p.tau, p.tau),
                Some((lo, hi)) => (lo.min(p.tau), hi.max(p.tau)),
            });
        }
    }
    let (tmin, tmax) = (pts[0].tau, pts[rows - 1].tau);
    let terms = Term::ALL
        .iter()
        .map(|&t| {
            let j = idx(t);
            let cj = coefficients[j];
            let sd = coefficient_sd[j];
            let v = t.value_from_coefficient(cj);
            let lo = sd.map(|s| t.value_from_coefficient((cj - s).max(0.0)));
            let hi = sd.map(|s| t.value_from_coefficient(cj + s));
            let mut e = TermEstimate::new(t, Some(v), lo, hi, curve.units);
            e.tau_range_s = ranges[j];
            if cj == 0.0 {
                e.warnings.push(format!(
                    "{} not found in τ = {}…{} s (fit coefficient 0); hi is a 1σ upper bound",
                    t.long_name(),
                    sig(tmin, 3),
                    sig(tmax, 3)
                ));
            } else if ranges[j].is_none() {
                e.warnings.push(format!(
                    "{} dominates at no analysed τ ({}…{} s): its value is set by the curve's tails",
                    t.long_name(),
                    sig(tmin, 3),
                    sig(tmax, 3)
                ));
            }
            if let Some(s) = sd
                && cj > 0.0
                && s > cj
            {
                e.warnings.push(format!(
                    "poorly determined: the coefficient's standard error is {:.0} % of its value",
                    100.0 * s / cj
                ));
            }
            if sd.is_none() {
                e.warnings.push("no interval: too few points for the fit's covariance".into());
            }
            e
        })
        .collect();
    Ok(TermFit {
        coefficients,
        coefficient_sd,
        edf_weighted,
        points_used: rows,
        terms,
    })
}

/// The slope read-off of N, K and B.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SlopeReadoff {
    pub n: TermEstimate,
    pub k: TermEstimate,
    pub b: TermEstimate,
    /// the minimum of the Allan deviation (native rate units) and where it is (s)
    pub sigma_min: Option<f64>,
    pub tau_at_min_s: Option<f64>,
}

fn slope_line(curve: &AllanCurve, term: Term, target: f64) -> TermEstimate {
    let pts: Vec<_> = curve
        .points
        .iter()
        .filter(|p| p.adev.is_finite() && p.adev > 0.0)
        .collect();
    let read = term.read_tau_s();
    if pts.len() < 2 {
        let mut e = TermEstimate::new(term, None, None, None, curve.units);
        e.warnings.push("fewer than 2 points on the curve".into());
        return e;
    }
    let lt: Vec<f64> = pts.iter().map(|p| p.tau.log10()).collect();
    let la: Vec<f64> = pts.iter().map(|p| p.adev.log10()).collect();
    let slopes: Vec<f64> = (0..pts.len() - 1)
        .map(|i| (la[i + 1] - la[i]) / (lt[i + 1] - lt[i]))
        .collect();
    let (i, s) = slopes
        .iter()
        .enumerate()
        .fold((0, f64::NAN), |acc, (i, s)| {
            if acc.1.is_nan() || (s - target).abs() < (acc.1 - target).abs() {
                (i, *s)
            } else {
                acc
            }
        });
    let at = |adev: f64| 10f64.powf(adev.log10() + target * (read.log10() - lt[i]));
    let p = pts[i];
    let mut e = TermEstimate::new(
        term,
        Some(at(p.adev)),
        p.adev_lo.map(at),
        p.adev_hi.map(at),
        curve.units,
    );
    // the slope region: contiguous segments around i within ±0.25 of the target
    let near = |j: usize| (slopes[j] - target).abs() < 0.25;
    let (mut a, mut b) = (i, i);
    while a > 0 && near(a - 1) {
        a -= 1;
    }
    while b + 1 < slopes.len() && near(b + 1) {
        b += 1;
    }
    let (ta, tb) = (pts[a].tau, pts[b + 1].tau);
    e.tau_range_s = Some((ta, tb));
    let sign = if target < 0.0 { "−" } else { "+" };
    if (s - target).abs() > 0.1 {
        e.warnings.push(format!(
            "no clear {sign}1/2 slope on the curve: the closest is {s:.2} at τ = {} s",
            sig(p.tau, 3)
        ));
    }
    if !(ta..=tb).contains(&read) {
        e.warnings.push(format!(
            "read at τ = {read} s, outside the {sign}1/2 region ({}…{} s): extrapolated along the line",
            sig(ta, 3),
            sig(tb, 3)
        ));
    }
    e
}

/// The slope read-off of IEEE Std 952 (N at τ = 1 s, K at τ = 3 s, B from the minimum).
pub fn read_slopes(curve: &AllanCurve) -> SlopeReadoff {
    let n = slope_line(curve, Term::N, -0.5);
    let k = slope_line(curve, Term::K, 0.5);
    let pts: Vec<_> = curve
        .points
        .iter()
        .filter(|p| p.adev.is_finite() && p.adev > 0.0)
        .collect();
    let min = pts
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.adev.total_cmp(&b.1.adev));
    let b = match min {
        Some((i, p)) => {
            let f = 1.0 / BIAS_INSTABILITY_FACTOR;
            let mut e = TermEstimate::new(
                Term::B,
                Some(p.adev * f),
                p.adev_lo.map(|v| v * f),
                p.adev_hi.map(|v| v * f),
                curve.units,
            );
            e.read_tau_s = p.tau;
            e.tau_range_s = Some((p.tau, p.tau));
            if i == 0 || i + 1 == pts.len() {
                e.warnings.push(format!(
                    "the minimum lies at the end of the τ range (τ = {} s): the flat region may lie beyond it, so B is an upper bound",
                    sig(p.tau, 3)
                ));
            }
            e
        }
        None => {
            let mut e = TermEstimate::new(Term::B, None, None, None, curve.units);
            e.warnings.push("no points on the curve".into());
            e
        }
    };
    SlopeReadoff {
        n,
        k,
        sigma_min: min.map(|(_, p)| p.adev),
        tau_at_min_s: min.map(|(_, p)| p.tau),
        b,
    }
}
