//! The central plots, each a core figure model ([`crate::core::figure`]) drawn by one drawer,
//! [`draw_figure`]. egui_plot has no log axes, so log10 axes get a decade grid (minor lines at 2
//! and 5) and 10^k labels; linear axes get 1-2-5 ticks. Traces are min/max-decimated by core to
//! the visible pixel width each frame.

use super::{Command, GyrolabApp, Tab};
use crate::core::allan::AllanPoint;
use crate::core::figure::model::{Figure, Marker, Scale, Shape, linear_ticks, tick_label};
use crate::core::figure::trace;
use crate::core::figure::{FOREGROUND, FigureSource, Rgb};
use crate::core::units::{Term, Unit, sig};
use egui::Color32;
use egui_plot::{FilledArea, GridMark, Legend, Line, MarkerShape, Plot, PlotPoints, Points};

fn decade_label(m: GridMark, _r: &std::ops::RangeInclusive<f64>) -> String {
    let k = m.value.round();
    if (m.value - k).abs() < 1e-9 {
        format!("1e{}", k as i64)
    } else {
        String::new()
    }
}

pub(super) fn central(app: &mut GyrolabApp, ui: &mut egui::Ui, cmds: &mut Vec<Command>) {
    ui.horizontal(|ui| {
        for (t, name) in [
            (Tab::Allan, "Allan deviation"),
            (Tab::Traces, "Traces"),
            (Tab::Correlation, "ACF / PACF"),
            (Tab::Stationarity, "Run test"),
            (Tab::Spectrum, "Spectrum"),
            (Tab::Diagnostics, "Residuals"),
            (Tab::Dynamic, "Dynamic Allan"),
        ] {
            ui.selectable_value(&mut app.settings.tab, t, name);
        }
        ui.separator();
        ui.checkbox(&mut app.settings.show_legend, "legend")
            .on_hover_text(
                "show or collapse the plots' legends (click an entry to hide its items)",
            );
    });
    ui.separator();
    match app.settings.tab {
        Tab::Allan => allan_plot(app, ui),
        Tab::Traces => traces(app, ui, cmds),
        Tab::Correlation => correlation(app, ui),
        Tab::Stationarity => stationarity(app, ui),
        Tab::Spectrum => spectrum(app, ui),
        Tab::Diagnostics => diagnostics(app, ui),
        Tab::Dynamic => dynamic(app, ui, cmds),
    }
}

/// The figures of the open log as core builds them, with the window's layers.
pub fn figure_source(app: &GyrolabApp) -> Option<FigureSource<'_>> {
    let s = app.session.as_ref()?;
    let removed = s
        .analysis
        .as_ref()
        .and_then(|a| a.traces.as_ref())
        .map(|t| t.preprocessed.outlier_indices.len())
        .unwrap_or(0);
    Some(FigureSource {
        name: s
            .form
            .path
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or("log"),
        series: s.series(),
        allan: &s.allan,
        analysis: s.analysis.as_deref(),
        filters: s.filters.as_ref(),
        channels: s.channels.as_ref(),
        layers: crate::core::figure::allan::AllanLayers {
            terms: app.settings.show_terms,
            sum: app.settings.show_sum,
        },
        show_outliers: app
            .settings
            .show_outliers
            .unwrap_or_else(|| trace::outliers_shown_by_default(removed, s.series().samples.len())),
        axes_sensor: app.settings.axes_group,
        psd: s.psd(),
        psd_plot: s.psd_plot(),
        view: s.model_view.as_ref(),
    })
}

/// The figures of the current tab, as "Export PNG/SVG" writes them: the Allan plot (or all
/// axes), the traces over the whole log, ACF and PACF, the run test.
pub fn current_figures(app: &GyrolabApp) -> Vec<Figure> {
    let Some(src) = figure_source(app) else {
        return vec![];
    };
    match app.settings.tab {
        Tab::Allan => {
            if app.settings.overlay_axes
                && let Some(mut f) = src.allan_axes()
            {
                with_spec(app, &mut f, axes_unit(app));
                vec![f]
            } else {
                let mut f = src.allan();
                with_spec(app, &mut f, Some(src.series.units));
                vec![f]
            }
        }
        Tab::Traces => {
            let full = (
                0.0,
                src.series.segments.grid_len(src.series.samples.len()) as f64 / src.series.rate_hz,
            );
            src.traces_with(
                app.session.as_ref().map(|s| &s.raw_pyramid),
                app.settings.overlay_traces,
                full,
                crate::core::figure::set::EXPORT_TRACE_COLUMNS,
            )
        }
        Tab::Correlation => src.correlograms().map(Vec::from).unwrap_or_default(),
        Tab::Stationarity => src.runtest().into_iter().collect(),
        Tab::Spectrum => src.spectrum().into_iter().collect(),
        Tab::Diagnostics => src
            .diagnostics(crate::core::figure::set::EXPORT_TRACE_COLUMNS)
            .unwrap_or_default(),
        Tab::Dynamic => dynamic_figures(app),
    }
}

