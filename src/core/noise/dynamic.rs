//! The dynamic Allan deviation: the overlapping Allan (or overlapping Hadamard) deviation in a
//! window of W seconds sliding by S, as a time × τ matrix, each cell with its 68 % interval, and
//! the N and B read off each window by the slope rules — what shows a warm-up, a noise level
//! that moves, a bias that steps (Stable32's and SigmaTau.jl's DAVAR; issue 33, part 1).
//!
//! ## Method
//! x is the cumulative sum of the mean-removed samples (the estimators' phase). At cluster size m
//! the terms are d_k = x_{k+2m} − 2x_{k+m} + x_k (Hadamard: x_{k+3m} − 3x_{k+2m} + 3x_{k+m} − x_k),
//! a term valid where its samples k … k + 2m − 1 (3m − 1) lie in one contiguous piece of the
//! series ([`crate::core::segments::Segments::pieces`]: no term across a gap, an exclusion or a
//! dropped cell). Their squares and counts are summed once into prefix sums (Neumaier's
//! compensation), so that the sum of window j — the terms whose samples lie in its W·fs grid
//! cells — is a difference of two prefix sums: O(n) per τ for the whole matrix, not one
//! analysis per window. σ²(t_j, τ) = Σ d_k² / (2 m² K) (Hadamard: 6 m² K), K the terms in the
//! window; a window is the estimator run on its slice (tested to 1e-12).
//!
//! τ: octave m = 2^k up to W/4 (at least four clusters in a window, as Stable32). Each cell's
//! EDF is Greenhall's for the noise type the whole log shows at that τ (the null hypothesis the
//! change detection tests: the noise does not change) and the window's K + 2m phase points; the
//! interval the chi-square one at 68.3 %. N and B per window are the read-off rules'
//! ([`crate::core::noise::fit::read_slopes_of`]): B unresolved — its value the bound — where a
//! window's minimum sits at the end of its τ range.
//!
//! Defaults: W = the log's length / 8, S = W / 2 (SigmaTau.jl's). Windows are laid from the
//! first sample every S while a whole window fits; `t_center_s[j]` is the middle of window j,
//! in seconds from the first sample.

use crate::core::allan::family::FamilyEstimator;
use crate::core::allan::{self, Estimator, edf};
use crate::core::log::Series;
use crate::core::noise::fit::{CurvePoint, read_slopes_of};
use crate::core::units::Term;
use serde::{Deserialize, Serialize};

/// The deviation in each window.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum DynamicEstimator {
    /// overlapping Allan
    #[default]
    Oadev,
    /// overlapping Hadamard (insensitive to a linear drift of the rate)
    Ohdev,
}

impl std::str::FromStr for DynamicEstimator {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "oadev" => Ok(DynamicEstimator::Oadev),
            "ohdev" => Ok(DynamicEstimator::Ohdev),
            _ => Err(format!("{s:?}: the dynamic estimator is oadev or ohdev")),
        }
    }
}

impl std::fmt::Display for DynamicEstimator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            DynamicEstimator::Oadev => "oadev",
            DynamicEstimator::Ohdev => "ohdev",
        })
    }
}

impl DynamicEstimator {
    /// the difference order: 2 (Allan) or 3 (Hadamard)
    fn order(self) -> usize {
        match self {
            DynamicEstimator::Oadev => 2,
            DynamicEstimator::Ohdev => 3,
        }
    }
    /// the binomial weights of the phase difference
    fn weights(self) -> &'static [f64] {
        match self {
            DynamicEstimator::Oadev => &[1.0, -2.0, 1.0],
            DynamicEstimator::Ohdev => &[-1.0, 3.0, -3.0, 1.0],
        }
    }
    /// σ² = Σ d² / (divisor · m² · K)
    fn divisor(self) -> f64 {
        match self {
            DynamicEstimator::Oadev => 2.0,
            DynamicEstimator::Ohdev => 6.0,
        }
    }
}

/// The window, the step and the estimator (None: the defaults, W = length/8, S = W/2), and the
/// warm-up test's window (None: [`WARMUP_WINDOW_FRACTION`] of the log; its step a quarter of it).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DynamicOptions {
    pub window_s: Option<f64>,
    pub step_s: Option<f64>,
    pub estimator: DynamicEstimator,
    pub warmup_window_s: Option<f64>,
}

/// The warm-up test's default window as a fraction of the log: 1/64 (112 s of a 2 h log, the
/// size its rates were measured at: `examples/dynamic_false_alarms.rs`, 120 s every 30 s). The
/// test needs windows much shorter than the warm-up's settling and a second half holding many
/// of them; the heat map's window (an eighth of the log) is far too long for that.
pub const WARMUP_WINDOW_FRACTION: f64 = 1.0 / 64.0;

/// The warm-up of a series by the default rule ([`warmup`] with the window `window_s`, or
/// [`WARMUP_WINDOW_FRACTION`] of the log, stepped by a quarter of it, at [`CHANGE_ALPHA`]):
/// what `--exclude-warmup` leaves out and the window offers with one click.
pub fn warmup_of(series: &Series, window_s: Option<f64>) -> Option<Warmup> {
    let fs = series.rate_hz;
    let n = series.samples.len();
    if !(fs.is_finite() && fs > 0.0) {
        return None;
    }
    let w_s = window_s.unwrap_or(n as f64 / fs * WARMUP_WINDOW_FRACTION);
    if !(w_s.is_finite() && w_s > 0.0) {
        return None;
    }
    let w = ((w_s * fs).round() as usize).max(8);
    warmup(series, w, (w / 4).max(1), CHANGE_ALPHA)
}

