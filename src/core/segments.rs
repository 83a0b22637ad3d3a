//! The segment mask: which samples of a series were kept, where they lie in time, and what
//! is missing between them.
//!
//! A series' samples are stored as read, gap-free, one after another; [`Segments`] says how they
//! lie on the sampling grid. Each [`Run`] is a stretch of contiguous samples (`start..start+len`
//! in the sample vector) at grid position `at` (samples since the first sample's time). Between
//! runs lie **time gaps** (samples missing from the clock: [`find_gaps`]) and **exclusions**
//! (ranges the user left out: [`Exclusions`]); an estimator never forms a cluster across either.
//! **Dropped cells** — a bad value at a present time stamp, or a 3σ outlier removed — are
//! holes inside a run: the grid position stays, with no sample. Masking every cluster that
//! touches one would empty the long-τ end of a log with 1 % of its samples dropped, so the
//! Allan and Hadamard estimators take a cluster's mean over its present samples and count the
//! cluster where at least [`MIN_FILL`] of them are present (the fill rule; Sesia & Tavella,
//! Metrologia 45, S134, 2008, estimate the Allan variance over the present data in this way).
//! The other members of the family, and every other analysis, see a run's samples in order
//! (a cluster that holds a hole is then one sample longer in time than its count says).
//!
//! The gap rule ([`find_gaps`]): with T the median step of the time column, a step longer than
//! 1.5 T into sample i is a candidate; the time of sample i − 1 is taken as the median of
//! t_{i−1−j} + jT and that of sample i as the median of t_{i+j} − jT (j = 0..=[`GAP_CONFIRM`],
//! within the log, and not past the next candidate step on either side), and the step misses
//! k = round((after − before)/T) − 1 samples; k ≥ 1 is a gap. A jitter-free clock with one sample missing has k = 1; a stamp that arrives late and is
//! followed by one on time (ROS stamps taken on receipt), or a delay that a burst of up to four
//! samples catches up, gives k = 0 and no gap. With Gaussian stamp jitter of σ = 0.15 T the medians
//! of nine stamps wander by about 0.06 T, far from the ½ T that would miscount.

use serde::{Deserialize, Serialize};

/// The fill rule's least fraction of a cluster's cells that must hold a sample (module
/// documentation; measured in `examples/fill_study.rs`).
pub const MIN_FILL: f64 = 0.5;

/// How the Allan and Hadamard estimators treat dropped cells (module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FillRule {
    /// the least fraction of a cluster's cells that must hold a sample
    pub min_fill: f64,
    /// subtract the variance a partial cluster's mean adds to white rate noise (ŵ·(1/p − 1/m)
    /// per cluster of p present samples, ŵ the rate's variance from adjacent present pairs)
    pub white_correction: bool,
    /// at a τ whose noise is identified as white or flicker angle noise (α ≥ 1: a partial
    /// cluster's mean of rates that are differences of angles misses the angle steps across its
    /// holes, an error that shrinks as 1/m where the variance shrinks as 1/m²), count complete
    /// clusters only
    pub complete_for_angle_noise: bool,
}

impl Default for FillRule {
    fn default() -> Self {
        FillRule {
            min_fill: MIN_FILL,
            white_correction: true,
            complete_for_angle_noise: true,
        }
    }
}

impl FillRule {
    /// The present samples a cluster of m cells needs, and the white variance to correct by
    /// (`white` or 0), at a τ whose noise type is `alpha`.
    pub fn at(&self, m: usize, alpha: i32, white: f64) -> (u32, f64) {
        if self.complete_for_angle_noise && alpha >= 1 {
            (m as u32, 0.0)
        } else {
            (
                ((self.min_fill * m as f64).ceil() as u32).max(1),
                if self.white_correction { white } else { 0.0 },
            )
        }
    }
}

/// How many samples on each side of a long step (besides its own two) say where it lies.
pub const GAP_CONFIRM: usize = 8;

/// A stretch of contiguous samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Run {
    /// index of its first sample in the series' samples
    pub start: usize,
    /// number of samples
    pub len: usize,
    /// grid position of its first sample: samples since the first sample's time
    pub at: u64,
    /// dropped cells inside it (grid positions between its first and last sample with no
    /// sample: [`Segments::holes_in`] says where)
    #[serde(default, skip_serializing_if = "is_zero_u64")]
    pub holes: u64,
}

fn is_zero_u64(v: &u64) -> bool {
    *v == 0
}

impl Run {
    /// A run without holes.
    pub fn new(start: usize, len: usize, at: u64) -> Run {
        Run {
            start,
            len,
            at,
            holes: 0,
        }
    }
    pub fn range(&self) -> std::ops::Range<usize> {
        self.start..self.start + self.len
    }
    /// grid position one past its last sample
    pub fn end_at(&self) -> u64 {
        self.at + self.span() as u64
    }
    /// its length on the grid: samples and holes
    pub fn span(&self) -> usize {
        self.len + self.holes as usize
    }
}

/// The kept sample ranges of a series: see the module's documentation. The default is one run
/// holding every sample (nothing missing, nothing excluded).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Segments {
    /// the runs in time order; empty: one run of every sample
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    runs: Vec<Run>,
    /// time gaps, as grid positions [from, to) of the missing samples
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    gaps: Vec<[u64; 2]>,
    /// excluded ranges, as grid positions [from, to)
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    excluded: Vec<[u64; 2]>,
    /// samples dropped for bad cells or as outliers
    #[serde(default, skip_serializing_if = "is_zero")]
    dropped_cells: usize,
    /// the dropped cells inside runs, as [before, count]: `count` grid positions with no
    /// sample just before sample `before` (ascending; never a run's first sample)
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    holes: Vec<[usize; 2]>,
    /// angle input only: the angle (rate unit · s) at each run's first phase point. The phase
    /// is then known across a gap (only the points inside it are missing), so a difference
    /// needs its end points present, not every point between (allantools' `gradev`)
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    phase_starts: Vec<f64>,
}

