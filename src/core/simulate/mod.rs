//! A gyro noise simulator with known truth, for tests, sample data, benchmarks and teaching.
//!
//! The rate output is the sum of independent components, each with a known Allan variance
//! (native units: rate unit `U`, time in s; see [`crate::core::units`]):
//!
//! * **Q** quantization: the first difference of white angle noise of standard deviation Q,
//!   divided by τ₀ — σ²(τ) = 3Q²/τ².
//! * **N** angle random walk: white rate noise of standard deviation N·√fs — σ²(τ) = N²/τ.
//! * **B** bias instability: a sum of first-order Gauss–Markov processes with correlation times
//!   spaced three per decade from τ₀/3 to the duration, equal variances, scaled so that their
//!   exact Allan variance averages (2 ln 2/π) B² over τ = 10 τ₀ … duration/10 (in log τ). The curve
//!   is flat within ±4 % from 10 τ₀ to duration/10 (−6 % at duration/5); beyond the bank it falls off, as real flicker
//!   floors do.
//! * **K** rate random walk: a random walk with increments of standard deviation K·√τ₀ —
//!   σ²(τ) = K²τ/3.
//! * **R** rate ramp: R·t — σ²(τ) = R²τ²/2.
//! * a constant bias, an optional ARMA(p, q) component x_t = Σ φ_i x_{t−i} + ε_t + Σ θ_j ε_{t−j}
//!   (a burn-in of 1000 samples is discarded), and optional outliers (a fraction of samples
//!   displaced by ±(10…30) × the sample standard deviation of the rest; their indices are
//!   recorded in the truth).
//!
//! The generator is xoshiro256** seeded through splitmix64, with Box–Muller normals: the same
//! seed gives the same series on every machine, and a log written by `gyrolab simulate` is made
//! again from the seed its truth file records. [`simulate_with`] offers the ziggurat
//! ([`Normals::Ziggurat`]): normals of exactly the same distribution, 5× cheaper, in another
//! stream. The Monte-Carlo envelope uses it, where only the distribution matters and the B
//! bank's ~20 normals per sample dominated the time.

pub mod envelope;
pub mod exercise;
pub mod truth;

use crate::core::units::{BIAS_INSTABILITY_FACTOR, Term, Terms, Unit};
use serde::{Deserialize, Serialize};

/// xoshiro256** (Blackman & Vigna), seeded by splitmix64.
#[derive(Debug, Clone)]
pub struct Rng {
    s: [u64; 4],
    spare: Option<f64>,
    normals: Normals,
}

/// How [`Rng::normal`] turns uniform bits into standard normals. Both are exact; they give
/// different streams from the same seed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Normals {
    /// Box–Muller: two normals from two uniforms, a logarithm, a square root, a sine and a
    /// cosine. Every file `gyrolab simulate` writes is made with it.
    #[default]
    BoxMuller,
    /// The ziggurat of Marsaglia & Tsang (2000), 256 layers, with the layer index and the value
    /// taken from separate bits of one 64-bit word (Doornik 2005): one multiply and one compare
    /// for 98.8 % of the normals.
    Ziggurat,
}

/// The 256-layer ziggurat of the standard normal's unnormalised density f(x) = exp(−x²/2)
/// (Marsaglia & Tsang 2000, J. Statistical Software 5(8)): the base strip's right edge R and
/// the common area V of the 256 strips (the base includes the tail beyond R).
const ZIG_R: f64 = 3.654_152_885_361_009;
const ZIG_V: f64 = 4.928_673_233_99e-3;

struct Ziggurat {
    /// x[0] = V/f(R) (the base strip's width as a rectangle), x[1] = R, …, x[256] = 0
    x: [f64; 257],
    /// f[i] = f(x[i])
    f: [f64; 257],
}

