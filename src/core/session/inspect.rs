//! How a file is read, and what in it a user should know before trusting its Allan curve
//! (`gyrolab inspect`, and the window's "How the file is read"): its IMU sources, each channel's
//! samples, rate, clock and kept ranges, and the [`Finding`]s.
//!
//! The findings, with the rule that raises each:
//! - `gap`: a time gap ([`crate::core::segments::find_gaps`]); the ranges a user excluded are
//!   no finding (they are the user's choice), and each channel's `segments` lists them;
//! - `backward_stamp`, `repeated_stamp`: a step of the time column below or at zero;
//! - `dropped_cells`: rows dropped for a bad cell (NaN, empty, not a number), or a dropped sample;
//! - `saturation`: the channel's largest or smallest value held for [`SATURATION_RUN`]
//!   consecutive samples or more, beyond [`SATURATION_SIGMAS`] robust standard deviations (1.4826
//!   MAD, from at most 2·10⁵ evenly spaced samples) of the median — a sensor at its rail. On white Gaussian noise, a log of 1 h at 100 Hz
//!   cannot raise it (a run of equal values needs a quantisation step near σ, and then nothing
//!   lies 6 σ out): `examples/inspect_false_alarms.rs` measures 0 alarms in 600 channels of
//!   1 h at 100 Hz, quantised at 0.05 σ to 2 σ (a test runs 24);
//! - `rate_mismatch`: the rate given differs from the time column's by more than 1 %;
//! - `motion`: the static-log guard ([`crate::core::preprocess::motion`]);
//! - information only: `quantisation` (the values lie on a grid of step q: the smallest gap
//!   between distinct values, with 99 % of the gaps whole multiples of it, and fewer distinct
//!   values than a quarter of the samples) and `short_for_term` (a term the log is too short to
//!   resolve, with the length it needs: the planner on the log's own fitted terms).
//!
//! [`InspectReport::usable`]: the log can be used as is (information-only findings at most;
//! `gyrolab inspect` exits 0), or it has findings a user should read (exit 3).

use crate::core::log::{self, ChannelSel, LoadOptions, Series, imu::ImuSource};
use crate::core::noise::planner::{self, Target};
use crate::core::noise::settings::AllanSettings;
use crate::core::noise::theory::TheorySpec;
use crate::core::segments::SegmentReport;
use crate::core::units::{Term, Terms, Unit, sig};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Fewest consecutive samples at the extreme value that make a saturation finding.
pub const SATURATION_RUN: usize = 10;
/// How far (robust standard deviations) from the median the held extreme must lie.
pub const SATURATION_SIGMAS: f64 = 6.0;

/// What a finding is about: a fixed set, so scripts can act on them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum FindingKind {
    Gap,
    BackwardStamp,
    RepeatedStamp,
    DroppedCells,
    Saturation,
    RateMismatch,
    Motion,
    Quantisation,
    ShortForTerm,
}

impl FindingKind {
    /// Its name, as the JSON writes it (`backward_stamp`).
    pub fn name(self) -> &'static str {
        match self {
            FindingKind::Gap => "gap",
            FindingKind::BackwardStamp => "backward_stamp",
            FindingKind::RepeatedStamp => "repeated_stamp",
            FindingKind::DroppedCells => "dropped_cells",
            FindingKind::Saturation => "saturation",
            FindingKind::RateMismatch => "rate_mismatch",
            FindingKind::Motion => "motion",
            FindingKind::Quantisation => "quantisation",
            FindingKind::ShortForTerm => "short_for_term",
        }
    }

    /// Information only: the log can be used as is.
    pub fn information_only(self) -> bool {
        matches!(self, FindingKind::Quantisation | FindingKind::ShortForTerm)
    }
}

/// One finding: its kind, how many, where the first is (s from the first sample), what it is.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Finding {
    pub kind: FindingKind,
    /// the channel it was found in (None: the file's clock, shared by every channel)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub channel: Option<String>,
    pub count: usize,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub at_s: Option<f64>,
    pub detail: String,
}