fn is_zero(v: &usize) -> bool {
    *v == 0
}

/// A gap found by [`find_gaps`]: `missing` samples before sample `before`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Gap {
    pub before: usize,
    pub missing: u64,
}

/// The time gaps of a clock with nominal period `period` (see the module's documentation for
/// the rule). `times` in seconds, as read; steps that are not positive are left to the caller's
/// warnings (they are never gaps).
pub fn find_gaps(times: &[f64], period: f64) -> Vec<Gap> {
    let mut gaps = Vec::new();
    if !(period.is_finite() && period > 0.0) {
        return gaps;
    }
    let n = times.len();
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[(v.len() - 1) / 2]
    };
    // the candidate steps (into sample i): longer than 1.5 T (a NaN step is none)
    let cand: Vec<usize> = (1..n)
        .filter(|&i| {
            let step = times[i] - times[i - 1];
            !step.is_nan() && step > 1.5 * period
        })
        .collect();
    for (c, &i) in cand.iter().enumerate() {
        // sample i − 1's time as it and the samples before it say, and sample i's as it and
        // the samples after it say — each side stopping at the next candidate step, so that
        // two gaps close together are each counted once: one late or early stamp does not
        // move a median
        let from = c.checked_sub(1).map_or(0, |p| cand[p]);
        let to = cand.get(c + 1).copied().unwrap_or(n);
        let before = median(
            (0..=GAP_CONFIRM.min(i - 1 - from))
                .map(|j| times[i - 1 - j] + j as f64 * period)
                .collect(),
        );
        let after = median(
            (0..=GAP_CONFIRM.min(to - 1 - i))
                .map(|j| times[i + j] - j as f64 * period)
                .collect(),
        );
        let k = ((after - before) / period).round() as i64 - 1;
        if k >= 1 {
            gaps.push(Gap {
                before: i,
                missing: k as u64,
            });
        }
    }
    gaps
}

/// Sample index ↔ grid position of a series in runs, in O(log n) each way (the traces draw
/// every sample at its time): [`Segments::grid_map`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GridMap {
    n: usize,
    /// each run's first sample and its grid position
    starts: Vec<usize>,
    ats: Vec<u64>,
    /// each hole's sample (`before`) and the cells of every hole up to and including it
    hole_before: Vec<usize>,
    hole_cum: Vec<u64>,
}

impl GridMap {
    /// The number of samples mapped.
    pub fn len(&self) -> usize {
        self.n
    }
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }
    /// The grid position of sample `i` (`i` past the end: one past the last sample's).
    pub fn position(&self, i: usize) -> u64 {
        if self.starts.is_empty() {
            return i as u64;
        }
        let i = i.min(self.n);
        let r = self.starts.partition_point(|s| *s <= i).saturating_sub(1);
        let cum = |x: usize| {
            let k = self.hole_before.partition_point(|b| *b <= x);
            if k == 0 { 0 } else { self.hole_cum[k - 1] }
        };
        self.ats[r] + (i - self.starts[r]) as u64 + cum(i) - cum(self.starts[r])
    }
    /// The run (0-based, in time order) that sample `i` belongs to.
    pub fn run_of(&self, i: usize) -> usize {
        self.starts.partition_point(|s| *s <= i).saturating_sub(1)
    }
    /// The first sample at or after grid position `p` (`len()` if none).
    pub fn index_at(&self, p: u64) -> usize {
        let (mut lo, mut hi) = (0usize, self.n);
        while lo < hi {
            let mid = lo + (hi - lo) / 2;
            if self.position(mid) < p {
                lo = mid + 1;
            } else {
                hi = mid;
            }
        }
        lo
    }
}

/// Ranges of a log to leave out, in seconds from its first sample, half-open [start, end).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Exclusions(pub Vec<[f64; 2]>);

/// Errors of an exclusion list or of applying it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SegmentError {
    #[error(
        "exclusion '{0}' is not START:END in seconds from the first sample (for example 0:600)"
    )]
    Syntax(String),
    #[error(
        "exclusion {start}:{end} is empty or reversed: the end must be after the start, both finite and not negative"
    )]
    Empty { start: f64, end: f64 },
    #[error("the exclusions leave no sample of the log")]
    NothingLeft,
    #[error(
        "a range narrower than one sample ({width_s} s) excludes nothing: drag across the samples to leave out"
    )]
    TooNarrow { width_s: f64 },
    #[error("the range {start}:{end} s lies outside the log (0 to {span_s} s): nothing to exclude")]
    OutsideData { start: f64, end: f64, span_s: f64 },
    #[error("there is no exclusion number {0}")]
    NoSuchExclusion(usize),
}

