//! Power spectral density by Welch's method, with its chi-square band.
//!
//! Conventions (those of `scipy.signal.welch(..., scaling='density', return_onesided=True,
//! average='mean')`, which `tests/spectrum.rs` checks to 1e-9): segments of `segment` samples
//! stepping by `segment − overlap`, each detrended (none, its mean, or its least-squares line),
//! multiplied by a periodic ("DFT-even") window w, transformed; the density is
//! |X_k|² / (fs Σ w²), doubled at every frequency but 0 and Nyquist (one-sided), and averaged over
//! the segments. The unit is (rate unit)²/Hz. A white rate noise of Allan coefficient N
//! (σ²(τ) = N²/τ) has the one-sided level S = 2·N²: IEEE Std 952-1997 annex C writes the rate PSD
//! of angle random walk as S_Ω(f) = N², a two-sided density, whose one-sided form over
//! 0…fs/2 is twice that (the variance of a τ-average of white noise is S/(2τ) one-sided). The
//! other terms' slopes of the rate PSD: Q ∝ f², N ∝ f⁰, B ∝ f⁻¹, K ∝ f⁻², R ∝ f⁻³.
//!
//! Band: the 68 % chi-square interval with the equivalent degrees of freedom of overlapped,
//! windowed segments, ν = 2K / (1 + 2 Σ_{j=1}^{K−1} (1 − j/K) ρ(j)²), ρ(j) = Σ w_n w_{n+jS} / Σ w²
//! (Percival & Walden, *Spectral Analysis for Physical Applications*, 1993, eq. 292b); half of it
//! at 0 and Nyquist, where the periodogram has one degree of freedom a segment.

pub mod report;

pub use report::{PsdReport, psd_report};

use crate::core::units::Unit;
use realfft::RealFftPlanner;
use serde::{Deserialize, Serialize};
use statrs::distribution::{ChiSquared, ContinuousCDF};

/// Points per decade of a printed or plotted PSD (bins averaged in log frequency above that
/// density): the `psd` table, the analysis's spectrum and every figure.
pub const PSD_PER_DECADE: usize = 40;

/// The taper of each segment (periodic, as scipy's `get_window` makes it).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum Window {
    #[default]
    Hann,
    Hamming,
    Blackman,
    /// no taper (scipy's "boxcar")
    Rect,
}

impl Window {
    /// The window of length n.
    pub fn coefficients(self, n: usize) -> Vec<f64> {
        let c = |k: usize, m: f64| (2.0 * std::f64::consts::PI * m * k as f64 / n as f64).cos();
        (0..n)
            .map(|k| match self {
                Window::Hann => 0.5 - 0.5 * c(k, 1.0),
                Window::Hamming => 0.54 - 0.46 * c(k, 1.0),
                Window::Blackman => 0.42 - 0.5 * c(k, 1.0) + 0.08 * c(k, 2.0),
                Window::Rect => 1.0,
            })
            .collect()
    }
}

impl std::str::FromStr for Window {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "hann" | "hanning" => Ok(Window::Hann),
            "hamming" => Ok(Window::Hamming),
            "blackman" => Ok(Window::Blackman),
            "rect" | "boxcar" | "none" => Ok(Window::Rect),
            _ => Err(format!(
                "{s:?}: a window is hann, hamming, blackman or rect"
            )),
        }
    }
}

impl std::fmt::Display for Window {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Window::Hann => "hann",
            Window::Hamming => "hamming",
            Window::Blackman => "blackman",
            Window::Rect => "rect",
        })
    }
}

/// What is removed from each segment before the window.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum Detrend {
    None,
    /// the segment's mean (scipy's default)
    #[default]
    Constant,
    /// the segment's least-squares line
    Linear,
}

impl std::str::FromStr for Detrend {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "none" => Ok(Detrend::None),
            "constant" | "mean" => Ok(Detrend::Constant),
            "linear" => Ok(Detrend::Linear),
            _ => Err(format!("{s:?}: detrend is none, constant or linear")),
        }
    }
}

impl std::fmt::Display for Detrend {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Detrend::None => "none",
            Detrend::Constant => "constant",
            Detrend::Linear => "linear",
        })
    }
}

/// Welch's settings. `segment` None: [`default_segment`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WelchOptions {
    pub segment: Option<usize>,
    /// overlap of neighbouring segments as a fraction of the segment, in [0, 1)
    pub overlap: f64,
    pub window: Window,
    pub detrend: Detrend,
}

