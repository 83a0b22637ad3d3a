//! The top bar, the start page and the side panel: forms, tables and sliders. Each returns its
//! side effects as [`Command`]s.

use super::{Command, GyrolabApp, UnitSystem};
use crate::core::allan::{Estimator, TauGrid};
use crate::core::figure::FigureFormat;
use crate::core::log::Quantity;
use crate::core::noise::fit::TermEstimate;
use crate::core::session::settings::{Decimate, MAX_LOWPASS_FRACTION};
use crate::core::timeseries::arma::Order;
use crate::core::units::{Term, Unit, sig};

use crate::core::noise::explain::term_lesson as explain;

const RUN_TEST_HELP: &str = "Run test: the series is cut into segments and each segment's variance is compared with a threshold; a stationary series gives a random-looking sequence of above/below signs. Too few runs (long stretches) or too many (alternation) reject stationarity at the chosen significance.";
const AIC_HELP: &str = "AIC = −2 log L + 2k rewards likelihood and penalises parameters (k = p + q + 1); BIC penalises more for long series. Each cell shows Δ, its criterion minus the best model's, over the criterion itself, and is coloured by Δ. Click a cell to draw that model on every plot, see its residuals and filter with it. A marks the best by AIC, B the best by BIC; ≈ a model whose AR and MA roots nearly cancel (it is a smaller model with redundant parameters); (x) a fit whose optimiser did not converge.";
use crate::core::session::rules::{self, DELTA_HELP};

