//! The theoretical Allan variance of the noise terms a teacher sets:
//! closed forms, cheap enough to redraw every frame while a slider is dragged.
//!
//! With τ = mτ₀ and each term's value in native units (the rate's unit U: Q in U·s, N in
//! U·√s, B in U, K in U/√s, R in U/s), σ²(τ) of each component:
//! * **Q**, quantization (white angle noise of σ = Q): 3Q²/τ²; **N**, white rate: N²/τ;
//!   **K**, rate random walk: K²τ/3; **R**, rate ramp: R²τ²/2 — IEEE Std 952-1997, annex C,
//!   table C.1 (exact for a sampled log too: they are what `core::simulate` checks against).
//! * **B**, flicker rate noise of two-sided PSD B²/(2πf) below a cut-off f₀ (IEEE 952 C.4,
//!   eq. C.14, the exact expression, not its plateau alone):
//!   σ²(τ) = (2B²/π)·[ln 2 − sin³x (sin x + 4x cos x)/(2x²) + Ci(2x) − Ci(4x)], x = πf₀τ,
//!   which is (2B²/π)∫₀ˣ sin⁴u/u³ du; it rises to the plateau (2 ln 2/π)B² = (0.6643 B)² for
//!   τ ≫ 1/f₀. A sampled log is band-limited at the Nyquist frequency, so f₀ = fs/2 here: the
//!   deviation lies 8 % below the plateau at τ = τ₀, 1.2 % at 2τ₀ and under 0.1 % from 8τ₀ on.
//!   How flicker noise behaves near Nyquist is the model's choice, not a law: Kasdin's discrete
//!   1/f generator (PSD B²τ₀/(2 sin πfτ₀)) has a deviation 20 % *above* the plateau at τ₀, 7 % at
//!   2τ₀, 0.8 % at 8τ₀ (`tests/theory.rs` computes both); from about 10τ₀ on all agree.
//! * **Gauss–Markov** (first-order, standard deviation σ, correlation time T):
//!   σ²(τ) = (2σ²T/τ)[1 − (T/2τ)(3 − 4e^{−τ/T} + e^{−2τ/T})] (IEEE 952 C.6, eq. C.19 with
//!   q_c² = 2σ²/T), white-like (N² = 2σ²T) for τ ≫ T, random-walk-like (K² = 2σ²/T) for τ ≪ T.
//! * **Sinusoid** of amplitude A and frequency f: A²·sin⁴(πfτ)/(m·sin(πfτ₀))², the exact Allan
//!   variance of the sampled sine averaged over its phase (the mean of m samples scales it by
//!   sin(πfτ)/(m sin(πfτ₀)), the difference of adjacent means by 2 sin(πfτ)); for τ₀ → 0 it is
//!   IEEE 952 C.7's A²sin⁴(πfτ)/(πfτ)², the "camel hump" peaking near τ = 0.37/f.
//!
//! The components are independent, so their variances add. Each is also named over the τ range
//! where it dominates ([`TheoryCurve::regions`]).

use crate::core::units::{Term, Terms};

/// Points a decade of τ on which a theory is drawn and printed.
pub const THEORY_PER_DECADE: usize = 20;

/// A first-order Gauss–Markov rate term.
#[derive(
    Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
pub struct GaussMarkov {
    /// standard deviation of the process (U)
    pub sigma: f64,
    /// correlation time (s)
    pub tau_c_s: f64,
}

/// A sinusoidal rate disturbance (a vibration, a thermal cycle).
#[derive(
    Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
pub struct Sine {
    /// amplitude (U)
    pub amplitude: f64,
    /// frequency (Hz)
    pub freq_hz: f64,
}

/// What the theory is of: the five terms (0: absent), the optional extras, and the log's
/// sample rate and length (which fix τ₀, the flicker cut-off and the τ range).
#[derive(
    Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