/// One channel as read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ChannelInspect {
    pub column: String,
    pub samples: usize,
    pub rate_hz: f64,
    pub units: Unit,
    pub segments: SegmentReport,
    /// the step the values move in (None: not quantised on a grid)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quantisation: Option<f64>,
    pub warnings: Vec<String>,
}

/// What `gyrolab inspect --json` prints.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct InspectReport {
    pub path: String,
    /// the IMU sources of a ROS or PX4 log (topics with types and counts); a text or .npy file
    /// is one source whose channels are its columns
    pub sources: Vec<ImuSource>,
    /// the source read (ROS and PX4 logs)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub topic: Option<String>,
    /// the time column's clock (None: no time column, the rate given)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub clock: Option<log::Clock>,
    pub channels: Vec<ChannelInspect>,
    pub findings: Vec<Finding>,
    /// true where every finding is information only
    pub usable: bool,
}

/// Inspects a log: every channel a multi-axis read finds (or the one column), as `opts` read it.
pub fn inspect(path: &Path, opts: &LoadOptions) -> Result<InspectReport, log::LoadError> {
    let sources = match log::list_sources(path) {
        Ok(s) => s,
        // a text file without a header has no column names to list: its one column is read
        Err(_) if log::container(path).is_none() => vec![],
        Err(e) => return Err(e),
    };
    let series = if opts.column.is_some() {
        vec![log::load(path, opts)?]
    } else {
        match log::load_channels(path, opts, &ChannelSel::All) {
            Ok(s) if !s.is_empty() => s,
            Ok(_) => vec![log::load(path, opts)?],
            Err(e) if log::container(path).is_some() => return Err(e),
            // a text file whose columns have no sensor names: the column a plain read takes
            Err(_) => vec![log::load(path, opts)?],
        }
    };
    if let Some(s) = series.iter().find(|s| s.samples.len() < 8) {
        return Err(log::LoadError::format(
            path,
            format!(
                "'{}' has {} sample(s): too few for any analysis (at least 8)",
                s.column,
                s.samples.len()
            ),
        ));
    }
    let mut findings = Vec::new();
    let first = &series[0];
    if let Some(c) = &first.clock {
        let stamps = [
            (
                FindingKind::BackwardStamp,
                c.backward,
                &c.backward_at,
                "earlier than",
            ),
            (
                FindingKind::RepeatedStamp,
                c.repeated,
                &c.repeated_at,
                "equal to",
            ),
        ];
        for (kind, count, at, what) in stamps {
            if count > 0 {
                findings.push(Finding {
                    kind,
                    channel: None,
                    count,
                    at_s: at.first().map(|&i| i as f64 / first.rate_hz),
                    detail: format!(
                        "{count} time stamp(s) {what} the one before (at samples {at:?}); the samples are kept in file order"
                    ),
                });
            }
        }
        if let Some(r) = opts.rate_hz
            && ((r - c.rate_hz) / r).abs() > 0.01
        {
            findings.push(Finding {
                kind: FindingKind::RateMismatch,
                channel: None,
                count: 1,
                at_s: None,
                detail: format!(
                    "the rate given, {r} Hz, is not the time column's {} Hz; the rate given is used",
                    sig(c.rate_hz, 6)
                ),
            });
        }
    }
    let mut channels = Vec::new();
    for s in &series {
        let seg = s.segments.report(s.samples.len(), s.rate_hz);
        let name = Some(s.column.clone());
        // the clock's gaps are the same in every channel: said once
        if channels.is_empty()
            && let Some((total, longest, at)) = seg.gap_summary()
        {
            findings.push(Finding {
                kind: FindingKind::Gap,
                channel: None,
                count: seg.gaps.len(),
                at_s: seg.gaps.first().map(|g| g[0]),
                detail: format!(
                    "{} time gap(s), {} s in all, the longest {} s (at {} s); never bridged: no cluster spans one",
                    seg.gaps.len(),
                    sig(total, 4),
                    sig(longest, 4),
                    sig(at, 6)
                ),
            });
        }
        if seg.dropped_cells > 0 {
            let why = s
                .warnings
                .iter()
                .find(|w| w.contains("dropped"))
                .cloned()
                .unwrap_or_else(|| "bad cells".into());
            findings.push(Finding {
                kind: FindingKind::DroppedCells,
                channel: name.clone(),
                count: seg.dropped_cells,
                at_s: None,
                detail: why,
            });
        }
        let q = quantisation_step(&s.samples);
        if let Some(step) = q {
            findings.push(Finding {
                kind: FindingKind::Quantisation,
                channel: name.clone(),
                count: 1,
                at_s: None,
                detail: format!(
                    "the values move in steps of {} {}: rounding adds white rate noise of q/√12 = {} {} a sample, an angle random walk of q/√(12·fs) = {} {}",
                    sig(step, 4),
                    s.units,
                    sig(step / 12f64.sqrt(), 3),
                    s.units,
                    sig(step / (12.0 * s.rate_hz).sqrt(), 3),
                    s.units.term_unit(Term::N)
                ),
            });
        }
        if let Some((count, at, value)) = saturation(&s.samples) {
            findings.push(Finding {
                kind: FindingKind::Saturation,
                channel: name.clone(),
                count,
                at_s: Some(at as f64 / s.rate_hz),
                detail: format!(
                    "{count} sample(s) held at {} {} in runs of {SATURATION_RUN} or more, far beyond the noise: the sensor at its rail",
                    sig(value, 6),
                    s.units
                ),
            });
        }
        if let Some(m) = crate::core::preprocess::motion::moving(&s.samples) {
            findings.push(Finding {
                kind: FindingKind::Motion,
                channel: name.clone(),
                count: 1,
                at_s: None,
                detail: crate::core::preprocess::motion::motion_text(&m),
            });
        }
        findings.extend(short_for_terms(s));
        channels.push(ChannelInspect {
            column: s.column.clone(),
            samples: s.samples.len(),
            rate_hz: s.rate_hz,
            units: s.units,
            segments: seg,
            quantisation: q,
            warnings: s.warnings.clone(),
        });
    }
    let usable = findings.iter().all(|f| f.kind.information_only());
    Ok(InspectReport {
        path: path.display().to_string(),
        sources,
        topic: first.topic.clone(),
        clock: first.clock.clone(),
        channels,
        findings,
        usable,
    })
}

