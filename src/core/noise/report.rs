//! The Allan branch as a report: the curve with its intervals, the five-term fit and the slope
//! read-off of one series (`gyrolab allan --json`).

use super::settings::{AllanInput, AllanSettings};
use crate::core::allan::{self, AllanOptions, AllanPoint, Estimator};
use crate::core::log::Series;
use crate::core::noise::fit::{
    Caveat, CaveatKind, IntervalMethod, SlopeReadoff, TermEstimate, TermSet,
};
use crate::core::preprocess;
use crate::core::segments::{SegmentReport, Segments};
use crate::core::units::{Unit, sig};
use serde::{Deserialize, Serialize};
use std::borrow::Cow;

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, schemars::JsonSchema)]
pub struct InputInfo {
    pub path: String,
    pub column: String,
    /// the IMU source of a ROS or PX4 log (format, type, count, clock)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub imu_source: Option<String>,
    pub samples: usize,
    pub rate_hz: f64,
    pub units: Unit,
    pub warnings: Vec<String>,
}

impl InputInfo {
    pub fn of(s: &Series) -> Self {
        InputInfo {
            path: s.source.display().to_string(),
            column: s.column.clone(),
            imu_source: s.source_info.clone(),
            samples: s.samples.len(),
            rate_hz: s.rate_hz,
            units: s.units,
            warnings: s.warnings.clone(),
        }
    }
}

#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
pub struct AllanSection {
    /// the static-log check, where it says the log moves (its warning is in `warnings`)
    #[serde(skip)]
    pub motion: Option<crate::core::preprocess::motion::MotionCheck>,
    pub estimator: Estimator,
    pub input: AllanInput,
    /// the τ grid used (after the `all` cap, see warnings)
    pub taus: String,
    /// the kept sample ranges the curves were computed on (ranges half-open [start_s, end_s)
    /// in seconds from the first sample; `kept_s` = kept samples / rate): every difference lies
    /// within one kept range (absent from outputs before this field was written)
    #[serde(default)]
    pub segments: SegmentReport,
    pub points: Vec<AllanPoint>,
    pub warnings: Vec<String>,
}

#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
pub struct NoiseSection {
    /// Q, N, B, K, R of the five-term fit; None where the curve has too few points (see
    /// `warnings`)
    pub fit: Option<TermSet>,
    /// the fit's coefficients C_{−2..2} (native units² · sⁿ)
    pub coefficients: Option<[f64; 5]>,
    /// N, B, K read off the slopes, and the curve's minimum
    pub slopes: SlopeReadoff,
    /// weights of the fit and how its intervals were obtained
    pub fit_weights: crate::core::noise::fit::FitWeights,
    pub fit_interval: Option<IntervalMethod>,
    /// the curve `fit` and `slopes` come from when not the Allan curve (`--terms-from`): its
    /// terms are then drawn and exported as their Allan lines, and `coefficients` are the
    /// Allan variance those terms imply
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub terms_from: Option<crate::core::allan::family::FamilyEstimator>,
    pub warnings: Vec<String>,
}

impl NoiseSection {
    /// The fitted model's Allan deviation at τ: √(Σ C_n τⁿ), where there is a fit.
    pub fn model_adev(&self, tau_s: f64) -> Option<f64> {
        self.coefficients
            .map(|c| crate::core::noise::fit::model_at(&c, tau_s).sqrt())
    }
}

/// What `gyrolab allan --json` prints.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
pub struct AllanReport {
    pub input: InputInfo,
    pub allan: AllanSection,
    pub noise: NoiseSection,
    /// the other members of the Allan family asked for (`--estimator oadev,mdev,…`), on the
    /// Allan curve's τ grid; absent when none was
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub deviations: Vec<crate::core::noise::family::Deviation>,
}

/// Errors of the Allan branch, naming the file.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error("{path}: {source}")]
    Allan {
        path: String,
        #[source]
        source: allan::AllanError,
    },
    #[error("{path}: {source}")]
    Preprocess {
        path: String,
        #[source]
        source: preprocess::PreprocessError,
    },
}

/// Runs the Allan branch on a series.
pub fn allan_report(series: &Series, settings: &AllanSettings) -> Result<AllanReport, ReportError> {
    run_allan(
        InputInfo::of(series),
        Cow::Borrowed(&series.samples),
        series.segments.clone(),
        series.rate_hz,
        series.units,
        settings,
    )
}

/// As [`allan_report`], consuming the series so that the Allan analysis reuses its memory
/// (the command line's path: peak memory about one array).
pub fn allan_report_owned(
    series: Series,
    settings: &AllanSettings,
) -> Result<AllanReport, ReportError> {
    let info = InputInfo::of(&series);
    run_allan(
        info,
        Cow::Owned(series.samples),
        series.segments,
        series.rate_hz,
        series.units,
        settings,
    )
}

