//! A sensor's datasheet as limits on its noise terms, and the check of a log against it
//! (`gyrolab check FILE --spec SPEC.toml`).
//!
//! The spec is TOML: `part` and `source` (the datasheet and its revision), then `[gyro.TERM]` and
//! `[accel.TERM]` tables, each with a `unit`, a `typ` and/or a `max`, and for densities `sided`
//! (see [`spec_template`]). Every value is turned into the SI value of the IEEE 952 term it
//! describes ([`Quantity::to_si`]):
//! * angle random walk (°/√h) and velocity random walk (m/s/√h) are N: N = ARW/60 per √s;
//! * a noise density is the amplitude of a power spectral density. Datasheets quote the
//!   one-sided density (X/√Hz over 0…∞); IEEE 952's N² is the two-sided one (σ²(τ) = N²/τ with
//!   σ² = 4∫₀^∞ S(f) sin⁴(πfτ)/(πfτ)² df), and so is Kalibr's `noise_density`. So N = density/√2
//!   for `sided = "one"` and N = density for `sided = "two"`; the spec must say which;
//! * bias stability: datasheets quote the minimum of the Allan deviation (`convention =
//!   "allan_minimum"`, the default); IEEE 952's B is that minimum divided by 0.6643
//!   (`convention = "ieee_b"`). The check compares like with like: σ_min, or σ_min/0.6643;
//! * rate random walk (°/h/√h, rad/s/√s; Kalibr's rad/s²/√Hz is the same) is K.
//!
//! The check ([`check_channel`]): N by the slope read-off at τ = 1 s, bias stability as σ_min (or
//! σ_min/0.6643), K by the read-off at τ = 3 s ([`From::Slopes`]; [`From::Fit`] takes the
//! five-term fit's N, B, K). Against a `max`: pass when the 68 % interval's upper end is below the
//! limit, fail when its lower end is above, marginal when it straddles. Against a `typ`: the ratio
//! to the typical value, no verdict (a typical value is neither a limit nor a stated spread). A
//! term the log cannot resolve — a read-off extrapolated off its slope region, a minimum at the
//! end of the τ range, a fit coefficient at 0 — is `unresolved` with the reason, never a pass.

use crate::core::noise::ChannelReport;
use crate::core::noise::fit::TermEstimate;
use crate::core::units::{BIAS_INSTABILITY_FACTOR, Sensor, Term, Unit};
use serde::{Deserialize, Serialize};

/// How a density is quoted: over 0…∞ (one-sided, the datasheets' usual X/√Hz) or −∞…∞
/// (two-sided, IEEE 952's N and Kalibr's `noise_density`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum Sided {
    One,
    Two,
}

/// What a bias stability figure is.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Convention {
    /// the minimum of the Allan deviation (how datasheets quote in-run bias stability)
    #[default]
    AllanMinimum,
    /// IEEE 952's flicker coefficient B = σ_min/0.6643
    IeeeB,
}

/// One datasheet line: a value in a unit, typical and/or maximum.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Limit {
    pub unit: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub typ: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max: Option<f64>,
    /// densities only
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sided: Option<Sided>,
    /// bias stability only
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub convention: Option<Convention>,
}

/// The lines of one sensor (gyro or accelerometer).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SensorSpec {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angle_random_walk: Option<Limit>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate_noise_density: Option<Limit>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity_random_walk: Option<Limit>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise_density: Option<Limit>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bias_stability: Option<Limit>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate_random_walk: Option<Limit>,
}

