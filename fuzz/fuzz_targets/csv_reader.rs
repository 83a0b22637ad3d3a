//! Arbitrary bytes as a CSV log (plain or, with the gzip magic, compressed): must load or fail
//! with an error, never panic or hang; so must reading all its axes in one pass.
#![no_main]
use gyrolab::core::log::{self, LoadOptions};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let p = std::env::temp_dir().join(format!("gyrolab-fuzz-{}.csv", std::process::id()));
    if std::fs::write(&p, data).is_err() {
        return;
    }
    for opts in [
        LoadOptions::default(),
        LoadOptions {
            rate_hz: Some(100.0),
            ..Default::default()
        },
    ] {
        if let Ok(s) = log::load(&p, &opts) {
            assert!(s.samples.iter().all(|v| v.is_finite()));
            assert!(s.rate_hz.is_finite() && s.rate_hz > 0.0);
        }
        // every axis in one pass
        if let Ok(v) = log::load_channels(&p, &opts, &log::ChannelSel::All) {
            assert!(v.iter().all(|s| s.samples.iter().all(|x| x.is_finite())));
        }
    }
});
