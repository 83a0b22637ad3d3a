//! The rest of the Allan family on rate data:
//! modified Allan (MDEV), time (TDEV), Hadamard (HDEV, non-overlapping) and overlapping Hadamard
//! (OHDEV) deviations, MTIE and TIE rms — each from the phase x (the cumulative sum of the rates,
//! as the Allan code forms it), in O(N) per τ.
//!
//! With x_k the angle at sample k (rate·s), τ = mτ₀ and N phase points (n + 1 for n rates):
//! * MDEV² = Σ_j (Σ_{i=j}^{j+m−1} (x_{i+2m} − 2x_{i+m} + x_i))² / (2m²τ²(N − 3m + 1)), the inner
//!   sums from a prefix sum of x (Allan & Barnes 1981; NIST SP 1065, eq. 14);
//! * TDEV = τ/√3 · MDEV, in angle units (NIST SP 1065, eq. 17);
//! * OHDEV² = Σ_{i=0}^{N−3m−1} (x_{i+3m} − 3x_{i+2m} + 3x_{i+m} − x_i)² / (6τ²(N − 3m)); HDEV the same
//!   over the phase decimated by m (every m-th point, K = ⌈N/m⌉ of them, K − 3 differences), as
//!   Stable32 counts (NIST SP 1065, eqs. 18–19); Hadamard variances are blind to a linear rate
//!   drift, so a rate ramp leaves them;
//! * MTIE(τ) = max over windows of m + 1 phase points of (max x − min x), N − m windows;
//! * TIE rms(τ) = √(Σ_{i} (x_{i+m} − x_i)² / (N − m)).
//!
//! MTIE and TIE rms see the mean rate (a bias is an angle ramp: that is what they measure), so they
//! take the phase of the rates as read ([`raw_phase`]); the deviations take the mean-removed
//! phase (differences of order ≥ 2 do not see a constant rate). `--estimator oadev,mdev,…` puts
//! them in the reports' `deviations`, on the Allan curve's τ grid.
//!
//! Intervals: noise identification by the lag-1 autocorrelation at each τ (as the Allan curve,
//! through [`super::noise_type_at`]: carried over from shorter τ under 30 clusters, where
//! Stable32 uses the B1 or R(n) ratio, and not more phase-like than at a shorter τ where it rests
//! on fewer than 100 means), and
//! Greenhall & Riley's EDF ([`super::edf::edf_greenhall_d`]: MDEV and TDEV d = 2, F = 1, S = m;
//! HDEV d = 3, F = m, S = 1; OHDEV d = 3, F = m, S = m), 68.3 % chi-square intervals. The
//! noise terms each member implies are [`crate::core::noise::family`]'s.

use super::{Estimator, mean};

/// One member of the family.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum FamilyEstimator {
    Mdev,
    Tdev,
    Hdev,
    Ohdev,
    Mtie,
    Tierms,
    /// the total deviation (reflected phase), bias-corrected by noise type
    Totdev,
    /// the modified total deviation (raw, as Stable32 prints it)
    Mtotdev,
    /// the time total deviation, τ/√3 · MTOTDEV (angle)
    Ttotdev,
    /// the Hadamard total deviation, bias-corrected by noise type
    Htotdev,
    /// Thêo1 at τ = 0.75·m·τ₀, bias-corrected by noise type (raw beside it)
    Theo1,
    /// ThêoH: OADEV up to a crossover τ, the bias-corrected Thêo1 beyond it
    Theoh,
}