/// A datasheet.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Spec {
    pub part: String,
    /// the datasheet and its revision
    pub source: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gyro: Option<SensorSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub accel: Option<SensorSpec>,
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SpecError {
    #[error("{0}")]
    Toml(String),
    #[error("{line}: unit '{unit}' is not one of {accepted}")]
    Unit {
        line: String,
        unit: String,
        accepted: String,
    },
    #[error("{line}: {what} must be a positive finite number, not {value}")]
    Value {
        line: String,
        what: &'static str,
        value: f64,
    },
    #[error("{line}: give typ, max or both")]
    Empty { line: String },
    #[error("{line}: typ ({typ}) above max ({max})")]
    TypAboveMax { line: String, typ: f64, max: f64 },
    #[error(
        "{line}: say how the density is quoted: sided = \"one\" (the usual datasheet X/√Hz; N = value/√2) or sided = \"two\" (IEEE 952's N, Kalibr's noise_density)"
    )]
    Sided { line: String },
    #[error("{line}: '{key}' does not apply to this line")]
    Misplaced { line: String, key: &'static str },
    #[error("{line}: both {a} and {b} describe N; give one")]
    Twice {
        line: String,
        a: &'static str,
        b: &'static str,
    },
    #[error("[{sensor}]: {key} belongs under [{other}]")]
    WrongSensor {
        sensor: &'static str,
        key: &'static str,
        other: &'static str,
    },
    #[error("the spec has neither [gyro.…] nor [accel.…] lines")]
    Nothing,
}

/// Which datasheet quantity a line is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    AngleRandomWalk,
    RateNoiseDensity,
    VelocityRandomWalk,
    NoiseDensity,
    BiasStability,
    RateRandomWalk,
}

impl Quantity {
    pub fn key(self) -> &'static str {
        match self {
            Quantity::AngleRandomWalk => "angle_random_walk",
            Quantity::RateNoiseDensity => "rate_noise_density",
            Quantity::VelocityRandomWalk => "velocity_random_walk",
            Quantity::NoiseDensity => "noise_density",
            Quantity::BiasStability => "bias_stability",
            Quantity::RateRandomWalk => "rate_random_walk",
        }
    }

    /// A short name for narrow tables (ARW, VRW, …).
    pub fn short(self) -> &'static str {
        match self {
            Quantity::AngleRandomWalk => "ARW",
            Quantity::RateNoiseDensity => "rate noise",
            Quantity::VelocityRandomWalk => "VRW",
            Quantity::NoiseDensity => "noise dens.",
            Quantity::BiasStability => "bias stab.",
            Quantity::RateRandomWalk => "RRW",
        }
    }

    /// The IEEE 952 term it describes.
    pub fn term(self) -> Term {
        match self {
            Quantity::AngleRandomWalk
            | Quantity::RateNoiseDensity
            | Quantity::VelocityRandomWalk
            | Quantity::NoiseDensity => Term::N,
            Quantity::BiasStability => Term::B,
            Quantity::RateRandomWalk => Term::K,
        }
    }

    fn is_density(self) -> bool {
        matches!(self, Quantity::RateNoiseDensity | Quantity::NoiseDensity)
    }

    /// The sensor the line belongs to (None: either).
    fn sensor(self) -> Option<Sensor> {
        match self {
            Quantity::AngleRandomWalk | Quantity::RateNoiseDensity => Some(Sensor::Gyro),
            Quantity::VelocityRandomWalk | Quantity::NoiseDensity => Some(Sensor::Accel),
            Quantity::BiasStability | Quantity::RateRandomWalk => None,
        }
    }

    /// The units accepted for it on a sensor, with their factors to SI
    /// ([`crate::core::units::datasheet_units`]).
    pub fn units(self, sensor: Sensor) -> Vec<(&'static str, f64)> {
        crate::core::units::datasheet_units(self.term(), sensor, self.is_density())
    }
}

/// One line of a spec, checked and in SI.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Line {
    pub sensor: Sensor,
    pub quantity: Quantity,
    /// the unit as written in the spec (what the check reports in)
    pub unit: String,
    /// factor from the spec's unit to the term's SI value (the one-/two-sided factor included)
    pub to_si: f64,
    pub typ: Option<f64>,
    pub max: Option<f64>,
    pub convention: Convention,
}

