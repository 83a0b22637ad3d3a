//! The top bar: open, the Allan view's estimator, overlay and τ grid, units, exports, the
//! running jobs; and the simulate form under it.

use crate::core::allan::Estimator;
use crate::core::allan::TauGrid;
use crate::core::figure::FigureFormat;
use crate::core::noise::explain::term_lesson as explain;
use crate::core::units::{Term, Terms, Unit};
use crate::gui::Command;
use crate::gui::GyrolabApp;
use crate::gui::{AllanView, UnitSystem};

pub(crate) fn top_bar(app: &mut GyrolabApp, ui: &mut egui::Ui, cmds: &mut Vec<Command>) {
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
            cmds.push(Command::ShowSimulate(!app.sim.open));
        }
        let mut teach = app.show_teach;
        if ui
            .toggle_value(&mut teach, "Teach")
            .on_hover_text("the theory of the noise terms, live: sliders for Q N B K R")
            .changed()
        {
            cmds.push(Command::ShowTeach(teach));
        }
        ui.separator();
        let before = AllanView::of(&app.settings);
        let mut view = before;
        egui::ComboBox::from_label("estimator")
            .selected_text(view.estimator.name())
            .show_ui(ui, |ui| {
                ui.selectable_value(
                    &mut view.estimator,
                    Estimator::Overlapping,
                    "overlapping",
                );
                ui.selectable_value(
                    &mut view.estimator,
                    Estimator::NonOverlapping,
                    "non-overlapping (paper)",
                );
            });
        {
            use crate::core::allan::family::FamilyEstimator as F;
            let name = |o: Option<F>| o.map(|e| e.name()).unwrap_or("none");
            egui::ComboBox::from_label("overlay")
                .selected_text(name(view.family_overlay))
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
                            &mut view.family_overlay,
                            o,
                            format!("{} — {what}", name(o)),
                        );
                    }
                })
                .response
                .on_hover_text("another member of the Allan family over the Allan curve, with its 68 % band (TDEV, MTIE and TIE rms are angles: gyrolab allan --estimator gives them)");
        }
        egui::ComboBox::from_label("τ grid")
            .selected_text(view.grid.to_string())
            .show_ui(ui, |ui| {
                for g in [
                    TauGrid::Octave,
                    TauGrid::Decade,
                    TauGrid::Log(10),
                    TauGrid::All,
                ] {
                    ui.selectable_value(&mut view.grid, g, g.to_string());
                }
            });
        // 'all' on a long log is capped by core's rule (AllanSettings::grid_for), which the
        // report's warnings state; the setting itself is kept
        if view != before {
            cmds.push(Command::SetAllanView(view));
        }
        let mut units = app.settings.units_shown;
        egui::ComboBox::from_label("units")
            .selected_text(format!("{units:?}"))
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut units, UnitSystem::Native, "Native");
                ui.selectable_value(&mut units, UnitSystem::Paper, "Paper");
                ui.selectable_value(&mut units, UnitSystem::Kalibr, "Kalibr");
            });
        if units != app.settings.units_shown {
            cmds.push(Command::SetUnits(units));
        }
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
                    cmds.push(Command::ExportLot(crate::gui::lot::LotExport::Figures(format)));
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
            if app.busy.contains_key(&crate::gui::Job::Lot) {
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
                cmds.push(Command::DismissError);
            }
        });
    }
    if let Some(i) = app.info.clone() {
        ui.horizontal_wrapped(|ui| {
            ui.label(i);
            if ui.small_button("ok").clicked() {
                cmds.push(Command::DismissInfo);
            }
        });
    }
    if app.sim.open {
        simulate_form(app, ui, cmds);
    }
}

pub(super) fn simulate_form(app: &mut GyrolabApp, ui: &mut egui::Ui, cmds: &mut Vec<Command>) {
    ui.group(|ui| {
        ui.label("Simulate a 100 Hz gyro (deg/s): move a slider and the Allan plot follows.");
        let f = &mut app.sim;
        let mut changed = false;
        // four sliders a row: a slider's width is known only once drawn, so a wrapped row
        // ran off the window's edge
        egui::Grid::new("simulate_form")
            .num_columns(4)
            .show(ui, |ui| {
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
                // each term's slider to its largest value, in the form's deg/s
                const MAX: Terms<f64> = Terms([1e-2, 0.1, 0.05, 1e-3, 1e-4]);
                for t in Term::ALL {
                    let name = format!("{} {}", t.name(), Unit::DegPerS.term_unit(t));
                    s(ui, &mut f.terms[t], 0.0..=MAX[t], &name, Some(t));
                    if t == Term::K {
                        ui.end_row();
                    }
                }
                s(ui, &mut f.bias, 0.0..=10.0, "bias deg/s", None);
                s(ui, &mut f.duration_s, 60.0..=14_400.0, "duration s", None);
                ui.end_row();
            });
        if changed || ui.button("Simulate").clicked() {
            cmds.push(Command::Simulate);
        }
    });
}
