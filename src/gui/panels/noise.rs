//! The noise-term tables: the five-term fit, the slope read-off, an overlay's own.

use super::fmt;
use super::fmt_or_bound;
use super::term_value;
use crate::core::noise::explain::term_lesson as explain;
use crate::core::noise::fit::TermEstimate;
use crate::gui::UnitSystem;

/// The noise-term tables of the fit and the slope read-off, with their warnings.
pub(super) fn noise_section(s: &crate::gui::Session, sys: UnitSystem, ui: &mut egui::Ui) {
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
                    ui.label(fmt_or_bound(v, hi));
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
