//! Units: the one place where gyrolab converts between unit systems.
//!
//! A gyro log is read in a *rate unit* chosen by the user (`deg/s`, `rad/s` or `deg/h`), an
//! accelerometer log in `m/s²`, `g` or `mg` (g₀ = 9.80665 m/s²); every
//! statistic the core computes is in that unit, with time in seconds ("native" units). The noise
//! terms are then offered in two further systems:
//!
//! * **the paper's** (Sun et al. 2017, table 1 and eq. 5): Q in µrad, N in °/√h, B in °/h,
//!   K in (°/h)/√h, R in °/h². Eq. 5 assumes the Allan deviation in °/h and τ in seconds; it labels
//!   Q "µrad/s", but table 1 says µrad, which is what the formula gives (3Q²/τ² has the units of a
//!   squared rate only if Q is an angle).
//! * **Kalibr's** IMU noise model: `gyroscope_noise_density` = N in rad/s/√Hz and
//!   `gyroscope_random_walk` = K in rad/s²/√Hz.
//!
//! Native units of the five terms for a rate unit `U` = `A/T` (A an angle, T a time):
//! Q in `U·s`, N in `U·√s` (= U/√Hz), B in `U`, K in `U/√s` (= U·√Hz), R in `U/s`.
//! For `deg/s` these read deg, deg/√s, deg/s, deg/s/√s, deg/s².

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// What a series measures: angular rate (a gyro axis) or specific force (an accelerometer axis).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, Hash, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum Sensor {
    #[default]
    Gyro,
    Accel,
}

impl Sensor {
    pub fn name(self) -> &'static str {
        match self {
            Sensor::Gyro => "gyro",
            Sensor::Accel => "accel",
        }
    }
}

/// g₀, the standard gravity (m/s²) of the `g` and `mg` units.
pub const STANDARD_GRAVITY: f64 = 9.806_65;

/// The unit of a series: an angular rate (gyro) or an acceleration (accelerometer).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, Hash, schemars::JsonSchema,
)]
pub enum Unit {
    /// degrees per second (the default: most MEMS datasheets and loggers)
    #[default]
    #[serde(rename = "deg/s")]
    DegPerS,
    /// radians per second (ROS, PX4, Kalibr)
    #[serde(rename = "rad/s")]
    RadPerS,
    /// degrees per hour (navigation-grade specs, the paper)
    #[serde(rename = "deg/h")]
    DegPerH,
    /// metres per second squared (ROS, PX4, Kalibr)
    #[serde(rename = "m/s²", alias = "m/s^2")]
    MPerS2,
    /// standard gravities, g₀ = 9.80665 m/s²
    #[serde(rename = "g")]
    G,
    /// thousandths of g₀
    #[serde(rename = "mg")]
    MilliG,
}

impl Unit {
    pub const GYRO: [Unit; 3] = [Unit::DegPerS, Unit::RadPerS, Unit::DegPerH];
    pub const ACCEL: [Unit; 3] = [Unit::MPerS2, Unit::G, Unit::MilliG];

    pub fn sensor(self) -> Sensor {
        match self {
            Unit::DegPerS | Unit::RadPerS | Unit::DegPerH => Sensor::Gyro,
            Unit::MPerS2 | Unit::G | Unit::MilliG => Sensor::Accel,
        }
    }

    /// The SI unit of the sensor kind: rad/s for gyros, m/s² for accelerometers.
    pub fn si(sensor: Sensor) -> Unit {
        match sensor {
            Sensor::Gyro => Unit::RadPerS,
            Sensor::Accel => Unit::MPerS2,
        }
    }

    /// Factor that turns a value in this unit into SI (rad/s or m/s²).
    pub fn to_si(self) -> f64 {
        match self {
            Unit::DegPerS => std::f64::consts::PI / 180.0,
            Unit::RadPerS => 1.0,
            Unit::DegPerH => std::f64::consts::PI / 180.0 / 3600.0,
            Unit::MPerS2 => 1.0,
            Unit::G => STANDARD_GRAVITY,
            Unit::MilliG => STANDARD_GRAVITY * 1e-3,
        }
    }