pub(super) fn top_bar(app: &mut GyrolabApp, ui: &mut egui::Ui, cmds: &mut Vec<Command>) {
    ui.horizontal_wrapped(|ui| {
        ui.strong("gyrolab");
        ui.menu_button("Open…", |ui| {
            if ui
                .button("A log…")
                .on_hover_text("Ctrl+O; or drop a file on the window")
                .clicked()
            {
                cmds.push(Command::OpenDialog);
                ui.close();
            }
            if ui
                .button("Several logs (a lot)…")
                .on_hover_text("several logs as a lot: their curves overlaid, a lot table, each term's spread (or drop several files)")
                .clicked()
            {
                cmds.push(Command::OpenManyDialog);
                ui.close();
            }
            if ui
                .button("A folder (a lot)…")
                .on_hover_text("every log in a folder as a lot")
                .clicked()
            {
                cmds.push(Command::OpenFolderDialog);
                ui.close();
            }
            if ui.button("The bundled sample").clicked() {
                cmds.push(Command::OpenSample);
                ui.close();
            }
        });
        if app.lot.is_some() {
            let mut on = app.show_lot;
            if ui
                .toggle_value(&mut on, "Lot view")
                .on_hover_text("the lot, or the single log opened from it")
                .changed()
            {
                cmds.push(Command::ShowLot(on));
            }
        }
        if ui.button("Simulate…").clicked() {
            app.sim.open = !app.sim.open;
        }
        ui.toggle_value(&mut app.show_teach, "Teach")
            .on_hover_text("the theory of the noise terms, live: sliders for Q N B K R");
        ui.separator();
        let before = (
            app.settings.estimator,
            app.settings.grid,
            app.settings.family_overlay,
            app.settings.terms_from_overlay,
        );
        egui::ComboBox::from_label("estimator")
            .selected_text(app.settings.estimator.name())
            .show_ui(ui, |ui| {
                ui.selectable_value(
                    &mut app.settings.estimator,
                    Estimator::Overlapping,
                    "overlapping",
                );
                ui.selectable_value(
                    &mut app.settings.estimator,
                    Estimator::NonOverlapping,
                    "non-overlapping (paper)",
                );
            });
        {
            use crate::core::allan::family::FamilyEstimator as F;
            let name = |o: Option<F>| o.map(|e| e.name()).unwrap_or("none");
            egui::ComboBox::from_label("overlay")
                .selected_text(name(app.settings.family_overlay))
                .show_ui(ui, |ui| {
                    for (o, what) in [
                        (None, "nothing"),
                        (Some(F::Mdev), "modified Allan: white vs flicker angle noise"),
                        (Some(F::Hdev), "Hadamard: blind to a rate ramp, so K shows"),
                        (Some(F::Ohdev), "overlapping Hadamard"),
                        (Some(F::Totdev), "total: more degrees of freedom at long τ"),
                        (Some(F::Theoh), "ThêoH: Allan, then Thêo1 to 0.75 of the record"),
                    ] {
                        ui.selectable_value(
                            &mut app.settings.family_overlay,
                            o,
                            format!("{} — {what}", name(o)),
                        );
                    }
                })
                .response
                .on_hover_text("another member of the Allan family over the Allan curve, with its 68 % band (TDEV, MTIE and TIE rms are angles: gyrolab allan --estimator gives them)");
        }
        egui::ComboBox::from_label("τ grid")
            .selected_text(app.settings.grid.to_string())
            .show_ui(ui, |ui| {
                for g in [
                    TauGrid::Octave,
                    TauGrid::Decade,
                    TauGrid::Log(10),
                    TauGrid::All,
                ] {
                    ui.selectable_value(&mut app.settings.grid, g, g.to_string());
                }
            });
        // 'all' on a long log is capped by core's rule (AllanSettings::grid_for), which the
        // report's warnings state; the setting itself is kept
        if before
            != (
                app.settings.estimator,
                app.settings.grid,
                app.settings.family_overlay,
                app.settings.terms_from_overlay,
            )
        {
            cmds.push(Command::Reload);
        }
        egui::ComboBox::from_label("units")
            .selected_text(format!("{:?}", app.settings.units_shown))
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut app.settings.units_shown, UnitSystem::Native, "Native");
                ui.selectable_value(&mut app.settings.units_shown, UnitSystem::Paper, "Paper");
                ui.selectable_value(&mut app.settings.units_shown, UnitSystem::Kalibr, "Kalibr");
            });
        ui.separator();
        if app.show_lot && app.lot.is_some() {
            for format in [FigureFormat::Png, FigureFormat::Svg] {
                if ui
                    .button(format!("Export {}", format.extension().to_uppercase()))
                    .on_hover_text(format!(
                        "the lot's figures on display beside its first file (gyrolab-lot.NAME.{})",
                        format.extension()
                    ))
                    .clicked()
                {
                    cmds.push(Command::ExportLot(super::lot::LotExport::Figures(format)));
                }
            }
        } else if app.session.is_some() {
            if ui
                .button("Export JSON")
                .on_hover_text(
                    "the full report, as `gyrolab analyze --json`, with the settings in use",
                )
                .clicked()
            {
                cmds.push(Command::ExportJson);
            }
            if ui
                .button("Export CSV")
                .on_hover_text("the noise coefficients")
                .clicked()
            {
                cmds.push(Command::ExportCsv);
            }
            for (format, what) in [
                (FigureFormat::Png, "PNG (2× pixels)"),
                (FigureFormat::Svg, "SVG"),
            ] {
                if ui
                    .button(format!("Export {}", format.extension().to_uppercase()))
                    .on_hover_text(format!(
                        "the current tab's plot as {what} beside the log (FILE.allan.{ext}, FILE.acf.{ext}, …), drawn from the results as on screen; traces over the whole log",
                        ext = format.extension()
                    ))
                    .clicked()
                {
                    cmds.push(Command::ExportFigures(format));
                }
            }
        }
        if !app.busy.is_empty() {
            ui.spinner();
            let mut what: Vec<String> = app.busy.values().cloned().collect();
            if app.busy.contains_key(&super::Job::Lot) {
                let (done, total) = app.lot_progress();
                what.push(format!("{done}/{total} files"));
            }
            ui.label(what.join("; "));
            if ui
                .button("Cancel")
                .on_hover_text("stop the running work; the results shown stay")
                .clicked()
            {
                cmds.push(Command::CancelJob);
            }
        }
    });
    if let Some(e) = app.error.clone() {
        // wrapped: a refusal's remedy comes at the end of a long line
        ui.horizontal_wrapped(|ui| {
            ui.colored_label(ui.visuals().error_fg_color, format!("Error: {e}"));
            if ui.small_button("dismiss").clicked() {
                app.error = None;
            }
        });
    }
    if let Some(i) = app.info.clone() {
        ui.horizontal_wrapped(|ui| {
            ui.label(i);
            if ui.small_button("ok").clicked() {
                app.info = None;
            }
        });
    }
    if app.sim.open {
        simulate_form(app, ui, cmds);
    }
}

fn simulate_form(app: &mut GyrolabApp, ui: &mut egui::Ui, cmds: &mut Vec<Command>) {
    ui.group(|ui| {
        ui.label("Simulate a 100 Hz gyro (deg/s): move a slider and the Allan plot follows.");
        let f = &mut app.sim;
        let mut changed = false;
        ui.horizontal_wrapped(|ui| {
            let mut s = |ui: &mut egui::Ui,
                         v: &mut f64,
                         range: std::ops::RangeInclusive<f64>,
                         name: &str,
                         term: Option<Term>| {
                let r = ui.add(egui::Slider::new(v, range).logarithmic(true).text(name));
                let r = match term {
                    Some(t) => r.on_hover_text(explain(t)),
                    None => r,
                };
                changed |= r.drag_stopped() || (r.changed() && !r.dragged());
            };
            s(ui, &mut f.q, 0.0..=1e-2, "Q deg", Some(Term::Q));
            s(ui, &mut f.n, 0.0..=0.1, "N deg/√s", Some(Term::N));
            s(ui, &mut f.b, 0.0..=0.05, "B deg/s", Some(Term::B));
            s(ui, &mut f.k, 0.0..=1e-3, "K deg/s/√s", Some(Term::K));
            s(ui, &mut f.r, 0.0..=1e-4, "R deg/s²", Some(Term::R));
            s(ui, &mut f.bias, 0.0..=10.0, "bias deg/s", None);
            s(ui, &mut f.duration_s, 60.0..=14_400.0, "duration s", None);
        });
        if changed || ui.button("Simulate").clicked() {
            cmds.push(Command::Simulate);
        }
    });
}

