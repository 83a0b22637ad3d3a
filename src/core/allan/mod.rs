//! Allan variance of an angular-rate series: the paper's non-overlapping estimator (eq. 1–2) and
//! the fully overlapping one, on several τ grids, each point with a chi-square confidence interval.
//!
//! ## Method
//! With rate samples y_i (i = 0..n), τ₀ = 1/fs and cluster size m (τ = m τ₀), the cluster means are
//! ȳ_k(m) = (1/m) Σ_{i=km}^{km+m−1} y_i. The paper's estimator (eq. 2) is
//! σ²(τ) = 1/(2(K−1)) Σ_{k=0}^{K−2} (ȳ_{k+1} − ȳ_k)², K = ⌊n/m⌋ non-overlapping clusters;
//! the overlapping one averages over every start k = 0..n−2m:
//! σ²(τ) = 1/(2 m² (n+1−2m)) Σ_k (x_{k+2m} − 2x_{k+m} + x_k)², with x the cumulative sum of y.
//! Both are computed in O(n) per τ from x, accumulated with Neumaier's compensated sum over the
//! *mean-removed* samples, so a bias 100× the noise costs no digits.
//!
//! Each point carries the number of terms, the noise type α identified at that τ by the lag-1
//! autocorrelation of the cluster means (Riley & Greenhall 2004; at most the first 2¹⁸ means are
//! used; where fewer than 30 means remain, the type of the previous τ is kept, which is the
//! fallback Stable32's users see as the noise type "carried" to long τ), the EDF from Greenhall's
//! algorithm ([`edf`]) and the 68.3 % interval from chi-square quantiles (NIST SP 1065 eq. 45).
//!
//! τ grids: `octave` m = 2^k, `decade` m = 1, 2, 4 × 10^k, `log:N` N log-spaced m per decade — all
//! three up to m = n/4 (at least four clusters, as Stable32); `all` every m up to the estimator's
//! limit (n/2 clusters of two for non-overlapping, (n−1)/2 for overlapping): O(n²), warned above
//! 10⁵ samples.
//!
//! ## References
//! * Sun, Wen, Zhang, Geng (2017), eq. 1–2.
//! * NIST SP 1065 (W. J. Riley, 2008), sections 5.2.2–5.2.4 and 5.3.
//! * W. J. Riley, C. A. Greenhall, "Power law noise identification using the lag 1
//!   autocorrelation", 18th EFTF (2004).

pub mod edf;
pub mod family;
pub mod total;

use crate::core::segments::Run;
use crate::core::units::Unit;
use serde::{Deserialize, Serialize};

/// Which Allan variance estimator.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, schemars::JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum Estimator {
    #[default]
    Overlapping,
    /// The paper's eq. 1–2.
    NonOverlapping,
}

impl std::str::FromStr for Estimator {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "overlapping" | "oadev" => Ok(Estimator::Overlapping),
            "non-overlapping" | "adev" => Ok(Estimator::NonOverlapping),
            o => Err(format!(
                "unknown estimator '{o}': expected overlapping or non-overlapping"
            )),
        }
    }
}

impl std::fmt::Display for Estimator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl Estimator {
    pub fn name(self) -> &'static str {
        match self {
            Estimator::Overlapping => "overlapping",
            Estimator::NonOverlapping => "non-overlapping",
        }
    }

    /// The name in the family's list (`--estimator`): oadev or adev.
    pub fn short_name(self) -> &'static str {
        match self {
            Estimator::Overlapping => "oadev",
            Estimator::NonOverlapping => "adev",
        }
    }
}

/// The set of cluster sizes m.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, schemars::JsonSchema,
)]
pub enum TauGrid {
    #[default]
    Octave,
    Decade,
    All,
    /// N log-spaced values of m per decade.
    Log(u32),
}

impl std::str::FromStr for TauGrid {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "octave" => Ok(TauGrid::Octave),
            "decade" => Ok(TauGrid::Decade),
            "all" => Ok(TauGrid::All),
            _ => match s.strip_prefix("log:").map(|n| n.parse::<u32>()) {
                Some(Ok(n)) if (1..=1000).contains(&n) => Ok(TauGrid::Log(n)),
                _ => Err(format!(
                    "unknown tau grid '{s}': expected octave, decade, all or log:N (N = 1..1000 per decade)"
                )),
            },
        }
    }
}

impl std::fmt::Display for TauGrid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TauGrid::Octave => f.write_str("octave"),
            TauGrid::Decade => f.write_str("decade"),
            TauGrid::All => f.write_str("all"),
            TauGrid::Log(n) => write!(f, "log:{n}"),
        }
    }
}

/// Largest m the estimator can use on n samples.
pub fn estimator_limit(n: usize, est: Estimator) -> usize {
    match est {
        Estimator::NonOverlapping => n / 2,
        Estimator::Overlapping => n.saturating_sub(1) / 2,
    }
}

/// The cluster sizes of a grid for n samples, ascending, deduplicated.
pub fn tau_grid(grid: TauGrid, n: usize, est: Estimator) -> Vec<usize> {
    let cap = (n / 4).min(estimator_limit(n, est));
    let mut ms: Vec<usize> = match grid {
        TauGrid::Octave => (0..64)
            .map(|k| 1usize.checked_shl(k).unwrap_or(usize::MAX))
            .take_while(|m| *m <= cap)
            .collect(),
        TauGrid::Decade => {
            let mut v = Vec::new();
            let mut p = 1usize;
            'outer: loop {
                for f in [1, 2, 4] {
                    let m = p.saturating_mul(f);
                    if m > cap {
                        break 'outer;
                    }
                    v.push(m);
                }
                p = p.saturating_mul(10);
            }
            v
        }
        TauGrid::Log(per) => {
            let mut v = Vec::new();
            let mut j = 0u32;
            loop {
                let m = 10f64.powf(j as f64 / per as f64).round() as usize;
                if m > cap {
                    break;
                }
                v.push(m);
                j += 1;
            }
            v
        }
        TauGrid::All => (1..=estimator_limit(n, est)).collect(),
    };
    ms.dedup();
    ms
}

/// One point of an Allan deviation curve. Deviations are in the series' rate unit, τ in s.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, schemars::JsonSchema)]
///
/// Its JSON has the keys of every deviation point of gyrolab, whatever the estimator
/// (`tau_s, m, value, lo, hi, edf, alpha, n`, as [`family::FamilyPoint`]); the keys of schema 1
/// (`tau, adev, adev_lo, adev_hi, terms`) are still read.
pub struct AllanPoint {
    #[serde(rename = "tau_s", alias = "tau")]
    pub tau: f64,
    pub m: usize,
    #[serde(rename = "value", alias = "adev")]
    pub adev: f64,
    /// lower end of the 68.3 % confidence interval (None where no EDF could be computed)
    #[serde(rename = "lo", alias = "adev_lo")]
    pub adev_lo: Option<f64>,
    #[serde(rename = "hi", alias = "adev_hi")]
    pub adev_hi: Option<f64>,
    /// number of squared differences averaged
    #[serde(rename = "n", alias = "terms")]
    pub terms: usize,
    pub edf: Option<f64>,
    /// power-law noise type α (S_y ∝ f^α) used for the EDF
    pub alpha: i32,
    /// the deviation with each of [`JACKKNIFE_GROUPS`] contiguous groups of terms left out
    /// (for the fit's jackknife interval; not serialised)
    #[serde(skip)]
    pub jackknife: Vec<Option<f64>>,
}

/// A whole Allan deviation curve.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
pub struct AllanCurve {
    pub estimator: Estimator,
    pub grid: TauGrid,
    pub units: Unit,
    pub rate_hz: f64,
    pub samples: usize,
    pub points: Vec<AllanPoint>,
    pub warnings: Vec<String>,
}

/// Errors of the Allan analysis.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum AllanError {
    #[error("too few samples for an Allan deviation: {0} (need at least 8)")]
    TooShort(usize),
    #[error("sample rate must be positive and finite, got {0} Hz")]
    BadRate(f64),
    #[error("sample {0} is not finite")]
    NotFinite(usize),
    #[error(
        "sample {index} is {value:e}: magnitudes above 1e150 overflow the Allan variance's squares (wrong units or a corrupt column?)"
    )]
    TooLarge { index: usize, value: f64 },
}

