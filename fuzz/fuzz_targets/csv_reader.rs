//! Arbitrary bytes as a CSV log (plain or, with the gzip magic, compressed): must load or fail
//! with an error, never panic or hang; so must reading all its axes in one pass, with exclusions
//! taken from the bytes' first line (`--exclude`'s syntax), and its inspection.
#![no_main]
use gyrolab::core::log::{self, LoadOptions};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let p = std::env::temp_dir().join(format!("gyrolab-fuzz-{}.csv", std::process::id()));
    if std::fs::write(&p, data).is_err() {
        return;
    }
    // the first line as an exclusion list, where it parses as one
    let first = String::from_utf8_lossy(data.split(|b| *b == b'\n').next().unwrap_or(&[]));
    let exclude: gyrolab::core::segments::Exclusions = first.parse().unwrap_or_default();
    for opts in [
        LoadOptions::default(),
        LoadOptions {
            rate_hz: Some(100.0),
            ..Default::default()
        },
        LoadOptions {
            exclude: exclude.clone(),
            quantity: log::Quantity::Angle,
            ..Default::default()
        },
    ] {
        let _ = gyrolab::core::session::inspect::inspect(&p, &opts);
        if let Ok(s) = log::load(&p, &opts) {
            assert!(s.samples.iter().all(|v| v.is_finite()));
            assert!(s.rate_hz.is_finite() && s.rate_hz > 0.0);
            // the runs cover the samples, in order, each at a later grid position
            let runs = s.runs();
            assert_eq!(runs.iter().map(|r| r.len).sum::<usize>(), s.samples.len());
            assert!(runs.windows(2).all(|w| w[1].start == w[0].start + w[0].len && w[1].at > w[0].end_at()));
            // a run's holes (dropped cells) lie inside it and add up to its count
            for r in &runs {
                let h = s.segments.holes_in(r);
                assert_eq!(h.iter().map(|h| h[1] as u64).sum::<u64>(), r.holes);
                assert!(h.iter().all(|h| h[0] > r.start && h[0] < r.start + r.len && h[1] > 0));
            }
            // and the gap-aware Allan report of them returns or refuses
            let _ = gyrolab::core::noise::allan_report(&s, &Default::default());
        }
        // every axis in one pass
        if let Ok(v) = log::load_channels(&p, &opts, &log::ChannelSel::All) {
            assert!(v.iter().all(|s| s.samples.iter().all(|x| x.is_finite())));
        }
    }
});