pub struct TheorySpec {
    /// the five terms' values (0: absent), written as the fields q, n, b, k, r
    #[serde(flatten)]
    pub terms: Terms<f64>,
    #[serde(default)]
    pub gauss_markov: Option<GaussMarkov>,
    #[serde(default)]
    pub sine: Option<Sine>,
    pub rate_hz: f64,
    pub duration_s: f64,
}

impl Default for TheorySpec {
    fn default() -> Self {
        TheorySpec {
            terms: Terms::default(),
            gauss_markov: None,
            sine: None,
            rate_hz: 100.0,
            duration_s: 3600.0,
        }
    }
}

/// One additive component of the theory.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Component {
    Term(Term),
    GaussMarkov,
    Sine,
}

impl Component {
    /// The name the reports and the legend use: Q, N, B, K, R, GM, sine.
    pub fn name(self) -> &'static str {
        match self {
            Component::Term(t) => t.name(),
            Component::GaussMarkov => "GM",
            Component::Sine => "sine",
        }
    }

    /// The log-log slope of its Allan deviation, where it has one.
    pub fn slope(self) -> Option<f64> {
        match self {
            Component::Term(t) => Some(t.slope()),
            _ => None,
        }
    }
}

/// The largest term value, rate and record length the theory takes: their squares and the
/// powers of τ in the closed forms stay far from overflow (a term of 1e100 at τ = 1e-9 s is a
/// variance of 3e218).
pub const MAX_TERM: f64 = 1e100;
pub const MAX_RATE_HZ: f64 = 1e9;
pub const MAX_DURATION_S: f64 = 1e12;

/// What has no theory ([`TheorySpec::check`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TheoryError {
    #[error("the sample rate must be positive and at most {max:e} Hz, got {0} Hz", max = MAX_RATE_HZ)]
    Rate(f64),
    #[error("the record must be at most {max:e} s, got {0} s", max = MAX_DURATION_S)]
    TooLong(f64),
    #[error("the record must hold at least two samples: {duration_s} s at {rate_hz} Hz")]
    TooShort { duration_s: f64, rate_hz: f64 },
    #[error("--{} must be ≥ 0 and at most {max:e}, got {value}", term.name().to_lowercase(), max = MAX_TERM)]
    Term { term: Term, value: f64 },
    #[error(
        "the Gauss–Markov term needs σ ≥ 0 and a positive correlation time, got σ = {sigma}, T = {tau_c_s} s"
    )]
    GaussMarkov { sigma: f64, tau_c_s: f64 },
    #[error(
        "the sine needs an amplitude ≥ 0 and a frequency in (0, {nyquist_hz} Hz) (below Nyquist), got {amplitude} at {freq_hz} Hz"
    )]
    Sine {
        amplitude: f64,
        freq_hz: f64,
        nyquist_hz: f64,
    },
}

impl TheorySpec {
    /// The sampling interval τ₀ (s).
    pub fn tau0(&self) -> f64 {
        1.0 / self.rate_hz
    }

    /// Refuses what has no theory: a rate or length that is not positive and finite (or beyond
    /// [`MAX_RATE_HZ`], [`MAX_DURATION_S`]), a record shorter than two samples, negative,
    /// non-finite or overflowing (above [`MAX_TERM`]) term values, a Gauss–Markov term without
    /// a positive correlation time, a sine at or above the Nyquist frequency.
    pub fn check(&self) -> Result<(), TheoryError> {
        if !(self.rate_hz.is_finite() && self.rate_hz > 0.0 && self.rate_hz <= MAX_RATE_HZ) {
            return Err(TheoryError::Rate(self.rate_hz));
        }
        if self.duration_s > MAX_DURATION_S {
            return Err(TheoryError::TooLong(self.duration_s));
        }
        if !(self.duration_s.is_finite() && self.duration_s * self.rate_hz >= 2.0) {
            return Err(TheoryError::TooShort {
                duration_s: self.duration_s,
                rate_hz: self.rate_hz,
            });
        }
        for term in Term::ALL {
            let value = self.terms[term];
            if !(value.is_finite() && (0.0..=MAX_TERM).contains(&value)) {
                return Err(TheoryError::Term { term, value });
            }
        }
        if let Some(g) = self.gauss_markov
            && !(g.sigma.is_finite()
                && (0.0..=MAX_TERM).contains(&g.sigma)
                && g.tau_c_s.is_finite()
                && g.tau_c_s > 0.0)
        {
            return Err(TheoryError::GaussMarkov {
                sigma: g.sigma,
                tau_c_s: g.tau_c_s,
            });
        }
        if let Some(s) = self.sine
            && !(s.amplitude.is_finite()
                && (0.0..=MAX_TERM).contains(&s.amplitude)
                && s.freq_hz.is_finite()
                && s.freq_hz > 0.0
                && s.freq_hz < self.rate_hz / 2.0)
        {
            return Err(TheoryError::Sine {
                amplitude: s.amplitude,
                freq_hz: s.freq_hz,
                nyquist_hz: self.rate_hz / 2.0,
            });
        }
        Ok(())
    }