impl FamilyEstimator {
    pub fn name(self) -> &'static str {
        match self {
            FamilyEstimator::Mdev => "mdev",
            FamilyEstimator::Tdev => "tdev",
            FamilyEstimator::Hdev => "hdev",
            FamilyEstimator::Ohdev => "ohdev",
            FamilyEstimator::Mtie => "mtie",
            FamilyEstimator::Tierms => "tierms",
            FamilyEstimator::Totdev => "totdev",
            FamilyEstimator::Mtotdev => "mtotdev",
            FamilyEstimator::Ttotdev => "ttotdev",
            FamilyEstimator::Htotdev => "htotdev",
            FamilyEstimator::Theo1 => "theo1",
            FamilyEstimator::Theoh => "theoh",
        }
    }

    /// The name in figures and tables: MDEV, TOTDEV, …, Thêo1, ThêoH.
    pub fn display_name(self) -> String {
        match self {
            FamilyEstimator::Theo1 => "Thêo1".into(),
            FamilyEstimator::Theoh => "ThêoH".into(),
            e => e.name().to_uppercase(),
        }
    }

    /// Whether it is one of the total or Thêo estimators ([`super::total`]).
    pub fn is_total(self) -> bool {
        use FamilyEstimator as F;
        matches!(
            self,
            F::Totdev | F::Mtotdev | F::Ttotdev | F::Htotdev | F::Theo1 | F::Theoh
        )
    }

    /// Whether the value is an angle (rate·s) rather than a rate.
    pub fn is_angle(self) -> bool {
        matches!(
            self,
            FamilyEstimator::Tdev
                | FamilyEstimator::Mtie
                | FamilyEstimator::Tierms
                | FamilyEstimator::Ttotdev
        )
    }

    /// Whether it takes the phase as read (MTIE and TIE rms measure the angle a bias
    /// accumulates) rather than the mean-removed one.
    pub fn takes_raw_phase(self) -> bool {
        matches!(self, FamilyEstimator::Mtie | FamilyEstimator::Tierms)
    }

    /// The largest m it is defined at for `n_phase` phase points (0: none).
    pub fn max_m(self, n_phase: usize) -> usize {
        match self {
            // N − 3m + 1 ≥ 1 inner sums; N − 3m ≥ 1 third differences (for HDEV, of the
            // ⌈N/m⌉ ≥ 4 decimated points)
            FamilyEstimator::Mdev | FamilyEstimator::Tdev => n_phase / 3,
            FamilyEstimator::Ohdev | FamilyEstimator::Hdev => n_phase.saturating_sub(1) / 3,
            FamilyEstimator::Mtie | FamilyEstimator::Tierms => n_phase.saturating_sub(1),
            // Stable32's stop ratios: N/2 for TOTDEV, N/3 for the modified and Hadamard totals,
            // N − 1 for Thêo1 (its τ is then 0.75 of the record)
            FamilyEstimator::Totdev => n_phase / 2,
            FamilyEstimator::Mtotdev | FamilyEstimator::Ttotdev | FamilyEstimator::Htotdev => {
                n_phase / 3
            }
            FamilyEstimator::Theo1 | FamilyEstimator::Theoh => n_phase.saturating_sub(1),
        }
    }
}

impl std::str::FromStr for FamilyEstimator {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Ok(match s {
            "mdev" => FamilyEstimator::Mdev,
            "tdev" => FamilyEstimator::Tdev,
            "hdev" => FamilyEstimator::Hdev,
            "ohdev" => FamilyEstimator::Ohdev,
            "mtie" => FamilyEstimator::Mtie,
            "tierms" => FamilyEstimator::Tierms,
            "totdev" => FamilyEstimator::Totdev,
            "mtotdev" => FamilyEstimator::Mtotdev,
            "ttotdev" => FamilyEstimator::Ttotdev,
            "htotdev" => FamilyEstimator::Htotdev,
            "theo1" => FamilyEstimator::Theo1,
            "theoh" => FamilyEstimator::Theoh,
            o => return Err(format!("unknown estimator '{o}': {ESTIMATOR_NAMES}")),
        })
    }
}

/// Every estimator name `--estimator` takes.
pub const ESTIMATOR_NAMES: &str = "expected adev, oadev (aliases non-overlapping, overlapping), mdev, tdev, hdev, ohdev, mtie, tierms, totdev, mtotdev, ttotdev, htotdev, theo1 or theoh";

/// What `--estimator a,b,…` asks for: the Allan deviation the report and its fit are of (adev or
/// oadev, default oadev), and the other members to compute beside it, in the order given. A list
/// that names no Allan deviation (`--estimator ohdev`) asks for the others alone: `allan` then
/// skips the Allan curve ([`EstimatorList::allan_asked`] false) and takes its noise terms from
/// the first member that has them.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EstimatorList {
    pub allan: Estimator,
    pub others: Vec<FamilyEstimator>,
    /// whether the list names adev or oadev (or is empty): false for `--estimator mdev,ohdev`
    pub allan_asked: bool,
}

impl Default for EstimatorList {
    fn default() -> Self {
        EstimatorList {
            allan: Estimator::default(),
            others: vec![],
            allan_asked: true,
        }
    }
}

impl EstimatorList {}