    /// Factor that turns a value in this unit into `other` (same sensor kind; NaN otherwise).
    pub fn factor_to(self, other: Unit) -> f64 {
        if self.sensor() != other.sensor() {
            return f64::NAN;
        }
        if self == other {
            return 1.0;
        }
        self.to_si() / other.to_si()
    }

    /// Factor that turns a gyro value in this unit into degrees per hour (NaN for accelerometer
    /// units).
    pub fn to_deg_per_h(self) -> f64 {
        match self.sensor() {
            Sensor::Gyro => self.to_si() * 180.0 / std::f64::consts::PI * 3600.0,
            Sensor::Accel => f64::NAN,
        }
    }

    /// Factor that turns a gyro value in this unit into radians per second (NaN for
    /// accelerometer units).
    pub fn to_rad_per_s(self) -> f64 {
        match self.sensor() {
            Sensor::Gyro => self.to_si(),
            Sensor::Accel => f64::NAN,
        }
    }

    /// The symbol, as accepted on the command line.
    pub fn symbol(self) -> &'static str {
        match self {
            Unit::DegPerS => "deg/s",
            Unit::RadPerS => "rad/s",
            Unit::DegPerH => "deg/h",
            Unit::MPerS2 => "m/s²",
            Unit::G => "g",
            Unit::MilliG => "mg",
        }
    }

    /// Native unit of a noise term, as a string: Q in `U·s`, N in `U·√s`, B in `U`, K in
    /// `U/√s`, R in `U/s` for a series in `U`.
    pub fn term_unit(self, term: Term) -> String {
        let (integral, rate, ramp) = match self {
            Unit::DegPerS => ("deg", "deg/s", "deg/s²"),
            Unit::RadPerS => ("rad", "rad/s", "rad/s²"),
            Unit::DegPerH => ("deg/h·s", "deg/h", "deg/h/s"),
            Unit::MPerS2 => ("m/s", "m/s²", "m/s³"),
            Unit::G => ("g·s", "g", "g/s"),
            Unit::MilliG => ("mg·s", "mg", "mg/s"),
        };
        match term {
            Term::Q => integral.into(),
            Term::N => match self {
                Unit::DegPerS | Unit::RadPerS => format!("{integral}/√s"),
                Unit::MPerS2 => "m/s/√s".into(),
                _ => format!("{rate}·√s"),
            },
            Term::B => rate.into(),
            Term::K => format!("{rate}/√s"),
            Term::R => ramp.into(),
        }
    }
}

impl fmt::Display for Unit {
    /// The symbol, padded to a width if one is asked for (`{:<8}`)
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(self.symbol())
    }
}

impl FromStr for Unit {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().replace(' ', "").as_str() {
            "mg" | "milli-g" => return Ok(Unit::MilliG),
            "g" | "G" | "g0" => return Ok(Unit::G),
            _ => {}
        }
        match s.trim().to_ascii_lowercase().replace(' ', "").as_str() {
            "deg/s" | "dps" | "°/s" => Ok(Unit::DegPerS),
            "rad/s" | "rps" => Ok(Unit::RadPerS),
            "deg/h" | "deg/hr" | "dph" | "°/h" => Ok(Unit::DegPerH),
            "m/s²" | "m/s^2" | "m/s2" | "mps2" | "m/s/s" => Ok(Unit::MPerS2),
            other => Err(format!(
                "unknown unit '{other}': expected deg/s, rad/s or deg/h (gyro), m/s^2, g or mg (accelerometer)"
            )),
        }
    }
}

/// The five noise terms of the Allan model, in the order of the τ exponent −2..2.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Serialize,
    Deserialize,
    PartialOrd,
    Ord,
    Hash,
    schemars::JsonSchema,
)]
pub enum Term {
    /// quantization noise, σ²(τ) = 3Q²/τ², slope −1
    Q,
    /// angle random walk (white rate noise), σ²(τ) = N²/τ, slope −1/2
    N,
    /// bias instability (flicker rate noise), σ²(τ) = (2 ln 2/π) B², slope 0
    B,
    /// rate random walk, σ²(τ) = K²τ/3, slope +1/2
    K,
    /// rate ramp, σ²(τ) = R²τ²/2, slope +1
    R,
}

