//! Kalibr's IMU file (`imu.yaml`, <https://github.com/ethz-asl/kalibr/wiki/IMU-Noise-Model>):
//! the continuous-time white-noise densities and random walks of the gyro and the accelerometer
//! in SI units, with the topic and the rate.
//!
//! Kalibr's noise density is the white-noise term N (σ of the Allan deviation at τ = 1 s, in
//! unit/√Hz) and its random walk the rate random walk K (the +1/2 slope read at τ = 3 s, in
//! unit·√Hz). By default both come from the slope read-off (as allan_variance_ros does); `Fit`
//! takes them from the five-term fit. One value per sensor: the worst (largest) axis unless an
//! axis is named.

use crate::core::noise::ChannelReport;
use crate::core::noise::MultiReport;
use crate::core::noise::fit::TermEstimate;
use crate::core::units::{Sensor, Term, sig};
use serde::{Deserialize, Serialize};

/// Where the values come from.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum KalibrFrom {
    /// IEEE 952 slope read-off: N at τ = 1 s on the −1/2 line, K at τ = 3 s on the +1/2 line
    #[default]
    Slopes,
    /// the five-term least-squares fit
    Fit,
}

impl std::fmt::Display for KalibrFrom {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            KalibrFrom::Slopes => "slopes",
            KalibrFrom::Fit => "fit",
        })
    }
}

impl std::str::FromStr for KalibrFrom {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "slopes" | "slope" => Ok(KalibrFrom::Slopes),
            "fit" => Ok(KalibrFrom::Fit),
            o => Err(format!("unknown source '{o}': expected slopes or fit")),
        }
    }
}

/// A log that cannot give Kalibr's file (the message names what is missing).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct KalibrError(pub String);

/// One value of the file and how it was obtained.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct KalibrValue {
    pub key: &'static str,
    /// what the file says (SI): the measured value (or its bound) times the inflation factor
    pub value: f64,
    /// the measured value and its 68 % interval (SI), before inflation (no interval for a bound)
    pub measured: f64,
    pub lo: Option<f64>,
    pub hi: Option<f64>,
    pub unit: &'static str,
    pub axis: String,
    pub how: String,
}

/// The factor Kalibr's values are multiplied by for what the static model leaves out (a moving
/// platform's vibration, temperature, unmodelled errors): 1 writes the measured values.
/// Kalibr's wiki and its users inflate by hand, often 10× or more.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, schemars::JsonSchema)]
pub struct Inflate(f64);

impl Default for Inflate {
    fn default() -> Self {
        Inflate(1.0)
    }
}

impl Inflate {
    /// A factor F ≥ 1 (finite); a factor below 1 would claim a sensor better than measured.
    pub fn new(f: f64) -> Result<Self, KalibrError> {
        if f.is_finite() && f >= 1.0 {
            Ok(Inflate(f))
        } else {
            Err(KalibrError(format!(
                "inflation factor {f}: it must be a finite number ≥ 1 (1 writes the measured values)"
            )))
        }
    }
    pub fn factor(self) -> f64 {
        self.0
    }
}

impl std::str::FromStr for Inflate {
    type Err = KalibrError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let f: f64 = s
            .trim()
            .parse()
            .map_err(|_| KalibrError(format!("inflation factor '{s}': not a number")))?;
        Inflate::new(f)
    }
}

impl std::fmt::Display for Inflate {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.0)
    }
}

/// The file's contents.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct KalibrImu {
    pub rostopic: String,
    pub update_rate: f64,
    /// the analysed log's length (s) and sample count
    pub log_duration_s: f64,
    pub samples: usize,
    /// the factor every value was multiplied by
    pub inflate: Inflate,
    pub values: Vec<KalibrValue>,
    pub notes: Vec<String>,
}

/// The term a per-axis table shows for `from`: the fit's where asked for and made, else the
/// slope read-off's (the window's axes table; Kalibr's own choice, which also needs the SI
/// value, is [`kalibr_imu`]'s).
pub fn axis_term(c: &ChannelReport, term: Term, from: KalibrFrom) -> Option<&TermEstimate> {
    let fitted = c.noise.fit.as_ref().and_then(|f| f.get(term));
    match (from, fitted) {
        (KalibrFrom::Fit, Some(e)) => Some(e),
        _ => c.noise.slopes.terms.get(term),
    }
}

