//! Noise terms from the Allan family's other members: each member's curve as the reports hold it
//! ([`Deviation`], `deviations` in the JSON), the σ² of a unit term at τ = mτ₀ for MDEV, HDEV,
//! OHDEV and the total and Thêo members ([`term_basis`]: `HADAMARD_COEFFICIENTS`,
//! `MODIFIED_COEFFICIENTS`), the basis rows handed to [`crate::core::noise::fit::fit_points`]
//! ([`family_terms`]) and each member's slope read-off ([`family_slopes`]).

use crate::core::allan::family::*;
use crate::core::allan::mean;
use crate::core::noise::fit::{CurvePoint, ReadOff, SlopeReadoff, read_slopes_of};
use crate::core::units::{Term, Unit};

/// One family member's curve, as the reports hold it (`deviations` in the JSON).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct Deviation {
    pub estimator: FamilyEstimator,
    /// the values' unit: the rate's, or its angle unit for TDEV, MTIE and TIE rms
    pub unit: String,
    pub points: Vec<FamilyPoint>,
    /// the noise terms fitted to an MDEV, HDEV or OHDEV curve ([`family_terms`]; R absent from
    /// the Hadamard ones, with the reason)
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        with = "crate::core::noise::fit::term_map"
    )]
    #[schemars(with = "Option<crate::core::noise::fit::TermSet>")]
    pub terms: Option<Vec<crate::core::noise::fit::TermEstimate>>,
    /// N, B, K read off the curve's own lines ([`family_slopes`])
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slopes: Option<SlopeReadoff>,
    pub warnings: Vec<String>,
}

/// `est` of `y` at `rate_hz` on the averaging factors `ms` (those beyond its reach dropped, and
/// said so).
pub fn deviation(
    y: &[f64],
    rate_hz: f64,
    units: Unit,
    est: FamilyEstimator,
    ms: &[usize],
) -> Deviation {
    let (points, notes) =
        member_points(&member_phase(y, 1.0 / rate_hz, est), 1.0 / rate_hz, est, ms);
    deviation_of(points, notes, y.len(), units, est, ms)
}

/// Several members of `y` at once, as [`deviation`] gives each: the mean-removed phase is formed
/// once, in place when `y` is owned (a 5·10⁷-sample log then costs no second copy), and the
/// phase as read ([`raw_phase`], for MTIE and TIE rms) only when one of them is asked for.
pub fn deviations(
    y: std::borrow::Cow<[f64]>,
    rate_hz: f64,
    units: Unit,
    ests: &[FamilyEstimator],
    ms: &[usize],
) -> Vec<Deviation> {
    if ests.is_empty() {
        return vec![];
    }
    let n = y.len();
    let tau0 = 1.0 / rate_hz;
    let raw_wanted = ests.iter().any(|e| e.takes_raw_phase());
    let mu = if raw_wanted { mean(&y) } else { 0.0 };
    let mut x = match y {
        std::borrow::Cow::Borrowed(b) => crate::core::allan::phase(b),
        std::borrow::Cow::Owned(mut v) => {
            crate::core::allan::phase_in_place(&mut v);
            v
        }
    };
    use rayon::prelude::*;
    let raw: Option<Vec<f64>> = raw_wanted.then(|| {
        x.par_iter()
            .enumerate()
            .map(|(k, v)| (v + mu * k as f64) * tau0)
            .collect()
    });
    x.par_chunks_mut(1 << 16)
        .for_each(|c| c.iter_mut().for_each(|v| *v *= tau0));
    ests.iter()
        .map(|&e| {
            let phase = match (&raw, e.takes_raw_phase()) {
                (Some(r), true) => r,
                _ => &x,
            };
            let (points, notes) = member_points(phase, tau0, e, ms);
            deviation_of(points, notes, n, units, e, ms)
        })
        .collect()
}

