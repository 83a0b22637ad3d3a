//! The total and Thêo estimators: TOTDEV, MTOTDEV, TTOTDEV, HTOTDEV, Thêo1 and
//! ThêoH, from the phase x (rate·s, N points) or, for HTOTDEV, the rates. They reach further in
//! τ than the Allan deviation and gain degrees of freedom there, by extending the series (the
//! total variances) or by weighting every span inside the record (Thêo1).
//!
//! * **TOTVAR** (Howe 1995; NIST SP 1065 eq. 25): the phase reflected about both end points,
//!   x*_{1−j} = 2x_1 − x_{1+j} and x*_{N+j} = 2x_N − x_{N−j} (j = 1 … N−2), and
//!   Tot σ²(τ) = Σ_{i=2}^{N−1} (x*_{i−m} − 2x*_i + x*_{i+m})² / (2τ²(N−2)); O(N) per τ.
//! * **MTOTVAR** (Howe & Vernotte 1999; NIST SP 1065 eq. 27): for each of the N−3m+1 runs of 3m
//!   phase points, the frequency offset estimated from the means of its two halves is removed,
//!   the run is extended by an uninverted even reflection at both ends to 9m points, and the 6m
//!   second differences of its m-point means are averaged; Mod Tot σ² = that mean over runs
//!   /(2m²τ₀²). **TTOT** σ = τ/√3 · Mod Tot σ (NIST SP 1065 eq. 28 prints τ³: a misprint, as
//!   allantools notes). **HTOTVAR** (Howe et al. 2000): the same construction on 3m *rate* values,
//!   with third differences of m-means, /6; at m = 1 the overlapping Hadamard variance (Riley:
//!   "for best consistency"). The three cost O(N·m) per τ, summed directly.
//! * **Thêo1** (Howe & Peppler 2003; NIST SP 1065 eq. 30), for even m ≥ 10 up to N − 1:
//!   Thêo1(m) = Σ_{i=0}^{N−m−1} Σ_{δ=0}^{m/2−1} (x_i − x_{i−δ+m/2} + x_{i+m} − x_{i+δ+m/2})² /(m/2 − δ)
//!   / (0.75·(N − m)·(mτ₀)²), at **τ = 0.75·m·τ₀** (Stable32's convention; allantools labels the
//!   same value m·τ₀). The direct sum costs O(N·m) per τ; [`theo1_sums`] computes it exactly in
//!   O(N log N) per τ (see there).
//! * **ThêoH** (Howe, Taylor & Tasset 2006, "ThêoH bias-removal method"): the Allan deviation up to
//!   a crossover τ, the bias-corrected Thêo1 beyond it. gyrolab takes the crossover at the last
//!   octave of the Allan curve with at least [`THEOH_CROSSOVER_CLUSTERS`] cluster means, and
//!   corrects the drawn Thêo1 by the noise type identified at each τ ([`theo1_bias`]). Howe's
//!   ThêoBR instead scales the whole Thêo1 curve by the mean of AVAR/Thêo1 over its τ (one noise
//!   type for the run). Tried here (24 of its ratios, the corrected values fitted with the Allan
//!   relations, one pass) on the 20 N + K logs of `tests/allan_total.rs`, it was mixed: K resolved
//!   on 5/20 at K = 1e-5 (the fit of the time: 2/20), but median K errors of 52.9 % and 22.4 %
//!   at 3e-5 and 1e-4 (the fit of the time: 34.5 % and 14.7 %), for 24 more Thêo1 evaluations;
//!   not offered.
//!
//! **Bias corrections** by noise type α (rate PSD ∝ f^α), the variance multiplied by:
//! * TOTVAR: 1/(1 − a·τ/T), T = (N − 1)τ₀, a = 0 (white FM), 1/(3 ln 2) (flicker FM), 3/4 (random
//!   walk FM), none for PM noise (Howe, "Total variance explained", 1999, table 1);
//! * MTOTVAR and TTOT: Stable32 prints them raw, and so does gyrolab (the published factors,
//!   0.94, 0.83, 0.73, 0.70, 0.69 for α = 2 … −2, Riley's CI2 note, are not applied);
//! * HTOTVAR: 1/(1 + a), a = −0.005, −0.149, −0.229, −0.283, −0.321 for α = 0 … −4 (Howe et al.
//!   2000), as Stable32 prints by default (m > 1);
//! * Thêo1: AVAR/Thêo1 = a + b/(0.75m)^c (Howe & Tasset 2004, table 1; [`theo1_bias`]). Stable32's
//!   printed Thêo1 "Alpha = 1" is instead the raw value times one constant at every m, 0.77640 —
//!   near Howe & Peppler's 2003 fixed factor √0.6 ([`theo1_bias_fixed`]) — so gyrolab's corrected
//!   Thêo1 is not Stable32's; the raw values agree to the printed digits (`tests/allan_total.rs`).
//!
//! **Noise terms** from Thêo1 and ThêoH are fitted to the *raw* Thêo1 with its own relations
//! ([`theo1_term_basis`]: exact for Q, N and R, the bias table for B and K), beside the Allan
//! relations for ThêoH's Allan part: the fit needs no noise identification at the long τ, where
//! the type carried from shorter τ is the least sure. The fit is the Allan curve's own
//! ([`crate::core::noise::fit::fit_points`]). ThêoH's points carry jackknife replicates, so its
//! intervals are the Allan fit's delete-a-group jackknife: the Allan part's groups of Allan
//! terms, and for each Thêo1 τ the starts i < N − m cut into 10 groups ([`theo1_group_sums`]:
//! a group's starts reach only x_lo … x_{hi+m−1}, so its sum is the fast sum of that stretch).
//! On 100 simulated 2 h N + K logs (K = 10⁻⁴) its K interval holds the truth on 64 (the Allan
//! fit's: 62; the sandwich, which treats the τ as independent, 38). Thêo1 alone keeps the
//! sandwich: its groups cost about 5× its own sums (10⁶ samples: 4.8 s against 0.9 s).
//!
//! **EDF**: TOTDEV b·N/m − c with (b, c) = (1.50, 0), (1.17, 0.22), (0.93, 0.36) for white,
//! flicker, random-walk FM and Greenhall's OADEV EDF for PM noise (NIST SP 1065 table 7);
//! MTOTDEV and TTOTDEV b·N/m − c with (1.90, 2.1), (1.20, 1.40), (1.10, 1.2), (0.85, 0.50),
//! (0.75, 0.31) for α = 2 … −2 (table 8); HTOTDEV: the OHDEV EDF (Greenhall & Riley; Howe's HTOT
//! EDF table was not at hand). Stable32's MTOT, TTOT and HTOT bounds follow neither (the EDF its
//! MTOT bounds imply on PHASE.DAT: 789, 485, 243, 120, 81 at m = 1 … 16, table 8: 1100, 549, 274,
//! 136, 68; `tests/allan_total.rs` pins it), so only TOTDEV's bounds are compared with Stable32;
//! Thêo1 Howe & Peppler's five formulas in N and r = 0.75m (NIST SP 1065 eq. 31).