/// Checks rate samples for what the estimators cannot take.
fn check_samples(y: &[f64], rate_hz: f64) -> Result<(), AllanError> {
    if !(rate_hz.is_finite() && rate_hz > 0.0) {
        return Err(AllanError::BadRate(rate_hz));
    }
    // one pass: the first sample that is not finite or too large
    match y.iter().position(|v| !v.is_finite() || v.abs() > 1e150) {
        Some(i) if !y[i].is_finite() => Err(AllanError::NotFinite(i)),
        Some(i) => match y[i..].iter().position(|v| !v.is_finite()) {
            Some(j) => Err(AllanError::NotFinite(i + j)),
            None => Err(AllanError::TooLarge {
                index: i,
                value: y[i],
            }),
        },
        None => Ok(()),
    }
}

/// The checks every Allan-family curve makes of its input: a positive finite rate, finite
/// samples of sane size, at least 8 of them (what [`allan_deviation`] needs, and returns as its
/// error).
pub fn check_series(y: &[f64], rate_hz: f64) -> Result<(), AllanError> {
    check_samples(y, rate_hz)?;
    if y.len() < 8 {
        return Err(AllanError::TooShort(y.len()));
    }
    Ok(())
}

/// Neumaier's compensated sum.
#[derive(Default, Clone, Copy, Debug)]
struct Compensated {
    sum: f64,
    c: f64,
}

impl Compensated {
    #[inline]
    fn add(&mut self, v: f64) {
        let t = self.sum + v;
        if self.sum.abs() >= v.abs() {
            self.c += (self.sum - t) + v;
        } else {
            self.c += (v - t) + self.sum;
        }
        self.sum = t;
    }
    #[inline]
    fn value(&self) -> f64 {
        self.sum + self.c
    }
}

const SUM_BLOCK: usize = 1024;

/// Compensated sum of a slice: plain sums over blocks of 1024 (four lanes), the block sums
/// added with Neumaier's compensation — accurate to a few ulp and fast.
fn block_sum(y: &[f64]) -> Compensated {
    let mut s = Compensated::default();
    for block in y.chunks(SUM_BLOCK) {
        let mut l = [0.0f64; 4];
        let quads = block.chunks_exact(4);
        let rest = quads.remainder();
        for q in quads {
            l[0] += q[0];
            l[1] += q[1];
            l[2] += q[2];
            l[3] += q[3];
        }
        let mut b = (l[0] + l[1]) + (l[2] + l[3]);
        for v in rest {
            b += v;
        }
        s.add(b);
    }
    s
}

/// Mean of a slice, compensated (see [`block_sum`]).
pub fn mean(y: &[f64]) -> f64 {
    block_sum(y).value() / y.len() as f64
}

/// Writes the running sum of (y − mu) into `v` shifted by one: v[k] ← base + Σ_{i<k}(y_i − mu);
/// returns the total of the part. Plain sums inside blocks of 1024, compensated across blocks.
fn cumsum_part(v: &mut [f64], base: Compensated, mu: f64) -> Compensated {
    let mut off = base;
    for block in v.chunks_mut(SUM_BLOCK) {
        let b = off.value();
        let mut loc = 0.0f64;
        for slot in block.iter_mut() {
            let yk = *slot;
            *slot = b + loc;
            loc += yk - mu;
        }
        off.add(loc);
    }
    off
}

/// Turns n rate samples into the n + 1 points of their cumulative sum, in place:
/// x_0 = 0, x_{k+1} = x_k + (y_k − mean), in rate·samples. Within blocks of 1024 the running sum is
/// plain (its terms are small); the block totals are carried with Neumaier's compensation, so each
/// x_k carries about one rounding of its own magnitude, however long the series and whatever its
/// bias. Long series are done in two halves, on two threads where rayon has them (the split depends on n alone, and the
/// halves' sums are combined in a fixed order, so the result is the same on any machine).
pub fn phase_in_place(v: &mut Vec<f64>) {
    let n = v.len();
    if n == 0 {
        v.push(0.0);
        return;
    }
    let parts = chunk_count(n);
    if parts == 1 {
        let mu = mean(v);
        v.push(0.0);
        let tot = cumsum_part(&mut v[..n], Compensated::default(), mu);
        v[n] = tot.value();
        return;
    }
    let half = n / 2;
    let (s1, s2) = {
        let (a, b) = v.split_at(half);
        rayon::join(|| block_sum(a), || block_sum(b))
    };
    let mut tot = Compensated::default();
    for part in [s1.sum, s1.c, s2.sum, s2.c] {
        tot.add(part);
    }
    let mu = tot.value() / n as f64;
    // offset of the second half: Σ_{i<half}(y_i − mu) = s1 − half·mu, compensated
    let mut base2 = Compensated::default();
    base2.add(s1.sum);
    base2.add(s1.c);
    base2.add(-(half as f64) * mu);
    v.push(0.0);
    let (a, b) = v[..n].split_at_mut(half);
    let (_, end) = rayon::join(
        || cumsum_part(a, Compensated::default(), mu),
        move || cumsum_part(b, base2, mu),
    );
    v[n] = end.value();
}

/// The cumulative sum of the mean-removed series (see [`phase_in_place`]): n + 1 values.
pub fn phase(y: &[f64]) -> Vec<f64> {
    let mut x = Vec::with_capacity(y.len() + 1);
    x.extend_from_slice(y);
    phase_in_place(&mut x);
    x
}

const BLOCK: usize = 4096;

/// Sums of squared second differences for the overlapping estimator over starts k in [lo, hi),
/// for every m in `ms`: a blocked sweep, so each block of x is read once per distinct offset.
fn overlapping_sums(x: &[f64], ms: &[usize], lo: usize, hi: usize) -> Vec<f64> {
    let n1 = x.len(); // n + 1
    let mut acc = vec![0.0f64; ms.len()];
    let mut k0 = lo;
    while k0 < hi {
        let k1 = (k0 + BLOCK).min(hi);
        for (j, &m) in ms.iter().enumerate() {
            // last start k with k + 2m ≤ n
            if n1 < 2 * m + 1 {
                continue;
            }
            let kmax = n1 - 2 * m; // exclusive
            let end = k1.min(kmax);
            if end <= k0 {
                continue;
            }
            let a = &x[k0..end];
            let b = &x[k0 + m..end + m];
            let c = &x[k0 + 2 * m..end + 2 * m];
            // eight independent lanes, so the loop vectorises; summed in a fixed order
            let mut l = [0.0f64; 8];
            let (a8, ar) = a.as_chunks::<8>();
            let (b8, br) = b.as_chunks::<8>();
            let (c8, cr) = c.as_chunks::<8>();
            for ((ca, cb), cc) in a8.iter().zip(b8).zip(c8) {
                for i in 0..8 {
                    let d = cc[i] - 2.0 * cb[i] + ca[i];
                    l[i] += d * d;
                }
            }
            let mut tail = 0.0;
            for ((xa, xb), xc) in ar.iter().zip(br).zip(cr) {
                let d = xc - 2.0 * xb + xa;
                tail += d * d;
            }
            let s = ((l[0] + l[1]) + (l[2] + l[3])) + ((l[4] + l[5]) + (l[6] + l[7])) + tail;
            acc[j] += s;
        }
        k0 = k1;
    }
    acc
}

/// Number of worker threads for long series: fixed by n alone, so the result does not depend
/// on the machine (partial sums are combined in a fixed order).
fn chunk_count(n: usize) -> usize {
    if n >= 1 << 20 { 2 } else { 1 }
}

/// Number of contiguous groups of starting indices whose sums are kept apart for the
/// delete-a-group jackknife of the noise-term fit.
pub const JACKKNIFE_GROUPS: usize = 10;

/// Allan variance at one m, with the sums and term counts of each jackknife group.
#[derive(Debug, Clone)]
pub struct AvarGroups {
    pub m: usize,
    pub avar: f64,
    pub terms: usize,
    pub group_sums: Vec<f64>,
    pub group_terms: Vec<usize>,
}

impl AvarGroups {
    fn from_sums(m: usize, group_sums: Vec<f64>, group_terms: Vec<usize>) -> Self {
        let terms: usize = group_terms.iter().sum();
        let total: f64 = group_sums.iter().sum();
        AvarGroups {
            m,
            avar: total / (2.0 * (m as f64).powi(2) * terms.max(1) as f64),
            terms,
            group_sums,
            group_terms,
        }
    }