impl std::str::FromStr for Exclusions {
    type Err = SegmentError;
    /// `0:600,3600:3700`: comma- or newline-separated START:END pairs; `#` starts a comment
    /// (so an exclusion file has one range a line, with notes).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let mut v = Vec::new();
        for part in s
            .lines()
            .map(|l| l.split('#').next().unwrap_or(""))
            .flat_map(|l| l.split(','))
            .map(str::trim)
            .filter(|p| !p.is_empty())
        {
            let (a, b) = part
                .split_once(':')
                .ok_or_else(|| SegmentError::Syntax(part.into()))?;
            let parse = |t: &str| {
                t.trim()
                    .parse::<f64>()
                    .map_err(|_| SegmentError::Syntax(part.into()))
            };
            let (start, end) = (parse(a)?, parse(b)?);
            if !(start.is_finite() && end.is_finite() && start >= 0.0 && end > start) {
                return Err(SegmentError::Empty { start, end });
            }
            v.push([start, end]);
        }
        Ok(Exclusions(v))
    }
}

impl Exclusions {
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// Adds a range dragged on the traces, its ends `a`, `b` (s from the first sample) in either
    /// order, to a log `span_s` long sampled every `period_s`: the ends go out to the sample
    /// cells they touch and in to the log's span; a range outside the log, or narrower than
    /// one sample, is refused and the list kept as it was. An overlap with a range already in
    /// the list joins the two. Returns the range added (after the joining) and the sentence
    /// that says so.
    pub fn add_dragged(
        &mut self,
        a: f64,
        b: f64,
        span_s: f64,
        period_s: f64,
    ) -> Result<([f64; 2], String), SegmentError> {
        let (lo, hi) = (a.min(b), a.max(b));
        if !(lo.is_finite() && hi.is_finite() && period_s > 0.0 && span_s > 0.0) {
            return Err(SegmentError::Empty { start: a, end: b });
        }
        if hi <= 0.0 || lo >= span_s {
            return Err(SegmentError::OutsideData {
                start: lo,
                end: hi,
                span_s,
            });
        }
        if hi - lo < period_s {
            return Err(SegmentError::TooNarrow { width_s: hi - lo });
        }
        let start = ((lo / period_s).floor() * period_s).max(0.0);
        let end = ((hi / period_s).ceil() * period_s).min(span_s);
        // printed to the period's decimals (0.01 s: 12.35, not 12.350000000000001)
        let digits = (-period_s.log10()).ceil().clamp(0.0, 12.0) as usize;
        let round = |v: f64| format!("{v:.digits$}").parse::<f64>().unwrap_or(v);
        let (start, end) = (round(start), round(end).min(span_s));
        if !(start.is_finite() && end.is_finite() && end > start) {
            return Err(SegmentError::TooNarrow { width_s: hi - lo });
        }
        let before = self.0.len();
        self.0.push([start, end]);
        let (merged, _) = self.merged();
        let joined = merged.len() < before + 1;
        self.0 = merged;
        let r = self
            .0
            .iter()
            .copied()
            .find(|r| r[0] <= start && end <= r[1])
            .unwrap_or([start, end]);
        let text = if joined {
            format!(
                "excluded {start}–{end} s, joined with an overlapping exclusion: {}–{} s",
                r[0], r[1]
            )
        } else {
            format!("excluded {start}–{end} s")
        };
        Ok((r, text))
    }

    /// Takes the `i`-th range (in the list's order) out of the list.
    pub fn remove(&mut self, i: usize) -> Result<[f64; 2], SegmentError> {
        if i >= self.0.len() {
            return Err(SegmentError::NoSuchExclusion(i));
        }
        Ok(self.0.remove(i))
    }

    /// The ranges sorted, overlapping ones merged, with a warning for each merge.
    pub fn merged(&self) -> (Vec<[f64; 2]>, Vec<String>) {
        let mut v = self.0.clone();
        v.sort_by(|a, b| a[0].total_cmp(&b[0]));
        let mut out: Vec<[f64; 2]> = Vec::new();
        let mut warnings = Vec::new();
        for r in v {
            match out.last_mut() {
                Some(last) if r[0] < last[1] => {
                    warnings.push(format!(
                        "exclusions {}:{} and {}:{} overlap; excluded as one range {}:{}",
                        last[0],
                        last[1],
                        r[0],
                        r[1],
                        last[0],
                        last[1].max(r[1])
                    ));
                    last[1] = last[1].max(r[1]);
                }
                _ => out.push(r),
            }
        }
        (out, warnings)
    }
}

/// The list as `--exclude` reads it (`0:600,3600:3700`).
impl std::fmt::Display for Exclusions {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let parts: Vec<String> = self
            .0
            .iter()
            .map(|r| format!("{}:{}", r[0], r[1]))
            .collect();
        f.write_str(&parts.join(","))
    }
}

/// The JSON of a report's segments: ranges half-open [start_s, end_s) in seconds from the first
/// sample; `kept_s` = kept samples / rate.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SegmentReport {
    pub kept_s: f64,
    pub kept: Vec<[f64; 2]>,
    pub gaps: Vec<[f64; 2]>,
    pub excluded: Vec<[f64; 2]>,
    pub dropped_cells: usize,
}

impl Segments {
    /// A series of `n` samples with the time gaps `gaps` (from [`find_gaps`]).
    pub fn with_gaps(n: usize, gaps: &[Gap]) -> Segments {
        Segments::with_gaps_and_holes(n, gaps, &[])
    }

