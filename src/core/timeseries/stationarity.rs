//! Stationarity by the run test on segment variances — the paper's section 3.2.
//!
//! The (preprocessed) series is cut into M equal segments (default 20; a remainder of fewer than M
//! samples at the end is left out); each segment's variance (1/n) is compared with a threshold —
//! (max + min)/2 as the paper does, or the median — giving a sequence of signs (+ above, − at or
//! below). The number of runs r (maximal blocks of equal sign) of a random sequence with n₊ plus
//! and n₋ minus signs has the exact distribution
//!
//! P(R = 2k) = 2 C(n₊−1, k−1) C(n₋−1, k−1) / C(n, n₊),
//! P(R = 2k+1) = [C(n₊−1, k) C(n₋−1, k−1) + C(n₊−1, k−1) C(n₋−1, k)] / C(n, n₊),
//!
//! computed in log space (log-gamma). At significance α the lower critical value is the largest r
//! with P(R ≤ r) ≤ α/2, the upper the smallest r with P(R ≥ r) ≤ α/2; the series is accepted as
//! stationary iff lower < r < upper. A bound that does not exist (a lopsided split, where even
//! the most extreme r is not improbable enough) is `None`, and that side never rejects. The exact
//! distribution is used up to n = 10 000 segments; beyond, the normal approximation with mean
//! 2n₊n₋/n + 1 and variance 2n₊n₋(2n₊n₋ − n)/(n²(n − 1)) (no segmentation anyone uses comes close).
//!
//! The paper's example: n₊ = n₋ = 10 at α = 0.05 gives (6, 16), and its r = 15 is accepted.

use serde::{Deserialize, Serialize};

/// How the threshold between + and − is chosen.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum Threshold {
    /// (max + min)/2, as the paper
    #[default]
    Midrange,
    Median,
}

impl std::str::FromStr for Threshold {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "midrange" => Ok(Threshold::Midrange),
            "median" => Ok(Threshold::Median),
            o => Err(format!(
                "unknown threshold '{o}': expected midrange or median"
            )),
        }
    }
}

impl std::fmt::Display for Threshold {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Threshold::Midrange => "midrange",
            Threshold::Median => "median",
        })
    }
}

/// The run test's result.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, schemars::JsonSchema)]
pub struct RunTest {
    pub segments: usize,
    pub segment_len: usize,
    /// the variance of each segment (units²)
    pub variances: Vec<f64>,
    pub threshold: f64,
    pub threshold_kind: Threshold,
    pub runs: usize,
    pub n_plus: usize,
    pub n_minus: usize,
    pub alpha: f64,
    pub lower: Option<usize>,
    pub upper: Option<usize>,
    pub stationary: bool,
    /// "exact" or "normal"
    pub method: String,
    /// segments of the time grid left out because they straddle a gap or an exclusion, or hold
    /// fewer than half their samples ([`run_test_kept`]; 0 for a series without gaps)
    #[serde(default)]
    pub dropped: usize,
}

/// Errors of the run test.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum RunTestError {
    #[error("the run test needs at least 2 segments, got {0}")]
    TooFewSegments(usize),
    #[error("{n} samples cannot make {segments} segments of at least 2 samples")]
    TooShort { n: usize, segments: usize },
    #[error("significance must be in (0, 1), got {0}")]
    BadAlpha(f64),
    #[error(
        "{kept} segments lie inside kept ranges ({dropped} straddle a gap or an exclusion): the run test needs at least 2; ask for fewer, longer segments"
    )]
    TooFewKept { kept: usize, dropped: usize },
}

fn ln_choose(n: usize, k: usize) -> f64 {
    if k > n {
        return f64::NEG_INFINITY;
    }
    ln_gamma(n as f64 + 1.0) - ln_gamma(k as f64 + 1.0) - ln_gamma((n - k) as f64 + 1.0)
}

fn ln_gamma(x: f64) -> f64 {
    statrs::function::gamma::ln_gamma(x)
}

/// P(R = r) for n₊ plus and n₋ minus signs (exact).
pub fn runs_pmf(r: usize, n_plus: usize, n_minus: usize) -> f64 {
    let n = n_plus + n_minus;
    if n_plus == 0 || n_minus == 0 {
        return if r == 1 { 1.0 } else { 0.0 };
    }
    if r < 2 {
        return 0.0;
    }
    let denom = ln_choose(n, n_plus);
    let k = r / 2;
    if r.is_multiple_of(2) {
        (2f64.ln() + ln_choose(n_plus - 1, k - 1) + ln_choose(n_minus - 1, k - 1) - denom).exp()
    } else {
        let a = (ln_choose(n_plus - 1, k) + ln_choose(n_minus - 1, k - 1) - denom).exp();
        let b = (ln_choose(n_plus - 1, k - 1) + ln_choose(n_minus - 1, k) - denom).exp();
        a + b
    }
}

