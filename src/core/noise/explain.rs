//! The guided reading of an Allan plot: for any log's Allan report, each
//! slope region named with what it means, each read-off point with one sentence on how it was
//! read, the last octaves marked where few clusters remain, and an explanation of any τ under
//! the cursor. All the text is here, so the window and `gyrolab allan --explain` say the same.

use crate::core::allan::AllanPoint;
use crate::core::noise::AllanReport;
use crate::core::units::{Term, sig};

/// Below this many cluster averages (samples / m) a point is "few clusters: wide interval": its
/// σ rests on a handful of differences (the envelope's pooled coverage starts at 8).
pub const FEW_CLUSTERS: usize = 10;

/// What a noise term is and how its slope arises, for a reader of the plot.
pub fn term_lesson(term: Term) -> &'static str {
    match term {
        Term::Q => {
            "Quantization noise: the rounding of the sensor's digital output (or of integrated angle), white in angle. Its Allan deviation falls as 1/τ (slope −1) because the rounding errors of the two cluster ends do not average away; Q is the line read at τ = √3 s."
        }
        Term::N => {
            "Angle random walk: white noise on the rate, which integrates to a random walk in angle. Averaging m independent samples divides the deviation by √m (slope −1/2); N is the −1/2 line read at τ = 1 s."
        }
        Term::B => {
            "Bias instability: flicker (1/f) noise of the bias, the floor of the curve. Longer averaging no longer helps (slope 0); B is the floor divided by √(2 ln 2/π) = 0.664."
        }
        Term::K => {
            "Rate random walk: the bias itself wanders as a random walk (white noise on the rate's derivative). Cluster means drift apart as √τ (slope +1/2); K is the +1/2 line read at τ = 3 s."
        }
        Term::R => {
            "Rate ramp: a steady drift of the rate (temperature, ageing), deterministic over the record. The difference of cluster means grows with τ (slope +1); R is the line read at τ = √2 s."
        }
    }
}

/// A τ range where one term dominates the fitted model.
#[derive(Debug, Clone, PartialEq, serde::Serialize, schemars::JsonSchema)]
pub struct RegionNote {
    pub term: Term,
    pub tau_from_s: f64,
    pub tau_to_s: f64,
    /// "N, slope −1/2: angle random walk dominates from 0.01 to 14 s"
    pub text: String,
}

/// A read-off point: where on the plot a term's value was read, and how.
#[derive(Debug, Clone, PartialEq, serde::Serialize, schemars::JsonSchema)]
pub struct ReadNote {
    pub term: Term,
    pub tau_s: f64,
    /// the deviation at that point (the line's, or the curve's minimum for B)
    pub adev: f64,
    pub text: String,
}

/// The last octaves, where few clusters remain.
#[derive(Debug, Clone, PartialEq, serde::Serialize, schemars::JsonSchema)]
pub struct FewClusters {
    /// the first τ with fewer than [`FEW_CLUSTERS`] clusters, and the last τ of the curve
    pub tau_from_s: f64,
    pub tau_to_s: f64,
    pub text: String,
}

/// The guided reading of one Allan report.
#[derive(Debug, Clone, PartialEq, serde::Serialize, schemars::JsonSchema)]
pub struct Reading {
    pub unit: String,
    pub regions: Vec<RegionNote>,
    pub readoffs: Vec<ReadNote>,
    /// the read-off's terms the curve does not resolve, each with why and its bound
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub unresolved: Vec<String>,
    pub few_clusters: Option<FewClusters>,
}