/// One value per noise term, indexed by the term (`terms[Term::N]`): the simulator's spec, the
/// theory's, the window's sliders (the CLI's five flags gather into one). Iterates in
/// [`Term::ALL`]'s order. Written (serde) as an object with the keys
/// q, n, b, k, r, so a struct with a `#[serde(flatten)]` `Terms` reads and writes as one with
/// the five fields.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Terms<T>(pub [T; 5]);

impl<T> Terms<T> {
    /// Each term's value from `f`.
    pub fn from_fn(mut f: impl FnMut(Term) -> T) -> Self {
        Terms(Term::ALL.map(&mut f))
    }

    /// (term, value) in [`Term::ALL`]'s order.
    pub fn iter(&self) -> impl Iterator<Item = (Term, &T)> {
        Term::ALL.into_iter().zip(self.0.iter())
    }

    /// The same values with term `t`'s set to `v`.
    pub fn with(mut self, t: Term, v: T) -> Self {
        self[t] = v;
        self
    }

    /// Each value mapped with its term.
    pub fn map<U>(self, mut f: impl FnMut(Term, T) -> U) -> Terms<U> {
        let [q, n, b, k, r] = self.0;
        Terms([
            f(Term::Q, q),
            f(Term::N, n),
            f(Term::B, b),
            f(Term::K, k),
            f(Term::R, r),
        ])
    }
}

impl<T> std::ops::Index<Term> for Terms<T> {
    type Output = T;
    fn index(&self, t: Term) -> &T {
        &self.0[t.index()]
    }
}

impl<T> std::ops::IndexMut<Term> for Terms<T> {
    fn index_mut(&mut self, t: Term) -> &mut T {
        &mut self.0[t.index()]
    }
}

#[derive(Serialize, Deserialize, schemars::JsonSchema)]
struct NamedTerms<T> {
    q: T,
    n: T,
    b: T,
    k: T,
    r: T,
}

impl<T: Serialize> Serialize for Terms<T> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let [q, n, b, k, r] = &self.0;
        NamedTerms { q, n, b, k, r }.serialize(s)
    }
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Terms<T> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let NamedTerms { q, n, b, k, r } = NamedTerms::deserialize(d)?;
        Ok(Terms([q, n, b, k, r]))
    }
}

impl<T: schemars::JsonSchema> schemars::JsonSchema for Terms<T> {
    fn inline_schema() -> bool {
        true
    }
    fn schema_name() -> std::borrow::Cow<'static, str> {
        NamedTerms::<T>::schema_name()
    }
    fn json_schema(g: &mut schemars::SchemaGenerator) -> schemars::Schema {
        NamedTerms::<T>::json_schema(g)
    }
}

