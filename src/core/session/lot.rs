//! A lot of units in one run (`gyrolab batch FILES…|DIR`): a queue of files served by N workers,
//! each file analysed on its own thread (its channels one after another, so peak memory is
//! bounded by N files in flight); one broken file gets an error row and never stops the lot.
//! Per file × axis: N (read-off at τ = 1 s), σ_min, B = σ_min/0.6643 and K (read-off at τ = 3 s)
//! with their 68 % intervals, and the spec's verdicts when one is given; per axis and term, the
//! lot's statistics with robust outliers (outside median ± 3 × 1.4826 · MAD).

use crate::core::log::{self, ChannelSel, LoadOptions};
use crate::core::noise::AllanSettings;
use crate::core::noise::channels_report;
use crate::core::noise::spec::{self, ChannelChecks, Spec, Verdict};
use crate::core::units::{Term, Unit};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A value with its 68 % interval (the axis's native units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Estimate {
    pub value: Option<f64>,
    pub lo: Option<f64>,
    pub hi: Option<f64>,
}

/// One axis of one file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct AxisRow {
    pub axis: String,
    pub units: Unit,
    pub samples: usize,
    /// the kept duration (s): samples / rate, gaps and exclusions left out (absent from rows
    /// written before it was)
    #[serde(default)]
    pub kept_s: f64,
    pub n: Estimate,
    pub sigma_min: Estimate,
    pub b: Estimate,
    pub k: Estimate,
    /// the spec's checks of this axis (absent without a spec)
    #[serde(skip_serializing_if = "Option::is_none")]
    pub check: Option<ChannelChecks>,
    /// the axis's Allan curve (for the lot's figures; not serialised: `allan --json` has it)
    #[serde(skip)]
    pub curve: Vec<crate::core::allan::AllanPoint>,
}

/// One file of the lot: its axes, or why it could not be analysed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct FileResult {
    pub path: String,
    pub axes: Vec<AxisRow>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// the file's overall verdict against the spec
    #[serde(skip_serializing_if = "Option::is_none")]
    pub verdict: Option<Verdict>,
}

/// Why a command line names no files to analyse.
#[derive(Debug, thiserror::Error)]
pub enum ExpandError {
    #[error("{}: {source}", path.display())]
    Folder {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// with the warning about the files skipped, if any
    #[error("no log files to analyse{}", .0.as_ref().map(|w| format!(" ({w})")).unwrap_or_default())]
    NoLogs(Option<String>),
}

/// The files of a command line: each path, and the supported logs directly inside a directory
/// (sorted by name).
pub fn expand(paths: &[PathBuf]) -> Result<Vec<PathBuf>, ExpandError> {
    expand_listed(paths).map(|(files, _)| files)
}

/// [`expand`], with the files inside the directories that were skipped as not logs (by their
/// extension: `.csv[.gz]`, `.txt[.gz]`, `.dat`, `.npy`, `.bag`, `.mcap`, `.ulg`), for a warning
/// (a simulated log's `.truth.json` sidecar is skipped silently).
pub fn expand_listed(paths: &[PathBuf]) -> Result<(Vec<PathBuf>, Vec<PathBuf>), ExpandError> {
    let mut out = vec![];
    let mut skipped = vec![];
    for p in paths {
        if p.is_dir() {
            let (mut v, mut not): (Vec<PathBuf>, Vec<PathBuf>) = std::fs::read_dir(p)
                .map_err(|source| ExpandError::Folder {
                    path: p.clone(),
                    source,
                })?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| f.is_file())
                .partition(|f| is_log(f));
            v.sort();
            // gyrolab's own sidecars (a simulated log's truth) are not worth a warning
            not.retain(|f| !f.to_string_lossy().ends_with(".truth.json"));
            not.sort();
            out.extend(v);
            skipped.extend(not);
        } else {
            out.push(p.clone());
        }
    }
    if out.is_empty() {
        return Err(ExpandError::NoLogs(
            (!skipped.is_empty()).then(|| skipped_warning(&skipped)),
        ));
    }
    Ok((out, skipped))
}

