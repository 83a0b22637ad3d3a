#![allow(clippy::unwrap_used)]
//! The figure models on the bundled sample: the default view frames the data, term lines are
//! drawn only where they explain the curve, the legend has no duplicates, the correlogram's
//! range is read from its values.

use gyrolab::core::figure::{
    self,
    allan::{AllanFigure, AllanLayers, allan_figure},
};
use gyrolab::core::pipeline::{self, AllanSettings};
use std::path::PathBuf;

fn sample_report() -> pipeline::AllanReport {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("sample-data/static_100hz_2h.csv.gz");
    let s = gyrolab::core::log::load(&p, &Default::default()).unwrap();
    pipeline::allan_report_owned(s, &AllanSettings::default()).unwrap()
}

/// The bundled sample's report and its Allan figure with every layer.
fn sample_figure() -> (pipeline::AllanReport, AllanFigure) {
    let r = sample_report();
    let f = allan_figure(
        &r.allan.points,
        "deg/s",
        &r.noise,
        AllanLayers::default(),
        None,
    );
    (r, f)
}

#[test]
fn the_allan_view_frames_the_curve_and_its_band() {
    let (r, f) = sample_figure();
    let pts = &r.allan.points;
    let lo = pts
        .iter()
        .filter_map(|p| p.adev_lo)
        .fold(f64::INFINITY, f64::min);
    let hi = pts.iter().filter_map(|p| p.adev_hi).fold(0.0f64, f64::max);
    let (y0, y1) = (f.view.1[0], f.view.1[1]);
    // every band point is inside the view …
    for p in pts {
        for v in [p.adev, p.adev_lo.unwrap(), p.adev_hi.unwrap()] {
            assert!(
                (y0..=y1).contains(&v.log10()),
                "{v} outside 10^[{y0}, {y1}]"
            );
        }
    }
    // … and the view lies within [min lo / 10, max hi · 10]
    assert!(y0 >= (lo / 10.0).log10() - 1e-12 && y1 <= (hi * 10.0).log10() + 1e-12);
    let share = ((hi.log10() - lo.log10()) / (y1 - y0)) * 100.0;
    eprintln!(
        "default Allan view: 10^{y0:.2} … 10^{y1:.2} deg/s; curve and band take {share:.0} % of its height"
    );
    assert!(share > 50.0);
}

#[test]
fn term_lines_are_drawn_only_within_a_decade_below_the_curve() {
    let (r, f) = sample_figure();
    assert!(!f.terms.is_empty());
    let curve: Vec<[f64; 2]> = r
        .allan
        .points
        .iter()
        .map(|p| [p.tau.log10(), p.adev.log10()])
        .collect();
    for (t, c) in &f.terms {
        for p in &c.points {
            // the curve at this τ, by linear interpolation in log-log
            let i = curve
                .windows(2)
                .position(|w| w[0][0] <= p[0] && p[0] <= w[1][0])
                .unwrap();
            let (a, b) = (curve[i], curve[i + 1]);
            let cy = a[1] + (b[1] - a[1]) * (p[0] - a[0]) / (b[0] - a[0]);
            assert!(
                p[1] >= cy - 1.0 - 1e-9,
                "{t:?} at 10^{}: {} vs curve {cy}",
                p[0],
                p[1]
            );
            assert!(p[1] <= f.view.1[1] + 1e-9, "{t:?} above the view");
        }
    }
}

#[test]
fn the_legend_is_grouped_without_duplicates() {
    let (_, f) = sample_figure();
    let mut labels: Vec<&str> = f.legend.iter().map(|e| e.label.as_str()).collect();
    let n = labels.len();
    labels.sort();
    labels.dedup();
    assert_eq!(labels.len(), n, "duplicate labels: {:?}", f.legend);
    assert!(f.legend.windows(2).all(|w| w[0].group <= w[1].group));
    // one entry per group member: the data, the fit, each term drawn, the read-off
    assert!(n <= 1 + 2 + f.terms.len(), "{:?}", f.legend);
}

#[test]
fn the_correlogram_range_excludes_lag_zero_and_frames_the_values() {
    let acf = [1.0, 0.04, -0.03, 0.02, 0.01];
    let band = 0.012;
    let (lo, hi) = figure::correlogram_range(&[&acf], &[band]);
    assert_eq!(lo, -hi);
    assert!((0.04..=0.04 * 1.5).contains(&hi), "{hi}");
    // the bands alone set it when the values are smaller
    let (_, hi) = figure::correlogram_range(&[&[1.0, 0.001]], &[0.02]);
    assert!((0.02..=0.03).contains(&hi));
}