/// The default overlap (half a segment, scipy's).
pub const DEFAULT_OVERLAP: f64 = 0.5;
/// The longest default segment (2¹⁶ samples).
pub const MAX_DEFAULT_SEGMENT: usize = 1 << 16;

impl Default for WelchOptions {
    fn default() -> Self {
        WelchOptions {
            segment: None,
            overlap: DEFAULT_OVERLAP,
            window: Window::Hann,
            detrend: Detrend::Constant,
        }
    }
}

/// The default segment: the largest power of two that gives at least 16 segments of the series
/// at half overlap (about 8 samples' worth of averages down to the lowest frequency), at most
/// 2¹⁶ and at least 16 (or the whole series, if shorter).
pub fn default_segment(n: usize) -> usize {
    if n < 16 {
        return n;
    }
    let mut s = 16usize;
    while s * 2 <= MAX_DEFAULT_SEGMENT && (n.saturating_sub(s)) / s >= 8 {
        s *= 2;
    }
    s.min(n)
}

/// A one-sided PSD with its 68 % band.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, schemars::JsonSchema)]
pub struct Psd {
    pub freq_hz: Vec<f64>,
    pub psd: Vec<f64>,
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
    /// e.g. "(deg/s)²/Hz"
    pub unit: String,
    pub segment: usize,
    pub overlap: usize,
    /// segments averaged
    pub averages: usize,
    /// equivalent degrees of freedom at the inner frequencies; `None` once the bins are
    /// log-averaged ([`Psd::log_averaged`]), where each bin has its own
    pub edf: Option<f64>,
    pub window: Window,
    pub detrend: Detrend,
    pub rate_hz: f64,
    /// kept ranges that held at least one segment (1 for a series without gaps)
    #[serde(default = "one")]
    pub ranges: usize,
}

fn one() -> usize {
    1
}

/// Errors of the spectrum.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SpectrumError {
    #[error("the series has {0} samples; a spectrum needs at least 4")]
    TooShort(usize),
    #[error("segment of {segment} samples: it must be between 4 and the series' {n} samples")]
    BadSegment { segment: usize, n: usize },
    #[error("overlap {0} must lie in [0, 1)")]
    BadOverlap(f64),
    #[error("the sample rate must be positive, got {0}")]
    BadRate(f64),
    #[error("the series holds a value that is not finite; a spectrum needs finite samples")]
    NotFinite,
    #[error("{ranges} kept ranges, the longest {longest} samples: no Welch segment fits inside one (a segment never straddles a gap){}", suggested.map(|s| format!("; try a segment of {s} samples (--segment {s})")).unwrap_or_default())]
    RangesTooShort {
        ranges: usize,
        longest: usize,
        suggested: Option<usize>,
    },
}

fn detrend(seg: &mut [f64], how: Detrend) {
    let n = seg.len() as f64;
    match how {
        Detrend::None => {}
        Detrend::Constant => {
            let m = seg.iter().sum::<f64>() / n;
            seg.iter_mut().for_each(|v| *v -= m);
        }
        Detrend::Linear => {
            // least squares on t = 0..n−1, centred for accuracy
            let tm = (n - 1.0) / 2.0;
            let ym = seg.iter().sum::<f64>() / n;
            let (mut sty, mut stt) = (0.0, 0.0);
            for (i, y) in seg.iter().enumerate() {
                let t = i as f64 - tm;
                sty += t * (y - ym);
                stt += t * t;
            }
            let b = if stt > 0.0 { sty / stt } else { 0.0 };
            for (i, y) in seg.iter_mut().enumerate() {
                *y -= ym + b * (i as f64 - tm);
            }
        }
    }
}

/// The equivalent degrees of freedom of `k` segments of window `w` stepping by `step`
/// (Percival & Walden eq. 292b).
pub fn welch_edf(w: &[f64], step: usize, k: usize) -> f64 {
    welch_edf_ranges(w, step, &[k])
}

/// The 68.3 % chi-square interval factors (lo, hi) for `nu` degrees of freedom: the true PSD
/// lies in [P·lo, P·hi]. The level is the Allan curve's, [`crate::core::allan::edf::ONE_SIGMA`].
pub fn band_factors(nu: f64) -> (f64, f64) {
    match ChiSquared::new(nu) {
        Ok(c) => {
            let a = (1.0 - crate::core::allan::edf::ONE_SIGMA) / 2.0;
            (nu / c.inverse_cdf(1.0 - a), nu / c.inverse_cdf(a))
        }
        Err(_) => (f64::NAN, f64::NAN),
    }
}

