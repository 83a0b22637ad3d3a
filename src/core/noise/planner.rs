//! How long to record: for noise terms set by hand or fitted to a log, how
//! precisely a record of a given length pins each term down, and the length a target needs.
//!
//! The precision comes from the equivalent degrees of freedom of the overlapping Allan variance
//! at the τ the term is read from (Greenhall & Riley's EDF, [`crate::core::allan::edf`], for the
//! noise type that dominates the theory there), on the octave grid gyrolab's analysis uses:
//! * **B** is read as σ/0.664 at the τ of the theory's minimum on the grid, so its interval is
//!   the chi-square 68.3 % interval of σ there: B within ±10 % needs about 50 degrees of freedom
//!   at that τ. Where the theory's minimum is the last τ of the grid (the floor lies beyond the
//!   record) the read-off there is an upper bound: not resolved. Where the theory has no floor
//!   at any length (N + B alone, falling to B's plateau for ever), B is planned as the other
//!   terms are, from the τ where it is best separated (the fit's way). Two other ways of reading B behave differently, measured on 200
//!   simulated logs of N + B + K at the length proposed for ±10 % (`tests/planner.rs`): B read at
//!   the planner's τ scatters ±9.6 %; IEEE 952's read-off at the *measured* curve's minimum
//!   scatters ±16.6 % with its median 9 % low, because on a flat floor the lowest point wanders
//!   into the last octaves, where few clusters remain (its τ's median was 4× the theory's); the
//!   five-term fit, which pools the floor's octaves, scatters ±2.8 %. So the plan is what a
//!   reading at the floor's τ gives, conservative for the fit, optimistic for the raw minimum.
//! * **Q, N, K, R** are read from the τ where the term is best separated from the others: with
//!   σ²(τ) = Σ σ²ᵢ(τ), the term's own σ²_T(τ) is σ̂²(τ) less the others, so its relative
//!   standard error is r(τ) = (σ²(τ)/σ²_T(τ))·√(2/EDF(τ)), and the planner takes the τ of the
//!   grid with the smallest r. The term's 68 % interval is then T·[√(1 − r), √(1 + r)]: it
//!   excludes 0 while r < 1, and its half-width is under 50 % of T while r < √3/2 — the
//!   "resolved" gyrolab uses throughout (its 68 % interval excludes 0 and its half-width is
//!   under 50 % of the value). This is one τ's information, not the five-term fit's pooled
//!   information over all τ. For K (N + K, 200 simulated logs) the fit's 16–84 % spread of K
//!   was ±43 % at the length proposed for "resolved" (planner ±50 %) and ±21 % at 4× it
//!   (planner ±21 %); but the fit's own intervals resolved K in only 10 % of the logs at the
//!   proposed length (it clamps K to 0 on most), 76 % at 4×: plan about four times the
//!   proposed length for a fit to resolve K on most logs.
//!
//! Lengths are searched from 16 samples to [`MAX_PLAN_S`] on a grid of 10 per decade, then
//! refined by bisection on log length (to 1e-8 relative).

use crate::core::allan::{self, Estimator, TauGrid, edf};
use crate::core::noise::theory::{Component, TheorySpec};
use crate::core::units::{Term, sig};

/// The longest record the planner considers (s): about three years.
pub const MAX_PLAN_S: f64 = 1e8;

/// What a record should achieve for one term.
#[derive(
    Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Target {
    /// the term's 68 % interval within ±this fraction of its value (0.1: ±10 %)
    Within(f64),
    /// its 68 % interval excludes 0 and its half-width is under 50 % of the value
    Resolved,
}

impl Target {
    /// How the target reads in a sentence ("within ±10 %", "resolved").
    pub fn describe(self) -> String {
        match self {
            Target::Within(f) => {
                let pct = 100.0 * f;
                if (pct - pct.round()).abs() < 1e-9 {
                    format!("within ±{pct:.0} %")
                } else {
                    format!("within ±{} %", sig(pct, 2))
                }
            }
            Target::Resolved => "resolved".into(),
        }
    }
}

/// How precisely a record of `duration_s` pins one term down.
#[derive(
    Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