    /// The Allan variance with group g left out (None where g holds every term).
    pub fn without_group(&self, g: usize) -> Option<f64> {
        let t = self.terms - self.group_terms[g];
        let total: f64 = self.group_sums.iter().sum();
        (t > 0).then(|| (total - self.group_sums[g]) / (2.0 * (self.m as f64).powi(2) * t as f64))
    }
}

/// Overlapping Allan variances at the cluster sizes `ms` (ascending), from the phase `x`, with
/// per-group sums. The starts k are cut into [`JACKKNIFE_GROUPS`] contiguous groups, each swept
/// on its own (the groups are split between two threads for long series).
pub fn overlapping_avar_groups(x: &[f64], ms: &[usize]) -> Vec<AvarGroups> {
    let n1 = x.len();
    let starts = n1.saturating_sub(2 * ms.first().copied().unwrap_or(1));
    let g = JACKKNIFE_GROUPS;
    let bounds: Vec<(usize, usize)> = (0..g)
        .map(|c| (starts * c / g, starts * (c + 1) / g))
        .collect();
    let sweep = |range: &[(usize, usize)]| -> Vec<Vec<f64>> {
        range
            .iter()
            .map(|&(lo, hi)| overlapping_sums(x, ms, lo, hi))
            .collect()
    };
    let parts: Vec<Vec<f64>> = if chunk_count(n1) == 1 {
        sweep(&bounds)
    } else {
        let (first, second) = bounds.split_at(g / 2);
        let (mut a, b) = rayon::join(|| sweep(first), || sweep(second));
        a.extend(b);
        a
    };
    ms.iter()
        .enumerate()
        .map(|(j, &m)| {
            let kmax = n1 - 2 * m;
            let sums = parts.iter().map(|p| p[j]).collect();
            let terms = bounds
                .iter()
                .map(|&(lo, hi)| hi.min(kmax).saturating_sub(lo))
                .collect();
            AvarGroups::from_sums(m, sums, terms)
        })
        .collect()
}

/// Overlapping Allan variances (rate unit²) at the cluster sizes `ms`, from the phase `x`.
pub fn overlapping_avar(x: &[f64], ms: &[usize]) -> Vec<f64> {
    overlapping_avar_groups(x, ms)
        .into_iter()
        .map(|g| g.avar)
        .collect()
}

/// Non-overlapping (the paper's eq. 2) Allan variance at cluster size m, with jackknife groups
/// of consecutive cluster pairs.
pub fn non_overlapping_avar_groups(x: &[f64], m: usize) -> AvarGroups {
    let k = (x.len() - 1) / m;
    let pairs = k.saturating_sub(1);
    let g = JACKKNIFE_GROUPS;
    let mut sums = vec![0.0; g];
    let mut terms = vec![0usize; g];
    for c in 0..g {
        let (lo, hi) = (pairs * c / g, pairs * (c + 1) / g);
        let mut s = 0.0;
        for i in lo..hi {
            let d = x[(i + 2) * m] - 2.0 * x[(i + 1) * m] + x[i * m];
            s += d * d;
        }
        sums[c] = s;
        terms[c] = hi - lo;
    }
    AvarGroups::from_sums(m, sums, terms)
}

/// Non-overlapping (the paper's eq. 2) Allan variance at cluster size m, from the phase `x`.
pub fn non_overlapping_avar(x: &[f64], m: usize) -> f64 {
    non_overlapping_avar_groups(x, m).avar
}

/// Lag-1 autocorrelation of z (mean removed), as Riley & Greenhall's eq. 2.
fn lag1_acf(z: &[f64]) -> f64 {
    let mu = z.iter().sum::<f64>() / z.len() as f64;
    let mut num = 0.0;
    let mut den = 0.0;
    for w in z.windows(2) {
        num += (w[0] - mu) * (w[1] - mu);
    }
    for v in z {
        den += (v - mu) * (v - mu);
    }
    if den > 0.0 { num / den } else { 0.0 }
}

/// Most cluster means used for one noise identification (the first ones of the series).
pub const NOISE_ID_MAX: usize = 1 << 18;

/// Noise identification by the lag-1 autocorrelation of the cluster means at m (Riley &
/// Greenhall 2004, for frequency data, dmax = 2): returns α, or None with fewer than 30 means.
pub fn noise_id(x: &[f64], m: usize) -> Option<i32> {
    let k = ((x.len() - 1) / m).min(NOISE_ID_MAX);
    if k < 30 {
        return None;
    }
    let mf = m as f64;
    noise_id_of_means((0..k).map(|i| (x[(i + 1) * m] - x[i * m]) / mf).collect())
}

/// As [`noise_id`] for a series in runs (`runs` index the samples, so run r's phase is
/// `x[r.start..=r.start + r.len]`): the cluster means of every run, in time order, each run's
/// own (none spans a gap), at most [`NOISE_ID_MAX`] in all.
pub fn noise_id_runs(x: &[f64], runs: &[Run], m: usize) -> Option<i32> {
    let mf = m as f64;
    let mut z = Vec::new();
    for r in runs {
        for i in 0..r.len / m {
            if z.len() >= NOISE_ID_MAX {
                break;
            }
            let a = r.start + i * m;
            z.push((x[a + m] - x[a]) / mf);
        }
    }
    if z.len() < 30 {
        return None;
    }
    noise_id_of_means(z)
}

/// Riley & Greenhall's identification from the cluster means z (at least 30).
fn noise_id_of_means(z: Vec<f64>) -> Option<i32> {
    let k = z.len();
    // d = 0: remove a linear trend first
    let kf = k as f64;
    let (mut sy, mut sty) = (0.0, 0.0);
    for (i, v) in z.iter().enumerate() {
        sy += v;
        sty += i as f64 * v;
    }
    let tbar = (kf - 1.0) / 2.0;
    let stt = kf * (kf * kf - 1.0) / 12.0;
    let slope = (sty - tbar * sy) / stt;
    let icpt = sy / kf - slope * tbar;
    let detrended: Vec<f64> = z
        .iter()
        .enumerate()
        .map(|(i, v)| v - (icpt + slope * i as f64))
        .collect();
    alpha_by_differencing(z, &detrended, lag1_acf, |_| true)
}

/// Riley & Greenhall's loop: from the lag-1 autocorrelation r₁ of the detrended means, ρ =
/// r₁/(1 + r₁); below 0.25 (or after two differences) α = −2·round(ρ)… − 2d, else difference
/// `z` once more (a linear trend only shifts the mean of the differences) and repeat. `acf` is
/// the autocorrelation to use, `enough` whether a differenced series can still tell (None if
/// not).
fn alpha_by_differencing(
    mut z: Vec<f64>,
    detrended: &[f64],
    acf: fn(&[f64]) -> f64,
    enough: fn(&[f64]) -> bool,
) -> Option<i32> {
    let mut d = 0;
    let mut r1 = acf(detrended);
    loop {
        let rho = r1 / (1.0 + r1);
        if rho < 0.25 || d >= 2 {
            let a = (-(2.0 * rho).round() - 2.0 * d as f64) as i32;
            return Some(a.clamp(-2, 2));
        }
        for i in 0..z.len() - 1 {
            z[i] = z[i + 1] - z[i];
        }
        z.pop();
        d += 1;
        if !enough(&z) {
            return None;
        }
        r1 = acf(&z);
    }
}

/// Below this many cluster means an identified noise type is not trusted to turn more
/// phase-like than at a shorter τ (see [`noise_type_at`]).
pub const NOISE_ID_TRUSTED: usize = 100;

/// The noise type a τ's EDF is computed for, from the type identified there (None: too few
/// cluster means), the number of cluster means it rests on, and the type used at the next
/// shorter τ. A sum of power-law noises is dominated by ever lower α as τ grows (the term of α
/// has σ² ∝ τ^(−α−1)), so a type more phase-like than at a shorter τ, read from fewer than
/// [`NOISE_ID_TRUSTED`] means, is taken for a misidentification (white FM read as flicker PM on
/// one run in six at 30–80 means, making the interval three times too narrow) and the shorter
/// τ's is kept. With more means the identification stands, as in Stable32 (its OCXO MDEV reads
/// α = 0 at m = 4 and 1 at m = 8, from 2500 means). Without an identification the shorter τ's
/// is carried over (white FM, 0, at the first τ). Every member of the family uses it.
pub fn noise_type_at(identified: Option<i32>, means: usize, shorter: Option<i32>) -> i32 {
    match (identified, shorter) {
        (Some(a), Some(l)) if means < NOISE_ID_TRUSTED => a.min(l),
        (Some(a), _) => a,
        (None, l) => l.unwrap_or(0),
    }
}