impl std::str::FromStr for EstimatorList {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let mut allan: Option<Estimator> = None;
        let mut others = vec![];
        for name in s.split(',').map(str::trim) {
            if let Ok(e) = name.parse::<Estimator>() {
                if allan.is_some_and(|a| a != e) {
                    return Err(format!(
                        "'{s}': one Allan deviation at a time (adev or oadev), it is the one the noise terms are fitted to"
                    ));
                }
                allan = Some(e);
            } else {
                let f: FamilyEstimator = name.parse()?;
                if !others.contains(&f) {
                    others.push(f);
                }
            }
        }
        Ok(EstimatorList {
            allan_asked: allan.is_some() || others.is_empty(),
            allan: allan.unwrap_or_default(),
            others,
        })
    }
}

impl std::fmt::Display for EstimatorList {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut names: Vec<&str> = vec![];
        if self.allan_asked {
            names.push(self.allan.name());
        }
        names.extend(self.others.iter().map(|o| o.name()));
        f.write_str(&names.join(","))
    }
}

/// One τ of a family member's curve.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct FamilyPoint {
    pub m: usize,
    pub tau_s: f64,
    /// the terms summed (Stable32's "#")
    pub n: usize,
    /// in the rate's units, or its angle units (rate·s) for TDEV, MTIE and TIE rms
    pub value: f64,
    /// noise type (rate PSD ∝ f^α) from the lag-1 autocorrelation at this m, carried over from
    /// shorter τ where too few clusters remain; None for MTIE and TIE rms
    pub alpha: Option<i32>,
    /// Greenhall's EDF and the 68.3 % chi-square interval (None for MTIE and TIE rms, or where
    /// the algorithm has no case)
    pub edf: Option<f64>,
    pub lo: Option<f64>,
    pub hi: Option<f64>,
    /// the value before its bias correction, where one was applied (TOTDEV, HTOTDEV, Thêo1,
    /// ThêoH's Thêo1 part)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub raw: Option<f64>,
    /// the factor the raw variance was multiplied by (value² = bias · raw²)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bias: Option<f64>,
    /// a Thêo1 point (τ = 0.75·m·τ₀): its noise terms are fitted to `raw` with Thêo1's own
    /// relations ([`super::total::theo1_term_basis`])
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub theo1: bool,
    /// the deviation fitted (`raw` for a Thêo1 point) with each of
    /// [`super::JACKKNIFE_GROUPS`] contiguous groups of terms left out, for the fit's jackknife
    /// interval: ThêoH only (empty elsewhere, Thêo1 alone included: the fit takes the
    /// sandwich); not serialised
    #[serde(skip)]
    pub jackknife: Vec<Option<f64>>,
}

impl FamilyPoint {
    /// A point before its EDF and interval (and any bias correction) are set.
    pub fn unrated(m: usize, tau_s: f64, n: usize, value: f64, alpha: Option<i32>) -> Self {
        FamilyPoint {
            m,
            tau_s,
            n,
            value,
            alpha,
            edf: None,
            lo: None,
            hi: None,
            raw: None,
            bias: None,
            theo1: false,
            jackknife: vec![],
        }
    }
}

/// One member's points of a series in runs, from each run's points (the member computed on the
/// run alone: no difference, cluster or reflection spans a gap): at each m, the variance
/// pooled by the runs' term counts (Σ n_r v_r² / Σ n_r; MTIE: the largest), raw and bias alike,
/// the EDF by [`super::pooled_edf`], the noise type of the run with the most terms, and each
/// jackknife value pooled likewise (the runs' groups left out together).
pub fn pool_runs(per_run: Vec<Vec<FamilyPoint>>, est: FamilyEstimator) -> Vec<FamilyPoint> {
    let mut by_m: std::collections::BTreeMap<usize, Vec<FamilyPoint>> = Default::default();
    for p in per_run.into_iter().flatten() {
        by_m.entry(p.m).or_default().push(p);
    }
    let pool = |ps: &[FamilyPoint], v: &dyn Fn(&FamilyPoint) -> Option<f64>| -> Option<f64> {
        let total: usize = ps.iter().map(|p| p.n).sum();
        let mut s = 0.0;
        for p in ps {
            s += p.n as f64 * v(p)?.powi(2);
        }
        (total > 0).then(|| (s / total as f64).sqrt())
    };
    by_m.into_values()
        .filter_map(|ps| {
            let first = ps.iter().max_by_key(|p| p.n)?.clone();
            let n: usize = ps.iter().map(|p| p.n).sum();
            if n == 0 {
                return None;
            }
            let value = if est == FamilyEstimator::Mtie {
                ps.iter().map(|p| p.value).fold(0.0, f64::max)
            } else {
                pool(&ps, &|p| Some(p.value))?
            };
            let raw = first.raw.and_then(|_| pool(&ps, &|p| p.raw));
            // a run too short for a Greenhall case (one term) counts as one degree of freedom
            let edf = ps.iter().any(|p| p.edf.is_some()).then(|| {
                let parts: Vec<(usize, Option<f64>)> =
                    ps.iter().map(|p| (p.n, p.edf.or(Some(1.0)))).collect();
                super::pooled_edf(&parts)
            });
            let edf = edf.flatten();
            let (lo, hi) = match edf {
                Some(e) => {
                    let (l, h) = super::edf::chi2_interval(value, e, super::edf::ONE_SIGMA);
                    (l.is_finite().then_some(l), h.is_finite().then_some(h))
                }
                None => (None, None),
            };
            let jackknife = (0..first.jackknife.len())
                .map(|g| pool(&ps, &|p| p.jackknife.get(g).copied().flatten()))
                .collect();
            Some(FamilyPoint {
                n,
                value,
                edf,
                lo,
                hi,
                bias: raw
                    .map(|r| (value / r).powi(2))
                    .filter(|_| first.bias.is_some()),
                raw,
                jackknife,
                ..first
            })
        })
        .collect()
}

