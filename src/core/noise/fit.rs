//! The five noise terms Q, N, B, K, R from an Allan deviation curve, two ways.
//!
//! ## The paper's least-squares fit (eq. 3–5, table 1)
//! σ²(τ) = Σ_{n=−2..2} C_n τⁿ (the paper writes C_n as B_n²), with C_n ≥ 0, minimising the squared
//! *relative* residuals Σ w_i ((Σ_n C_n τ_iⁿ − σ̂²_i)/σ̂²_i)² — relative, because the curve spans
//! decades and an absolute fit would see only its largest values.
//!
//! Departures from the paper's plain least squares, each measured on simulated logs with
//! known truth (README, "The method"):
//! * **weights** w_i = EDF_i/2, the inverse variance of the relative residual (chi-square: Var σ̂²/σ²
//!   = 2/EDF), by default; `FitWeights::Uniform` (w_i = 1) is the paper's. Uniform weights let the
//!   long-τ points, which rest on a handful of clusters, pull as hard as the short-τ ones, which
//!   rest on millions: on a simulated N + K log the uniform fit's N scatters 5× more.
//! * **iterative reweighting:** dividing by the noisy σ̂²_i itself biases every coefficient low
//!   (a low point gets a large weight); after the first pass the residuals are divided by the
//!   previous pass's model instead (IRLS, 4 passes).
//! * **model error:** where the five-term model does not hold (a sensor's internal filter shapes
//!   the short-τ curve; a warm-up drift the long-τ end), points with 10⁵ degrees of freedom would
//!   dictate the whole fit. A relative model-error variance δ² is added to each point's 2/EDF,
//!   chosen so that the reduced chi-square is 1 (random-effects weighting, as in meta-analysis);
//!   δ² = 0 where the model holds, and the weights tend to uniform as δ² grows. On the ADIS16405
//!   log, plain EDF weights gave B = 0.026 deg/s against σ_min/0.664 = 0.0078; with δ², 0.0095.
//!
//! * **term selection:** of the active sets, the one with the least chi-square + 2 per term
//!   (Akaike's criterion, times the grid's points per octave: `FitProblem::selection_penalty`),
//!   so that a term absent from the data takes no share of the others (on N + K logs R and B
//!   had taken a quarter of K²). Uniform weights fit every term, as the paper does.
//!
//! With five unknowns the non-negative least squares is solved exactly by trying every active set
//! (31 small SVD solves). Table 1 then gives Q = √(C₋₂/3), N = √C₋₁, B = √C₀/0.6643,
//! K = √(3C₁), R = √(2C₂).
//!
//! The same fit takes any curve whose terms add in variance ([`fit_points`]): each point brings
//! its own basis, so the Allan family's members (MDEV, HDEV, OHDEV, the total and Thêo
//! estimators, [`crate::core::noise::family::family_terms`]) are fitted exactly as the Allan
//! curve is.
//!
//! Interval: the 1σ standard error of each C_n by the delete-a-group jackknife over
//! [`crate::core::allan::JACKKNIFE_GROUPS`] contiguous groups of Allan terms (each replicate refitted), mapped
//! through the square root. Unlike a covariance that treats the τ points as independent, it sees
//! that neighbouring overlapping estimates share data. Measured coverage of the nominal 68 % on
//! 30 seeds per case: 57–70 % for each term alone, 50–53 % for N and K together — slightly short, since a
//! group's data also reaches into the long-τ terms of its neighbours. Where replicates cannot be
//! formed, the sandwich covariance (AᵀWA)⁻¹AᵀWΣWA(AᵀWA)⁻¹ with Σ = diag(2/EDF_i) is used.
//!
//! ## The slope read-off (IEEE Std 952-1997 annex C; MATLAB Navigation Toolbox `allanvar` example)
//! On the log-log curve, the segment whose slope is closest to −1/2 gives the line
//! log σ = −½ log τ + b through its first point; N is that line at τ = 1 s. K likewise from the
//! +1/2 segment, read at τ = 3 s. B = min σ / 0.6643. Each interval is the same construction through
//! the chi-square interval of the point used.

use crate::core::allan::AllanCurve;
use crate::core::units::{BIAS_INSTABILITY_FACTOR, Sensor, Term, Unit, sig};
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// A value in some unit.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, schemars::JsonSchema)]
pub struct Converted {
    pub value: Option<f64>,
    pub unit: String,
}

/// One noise term as reported: native value with its interval and conversions.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, schemars::JsonSchema)]
pub struct TermEstimate {
    pub term: Term,
    /// value in native units (None where it cannot be computed; see warnings)
    pub value: Option<f64>,
    pub lo: Option<f64>,
    pub hi: Option<f64>,
    pub unit: String,
    /// the paper's units (gyros only; absent for accelerometer axes)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub paper: Option<Converted>,
    /// the customary accelerometer units (absent for gyros; see [`Term::customary`])
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub customary: Vec<Converted>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kalibr: Option<Converted>,
    /// τ (s) at which the term's line reads the value (see [`Term::read_tau_s`])
    pub read_tau_s: f64,
    /// τ range (s) of the analysed curve where this term dominates (fit), or the slope region
    /// used (read-off)
    pub tau_range_s: Option<(f64, f64)>,
    pub warnings: Vec<Caveat>,
}

