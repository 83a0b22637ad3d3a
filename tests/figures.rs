#![allow(clippy::unwrap_used)]
//! The figure models on the bundled sample: the default view frames the data, term lines are
//! drawn only where they explain the curve, the legend has no duplicates, the correlogram's
//! range is read from its values.

use gyrolab::core::figure::{
    self,
    allan::{AllanFigure, AllanLayers, allan_figure},
};
use gyrolab::core::noise::AllanSettings;
use std::path::PathBuf;

fn sample_report() -> gyrolab::core::noise::AllanReport {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("sample-data/static_100hz_2h.csv.gz");
    let s = gyrolab::core::log::load(&p, &Default::default()).unwrap();
    gyrolab::core::noise::allan_report_owned(s, &AllanSettings::default()).unwrap()
}

/// The bundled sample's report and its Allan figure with every layer.
fn sample_figure() -> (gyrolab::core::noise::AllanReport, AllanFigure) {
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

/// The bundled sample analysed with the defaults, and every figure of it.
fn sample_figures() -> (
    gyrolab::core::log::Series,
    gyrolab::core::session::AnalyzeReport,
) {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("sample-data/static_100hz_2h.csv.gz");
    let s = gyrolab::core::log::load(&p, &Default::default()).unwrap();
    let rep = gyrolab::core::session::analyze(
        &s,
        &gyrolab::core::session::Settings::default(),
        None,
        None,
    )
    .unwrap();
    (s, rep)
}

fn source<'a>(
    s: &'a gyrolab::core::log::Series,
    rep: &'a gyrolab::core::session::AnalyzeReport,
) -> figure::FigureSource<'a> {
    figure::FigureSource {
        name: "sample",
        series: s,
        allan: &rep.allan_report,
        analysis: Some(rep),
        filters: None,
        channels: None,
        layers: AllanLayers::default(),
        show_outliers: false,
        axes_sensor: gyrolab::core::units::Sensor::Gyro,
        psd: rep.psd.as_ref(),
        psd_plot: None,
        view: None,
    }
}

/// The visible points of an item (inside the view), for "is it drawn".
fn visible(f: &figure::Figure, it: &figure::model::Item) -> usize {
    let (x, y) = f.view;
    it.points()
        .iter()
        .filter(|p| p[0] >= x[0] && p[0] <= x[1] && p[1] >= y[0] && p[1] <= y[1])
        .count()
}

