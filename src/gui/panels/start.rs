//! The start page: what gyrolab does, the ways to open something, the recent files.

use crate::gui::Command;
use crate::gui::GyrolabApp;

pub(crate) fn start_page(app: &mut GyrolabApp, ui: &mut egui::Ui, cmds: &mut Vec<Command>) {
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
            cmds.push(Command::ShowSimulate(true));
        }
        if ui
            .button("Teach: the Allan deviation of the noise terms")
            .on_hover_text("sliders for Q N B K R, a Gauss–Markov term and a sine; the theory redrawn as you drag")
            .clicked()
        {
            cmds.push(Command::ShowTeach(true));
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