/// One window's value of a term, with its 68 % interval (None: not read off that window).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct TrackPoint {
    pub value: Option<f64>,
    pub lo: Option<f64>,
    pub hi: Option<f64>,
    /// the value is a bound (the read-off could not resolve the term in this window)
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub bound: bool,
}

/// `gyrolab dynamic --json`'s `dynamic`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct DynamicAllan {
    pub window_s: f64,
    pub step_s: f64,
    pub estimator: DynamicEstimator,
    /// the rate unit of every value
    pub unit: String,
    /// the middle of each window, s from the first sample
    pub t_center_s: Vec<f64>,
    /// τ of each column, s
    pub taus: Vec<f64>,
    /// σ(t, τ): one row per window, one column per τ (null where the window holds no term)
    pub values: Vec<Vec<Option<f64>>>,
    pub lo: Vec<Vec<Option<f64>>>,
    pub hi: Vec<Vec<Option<f64>>>,
    /// the whole log's deviation at the same τ (what the heat map divides by)
    pub whole: Vec<Option<f64>>,
    /// N and B read off each window, in `n_unit` and `b_unit`
    pub n_track: Vec<TrackPoint>,
    pub b_track: Vec<TrackPoint>,
    pub n_unit: String,
    pub b_unit: String,
    /// the time ranges where N or B differs from the log's typical window ([`changes`], with
    /// [`CHANGE_ALPHA`] and [`MIN_RELEVANT_CHANGE`])
    pub changes: Vec<Change>,
    /// the bias's warm-up at the log's start, if it has one ([`warmup`])
    pub warmup: Option<Warmup>,
    /// the paper's run test in each window ([`window_run_tests`]; None for a log with gaps or
    /// exclusions, or windows too short for it)
    #[serde(default)]
    pub run_tests: Option<WindowRunTests>,
}

/// The run test in each window, beside the paper's one for the whole log: each window's
/// samples cut into [`WINDOW_RUN_SEGMENTS`] segments, their variances' runs about the median
/// counted against the exact run distribution at `alpha`. A per-window diagnostic: on a
/// stationary log about `alpha` of the windows are flagged (measured:
/// `examples/dynamic_false_alarms.rs`), which is why it decides nothing on its own.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct WindowRunTests {
    pub segments: usize,
    pub alpha: f64,
    /// per window: the runs counted (None where the window could not be tested)
    pub runs: Vec<Option<usize>>,
    /// per window: whether the runs lie inside the acceptance bounds
    pub stationary: Vec<Option<bool>>,
    /// the windows flagged, of those tested
    pub flagged: usize,
    pub tested: usize,
}

/// The segments of each window's run test (the paper's whole-log test uses 20 too).
pub const WINDOW_RUN_SEGMENTS: usize = 20;

/// The run test ([`crate::core::timeseries::stationarity::run_test`], median threshold) in
/// each window of `w` samples starting every `step`, at `alpha` per window; None for a series
/// with gaps or windows under two samples a segment.
pub fn window_run_tests(
    series: &Series,
    w: usize,
    step: usize,
    alpha: f64,
) -> Option<WindowRunTests> {
    use crate::core::timeseries::stationarity::{Threshold, run_test};
    let y = &series.samples;
    if !series.segments.is_contiguous() || w < 2 * WINDOW_RUN_SEGMENTS || step == 0 {
        return None;
    }
    use rayon::prelude::*;
    let starts: Vec<usize> = (0..)
        .map(|j| j * step)
        .take_while(|a| a + w <= y.len())
        .collect();
    let tests: Vec<Option<(usize, bool)>> = starts
        .par_iter()
        .map(|&a| {
            run_test(&y[a..a + w], WINDOW_RUN_SEGMENTS, alpha, Threshold::Median)
                .ok()
                .map(|r| (r.runs, r.stationary))
        })
        .collect();
    let tested = tests.iter().flatten().count();
    Some(WindowRunTests {
        segments: WINDOW_RUN_SEGMENTS,
        alpha,
        runs: tests.iter().map(|t| t.map(|t| t.0)).collect(),
        stationary: tests.iter().map(|t| t.map(|t| t.1)).collect(),
        flagged: tests.iter().flatten().filter(|t| !t.1).count(),
        tested,
    })
}

/// A warm-up found at the start of a log: the bias drifts from window to window more than the
/// noise lets it, and then stops.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Warmup {
    /// where it ends, s from the first sample: the boundary of the last pair of adjacent windows
    /// whose means differ beyond the threshold
    pub end_s: f64,
    /// the Allan deviation at the window, from the log's second half (rate unit)
    pub sigma_w: f64,
    /// the threshold on a difference of adjacent window means: z · √2 · sigma_w
    pub threshold: f64,
    pub z: f64,
    /// the test's window and step, s
    pub window_s: f64,
    pub step_s: f64,
    /// the exclusion that leaves it out (`--exclude`'s syntax)
    pub suggested_exclusion: String,
}

