//! The whole analysis on an arbitrary f64 series (NaN, ±Inf, 1e308, constants included): every
//! stage returns a result or an error, never panics, never hangs; and every figure of the result
//! is built and written as SVG (the PNG writer rasterises that same SVG).
#![no_main]
use gyrolab::core::log::Series;
use gyrolab::core::timeseries::arma::Order;
use gyrolab::core::session::ModelSettings;
use gyrolab::core::units::{Term, Terms, Unit};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let samples: Vec<f64> = data
        .chunks_exact(8)
        .take(4096)
        .map(|c| f64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]))
        .collect();
    let series = Series {
        samples: samples.clone(),
        rate_hz: 10.0,
        units: Unit::DegPerS,
        source: "fuzz".into(),
        column: "x".into(),
        topic: None,
        source_info: None,
        warnings: vec![],
        segments: Default::default(),
        clock: None,
    };
    // the Allan report with every other member of the family beside it
    let every = "oadev,mdev,tdev,hdev,ohdev,mtie,tierms,totdev,mtotdev,ttotdev,htotdev,theo1,theoh"
        .parse::<gyrolab::core::allan::family::EstimatorList>()
        .unwrap();
    use gyrolab::core::allan::family::FamilyEstimator as F;
    let all = gyrolab::core::noise::AllanSettings {
        deviations: every.others,
        // the noise terms from each curve that has them, in turn
        terms_from: [
            None,
            Some(F::Mdev),
            Some(F::Hdev),
            Some(F::Ohdev),
            Some(F::Totdev),
            Some(F::Theoh),
        ][data.len() % 6],
        // and, one input in three, the others alone (`--estimator mdev,…`: no Allan curve)
        allan_curve: data.len() % 3 != 0,
        ..Default::default()
    };
    // the lot outlier rule on arbitrary values (NaN, 0, negative, huge) and intervals
    let units: Vec<gyrolab::core::session::lot::UnitValue> = samples
        .chunks(3)
        .take(60)
        .map(|c| gyrolab::core::session::lot::UnitValue {
            value: c[0],
            lo: c.get(1).copied(),
            hi: c.get(2).copied(),
        })
        .collect();
    for i in gyrolab::core::session::lot::outliers(&units) {
        assert!(i < units.len());
    }
    // the same samples in runs (holes and an exclusion drawn from the bytes), through every
    // member of the family: a result or an error
    let mut holed = series.clone();
    if samples.len() > 16 {
        let cut = (data[0] as usize) % (samples.len() / 2) + 1;
        let gap = gyrolab::core::segments::Gap { before: cut, missing: 1 + data[1] as u64 };
        holed.segments = gyrolab::core::segments::Segments::with_gaps(samples.len(), &[gap]);
        let ex = format!("{}:{}", data[2] as f64 / 10.0, data[2] as f64 / 10.0 + data[3] as f64 / 4.0 + 0.1);
        if let Ok(e) = ex.parse() {
            let _ = holed.exclude(&e);
        }
        let _ = gyrolab::core::noise::allan_report(&holed, &all);
        // the rest of the method on the kept runs: Welch inside them, the modelling branch
        let _ = gyrolab::core::spectrum::welch_series(&holed, &Default::default());
        let ms = ModelSettings {
            arma_max: Order { p: 1, q: 1 },
            segments: 4,
            lags: 5,
            ljung_box_lags: 6,
            ..Default::default()
        };
        if let Ok(r) = gyrolab::core::session::analyze(&holed, &gyrolab::core::session::Settings { model: ms, ..Default::default() }, None, None) {
            let json = serde_json::to_string(&r).unwrap_or_default();
            assert!(!json.contains("NaN") && !json.contains("inf"));
            let t = r.traces.as_ref().unwrap();
            assert_eq!(t.kalman.len(), t.modelling.len());
            assert_eq!(t.lowpass.len(), t.modelling.len());
        }
    }
    // a drag on the traces with any two ends over any log: a range inside the log, or refused
    // with the list unchanged
    if samples.len() >= 4 {
        let mut ex = gyrolab::core::segments::Exclusions(vec![[1.0, 2.0]]);
        let before = ex.clone();
        match ex.add_dragged(samples[0], samples[1], samples[2], samples[3]) {
            Ok((r, _)) => assert!(r[0] >= 0.0 && r[1] > r[0] && r[1].is_finite() && r[1] <= samples[2].max(2.0)),
            Err(_) => assert_eq!(ex, before),
        }
    }
    if let Ok(r) = gyrolab::core::noise::allan_report(&series, &all) {
        assert_eq!(r.deviations.len(), 12);
        // the guided reading of any report, its text, its cursor and its marks on the figure
        let rd = gyrolab::core::noise::explain::reading(&r);
        let _ = gyrolab::core::noise::explain::reading_text(&rd);
        for tau in [1e-300, 0.1, 1.0, 1e300, f64::NAN] {
            let _ = gyrolab::core::noise::explain::explain_at(&rd, &r.allan.points, r.input.samples, tau);
        }
        let mut fig = gyrolab::core::figure::allan::allan_figure(
            &r.allan.points,
            "deg/s",
            &r.noise,
            Default::default(),
            None,
        )
        .figure("allan", "fuzz");
        gyrolab::core::figure::allan::overlay_reading(&mut fig, &rd);
        let _ = gyrolab::core::figure::figure_svg(&fig, Default::default());
    }
    // the teaching theory of any terms, rate and length: refused by its check, or finite
    if samples.len() >= 7 {
        let a = |i: usize| samples[i].abs();
        let spec = gyrolab::core::noise::theory::TheorySpec { terms: Terms::default().with(Term::Q, a(0)).with(Term::N, a(1)).with(Term::B, a(2)).with(Term::K, a(3)).with(Term::R, a(4)),
            rate_hz: a(5),
            duration_s: a(6),
            sine: samples.get(7).map(|&f| gyrolab::core::noise::theory::Sine { amplitude: 1.0, freq_hz: f }),
            ..Default::default()
        
};
        if spec.check().is_ok() && spec.duration_s * spec.rate_hz < 1e12 {
            let c = gyrolab::core::noise::theory::theory_at(&spec, &spec.taus(5), "deg/s");
            assert!(c.theory.iter().all(|v| !v.is_nan()));
            // the record-length planner of the same terms: a precision with a finite interval,
            // or none; a plan or an error; its sentence and its figure
            use gyrolab::core::noise::planner;
            for t in gyrolab::core::units::Term::ALL {
                if let Some(p) = planner::precision(&spec, t, spec.duration_s) {
                    assert!(p.rel_lo >= 0.0 && p.rel_hi.is_finite() && p.half_width >= 0.0);
                }
            }
            let target = planner::Target::Within(samples[6].abs().fract().max(1e-3));
            if let Ok(p) = planner::plan(&spec, gyrolab::core::units::Term::N, target) {
                let f = gyrolab::core::figure::planner::plan_figure(&[p], spec.duration_s);
                let _ = gyrolab::core::figure::figure_svg(&f, Default::default());
            }
            let _ = planner::log_sentence(&spec);
        }
    }
    // the dynamic deviation with a window and a step drawn from the bytes (any f64, NaN and
    // negative included): a matrix whose cells are finite, or an error
    if samples.len() >= 2 {
        for est in [gyrolab::core::noise::dynamic::DynamicEstimator::Oadev, gyrolab::core::noise::dynamic::DynamicEstimator::Ohdev] {
            let opts = gyrolab::core::noise::dynamic::DynamicOptions {
                window_s: Some(samples[0]),
                step_s: Some(samples[1]),
                estimator: est,
                warmup_window_s: samples.get(2).copied(),
            };
            if let Ok(d) = gyrolab::core::noise::dynamic::dynamic_allan(&series, &opts) {
                assert!(d.values.iter().flatten().flatten().all(|v| v.is_finite()));
                // its figures, for any cursor, and their SVG
                let cursor = samples[0].abs() as usize % (d.t_center_s.len() + 2);
                let f = gyrolab::core::figure::dynamic::heat_map_figure("f", &d, Some(cursor));
                let _ = gyrolab::core::figure::figure_svg(&f, Default::default());
                let _ = gyrolab::core::figure::dynamic::window_figure("f", &d, cursor);
                for f in gyrolab::core::figure::dynamic::dynamic_figures("f", &d) {
                    let _ = gyrolab::core::figure::figure_svg(&f, Default::default());
                }
            }
            let _ = gyrolab::core::noise::dynamic::warmup_of(&series, samples.get(3).copied());
            let _ = gyrolab::core::noise::dynamic::dynamic_allan(&holed, &Default::default());
        }
    }
    // the spectrum never panics either (it refuses non-finite samples and short series)
    let _ = gyrolab::core::spectrum::welch(&series.samples, 10.0, Unit::DegPerS, &Default::default());
    let ms = ModelSettings {
        arma_max: Order { p: 1, q: 1 },
        segments: 4,
        lags: 5,
        ljung_box_lags: 6,
        ..Default::default()
    };
    if let Ok(r) = gyrolab::core::session::analyze(&series, &gyrolab::core::session::Settings { model: ms.clone(), ..Default::default() }, None, None) {
        let json = serde_json::to_string(&r).unwrap_or_default();
        assert!(!json.contains("NaN") && !json.contains("inf"));
        let src = gyrolab::core::figure::FigureSource {
            name: "fuzz",
            series: &series,
            allan: &r.allan_report,
            analysis: Some(&r),
            filters: None,
            channels: None,
            layers: Default::default(),
            show_outliers: true,
            axes_sensor: gyrolab::core::units::Sensor::Gyro,
            psd: r.psd.as_ref(),
            psd_plot: None,
            view: None,
        };
        // another model of the table, as a click in the window makes it
        let other = r.arma.fits.iter().map(|f| f.order()).find(|o| *o != r.arma.selected);
        let view = other.and_then(|o| r.model_view_of(o, 6));
        let src2 = gyrolab::core::figure::FigureSource { view: view.as_ref(), ..src };
        for f in src2.all() {
            let svg = gyrolab::core::figure::figure_svg(&f, Default::default());
            assert!(svg.ends_with("</svg>\n") && !svg.contains("NaN"));
        }
    }
});