/// As [`deviations`] for a series whose samples lie in `runs` ([`crate::core::segments`]):
/// each member on each run alone, pooled by [`pool_runs`]. One run is [`deviations`] exactly.
pub fn deviations_runs(
    y: std::borrow::Cow<[f64]>,
    runs: &[crate::core::segments::Run],
    rate_hz: f64,
    units: Unit,
    ests: &[FamilyEstimator],
    ms: &[usize],
) -> Vec<Deviation> {
    if runs.len() <= 1 {
        return deviations(y, rate_hz, units, ests, ms);
    }
    let tau0 = 1.0 / rate_hz;
    ests.iter()
        .map(|&e| {
            let mut notes = Vec::new();
            let per_run: Vec<Vec<FamilyPoint>> = runs
                .iter()
                .map(|r| {
                    let yr = &y[r.range()];
                    let ms_r: Vec<usize> = ms
                        .iter()
                        .copied()
                        .filter(|&m| m <= e.max_m(r.len + 1))
                        .collect();
                    if ms_r.is_empty() || r.len < 2 {
                        return vec![];
                    }
                    let (points, n) = member_points(&member_phase(yr, tau0, e), tau0, e, &ms_r);
                    notes.extend(n);
                    points
                })
                .collect();
            notes.sort();
            notes.dedup();
            deviation_of(pool_runs(per_run, e), notes, y.len(), units, e, ms)
        })
        .collect()
}

/// As [`deviations_runs`] for a series with dropped cells (holes inside its runs): OHDEV and
/// HDEV by the fill rule — each cluster's mean over its present samples, a third difference
/// ȳ_{k+2m} − 2ȳ_{k+m} + ȳ_k counted where its three clusters hold at least `min_fill` of their
/// cells and lie within one run, each run's EDF Greenhall's for a gap-free series with as many
/// terms (count + 3m phase points overlapping, (count + 2)·m + 1 not) times
/// [`crate::core::allan::fill_edf_factor`], pooled by [`pool_runs`]; every other member on each run's samples in order ([`deviations_runs`]).
pub fn deviations_filled(
    y: std::borrow::Cow<[f64]>,
    segments: &crate::core::segments::Segments,
    rule: crate::core::segments::FillRule,
    rate_hz: f64,
    units: Unit,
    ests: &[FamilyEstimator],
    ms: &[usize],
) -> Vec<Deviation> {
    use crate::core::allan::{FilledRun, filled_noise_type, white_variance};
    let runs = segments.runs(y.len());
    let tau0 = 1.0 / rate_hz;
    let hadamard =
        |e: &FamilyEstimator| matches!(e, FamilyEstimator::Ohdev | FamilyEstimator::Hdev);
    let others: Vec<FamilyEstimator> = ests.iter().copied().filter(|e| !hadamard(e)).collect();
    let mut rest = deviations_runs(
        std::borrow::Cow::Borrowed(&y),
        &runs,
        rate_hz,
        units,
        &others,
        ms,
    )
    .into_iter();
    let mu = mean(&y);
    let filled: Vec<FilledRun> = if ests.iter().any(hadamard) {
        runs.iter()
            .map(|r| FilledRun::new(&y, r, segments.holes_in(r), mu))
            .collect()
    } else {
        vec![]
    };
    let white = white_variance(&filled);
    ests.iter()
        .map(|&e| {
            if !hadamard(&e) {
                return rest.next().expect("one curve per member");
            }
            let overlapping = e == FamilyEstimator::Ohdev;
            let mut carried: Vec<Option<i32>> = vec![None; filled.len()];
            let mut per_run: Vec<Vec<FamilyPoint>> = vec![Vec::new(); filled.len()];
            for &m in ms {
                let stride = if overlapping { 1 } else { m };
                let tau = m as f64 * tau0;
                for (ri, r) in filled.iter().enumerate() {
                    let span = r.span();
                    if span < 3 * m + 1 {
                        continue;
                    }
                    let alpha = filled_noise_type(std::slice::from_ref(r), m, rule, carried[ri]);
                    let (need, white_m) = rule.at(m, alpha, white);
                    let (mut s, mut terms, mut v2) = (0.0f64, 0usize, 0.0f64);
                    for k in (0..=span - 3 * m).step_by(stride) {
                        if let (Some(a), Some(b), Some(c)) = (
                            r.mean(k, m, need),
                            r.mean(k + m, m, need),
                            r.mean(k + 2 * m, m, need),
                        ) {
                            let e =
                                r.excess(k, m) + 4.0 * r.excess(k + m, m) + r.excess(k + 2 * m, m);
                            s += (c - 2.0 * b + a).powi(2) - white_m * e;
                            terms += 1;
                            // the term's white variance relative to a complete triple's
                            v2 += (1.0 + m as f64 / 6.0 * e).powi(2);
                        }
                    }
                    if terms == 0 {
                        continue;
                    }
                    carried[ri] = Some(alpha);
                    let n_phase = if overlapping {
                        terms + 3 * m
                    } else {
                        (terms + 2) * m + 1
                    };
                    let value = (s / (6.0 * terms as f64)).max(0.0).sqrt();
                    let mut p = FamilyPoint::unrated(m, tau, terms, value, Some(alpha));
                    p.edf = crate::core::allan::edf::edf_greenhall_d(
                        alpha,
                        3,
                        m,
                        n_phase,
                        false,
                        overlapping,
                    )
                    .map(|e| e * crate::core::allan::fill_edf_factor(terms, v2));
                    per_run[ri].push(p);
                }
            }
            deviation_of(pool_runs(per_run, e), vec![], y.len(), units, e, ms)
        })
        .collect()
}