/// The family-wise false-alarm rate of the change detection over a log's windows (Holm's
/// step-down over the windows' tests).
pub const CHANGE_ALPHA: f64 = 0.05;
/// The smallest change of N or B worth flagging, relative: at 10⁵ EDF a 1 % drift is
/// significant and irrelevant.
pub const MIN_RELEVANT_CHANGE: f64 = 0.10;

/// A stretch where a term differs from the log's typical window.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Change {
    /// "N" or "B"
    pub term: String,
    /// where the change is half made (the first flagged window past half the change's ratio,
    /// its centre), s from the first sample
    pub from_s: f64,
    /// where it is last more than half made (the log's end if the change lasts)
    pub to_s: f64,
    /// the flagged windows' median value over the reference
    pub ratio: f64,
    /// the windows flagged
    pub windows: usize,
}

/// What `gyrolab dynamic --json` prints (schema `dynamic`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct DynamicReport {
    pub input: crate::core::noise::InputInfo,
    pub dynamic: DynamicAllan,
}

/// The report of a series.
pub fn dynamic_report(
    series: &Series,
    opts: &DynamicOptions,
) -> Result<DynamicReport, DynamicError> {
    Ok(DynamicReport {
        input: crate::core::noise::InputInfo::of(series),
        dynamic: dynamic_allan(series, opts)?,
    })
}

/// Errors of the dynamic deviation.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum DynamicError {
    #[error("the window must be a positive number of seconds, got {0}")]
    BadWindow(f64),
    #[error("the step must be a positive number of seconds, got {0}")]
    BadStep(f64),
    #[error(
        "a window of {window_s} s holds {samples} samples: at least 8 are needed (two clusters of four at the shortest τ)"
    )]
    WindowTooShort { window_s: f64, samples: usize },
    #[error("a window of {window_s} s is longer than the log ({log_s} s)")]
    WindowTooLong { window_s: f64, log_s: f64 },
    #[error("a step of {step_s} s is longer than the log ({log_s} s): one window at most")]
    StepTooLong { step_s: f64, log_s: f64 },
    #[error("the sample rate must be positive, got {0}")]
    BadRate(f64),
    #[error("the series holds a value that is not finite")]
    NotFinite,
}

/// The window and step `opts` ask for on `series`, the defaults filled in: W = the log's span
/// (its time grid, gaps included) / 8, S = W / 2 (not yet checked: [`dynamic_allan`] refuses
/// what cannot be).
pub fn window_and_step(series: &Series, opts: &DynamicOptions) -> (f64, f64) {
    let n = series.samples.len();
    let log_s = series.segments.grid_len(n).max(n as u64) as f64 / series.rate_hz;
    let window_s = opts.window_s.unwrap_or(log_s / 8.0);
    (window_s, opts.step_s.unwrap_or(window_s / 2.0))
}

/// Neumaier-compensated running sums.
fn prefix_sums(v: impl Iterator<Item = f64>, n: usize) -> Vec<f64> {
    let mut out = Vec::with_capacity(n + 1);
    out.push(0.0);
    let (mut s, mut c) = (0.0f64, 0.0f64);
    for x in v {
        let t = s + x;
        if s.abs() >= x.abs() {
            c += (s - t) + x;
        } else {
            c += (x - t) + s;
        }
        s = t;
        out.push(s + c);
    }
    out
}

/// One cell: σ and its interval.
type Cell = (Option<f64>, Option<f64>, Option<f64>);