fn run_allan(
    input: InputInfo,
    samples: Cow<[f64]>,
    mut segments: Segments,
    rate_hz: f64,
    units: Unit,
    settings: &AllanSettings,
) -> Result<AllanReport, ReportError> {
    let path = input.path.clone();
    let mut warnings = Vec::new();
    let data: Cow<[f64]> = match settings.input {
        AllanInput::Raw => samples,
        AllanInput::OutliersRemoved => {
            let (y, out) = preprocess::remove_outliers(&samples);
            if !out.is_empty() {
                warnings.push(format!(
                    "{} outlier(s) beyond 3σ removed before the Allan analysis: dropped cells, each leaving its place in time empty",
                    out.len()
                ));
            }
            segments.remove_samples(samples.len(), &out);
            Cow::Owned(y)
        }
        AllanInput::Preprocessed => {
            let p = preprocess::preprocess(&samples, rate_hz, settings.trend_order).map_err(
                |source| ReportError::Preprocess {
                    path: path.clone(),
                    source,
                },
            )?;
            warnings.push(format!(
                "Allan analysis of the preprocessed series: the order-{} trend removal also removes the rate ramp R",
                settings.trend_order
            ));
            segments.remove_samples(samples.len(), &p.outlier_indices);
            Cow::Owned(p.samples)
        }
    };
    let (grid, capped) = settings.grid_for(data.len());
    warnings.extend(capped);
    let runs = segments.runs(data.len());
    let segment_report = segments.report(data.len(), rate_hz);
    if !segments.is_trivial() {
        warnings.push(segment_report.sentence());
    }
    // every number below describes a sensor at rest: say so when this one moves
    let motion = crate::core::preprocess::motion::moving(&data);
    warnings.extend(
        motion
            .as_ref()
            .map(crate::core::preprocess::motion::motion_text),
    );
    let opts = AllanOptions {
        grid,
        ..settings.allan
    };
    // the family's other members on the Allan curve's grid, before the Allan code may take the
    // data's memory
    // (on the grid: a run's holes count towards its clusters)
    let spans: Vec<crate::core::segments::Run> = runs
        .iter()
        .map(|r| crate::core::segments::Run::new(r.start, r.span(), r.at))
        .collect();
    let ms = allan::tau_grid_runs(
        grid,
        &spans,
        spans.iter().map(|r| r.len).sum(),
        opts.estimator,
    );
    let mut wanted = settings.deviations.clone();
    if let Some(e) = settings.terms_from
        && !wanted.contains(&e)
    {
        wanted.push(e);
    }
    let family = |d: Cow<[f64]>| {
        if segments.has_holes() {
            crate::core::noise::family::deviations_filled(
                d,
                &segments,
                crate::core::segments::FillRule::default(),
                rate_hz,
                units,
                &wanted,
                &ms,
            )
        } else {
            crate::core::noise::family::deviations_runs(d, &runs, rate_hz, units, &wanted, &ms)
        }
    };
    let allan_err = |source| ReportError::Allan {
        path: path.clone(),
        source,
    };
    let (deviations, curve) = if settings.allan_curve {
        let deviations = family(Cow::Borrowed(&data));
        let linked = segments.phase_starts().and_then(|starts| {
            allan::allan_deviation_linked(&data, &runs, starts, rate_hz, units, &opts)
        });
        if linked.is_some() {
            warnings.push(
                "angle input with time gaps: the Allan deviation's differences need only their three phase points present (the points between may be missing), as allantools' gradev; the other members use each run alone".into(),
            );
        }
        let curve = match (linked, data) {
            (Some(c), _) => c,
            (None, d) if segments.has_holes() => allan::allan_deviation_filled(
                &d,
                &segments,
                crate::core::segments::FillRule::default(),
                rate_hz,
                units,
                &opts,
            ),
            (None, d) if runs.len() > 1 => {
                allan::allan_deviation_runs(&d, &runs, rate_hz, units, &opts)
            }
            (None, Cow::Borrowed(y)) => allan::allan_deviation(y, rate_hz, units, &opts),
            (None, Cow::Owned(y)) => allan::allan_deviation_owned(y, rate_hz, units, &opts),
        }
        .map_err(allan_err)?;
        (deviations, curve)
    } else {
        allan::check_series(&data, rate_hz).map_err(allan_err)?;
        let samples = data.len();
        let names: Vec<&str> = wanted.iter().map(|e| e.name()).collect();
        let curve = allan::AllanCurve {
            estimator: opts.estimator,
            grid,
            units,
            rate_hz,
            samples,
            points: vec![],
            warnings: vec![format!(
                "the Allan deviation was not asked for (--estimator {}): `allan.points` is empty; add oadev to the list to have it",
                names.join(",")
            )],
        };
        // the phase takes the series' own memory
        let deviations = family(data);
        (deviations, curve)
    };
    warnings.extend(curve.warnings.iter().cloned());
    let mut noise_warnings = Vec::new();
    let fit = if !settings.allan_curve {
        if settings.terms_from.is_none() {
            noise_warnings.push(
                "no noise terms: TDEV, MTIE and TIE rms have no noise-term relations; add oadev, mdev, hdev, ohdev, totdev or theoh to --estimator".into(),
            );
        }
        None
    } else {
        match crate::core::noise::fit::fit_terms(&curve, settings.fit_weights) {
            Ok(f) => Some(f),
            Err(e) => {
                noise_warnings.push(e.to_string());
                None
            }
        }
    };
    let slopes = crate::core::noise::fit::read_slopes(&curve);
    let (mut coefficients, mut fit_interval) = match &fit {
        Some(f) => (Some(f.coefficients), Some(f.interval_method)),
        None => (None, None),
    };
    let mut fit = fit.map(|f| f.terms);
    let mut slopes = slopes;
    if let Some(e) = settings.terms_from
        && let Some(d) = deviations.iter().find(|d| d.estimator == e)
    {
        let terms = d.terms.clone().map(TermSet::new);
        noise_warnings.push(match &terms {
            Some(_) => format!(
                "noise terms from the {} curve (--terms-from {}): fitted and read off with its own relations, drawn as their Allan lines; the Allan fit's terms are not reported",
                e.name(),
                e.name()
            ),
            None => format!(
                "terms from {}: the {} curve has fewer than five points with an EDF, so no fit; the slope read-off is its own",
                e.name(),
                e.name()
            ),
        });
        coefficients = terms.as_ref().map(allan_coefficients);
        fit_interval = None;
        fit = terms;
        if let Some(s) = &d.slopes {
            slopes = s.clone();
        }
    }
    if let Some(f) = &fit {
        note_disagreement(&mut slopes, f);
    }
    Ok(AllanReport {
        input,
        allan: AllanSection {
            motion,
            estimator: settings.allan.estimator,
            input: settings.input,
            taus: grid.to_string(),
            segments: segment_report,
            points: curve.points,
            warnings,
        },
        noise: NoiseSection {
            fit,
            coefficients,
            slopes,
            fit_weights: settings.fit_weights,
            fit_interval,
            terms_from: settings.terms_from,
            warnings: noise_warnings,
        },
        deviations,
    })
}