use rayon::prelude::*;

/// ThêoH switches from the Allan deviation to the corrected Thêo1 after the last Allan τ with at
/// least this many cluster means (N/m): beyond it the Allan intervals widen faster than Thêo1's.
pub const THEOH_CROSSOVER_CLUSTERS: usize = 10;

/// TOTVAR of the phase `x` at averaging factor m (raw, no bias correction); None where
/// N < 3 or m > N − 1.
pub fn totvar(x: &[f64], m: usize, tau0: f64) -> Option<f64> {
    let n = x.len();
    if n < 3 || m == 0 || m > n - 1 {
        return None;
    }
    let last = n - 1;
    // the reflected series at index k (k may run N−2 past either end)
    let star = |k: isize| -> f64 {
        if k < 0 {
            2.0 * x[0] - x[(-k) as usize]
        } else if k as usize > last {
            2.0 * x[last] - x[2 * last - k as usize]
        } else {
            x[k as usize]
        }
    };
    let mi = m as isize;
    let s: f64 = (1..last)
        .map(|i| {
            let i = i as isize;
            (star(i - mi) - 2.0 * x[i as usize] + star(i + mi)).powi(2)
        })
        .sum();
    let tau = m as f64 * tau0;
    Some(s / (2.0 * tau * tau * (n - 2) as f64))
}

/// One 3m-run of the total estimators, detrended by its half means and extended to 9m points by
/// even reflection; returns the mean over the 6m windows of the squared second difference of
/// three consecutive m-point means.
fn run_term(xs: &[f64], m: usize, x0: &mut Vec<f64>) -> f64 {
    let len = 3 * m;
    let (h1, h2) = (len / 2, len.div_ceil(2));
    let mean = |s: &[f64]| s.iter().sum::<f64>() / s.len() as f64;
    let (a, b) = (mean(&xs[..h1]), mean(&xs[h2..]));
    // the distance between the two halves' centres
    let dist = if len % 2 == 1 {
        0.5 * (len as f64 - 1.0) + 1.0
    } else {
        0.5 * len as f64
    };
    let slope = (b - a) / dist;
    x0.clear();
    x0.extend(xs.iter().enumerate().map(|(k, v)| v - slope * k as f64));
    let x0 = &*x0;
    let star = |k: usize| -> f64 {
        // [flip, x0, flip]
        if k < len {
            x0[len - 1 - k]
        } else if k < 2 * len {
            x0[k - len]
        } else {
            x0[3 * len - 1 - k]
        }
    };
    let mut sums: Vec<f64> = (0..3)
        .map(|g| (g * m..(g + 1) * m).map(star).sum())
        .collect();
    let mf = m as f64;
    let diff = |s: &[f64]| -> f64 { (s[0] - 2.0 * s[1] + s[2]) / mf };
    let windows = 6 * m;
    let mut acc = diff(&sums).powi(2);
    for j in 1..windows {
        for (g, s) in sums.iter_mut().enumerate() {
            *s += star(j + (g + 1) * m - 1) - star(j + g * m - 1);
        }
        acc += diff(&sums).powi(2);
    }
    acc / windows as f64
}

/// Σ over runs of [`run_term`], on rayon's threads in fixed chunks added in order (the result
/// does not depend on the thread count), and the number of runs.
fn runs_sum(v: &[f64], m: usize) -> Option<(f64, usize)> {
    let runs = (v.len() + 1).checked_sub(3 * m)?;
    if m == 0 || runs == 0 {
        return None;
    }
    const CHUNK: usize = 256;
    let parts: Vec<f64> = (0..runs.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            // one detrended run's buffer for the chunk
            let mut x0 = Vec::with_capacity(3 * m);
            (c * CHUNK..((c + 1) * CHUNK).min(runs))
                .map(|i| run_term(&v[i..i + 3 * m], m, &mut x0))
                .sum()
        })
        .collect();
    Some((parts.iter().sum(), runs))
}

/// MTOTVAR of the phase `x` at m (raw) and the number of runs, N − 3m + 1.
pub fn mtotvar(x: &[f64], m: usize, tau0: f64) -> Option<(f64, usize)> {
    let (s, runs) = runs_sum(x, m)?;
    let tau = m as f64 * tau0;
    Some((s / (2.0 * tau * tau * runs as f64), runs))
}