    /// The components present (a value above 0), in slope order, then GM and the sine.
    pub fn components(&self) -> Vec<Component> {
        let mut c: Vec<Component> = self
            .terms
            .iter()
            .filter(|(_, v)| **v > 0.0)
            .map(|(t, _)| Component::Term(t))
            .collect();
        if self.gauss_markov.is_some_and(|g| g.sigma > 0.0) {
            c.push(Component::GaussMarkov);
        }
        if self.sine.is_some_and(|s| s.amplitude > 0.0) {
            c.push(Component::Sine);
        }
        c
    }

    /// σ² (U²) of one component at τ (s).
    pub fn avar_of(&self, c: Component, tau: f64) -> f64 {
        match c {
            Component::Term(Term::B) => flicker_avar(self.terms[Term::B], self.rate_hz / 2.0, tau),
            Component::Term(t) => t.adev_line(self.terms[t], tau).powi(2),
            Component::GaussMarkov => self.gauss_markov.map_or(0.0, |g| {
                gauss_markov_avar(g.sigma * g.sigma, g.tau_c_s, tau)
            }),
            Component::Sine => self
                .sine
                .map_or(0.0, |s| sine_avar(s.amplitude, s.freq_hz, tau, self.tau0())),
        }
    }

    /// σ² (U²) of all components at τ.
    pub fn avar(&self, tau: f64) -> f64 {
        self.components()
            .iter()
            .map(|&c| self.avar_of(c, tau))
            .sum()
    }

    /// The τ (s) at which the theory is drawn: τ₀·10^(i/`per_decade`) (so whole decades of τ₀
    /// are on it) up to a quarter of the record (the overlapping Allan deviation's reach), and
    /// that end itself.
    pub fn taus(&self, per_decade: usize) -> Vec<f64> {
        let lo = self.tau0();
        let hi = (self.duration_s / 4.0).max(lo);
        let k = per_decade.max(1) as f64;
        let mut t: Vec<f64> = (0..)
            .map(|i| lo * 10f64.powf(i as f64 / k))
            .take_while(|&t| t < hi * (1.0 - 1e-9))
            .collect();
        t.push(hi);
        t
    }
}

/// A theory drawn at its τ: the total deviation, each component's, and the regions where each
/// dominates.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct TheoryCurve {
    pub taus: Vec<f64>,
    /// the Allan deviation of the sum (U)
    pub theory: Vec<f64>,
    pub terms: Vec<ComponentCurve>,
    pub regions: Vec<Region>,
    /// the unit of the deviations
    pub unit: String,
}

/// One component's Allan deviation at the curve's τ.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct ComponentCurve {
    pub name: String,
    pub component: Component,
    /// its log-log slope (None: the Gauss–Markov term and the sine have none)
    pub slope: Option<f64>,
    pub adev: Vec<f64>,
}

/// A τ range over which one component holds the largest share of σ².
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct Region {
    pub name: String,
    pub tau_from_s: f64,
    pub tau_to_s: f64,
}