/// The Dynamic tab's figures: the heat map with its cursor, the chosen window's curve, the N
/// and B tracks (none while the dynamic deviation is made or where it failed).
pub fn dynamic_figures(app: &GyrolabApp) -> Vec<Figure> {
    use crate::core::figure::dynamic as fd;
    let Some(s) = &app.session else {
        return vec![];
    };
    let Some(Ok(rep)) = &s.dynamic else {
        return vec![];
    };
    let name = s.core.file_label();
    let d = &rep.dynamic;
    let j = s.dynamic_cursor;
    let mut out = vec![fd::heat_map_figure(&name, d, Some(j))];
    out.extend(fd::window_figure(&name, d, j));
    out.push(fd::track_figure(&name, d, Term::N));
    out.push(fd::track_figure(&name, d, Term::B));
    out
}

/// The Dynamic tab: the window, step and estimator; the heat map (a click picks the window
/// shown) over the N and B tracks, on one time axis; beside them the chosen window's curve
/// against the whole log's, the changes found, and the warm-up with its exclusion offered.
fn dynamic(app: &mut GyrolabApp, ui: &mut egui::Ui, cmds: &mut Vec<Command>) {
    use crate::core::noise::dynamic::{CHANGE_ALPHA, DynamicEstimator, MIN_RELEVANT_CHANGE};
    let Some(s) = &app.session else { return };
    let report = match &s.dynamic {
        None => {
            ui.horizontal(|ui| {
                ui.spinner();
                ui.label("making the dynamic Allan deviation…");
            });
            return;
        }
        Some(r) => r.clone(),
    };
    let opts = app.dynamic_opts;
    // the form: what the report was made with, editable, applied on the button
    // one form per log: another log starts from its own report's window
    let form_id = egui::Id::unique(("gyrolab dynamic form", s.core.file_label()));
    let made = report
        .as_ref()
        .ok()
        .map(|r| (r.dynamic.window_s, r.dynamic.step_s));
    let mut form: (f64, f64) = ui
        .data(|d| d.get_temp(form_id))
        .or(made)
        .unwrap_or_else(|| crate::core::noise::dynamic::window_and_step(s.series(), &opts));
    ui.horizontal(|ui| {
        let l = ui.label("window [s]").id;
        ui.add(
            egui::DragValue::new(&mut form.0)
                .range(0.0..=f64::MAX)
                .speed(1.0),
        )
        .labelled_by(l);
        let l = ui.label("step [s]").id;
        ui.add(
            egui::DragValue::new(&mut form.1)
                .range(0.0..=f64::MAX)
                .speed(1.0),
        )
        .labelled_by(l);
        let mut est = opts.estimator;
        ui.radio_value(&mut est, DynamicEstimator::Oadev, "OADEV");
        ui.radio_value(&mut est, DynamicEstimator::Ohdev, "OHDEV")
            .on_hover_text(
                "the overlapping Hadamard deviation: blind to a linear drift of the rate",
            );
        if ui.button("apply").clicked() || est != opts.estimator {
            cmds.push(Command::SetDynamic(
                crate::core::noise::dynamic::DynamicOptions {
                    window_s: Some(form.0),
                    step_s: Some(form.1),
                    estimator: est,
                    ..opts
                },
            ));
        }
        if ui
            .button("defaults")
            .on_hover_text("a window of an eighth of the log, stepped by half a window")
            .clicked()
        {
            ui.data_mut(|d| d.remove::<(f64, f64)>(form_id));
            cmds.push(Command::SetDynamic(Default::default()));
        } else {
            ui.data_mut(|d| d.insert_temp(form_id, form));
        }
    });
    let rep = match report {
        Ok(r) => r,
        Err(e) => {
            ui.colored_label(color(crate::core::figure::ALERT_COLOR), e);
            return;
        }
    };
    let d = &rep.dynamic;
    let rows = d.t_center_s.len();
    let j = s.dynamic_cursor.min(rows.saturating_sub(1));
    let figs = dynamic_figures(app);
    let fg = foreground(ui);
    let legend = app.settings.show_legend;
    let link = egui::Id::unique("dynamic_x");
    let avail = ui.available_size();
    let left_w = (avail.x * 0.62).max(200.0);
    let heat = figs.iter().find(|f| f.name == "dynamic");
    let window = figs.iter().find(|f| f.name == "dynamic_window");
    let tracks: Vec<&Figure> = figs
        .iter()
        .filter(|f| f.name == "dynamic_n" || f.name == "dynamic_b")
        .collect();
    ui.horizontal_top(|ui| {
        ui.allocate_ui(egui::vec2(left_w, avail.y), |ui| {
            ui.vertical(|ui| {
                if let Some(f) = heat {
                    let shown = draw_figure_selecting(
                        ui,
                        f,
                        fg,
                        PlotOpts {
                            legend,
                            height: Some(avail.y * 0.5),
                            link_x: Some(link),
                            ..Default::default()
                        },
                    );
                    if let Some([t, _]) = shown.clicked
                        && let Some(k) = nearest_window(&d.t_center_s, t)
                    {
                        cmds.push(Command::SetDynamicCursor(k));
                    }
                }
                for f in &tracks {
                    draw_figure(
                        ui,
                        f,
                        fg,
                        PlotOpts {
                            legend,
                            height: Some(avail.y * 0.23 - 6.0),
                            link_x: Some(link),
                            ..Default::default()
                        },
                    );
                }
            });
        });
        ui.vertical(|ui| {
            let mut k = j;
            ui.add_enabled(
                rows > 1,
                egui::Slider::new(&mut k, 0..=rows.saturating_sub(1)).text("window shown"),
            )
            .on_hover_text("or click the heat map");
            if k != j {
                cmds.push(Command::SetDynamicCursor(k));
            }
            if let Some(f) = window {
                draw_figure(
                    ui,
                    f,
                    fg,
                    PlotOpts {
                        legend,
                        height: Some(avail.y * 0.5),
                        ..Default::default()
                    },
                );
            }
            ui.label(format!(
                "{} windows of {} s every {} s; colour: the window's σ over the whole log's at each τ",
                rows,
                sig(d.window_s, 4),
                sig(d.step_s, 4)
            ));
            if d.changes.is_empty() {
                ui.label(format!(
                    "No change of N or B found (Holm at {} %, at least {} %).",
                    CHANGE_ALPHA * 100.0,
                    MIN_RELEVANT_CHANGE * 100.0
                ));
            }
            for c in &d.changes {
                ui.colored_label(
                    color(crate::core::figure::ALERT_COLOR),
                    format!(
                        "{} changes ×{} from {} s to {} s ({} windows)",
                        c.term,
                        sig(c.ratio, 3),
                        sig(c.from_s, 5),
                        sig(c.to_s, 5),
                        c.windows
                    ),
                );
            }
            if let Some(r) = &d.run_tests {
                ui.label(format!(
                    "Run test in each window ({} segments, {} % each): {} of {} flagged (about {} % expected of a stationary log).",
                    r.segments,
                    r.alpha * 100.0,
                    r.flagged,
                    r.tested,
                    r.alpha * 100.0
                ));
            }
            match &d.warmup {
                Some(w) => {
                    ui.label(format!(
                        "Warm-up: the bias settles at {} s (adjacent windows of {} s differ beyond {} {}).",
                        sig(w.end_s, 4),
                        sig(w.window_s, 4),
                        sig(w.threshold, 3),
                        d.unit
                    ));
                    if ui
                        .button(format!("exclude the warm-up (0–{} s)", sig(w.end_s, 4)))
                        .on_hover_text("leave it out of every tab; the side panel can put it back")
                        .clicked()
                    {
                        cmds.push(Command::Exclude([0.0, w.end_s]));
                    }
                }
                None if s.series().segments.is_contiguous() => {
                    ui.label("No warm-up found at the log's start.");
                }
                None => {
                    ui.label("The warm-up is tested on a log without gaps or exclusions only.");
                }
            }
        });
    });
}

