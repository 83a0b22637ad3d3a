//! How often `gyrolab check` passes, fails or calls marginal a unit whose true N equals its
//! datasheet limit, against the log's length (20 seeds each; white noise at 100 Hz):
//! `cargo run --release --example check_split`.
use gyrolab::core::log::Series;
use gyrolab::core::noise::AllanSettings;
use gyrolab::core::noise::channels_report;
use gyrolab::core::noise::spec::{self, Spec};
use gyrolab::core::simulate::{SimSpec, simulate};
use gyrolab::core::units::Unit;
use gyrolab::core::units::{Term, Terms};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let limit = 0.3;
    let sp = Spec::parse(&format!(
        "part = \"sim\"\nsource = \"example\"\n[gyro.angle_random_walk]\nunit = \"deg/sqrt(h)\"\nmax = {limit}\n"
    ))?;
    for hours in [0.25, 0.5, 1.0, 2.0, 8.0] {
        for factor in [0.95, 1.0, 1.05] {
            let mut counts = std::collections::BTreeMap::new();
            let mut width = 0.0;
            for seed in 0..20 {
                let y = simulate(&SimSpec {
                    rate_hz: 100.0,
                    duration_s: hours * 3600.0,
                    units: Unit::DegPerS,
                    terms: Terms::default()
                        .with(Term::Q, 0.0)
                        .with(Term::N, factor * limit / 60.0)
                        .with(Term::B, 0.0)
                        .with(Term::K, 0.0)
                        .with(Term::R, 0.0),
                    seed: 5000 + seed,
                    ..Default::default()
                })?
                .samples;
                let s = Series {
                    samples: y,
                    rate_hz: 100.0,
                    units: Unit::DegPerS,
                    source: "sim".into(),
                    column: "gyro".into(),
                    topic: None,
                    source_info: None,
                    warnings: vec![],
                    segments: Default::default(),
                    clock: None,
                };
                let r = spec::check(
                    &channels_report(vec![s], &AllanSettings::default())?,
                    &sp,
                    spec::From::Slopes,
                )?;
                let c = &r.channels[0].checks[0];
                width += (c.hi.unwrap_or(f64::NAN) - c.lo.unwrap_or(f64::NAN))
                    / c.measured.unwrap_or(f64::NAN)
                    / 2.0
                    / 20.0;
                *counts.entry(c.verdict.name()).or_insert(0) += 1;
            }
            println!(
                "{hours:>5} h, N = {factor:.2} × limit: {counts:?}, mean half-width of the 68 % interval {:.2} %",
                100.0 * width
            );
        }
    }
    Ok(())
}