/// HTOTVAR of the rates `y` at m > 1 (raw) and the number of runs, n − 3m + 1 (at m = 1 the
/// caller takes the overlapping Hadamard variance).
pub fn htotvar(y: &[f64], m: usize) -> Option<(f64, usize)> {
    // the second difference of rate means is the third difference of the phase
    let (s, runs) = runs_sum(y, m)?;
    Some((s / (6.0 * runs as f64), runs))
}

/// Thêo1's double sum at m, term by term: the oracle of [`theo1_sums`], O(N·m).
pub fn theo1_direct(x: &[f64], m: usize) -> Option<f64> {
    let n = x.len();
    if m < 2 || m % 2 == 1 || m >= n {
        return None;
    }
    let h = m / 2;
    let mut s = 0.0;
    for i in 0..n - m {
        for j in 1..=h {
            // δ = h − j: x_{i−δ+h} = x_{i+j}, x_{i+δ+h} = x_{i+m−j}
            let u = x[i] - x[i + j] + x[i + m] - x[i + m - j];
            s += u * u / j as f64;
        }
    }
    Some(s)
}

/// Thêo1 variance from its double sum S at m: S / (0.75 (N − m) (mτ₀)²).
pub fn theo1_from_sum(s: f64, n: usize, m: usize, tau0: f64) -> f64 {
    let tm = m as f64 * tau0;
    s / (0.75 * (n - m) as f64 * tm * tm)
}

/// The autocorrelation sums R_ℓ = Σ_k v_k v_{k+ℓ}, ℓ = 0 … len − 1, by one real FFT of the
/// zero-padded series.
fn autocorrelation(v: &[f64]) -> Vec<f64> {
    let n = v.len();
    if n == 0 {
        return vec![];
    }
    if n <= 64 {
        return (0..n)
            .map(|l| (0..n - l).map(|k| v[k] * v[k + l]).sum())
            .collect();
    }
    let size = fft_size(2 * n - 1);
    let (fwd, inv) = plans(size);
    let mut a = vec![0.0; size];
    a[..n].copy_from_slice(v);
    let mut spec = fwd.make_output_vec();
    // the lengths are the plan's own: process cannot fail
    let _ = fwd.process(&mut a, &mut spec);
    for c in spec.iter_mut() {
        *c = realfft::num_complex::Complex::new(c.norm_sqr(), 0.0);
    }
    let _ = inv.process(&mut spec, &mut a);
    a.truncate(n);
    let scale = 1.0 / size as f64;
    a.iter_mut().for_each(|v| *v *= scale);
    a
}

/// The smallest even size ≥ `min` of the form 2^a·3^b·5^c: rustfft's fast lengths, at most
/// 25 % above `min` where the next power of two can be twice it (a group of ThêoH's jackknife
/// just past a power of two).
fn fft_size(min: usize) -> usize {
    let min = min.max(2);
    let mut best = min.next_power_of_two();
    let mut p5 = 1usize;
    while p5 < best {
        let mut p35 = p5;
        while p35 < best {
            let mut v = p35 * 2;
            while v < min {
                v *= 2;
            }
            best = best.min(v);
            p35 *= 3;
        }
        p5 *= 5;
    }
    best
}

type Plan = std::sync::Arc<dyn realfft::RealToComplex<f64>>;
type InversePlan = std::sync::Arc<dyn realfft::ComplexToReal<f64>>;

/// The forward and inverse real FFT plans of `size`, from a planner kept per thread for sizes up
/// to 2²⁰ (the divide and conquer asks for the same few sizes thousands of times: 10⁷ samples in
/// 32 s instead of 43 s, at a peak of 1.9 GB).
fn plans(size: usize) -> (Plan, InversePlan) {
    thread_local! {
        static PLANNER: std::cell::RefCell<realfft::RealFftPlanner<f64>> =
            std::cell::RefCell::new(realfft::RealFftPlanner::new());
    }
    if size > 1 << 21 {
        // large plans are few and their tables big: made afresh and dropped
        let mut p = realfft::RealFftPlanner::new();
        return (p.plan_fft_forward(size), p.plan_fft_inverse(size));
    }
    PLANNER.with(|p| {
        let mut p = p.borrow_mut();
        (p.plan_fft_forward(size), p.plan_fft_inverse(size))
    })
}

/// The linear convolution of a and b (length a + b − 1), directly when small, else by FFT.
fn convolve(a: &[f64], b: &[f64]) -> Vec<f64> {
    let len = a.len() + b.len() - 1;
    if a.len().min(b.len()) <= 48 {
        let mut out = vec![0.0; len];
        for (i, x) in a.iter().enumerate() {
            for (j, y) in b.iter().enumerate() {
                out[i + j] += x * y;
            }
        }
        return out;
    }
    let size = fft_size(len);
    let (fwd, inv) = plans(size);
    let mut pa = vec![0.0; size];
    pa[..a.len()].copy_from_slice(a);
    let mut pb = vec![0.0; size];
    pb[..b.len()].copy_from_slice(b);
    let mut sa = fwd.make_output_vec();
    let mut sb = fwd.make_output_vec();
    let _ = fwd.process(&mut pa, &mut sa);
    let _ = fwd.process(&mut pb, &mut sb);
    for (p, q) in sa.iter_mut().zip(&sb) {
        *p *= q;
    }
    let _ = inv.process(&mut sa, &mut pa);
    pa.truncate(len);
    let scale = 1.0 / size as f64;
    pa.iter_mut().for_each(|v| *v *= scale);
    pa
}