/// How far apart (as a ratio) the read-off and the fit must be before their disagreement is
/// worth a sentence: the intervals of both are narrow on a long log (a single point's for the
/// read-off, the fit's ignoring the neighbouring terms' pull), so 1–2 % apart can already be
/// "beyond the intervals" on a simulated log that is exactly the five-term model.
pub const DISAGREEMENT_RATIO: f64 = 1.1;

/// Marks each read-off term that the fit contradicts: their intervals, each 68 % half-width
/// doubled (about 95 %) on a log scale, do not overlap, and the values are more than
/// [`DISAGREEMENT_RATIO`] apart. Both values stay in the report; the read-off's caveat says
/// they disagree and why that happens.
fn note_disagreement(slopes: &mut SlopeReadoff, fit: &TermSet) {
    // the value, its interval, and the interval with each half-width doubled (log scale)
    let widened = |e: &TermEstimate| -> Option<(f64, f64, f64, f64, f64)> {
        let (v, lo, hi) = (e.value?, e.lo?, e.hi?);
        (v > 0.0 && lo > 0.0 && hi >= v)
            .then(|| (v, lo, hi, v * (lo / v).powi(2), v * (hi / v).powi(2)))
    };
    for e in slopes.terms.iter_mut() {
        let Some(f) = fit.get(e.term) else { continue };
        let (Some((r, _, _, rl, rh)), Some((fv, flo, fhi, fl, fh))) = (widened(e), widened(f))
        else {
            continue;
        };
        let apart = r.max(fv) > DISAGREEMENT_RATIO * r.min(fv);
        if (rh < fl || fh < rl) && apart {
            let text = format!(
                "the read-off ({} {}) and the five-term fit ({} [{}, {}] {}) disagree beyond their intervals (each 68 % half-width doubled): the read-off's line runs through one point, which the neighbouring terms raise, or the curve is not the five-term model here (a filter, a periodic term, correlated noise); both are reported",
                sig(r, 3),
                e.unit,
                sig(fv, 3),
                sig(flo, 3),
                sig(fhi, 3),
                f.unit
            );
            e.warnings.push(Caveat::new(CaveatKind::Note, text));
        }
    }
}

/// The Allan-variance coefficients C_{−2..2} (native units² · sⁿ) of a set of terms: what they
/// imply for the Allan curve (an absent term counts 0).
pub fn allan_coefficients(terms: &TermSet) -> [f64; 5] {
    let mut c = [0.0; 5];
    for e in terms {
        if let Some(v) = e.value {
            c[(e.term.tau_exponent() + 2) as usize] = e.term.coefficient_from_value(v);
        }
    }
    c
}