    /// A series of `n` samples with the time gaps `gaps` and the dropped cells `holes`
    /// ([before, count]: `count` cells with no sample just before sample `before`, ascending).
    /// A hole at a gap joins the gap; one before the first sample or after the last is none.
    pub fn with_gaps_and_holes(n: usize, gaps: &[Gap], holes: &[[usize; 2]]) -> Segments {
        let holes: Vec<[usize; 2]> = holes
            .iter()
            .copied()
            .filter(|h| h[0] > 0 && h[0] < n && h[1] > 0)
            .collect();
        if gaps.is_empty() && holes.is_empty() {
            return Segments::default();
        }
        let mut runs = Vec::with_capacity(gaps.len() + 1);
        let mut gap_cells = Vec::with_capacity(gaps.len());
        let mut kept_holes = Vec::with_capacity(holes.len());
        let (mut start, mut at, mut inside) = (0usize, 0u64, 0u64);
        let mut h = holes.iter().peekable();
        for g in gaps {
            let mut missing = g.missing;
            while let Some(&&[b, c]) = h.peek() {
                if b > g.before {
                    break;
                }
                if b == g.before {
                    missing += c as u64;
                } else {
                    inside += c as u64;
                    kept_holes.push([b, c]);
                }
                h.next();
            }
            let len = g.before - start;
            runs.push(Run {
                start,
                len,
                at,
                holes: inside,
            });
            let end = at + len as u64 + inside;
            gap_cells.push([end, end + missing]);
            at = end + missing;
            start = g.before;
            inside = 0;
        }
        for &[b, c] in h {
            inside += c as u64;
            kept_holes.push([b, c]);
        }
        runs.push(Run {
            start,
            len: n - start,
            at,
            holes: inside,
        });
        Segments {
            runs,
            gaps: gap_cells,
            holes: kept_holes,
            ..Segments::default()
        }
    }

    /// A mask of the runs `runs` (in time order, samples consecutive from 0) with the dropped
    /// cells `holes` ([before, count], ascending, each inside its run and counted in its
    /// `Run::holes`); the cells between runs are gaps. A decimated series' mask
    /// ([`crate::core::timeseries::correlation::decimate_kept`]).
    pub fn from_runs(runs: Vec<Run>, holes: Vec<[usize; 2]>) -> Segments {
        if runs.len() <= 1 && runs.first().is_none_or(|r| r.at == 0) && holes.is_empty() {
            return Segments::default();
        }
        let gaps = runs
            .windows(2)
            .filter(|w| w[1].at > w[0].end_at())
            .map(|w| [w[0].end_at(), w[1].at])
            .collect();
        Segments {
            runs,
            gaps,
            holes,
            ..Segments::default()
        }
    }

    /// The holes (dropped cells, [before, count]) inside run `r`.
    pub fn holes_in(&self, r: &Run) -> &[[usize; 2]] {
        let lo = self.holes.partition_point(|h| h[0] <= r.start);
        let hi = self.holes.partition_point(|h| h[0] < r.start + r.len);
        &self.holes[lo..hi.max(lo)]
    }

    /// Run `r` of the samples `y` laid on its grid: a sample at each cell, NaN in its holes.
    pub fn grid_of(&self, y: &[f64], r: &Run) -> Vec<f64> {
        let mut g = Vec::with_capacity(r.span());
        let mut h = self.holes_in(r).iter().peekable();
        for i in r.range() {
            while let Some(&&[b, k]) = h.peek() {
                if b > i {
                    break;
                }
                if b == i {
                    g.extend(std::iter::repeat_n(f64::NAN, k));
                }
                h.next();
            }
            g.push(y[i]);
        }
        g
    }

    /// The sample ranges of a series of `n` samples that are contiguous in time: the runs split
    /// at their holes. Welch's segments and the low-pass filter live inside one of them.
    pub fn pieces(&self, n: usize) -> Vec<std::ops::Range<usize>> {
        let mut out = Vec::new();
        for r in self.runs(n) {
            let mut from = r.start;
            for &[b, _] in self.holes_in(&r) {
                if b > from {
                    out.push(from..b);
                }
                from = b;
            }
            if r.start + r.len > from {
                out.push(from..r.start + r.len);
            }
        }
        out
    }

    /// The map between sample indices and grid positions of a series of `n` samples.
    pub fn grid_map(&self, n: usize) -> GridMap {
        if self.is_contiguous() {
            return GridMap {
                n,
                ..GridMap::default()
            };
        }
        let runs = self.runs(n);
        let mut cum = 0u64;
        GridMap {
            n,
            starts: runs.iter().map(|r| r.start).collect(),
            ats: runs.iter().map(|r| r.at).collect(),
            hole_before: self.holes.iter().map(|h| h[0]).collect(),
            hole_cum: self
                .holes
                .iter()
                .map(|h| {
                    cum += h[1] as u64;
                    cum
                })
                .collect(),
        }
    }

    /// One past the last kept sample's grid position (the log's length on the grid) of a
    /// series of `n` samples.
    pub fn grid_len(&self, n: usize) -> u64 {
        self.runs(n).last().map(|r| r.end_at()).unwrap_or(0)
    }

    /// Each sample's grid position (samples since the first sample's time) in a series of `n`
    /// samples: its time is position / rate.
    pub fn positions(&self, n: usize) -> Vec<u64> {
        let mut out = Vec::with_capacity(n);
        for r in self.runs(n) {
            let mut at = r.at;
            let mut h = self.holes_in(&r).iter().peekable();
            for i in r.range() {
                while let Some(&&[b, k]) = h.peek() {
                    if b > i {
                        break;
                    }
                    if b == i {
                        at += k as u64;
                    }
                    h.next();
                }
                out.push(at);
                at += 1;
            }
        }
        out
    }

    /// Whether some run holds dropped cells (the estimators' fill rule applies).
    pub fn has_holes(&self) -> bool {
        !self.holes.is_empty()
    }

    /// The runs of a series of `n` samples (one run when nothing is missing).
    pub fn runs(&self, n: usize) -> Vec<Run> {
        if self.runs.is_empty() {
            vec![Run::new(0, n, 0)]
        } else {
            self.runs.clone()
        }
    }