/// Welch's PSD of `x` sampled at `fs` Hz, in `units`² per Hz.
pub fn welch(x: &[f64], fs: f64, units: Unit, opts: &WelchOptions) -> Result<Psd, SpectrumError> {
    let whole = std::ops::Range {
        start: 0,
        end: x.len(),
    };
    welch_ranges(x, std::slice::from_ref(&whole), fs, units, opts)
}

/// Welch's PSD of a series as read, its segments inside the kept ranges of its mask (the runs
/// between gaps and exclusions, split at dropped cells: [`crate::core::segments::Segments::pieces`]).
pub fn welch_series(
    series: &crate::core::log::Series,
    opts: &WelchOptions,
) -> Result<Psd, SpectrumError> {
    let n = series.samples.len();
    welch_ranges(
        &series.samples,
        &series.segments.pieces(n),
        series.rate_hz,
        series.units,
        opts,
    )
}

/// Segments of the default length, at half overlap, that the ranges of these lengths hold (each
/// range alone, as scipy places them on it).
fn segments_in(lengths: &[usize], seg: usize) -> usize {
    let step = seg - seg / 2;
    lengths
        .iter()
        .filter(|l| **l >= seg)
        .map(|l| (l - seg / 2) / step)
        .sum()
}

/// The default segment of a series in kept ranges of these lengths: [`default_segment`]'s rule
/// (the segment doubles while the series holds at least 17 segments at half overlap, up to 2¹⁶)
/// with the segments counted inside the ranges, and a segment no longer than the longest range.
/// For one range it is [`default_segment`].
pub fn default_segment_ranges(lengths: &[usize]) -> usize {
    let longest = lengths.iter().copied().max().unwrap_or(0);
    if lengths.len() == 1 {
        return default_segment(longest);
    }
    if longest < 16 {
        return longest;
    }
    let mut s = 16usize;
    while s * 2 <= MAX_DEFAULT_SEGMENT
        && segments_in(lengths, s) >= 17
        && segments_in(lengths, 2 * s) >= 1
    {
        s *= 2;
    }
    s.min(longest)
}

/// The largest power of two not above `n` (at least 4): the segment suggested when the one
/// asked for is longer than every kept range.
fn suggested_segment(n: usize) -> usize {
    let mut s = 4usize;
    while s * 2 <= n {
        s *= 2;
    }
    s
}