const CONSTANT: &str = "the series is constant (zero variance): every Allan deviation is 0 and there are no noise terms";

/// Options of [`allan_deviation`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct AllanOptions {
    pub estimator: Estimator,
    pub grid: TauGrid,
    /// confidence level of the interval (default 0.683)
    pub confidence: f64,
}

impl Default for AllanOptions {
    fn default() -> Self {
        AllanOptions {
            estimator: Estimator::Overlapping,
            grid: TauGrid::Octave,
            confidence: edf::ONE_SIGMA,
        }
    }
}

/// Allan deviation of a rate series (unit `units`, rate `rate_hz`) with confidence intervals.
pub fn allan_deviation(
    y: &[f64],
    rate_hz: f64,
    units: Unit,
    opts: &AllanOptions,
) -> Result<AllanCurve, AllanError> {
    check_samples(y, rate_hz)?;
    let constant = y.iter().all(|v| *v == y[0]);
    let x = phase(y);
    let mut c = allan_from_phase(&x, rate_hz, units, opts)?;
    if constant {
        c.warnings.push(CONSTANT.into());
    }
    Ok(c)
}

/// As [`allan_deviation`], consuming the samples: the cumulative sum is formed in their memory,
/// so the analysis needs the array once (plus small buffers).
pub fn allan_deviation_owned(
    mut y: Vec<f64>,
    rate_hz: f64,
    units: Unit,
    opts: &AllanOptions,
) -> Result<AllanCurve, AllanError> {
    check_samples(&y, rate_hz)?;
    let constant = y.iter().all(|v| *v == y[0]);
    phase_in_place(&mut y);
    let mut c = allan_from_phase(&y, rate_hz, units, opts)?;
    if constant {
        c.warnings.push(CONSTANT.into());
    }
    Ok(c)
}

/// As [`allan_deviation`], from the cumulative sum made by [`phase`].
pub fn allan_from_phase(
    x: &[f64],
    rate_hz: f64,
    units: Unit,
    opts: &AllanOptions,
) -> Result<AllanCurve, AllanError> {
    let n = x.len().saturating_sub(1);
    if n < 8 {
        return Err(AllanError::TooShort(n));
    }
    let mut warnings = Vec::new();
    if opts.grid == TauGrid::All && n > 100_000 {
        warnings.push(format!(
            "tau grid 'all' on {n} samples is O(n²) and slow; octave or log:N give the same curve"
        ));
    }
    let ms = tau_grid(opts.grid, n, opts.estimator);
    let avars: Vec<AvarGroups> = match opts.estimator {
        Estimator::Overlapping => overlapping_avar_groups(x, &ms),
        Estimator::NonOverlapping => ms
            .iter()
            .map(|&m| non_overlapping_avar_groups(x, m))
            .collect(),
    };
    let tau0 = 1.0 / rate_hz;
    let mut last_alpha: Option<i32> = None;
    let mut carried = 0usize;
    let mut points = Vec::with_capacity(ms.len());
    for (&m, groups) in ms.iter().zip(&avars) {
        let avar = groups.avar;
        let id = noise_id(x, m);
        carried += usize::from(id.is_none());
        let alpha = noise_type_at(id, n / m, last_alpha);
        last_alpha = Some(alpha);
        let overlapping = opts.estimator == Estimator::Overlapping;
        let terms = match opts.estimator {
            Estimator::Overlapping => n + 1 - 2 * m,
            Estimator::NonOverlapping => n / m - 1,
        };
        let adev = avar.max(0.0).sqrt();
        let edf = edf::edf_greenhall(alpha, m, n + 1, overlapping);
        let (lo, hi) = match edf {
            Some(e) => {
                let (l, h) = edf::chi2_interval(adev, e, opts.confidence);
                (l.is_finite().then_some(l), h.is_finite().then_some(h))
            }
            None => (None, None),
        };
        points.push(AllanPoint {
            tau: m as f64 * tau0,
            m,
            adev,
            adev_lo: lo,
            adev_hi: hi,
            terms,
            edf,
            alpha,
            jackknife: (0..JACKKNIFE_GROUPS)
                .map(|g| groups.without_group(g).map(|v| v.max(0.0).sqrt()))
                .collect(),
        });
    }
    if carried > 0 && last_alpha.is_some() {
        warnings.push(format!(
            "noise type at the {carried} longest τ carried over from shorter τ (fewer than 30 clusters to identify it)"
        ));
    }
    Ok(AllanCurve {
        estimator: opts.estimator,
        grid: opts.grid,
        units,
        rate_hz,
        samples: n,
        points,
        warnings,
    })
}

/// A curve's point at m from its pooled sums: the deviation, its chi-square interval for `edf`
/// at `confidence`, and each jackknife group's deviation.
fn rated_point(
    groups: &AvarGroups,
    tau0: f64,
    terms: usize,
    edf: Option<f64>,
    alpha: i32,
    confidence: f64,
) -> AllanPoint {
    let adev = groups.avar.max(0.0).sqrt();
    let (lo, hi) = match edf {
        Some(e) => {
            let (l, h) = edf::chi2_interval(adev, e, confidence);
            (l.is_finite().then_some(l), h.is_finite().then_some(h))
        }
        None => (None, None),
    };
    AllanPoint {
        tau: groups.m as f64 * tau0,
        m: groups.m,
        adev,
        adev_lo: lo,
        adev_hi: hi,
        terms,
        edf,
        alpha,
        jackknife: (0..groups.group_sums.len())
            .map(|c| groups.without_group(c).map(|v| v.max(0.0).sqrt()))
            .collect(),
    }
}

/// The fewest non-overlapping cluster pairs, summed over the runs, that a τ of a series in
/// runs needs: what a gap-free series has at its last τ (m = n/4: four clusters, three pairs).
pub const MIN_PAIRS: usize = 3;

/// The cluster sizes of `grid` for a series in `runs` (`n` samples in all): the gap-free grid
/// of n, keeping each m at which the runs hold [`MIN_PAIRS`] non-overlapping cluster pairs
/// (no cluster spans a gap).
pub fn tau_grid_runs(grid: TauGrid, runs: &[Run], n: usize, est: Estimator) -> Vec<usize> {
    let longest = runs.iter().map(|r| r.len).max().unwrap_or(0);
    tau_grid(grid, n, est)
        .into_iter()
        .filter(|&m| {
            m <= estimator_limit(longest, est)
                && runs
                    .iter()
                    .map(|r| (r.len / m).saturating_sub(1))
                    .sum::<usize>()
                    >= MIN_PAIRS
        })
        .collect()
}

/// The EDF of a variance pooled over independent runs, run r having `terms_r` terms and EDF
/// ν_r: the pooled estimate is Σ w_r σ̂_r² with w_r = terms_r / Σ terms, so its EDF is
/// 1 / Σ (w_r² / ν_r). None where a run that adds terms has no EDF.
pub fn pooled_edf(parts: &[(usize, Option<f64>)]) -> Option<f64> {
    let total: usize = parts.iter().map(|p| p.0).sum();
    if total == 0 {
        return None;
    }
    let mut inv = 0.0;
    for &(terms, edf) in parts.iter().filter(|p| p.0 > 0) {
        let w = terms as f64 / total as f64;
        inv += w * w / edf?;
    }
    (inv > 0.0).then(|| 1.0 / inv)
}

/// The curve of a series in runs from its points (the constant-series warning where it applies).
fn curve_of(
    y: &[f64],
    points: Vec<AllanPoint>,
    rate_hz: f64,
    units: Unit,
    opts: &AllanOptions,
) -> AllanCurve {
    let mut warnings = Vec::new();
    if y.iter().all(|v| *v == y[0]) {
        warnings.push(CONSTANT.into());
    }
    AllanCurve {
        estimator: opts.estimator,
        grid: opts.grid,
        units,
        rate_hz,
        samples: y.len(),
        points,
        warnings,
    }
}