    /// Whether every sample lies next to the one before it in time (no gap, nothing excluded):
    /// every estimator's gap-free path applies.
    pub fn is_contiguous(&self) -> bool {
        self.runs.len() <= 1 && self.runs.first().is_none_or(|r| r.at == 0) && self.holes.is_empty()
    }

    /// Whether anything is missing or left out (gaps, exclusions or dropped cells).
    pub fn is_trivial(&self) -> bool {
        self.is_contiguous()
            && self.gaps.is_empty()
            && self.excluded.is_empty()
            && self.dropped_cells == 0
    }

    pub fn dropped_cells(&self) -> usize {
        self.dropped_cells
    }

    /// Counts samples dropped for bad cells (where they lie is the holes', [`Self::with_gaps_and_holes`]).
    pub fn add_dropped(&mut self, count: usize) {
        self.dropped_cells += count;
    }

    /// The longest run's length, for a series of `n` samples.
    pub fn longest(&self, n: usize) -> usize {
        self.runs(n).iter().map(|r| r.len).max().unwrap_or(0)
    }

    /// Removes the samples at the sorted, distinct indices `idx` (3σ outliers) of a series of
    /// `n` samples: each becomes a dropped cell — a hole inside its run (the samples after it
    /// keep their place in time), or, at a run's edge, a run one sample shorter.
    pub fn remove_samples(&mut self, n: usize, idx: &[usize]) {
        self.dropped_cells += idx.len();
        if idx.is_empty() {
            return;
        }
        // a hole breaks the phase's link: the angle after it is not known
        self.phase_starts.clear();
        let runs = self.runs(n);
        let mut new_runs = Vec::with_capacity(runs.len());
        let mut new_holes = Vec::with_capacity(self.holes.len() + idx.len());
        let (mut ri, mut hi, mut out) = (0usize, 0usize, 0usize);
        for r in &runs {
            // sample i of the run lies at grid g; a kept sample more than one cell after the
            // kept one before it has a hole before it
            let mut g = r.at;
            let (mut first, mut last_g, mut count, mut inside) = (None, 0u64, 0usize, 0u64);
            let start_out = out;
            for i in r.range() {
                while hi < self.holes.len() && self.holes[hi][0] <= i {
                    if self.holes[hi][0] == i {
                        g += self.holes[hi][1] as u64;
                    }
                    hi += 1;
                }
                while ri < idx.len() && idx[ri] < i {
                    ri += 1;
                }
                let removed = ri < idx.len() && idx[ri] == i;
                if !removed {
                    if first.is_none() {
                        first = Some(g);
                    } else if g > last_g + 1 {
                        new_holes.push([out, (g - last_g - 1) as usize]);
                        inside += g - last_g - 1;
                    }
                    last_g = g;
                    out += 1;
                    count += 1;
                }
                g += 1;
            }
            if let Some(at) = first {
                new_runs.push(Run {
                    start: start_out,
                    len: count,
                    at,
                    holes: inside,
                });
            }
        }
        self.runs = new_runs;
        self.holes = new_holes;
        if self.is_trivial_layout() {
            self.runs.clear();
        }
    }

    /// One run from grid 0 with no holes: the default layout.
    fn is_trivial_layout(&self) -> bool {
        self.runs.len() == 1 && self.runs[0].at == 0 && self.runs[0].holes == 0
    }

    /// Angle input differenced into rates: each run loses its last sample (no rate spans a gap).
    pub fn differenced(&self) -> Segments {
        if self.runs.is_empty() {
            return self.clone();
        }
        let mut out = self.clone();
        let mut start = 0;
        out.runs = Vec::with_capacity(self.runs.len());
        for r in &self.runs {
            if r.len >= 2 {
                out.runs.push(Run::new(start, r.len - 1, r.at));
                start += r.len - 1;
            }
        }
        out
    }

    /// Angle input: `firsts`, the angle at each run's first sample as read, kept so that the
    /// phase is known across gaps ([`Segments::phase_starts`]); call before [`Self::differenced`]
    /// (which drops the runs of one sample, as this does).
    pub fn link_angles(&mut self, firsts: &[f64]) {
        self.phase_starts = self
            .runs
            .iter()
            .zip(firsts)
            .filter(|(r, _)| r.len >= 2)
            .map(|(_, a)| *a)
            .collect();
    }

    /// The angle at each run's first phase point, for angle input with gaps (None otherwise:
    /// the phase of one run says nothing of another's).
    pub fn phase_starts(&self) -> Option<&[f64]> {
        (!self.phase_starts.is_empty() && self.phase_starts.len() == self.runs.len())
            .then_some(&self.phase_starts[..])
    }

    /// The samples a differenced angle series keeps: the index of every angle sample that is
    /// the last of its run (whose rate would span a gap), ascending.
    pub fn run_ends(&self) -> Vec<usize> {
        self.runs
            .iter()
            .filter(|r| r.len > 0)
            .map(|r| r.start + r.len - 1)
            .collect()
    }