/// The window whose centre is nearest `t`.
fn nearest_window(centres: &[f64], t: f64) -> Option<usize> {
    (0..centres.len()).min_by(|a, b| (centres[*a] - t).abs().total_cmp(&(centres[*b] - t).abs()))
}

/// The loaded spec's implied Allan curve on an Allan figure of axes in `unit`.
fn with_spec(app: &GyrolabApp, fig: &mut Figure, unit: Option<crate::core::units::Unit>) {
    if let (Some(sp), Some(u)) = (&app.spec, unit) {
        crate::core::figure::allan::overlay_spec(fig, &sp.spec, u);
    }
}

/// The unit of the axes the all-axes plot shows.
fn axes_unit(app: &GyrolabApp) -> Option<crate::core::units::Unit> {
    app.session
        .as_ref()?
        .channels
        .as_ref()?
        .channels
        .iter()
        .find(|c| c.sensor == app.settings.axes_group)
        .map(|c| c.units)
}

/// Every axis of a multi-axis log of one sensor kind on one log-log plot, each with its 68 %
/// band and its slope read-off points.
fn axes_plot(app: &mut GyrolabApp, ui: &mut egui::Ui) {
    let Some(src) = figure_source(app) else {
        return;
    };
    let Some(mut fig) = src.allan_axes() else {
        ui.label(format!(
            "This log has no {} axes.",
            app.settings.axes_group.name()
        ));
        return;
    };
    let hover: Vec<(String, Unit, Vec<AllanPoint>)> = src
        .channels
        .iter()
        .flat_map(|ch| &ch.channels)
        .filter(|c| c.sensor == app.settings.axes_group)
        .map(|c| (c.name.clone(), c.units, c.allan.points.clone()))
        .collect();
    with_spec(app, &mut fig, axes_unit(app));
    let fg = foreground(ui);
    draw_figure(
        ui,
        &fig,
        fg,
        PlotOpts {
            hover: Some(Box::new(move |x| {
                let mut out = String::new();
                for (name, unit, pts) in &hover {
                    let p = nearest(pts, x)?;
                    out.push_str(&format!(
                        "{name}: σ({} s) = {} {unit}\n",
                        sig(p.tau, 4),
                        sig(p.adev, 4)
                    ));
                }
                Some(out)
            })),
            legend: app.settings.show_legend,
            ..Default::default()
        },
    );
}