pub(super) fn start_page(app: &mut GyrolabApp, ui: &mut egui::Ui, cmds: &mut Vec<Command>) {
    ui.vertical_centered(|ui| {
        ui.add_space(60.0);
        ui.heading("gyrolab — random error of MEMS gyroscopes");
        ui.label("Allan deviation with confidence intervals, the noise terms Q N B K R, the run test, ACF/PACF, ARMA by AIC and an ARMA-based Kalman filter.");
        ui.add_space(20.0);
        if ui.button("Open a log…").clicked() {
            cmds.push(Command::OpenDialog);
        }
        if ui
            .button("Open several logs or a folder…")
            .on_hover_text("a lot of units: their Allan curves overlaid, a lot table, each term's spread, verdicts against a spec")
            .clicked()
        {
            cmds.push(Command::OpenFolderDialog);
        }
        if ui.button("Open the bundled sample").clicked() {
            cmds.push(Command::OpenSample);
        }
        if ui.button("Simulate a sensor…").clicked() {
            app.sim.open = true;
        }
        if ui
            .button("Teach: the Allan deviation of the noise terms")
            .on_hover_text("sliders for Q N B K R, a Gauss–Markov term and a sine; the theory redrawn as you drag")
            .clicked()
        {
            app.show_teach = true;
        }
        if !app.settings.recent.is_empty() {
            ui.add_space(20.0);
            ui.label("Recent files:");
            for p in app.settings.recent.clone() {
                if ui.link(p.display().to_string()).clicked() {
                    cmds.push(Command::Open(p));
                }
            }
        }
    });
}

fn term_value(
    e: &TermEstimate,
    sys: UnitSystem,
    u: Unit,
) -> (Option<f64>, Option<f64>, Option<f64>, String) {
    let v = crate::core::session::rules::shown(e, sys, u);
    (v.value, v.lo, v.hi, v.unit)
}

/// Every axis of a multi-axis log: N, B, K of each (slope read-off or fit) in the unit system
/// shown, and the Kalibr export.
fn axes_table(
    ch: &crate::core::noise::MultiReport,
    sys: UnitSystem,
    from: &mut crate::core::noise::kalibr::KalibrFrom,
    allow_motion: &bool,
    ui: &mut egui::Ui,
    cmds: &mut Vec<Command>,
) {
    use crate::core::noise::kalibr::KalibrFrom;
    ui.heading("All axes").on_hover_text(
        "each gyro and accelerometer axis of the log analysed on its own (in parallel); N, B, K in the unit system chosen above",
    );
    if let Some(t) = &ch.input.topic {
        ui.label(format!("IMU source {t}"));
    }
    ui.horizontal(|ui| {
        ui.label("from");
        ui.radio_value(from, KalibrFrom::Slopes, "slope read-off");
        ui.radio_value(from, KalibrFrom::Fit, "five-term fit");
    });
    let mut notes = Vec::new();
    egui::Grid::new("axes")
        .striped(true)
        .num_columns(4)
        .show(ui, |ui| {
            ui.label("axis");
            for t in [Term::N, Term::B, Term::K] {
                ui.label(egui::RichText::new(t.name()).strong())
                    .on_hover_text(explain(t));
            }
            ui.end_row();
            for c in &ch.channels {
                let Ok(u) = c.units.parse::<Unit>() else {
                    continue;
                };
                ui.label(&c.name).on_hover_text(format!(
                    "{} samples at {} Hz, {}",
                    c.samples,
                    sig(c.rate_hz, 5),
                    c.units
                ));
                for t in [Term::N, Term::B, Term::K] {
                    let Some(e) = crate::core::noise::kalibr::axis_term(c, t, *from) else {
                        ui.label("—");
                        continue;
                    };
                    let (v, lo, hi, unit) = term_value(e, sys, u);
                    ui.label(format!("{} {unit}", fmt(v)))
                        .on_hover_text(format!(
                            "{}: 68 % interval [{}, {}] {unit}",
                            e.term.long_name_for(u.sensor()),
                            fmt(lo),
                            fmt(hi)
                        ));
                    if !e.warnings.is_empty() {
                        notes.push(format!(
                            "{} {}: {}",
                            c.name,
                            t.name(),
                            e.warnings.join("; ")
                        ));
                    }
                }
                ui.end_row();
            }
        });
    egui::CollapsingHeader::new(format!("{} note(s) on the axes", notes.len()))
        .id_salt("axes_notes")
        .default_open(false)
        .show(ui, |ui| {
            for n in notes {
                ui.colored_label(ui.visuals().warn_fg_color, format!("! {n}"));
            }
        });
    if ui
        .button("Export Kalibr imu.yaml")
        .on_hover_text(
            "Kalibr's IMU noise file beside the log: noise densities (N) and random walks (K) of the gyro and accelerometer in SI, the worst axis of each, from the source chosen above",
        )
        .clicked()
    {
        cmds.push(Command::ExportKalibr);
    }
    let mut allow = *allow_motion;
    if ui
        .checkbox(&mut allow, "write a moving log")
        .on_hover_text("Kalibr's file even where the log seems to move (its numbers then describe the motion, not the sensor's noise; gyrolab kalibr --allow-motion)")
        .changed()
    {
        cmds.push(Command::SetKalibrAllowMotion(allow));
    }
}