/// The critical values (lower, upper) of the number of runs at significance α.
pub fn critical_values(
    n_plus: usize,
    n_minus: usize,
    alpha: f64,
) -> (Option<usize>, Option<usize>) {
    if n_plus == 0 || n_minus == 0 {
        return (None, None);
    }
    let rmax = 2 * n_plus.min(n_minus) + usize::from(n_plus != n_minus);
    let pmf: Vec<f64> = (0..=rmax).map(|r| runs_pmf(r, n_plus, n_minus)).collect();
    let mut lower = None;
    let mut cum = 0.0;
    for (r, p) in pmf.iter().enumerate() {
        cum += p;
        if cum <= alpha / 2.0 + 1e-12 {
            lower = Some(r);
        } else {
            break;
        }
    }
    // r = 0, 1 are impossible when both signs occur: P(R ≤ 1) = 0 is not a rejection region
    if lower.is_some_and(|l| l < 2) {
        lower = None;
    }
    let mut upper = None;
    let mut cum = 0.0;
    for r in (0..=rmax).rev() {
        cum += pmf[r];
        if cum <= alpha / 2.0 + 1e-12 {
            upper = Some(r);
        } else {
            break;
        }
    }
    (lower, upper)
}

fn normal_bounds(n_plus: usize, n_minus: usize, alpha: f64) -> (Option<usize>, Option<usize>) {
    use statrs::distribution::{ContinuousCDF, Normal};
    let (a, b) = (n_plus as f64, n_minus as f64);
    let n = a + b;
    let mean = 2.0 * a * b / n + 1.0;
    let var = 2.0 * a * b * (2.0 * a * b - n) / (n * n * (n - 1.0));
    let z = Normal::standard().inverse_cdf(1.0 - alpha / 2.0);
    let lo = (mean - z * var.sqrt()).floor();
    let hi = (mean + z * var.sqrt()).ceil();
    ((lo >= 2.0).then_some(lo as usize), Some(hi as usize))
}

/// Sign runs in a sequence of booleans.
pub fn count_runs(signs: &[bool]) -> usize {
    if signs.is_empty() {
        return 0;
    }
    1 + signs.windows(2).filter(|w| w[0] != w[1]).count()
}

/// The paper's run test on `segments` segment variances of `y`.
pub fn run_test(
    y: &[f64],
    segments: usize,
    alpha: f64,
    threshold: Threshold,
) -> Result<RunTest, RunTestError> {
    if segments < 2 {
        return Err(RunTestError::TooFewSegments(segments));
    }
    if !(alpha > 0.0 && alpha < 1.0) {
        return Err(RunTestError::BadAlpha(alpha));
    }
    let len = y.len() / segments;
    if len < 2 {
        return Err(RunTestError::TooShort {
            n: y.len(),
            segments,
        });
    }
    let variances: Vec<f64> = y
        .chunks_exact(len)
        .take(segments)
        .map(|s| {
            let m = s.iter().sum::<f64>() / len as f64;
            s.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / len as f64
        })
        .collect();
    Ok(judge(variances, len, 0, alpha, threshold))
}