/// A member's curve with its warnings, noise terms and read-off, from its points on `ms` of a
/// series of `samples` rates.
fn deviation_of(
    points: Vec<FamilyPoint>,
    notes: Vec<String>,
    samples: usize,
    units: Unit,
    est: FamilyEstimator,
    ms: &[usize],
) -> Deviation {
    let mut warnings = notes;
    if points.is_empty() {
        warnings.push(format!(
            "{}: the series ({samples} samples) is too short for any τ of the grid",
            est.name(),
        ));
    } else if points.len() < ms.len() && !est.is_total() {
        warnings.push(format!(
            "{}: {} of the grid's {} τ are beyond its reach (m ≤ {})",
            est.name(),
            ms.len() - points.len(),
            ms.len(),
            est.max_m(samples + 1)
        ));
    }
    let unit = if est.is_angle() {
        units.term_unit(Term::Q)
    } else {
        units.symbol().to_string()
    };
    let mut d = Deviation {
        estimator: est,
        unit,
        points,
        terms: None,
        slopes: None,
        warnings,
    };
    d.terms = family_terms(&d, units).map(|(terms, method)| {
        if method == crate::core::noise::fit::IntervalMethod::Sandwich {
            d.warnings.push(format!(
                "{}: the noise terms' intervals are the sandwich covariance's, which treats the τ as independent: at long τ they are too narrow (ThêoH's K on simulated N + K logs: 38 % coverage of a nominal 68 %; ThêoH's jackknife gives 64 %)",
                est.name()
            ));
        }
        terms
    });
    d.slopes = family_slopes(&d, units);
    d
}

/// The Hadamard variance of each noise term, as σ²_H(τ) = Σ C_n τⁿ: from the transfer function
/// |H(f)|² = (8/3) sin⁶(πfτ)/(πfτ)² of the third difference of τ-averages (NIST SP 1065, §5.2.8)
/// against the power-law rate PSDs whose Allan variances define Q, N, B, K (IEEE 952 annex C):
/// * Q: white angle noise of σ = Q: Var(third difference) = 20Q², so C₋₂ = (10/3)Q² (Allan: 3Q²);
/// * N: white rate noise, C₋₁ = N² (the Allan and Hadamard variances agree);
/// * B: flicker rate noise h₋₁ = B²/π: (8/3)h₋₁ ∫ sin⁶x/x³ dx = h₋₁ (4 ln 2 − (3/2) ln 3), so
///   C₀ = (4 ln 2 − 1.5 ln 3)/π · B² = 0.3580 B² (Allan: 2 ln 2/π · B² = 0.4413 B²);
/// * K: rate random walk h₋₂ = K²/(2π²): (8/3)h₋₂ πτ ∫ sin⁶x/x⁴ dx = K²τ/6 (Allan: K²τ/3);
/// * R: a rate ramp has a zero third difference: the Hadamard variance has no R term.
///
/// Q and N are exact at every m (disjoint differences of white noise); B and K are the
/// continuous-averaging limits.
pub const HADAMARD_COEFFICIENTS: [f64; 4] = [10.0 / 3.0, 1.0, HADAMARD_B, 1.0 / 6.0];

const LN_3: f64 = 1.098_612_288_668_109_8;
const HADAMARD_B: f64 = (4.0 * std::f64::consts::LN_2 - 1.5 * LN_3) / std::f64::consts::PI;