/// Welch's PSD of the samples of `x` in `ranges` (index ranges of `x`, each contiguous in time:
/// a kept run between gaps, exclusions and dropped cells), sampled at `fs` Hz. Segments are
/// placed on each range alone as scipy places them on a series (the first at the range's first
/// sample, then every hop; the tail shorter than a segment unused) and averaged with equal
/// weight per segment, so that no segment straddles a gap. The EDF is Percival & Walden's with
/// the overlap correlation counted between segments of the same range only:
/// ν = 2K / (1 + (2/K) Σ_r Σ_{j=1}^{K_r−1} (K_r − j) ρ(j)²). With one range it is [`welch`].
pub fn welch_ranges(
    x: &[f64],
    ranges: &[std::ops::Range<usize>],
    fs: f64,
    units: Unit,
    opts: &WelchOptions,
) -> Result<Psd, SpectrumError> {
    let ranges: Vec<std::ops::Range<usize>> = ranges
        .iter()
        .filter(|r| r.start < r.end && r.end <= x.len())
        .cloned()
        .collect();
    let lengths: Vec<usize> = ranges.iter().map(|r| r.len()).collect();
    let n: usize = lengths.iter().sum();
    let longest = lengths.iter().copied().max().unwrap_or(0);
    if longest < 4 {
        return Err(if ranges.len() <= 1 {
            SpectrumError::TooShort(n)
        } else {
            SpectrumError::RangesTooShort {
                ranges: ranges.len(),
                longest,
                suggested: None,
            }
        });
    }
    if !(fs.is_finite() && fs > 0.0) {
        return Err(SpectrumError::BadRate(fs));
    }
    if !(opts.overlap >= 0.0 && opts.overlap < 1.0) {
        return Err(SpectrumError::BadOverlap(opts.overlap));
    }
    if ranges
        .iter()
        .any(|r| x[r.clone()].iter().any(|v| !v.is_finite()))
    {
        return Err(SpectrumError::NotFinite);
    }
    let seg = opts
        .segment
        .unwrap_or_else(|| default_segment_ranges(&lengths));
    if seg < 4 || (ranges.len() <= 1 && seg > n) {
        return Err(SpectrumError::BadSegment { segment: seg, n });
    }
    if seg > longest {
        return Err(SpectrumError::RangesTooShort {
            ranges: ranges.len(),
            longest,
            suggested: Some(suggested_segment(longest)),
        });
    }
    // the overlap in samples: round(overlap · segment) (scipy's noverlap)
    let nover = ((opts.overlap * seg as f64).round() as usize).min(seg - 1);
    let step = seg - nover;
    let ks: Vec<usize> = lengths
        .iter()
        .map(|l| if *l >= seg { (l - nover) / step } else { 0 })
        .collect();
    let k: usize = ks.iter().sum();
    let w = opts.window.coefficients(seg);
    let s2: f64 = w.iter().map(|v| v * v).sum();
    let mut planner = RealFftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(seg);
    let mut input = fft.make_input_vec();
    let mut spec = fft.make_output_vec();
    let bins = seg / 2 + 1;
    let mut acc = vec![0.0; bins];
    for (r, kr) in ranges.iter().zip(&ks) {
        for s in 0..*kr {
            let start = r.start + s * step;
            input.copy_from_slice(&x[start..start + seg]);
            detrend(&mut input, opts.detrend);
            for (v, wi) in input.iter_mut().zip(&w) {
                *v *= wi;
            }
            // the lengths are the plan's own, so the transform cannot fail
            if fft.process(&mut input, &mut spec).is_err() {
                return Err(SpectrumError::BadSegment { segment: seg, n });
            }
            for (a, c) in acc.iter_mut().zip(&spec) {
                *a += c.norm_sqr();
            }
        }
    }
    let scale = 1.0 / (fs * s2 * k as f64);
    let nyquist_bin = seg.is_multiple_of(2).then_some(bins - 1);
    let psd: Vec<f64> = acc
        .iter()
        .enumerate()
        .map(|(i, a)| {
            let one_sided = if i == 0 || Some(i) == nyquist_bin {
                1.0
            } else {
                2.0
            };
            a * scale * one_sided
        })
        .collect();
    let freq_hz: Vec<f64> = (0..bins).map(|i| i as f64 * fs / seg as f64).collect();
    let edf = welch_edf_ranges(&w, step, &ks);
    let (flo, fhi) = band_factors(edf);
    let (elo, ehi) = band_factors(edf / 2.0);
    let edge = |i: usize| i == 0 || Some(i) == nyquist_bin;
    let lo = psd
        .iter()
        .enumerate()
        .map(|(i, p)| p * if edge(i) { elo } else { flo })
        .collect();
    let hi = psd
        .iter()
        .enumerate()
        .map(|(i, p)| p * if edge(i) { ehi } else { fhi })
        .collect();
    Ok(Psd {
        freq_hz,
        psd,
        lo,
        hi,
        unit: format!("({})²/Hz", units.symbol()),
        segment: seg,
        overlap: nover,
        averages: k,
        edf: Some(edf),
        window: opts.window,
        detrend: opts.detrend,
        rate_hz: fs,
        ranges: ks.iter().filter(|k| **k > 0).count(),
    })
}

/// The EDF of Welch segments in several ranges, `ks[r]` segments of window `w` stepping by `step`
/// in range r, correlated only within a range: 2K² / Σ_a Σ_b ρ(a, b)², the Percival–Walden form
/// of [`welch_edf`] with the pairs counted range by range.
pub fn welch_edf_ranges(w: &[f64], step: usize, ks: &[usize]) -> f64 {
    let k: usize = ks.iter().sum();
    if k == 0 {
        return f64::NAN;
    }
    let s2: f64 = w.iter().map(|v| v * v).sum();
    let kmax = ks.iter().copied().max().unwrap_or(0);
    let mut pairs = 0.0;
    for j in 1..kmax {
        let shift = j * step;
        if shift >= w.len() {
            break;
        }
        let rho: f64 = (0..w.len() - shift)
            .map(|i| w[i] * w[i + shift])
            .sum::<f64>()
            / s2;
        let count: usize = ks.iter().map(|kr| kr.saturating_sub(j)).sum();
        pairs += count as f64 * rho * rho;
    }
    2.0 * k as f64 / (1.0 + 2.0 * pairs / k as f64)
}