impl Limit {
    fn line(&self, sensor: Sensor, q: Quantity) -> Result<Line, SpecError> {
        let name = format!("[{}.{}]", sensor.name(), q.key());
        let accepted = q.units(sensor);
        let unit = crate::core::units::normalise_datasheet_unit(&self.unit);
        let Some(&(canon, f)) = accepted.iter().find(|(u, _)| *u == unit) else {
            return Err(SpecError::Unit {
                line: name,
                unit: self.unit.clone(),
                accepted: accepted
                    .iter()
                    .map(|(u, _)| *u)
                    .collect::<Vec<_>>()
                    .join(", "),
            });
        };
        for (what, v) in [("typ", self.typ), ("max", self.max)] {
            if let Some(v) = v
                && !(v.is_finite() && v > 0.0)
            {
                return Err(SpecError::Value {
                    line: name,
                    what,
                    value: v,
                });
            }
        }
        match (self.typ, self.max) {
            (None, None) => return Err(SpecError::Empty { line: name }),
            (Some(t), Some(m)) if t > m => {
                return Err(SpecError::TypAboveMax {
                    line: name,
                    typ: t,
                    max: m,
                });
            }
            _ => {}
        }
        let sided = match (q.is_density(), self.sided) {
            (true, None) => return Err(SpecError::Sided { line: name }),
            (true, Some(Sided::One)) => std::f64::consts::FRAC_1_SQRT_2,
            (true, Some(Sided::Two)) => 1.0,
            (false, Some(_)) => {
                return Err(SpecError::Misplaced {
                    line: name,
                    key: "sided",
                });
            }
            (false, None) => 1.0,
        };
        if q != Quantity::BiasStability && self.convention.is_some() {
            return Err(SpecError::Misplaced {
                line: name,
                key: "convention",
            });
        }
        Ok(Line {
            sensor,
            quantity: q,
            unit: canon.to_string(),
            to_si: f * sided,
            typ: self.typ,
            max: self.max,
            convention: self.convention.unwrap_or_default(),
        })
    }
}

impl SensorSpec {
    fn lines(&self, sensor: Sensor) -> Result<Vec<Line>, SpecError> {
        let all = [
            (Quantity::AngleRandomWalk, &self.angle_random_walk),
            (Quantity::RateNoiseDensity, &self.rate_noise_density),
            (Quantity::VelocityRandomWalk, &self.velocity_random_walk),
            (Quantity::NoiseDensity, &self.noise_density),
            (Quantity::BiasStability, &self.bias_stability),
            (Quantity::RateRandomWalk, &self.rate_random_walk),
        ];
        let mut out = vec![];
        for (q, l) in all {
            let Some(l) = l else { continue };
            if let Some(s) = q.sensor()
                && s != sensor
            {
                return Err(SpecError::WrongSensor {
                    sensor: sensor.name(),
                    key: q.key(),
                    other: s.name(),
                });
            }
            out.push(l.line(sensor, q)?);
        }
        Ok(out)
    }
}

impl Spec {
    /// Parses and checks a spec's TOML text.
    pub fn parse(text: &str) -> Result<Spec, SpecError> {
        let s: Spec = toml::from_str(text).map_err(|e| SpecError::Toml(e.to_string()))?;
        s.lines()?;
        Ok(s)
    }

    /// Every line, checked and in SI.
    pub fn lines(&self) -> Result<Vec<Line>, SpecError> {
        let mut out = vec![];
        for (sensor, s) in [(Sensor::Gyro, &self.gyro), (Sensor::Accel, &self.accel)] {
            if let Some(s) = s {
                out.extend(s.lines(sensor)?);
            }
        }
        if out.is_empty() {
            return Err(SpecError::Nothing);
        }
        Ok(out)
    }

    /// The Allan deviation the spec's values imply for a sensor (native units of `u`, at τ in
    /// s), from its N, B (as σ_min = 0.6643 B, or B itself for `ieee_b`) and K lines, typical
    /// values where given, else the maxima: √(N²/τ + (0.6643 B)² + K²τ/3). None without an N
    /// line. The flat floor is where IEEE 952 places B's 0.6643 B plateau.
    pub fn implied_adev(&self, u: Unit) -> Option<impl Fn(f64) -> f64 + use<>> {
        let lines = self.lines().ok()?;
        let si = u.to_si();
        let get = |t: Term| {
            lines
                .iter()
                .find(|l| l.sensor == u.sensor() && l.quantity.term() == t)
                .and_then(|l| {
                    let v = l.typ.or(l.max)? * l.to_si / si;
                    Some(match (t, l.convention) {
                        (Term::B, Convention::IeeeB) => v,
                        (Term::B, Convention::AllanMinimum) => v / BIAS_INSTABILITY_FACTOR,
                        _ => v,
                    })
                })
        };
        let n = get(Term::N)?;
        let b = get(Term::B).unwrap_or(0.0);
        let k = get(Term::K).unwrap_or(0.0);
        Some(move |tau: f64| {
            (n * n / tau + (BIAS_INSTABILITY_FACTOR * b).powi(2) + k * k * tau / 3.0).sqrt()
        })
    }
}

