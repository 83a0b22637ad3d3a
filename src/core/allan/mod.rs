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
//! autocorrelation of the cluster means (Riley & Greenhall 2004; at most the first 2²⁰ means are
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

use crate::core::units::RateUnit;
use serde::{Deserialize, Serialize};

/// Which Allan variance estimator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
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

impl Estimator {
    pub fn name(self) -> &'static str {
        match self {
            Estimator::Overlapping => "overlapping",
            Estimator::NonOverlapping => "non-overlapping",
        }
    }
}

/// The set of cluster sizes m.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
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
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct AllanPoint {
    pub tau: f64,
    pub m: usize,
    pub adev: f64,
    /// lower end of the 68.3 % confidence interval (None where no EDF could be computed)
    pub adev_lo: Option<f64>,
    pub adev_hi: Option<f64>,
    /// number of squared differences averaged
    pub terms: usize,
    pub edf: Option<f64>,
    /// power-law noise type α (S_y ∝ f^α) used for the EDF
    pub alpha: i32,
}

/// A whole Allan deviation curve.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct AllanCurve {
    pub estimator: Estimator,
    pub grid: TauGrid,
    pub units: RateUnit,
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
}

/// Neumaier's compensated sum.
#[derive(Default, Clone, Copy)]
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

/// Mean of a slice, compensated.
pub fn mean(y: &[f64]) -> f64 {
    let mut s = Compensated::default();
    for v in y {
        s.add(*v);
    }
    s.value() / y.len() as f64
}

/// The cumulative sum x_0 = 0, x_{k+1} = x_k + (y_k − mean): n + 1 values, in rate·samples.
pub fn phase(y: &[f64]) -> Vec<f64> {
    let mu = mean(y);
    let mut x = Vec::with_capacity(y.len() + 1);
    x.push(0.0);
    let mut s = Compensated::default();
    for v in y {
        s.add(*v - mu);
        x.push(s.value());
    }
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
            let mut s0 = 0.0;
            let mut s1 = 0.0;
            let mut s2 = 0.0;
            let mut s3 = 0.0;
            let chunks = a.len() / 4;
            for i in 0..chunks {
                let i4 = i * 4;
                let d0 = c[i4] - 2.0 * b[i4] + a[i4];
                let d1 = c[i4 + 1] - 2.0 * b[i4 + 1] + a[i4 + 1];
                let d2 = c[i4 + 2] - 2.0 * b[i4 + 2] + a[i4 + 2];
                let d3 = c[i4 + 3] - 2.0 * b[i4 + 3] + a[i4 + 3];
                s0 += d0 * d0;
                s1 += d1 * d1;
                s2 += d2 * d2;
                s3 += d3 * d3;
            }
            for i in chunks * 4..a.len() {
                let d = c[i] - 2.0 * b[i] + a[i];
                s0 += d * d;
            }
            acc[j] += (s0 + s1) + (s2 + s3);
        }
        k0 = k1;
    }
    acc
}

/// Number of worker chunks for the overlapping sweep: fixed by n alone, so the result does not
/// depend on the machine (the chunks' partial sums are added in a fixed order).
fn chunk_count(n: usize) -> usize {
    if n >= 1 << 20 { 2 } else { 1 }
}

/// Overlapping Allan variances (rate unit²) at the cluster sizes `ms`, from the phase `x`.
pub fn overlapping_avar(x: &[f64], ms: &[usize]) -> Vec<f64> {
    let n1 = x.len();
    let starts = n1.saturating_sub(2 * ms.first().copied().unwrap_or(1));
    let chunks = chunk_count(n1);
    let parts: Vec<Vec<f64>> = if chunks == 1 {
        vec![overlapping_sums(x, ms, 0, starts)]
    } else {
        let bounds: Vec<(usize, usize)> = (0..chunks)
            .map(|c| (starts * c / chunks, starts * (c + 1) / chunks))
            .collect();
        std::thread::scope(|s| {
            let handles: Vec<_> = bounds
                .iter()
                .map(|&(lo, hi)| s.spawn(move || overlapping_sums(x, ms, lo, hi)))
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().unwrap_or_else(|_| vec![f64::NAN; ms.len()]))
                .collect()
        })
    };
    ms.iter()
        .enumerate()
        .map(|(j, &m)| {
            let terms = n1 - 2 * m;
            let s: f64 = parts.iter().map(|p| p[j]).sum();
            s / (2.0 * (m as f64).powi(2) * terms as f64)
        })
        .collect()
}