/// The one-line warning for files skipped in a directory.
pub fn skipped_warning(skipped: &[PathBuf]) -> String {
    let names: Vec<String> = skipped
        .iter()
        .take(5)
        .map(|p| {
            p.file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default()
        })
        .collect();
    format!(
        "skipped {} file(s) that are not logs by their extension: {}{}",
        skipped.len(),
        names.join(", "),
        if skipped.len() > 5 { ", …" } else { "" }
    )
}

fn is_log(p: &Path) -> bool {
    let n = p.to_string_lossy().to_lowercase();
    [
        ".csv", ".csv.gz", ".txt", ".txt.gz", ".dat", ".npy", ".bag", ".mcap", ".ulg",
    ]
    .iter()
    .any(|e| n.ends_with(e))
}

/// One file, as a batch worker analyses it.
pub fn analyse_file(
    path: &Path,
    opts: &LoadOptions,
    sel: &ChannelSel,
    spec: Option<&Spec>,
    from: spec::From,
) -> FileResult {
    let name = path.display().to_string();
    let fail = |e: String| FileResult {
        path: name.clone(),
        axes: vec![],
        error: Some(e),
        verdict: None,
    };
    let series = match log::load_channels(path, opts, sel) {
        Ok(s) => s,
        Err(e) => return fail(e.to_string()),
    };
    let rep = match channels_report(series, &AllanSettings::default()) {
        Ok(r) => r,
        Err(e) => return fail(e.to_string()),
    };
    let checks = match spec {
        Some(s) => match spec::check(&rep, s, from) {
            Ok(c) => Some(c),
            Err(e) => return fail(e.to_string()),
        },
        None => None,
    };
    let est = |e: Option<&crate::core::noise::fit::TermEstimate>, f: f64| Estimate {
        value: e.and_then(|e| e.value).map(|v| v * f),
        lo: e.and_then(|e| e.lo).map(|v| v * f),
        hi: e.and_then(|e| e.hi).map(|v| v * f),
    };
    let axes = rep
        .channels
        .iter()
        .map(|c| {
            // the row's values are the check's: the slope read-off, or the five-term fit
            let kal = match from {
                spec::From::Slopes => crate::core::noise::kalibr::KalibrFrom::Slopes,
                spec::From::Fit => crate::core::noise::kalibr::KalibrFrom::Fit,
            };
            let s = TermsOf(c, kal);
            AxisRow {
                axis: c.name.clone(),
                units: c.units,
                samples: c.samples,
                kept_s: c.allan.segments.kept_s,
                n: est(s.get(Term::N), 1.0),
                sigma_min: est(s.get(Term::B), crate::core::units::BIAS_INSTABILITY_FACTOR),
                b: est(s.get(Term::B), 1.0),
                k: est(s.get(Term::K), 1.0),
                check: checks
                    .as_ref()
                    .and_then(|r| r.channels.iter().find(|x| x.name == c.name).cloned()),
                curve: c.allan.points.clone(),
            }
        })
        .collect();
    FileResult {
        path: name,
        axes,
        error: None,
        verdict: checks.map(|c| c.verdict),
    }
}

/// A channel's terms as a lot row takes them: [`crate::core::noise::kalibr::axis_term`].
struct TermsOf<'a>(
    &'a crate::core::noise::ChannelReport,
    crate::core::noise::kalibr::KalibrFrom,
);

impl<'a> TermsOf<'a> {
    fn get(&self, t: Term) -> Option<&'a crate::core::noise::fit::TermEstimate> {
        crate::core::noise::kalibr::axis_term(self.0, t, self.1)
    }
}

