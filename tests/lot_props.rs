#![allow(clippy::unwrap_used)]
//! The lot's figures, table order and report on arbitrary lots (any value: NaN, ±∞, zero,
//! negative, missing; error rows; axes missing from some files): never a panic, every finite
//! dot framed, the table's order a permutation with error rows last, the report closed.

use gyrolab::core::allan::AllanPoint;
use gyrolab::core::figure::lot::{lot_curves, lot_figures, lot_strip};
use gyrolab::core::figure::{Page, figure_svg};
use gyrolab::core::session::lot::{
    AxisRow, Estimate, FileResult, LotColumn, lot_stats, lot_terms, order_by,
};
use proptest::prelude::*;

fn value() -> impl Strategy<Value = Option<f64>> {
    prop_oneof![
        Just(None),
        Just(Some(f64::NAN)),
        Just(Some(f64::INFINITY)),
        Just(Some(0.0)),
        (-1e3f64..1e3).prop_map(Some),
        (1e-12f64..1e-3).prop_map(Some),
    ]
}

fn estimate() -> impl Strategy<Value = Estimate> {
    (value(), value(), value()).prop_map(|(value, lo, hi)| Estimate { value, lo, hi })
}

fn curve() -> impl Strategy<Value = Vec<AllanPoint>> {
    prop::collection::vec((-3f64..4.0, value()), 0..12).prop_map(|v| {
        v.into_iter()
            .map(|(lt, a)| AllanPoint {
                tau: 10f64.powf(lt),
                m: 1,
                adev: a.unwrap_or(-1.0),
                adev_lo: None,
                adev_hi: None,
                terms: 1,
                edf: None,
                alpha: 0,
                jackknife: vec![],
            })
            .collect()
    })
}

fn file() -> impl Strategy<Value = FileResult> {
    (
        prop::collection::vec(
            (0usize..3, estimate(), estimate(), estimate(), curve()),
            0..3,
        ),
        any::<bool>(),
    )
        .prop_map(|(axes, broken)| FileResult {
            path: "/lot/unit.csv".into(),
            axes: if broken {
                vec![]
            } else {
                axes.into_iter()
                    .map(|(a, n, s, k, curve)| AxisRow {
                        axis: ["gyro_x", "gyro_y", "acc_x"][a].into(),
                        units: if a == 2 {
                            gyrolab::core::units::Unit::MPerS2
                        } else {
                            gyrolab::core::units::Unit::DegPerS
                        },
                        samples: 10,
                        kept_s: 1.0,
                        n,
                        sigma_min: s,
                        b: s,
                        k,
                        check: None,
                        curve,
                    })
                    .collect()
            },
            error: broken.then(|| "broken <file> & co".into()),
            verdict: None,
        })
}

/// Every drawn coordinate is finite.
fn finite(f: &gyrolab::core::figure::Figure) -> bool {
    f.items
        .iter()
        .flat_map(|i| i.points())
        .all(|p| p[0].is_finite() && p[1].is_finite())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn any_lot_draws_orders_and_reports(mut lot in prop::collection::vec(file(), 0..8)) {
        for (i, f) in lot.iter_mut().enumerate() {
            f.path = format!("/lot/unit_{i}.csv");
        }
        let stats = lot_stats(&lot);
        for t in lot_terms(&lot, &stats) {
            let fig = lot_strip(&t);
            let [y0, y1] = fig.view.1;
            prop_assert!(y0.is_finite() && y1.is_finite() && y0 < y1);
            for p in &t.points {
                prop_assert!(p.value.is_finite());
                prop_assert!(p.value >= y0 && p.value <= y1, "{} outside {:?}", p.value, fig.view.1);
            }
            prop_assert!(finite(&fig), "non-finite coordinates in {}", fig.name);
            prop_assert!(figure_svg(&fig, Page::default()).ends_with("</svg>\n"));
        }
        for axis in ["gyro_x", "gyro_y", "acc_x"] {
            if let Some(f) = lot_curves(&lot, axis, None) {
                prop_assert!(f.view.0[0] < f.view.0[1] && f.view.1[0] < f.view.1[1]);
                prop_assert!(finite(&f), "non-finite coordinates in {}", f.name);
            }
            for col in [LotColumn::File, LotColumn::N, LotColumn::SigmaMin, LotColumn::K, LotColumn::Verdict] {
                for desc in [false, true] {
                    let o = order_by(&lot, axis, col, desc);
                    let mut sorted = o.clone();
                    sorted.sort();
                    prop_assert_eq!(sorted, (0..lot.len()).collect::<Vec<_>>());
                    // error rows last
                    let first_err = o.iter().position(|&i| lot[i].error.is_some()).unwrap_or(o.len());
                    prop_assert!(o[first_err..].iter().all(|&i| lot[i].error.is_some()));
                }
            }
        }
        let _ = lot_figures(&lot, &stats, None);
        let page = gyrolab::core::export::html::lot_report(&lot, &stats, None, "test");
        prop_assert!(page.ends_with("</html>\n"));
        prop_assert!(!page.contains("<file>"), "escaped");
    }
}