#[test]
fn svg_and_png_of_each_figure_show_the_same_elements() {
    use figure::model::Shape;
    use resvg::tiny_skia::Pixmap;
    let (s, rep) = sample_figures();
    let figs = source(&s, &rep).all();
    let names: Vec<&str> = figs.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "allan",
            "psd",
            "traces_raw",
            "traces_model",
            "acf",
            "pacf",
            "runtest",
            "resid",
            "resid_hist",
            "qq",
            "ljung_box",
            "roots"
        ]
    );
    assert!(names.iter().all(|n| figure::FIGURE_NAMES.contains(n)));
    for f in &figs {
        let svg = figure::figure_svg(f, figure::Page::default());
        // one SVG group per item of the model, with its label, and the legend's entries
        assert_eq!(
            svg.matches(r#"<g class="item""#).count(),
            f.items.len(),
            "{}",
            f.name
        );
        for e in f.legend() {
            let esc = e.label.replace('&', "&amp;").replace('<', "&lt;");
            assert!(
                svg.contains(&format!(">{esc}</text>")),
                "{}: {}",
                f.name,
                e.label
            );
        }
        let png = figure::figure_png(f, figure::Page::default(), 2.0).unwrap();
        let pix = Pixmap::decode_png(&png).unwrap();
        assert_eq!((pix.width(), pix.height()), (1920, 1200), "{}", f.name);
        // every opaque item drawn in the view appears in the PNG in its colour, at its place:
        // within 4 px (8 at 2×) of one of its visible points
        let px = pix.pixels();
        let page = figure::Page::default();
        for it in &f.items {
            let opaque = matches!(
                it.shape,
                Shape::Line { .. } | Shape::Stems { .. } | Shape::Markers { .. }
            );
            if !opaque || visible(f, it) == 0 || f.name.starts_with("traces") {
                continue;
            }
            let c = it.color;
            let near = |q: [f64; 2]| {
                let (cx, cy) = ((2.0 * q[0]) as i64, (2.0 * q[1]) as i64);
                (-8..=8).any(|dy| {
                    (-8..=8).any(|dx| {
                        let (x, y) = (cx + dx, cy + dy);
                        if x < 0 || y < 0 || x >= 1920 || y >= 1200 {
                            return false;
                        }
                        let p = px[(y * 1920 + x) as usize];
                        let d = |a: u8, b: u8| (a as i32 - b as i32).abs();
                        p.alpha() == 255
                            && d(p.red(), c.0) + d(p.green(), c.1) + d(p.blue(), c.2) < 24
                    })
                })
            };
            let (vx, vy) = f.view;
            let hit = it
                .points()
                .into_iter()
                .filter(|p| p[0] >= vx[0] && p[0] <= vx[1] && p[1] >= vy[0] && p[1] <= vy[1])
                .any(|p| near(figure::svg::page_point(f, page, p)));
            assert!(hit, "{}: {:?} ({:?}) not in the PNG", f.name, it.label, c);
        }
        // not blank: a good share of the pixels is not white
        let ink = px
            .iter()
            .filter(|p| p.red() < 200 || p.green() < 200 || p.blue() < 200)
            .count();
        assert!(ink > px.len() / 100, "{}: {ink} inked pixels", f.name);
    }
}

#[test]
fn the_correlogram_figures_emphasise_lags_outside_the_band() {
    use figure::model::Shape;
    let (s, rep) = sample_figures();
    let [acf, pacf] = source(&s, &rep).correlograms().unwrap();
    for (f, vals) in [(&acf, &rep.acf), (&pacf, &rep.pacf)] {
        let mut stems = 0;
        for it in &f.items {
            if let Shape::Stems { points, base, .. } = &it.shape {
                assert_eq!(*base, 0.0);
                // lag 0 is not drawn
                assert!(points.iter().all(|p| p[0] >= 1.0), "{}", f.name);
                let label = it.label.as_deref().unwrap_or("");
                if label.starts_with("outside") {
                    assert!(points.iter().all(|p| p[1].abs() > rep.band));
                    assert_eq!(it.color, figure::ALERT_COLOR);
                }
                if !label.starts_with("residuals") {
                    stems += points.len();
                }
            }
        }
        // every lag ≥ 1 is one stem, in or out of the band
        assert_eq!(stems, vals.len() - 1, "{}", f.name);
        // the shaded band is ±1.96/√n
        assert!(f.items.iter().any(|i| matches!(&i.shape,
            Shape::Band { lo, hi, .. } if hi[0] == rep.band && lo[0] == -rep.band)));
        // the range covers every value at lag ≥ 1 with at most 50 % empty margin
        let m = vals[1..].iter().fold(rep.band, |m, v| m.max(v.abs()));
        assert!(f.view.1[1] >= m && f.view.1[1] <= 1.5 * m, "{:?}", f.view);
    }
}

#[test]
fn the_run_test_figure_stems_the_variances_from_the_threshold() {
    use figure::model::Shape;
    let (s, rep) = sample_figures();
    let f = source(&s, &rep).runtest().unwrap();
    let st = &rep.stationarity;
    let mut n = 0;
    for it in &f.items {
        if let Shape::Stems { points, base, .. } = &it.shape {
            assert_eq!(*base, st.threshold);
            n += points.len();
        }
    }
    assert_eq!(n, st.variances.len());
    // readable ticks: a 1-2-5 step giving at most a dozen labels over the view
    let t = figure::model::linear_ticks(f.view.1[0], f.view.1[1], 6);
    assert!((3..=12).contains(&t.len()), "{t:?}");
    for v in &st.variances {
        assert!(*v >= f.view.1[0] && *v <= f.view.1[1]);
    }
}