/// The grid step of quantised values (see the module's rule), from the first 2·10⁵ samples.
pub fn quantisation_step(y: &[f64]) -> Option<f64> {
    let head = &y[..y.len().min(200_000)];
    let mut v: Vec<f64> = head.to_vec();
    v.sort_by(f64::total_cmp);
    v.dedup();
    if v.len() < 3 || v.len() * 4 > head.len() {
        return None;
    }
    let gaps: Vec<f64> = v.windows(2).map(|w| w[1] - w[0]).collect();
    let q = gaps.iter().copied().fold(f64::INFINITY, f64::min);
    if !(q.is_finite() && q > 0.0) {
        return None;
    }
    let whole = gaps
        .iter()
        .filter(|g| {
            let k = *g / q;
            (k - k.round()).abs() < 1e-3 * k.max(1.0)
        })
        .count();
    (whole * 100 >= gaps.len() * 99).then_some(q)
}

/// Samples held at the largest or smallest value in runs of [`SATURATION_RUN`] or more, that
/// value beyond [`SATURATION_SIGMAS`] robust σ of the median: (count, first index, value).
pub fn saturation(y: &[f64]) -> Option<(usize, usize, f64)> {
    if y.len() < SATURATION_RUN * 2 {
        return None;
    }
    // the median and MAD from at most 2·10⁵ evenly spaced samples (no copy of a long log)
    let mut sorted: Vec<f64> = y
        .iter()
        .step_by(y.len().div_ceil(200_000))
        .copied()
        .collect();
    let mid = sorted.len() / 2;
    let (_, median, _) = sorted.select_nth_unstable_by(mid, f64::total_cmp);
    let median = *median;
    let mut dev: Vec<f64> = sorted.iter().map(|v| (v - median).abs()).collect();
    let (_, mad, _) = dev.select_nth_unstable_by(mid, f64::total_cmp);
    let sigma = 1.4826 * *mad;
    let (lo, hi) = y
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let mut best: Option<(usize, usize, f64)> = None;
    for extreme in [hi, lo] {
        if sigma > 0.0 && (extreme - median).abs() <= SATURATION_SIGMAS * sigma {
            continue;
        }
        let (mut count, mut first, mut run) = (0usize, None, 0usize);
        for (i, &v) in y.iter().enumerate() {
            if v == extreme {
                run += 1;
            } else {
                if run >= SATURATION_RUN {
                    count += run;
                    first.get_or_insert(i - run);
                }
                run = 0;
            }
        }
        if run >= SATURATION_RUN {
            count += run;
            first.get_or_insert(y.len() - run);
        }
        if let Some(f) = first
            && best.is_none_or(|b| count > b.0)
        {
            best = Some((count, f, extreme));
        }
    }
    best
}

