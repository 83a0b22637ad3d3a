#![cfg(feature = "gui")]
#![allow(clippy::unwrap_used)]
//! The workbench through egui_kittest, headless: load the sample through the app's API, check the
//! panels, click an AIC cell, move a slider, a bad file keeps the previous data, and one snapshot.

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use gyrolab::core::figure::FigureFormat;
use gyrolab::core::timeseries::arma::Order;
use gyrolab::core::units::{Term, Terms};
use gyrolab::gui::{Command, GyrolabApp, Settings, Tab};
use std::path::PathBuf;

mod common;

/// A simulated log in a per-process directory, made once by `gyrolab simulate` with `args`.
fn simulated(name: &str, args: &[&str]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gyrolab-gui-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    if !p.exists() {
        let st = std::process::Command::new(env!("CARGO_BIN_EXE_gyrolab"))
            .args(["simulate", "--out"])
            .arg(&p)
            .args(args)
            .status()
            .unwrap();
        assert!(st.success());
    }
    p
}

/// A 20-minute static log with Q, N, B and K (the snapshot's).
fn static_log() -> PathBuf {
    simulated(
        "static.csv",
        &[
            "--duration",
            "1200",
            "--q",
            "5e-4",
            "--n",
            "0.005",
            "--b",
            "0.002",
            "--k",
            "3e-5",
            "--seed",
            "1",
        ],
    )
}

/// A 10-minute log with motion, which keeps the ARMA table quick in debug builds.
fn small_log() -> PathBuf {
    simulated(
        "small.csv",
        &[
            "--duration",
            "600",
            "--n",
            "0.005",
            "--b",
            "0.002",
            "--q",
            "5e-4",
            "--motion",
            "sine:0.3,0.05",
            "--seed",
            "2",
        ],
    )
}

fn app_with(path: Option<PathBuf>) -> GyrolabApp {
    let mut app = GyrolabApp::new(Settings {
        arma_max: Order::new(2, 1),
        ..Default::default()
    });
    app.blocking = true;
    if let Some(p) = path {
        app.open(p);
        app.poll();
        app.poll();
    }
    app
}

fn harness(app: GyrolabApp) -> Harness<'static, GyrolabApp> {
    Harness::builder()
        .with_size(egui::vec2(1400.0, 900.0))
        .build_ui_state(|ui, app: &mut GyrolabApp| app.ui_root(ui), app)
}

#[test]
fn start_page_offers_open_sample_and_simulate() {
    let mut h = harness(app_with(None));
    h.run();
    h.get_by_label("Open a log…");
    h.get_by_label("Open the bundled sample");
    h.get_by_label("Simulate a sensor…");
}

#[test]
fn panels_are_present_after_loading() {
    let mut h = harness(app_with(Some(small_log())));
    h.run();
    let s = h.state().session.as_ref().unwrap();
    assert!(s.analysis.is_some(), "{:?}", h.state().error);
    assert!(s.filters.is_some());
    h.get_by_label("Noise terms");
    h.get_by_label("five-term fit (eq. 3–5)");
    h.get_by_label("slope read-off (IEEE 952)");
    // "Run test" is both a heading and a tab
    assert_eq!(h.get_all_by_label("Run test").count(), 2);
    h.get_by_label("ARMA models");
    h.get_by_label("Kalman filter");
    h.get_by_label("Comparison (the paper's tables 3–4)");
    for tab in [
        "Allan deviation",
        "Traces",
        "ACF / PACF",
        "Run test",
        "Spectrum",
        "Residuals",
    ] {
        assert!(
            !h.get_all_by_label(tab).collect::<Vec<_>>().is_empty(),
            "{tab}"
        );
    }
    // every tab draws without error
    for t in [
        Tab::Traces,
        Tab::Correlation,
        Tab::Stationarity,
        Tab::Spectrum,
        Tab::Diagnostics,
        Tab::Allan,
    ] {
        h.state_mut().settings.tab = t;
        h.run();
    }
    assert!(h.state().session.as_ref().unwrap().psd().is_some());
}

#[test]
fn clicking_an_aic_cell_changes_the_kalman_model() {
    let mut h = harness(app_with(Some(small_log())));
    h.state_mut().settings.tab = Tab::Correlation;
    h.run();
    let before = h.state().session.as_ref().unwrap().selected.unwrap();
    // the ACF tab draws the selected model's theoretical ACF
    let model_line = |app: &GyrolabApp| -> (String, Vec<[f64; 2]>) {
        let figs = gyrolab::gui::plots::current_figures(app);
        let it = figs[0]
            .items
            .iter()
            .find(|i| i.label.as_deref().is_some_and(|l| l.starts_with("ARMA(")))
            .expect("a model ACF line")
            .clone();
        (it.label.clone().unwrap(), it.points())
    };
    let (label_before, acf_before) = model_line(h.state());
    // the Residuals tab's Ljung–Box p-values, as drawn
    let ljung_box = |h: &mut egui_kittest::Harness<'_, GyrolabApp>| -> (String, Vec<[f64; 2]>) {
        h.state_mut().settings.tab = Tab::Diagnostics;
        h.run();
        let figs = gyrolab::gui::plots::current_figures(h.state());
        let lb = figs
            .iter()
            .find(|f| f.name == "ljung_box")
            .expect("a Ljung–Box figure");
        let pts = lb
            .items
            .iter()
            .filter(|i| matches!(i.shape, gyrolab::core::figure::model::Shape::Stems { .. }))
            .flat_map(|i| i.points())
            .collect();
        h.state_mut().settings.tab = Tab::Correlation;
        h.run();
        (lb.title.clone(), pts)
    };
    let (lb_title_before, lb_before) = ljung_box(&mut h);
    assert!(lb_title_before.contains(&format!("ARMA({},{})", before.p, before.q)));
    assert_eq!(
        label_before,
        format!("ARMA({},{}) model", before.p, before.q)
    );
    let target = if before == (Order { p: 0, q: 0 }) {
        Order { p: 1, q: 0 }
    } else {
        Order { p: 0, q: 0 }
    };
    // the cell's label starts with its AIC
    let aic = {
        let a = h
            .state()
            .session
            .as_ref()
            .unwrap()
            .analysis
            .as_ref()
            .unwrap();
        a.arma
            .fits
            .iter()
            .find(|f| f.p == target.p && f.q == target.q)
            .unwrap()
            .aic
    };
    let label = format!("{aic:.1}");
    h.get_by_label_contains(&label).click();
    h.run();
    let s = h.state().session.as_ref().unwrap();
    assert_eq!(s.selected, Some(target));
    assert_eq!(s.filters.as_ref().unwrap().kalman.model, target);
    let (label_after, acf_after) = model_line(h.state());
    assert_eq!(
        label_after,
        format!("ARMA({},{}) model", target.p, target.q)
    );
    assert_ne!(
        acf_before, acf_after,
        "the model ACF drawn follows the click"
    );
    // the diagnostics were made for the new model (by the filter job) and are drawn
    let view = h
        .state()
        .session
        .as_ref()
        .unwrap()
        .model_view
        .as_ref()
        .unwrap();
    assert_eq!(
        (view.diagnostics.p, view.diagnostics.q),
        (target.p, target.q)
    );
    let (lb_title_after, lb_after) = ljung_box(&mut h);
    assert!(
        lb_title_after.contains(&format!("ARMA({},{})", target.p, target.q)),
        "{lb_title_after}"
    );
    assert_ne!(
        lb_before, lb_after,
        "the Ljung–Box p-values follow the click"
    );
}