/// The reading of `report` (its Allan curve, its five-term fit's regions, its slope read-off).
pub fn reading(report: &AllanReport) -> Reading {
    let unit = report.input.units.symbol().to_string();
    let samples = report.input.samples;
    let mut regions: Vec<RegionNote> = report
        .noise
        .fit
        .iter()
        .flat_map(|f| f.iter())
        .filter(|e| e.value.is_some_and(|v| v > 0.0))
        .filter_map(|e| {
            let (a, b) = e.tau_range_s?;
            (b > a).then(|| RegionNote {
                term: e.term,
                tau_from_s: a,
                tau_to_s: b,
                text: format!(
                    "{}, slope {}: {} dominates from τ = {} s to {} s",
                    e.term.name(),
                    e.term.slope_text(),
                    e.term.long_name(),
                    sig(a, 2),
                    sig(b, 2)
                ),
            })
        })
        .collect();
    regions.sort_by(|a, b| a.tau_from_s.total_cmp(&b.tau_from_s));
    let mut readoffs = vec![];
    let mut unresolved = vec![];
    let s = &report.noise.slopes;
    for e in s.terms.iter() {
        let Some(v) = e.value else {
            if let Some(w) = e.warnings.first() {
                unresolved.push(format!("{} is not read off: {w}.", e.term.name()));
            }
            continue;
        };
        let caveat = e
            .warnings
            .first()
            .map(|w| format!(" ({w})"))
            .unwrap_or_default();
        let (tau_s, adev, how) = match e.term {
            Term::B => match (s.tau_at_min_s, s.sigma_min) {
                (Some(t), Some(m)) => (
                    t,
                    m,
                    format!(
                        "the curve's lowest point, σ = {} {unit} at τ = {} s, divided by 0.664",
                        sig(m, 3),
                        sig(t, 3)
                    ),
                ),
                _ => continue,
            },
            t => {
                let at = e.read_tau_s;
                (
                    at,
                    t.adev_line(v, at),
                    format!(
                        "the {} line through the point of nearest slope in its region {} the minimum, read at τ = {} s",
                        t.slope_text(),
                        if t == Term::N { "left of" } else { "right of" },
                        sig(at, 3)
                    ),
                )
            }
        };
        if !(tau_s > 0.0 && adev > 0.0 && adev.is_finite()) {
            continue;
        }
        let interval = match (e.lo, e.hi) {
            (Some(lo), Some(hi)) => format!(" [{}, {}] at 68 %", sig(lo, 3), sig(hi, 3)),
            _ => String::new(),
        };
        readoffs.push(ReadNote {
            term: e.term,
            tau_s,
            adev,
            text: format!(
                "{} = {} {}{interval}: {how}{caveat}.",
                e.term.name(),
                sig(v, 3),
                e.unit
            ),
        });
    }
    let pts: Vec<&AllanPoint> = report
        .allan
        .points
        .iter()
        .filter(|p| p.adev > 0.0 && p.m > 0)
        .collect();
    let few_clusters = pts
        .iter()
        .position(|p| samples / p.m < FEW_CLUSTERS)
        .map(|i| {
            let p = pts[i];
            let last = pts[pts.len() - 1];
            let spread = match (p.adev_lo, p.adev_hi) {
                (Some(lo), Some(hi)) => format!(
                    "; its 68 % interval already spans ×{}…×{} of the value",
                    sig(lo / p.adev, 2),
                    sig(hi / p.adev, 2)
                ),
                _ => String::new(),
            };
            FewClusters {
                tau_from_s: p.tau,
                tau_to_s: last.tau,
                text: format!(
                    "Few clusters, wide interval: from τ = {} s on, fewer than {FEW_CLUSTERS} averages of τ fit in the record ({} at τ = {} s){spread}. A minimum, a slope or a read-off there is the least trustworthy number on the plot.",
                    sig(p.tau, 3),
                    samples / p.m,
                    sig(p.tau, 3)
                ),
            }
        });
    Reading {
        unit,
        regions,
        readoffs,
        unresolved,
        few_clusters,
    }
}

/// What the plot says at τ (s): the nearest point with its interval and clusters, the term that
/// dominates there and what it means, and the few-clusters warning where it applies. None: no
/// point to explain.
pub fn explain_at(
    reading: &Reading,
    points: &[AllanPoint],
    samples: usize,
    tau: f64,
) -> Option<String> {
    let p = points
        .iter()
        .filter(|p| p.adev > 0.0 && p.tau > 0.0 && p.m > 0)
        .min_by(|a, b| {
            (a.tau.ln() - tau.ln())
                .abs()
                .total_cmp(&(b.tau.ln() - tau.ln()).abs())
        })?;
    let mut s = format!(
        "τ = {} s: σ = {} {}",
        sig(p.tau, 3),
        sig(p.adev, 3),
        reading.unit
    );
    if let (Some(lo), Some(hi)) = (p.adev_lo, p.adev_hi) {
        s.push_str(&format!(" [{}, {}] at 68 %", sig(lo, 3), sig(hi, 3)));
    }
    s.push_str(&format!(
        ", from {} averages of τ (m = {}).",
        samples / p.m,
        p.m
    ));
    if let Some(r) = reading
        .regions
        .iter()
        .find(|r| r.tau_from_s <= p.tau * (1.0 + 1e-9) && p.tau <= r.tau_to_s * (1.0 + 1e-9))
    {
        s.push_str(&format!(
            "\n{} dominates here. {}",
            r.term.name(),
            term_lesson(r.term)
        ));
    }
    if let Some(f) = &reading.few_clusters
        && p.tau >= f.tau_from_s
    {
        s.push_str("\nFew clusters here: the interval is wide and the point may wander.");
    }
    Some(s)
}

/// The reading as text, for `gyrolab allan --explain`.
pub fn reading_text(reading: &Reading) -> String {
    let mut s = String::from("Guided reading of the Allan plot:\n");
    if reading.regions.is_empty() {
        s.push_str("  no slope regions: the five-term fit found no dominant term\n");
    }
    for r in &reading.regions {
        s.push_str(&format!("  {}.\n    {}\n", r.text, term_lesson(r.term)));
    }
    if !reading.readoffs.is_empty() {
        s.push_str("How each term was read (IEEE 952's slope read-off):\n");
        for r in &reading.readoffs {
            s.push_str(&format!("  {}\n", r.text));
        }
    }
    for u in &reading.unresolved {
        s.push_str(&format!("  {u}\n"));
    }
    if let Some(f) = &reading.few_clusters {
        s.push_str(&format!("{}\n", f.text));
    }
    s
}