fn ziggurat_tables() -> &'static Ziggurat {
    static TABLES: std::sync::OnceLock<Ziggurat> = std::sync::OnceLock::new();
    TABLES.get_or_init(|| {
        let pdf = |x: f64| (-0.5 * x * x).exp();
        let mut x = [0.0; 257];
        x[0] = ZIG_V / pdf(ZIG_R);
        x[1] = ZIG_R;
        // each strip's area x[i]·(f(x[i+1]) − f(x[i])) = V
        for i in 1..255 {
            let fx = ZIG_V / x[i] + pdf(x[i]);
            x[i + 1] = (-2.0 * fx.min(1.0).ln()).sqrt();
        }
        x[256] = 0.0;
        let mut f = [0.0; 257];
        for i in 0..257 {
            f[i] = pdf(x[i]);
        }
        Ziggurat { x, f }
    })
}

impl Rng {
    pub fn new(seed: u64) -> Self {
        let mut z = seed;
        let mut next = || {
            z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut x = z;
            x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            x ^ (x >> 31)
        };
        Rng {
            s: [next(), next(), next(), next()],
            spare: None,
            normals: Normals::BoxMuller,
        }
    }

    /// A generator whose [`Rng::normal`] uses `normals`.
    pub fn with_normals(seed: u64, normals: Normals) -> Self {
        Rng {
            normals,
            ..Rng::new(seed)
        }
    }

    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        let r = self.s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = self.s[1] << 17;
        self.s[2] ^= self.s[0];
        self.s[3] ^= self.s[1];
        self.s[1] ^= self.s[2];
        self.s[0] ^= self.s[3];
        self.s[2] ^= t;
        self.s[3] = self.s[3].rotate_left(45);
        r
    }

    /// Uniform in [0, 1).
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in (0, 1).
    fn open_uniform(&mut self) -> f64 {
        ((self.next_u64() >> 12) as f64 + 0.5) * (1.0 / (1u64 << 52) as f64)
    }

    /// Standard normal, by the generator's [`Normals`].
    #[inline]
    pub fn normal(&mut self) -> f64 {
        match self.normals {
            Normals::BoxMuller => self.box_muller(),
            Normals::Ziggurat => self.ziggurat(),
        }
    }

    #[inline]
    fn ziggurat(&mut self) -> f64 {
        let z = ziggurat_tables();
        loop {
            let bits = self.next_u64();
            let i = (bits & 0xff) as usize;
            // the upper 52 bits: u uniform in (−1, 1)
            let u = ((bits >> 12) as f64 + 0.5) * (2.0 / (1u64 << 52) as f64) - 1.0;
            let x = u * z.x[i];
            if x.abs() < z.x[i + 1] {
                return x;
            }
            if i == 0 {
                // the tail beyond R (Marsaglia 1964): R − ln(u₁)/R, accepted when
                // −2 ln u₂ ≥ (ln(u₁)/R)²
                loop {
                    let a = self.open_uniform().ln() / ZIG_R;
                    let b = self.open_uniform().ln();
                    if -2.0 * b >= a * a {
                        return if u < 0.0 { a - ZIG_R } else { ZIG_R - a };
                    }
                }
            }
            // the wedge between f(x[i]) and f(x[i+1])
            if z.f[i + 1] + (z.f[i] - z.f[i + 1]) * self.uniform() < (-0.5 * x * x).exp() {
                return x;
            }
        }
    }

    fn box_muller(&mut self) -> f64 {
        if let Some(s) = self.spare.take() {
            return s;
        }
        let u1 = 1.0 - self.uniform(); // (0, 1]
        let u2 = self.uniform();
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (2.0 * std::f64::consts::PI * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }
}

/// An ARMA component: x_t = Σ φ_i x_{t−i} + ε_t + Σ θ_j ε_{t−j}, Var ε = sigma2.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default, schemars::JsonSchema)]
pub struct ArmaSpec {
    pub ar: Vec<f64>,
    pub ma: Vec<f64>,
    pub sigma2: f64,
}