#[test]
fn moving_a_slider_changes_the_comparison() {
    let mut app = app_with(Some(small_log()));
    let before = app
        .session
        .as_ref()
        .unwrap()
        .filters
        .as_ref()
        .unwrap()
        .filters
        .kalman
        .std;
    app.settings.r_log_scale = 2.0;
    app.apply(Command::Refilter);
    app.poll();
    let after = app
        .session
        .as_ref()
        .unwrap()
        .filters
        .as_ref()
        .unwrap()
        .filters
        .kalman
        .std;
    assert!(
        after < before,
        "R × 100 must smooth more: {after} vs {before}"
    );
    // and through the UI: the comparison table shows the new std
    let mut h = harness(app);
    h.run();
    h.get_by_label_contains(&gyrolab::core::units::sig(after, 4));
}

#[test]
fn a_bad_file_is_an_in_app_error_and_keeps_the_data() {
    let mut app = app_with(Some(small_log()));
    let n = app.session.as_ref().unwrap().series().samples.len();
    let bad = std::env::temp_dir().join(format!("gyrolab-gui-bad-{}.csv", std::process::id()));
    std::fs::write(&bad, "t,g\n").unwrap();
    app.open(bad);
    app.poll();
    assert!(
        app.error
            .as_ref()
            .unwrap()
            .contains("header row but no data")
    );
    assert_eq!(app.session.as_ref().unwrap().series().samples.len(), n);
    let mut h = harness(app);
    h.run();
    h.get_by_label_contains("Error:");
}