fn nearest(pts: &[AllanPoint], x: f64) -> Option<&AllanPoint> {
    pts.iter().filter(|p| p.adev > 0.0).min_by(|a, b| {
        (a.tau.log10() - x)
            .abs()
            .total_cmp(&(b.tau.log10() - x).abs())
    })
}

fn foreground(ui: &egui::Ui) -> Color32 {
    ui.visuals().strong_text_color()
}

fn allan_plot(app: &mut GyrolabApp, ui: &mut egui::Ui) {
    let Some(s) = &app.session else { return };
    let multi = s.channels.is_some();
    ui.horizontal(|ui| {
        ui.checkbox(&mut app.settings.guided_reading, "guided reading")
            .on_hover_text("each slope region shaded and named, each read-off point explained, the last octaves with few clusters marked; hover the plot for what each τ says (on the one series of the load form)");
        if multi && !app.settings.guided_reading {
            use crate::core::units::Sensor;
            ui.checkbox(&mut app.settings.overlay_axes, "all axes")
                .on_hover_text("every gyro (or accelerometer) axis of the log on one plot; off: the one series of the load form, with its fit");
            if app.settings.overlay_axes {
                ui.radio_value(&mut app.settings.axes_group, Sensor::Gyro, "gyro");
                ui.radio_value(&mut app.settings.axes_group, Sensor::Accel, "accelerometer");
            }
        }
    });
    if multi && app.settings.overlay_axes && !app.settings.guided_reading {
        axes_plot(app, ui);
        return;
    }
    ui.horizontal_wrapped(|ui| {
        for (i, t) in Term::ALL.iter().enumerate() {
            ui.checkbox(
                &mut app.settings.show_terms[i],
                format!("{} (slope {:+})", t.name(), t.slope()),
            )
            .on_hover_text(crate::core::noise::explain::term_lesson(*t));
        }
        ui.checkbox(&mut app.settings.show_sum, "sum of fit");
    });
    let Some(src) = figure_source(app) else {
        return;
    };
    if !src.allan.allan.points.iter().any(|p| p.adev > 0.0) {
        ui.label("No Allan deviation to draw (constant series?).");
        return;
    }
    let hover_pts = src.allan.allan.points.clone();
    let unit = src.series.units.symbol().to_string();
    let mut fig = src.allan();
    with_spec(app, &mut fig, Some(src.series.units));
    let fg = foreground(ui);
    type Hover = Box<dyn Fn(f64) -> Option<String>>;
    let hover: Hover = if app.settings.guided_reading {
        let reading = crate::core::noise::explain::reading(src.allan);
        crate::core::figure::allan::overlay_reading(&mut fig, &reading);
        let samples = src.allan.input.samples;
        Box::new(move |x| {
            crate::core::noise::explain::explain_at(&reading, &hover_pts, samples, 10f64.powf(x))
        })
    } else {
        Box::new(move |x| {
            let p = nearest(&hover_pts, x)?;
            Some(format!(
                "τ = {} s (m = {})\nσ = {} {}\n68 % interval [{}, {}]\nEDF {}, α = {}",
                sig(p.tau, 4),
                p.m,
                sig(p.adev, 4),
                unit,
                p.adev_lo.map(|v| sig(v, 4)).unwrap_or("—".into()),
                p.adev_hi.map(|v| sig(v, 4)).unwrap_or("—".into()),
                p.edf.map(|v| sig(v, 4)).unwrap_or("—".into()),
                p.alpha
            ))
        })
    };
    draw_figure(
        ui,
        &fig,
        fg,
        PlotOpts {
            hover: Some(hover),
            legend: app.settings.show_legend,
            ..Default::default()
        },
    );
}