/// The modified Allan variance of each noise term (Allan & Barnes 1981; NIST SP 1065 §5.2.5
/// gives the h_α forms): with m samples per τ and the transfer function
/// |H(f)|² = 2 sin⁶(πfτ)/((πfτ)² m² sin²(πfτ₀)) → 2 sin⁶(πfτ)/(πfτ)⁴ for large m,
/// * Q: white angle noise of σ = Q: each inner sum of m second differences is a sum of 3m
///   disjoint samples with weights 1, −2, 1, variance 6mQ², so Mod σ² = 3Q²/(mτ²) = 3Q²τ₀/τ³,
///   exactly (τ⁻³: MDEV tells quantization from flicker angle noise, which stays at τ⁻²);
/// * N: white rate noise, exactly Mod σ² = (N²/τ)·(1 + 1/m²)/2 (the second difference of
///   triangular weights: Σw² = m³ + m), → N²/(2τ), half the Allan variance;
/// * B: flicker rate noise h₋₁ = B²/π: 2h₋₁ ∫ sin⁶x/x⁵ dx = h₋₁ ((27/8) ln 3 − 4 ln 2)
///   = 0.93523 h₋₁ (NIST's table rounds it to 0.936), so C₀ = 0.29769 B² (Allan: 0.4413 B²);
/// * K: rate random walk h₋₂ = K²/(2π²): 2h₋₂ πτ ∫ sin⁶x/x⁶ dx = (11/20)π² h₋₂ τ = (11/40) K²τ
///   (Allan: K²τ/3);
/// * R: a rate ramp R: every second difference of the phase is Rτ², so Mod σ² = R²τ²/2
///   exactly, as the Allan variance.
///
/// B and K are the large-m limits (the discrete sums differ by O(1/m²)).
pub const MODIFIED_COEFFICIENTS: [f64; 5] = [3.0, 0.5, MODIFIED_B, 11.0 / 40.0, 0.5];

const MODIFIED_B: f64 = (27.0 / 8.0 * LN_3 - 4.0 * std::f64::consts::LN_2) / std::f64::consts::PI;

/// σ² of a unit term at τ = mτ₀ for `est` (σ² = Σ T² · basis): None where the estimator does not
/// see the term, or has no noise terms (TDEV, MTIE, TIE rms).
pub fn term_basis(est: FamilyEstimator, t: Term, tau: f64, m: usize) -> Option<f64> {
    let m = m.max(1) as f64;
    match est {
        // bias-corrected to the Allan variance: IEEE 952's Allan coefficients
        FamilyEstimator::Totdev | FamilyEstimator::Theo1 | FamilyEstimator::Theoh => {
            Some(t.adev_line(1.0, tau).powi(2))
        }
        FamilyEstimator::Hdev | FamilyEstimator::Ohdev | FamilyEstimator::Htotdev => {
            let c = &HADAMARD_COEFFICIENTS;
            match t {
                Term::Q => Some(c[0] / (tau * tau)),
                Term::N => Some(c[1] / tau),
                Term::B => Some(c[2]),
                Term::K => Some(c[3] * tau),
                Term::R => None,
            }
        }
        FamilyEstimator::Mdev => {
            let c = &MODIFIED_COEFFICIENTS;
            Some(match t {
                Term::Q => c[0] / (m * tau * tau),
                Term::N => c[1] * (1.0 + 1.0 / (m * m)) / tau,
                Term::B => c[2],
                Term::K => c[3] * tau,
                Term::R => c[4] * tau * tau,
            })
        }
        _ => None,
    }
}

/// Where the estimator's lines read N, K and B off (its [`ReadOff`]): None for the estimators
/// without noise terms.
pub fn read_off(est: FamilyEstimator) -> Option<ReadOff> {
    let (n, b, k) = match est {
        FamilyEstimator::Totdev | FamilyEstimator::Theo1 | FamilyEstimator::Theoh => (
            1.0,
            2.0 * std::f64::consts::LN_2 / std::f64::consts::PI,
            1.0 / 3.0,
        ),
        FamilyEstimator::Hdev | FamilyEstimator::Ohdev | FamilyEstimator::Htotdev => (
            HADAMARD_COEFFICIENTS[1],
            HADAMARD_COEFFICIENTS[2],
            HADAMARD_COEFFICIENTS[3],
        ),
        FamilyEstimator::Mdev => (
            MODIFIED_COEFFICIENTS[1],
            MODIFIED_COEFFICIENTS[2],
            MODIFIED_COEFFICIENTS[3],
        ),
        _ => return None,
    };
    // σ² = n N²/τ equals N² at τ = n; σ² = k K² τ equals K² at τ = 1/k; the floor is √b · B
    Some(ReadOff {
        n_tau_s: n,
        k_tau_s: 1.0 / k,
        b_factor: b.sqrt(),
    })
}