/// E(m) = Σ_{j=1}^{h} (1/j) Σ_{k=0}^{j−1} x_k x_{k+m−2j}, h = m/2: the one part of Thêo1's sum
/// that is no plain autocorrelation (its window shrinks with j). The triangle 0 ≤ k < j ≤ h is
/// cut in halves recursively; each rectangle k ∈ [a, b), j ∈ [c, d) between them is
/// Σ_k x_k Σ_j x_{m+k−2j}/j, a convolution of the parity-decimated x with 1/j, by FFT:
/// O(h log² h) in all.
fn shrinking_window_sum(x: &[f64], m: usize) -> f64 {
    let h = m / 2;
    // pairs (k, j) with k < j, k ∈ [lo, hi), j ∈ [lo + 1, hi + 1)
    fn tri(x: &[f64], m: usize, lo: usize, hi: usize) -> f64 {
        if hi - lo <= 64 {
            let mut s = 0.0;
            for j in lo + 1..=hi {
                let mut inner = 0.0;
                for k in lo..j {
                    inner += x[k] * x[k + m - 2 * j];
                }
                s += inner / j as f64;
            }
            return s;
        }
        let mid = (lo + hi) / 2;
        tri(x, m, lo, mid) + tri(x, m, mid, hi) + rect(x, m, lo, mid, mid + 1, hi + 1)
    }
    // Σ_{k ∈ [a, b)} Σ_{j ∈ [c, d)} x_k x_{m+k−2j} / j, with every k < every j
    fn rect(x: &[f64], m: usize, a: usize, b: usize, c: usize, d: usize) -> f64 {
        if (b - a) * (d - c) <= 4096 {
            let mut s = 0.0;
            for j in c..d {
                let mut inner = 0.0;
                for k in a..b {
                    inner += x[k] * x[k + m - 2 * j];
                }
                s += inner / j as f64;
            }
            return s;
        }
        let w: Vec<f64> = (c..d).map(|j| 1.0 / j as f64).collect();
        let mut s = 0.0;
        // the ks of one parity: the index m + k − 2j = 2t + p with r = (m + k − p)/2, t = r − j
        for first in [a, a + 1] {
            if first >= b {
                continue;
            }
            let p = (m + first) % 2;
            let r0 = (m + first - p) / 2;
            let count = (b - first).div_ceil(2);
            // t from r0 − (d − 1) to r0 + count − 1 − c
            let t0 = r0 + 1 - d;
            let len = count + d - c - 1;
            let z: Vec<f64> = (0..len).map(|q| x[2 * (t0 + q) + p]).collect();
            let conv = convolve(&z, &w);
            for q in 0..count {
                // Σ_j w_j z_{r − j − t0}, r = r0 + q: conv[(r − t0) − c] with w indexed j − c
                let k = first + 2 * q;
                s += x[k] * conv[r0 + q - t0 - c];
            }
        }
        s
    }
    if h == 0 {
        return 0.0;
    }
    tri(x, m, 0, h)
}

/// Thêo1's double sum at m split by its starts i < N − m into [`super::JACKKNIFE_GROUPS`]
/// contiguous groups: (the group's sum, its starts) for each. The starts lo ≤ i < hi reach the
/// phase x_lo … x_{hi+m−1} and no other, so a group's sum is [`theo1_sums`] of that stretch.
pub fn theo1_group_sums(x: &[f64], m: usize) -> Option<Vec<(f64, usize)>> {
    let l = x.len().checked_sub(m)?;
    let g = super::JACKKNIFE_GROUPS;
    (0..g)
        .into_par_iter()
        .map(|c| {
            let (lo, hi) = (l * c / g, l * (c + 1) / g);
            if hi == lo {
                return Some((0.0, 0));
            }
            let s = theo1_sums(&x[lo..hi + m], &[m])[0]?;
            Some((s, hi - lo))
        })
        .collect()
}

/// Thêo1's double sum S(m) for each m of `ms` (even, 2 ≤ m < N; others give None), exactly, in
/// O(N log N) per m. With h = m/2, j = h − δ and L = N − m, the summand is
/// u = x_i − x_{i+j} − x_{i+m−j} + x_{i+m}; expanding u² gives four squares, summed from prefix
/// sums of x², and six cross products, each Σ_{i<L} x_{s+i} x_{s+i+ℓ}: the whole series'
/// autocorrelation R_ℓ (one FFT for every m) less the pairs outside the window, which are the
/// autocorrelations of the first and of the last m points (one FFT each per m) except for one
/// product, x_{i+j}·x_{i+m−j}, whose head and tail pieces shrink with j
/// ([`shrinking_window_sum`], on x and on x reversed). The phase is first detrended (Thêo1 does
/// not see a line: u's weights sum to zero, and so do their moments), which keeps the
/// cancellations small: on 10⁴ samples the sums agree with [`theo1_direct`] to 1e-12.
pub fn theo1_sums(x: &[f64], ms: &[usize]) -> Vec<Option<f64>> {
    let n = x.len();
    if n < 3 {
        return ms.iter().map(|_| None).collect();
    }
    // remove the least-squares line
    let nf = n as f64;
    let kbar = (nf - 1.0) / 2.0;
    let xbar = x.iter().sum::<f64>() / nf;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (k, v) in x.iter().enumerate() {
        let dk = k as f64 - kbar;
        sxy += dk * (v - xbar);
        sxx += dk * dk;
    }
    let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    let v: Vec<f64> = x
        .iter()
        .enumerate()
        .map(|(k, xv)| xv - xbar - slope * (k as f64 - kbar))
        .collect();
    let r = autocorrelation(&v);
    let mut p2 = Vec::with_capacity(n + 1);
    p2.push(0.0);
    let mut acc = 0.0;
    for w in &v {
        acc += w * w;
        p2.push(acc);
    }
    let rev: Vec<f64> = v.iter().rev().copied().collect();
    ms.par_iter()
        .map(|&m| {
            if m < 2 || m % 2 == 1 || m >= n {
                return None;
            }
            let h = m / 2;
            let l = n - m;
            let q = |s: usize| p2[s + l] - p2[s];
            let head = autocorrelation(&v[..m]);
            let tail = autocorrelation(&v[n - m..]);
            let mut s = 0.0;
            for j in 1..=h {
                let squares = q(0) + q(j) + q(m - j) + q(m);
                // the six cross products, each the full R less what falls outside the window
                let w1 = r[j] - tail[j]; // x_i x_{i+j}
                let w2 = r[m - j] - tail[m - j]; // x_i x_{i+m−j}
                let w3 = r[m]; // x_i x_{i+m}
                let w4 = r[m - 2 * j]; // x_{i+j} x_{i+m−j}, less the shrinking pieces below
                let w5 = r[m - j] - head[m - j]; // x_{i+j} x_{i+m}
                let w6 = r[j] - head[j]; // x_{i+m−j} x_{i+m}
                let cross = -w1 - w2 + w3 + w4 - w5 - w6;
                s += (squares + 2.0 * cross) / j as f64;
            }
            s -= 2.0 * (shrinking_window_sum(&v, m) + shrinking_window_sum(&rev, m));
            Some(s)
        })
        .collect()
}