/// The units a datasheet may state term `term` of a `sensor` in, each with the factor to the
/// term's SI value (rad or m/s for the angle/velocity, s for time): N in rad/√s or m/s/√s (a
/// `density`: per √Hz, before the one-/two-sided factor), B in rad/s or m/s², K in rad/s/√s or
/// m/s²/√s. Spelled as [`normalise_datasheet_unit`] writes them.
pub fn datasheet_units(term: Term, sensor: Sensor, density: bool) -> Vec<(&'static str, f64)> {
    use std::f64::consts::PI;
    let deg = PI / 180.0;
    let (h, sqrt_h) = (3600.0, 60.0);
    let g = STANDARD_GRAVITY;
    match (term, sensor) {
        (Term::N, Sensor::Gyro) if density => vec![
            ("deg/s/sqrt(Hz)", deg),
            ("deg/h/sqrt(Hz)", deg / h),
            ("rad/s/sqrt(Hz)", 1.0),
            ("mdeg/s/sqrt(Hz)", deg * 1e-3),
        ],
        (Term::N, Sensor::Gyro) => vec![
            ("deg/sqrt(h)", deg / sqrt_h),
            ("deg/sqrt(s)", deg),
            ("rad/sqrt(s)", 1.0),
            ("rad/sqrt(h)", 1.0 / sqrt_h),
        ],
        (Term::N, Sensor::Accel) if density => vec![
            ("ug/sqrt(Hz)", g * 1e-6),
            ("mg/sqrt(Hz)", g * 1e-3),
            ("m/s^2/sqrt(Hz)", 1.0),
        ],
        (Term::N, Sensor::Accel) => vec![
            ("m/s/sqrt(h)", 1.0 / sqrt_h),
            ("m/s/sqrt(s)", 1.0),
            ("ft/s/sqrt(h)", 0.3048 / sqrt_h),
        ],
        (Term::B, Sensor::Gyro) => vec![
            ("deg/h", deg / h),
            ("deg/s", deg),
            ("rad/s", 1.0),
            ("mdeg/s", deg * 1e-3),
        ],
        (Term::B, Sensor::Accel) => vec![("mg", g * 1e-3), ("ug", g * 1e-6), ("m/s^2", 1.0)],
        (Term::K, Sensor::Gyro) => vec![
            ("deg/h/sqrt(h)", deg / h / sqrt_h),
            ("deg/s/sqrt(s)", deg),
            ("rad/s/sqrt(s)", 1.0),
            ("rad/s^2/sqrt(Hz)", 1.0),
        ],
        (Term::K, Sensor::Accel) => vec![
            ("m/s^2/sqrt(s)", 1.0),
            ("m/s^3/sqrt(Hz)", 1.0),
            ("mg/sqrt(s)", g * 1e-3),
            ("ug/sqrt(h)", g * 1e-6 / sqrt_h),
        ],
        _ => vec![],
    }
}

/// A unit as typed: `√X`, `sqrtX`, `/rtX` for `sqrt(X)`, `µ` for `u`, `°` for `deg`, `hr` for
/// `h`, `sec` for `s`, `²` for `^2`, spaces dropped, `hz` for `Hz`.
pub fn normalise_datasheet_unit(u: &str) -> String {
    let mut s: String = u.chars().filter(|c| !c.is_whitespace()).collect();
    for (a, b) in [
        ("°", "deg"),
        ("µ", "u"),
        ("μ", "u"),
        ("²", "^2"),
        ("³", "^3"),
        ("hr", "h"),
        ("sec", "s"),
    ] {
        s = s.replace(a, b);
    }
    // √X or √(X) → sqrt(X)
    let mut out = String::new();
    let mut chars = s.chars().peekable();
    while let Some(c) = chars.next() {
        if c == '√' {
            out.push_str("sqrt(");
            if chars.peek() == Some(&'(') {
                chars.next();
                for d in chars.by_ref() {
                    if d == ')' {
                        break;
                    }
                    out.push(d);
                }
            } else {
                while let Some(&d) = chars.peek() {
                    if d.is_alphabetic() {
                        out.push(d);
                        chars.next();
                    } else {
                        break;
                    }
                }
            }
            out.push(')');
        } else {
            out.push(c);
        }
    }
    // sqrtHz, rtHz, rt(Hz) → sqrt(Hz)
    let out = out.replace("hz", "Hz").replace("/rt", "/sqrt");
    let mut out = out.replace("sqrt(", "sqrt");
    for t in ["Hz", "h", "s"] {
        out = out.replace(&format!("sqrt{t})"), &format!("sqrt{t}"));
        out = out.replace(&format!("sqrt{t}"), &format!("sqrt({t})"));
    }
    out
}

/// √(2 ln 2 / π) = 0.6643: the Allan deviation of bias instability in units of B.
pub const BIAS_INSTABILITY_FACTOR: f64 = 0.664_282_947_358_7;

impl Term {
    pub const ALL: [Term; 5] = [Term::Q, Term::N, Term::B, Term::K, Term::R];

    /// The term's place in [`Term::ALL`] (and in a [`Terms`]).
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The exponent n of τ in the term's Allan variance C_n τⁿ.
    pub fn tau_exponent(self) -> i32 {
        match self {
            Term::Q => -2,
            Term::N => -1,
            Term::B => 0,
            Term::K => 1,
            Term::R => 2,
        }
    }

    /// Log-log slope of the term's Allan deviation.
    pub fn slope(self) -> f64 {
        self.tau_exponent() as f64 / 2.0
    }