impl std::str::FromStr for ArmaSpec {
    type Err = String;
    /// Parses `"ar=a1,a2;ma=b1;sigma2=s"` (any part may be left out).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let mut spec = ArmaSpec {
            sigma2: 1.0,
            ..Default::default()
        };
        for part in s.split(';').map(str::trim).filter(|p| !p.is_empty()) {
            let (k, v) = part
                .split_once('=')
                .ok_or_else(|| format!("'{part}': expected key=value"))?;
            let nums = || -> Result<Vec<f64>, String> {
                v.split(',')
                    .map(|x| {
                        x.trim()
                            .parse::<f64>()
                            .map_err(|_| format!("'{x}' in '{part}' is not a number"))
                    })
                    .collect()
            };
            match k.trim() {
                "ar" => spec.ar = nums()?,
                "ma" => spec.ma = nums()?,
                "sigma2" => {
                    spec.sigma2 = v
                        .trim()
                        .parse()
                        .map_err(|_| format!("sigma2 '{v}' is not a number"))?
                }
                o => return Err(format!("unknown ARMA key '{o}': expected ar, ma or sigma2")),
            }
        }
        if !(spec.sigma2.is_finite() && spec.sigma2 >= 0.0) {
            return Err("sigma2 must be a non-negative number".into());
        }
        Ok(spec)
    }
}

/// A motion profile: the true angular rate the gyro is turned at (native rate units).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum Motion {
    /// amp · sin(2π hz t)
    Sine { amp: f64, hz: f64 },
    /// a turntable-like cycle of (duration s, rate) steps, repeated
    Steps(Vec<(f64, f64)>),
}

impl std::str::FromStr for Motion {
    type Err = String;
    /// `sine:AMP,HZ` or `steps:DUR=RATE,DUR=RATE,…` (durations in s, rates in native units).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let num = |x: &str| {
            x.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("'{x}' in motion '{s}' is not a number"))
        };
        if let Some(rest) = s.strip_prefix("sine:") {
            let (a, f) = rest
                .split_once(',')
                .ok_or_else(|| format!("motion '{s}': expected sine:AMP,HZ"))?;
            let (amp, hz) = (num(a)?, num(f)?);
            if hz <= 0.0 {
                return Err(format!("motion '{s}': frequency must be positive"));
            }
            Ok(Motion::Sine { amp, hz })
        } else if let Some(rest) = s.strip_prefix("steps:") {
            let steps = rest
                .split(',')
                .map(|p| {
                    let (d, r) = p
                        .split_once('=')
                        .ok_or_else(|| format!("motion '{s}': expected steps:DUR=RATE,…"))?;
                    let d = num(d)?;
                    if d <= 0.0 {
                        return Err(format!("motion '{s}': step durations must be positive"));
                    }
                    Ok((d, num(r)?))
                })
                .collect::<Result<Vec<_>, String>>()?;
            Ok(Motion::Steps(steps))
        } else {
            Err(format!(
                "unknown motion '{s}': expected sine:AMP,HZ or steps:DUR=RATE,…"
            ))
        }
    }
}

impl Motion {
    /// The true rate at time t (s).
    pub fn rate_at(&self, t: f64) -> f64 {
        match self {
            Motion::Sine { amp, hz } => amp * (2.0 * std::f64::consts::PI * hz * t).sin(),
            Motion::Steps(steps) => {
                let period: f64 = steps.iter().map(|s| s.0).sum();
                let mut u = t.rem_euclid(period);
                for (d, r) in steps {
                    if u < *d {
                        return *r;
                    }
                    u -= d;
                }
                steps.last().map(|s| s.1).unwrap_or(0.0)
            }
        }
    }
}

/// Bias + motion at each sample: what the generator starts from (the ramp is added with the
/// noise terms).
fn base_signal(spec: &SimSpec, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| {
            spec.bias
                + spec
                    .motion
                    .as_ref()
                    .map(|m| m.rate_at(i as f64 / spec.rate_hz))
                    .unwrap_or(0.0)
        })
        .collect()
}

/// The deterministic part of a simulated sensor's output at each sample (native units): the
/// motion (the true rate) plus the constant bias and the rate ramp R·t. A filter's output is
/// compared with this after the same preprocessing as the data; the random terms (Q, N, B, K,
/// ARMA) and the outliers are the error to be filtered.
pub fn true_signal(spec: &SimSpec, n: usize) -> Vec<f64> {
    let mut y = base_signal(spec, n);
    add_ramp(spec, &mut y);
    y
}