#[test]
fn trace_outliers_are_thinned_over_the_whole_log() {
    let (s, rep) = sample_figures();
    let mut src = source(&s, &rep);
    src.show_outliers = true;
    let full = (0.0, s.samples.len() as f64 / s.rate_hz);
    let figs = src.traces(false, full, 800);
    let raw = &figs[0];
    let marks = raw
        .items
        .iter()
        .find(|i| {
            i.label
                .as_deref()
                .is_some_and(|l| l.starts_with("removed outliers"))
        })
        .unwrap();
    let n = rep
        .traces
        .as_ref()
        .unwrap()
        .preprocessed
        .outlier_indices
        .len();
    assert_eq!(
        marks.label.as_deref().unwrap(),
        format!("removed outliers ({n})")
    );
    let pts = marks.points();
    assert!(pts.len() <= 800 && !pts.is_empty());
    // the marks reach the last tenth of the log (never the first N only)
    assert!(pts.iter().any(|p| p[0] > 0.9 * full.1), "{:?}", pts.last());
    // the y axis carries the unit; the raw line is ≤ 2 points a column
    assert_eq!(raw.y.label, "rate [deg/s]");
    assert!(raw.items[0].points().len() <= 2 * 800);
}

/// Colours follow what an item is, never what else is shown: HDEV over the Allan curve has its
/// colour alone and after MDEV (it took the first free colour before, MDEV's when alone); an
/// axis is coloured by its name's x, y or z, whatever its place among the columns.
#[test]
fn an_overlay_and_an_axis_are_coloured_by_what_they_are() {
    use gyrolab::core::allan::family::FamilyEstimator as F;
    use gyrolab::core::figure::{AXIS_COLORS, axis_color, family_color};
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("sample-data/static_100hz_2h.csv.gz");
    let s = gyrolab::core::log::load(&p, &Default::default()).unwrap();
    let settings = AllanSettings {
        deviations: vec![F::Mdev, F::Hdev],
        ..Default::default()
    };
    let rep = gyrolab::core::noise::allan_report_owned(s, &settings).unwrap();
    assert_eq!(rep.deviations.len(), 2);
    assert_eq!(rep.deviations[1].estimator, F::Hdev);
    let hdev_colour = |devs: &[gyrolab::core::noise::family::Deviation]| {
        let mut fig = figure::set::report_figure(&rep, "sample", AllanLayers::default(), None);
        figure::allan::overlay_deviations(&mut fig, devs);
        fig.items
            .iter()
            .find(|i| i.label.as_deref() == Some("HDEV, 68 % band"))
            .map(|i| i.color)
            .unwrap()
    };
    let alone = hdev_colour(&rep.deviations[1..]);
    assert_eq!(alone, hdev_colour(&rep.deviations));
    assert_eq!(alone, family_color(F::Hdev));
    // the members drawn in the rate's units each have their own colour
    let rate_members = [
        F::Mdev,
        F::Hdev,
        F::Ohdev,
        F::Totdev,
        F::Mtotdev,
        F::Htotdev,
        F::Theo1,
        F::Theoh,
    ];
    for (i, a) in rate_members.iter().enumerate() {
        for b in &rate_members[i + 1..] {
            assert_ne!(family_color(*a), family_color(*b), "{a:?} and {b:?}");
        }
    }
    assert_eq!(axis_color("gyro_z_dps", 0), AXIS_COLORS[2]);
    assert_eq!(axis_color("acc_z_g", 5), axis_color("gyro_z_dps", 0));
    assert_eq!(axis_color("accel.y", 0), AXIS_COLORS[1]);
    // no axis letter in the name: its place in the log
    assert_eq!(axis_color("rate", 4), AXIS_COLORS[4]);
    assert_eq!(axis_color("xyz_rate", 7), AXIS_COLORS[1]);
}