/// The Thêo1 bias AVAR/Thêo1 for noise type α at m: a + b/(0.75m)^c with (a, b, c) =
/// (0.09, 0.74, 0.40), (0.14, 0.82, 0.30), (1, 0, 0), (1.87, −1.05, 0.79), (2.70, −1.53, 0.85)
/// for α = 2 … −2 (Howe & Tasset, "Thêo1: characterization of very long-term frequency
/// stability", EFTF 2004, table 1): the factor the raw Thêo1 variance is multiplied by.
pub fn theo1_bias(alpha: i32, m: usize) -> f64 {
    let (a, b, c) = match alpha.clamp(-2, 2) {
        2 => (0.09, 0.74, 0.40),
        1 => (0.14, 0.82, 0.30),
        0 => (1.0, 0.0, 0.0),
        -1 => (1.87, -1.05, 0.79),
        _ => (2.70, -1.53, 0.85),
    };
    a + b / (0.75 * m.max(1) as f64).powf(c)
}

/// The fixed Thêo1 factors of Howe & Peppler 2003 (0.4, 0.6, 1.0, 1.71, 2.24 for α = 2 … −2),
/// the nominal values Stable32 uses for its noise-type boundaries; gyrolab corrects by the
/// m-dependent [`theo1_bias`].
pub fn theo1_bias_fixed(alpha: i32) -> f64 {
    match alpha.clamp(-2, 2) {
        2 => 0.4,
        1 => 0.6,
        0 => 1.0,
        -1 => 1.71,
        _ => 2.24,
    }
}

/// Howe & Peppler's EDF of Thêo1 at m for N phase points and noise type α (NIST SP 1065 eq. 31).
pub fn theo1_edf(alpha: i32, m: usize, n_phase: usize) -> Option<f64> {
    let n = n_phase as f64;
    let r = 0.75 * m as f64;
    if r >= n {
        return None;
    }
    let e = match alpha.clamp(-2, 2) {
        2 => 0.86 * (n + 1.0) * (n - 4.0 * r / 3.0) / (n - r) * (r / (r + 1.14)),
        1 => {
            (4.798 * n * n - 6.374 * n * r + 12.387 * r) / ((r + 36.6).sqrt() * (n - r))
                * (r / (r + 0.3))
        }
        0 => ((4.1 * n + 0.8) / r - (3.1 * n + 6.5) / n) * (r.powf(1.5) / (r.powf(1.5) + 5.2)),
        -1 => (2.0 * n * n - 1.3 * n * r - 3.5 * r) / (n * r) * (r.powi(3) / (r.powi(3) + 2.3)),
        _ => {
            let a = 4.4 * n - 1.0;
            (4.4 * n - 2.0) / (2.9 * r) * (a * a - 8.6 * r * a + 11.4 * r * r)
                / (4.4 * n - 3.0).powi(2)
        }
    };
    (e.is_finite() && e > 0.0).then_some(e)
}

/// The TOTVAR bias factor 1/(1 − a τ/T) for noise type α (Howe 1999), T = (N − 1)τ₀.
pub fn totvar_bias(alpha: i32, m: usize, n_phase: usize) -> f64 {
    let a = match alpha {
        0 => 0.0,
        -1 => 1.0 / (3.0 * std::f64::consts::LN_2),
        a if a <= -2 => 0.75,
        _ => 0.0,
    };
    let ratio = m as f64 / (n_phase.saturating_sub(1).max(1)) as f64;
    let b = 1.0 - a * ratio;
    if b > 0.0 { 1.0 / b } else { 1.0 }
}

/// The TOTDEV EDF (NIST SP 1065 table 7) for FM noise; None for PM noise (the caller takes the
/// OADEV EDF).
pub fn totdev_edf(alpha: i32, m: usize, n_phase: usize) -> Option<f64> {
    let (b, c) = match alpha {
        0 => (1.50, 0.0),
        -1 => (1.17, 0.22),
        a if a <= -2 => (0.93, 0.36),
        _ => return None,
    };
    let e = b * n_phase as f64 / m as f64 - c;
    (e > 0.0).then_some(e)
}