/// As [`allan_deviation`] for a series whose samples lie in `runs` (time gaps and exclusions
/// between them, [`crate::core::segments`]): every difference is of clusters wholly within one
/// run, normalised by the count used; the jackknife groups pool each run's; the EDF pools each
/// run's Greenhall EDF ([`pooled_edf`]); the noise type comes from every run's cluster means
/// ([`noise_id_runs`]). One run is [`allan_deviation`] exactly.
pub fn allan_deviation_runs(
    y: &[f64],
    runs: &[Run],
    rate_hz: f64,
    units: Unit,
    opts: &AllanOptions,
) -> Result<AllanCurve, AllanError> {
    if runs.len() <= 1 {
        return allan_deviation(y, rate_hz, units, opts);
    }
    check_samples(y, rate_hz)?;
    let n = y.len();
    if n < 8 {
        return Err(AllanError::TooShort(n));
    }
    let x = phase(y);
    let ms = tau_grid_runs(opts.grid, runs, n, opts.estimator);
    let overlapping = opts.estimator == Estimator::Overlapping;
    let g = JACKKNIFE_GROUPS;
    // per m: the pooled group sums and counts, and each run's (terms, EDF input)
    let mut sums = vec![vec![0.0f64; g]; ms.len()];
    let mut counts = vec![vec![0usize; g]; ms.len()];
    let mut per_run: Vec<Vec<(usize, usize)>> = vec![Vec::new(); ms.len()];
    for r in runs {
        let xr = &x[r.start..=r.start + r.len];
        let fits: Vec<(usize, usize)> = ms
            .iter()
            .copied()
            .enumerate()
            .filter(|&(_, m)| {
                if overlapping {
                    r.len >= 2 * m
                } else {
                    r.len / m >= 2
                }
            })
            .collect();
        let ms_r: Vec<usize> = fits.iter().map(|f| f.1).collect();
        let groups: Vec<AvarGroups> = if overlapping {
            overlapping_avar_groups(xr, &ms_r)
        } else {
            ms_r.iter()
                .map(|&m| non_overlapping_avar_groups(xr, m))
                .collect()
        };
        for (&(j, _), grp) in fits.iter().zip(&groups) {
            for c in 0..g {
                sums[j][c] += grp.group_sums[c];
                counts[j][c] += grp.group_terms[c];
            }
            per_run[j].push((grp.terms, r.len));
        }
    }
    let tau0 = 1.0 / rate_hz;
    let mut last_alpha: Option<i32> = None;
    let mut points = Vec::with_capacity(ms.len());
    for (j, &m) in ms.iter().enumerate() {
        let groups = AvarGroups::from_sums(m, sums[j].clone(), counts[j].clone());
        let id = noise_id_runs(&x, runs, m);
        let means: usize = runs.iter().map(|r| r.len / m).sum();
        let alpha = noise_type_at(id, means, last_alpha);
        last_alpha = Some(alpha);
        let parts: Vec<(usize, Option<f64>)> = per_run[j]
            .iter()
            .map(|&(terms, len)| {
                // a run holding a single term has no Greenhall case: its independent cluster
                // pairs stand in (one)
                let pairs = ((len / m).saturating_sub(1)).max(1) as f64;
                let e = edf::edf_greenhall(alpha, m, len + 1, overlapping).unwrap_or(pairs);
                (terms, Some(e))
            })
            .collect();
        let edf = pooled_edf(&parts);
        points.push(rated_point(
            &groups,
            tau0,
            groups.terms,
            edf,
            alpha,
            opts.confidence,
        ));
    }
    Ok(curve_of(y, points, rate_hz, units, opts))
}

/// A run of a series with dropped cells laid on its grid: `s[k]` the sum of the present
/// (mean-removed) samples at grid offsets below k, `c[k]` their count (k = 0..=span).
pub struct FilledRun {
    pub s: Vec<f64>,
    pub c: Vec<u32>,
}

impl FilledRun {
    /// Run `r` of `y` with its holes (`holes`, [before, count] from
    /// [`crate::core::segments::Segments::holes_in`]), `mu` subtracted from every sample.
    pub fn new(y: &[f64], r: &Run, holes: &[[usize; 2]], mu: f64) -> FilledRun {
        let span = r.span();
        let mut s = Vec::with_capacity(span + 1);
        let mut c = Vec::with_capacity(span + 1);
        let (mut acc, mut comp, mut count) = (0.0f64, 0.0f64, 0u32);
        s.push(0.0);
        c.push(0);
        let mut h = holes.iter().peekable();
        for i in r.range() {
            while let Some(&&[b, k]) = h.peek() {
                if b > i {
                    break;
                }
                if b == i {
                    for _ in 0..k {
                        s.push(acc);
                        c.push(count);
                    }
                }
                h.next();
            }
            // compensated (Neumaier) sum, so a long run's cluster sums keep their digits
            let v = y[i] - mu;
            let t = acc + v;
            comp += if acc.abs() >= v.abs() {
                (acc - t) + v
            } else {
                (v - t) + acc
            };
            acc = t;
            count += 1;
            s.push(acc + comp);
            c.push(count);
        }
        FilledRun { s, c }
    }

    /// Grid cells.
    pub fn span(&self) -> usize {
        self.s.len() - 1
    }

    /// 1/p − 1/m for cluster [k, k + m) of p present samples: the share of the white rate
    /// variance its mean carries beyond a full cluster's.
    #[inline]
    pub fn excess(&self, k: usize, m: usize) -> f64 {
        let p = self.c[k + m] - self.c[k];
        if p as usize == m {
            0.0
        } else {
            1.0 / p as f64 - 1.0 / m as f64
        }
    }

    /// The mean of cluster [k, k + m) over its present samples, where at least `need` are.
    #[inline]
    pub fn mean(&self, k: usize, m: usize, need: u32) -> Option<f64> {
        let c = self.c[k + m] - self.c[k];
        (c >= need && c > 0).then(|| (self.s[k + m] - self.s[k]) / c as f64)
    }
}

impl FilledRun {
    /// Σ (y_{k+1} − y_k)² over adjacent present samples, and their count.
    fn adjacent_pairs(&self) -> (f64, usize) {
        let (mut s, mut c) = (0.0, 0usize);
        for k in 0..self.span().saturating_sub(1) {
            if self.c[k + 2] - self.c[k] == 2 {
                let d = (self.s[k + 2] - self.s[k + 1]) - (self.s[k + 1] - self.s[k]);
                s += d * d;
                c += 1;
            }
        }
        (s, c)
    }
}

/// The white-rate variance ŵ of filled runs that the fill rule's correction uses: half the mean
/// squared difference of adjacent present samples (the gap-aware Allan variance at m = 1); 0
/// where no two adjacent samples are present.
pub fn white_variance(runs: &[FilledRun]) -> f64 {
    let (s, c) = runs
        .iter()
        .map(FilledRun::adjacent_pairs)
        .fold((0.0, 0), |a, b| (a.0 + b.0, a.1 + b.1));
    if c == 0 { 0.0 } else { s / (2.0 * c as f64) }
}

/// The present samples a cluster of m cells needs by a minimum fill fraction: ⌈min_fill·m⌉, at
/// least one.
pub fn fill_need(m: usize, min_fill: f64) -> u32 {
    ((min_fill * m as f64).ceil() as u32).max(1)
}

/// Allan variance group sums of one filled run at m: the squared differences m·(ȳ_B − ȳ_A) of
/// adjacent clusters A = [k, k+m), B = [k+m, k+2m) that both meet the fill rule, each less
/// `white`·m²·(e_A + e_B) ([`FilledRun::excess`]: the white rate variance its partial clusters
/// add), starts every `stride` cells, in [`JACKKNIFE_GROUPS`] contiguous groups.
fn filled_avar_groups(
    run: &FilledRun,
    m: usize,
    stride: usize,
    need: u32,
    white: f64,
) -> (Vec<f64>, Vec<usize>, f64) {
    let g = JACKKNIFE_GROUPS;
    let (mut sums, mut counts, mut v2) = (vec![0.0f64; g], vec![0usize; g], 0.0f64);
    let span = run.span();
    if span < 2 * m {
        return (sums, counts, v2);
    }
    let starts = span - 2 * m + 1;
    let mf = m as f64;
    for k in (0..starts).step_by(stride) {
        if let (Some(a), Some(b)) = (run.mean(k, m, need), run.mean(k + m, m, need)) {
            let d = mf * (b - a);
            let c = k * g / starts;
            let e = run.excess(k, m) + run.excess(k + m, m);
            sums[c] += d * d - white * mf * mf * e;
            counts[c] += 1;
            // the term's white variance relative to a complete pair's
            v2 += (1.0 + mf / 2.0 * e).powi(2);
        }
    }
    (sums, counts, v2)
}