/// What limits an estimate: its kind, which a datasheet check reads, and the sentence the
/// report prints. JSON has the sentence alone (schema 2), so a report read back holds notes;
/// two caveats are equal when their sentences are (each sentence is made at one place, of one
/// kind).
#[derive(Debug, Clone)]
pub struct Caveat {
    pub kind: CaveatKind,
    pub text: String,
}

impl PartialEq for Caveat {
    fn eq(&self, other: &Self) -> bool {
        self.text == other.text
    }
}

/// The kinds of [`Caveat`]. All but `Note` mean the curve does not resolve the term where it
/// is read: a check cannot pass or fail on it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CaveatKind {
    /// the fit set the term's coefficient to 0 in the analysed τ range
    NotFound,
    /// no τ region has the term's slope
    NoSlope,
    /// read along the term's line outside its slope region
    Extrapolated,
    /// the minimum (B) lies at an end of the τ range, so the value is a bound
    RangeEnd,
    /// anything else: the value stands
    Note,
}

impl CaveatKind {
    /// Whether the estimate cannot be judged against a limit.
    pub fn unresolves(self) -> bool {
        self != CaveatKind::Note
    }
}

impl Caveat {
    pub fn new(kind: CaveatKind, text: impl Into<String>) -> Self {
        Caveat {
            kind,
            text: text.into(),
        }
    }
}

/// A note (the value stands).
impl From<String> for Caveat {
    fn from(text: String) -> Self {
        Caveat::new(CaveatKind::Note, text)
    }
}

impl From<&str> for Caveat {
    fn from(text: &str) -> Self {
        Caveat::new(CaveatKind::Note, text)
    }
}

impl std::fmt::Display for Caveat {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.text)
    }
}

impl std::ops::Deref for Caveat {
    type Target = str;
    fn deref(&self) -> &str {
        &self.text
    }
}

impl Serialize for Caveat {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.text)
    }
}

/// Read back as a note: the kind is the analysis's, not written.
impl<'de> Deserialize<'de> for Caveat {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        String::deserialize(d).map(Caveat::from)
    }
}

impl schemars::JsonSchema for Caveat {
    fn inline_schema() -> bool {
        true
    }
    fn schema_name() -> std::borrow::Cow<'static, str> {
        String::schema_name()
    }
    fn json_schema(g: &mut schemars::SchemaGenerator) -> schemars::Schema {
        String::json_schema(g)
    }
}

impl TermEstimate {
    pub(crate) fn new(
        term: Term,
        value: Option<f64>,
        lo: Option<f64>,
        hi: Option<f64>,
        u: Unit,
    ) -> Self {
        let fin = |v: Option<f64>| v.filter(|x| x.is_finite());
        let (value, lo, hi) = (fin(value), fin(lo), fin(hi));
        TermEstimate {
            term,
            value,
            lo,
            hi,
            unit: u.term_unit(term),
            paper: (u.sensor() == Sensor::Gyro).then(|| Converted {
                value: value.map(|v| term.to_paper(v, u)),
                unit: term.paper_unit().into(),
            }),
            customary: term
                .customary(1.0, u)
                .into_iter()
                .map(|(f, unit)| Converted {
                    value: value.map(|v| v * f),
                    unit: unit.into(),
                })
                .collect(),
            kalibr: term.kalibr_for(u.sensor()).map(|(_, unit)| Converted {
                value: value.and_then(|v| term.to_kalibr(v, u)),
                unit: unit.into(),
            }),
            read_tau_s: term.read_tau_s(),
            tau_range_s: None,
            warnings: Vec::new(),
        }
    }

    /// A term known exactly (a simulator's truth): lo = hi = value.
    pub fn exact(term: Term, value: f64, u: Unit) -> Self {
        TermEstimate::new(term, Some(value), Some(value), Some(value), u)
    }

    /// The value in the sensor's customary system: the paper's units for a gyro, the first
    /// customary accelerometer unit otherwise.
    pub fn alt(&self) -> Option<&Converted> {
        self.paper.as_ref().or(self.customary.first())
    }

    /// The term's Allan-deviation line at τ (native units), for plotting.
    pub fn line(&self, tau_s: f64) -> Option<f64> {
        self.value.map(|v| self.term.adev_line(v, tau_s))
    }
}

/// Noise-term estimates indexed by [`Term`], in slope order (Q N B K R): the five of a fit, or
/// the N, B, K of a slope read-off. Serialised as an object keyed by the term's name
/// (`{"N": {...}, "B": {...}}`), the JSON interface since the first release.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TermSet(Vec<TermEstimate>);

impl TermSet {
    /// A set from estimates of distinct terms (sorted into slope order; a later duplicate wins).
    pub fn new(terms: impl IntoIterator<Item = TermEstimate>) -> Self {
        let mut v: Vec<TermEstimate> = Vec::new();
        for e in terms {
            v.retain(|o| o.term != e.term);
            v.push(e);
        }
        v.sort_by_key(|e| e.term);
        TermSet(v)
    }
    pub fn get(&self, t: Term) -> Option<&TermEstimate> {
        self.0.iter().find(|e| e.term == t)
    }
    /// The estimates in slope order.
    pub fn iter(&self) -> std::slice::Iter<'_, TermEstimate> {
        self.0.iter()
    }
    pub fn iter_mut(&mut self) -> std::slice::IterMut<'_, TermEstimate> {
        self.0.iter_mut()
    }
    pub fn len(&self) -> usize {
        self.0.len()
    }
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