/// The run test of a series in kept runs (`y` the kept samples, `mask` where they lie): the
/// `segments` equal segments are laid on the time grid from the first kept sample to the last,
/// as [`run_test`] lays them on a series without gaps; a segment that straddles a gap or an
/// exclusion (a cell outside every run), or holds fewer than half its cells' samples (dropped
/// cells), is left out and counted in `dropped`; each other segment's variance is over its
/// present samples. With nothing missing it is [`run_test`].
pub fn run_test_kept(
    y: &[f64],
    mask: &crate::core::segments::Segments,
    segments: usize,
    alpha: f64,
    threshold: Threshold,
) -> Result<RunTest, RunTestError> {
    if mask.is_contiguous() {
        return run_test(y, segments, alpha, threshold);
    }
    if segments < 2 {
        return Err(RunTestError::TooFewSegments(segments));
    }
    if !(alpha > 0.0 && alpha < 1.0) {
        return Err(RunTestError::BadAlpha(alpha));
    }
    let runs = mask.runs(y.len());
    let (Some(first), Some(last)) = (runs.first(), runs.last()) else {
        return Err(RunTestError::TooShort { n: 0, segments });
    };
    let (from, to) = (first.at, last.end_at());
    let len = ((to - from) / segments as u64) as usize;
    if len < 2 {
        return Err(RunTestError::TooShort {
            n: y.len(),
            segments,
        });
    }
    let grids: Vec<Vec<f64>> = runs.iter().map(|r| mask.grid_of(y, r)).collect();
    let mut variances = Vec::with_capacity(segments);
    let mut dropped = 0;
    for j in 0..segments as u64 {
        let (a, b) = (from + j * len as u64, from + (j + 1) * len as u64);
        let inside = runs
            .iter()
            .position(|r| r.at <= a && b <= r.end_at())
            .map(|i| {
                let o = (a - runs[i].at) as usize;
                &grids[i][o..o + len]
            });
        let present: Vec<f64> = inside
            .map(|g| g.iter().copied().filter(|v| v.is_finite()).collect())
            .unwrap_or_default();
        if present.len() < 2 || 2 * present.len() < len {
            dropped += 1;
            continue;
        }
        let k = present.len() as f64;
        let m = present.iter().sum::<f64>() / k;
        variances.push(present.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / k);
    }
    if variances.len() < 2 {
        return Err(RunTestError::TooFewKept {
            kept: variances.len(),
            dropped,
        });
    }
    Ok(judge(variances, len, dropped, alpha, threshold))
}