impl Psd {
    /// "23 averages", or "23 averages in 2 kept ranges" for a series with gaps (no segment
    /// straddles one): what the front ends print of the segments used.
    pub fn averages_text(&self) -> String {
        if self.ranges > 1 {
            format!("{} averages in {} kept ranges", self.averages, self.ranges)
        } else {
            format!("{} averages", self.averages)
        }
    }

    /// The PSD averaged over log-spaced frequency bins (`per_decade` a decade; 0 Hz dropped), for
    /// plotting many decades: each bin's mean, with the band of the summed degrees of freedom.
    pub fn log_averaged(&self, per_decade: usize) -> Psd {
        let per = per_decade.max(1) as f64;
        let mut out = Psd {
            freq_hz: vec![],
            psd: vec![],
            lo: vec![],
            hi: vec![],
            unit: self.unit.clone(),
            segment: self.segment,
            overlap: self.overlap,
            averages: self.averages,
            edf: self.edf,
            window: self.window,
            detrend: self.detrend,
            rate_hz: self.rate_hz,
            ranges: self.ranges,
        };
        let mut i = 1;
        while i < self.freq_hz.len() {
            let b = (self.freq_hz[i].log10() * per).floor();
            let mut j = i;
            while j < self.freq_hz.len() && (self.freq_hz[j].log10() * per).floor() == b {
                j += 1;
            }
            let m = (j - i) as f64;
            let f = self.freq_hz[i..j].iter().map(|v| v.ln()).sum::<f64>() / m;
            let p = self.psd[i..j].iter().sum::<f64>() / m;
            out.freq_hz.push(f.exp());
            out.psd.push(p);
            match self.edf {
                Some(nu) => {
                    let (lo, hi) = band_factors(nu * m);
                    out.lo.push(p * lo);
                    out.hi.push(p * hi);
                }
                // already averaged: the bins' own bands, averaged
                None => {
                    out.lo.push(self.lo[i..j].iter().sum::<f64>() / m);
                    out.hi.push(self.hi[i..j].iter().sum::<f64>() / m);
                }
            }
            i = j;
        }
        out.edf = None;
        out
    }
}

/// The one-sided rate PSD of one noise term of value `v` (native units) at frequency `f` (Hz),
/// for a series sampled every `tau0` s. From the two-sided forms of IEEE Std 952-1997 annex C
/// (table C.1), doubled: N: N²; B: B²/(2πf) (below the flicker corner); K: K²/(2πf)²;
/// R: R²/(2πf)³. Q in the exact form for a sampled series — white angle noise of standard
/// deviation Q differenced over τ₀: 8Q² sin²(πfτ₀)/τ₀, whose low-frequency limit is annex C's
/// (2πf)² τ₀ Q² doubled; annex C's form overshoots by (πfτ₀/sin πfτ₀)², 2.5× at Nyquist.
pub fn term_psd(term: crate::core::units::Term, v: f64, f: f64, tau0: f64) -> f64 {
    use crate::core::units::Term;
    let w = 2.0 * std::f64::consts::PI * f;
    2.0 * match term {
        Term::Q => 4.0 * v * v * (std::f64::consts::PI * f * tau0).sin().powi(2) / tau0,
        Term::N => v * v,
        Term::B => v * v / w,
        Term::K => v * v / (w * w),
        Term::R => v * v / (w * w * w),
    }
}

/// The one-sided PSD of an ARMA model sampled at `fs` Hz, at frequency `f` (0 < f < fs/2), in the
/// series' units²/Hz: S(f) = (2σ²/fs) |θ(e^{−iω})|² / |φ(e^{−iω})|², ω = 2πf/fs, φ(z) = 1 − Σ φ_k z^k,
/// θ(z) = 1 + Σ θ_j z^j — the spectral density of a linear process (Brockwell & Davis, *Time
/// series: theory and methods*, §4.4), one-sided in Hz. Its integral over 0…fs/2 is γ₀.
pub fn arma_psd(m: &crate::core::timeseries::arma::ArmaModel, f: f64, fs: f64) -> f64 {
    let w = 2.0 * std::f64::consts::PI * f / fs;
    let poly = |c: &[f64], sign: f64| {
        let (mut re, mut im) = (1.0, 0.0);
        for (k, v) in c.iter().enumerate() {
            let a = w * (k + 1) as f64;
            re += sign * v * a.cos();
            im -= sign * v * a.sin();
        }
        re * re + im * im
    };
    2.0 * m.sigma2 / fs * poly(&m.ma, 1.0) / poly(&m.ar, -1.0)
}