impl std::ops::Index<Term> for TermSet {
    type Output = TermEstimate;
    /// The estimate of `t`. A fit holds all five terms and a slope read-off holds N, B and K by
    /// construction; asking a set for a term it does not hold is a programming error.
    fn index(&self, t: Term) -> &TermEstimate {
        match self.get(t) {
            Some(e) => e,
            None => panic!("term {} is not in this set", t.name()),
        }
    }
}

impl<'a> IntoIterator for &'a TermSet {
    type Item = &'a TermEstimate;
    type IntoIter = std::slice::Iter<'a, TermEstimate>;
    fn into_iter(self) -> Self::IntoIter {
        self.0.iter()
    }
}

impl Serialize for TermSet {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(Some(self.0.len()))?;
        for e in &self.0 {
            m.serialize_entry(e.term.name(), e)?;
        }
        m.end()
    }
}

impl schemars::JsonSchema for TermSet {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "TermSet".into()
    }

    fn json_schema(g: &mut schemars::SchemaGenerator) -> schemars::Schema {
        let e = g.subschema_for::<TermEstimate>();
        schemars::json_schema!({
            "type": "object",
            "description": "noise terms keyed by the term's name (Q, N, B, K, R); an unresolved term has value null and its reason in warnings",
            "properties": {
                "Q": e.clone(),
                "N": e.clone(),
                "B": e.clone(),
                "K": e.clone(),
                "R": e
            },
            "additionalProperties": false
        })
    }
}

impl<'de> Deserialize<'de> for TermSet {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let m = std::collections::BTreeMap::<Term, TermEstimate>::deserialize(d)?;
        Ok(TermSet::new(m.into_values()))
    }
}

/// A list of noise-term estimates in JSON as [`TermSet`] has it: an object keyed by the term's
/// name (schema 2; the array of schema 1 is still read).
pub mod term_map {
    use super::{TermEstimate, TermSet};
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(
        v: &Option<Vec<TermEstimate>>,
        s: S,
    ) -> Result<S::Ok, S::Error> {
        match v {
            Some(v) => TermSet::new(v.iter().cloned()).serialize(s),
            None => s.serialize_none(),
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(
        d: D,
    ) -> Result<Option<Vec<TermEstimate>>, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Either {
            Map(TermSet),
            List(Vec<TermEstimate>),
        }
        Ok(Option::<Either>::deserialize(d)?.map(|e| match e {
            Either::Map(m) => m.iter().cloned().collect(),
            Either::List(l) => l,
        }))
    }
}

/// Weights of the five-term fit's relative residuals.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum FitWeights {
    /// w_i = EDF_i / 2, the inverse variance of the relative residual (default)
    #[default]
    Edf,
    /// w_i = 1: the paper's plain least squares
    Uniform,
}

impl std::fmt::Display for FitWeights {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            FitWeights::Edf => "edf",
            FitWeights::Uniform => "uniform",
        })
    }
}

impl std::str::FromStr for FitWeights {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "edf" => Ok(FitWeights::Edf),
            "uniform" | "paper" => Ok(FitWeights::Uniform),
            o => Err(format!(
                "unknown fit weights '{o}': expected edf or uniform"
            )),
        }
    }
}

/// The five-term least-squares fit.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
pub struct TermFit {
    /// C_{−2..2} in native units² · s^n
    pub coefficients: [f64; 5],
    /// 1σ standard errors of the coefficients
    pub coefficient_sd: [Option<f64>; 5],
    pub weights: FitWeights,
    /// the model-error variance δ² (relative) added to each point's 2/EDF; 0 where the model holds
    pub model_error_variance: f64,
    /// how the intervals were obtained
    pub interval_method: IntervalMethod,
    pub points_used: usize,
    pub terms: TermSet,
}

/// How the five-term fit's intervals were obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum IntervalMethod {
    /// leave-one-group-out jackknife over the Allan sums' groups
    Jackknife,
    /// the weighted least-squares sandwich covariance
    Sandwich,
}

impl TermFit {
    /// The fitted model's Allan deviation at τ: √(Σ C_n τⁿ).
    pub fn model_adev(&self, tau_s: f64) -> f64 {
        model_at(&self.coefficients, tau_s).sqrt()
    }