/// The test on the segment variances.
fn judge(
    variances: Vec<f64>,
    len: usize,
    dropped: usize,
    alpha: f64,
    threshold: Threshold,
) -> RunTest {
    let segments = variances.len();
    let thr = match threshold {
        Threshold::Midrange => {
            let (lo, hi) = variances
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                    (a.min(*v), b.max(*v))
                });
            0.5 * (lo + hi)
        }
        Threshold::Median => {
            let mut s = variances.clone();
            s.sort_by(f64::total_cmp);
            let k = s.len();
            if k % 2 == 1 {
                s[k / 2]
            } else {
                0.5 * (s[k / 2 - 1] + s[k / 2])
            }
        }
    };
    let signs: Vec<bool> = variances.iter().map(|v| *v > thr).collect();
    let n_plus = signs.iter().filter(|s| **s).count();
    let n_minus = signs.len() - n_plus;
    let runs = count_runs(&signs);
    let exact = segments <= 10_000;
    let (lower, upper) = if exact {
        critical_values(n_plus, n_minus, alpha)
    } else {
        normal_bounds(n_plus, n_minus, alpha)
    };
    let stationary = lower.is_none_or(|l| runs > l) && upper.is_none_or(|u| runs < u);
    RunTest {
        segments,
        segment_len: len,
        variances,
        threshold: thr,
        threshold_kind: threshold,
        runs,
        n_plus,
        n_minus,
        alpha,
        lower,
        upper,
        stationary,
        method: if exact { "exact" } else { "normal" }.into(),
        dropped,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute force: enumerate every arrangement of n₊ pluses among n positions.
    fn brute_pmf(n_plus: usize, n_minus: usize) -> Vec<f64> {
        let n = n_plus + n_minus;
        let mut counts = vec![0u64; n + 2];
        let mut total = 0u64;
        for mask in 0u32..(1 << n) {
            if mask.count_ones() as usize != n_plus {
                continue;
            }
            let signs: Vec<bool> = (0..n).map(|i| mask & (1 << i) != 0).collect();
            counts[count_runs(&signs)] += 1;
            total += 1;
        }
        counts.iter().map(|c| *c as f64 / total as f64).collect()
    }

    #[test]
    fn pmf_matches_enumeration() {
        for (a, b) in [(3, 4), (5, 5), (2, 9), (7, 6), (1, 5)] {
            let brute = brute_pmf(a, b);
            for (r, p) in brute.iter().enumerate() {
                assert!((runs_pmf(r, a, b) - p).abs() < 1e-12, "({a},{b}) r={r}");
            }
        }
    }

    #[test]
    fn papers_example() {
        assert_eq!(critical_values(10, 10, 0.05), (Some(6), Some(16)));
        // the paper's r = 15 lies inside (6, 16)
        let (l, u) = critical_values(10, 10, 0.05);
        assert!(l.unwrap() < 15 && 15 < u.unwrap());
    }

    #[test]
    fn bounds_against_brute_force_and_tables() {
        // Critical values checked against the enumerated distribution for several splits.
        for (a, b) in [(5, 5), (8, 12), (6, 14), (10, 10), (4, 9)] {
            let pmf = brute_pmf(a, b);
            let (l, u) = critical_values(a, b, 0.05);
            let cdf = |r: usize| pmf[..=r].iter().sum::<f64>();
            let sf = |r: usize| pmf[r..].iter().sum::<f64>();
            if let Some(l) = l {
                assert!(
                    cdf(l) <= 0.025 + 1e-12 && cdf(l + 1) > 0.025,
                    "({a},{b}) lower {l}"
                );
            }
            if let Some(u) = u {
                assert!(
                    sf(u) <= 0.025 + 1e-12 && sf(u - 1) > 0.025,
                    "({a},{b}) upper {u}"
                );
            }
        }
        // Swed & Eisenhart's table: n₁ = n₂ = 5 at α = 0.05 gives lower 2, upper 10
        assert_eq!(critical_values(5, 5, 0.05), (Some(2), Some(10)));
    }

    #[test]
    fn lopsided_split_has_a_missing_bound() {
        // 2 pluses among 18 minuses: at most 5 runs; P(R ≥ 5) is far above 2.5 %, so no upper bound
        let (l, u) = critical_values(2, 18, 0.05);
        assert_eq!(u, None);
        assert!(l.is_none_or(|l| l < 3));
        // symmetric in n₊ and n₋
        assert_eq!(critical_values(18, 2, 0.05), (l, u));
    }

    #[test]
    fn white_noise_is_stationary_and_a_variance_step_is_not() {
        let mut rng = crate::core::simulate::Rng::new(4);
        let y: Vec<f64> = (0..20_000).map(|_| rng.normal()).collect();
        let t = run_test(&y, 20, 0.05, Threshold::Median).unwrap();
        assert!(t.stationary, "{t:?}");
        // variance grows steadily: variances sorted in time → 2 runs
        let z: Vec<f64> = (0..20_000)
            .map(|i| rng.normal() * (1.0 + i as f64 / 2000.0))
            .collect();
        let t = run_test(&z, 20, 0.05, Threshold::Median).unwrap();
        assert_eq!(t.runs, 2);
        assert!(!t.stationary);
    }

    /// Kept runs: the segments lie on the time grid; those straddling the gap are left out and
    /// the others' variances are those of the same cells of the full series.
    #[test]
    fn the_run_test_of_kept_runs_drops_the_segments_that_straddle_a_gap() {
        use crate::core::segments::{Gap, Segments};
        let mut rng = crate::core::simulate::Rng::new(5);
        let full: Vec<f64> = (0..2000)
            .map(|i| rng.normal() * (1.0 + (i / 100) as f64 * 0.05))
            .collect();
        // grid cells 450..720 missing
        let y: Vec<f64> = full[..450].iter().chain(&full[720..]).copied().collect();
        let mask = Segments::with_gaps(
            y.len(),
            &[Gap {
                before: 450,
                missing: 270,
            }],
        );
        let t = run_test_kept(&y, &mask, 20, 0.05, Threshold::Median).unwrap();
        assert_eq!((t.segments, t.dropped, t.segment_len), (16, 4, 100));
        let want: Vec<f64> = (0..20)
            .filter(|j| !(4..=7).contains(j))
            .map(|j| {
                let c = &full[j * 100..(j + 1) * 100];
                let m = c.iter().sum::<f64>() / 100.0;
                c.iter().map(|v| (v - m).powi(2)).sum::<f64>() / 100.0
            })
            .collect();
        for (a, b) in t.variances.iter().zip(&want) {
            assert!((a - b).abs() < 1e-12 * b, "{a} vs {b}");
        }
        // the judgement is run_test's on those variances
        assert_eq!(
            t.runs,
            count_runs(
                &t.variances
                    .iter()
                    .map(|v| *v > t.threshold)
                    .collect::<Vec<_>>()
            )
        );
        // nothing missing: the plain test
        let plain =
            run_test_kept(&full, &Segments::default(), 20, 0.05, Threshold::Median).unwrap();
        assert_eq!(plain, run_test(&full, 20, 0.05, Threshold::Median).unwrap());
        // every segment straddling: a clear error
        let e = run_test_kept(&y, &mask, 3, 0.05, Threshold::Median).unwrap_err();
        assert_eq!(
            e,
            RunTestError::TooFewKept {
                kept: 1,
                dropped: 2
            }
        );
    }
}