/// Where the compared values come from.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum From {
    /// IEEE 952's read-off: N at τ = 1 s, σ_min, K at τ = 3 s
    #[default]
    Slopes,
    /// the five-term fit's N, B (σ_min as 0.6643 B), K
    Fit,
}

impl From {
    /// What the compared values are, for a report or a table's caption.
    pub fn describe(self) -> &'static str {
        match self {
            From::Slopes => "IEEE 952 read-off (N at τ = 1 s, σ_min, K at τ = 3 s)",
            From::Fit => "the five-term fit (N, σ_min as 0.6643 B, K)",
        }
    }
}

impl std::str::FromStr for From {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "slopes" => Ok(From::Slopes),
            "fit" => Ok(From::Fit),
            o => Err(format!("'{o}': expected slopes or fit")),
        }
    }
}

impl std::fmt::Display for From {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            From::Slopes => "slopes",
            From::Fit => "fit",
        })
    }
}

/// A check's outcome.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    /// against a typical value: a ratio, no verdict
    Info,
    Pass,
    Marginal,
    Unresolved,
    Fail,
}

impl Verdict {
    pub fn name(self) -> &'static str {
        match self {
            Verdict::Info => "info",
            Verdict::Pass => "pass",
            Verdict::Marginal => "marginal",
            Verdict::Unresolved => "unresolved",
            Verdict::Fail => "fail",
        }
    }

    /// The process exit code of an overall verdict: 0 pass (or information only), 1 fail, 3
    /// marginal or unresolved (2 stays the data errors').
    pub fn exit_code(self) -> i32 {
        match self {
            Verdict::Info | Verdict::Pass => 0,
            Verdict::Fail => 1,
            Verdict::Marginal | Verdict::Unresolved => 3,
        }
    }
}

/// One term of one axis against one limit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Check {
    /// the spec's line (`angle_random_walk`, …)
    pub term: Quantity,
    /// the measured value and its 68 % interval, in the spec's unit
    pub measured: Option<f64>,
    pub lo: Option<f64>,
    pub hi: Option<f64>,
    pub limit: f64,
    pub kind: LimitKind,
    pub unit: String,
    pub verdict: Verdict,
    /// (limit − measured)/limit in % for a max (positive: below the limit); measured/typ in % for
    /// a typ
    pub margin_pct: Option<f64>,
    /// what was compared and how, or why it is unresolved
    pub rule: String,
    /// why the value could not be judged, if it could not (the rule says it in words); with a
    /// `typ` limit the check is still informational
    #[serde(skip)]
    pub unresolved: Option<Unresolved>,
}

/// Why a check could not be judged.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Unresolved {
    /// the estimate has no value or interval, or lies where the curve does not resolve it
    Estimate,
    /// the log moves: its noise terms describe the motion
    Motion,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum LimitKind {
    Max,
    Typ,
}

/// The estimate a line is compared with, its interval and the reason it cannot be used (if so).
fn measured(c: &ChannelReport, line: &Line, from: From) -> (Option<TermEstimate>, String) {
    let t = line.quantity.term();
    let n = &c.noise;
    match from {
        From::Slopes => {
            let e = n.slopes.terms.get(t).cloned();
            let what = match t {
                Term::N => "slope read-off at τ = 1 s".to_string(),
                Term::K => "slope read-off at τ = 3 s".to_string(),
                _ => match line.convention {
                    Convention::AllanMinimum => "σ_min, the Allan deviation's minimum".into(),
                    Convention::IeeeB => "B = σ_min/0.6643 (IEEE 952)".into(),
                },
            };
            (e, what)
        }
        From::Fit => (
            n.fit.as_ref().and_then(|f| f.get(t)).cloned(),
            match (t, line.convention) {
                (Term::B, Convention::AllanMinimum) => {
                    "five-term fit's B as σ_min = 0.6643 B".into()
                }
                _ => format!("five-term fit's {}", t.name()),
            },
        ),
    }
}