fn fmt(v: Option<f64>) -> String {
    v.map(|x| sig(x, 4)).unwrap_or_else(|| "—".into())
}

pub(super) fn side_panel(app: &mut GyrolabApp, ui: &mut egui::Ui, cmds: &mut Vec<Command>) {
    let sys = app.settings.units_shown;
    let knobs = SliderKnobs::of(&app.settings);
    let mut kalibr_from = app.settings.kalibr_from;
    let allow_motion = app.settings.kalibr_allow_motion;
    let check_from = app.settings.check_from;
    let mut rank_by_bic = app.settings.rank_by_bic;
    let overlay = app
        .settings
        .family_overlay
        .filter(|e| crate::core::noise::family::read_off(*e).is_some());
    let mut terms_from_overlay = app.settings.terms_from_overlay;
    let spec = app.spec.clone();
    let Some(s) = &mut app.session else { return };
    log_section(s, ui);
    load_form(s, ui, cmds);
    ui.separator();
    if let Some(ch) = &s.channels {
        axes_table(ch, sys, &mut kalibr_from, &allow_motion, ui, cmds);
        ui.separator();
    }
    check_section(spec.as_ref(), check_from, s, ui, cmds);
    ui.separator();
    if let Some(e) = overlay {
        ui.checkbox(
            &mut terms_from_overlay,
            format!("noise terms from {}", e.display_name()),
        )
        .on_hover_text("take the noise terms — the plot's lines, the per-axis table and the Kalibr file — from the overlaid curve, fitted and read off with its own relations (gyrolab --terms-from)");
    }
    noise_section(s, sys, ui);
    ui.separator();
    if terms_from_overlay != app.settings.terms_from_overlay {
        app.settings.terms_from_overlay = terms_from_overlay;
        cmds.push(Command::Reload);
        return;
    }
    let Some(s) = &mut app.session else { return };
    let Some(a) = &s.analysis else {
        if let Some(e) = &s.model_error {
            ui.colored_label(ui.visuals().error_fg_color, format!("modelling: {e}"));
        } else {
            ui.horizontal(|ui| {
                ui.spinner();
                ui.label("modelling…");
            });
        }
        return;
    };
    run_test_section(a, ui);
    ui.separator();
    arma_section(a, s.selected, &mut rank_by_bic, ui, cmds);
    ui.separator();
    kalman_section(s, a, knobs, ui, cmds);
    app.settings.rank_by_bic = rank_by_bic;
    if kalibr_from != app.settings.kalibr_from {
        cmds.push(Command::SetKalibrFrom(kalibr_from));
    }
}

/// The Kalman and low-pass sliders' values, sent back as [`Command::SetKnobs`] when one moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SliderKnobs {
    pub r_log_scale: f64,
    pub q_log_scale: f64,
    pub lowpass_fraction: f64,
}

impl SliderKnobs {
    fn of(st: &super::Settings) -> Self {
        SliderKnobs {
            r_log_scale: st.r_log_scale,
            q_log_scale: st.q_log_scale,
            lowpass_fraction: st.lowpass_fraction,
        }
    }
}

/// The opened log: name, size, rate, column, source and the loader's warnings.
fn log_section(s: &super::Session, ui: &mut egui::Ui) {
    ui.heading("Log");
    ui.label(format!(
        "{} — {} samples at {} Hz ({})",
        s.form
            .path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default(),
        s.series().samples.len(),
        sig(s.series().rate_hz, 6),
        s.series().column
    ));
    if let Some(src) = &s.series().source_info {
        ui.label(src);
    }
    for w in &s.series().warnings {
        ui.colored_label(ui.visuals().warn_fg_color, format!("! {w}"));
    }
}