/// The five-term model's one-sided rate PSD at each frequency: the sum of [`term_psd`] over the
/// fit's terms with a positive value, for a series sampled every `tau0` s (zero where none is).
pub fn five_term_psd(fit: &crate::core::noise::fit::TermSet, f: &[f64], tau0: f64) -> Vec<f64> {
    f.iter()
        .map(|&fr| {
            fit.into_iter()
                .filter_map(|e| {
                    e.value
                        .filter(|v| *v > 0.0)
                        .map(|v| term_psd(e.term, v, fr, tau0))
                })
                .sum()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn white_noise_has_its_one_sided_level_and_the_band_covers_it() {
        // white rate noise of Allan coefficient N: σ² = N²·fs per sample, one-sided PSD 2·N²
        let (fs, nc) = (100.0f64, 0.01);
        let mut rng = crate::core::simulate::Rng::new(3);
        let x: Vec<f64> = (0..200_000)
            .map(|_| nc * fs.sqrt() * rng.normal())
            .collect();
        let p = welch(&x, fs, Unit::DegPerS, &WelchOptions::default()).unwrap();
        let level = 2.0 * nc * nc;
        let inner = 1..p.psd.len() - 1;
        let covered = inner
            .clone()
            .filter(|&i| p.lo[i] <= level && level <= p.hi[i])
            .count();
        let share = covered as f64 / inner.len() as f64;
        assert!((0.6..0.77).contains(&share), "68 % band covers {share}");
        let mean = p.psd[inner.clone()].iter().sum::<f64>() / inner.len() as f64;
        assert!((mean / level - 1.0).abs() < 0.01, "{mean} vs {level}");
        // Welch's EDF for 50 % Hann: about 1.89 K (Percival & Walden table 292)
        let ratio = p.edf.expect("a Welch PSD has its EDF") / p.averages as f64;
        assert!((1.85..1.92).contains(&ratio), "{ratio}");
    }

    #[test]
    fn the_arma_spectrum_integrates_to_the_variance() {
        use crate::core::timeseries::arma::{ArmaModel, autocovariances};
        let fs = 10.0;
        for m in [
            ArmaModel {
                ar: vec![],
                ma: vec![],
                sigma2: 2.0,
            },
            ArmaModel {
                ar: vec![1.2, -0.3],
                ma: vec![-0.5],
                sigma2: 0.01,
            },
            ArmaModel {
                ar: vec![0.0424, 0.0664],
                ma: vec![0.2441],
                sigma2: 0.0029,
            },
        ] {
            // midpoint rule on 0…fs/2, against the exact γ₀
            let k = 200_000;
            let df = fs / 2.0 / k as f64;
            let integral: f64 = (0..k)
                .map(|i| arma_psd(&m, (i as f64 + 0.5) * df, fs) * df)
                .sum();
            let g0 = autocovariances(&m, 0).unwrap()[0];
            assert!((integral / g0 - 1.0).abs() < 1e-6, "{integral} vs {g0}");
        }
        // white noise: 2σ²/fs everywhere
        let w = ArmaModel {
            ar: vec![],
            ma: vec![],
            sigma2: 2.0,
        };
        assert!((arma_psd(&w, 1.234, fs) - 0.4).abs() < 1e-15);
    }

    #[test]
    fn windows_and_the_default_segment() {
        let h = Window::Hann.coefficients(4);
        assert!((h[0]).abs() < 1e-15 && (h[2] - 1.0).abs() < 1e-15);
        assert_eq!(default_segment(10), 10);
        assert_eq!(default_segment(72_000), 8192); // 16 half-overlapped segments
        assert_eq!(default_segment(10_000_000), 1 << 16);
        assert!(
            welch(
                &[1.0, 2.0, f64::NAN, 0.0, 1.0],
                1.0,
                Unit::DegPerS,
                &Default::default()
            )
            .is_err()
        );
    }
}