pub struct Precision {
    pub term: Term,
    pub duration_s: f64,
    /// τ (s) the term is read from, its m and its clusters N/m
    pub tau_s: f64,
    pub m: usize,
    pub clusters: usize,
    /// the EDF of the Allan variance there and the noise type (α) it was computed for
    pub edf: f64,
    pub alpha: i32,
    /// the term's share of the Allan variance there, σ²_T/σ²
    pub share: f64,
    /// the 68 % interval of the term relative to its value (lower 0: it does not exclude 0)
    pub rel_lo: f64,
    pub rel_hi: f64,
    /// (rel_hi − rel_lo)/2
    pub half_width: f64,
    /// B only: the theory's minimum is at the last τ of the grid (the floor lies beyond the
    /// record: the read-off there is an upper bound, `rel_lo` 0, never resolved)
    pub at_end: bool,
}

impl Precision {
    /// Whether the record meets `target`.
    pub fn meets(&self, target: Target) -> bool {
        match target {
            Target::Within(f) => !self.at_end && self.half_width <= f,
            Target::Resolved => !self.at_end && self.rel_lo > 0.0 && self.half_width < 0.5,
        }
    }
}

/// A target's plan: the interval half-width against record length, and the shortest length
/// that meets the target (None: not within [`MAX_PLAN_S`]).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct Plan {
    pub term: Term,
    pub target: Target,
    /// (record length s, half-width of the term's 68 % interval relative to its value; None
    /// where the term cannot be read at that length, or B's floor lies beyond the record)
    pub curve: Vec<(f64, Option<f64>)>,
    pub duration_s: Option<f64>,
    /// the precision at the spec's own length
    pub current: Option<Precision>,
    /// the precision at the proposed length
    pub proposed: Option<Precision>,
}

/// The power-law noise type α (frequency PSD ∝ f^α) a component stands for in the EDF: Q white
/// phase 2, N white frequency 0, B flicker −1, K and R (clamped) −2; a Gauss–Markov term is K-like below its correlation time and white
/// above; a sine is taken as white.
fn alpha_of(spec: &TheorySpec, c: Component, tau: f64) -> i32 {
    match c {
        Component::Term(Term::Q) => 2,
        Component::Term(Term::N) => 0,
        Component::Term(Term::B) => -1,
        Component::Term(_) => -2,
        Component::GaussMarkov => match spec.gauss_markov {
            Some(g) if tau < g.tau_c_s => -2,
            _ => 0,
        },
        Component::Sine => 0,
    }
}

/// The theory on the octave grid τ₀·2^k up to τ = [`MAX_PLAN_S`]/4, evaluated once per spec (the
/// grid of any record length is a prefix of it; only the EDF depends on the length).
struct Octaves {
    /// per k: (τ, σ² of the sum, σ² of each of Q N B K R, α of the dominant component)
    rows: Vec<(f64, f64, [f64; 5], i32)>,
    /// the theory has a floor: its minimum is not the last octave (N + B alone falls to B's
    /// plateau for ever, so no record reads B at a minimum)
    floor: bool,
}

impl Octaves {
    fn new(spec: &TheorySpec) -> Octaves {
        let comps = spec.components();
        let rows: Vec<(f64, f64, [f64; 5], i32)> = (0..60)
            .map(|k| 2f64.powi(k) / spec.rate_hz)
            .take_while(|&t| t <= MAX_PLAN_S / 4.0)
            .map(|tau| {
                let parts: Vec<(Component, f64)> =
                    comps.iter().map(|&c| (c, spec.avar_of(c, tau))).collect();
                let total: f64 = parts.iter().map(|p| p.1).sum();
                let top = parts
                    .iter()
                    .max_by(|a, b| a.1.total_cmp(&b.1))
                    .map_or(Component::Term(Term::N), |p| p.0);
                let own = Term::ALL.map(|t| spec.avar_of(Component::Term(t), tau));
                (tau, total, own, alpha_of(spec, top, tau))
            })
            .collect();
        let min = (0..rows.len()).min_by(|&a, &b| rows[a].1.total_cmp(&rows[b].1));
        let floor = matches!(min, Some(i) if i + 1 < rows.len());
        Octaves { rows, floor }
    }
}

/// How precisely `duration_s` of `spec`'s terms (at its rate) pins `term` down; None when the
/// term is absent, the spec has no theory, or the record is too short for an Allan deviation.
pub fn precision(spec: &TheorySpec, term: Term, duration_s: f64) -> Option<Precision> {
    spec.check().ok()?;
    precision_in(&Octaves::new(spec), spec, term, duration_s)
}