pub(super) fn color(c: Rgb) -> Color32 {
    Color32::from_rgb(c.0, c.1, c.2)
}

/// Decade grid lines with minor lines at 2 and 5 per decade (log10 coordinates).
fn log_grid(input: egui_plot::GridInput) -> Vec<GridMark> {
    let (lo, hi) = input.bounds;
    let (major, minor) = crate::core::figure::model::log_ticks(lo, hi);
    major
        .into_iter()
        .map(|value| GridMark {
            value,
            step_size: 1.0,
        })
        .chain(minor.into_iter().map(|value| GridMark {
            value,
            step_size: 0.1,
        }))
        .collect()
}

/// About six 1-2-5 ticks over the visible range.
fn linear_grid(input: egui_plot::GridInput) -> Vec<GridMark> {
    let (lo, hi) = input.bounds;
    let t = linear_ticks(lo, hi, 6);
    let step = if t.len() > 1 { t[1] - t[0] } else { 1.0 };
    t.into_iter()
        .map(|value| GridMark {
            value,
            step_size: step,
        })
        .collect()
}

fn linear_label(m: GridMark, _r: &std::ops::RangeInclusive<f64>) -> String {
    tick_label(m.value, m.step_size)
}

/// How [`draw_figure`] places a plot.
pub(super) struct PlotOpts {
    /// draw the legend (the "legend" checkbox)
    pub legend: bool,
    pub height: Option<f32>,
    /// plots sharing this id share their x axis
    pub link_x: Option<egui::Id>,
    pub hover: Option<Box<dyn Fn(f64) -> Option<String>>>,
    /// a drag selects a range of x (shaded while it lasts) instead of panning
    pub select_x: bool,
}

/// Draws a figure model: its default view, the grid of its axes' scales, the items in order,
/// the legend in the model's corner (one entry per label). Returns the plot's bounds.
impl Default for PlotOpts {
    fn default() -> Self {
        PlotOpts {
            legend: true,
            height: None,
            link_x: None,
            hover: None,
            select_x: false,
        }
    }
}

pub(super) fn draw_figure(
    ui: &mut egui::Ui,
    fig: &Figure,
    fg: Color32,
    opts: PlotOpts,
) -> egui_plot::PlotBounds {
    draw_figure_selecting(ui, fig, fg, opts).bounds
}

/// What [`draw_figure_selecting`] saw this frame.
pub(super) struct Drawn {
    pub bounds: egui_plot::PlotBounds,
    /// the x range of a drag that ended (with `select_x`), its two ends in the order dragged
    pub selected: Option<[f64; 2]>,
    /// where a click landed, in data coordinates
    pub clicked: Option<[f64; 2]>,
}