    pub fn get(&self, t: Term) -> &TermEstimate {
        &self.terms[t]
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

/// Passes of iteratively reweighted least squares in [`fit_terms`].
const IRLS_PASSES: usize = 4;

/// Exact non-negative least squares for the five columns: every active set is tried, and the
/// one with the least RSS + `penalty` × its size is kept (0: the plain NNLS; 2 on chi-square
/// scaled rows: Akaike's criterion, [`FitProblem::selection_penalty`]).
fn nnls5(a: &DMatrix<f64>, b: &DVector<f64>, penalty: f64) -> (Vec<f64>, Vec<usize>) {
    let mut best: Option<(Vec<f64>, f64, Vec<usize>)> = None;
    for mask in 1u32..32 {
        let set: Vec<usize> = (0..5).filter(|j| mask & (1 << j) != 0).collect();
        if set.len() > a.nrows() {
            continue;
        }
        if let Some((c, rss)) = solve_subset(a, b, &set)
            && c.iter().all(|v| *v >= 0.0)
        {
            let score = rss + penalty * set.len() as f64;
            if best.as_ref().is_none_or(|(_, r, _)| score < *r) {
                best = Some((c, score, set));
            }
        }
    }
    best.map(|(c, _, s)| (c, s))
        .unwrap_or((vec![0.0; 5], vec![]))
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

/// The five-term model's Allan variance Σ C_n τⁿ at τ (C_{−2..2} in native units² · sⁿ).
pub fn model_at(c: &[f64], tau: f64) -> f64 {
    c.iter().zip(-2..=2).map(|(c, n)| c * tau.powi(n)).sum()
}

/// One weighted least-squares system of the fit: the design `a`, the right-hand side `b`, each
/// row's residual variance `sigma` and weight `w`.
struct Design {
    a: DMatrix<f64>,
    b: DVector<f64>,
    sigma: DVector<f64>,
    w: DVector<f64>,
}

/// One IRLS solution: the coefficients, the active set and the last pass's system.
struct Solution {
    c: Vec<f64>,
    active: Vec<usize>,
    design: Design,
}

/// One point of a curve as the five-term fit sees it: τ, the deviation, its EDF, the variance of
/// a unit coefficient of each term at this τ (`basis[j]` for C_{j−2}: τⁿ on the Allan curve, the
/// estimator's own relation on a family member's), and the deviation with each jackknife group
/// left out (empty where there are none).
#[derive(Debug, Clone)]
pub struct FitPoint<'a> {
    pub tau: f64,
    pub dev: f64,
    pub edf: f64,
    pub basis: [f64; 5],
    pub jackknife: &'a [Option<f64>],
}

impl FitPoint<'_> {
    /// The model's variance Σ_j c_j basis_j at this point.
    fn model(&self, c: &[f64]) -> f64 {
        c.iter().zip(&self.basis).map(|(c, b)| c * b).sum()
    }
}

/// The usable points of a curve and the fit's weighting: the five-term fit as named steps
/// ([`FitProblem::weight`], [`FitProblem::irls`], [`FitProblem::model_error_variance`],
/// [`FitProblem::standard_errors`], [`FitProblem::dominance_ranges`], [`term_estimates`]).
struct FitProblem<'a> {
    pts: Vec<FitPoint<'a>>,
    /// the terms the curve sees (a column of non-zero basis)
    present: Vec<usize>,
    edf_weighted: bool,
}

impl<'a> FitProblem<'a> {
    fn new(curve: &'a AllanCurve, weights: FitWeights) -> Result<Self, NoiseTermError> {
        // the unusable points are left out by `of_points`
        let pts = curve
            .points
            .iter()
            .map(|p| FitPoint {
                tau: p.tau,
                dev: p.adev,
                edf: p.edf.unwrap_or(p.terms as f64).max(1.0),
                basis: [-2, -1, 0, 1, 2].map(|n| p.tau.powi(n)),
                jackknife: &p.jackknife,
            })
            .collect();
        Self::of_points(pts, weights)
    }

    fn of_points(pts: Vec<FitPoint<'a>>, weights: FitWeights) -> Result<Self, NoiseTermError> {
        let pts: Vec<FitPoint<'a>> = pts
            .into_iter()
            .filter(|p| {
                p.dev.is_finite()
                    && p.dev > 0.0
                    && p.edf > 0.0
                    && p.basis.iter().all(|b| b.is_finite())
            })
            .collect();
        if pts.len() < 3 {
            return Err(NoiseTermError::TooFewPoints(pts.len()));
        }
        let present = (0..5)
            .filter(|&j| pts.iter().any(|p| p.basis[j] != 0.0))
            .collect();
        Ok(FitProblem {
            pts,
            present,
            edf_weighted: weights == FitWeights::Edf,
        })
    }

    fn rows(&self) -> usize {
        self.pts.len()
    }

    /// Step 1, the weights: w_i = 1/(2/EDF_i + δ²) with EDF weighting, else 1 (the paper's).
    fn weight(&self, i: usize, delta2: f64) -> f64 {
        if self.edf_weighted {
            1.0 / (2.0 / self.pts[i].edf + delta2)
        } else {
            1.0
        }
    }

    /// The penalty per fitted term of the term selection: Akaike's 2 on the chi-square scaled
    /// residuals of EDF weighting, times the points per octave of τ (neighbouring τ of a dense
    /// grid share their data, so its chi-square counts each octave's evidence that many times;
    /// the octave grid's is 1). Without it a term the data do not hold still takes a share of
    /// the curve wherever it lowers the residuals: on 200 simulated 2 h logs of N + K, the plain
    /// non-negative fit kept R on 56 % and B on 62 % of them and K² came out 23 % low on average
    /// (12 % low in the median K); with the penalty, R on 13 %, B on 22 %, K² 13 % low. Uniform
    /// weights (the paper's) fit every term, as the paper does.
    fn selection_penalty(&self) -> f64 {
        if !self.edf_weighted {
            return 0.0;
        }
        let (lo, hi) = self.tau_span();
        let octaves = (hi / lo).log2();
        let per_octave = if octaves > 0.0 {
            (self.rows().saturating_sub(1) as f64 / octaves).max(1.0)
        } else {
            1.0
        };
        2.0 * per_octave
    }

    /// Row i: √w_i (Σ_n C_n τ_iⁿ − σ̂²_i) / d_i with d_i the reference variance.
    fn design(&self, adev: &dyn Fn(usize) -> f64, denom: &[f64], delta2: f64) -> Design {
        let rows = self.rows();
        let mut d = Design {
            a: DMatrix::<f64>::zeros(rows, 5),
            b: DVector::<f64>::zeros(rows),
            sigma: DVector::<f64>::zeros(rows),
            w: DVector::<f64>::zeros(rows),
        };
        for (i, p) in self.pts.iter().enumerate() {
            let var = adev(i).powi(2);
            let wi = self.weight(i, delta2);
            let sw = wi.sqrt();
            for (j, b) in p.basis.iter().enumerate() {
                d.a[(i, j)] = sw * b / denom[i];
            }
            d.b[i] = sw * var / denom[i];
            d.sigma[i] = (2.0 / p.edf + delta2) * (var / denom[i]).powi(2);
            d.w[i] = wi;
        }
        d
    }