/// The theory of `spec` at `taus`.
pub fn theory_at(spec: &TheorySpec, taus: &[f64], unit: &str) -> TheoryCurve {
    let comps = spec.components();
    let terms: Vec<ComponentCurve> = comps
        .iter()
        .map(|&c| ComponentCurve {
            name: c.name().to_string(),
            component: c,
            slope: c.slope(),
            adev: taus.iter().map(|&t| spec.avar_of(c, t).sqrt()).collect(),
        })
        .collect();
    let theory: Vec<f64> = (0..taus.len())
        .map(|i| terms.iter().map(|c| c.adev[i].powi(2)).sum::<f64>().sqrt())
        .collect();
    let mut regions: Vec<Region> = vec![];
    for (i, &tau) in taus.iter().enumerate() {
        let Some(top) = terms
            .iter()
            .max_by(|a, b| a.adev[i].total_cmp(&b.adev[i]))
            .filter(|c| c.adev[i] > 0.0)
        else {
            continue;
        };
        match regions.last_mut() {
            Some(r) if r.name == top.name => r.tau_to_s = tau,
            _ => regions.push(Region {
                name: top.name.clone(),
                tau_from_s: tau,
                tau_to_s: tau,
            }),
        }
    }
    TheoryCurve {
        taus: taus.to_vec(),
        theory,
        terms,
        regions,
        unit: unit.to_string(),
    }
}

/// The theory of `spec` on its own grid ([`TheorySpec::taus`],
/// [`THEORY_PER_DECADE`](THEORY_PER_DECADE) points a decade).
pub fn theory(spec: &TheorySpec, unit: &str) -> Result<TheoryCurve, TheoryError> {
    spec.check()?;
    Ok(theory_at(spec, &spec.taus(THEORY_PER_DECADE), unit))
}

/// σ² of flicker rate noise B (two-sided PSD B²/(2πf) for f ≤ f₀) at τ: IEEE 952 eq. C.14.
pub fn flicker_avar(b: f64, f0: f64, tau: f64) -> f64 {
    2.0 * b * b / std::f64::consts::PI * sin4_over_u3_integral(std::f64::consts::PI * f0 * tau)
}

/// ∫₀ˣ sin⁴u/u³ du = ln 2 − sin³x (sin x + 4x cos x)/(2x²) + Ci(2x) − Ci(4x) (by parts twice;
/// → ln 2 as x → ∞); its series x²/2 − x⁴/6 … below x = 0.1, where the closed form cancels.
pub fn sin4_over_u3_integral(x: f64) -> f64 {
    if x.is_nan() || x <= 0.0 {
        return 0.0;
    }
    if x < 0.1 {
        // sin⁴u/u³ = u − (2/3)u³ + (1/5)u⁵ − …
        let x2 = x * x;
        return x2 / 2.0 - x2 * x2 / 6.0 + x2 * x2 * x2 / 30.0;
    }
    let (s, c) = x.sin_cos();
    std::f64::consts::LN_2 - s.powi(3) * (s + 4.0 * x * c) / (2.0 * x * x)
        + cosine_integral(2.0 * x)
        - cosine_integral(4.0 * x)
}