/// Adds the rate ramp R·t.
fn add_ramp(spec: &SimSpec, y: &mut [f64]) {
    if spec.terms[Term::R] > 0.0 {
        let tau0 = 1.0 / spec.rate_hz;
        for (i, v) in y.iter_mut().enumerate() {
            *v += spec.terms[Term::R] * i as f64 * tau0;
        }
    }
}

/// FILE → FILE.truth.json, where `gyrolab simulate` writes the truth of FILE.
pub fn truth_path(p: &std::path::Path) -> std::path::PathBuf {
    let mut s = p.as_os_str().to_owned();
    s.push(".truth.json");
    std::path::PathBuf::from(s)
}

/// A simulation that cannot be made: which setting is wrong.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SimError {
    #[error("rate must be positive, got {0}")]
    Rate(f64),
    #[error("duration must be positive, got {0}")]
    Duration(f64),
    #[error("rate × duration gives fewer than 2 samples")]
    TooFewSamples,
    #[error("{0} samples is more than the simulator makes at once")]
    TooManySamples(usize),
    #[error("--{} must be a non-negative number, got {value}", .term.name().to_lowercase())]
    Term { term: Term, value: f64 },
    #[error("bias must be finite")]
    Bias(f64),
    #[error("outlier fraction must be in [0, 0.5), got {0}")]
    Outliers(f64),
    #[error("the ARMA component diverges: its AR part is not stationary")]
    ArmaDiverges,
}

/// What to simulate. Term values are in native units of `units` (see [`crate::core::units`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SimSpec {
    pub rate_hz: f64,
    pub duration_s: f64,
    pub units: Unit,
    /// the five terms' values (0: absent), written as the fields q, n, b, k, r
    #[serde(flatten)]
    pub terms: Terms<f64>,
    pub bias: f64,
    pub arma: Option<ArmaSpec>,
    pub outliers: f64,
    pub seed: u64,
    /// a motion profile added to the output (the true rate); None for a static log
    #[serde(default)]
    pub motion: Option<Motion>,
}

/// The bundled sample (`sample-data/static_100hz_2h.csv.gz`, written by `gyrolab simulate` with
/// this spec; its truth file records the same): a static gyro, 2 h at 100 Hz, all five terms and
/// a 0.1 deg/s bias. `gyrolab allan --sample` and the window's "Open sample" make it from this,
/// so an installed binary needs no file beside it.
pub fn sample_spec() -> SimSpec {
    SimSpec {
        rate_hz: 100.0,
        duration_s: 7200.0,
        units: Unit::DegPerS,
        terms: Terms::default()
            .with(Term::Q, 0.0005)
            .with(Term::N, 0.005)
            .with(Term::B, 0.002)
            .with(Term::K, 0.00003)
            .with(Term::R, 3e-6),
        bias: 0.1,
        arma: None,
        outliers: 0.0,
        seed: 1,
        motion: None,
    }
}

/// The name the in-memory sample goes by (its `input.path`).
pub const SAMPLE_NAME: &str = "static_100hz_2h (bundled sample, made in memory)";

impl Default for SimSpec {
    fn default() -> Self {
        SimSpec {
            rate_hz: 100.0,
            duration_s: 3600.0,
            units: Unit::DegPerS,
            terms: Terms::default(),
            bias: 0.0,
            arma: None,
            outliers: 0.0,
            seed: 0,
            motion: None,
        }
    }
}

impl SimSpec {
    pub fn samples(&self) -> usize {
        (self.rate_hz * self.duration_s).round() as usize
    }

    /// Checks the spec; the message says which value is wrong.
    pub fn validate(&self) -> Result<(), SimError> {
        if !(self.rate_hz.is_finite() && self.rate_hz > 0.0) {
            return Err(SimError::Rate(self.rate_hz));
        }
        if !(self.duration_s.is_finite() && self.duration_s > 0.0) {
            return Err(SimError::Duration(self.duration_s));
        }
        let n = self.samples();
        if n < 2 {
            return Err(SimError::TooFewSamples);
        }
        if n > 2_000_000_000 {
            return Err(SimError::TooManySamples(n));
        }
        if let Some((term, &value)) = self
            .terms
            .iter()
            .find(|(_, v)| !(v.is_finite() && **v >= 0.0))
        {
            return Err(SimError::Term { term, value });
        }
        if !self.bias.is_finite() {
            return Err(SimError::Bias(self.bias));
        }
        if !(0.0..0.5).contains(&self.outliers) {
            return Err(SimError::Outliers(self.outliers));
        }
        Ok(())
    }
}

