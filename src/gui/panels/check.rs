//! The datasheet check: a spec's limits against the log's terms, with verdicts.

use super::fmt;
use crate::core::units::sig;
use crate::gui::Command;

/// The log against a datasheet spec: per axis and term the measured value with its 68 %
/// interval, the limit and the coloured verdict (the rule on hover), as `gyrolab check` prints.
pub(super) fn check_section(
    spec: Option<&crate::gui::lot::LoadedSpec>,
    check_from: crate::core::noise::spec::From,
    s: &crate::gui::Session,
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
                crate::gui::lot::verdict_label(ui, r.verdict);
            });
            ui.small(&r.verdict_note);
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
                                    crate::gui::lot::verdict_label(ui, k.verdict)
                                        .on_hover_text(&k.rule);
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