/// Why an estimate cannot be judged, if it cannot.
fn unresolved_reason(e: &TermEstimate) -> Option<String> {
    if e.value.is_none() {
        return Some(
            e.warnings
                .first()
                .map_or_else(|| "no value".into(), |w| w.text.clone()),
        );
    }
    if e.lo.is_none() || e.hi.is_none() {
        return Some("no interval for the value".into());
    }
    e.warnings
        .iter()
        .find(|w| w.kind.unresolves())
        .map(|w| w.text.clone())
}

/// The checks of one analysed axis against the spec's lines of its sensor.
pub fn check_channel(c: &ChannelReport, unit: Unit, lines: &[Line], from: From) -> Vec<Check> {
    let si = unit.to_si();
    lines
        .iter()
        .filter(|l| l.sensor == unit.sensor())
        .flat_map(|l| {
            let (est, what) = measured(c, l, from);
            // native → the spec's unit (σ_min is 0.6643 B for the allan_minimum convention)
            let b_factor =
                if l.quantity.term() == Term::B && l.convention == Convention::AllanMinimum {
                    BIAS_INSTABILITY_FACTOR
                } else {
                    1.0
                };
            let conv = |v: Option<f64>| v.map(|v| v * b_factor * si / l.to_si);
            let reason = match &est {
                Some(e) => unresolved_reason(e),
                None => Some("not estimated".into()),
            };
            let (m, lo, hi) = match &est {
                Some(e) => (conv(e.value), conv(e.lo), conv(e.hi)),
                None => (None, None, None),
            };
            let limits = [(LimitKind::Max, l.max), (LimitKind::Typ, l.typ)];
            limits
                .into_iter()
                .filter_map(|(k, v)| v.map(|v| (k, v)))
                .map(|(kind, limit)| {
                    let (verdict, margin, rule) = match (kind, &reason, m, lo, hi) {
                        (LimitKind::Typ, _, Some(m), _, _) => (
                            Verdict::Info,
                            Some(100.0 * m / limit),
                            format!(
                                "{what}: {:.0} % of the typical value (informational){}",
                                100.0 * m / limit,
                                reason
                                    .as_ref()
                                    .map(|r| format!("; unresolved: {r}"))
                                    .unwrap_or_default()
                            ),
                        ),
                        (_, Some(r), _, _, _) => (
                            Verdict::Unresolved,
                            None,
                            format!("{what}: unresolved: {r}"),
                        ),
                        (LimitKind::Max, None, Some(m), Some(lo), Some(hi)) => {
                            let margin = 100.0 * (limit - m) / limit;
                            let v = if hi < limit {
                                Verdict::Pass
                            } else if lo > limit {
                                Verdict::Fail
                            } else {
                                Verdict::Marginal
                            };
                            let how = match v {
                                Verdict::Pass => "the 68 % interval's upper end is below the limit",
                                Verdict::Fail => "the 68 % interval's lower end is above the limit",
                                _ => "the 68 % interval straddles the limit",
                            };
                            (v, Some(margin), format!("{what}: {how}"))
                        }
                        _ => (Verdict::Unresolved, None, format!("{what}: no value")),
                    };
                    Check {
                        term: l.quantity,
                        measured: m,
                        lo,
                        hi,
                        limit,
                        kind,
                        unit: l.unit.clone(),
                        verdict,
                        margin_pct: margin,
                        rule,
                        unresolved: reason.as_ref().map(|_| Unresolved::Estimate),
                    }
                })
                .collect::<Vec<_>>()
        })
        .collect()
}