/// The factor by which partial clusters lower a run's EDF: for terms whose white variances are
/// v_i times a complete term's, the sum's EDF is (Σ v_i)²/Σ v_i² of the complete one's per term;
/// with the white correction's mean removed, count/Σ v_i² (1 without partial clusters).
pub fn fill_edf_factor(terms: usize, sum_v2: f64) -> f64 {
    if sum_v2 > 0.0 {
        (terms as f64 / sum_v2).min(1.0)
    } else {
        1.0
    }
}

/// The non-overlapping cluster means at m, every filled run's in time order, NaN where a
/// cluster does not meet the fill rule and between runs (so that only neighbours in time are
/// paired), at most [`NOISE_ID_MAX`]: the input of the noise identification.
fn filled_means(runs: &[FilledRun], m: usize, need: u32) -> Vec<f64> {
    let mut z = Vec::new();
    for r in runs {
        if !z.is_empty() {
            z.push(f64::NAN);
        }
        for i in 0..r.span() / m {
            if z.len() >= NOISE_ID_MAX {
                return z;
            }
            z.push(r.mean(i * m, m, need).unwrap_or(f64::NAN));
        }
    }
    z
}

/// [`noise_id_of_means`] of means with NaN where a mean is missing: the trend fitted to the
/// present means at their places, the lag-1 autocorrelation from the pairs of present
/// neighbours, differences only of present neighbours. None with fewer than 30 present means or
/// 15 present pairs.
fn noise_id_of_gappy_means(z: Vec<f64>) -> Option<i32> {
    if z.iter().all(|v| v.is_finite()) {
        return (z.len() >= 30).then(|| noise_id_of_means(z)).flatten();
    }
    let pairs = |z: &[f64]| {
        z.windows(2)
            .filter(|w| w[0].is_finite() && w[1].is_finite())
            .count()
    };
    if z.iter().filter(|v| v.is_finite()).count() < 30 || pairs(&z) < 15 {
        return None;
    }
    // d = 0: remove a linear trend first
    let (mut n, mut st, mut sy) = (0.0, 0.0, 0.0);
    for (i, v) in z.iter().enumerate().filter(|(_, v)| v.is_finite()) {
        n += 1.0;
        st += i as f64;
        sy += v;
    }
    let (tbar, ybar) = (st / n, sy / n);
    let (mut stt, mut sty) = (0.0, 0.0);
    for (i, v) in z.iter().enumerate().filter(|(_, v)| v.is_finite()) {
        stt += (i as f64 - tbar).powi(2);
        sty += (i as f64 - tbar) * (v - ybar);
    }
    let slope = if stt > 0.0 { sty / stt } else { 0.0 };
    let detrended: Vec<f64> = z
        .iter()
        .enumerate()
        .map(|(i, v)| v - (ybar + slope * (i as f64 - tbar)))
        .collect();
    alpha_by_differencing(z, &detrended, lag1_acf_gappy, |z| present_pairs(z) >= 15)
}

/// The pairs of neighbouring present (finite) values.
fn present_pairs(z: &[f64]) -> usize {
    z.windows(2)
        .filter(|w| w[0].is_finite() && w[1].is_finite())
        .count()
}

/// [`lag1_acf`] over the present (finite) values and the pairs of present neighbours.
fn lag1_acf_gappy(z: &[f64]) -> f64 {
    let present = || z.iter().filter(|v| v.is_finite());
    let count = present().count();
    if count == 0 {
        return 0.0;
    }
    let mu = present().sum::<f64>() / count as f64;
    let (mut num, mut pairs) = (0.0, 0usize);
    for w in z
        .windows(2)
        .filter(|w| w[0].is_finite() && w[1].is_finite())
    {
        num += (w[0] - mu) * (w[1] - mu);
        pairs += 1;
    }
    let den: f64 = present().map(|v| (v - mu) * (v - mu)).sum();
    // the pairs' sum scaled to what a complete series of `count` means would have
    if den > 0.0 && pairs > 0 {
        num * (count - 1) as f64 / pairs as f64 / den
    } else {
        0.0
    }
}

/// The noise identification at m of filled runs ([`noise_id`] on the cluster means that meet
/// the fill rule), and how many means it saw.
pub fn noise_id_filled(runs: &[FilledRun], m: usize, need: u32) -> (Option<i32>, usize) {
    let z = filled_means(runs, m, need);
    let means = z.iter().filter(|v| v.is_finite()).count();
    (noise_id_of_gappy_means(z), means)
}

/// The noise type at m of filled runs, which sets the fill rule there
/// ([`crate::core::segments::FillRule::at`]): identified from the complete clusters where there
/// are 30 or more with 15 neighbouring pairs ([`noise_id_of_gappy_means`]); else carried from the shorter τ where that was angle noise (α ≥ 1: a
/// partial cluster's mean of angle noise carries an error that looks like white rate noise, so
/// it cannot tell); else identified from the clusters that meet the minimum fill. Angle noise is
/// not identified at a τ longer than one where rate noise was.
pub fn filled_noise_type(
    runs: &[FilledRun],
    m: usize,
    rule: crate::core::segments::FillRule,
    last: Option<i32>,
) -> i32 {
    let (id, means) = noise_id_filled(runs, m, m as u32);
    let alpha = if id.is_some() {
        noise_type_at(id, means, last)
    } else if rule.complete_for_angle_noise && last.is_some_and(|a| a >= 1) {
        noise_type_at(None, 0, last)
    } else {
        let (id, means) = noise_id_filled(runs, m, fill_need(m, rule.min_fill));
        noise_type_at(id, means, last)
    };
    // angle noise does not return at a longer τ once rate noise was seen at a shorter one (a
    // false identification from few complete clusters would otherwise leave only those)
    match last {
        Some(l) if l < 1 && alpha >= 1 => l,
        _ => alpha,
    }
}

/// As [`allan_deviation_runs`] for a series with dropped cells (holes inside its runs,
/// [`crate::core::segments`]): the fill rule — a cluster's mean is taken over its present
/// samples and the cluster counts where at least `min_fill` of its cells hold one
/// ([`crate::core::segments::MIN_FILL`] by default); a difference counts where both its clusters
/// do and lie within one run, normalised by the count used. The τ grid is
/// [`tau_grid_runs`]' on the runs' grid spans; each run's EDF is Greenhall's for a gap-free
/// series with as many terms (count + 2m phase points overlapping, (count + 1)·m + 1 not), times
/// [`fill_edf_factor`], pooled by [`pooled_edf`]; the noise type is [`filled_noise_type`]'s.
pub fn allan_deviation_filled(
    y: &[f64],
    segments: &crate::core::segments::Segments,
    rule: crate::core::segments::FillRule,
    rate_hz: f64,
    units: Unit,
    opts: &AllanOptions,
) -> Result<AllanCurve, AllanError> {
    check_samples(y, rate_hz)?;
    let n = y.len();
    if n < 8 {
        return Err(AllanError::TooShort(n));
    }
    let runs = segments.runs(n);
    let mu = mean(y);
    let filled: Vec<FilledRun> = runs
        .iter()
        .map(|r| FilledRun::new(y, r, segments.holes_in(r), mu))
        .collect();
    let spans: Vec<Run> = runs
        .iter()
        .map(|r| Run::new(r.start, r.span(), r.at))
        .collect();
    let total: usize = spans.iter().map(|r| r.len).sum();
    let ms = tau_grid_runs(opts.grid, &spans, total, opts.estimator);
    let overlapping = opts.estimator == Estimator::Overlapping;
    let g = JACKKNIFE_GROUPS;
    let tau0 = 1.0 / rate_hz;
    let white = white_variance(&filled);
    let mut last_alpha: Option<i32> = None;
    let mut points = Vec::with_capacity(ms.len());
    for &m in &ms {
        let alpha = filled_noise_type(&filled, m, rule, last_alpha);
        last_alpha = Some(alpha);
        let (need, white_m) = rule.at(m, alpha, white);
        let stride = if overlapping { 1 } else { m };
        let (mut sums, mut counts) = (vec![0.0f64; g], vec![0usize; g]);
        let mut per_run = Vec::with_capacity(filled.len());
        for r in &filled {
            let (s, c, v2) = filled_avar_groups(r, m, stride, need, white_m);
            let terms: usize = c.iter().sum();
            for j in 0..g {
                sums[j] += s[j];
                counts[j] += c[j];
            }
            if terms > 0 {
                per_run.push((terms, fill_edf_factor(terms, v2)));
            }
        }
        if per_run.is_empty() {
            continue;
        }
        let groups = AvarGroups::from_sums(m, sums, counts);
        let parts: Vec<(usize, Option<f64>)> = per_run
            .iter()
            .map(|&(terms, factor)| {
                let n_phase = if overlapping {
                    terms + 2 * m
                } else {
                    (terms + 1) * m + 1
                };
                let pairs = if overlapping { terms / m } else { terms }.max(1) as f64;
                let e = edf::edf_greenhall(alpha, m, n_phase, overlapping).unwrap_or(pairs);
                (terms, Some(e * factor))
            })
            .collect();
        let edf = pooled_edf(&parts);
        points.push(rated_point(
            &groups,
            tau0,
            groups.terms,
            edf,
            alpha,
            opts.confidence,
        ));
    }
    Ok(curve_of(y, points, rate_hz, units, opts))
}