/// "How the file is read": the load form (edited in place; Apply or a new source reloads).
fn load_form(s: &mut super::Session, ui: &mut egui::Ui, cmds: &mut Vec<Command>) {
    egui::CollapsingHeader::new("How the file is read")
        .default_open(false)
        .show(ui, |ui| {
            egui::Grid::new("form").num_columns(2).show(ui, |ui| {
                let l_col = ui.label("column").id;
                ui.text_edit_singleline(&mut s.form.column)
                    .labelled_by(l_col)
                    .on_hover_text("name or 0-based index; empty: first numeric non-time column");
                ui.end_row();
                let l_time = ui.label("time column").id;
                ui.text_edit_singleline(&mut s.form.time_column)
                    .labelled_by(l_time);
                ui.end_row();
                let l_rate = ui.label("rate Hz").id;
                ui.text_edit_singleline(&mut s.form.rate)
                    .labelled_by(l_rate)
                    .on_hover_text("empty: from the time column");
                ui.end_row();
                let l_units = ui.label("units").id;
                egui::ComboBox::from_id_salt("units_in")
                    .selected_text(s.form.units.map(|u| u.symbol()).unwrap_or("auto"))
                    .show_ui(ui, |ui| {
                        ui.selectable_value(&mut s.form.units, None, "auto")
                            .on_hover_text(
                                "deg/s or m/s² for text logs; rad/s and m/s² for ROS and PX4 logs",
                            );
                        for u in Unit::GYRO.into_iter().chain(Unit::ACCEL) {
                            ui.selectable_value(&mut s.form.units, Some(u), u.symbol());
                        }
                    })
                    .response
                    .labelled_by(l_units);
                ui.end_row();
                let l_src = ui.label("IMU source").id;
                if s.sources.len() > 1 {
                    let shown = if s.form.topic.is_empty() {
                        s.series().topic.clone().unwrap_or_default()
                    } else {
                        s.form.topic.clone()
                    };
                    egui::ComboBox::from_id_salt("imu_source")
                        .selected_text(shown)
                        .show_ui(ui, |ui| {
                            for src in &s.sources {
                                let label = format!(
                                    "{} ({} msgs, {} Hz)",
                                    src.name,
                                    src.messages,
                                    src.rate_hz.map(|r| sig(r, 4)).unwrap_or("?".into())
                                );
                                if ui
                                    .selectable_label(s.form.topic == src.name, label)
                                    .on_hover_text(&src.clock)
                                    .clicked()
                                {
                                    s.form.topic = src.name.clone();
                                    s.form.column.clear();
                                    cmds.push(Command::Reload);
                                }
                            }
                        })
                        .response
                        .labelled_by(l_src);
                } else {
                    ui.text_edit_singleline(&mut s.form.topic).labelled_by(l_src).on_hover_text(
                        "ROS topic or PX4 topic/instance; empty: the one with the most messages",
                    );
                }
                ui.end_row();
                let l_ch = ui.label("all-axes channels").id;
                ui.text_edit_singleline(&mut s.form.channels).labelled_by(l_ch).on_hover_text(
                    "analysed together: gyro, accel, all, or column names / 0-based indices separated by commas; empty: every column whose name says gyro or acc",
                );
                ui.end_row();
                let l_q = ui.label("quantity").id;
                egui::ComboBox::from_id_salt("quantity")
                    .selected_text(format!("{:?}", s.form.quantity))
                    .show_ui(ui, |ui| {
                        for q in [Quantity::Rate, Quantity::Angle, Quantity::Increment] {
                            ui.selectable_value(&mut s.form.quantity, q, format!("{q:?}"));
                        }
                    })
                    .response
                    .labelled_by(l_q);
                ui.end_row();
                let l_dec = ui.label("decimate").id;
                let mut k = match s.form.decimate {
                    Decimate::Auto => 0,
                    Decimate::By(k) => k,
                };
                let r = ui
                    .add(egui::DragValue::new(&mut k).range(0..=10_000))
                    .labelled_by(l_dec)
                    .on_hover_text("block means before modelling; 0: auto, to about 10 Hz (as `gyrolab analyze`)");
                if r.changed() {
                    s.form.decimate = if k == 0 { Decimate::Auto } else { Decimate::By(k) };
                }
                ui.end_row();
            });
            if ui.button("Apply").clicked() {
                cmds.push(Command::Reload);
            }
        });
}