/// The MTOTDEV and TTOTDEV EDF (NIST SP 1065 table 8).
pub fn mtotdev_edf(alpha: i32, m: usize, n_phase: usize) -> Option<f64> {
    let (b, c) = match alpha.clamp(-2, 2) {
        2 => (1.90, 2.1),
        1 => (1.20, 1.40),
        0 => (1.10, 1.2),
        -1 => (0.85, 0.50),
        _ => (0.75, 0.31),
    };
    let e = b * n_phase as f64 / m as f64 - c;
    (e > 0.0).then_some(e)
}

/// The HTOTVAR bias factor 1/(1 + a) (Howe et al. 2000) for m > 1; 1 at m = 1 and for PM noise.
pub fn htotvar_bias(alpha: i32, m: usize) -> f64 {
    if m <= 1 {
        return 1.0;
    }
    let a = match alpha {
        0 => -0.005,
        -1 => -0.149,
        -2 => -0.229,
        -3 => -0.283,
        a if a <= -4 => -0.321,
        _ => 0.0,
    };
    1.0 / (1.0 + a)
}

/// The grid of a total or Thêo estimator: the curve's averaging factors within its reach,
/// continued beyond the last of them by the grid's own ratio (octave: doubling) up to `top` —
/// these estimators reach past the Allan curve's N/4. Thêo1 and ThêoH keep even m ≥ 10.
pub fn extended_grid(ms: &[usize], top: usize, theo: bool) -> Vec<usize> {
    let mut out: Vec<usize> = ms.iter().copied().filter(|&m| m >= 1 && m <= top).collect();
    if let (Some(&last), true) = (ms.last(), ms.len() >= 2) {
        let prev = ms[ms.len() - 2].max(1);
        let ratio = (last as f64 / prev as f64).max(1.05);
        let mut m = last as f64;
        loop {
            m *= ratio;
            let next = m.round() as usize;
            if next > top {
                break;
            }
            if out.last().is_none_or(|&l| next > l) {
                out.push(next);
            }
        }
    }
    if theo {
        let mut even: Vec<usize> = out
            .into_iter()
            .map(|m| m + m % 2)
            .filter(|&m| m >= 10 && m <= top)
            .collect();
        even.dedup();
        return even;
    }
    out
}

/// One estimate before its interval: m, τ, the terms summed, the raw variance.
struct Raw {
    m: usize,
    tau: f64,
    terms: usize,
    var: f64,
    /// the raw deviation with each jackknife group left out (ThêoH's Thêo1 points only)
    jackknife: Vec<Option<f64>>,
}