    /// Step 2, iteratively reweighted least squares: the reference variance d_i is σ̂²_i on the
    /// first pass, then the previous pass's model, which removes the downward bias of dividing by
    /// the noisy σ̂²_i itself. `adev` gives the deviations fitted (the curve's, or a jackknife
    /// replicate's).
    fn irls(&self, adev: &dyn Fn(usize) -> f64, delta2: f64) -> Option<Solution> {
        let mut denom: Vec<f64> = (0..self.rows()).map(|i| adev(i).powi(2)).collect();
        let mut out = None;
        for _ in 0..IRLS_PASSES {
            let design = self.design(adev, &denom, delta2);
            let (c, active) = nnls5(&design.a, &design.b, self.selection_penalty());
            let next: Vec<f64> = self.pts.iter().map(|p| p.model(&c)).collect();
            if next.iter().all(|v| v.is_finite() && *v > 0.0) {
                denom = next;
            }
            out = Some(Solution { c, active, design });
        }
        out
    }

    /// The reduced chi-square of the relative residuals with model-error variance δ².
    fn chi2(&self, c: &[f64], active: usize, delta2: f64) -> f64 {
        let dof = self.rows().saturating_sub(active).max(1) as f64;
        self.pts
            .iter()
            .map(|p| {
                let m = p.model(c);
                let r = if m > 0.0 {
                    (m - p.dev * p.dev) / m
                } else {
                    1.0
                };
                r * r / (2.0 / p.edf + delta2)
            })
            .sum::<f64>()
            / dof
    }