/// The lot's workers when none are asked for: one per core (each file is analysed on one
/// worker, single-threaded, so the results do not depend on the count).
pub fn default_workers() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Runs the lot on `threads` workers; `each` sees every file's result as it finishes (for
/// `--jsonl` and the progress bar). The results come back in the order of `files`.
/// `opts.cancel` stops it: each worker checks the token before it takes a file (and the text
/// reader inside one); a file not analysed comes back with the error "cancelled".
pub fn run_batch(
    files: &[PathBuf],
    opts: &LoadOptions,
    sel: &ChannelSel,
    spec: Option<&Spec>,
    from: spec::From,
    threads: usize,
    mut each: impl FnMut(&FileResult),
) -> Vec<FileResult> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let next = AtomicUsize::new(0);
    let (tx, rx) = std::sync::mpsc::channel::<(usize, FileResult)>();
    let mut out: Vec<Option<FileResult>> = vec![None; files.len()];
    std::thread::scope(|scope| {
        for _ in 0..threads.max(1).min(files.len().max(1)) {
            let tx = tx.clone();
            let next = &next;
            scope.spawn(move || {
                // each file single-threaded: the lot's parallelism is the workers'
                let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().ok();
                loop {
                    if crate::core::cancel::cancelled(opts.cancel.as_ref()) {
                        break;
                    }
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(f) = files.get(i) else { break };
                    let r = match &pool {
                        Some(p) => p.install(|| analyse_file(f, opts, sel, spec, from)),
                        None => analyse_file(f, opts, sel, spec, from),
                    };
                    if tx.send((i, r)).is_err() {
                        break;
                    }
                }
            });
        }
        drop(tx);
        for (i, r) in rx {
            each(&r);
            out[i] = Some(r);
        }
    });
    let why = if crate::core::cancel::cancelled(opts.cancel.as_ref()) {
        "cancelled"
    } else {
        "not analysed (its worker stopped)"
    };
    out.into_iter()
        .zip(files)
        .map(|(r, f)| {
            r.unwrap_or_else(|| FileResult {
                path: f.display().to_string(),
                axes: vec![],
                error: Some(why.into()),
                verdict: None,
            })
        })
        .collect()
}

/// The three numbers a lot row holds per axis: N, σ_min (0.6643 B, what datasheets print) and K.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, schemars::JsonSchema)]
pub enum LotQuantity {
    #[serde(rename = "N")]
    N,
    #[serde(rename = "sigma_min")]
    SigmaMin,
    #[serde(rename = "K")]
    K,
}

impl LotQuantity {
    pub const ALL: [LotQuantity; 3] = [LotQuantity::N, LotQuantity::SigmaMin, LotQuantity::K];

    /// The name in JSON, CSV and the text summary.
    pub fn key(self) -> &'static str {
        match self {
            LotQuantity::N => "N",
            LotQuantity::SigmaMin => "sigma_min",
            LotQuantity::K => "K",
        }
    }

    /// The name on screen and in figures.
    pub fn label(self) -> &'static str {
        match self {
            LotQuantity::SigmaMin => "σ_min",
            q => q.key(),
        }
    }

    /// The quantity a datasheet term is compared as (B as σ_min; Q and R, never checked, as N).
    pub fn of_term(t: Term) -> Self {
        match t {
            Term::B => LotQuantity::SigmaMin,
            Term::K => LotQuantity::K,
            _ => LotQuantity::N,
        }
    }

    /// The noise term whose unit this quantity has (σ_min: B's, the rate's).
    pub fn term(self) -> Term {
        match self {
            LotQuantity::N => Term::N,
            LotQuantity::SigmaMin => Term::B,
            LotQuantity::K => Term::K,
        }
    }

    /// This quantity's estimate in a row.
    pub fn of(self, a: &AxisRow) -> &Estimate {
        match self {
            LotQuantity::N => &a.n,
            LotQuantity::SigmaMin => &a.sigma_min,
            LotQuantity::K => &a.k,
        }
    }
}

impl std::fmt::Display for LotQuantity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(self.key())
    }
}