/// The noise-term tables of the fit and the slope read-off, with their warnings.
fn noise_section(s: &super::Session, sys: UnitSystem, ui: &mut egui::Ui) {
    ui.heading("Noise terms");
    let u = s.series().units;
    let mut copy = String::new();
    let mut table = |ui: &mut egui::Ui, title: &str, id: &str, terms: Vec<&TermEstimate>| {
        ui.label(title);
        let mut notes = Vec::new();
        egui::Grid::new(id)
            .striped(true)
            .num_columns(3)
            .show(ui, |ui| {
                for e in terms {
                    let (v, lo, hi, unit) = term_value(e, sys, u);
                    ui.label(egui::RichText::new(e.term.name()).strong())
                        .on_hover_text(explain(e.term));
                    ui.label(fmt(v));
                    ui.label(format!("[{}, {}] {unit}", fmt(lo), fmt(hi)));
                    ui.end_row();
                    copy.push_str(&format!(
                        "{title} {} {} [{}, {}] {unit}\n",
                        e.term.name(),
                        fmt(v),
                        fmt(lo),
                        fmt(hi)
                    ));
                    for w in &e.warnings {
                        notes.push(format!("{}: {w}", e.term.name()));
                    }
                }
            });
        for n in notes {
            ui.colored_label(ui.visuals().warn_fg_color, format!("! {n}"));
        }
    };
    let (fit_title, slope_title) = match s.allan.noise.terms_from {
        Some(e) => {
            let e = e.display_name();
            (
                format!("fit to {e} (the report's noise terms)"),
                format!("read off {e}"),
            )
        }
        None => (
            "five-term fit (eq. 3–5)".to_string(),
            "slope read-off (IEEE 952)".to_string(),
        ),
    };
    if let Some(f) = &s.allan.noise.fit {
        table(ui, &fit_title, "fit", f.iter().collect());
    }
    let sl = &s.allan.noise.slopes;
    table(ui, &slope_title, "slopes", sl.terms.iter().collect());
    // the overlaid curve's own fit and read-off, beside the Allan ones (unless the noise
    // section above is already theirs)
    for d in &s.allan.deviations {
        if s.allan.noise.terms_from == Some(d.estimator) {
            continue;
        }
        let what = match d.estimator {
            crate::core::allan::family::FamilyEstimator::Mdev => {
                "modified Allan: quantization on its own τ⁻³ line"
            }
            crate::core::allan::family::FamilyEstimator::Totdev => {
                "total: the record reflected at both ends"
            }
            crate::core::allan::family::FamilyEstimator::Theo1
            | crate::core::allan::family::FamilyEstimator::Theoh => {
                "Thêo: to 0.75 of the record, bias-corrected by noise type"
            }
            _ => "Hadamard: no R term, so a ramp cannot hide K",
        };
        let e = d.estimator.name();
        let shown = d.estimator.display_name();
        if let Some(t) = &d.terms {
            table(
                ui,
                &format!("fit to {shown} ({what})"),
                &format!("terms_{e}"),
                t.iter().collect(),
            );
        }
        if let Some(sl) = &d.slopes {
            table(
                ui,
                &format!("read off {shown}"),
                &format!("slopes_{e}"),
                sl.terms.iter().collect(),
            );
        }
    }
    for w in s.allan.noise.warnings.iter().chain(&s.allan.allan.warnings) {
        ui.colored_label(ui.visuals().warn_fg_color, format!("! {w}"));
    }
    if ui.button("Copy coefficients").clicked() {
        ui.ctx().copy_text(copy);
    }
}

/// The run test's counts, bounds and verdict.
fn run_test_section(a: &crate::core::session::AnalyzeReport, ui: &mut egui::Ui) {
    ui.heading("Run test").on_hover_text(RUN_TEST_HELP);
    let st = &a.stationarity;
    ui.label(format!(
        "r = {} (n+ {}, n− {}), bounds ({}, {}): {}",
        st.runs,
        st.n_plus,
        st.n_minus,
        st.lower.map(|v| v.to_string()).unwrap_or("none".into()),
        st.upper.map(|v| v.to_string()).unwrap_or("none".into()),
        if st.stationary {
            "stationary"
        } else {
            "not stationary"
        }
    ))
    .on_hover_text(RUN_TEST_HELP);
}