/// The phase of `y` as read, in rate·s: x₀ = 0, x_{k+1} = x_k + y_k τ₀ — the Allan code's
/// compensated phase of the mean-removed series ([`super::phase`]) with the mean's ramp μkτ₀
/// added back.
pub fn raw_phase(y: &[f64], tau0: f64) -> Vec<f64> {
    let mu = mean(y);
    let mut x = super::phase(y);
    for (k, v) in x.iter_mut().enumerate() {
        *v = (*v + mu * k as f64) * tau0;
    }
    x
}

/// A member's points and the notes of its grid (the total and Thêo estimators' own).
pub fn member_points(
    x: &[f64],
    tau0: f64,
    est: FamilyEstimator,
    ms: &[usize],
) -> (Vec<FamilyPoint>, Vec<String>) {
    if est.is_total() {
        super::total::total_points(x, tau0, est, ms)
    } else {
        (family_from_phase(x, tau0, est, ms), vec![])
    }
}

/// `est` of the rate series `y` (sampled every `tau0` s) at each m of `ms` (m beyond the
/// estimator's reach are skipped).
pub fn family_deviation(
    y: &[f64],
    tau0: f64,
    est: FamilyEstimator,
    ms: &[usize],
) -> Vec<FamilyPoint> {
    member_points(&member_phase(y, tau0, est), tau0, est, ms).0
}

/// The phase a member takes of the rates y: as read for MTIE and TIE rms, else the Allan code's
/// mean-removed phase, in rate·s.
pub fn member_phase(y: &[f64], tau0: f64, est: FamilyEstimator) -> Vec<f64> {
    match est {
        e if e.takes_raw_phase() => raw_phase(y, tau0),
        _ => {
            let mut x = super::phase(y);
            x.iter_mut().for_each(|v| *v *= tau0);
            x
        }
    }
}

/// Σ_i (d_i − 3c_i + 3b_i − a_i)² over equal-length slices: eight partial sums, which the
/// compiler keeps in vector registers.
#[inline(always)]
fn third_kernel(a: &[f64], b: &[f64], c: &[f64], d: &[f64]) -> f64 {
    let mut l = [0.0f64; 4];
    let (a4, ar) = a.as_chunks::<4>();
    let (b4, br) = b.as_chunks::<4>();
    let (c4, cr) = c.as_chunks::<4>();
    let (d4, dr) = d.as_chunks::<4>();
    for (((ca, cb), cc), cd) in a4.iter().zip(b4).zip(c4).zip(d4) {
        let t = [
            cd[0] - 3.0 * cc[0] + 3.0 * cb[0] - ca[0],
            cd[1] - 3.0 * cc[1] + 3.0 * cb[1] - ca[1],
            cd[2] - 3.0 * cc[2] + 3.0 * cb[2] - ca[2],
            cd[3] - 3.0 * cc[3] + 3.0 * cb[3] - ca[3],
        ];
        l = [
            l[0] + t[0] * t[0],
            l[1] + t[1] * t[1],
            l[2] + t[2] * t[2],
            l[3] + t[3] * t[3],
        ];
    }
    let mut tail = 0.0;
    for (((xa, xb), xc), xd) in ar.iter().zip(br).zip(cr).zip(dr) {
        let t = xd - 3.0 * xc + 3.0 * xb - xa;
        tail += t * t;
    }
    ((l[0] + l[2]) + (l[1] + l[3])) + tail
}

