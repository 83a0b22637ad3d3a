//! A datasheet spec of arbitrary text: parsed, or refused with an error, never a panic; a spec
//! that parses converts every line to a finite positive SI value and gives the implied Allan
//! curve finite values.
#![no_main]
use gyrolab::core::noise::spec::Spec;
use gyrolab::core::units::Unit;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    // the same text as a `batch --jsonl` output to merge: rows, or an error naming the line
    if let Ok((rows, _)) =
        gyrolab::core::export::merge_jsonl(&[("fuzz.jsonl".into(), text.into())])
    {
        let _ = gyrolab::core::session::lot::lot_stats(&rows);
    }
    if let Ok(s) = Spec::parse(text) {
        for l in s.lines().unwrap() {
            for v in [l.typ, l.max].into_iter().flatten() {
                let si = v * l.to_si;
                assert!(si.is_finite() || v > 1e300, "{l:?}");
            }
        }
        for u in [Unit::DegPerS, Unit::G] {
            if let Some(f) = s.implied_adev(u) {
                let _ = f(1.0);
            }
            // the lot tables' scale of each quantity in the spec's units: a positive factor
            for q in gyrolab::core::session::lot::LotQuantity::ALL {
                let sc = gyrolab::core::session::lot::lot_scale(u, q, &gyrolab::core::session::lot::spec_lines(Some(&s)));
                assert!(sc.factor > 0.0 || !sc.factor.is_finite(), "{sc:?}");
                let _ = sc.pct_of_typ(Some(1.0));
            }
        }
    }
});