/// Non-overlapping (the paper's eq. 2) Allan variance at cluster size m, from the phase `x`.
pub fn non_overlapping_avar(x: &[f64], m: usize) -> f64 {
    let k = (x.len() - 1) / m;
    let mut s = 0.0;
    for i in 0..k - 1 {
        let d = x[(i + 2) * m] - 2.0 * x[(i + 1) * m] + x[i * m];
        s += d * d;
    }
    s / (2.0 * (m as f64).powi(2) * (k - 1) as f64)
}

/// Lag-1 autocorrelation of z_i (i < len), computed in two streaming passes.
fn lag1_acf(len: usize, z: impl Fn(usize) -> f64) -> f64 {
    let mut s = 0.0;
    for i in 0..len {
        s += z(i);
    }
    let mu = s / len as f64;
    let mut num = 0.0;
    let mut den = 0.0;
    let mut prev = z(0) - mu;
    den += prev * prev;
    for i in 1..len {
        let cur = z(i) - mu;
        num += prev * cur;
        den += cur * cur;
        prev = cur;
    }
    if den > 0.0 { num / den } else { 0.0 }
}

/// Most cluster means used for one noise identification.
const NOISE_ID_MAX: usize = 1 << 20;

/// Noise identification by the lag-1 autocorrelation of the cluster means at m (Riley &
/// Greenhall 2004, for frequency data, dmax = 2): returns α, or None with fewer than 30 means.
pub fn noise_id(x: &[f64], m: usize) -> Option<i32> {
    let k = ((x.len() - 1) / m).min(NOISE_ID_MAX);
    if k < 30 {
        return None;
    }
    let mf = m as f64;
    let ybar = |i: usize| (x[(i + 1) * m] - x[i * m]) / mf;
    // d = 0: remove a linear trend first
    let kf = k as f64;
    let (mut sy, mut sty) = (0.0, 0.0);
    for i in 0..k {
        let v = ybar(i);
        sy += v;
        sty += i as f64 * v;
    }
    let tbar = (kf - 1.0) / 2.0;
    let stt = kf * (kf * kf - 1.0) / 12.0;
    let slope = (sty - tbar * sy) / stt;
    let icpt = sy / kf - slope * tbar;
    let mut d = 0;
    loop {
        let r1 = match d {
            0 => lag1_acf(k, |i| ybar(i) - (icpt + slope * i as f64)),
            1 => lag1_acf(k - 1, |i| ybar(i + 1) - ybar(i)),
            _ => lag1_acf(k - 2, |i| ybar(i + 2) - 2.0 * ybar(i + 1) + ybar(i)),
        };
        let rho = r1 / (1.0 + r1);
        if rho < 0.25 || d >= 2 {
            let a = (-(2.0 * rho).round() - 2.0 * d as f64) as i32;
            return Some(a.clamp(-2, 2));
        }
        d += 1;
    }
}

/// Options of [`allan_deviation`].
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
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
    units: RateUnit,
    opts: &AllanOptions,
) -> Result<AllanCurve, AllanError> {
    if !(rate_hz.is_finite() && rate_hz > 0.0) {
        return Err(AllanError::BadRate(rate_hz));
    }
    if let Some(i) = y.iter().position(|v| !v.is_finite()) {
        return Err(AllanError::NotFinite(i));
    }
    let x = phase(y);
    allan_from_phase(&x, rate_hz, units, opts)
}

/// As [`allan_deviation`], from the cumulative sum made by [`phase`].
pub fn allan_from_phase(
    x: &[f64],
    rate_hz: f64,
    units: RateUnit,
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
    let avars: Vec<f64> = match opts.estimator {
        Estimator::Overlapping => overlapping_avar(x, &ms),
        Estimator::NonOverlapping => ms.iter().map(|&m| non_overlapping_avar(x, m)).collect(),
    };
    let tau0 = 1.0 / rate_hz;
    let mut last_alpha: Option<i32> = None;
    let mut carried = 0usize;
    let mut points = Vec::with_capacity(ms.len());
    for (&m, &avar) in ms.iter().zip(&avars) {
        let alpha = match noise_id(x, m) {
            Some(a) => a,
            None => {
                carried += 1;
                last_alpha.unwrap_or(0)
            }
        };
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