/// Where a Kalibr value comes from: the estimate, the value used (native units; a bound for
/// a term the log does not resolve) and how it was obtained.
struct Pick<'a> {
    e: &'a TermEstimate,
    value: f64,
    bound: bool,
    how: String,
}

fn estimate(c: &ChannelReport, term: Term, from: KalibrFrom) -> Option<Pick<'_>> {
    let slope = c.noise.slopes.terms.get(term)?;
    let fit = c.noise.fit.as_ref().and_then(|f| f.get(term));
    let (curve, fit_name) = match c.noise.terms_from {
        Some(e) => (
            format!("the {} curve", e.name()),
            format!("fit to the {} curve", e.name()),
        ),
        None => (
            "the Allan curve (OADEV)".to_string(),
            "five-term fit to the Allan curve (OADEV)".to_string(),
        ),
    };
    let slope_how = format!(
        "slope read-off of {curve}: the {} line at tau = {} s",
        if term == Term::N { "-1/2" } else { "+1/2" },
        crate::core::units::sig(slope.read_tau_s, 4)
    );
    let fit_how = format!("{fit_name}, least squares");
    let bound_how = |what: &str| {
        format!(
            "not resolved by the log: the upper bound {what} sets, a conservative value (record longer to measure it)"
        )
    };
    let (first, second) = match from {
        KalibrFrom::Slopes => (
            (Some(slope), slope_how.clone(), curve.clone()),
            (
                fit,
                format!("{fit_how} (no slope region to read)"),
                format!("the {fit_name}"),
            ),
        ),
        KalibrFrom::Fit => (
            (fit, fit_how.clone(), format!("the {fit_name}")),
            (
                Some(slope),
                format!("{slope_how} (the fit has no value)"),
                curve.clone(),
            ),
        ),
    };
    // a value where an estimate has one; else its bound (never 0: Kalibr needs a positive
    // value) where the log does not resolve the term
    let both = [first, second];
    let value = both.iter().find_map(|(e, how, _)| {
        let e = (*e)?;
        e.value.filter(|v| *v > 0.0).map(|v| Pick {
            e,
            value: v,
            bound: false,
            how: how.clone(),
        })
    });
    value.or_else(|| {
        both.iter().find_map(|(e, _, what)| {
            let e = (*e)?;
            e.hi.filter(|v| *v > 0.0).map(|b| Pick {
                e,
                value: b,
                bound: true,
                how: bound_how(what),
            })
        })
    })
}