#[test]
fn export_writes_beside_the_input_and_asks_before_overwriting() {
    let log = small_log();
    let mut app = app_with(Some(log.clone()));
    let out = PathBuf::from(format!("{}.gyrolab.json", log.display()));
    let _ = std::fs::remove_file(&out);
    app.apply(Command::ExportJson);
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    for k in ["input", "allan", "noise", "arma", "filters", "settings"] {
        assert!(j.get(k).is_some(), "{k}");
    }
    std::fs::write(&out, "keep me").unwrap();
    app.apply(Command::ExportJson);
    assert_eq!(
        std::fs::read_to_string(&out).unwrap(),
        "keep me",
        "no overwrite without asking"
    );
    app.apply(Command::ConfirmOverwrite(out.clone()));
    assert!(std::fs::read_to_string(&out).unwrap().starts_with('{'));
    // the current tab's figures, drawn by core from the figure models the window draws
    app.settings.tab = Tab::Allan;
    let svg = PathBuf::from(format!("{}.allan.svg", log.display()));
    let _ = std::fs::remove_file(&svg);
    app.apply(Command::ExportFigures(FigureFormat::Svg));
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg") && text.contains("Allan deviation"));
    app.settings.tab = Tab::Traces;
    app.apply(Command::ExportFigures(FigureFormat::Png));
    let png = std::fs::read(format!("{}.traces_model.png", log.display())).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    app.settings.tab = Tab::Correlation;
    app.apply(Command::ExportFigures(FigureFormat::Svg));
    let acf = std::fs::read_to_string(format!("{}.acf.svg", log.display())).unwrap();
    assert!(acf.contains(r#"data-kind="stems""#) && acf.contains("±1.96/√n"));
}

#[test]
fn spectrum_tab_snapshot() {
    let mut app = app_with(Some(static_log()));
    app.settings.tab = Tab::Spectrum;
    let mut h = harness(app);
    h.run();
    h.get_by_label("Spectrum");
    h.snapshot("spectrum_tab");
}

#[test]
fn diagnostics_tab_snapshot() {
    let mut app = app_with(Some(static_log()));
    app.settings.tab = Tab::Diagnostics;
    let mut h = harness(app);
    h.run();
    h.get_by_label("Residuals");
    h.snapshot("diagnostics_tab");
}

#[test]
fn main_window_snapshot() {
    let mut app = app_with(Some(static_log()));
    app.settings.tab = Tab::Allan;
    let mut h = harness(app);
    h.run();
    h.snapshot("main_window");
}

#[test]
fn the_simulate_dialog_loads_a_log_with_its_truth() {
    let mut app = app_with(None);
    app.sim.duration_s = 300.0;
    app.sim.terms[gyrolab::core::units::Term::K] = 1e-4;
    app.apply(Command::Simulate);
    app.poll();
    app.poll();
    let s = app.session.as_ref().expect("a simulated session");
    assert_eq!(s.series().samples.len(), 30_000);
    assert!(s.truth().is_some());
    let f = s.filters.as_ref().unwrap();
    assert!(
        f.filters.kalman.rmse.is_some(),
        "RMSE against the simulator's truth"
    );
    let mut h = harness(app);
    h.run();
    h.get_by_label("Kalman filter");
}

/// A ROS 1 bag with six simulated axes (10 minutes at 100 Hz), written by the project's writer.
fn six_axis_bag() -> PathBuf {
    use gyrolab::core::log::rosbag::write::{Msg, bag, imu_ros1};
    use gyrolab::core::simulate::{SimSpec, simulate};
    let dir = std::env::temp_dir().join(format!("gyrolab-gui-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("six.bag");
    if p.exists() {
        return p;
    }
    let axes: Vec<Vec<f64>> = (0..6)
        .map(|k| {
            simulate(&SimSpec {
                rate_hz: 100.0,
                duration_s: 600.0,
                terms: Terms::default()
                    .with(Term::N, if k < 3 { 1e-3 * (1 + k) as f64 } else { 2e-3 })
                    .with(Term::B, if k < 3 { 2e-4 } else { 5e-4 }),
                bias: if k == 5 { 9.8 } else { 0.0 },
                seed: 40 + k as u64,
                ..Default::default()
            })
            .unwrap()
            .samples
        })
        .collect();
    let msgs: Vec<Msg> = (0..axes[0].len())
        .map(|i| {
            let t = 1_600_000_000_000_000_000i64 + i as i64 * 10_000_000;
            Msg {
                topic: "/imu/data".into(),
                msg_type: "sensor_msgs/Imu".into(),
                time_ns: t,
                data: imu_ros1(
                    i as u32,
                    t,
                    [axes[0][i], axes[1][i], axes[2][i]],
                    [axes[3][i], axes[4][i], axes[5][i]],
                ),
            }
        })
        .collect();
    // written whole, then renamed: the tests run in parallel
    let part = dir.join(format!("six.bag.{:?}", std::thread::current().id()));
    std::fs::write(&part, bag(&msgs, 5000, "lz4").unwrap()).unwrap();
    std::fs::rename(&part, &p).unwrap();
    p
}

#[test]
fn a_multi_axis_log_overlays_its_axes_and_exports_kalibr() {
    let log = six_axis_bag();
    let mut h = harness(app_with(Some(log.clone())));
    h.run();
    let s = h.state().session.as_ref().unwrap();
    let ch = s
        .channels
        .as_ref()
        .unwrap_or_else(|| panic!("{:?} {:?}", h.state().info, h.state().error));
    assert_eq!(ch.channels.len(), 6);
    assert_eq!(ch.input.topic.as_deref(), Some("/imu/data"));
    assert_eq!(s.series().column, "gyro_x");
    h.get_by_label("All axes");
    h.get_by_label("IMU source /imu/data");
    h.get_by_label("accel_z");
    // the overlay draws both groups
    h.state_mut().settings.axes_group = gyrolab::core::units::Sensor::Accel;
    h.run();
    h.state_mut().settings.overlay_axes = false;
    h.run();
    // Kalibr's file beside the log, not overwritten without asking
    let out = PathBuf::from(format!("{}.kalibr.yaml", log.display()));
    let _ = std::fs::remove_file(&out);
    h.get_by_label("Export Kalibr imu.yaml").click();
    h.run();
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.contains("rostopic: /imu/data"), "{text}");
    assert!(text.contains("update_rate: 100"));
    let n: f64 = text
        .lines()
        .find_map(|l| l.strip_prefix("gyroscope_noise_density: "))
        .unwrap()
        .parse()
        .unwrap();
    // the worst gyro axis has N = 3e-3 rad/√s (the bag is in rad/s): within 10 %
    assert!((n / 3e-3 - 1.0).abs() < 0.1, "{n}");
    std::fs::write(&out, "keep me").unwrap();
    h.state_mut().apply(Command::ExportKalibr);
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "keep me");
    h.state_mut().apply(Command::ConfirmOverwrite(out.clone()));
    assert!(
        std::fs::read_to_string(&out)
            .unwrap()
            .starts_with("# Kalibr")
    );
}

#[test]
fn axes_window_snapshot() {
    let mut app = app_with(Some(six_axis_bag()));
    app.settings.tab = Tab::Allan;
    let mut h = harness(app);
    h.run();
    h.snapshot("axes_window");
}

/// A PX4 ULog with sensor_combined at 250 Hz (5 minutes) and one sensor_gyro instance at 25 Hz.
fn px4_log() -> PathBuf {
    use gyrolab::core::log::ulog::write::ULogWriter;
    use gyrolab::core::simulate::{SimSpec, simulate};
    let dir = std::env::temp_dir().join(format!("gyrolab-gui-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("px4.ulg");
    if p.exists() {
        return p;
    }
    let axes: Vec<Vec<f64>> = (0..6)
        .map(|k| {
            simulate(&SimSpec {
                rate_hz: 250.0,
                duration_s: 300.0,
                terms: Terms::default().with(Term::N, 2e-3),
                bias: if k == 5 { -9.8 } else { 0.0 },
                seed: 70 + k as u64,
                ..Default::default()
            })
            .unwrap()
            .samples
        })
        .collect();
    let mut w = ULogWriter::new(1, 0);
    w.format("sensor_combined:uint64_t timestamp;float[3] gyro_rad;uint32_t gyro_integral_dt;int32_t accelerometer_timestamp_relative;float[3] accelerometer_m_s2;uint32_t accelerometer_integral_dt;");
    w.format("sensor_gyro:uint64_t timestamp;uint64_t timestamp_sample;uint32_t device_id;float x;float y;float z;");
    w.subscribe(0, 0, "sensor_combined");
    w.subscribe(0, 1, "sensor_gyro");
    let f = |v: f64| (v as f32).to_le_bytes();
    for i in 0..axes[0].len() {
        let t = 1_000_000u64 + i as u64 * 4000;
        let mut d = t.to_le_bytes().to_vec();
        (0..3).for_each(|k| d.extend(f(axes[k][i])));
        d.extend(4000u32.to_le_bytes());
        d.extend(0i32.to_le_bytes());
        (3..6).for_each(|k| d.extend(f(axes[k][i])));
        d.extend(4000u32.to_le_bytes());
        w.data(0, &d);
        if i % 10 == 0 {
            let mut g = t.to_le_bytes().to_vec();
            g.extend(t.to_le_bytes());
            g.extend(7u32.to_le_bytes());
            (0..3).for_each(|k| g.extend(f(axes[k][i])));
            w.data(1, &g);
        }
    }
    let part = dir.join(format!("px4.ulg.{:?}", std::thread::current().id()));
    std::fs::write(&part, &w.buf).unwrap();
    std::fs::rename(&part, &p).unwrap();
    p
}

#[test]
fn the_imu_source_of_a_px4_log_is_chosen_from_a_list() {
    let mut h = harness(app_with(Some(px4_log())));
    h.run();
    let s = h.state().session.as_ref().unwrap();
    assert_eq!(s.series().topic.as_deref(), Some("sensor_combined"));
    let names: Vec<&str> = s.sources.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["sensor_combined", "sensor_gyro/0"]);
    assert_eq!(s.channels.as_ref().unwrap().channels.len(), 6);
    // the source combo is inside the collapsed "How the file is read"
    h.get_by_label("How the file is read").click();
    h.run();
    h.get_by_label("IMU source");
    // choosing the other source reloads it: three gyro axes at 25 Hz
    h.state_mut().session.as_mut().unwrap().form.topic = "sensor_gyro/0".into();
    h.state_mut().apply(Command::Reload);
    h.state_mut().poll();
    h.run();
    let s = h.state().session.as_ref().unwrap();
    assert_eq!(s.series().topic.as_deref(), Some("sensor_gyro/0"));
    assert!((s.series().rate_hz - 25.0).abs() < 1e-9);
    let ch = s.channels.as_ref().unwrap();
    assert_eq!(ch.channels.len(), 3);
    assert!(ch.channels.iter().all(|c| c.name.starts_with("gyro_")));
}

/// The window's JSON export is what `gyrolab analyze --json` prints with the same settings,
/// key for key and value for value, apart from `input.path` (as typed vs as opened) and the
/// export's `settings` key.
#[test]
fn the_json_export_equals_analyze_json() {
    let log = small_log();
    let mut app = app_with(Some(log.clone()));
    assert!(app.session.as_ref().unwrap().filters.is_some());
    let out = PathBuf::from(format!("{}.gyrolab.json", log.display()));
    let _ = std::fs::remove_file(&out);
    app.apply(Command::ExportJson);
    let mut exported: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(exported["settings"]["decimate"], "auto");
    let truth = format!("{}.truth.json", log.display());
    let cli = std::process::Command::new(env!("CARGO_BIN_EXE_gyrolab"))
        .arg("analyze")
        .arg(&log)
        .args(["--arma-max", "2,1", "--json", "--truth", &truth])
        .output()
        .unwrap();
    assert!(
        cli.status.success(),
        "{}",
        String::from_utf8_lossy(&cli.stderr)
    );
    let mut printed: serde_json::Value = serde_json::from_slice(&cli.stdout).unwrap();
    exported.as_object_mut().unwrap().remove("settings");
    exported["input"]["path"] = serde_json::Value::Null;
    printed["input"]["path"] = serde_json::Value::Null;
    let (e, p) = (exported.as_object().unwrap(), printed.as_object().unwrap());
    let keys =
        |m: &serde_json::Map<String, serde_json::Value>| m.keys().cloned().collect::<Vec<_>>();
    assert_eq!(keys(e), keys(p));
    for (k, v) in e {
        assert_eq!(v, &p[k], "key {k}");
    }
    assert_eq!(printed["modelling"]["decimate_rule"], "auto");
    assert_eq!(printed["modelling"]["rate_hz"], 10.0);
}

/// Cancel stops a long ARMA table: the worker's result arrives (and is dropped) within a second
/// of the click, and what was shown before stays.
#[test]
fn cancel_stops_a_long_arma_table() {
    let mut app = GyrolabApp::new(Settings {
        arma_max: Order::new(4, 4),
        ..Default::default()
    });
    app.open(static_log());
    let mut h = harness(app);
    let t0 = std::time::Instant::now();
    while !h.state().busy.contains_key(&gyrolab::gui::Job::Analysis) {
        assert!(t0.elapsed().as_secs() < 60, "the analysis never started");
        h.step();
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    // let the grid get into its fits
    std::thread::sleep(std::time::Duration::from_millis(300));
    h.step();
    assert!(h.state().busy.contains_key(&gyrolab::gui::Job::Analysis));
    h.get_by_label("Cancel").click();
    h.step();
    let clicked = std::time::Instant::now();
    assert!(h.state().busy.is_empty());
    assert_eq!(h.state().info.as_deref(), Some("cancelled"));
    while h.state().dropped_results == 0 {
        assert!(
            clicked.elapsed().as_secs() < 10,
            "the cancelled job did not stop"
        );
        h.state_mut().poll();
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    let took = clicked.elapsed();
    eprintln!("the ARMA table stopped {took:?} after Cancel");
    assert!(took < std::time::Duration::from_secs(1), "{took:?}");
    let s = h.state().session.as_ref().unwrap();
    assert!(!s.allan.allan.points.is_empty(), "the Allan results stay");
    assert!(s.analysis.is_none());
}

#[test]
fn open_sample_makes_the_bundled_log_in_memory() {
    // from another working directory, as an installed binary would run
    let mut app = app_with(None);
    app.apply(Command::OpenSample);
    app.poll();
    app.poll();
    let s = app.session.as_ref().expect("the sample session");
    assert_eq!(s.series().samples.len(), 720_000);
    assert_eq!(s.series().rate_hz, 100.0);
    assert!(s.truth().is_some(), "the sample opens with its truth");
    // the very samples of sample-data/static_100hz_2h.csv.gz
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("sample-data/static_100hz_2h.csv.gz");
    let file = gyrolab::core::log::load(&p, &Default::default()).unwrap();
    assert_eq!(s.series().samples, file.samples);
}

#[test]
fn the_family_overlay_draws_over_the_allan_curve() {
    use gyrolab::core::allan::family::FamilyEstimator;
    let mut app = app_with(Some(small_log()));
    app.settings.tab = Tab::Allan;
    app.settings.family_overlay = Some(FamilyEstimator::Ohdev);
    // the overlay is part of the Allan branch: reload with it
    app.apply(Command::Reload);
    let mut h = harness(app);
    h.run();
    let s = h.state().session.as_ref().unwrap();
    assert_eq!(s.allan.deviations.len(), 1);
    assert_eq!(s.allan.deviations[0].estimator, FamilyEstimator::Ohdev);
    let figs = gyrolab::gui::plots::current_figures(h.state());
    let items: Vec<_> = figs[0]
        .items
        .iter()
        .filter(|i| i.label.as_deref() == Some("OHDEV, 68 % band"))
        .collect();
    assert_eq!(items.len(), 2, "its band and its curve");
    h.get_by_label_contains("overlay");
    // and its own noise terms beside the Allan fit's
    h.get_by_label_contains("fit to OHDEV");
    h.get_by_label_contains("read off OHDEV");
    assert!(s.allan.noise.terms_from.is_none());
    // "terms from it": the noise section (the plot's lines, the per-axis table, Kalibr) is OHDEV's
    h.get_by_label("noise terms from OHDEV").click();
    h.run();
    h.state_mut().poll();
    h.run();
    let s = h.state().session.as_ref().unwrap();
    assert_eq!(s.allan.noise.terms_from, Some(FamilyEstimator::Ohdev));
    assert!(
        s.allan
            .noise
            .fit
            .as_ref()
            .unwrap()
            .get(gyrolab::core::units::Term::R)
            .unwrap()
            .value
            .is_none()
    );
    h.get_by_label_contains("the report's noise terms");
}

/// The ThêoH overlay reaches past the Allan curve (to 0.75 of the record) and the figure's view
/// frames it; its own noise terms are tabled under its name.
#[test]
fn the_theoh_overlay_reaches_past_the_allan_curve() {
    use gyrolab::core::allan::family::FamilyEstimator;
    let mut app = app_with(Some(small_log()));
    app.settings.tab = Tab::Allan;
    app.settings.family_overlay = Some(FamilyEstimator::Theoh);
    app.apply(Command::Reload);
    let mut h = harness(app);
    h.run();
    let s = h.state().session.as_ref().unwrap();
    assert_eq!(s.allan.deviations[0].estimator, FamilyEstimator::Theoh);
    let last_allan = s.allan.allan.points.last().unwrap().tau;
    let last_theoh = s.allan.deviations[0].points.last().unwrap().tau_s;
    assert!(
        last_theoh > 2.0 * last_allan,
        "{last_theoh} vs {last_allan}"
    );
    let figs = gyrolab::gui::plots::current_figures(h.state());
    assert_eq!(
        figs[0]
            .items
            .iter()
            .filter(|i| i.label.as_deref() == Some("ThêoH, 68 % band"))
            .count(),
        2,
        "its band and its curve"
    );
    assert!(
        figs[0].view.0[1] > last_theoh.log10(),
        "the view frames ThêoH's last τ"
    );
    h.get_by_label_contains("fit to ThêoH");
    h.get_by_label("noise terms from ThêoH");
}

/// A lot of four simulated 20-minute logs in a directory of its own, unit 3 twice as noisy.
fn lot_dir() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gyrolab-gui-lot-{}", std::process::id()));
    // made anew: a folder left by an earlier run whose process had the same id holds that
    // run's exports (gyrolab-lot.csv), which would open as a fifth unit
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    for u in 0..4 {
        let p = dir.join(format!("unit_{u}.csv"));
        let n = if u == 2 { "0.01" } else { "0.005" };
        let st = std::process::Command::new(env!("CARGO_BIN_EXE_gyrolab"))
            .args(["simulate", "--out"])
            .arg(&p)
            .args(["--duration", "1200", "--n", n, "--b", "0.002", "--seed"])
            .arg(format!("{}", 40 + u))
            .status()
            .unwrap();
        assert!(st.success());
    }
    dir
}

#[test]
fn a_folder_opens_as_a_lot_checked_against_a_spec() {
    let dir = lot_dir();
    let spec = dir.with_extension("spec.toml");
    // the good units' ARW is 0.3 deg/√h, the noisy one's 0.6
    std::fs::write(
        &spec,
        "part = \"lot\"\nsource = \"test\"\n[gyro.angle_random_walk]\nunit = \"deg/sqrt(h)\"\nmax = 0.45\n",
    )
    .unwrap();
    let mut app = app_with(None);
    app.open_args(vec![dir.clone()], Some(spec));
    app.poll();
    assert!(app.error.is_none(), "{:?}", app.error);
    let lot = app.lot.as_ref().unwrap();
    assert!(app.show_lot);
    assert_eq!(lot.results.len(), 4);
    let verdicts: Vec<_> = lot
        .results
        .iter()
        .map(|r| r.verdict.unwrap().name())
        .collect();
    assert_eq!(verdicts, ["pass", "pass", "fail", "pass"]);
    let mut h = harness(app);
    h.run();
    h.get_by_label("Lot");
    h.get_by_label("4 files: 4 analysed, 0 error row(s)");
    h.get_by_label("spec: lot");
    assert_eq!(
        h.get_all_by_label("fail").count(),
        2,
        "the unit's and the lot's"
    );
    // the figures on display: the axis's curves with the failing unit, the ARW strip
    let (curves, strips) = h
        .state()
        .lot
        .as_ref()
        .unwrap()
        .figures(h.state().spec.as_ref().map(|s| &s.spec));
    assert!(
        curves
            .unwrap()
            .legend()
            .iter()
            .any(|e| e.label == "fails: unit_2.csv")
    );
    assert_eq!(strips.len(), 1);
    // sort by N, largest first: the noisy unit on top
    // in the spec's unit (its ARW line); the header's button comes before the statistics
    // table's row of the same name
    h.get_all_by_label("N [deg/sqrt(h)]")
        .next()
        .unwrap()
        .click();
    h.run();
    h.get_by_label("N [deg/sqrt(h)] (asc)").click();
    h.run();
    let l = h.state().lot.as_ref().unwrap();
    assert_eq!(l.sort, (gyrolab::core::session::lot::LotColumn::N, true));
    let order = gyrolab::core::session::lot::order_by(&l.results, &l.axis, l.sort.0, l.sort.1);
    assert_eq!(order[0], 2);
    h.snapshot("lot_view");
    // the exports: the lot table and the report beside the files
    h.state_mut()
        .apply(Command::ExportLot(gyrolab::gui::lot::LotExport::Csv));
    h.state_mut()
        .apply(Command::ExportLot(gyrolab::gui::lot::LotExport::Report));
    assert!(h.state().error.is_none(), "{:?}", h.state().error);
    let csv = std::fs::read_to_string(dir.join("gyrolab-lot.csv")).unwrap();
    assert_eq!(csv.lines().count(), 5);
    let page = std::fs::read_to_string(dir.join("gyrolab-lot.html")).unwrap();
    assert!(page.contains("Lot of 4 files") && page.contains("FAIL"));
    // the figures on display as SVG: the axis's curves and the ARW strip, each a whole file
    h.state_mut()
        .apply(Command::ExportLot(gyrolab::gui::lot::LotExport::Figures(
            FigureFormat::Svg,
        )));
    assert!(h.state().error.is_none(), "{:?}", h.state().error);
    for name in ["lot_allan_rate", "lot_angle_random_walk_deg_sqrt_h_"] {
        let svg = std::fs::read_to_string(dir.join(format!("gyrolab-lot.{name}.svg"))).unwrap();
        assert!(svg.ends_with("</svg>\n"), "{name}");
    }
    // a unit opens alone; the lot stays a click away (the pointer away from the sort button,
    // whose tooltip covers the first rows)
    h.get_by_label("Lot").hover();
    h.run();
    h.get_by_label(" 3 unit_2.csv").click();
    h.run();
    h.state_mut().poll();
    h.state_mut().poll();
    h.run();
    let s = h.state().session.as_ref().unwrap_or_else(|| {
        panic!(
            "{:?} {:?} {}",
            h.state().error,
            h.state().busy,
            h.state().show_lot
        )
    });
    assert!(s.form.path.ends_with("unit_2.csv"));
    assert!(!h.state().show_lot);
    h.get_by_label("Lot view").click();
    h.run();
    assert!(h.state().show_lot);
    // a broken spec is an in-app error and keeps the loaded one
    let bad = dir.with_extension("bad.toml");
    std::fs::write(&bad, "part = 3\n").unwrap();
    h.state_mut().apply(Command::LoadSpec(bad));
    assert!(h.state().error.is_some());
    assert_eq!(h.state().spec.as_ref().unwrap().spec.part, "lot");
}

#[test]
fn a_single_log_is_checked_against_a_loaded_spec() {
    let spec = std::env::temp_dir().join(format!("gyrolab-gui-spec-{}.toml", std::process::id()));
    // the log's N is 0.005 deg/√s = 0.3 deg/√h: under a max of 0.45, over one of 0.2
    std::fs::write(
        &spec,
        "part = \"demo\"\nsource = \"test\"\n[gyro.angle_random_walk]\nunit = \"deg/sqrt(h)\"\nmax = 0.45\n",
    )
    .unwrap();
    let mut app = app_with(Some(static_log()));
    app.settings.tab = Tab::Allan;
    app.apply(Command::LoadSpec(spec.clone()));
    let mut h = harness(app);
    h.run();
    h.get_by_label("Datasheet check");
    h.get_by_label("demo (test)");
    h.get_by_label("ARW");
    assert!(
        h.get_all_by_label("pass").count() >= 2,
        "the line's and the log's"
    );
    let r = h
        .state()
        .session
        .as_ref()
        .unwrap()
        .check
        .clone()
        .unwrap()
        .unwrap();
    let c = &r.channels[0].checks[0];
    // the window's check is `gyrolab check`'s on the same file (the log's Q lifts the read-off at
    // τ = 1 s to 0.315 deg/√h, 5 % above N alone)
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_gyrolab"))
        .arg("check")
        .arg(static_log())
        .arg("--spec")
        .arg(&spec)
        .arg("--json")
        .output()
        .unwrap();
    let cli: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let m = cli["channels"][0]["checks"][0]["measured"]
        .as_f64()
        .unwrap();
    assert!(
        (c.measured.unwrap() / m - 1.0).abs() < 1e-12,
        "{c:?} vs {m}"
    );
    assert_eq!(cli["verdict"], "pass");
    // the datasheet's curve on the Allan figure, dashed
    let figs = gyrolab::gui::plots::current_figures(h.state());
    assert!(figs[0].items.iter().any(|i| {
        i.label.as_deref() == Some("demo datasheet")
            && matches!(
                i.shape,
                gyrolab::core::figure::model::Shape::Line { dashed: true, .. }
            )
    }));
    // a tighter spec fails
    std::fs::write(
        &spec,
        "part = \"demo\"\nsource = \"test\"\n[gyro.angle_random_walk]\nunit = \"deg/sqrt(h)\"\nmax = 0.2\n",
    )
    .unwrap();
    h.state_mut().apply(Command::LoadSpec(spec));
    h.run();
    assert!(h.get_all_by_label("fail").count() >= 2);
    h.get_by_label("clear").click();
    h.run();
    assert!(h.state().spec.is_none());
    assert!(h.state().session.as_ref().unwrap().check.is_none());
    h.get_by_label("no spec loaded");
}

/// The Teach view: opened from the start page with no log, it draws core's theory of the
/// sliders' terms and follows a slider: raising N widens the τ range N dominates, and switching
/// K off removes its line and its region.
#[test]
fn the_teach_view_follows_its_sliders() {
    let mut h = harness(app_with(None));
    h.run();
    h.get_by_label("Teach: the Allan deviation of the noise terms")
        .click();
    h.run();
    assert!(h.state().show_teach);
    h.get_by_label("Where each term dominates");
    h.get_by_label("Theoretical Allan deviation of the terms set");
    let span = |c: &gyrolab::core::noise::theory::TheoryCurve, name: &str| {
        c.regions
            .iter()
            .find(|r| r.name == name)
            .map(|r| (r.tau_to_s / r.tau_from_s).log10())
            .unwrap_or(0.0)
    };
    h.snapshot("teach_view");
    let before = h.state().teach.curve().unwrap();
    h.state_mut().teach.terms[gyrolab::core::units::Term::N].1 += 0.5;
    h.run();
    let after = h.state().teach.curve().unwrap();
    assert!(
        span(&after, "N") > span(&before, "N") + 0.5,
        "{before:?} {after:?}"
    );
    h.state_mut().teach.terms[gyrolab::core::units::Term::K].0 = false;
    h.run();
    let no_k = h.state().teach.curve().unwrap();
    assert!(no_k.terms.iter().all(|c| c.name != "K"));
    assert!(no_k.regions.iter().all(|r| r.name != "K"));
    // one simulated log: simulated on a worker (the window's TeachDraw job), then its estimate
    // follows N without a new draw
    h.state_mut().blocking = false;
    h.state_mut().teach = gyrolab::gui::teach::Teach::default();
    h.get_by_label("one simulated log of these terms").click();
    h.step();
    h.step();
    assert!(h.state().teach.show_draw);
    let start = std::time::Instant::now();
    while h.state().teach.draw.is_none() && start.elapsed().as_secs() < 120 {
        assert!(h.state().teach.drawing(), "a draw is on its way");
        std::thread::sleep(std::time::Duration::from_millis(50));
        h.step();
    }
    h.run();
    assert!(!h.state().teach.drawing());
    let spec = h.state().teach.spec();
    assert_eq!(
        h.state().teach.draw.clone().unwrap().unwrap(),
        gyrolab::core::simulate::envelope::Draw::new(spec.rate_hz, spec.duration_s, 1).unwrap(),
        "the worker's draw is core's"
    );
    h.state_mut().blocking = true;
    h.get_by_label("New draw");
    let draw = h.state().teach.draw.clone().unwrap().unwrap();
    let e1 = draw.estimate(&h.state().teach.amplitudes());
    h.snapshot("teach_view_draw");
    h.state_mut().teach.terms[gyrolab::core::units::Term::N].1 += 0.3;
    h.run();
    assert_eq!(
        h.state().teach.draw.clone().unwrap().unwrap(),
        draw,
        "no new simulation"
    );
    let e2 = draw.estimate(&h.state().teach.amplitudes());
    // at τ ≈ 1 s, where N dominates, the estimate doubles with N (10^0.3)
    let j = e1.iter().position(|p| p.0 >= 1.0).unwrap();
    assert!(e2[j].1 > 1.7 * e1[j].1, "{} {}", e1[j].1, e2[j].1);
    h.get_by_label("New draw").click();
    h.run();
    assert_eq!(h.state().teach.draw_seed, 2);
    assert_ne!(h.state().teach.draw.clone().unwrap().unwrap(), draw);
}

/// The envelope in the Teach view: core's envelope of the sliders' terms (200 runs, here of
/// 1000 s at 10 Hz), its bands on the figure, its coverage in the side panel; moving a slider
/// makes it another terms' envelope, no longer drawn.
#[test]
fn the_teach_view_shows_the_envelope_of_its_terms() {
    let mut app = app_with(None);
    app.show_teach = true;
    app.blocking = true;
    app.teach.log_rate_hz = 1.0;
    app.teach.log_duration_s = 3.0;
    let mut h = harness(app);
    h.run();
    h.get_by_label("Envelope of 200 simulated logs").click();
    h.run();
    let e = h.state().teach.current_envelope().cloned().unwrap();
    let direct = gyrolab::core::simulate::envelope::envelope(
        &h.state().teach.sim_spec(),
        200,
        gyrolab::core::allan::Estimator::Overlapping,
        None,
        |_| {},
    )
    .unwrap();
    assert_eq!(e, direct);
    h.get_by_label_contains("of the runs' 68 % intervals hold the truth");
    let c = h.state().teach.curve().unwrap();
    let fig = gyrolab::core::figure::theory::theory_figure(&c, Some(&e), None, None);
    assert!(
        fig.items
            .iter()
            .any(|i| i.label.as_deref() == Some("16–84 % of runs"))
    );
    h.snapshot("teach_view_envelope");
    h.state_mut().teach.terms[gyrolab::core::units::Term::N].1 += 0.2;
    h.run();
    assert!(h.state().teach.current_envelope().is_none());
    h.get_by_label("the envelope shown was of other terms: press again for these");
}

/// The record-length planner in the Teach view: its answers are core's plans of the sliders'
/// terms, and they change with the target (a tighter one needs a longer record; "resolved"
/// another sentence), without touching the theory.
#[test]
fn the_planner_answer_changes_with_the_target() {
    use gyrolab::core::noise::planner::{Target, plan};
    use gyrolab::core::units::Term;
    let mut app = app_with(None);
    app.show_teach = true;
    let mut h = harness(app);
    h.run();
    h.get_by_label("How long to record").click();
    h.run();
    assert!(h.state().teach.show_plan);
    let spec = h.state().teach.spec();
    let b10 = plan(&spec, Term::B, Target::Within(0.10)).unwrap();
    let said = |d: f64| gyrolab::core::noise::planner::say_duration(d);
    h.get_by_label_contains(&format!(
        "B within ±10 %: record about {}",
        said(b10.duration_s.unwrap())
    ));
    h.get_by_label("How long to record: each term's 68 % interval against record length");
    h.snapshot("teach_view_plan");
    let theory = h.state().teach.curve();
    h.state_mut().teach.plan_within_pct = 5.0;
    h.run();
    let b5 = plan(&spec, Term::B, Target::Within(0.05)).unwrap();
    assert!(b5.duration_s.unwrap() > 3.0 * b10.duration_s.unwrap());
    h.get_by_label_contains(&format!(
        "B within ±5 %: record about {}",
        said(b5.duration_s.unwrap())
    ));
    h.get_by_label("resolved").click();
    h.run();
    assert_eq!(h.state().teach.plan_target(), Target::Resolved);
    let k = plan(&spec, Term::K, Target::Resolved).unwrap();
    h.get_by_label_contains(&format!(
        "K resolved: record about {}",
        said(k.duration_s.unwrap())
    ));
    assert_eq!(h.state().teach.curve(), theory, "the theory is untouched");
}

/// A real log in the Teach view: "Take the terms from …" sets the sliders to the log's own
/// five-term fit, its rate and length, draws its Allan deviation over their theory, and says what
/// the planner makes of its length; the envelope is then of logs simulated from that fit.
#[test]
fn the_teach_view_takes_the_terms_of_the_open_log() {
    use gyrolab::core::units::Term;
    let mut app = app_with(Some(small_log()));
    app.show_teach = true;
    app.blocking = true;
    let mut h = harness(app);
    h.run();
    h.get_by_label("Take the terms from small.csv").click();
    h.run();
    let (fit, points, rate, n) = {
        let s = h.state().session.as_ref().unwrap();
        (
            s.allan.noise.fit.clone().unwrap(),
            s.allan.allan.points.clone(),
            s.series().rate_hz,
            s.series().samples.len(),
        )
    };
    let t = &h.state().teach;
    let spec = t.spec();
    for (i, term) in [Term::Q, Term::N, Term::B, Term::K, Term::R]
        .into_iter()
        .enumerate()
    {
        let v = fit.get(term).and_then(|e| e.value).unwrap_or(0.0);
        let set = spec.terms.0[i];
        assert!((set - v).abs() <= 1e-12 * v.abs(), "{term:?}: {set} vs {v}");
    }
    assert!((spec.rate_hz - rate).abs() < 1e-9 && (spec.duration_s - n as f64 / rate).abs() < 1e-6);
    let o = t.overlay.clone().unwrap();
    assert_eq!(o.points.len(), points.len());
    assert!(
        o.points
            .iter()
            .zip(&points)
            .all(|(a, p)| a.0 == p.tau && a.1 == p.adev)
    );
    h.get_by_label_contains("draw small.csv over the theory");
    h.snapshot("teach_view_log_taken");
    h.get_by_label_contains("Its fit's own 68 % intervals:");
    h.get_by_label_contains(&format!(
        "By the planner, {}",
        gyrolab::core::noise::planner::log_sentence(&spec)
    ));
    h.get_by_label("Envelope of 200 simulated logs").click();
    h.run();
    let e = h.state().teach.current_envelope().cloned().unwrap();
    assert_eq!(e.runs, 200);
    let sim = h.state().teach.sim_spec();
    assert_eq!(
        (sim.terms[Term::N], sim.terms[Term::B], sim.rate_hz),
        (spec.terms[Term::N], spec.terms[Term::B], rate)
    );
    h.snapshot("teach_view_log");
}

/// The guided reading on the Allan tab: the checkbox draws core's reading over the plot (the
/// regions' bands and names, the read-off labels, the few-clusters mark).
#[test]
fn the_guided_reading_annotates_the_allan_plot() {
    let mut h = harness(app_with(Some(small_log())));
    h.run();
    h.get_by_label("guided reading").click();
    h.run();
    assert!(h.state().settings.guided_reading);
    let rep = h.state().session.as_ref().unwrap().allan.clone();
    let r = gyrolab::core::noise::explain::reading(&rep);
    assert!(r.few_clusters.is_some() && !r.readoffs.is_empty());
    h.snapshot("allan_guided_reading");
    h.get_by_label("guided reading").click();
    h.run();
    assert!(!h.state().settings.guided_reading);
}

/// "Export exercise" in the Teach view writes core's exercise of the sliders' terms into the
/// folder typed, and says so; a second press keeps the first exercise and says why.
#[test]
fn the_teach_view_exports_an_exercise() {
    let dir = std::env::temp_dir().join(format!("gyrolab-gui-exercise-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut app = app_with(None);
    app.show_teach = true;
    app.teach.log_rate_hz = 1.0;
    app.teach.log_duration_s = 3.0;
    app.teach.exercise_dir = dir.display().to_string();
    let mut h = harness(app);
    h.run();
    h.get_by_label("Export exercise").click();
    h.run();
    let log = dir.join(gyrolab::core::simulate::exercise::LOG_NAME);
    let answer = dir.join(gyrolab::core::simulate::exercise::ANSWER_NAME);
    assert!(log.exists() && answer.exists());
    h.get_by_label_contains("hand out the log, keep the answers");
    let a: gyrolab::core::simulate::exercise::Answer =
        serde_json::from_str(&std::fs::read_to_string(&answer).unwrap()).unwrap();
    let spec = h.state().teach.sim_spec();
    assert_eq!(
        (
            a.truth.spec.terms[Term::N],
            a.truth.spec.terms[Term::K],
            a.truth.spec.rate_hz
        ),
        (spec.terms[Term::N], spec.terms[Term::K], spec.rate_hz)
    );
    let before = std::fs::read(&log).unwrap();
    h.get_by_label("Export exercise").click();
    h.run();
    h.get_by_label_contains("exists: choose another folder");
    assert_eq!(std::fs::read(&log).unwrap(), before);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The top bar changes the window's settings only through `Command`s, applied after the frame:
/// choosing the decade grid reloads the log on it, the unit system follows its combo box, and
/// the Teach toggle opens the Teach view.
#[test]
fn the_top_bar_changes_settings_through_commands() {
    use gyrolab::core::allan::TauGrid;
    use gyrolab::core::session::rules::UnitSystem;
    let mut h = harness(app_with(Some(small_log())));
    h.run();
    let octave = h.state().session.as_ref().unwrap().allan.allan.points.len();
    assert_eq!(h.state().settings.grid, TauGrid::Octave);
    h.get_by_label("τ grid").click();
    h.run();
    h.get_by_label("decade").click();
    h.run();
    assert_eq!(h.state().settings.grid, TauGrid::Decade);
    let s = h.state().session.as_ref().unwrap();
    assert_eq!(
        s.allan.allan.taus, "decade",
        "the log is read again on the new grid"
    );
    assert!(s.allan.allan.points.len() < octave);
    h.get_by_label("units").click();
    h.run();
    h.get_by_label("Paper").click();
    h.run();
    assert_eq!(h.state().settings.units_shown, UnitSystem::Paper);
    assert!(!h.state().show_teach);
    h.get_by_label("Teach").click();
    h.run();
    assert!(h.state().show_teach);
}

/// Issue 32: a drag across the raw trace (with "drag to exclude" ticked) leaves that range out:
/// the side panel lists it, the kept duration and the noise terms change, the Allan curve, the
/// ACF and the spectrum are drawn anew; putting it back restores them. A click (a drag of zero
/// width), a drag over the excluded range and one outside the data change nothing or join.
/// The open log's kept seconds and its fitted N.
fn kept_and_n(app: &GyrolabApp) -> (f64, Option<f64>) {
    let s = app.session.as_ref().unwrap();
    let n = s
        .allan
        .noise
        .fit
        .as_ref()
        .and_then(|f| f.get(Term::N))
        .and_then(|e| e.value);
    (s.allan.allan.segments.kept_s, n)
}

#[test]
fn a_drag_on_the_traces_excludes_a_range_and_putting_it_back_restores_it() {
    let mut h = harness(app_with(Some(small_log())));
    h.state_mut().settings.tab = Tab::Traces;
    h.run();
    // what the tabs draw, and what the session says
    let drawn = |h: &mut egui_kittest::Harness<'_, GyrolabApp>| {
        let mut figs = Vec::new();
        for tab in [Tab::Allan, Tab::Correlation, Tab::Spectrum] {
            h.state_mut().settings.tab = tab;
            h.run();
            figs.push(
                gyrolab::gui::plots::current_figures(h.state())
                    .iter()
                    .flat_map(|f| f.items.iter().flat_map(|i| i.points()))
                    .collect::<Vec<_>>(),
            );
        }
        h.state_mut().settings.tab = Tab::Traces;
        h.run();
        let (kept, n) = kept_and_n(h.state());
        (kept, n, figs)
    };
    let (kept0, n0, figs0) = drawn(&mut h);
    assert!((kept0 - 600.0).abs() < 0.1, "{kept0}");
    h.get_by_label("drag to exclude").click();
    h.run();
    assert!(h.state().settings.drag_exclude);
    // the raw trace lies under the checkbox row; drag across a third of its width
    let cb = h.get_by_label("drag to exclude").rect();
    let (y, x0, x1) = (cb.bottom() + 120.0, cb.left() + 150.0, cb.left() + 450.0);
    let drag = |h: &mut egui_kittest::Harness<'_, GyrolabApp>, a: f32, b: f32| {
        h.hover_at(egui::pos2(a, y));
        h.run();
        h.drag_at(egui::pos2(a, y));
        h.run();
        for k in 1..=4 {
            h.hover_at(egui::pos2(a + (b - a) * k as f32 / 4.0, y));
            h.run();
        }
        h.drop_at(egui::pos2(b, y));
        h.run();
    };
    drag(&mut h, x0, x1);
    let ex = h.state().session.as_ref().unwrap().form.exclude.clone();
    let parsed: gyrolab::core::segments::Exclusions = ex.parse().unwrap();
    assert_eq!(parsed.0.len(), 1, "{ex:?}; {:?}", h.state().info);
    let [a, b] = parsed.0[0];
    assert!(a > 0.0 && b > a + 30.0 && b < 600.0, "{a}–{b}");
    let (kept1, n1, figs1) = drawn(&mut h);
    assert!(
        (kept1 - (600.0 - (b - a))).abs() < 0.1,
        "{kept1} after excluding {a}–{b}"
    );
    assert_ne!(n1, n0, "the noise terms follow the exclusion");
    for (i, (f0, f1)) in figs0.iter().zip(&figs1).enumerate() {
        assert_ne!(f0, f1, "tab {i} is drawn anew");
    }
    // the side panel lists the range
    h.get_by_label_contains(&format!("{a}–{b} s ("));
    // a click (zero width) changes nothing, and says why
    h.hover_at(egui::pos2(x1 + 50.0, y));
    h.run();
    h.drag_at(egui::pos2(x1 + 50.0, y));
    h.run();
    h.drop_at(egui::pos2(x1 + 50.0, y));
    h.run();
    assert_eq!(h.state().session.as_ref().unwrap().form.exclude, ex);
    // a drag over the excluded range joins it; the core rules for one outside the data are
    // tested with the exclusion list (segments::tests)
    drag(&mut h, x0 + 50.0, x1 + 100.0);
    let joined: gyrolab::core::segments::Exclusions = h
        .state()
        .session
        .as_ref()
        .unwrap()
        .form
        .exclude
        .parse()
        .unwrap();
    assert_eq!(joined.0.len(), 1, "{joined:?}");
    assert!(joined.0[0][0] == a && joined.0[0][1] > b, "{joined:?}");
    // put back: the log as it was
    h.get_by_label("put back").click();
    h.run();
    assert!(h.state().session.as_ref().unwrap().form.exclude.is_empty());
    let (kept2, n2, figs2) = drawn(&mut h);
    assert_eq!((kept2, n2), (kept0, n0));
    assert_eq!(figs2, figs0);
}

/// The warming log ([`common::warming_csv`]) in this process's directory.
fn warming_log() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gyrolab-gui-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    common::warming_csv(&dir)
}

/// The open log's dynamic deviation, as the Dynamic tab draws it.
fn dynamic_of(s: &gyrolab::gui::Session) -> gyrolab::core::noise::dynamic::DynamicAllan {
    s.dynamic
        .as_ref()
        .unwrap()
        .as_ref()
        .unwrap()
        .dynamic
        .clone()
}

/// The Dynamic tab: the heat map and the tracks of the open log; a click on the heat map picks
/// the window whose curve is drawn; the warm-up's exclusion, one click, leaves its seconds out
/// and changes the noise terms.
#[test]
fn the_dynamic_tab_follows_its_cursor_and_excludes_the_warm_up() {
    let mut h = harness(app_with(Some(warming_log())));
    h.state_mut().settings.tab = Tab::Dynamic;
    h.run();
    let names = |h: &egui_kittest::Harness<'_, GyrolabApp>| {
        gyrolab::gui::plots::current_figures(h.state())
            .into_iter()
            .map(|f| f.name)
            .collect::<Vec<_>>()
    };
    assert_eq!(
        names(&h),
        ["dynamic", "dynamic_window", "dynamic_n", "dynamic_b"]
    );
    let window_line = |h: &egui_kittest::Harness<'_, GyrolabApp>| {
        let figs = gyrolab::gui::plots::current_figures(h.state());
        figs[1].items[1].points()
    };
    let s = h.state().session.as_ref().unwrap();
    let d = dynamic_of(s);
    assert_eq!(s.dynamic_cursor, 0);
    assert_eq!(d.t_center_s.len(), 15, "{:?}", d.t_center_s);
    let first = window_line(&h);
    // a click on the heat map's right part picks a later window, and its curve is drawn
    let r = h.get_by_label("window [s]").rect();
    let at = egui::pos2(r.left() + 350.0, r.bottom() + 150.0);
    h.hover_at(at);
    h.run();
    h.drag_at(at);
    h.run();
    h.drop_at(at);
    h.run();
    let k = h.state().session.as_ref().unwrap().dynamic_cursor;
    assert!(k > 0, "the cursor stays at {k}");
    let expect: Vec<f64> = d.values[k].iter().flatten().map(|v| v.log10()).collect();
    let later = window_line(&h);
    assert_ne!(later, first);
    assert_eq!(later.iter().map(|p| p[1]).collect::<Vec<_>>(), expect);
    // the warm-up: found, and left out with one click
    let w = d.warmup.clone().expect("the warm-up is found");
    assert!(w.end_s > 120.0 && w.end_s < 900.0, "{w:?}");
    let n_of = |h: &egui_kittest::Harness<'_, GyrolabApp>| kept_and_n(h.state());
    let (kept0, n0) = n_of(&h);
    assert!((kept0 - 2400.0).abs() < 0.1, "{kept0}");
    h.get_by_label_contains("exclude the warm-up").click();
    h.run();
    h.run();
    let s = h.state().session.as_ref().unwrap();
    let ex: gyrolab::core::segments::Exclusions = s.form.exclude.parse().unwrap();
    assert_eq!(ex.0.len(), 1, "{ex:?}");
    assert!(
        ex.0[0][0] == 0.0 && (ex.0[0][1] - w.end_s).abs() < 0.06,
        "{ex:?} {w:?}"
    );
    let (kept1, n1) = n_of(&h);
    assert!((kept1 - (2400.0 - ex.0[0][1])).abs() < 0.1, "{kept1}");
    assert_ne!(n1, n0, "the noise terms follow the exclusion");
    // the heat map is made anew: the windows inside the exclusion hold nothing now
    let d1 = dynamic_of(s);
    let inside: Vec<usize> = (0..d1.t_center_s.len())
        .filter(|&j| d1.t_center_s[j] + d1.window_s / 2.0 <= ex.0[0][1])
        .collect();
    assert!(!inside.is_empty(), "{:?} {ex:?}", d1.t_center_s);
    for j in inside {
        assert!(d.values[j].iter().any(|v| v.is_some()));
        assert!(
            d1.values[j].iter().all(|v| v.is_none()),
            "{:?}",
            d1.values[j]
        );
    }
    h.get_by_label_contains("without gaps or exclusions only");
}