/// The dynamic deviation of a series (its segment mask honoured).
pub fn dynamic_allan(series: &Series, opts: &DynamicOptions) -> Result<DynamicAllan, DynamicError> {
    let y = &series.samples;
    let fs = series.rate_hz;
    if !(fs.is_finite() && fs > 0.0) {
        return Err(DynamicError::BadRate(fs));
    }
    if y.iter().any(|v| !v.is_finite()) {
        return Err(DynamicError::NotFinite);
    }
    let n = y.len();
    let mask = &series.segments;
    let cells = mask.grid_len(n).max(n as u64) as usize;
    let log_s = cells as f64 / fs;
    let (window_s, step_s) = window_and_step(series, opts);
    if !(window_s.is_finite() && window_s > 0.0) {
        return Err(DynamicError::BadWindow(window_s));
    }
    let w = (window_s * fs).round() as usize;
    if w < 8 {
        return Err(DynamicError::WindowTooShort {
            window_s,
            samples: w,
        });
    }
    if w > cells {
        return Err(DynamicError::WindowTooLong { window_s, log_s });
    }
    if !(step_s.is_finite() && step_s > 0.0) {
        return Err(DynamicError::BadStep(step_s));
    }
    if step_s > log_s {
        return Err(DynamicError::StepTooLong { step_s, log_s });
    }
    let step = ((step_s * fs).round() as usize).max(1);
    let est = opts.estimator;
    let order = est.order();
    // octave m up to W/4
    let ms: Vec<usize> = (0..)
        .map(|k| 1usize << k)
        .take_while(|m| *m <= w / 4)
        .collect();
    // the phase of the mean-removed samples, each sample's grid cell, each one's piece
    let x = allan::phase(y);
    // a contiguous series needs no tables: sample i is grid cell i, and one piece ends at n
    let contiguous = mask.is_contiguous();
    let (pos, piece_end): (Vec<u64>, Vec<usize>) = if contiguous {
        (Vec::new(), Vec::new())
    } else {
        let grid = mask.grid_map(n);
        let mut piece_end = vec![0usize; n];
        for r in mask.pieces(n) {
            for e in &mut piece_end[r.clone()] {
                *e = r.end;
            }
        }
        ((0..n).map(|i| grid.position(i)).collect(), piece_end)
    };
    // the windows: grid cells [c_j, c_j + w)
    let starts: Vec<usize> = (0..)
        .map(|j| j * step)
        .take_while(|c| c + w <= cells)
        .collect();
    let t_center_s: Vec<f64> = starts
        .iter()
        .map(|c| (*c as f64 + w as f64 / 2.0) / fs)
        .collect();
    // the whole log's noise type at each m (the EDF's), and its deviation
    let whole_curve = whole_log(series, est, &ms);
    let tau0 = 1.0 / fs;
    let columns: Vec<Vec<Cell>> = {
        use rayon::prelude::*;
        ms.par_iter()
            .enumerate()
            .map(|(col, &m)| {
                let span = order * m; // samples a term uses
                let wts = est.weights();
                let valid = |k: usize| k + span <= n && (contiguous || k + span <= piece_end[k]);
                let d2 = (0..n).map(|k| {
                    if valid(k) {
                        let d: f64 = wts.iter().enumerate().map(|(i, c)| c * x[k + i * m]).sum();
                        d * d
                    } else {
                        0.0
                    }
                });
                let sums = prefix_sums(d2, n);
                // the valid terms before each k (a contiguous series: every k ≤ n − span)
                let counts: Vec<u32> = if contiguous {
                    Vec::new()
                } else {
                    std::iter::once(0)
                        .chain((0..n).scan(0u32, |c, k| {
                            *c += u32::from(valid(k));
                            Some(*c)
                        }))
                        .collect()
                };
                let alpha = whole_curve.alpha.get(col).copied().flatten();
                starts
                    .iter()
                    .map(|&c| {
                        // terms k with pos(k) ≥ c and pos(k) + span ≤ c + w
                        let (lo, hi) = if contiguous {
                            (c.min(n), (c + w + 1).saturating_sub(span).min(n))
                        } else {
                            (
                                pos.partition_point(|p| (*p as usize) < c),
                                pos.partition_point(|p| (*p as usize) + span <= c + w),
                            )
                        };
                        let hi = hi.max(lo);
                        let k_terms = if contiguous {
                            hi - lo
                        } else {
                            (counts[hi] - counts[lo]) as usize
                        };
                        if k_terms == 0 {
                            return (None, None, None);
                        }
                        let var = (sums[hi] - sums[lo]).max(0.0)
                            / (est.divisor() * (m * m) as f64 * k_terms as f64);
                        let dev = var.sqrt();
                        let (l, h) = alpha
                            .and_then(|a| {
                                edf::edf_greenhall_d(
                                    a,
                                    order as u32,
                                    m,
                                    k_terms + span,
                                    false,
                                    true,
                                )
                                .map(|e| edf::chi2_interval(dev, e, edf::ONE_SIGMA))
                            })
                            .map_or((None, None), |(l, h)| (Some(l), Some(h)));
                        (Some(dev), l, h)
                    })
                    .collect()
            })
            .collect()
    };
    let rows = starts.len();
    let cell = |j: usize, c: usize| columns[c][j];
    let values: Vec<Vec<Option<f64>>> = (0..rows)
        .map(|j| (0..ms.len()).map(|c| cell(j, c).0).collect())
        .collect();
    let lo: Vec<Vec<Option<f64>>> = (0..rows)
        .map(|j| (0..ms.len()).map(|c| cell(j, c).1).collect())
        .collect();
    let hi: Vec<Vec<Option<f64>>> = (0..rows)
        .map(|j| (0..ms.len()).map(|c| cell(j, c).2).collect())
        .collect();
    let taus: Vec<f64> = ms.iter().map(|m| *m as f64 * tau0).collect();
    let how = match est {
        DynamicEstimator::Oadev => crate::core::noise::fit::ALLAN_READ_OFF,
        DynamicEstimator::Ohdev => crate::core::noise::family::read_off(FamilyEstimator::Ohdev)
            .unwrap_or(crate::core::noise::fit::ALLAN_READ_OFF),
    };
    let (mut n_track, mut b_track) = (Vec::with_capacity(rows), Vec::with_capacity(rows));
    for j in 0..rows {
        let pts: Vec<CurvePoint> = (0..ms.len())
            .filter_map(|c| {
                values[j][c].map(|v| CurvePoint {
                    tau: taus[c],
                    value: v,
                    lo: lo[j][c],
                    hi: hi[j][c],
                })
            })
            .collect();
        let r = read_slopes_of(&pts, series.units, &how);
        let track = |t: Term| {
            r.terms
                .get(t)
                .map(|e| TrackPoint {
                    value: e.value,
                    lo: e.lo,
                    hi: e.hi,
                    bound: e.value.is_some() && e.lo.is_none(),
                })
                .unwrap_or(TrackPoint {
                    value: None,
                    lo: None,
                    hi: None,
                    bound: false,
                })
        };
        n_track.push(track(Term::N));
        b_track.push(track(Term::B));
    }
    Ok(DynamicAllan {
        window_s: w as f64 / fs,
        step_s: step as f64 / fs,
        estimator: est,
        unit: series.units.symbol().to_string(),
        t_center_s,
        taus,
        values,
        lo,
        hi,
        whole: whole_curve.dev,
        n_track,
        b_track,
        n_unit: series.units.term_unit(Term::N),
        b_unit: series.units.term_unit(Term::B),
        changes: Vec::new(),
        warmup: None,
        run_tests: window_run_tests(series, w, step, CHANGE_ALPHA),
    })
    .map(|mut d| {
        let end = log_s;
        d.changes = changes(
            &d.t_center_s,
            &d.n_track,
            "N",
            end,
            CHANGE_ALPHA,
            MIN_RELEVANT_CHANGE,
        );
        d.changes.extend(changes(
            &d.t_center_s,
            &d.b_track,
            "B",
            end,
            CHANGE_ALPHA,
            MIN_RELEVANT_CHANGE,
        ));
        d.warmup = warmup_of(series, opts.warmup_window_s);
        d
    })
}

