//! The top bar, the start page and the side panel, one file per panel: forms, tables and
//! sliders. Each returns its side effects as [`Command`]s; none changes the app's settings.

mod arma;
mod axes;
mod check;
mod file;
mod kalman;
mod noise;
mod run_test;
mod start;
mod top_bar;

pub(super) use start::start_page;
pub(super) use top_bar::top_bar;

use super::{Command, GyrolabApp, UnitSystem};
use crate::core::noise::fit::TermEstimate;
use crate::core::units::{Unit, sig};

pub(super) fn term_value(
    e: &TermEstimate,
    sys: UnitSystem,
    u: Unit,
) -> (Option<f64>, Option<f64>, Option<f64>, String) {
    let v = crate::core::session::rules::shown(e, sys, u);
    (v.value, v.lo, v.hi, v.unit)
}

pub(super) fn fmt(v: Option<f64>) -> String {
    v.map(|x| sig(x, 4)).unwrap_or_else(|| "—".into())
}

/// A term's value, or "< bound" for a term the curve does not resolve but bounds.
pub(super) fn fmt_or_bound(v: Option<f64>, hi: Option<f64>) -> String {
    match (v, hi) {
        (Some(v), _) => sig(v, 4),
        (None, Some(h)) => format!("< {}", sig(h, 3)),
        _ => "—".into(),
    }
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
    file::log_section(s, ui);
    file::exclusions_section(s, ui, cmds);
    file::load_form(s, ui, cmds);
    ui.separator();
    if let Some(ch) = &s.channels {
        axes::axes_table(ch, sys, &mut kalibr_from, &allow_motion, ui, cmds);
        ui.separator();
    }
    check::check_section(spec.as_ref(), check_from, s, ui, cmds);
    ui.separator();
    if let Some(e) = overlay {
        ui.checkbox(
            &mut terms_from_overlay,
            format!("noise terms from {}", e.display_name()),
        )
        .on_hover_text("take the noise terms — the plot's lines, the per-axis table and the Kalibr file — from the overlaid curve, fitted and read off with its own relations (gyrolab --terms-from)");
    }
    noise::noise_section(s, sys, ui);
    ui.separator();
    if terms_from_overlay != app.settings.terms_from_overlay {
        cmds.push(Command::SetTermsFromOverlay(terms_from_overlay));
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
    run_test::run_test_section(a, ui);
    ui.separator();
    arma::arma_section(a, s.selected, &mut rank_by_bic, ui, cmds);
    ui.separator();
    kalman::kalman_section(s, a, knobs, ui, cmds);
    if rank_by_bic != app.settings.rank_by_bic {
        cmds.push(Command::SetRankByBic(rank_by_bic));
    }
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