fn precision_in(
    oct: &Octaves,
    spec: &TheorySpec,
    term: Term,
    duration_s: f64,
) -> Option<Precision> {
    if spec.terms[term] <= 0.0 || !(duration_s.is_finite() && duration_s > 0.0) {
        return None;
    }
    let n = (duration_s * spec.rate_hz).floor();
    if !(8.0..=1e15).contains(&n) {
        return None;
    }
    let n = n as usize;
    let ms = allan::tau_grid(TauGrid::Octave, n, Estimator::Overlapping);
    let ti = term as usize;
    // per τ: (τ, m, σ², σ²_T, α, EDF)
    let rows: Vec<(f64, usize, f64, f64, i32, f64)> = ms
        .iter()
        .filter_map(|&m| {
            let &(tau, total, own, alpha) = oct.rows.get(m.trailing_zeros() as usize)?;
            let e = edf::edf_greenhall_d(alpha, 2, m, n + 1, false, true)?;
            (total > 0.0 && e.is_finite() && e > 0.0).then_some((tau, m, total, own[ti], alpha, e))
        })
        .collect();
    if rows.is_empty() {
        return None;
    }
    let separated = || {
        let r = |row: &(f64, usize, f64, f64, i32, f64)| (row.2 / row.3) * (2.0 / row.5).sqrt();
        let i = (0..rows.len()).min_by(|&a, &b| r(&rows[a]).total_cmp(&r(&rows[b])))?;
        let ri = r(&rows[i]);
        Some((i, (1.0 - ri).max(0.0).sqrt(), (1.0 + ri).sqrt()))
    };
    let min = (0..rows.len()).min_by(|&a, &b| rows[a].2.total_cmp(&rows[b].2))?;
    let floor = term == Term::B && oct.floor;
    let at_end = floor && min + 1 == rows.len() && rows.len() > 1;
    let (i, rel_lo, rel_hi) = if !floor {
        // the other terms, and B with no floor at any length (N + B alone): read where the
        // term is best separated
        separated()?
    } else {
        // the read-off at the floor: a record that ends before it leaves B an upper bound
        let sd = rows[min].2.sqrt();
        let (lo, hi) = edf::chi2_interval(sd, rows[min].5, edf::ONE_SIGMA);
        if at_end {
            (min, 0.0, hi / sd)
        } else {
            (min, lo / sd, hi / sd)
        }
    };
    let (tau_s, m, total, own, alpha, e) = rows[i];
    Some(Precision {
        term,
        duration_s,
        tau_s,
        m,
        clusters: n / m,
        edf: e,
        alpha,
        share: own / total,
        rel_lo,
        rel_hi,
        half_width: (rel_hi - rel_lo) / 2.0,
        at_end,
    })
}

/// Why there is no plan.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    #[error(transparent)]
    Theory(#[from] super::theory::TheoryError),
    #[error("{} is 0: there is nothing to plan for", .0.name())]
    Absent(Term),
    #[error("a target must be a fraction in (0, 1), got {0} (±10 % is 0.1)")]
    Target(f64),
    #[error("no terms set (give Q, N, B, K or R)")]
    NoTerms,
}

/// The plan for `term` to meet `target` with `spec`'s terms and rate; `spec.duration_s` is the
/// length the answer is compared with. Errors: a spec with no theory, an absent term, a target
/// fraction not in (0, 1).
pub fn plan(spec: &TheorySpec, term: Term, target: Target) -> Result<Plan, PlanError> {
    spec.check()?;
    if spec.terms[term] <= 0.0 {
        return Err(PlanError::Absent(term));
    }
    if let Target::Within(f) = target
        && !(f.is_finite() && f > 0.0 && f < 1.0)
    {
        return Err(PlanError::Target(f));
    }
    let oct = Octaves::new(spec);
    let precision = |d: f64| precision_in(&oct, spec, term, d);
    let lo = (16.0 / spec.rate_hz).log10();
    let hi = MAX_PLAN_S.log10();
    let steps = ((hi - lo) * 10.0).ceil().max(1.0) as usize;
    let at = |k: usize| 10f64.powf(lo + (hi - lo) * k as f64 / steps as f64);
    let mut curve = Vec::with_capacity(steps + 1);
    let mut first: Option<usize> = None;
    for k in 0..=steps {
        let d = at(k);
        let p = precision(d);
        // B with its floor beyond the record is an upper bound, not a precision
        curve.push((d, p.filter(|p| !p.at_end).map(|p| p.half_width)));
        if first.is_none() && p.is_some_and(|p| p.meets(target)) {
            first = Some(k);
        }
    }
    let duration_s = first.map(|k| {
        if k == 0 {
            return at(0);
        }
        let (mut a, mut b) = (at(k - 1).log10(), at(k).log10());
        // a tenth of a decade halved 24 times: the length to 1e-8 relative
        for _ in 0..24 {
            let mid = 0.5 * (a + b);
            if precision(10f64.powf(mid)).is_some_and(|p| p.meets(target)) {
                b = mid;
            } else {
                a = mid;
            }
        }
        10f64.powf(b)
    });
    Ok(Plan {
        term,
        target,
        curve,
        duration_s,
        current: precision(spec.duration_s),
        proposed: duration_s.and_then(precision),
    })
}