/// The terms of the log's own five-term fit that its length cannot resolve (the planner's
/// answer on those terms at the kept length), each with the length it needs.
fn short_for_terms(s: &Series) -> Vec<Finding> {
    let Ok(rep) = crate::core::noise::allan_report(s, &AllanSettings::default()) else {
        return vec![];
    };
    let Some(fit) = rep.noise.fit else {
        return vec![];
    };
    let mut terms = Terms::default();
    for e in fit.iter() {
        if let Some(v) = e.value.filter(|v| *v > 0.0) {
            terms = terms.with(e.term, v);
        }
    }
    let spec = TheorySpec {
        terms,
        rate_hz: s.rate_hz,
        duration_s: rep.allan.segments.kept_s,
        ..TheorySpec::default()
    };
    let mut out = Vec::new();
    for t in [Term::N, Term::B, Term::K, Term::R] {
        if terms[t] <= 0.0 {
            continue;
        }
        let resolved = planner::precision(&spec, t, spec.duration_s)
            .is_some_and(|p| p.meets(Target::Resolved));
        if resolved {
            continue;
        }
        let needs = planner::plan(&spec, t, Target::Resolved)
            .ok()
            .and_then(|p| p.duration_s);
        out.push(Finding {
            kind: FindingKind::ShortForTerm,
            channel: Some(s.column.clone()),
            count: 1,
            at_s: None,
            detail: match needs {
                Some(d) => format!(
                    "{} is not resolved by {} s of data; the planner, on this log's terms, asks for {} s",
                    t.name(),
                    sig(spec.duration_s, 4),
                    sig(d, 3)
                ),
                None => format!(
                    "{} is not resolved by {} s of data, and no length the planner tries resolves it",
                    t.name(),
                    sig(spec.duration_s, 4)
                ),
            },
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::simulate::Rng;

    #[test]
    fn each_kind_is_named_as_its_json() {
        use FindingKind::*;
        for k in [
            Gap,
            BackwardStamp,
            RepeatedStamp,
            DroppedCells,
            Saturation,
            RateMismatch,
            Motion,
            Quantisation,
            ShortForTerm,
        ] {
            assert_eq!(serde_json::to_value(k).unwrap(), k.name());
        }
    }

    #[test]
    fn quantised_values_and_a_rail_are_found_and_plain_noise_is_not() {
        let mut rng = Rng::new(4);
        let y: Vec<f64> = (0..50_000).map(|_| rng.normal()).collect();
        assert_eq!(quantisation_step(&y), None);
        assert_eq!(saturation(&y), None);
        let q: Vec<f64> = y.iter().map(|v| (v / 0.05).round() * 0.05).collect();
        let step = quantisation_step(&q).unwrap();
        assert!((step - 0.05).abs() < 1e-9, "{step}");
        assert_eq!(saturation(&q), None);
        let mut rail = q.clone();
        for v in &mut rail[1000..1040] {
            *v = 300.0;
        }
        assert_eq!(saturation(&rail), Some((40, 1000, 300.0)));
    }
}
