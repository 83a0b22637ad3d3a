//! The opened log's summary and "How the file is read", the load form.

use crate::core::log::Quantity;
use crate::core::session::settings::Decimate;
use crate::core::units::Unit;
use crate::core::units::sig;
use crate::gui::Command;

/// The opened log: name, size, rate, column, source and the loader's warnings.
pub(super) fn log_section(s: &crate::gui::Session, ui: &mut egui::Ui) {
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

/// The ranges left out: each with its times and a button that puts it back, and the kept time
/// (shown for a log with exclusions or time gaps).
pub(super) fn exclusions_section(
    s: &crate::gui::Session,
    ui: &mut egui::Ui,
    cmds: &mut Vec<Command>,
) {
    let ex: crate::core::segments::Exclusions = s.form.exclude.parse().unwrap_or_default();
    let series = s.series();
    let report = series.segments.report(series.samples.len(), series.rate_hz);
    // a log read whole shows nothing here ("drag to exclude" on the Traces tab adds a range)
    if ex.is_empty() && report.gaps.is_empty() {
        return;
    }
    ui.heading("Excluded ranges");
    if ex.is_empty() {
        ui.label("none (tick \"drag to exclude\" on the Traces tab and drag across the raw trace)");
    }
    for (i, r) in ex.0.iter().enumerate() {
        ui.horizontal(|ui| {
            ui.label(format!("{}–{} s ({} s)", r[0], r[1], sig(r[1] - r[0], 4)));
            if ui
                .small_button("put back")
                .on_hover_text("analyse this range again")
                .clicked()
            {
                cmds.push(Command::Include(i));
            }
        });
    }
    ui.label(format!(
        "kept {} s in {} run(s), {} time gap(s)",
        sig(report.kept_s, 6),
        report.kept.len(),
        report.gaps.len()
    ));
}

/// "How the file is read": the load form (edited in place; Apply or a new source reloads).
pub(super) fn load_form(s: &mut crate::gui::Session, ui: &mut egui::Ui, cmds: &mut Vec<Command>) {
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
                let l_ex = ui.label("exclude (s)").id;
                ui.text_edit_singleline(&mut s.form.exclude).labelled_by(l_ex).on_hover_text(
                    "ranges to leave out, START:END in seconds from the first sample, separated by commas (0:600,3600:3700); no cluster spans one, as a time gap",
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
            findings(s, ui);
        });
}

/// What core's inspection found in the file (`gyrolab inspect`): the clock, each channel's kept
/// runs and quantisation, and the findings, those to read in the warning colour.
fn findings(s: &crate::gui::Session, ui: &mut egui::Ui) {
    let Some(rep) = s.core.inspect_ready() else {
        return;
    };
    ui.separator();
    if let Some(c) = &rep.clock {
        ui.label(format!(
            "clock: {} Hz; steps median {} s, p1 {} s, p99 {} s",
            sig(c.rate_hz, 6),
            sig(c.median_step_s, 4),
            sig(c.p1_step_s, 4),
            sig(c.p99_step_s, 4)
        ));
    }
    // channels read alike share a line
    let mut lines: Vec<(String, Vec<&str>)> = Vec::new();
    for ch in &rep.channels {
        let what = format!(
            "{} samples, {} s kept in {} run(s){}",
            ch.samples,
            sig(ch.segments.kept_s, 6),
            ch.segments.kept.len(),
            ch.quantisation
                .map(|q| format!(", steps of {} {}", sig(q, 4), ch.units))
                .unwrap_or_default()
        );
        match lines.iter_mut().find(|(w, _)| *w == what) {
            Some((_, names)) => names.push(&ch.column),
            None => lines.push((what, vec![&ch.column])),
        }
    }
    for (what, names) in lines {
        ui.label(format!("{}: {what}", names.join(", ")));
    }
    if rep.usable {
        ui.label("the log can be used as is");
    }
    // (each channel's quantisation step is on its line above)
    for f in rep
        .findings
        .iter()
        .filter(|f| f.kind != crate::core::session::inspect::FindingKind::Quantisation)
    {
        let text = format!(
            "{}{}: {}",
            f.kind.name(),
            f.channel
                .as_ref()
                .map(|c| format!(" [{c}]"))
                .unwrap_or_default(),
            f.detail
        );
        if f.kind.information_only() {
            ui.label(text);
        } else {
            ui.colored_label(ui.visuals().warn_fg_color, format!("! {text}"));
        }
    }
}
