//! CPU time of one frame of the traces panel (egui pass plus tessellation) with a 10⁷-sample
//! trace loaded, and the latency of a Kalman slider change on a 10⁶-sample log, headless:
//! `cargo run --release --example frame_time` (TAB=allan|acf|spectrum|residuals for another tab;
//! TAB=teach: the Teach view with one simulated log shown, the N slider moved every frame;
//! TAB=teach ENVELOPE=1: the envelope of 200 simulated 1 h 100 Hz logs and the planner shown, the
//! sine's amplitude dragged — a theory slider that leaves the envelope's terms, so it stays;
//! NOPLAN=1: without the planner).
#![allow(clippy::unwrap_used)]
use gyrolab::core::log::Series;
use gyrolab::core::noise::AllanSettings;
use gyrolab::core::session::ModelSettings;
use gyrolab::core::simulate::{SimSpec, simulate};
use gyrolab::core::units::{Term, Terms};
use gyrolab::gui::{Command, GyrolabApp, Settings, Tab};
use std::time::Instant;

fn series(duration_s: f64, rate: f64) -> Series {
    let spec = SimSpec {
        terms: Terms::default().with(Term::N, 0.005).with(Term::B, 0.002),
        rate_hz: rate,
        duration_s,
        ..Default::default()
    };
    Series {
        samples: simulate(&spec).unwrap().samples,
        rate_hz: rate,
        units: spec.units,
        source: "simulated".into(),
        column: "rate".into(),
        topic: None,
        source_info: None,
        warnings: vec![],
        segments: Default::default(),
        clock: None,
    }
}

fn session(s: Series, decimate: usize) -> gyrolab::gui::Session {
    let allan = gyrolab::core::noise::allan_report(&s, &AllanSettings::default()).unwrap();
    let ms = ModelSettings {
        decimate: gyrolab::core::session::Decimate::By(decimate),
        arma_max: gyrolab::core::timeseries::arma::Order { p: 2, q: 1 },
        ..Default::default()
    };
    let a = gyrolab::core::session::analyze(
        &s,
        &gyrolab::core::session::Settings {
            model: ms.clone(),
            ..Default::default()
        },
        None,
        None,
    )
    .unwrap();
    gyrolab::gui::Session::for_bench(s, allan, a)
}

fn main() {
    // 1. frame time of the traces panel with 10⁷ samples
    let tab = match std::env::var("TAB").as_deref() {
        Ok("allan") => Tab::Allan,
        Ok("acf") => Tab::Correlation,
        Ok("spectrum") => Tab::Spectrum,
        Ok("residuals") => Tab::Diagnostics,
        _ => Tab::Traces,
    };
    let mut app = GyrolabApp::new(Settings {
        tab,
        ..Default::default()
    });
    app.blocking = true;
    let teach = std::env::var("TAB").as_deref() == Ok("teach");
    let with_envelope = teach && std::env::var("ENVELOPE").is_ok();
    if teach {
        app.show_teach = true;
        app.teach.show_draw = true;
        // (app.blocking: the draw made in the first frame, not on a worker)
        if with_envelope {
            app.teach.log_duration_s = 3600f64.log10();
            app.teach.sine.0 = true;
            app.teach.show_plan = std::env::var("NOPLAN").is_err();
            let t = Instant::now();
            app.apply(gyrolab::gui::Command::StartEnvelope);
            app.poll();
            assert!(app.teach.current_envelope().is_some());
            println!(
                "envelope of 200 runs made in {:.1} s (blocking, before the frames)",
                t.elapsed().as_secs_f64()
            );
        }
    } else if std::env::var("EMPTY").is_err() {
        app.session = Some(session(series(1e5, 100.0), 100));
    }
    let ctx = egui::Context::default();
    let input = || egui::RawInput {
        screen_rect: Some(egui::Rect::from_min_size(
            egui::Pos2::ZERO,
            egui::vec2(1400.0, 900.0),
        )),
        ..Default::default()
    };
    let mut times = Vec::new();
    let frames: usize = std::env::var("FRAMES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(30);
    for i in 0..frames {
        if with_envelope {
            // dragging the sine's amplitude: the envelope (of the five terms) stays drawn
            app.teach.sine.1 = -3.0 + 0.02 * (i % 40) as f64;
            assert!(app.teach.shown_envelope().is_some());
        } else if teach {
            // dragging N: a new value every frame (the draw is made in the first frame)
            app.teach.terms[gyrolab::core::units::Term::N].1 = -2.5 + 0.02 * (i % 40) as f64;
        }
        let t = Instant::now();
        let out = ctx.run_ui(input(), |ui| app.ui_root(ui));
        let t_ui = t.elapsed().as_secs_f64() * 1e3;
        let prims = ctx.tessellate(out.shapes, out.pixels_per_point);
        let dt = t.elapsed().as_secs_f64() * 1e3;
        if i + 1 == frames {
            println!(
                "last frame: UI {t_ui:.2} ms, tessellation {:.2} ms",
                dt - t_ui
            );
        }
        if i >= 5 {
            times.push(dt);
        }
        std::hint::black_box(prims);
    }
    times.sort_by(f64::total_cmp);
    println!(
        "{}, frame (UI + tessellation) median {:.2} ms, max {:.2} ms over {} frames",
        if with_envelope {
            format!(
                "Teach view, sine amplitude dragged, envelope{} and one 1 h 100 Hz simulated log shown",
                if app.teach.show_plan { ", planner" } else { "" }
            )
        } else if teach {
            "Teach view, N dragged, one 2 h 100 Hz simulated log shown".to_string()
        } else {
            format!("{tab:?} tab, 1e7-sample log")
        },
        times[times.len() / 2],
        times[times.len() - 1],
        times.len()
    );
    if teach {
        return;
    }
    // 2. a Kalman slider change on a 10⁶-sample log (modelling at the full 100 Hz)
    let mut app = GyrolabApp::new(Settings::default());
    app.blocking = true;
    app.session = Some(session(series(1e4, 100.0), 1));
    let mut lat = Vec::new();
    for k in 0..7 {
        app.settings.r_log_scale = 0.5 * k as f64 - 1.0;
        let t = Instant::now();
        app.apply(Command::Refilter);
        app.poll();
        lat.push(t.elapsed().as_secs_f64() * 1e3);
    }
    lat.sort_by(f64::total_cmp);
    println!(
        "Kalman slider on 1e6 samples: result in median {:.1} ms, max {:.1} ms (refilter + comparison + Allan of the outputs)",
        lat[lat.len() / 2],
        lat[lat.len() - 1]
    );
}