/// The cosine integral Ci(x) = γ + ln x + ∫₀ˣ (cos t − 1)/t dt, x > 0: its power series below
/// x = 4 (terms under 4⁸/8! ≈ 1.6, no digits lost), Gauss–Legendre quadrature of the integral on
/// unit steps from 4 to 40, and the asymptotic series f(x) sin x − g(x) cos x beyond (its
/// smallest term there below 1e-16). Abramowitz & Stegun 5.2.2, 5.2.9, 5.2.34–35.
pub fn cosine_integral(x: f64) -> f64 {
    const EULER: f64 = 0.577_215_664_901_532_9;
    if x <= 4.0 {
        let x2 = x * x;
        let (mut term, mut sum) = (1.0, 0.0);
        for k in 1..60 {
            let kf = k as f64;
            term *= -x2 / ((2.0 * kf - 1.0) * (2.0 * kf));
            let add = term / (2.0 * kf);
            sum += add;
            if add.abs() < 1e-18 * sum.abs().max(1e-300) {
                break;
            }
        }
        return EULER + x.ln() + sum;
    }
    if x <= 40.0 {
        // Ci(x) = Ci(4) + ∫₄ˣ cos t / t dt
        let mut acc = cosine_integral(4.0);
        let mut a = 4.0;
        while a < x {
            let b = (a + 1.0).min(x);
            acc += gauss_legendre(|t| t.cos() / t, a, b);
            a = b;
        }
        return acc;
    }
    // f(x) ~ (1/x) Σ (−1)^k (2k)!/x^{2k}, g(x) ~ (1/x²) Σ (−1)^k (2k+1)!/x^{2k}
    let x2 = x * x;
    let (mut f, mut g) = (0.0, 0.0);
    let (mut tf, mut tg) = (1.0 / x, 1.0 / x2);
    for k in 0..40 {
        f += tf;
        g += tg;
        let kf = k as f64;
        let nf = -tf * (2.0 * kf + 1.0) * (2.0 * kf + 2.0) / x2;
        let ng = -tg * (2.0 * kf + 2.0) * (2.0 * kf + 3.0) / x2;
        if nf.abs() > tf.abs() || nf.abs() < 1e-18 * f.abs() {
            break;
        }
        tf = nf;
        tg = ng;
    }
    f * x.sin() - g * x.cos()
}

/// 16-point Gauss–Legendre quadrature of f on [a, b].
fn gauss_legendre(f: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    const X: [f64; 8] = [
        0.095_012_509_837_637_44,
        0.281_603_550_779_258_9,
        0.458_016_777_657_227_4,
        0.617_876_244_402_643_7,
        0.755_404_408_355_003,
        0.865_631_202_387_831_8,
        0.944_575_023_073_232_6,
        0.989_400_934_991_649_9,
    ];
    const W: [f64; 8] = [
        0.189_450_610_455_068_5,
        0.182_603_415_044_923_6,
        0.169_156_519_395_002_5,
        0.149_595_988_816_576_7,
        0.124_628_971_255_533_9,
        0.095_158_511_682_492_78,
        0.062_253_523_938_647_89,
        0.027_152_459_411_754_09,
    ];
    let (c, h) = ((a + b) / 2.0, (b - a) / 2.0);
    let mut s = 0.0;
    for i in 0..8 {
        s += W[i] * (f(c + h * X[i]) + f(c - h * X[i]));
    }
    s * h
}

/// σ² of a sampled sinusoid of amplitude a and frequency f (Hz) at τ (s), sampled every τ₀,
/// averaged over its phase: a² sin⁴(πfτ)/(m sin(πfτ₀))², m = τ/τ₀.
pub fn sine_avar(a: f64, f: f64, tau: f64, tau0: f64) -> f64 {
    let m = (tau / tau0).max(1.0);
    let num = (std::f64::consts::PI * f * tau).sin().powi(4);
    let den = (m * (std::f64::consts::PI * f * tau0).sin()).powi(2);
    if den > 0.0 { a * a * num / den } else { 0.0 }
}
/// Allan variance of a first-order Gauss–Markov process with variance `var` and correlation
/// time `t` at τ (IEEE Std 952 annex C): (2 var T/τ)(1 − (T/2τ)(3 − 4e^{−τ/T} + e^{−2τ/T})).
pub fn gauss_markov_avar(var: f64, t: f64, tau: f64) -> f64 {
    let u = tau / t;
    if u < 1e-3 {
        // series expansion: 2 var τ / (3T) (1 − 3u/8 …)
        return 2.0 * var * u / 3.0 * (1.0 - 0.375 * u);
    }
    2.0 * var / u * (1.0 - (3.0 - 4.0 * (-u).exp() + (-2.0 * u).exp()) / (2.0 * u))
}