/// The estimator's slope read-off (N, B, K and σ_min), as [`crate::core::noise::fit::read_slopes`]
/// for the Allan curve; None for the estimators without noise terms.
pub fn family_slopes(d: &Deviation, units: Unit) -> Option<SlopeReadoff> {
    let how = read_off(d.estimator)?;
    let pts: Vec<CurvePoint> = d
        .points
        .iter()
        .map(|p| CurvePoint {
            tau: p.tau_s,
            value: p.value,
            lo: p.lo,
            hi: p.hi,
        })
        .collect();
    let s = read_slopes_of(&pts, units, &how);
    Some(s)
}

/// The noise terms from a family member's curve (MDEV, HDEV, OHDEV, the total and Thêo
/// estimators): σ²(τ) = Σ T²·g_T(τ, m) with the estimator's [`term_basis`] g_T, fitted by the
/// Allan curve's own fit ([`crate::core::noise::fit::fit_points`]: relative residuals weighted
/// by EDF, the model-error variance δ², four passes of reweighting by the model, every active set
/// tried, sandwich standard errors). A term the estimator does not see (R for the Hadamard
/// variances) is reported absent, with the reason; a term the fit leaves at 0 gets the all-terms
/// sandwich's 1σ as its upper bound. With the terms, how their intervals were obtained (the
/// jackknife where every point carries replicates: ThêoH). None: no noise terms for this
/// estimator, or fewer than five points with an EDF.
pub fn family_terms(
    d: &Deviation,
    units: Unit,
) -> Option<(
    Vec<crate::core::noise::fit::TermEstimate>,
    crate::core::noise::fit::IntervalMethod,
)> {
    use crate::core::noise::fit::{FitPoint, FitWeights, TermEstimate, fit_points};
    if Term::ALL
        .iter()
        .all(|t| term_basis(d.estimator, *t, 1.0, 1).is_none())
    {
        return None;
    }
    // each point's basis in the Allan curve's coefficients C_n (σ²_Allan = C_n τⁿ of a term of
    // value T is C_n = k T², so the estimator's σ² per unit T² is divided by k); a Thêo1 point is
    // fitted raw, with Thêo1's own relations
    let basis = |p: &FamilyPoint| {
        Term::ALL.map(|t| {
            let b = if p.theo1 {
                Some(crate::core::allan::total::theo1_term_basis(t, p.tau_s, p.m))
            } else {
                term_basis(d.estimator, t, p.tau_s, p.m)
            };
            b.map_or(0.0, |b| b / t.coefficient_from_value(1.0))
        })
    };
    let pts: Vec<FitPoint> = d
        .points
        .iter()
        .filter_map(|p| {
            let dev = if p.theo1 {
                p.raw.unwrap_or(p.value)
            } else {
                p.value
            };
            Some(FitPoint {
                tau: p.tau_s,
                dev,
                edf: p.edf?,
                basis: basis(p),
                jackknife: &p.jackknife,
            })
        })
        .collect();
    if pts
        .iter()
        .filter(|p| p.dev.is_finite() && p.dev > 0.0)
        .count()
        < 5
    {
        return None;
    }
    let fit = fit_points(pts, FitWeights::Edf, units).ok()?;
    let method = fit.interval_method;
    let curve = d.estimator.name();
    let out = fit
        .terms
        .iter()
        .map(|e| {
            if term_basis(d.estimator, e.term, 1.0, 1).is_none() {
                let mut r = TermEstimate::new(e.term, None, None, None, units);
                r.warnings.push(
                    "the Hadamard variance of a rate ramp is zero (third differences remove it): R is not estimated from it, and does not bias K".into(),
                );
                return r;
            }
            let mut e = e.clone();
            for w in &mut e.warnings {
                w.text = format!("{} (the {curve} curve)", w.text);
            }
            e
        })
        .collect();
    Some((out, method))
}

impl EstimatorList {
    /// The member the noise terms come from when the list names no Allan deviation: the first
    /// of MDEV, HDEV or OHDEV in it (None: the Allan curve's, or no terms at all).
    pub fn default_terms_from(&self) -> Option<FamilyEstimator> {
        if self.allan_asked {
            return None;
        }
        self.others.iter().copied().find(|e| read_off(*e).is_some())
    }
}