    /// Leaves out the ranges `ex` (seconds from the first sample, sample k being at k/rate) of
    /// the `samples`: they are removed and the runs split. Returns warnings (merged ranges,
    /// ranges beyond the log).
    pub fn exclude(
        &mut self,
        samples: &mut Vec<f64>,
        ex: &Exclusions,
        rate_hz: f64,
    ) -> Result<Vec<String>, SegmentError> {
        let (ranges, mut warnings) = ex.merged();
        if ranges.is_empty() {
            return Ok(warnings);
        }
        let n = samples.len();
        let runs = self.runs(n);
        let span = runs.last().map(|r| r.end_at()).unwrap_or(0);
        // grid positions g with start ≤ g/rate < end: [ceil(start·rate), ceil(end·rate))
        let mut grid: Vec<[u64; 2]> = Vec::new();
        for [s, e] in &ranges {
            let a = (s * rate_hz).ceil().min(span as f64) as u64;
            let b = (e * rate_hz).ceil().min(span as f64) as u64;
            if a >= b {
                warnings.push(format!(
                    "exclusion {s}:{e} lies beyond the log's {:.6} s: nothing left out",
                    span as f64 / rate_hz
                ));
                continue;
            }
            grid.push([a, b]);
        }
        if grid.is_empty() {
            return Ok(warnings);
        }
        let mut kept = Vec::with_capacity(n);
        let mut new_runs: Vec<Run> = Vec::new();
        let mut new_holes: Vec<[usize; 2]> = Vec::new();
        let linked = self.phase_starts().map(|p| p.to_vec());
        let mut new_starts = Vec::new();
        // whether a grid range [lo, hi) touches an excluded range
        let touches = |lo: u64, hi: u64| {
            let k = grid.partition_point(|x| x[1] <= lo);
            k < grid.len() && grid[k][0] < hi
        };
        let mut hi_ix = 0usize;
        for (ri, r) in runs.iter().enumerate() {
            // walk the run's samples at their grid positions: a kept sample starts a new run
            // when an excluded range lies between it and the kept sample before it, and has a
            // hole before it when only dropped cells do
            let mut g = r.at;
            let mut last: Option<u64> = None;
            let mut before = 0.0f64;
            for i in r.range() {
                while hi_ix < self.holes.len() && self.holes[hi_ix][0] <= i {
                    if self.holes[hi_ix][0] == i {
                        g += self.holes[hi_ix][1] as u64;
                    }
                    hi_ix += 1;
                }
                if !touches(g, g + 1) {
                    match last {
                        Some(l) if !touches(l + 1, g) => {
                            if g > l + 1 {
                                new_holes.push([kept.len(), (g - l - 1) as usize]);
                                if let Some(run) = new_runs.last_mut() {
                                    run.holes += g - l - 1;
                                }
                            }
                            if let Some(run) = new_runs.last_mut() {
                                run.len += 1;
                            }
                        }
                        _ => {
                            if let Some(p) = &linked {
                                // the phase at the piece's first point: the run's, plus its
                                // samples before the piece (rate · s)
                                new_starts.push(p[ri] + before / rate_hz);
                            }
                            new_runs.push(Run::new(kept.len(), 1, g));
                        }
                    }
                    kept.push(samples[i]);
                    last = Some(g);
                }
                before += samples[i];
                g += 1;
            }
        }
        if kept.is_empty() {
            return Err(SegmentError::NothingLeft);
        }
        // the first kept sample stays the time origin of the report (seconds from the log's
        // first sample)
        *samples = kept;
        self.runs = new_runs;
        self.holes = new_holes;
        self.phase_starts = new_starts;
        self.excluded.extend(grid);
        Ok(warnings)
    }

    /// The report's view, for a series of `n` samples at `rate_hz`.
    pub fn report(&self, n: usize, rate_hz: f64) -> SegmentReport {
        let s = |g: u64| g as f64 / rate_hz;
        let pair = |r: &[u64; 2]| [s(r[0]), s(r[1])];
        SegmentReport {
            kept_s: n as f64 / rate_hz,
            kept: self
                .runs(n)
                .iter()
                .map(|r| [s(r.at), s(r.end_at())])
                .collect(),
            gaps: self.gaps.iter().map(pair).collect(),
            excluded: self.excluded.iter().map(pair).collect(),
            dropped_cells: self.dropped_cells,
        }
    }

    /// One sentence for a report's warnings, where anything is missing; None otherwise.
    pub fn sentence(&self, n: usize, rate_hz: f64) -> Option<String> {
        (!self.is_trivial()).then(|| self.report(n, rate_hz).sentence())
    }
}

/// The total length (s) of half-open ranges.
fn total_s(v: &[[f64; 2]]) -> f64 {
    v.iter().map(|p| p[1] - p[0]).sum()
}

impl SegmentReport {
    /// The log's span in seconds from its first sample: the end of its last kept run, gap or
    /// exclusion (an exclusion at the end still belongs to the log a drag may reach).
    pub fn span_s(&self) -> f64 {
        self.excluded
            .iter()
            .chain(&self.kept)
            .chain(&self.gaps)
            .map(|r| r[1])
            .fold(0.0f64, f64::max)
    }

    /// The time gaps' total length, and the longest with where it starts (s); None without gaps.
    pub fn gap_summary(&self) -> Option<(f64, f64, f64)> {
        let longest = self
            .gaps
            .iter()
            .copied()
            .max_by(|a, b| (a[1] - a[0]).total_cmp(&(b[1] - b[0])))?;
        Some((total_s(&self.gaps), longest[1] - longest[0], longest[0]))
    }

