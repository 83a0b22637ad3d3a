//! The ARMA grid's AIC/BIC table (section 4.1); a click selects the filter's model.

use super::fmt;
use crate::core::session::rules;
use crate::core::session::rules::DELTA_HELP;
use crate::core::timeseries::arma::Order;
use crate::core::units::sig;
use crate::gui::Command;

const AIC_HELP: &str = "AIC = −2 log L + 2k rewards likelihood and penalises parameters (k = p + q + 1); BIC penalises more for long series. Each cell shows Δ, its criterion minus the best model's, over the criterion itself, and is coloured by Δ. Click a cell to draw that model on every plot, see its residuals and filter with it. A marks the best by AIC, B the best by BIC; ≈ a model whose AR and MA roots nearly cancel (it is a smaller model with redundant parameters); (x) a fit whose optimiser did not converge.";

/// The ARMA grid's AIC/BIC table; a click selects the Kalman filter's model.
pub(super) fn arma_section(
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
                let fill = crate::gui::plots::color(crate::core::figure::delta_ic_color(delta));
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