/// The correlation times (s) and the common variance (U²) of the Gauss–Markov sum for B.
pub fn bias_instability_bank(spec: &SimSpec) -> (Vec<f64>, f64) {
    let tau0 = 1.0 / spec.rate_hz;
    let t_min = tau0 / 3.0;
    let t_max = spec.duration_s.max(t_min * 1000.0);
    let per_decade = 3.0;
    let count = ((t_max / t_min).log10() * per_decade).round().max(1.0) as usize + 1;
    let times: Vec<f64> = (0..count)
        .map(|i| t_min * 10f64.powf(i as f64 / per_decade))
        .collect();
    // Average the unit-variance bank's AVAR over log τ in the central region and scale.
    let (a, b) = (times[0] * 30.0, times[times.len() - 1] / 10.0);
    let (lo, hi) = if a < b { (a, b) } else { (t_min, t_max) };
    let pts = 200;
    let mut mean = 0.0;
    for i in 0..pts {
        let tau = lo * (hi / lo).powf((i as f64 + 0.5) / pts as f64);
        mean += times
            .iter()
            .map(|&t| gauss_markov_avar(1.0, t, tau))
            .sum::<f64>();
    }
    mean /= pts as f64;
    let target = (BIAS_INSTABILITY_FACTOR * spec.terms[Term::B]).powi(2);
    (times, if mean > 0.0 { target / mean } else { 0.0 })
}

pub use crate::core::noise::theory::gauss_markov_avar;

/// The exact Allan variance (U²) of the simulated noise terms at τ (outliers and ARMA excluded).
pub fn theoretical_avar(spec: &SimSpec, tau: f64) -> f64 {
    let mut v = 0.0;
    for t in [Term::Q, Term::N, Term::K, Term::R] {
        v += t.adev_line(spec.terms[t], tau).powi(2);
    }
    if spec.terms[Term::B] > 0.0 {
        let (times, var) = bias_instability_bank(spec);
        v += times
            .iter()
            .map(|&t| gauss_markov_avar(var, t, tau))
            .sum::<f64>();
    }
    v
}

/// Simulated rate series and what went into it.
#[derive(Debug, Clone)]
pub struct Simulated {
    pub samples: Vec<f64>,
    pub outlier_indices: Vec<usize>,
}

/// Generates the series.
pub fn simulate(spec: &SimSpec) -> Result<Simulated, SimError> {
    simulate_with(spec, Normals::BoxMuller)
}