/// A total or Thêo estimator of the phase x (rate·s) at each m of `ms` within its reach, with
/// noise type (the lag-1 ACF at m — at round(0.75m) for Thêo1 — carried as the Allan curve
/// carries it), bias correction, EDF and 68.3 % interval. The direct O(N·m) estimators (MTOT,
/// TTOT, HTOT) stop where N·m passes [`DIRECT_WORK`], and say so.
pub fn total_points(
    x: &[f64],
    tau0: f64,
    est: super::family::FamilyEstimator,
    ms: &[usize],
) -> (Vec<super::family::FamilyPoint>, Vec<String>) {
    use super::family::{FamilyEstimator as F, FamilyPoint};
    let n = x.len();
    let mut warnings = vec![];
    let top = est.max_m(n);
    let theo = matches!(est, F::Theo1 | F::Theoh);
    let grid = extended_grid(ms, top, theo);
    let direct = matches!(est, F::Mtotdev | F::Ttotdev | F::Htotdev);
    let grid: Vec<usize> = if direct {
        let (keep, drop): (Vec<usize>, Vec<usize>) = grid
            .iter()
            .partition(|&&m| (n as f64) * (m as f64) <= DIRECT_WORK);
        if let Some(first) = drop.first() {
            warnings.push(format!(
                "{}: m ≥ {first} skipped ({} τ): the direct sum costs N·m = {:.1e} operations there, over gyrolab's limit of {:.0e}",
                est.name(),
                drop.len(),
                n as f64 * *first as f64,
                DIRECT_WORK
            ));
        }
        keep
    } else {
        grid
    };
    let rates: Vec<f64> = if est == F::Htotdev {
        x.windows(2).map(|w| (w[1] - w[0]) / tau0).collect()
    } else {
        vec![]
    };
    // ThêoH: the Allan curve up to the crossover, Thêo1 only beyond it
    let crossover_m = (0..)
        .map(|k| 1usize << k)
        .take_while(|&m| m <= n)
        .filter(|&m| (n - 1) / m >= THEOH_CROSSOVER_CLUSTERS)
        .last()
        .unwrap_or(1);
    let allan_ms: Vec<usize> = if est == F::Theoh {
        ms.iter()
            .copied()
            .filter(|&m| m >= 1 && m <= crossover_m && n > 2 * m)
            .collect()
    } else {
        vec![]
    };
    let grid: Vec<usize> = match allan_ms.last() {
        Some(&last) => grid
            .into_iter()
            .filter(|&m| 0.75 * m as f64 > last as f64)
            .collect(),
        None => grid,
    };
    let theo_sums = if theo { theo1_sums(x, &grid) } else { vec![] };
    let raws: Vec<Raw> = grid
        .par_iter()
        .enumerate()
        .filter_map(|(k, &m)| {
            let tau = m as f64 * tau0;
            let mut jackknife = vec![];
            let (var, terms, tau) = match est {
                F::Totdev => (totvar(x, m, tau0)?, n.checked_sub(2)?, tau),
                F::Mtotdev | F::Ttotdev => {
                    let (v, runs) = mtotvar(x, m, tau0)?;
                    (v, runs, tau)
                }
                F::Htotdev => {
                    if m == 1 {
                        // the overlapping Hadamard variance, as the family's OHDEV sums it
                        let (s, terms) = super::family::sum_sq_third_differences(x, 1, 1);
                        if terms == 0 {
                            return None;
                        }
                        (s / (6.0 * tau * tau * terms as f64), terms, tau)
                    } else {
                        let (v, runs) = htotvar(&rates, m)?;
                        (v, runs, tau)
                    }
                }
                F::Theo1 | F::Theoh => {
                    let s = theo_sums[k]?;
                    // the fit's jackknife groups, for ThêoH (its Thêo1 part lies beyond the
                    // crossover: a few τ); Thêo1 alone keeps the sandwich, since the groups
                    // cost about 5× its own sums (10⁶ samples: 4.8 s against 0.9 s)
                    if est == F::Theoh
                        && let Some(groups) = theo1_group_sums(x, m)
                    {
                        jackknife = groups
                            .iter()
                            .map(|&(sg, lg)| {
                                (n - m > lg).then(|| {
                                    theo1_from_sum(s - sg, n - lg, m, tau0).max(0.0).sqrt()
                                })
                            })
                            .collect();
                    }
                    (theo1_from_sum(s, n, m, tau0), (n - m) * m / 2, 0.75 * tau)
                }
                _ => return None,
            };
            Some(Raw {
                m,
                tau,
                terms,
                var,
                jackknife,
            })
        })
        .collect();
    // the noise type is read at m, and at round(0.75m) for a Thêo1 point (its τ)
    let id_m = |m: usize| if theo { (3 * m / 4).max(1) } else { m };
    // ThêoH's Allan part: the Allan code's own overlapping variance (of the phase in rate·s,
    // hence /τ₀²), with its jackknife groups
    let dev = |v: f64| (v / (tau0 * tau0)).max(0.0).sqrt();
    let mut points: Vec<FamilyPoint> = super::overlapping_avar_groups(x, &allan_ms)
        .into_iter()
        .zip(&allan_ms)
        .map(|(g, &m)| {
            let mut p = FamilyPoint::unrated(
                m,
                m as f64 * tau0,
                n - 2 * m,
                dev(g.avar),
                super::noise_id(x, m),
            );
            p.jackknife = (0..super::JACKKNIFE_GROUPS)
                .map(|k| g.without_group(k).map(dev))
                .collect();
            p
        })
        .collect();
    if est == F::Theoh {
        warnings.push(format!(
            "theoh: the overlapping Allan deviation up to τ = {:.4} s (the last octave with at least {THEOH_CROSSOVER_CLUSTERS} cluster means), the bias-corrected Thêo1 beyond it",
            crossover_m as f64 * tau0
        ));
    }
    let allan_count = points.len();
    for r in raws {
        let alpha = super::noise_id(x, id_m(r.m));
        let mut p = FamilyPoint::unrated(r.m, r.tau, r.terms, r.var, alpha);
        p.jackknife = r.jackknife;
        points.push(p);
    }
    // the noise types in τ order, carried and clamped as the Allan curve's
    let mut carried: Option<i32> = None;
    let n1 = n.saturating_sub(1);
    for (i, p) in points.iter_mut().enumerate() {
        let at = if i < allan_count { p.m } else { id_m(p.m) };
        let alpha = super::noise_type_at(p.alpha, n1 / at, carried);
        carried = Some(alpha);
        p.alpha = Some(alpha);
        if i < allan_count {
            // ThêoH's Allan part: OADEV's own EDF
            p.edf = super::edf::edf_greenhall(alpha, p.m, n, true);
        } else {
            let var = p.value;
            let (bias, edf) = match est {
                F::Totdev => (
                    totvar_bias(alpha, p.m, n),
                    totdev_edf(alpha, p.m, n)
                        .or_else(|| super::edf::edf_greenhall(alpha, p.m, n, true)),
                ),
                F::Mtotdev | F::Ttotdev => (1.0, mtotdev_edf(alpha, p.m, n)),
                F::Htotdev => (
                    htotvar_bias(alpha, p.m),
                    super::edf::edf_greenhall_d(alpha, 3, p.m, n, false, true),
                ),
                _ => (theo1_bias(alpha, p.m), theo1_edf(alpha, p.m, n)),
            };
            let raw = var.max(0.0).sqrt();
            let mut v = (var * bias).max(0.0).sqrt();
            if est == F::Ttotdev {
                v *= p.tau_s / 3f64.sqrt();
            }
            p.value = v;
            if bias != 1.0 || theo {
                p.raw = Some(raw);
                p.bias = Some(bias);
            }
            p.theo1 = theo;
            p.edf = edf;
        }
        if let Some(e) = p.edf {
            let (lo, hi) = super::edf::chi2_interval(p.value, e, super::edf::ONE_SIGMA);
            (p.lo, p.hi) = (lo.is_finite().then_some(lo), hi.is_finite().then_some(hi));
        }
    }
    (points, warnings)
}

