//! The lot view: several logs at once (multi-select, several dropped files, "Open folder…", or
//! `gyrolab DIR`), analysed by core's batch ([`crate::core::session::lot`]) on worker threads. The side
//! panel holds the lot's summary, the spec, the axis and the sortable lot table (click a unit to
//! open it alone); the central area the axis's Allan curves, one colour per unit, and each
//! term's strip plot ([`crate::core::figure::lot`]). Failing units are red when a spec is
//! loaded.

use super::{Command, GyrolabApp};
use crate::core::figure::{Figure, FigureFormat, lot as lotfig};
use crate::core::noise::spec::{Spec, Verdict};
use crate::core::session::lot::{self, FileResult, LotColumn, LotStat};
use crate::core::units::sig;
use std::path::PathBuf;

/// A lot on display.
pub struct Lot {
    pub files: Vec<PathBuf>,
    pub results: Vec<FileResult>,
    pub stats: Vec<LotStat>,
    /// the axis the table and the curves show
    pub axis: String,
    pub sort: (LotColumn, bool),
}

impl Lot {
    pub fn new(files: Vec<PathBuf>, results: Vec<FileResult>) -> Self {
        let stats = lot::lot_stats(&results);
        let axis = results
            .iter()
            .flat_map(|r| r.axes.first())
            .map(|a| a.axis.clone())
            .next()
            .unwrap_or_default();
        Lot {
            files,
            results,
            stats,
            axis,
            sort: (LotColumn::File, false),
        }
    }

    /// Every axis of the lot, in the order the files give them.
    pub fn axes(&self) -> Vec<String> {
        let mut v: Vec<String> = vec![];
        for r in &self.results {
            for a in &r.axes {
                if !v.contains(&a.axis) {
                    v.push(a.axis.clone());
                }
            }
        }
        v
    }

    /// The figures on display: the axis's curves, then the strips of the terms it has.
    pub fn figures(&self, spec: Option<&Spec>) -> (Option<Figure>, Vec<Figure>) {
        let curves = lotfig::lot_curves(&self.results, &self.axis, spec);
        let strips = lot::lot_terms(&self.results, &self.stats)
            .iter()
            .filter(|t| t.axes.contains(&self.axis))
            .map(lotfig::lot_strip)
            .collect();
        (curves, strips)
    }

    /// Where the lot's exports go: the directory of its first file.
    pub fn dir(&self) -> PathBuf {
        self.files
            .first()
            .and_then(|f| f.parent())
            .map(|p| p.to_path_buf())
            .unwrap_or_default()
    }
}

/// A loaded datasheet spec.
#[derive(Debug, Clone)]
pub struct LoadedSpec {
    pub path: PathBuf,
    pub spec: Spec,
}

fn verdict_color(v: Verdict) -> egui::Color32 {
    super::plots::color(crate::core::figure::verdict_color(v))
}

/// A verdict as a coloured label.
pub(super) fn verdict_label(ui: &mut egui::Ui, v: Verdict) -> egui::Response {
    ui.colored_label(verdict_color(v), egui::RichText::new(v.name()).strong())
}

fn fmt(v: Option<f64>) -> String {
    v.map(|v| sig(v, 3)).unwrap_or_else(|| "—".into())
}