/// The lot's statistics of one term on one axis.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct LotStat {
    pub axis: String,
    pub term: LotQuantity,
    pub units: Unit,
    pub count: usize,
    pub mean: f64,
    pub sd: f64,
    pub min: f64,
    pub max: f64,
    pub median: f64,
    /// 1.4826 · the median absolute deviation (the sd of a normal lot)
    pub robust_sd: f64,
    /// the file with the largest value
    pub worst: String,
    /// files the lot does not predict ([`outliers`]: a leave-one-out Student-t prediction
    /// interval on the log scale, widened by the unit's own interval)
    pub outliers: Vec<String>,
    /// the chance that a lot of this size with no outlier gets any flag on this statistic (%)
    pub false_alarm_pct: f64,
}

/// The per-statistic false-alarm budget of [`outliers`]: of lots with no outlier, at most
/// this fraction get any flag on one axis × term, split between a unit worse than the lot
/// ([`OUTLIER_HIGH_SHARE`] of it) and one better.
pub const OUTLIER_FALSE_ALARM: f64 = 0.05;
/// The share of [`OUTLIER_FALSE_ALARM`] spent on units worse (larger) than the lot: a larger
/// noise term is what a production line rejects; a far smaller one (a dead or clipped sensor)
/// is caught with the rest.
pub const OUTLIER_HIGH_SHARE: f64 = 0.9;

/// One unit's value for the outlier rule: the value and its 68 % interval (native units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnitValue {
    pub value: f64,
    pub lo: Option<f64>,
    pub hi: Option<f64>,
}

/// The outliers of a lot (indices into `values`), for lots of 3 or more positive values.
///
/// On the log scale (noise terms spread in proportion), each unit is compared with the other
/// n − 1: with their mean m and standard deviation s, a new unit of the same lot lies within
/// m ± t·s·√(1 + 1/(n − 1)) for Student's t with n − 2 degrees of freedom — exact for a normal
/// lot, whatever its size (median ± 3·1.4826·MAD, the rule before, flags 4.4 % of the values of
/// a lot of 6, 21 % of lots). Where the unit's own interval is wider than the others' on
/// average (a shorter log), the excess variance is added. The quantile is Bonferroni's over
/// the n units, per tail: P(any flag) ≤ [`OUTLIER_FALSE_ALARM`] per statistic, and close to it
/// (two units cannot both lie that far out). Measured in `examples/lot_outliers.rs`.
pub fn outliers(values: &[UnitValue]) -> Vec<usize> {
    let n = values.len();
    if n < 3
        || values
            .iter()
            .any(|v| !(v.value > 0.0 && v.value.is_finite()))
    {
        return vec![];
    }
    let x: Vec<f64> = values.iter().map(|v| v.value.ln()).collect();
    // each unit's own variance on the log scale, from its 68 % interval (0 without one)
    let own: Vec<f64> = values
        .iter()
        .map(|v| match (v.lo, v.hi) {
            (Some(lo), Some(hi)) if lo > 0.0 && hi > lo => ((hi / lo).ln() / 2.0).powi(2),
            _ => 0.0,
        })
        .collect();
    let dof = (n - 2) as f64;
    let Ok(t) = statrs::distribution::StudentsT::new(0.0, 1.0, dof) else {
        return vec![];
    };
    use statrs::distribution::ContinuousCDF;
    let nf = n as f64;
    let t_high = t.inverse_cdf(1.0 - OUTLIER_FALSE_ALARM * OUTLIER_HIGH_SHARE / nf);
    let t_low = t.inverse_cdf(1.0 - OUTLIER_FALSE_ALARM * (1.0 - OUTLIER_HIGH_SHARE) / nf);
    let (sum, sum2) = x.iter().fold((0.0, 0.0), |(a, b), v| (a + v, b + v * v));
    let own_sum: f64 = own.iter().sum();
    (0..n)
        .filter(|&i| {
            let k = nf - 1.0;
            let m = (sum - x[i]) / k;
            let var = ((sum2 - x[i] * x[i]) - k * m * m).max(0.0) / (k - 1.0);
            let others_own = (own_sum - own[i]) / k;
            let spread = var * (1.0 + 1.0 / k) + (own[i] - others_own).max(0.0);
            if spread <= 0.0 {
                return false;
            }
            let z = (x[i] - m) / spread.sqrt();
            z > t_high || -z > t_low
        })
        .collect()
}

