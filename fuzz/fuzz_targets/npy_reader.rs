//! Arbitrary bytes as a .npy file: must load or fail with an error, never panic, and never
//! allocate what a header claims before checking it against the file's size.
#![no_main]
use gyrolab::core::log::{self, ColumnSel, LoadOptions};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let p = std::env::temp_dir().join(format!("gyrolab-fuzz-{}.npy", std::process::id()));
    if std::fs::write(&p, data).is_err() {
        return;
    }
    for col in [None, Some(ColumnSel::Index(1))] {
        let _ = log::load(
            &p,
            &LoadOptions {
                rate_hz: Some(10.0),
                column: col,
                ..Default::default()
            },
        );
    }
});