/// The overall verdict of many checks: the worst of the `max` checks (and of any check left
/// unresolved by motion); information only when the spec has no `max`.
pub fn overall(checks: &[Check]) -> Verdict {
    checks
        .iter()
        .filter(|c| c.kind == LimitKind::Max || c.unresolved == Some(Unresolved::Motion))
        .map(|c| c.verdict)
        .max()
        .unwrap_or(Verdict::Info)
}

/// A commented spec to fill in (`gyrolab check --spec-template`).
pub fn spec_template() -> &'static str {
    SPEC_TEMPLATE
}

const SPEC_TEMPLATE: &str = r#"# gyrolab datasheet spec. Every line is optional; give typ, max or both.
# A `max` is a limit: pass, fail or marginal from the measured 68 % interval.
# A `typ` is informational: the measured value as a % of it, no verdict.
part = "MY-IMU-1"
source = "Vendor MY-IMU-1 data sheet, Rev. A, Table 1"

[gyro.angle_random_walk]        # IEEE 952's N; units deg/sqrt(h), deg/sqrt(s), rad/sqrt(s), rad/sqrt(h)
unit = "deg/sqrt(h)"
typ = 0.2
max = 0.3

# or, instead of angle_random_walk (both describe N):
# [gyro.rate_noise_density]     # deg/s/sqrt(Hz), deg/h/sqrt(Hz), mdeg/s/sqrt(Hz), rad/s/sqrt(Hz)
# unit = "deg/s/sqrt(Hz)"
# sided = "one"                 # "one": the usual datasheet density, N = value/sqrt(2);
#                               # "two": IEEE 952's N and Kalibr's noise_density, N = value
# typ = 0.004

[gyro.bias_stability]           # deg/h, deg/s, mdeg/s, rad/s
unit = "deg/h"
convention = "allan_minimum"    # the Allan deviation's minimum (datasheets); "ieee_b": sigma_min/0.6643
typ = 3.0

[gyro.rate_random_walk]         # K: deg/h/sqrt(h), deg/s/sqrt(s), rad/s/sqrt(s), rad/s^2/sqrt(Hz) (Kalibr)
unit = "deg/h/sqrt(h)"
max = 30.0

[accel.velocity_random_walk]    # N: m/s/sqrt(h), m/s/sqrt(s), ft/s/sqrt(h)
unit = "m/s/sqrt(h)"
typ = 0.03

# [accel.noise_density]         # ug/sqrt(Hz), mg/sqrt(Hz), m/s^2/sqrt(Hz); needs sided
# unit = "ug/sqrt(Hz)"
# sided = "one"
# typ = 60

[accel.bias_stability]          # mg, ug, m/s^2
unit = "ug"
typ = 20
"#;

/// One axis's checks.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ChannelChecks {
    pub name: String,
    pub units: Unit,
    pub checks: Vec<Check>,
    pub verdict: Verdict,
}

/// What `gyrolab check --json` prints.
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct CheckReport {
    pub input: crate::core::noise::MultiInput,
    pub spec: Spec,
    pub from: From,
    pub channels: Vec<ChannelChecks>,
    pub verdict: Verdict,
    /// what the verdict rests on: how many limits, or why nothing was checked, judged or limited
    pub verdict_note: String,
    pub warnings: Vec<String>,
}

/// Every axis of `rep` against the lines of its sensor; axes of a sensor the spec has no lines
/// for are left out, and said so.
pub fn check(
    rep: &crate::core::noise::MultiReport,
    spec: &Spec,
    from: From,
) -> Result<CheckReport, SpecError> {
    let lines = spec.lines()?;
    let mut warnings = vec![];
    let mut channels = vec![];
    // a moving log says nothing about the datasheet: every check unresolved, with the reason
    let moving = rep.motion();
    warnings.extend(moving.clone());
    for c in &rep.channels {
        let u = c.units;
        if !lines.iter().any(|l| l.sensor == u.sensor()) {
            warnings.push(format!(
                "{}: the spec has no {} lines; not checked",
                c.name,
                u.sensor().name()
            ));
            continue;
        }
        let mut checks = check_channel(c, u, &lines, from);
        if let Some(m) = &moving {
            for k in &mut checks {
                k.verdict = Verdict::Unresolved;
                k.margin_pct = None;
                k.rule = format!("unresolved: {m}");
                k.unresolved = Some(Unresolved::Motion);
            }
        }
        let verdict = overall(&checks);
        channels.push(ChannelChecks {
            name: c.name.clone(),
            units: c.units,
            checks,
            verdict,
        });
    }
    if channels.is_empty() {
        warnings.push("no axis of the log matches a sensor of the spec".into());
    }
    let all: Vec<Check> = channels.iter().flat_map(|c| c.checks.clone()).collect();
    let (verdict, verdict_note) = report_verdict(rep, &lines, &all);
    Ok(CheckReport {
        input: rep.input.clone(),
        spec: spec.clone(),
        from,
        verdict,
        verdict_note,
        channels,
        warnings,
    })
}