/// As [`draw_figure`]; also where a click landed and, with `opts.select_x`, the x range of a
/// drag that ended this frame.
pub(super) fn draw_figure_selecting(
    ui: &mut egui::Ui,
    fig: &Figure,
    fg: Color32,
    opts: PlotOpts,
) -> Drawn {
    let select_x = opts.select_x;
    let drag_id = egui::Id::unique(("gyrolab x selection", fig.name.as_str()));
    let drag_from: Option<f64> = ui.data(|d| d.get_temp(drag_id));
    use crate::core::figure::Corner as C;
    let corner = match fig.legend_corner {
        C::LeftTop => egui_plot::Corner::LeftTop,
        C::RightTop => egui_plot::Corner::RightTop,
        C::LeftBottom => egui_plot::Corner::LeftBottom,
        C::RightBottom => egui_plot::Corner::RightBottom,
    };
    let paint = |c: Rgb| if c == FOREGROUND { fg } else { color(c) };
    let mut plot = Plot::new(&fig.name);
    if opts.legend {
        plot = plot.legend(
            Legend::default()
                .position(corner)
                .background_alpha(0.85)
                .follow_insertion_order(true)
                .color_conflict_handling(egui_plot::ColorConflictHandling::PickFirst),
        );
    }
    let mut view = fig.view;
    if fig.equal_aspect {
        // widen the view's shorter side to the plot's shape, so the equal aspect shows all of it
        let w = ui.available_width().max(1.0) as f64;
        let h = opts.height.unwrap_or(ui.available_height()).max(1.0) as f64;
        let per = ((view.0[1] - view.0[0]) / w).max((view.1[1] - view.1[0]) / h) * 1.1;
        for (r, len) in [(&mut view.0, w), (&mut view.1, h)] {
            let c = 0.5 * (r[0] + r[1]);
            *r = [c - 0.5 * per * len, c + 0.5 * per * len];
        }
    }
    // egui_plot keeps a plot's bounds from frame to frame; when the figure's own default view
    // changes (an overlay that reaches further, another log), show the new one
    let view_id = egui::Id::unique(("gyrolab default view", fig.name.as_str()));
    let last: Option<([f64; 2], [f64; 2])> = ui.data(|d| d.get_temp(view_id));
    ui.data_mut(|d| d.insert_temp(view_id, view));
    if last.is_some_and(|l| l != view) {
        plot = plot.reset();
    }
    let mut plot = plot
        .default_x_bounds(view.0[0], view.0[1])
        .default_y_bounds(view.1[0], view.1[1])
        .x_axis_label(fig.x.label.clone())
        .y_axis_label(fig.y.label.clone());
    plot = match fig.x.scale {
        Scale::Log10 => plot.x_grid_spacer(log_grid).x_axis_formatter(decade_label),
        Scale::Linear => plot
            .x_grid_spacer(linear_grid)
            .x_axis_formatter(linear_label),
    };
    plot = match fig.y.scale {
        Scale::Log10 => plot.y_grid_spacer(log_grid).y_axis_formatter(decade_label),
        Scale::Linear => plot
            .y_grid_spacer(linear_grid)
            .y_axis_formatter(linear_label),
    };
    if let Some(h) = opts.height {
        plot = plot.height(h);
    }
    if fig.equal_aspect {
        plot = plot.data_aspect(1.0);
    }
    if let Some(id) = opts.link_x {
        plot = plot.link_axis(id, [true, false]);
    }
    if let Some(hover) = opts.hover {
        plot = plot.label_formatter(move |h: &egui_plot::HoverPosition<'_>| {
            let x = match h {
                egui_plot::HoverPosition::NearDataPoint { position, .. } => position.x,
                egui_plot::HoverPosition::Elsewhere { position } => position.x,
            };
            hover(x)
        });
    }
    if select_x {
        plot = plot.allow_drag(false).allow_boxed_zoom(false);
    }
    let selection_color = color(crate::core::figure::EXCLUDED_COLOR);
    let shown = plot.show(ui, |pui| {
        if let (true, Some(from), Some(at)) = (select_x, drag_from, pui.pointer_coordinate()) {
            let b = pui.plot_bounds();
            let (lo, hi) = (b.min()[1], b.max()[1]);
            let x = [from.min(at.x), from.max(at.x)];
            pui.add(FilledArea::new("", &x, &[lo, lo], &[hi, hi]).fill_color(
                Color32::from_rgba_unmultiplied(
                    selection_color.r(),
                    selection_color.g(),
                    selection_color.b(),
                    90,
                ),
            ));
        }
        for it in &fig.items {
            let name = it.label.clone().unwrap_or_default();
            let col = paint(it.color);
            match &it.shape {
                Shape::Line {
                    points,
                    width,
                    dashed,
                } => {
                    let mut l = Line::new(name, PlotPoints::from(points.clone()))
                        .color(col)
                        .width(*width);
                    if *dashed {
                        l = l.style(egui_plot::LineStyle::dashed_loose());
                    }
                    pui.line(l);
                }
                Shape::Band { x, lo, hi, opacity } => {
                    let a = (opacity.clamp(0.0, 1.0) * 255.0) as u8;
                    pui.add(FilledArea::new(name, x, lo, hi).fill_color(
                        Color32::from_rgba_unmultiplied(col.r(), col.g(), col.b(), a),
                    ));
                }
                Shape::Stems {
                    points,
                    base,
                    width,
                } => {
                    pui.points(
                        Points::new(name, PlotPoints::from(points.clone()))
                            .stems(*base as f32)
                            .radius(1.5 + width)
                            .color(col),
                    );
                }
                Shape::Markers {
                    points,
                    marker,
                    radius,
                } => {
                    let shape = match marker {
                        Marker::Circle => MarkerShape::Circle,
                        Marker::Diamond => MarkerShape::Diamond,
                        Marker::Cross => MarkerShape::Cross,
                    };
                    pui.points(
                        Points::new(name, PlotPoints::from(points.clone()))
                            .shape(shape)
                            .filled(true)
                            .radius(*radius)
                            .color(col),
                    );
                }
                Shape::Text { at, text } => {
                    pui.text(
                        egui_plot::Text::new(
                            "",
                            egui_plot::PlotPoint::new(at[0], at[1]),
                            egui::RichText::new(text).color(col).strong(),
                        )
                        .anchor(egui::Align2::LEFT_BOTTOM),
                    );
                }
            }
        }
        pui.plot_bounds()
    });
    let mut selected = None;
    let clicked = if shown.response.clicked() {
        shown.response.interact_pointer_pos().map(|p| {
            let v = shown.transform.value_from_position(p);
            [v.x, v.y]
        })
    } else {
        None
    };
    if select_x {
        let r = &shown.response;
        let x_at = |p: egui::Pos2| shown.transform.value_from_position(p).x;
        let pointer = r.interact_pointer_pos().or(r.hover_pos());
        // a drag starts where the button went down (egui reports it once the pointer has moved)
        let origin = ui.input(|i| i.pointer.press_origin()).or(pointer);
        if r.drag_started()
            && let Some(p) = origin
        {
            ui.data_mut(|d| d.insert_temp(drag_id, x_at(p)));
        } else if r.drag_stopped() {
            if let (Some(from), Some(p)) = (drag_from, pointer) {
                selected = Some([from, x_at(p)]);
            }
            ui.data_mut(|d| d.remove::<f64>(drag_id));
        }
    }
    Drawn {
        bounds: shown.inner,
        selected,
        clicked,
    }
}