/// [`third_kernel`] in AVX2 registers: the same four lanes, the same operations in the same
/// order (no FMA, which would round differently), so the sums are bit-identical to the plain
/// kernel's on every x86-64 machine; written with intrinsics because LLVM's generic x86-64
/// tuning keeps the plain kernel in 128-bit registers even where AVX2 is enabled.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn third_kernel_avx2(a: &[f64], b: &[f64], c: &[f64], d: &[f64]) -> f64 {
    use std::arch::x86_64::*;
    let load = |v: &[f64; 4]| _mm256_set_pd(v[3], v[2], v[1], v[0]);
    let three = _mm256_set1_pd(3.0);
    let mut l = _mm256_setzero_pd();
    let (a4, ar) = a.as_chunks::<4>();
    let (b4, br) = b.as_chunks::<4>();
    let (c4, cr) = c.as_chunks::<4>();
    let (d4, dr) = d.as_chunks::<4>();
    for (((ca, cb), cc), cd) in a4.iter().zip(b4).zip(c4).zip(d4) {
        let t = _mm256_sub_pd(load(cd), _mm256_mul_pd(three, load(cc)));
        let t = _mm256_add_pd(t, _mm256_mul_pd(three, load(cb)));
        let t = _mm256_sub_pd(t, load(ca));
        l = _mm256_add_pd(l, _mm256_mul_pd(t, t));
    }
    let (lo, hi) = (_mm256_castpd256_pd128(l), _mm256_extractf128_pd::<1>(l));
    let q = [
        _mm_cvtsd_f64(lo),
        _mm_cvtsd_f64(_mm_unpackhi_pd(lo, lo)),
        _mm_cvtsd_f64(hi),
        _mm_cvtsd_f64(_mm_unpackhi_pd(hi, hi)),
    ];
    let mut tail = 0.0;
    for (((xa, xb), xc), xd) in ar.iter().zip(br).zip(cr).zip(dr) {
        let t = xd - 3.0 * xc + 3.0 * xb - xa;
        tail += t * t;
    }
    ((q[0] + q[2]) + (q[1] + q[3])) + tail
}

/// [`third_kernel`] on the widest vectors this processor has.
fn sum_sq_third(a: &[f64], b: &[f64], c: &[f64], d: &[f64]) -> f64 {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the processor was just seen to support AVX2, the one feature the function
        // is compiled for; it takes and returns plain values.
        #[allow(unsafe_code)]
        return unsafe { third_kernel_avx2(a, b, c, d) };
    }
    third_kernel(a, b, c, d)
}

/// Σ_i (v[i+3m] − 3v[i+2m] + 3v[i+m] − v[i])² over i = 0, stride, 2·stride, … < v.len() − 3m,
/// and the number of terms (HDEV's decimated sums; the overlapping ones are
/// [`third_difference_sums`]).
pub(super) fn sum_sq_third_differences(v: &[f64], m: usize, stride: usize) -> (f64, usize) {
    let starts = v.len().saturating_sub(3 * m);
    let s = (0..starts)
        .step_by(stride.max(1))
        .map(|i| (v[i + 3 * m] - 3.0 * v[i + 2 * m] + 3.0 * v[i + m] - v[i]).powi(2))
        .sum();
    (s, starts.div_ceil(stride.max(1)))
}

/// Σ over every start i of (v[i+3m] − 3v[i+2m] + 3v[i+m] − v[i])², for every m of `ms` at once:
/// a sweep blocked over i (as the Allan code's), so each block of v is read once for all the m
/// it serves and the small m stay in cache (blocks of 2¹⁶ points, 512 KiB: on 5·10⁷ samples
/// 4096 was 1.6× slower than one pass per τ, the far streams too short for the prefetcher); a series of 2²⁰ points or more is cut into two
/// halves at a point fixed by its length, summed on two threads where rayon has them and
/// added in a fixed order, so the result does not depend on the threads.
fn third_difference_sums(v: &[f64], ms: &[usize]) -> Vec<(f64, usize)> {
    const BLOCK: usize = 16384;
    let n = v.len();
    let starts = |m: usize| n.saturating_sub(3 * m);
    let sweep = |lo: usize, hi: usize| -> Vec<f64> {
        let mut acc = vec![0.0f64; ms.len()];
        let mut k0 = lo;
        while k0 < hi {
            let k1 = (k0 + BLOCK).min(hi);
            for (j, &m) in ms.iter().enumerate() {
                let end = k1.min(starts(m));
                if end <= k0 {
                    continue;
                }
                let a = &v[k0..end];
                let b = &v[k0 + m..end + m];
                let c = &v[k0 + 2 * m..end + 2 * m];
                let d = &v[k0 + 3 * m..end + 3 * m];
                acc[j] += sum_sq_third(a, b, c, d);
            }
            k0 = k1;
        }
        acc
    };
    let all = ms.iter().map(|&m| starts(m)).max().unwrap_or(0);
    let sums = if n >= 1 << 20 {
        let half = all / 2;
        let (a, b) = rayon::join(|| sweep(0, half), || sweep(half, all));
        a.iter().zip(&b).map(|(x, y)| x + y).collect()
    } else {
        sweep(0, all)
    };
    ms.iter().zip(sums).map(|(&m, s)| (s, starts(m))).collect()
}