/// The lot's side panel.
pub(super) fn side_panel(app: &mut GyrolabApp, ui: &mut egui::Ui, cmds: &mut Vec<Command>) {
    let spec = app
        .spec
        .as_ref()
        .map(|s| (s.spec.part.clone(), s.path.clone()));
    let spec_lines = lot::spec_lines(app.spec.as_ref().map(|s| &s.spec));
    let check_from = app.settings.check_from;
    let Some(lot) = app.lot.as_mut() else { return };
    ui.heading("Lot");
    let errors = lot.results.iter().filter(|r| r.error.is_some()).count();
    ui.label(format!(
        "{} files: {} analysed, {} error row(s)",
        lot.results.len(),
        lot.results.len() - errors,
        errors
    ));
    ui.horizontal(|ui| {
        match &spec {
            Some((part, path)) => {
                ui.label(format!("spec: {part}"))
                    .on_hover_text(path.display().to_string());
                if let Some(v) = lot::lot_verdict(&lot.results) {
                    ui.label("lot:");
                    verdict_label(ui, v);
                }
                if ui.small_button("clear").clicked() {
                    cmds.push(Command::ClearSpec);
                }
            }
            None => {
                ui.label("no spec");
            }
        }
        if ui
            .button("Load spec…")
            .on_hover_text("a datasheet as TOML (gyrolab check --spec-template)")
            .clicked()
        {
            cmds.push(Command::SpecDialog);
        }
    });
    ui.horizontal(|ui| {
        use crate::core::noise::spec::From;
        let mut from = check_from;
        ui.label("values from");
        ui.radio_value(&mut from, From::Slopes, "slope read-off")
            .on_hover_text(
                "the rows and the verdicts from IEEE 952's read-off (gyrolab batch --from slopes)",
            );
        ui.radio_value(&mut from, From::Fit, "five-term fit")
            .on_hover_text(
                "the rows and the verdicts from the five-term fit (gyrolab batch --from fit)",
            );
        if from != check_from {
            cmds.push(Command::SetCheckFrom(from));
        }
    });
    ui.horizontal(|ui| {
        egui::ComboBox::from_label("axis")
            .selected_text(lot.axis.clone())
            .show_ui(ui, |ui| {
                for a in lot.axes() {
                    let label = a.clone();
                    ui.selectable_value(&mut lot.axis, a, label);
                }
            });
    });
    ui.horizontal(|ui| {
        if ui
            .button("Export lot CSV")
            .on_hover_text("a row per file × axis, as `gyrolab batch --out`")
            .clicked()
        {
            cmds.push(Command::ExportLot(LotExport::Csv));
        }
        if ui
            .button("Report HTML")
            .on_hover_text("the lot's one self-contained page, as `gyrolab batch --report`")
            .clicked()
        {
            cmds.push(Command::ExportLot(LotExport::Report));
        }
    });
    ui.separator();
    let units = lot
        .results
        .iter()
        .flat_map(|r| r.axes.iter().find(|a| a.axis == lot.axis))
        .map(|a| a.units)
        .next()
        .unwrap_or_default();
    // each column in the spec's unit where it has a line, else the term's own unit
    let scale = |q: lot::LotQuantity| lot::lot_scale(units, q, &spec_lines);
    let scales = lot::LotQuantity::ALL.map(scale);
    ui.label(format!(
        "{}; * an outlier (outside the other units' prediction interval; a clean lot gets a flag on a statistic with chance ≤ 5 %). Click a unit to open it.",
        check_from.describe()
    ));
    let order = lot::order_by(&lot.results, &lot.axis, lot.sort.0, lot.sort.1);
    let outlier = |path: &str, term: lot::LotQuantity| {
        lot.stats
            .iter()
            .find(|s| s.axis == lot.axis && s.term == term)
            .is_some_and(|s| s.outliers.iter().any(|o| o == path))
    };
    let mut sort = lot.sort;
    egui::Grid::new("lot_table")
        .striped(true)
        .num_columns(5)
        .show(ui, |ui| {
            let head = |i: usize, name: &str| format!("{name} [{}]", scales[i].unit);
            for (col, name) in [
                (LotColumn::File, "unit".to_string()),
                (LotColumn::N, head(0, "N")),
                (LotColumn::SigmaMin, head(1, "σ_min")),
                (LotColumn::K, head(2, "K")),
                (LotColumn::Verdict, "verdict".to_string()),
            ] {
                let arrow = match sort {
                    (c, false) if c == col => " (asc)",
                    (c, true) if c == col => " (desc)",
                    _ => "",
                };
                if ui
                    .small_button(format!("{name}{arrow}"))
                    .on_hover_text("sort by this column (again: reverse)")
                    .clicked()
                {
                    sort = if sort.0 == col {
                        (col, !sort.1)
                    } else {
                        (col, false)
                    };
                }
            }
            ui.end_row();
            for i in order {
                let r = &lot.results[i];
                let name = lotfig::short_name(&r.path).to_string();
                let row = r.axes.iter().find(|a| a.axis == lot.axis);
                let fails = row
                    .and_then(|a| a.check.as_ref())
                    .is_some_and(|c| c.verdict == Verdict::Fail);
                let text = egui::RichText::new(format!("{:>2} {name}", i + 1));
                let text = if fails || r.error.is_some() {
                    text.color(verdict_color(Verdict::Fail))
                } else {
                    text
                };
                if ui
                    .link(text)
                    .on_hover_text(format!("open {} alone", r.path))
                    .clicked()
                {
                    cmds.push(Command::OpenUnit(PathBuf::from(&r.path)));
                }
                if let Some(e) = &r.error {
                    ui.colored_label(verdict_color(Verdict::Fail), "error")
                        .on_hover_text(e);
                    ui.end_row();
                    continue;
                }
                let Some(a) = row else {
                    ui.label("no such axis");
                    ui.end_row();
                    continue;
                };
                for (qi, term) in lot::LotQuantity::ALL.into_iter().enumerate() {
                    let mark = if outlier(&r.path, term) { " *" } else { "" };
                    let e = term.of(a);
                    let sc = &scales[qi];
                    let text = match (e.value, e.hi) {
                        (None, Some(h)) => format!("< {}", fmt(sc.of(Some(h)))),
                        (v, _) => format!("{}{mark}", fmt(sc.of(v))),
                    };
                    let label = ui.label(text);
                    if let Some(p) = sc.pct_of_typ(e.value) {
                        label.on_hover_text(format!("{p:.0} % of the datasheet's typical value"));
                    }
                }
                match &a.check {
                    Some(c) => {
                        verdict_label(ui, c.verdict).on_hover_text(
                            c.checks
                                .iter()
                                .map(|k| {
                                    format!(
                                        "{}: {} {} ({}), {}",
                                        k.term.key(),
                                        fmt(k.measured),
                                        k.unit,
                                        k.verdict.name(),
                                        k.rule
                                    )
                                })
                                .collect::<Vec<_>>()
                                .join("\n"),
                        );
                    }
                    None => {
                        ui.label("");
                    }
                }
                ui.end_row();
            }
        });
    lot.sort = sort;
    ui.separator();
    ui.label("Lot statistics (this axis)");
    egui::Grid::new("lot_stats").striped(true).show(ui, |ui| {
        for h in ["term", "mean", "sd", "min", "max", "outliers"] {
            ui.strong(h);
        }
        ui.end_row();
        for s in lot.stats.iter().filter(|s| s.axis == lot.axis) {
            let sc = scale(s.term);
            ui.label(format!("{} [{}]", s.term.label(), sc.unit));
            for v in [s.mean, s.sd, s.min, s.max] {
                ui.label(sig(v * sc.factor, 3));
            }
            ui.label(
                s.outliers
                    .iter()
                    .map(|o| lotfig::short_name(o))
                    .collect::<Vec<_>>()
                    .join(", "),
            );
            ui.end_row();
        }
    });
}