/// Statistics per axis name and term (N, σ_min, K) over the files that gave a value.
pub fn lot_stats(results: &[FileResult]) -> Vec<LotStat> {
    let mut axes: Vec<(String, Unit)> = vec![];
    for r in results {
        for a in &r.axes {
            if !axes.iter().any(|(n, _)| *n == a.axis) {
                axes.push((a.axis.clone(), a.units));
            }
        }
    }
    let mut out = vec![];
    for (axis, units) in axes {
        for term in LotQuantity::ALL {
            // in the files' order by path, so that the statistics do not depend on the order
            // the rows came in (a run's, or runs merged: `merge_jsonl`)
            let mut units_of: Vec<(&str, UnitValue)> = results
                .iter()
                .filter_map(|r| {
                    let a = r.axes.iter().find(|a| a.axis == axis)?;
                    let e = term.of(a);
                    e.value.filter(|v| v.is_finite()).map(|value| {
                        (
                            r.path.as_str(),
                            UnitValue {
                                value,
                                lo: e.lo,
                                hi: e.hi,
                            },
                        )
                    })
                })
                .collect();
            units_of.sort_by(|a, b| a.0.cmp(b.0));
            let vals: Vec<(&str, f64)> = units_of.iter().map(|(p, u)| (*p, u.value)).collect();
            let units_of: Vec<UnitValue> = units_of.into_iter().map(|(_, u)| u).collect();
            if vals.is_empty() {
                continue;
            }
            let n = vals.len() as f64;
            let mean = vals.iter().map(|v| v.1).sum::<f64>() / n;
            let sd = if vals.len() > 1 {
                (vals.iter().map(|v| (v.1 - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
            } else {
                0.0
            };
            let median = median(vals.iter().map(|v| v.1).collect());
            let robust_sd = 1.4826 * median_of(vals.iter().map(|v| (v.1 - median).abs()).collect());
            let (worst, max) =
                vals.iter().fold(
                    ("", f64::NEG_INFINITY),
                    |acc, v| if v.1 > acc.1 { *v } else { acc },
                );
            let min = vals.iter().map(|v| v.1).fold(f64::INFINITY, f64::min);
            // the rule reads positive values (a term the fit set to 0 is not a unit's level)
            let positive: Vec<usize> = (0..units_of.len())
                .filter(|&i| units_of[i].value > 0.0)
                .collect();
            let pv: Vec<UnitValue> = positive.iter().map(|&i| units_of[i]).collect();
            let outliers = outliers(&pv)
                .into_iter()
                .map(|j| vals[positive[j]].0.to_string())
                .collect();
            out.push(LotStat {
                axis: axis.clone(),
                term,
                units,
                count: vals.len(),
                mean,
                sd,
                min,
                max,
                median,
                robust_sd,
                worst: worst.to_string(),
                outliers,
                false_alarm_pct: 100.0 * OUTLIER_FALSE_ALARM,
            });
        }
    }
    out
}

fn median(v: Vec<f64>) -> f64 {
    median_of(v)
}

fn median_of(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let k = v.len();
    if k % 2 == 1 {
        v[k / 2]
    } else {
        (v[k / 2 - 1] + v[k / 2]) / 2.0
    }
}

/// The summary table as CSV: one row per file × axis (an error row for a file that failed).
pub fn summary_csv(results: &[FileResult]) -> String {
    let f = |v: Option<f64>| v.map(|x| format!("{x:e}")).unwrap_or_default();
    let mut s = String::from(
        "file,axis,units,samples,kept_s,N,N_lo,N_hi,sigma_min,sigma_min_lo,sigma_min_hi,B,K,K_lo,K_hi,verdict,error\n",
    );
    for r in results {
        if let Some(e) = &r.error {
            s.push_str(&format!(
                "{},,,,,,,,,,,,,,,,{}\n",
                csv_field(&r.path),
                csv_field(e)
            ));
            continue;
        }
        for a in &r.axes {
            s.push_str(&format!(
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},\n",
                csv_field(&r.path),
                csv_field(&a.axis),
                csv_field(a.units.symbol()),
                a.samples,
                a.kept_s,
                f(a.n.value),
                f(a.n.lo),
                f(a.n.hi),
                f(a.sigma_min.value),
                f(a.sigma_min.lo),
                f(a.sigma_min.hi),
                f(a.b.value),
                f(a.k.value),
                f(a.k.lo),
                f(a.k.hi),
                a.check.as_ref().map(|c| c.verdict.name()).unwrap_or("")
            ));
        }
    }
    s
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The lot's overall verdict against the spec (the worst file's); None without a spec.
pub fn lot_verdict(results: &[FileResult]) -> Option<Verdict> {
    results.iter().filter_map(|r| r.verdict).max()
}

/// One unit's value of a term on one axis, for the lot's strip plots.
#[derive(Debug, Clone, PartialEq)]
pub struct LotPoint {
    /// the file's index in the lot
    pub file: usize,
    pub axis: String,
    pub value: f64,
    pub lo: Option<f64>,
    pub hi: Option<f64>,
    /// the unit fails the spec on this term and axis
    pub fails: bool,
    /// outside the lot's median ± 3 × 1.4826·MAD of this term on this axis
    pub outlier: bool,
}

/// One term across the lot: every unit's value on every axis that shares a unit.
#[derive(Debug, Clone, PartialEq)]
pub struct LotTerm {
    /// "N", "σ_min", "K" without a spec; with one, the spec line's key (`angle_random_walk`, …)
    pub name: String,
    pub unit: String,
    /// the axes, in the lot's order
    pub axes: Vec<String>,
    pub points: Vec<LotPoint>,
    /// the spec's maximum, in `unit`
    pub limit: Option<f64>,
    /// the spec's typical value, in `unit` (informational: no verdict)
    pub typ: Option<f64>,
}

/// The terms of the lot's strip plots. With a spec (any axis checked): each line of the spec in
/// its own unit, every unit's measured value with its interval, failing units marked, the
/// spec's maximum; without: N, σ_min and K in each axis's native units. Outliers by
/// [`lot_stats`]' rule on the same term and axis.
pub fn lot_terms(results: &[FileResult], stats: &[LotStat]) -> Vec<LotTerm> {
    let outlier = |path: &str, axis: &str, term: LotQuantity| {
        stats
            .iter()
            .find(|s| s.axis == axis && s.term == term)
            .is_some_and(|s| s.outliers.iter().any(|o| o == path))
    };
    let mut out: Vec<LotTerm> = vec![];
    let mut slot = |name: &str, unit: &str| -> usize {
        match out.iter().position(|t| t.name == name && t.unit == unit) {
            Some(i) => i,
            None => {
                out.push(LotTerm {
                    name: name.to_string(),
                    unit: unit.to_string(),
                    axes: vec![],
                    points: vec![],
                    limit: None,
                    typ: None,
                });
                out.len() - 1
            }
        }
    };
    let checked = results
        .iter()
        .any(|r| r.axes.iter().any(|a| a.check.is_some()));
    let mut terms: Vec<(usize, LotPoint)> = vec![];
    let mut limits: Vec<(usize, f64)> = vec![];
    let mut typs: Vec<(usize, f64)> = vec![];
    for (fi, r) in results.iter().enumerate() {
        for a in &r.axes {
            let mut push = |i: usize, value: Option<f64>, lo, hi, fails, stat: LotQuantity| {
                if let Some(v) = value.filter(|v| v.is_finite()) {
                    terms.push((
                        i,
                        LotPoint {
                            file: fi,
                            axis: a.axis.clone(),
                            value: v,
                            lo,
                            hi,
                            fails,
                            outlier: outlier(&r.path, &a.axis, stat),
                        },
                    ));
                }
            };
            if checked {
                let Some(c) = &a.check else { continue };
                let mut seen: Vec<usize> = vec![];
                for ch in &c.checks {
                    let i = slot(ch.term.key(), &ch.unit);
                    match ch.kind {
                        spec::LimitKind::Max => limits.push((i, ch.limit)),
                        spec::LimitKind::Typ => typs.push((i, ch.limit)),
                    }
                    if seen.contains(&i) {
                        continue;
                    }
                    seen.push(i);
                    let fails = c
                        .checks
                        .iter()
                        .any(|x| x.term == ch.term && x.verdict == Verdict::Fail);
                    let stat = LotQuantity::of_term(ch.term.term());
                    push(i, ch.measured, ch.lo, ch.hi, fails, stat);
                }
            } else {
                for q in LotQuantity::ALL {
                    let e = q.of(a);
                    let i = slot(q.label(), &a.units.term_unit(q.term()));
                    push(i, e.value, e.lo, e.hi, false, q);
                }
            }
        }
    }
    for (i, p) in terms {
        let t = &mut out[i];
        if !t.axes.contains(&p.axis) {
            t.axes.push(p.axis.clone());
        }
        t.points.push(p);
    }
    for (i, l) in limits {
        out[i].limit = Some(out[i].limit.map_or(l, |m: f64| m.min(l)));
    }
    for (i, l) in typs {
        out[i].typ.get_or_insert(l);
    }
    out.retain(|t| !t.points.is_empty());
    out
}

/// How the lot's tables show one quantity of an axis: the unit, the factor from the native
/// value, and the spec's typical value in that unit (to give the % of typ).
#[derive(Debug, Clone, PartialEq)]
pub struct LotScale {
    pub unit: String,
    pub factor: f64,
    pub typ: Option<f64>,
}

impl LotScale {
    /// A native value in this scale.
    pub fn of(&self, v: Option<f64>) -> Option<f64> {
        v.map(|v| v * self.factor)
    }

    /// A native value as % of the spec's typical value, where the spec gives one.
    pub fn pct_of_typ(&self, v: Option<f64>) -> Option<f64> {
        Some(100.0 * self.of(v)? / self.typ.filter(|t| *t > 0.0)?)
    }

    /// An estimate as a lot table shows it: the value in this scale with its unit, "< bound"
    /// for a term the curve bounds but does not resolve, "—" for none, and the % of typ.
    pub fn cell(&self, e: &Estimate) -> String {
        let f = |v: Option<f64>| {
            v.map(|v| crate::core::units::sig(v, 3))
                .unwrap_or_else(|| "—".into())
        };
        let v = match (e.value, e.hi) {
            (None, Some(h)) => format!("< {}", f(self.of(Some(h)))),
            (v, _) => f(self.of(v)),
        };
        let pct = self
            .pct_of_typ(e.value)
            .map(|p| format!(" ({p:.0} % of typ)"))
            .unwrap_or_default();
        format!("{v} {}{pct}", self.unit)
    }
}

/// The scale of `q` on an axis of `units`: the spec's unit where the spec has a line for that
/// sensor and quantity (σ_min in the bias-stability line's unit; for an `ieee_b` line its typ
/// is taken back to a minimum, × 0.6643), else the term's native unit (N in °/√s, not the
/// rate's °/s). `lines` are the spec's ([`spec_lines`]; empty without a spec), read once per
/// table.
pub fn lot_scale(units: Unit, q: LotQuantity, lines: &[spec::Line]) -> LotScale {
    let line = lines
        .iter()
        .find(|l| l.sensor == units.sensor() && LotQuantity::of_term(l.quantity.term()) == q);
    match line {
        Some(l) => {
            let typ_factor =
                if q == LotQuantity::SigmaMin && l.convention == spec::Convention::IeeeB {
                    crate::core::units::BIAS_INSTABILITY_FACTOR
                } else {
                    1.0
                };
            LotScale {
                unit: l.unit.clone(),
                factor: units.to_si() / l.to_si,
                typ: l.typ.map(|t| t * typ_factor),
            }
        }
        None => LotScale {
            unit: units.term_unit(q.term()),
            factor: 1.0,
            typ: None,
        },
    }
}

/// The lines of a lot's spec for [`lot_scale`] (none without a spec, or for one whose lines do
/// not convert).
pub fn spec_lines(spec: Option<&Spec>) -> Vec<spec::Line> {
    spec.and_then(|s| s.lines().ok()).unwrap_or_default()
}

/// A column of the lot table (the window sorts by it).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LotColumn {
    File,
    N,
    SigmaMin,
    K,
    Verdict,
}

/// The lot table's rows for one axis: indices into `results` ordered by `column` (ascending, or
/// descending), ties and missing values in the lot's order, error rows last.
pub fn order_by(
    results: &[FileResult],
    axis: &str,
    column: LotColumn,
    descending: bool,
) -> Vec<usize> {
    let row = |i: usize| results[i].axes.iter().find(|a| a.axis == axis);
    let value = |i: usize| -> Option<f64> {
        let a = row(i)?;
        match column {
            LotColumn::File => None,
            LotColumn::N => a.n.value,
            LotColumn::SigmaMin => a.sigma_min.value,
            LotColumn::K => a.k.value,
            LotColumn::Verdict => a.check.as_ref().map(|c| c.verdict as u8 as f64),
        }
    };
    let (mut ok, errors): (Vec<usize>, Vec<usize>) =
        (0..results.len()).partition(|i| results[*i].error.is_none());
    ok.sort_by(|&a, &b| {
        let o = match column {
            LotColumn::File => results[a].path.cmp(&results[b].path),
            _ => match (value(a), value(b)) {
                (Some(x), Some(y)) => x.total_cmp(&y),
                // a missing value after every value, whichever the direction
                (Some(_), None) => return std::cmp::Ordering::Less,
                (None, Some(_)) => return std::cmp::Ordering::Greater,
                (None, None) => std::cmp::Ordering::Equal,
            },
        };
        if descending { o.reverse() } else { o }
    });
    ok.extend(errors);
    ok
}

/// The lot's summary: what `gyrolab batch` prints last (`--jsonl`'s last line) and the window's
/// lot view heads with.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct BatchSummary {
    pub files: usize,
    /// files whose analysis failed
    pub errors: usize,
    /// listed files that are not logs by their extension
    pub skipped: Vec<String>,
    pub stats: Vec<LotStat>,
    /// the lot's verdict against the spec (None: no spec)
    pub verdict: Option<Verdict>,
}

/// `gyrolab batch --json`: the summary and every file's result.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct BatchReport {
    #[serde(flatten)]
    pub summary: BatchSummary,
    pub results: Vec<FileResult>,
}

/// The summary of a lot of `files` listed files (`skipped` of them not logs).
pub fn summary(files: usize, skipped: Vec<String>, results: &[FileResult]) -> BatchSummary {
    BatchSummary {
        files,
        errors: results.iter().filter(|r| r.error.is_some()).count(),
        skipped,
        stats: lot_stats(results),
        verdict: lot_verdict(results),
    }
}

impl BatchSummary {
    /// The exit code of `gyrolab batch`: 1 where any unit fails, else 2 where a file could not
    /// be analysed, else the verdict's (0 pass, 3 marginal or unresolved), 0 without a spec.
    pub fn exit_code(&self) -> u8 {
        match self.verdict {
            Some(Verdict::Fail) => 1,
            _ if self.errors > 0 => 2,
            Some(v) => v.exit_code() as u8,
            None => 0,
        }
    }
}