/// Direct Allan variance of a series with dropped cells, straight from the fill rule's
/// definition: every run laid on its grid with NaN in its holes, every pair of adjacent clusters
/// enumerated, each cluster's mean over its present samples, the pair kept where both clusters
/// hold at least `need` samples. The test oracle for [`allan_deviation_filled`].
pub fn reference_avar_filled(
    y: &[f64],
    segments: &crate::core::segments::Segments,
    m: usize,
    need: usize,
    est: Estimator,
) -> Option<f64> {
    let (mut s, mut count) = (0.0, 0usize);
    for r in segments.runs(y.len()) {
        let mut grid: Vec<f64> = Vec::with_capacity(r.span());
        let mut h = segments.holes_in(&r).iter().peekable();
        for i in r.range() {
            while let Some(&&[b, k]) = h.peek() {
                if b > i {
                    break;
                }
                if b == i {
                    grid.extend(std::iter::repeat_n(f64::NAN, k));
                }
                h.next();
            }
            grid.push(y[i]);
        }
        let mean_at = |k: usize| -> Option<f64> {
            let present: Vec<f64> = grid[k..k + m]
                .iter()
                .copied()
                .filter(|v| !v.is_nan())
                .collect();
            (present.len() >= need.max(1))
                .then(|| present.iter().sum::<f64>() / present.len() as f64)
        };
        let span = grid.len();
        let starts: Vec<usize> = match est {
            Estimator::Overlapping => (0..(span + 1).saturating_sub(2 * m)).collect(),
            Estimator::NonOverlapping => (0..(span / m).saturating_sub(1)).map(|i| i * m).collect(),
        };
        for k in starts {
            if let (Some(a), Some(b)) = (mean_at(k), mean_at(k + m)) {
                s += (b - a).powi(2);
                count += 1;
            }
        }
    }
    (count > 0).then(|| s / (2.0 * count as f64))
}

/// Most grid points a linked phase may span, as a multiple of its samples (with 10⁷ more):
/// beyond, the gaps are longer than the data and the per-run estimator is used instead.
pub const LINKED_SPAN_FACTOR: usize = 8;

/// The phase on the sampling grid of angle input with gaps, in rate·samples with the mean rate's
/// ramp removed: run r's points at grid `at_r + j` (j = 0..=len_r) are
/// `θ_r/τ₀ + Σ_{i<j} y_{start_r+i} − μ·(at_r + j)`, every other point NaN. None where the span is
/// beyond [`LINKED_SPAN_FACTOR`].
pub fn linked_phase(y: &[f64], runs: &[Run], starts: &[f64], rate_hz: f64) -> Option<Vec<f64>> {
    let span = runs.last()?.end_at() as usize;
    if span > LINKED_SPAN_FACTOR * y.len() + 10_000_000 || starts.len() != runs.len() {
        return None;
    }
    let mu = mean(y);
    let mut x = vec![f64::NAN; span + 1];
    for (r, &theta) in runs.iter().zip(starts) {
        // the run's own phase, compensated, then placed: θ/τ₀ − μ·at + its cumulative sum of (y − μ)
        let local = phase(&y[r.range()]);
        let local_mu = mean(&y[r.range()]);
        let base = theta * rate_hz - mu * r.at as f64;
        for (j, v) in local.iter().enumerate() {
            x[r.at as usize + j] = base + v + (local_mu - mu) * j as f64;
        }
    }
    Some(x)
}

/// As [`allan_deviation`] for angle input with time gaps, on the phase of [`linked_phase`]: a
/// second difference x_{k+2m} − 2x_{k+m} + x_k counts where its three phase points are present
/// (allantools' `gradev`: the points between may be missing), normalised by the count used. The
/// EDF is Greenhall's for a gap-free series with as many terms (SigmaTau's equivalent gap-free
/// length: count + 2m phase points overlapping, (count + 1)·m + 1 not); the noise type comes from
/// the runs' cluster means; the τ grid is the gap-free one of the span, keeping each m whose
/// equivalent length has four clusters. None where [`linked_phase`] refuses the span.
pub fn allan_deviation_linked(
    y: &[f64],
    runs: &[Run],
    starts: &[f64],
    rate_hz: f64,
    units: Unit,
    opts: &AllanOptions,
) -> Option<Result<AllanCurve, AllanError>> {
    if let Err(e) = check_samples(y, rate_hz) {
        return Some(Err(e));
    }
    if y.len() < 8 {
        return Some(Err(AllanError::TooShort(y.len())));
    }
    let xg = linked_phase(y, runs, starts, rate_hz)?;
    let x = phase(y);
    let span = xg.len() - 1;
    let overlapping = opts.estimator == Estimator::Overlapping;
    let g = JACKKNIFE_GROUPS;
    let tau0 = 1.0 / rate_hz;
    let mut last_alpha: Option<i32> = None;
    let mut points = Vec::new();
    for m in tau_grid(opts.grid, span, opts.estimator) {
        if span < 2 * m {
            break;
        }
        let stride = if overlapping { 1 } else { m };
        let starts_n = span - 2 * m + 1;
        let mut sums = vec![0.0f64; g];
        let mut counts = vec![0usize; g];
        for k in (0..starts_n).step_by(stride) {
            let d = xg[k + 2 * m] - 2.0 * xg[k + m] + xg[k];
            if d.is_finite() {
                let c = k * g / starts_n;
                sums[c] += d * d;
                counts[c] += 1;
            }
        }
        let count: usize = counts.iter().sum();
        let n_phase = if overlapping {
            count + 2 * m
        } else {
            (count + 1) * m + 1
        };
        if count == 0 || m > (n_phase - 1) / 4 {
            continue;
        }
        let groups = AvarGroups::from_sums(m, sums, counts);
        let id = noise_id_runs(&x, runs, m);
        let means: usize = runs.iter().map(|r| r.len / m).sum();
        let alpha = noise_type_at(id, means, last_alpha);
        last_alpha = Some(alpha);
        let edf = edf::edf_greenhall(alpha, m, n_phase, overlapping);
        points.push(rated_point(
            &groups,
            tau0,
            count,
            edf,
            alpha,
            opts.confidence,
        ));
    }
    Some(Ok(AllanCurve {
        estimator: opts.estimator,
        grid: opts.grid,
        units,
        rate_hz,
        samples: y.len(),
        points,
        warnings: vec![],
    }))
}

/// Direct Allan variance of a series in runs, by enumerating every valid pair of adjacent
/// clusters (both wholly within one run): the test oracle for [`allan_deviation_runs`].
pub fn reference_avar_runs(y: &[f64], runs: &[Run], m: usize, est: Estimator) -> Option<f64> {
    let (mut s, mut count) = (0.0, 0usize);
    let mean_at = |start: usize| -> f64 { y[start..start + m].iter().sum::<f64>() / m as f64 };
    for r in runs {
        let starts: Vec<usize> = match est {
            Estimator::Overlapping => {
                (r.start..(r.start + r.len + 1).saturating_sub(2 * m)).collect()
            }
            Estimator::NonOverlapping => (0..(r.len / m).saturating_sub(1))
                .map(|i| r.start + i * m)
                .collect(),
        };
        for k in starts {
            s += (mean_at(k + m) - mean_at(k)).powi(2);
            count += 1;
        }
    }
    (count > 0).then(|| s / (2.0 * count as f64))
}