/// As [`family_deviation`], from the phase x (rate·s, N points).
pub fn family_from_phase(
    x: &[f64],
    tau0: f64,
    est: FamilyEstimator,
    ms: &[usize],
) -> Vec<FamilyPoint> {
    use rayon::prelude::*;
    if est.is_total() {
        return member_points(x, tau0, est, ms).0;
    }
    let nn = x.len();
    let top = est.max_m(nn);
    // (d, modified, overlapping) of Greenhall & Riley's algorithm; None: no intervals
    let kind = match est {
        FamilyEstimator::Mdev | FamilyEstimator::Tdev => Some((2, true, true)),
        FamilyEstimator::Hdev => Some((3, false, false)),
        FamilyEstimator::Ohdev => Some((3, false, true)),
        _ => None,
    };
    // MDEV's inner sums Σ_{i=j}^{j+m−1} (x_{i+2m} − 2x_{i+m} + x_i) are the third differences
    // P_{j+3m} − 3P_{j+2m} + 3P_{j+m} − P_j of the prefix sums P of x. P grows as N^1.5 σ; its
    // rounding (ε|P|) is uncorrelated with the differences and adds ε²|P|² to each square,
    // under 1e-8 of MDEV² at 5·10⁷ samples of white noise.
    let prefix: Vec<f64> = if matches!(est, FamilyEstimator::Mdev | FamilyEstimator::Tdev) {
        let mut p = Vec::with_capacity(nn + 1);
        let mut s = 0.0;
        p.push(0.0);
        for v in x {
            s += v;
            p.push(s);
        }
        p
    } else {
        vec![]
    };
    let ms: Vec<usize> = ms.iter().copied().filter(|&m| m >= 1 && m <= top).collect();
    // the overlapping third-difference sums of every τ in one blocked sweep (MDEV and TDEV on
    // the prefix sums, OHDEV on the phase)
    let swept: Vec<(f64, usize)> = match est {
        FamilyEstimator::Mdev | FamilyEstimator::Tdev => third_difference_sums(&prefix, &ms),
        FamilyEstimator::Ohdev => third_difference_sums(x, &ms),
        _ => vec![],
    };
    drop(prefix);
    // one τ per task: each is independent, so the result does not depend on the threads
    ms.par_iter()
        .copied()
        .enumerate()
        .filter_map(|(j, m)| {
            let at = |_m: usize| swept[j];
            let tau = m as f64 * tau0;
            let (n, value) = match est {
                FamilyEstimator::Mdev | FamilyEstimator::Tdev => {
                    let (s, terms) = at(m);
                    let mvar = s / (2.0 * (m * m) as f64 * tau * tau * terms as f64);
                    let v = if est == FamilyEstimator::Tdev {
                        tau * mvar.sqrt() / 3f64.sqrt()
                    } else {
                        mvar.sqrt()
                    };
                    (terms, v)
                }
                FamilyEstimator::Ohdev | FamilyEstimator::Hdev => {
                    let (s, terms) = if est == FamilyEstimator::Hdev {
                        sum_sq_third_differences(x, m, m)
                    } else {
                        at(m)
                    };
                    if terms == 0 {
                        return None;
                    }
                    (terms, (s / (6.0 * tau * tau * terms as f64)).sqrt())
                }
                FamilyEstimator::Mtie => (nn - m, mtie(x, m)),
                FamilyEstimator::Tierms => {
                    let terms = nn - m;
                    let s: f64 = x[m..].iter().zip(x).map(|(b, a)| (b - a).powi(2)).sum();
                    (terms, (s / terms as f64).sqrt())
                }
                _ => return None,
            };
            // the noise identification of each τ on its own thread (None: carried over from
            // shorter τ below)
            let alpha = kind.and_then(|_| super::noise_id(x, m));
            Some(FamilyPoint::unrated(m, tau, n, value, alpha))
        })
        .collect::<Vec<_>>()
        .into_iter()
        .scan(None::<i32>, |carried, mut p| {
            if let Some((d, modified, overlapping)) = kind {
                let alpha = super::noise_type_at(p.alpha, nn.saturating_sub(1) / p.m, *carried);
                *carried = Some(alpha);
                p.alpha = Some(alpha);
                p.edf = super::edf::edf_greenhall_d(alpha, d, p.m, nn, modified, overlapping);
                if let Some(e) = p.edf {
                    let (lo, hi) = super::edf::chi2_interval(p.value, e, super::edf::ONE_SIGMA);
                    (p.lo, p.hi) = (Some(lo), Some(hi));
                }
            }
            Some(p)
        })
        .collect()
}