/// The report's verdict and what it means. A check never passes what it did not check: no
/// axis of the log matching a sensor of the spec, or no limit that could be judged, is
/// `Unresolved` (exit 3) with the reason; a spec of typical values only is `Info` and says that
/// nothing was limited.
fn report_verdict(
    rep: &crate::core::noise::MultiReport,
    lines: &[Line],
    all: &[Check],
) -> (Verdict, String) {
    if all.is_empty() {
        let names = |mut v: Vec<&'static str>| {
            v.sort_unstable();
            v.dedup();
            v.join(" and ")
        };
        let log = names(
            rep.channels
                .iter()
                .map(|c| c.units.sensor().name())
                .collect(),
        );
        let spec = names(lines.iter().map(|l| l.sensor.name()).collect());
        return (
            Verdict::Unresolved,
            format!("nothing was checked: the log has {log} axes, the spec only {spec} lines"),
        );
    }
    let judged = |c: &&Check| c.unresolved.is_none() && c.measured.is_some();
    if !all.iter().any(|c| judged(&c)) {
        return (
            Verdict::Unresolved,
            format!(
                "nothing was judged: every one of the {} limits is unresolved",
                all.len()
            ),
        );
    }
    let verdict = overall(all);
    let maxes = all.iter().filter(|c| c.kind == LimitKind::Max).count();
    let note = if maxes == 0 {
        format!(
            "nothing was limited: the spec has typical values only; {} measured values are shown as % of typ",
            all.iter().filter(judged).count()
        )
    } else {
        let unresolved = all
            .iter()
            .filter(|c| c.kind == LimitKind::Max && c.verdict == Verdict::Unresolved)
            .count();
        match unresolved {
            0 => format!("the worst of {maxes} limits"),
            u => format!("the worst of {maxes} limits, {u} of them unresolved"),
        }
    };
    (verdict, note)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::noise::fit::{Caveat, CaveatKind};

    /// An estimate with a value and an interval is judged unless a caveat of a kind that
    /// unresolves it is attached; the reason given is that caveat's sentence.
    #[test]
    fn the_kind_of_a_caveat_decides_whether_an_estimate_is_judged() {
        let judged = |kind: Option<CaveatKind>| {
            let mut e = TermEstimate::exact(Term::B, 1.0, Unit::DegPerS);
            e.warnings.push("a note first".into());
            if let Some(k) = kind {
                e.warnings.push(Caveat::new(k, "the reason"));
            }
            unresolved_reason(&e)
        };
        assert_eq!(judged(None), None);
        assert_eq!(judged(Some(CaveatKind::Note)), None);
        for k in [
            CaveatKind::NotFound,
            CaveatKind::NoSlope,
            CaveatKind::Extrapolated,
            CaveatKind::RangeEnd,
        ] {
            assert_eq!(judged(Some(k)).as_deref(), Some("the reason"), "{k:?}");
        }
        let mut none = TermEstimate::new(Term::B, None, None, None, Unit::DegPerS);
        assert_eq!(unresolved_reason(&none).as_deref(), Some("no value"));
        none.warnings
            .push("fewer than 2 points on the curve".into());
        assert_eq!(
            unresolved_reason(&none).as_deref(),
            Some("fewer than 2 points on the curve")
        );
    }
}