/// The ARMA grid's AIC/BIC table; a click selects the Kalman filter's model.
fn arma_section(
    a: &crate::core::session::AnalyzeReport,
    selected: Option<Order>,
    rank_by_bic: &mut bool,
    ui: &mut egui::Ui,
    cmds: &mut Vec<Command>,
) {
    ui.horizontal(|ui| {
        ui.heading("ARMA models").on_hover_text(AIC_HELP);
        ui.selectable_value(rank_by_bic, false, "AIC");
        ui.selectable_value(rank_by_bic, true, "BIC");
    });
    let table = rules::arma_table(
        &a.arma,
        if *rank_by_bic {
            rules::Criterion::Bic
        } else {
            rules::Criterion::Aic
        },
    );
    let crit = table.criterion.name();
    ui.label(format!(
        "at {} Hz, {} samples; Δ{crit} to the best (hover: what Δ means)",
        sig(a.modelling.rate_hz, 4),
        a.modelling.samples
    ))
    .on_hover_text(DELTA_HELP);
    let (pmax, qmax) = (table.p_max, table.q_max);
    let fg = ui.visuals().strong_text_color();
    egui::Grid::new("aic").spacing([4.0, 4.0]).show(ui, |ui| {
        ui.label("p \\ q");
        for q in 0..=qmax {
            ui.label(format!("q={q}"));
        }
        ui.end_row();
        for p in 0..=pmax {
            ui.label(format!("p={p}"));
            for q in 0..=qmax {
                let o = Order::new(p, q);
                let (Some(f), Some(cell)) =
                    (a.arma.fits.iter().find(|f| f.order() == o), table.cell(o))
                else {
                    ui.label("");
                    continue;
                };
                let delta = cell.delta;
                let marks = format!(
                    "{}{}{}{}",
                    if cell.best_aic { " A" } else { "" },
                    if cell.best_bic { " B" } else { "" },
                    if f.cancelling_pairs > 0 { " ≈" } else { "" },
                    if f.converged { "" } else { " (x)" }
                );
                let text = egui::RichText::new(format!("Δ {delta:.1}{marks}\n{:.1}", cell.value))
                    .color(egui::Color32::BLACK);
                let selected = selected == Some(o);
                let fill = super::plots::color(crate::core::figure::delta_ic_color(delta));
                let mut b = egui::Button::new(text).fill(fill).selected(selected);
                if selected {
                    b = b.stroke(egui::Stroke::new(2.5, fg));
                }
                let support = cell.support.text();
                let pairs = match f.cancelling_pairs {
                    0 => String::new(),
                    k => format!("; {k} AR/MA root pair(s) nearly cancel"),
                };
                let r = ui.add(b).on_hover_text(format!(
                    "ARMA({p},{q}): Δ{crit} {delta:.2} ({support}); AIC {:.2}, BIC {:.2}; φ {:?}, θ {:?}, σ² {}; Ljung–Box p {} at lag 10{pairs}{}\n{DELTA_HELP}",
                    f.aic,
                    f.bic,
                    f.ar,
                    f.ma,
                    sig(f.sigma2, 4),
                    fmt(f.ljung_box_p),
                    if f.converged { "" } else { "; the optimiser did not converge" }
                ));
                if r.clicked() {
                    cmds.push(Command::SelectModel(o));
                }
            }
            ui.end_row();
        }
    });
    if let Some(o) = selected
        && let Some(f) = a.arma.fits.iter().find(|f| f.order() == o)
        && f.cancelling_pairs > 0
    {
        ui.colored_label(
            ui.visuals().warn_fg_color,
            format!(
                "ARMA({},{}): {} AR/MA root pair(s) nearly cancel: a smaller model describes the data as well (Residuals tab: roots)",
                o.p, o.q, f.cancelling_pairs
            ),
        );
    }
}

/// The Kalman and low-pass sliders and the comparison table of the paper's tables 3–4.
fn kalman_section(
    s: &super::Session,
    a: &crate::core::session::AnalyzeReport,
    knobs: SliderKnobs,
    ui: &mut egui::Ui,
    cmds: &mut Vec<Command>,
) {
    ui.heading("Kalman filter");
    if let Some(o) = s.selected {
        ui.label(format!(
            "model ARMA({}, {}), {:?} form",
            o.p, o.q, a.kalman.form
        ));
    }
    let mut st = knobs;
    let mut moved = false;
    let r = ui
        .add(egui::Slider::new(&mut st.r_log_scale, -3.0..=3.0).text("R scale (log10)"))
        .on_hover_text("measurement variance R as a multiple of the white-noise level N²·fs/K");
    moved |= r.changed();
    let r = ui
        .add(egui::Slider::new(&mut st.q_log_scale, -3.0..=3.0).text("Q scale (log10)"))
        .on_hover_text("process noise Q = scale × the model's σ²");
    moved |= r.changed();
    let r = ui.add(
        egui::Slider::new(&mut st.lowpass_fraction, 0.01..=MAX_LOWPASS_FRACTION)
            .logarithmic(true)
            .text("low-pass cut-off / fs"),
    );
    moved |= r.changed();
    if moved {
        cmds.push(Command::SetKnobs(st));
    }
    if let Some(f) = &s.filters {
        ui.label(format!(
            "R = {} ({}), Q scale {}",
            sig(f.kalman.r, 4),
            f.kalman.r_source,
            sig(f.kalman.q_scale, 3)
        ));
        ui.label("Comparison (the paper's tables 3–4)");
        egui::Grid::new("cmp").striped(true).show(ui, |ui| {
            for h in ["", "mean", "std", "RMSE", "delay s"] {
                ui.strong(h);
            }
            ui.end_row();
            for (name, x) in [
                ("raw", &f.filters.raw),
                ("low-pass", &f.filters.lowpass),
                ("Kalman", &f.filters.kalman),
            ] {
                ui.label(name);
                ui.label(sig(x.mean, 4));
                ui.label(sig(x.std, 4));
                ui.label(fmt(x.rmse));
                match (&x.delay_s, &x.delay_note) {
                    (None, Some(why)) => {
                        ui.label("—").on_hover_text(why);
                    }
                    _ => {
                        ui.label(fmt(x.delay_s));
                    }
                }
                ui.end_row();
            }
        });
        if f.filters.raw.rmse.is_none() {
            ui.label("(RMSE and delay need a truth: simulate, or open a log with its .truth.json)");
        }
    }
}