/// The largest range (max − min) of x over any window of m + 1 consecutive points, by sliding
/// monotone deques: O(N) per m.
fn mtie(x: &[f64], m: usize) -> f64 {
    use std::collections::VecDeque;
    let w = m + 1;
    let (mut hi, mut lo): (VecDeque<usize>, VecDeque<usize>) = (VecDeque::new(), VecDeque::new());
    let mut best = 0.0f64;
    for (i, &v) in x.iter().enumerate() {
        while hi.back().is_some_and(|&j| x[j] <= v) {
            hi.pop_back();
        }
        hi.push_back(i);
        while lo.back().is_some_and(|&j| x[j] >= v) {
            lo.pop_back();
        }
        lo.push_back(i);
        if hi.front().is_some_and(|&j| j + w <= i) {
            hi.pop_front();
        }
        if lo.front().is_some_and(|&j| j + w <= i) {
            lo.pop_front();
        }
        if i + 1 >= w
            && let (Some(&a), Some(&b)) = (hi.front(), lo.front())
        {
            best = best.max(x[a] - x[b]);
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The definitions, term by term, with no prefix sums or deques.
    fn slow(x: &[f64], tau0: f64, est: FamilyEstimator, m: usize) -> f64 {
        let n = x.len();
        let tau = m as f64 * tau0;
        match est {
            FamilyEstimator::Mdev | FamilyEstimator::Tdev => {
                let mut s = 0.0;
                let terms = n - 3 * m + 1;
                for j in 0..terms {
                    let mut inner = 0.0;
                    for i in j..j + m {
                        inner += x[i + 2 * m] - 2.0 * x[i + m] + x[i];
                    }
                    s += inner * inner;
                }
                let md = (s / (2.0 * (m * m) as f64 * tau * tau * terms as f64)).sqrt();
                if est == FamilyEstimator::Tdev {
                    tau * md / 3f64.sqrt()
                } else {
                    md
                }
            }
            FamilyEstimator::Ohdev | FamilyEstimator::Hdev => {
                let d: Vec<f64> = if est == FamilyEstimator::Hdev {
                    x.iter().step_by(m).copied().collect()
                } else {
                    x.to_vec()
                };
                let k = if est == FamilyEstimator::Hdev { 1 } else { m };
                let mut s = 0.0;
                let mut c = 0;
                for i in 0..d.len().saturating_sub(3 * k) {
                    s += (d[i + 3 * k] - 3.0 * d[i + 2 * k] + 3.0 * d[i + k] - d[i]).powi(2);
                    c += 1;
                }
                (s / (6.0 * tau * tau * c as f64)).sqrt()
            }
            FamilyEstimator::Mtie => (0..n - m)
                .map(|i| {
                    let w = &x[i..=i + m];
                    w.iter().cloned().fold(f64::MIN, f64::max)
                        - w.iter().cloned().fold(f64::MAX, f64::min)
                })
                .fold(0.0, f64::max),
            FamilyEstimator::Tierms => {
                let s: f64 = (0..n - m).map(|i| (x[i + m] - x[i]).powi(2)).sum();
                (s / (n - m) as f64).sqrt()
            }
            // tests/allan_total.rs has their oracles
            _ => f64::NAN,
        }
    }

    #[test]
    fn each_estimator_equals_its_definition() {
        let mut rng = crate::core::simulate::Rng::new(5);
        for n in [10usize, 37, 500, 2000] {
            // a random walk of phase plus white phase: the estimators see both
            let mut acc = 0.0;
            let x: Vec<f64> = (0..n)
                .map(|_| {
                    acc += rng.normal();
                    acc + 3.0 * rng.normal()
                })
                .collect();
            let tau0 = 0.25;
            for est in [
                FamilyEstimator::Mdev,
                FamilyEstimator::Tdev,
                FamilyEstimator::Hdev,
                FamilyEstimator::Ohdev,
                FamilyEstimator::Mtie,
                FamilyEstimator::Tierms,
            ] {
                let ms: Vec<usize> = (1..=est.max_m(n)).collect();
                let got = family_from_phase(&x, tau0, est, &ms);
                assert_eq!(got.len(), ms.len(), "{est:?} n={n}");
                for p in &got {
                    let want = slow(&x, tau0, est, p.m);
                    assert!(
                        (p.value - want).abs() <= 1e-9 * want.abs().max(1e-300),
                        "{est:?} n={n} m={}: {} vs {want}",
                        p.m,
                        p.value
                    );
                }
            }
        }
    }

    /// The AVX2 kernel is the plain one in wider registers: the same sums to the last bit (so a
    /// result does not depend on the machine), on lengths that leave every tail.
    #[test]
    fn the_wide_kernel_is_bit_identical_to_the_plain_one() {
        #[cfg(target_arch = "x86_64")]
        {
            if !std::arch::is_x86_feature_detected!("avx2") {
                eprintln!("note: no AVX2 on this machine; the wide kernel is not run");
                return;
            }
            let mut rng = crate::core::simulate::Rng::new(9);
            let mut acc = 0.0;
            let x: Vec<f64> = (0..40_000)
                .map(|_| {
                    acc += rng.normal();
                    acc * 1e3 + rng.normal()
                })
                .collect();
            for (len, m) in [(0, 1), (3, 1), (4, 2), (7, 5), (1001, 64), (9000, 3000)] {
                let sl = |k: usize| &x[k * m..k * m + len];
                let plain = third_kernel(sl(0), sl(1), sl(2), sl(3));
                // SAFETY: AVX2 was detected above
                #[allow(unsafe_code)]
                let wide = unsafe { third_kernel_avx2(sl(0), sl(1), sl(2), sl(3)) };
                assert_eq!(plain.to_bits(), wide.to_bits(), "len {len} m {m}");
                let direct: f64 = (0..len)
                    .map(|i| (x[i + 3 * m] - 3.0 * x[i + 2 * m] + 3.0 * x[i + m] - x[i]).powi(2))
                    .sum();
                assert!(
                    (plain - direct).abs() <= 1e-12 * direct.max(1e-300),
                    "{plain} {direct}"
                );
            }
        }
    }

    /// Several members at once from one phase, owned or borrowed, equal each member alone.
    #[test]
    fn several_members_at_once_equal_each_alone() {
        use crate::core::noise::family::{Deviation, deviation, deviations};
        use crate::core::units::Unit;
        let mut rng = crate::core::simulate::Rng::new(3);
        let y: Vec<f64> = (0..3000).map(|_| 0.7 + rng.normal()).collect();
        let ms = [1, 2, 4, 8, 16, 32, 64, 128, 256, 512];
        let ests = [
            FamilyEstimator::Mtie,
            FamilyEstimator::Mdev,
            FamilyEstimator::Ohdev,
            FamilyEstimator::Tierms,
            FamilyEstimator::Hdev,
            FamilyEstimator::Tdev,
        ];
        let units = Unit::DegPerS;
        let alone: Vec<Deviation> = ests
            .iter()
            .map(|&e| deviation(&y, 50.0, units, e, &ms))
            .collect();
        let borrowed = deviations(std::borrow::Cow::Borrowed(&y), 50.0, units, &ests, &ms);
        let owned = deviations(std::borrow::Cow::Owned(y.clone()), 50.0, units, &ests, &ms);
        assert_eq!(alone, borrowed);
        assert_eq!(alone, owned);
        assert!(deviations(std::borrow::Cow::Borrowed(&y), 50.0, units, &[], &ms).is_empty());
    }

    #[test]
    fn too_short_series_give_empty_curves() {
        for est in [
            FamilyEstimator::Mdev,
            FamilyEstimator::Hdev,
            FamilyEstimator::Mtie,
        ] {
            assert!(family_deviation(&[], 1.0, est, &[1, 2]).is_empty());
            assert!(family_deviation(&[1.0], 1.0, est, &[5]).is_empty());
        }
    }
}