    /// What was kept and why, in one sentence (a report's warning).
    pub fn sentence(&self) -> String {
        let mut parts = vec![format!(
            "{:.6} s kept in {} run(s)",
            self.kept_s,
            self.kept.len()
        )];
        if let Some((total, longest, at)) = self.gap_summary() {
            parts.push(format!(
                "{} time gap(s) of {total:.6} s in all (longest {longest:.6} s at {at:.6} s), never bridged",
                self.gaps.len()
            ));
        }
        if !self.excluded.is_empty() {
            parts.push(format!(
                "{} range(s) excluded, {:.6} s",
                self.excluded.len(),
                total_s(&self.excluded)
            ));
        }
        if self.dropped_cells > 0 {
            parts.push(format!(
                "{} dropped cell(s): an Allan or Hadamard cluster counts where at least {:.0} % of its samples are present, its mean taken over those",
                self.dropped_cells,
                100.0 * MIN_FILL
            ));
        }
        format!("{}; every cluster lies within one run", parts.join("; "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_missing_sample_on_a_clean_clock_is_a_gap() {
        let mut t: Vec<f64> = (0..100).map(|i| i as f64 * 0.01).collect();
        t.remove(40);
        let g = find_gaps(&t, 0.01);
        assert_eq!(
            g,
            vec![Gap {
                before: 40,
                missing: 1
            }]
        );
        // near the end: fewer than GAP_CONFIRM samples after it still confirm it
        let mut t: Vec<f64> = (0..100).map(|i| i as f64 * 0.01).collect();
        t.drain(95..98);
        assert_eq!(find_gaps(&t, 0.01)[0].missing, 3);
    }

    #[test]
    fn two_gaps_close_together_are_each_counted_once() {
        // PX4's sample.ulg at 59 s: a step of 6.2 T then one of 3 T: 5 and 2 samples missing
        let mut t: Vec<f64> = (0..40).map(|i| i as f64 * 0.004).collect();
        t.extend((0..40).map(|i| 0.156 + 0.0248 + i as f64 * 0.004));
        let k = 40 + 1;
        for v in &mut t[k..] {
            *v += 0.008;
        }
        let g = find_gaps(&t, 0.004);
        assert_eq!(
            g.iter().map(|g| (g.before, g.missing)).collect::<Vec<_>>(),
            vec![(40, 5), (41, 2)]
        );
    }

    #[test]
    fn a_late_stamp_and_a_burst_are_not_gaps() {
        let mut t: Vec<f64> = (0..100).map(|i| i as f64 * 0.01).collect();
        t[30] += 0.009; // late, the next on time: steps 1.9 T then 0.1 T
        for (k, v) in t.iter_mut().enumerate().skip(60).take(4) {
            *v = 0.63 + (k - 60) as f64 * 0.0001; // a delay of 3 T then a burst of 4
        }
        assert!(find_gaps(&t, 0.01).is_empty(), "{:?}", find_gaps(&t, 0.01));
    }

    #[test]
    fn runs_from_gaps_exclusions_and_removals() {
        let gaps = [Gap {
            before: 4,
            missing: 2,
        }];
        let mut s = Segments::with_gaps(10, &gaps);
        assert_eq!(s.runs(10), vec![Run::new(0, 4, 0), Run::new(4, 6, 6)]);
        let mut y: Vec<f64> = (0..10).map(|i| i as f64).collect();
        // grid 7 and 8 (samples 5, 6) left out at 1 Hz
        let ex: Exclusions = "7:9".parse().unwrap();
        s.exclude(&mut y, &ex, 1.0).unwrap();
        assert_eq!(y, vec![0., 1., 2., 3., 4., 7., 8., 9.]);
        assert_eq!(
            s.runs(8)
                .iter()
                .map(|r| (r.start, r.len, r.at))
                .collect::<Vec<_>>(),
            vec![(0, 4, 0), (4, 1, 6), (5, 3, 9)]
        );
        let rep = s.report(8, 1.0);
        assert_eq!(rep.gaps, vec![[4.0, 6.0]]);
        assert_eq!(rep.excluded, vec![[7.0, 9.0]]);
        assert_eq!(rep.kept_s, 8.0);
        // sample 4 is the last of its run (the run shrinks), sample 6 inside one (a hole)
        s.remove_samples(8, &[4, 6]);
        assert_eq!(
            s.runs(6)
                .iter()
                .map(|r| (r.start, r.len, r.at, r.holes))
                .collect::<Vec<_>>(),
            vec![(0, 4, 0, 0), (4, 2, 9, 1)]
        );
        assert_eq!(s.holes_in(&s.runs(6)[1]), &[[5, 1]]);
        assert_eq!(s.dropped_cells(), 2);
        assert_eq!(s.report(6, 1.0).kept, vec![[0.0, 4.0], [9.0, 12.0]]);
    }

    #[test]
    fn holes_keep_their_cells_through_exclusions() {
        // grid: samples 0–2 at 0–2, a hole at 3, samples 3–5 at 4–6, holes at 7 and 8,
        // samples 6–9 at 9–12
        let mut s = Segments::with_gaps_and_holes(10, &[], &[[3, 1], [6, 2]]);
        let r = s.runs(10);
        assert_eq!((r[0].span(), r[0].end_at()), (13, 13));
        // the contiguous pieces and each sample's cell, as the comment above lays them out
        assert_eq!(s.pieces(10), vec![0..3, 3..6, 6..10]);
        assert_eq!(s.positions(10), vec![0, 1, 2, 4, 5, 6, 9, 10, 11, 12]);
        let m = s.grid_map(10);
        let by_map: Vec<u64> = (0..10).map(|i| m.position(i)).collect();
        assert_eq!(by_map, s.positions(10));
        // the first sample at or after each cell: a hole's cells map to the sample after it
        assert_eq!(
            (0..14).map(|p| m.index_at(p)).collect::<Vec<_>>(),
            vec![0, 1, 2, 3, 3, 4, 5, 6, 6, 6, 7, 8, 9, 10]
        );
        assert_eq!(s.grid_len(10), 13);
        assert!((0..10).all(|i| m.run_of(i) == 0));
        let mut y: Vec<f64> = (0..10).map(|i| i as f64).collect();
        // grid 5 (sample 4) left out at 1 Hz: the run splits there, both holes stay
        s.exclude(&mut y, &"5:6".parse().unwrap(), 1.0).unwrap();
        assert_eq!(y, vec![0., 1., 2., 3., 5., 6., 7., 8., 9.]);
        assert_eq!(
            s.runs(9)
                .iter()
                .map(|r| (r.start, r.len, r.at, r.holes))
                .collect::<Vec<_>>(),
            vec![(0, 4, 0, 1), (4, 5, 6, 2)]
        );
        assert_eq!(s.holes_in(&s.runs(9)[0]), &[[3, 1]]);
        assert_eq!(s.holes_in(&s.runs(9)[1]), &[[5, 2]]);
        assert_eq!(s.report(9, 1.0).kept, vec![[0.0, 5.0], [6.0, 13.0]]);
        // an exclusion over a hole and its neighbours takes the hole with them
        s.exclude(&mut y, &"2:5".parse().unwrap(), 1.0).unwrap();
        assert_eq!(y, vec![0., 1., 5., 6., 7., 8., 9.]);
        assert_eq!(
            s.runs(7)
                .iter()
                .map(|r| (r.start, r.len, r.at, r.holes))
                .collect::<Vec<_>>(),
            vec![(0, 2, 0, 0), (2, 5, 6, 2)]
        );
        // removing the first sample of a run moves its start; one inside makes a hole
        s.remove_samples(7, &[2, 5]);
        assert_eq!(
            y.len(),
            7,
            "(remove_samples leaves the samples to its caller)"
        );
        assert_eq!(
            s.runs(5)
                .iter()
                .map(|r| (r.start, r.len, r.at, r.holes))
                .collect::<Vec<_>>(),
            vec![(0, 2, 0, 0), (2, 3, 9, 1)]
        );
        assert_eq!(s.holes_in(&s.runs(5)[1]), &[[4, 1]]);
    }

    #[test]
    fn bad_exclusions_are_refused_or_warned() {
        assert!(matches!(
            "5:3".parse::<Exclusions>(),
            Err(SegmentError::Empty { .. })
        ));
        assert!(matches!(
            "NaN:3".parse::<Exclusions>(),
            Err(SegmentError::Empty { .. })
        ));
        assert!(matches!(
            "5".parse::<Exclusions>(),
            Err(SegmentError::Syntax(_))
        ));
        let ex: Exclusions = "0:5, 3:8\n# warm-up\n100:200".parse().unwrap();
        let mut y = vec![1.0; 20];
        let mut s = Segments::default();
        let w = s.exclude(&mut y, &ex, 1.0).unwrap();
        assert!(w.iter().any(|w| w.contains("overlap")), "{w:?}");
        assert!(w.iter().any(|w| w.contains("beyond")), "{w:?}");
        assert_eq!(y.len(), 12);
        let all: Exclusions = "0:100".parse().unwrap();
        assert_eq!(s.exclude(&mut y, &all, 1.0), Err(SegmentError::NothingLeft));
        assert_eq!(y.len(), 12, "a refused exclusion changes nothing");
    }

    /// Ranges dragged on the traces: sorted onto the sample cells, clamped to the log, joined
    /// with what they overlap; a click, or a drag outside the log, changes nothing.
    #[test]
    fn dragged_ranges_are_added_clamped_joined_or_refused() {
        let mut e = Exclusions::default();
        // reversed drag, ends between samples at 100 Hz
        let (r, _) = e.add_dragged(12.345, 10.001, 3600.0, 0.01).unwrap();
        assert_eq!(r, [10.0, 12.35]);
        // over the end of the log: clamped
        let (r, _) = e.add_dragged(3590.0, 4000.0, 3600.0, 0.01).unwrap();
        assert_eq!(r, [3590.0, 3600.0]);
        // over an existing exclusion: joined
        let (r, text) = e.add_dragged(11.0, 20.0, 3600.0, 0.01).unwrap();
        assert_eq!(r, [10.0, 20.0]);
        assert!(text.contains("joined"), "{text}");
        assert_eq!(e.0, vec![[10.0, 20.0], [3590.0, 3600.0]]);
        // a click, outside the log, not finite: refused, the list unchanged
        let before = e.clone();
        assert!(matches!(
            e.add_dragged(5.0, 5.004, 3600.0, 0.01),
            Err(SegmentError::TooNarrow { .. })
        ));
        assert!(matches!(
            e.add_dragged(-50.0, -1.0, 3600.0, 0.01),
            Err(SegmentError::OutsideData { .. })
        ));
        assert!(matches!(
            e.add_dragged(3700.0, 3800.0, 3600.0, 0.01),
            Err(SegmentError::OutsideData { .. })
        ));
        assert!(e.add_dragged(f64::NAN, 1.0, 3600.0, 0.01).is_err());
        assert_eq!(e, before);
        // the list reads back as --exclude writes it, and loses a range by its number
        let text = e.to_string();
        assert_eq!(text, "10:20,3590:3600");
        assert_eq!(text.parse::<Exclusions>().unwrap(), e);
        assert_eq!(e.remove(0).unwrap(), [10.0, 20.0]);
        assert_eq!(e.remove(5), Err(SegmentError::NoSuchExclusion(5)));
        assert_eq!(e.0, vec![[3590.0, 3600.0]]);
    }
}