fn traces(app: &mut GyrolabApp, ui: &mut egui::Ui, cmds: &mut Vec<Command>) {
    let Some(s) = &app.session else { return };
    let removed = s
        .analysis
        .as_ref()
        .and_then(|a| a.traces.as_ref())
        .map(|t| t.preprocessed.outlier_indices.len())
        .unwrap_or(0);
    let mut show_outliers = app
        .settings
        .show_outliers
        .unwrap_or_else(|| trace::outliers_shown_by_default(removed, s.series().samples.len()));
    ui.horizontal(|ui| {
        ui.checkbox(&mut app.settings.overlay_traces, "overlay (else stacked)");
        ui.checkbox(&mut app.settings.drag_exclude, "drag to exclude")
            .on_hover_text("a drag across the raw trace leaves that time range out and reruns every tab (the side panel lists the ranges, each can be put back); off: a drag pans");
        if ui
            .checkbox(
                &mut show_outliers,
                format!("removed outliers ({removed})"),
            )
            .on_hover_text("samples the 3σ rule removed; off by default under 1 % of the samples (a Gaussian log loses 0.27 % to it)")
            .changed()
        {
            app.settings.show_outliers = Some(show_outliers);
        }
    });
    let Some(src) = figure_source(app) else {
        return;
    };
    let s = app.session.as_ref().map(|s| &s.raw_pyramid);
    let width = ui.available_width().max(100.0) as usize;
    let link = egui::Id::unique("traces_x");
    let full = (
        0.0,
        src.series.segments.grid_len(src.series.samples.len()) as f64 / src.series.rate_hz,
    );
    let bounds_key = egui::Id::unique("trace_bounds");
    let shown = ui
        .ctx()
        .data(|d| d.get_temp::<(f64, f64)>(bounds_key))
        .unwrap_or(full);
    let figs = src.traces_with(s, app.settings.overlay_traces, shown, width);
    let h = ui.available_height() / figs.len().max(1) as f32 - 8.0;
    let fg = foreground(ui);
    let mut new_bounds = None;
    let mut dragged = None;
    for f in &figs {
        let Drawn {
            bounds: b,
            selected: sel,
            ..
        } = draw_figure_selecting(
            ui,
            f,
            fg,
            PlotOpts {
                legend: app.settings.show_legend,
                height: Some(h),
                link_x: Some(link),
                hover: None,
                select_x: app.settings.drag_exclude,
            },
        );
        new_bounds.get_or_insert((b.min()[0], b.max()[0]));
        dragged = dragged.or(sel);
    }
    if let Some(v) = new_bounds {
        ui.ctx().data_mut(|d| d.insert_temp(bounds_key, v));
    }
    if let Some(r) = dragged {
        cmds.push(Command::Exclude(r));
    }
}

fn correlation(app: &mut GyrolabApp, ui: &mut egui::Ui) {
    let Some(src) = figure_source(app) else {
        return;
    };
    let Some(figs) = src.correlograms() else {
        ui.label("The modelling branch is still running or failed; see the side panel.");
        return;
    };
    let h = ui.available_height() / 2.0 - 8.0;
    let fg = foreground(ui);
    for f in &figs {
        draw_figure(
            ui,
            f,
            fg,
            PlotOpts {
                legend: app.settings.show_legend,
                height: Some(h),
                ..Default::default()
            },
        );
    }
}