    /// The slope as a reader writes it: −1, −1/2, 0, +1/2, +1.
    pub fn slope_text(self) -> &'static str {
        match self {
            Term::Q => "−1",
            Term::N => "−1/2",
            Term::B => "0",
            Term::K => "+1/2",
            Term::R => "+1",
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Term::Q => "Q",
            Term::N => "N",
            Term::B => "B",
            Term::K => "K",
            Term::R => "R",
        }
    }

    /// Long name for a sensor kind: IEEE Std 952 for gyros, IEEE Std 1293 for accelerometers.
    pub fn long_name_for(self, sensor: Sensor) -> &'static str {
        match (sensor, self) {
            (Sensor::Gyro, t) => t.long_name(),
            (Sensor::Accel, Term::Q) => "velocity quantization",
            (Sensor::Accel, Term::N) => "velocity random walk",
            (Sensor::Accel, Term::B) => "bias instability",
            (Sensor::Accel, Term::K) => "acceleration random walk",
            (Sensor::Accel, Term::R) => "acceleration ramp",
        }
    }

    /// Long name, as in IEEE Std 952.
    pub fn long_name(self) -> &'static str {
        match self {
            Term::Q => "quantization noise",
            Term::N => "angle random walk",
            Term::B => "bias instability",
            Term::K => "rate random walk",
            Term::R => "rate ramp",
        }
    }

    /// Table 1: the value of the term from its Allan-variance coefficient C_n (native units).
    pub fn value_from_coefficient(self, c: f64) -> f64 {
        let c = c.max(0.0);
        match self {
            Term::Q => (c / 3.0).sqrt(),
            Term::N => c.sqrt(),
            Term::B => c.sqrt() / BIAS_INSTABILITY_FACTOR,
            Term::K => (3.0 * c).sqrt(),
            Term::R => (2.0 * c).sqrt(),
        }
    }

    /// Inverse of [`Term::value_from_coefficient`].
    pub fn coefficient_from_value(self, v: f64) -> f64 {
        match self {
            Term::Q => 3.0 * v * v,
            Term::N => v * v,
            Term::B => (BIAS_INSTABILITY_FACTOR * v).powi(2),
            Term::K => v * v / 3.0,
            Term::R => v * v / 2.0,
        }
    }

    /// The term's Allan deviation at τ (seconds) for a term value v (native units).
    pub fn adev_line(self, value: f64, tau_s: f64) -> f64 {
        (self.coefficient_from_value(value) * tau_s.powi(self.tau_exponent())).sqrt()
    }

    /// The τ (s) at which the term's line, suitably scaled, reads the value directly:
    /// √3 s for Q, 1 s for N, any τ for B (the line is 0.6643·B), 3 s for K, √2 s for R.
    pub fn read_tau_s(self) -> f64 {
        match self {
            Term::Q => 3f64.sqrt(),
            Term::N => 1.0,
            Term::B => 1.0,
            Term::K => 3.0,
            Term::R => 2f64.sqrt(),
        }
    }

    /// Factor f with value = f · line(read_tau_s()): 1 for all terms but B (1/0.6643).
    pub fn read_factor(self) -> f64 {
        match self {
            Term::B => 1.0 / BIAS_INSTABILITY_FACTOR,
            _ => 1.0,
        }
    }

    /// The paper's unit of the term (table 1, eq. 5).
    pub fn paper_unit(self) -> &'static str {
        match self {
            Term::Q => "µrad",
            Term::N => "deg/√h",
            Term::B => "deg/h",
            Term::K => "deg/h/√h",
            Term::R => "deg/h²",
        }
    }

    /// Converts a native value (rate unit `u`, time in s) into the paper's unit (NaN for
    /// accelerometer units: the paper's units are for gyros only).
    pub fn to_paper(self, value: f64, u: Unit) -> f64 {
        let v = value * u.to_deg_per_h(); // now in (deg/h)·s^(−n/2) with τ in s
        match self {
            // (deg/h)·s = deg/3600; to µrad
            Term::Q => v / 3600.0 * std::f64::consts::PI / 180.0 * 1e6,
            // (deg/h)·√s = (deg/h)·√(h/3600) = deg/√h / 60
            Term::N => v / 60.0,
            Term::B => v,
            // (deg/h)/√s = 60 (deg/h)/√h
            Term::K => v * 60.0,
            // (deg/h)/s = 3600 deg/h²
            Term::R => v * 3600.0,
        }
    }

    /// Kalibr's name and unit for N and K of a gyro; None for the other terms.
    pub fn kalibr(self) -> Option<(&'static str, &'static str)> {
        self.kalibr_for(Sensor::Gyro)
    }

    /// Kalibr's name and SI unit for N and K (its `*_noise_density` and `*_random_walk`).
    pub fn kalibr_for(self, sensor: Sensor) -> Option<(&'static str, &'static str)> {
        match (sensor, self) {
            (Sensor::Gyro, Term::N) => Some(("gyroscope_noise_density", "rad/s/√Hz")),
            (Sensor::Gyro, Term::K) => Some(("gyroscope_random_walk", "rad/s²/√Hz")),
            (Sensor::Accel, Term::N) => Some(("accelerometer_noise_density", "m/s²/√Hz")),
            (Sensor::Accel, Term::K) => Some(("accelerometer_random_walk", "m/s³/√Hz")),
            _ => None,
        }
    }

    /// Converts a native N or K into Kalibr's SI unit (rad/s/√Hz, rad/s²/√Hz for gyros;
    /// m/s²/√Hz, m/s³/√Hz for accelerometers): N in U·√s is U/√Hz, K in U/√s is U·√Hz.
    pub fn to_kalibr(self, value: f64, u: Unit) -> Option<f64> {
        self.kalibr_for(u.sensor()).map(|_| value * u.to_si())
    }

    /// The customary units of an accelerometer term (IEEE Std 1293 and datasheets), with the
    /// value converted from native `u`: velocity random walk in m/s/√h and m/s²/√Hz, bias
    /// instability in mg and m/s², acceleration random walk in m/s²/√s, Q in m/s, R in m/s³.
    /// Empty for gyro units (their customary units are the paper's).
    pub fn customary(self, value: f64, u: Unit) -> Vec<(f64, &'static str)> {
        if u.sensor() != Sensor::Accel {
            return Vec::new();
        }
        let si = value * u.to_si();
        match self {
            Term::Q => vec![(si, "m/s")],
            // (m/s²)·√s = m/s/√s = 60 m/s/√h
            Term::N => vec![(si * 60.0, "m/s/√h"), (si, "m/s²/√Hz")],
            Term::B => vec![(si / (STANDARD_GRAVITY * 1e-3), "mg"), (si, "m/s²")],
            Term::K => vec![(si, "m/s²/√s")],
            Term::R => vec![(si, "m/s³")],
        }
    }
}