/// The raw Thêo1 variance of a unit noise term at τ = 0.75·m·τ₀ (Thêo1 = Σ T² · basis): the
/// relations gyrolab fits Thêo1's and ThêoH's noise terms with, so that the fit needs no noise
/// identification and no per-τ bias correction (in a mixture of terms the bias changes along τ,
/// and the type identified from a few clusters is the least sure of all).
/// * Q (white angle noise of σ = Q), exactly: E u² = 4Q² for j < h and 6Q² at j = h (x_{i+h}
///   twice), so Thêo1 = Q² (4H_h + 2/h) / (0.75 (mτ₀)²), H_h the harmonic number;
/// * N (white rate noise), exactly: u is two disjoint sums of j phase steps, E u² = 2jN²τ₀, so
///   Thêo1 = N²/τ — unbiased, as Howe designed it;
/// * B and K: the Allan relations divided by Howe & Tasset's bias ([`theo1_bias`], flicker and
///   random-walk FM) at m;
/// * R (a rate ramp), exactly: on x = Rt²/2, u = Rτ₀² j(m − j) at every i, so Thêo1 =
///   R²τ₀² Σ_{j=1}^{h} j(m − j)² / (0.75 m²).
pub fn theo1_term_basis(t: crate::core::units::Term, tau: f64, m: usize) -> f64 {
    use crate::core::units::Term;
    let mf = m.max(2) as f64;
    let h = (m / 2).max(1);
    let hf = h as f64;
    let tau0 = tau / (0.75 * mf);
    let tm = mf * tau0;
    match t {
        Term::Q => {
            let harmonic: f64 = (1..=h).map(|j| 1.0 / j as f64).sum();
            (4.0 * harmonic + 2.0 / hf) / (0.75 * tm * tm)
        }
        Term::N => 1.0 / tau,
        Term::B => 2.0 * std::f64::consts::LN_2 / std::f64::consts::PI / theo1_bias(-1, m),
        Term::K => tau / 3.0 / theo1_bias(-2, m),
        Term::R => {
            let s1 = hf * (hf + 1.0) / 2.0;
            let s2 = hf * (hf + 1.0) * (2.0 * hf + 1.0) / 6.0;
            let sum = mf * mf * s1 - 2.0 * mf * s2 + s1 * s1;
            tau0 * tau0 * sum / (0.75 * mf * mf)
        }
    }
}

/// The most work (N·m) the direct MTOT, TTOT and HTOT sums are given per τ: about 2 s each here.
pub const DIRECT_WORK: f64 = 2e9;

#[cfg(test)]
mod tests {
    /// The FFT length is the smallest even 2^a·3^b·5^c at or above the length asked for: a
    /// brute-force search over every length agrees.
    #[test]
    fn the_fft_length_is_the_smallest_fast_even_length() {
        let fast = |mut v: usize| {
            if v % 2 == 1 {
                return false;
            }
            for p in [2, 3, 5] {
                while v.is_multiple_of(p) {
                    v /= p;
                }
            }
            v == 1
        };
        for min in (1..5000).chain([1 << 20, (1 << 20) + 1, 1_234_567]) {
            let want = (min.max(2)..).find(|&v| fast(v)).unwrap_or(0);
            assert_eq!(super::fft_size(min), want, "{min}");
        }
    }

    use super::*;

    fn series(n: usize, seed: u64) -> Vec<f64> {
        let mut rng = crate::core::simulate::Rng::new(seed);
        let mut acc = 0.0;
        (0..n)
            .map(|k| {
                acc += rng.normal();
                acc + 2.0 * rng.normal() + 0.01 * k as f64
            })
            .collect()
    }

    #[test]
    fn the_fast_theo1_equals_the_direct_sum() {
        for (n, seed) in [(30usize, 1u64), (257, 2), (2000, 3), (10_000, 4)] {
            let x = series(n, seed);
            let ms: Vec<usize> = [2usize, 4, 10, 12, 16, 64, 130, 512, 1000, 4096, 9998]
                .into_iter()
                .filter(|&m| m < n)
                .chain([n - 1 - (n - 1) % 2])
                .collect();
            let fast = theo1_sums(&x, &ms);
            for (&m, f) in ms.iter().zip(&fast) {
                let want = theo1_direct(&x, m).unwrap();
                let got = f.unwrap();
                assert!(
                    (got - want).abs() <= 1e-10 * want.abs(),
                    "n={n} m={m}: {got} vs {want} ({:e})",
                    (got / want - 1.0)
                );
            }
        }
    }

    #[test]
    fn each_jackknife_group_sums_its_own_starts() {
        // the group sums against the definition summed over each group's starts, and their
        // total against the whole double sum
        for (n, seed) in [(257usize, 6u64), (3000, 7)] {
            let x = series(n, seed);
            for m in [2usize, 10, 64, 250, n - 1 - (n - 1) % 2] {
                let groups = theo1_group_sums(&x, m).unwrap();
                assert_eq!(groups.len(), crate::core::allan::JACKKNIFE_GROUPS);
                let l = n - m;
                let (h, g) = (m / 2, groups.len());
                for (c, &(sum, terms)) in groups.iter().enumerate() {
                    let (lo, hi) = (l * c / g, l * (c + 1) / g);
                    assert_eq!(terms, hi - lo);
                    let mut want = 0.0;
                    for i in lo..hi {
                        for j in 1..=h {
                            let u = x[i] - x[i + j] + x[i + m] - x[i + m - j];
                            want += u * u / j as f64;
                        }
                    }
                    assert!(
                        (sum - want).abs() <= 1e-9 * want.abs().max(1e-300),
                        "n={n} m={m} group {c}: {sum} vs {want}"
                    );
                }
                let total: f64 = groups.iter().map(|g| g.0).sum();
                let whole = theo1_direct(&x, m).unwrap();
                assert!((total - whole).abs() <= 1e-9 * whole, "n={n} m={m}");
            }
        }
    }

    #[test]
    fn odd_or_out_of_range_m_give_none() {
        let x = series(100, 5);
        let got = theo1_sums(&x, &[3, 0, 100, 101]);
        assert!(got.iter().all(Option::is_none));
        assert!(theo1_sums(&[1.0, 2.0], &[2]).iter().all(Option::is_none));
        assert_eq!(totvar(&x, 100, 1.0), None);
        assert_eq!(mtotvar(&x, 34, 1.0), None);
    }
}
