//! The Kalman and low-pass sliders and the comparison (sections 4.2 and 5).

use super::SliderKnobs;
use super::fmt;
use crate::core::session::settings::MAX_LOWPASS_FRACTION;
use crate::core::units::sig;
use crate::gui::Command;

/// The Kalman and low-pass sliders and the comparison table of the paper's tables 3–4.
pub(super) fn kalman_section(
    s: &crate::gui::Session,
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