/// Generates the series with the given normals: the same distribution as [`simulate`], and for
/// [`Normals::BoxMuller`] the same series.
pub fn simulate_with(spec: &SimSpec, normals: Normals) -> Result<Simulated, SimError> {
    spec.validate()?;
    let n = spec.samples();
    let tau0 = 1.0 / spec.rate_hz;
    let mut rng = Rng::with_normals(spec.seed, normals);
    let mut y = base_signal(spec, n);
    // Q: difference of white angle noise
    if spec.terms[Term::Q] > 0.0 {
        let mut prev = spec.terms[Term::Q] * rng.normal();
        for v in y.iter_mut() {
            let cur = spec.terms[Term::Q] * rng.normal();
            *v += (cur - prev) / tau0;
            prev = cur;
        }
    }
    if spec.terms[Term::N] > 0.0 {
        let s = spec.terms[Term::N] * spec.rate_hz.sqrt();
        for v in y.iter_mut() {
            *v += s * rng.normal();
        }
    }
    if spec.terms[Term::B] > 0.0 {
        let (times, var) = bias_instability_bank(spec);
        for t in times {
            let a = (-tau0 / t).exp();
            let s = (var * (1.0 - a * a)).sqrt();
            let mut g = var.sqrt() * rng.normal();
            for v in y.iter_mut() {
                g = a * g + s * rng.normal();
                *v += g;
            }
        }
    }
    if spec.terms[Term::K] > 0.0 {
        let s = spec.terms[Term::K] * tau0.sqrt();
        let mut w = 0.0;
        for v in y.iter_mut() {
            w += s * rng.normal();
            *v += w;
        }
    }
    add_ramp(spec, &mut y);
    if let Some(arma) = &spec.arma {
        let burn = 1000;
        let sd = arma.sigma2.sqrt();
        let (p, q) = (arma.ar.len(), arma.ma.len());
        let mut xs = vec![0.0; p];
        let mut es = vec![0.0; q];
        for i in 0..n + burn {
            let e = sd * rng.normal();
            let mut x = e;
            for (j, phi) in arma.ar.iter().enumerate() {
                x += phi * xs[j];
            }
            for (j, th) in arma.ma.iter().enumerate() {
                x += th * es[j];
            }
            if p > 0 {
                xs.rotate_right(1);
                xs[0] = x;
            }
            if q > 0 {
                es.rotate_right(1);
                es[0] = e;
            }
            if !x.is_finite() || x.abs() > 1e150 {
                return Err(SimError::ArmaDiverges);
            }
            if i >= burn {
                y[i - burn] += x;
            }
        }
    }
    let mut outlier_indices = Vec::new();
    if spec.outliers > 0.0 {
        let mu = crate::core::allan::mean(&y);
        let sd = (y.iter().map(|v| (v - mu).powi(2)).sum::<f64>() / n as f64).sqrt();
        let sd = if sd > 0.0 { sd } else { 1.0 };
        for (i, v) in y.iter_mut().enumerate() {
            if rng.uniform() < spec.outliers {
                let sign = if rng.uniform() < 0.5 { -1.0 } else { 1.0 };
                *v += sign * (10.0 + 20.0 * rng.uniform()) * sd;
                outlier_indices.push(i);
            }
        }
    }
    Ok(Simulated {
        samples: y,
        outlier_indices,
    })
}