/// The warm-up of a log's bias, by adjacent windows' means: the means of the windows starting at
/// a and a + W differ by d(a), whose variance for any stationary noise — white, flicker, random
/// walk alike — is 2σ²_A(W), the Allan variance at τ = W being by definition half the mean
/// squared difference of adjacent W-means. σ_A(W) is taken from the log's second half
/// (every start, overlapping), where a warm-up is over; the pairs of the first half are tested at
/// |d| > z·√2·σ_A(W), z Student's t quantile (the non-overlapping differences' degrees of
/// freedom, since σ_A(W) is estimated), two-sided, Bonferroni over those pairs at family-wise
/// level `alpha` (so a stationary log shows a warm-up at most about that often). A warm-up
/// starts at the log's start: the first exceeding pair must begin within the first window, and
/// the warm-up runs on while the next exceeding pair begins within one window of the last (a
/// drift that sinks into the noise crosses the threshold on and off for a while); it ends at the
/// boundary of the last pair of that run. A bias event later in the log (a step, a burst) is
/// not a warm-up and is left to the change detection. A log with gaps or dropped cells: not
/// tested (None).
pub fn warmup(series: &Series, w: usize, step: usize, alpha: f64) -> Option<Warmup> {
    use statrs::distribution::{ContinuousCDF, StudentsT};
    let y = &series.samples;
    let n = y.len();
    if !series.segments.is_contiguous() || w == 0 || n < 8 * w {
        return None;
    }
    let fs = series.rate_hz;
    let mu = crate::core::allan::mean(y);
    let p = prefix_sums(y.iter().map(|v| v - mu), n);
    let mean = |a: usize| (p[a + w] - p[a]) / w as f64;
    // σ_A(W) from the second half's non-overlapping blocks
    let blocks: Vec<f64> = (n / 2..)
        .step_by(w)
        .take_while(|a| a + w <= n)
        .map(mean)
        .collect();
    if blocks.len() < 4 {
        return None;
    }
    // the overlapping estimate over every start of the second half; its degrees of freedom
    // taken, conservatively, as the non-overlapping differences'
    let starts: Vec<usize> = (n / 2..).take_while(|a| a + 2 * w <= n).collect();
    let avar = starts
        .iter()
        .map(|&a| (mean(a + w) - mean(a)).powi(2))
        .sum::<f64>()
        / (2.0 * starts.len().max(1) as f64);
    let sigma_w = avar.sqrt();
    let dof = (blocks.len() - 1) as f64;
    let pairs: Vec<usize> = (0..)
        .map(|j| j * step.max(1))
        .take_while(|a| a + 2 * w <= n / 2 + w)
        .collect();
    if pairs.is_empty() || sigma_w.is_nan() || sigma_w <= 0.0 {
        return None;
    }
    // Student's t with those degrees of freedom: σ_A(W) is itself estimated
    let t = StudentsT::new(0.0, 1.0, dof).ok()?;
    let z = t.inverse_cdf(1.0 - alpha / (2.0 * pairs.len() as f64));
    let threshold = z * std::f64::consts::SQRT_2 * sigma_w;
    let mut exceeding = pairs
        .iter()
        .copied()
        .filter(|&a| (mean(a + w) - mean(a)).abs() > threshold);
    let first = exceeding.next().filter(|a| *a < w)?;
    let last = exceeding
        .take_while({
            let mut prev = first;
            move |&a| {
                let near = a <= prev + w;
                prev = a;
                near
            }
        })
        .last()
        .unwrap_or(first);
    let end_s = (last + w) as f64 / fs;
    Some(Warmup {
        end_s,
        sigma_w,
        threshold,
        z,
        window_s: w as f64 / fs,
        step_s: step.max(1) as f64 / fs,
        suggested_exclusion: format!("0:{}", crate::core::units::sig(end_s, 6)),
    })
}