impl fmt::Display for Term {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Formats a number with `digits` significant digits, plainly for 10⁻³ ≤ |x| < 10⁵, else in
/// exponent form (like C's `%g`).
/// A measured rate (or another constant read off a log) for display: nine significant digits,
/// trailing zeros dropped, so a ULog's 250.00000000002754 Hz reads 250 and 99.9937 stays (the
/// JSON keeps full precision).
pub fn rate_text(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    format!("{x:.8e}")
        .parse::<f64>()
        .map(|r| format!("{r}"))
        .unwrap_or_else(|_| format!("{x}"))
}

pub fn sig(x: f64, digits: usize) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return "0".into();
    }
    let e = x.abs().log10().floor() as i32;
    if (-3..5).contains(&e) {
        let dec = (digits as i32 - 1 - e).max(0) as usize;
        format!("{x:.dec$}")
    } else {
        format!("{x:.prec$e}", prec = digits.saturating_sub(1))
    }
}

#[cfg(test)]
mod tests {

    /// `Terms` is indexed by the term, iterates in Term::ALL's order, and is written as the
    /// five fields q … r it replaces (flattened into a struct, the struct's JSON is unchanged).
    #[test]
    fn terms_index_by_term_and_write_as_five_fields() {
        let t = Terms::from_fn(|t| t.index() as f64 + 1.0);
        assert_eq!(t[Term::Q], 1.0);
        assert_eq!(t[Term::R], 5.0);
        let names: Vec<&str> = t.iter().map(|(t, _)| t.name()).collect();
        assert_eq!(names, ["Q", "N", "B", "K", "R"]);
        let mut m = t.map(|term, v| if term == Term::B { 0.0 } else { 2.0 * v });
        assert_eq!(m.0, [2.0, 4.0, 0.0, 8.0, 10.0]);
        m[Term::B] = 7.0;
        assert_eq!(m[Term::B], 7.0);
        #[derive(Serialize, Deserialize, PartialEq, Debug)]
        struct Old {
            rate_hz: f64,
            q: f64,
            n: f64,
            b: f64,
            k: f64,
            r: f64,
            seed: u64,
        }
        #[derive(Serialize, Deserialize, PartialEq, Debug)]
        struct New {
            rate_hz: f64,
            #[serde(flatten)]
            terms: Terms<f64>,
            seed: u64,
        }
        let old = Old {
            rate_hz: 100.0,
            q: 1.0,
            n: 2.0,
            b: 3.0,
            k: 4.0,
            r: 5.0,
            seed: 7,
        };
        let new = New {
            rate_hz: 100.0,
            terms: t,
            seed: 7,
        };
        let json = serde_json::to_string(&old).unwrap();
        assert_eq!(serde_json::to_string(&new).unwrap(), json);
        assert_eq!(serde_json::from_str::<New>(&json).unwrap(), new);
        assert!(serde_json::from_str::<New>(r#"{"rate_hz":1,"q":1,"n":2,"seed":1}"#).is_err());
    }

    #[test]
    fn rates_read_rounded() {
        assert_eq!(super::rate_text(250.00000000002754), "250");
        assert_eq!(super::rate_text(100.00000000009095), "100");
        assert_eq!(super::rate_text(99.9937), "99.9937");
        assert_eq!(super::rate_text(0.1), "0.1");
    }
    use super::*;

    /// Eq. 5 of the paper, typed in as printed, for coefficients B_n² (our C_n) fitted with σ in
    /// °/h and τ in s.
    fn eq5(term: Term, c: f64) -> f64 {
        match term {
            Term::Q => 1e6 * std::f64::consts::PI * (c / 3.0).sqrt() / (3600.0 * 180.0),
            Term::N => c.sqrt() / 60.0,
            Term::B => c.sqrt() / 0.6643,
            Term::K => 60.0 * (3.0 * c).sqrt(),
            Term::R => 3600.0 * (2.0 * c).sqrt(),
        }
    }

    #[test]
    fn paper_units_match_eq5() {
        for term in Term::ALL {
            for c in [1e-6, 0.37, 42.0] {
                let native = term.value_from_coefficient(c);
                let ours = term.to_paper(native, Unit::DegPerH);
                let theirs = eq5(term, c);
                // eq. 5 rounds √(2 ln 2/π) to 0.6643
                let tol = if term == Term::B { 1e-4 } else { 1e-12 };
                assert!(
                    (ours / theirs - 1.0).abs() < tol,
                    "{term}: {ours} vs {theirs}"
                );
            }
        }
    }

    #[test]
    fn paper_units_from_deg_per_s() {
        // N = 1 deg/√s is 60 deg/√h; in deg/s input that is C_{-1} = 1 (deg/s)²·s,
        // i.e. 3600² (deg/h)²·s in the paper's eq. 5: √(3600²)/60 = 60.
        assert!((Term::N.to_paper(1.0, Unit::DegPerS) - 60.0).abs() < 1e-12);
        // K = 1 deg/s/√s = 3600 (deg/h)/√s = 3600·60 (deg/h)/√h
        assert!((Term::K.to_paper(1.0, Unit::DegPerS) - 216_000.0).abs() < 1e-9);
        // B = 0.007 deg/s = 25.2 deg/h
        assert!((Term::B.to_paper(0.007, Unit::DegPerS) - 25.2).abs() < 1e-12);
        // R = 1 deg/s² = 3600 deg/h / s = 3600·3600 deg/h²
        assert!((Term::R.to_paper(1.0, Unit::DegPerS) - 12_960_000.0).abs() < 1e-6);
        // Q = 1 deg = 17453.29 µrad
        assert!((Term::Q.to_paper(1.0, Unit::DegPerS) - 17_453.292_519_943_3).abs() < 1e-6);
    }

    #[test]
    fn kalibr_units() {
        // Kalibr's noise density is in rad/s/√Hz; 1 deg/√s = π/180 rad/s/√Hz.
        let n = Term::N.to_kalibr(1.0, Unit::DegPerS).unwrap();
        assert!((n - std::f64::consts::PI / 180.0).abs() < 1e-15);
        // rad/s input passes through unchanged
        assert_eq!(Term::K.to_kalibr(2.5e-5, Unit::RadPerS), Some(2.5e-5));
        assert_eq!(Term::B.to_kalibr(1.0, Unit::RadPerS), None);
        // deg/h: 1 (deg/h)/√Hz = π/180/3600 rad/s/√Hz
        let n = Term::N.to_kalibr(1.0, Unit::DegPerH).unwrap();
        assert!((n / (std::f64::consts::PI / 180.0 / 3600.0) - 1.0).abs() < 1e-14);
    }

    #[test]
    fn lines_read_their_value() {
        for term in Term::ALL {
            let v = 0.123;
            let read = term.adev_line(v, term.read_tau_s()) * term.read_factor();
            assert!((read / v - 1.0).abs() < 1e-14, "{term}");
        }
    }

    #[test]
    fn parse_units() {
        assert_eq!("deg/s".parse::<Unit>(), Ok(Unit::DegPerS));
        assert_eq!("RAD/S".parse::<Unit>(), Ok(Unit::RadPerS));
        assert_eq!("deg/h".parse::<Unit>(), Ok(Unit::DegPerH));
        assert_eq!("m/s^2".parse::<Unit>(), Ok(Unit::MPerS2));
        assert_eq!("g".parse::<Unit>(), Ok(Unit::G));
        assert_eq!("mg".parse::<Unit>(), Ok(Unit::MilliG));
        assert!("furlong/fortnight".parse::<Unit>().is_err());
        // a table's column width applies to a unit as to the string it replaced
        assert_eq!(
            format!("{:<7}|{:>6}", Unit::G, Unit::DegPerS),
            "g      | deg/s"
        );
        for u in Unit::GYRO.into_iter().chain(Unit::ACCEL) {
            assert_eq!(u.symbol().parse::<Unit>(), Ok(u));
        }
    }

    #[test]
    fn accelerometer_units() {
        // 1 mg = 9.80665e-3 m/s²; 1 g = 1000 mg
        assert!((Unit::MilliG.factor_to(Unit::MPerS2) - 9.80665e-3).abs() < 1e-18);
        assert!((Unit::G.factor_to(Unit::MilliG) - 1000.0).abs() < 1e-9);
        assert!(Unit::G.factor_to(Unit::DegPerS).is_nan());
        // VRW: 1 m/s/√s = 60 m/s/√h; the ADIS16405's 0.2 m/s/√h is 3.33e-3 m/s²/√Hz
        let c = Term::N.customary(0.2 / 60.0, Unit::MPerS2);
        assert!((c[0].0 - 0.2).abs() < 1e-15 && c[0].1 == "m/s/√h");
        assert!((c[1].0 - 0.2 / 60.0).abs() < 1e-15);
        // bias 0.2 mg given in g: 2e-4 g → 0.2 mg → 1.96e-3 m/s²
        let b = Term::B.customary(2e-4, Unit::G);
        assert!((b[0].0 - 0.2).abs() < 1e-12 && (b[1].0 - 1.96133e-3).abs() < 1e-9);
        // Kalibr accelerometer terms are SI: N in g·√s → m/s²/√Hz
        let n = Term::N.to_kalibr(1.0, Unit::G).unwrap();
        assert!((n - 9.80665).abs() < 1e-12);
        assert_eq!(
            Term::N.kalibr_for(Sensor::Accel).unwrap().0,
            "accelerometer_noise_density"
        );
        assert!(Term::N.to_paper(1.0, Unit::MPerS2).is_nan());
        assert!(Term::N.customary(1.0, Unit::DegPerS).is_empty());
    }
}