fn stationarity(app: &mut GyrolabApp, ui: &mut egui::Ui) {
    let Some(src) = figure_source(app) else {
        return;
    };
    let (Some(fig), Some(a)) = (src.runtest(), src.analysis) else {
        ui.label("The modelling branch is still running or failed; see the side panel.");
        return;
    };
    let st = &a.stationarity;
    ui.label(format!(
        "{} segments of {} samples; runs r = {}; accepted region ({}, {}); {}",
        st.segments,
        st.segment_len,
        st.runs,
        st.lower.map(|v| v.to_string()).unwrap_or("−∞".into()),
        st.upper.map(|v| v.to_string()).unwrap_or("∞".into()),
        if st.stationary {
            "stationary"
        } else {
            "NOT stationary"
        }
    ));
    let fg = foreground(ui);
    draw_figure(
        ui,
        &fig,
        fg,
        PlotOpts {
            legend: app.settings.show_legend,
            ..Default::default()
        },
    );
}

fn spectrum(app: &mut GyrolabApp, ui: &mut egui::Ui) {
    let Some(src) = figure_source(app) else {
        return;
    };
    let Some(fig) = src.spectrum() else {
        ui.label("The series is too short for a spectrum.");
        return;
    };
    if let Some(p) = src.psd {
        ui.label(format!(
            "Welch: {} window, segments of {} samples overlapping by {}, detrend {}, {} (EDF {}); one-sided, the raw series at {} Hz (brown: the modelling series); dashed: the five-term fit's terms and, in orange, the selected ARMA model at the modelling rate",
            p.window,
            p.segment,
            p.overlap,
            p.detrend,
            p.averages_text(),
            p.edf.map_or("per bin".to_string(), |e| format!("{e:.0}")),
            sig(p.rate_hz, 6)
        ));
    }
    let fg = foreground(ui);
    draw_figure(
        ui,
        &fig,
        fg,
        PlotOpts {
            legend: app.settings.show_legend,
            ..Default::default()
        },
    );
}

/// The selected model's residual diagnostics: the residuals over time across the top, the
/// histogram and the Q–Q plot, the Ljung–Box p-values and the roots below, and a summary line.
fn diagnostics(app: &mut GyrolabApp, ui: &mut egui::Ui) {
    let Some(src) = figure_source(app) else {
        return;
    };
    let columns = ui.available_width().max(100.0) as usize;
    let (Some(figs), Some(v)) = (src.diagnostics(columns), src.view()) else {
        ui.label("The modelling branch is still running or failed; see the side panel.");
        return;
    };
    ui.label(diagnostics_summary(&v.diagnostics));
    let fg = foreground(ui);
    let h = (ui.available_height() - 24.0) / 3.0;
    let opts = |legend| PlotOpts {
        legend,
        height: Some(h),
        ..Default::default()
    };
    let legend = app.settings.show_legend;
    draw_figure(ui, &figs[0], fg, opts(legend));
    for row in [[1, 2], [3, 4]] {
        ui.columns(2, |cols| {
            for (c, i) in cols.iter_mut().zip(row) {
                draw_figure(c, &figs[i], fg, opts(legend));
            }
        });
    }
}

/// One line: whiteness, normality and redundancy of the selected model, in words.
pub fn diagnostics_summary(d: &crate::core::timeseries::diagnostics::Diagnostics) -> String {
    let mut s = format!("ARMA({},{}) on {} residuals. ", d.p, d.q, d.n);
    if let Some(l) = d.ljung_box.iter().rev().find(|l| l.p.is_some()) {
        let p = l.p.unwrap_or(f64::NAN);
        s += &format!(
            "Ljung–Box at lag {}: Q = {}, p = {} ({}). ",
            l.lag,
            sig(l.q, 4),
            sig(p, 3),
            crate::core::session::rules::whiteness_text(p)
        );
    }
    if let Some(jb) = &d.jarque_bera {
        s += &format!(
            "Jarque–Bera {} (p = {}; skew {}, kurtosis {}). ",
            sig(jb.stat, 4),
            sig(jb.p, 3),
            sig(jb.skew, 2),
            sig(jb.kurtosis, 3)
        );
    }
    match d.cancelling_pairs.len() {
        0 => {}
        k => {
            s += &format!(
                "{k} AR/MA root pair{} nearly cancel{}: a model with {k} order{} fewer on each side describes the data as well.",
                if k > 1 { "s" } else { "" },
                if k > 1 { "" } else { "s" },
                if k > 1 { "s" } else { "" },
            )
        }
    }
    s
}