/// Direct O(n·m) Allan variance from cluster means, straight from the definitions: the test
/// oracle for the cumulative-sum estimators.
pub fn reference_avar(y: &[f64], m: usize, est: Estimator) -> f64 {
    let n = y.len();
    let mean_at = |start: usize| -> f64 { y[start..start + m].iter().sum::<f64>() / m as f64 };
    match est {
        Estimator::NonOverlapping => {
            let k = n / m;
            let means: Vec<f64> = (0..k).map(|i| mean_at(i * m)).collect();
            let s: f64 = means.windows(2).map(|w| (w[1] - w[0]).powi(2)).sum();
            s / (2.0 * (k - 1) as f64)
        }
        Estimator::Overlapping => {
            let starts = n + 1 - 2 * m;
            let s: f64 = (0..starts)
                .map(|k| (mean_at(k + m) - mean_at(k)).powi(2))
                .sum();
            s / (2.0 * starts as f64)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_is_identified_from_means_with_holes() {
        let mut rng = crate::core::simulate::Rng::new(4);
        let n = 3000;
        let theta: Vec<f64> = (0..=n).map(|_| rng.normal()).collect();
        let white_pm: Vec<f64> = (0..n).map(|k| theta[k + 1] - theta[k]).collect();
        let white_fm: Vec<f64> = (0..n).map(|_| rng.normal()).collect();
        let mut w = 0.0;
        let rw: Vec<f64> = (0..n)
            .map(|_| {
                w += rng.normal();
                w
            })
            .collect();
        for (z, want) in [(white_pm, 2), (white_fm, 0), (rw, -2)] {
            let mut holed = z.clone();
            for v in holed.iter_mut() {
                if rng.uniform() < 0.15 {
                    *v = f64::NAN;
                }
            }
            assert_eq!(noise_id_of_means(z.clone()), Some(want));
            assert_eq!(noise_id_of_gappy_means(z), Some(want), "no holes: the same");
            assert_eq!(noise_id_of_gappy_means(holed), Some(want), "15 % holes");
        }
        // too few present neighbours: no identification
        let sparse: Vec<f64> = (0..100)
            .map(|i| if i % 2 == 0 { 1.0 } else { f64::NAN })
            .collect();
        assert_eq!(noise_id_of_gappy_means(sparse), None);
    }

    /// Random runs over `n` samples: several short holes and one long one.
    fn random_runs(rng: &mut crate::core::simulate::Rng, n: usize) -> Vec<Run> {
        let mut cuts: Vec<usize> = (0..6)
            .map(|_| 1 + (rng.uniform() * (n - 2) as f64) as usize)
            .collect();
        cuts.sort();
        cuts.dedup();
        let mut runs = Vec::new();
        let (mut start, mut at) = (0usize, 0u64);
        for (i, &c) in cuts.iter().enumerate() {
            runs.push(Run::new(start, c - start, at));
            at += (c - start) as u64
                + if i == 2 {
                    500
                } else {
                    1 + (rng.uniform() * 5.0) as u64
                };
            start = c;
        }
        runs.push(Run::new(start, n - start, at));
        runs.retain(|r| r.len > 0);
        runs
    }

    #[test]
    fn gap_aware_allan_equals_the_enumerated_pairs() {
        let mut rng = crate::core::simulate::Rng::new(31);
        for trial in 0..6 {
            let n = 3000 + 517 * trial;
            let mut w = 0.0;
            // white noise plus a random walk and a bias, so the long τ matter
            let y: Vec<f64> = (0..n)
                .map(|_| {
                    w += 0.05 * rng.normal();
                    3.0 + rng.normal() + w
                })
                .collect();
            let runs = random_runs(&mut rng, n);
            for est in [Estimator::Overlapping, Estimator::NonOverlapping] {
                let opts = AllanOptions {
                    estimator: est,
                    grid: TauGrid::Log(8),
                    ..AllanOptions::default()
                };
                let c = allan_deviation_runs(&y, &runs, 10.0, Unit::DegPerS, &opts).unwrap();
                assert!(c.points.len() > 10, "{}", c.points.len());
                for p in &c.points {
                    let want = reference_avar_runs(&y, &runs, p.m, est).unwrap();
                    let got = p.adev * p.adev;
                    assert!(
                        ((got - want) / want).abs() < 1e-12,
                        "{est:?} m {}: {got} vs {want}",
                        p.m
                    );
                    assert!(p.edf.is_some_and(|e| e > 0.0), "m {}", p.m);
                }
                // one run is the gap-free estimator, byte for byte
                let one = [Run::new(0, n, 0)];
                let a = allan_deviation_runs(&y, &one, 10.0, Unit::DegPerS, &opts).unwrap();
                let b = allan_deviation(&y, 10.0, Unit::DegPerS, &opts).unwrap();
                assert_eq!(a.points, b.points);
            }
        }
    }

    #[test]
    fn pooled_edf_of_equal_runs_adds_up() {
        // k equal independent runs: k times the EDF of one
        let e = pooled_edf(&[(100, Some(40.0)), (100, Some(40.0)), (100, Some(40.0))]).unwrap();
        assert!((e - 120.0).abs() < 1e-9, "{e}");
        assert_eq!(pooled_edf(&[(10, Some(4.0)), (5, None)]), None);
        assert_eq!(pooled_edf(&[(10, Some(4.0)), (0, None)]), Some(4.0));
    }

    #[test]
    fn grids() {
        assert_eq!(
            tau_grid(TauGrid::Octave, 1000, Estimator::Overlapping),
            vec![1, 2, 4, 8, 16, 32, 64, 128]
        );
        assert_eq!(
            tau_grid(TauGrid::Decade, 1000, Estimator::Overlapping),
            vec![1, 2, 4, 10, 20, 40, 100, 200]
        );
        assert_eq!(
            tau_grid(TauGrid::All, 11, Estimator::Overlapping),
            vec![1, 2, 3, 4, 5]
        );
        let l = tau_grid(TauGrid::Log(10), 100_000, Estimator::Overlapping);
        assert_eq!(l[..4], [1, 2, 3, 4]);
        assert!(l.windows(2).all(|w| w[1] > w[0]));
        assert_eq!("log:7".parse::<TauGrid>(), Ok(TauGrid::Log(7)));
        assert!("log:0".parse::<TauGrid>().is_err());
    }

    #[test]
    fn noise_type_turns_phase_like_only_on_many_means() {
        // from few means a more phase-like type is not believed; from many it stands
        assert_eq!(noise_type_at(Some(1), 39, Some(0)), 0);
        assert_eq!(noise_type_at(Some(1), NOISE_ID_TRUSTED, Some(0)), 1);
        // a less phase-like one always stands; none carries the shorter τ's over
        assert_eq!(noise_type_at(Some(-2), 39, Some(0)), -2);
        assert_eq!(noise_type_at(None, 10, Some(-1)), -1);
        assert_eq!(noise_type_at(None, 10, None), 0);
        assert_eq!(noise_type_at(Some(2), 39, None), 2);
    }

    #[test]
    fn noise_id_of_white_and_random_walk() {
        let mut rng = crate::core::simulate::Rng::new(3);
        let white: Vec<f64> = (0..20_000).map(|_| rng.normal()).collect();
        let x = phase(&white);
        assert_eq!(noise_id(&x, 1), Some(0));
        assert_eq!(noise_id(&x, 16), Some(0));
        let mut acc = 0.0;
        let rw: Vec<f64> = white
            .iter()
            .map(|v| {
                acc += v;
                acc
            })
            .collect();
        assert_eq!(noise_id(&phase(&rw), 4), Some(-2));
        // white angle (quantization): rate is the first difference of white noise
        let wp: Vec<f64> = white.windows(2).map(|w| w[1] - w[0]).collect();
        assert_eq!(noise_id(&phase(&wp), 1), Some(2));
    }
}