/// A record length in the unit a person would say it in: s, min, h, days or years.
pub fn say_duration(s: f64) -> String {
    if s < 120.0 {
        format!("{} s", sig(s, 2))
    } else if s < 7200.0 {
        format!("{} min", sig(s / 60.0, 2))
    } else if s < 3.0 * 86400.0 {
        format!("{} h", sig(s / 3600.0, 2))
    } else if s < 365.25 * 86400.0 {
        format!("{} days", sig(s / 86400.0, 2))
    } else {
        format!("{} years", sig(s / (365.25 * 86400.0), 2))
    }
}

/// What a log of `spec`'s length says about each of its terms, in one sentence: "this log
/// resolves N to ±0.4 %, B to ±12 %, K not at all; K needs about 9 h" (the terms present, in
/// slope order; a term not resolved gets the length it would need).
pub fn log_sentence(spec: &TheorySpec) -> String {
    let mut parts = vec![];
    let mut needs = vec![];
    for t in Term::ALL {
        if spec.terms[t] <= 0.0 {
            continue;
        }
        match precision(spec, t, spec.duration_s) {
            Some(p) if p.meets(Target::Resolved) => parts.push(format!(
                "{} to ±{} %",
                t.name(),
                sig(100.0 * p.half_width, 2)
            )),
            _ => {
                parts.push(format!("{} not at all", t.name()));
                match plan(spec, t, Target::Resolved)
                    .ok()
                    .and_then(|p| p.duration_s)
                {
                    Some(d) => needs.push(format!("{} needs about {}", t.name(), say_duration(d))),
                    None => needs.push(format!(
                        "{} is not resolved within {}",
                        t.name(),
                        say_duration(MAX_PLAN_S)
                    )),
                }
            }
        }
    }
    if parts.is_empty() {
        return "no noise terms to judge".into();
    }
    let mut s = format!(
        "this {} log resolves {}",
        say_duration(spec.duration_s),
        parts.join(", ")
    );
    if !needs.is_empty() {
        s.push_str("; ");
        s.push_str(&needs.join("; "));
    }
    s
}

/// What `gyrolab plan --json` prints: the record judged in a sentence and each term's plan.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct PlanReport {
    pub sentence: String,
    /// the rate unit the terms are in
    pub unit: String,
    pub plans: Vec<Plan>,
}

/// The plan of every term the spec sets (a value above 0), in [`Term::ALL`]'s order.
pub fn plan_every_term(spec: &TheorySpec, target: Target) -> Result<Vec<Plan>, PlanError> {
    Term::ALL
        .into_iter()
        .filter(|&t| spec.terms[t] > 0.0)
        .map(|t| plan(spec, t, target))
        .collect()
}

/// The plans for `term`, or for every term the spec sets (None), against `target`.
pub fn plan_report(
    spec: &TheorySpec,
    term: Option<Term>,
    target: Target,
    unit: &str,
) -> Result<PlanReport, PlanError> {
    let plans = match term {
        Some(t) => vec![plan(spec, t, target)?],
        None => plan_every_term(spec, target)?,
    };
    if plans.is_empty() {
        return Err(PlanError::NoTerms);
    }
    Ok(PlanReport {
        sentence: log_sentence(spec),
        unit: unit.to_string(),
        plans,
    })
}