/// The log against a datasheet spec: per axis and term the measured value with its 68 %
/// interval, the limit and the coloured verdict (the rule on hover), as `gyrolab check` prints.
fn check_section(
    spec: Option<&super::lot::LoadedSpec>,
    check_from: crate::core::noise::spec::From,
    s: &super::Session,
    ui: &mut egui::Ui,
    cmds: &mut Vec<Command>,
) {
    ui.horizontal(|ui| {
        ui.heading("Datasheet check");
        if ui
            .small_button("Load spec…")
            .on_hover_text("a datasheet as TOML (gyrolab check --spec-template); the ADIS16405's is in assets/specs")
            .clicked()
        {
            cmds.push(Command::SpecDialog);
        }
        if spec.is_some() && ui.small_button("clear").clicked() {
            cmds.push(Command::ClearSpec);
        }
    });
    let Some(sp) = spec else {
        ui.label("no spec loaded");
        return;
    };
    ui.label(format!("{} ({})", sp.spec.part, sp.spec.source))
        .on_hover_text(sp.path.display().to_string());
    ui.horizontal(|ui| {
        use crate::core::noise::spec::From;
        let mut from = check_from;
        let was = from;
        ui.label("from");
        ui.radio_value(&mut from, From::Slopes, "slope read-off")
            .on_hover_text("IEEE 952's read-off: N at τ = 1 s, σ_min, K at τ = 3 s (gyrolab check --from slopes)");
        ui.radio_value(&mut from, From::Fit, "five-term fit")
            .on_hover_text("the five-term fit's N, B (σ_min as 0.6643 B), K (gyrolab check --from fit)");
        if from != was {
            cmds.push(Command::SetCheckFrom(from));
        }
    });
    match &s.check {
        None => {}
        Some(Err(e)) => {
            ui.colored_label(ui.visuals().error_fg_color, e);
        }
        Some(Ok(r)) => {
            ui.horizontal(|ui| {
                ui.label("verdict:");
                super::lot::verdict_label(ui, r.verdict);
            });
            ui.label("measured at 68 %: the value ± the interval's half-width; hover for the rule")
                .on_hover_text("against a max: pass (the interval below it), fail (above), marginal (straddling); against a typ: the ratio, no verdict");
            egui::ScrollArea::horizontal()
                .id_salt("check_scroll")
                .show(ui, |ui| {
                    egui::Grid::new("check_table").striped(true).show(ui, |ui| {
                        for h in ["axis", "term", "measured", "limit", "verdict"] {
                            ui.strong(h);
                        }
                        ui.end_row();
                        for c in &r.channels {
                            for k in &c.checks {
                                ui.label(&c.name);
                                ui.label(k.term.short()).on_hover_text(format!(
                                    "{} [{}]",
                                    k.term.key(),
                                    k.unit
                                ));
                                let half = match (k.measured, k.lo, k.hi) {
                                    (Some(m), Some(lo), Some(hi)) if m != 0.0 => {
                                        format!(" ± {:.1} %", 50.0 * (hi - lo) / m.abs())
                                    }
                                    _ => String::new(),
                                };
                                ui.label(format!("{}{half}", fmt(k.measured)))
                                    .on_hover_text(format!(
                                        "{} [{}, {}] {}",
                                        fmt(k.measured),
                                        fmt(k.lo),
                                        fmt(k.hi),
                                        k.unit
                                    ));
                                let kind = match k.kind {
                                    crate::core::noise::spec::LimitKind::Max => "max",
                                    crate::core::noise::spec::LimitKind::Typ => "typ",
                                };
                                ui.label(format!("{kind} {}", sig(k.limit, 3)))
                                    .on_hover_text(&k.unit);
                                let margin = match (k.kind, k.margin_pct) {
                                    (crate::core::noise::spec::LimitKind::Max, Some(m)) => {
                                        format!(" {m:+.0} %")
                                    }
                                    (crate::core::noise::spec::LimitKind::Typ, Some(m)) => {
                                        format!(" {m:.0} %")
                                    }
                                    _ => String::new(),
                                };
                                ui.horizontal(|ui| {
                                    super::lot::verdict_label(ui, k.verdict).on_hover_text(&k.rule);
                                    ui.label(margin);
                                });
                                ui.end_row();
                            }
                        }
                    });
                });
            for w in &r.warnings {
                ui.colored_label(ui.visuals().warn_fg_color, format!("! {w}"));
            }
        }
    }
}