/// A track's reference, what [`changes`] compares each window with: the median of the windows
/// that resolve the term (the geometric mean of the middle two for an even count); None with
/// fewer than three.
pub fn track_reference(track: &[TrackPoint]) -> Option<f64> {
    let mut vals: Vec<f64> = track
        .iter()
        .filter(|p| !p.bound)
        .filter_map(|p| match (p.value, p.lo, p.hi) {
            (Some(v), Some(l), Some(h)) if v > 0.0 && l > 0.0 && h > l => Some(v),
            _ => None,
        })
        .collect();
    if vals.len() < 3 {
        return None;
    }
    vals.sort_by(f64::total_cmp);
    let k = vals.len();
    Some(if k % 2 == 1 {
        vals[k / 2]
    } else {
        (vals[k / 2 - 1] * vals[k / 2]).sqrt()
    })
}

/// The windows where a term's track differs from its reference — the median over the windows
/// that resolve it (the typical window: a change that lasts under half the log does not move
/// it) — beyond the window's own interval *and* by more than `min_change`: each window's test
/// is z = ln(v / ref) / s, s = ln(hi / lo) / 2 (its 68 % interval as one σ in log), two-sided;
/// the windows' p-values go through Holm's step-down at family-wise level `alpha` (valid however
/// the overlapping windows correlate). Runs of consecutive flagged windows are one change, from
/// the first window past half its median ratio (in log) to the last.
pub fn changes(
    t_center_s: &[f64],
    track: &[TrackPoint],
    term: &str,
    log_end_s: f64,
    alpha: f64,
    min_change: f64,
) -> Vec<Change> {
    use statrs::distribution::{ContinuousCDF, Normal};
    let Ok(norm) = Normal::new(0.0, 1.0) else {
        return vec![];
    };
    let resolved: Vec<(usize, f64, f64)> = track
        .iter()
        .enumerate()
        .filter(|(_, p)| !p.bound)
        .filter_map(|(j, p)| match (p.value, p.lo, p.hi) {
            (Some(v), Some(l), Some(h)) if v > 0.0 && l > 0.0 && h > l => {
                Some((j, v, (h / l).ln() / 2.0))
            }
            _ => None,
        })
        .collect();
    let Some(reference) = track_reference(track) else {
        return vec![];
    };
    let k = resolved.len();
    // Holm: the p-values ascending, the i-th (0-based) significant while p ≤ α/(k − i)
    let mut tests: Vec<(usize, f64, f64)> = resolved
        .iter()
        .map(|&(j, v, s)| {
            let z = (v / reference).ln() / s;
            (j, v, 2.0 * (1.0 - norm.cdf(z.abs())))
        })
        .collect();
    tests.sort_by(|a, b| a.2.total_cmp(&b.2));
    let mut flagged = vec![false; track.len()];
    for (i, &(j, v, p)) in tests.iter().enumerate() {
        if p > alpha / (k - i) as f64 {
            break;
        }
        if (v / reference - 1.0).abs() > min_change {
            flagged[j] = true;
        }
    }
    let mut out = Vec::new();
    let mut j = 0;
    while j < track.len() {
        if !flagged[j] {
            j += 1;
            continue;
        }
        let start = j;
        while j < track.len() && flagged[j] {
            j += 1;
        }
        let group: Vec<usize> = (start..j).collect();
        let mut ratios: Vec<f64> = group
            .iter()
            .filter_map(|i| track[*i].value.map(|v| v / reference))
            .collect();
        ratios.sort_by(f64::total_cmp);
        let ratio = ratios[ratios.len() / 2];
        let half = ratio.ln().abs() / 2.0;
        let past: Vec<usize> = group
            .iter()
            .copied()
            .filter(|i| {
                track[*i]
                    .value
                    .is_some_and(|v| (v / reference).ln().abs() >= half)
            })
            .collect();
        let (Some(&a), Some(&b)) = (past.first(), past.last()) else {
            continue;
        };
        out.push(Change {
            term: term.into(),
            from_s: t_center_s[a],
            to_s: if b + 1 == track.len() {
                log_end_s
            } else {
                t_center_s[b]
            },
            ratio,
            windows: group.len(),
        });
    }
    out
}

/// The whole log's deviation and noise type at each m.
struct Whole {
    dev: Vec<Option<f64>>,
    alpha: Vec<Option<i32>>,
}