    /// Step 3, the model-error variance δ²: where the five-term model does not hold (a real
    /// sensor's internal filter, a temperature drift), the relative residuals exceed their
    /// chi-square scatter 2/EDF; δ² is the value that brings the reduced chi-square to 1, found
    /// by bisection in log δ² (random-effects weighting). Where the model holds, δ² = 0.
    fn model_error_variance(&self) -> f64 {
        let mut delta2 = 0.0;
        if !(self.edf_weighted && self.rows() > 5) {
            return delta2;
        }
        for _ in 0..3 {
            let Some(s) = self.irls(&|i| self.pts[i].dev, delta2) else {
                break;
            };
            let active = s.active.len();
            if self.chi2(&s.c, active, delta2) <= 1.0 {
                break;
            }
            let (mut lo, mut hi) = (-20.0f64, 0.0f64); // log10 δ²
            if self.chi2(&s.c, active, 10f64.powf(hi)) > 1.0 {
                delta2 = 1.0;
                continue;
            }
            for _ in 0..50 {
                let mid = 0.5 * (lo + hi);
                if self.chi2(&s.c, active, 10f64.powf(mid)) > 1.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            delta2 = 10f64.powf(hi);
        }
        delta2
    }

    /// Step 4, the coefficients' standard errors: the delete-a-group jackknife where every
    /// replicate exists (it sees the correlation between τ that the sandwich ignores), else the
    /// sandwich; a term fitted at zero gets the larger of its own and the all-terms sandwich's.
    fn standard_errors(&self, fit: &Solution, delta2: f64) -> ([Option<f64>; 5], IntervalMethod) {
        let groups = self
            .pts
            .iter()
            .map(|p| p.jackknife.len())
            .min()
            .unwrap_or(0);
        let mut replicates: Vec<Vec<f64>> = Vec::new();
        for g in 0..groups {
            let ok = self
                .pts
                .iter()
                .all(|p| p.jackknife[g].is_some_and(|v| v.is_finite() && v > 0.0));
            if !ok {
                replicates.clear();
                break;
            }
            if let Some(s) = self.irls(&|i| self.pts[i].jackknife[g].unwrap_or(f64::NAN), delta2) {
                replicates.push(s.c);
            }
        }
        let Design { a, sigma, w, .. } = &fit.design;
        // The sandwich over all five terms gives an upper bound for terms fitted at zero, whose
        // jackknife replicates are often all zero too.
        let full_sd = if self.rows() >= self.present.len() {
            sandwich_sd(a, sigma, w, &self.present).map(|s| {
                let mut full = [f64::NAN; 5];
                for (&j, v) in self.present.iter().zip(s) {
                    full[j] = v;
                }
                full
            })
        } else {
            None
        };
        let mut sd = [None; 5];
        let jackknife = replicates.len() >= 2;
        if jackknife {
            let gf = replicates.len() as f64;
            for (j, s) in sd.iter_mut().enumerate() {
                let mean = replicates.iter().map(|r| r[j]).sum::<f64>() / gf;
                let ss: f64 = replicates.iter().map(|r| (r[j] - mean).powi(2)).sum();
                *s = Some(((gf - 1.0) / gf * ss).sqrt());
            }
        } else if let Some(s) = sandwich_sd(a, sigma, w, &fit.active) {
            for (j, &col) in fit.active.iter().enumerate() {
                sd[col] = Some(s[j]);
            }
        }
        for &j in &self.present {
            if fit.c[j] == 0.0 || sd[j].is_none() {
                let f = full_sd.as_ref().map(|s| s[j]);
                sd[j] = match (sd[j], f) {
                    (Some(a), Some(b)) => Some(a.max(b)),
                    (a, b) => a.or(b),
                };
            }
        }
        // an overflowing standard error (values near 1e150) is no interval at all
        for s in sd.iter_mut() {
            if s.is_some_and(|v| !v.is_finite()) {
                *s = None;
            }
        }
        let method = if jackknife {
            IntervalMethod::Jackknife
        } else {
            IntervalMethod::Sandwich
        };
        (sd, method)
    }

    /// Step 5, where each term dominates: the τ range over which its C_n τⁿ is the largest.
    fn dominance_ranges(&self, coefficients: &[f64; 5]) -> [Option<(f64, f64)>; 5] {
        let mut ranges: [Option<(f64, f64)>; 5] = [None; 5];
        for p in &self.pts {
            let contrib: Vec<f64> = coefficients
                .iter()
                .zip(&p.basis)
                .map(|(c, b)| c * b)
                .collect();
            let (jmax, vmax) = contrib
                .iter()
                .enumerate()
                .fold(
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
        ranges
    }

    fn tau_span(&self) -> (f64, f64) {
        (self.pts[0].tau, self.pts[self.rows() - 1].tau)
    }
}

/// Step 6, the term estimates: each coefficient through table 1 with its interval and the
/// warnings a reader needs (not found, dominant nowhere, poorly determined, no interval).
fn term_estimates(
    coefficients: &[f64; 5],
    sd: &[Option<f64>; 5],
    ranges: &[Option<(f64, f64)>; 5],
    (tmin, tmax): (f64, f64),
    units: Unit,
) -> TermSet {
    let terms = Term::ALL.iter().map(|&t| {
        let j = idx(t);
        let cj = coefficients[j];
        let sd = sd[j];
        let v = t.value_from_coefficient(cj);
        let lo = sd.map(|s| t.value_from_coefficient((cj - s).max(0.0)));
        let hi = sd.map(|s| t.value_from_coefficient(cj + s));
        let mut e = TermEstimate::new(t, Some(v), lo, hi, units);
        e.tau_range_s = ranges[j];
        let name = t.long_name_for(units.sensor());
        if cj == 0.0 {
            e.warnings.push(Caveat::new(
                CaveatKind::NotFound,
                format!(
                    "{name} not found in τ = {}…{} s (fit coefficient 0); hi is a 1σ upper bound",
                    sig(tmin, 3),
                    sig(tmax, 3)
                ),
            ));
        } else if ranges[j].is_none() {
            e.warnings.push(Caveat::from(format!(
                "{name} dominates at no analysed τ ({}…{} s): its value is set by the curve's tails",
                sig(tmin, 3),
                sig(tmax, 3)
            )));
        }
        if let Some(s) = sd
            && cj > 0.0
            && s > cj
        {
            e.warnings.push(Caveat::from(format!(
                "poorly determined: the coefficient's standard error is {:.0} % of its value",
                100.0 * s / cj
            )));
        }
        if sd.is_none() {
            e.warnings.push("no interval: too few points for the fit's covariance".into());
        }
        e
    });
    TermSet::new(terms.collect::<Vec<_>>())
}

/// The paper's five-term fit of the Allan variance, in the steps of [`FitProblem`]: usable
/// points, weights, the model-error variance, IRLS, standard errors, dominance, term estimates.
pub fn fit_terms(curve: &AllanCurve, weights: FitWeights) -> Result<TermFit, NoiseTermError> {
    solve(FitProblem::new(curve, weights)?, weights, curve.units)
}

/// The same five-term fit on any curve whose terms add in variance: each point carries its own
/// basis (the variance of a unit coefficient C_n of each term at its τ; a zero column is a term
/// the curve does not see), so a family member's curve (MDEV, HDEV, the total and Thêo
/// estimators) is fitted with the Allan fit's weights, model error and IRLS. The coefficients are
/// the Allan curve's C_n, so table 1 maps them to Q, N, B, K and R; a term the curve does not see
/// is reported 0 with a "not found" warning, which the caller replaces.
pub fn fit_points(
    points: Vec<FitPoint<'_>>,
    weights: FitWeights,
    units: Unit,
) -> Result<TermFit, NoiseTermError> {
    solve(FitProblem::of_points(points, weights)?, weights, units)
}

fn solve(
    problem: FitProblem<'_>,
    weights: FitWeights,
    units: Unit,
) -> Result<TermFit, NoiseTermError> {
    let delta2 = problem.model_error_variance();
    let Some(fit) = problem.irls(&|i| problem.pts[i].dev, delta2) else {
        return Err(NoiseTermError::TooFewPoints(problem.rows()));
    };
    let c = &fit.c;
    let coefficients = [c[0], c[1], c[2], c[3], c[4]];
    let (coefficient_sd, interval_method) = problem.standard_errors(&fit, delta2);
    let ranges = problem.dominance_ranges(&coefficients);
    let terms = term_estimates(
        &coefficients,
        &coefficient_sd,
        &ranges,
        problem.tau_span(),
        units,
    );
    Ok(TermFit {
        coefficients,
        coefficient_sd,
        weights,
        model_error_variance: delta2,
        interval_method,
        points_used: problem.rows(),
        terms,
    })
}

/// The slope read-off of N, K and B.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SlopeReadoff {
    /// N, B and K
    #[serde(flatten)]
    pub terms: TermSet,
    /// the minimum of the Allan deviation (native rate units) and where it is (s)
    pub sigma_min: Option<f64>,
    pub tau_at_min_s: Option<f64>,
    /// stretches with a term's slope on the side of the minimum where that term is not read
    /// (a +1/2 stretch at short τ, a −1/2 run at long τ): reported, never used for a term
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub elsewhere: Vec<StraySlope>,
}

/// A stretch of a deviation curve with a term's slope where the term is not read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct StraySlope {
    /// the term whose slope it has (N: −1/2, K: +1/2)
    pub term: Term,
    /// the stretch's mean slope
    pub slope: f64,
    pub tau_range_s: (f64, f64),
    /// what it may be
    pub text: String,
}

/// A point of a deviation curve as the slope read-off sees it: τ (s), the deviation and its
/// 68 % interval.
#[derive(Debug, Clone, Copy)]
pub struct CurvePoint {
    pub tau: f64,
    pub value: f64,
    pub lo: Option<f64>,
    pub hi: Option<f64>,
}

/// Where a deviation's lines read each term off (IEEE Std 952's read-off, carried over to the
/// other members of the Allan family): with σ²(τ) = g·T²·τ^p for a term T, the ±1/2 line equals
/// T at τ = g^(−1/p), and a flat floor √g·B gives B = σ_min/√g.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReadOff {
    /// τ (s) where the −1/2 line equals N
    pub n_tau_s: f64,
    /// τ (s) where the +1/2 line equals K
    pub k_tau_s: f64,
    /// σ_min / B on the flicker floor
    pub b_factor: f64,
}