impl crate::core::noise::theory::TheorySpec {
    /// The theory of a simulation's five terms, rate and length (its other parts — bias, ARMA,
    /// outliers, motion — have none).
    pub fn of_sim(s: &SimSpec) -> Self {
        crate::core::noise::theory::TheorySpec {
            terms: s.terms,
            rate_hz: s.rate_hz,
            duration_s: s.duration_s,
            ..Default::default()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deterministic_and_seeded() {
        let spec = SimSpec {
            terms: Terms::default().with(Term::N, 0.01),
            duration_s: 10.0,
            ..Default::default()
        };
        let a = simulate(&spec).unwrap().samples;
        let b = simulate(&spec).unwrap().samples;
        assert_eq!(a, b);
        let c = simulate(&SimSpec { seed: 1, ..spec }).unwrap().samples;
        assert_ne!(a, c);
    }

    #[test]
    fn white_noise_has_the_variance_asked_for() {
        let spec = SimSpec {
            terms: Terms::default().with(Term::N, 0.02),
            rate_hz: 200.0,
            duration_s: 1000.0,
            ..Default::default()
        };
        let y = simulate(&spec).unwrap().samples;
        let var = y.iter().map(|v| v * v).sum::<f64>() / y.len() as f64;
        let want = 0.02f64.powi(2) * 200.0;
        // 2·10⁵ samples: relative sd of the variance √(2/n) = 0.3 %
        assert!((var / want - 1.0).abs() < 0.015, "{var} vs {want}");
    }

    #[test]
    fn gauss_markov_bank_is_flat() {
        let spec = SimSpec {
            terms: Terms::default().with(Term::B, 1.0),
            ..Default::default()
        };
        let (times, _) = bias_instability_bank(&spec);
        let level = BIAS_INSTABILITY_FACTOR.powi(2);
        let lo = times[0] * 30.0;
        let hi = times[times.len() - 1] / 10.0;
        for i in 0..=20 {
            let tau = lo * (hi / lo).powf(i as f64 / 20.0);
            let v = theoretical_avar(&spec, tau);
            assert!((v / level - 1.0).abs() < 0.04, "τ={tau}: {}", v / level);
        }
    }

    #[test]
    fn the_ziggurat_strips_have_equal_areas() {
        let z = ziggurat_tables();
        // the base strip: the rectangle under f(R) up to R and the tail beyond it,
        // ∫_R^∞ exp(−x²/2) dx = √(π/2)·erfc(R/√2)
        let tail = (std::f64::consts::PI / 2.0).sqrt()
            * statrs::function::erf::erfc(ZIG_R / std::f64::consts::SQRT_2);
        let base = ZIG_R * z.f[1] + tail;
        assert!((base / ZIG_V - 1.0).abs() < 1e-9, "base {base}");
        for i in 1..256 {
            let area = z.x[i] * (z.f[i + 1] - z.f[i]);
            assert!((area / ZIG_V - 1.0).abs() < 1e-6, "strip {i}: {area}");
        }
        assert!(z.x[255] > 0.0 && z.x[255] < z.x[254]);
    }

    #[test]
    fn the_ziggurat_draws_standard_normals() {
        use statrs::distribution::{ContinuousCDF, Normal};
        let phi = Normal::standard();
        let n = 1_000_000;
        let mut rng = Rng::with_normals(11, Normals::Ziggurat);
        let mut v: Vec<f64> = (0..n).map(|_| rng.normal()).collect();
        let mean = v.iter().sum::<f64>() / n as f64;
        let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        let kurt = v.iter().map(|x| (x - mean).powi(4)).sum::<f64>() / n as f64 / (var * var);
        // standard errors at 10⁶: mean 0.001, variance 0.0014, kurtosis 0.005
        assert!(mean.abs() < 0.005, "mean {mean}");
        assert!((var - 1.0).abs() < 0.007, "variance {var}");
        assert!((kurt - 3.0).abs() < 0.03, "kurtosis {kurt}");
        // the tail the ziggurat draws apart: P(|x| > R) = 2(1 − Φ(R)) ≈ 2.6e−4, and beyond 4.5
        for edge in [ZIG_R, 4.5] {
            let want = 2.0 * (1.0 - phi.cdf(edge)) * n as f64;
            let got = v.iter().filter(|x| x.abs() > edge).count() as f64;
            assert!(
                (got - want).abs() < 4.0 * want.sqrt() + 2.0,
                "beyond {edge}: {got} vs {want}"
            );
        }
        // Kolmogorov–Smirnov against Φ: the 1 % critical value is 1.63/√n
        v.sort_by(f64::total_cmp);
        let d = v
            .iter()
            .enumerate()
            .map(|(i, &x)| {
                let c = phi.cdf(x);
                (c - i as f64 / n as f64)
                    .abs()
                    .max(((i + 1) as f64 / n as f64 - c).abs())
            })
            .fold(0.0, f64::max);
        assert!(d < 1.63 / (n as f64).sqrt(), "KS distance {d}");
    }

    #[test]
    fn the_ziggurat_simulates_the_same_noise() {
        let spec = SimSpec {
            terms: Terms::default().with(Term::N, 0.02).with(Term::B, 0.01),
            rate_hz: 100.0,
            duration_s: 2000.0,
            ..Default::default()
        };
        let a = simulate(&spec).unwrap().samples;
        let b = simulate_with(&spec, Normals::Ziggurat).unwrap().samples;
        assert_eq!(a, simulate_with(&spec, Normals::BoxMuller).unwrap().samples);
        assert_ne!(a, b);
        let var = |y: &[f64]| y.iter().map(|v| v * v).sum::<f64>() / y.len() as f64;
        // the variance is dominated by N: 2·10⁵ samples, ±0.3 % each
        assert!(
            (var(&b) / var(&a) - 1.0).abs() < 0.02,
            "{} vs {}",
            var(&b),
            var(&a)
        );
    }

    #[test]
    fn arma_spec_parses() {
        let s: ArmaSpec = "ar=0.0424,0.0664;ma=0.2441;sigma2=0.0029".parse().unwrap();
        assert_eq!(s.ar, vec![0.0424, 0.0664]);
        assert_eq!(s.ma, vec![0.2441]);
        assert_eq!(s.sigma2, 0.0029);
        assert!("ar=x".parse::<ArmaSpec>().is_err());
    }
}