fn whole_log(series: &Series, est: DynamicEstimator, ms: &[usize]) -> Whole {
    let n = series.samples.len();
    let runs = series.segments.runs(n);
    let opts = allan::AllanOptions {
        estimator: Estimator::Overlapping,
        grid: allan::TauGrid::Octave,
        confidence: edf::ONE_SIGMA,
    };
    let curve = if series.segments.is_contiguous() {
        allan::allan_deviation(&series.samples, series.rate_hz, series.units, &opts)
    } else {
        allan::allan_deviation_runs(&series.samples, &runs, series.rate_hz, series.units, &opts)
    }
    .ok();
    let at = |m: usize| {
        curve
            .as_ref()
            .and_then(|c| c.points.iter().find(|p| p.m == m))
    };
    let dev = match est {
        DynamicEstimator::Oadev => ms.iter().map(|m| at(*m).map(|p| p.adev)).collect(),
        DynamicEstimator::Ohdev => {
            // a series in runs: each run alone, pooled, dropped cells by the fill rule
            let pts = if series.segments.is_contiguous() {
                crate::core::allan::family::family_deviation(
                    &series.samples,
                    1.0 / series.rate_hz,
                    FamilyEstimator::Ohdev,
                    ms,
                )
            } else {
                crate::core::noise::family::deviations_filled(
                    std::borrow::Cow::Borrowed(&series.samples),
                    &series.segments,
                    crate::core::segments::FillRule::default(),
                    series.rate_hz,
                    series.units,
                    &[FamilyEstimator::Ohdev],
                    ms,
                )
                .into_iter()
                .next()
                .map(|d| d.points)
                .unwrap_or_default()
            };
            ms.iter()
                .map(|m| pts.iter().find(|p| p.m == *m).map(|p| p.value))
                .collect()
        }
    };
    Whole {
        dev,
        alpha: ms.iter().map(|m| at(*m).map(|p| p.alpha)).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::units::Unit;

    fn series(y: Vec<f64>, fs: f64) -> Series {
        Series::from_samples(y, fs, Unit::DegPerS, "test")
    }

    /// The run test in each window is the paper's test on its slice; a window whose second half
    /// is twice as noisy as its first is flagged, and on white noise about `alpha` of the windows
    /// are (the exact test is conservative: at most α, up to the sampling of 60 windows).
    #[test]
    fn each_windows_run_test_is_the_test_on_its_slice() {
        use crate::core::timeseries::stationarity::{Threshold, run_test};
        let mut rng = crate::core::simulate::Rng::new(21);
        let y: Vec<f64> = (0..64_000).map(|_| rng.normal()).collect();
        let s = series(y.clone(), 10.0);
        let t = window_run_tests(&s, 4000, 1000, 0.05).unwrap();
        assert_eq!(t.tested, 61);
        for (j, r) in t.runs.iter().enumerate() {
            let direct =
                run_test(&y[j * 1000..j * 1000 + 4000], 20, 0.05, Threshold::Median).unwrap();
            assert_eq!(*r, Some(direct.runs));
            assert_eq!(t.stationary[j], Some(direct.stationary));
        }
        assert!(t.flagged <= 8, "{} of {}", t.flagged, t.tested);
        // the noise doubles in the middle of window 10 (samples 10 000 … 14 000)
        let z: Vec<f64> = y
            .iter()
            .enumerate()
            .map(|(i, v)| if i >= 12_000 { 2.0 * v } else { *v })
            .collect();
        let t = window_run_tests(&series(z, 10.0), 4000, 1000, 0.05).unwrap();
        assert_eq!(t.stationary[10], Some(false), "{:?}", t.runs);
        // a log with a gap is not tested
        let mut g = series(y, 10.0);
        g.segments = crate::core::segments::Segments::with_gaps(
            64_000,
            &[crate::core::segments::Gap {
                before: 30_000,
                missing: 1000,
            }],
        );
        assert!(window_run_tests(&g, 4000, 1000, 0.05).is_none());
    }

    /// The whole log's OHDEV (what the heat map divides by) honours the mask: a jump of the
    /// bias across a gap moves no value, where across no gap it would dominate.
    #[test]
    fn the_whole_logs_hadamard_deviation_takes_no_difference_across_a_gap() {
        use crate::core::segments::{Gap, Segments};
        let mut rng = crate::core::simulate::Rng::new(3);
        let y: Vec<f64> = (0..6000).map(|_| rng.normal()).collect();
        let jumped: Vec<f64> = y
            .iter()
            .enumerate()
            .map(|(i, v)| if i >= 3000 { v + 50.0 } else { *v })
            .collect();
        let gapped = |v: Vec<f64>| {
            let mut s = series(v, 1.0);
            s.segments = Segments::with_gaps(
                6000,
                &[Gap {
                    before: 3000,
                    missing: 10,
                }],
            );
            s
        };
        let opts = DynamicOptions {
            window_s: Some(1000.0),
            step_s: Some(500.0),
            estimator: DynamicEstimator::Ohdev,
            ..Default::default()
        };
        let a = dynamic_allan(&gapped(y.clone()), &opts).unwrap().whole;
        let b = dynamic_allan(&gapped(jumped.clone()), &opts).unwrap().whole;
        for (x, z) in a.iter().zip(&b) {
            let (x, z) = (x.unwrap(), z.unwrap());
            assert!((x / z - 1.0).abs() < 1e-9, "{x} {z}");
        }
        // without the gap the jump is in the differences
        let c = dynamic_allan(&series(jumped, 1.0), &opts).unwrap().whole;
        let last = a.len() - 1;
        assert!(c[last].unwrap() > 10.0 * a[last].unwrap(), "{c:?} {a:?}");
    }

    /// Each window's OADEV and OHDEV are the estimators run on its slice.
    #[test]
    fn each_window_is_the_estimator_on_its_slice() {
        let mut rng = crate::core::simulate::Rng::new(4);
        let mut w = 0.0;
        let y: Vec<f64> = (0..5000)
            .map(|i| {
                w += 0.02 * rng.normal();
                0.3 + rng.normal() * if i > 3000 { 2.0 } else { 1.0 } + w
            })
            .collect();
        let s = series(y.clone(), 10.0);
        let opts = DynamicOptions {
            window_s: Some(80.0),
            step_s: Some(30.0),
            estimator: DynamicEstimator::Oadev,
            warmup_window_s: None,
        };
        let d = dynamic_allan(&s, &opts).unwrap();
        assert_eq!(d.t_center_s.len(), (5000 - 800) / 300 + 1);
        for (j, t) in d.t_center_s.iter().enumerate() {
            let a = ((t - 40.0) * 10.0).round() as usize;
            let c =
                allan::allan_deviation(&y[a..a + 800], 10.0, Unit::DegPerS, &Default::default())
                    .unwrap();
            for (k, tau) in d.taus.iter().enumerate() {
                let p = c
                    .points
                    .iter()
                    .find(|p| (p.tau - tau).abs() < 1e-12)
                    .unwrap();
                let v = d.values[j][k].unwrap();
                assert!(
                    (v - p.adev).abs() <= 1e-12 * p.adev,
                    "window {j} τ {tau}: {v} vs {}",
                    p.adev
                );
            }
        }
        let h = dynamic_allan(
            &s,
            &DynamicOptions {
                estimator: DynamicEstimator::Ohdev,
                ..opts
            },
        )
        .unwrap();
        let ms: Vec<usize> = h.taus.iter().map(|t| (t * 10.0).round() as usize).collect();
        for (j, t) in h.t_center_s.iter().enumerate() {
            let a = ((t - 40.0) * 10.0).round() as usize;
            let f = crate::core::allan::family::family_deviation(
                &y[a..a + 800],
                0.1,
                FamilyEstimator::Ohdev,
                &ms,
            );
            for (k, m) in ms.iter().enumerate() {
                let p = f.iter().find(|p| p.m == *m).unwrap();
                let v = h.values[j][k].unwrap();
                assert!(
                    (v - p.value).abs() <= 1e-12 * p.value,
                    "window {j} m {m}: {v} vs {}",
                    p.value
                );
            }
        }
        // the doubled white noise shows in the N track
        let first = d.n_track[0].value.unwrap();
        let last = d.n_track.last().unwrap().value.unwrap();
        assert!(last / first > 1.6 && last / first < 2.5, "{first} → {last}");
    }

    /// A window across a gap holds only the terms within one run.
    #[test]
    fn windows_count_only_terms_within_runs() {
        use crate::core::segments::{Gap, Segments};
        let mut rng = crate::core::simulate::Rng::new(8);
        let y: Vec<f64> = (0..3000).map(|_| rng.normal()).collect();
        let mut s = series(y.clone(), 1.0);
        s.segments = Segments::with_gaps(
            3000,
            &[Gap {
                before: 1000,
                missing: 100,
            }],
        );
        let d = dynamic_allan(
            &s,
            &DynamicOptions {
                window_s: Some(400.0),
                step_s: Some(100.0),
                ..Default::default()
            },
        )
        .unwrap();
        // window [800, 1200) on the grid: samples 800..1000 and, after the gap, 1000..1100
        let j = d
            .t_center_s
            .iter()
            .position(|t| (*t - 1000.0).abs() < 1e-9)
            .unwrap();
        let runs = s.segments.runs(3000);
        for (k, tau) in d.taus.iter().enumerate() {
            let m = *tau as usize;
            let part = |r: std::ops::Range<usize>| {
                let v = &y[r];
                let x: Vec<f64> = allan::phase(v);
                let t: Vec<f64> = (0..=v.len().saturating_sub(2 * m))
                    .take_while(|_| v.len() >= 2 * m)
                    .map(|i| (x[i + 2 * m] - 2.0 * x[i + m] + x[i]).powi(2))
                    .collect();
                (t.iter().sum::<f64>(), t.len())
            };
            let (a, na) = part(800..1000);
            let (b, nb) = part(runs[1].start..runs[1].start + 100);
            let want = ((a + b) / (2.0 * (m * m) as f64 * (na + nb) as f64)).sqrt();
            let got = d.values[j][k].unwrap();
            assert!(
                (got - want).abs() <= 1e-12 * want,
                "τ {tau}: {got} vs {want}"
            );
        }
    }

    #[test]
    fn bad_windows_and_steps_are_refused() {
        let s = series((0..1000).map(|i| (i as f64 * 0.37).sin()).collect(), 10.0);
        let e = |w: Option<f64>, st: Option<f64>| {
            dynamic_allan(
                &s,
                &DynamicOptions {
                    window_s: w,
                    step_s: st,
                    ..Default::default()
                },
            )
            .unwrap_err()
        };
        assert!(matches!(
            e(Some(200.0), None),
            DynamicError::WindowTooLong { .. }
        ));
        assert!(matches!(
            e(Some(0.3), None),
            DynamicError::WindowTooShort { .. }
        ));
        assert!(matches!(e(Some(-1.0), None), DynamicError::BadWindow(_)));
        assert!(matches!(
            e(Some(f64::NAN), None),
            DynamicError::BadWindow(_)
        ));
        assert!(matches!(e(Some(10.0), Some(0.0)), DynamicError::BadStep(_)));
        assert!(matches!(
            e(Some(10.0), Some(500.0)),
            DynamicError::StepTooLong { .. }
        ));
        // a step shorter than a sample is one sample
        let d = dynamic_allan(
            &s,
            &DynamicOptions {
                window_s: Some(10.0),
                step_s: Some(0.01),
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(d.t_center_s.len(), 1000 - 100 + 1);
    }
}