/// The Allan variance's read-off: N at τ = 1 s, K at τ = 3 s, B = σ_min/0.664.
pub const ALLAN_READ_OFF: ReadOff = ReadOff {
    n_tau_s: 1.0,
    k_tau_s: 3.0,
    b_factor: BIAS_INSTABILITY_FACTOR,
};

/// How far (in slope) a segment may be from a term's ±1/2 and still belong to its region.
pub const SLOPE_REGION_TOLERANCE: f64 = 0.25;
/// Within this distance of ±1/2 the slope is clear; between it and the region tolerance the
/// value is given with a caveat that leaves a datasheet check unresolved.
const CLEAR_SLOPE: f64 = 0.1;

/// N's or K's read-off by region (IEEE Std 952): N on a −1/2 region on the short-τ side of the
/// minimum, K on a +1/2 region on its long-τ side. `min` is the index of the curve's lowest
/// point; segment j joins points j and j+1. The value is the term's line through the left end
/// of the segment nearest the slope on its side, read at `read`; with no segment there within
/// [`SLOPE_REGION_TOLERANCE`], the term is unresolved and its upper bound is the lowest of the
/// lines through every point's upper limit (each term's line lies below the curve).
fn slope_line(
    pts: &[CurvePoint],
    min: usize,
    units: Unit,
    term: Term,
    read: f64,
) -> (TermEstimate, Vec<StraySlope>) {
    let target = if term == Term::N { -0.5 } else { 0.5 };
    let side = if term == Term::N { "left" } else { "right" };
    let line = |v: f64, tau: f64| 10f64.powf(v.log10() + target * (read.log10() - tau.log10()));
    if pts.len() < 2 {
        let mut e = TermEstimate::new(term, None, None, None, units);
        e.warnings.push("fewer than 2 points on the curve".into());
        return (e, vec![]);
    }
    let bound = pts
        .iter()
        .map(|p| line(p.hi.unwrap_or(p.value), p.tau))
        .fold(None, |b: Option<f64>, v| Some(b.map_or(v, |b| b.min(v))));
    let slopes: Vec<f64> = pts
        .windows(2)
        .map(|w| (w[1].value / w[0].value).log10() / (w[1].tau / w[0].tau).log10())
        .collect();
    let on_side = |j: usize| if term == Term::N { j < min } else { j >= min };
    let near = |j: usize| (slopes[j] - target).abs() < SLOPE_REGION_TOLERANCE;
    // the maximal runs of segments near the slope, and the side each lies on
    let mut runs: Vec<(usize, usize)> = vec![];
    for j in 0..slopes.len() {
        if near(j) {
            match runs.last_mut() {
                Some((_, b)) if *b + 1 == j && on_side(j) == on_side(*b) => *b = j,
                _ => runs.push((j, j)),
            }
        }
    }
    let mut stray = vec![];
    for &(a, b) in runs.iter().filter(|(a, _)| !on_side(*a)) {
        // a single −1/2 segment in the scattered long-τ tail is not a region
        if term == Term::N && b == a {
            continue;
        }
        let (ta, tb) = (pts[a].tau, pts[b + 1].tau);
        let slope = (pts[b + 1].value / pts[a].value).log10() / (tb / ta).log10();
        let what = if term == Term::K {
            "on the short-τ side of the minimum: a sensor's internal filter, aliasing or a vibration, not rate random walk"
        } else {
            "on the long-τ side of the minimum: not white noise (a periodic term's decline, or the scatter of few clusters)"
        };
        stray.push(StraySlope {
            term,
            slope,
            tau_range_s: (ta, tb),
            text: format!(
                "a {} stretch at τ = {}…{} s lies {what}; not used for {}",
                term.slope_text(),
                sig(ta, 3),
                sig(tb, 3),
                term.name()
            ),
        });
    }
    let best = (0..slopes.len()).filter(|&j| on_side(j)).min_by(|&a, &b| {
        (slopes[a] - target)
            .abs()
            .total_cmp(&(slopes[b] - target).abs())
    });
    let mut e = match best.filter(|&i| near(i)) {
        Some(i) => {
            let (s, p) = (slopes[i], pts[i]);
            let at = |v: f64| line(v, p.tau);
            let mut e =
                TermEstimate::new(term, Some(at(p.value)), p.lo.map(at), p.hi.map(at), units);
            e.read_tau_s = read;
            let (a, b) = *runs
                .iter()
                .find(|(a, b)| (*a..=*b).contains(&i))
                .unwrap_or(&(i, i));
            let (ta, tb) = (pts[a].tau, pts[b + 1].tau);
            e.tau_range_s = Some((ta, tb));
            let sign = if target < 0.0 { "−" } else { "+" };
            if (s - target).abs() > CLEAR_SLOPE {
                e.warnings.push(Caveat::new(
                    CaveatKind::NoSlope,
                    format!(
                        "no clear {sign}1/2 slope on the curve: the closest is {s:.2} at τ = {} s",
                        sig(p.tau, 3)
                    ),
                ));
            }
            if !(ta..=tb).contains(&read) {
                e.warnings.push(Caveat::new(
                    CaveatKind::Extrapolated,
                    format!(
                        "read at τ = {} s, outside the {sign}1/2 region ({}…{} s): extrapolated along the line",
                        (read * 1e3).round() / 1e3,
                        sig(ta, 3),
                        sig(tb, 3)
                    ),
                ));
            }
            e
        }
        None => {
            let mut e = TermEstimate::new(term, None, None, bound, units);
            e.read_tau_s = read;
            let closest = match best {
                Some(i) => format!(
                    "the closest slope there is {:.2} at τ = {} s",
                    slopes[i],
                    sig(pts[i].tau, 3)
                ),
                None => format!(
                    "the minimum is at the {} end of the τ range",
                    if term == Term::N { "short" } else { "long" }
                ),
            };
            let bound_text = bound
                .map(|b| {
                    format!(
                        "; the curve bounds it: {} < {} {}",
                        term.name(),
                        sig(b, 3),
                        e.unit
                    )
                })
                .unwrap_or_default();
            e.warnings.push(Caveat::new(
            CaveatKind::NoSlope,
            format!(
                "no {} region {side} of the minimum ({closest}): {} is not resolved{bound_text}",
                term.slope_text(),
                term.name()
            ),
        ));
            e
        }
    };
    for s in &stray {
        e.warnings
            .push(Caveat::new(CaveatKind::Note, s.text.clone()));
    }
    (e, stray)
}

