//! The all-axes table of a multi-axis log and the Kalibr export.

use super::fmt;
use super::fmt_or_bound;
use super::term_value;
use crate::core::noise::explain::term_lesson as explain;
use crate::core::units::Term;
use crate::core::units::sig;
use crate::gui::Command;
use crate::gui::UnitSystem;

/// Every axis of a multi-axis log: N, B, K of each (slope read-off or fit) in the unit system
/// shown, and the Kalibr export.
pub(super) fn axes_table(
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
                let u = c.units;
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
                    ui.label(format!("{} {unit}", fmt_or_bound(v, hi)))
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
                            e.warnings
                                .iter()
                                .map(|w| w.text.as_str())
                                .collect::<Vec<_>>()
                                .join("; ")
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