/// Builds the file from a multi-channel report: `rostopic` (None: the log's ROS topic, or
/// `/imu0` for other logs, noted); `axis` names one channel per sensor (e.g. `x`, or `gyro_x`);
/// None takes the largest value over the axes; every value is multiplied by `inflate`.
pub fn kalibr_imu(
    rep: &MultiReport,
    rostopic: Option<&str>,
    from: KalibrFrom,
    axis: Option<&str>,
    inflate: Inflate,
) -> Result<KalibrImu, KalibrError> {
    let (mut duration, mut samples) = (0.0f64, 0usize);
    let mut values = Vec::new();
    let mut notes = Vec::new();
    let rostopic = match (rostopic, &rep.input.topic) {
        (Some(t), _) => t.to_string(),
        (None, Some(t)) if t.starts_with('/') => t.clone(),
        (None, _) => {
            notes.push(
                "rostopic: /imu0 is a placeholder (the log is not a ROS log): set the topic your bags use"
                    .into(),
            );
            "/imu0".into()
        }
    };
    let mut rate = None;
    for sensor in [Sensor::Gyro, Sensor::Accel] {
        let chans: Vec<&ChannelReport> = rep
            .channels
            .iter()
            .filter(|c| c.sensor == sensor)
            .filter(|c| match axis {
                None => true,
                Some(a) => {
                    c.name == a
                        || (a.len() == 1 && crate::core::log::axis_of(&c.name) == a.chars().next())
                }
            })
            .collect();
        if chans.is_empty() {
            return Err(KalibrError(format!(
                "Kalibr's IMU file needs {} channels{}; the log gives: {}",
                sensor.name(),
                axis.map(|a| format!(" (axis '{a}')")).unwrap_or_default(),
                rep.channels
                    .iter()
                    .map(|c| c.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }
        rate = rate.or(chans.first().map(|c| c.rate_hz));
        for term in [Term::N, Term::K] {
            let (key, unit) = term
                .kalibr_for(sensor)
                .ok_or_else(|| KalibrError("no Kalibr key".into()))?;
            let mut best: Option<(f64, &ChannelReport, Pick)> = None;
            for c in &chans {
                let Some(p) = estimate(c, term, from) else {
                    continue;
                };
                let Some(v) = term.to_kalibr(p.value, c.units) else {
                    continue;
                };
                if best.as_ref().is_none_or(|b| v > b.0) {
                    best = Some((v, c, p));
                }
            }
            let Some((v, c, p)) = best else {
                return Err(KalibrError(format!(
                    "no {} {} could be obtained on any {} axis (see the Allan report's warnings)",
                    term.long_name_for(sensor),
                    term,
                    sensor.name()
                )));
            };
            let axis_note = if axis.is_some() || chans.len() == 1 {
                c.name.clone()
            } else {
                format!("{} (the largest of {})", c.name, chans.len())
            };
            for w in &p.e.warnings {
                notes.push(format!("{key} ({}): {}", c.name, w.text));
            }
            let si = |x: Option<f64>| x.and_then(|x| term.to_kalibr(x, c.units));
            let (lo, hi) = if p.bound {
                (None, None)
            } else {
                (si(p.e.lo), si(p.e.hi))
            };
            duration = duration.max(c.samples as f64 / c.rate_hz);
            samples = samples.max(c.samples);
            values.push(KalibrValue {
                key,
                value: v * inflate.factor(),
                measured: v,
                lo,
                hi,
                unit,
                axis: axis_note,
                how: p.how,
            });
        }
    }
    Ok(KalibrImu {
        rostopic,
        update_rate: rate.unwrap_or(0.0),
        log_duration_s: duration,
        samples,
        inflate,
        values,
        notes,
    })
}

impl KalibrImu {
    /// The YAML text, with a comment header saying how each value was obtained.
    pub fn to_yaml(&self, source: &str) -> String {
        let mut s = String::new();
        s.push_str("# Kalibr IMU noise parameters (https://github.com/ethz-asl/kalibr/wiki/IMU-Noise-Model)\n");
        s.push_str(&format!(
            "# written by gyrolab {} from {source}\n",
            env!("CARGO_PKG_VERSION")
        ));
        s.push_str(
            "# noise_density = white-noise term N (unit/sqrt(Hz)); random_walk = random-walk term K\n",
        );
        s.push_str(&format!(
            "# (unit*sqrt(Hz)); SI units (rad, m, s), from a static log of {} s ({} samples at {} Hz).\n",
            sig(self.log_duration_s, 4),
            self.samples,
            sig(self.update_rate, 6)
        ));
        if self.inflate.factor() == 1.0 {
            s.push_str("# These are the measured static-bench values, not inflated; Kalibr's wiki advises\n");
            s.push_str("# inflating them for a moving platform (gyrolab kalibr --inflate F).\n");
        } else {
            s.push_str(&format!(
                "# Every value below is {} x the measured one (--inflate {}), for what the static\n",
                self.inflate, self.inflate
            ));
            s.push_str("# model leaves out; the measured values are in the comments.\n");
        }
        s.push_str("# How each value was obtained (the measured value and its 68 % interval):\n");
        for v in &self.values {
            let interval = match (v.lo, v.hi) {
                (Some(lo), Some(hi)) => format!(" [{}, {}] at 68 %", sig(lo, 4), sig(hi, 4)),
                _ => " (a bound, no interval)".to_string(),
            };
            s.push_str(&format!(
                "#   {}: measured {} {}{interval}, axis {}, {}\n",
                v.key,
                sig(v.measured, 6),
                v.unit,
                v.axis,
                v.how
            ));
        }
        for n in &self.notes {
            s.push_str(&format!("#   note: {}\n", n.replace('\n', " ")));
        }
        s.push_str(&format!("rostopic: {}\n", yaml_str(&self.rostopic)));
        s.push_str(&format!("update_rate: {}\n", sig(self.update_rate, 6)));
        for v in &self.values {
            s.push_str(&format!("{}: {:e}\n", v.key, v.value));
        }
        s
    }
}

/// A YAML scalar: plain where safe, else double-quoted.
fn yaml_str(s: &str) -> String {
    let plain = !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "/_-.".contains(c));
    if plain {
        s.to_string()
    } else {
        format!("{:?}", s)
    }
}
