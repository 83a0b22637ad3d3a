//! How often the slope read-off's rules speak on logs that are exactly the five-term model:
//! `cargo run --release --example readoff_rules [SEEDS]` (default 50).
//!
//! Per seed, a 1 h log at 100 Hz of the bundled sample's terms (Q, N, B, K, R), and one of
//! N alone, analysed as `gyrolab allan` does. Counts, per term: the read-off left unresolved
//! (no region on its side of the minimum), a stray slope reported elsewhere, and the sentence
//! that the read-off and the fit disagree (each interval's half-width doubled, and more than
//! `DISAGREEMENT_RATIO` apart). On these logs the last two are false alarms.
#![allow(clippy::unwrap_used)]
use gyrolab::core::log::Series;
use gyrolab::core::noise::fit::CaveatKind;
use gyrolab::core::noise::{AllanSettings, allan_report};
use gyrolab::core::simulate::{SimSpec, sample_spec, simulate};
use gyrolab::core::units::{Term, Terms};

fn main() {
    let seeds: u64 = std::env::args()
        .nth(1)
        .map(|a| a.parse().unwrap())
        .unwrap_or(50);
    let cases = [
        ("sample's five terms", sample_spec().terms),
        ("N alone", Terms::default().with(Term::N, 0.005)),
    ];
    for (name, terms) in cases {
        let mut counts = std::collections::BTreeMap::<(Term, &str), u32>::new();
        for seed in 0..seeds {
            let spec = SimSpec {
                duration_s: 3600.0,
                terms,
                bias: 0.0,
                seed,
                ..sample_spec()
            };
            let s = Series {
                samples: simulate(&spec).unwrap().samples,
                rate_hz: spec.rate_hz,
                units: spec.units,
                source: "sim".into(),
                column: "rate".into(),
                topic: None,
                source_info: None,
                warnings: vec![],
                segments: Default::default(),
                clock: None,
            };
            let r = allan_report(&s, &AllanSettings::default()).unwrap();
            for e in r.noise.slopes.terms.iter() {
                let mut count = |what| *counts.entry((e.term, what)).or_default() += 1;
                if e.value.is_none() {
                    count("unresolved");
                }
                if e.warnings
                    .iter()
                    .any(|w| w.kind == CaveatKind::Note && w.text.contains("disagree"))
                {
                    count("disagrees with the fit");
                }
                if e.warnings
                    .iter()
                    .any(|w| w.kind == CaveatKind::Note && w.text.contains("stretch"))
                {
                    count("stray slope reported");
                }
            }
        }
        println!("{name}, {seeds} seeds of 1 h at 100 Hz:");
        for ((t, what), n) in &counts {
            println!("  {t}: {what} in {n}/{seeds}");
        }
    }
}