/// What the lot view can export.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LotExport {
    Csv,
    Report,
    Figures(FigureFormat),
}

/// The lot's central area: the axis's Allan curves above the strips of its terms.
pub(super) fn central(app: &mut GyrolabApp, ui: &mut egui::Ui) {
    let spec = app.spec.as_ref().map(|s| &s.spec);
    let Some(lot) = &app.lot else { return };
    let fg = ui.visuals().text_color();
    let (curves, strips) = lot.figures(spec);
    let legend = app.settings.show_legend;
    let h = ui.available_height();
    match &curves {
        Some(f) => {
            ui.strong(&f.title);
            super::plots::draw_figure(
                ui,
                f,
                fg,
                super::plots::PlotOpts {
                    legend,
                    height: Some((0.55 * h).max(200.0)),
                    ..Default::default()
                },
            );
        }
        None => {
            ui.label(format!("no unit has an Allan curve on {}", lot.axis));
        }
    }
    if strips.is_empty() {
        return;
    }
    let sh = (ui.available_height() - 30.0).max(150.0);
    ui.columns(strips.len(), |cols| {
        for (ui, f) in cols.iter_mut().zip(&strips) {
            ui.strong(&f.title);
            super::plots::draw_figure(
                ui,
                f,
                fg,
                super::plots::PlotOpts {
                    legend,
                    height: Some(sh),
                    ..Default::default()
                },
            );
        }
    });
}