/// The slope read-off of IEEE Std 952 (N at τ = 1 s, K at τ = 3 s, B from the minimum).
pub fn read_slopes(curve: &AllanCurve) -> SlopeReadoff {
    let pts: Vec<CurvePoint> = curve
        .points
        .iter()
        .map(|p| CurvePoint {
            tau: p.tau,
            value: p.adev,
            lo: p.adev_lo,
            hi: p.adev_hi,
        })
        .collect();
    read_slopes_of(&pts, curve.units, &ALLAN_READ_OFF)
}

/// The slope read-off of any deviation curve with its estimator's [`ReadOff`].
pub fn read_slopes_of(points: &[CurvePoint], units: Unit, how: &ReadOff) -> SlopeReadoff {
    let pts: Vec<CurvePoint> = points
        .iter()
        .filter(|p| p.value.is_finite() && p.value > 0.0)
        .copied()
        .collect();
    let min = pts
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.value.total_cmp(&b.1.value));
    // the sides of N's and K's regions split at the lowest point the intervals vouch for (the
    // lowest 68 % upper limit): a low point in the scattered few-cluster tail does not move
    // K's region off the curve
    let m = pts
        .iter()
        .enumerate()
        .min_by(|a, b| {
            let hi = |p: &CurvePoint| p.hi.unwrap_or(p.value);
            hi(a.1).total_cmp(&hi(b.1))
        })
        .map_or(0, |(i, _)| i);
    let (n, mut elsewhere) = slope_line(&pts, m, units, Term::N, how.n_tau_s);
    let (k, stray_k) = slope_line(&pts, m, units, Term::K, how.k_tau_s);
    elsewhere.extend(stray_k);
    let b = match min {
        Some((i, p)) => {
            let f = 1.0 / how.b_factor;
            let mut e = TermEstimate::new(
                Term::B,
                Some(p.value * f),
                p.lo.map(|v| v * f),
                p.hi.map(|v| v * f),
                units,
            );
            e.read_tau_s = p.tau;
            e.tau_range_s = Some((p.tau, p.tau));
            if i == 0 || i + 1 == pts.len() {
                e.warnings.push(Caveat::new(
                    CaveatKind::RangeEnd,
                    format!(
                        "the minimum lies at the end of the τ range (τ = {} s): the flat region may lie beyond it, so B is an upper bound",
                        sig(p.tau, 3)
                    ),
                ));
            }
            e
        }
        None => {
            let mut e = TermEstimate::new(Term::B, None, None, None, units);
            e.warnings.push("no points on the curve".into());
            e
        }
    };
    SlopeReadoff {
        terms: TermSet::new([n, b, k]),
        sigma_min: min.map(|(_, p)| p.value),
        tau_at_min_s: min.map(|(_, p)| p.tau),
        elsewhere,
    }
}
