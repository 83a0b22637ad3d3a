//! The central plots. egui_plot has no log axes, so the Allan plot draws log10 values on a decade
//! grid with 10^k labels. Traces are min/max-decimated by core to the visible pixel width.

use super::{GyrolabApp, Tab};
use crate::core::allan::AllanPoint;
use crate::core::trace;
use crate::core::units::{Term, sig};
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

pub(super) fn central(app: &mut GyrolabApp, ui: &mut egui::Ui) {
    ui.horizontal(|ui| {
        for (t, name) in [
            (Tab::Allan, "Allan deviation"),
            (Tab::Traces, "Traces"),
            (Tab::Correlation, "ACF / PACF"),
            (Tab::Stationarity, "Run test"),
        ] {
            ui.selectable_value(&mut app.settings.tab, t, name);
        }
    });
    ui.separator();
    match app.settings.tab {
        Tab::Allan => allan_plot(app, ui),
        Tab::Traces => traces(app, ui),
        Tab::Correlation => correlation(app, ui),
        Tab::Stationarity => stationarity(app, ui),
    }
}

const AXIS_COLORS: [Color32; 6] = [
    Color32::from_rgb(214, 39, 40),
    Color32::from_rgb(44, 160, 44),
    Color32::from_rgb(31, 119, 180),
    Color32::from_rgb(255, 127, 14),
    Color32::from_rgb(148, 103, 189),
    Color32::from_rgb(23, 190, 207),
];

/// Every axis of a multi-axis log of one sensor kind on one log-log plot, each with its 68 %
/// band and its slope read-off points.
fn axes_plot(app: &mut GyrolabApp, ui: &mut egui::Ui) {
    use crate::core::units::Sensor;
    let Some(ch) = app.session.as_ref().and_then(|s| s.channels.as_ref()) else {
        return;
    };
    let group = app.settings.axes_group;
    let chans: Vec<_> = ch.channels.iter().filter(|c| c.sensor == group).collect();
    if chans.is_empty() {
        ui.label(format!("This log has no {} axes.", group.name()));
        return;
    }
    let unit = chans[0].units.clone();
    let same_units = chans.iter().all(|c| c.units == unit);
    let hover: Vec<(String, Vec<AllanPoint>)> = chans
        .iter()
        .map(|c| (c.name.clone(), c.allan.points.clone()))
        .collect();
    let unit_h = unit.clone();
    // each axis's figure without the fit's layers: curve, band and read-off on its lines
    let bare = crate::core::figure::allan::AllanLayers {
        terms: [false; 5],
        sum: false,
    };
    let figs: Vec<_> = chans
        .iter()
        .map(|c| {
            crate::core::figure::allan::allan_figure(
                &c.allan.points,
                &c.units,
                &c.noise,
                bare,
                None,
            )
        })
        .collect();
    let view = figs.iter().fold(
        (
            [f64::INFINITY, f64::NEG_INFINITY],
            [f64::INFINITY, f64::NEG_INFINITY],
        ),
        |v, f| {
            (
                [v.0[0].min(f.view.0[0]), v.0[1].max(f.view.0[1])],
                [v.1[0].min(f.view.1[0]), v.1[1].max(f.view.1[1])],
            )
        },
    );
    Plot::new(match group {
        Sensor::Gyro => "axes_gyro",
        Sensor::Accel => "axes_accel",
    })
    .legend(
        Legend::default()
            .position(egui_plot::Corner::LeftBottom)
            .color_conflict_handling(egui_plot::ColorConflictHandling::PickFirst),
    )
    .default_x_bounds(view.0[0], view.0[1])
    .default_y_bounds(view.1[0], view.1[1])
    .x_grid_spacer(log_grid)
    .y_grid_spacer(log_grid)
    .x_axis_formatter(decade_label)
    .y_axis_formatter(decade_label)
    .x_axis_label("τ [s]")
    .y_axis_label(if same_units {
        format!("Allan deviation [{unit}]")
    } else {
        "Allan deviation [each axis in its own unit]".into()
    })
    .label_formatter(move |h: &egui_plot::HoverPosition<'_>| {
        let x = match h {
            egui_plot::HoverPosition::NearDataPoint { position, .. } => position.x,
            egui_plot::HoverPosition::Elsewhere { position } => position.x,
        };
        let mut out = String::new();
        for (name, pts) in &hover {
            let p = pts.iter().filter(|p| p.adev > 0.0).min_by(|a, b| {
                (a.tau.log10() - x)
                    .abs()
                    .total_cmp(&(b.tau.log10() - x).abs())
            })?;
            out.push_str(&format!(
                "{name}: σ({} s) = {} {unit_h}\n",
                sig(p.tau, 4),
                sig(p.adev, 4)
            ));
        }
        Some(out)
    })
    .show(ui, |pui| {
        use crate::core::figure::allan::Group;
        for (i, (c, fig)) in chans.iter().zip(&figs).enumerate() {
            let col = AXIS_COLORS[i % AXIS_COLORS.len()];
            // curve, band and read-off share the axis's name: one legend entry shows or hides
            // all of them, and takes the colour of the first (the curve)
            for curve in fig.curves.iter().filter(|k| k.group == Group::Data) {
                pui.line(
                    Line::new(c.name.clone(), PlotPoints::from(curve.points.clone()))
                        .color(col)
                        .width(2.0),
                );
            }
            for b in &fig.bands {
                pui.add(
                    FilledArea::new(c.name.clone(), &b.x, &b.lo, &b.hi).fill_color(
                        Color32::from_rgba_unmultiplied(col.r(), col.g(), col.b(), 40),
                    ),
                );
            }
            for seg in fig.curves.iter().filter(|k| k.group == Group::Fit) {
                pui.line(
                    Line::new(c.name.clone(), PlotPoints::from(seg.points.clone()))
                        .color(col)
                        .width(1.0),
                );
            }
            let marks: Vec<[f64; 2]> = fig.marks.iter().map(|m| m.at).collect();
            pui.points(
                Points::new(c.name.clone(), PlotPoints::from(marks))
                    .shape(MarkerShape::Diamond)
                    .radius(5.0)
                    .color(col),
            );
        }
    });
}

fn allan_plot(app: &mut GyrolabApp, ui: &mut egui::Ui) {
    let Some(s) = &app.session else { return };
    if s.channels.is_some() {
        use crate::core::units::Sensor;
        ui.horizontal(|ui| {
            ui.checkbox(&mut app.settings.overlay_axes, "all axes")
                .on_hover_text("every gyro (or accelerometer) axis of the log on one plot; off: the one series of the load form, with its fit");
            if app.settings.overlay_axes {
                ui.radio_value(&mut app.settings.axes_group, Sensor::Gyro, "gyro");
                ui.radio_value(&mut app.settings.axes_group, Sensor::Accel, "accelerometer");
            }
        });
        if app.settings.overlay_axes {
            axes_plot(app, ui);
            return;
        }
    }
    ui.horizontal_wrapped(|ui| {
        for (i, t) in Term::ALL.iter().enumerate() {
            ui.checkbox(
                &mut app.settings.show_terms[i],
                format!("{} (slope {:+})", t.name(), t.slope()),
            )
            .on_hover_text(super::panels::explain(*t));
        }
        ui.checkbox(&mut app.settings.show_sum, "sum of fit");
    });
    let pts = s.allan.allan.points.clone();
    let units = s.series.units;
    let valid: Vec<&AllanPoint> = pts.iter().filter(|p| p.adev > 0.0).collect();
    if valid.is_empty() {
        ui.label("No Allan deviation to draw (constant series?).");
        return;
    }
    let hover_pts = pts.clone();
    let unit = units.symbol().to_string();
    let layers = crate::core::figure::allan::AllanLayers {
        terms: app.settings.show_terms,
        sum: app.settings.show_sum,
    };
    let fig = crate::core::figure::allan::allan_figure(
        &pts,
        &unit,
        &s.allan.noise,
        layers,
        s.filters.as_ref().map(|f| &f.filter_allan),
    );
    let fg = if ui.visuals().dark_mode {
        Color32::from_gray(235)
    } else {
        Color32::BLACK
    };
    draw_allan_figure(ui, "allan", &fig, fg, move |x| {
        let p = hover_pts.iter().min_by(|a, b| {
            (a.tau.log10() - x)
                .abs()
                .total_cmp(&(b.tau.log10() - x).abs())
        })?;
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
    });
}

fn color(c: crate::core::figure::Rgb) -> Color32 {
    Color32::from_rgb(c.0, c.1, c.2)
}

/// Decade grid lines with minor lines at 2 and 5 per decade (log10 coordinates).
fn log_grid(input: egui_plot::GridInput) -> Vec<GridMark> {
    let (lo, hi) = input.bounds;
    let mut marks = Vec::new();
    let (k0, k1) = (lo.floor() as i64 - 1, hi.ceil() as i64 + 1);
    if k1 - k0 > 200 {
        return marks;
    }
    for k in k0..=k1 {
        let k = k as f64;
        marks.push(GridMark {
            value: k,
            step_size: 1.0,
        });
        for m in [2f64, 5.0] {
            marks.push(GridMark {
                value: k + m.log10(),
                step_size: 0.1,
            });
        }
    }
    marks.retain(|m| m.value >= lo && m.value <= hi);
    marks
}

/// Draws an Allan figure model: default view, grouped legend in the emptiest corner, bands,
/// curves, term segments labelled at their ends, read-off marks on their lines.
fn draw_allan_figure(
    ui: &mut egui::Ui,
    id: &str,
    fig: &crate::core::figure::allan::AllanFigure,
    fg: Color32,
    hover: impl Fn(f64) -> Option<String> + 'static,
) {
    use crate::core::figure::Corner as C;
    let corner = match fig.legend_corner {
        C::LeftTop => egui_plot::Corner::LeftTop,
        C::RightTop => egui_plot::Corner::RightTop,
        C::LeftBottom => egui_plot::Corner::LeftBottom,
        C::RightBottom => egui_plot::Corner::RightBottom,
    };
    let data_color = |c: crate::core::figure::Rgb| {
        if c == crate::core::figure::FOREGROUND {
            fg
        } else {
            color(c)
        }
    };
    Plot::new(id)
        .legend(
            Legend::default()
                .position(corner)
                .background_alpha(0.85)
                .follow_insertion_order(true),
        )
        .default_x_bounds(fig.view.0[0], fig.view.0[1])
        .default_y_bounds(fig.view.1[0], fig.view.1[1])
        .x_grid_spacer(log_grid)
        .y_grid_spacer(log_grid)
        .x_axis_formatter(decade_label)
        .y_axis_formatter(decade_label)
        .x_axis_label("τ [s]")
        .y_axis_label(format!("Allan deviation [{}]", fig.unit))
        .label_formatter(move |h: &egui_plot::HoverPosition<'_>| {
            let x = match h {
                egui_plot::HoverPosition::NearDataPoint { position, .. } => position.x,
                egui_plot::HoverPosition::Elsewhere { position } => position.x,
            };
            hover(x)
        })
        .show(ui, |pui| {
            // drawn group by group, so the legend (in insertion order) follows the model's groups
            use crate::core::figure::allan::Group;
            for group in [Group::Data, Group::Fit, Group::Terms, Group::Filters] {
                if group == Group::Data {
                    for b in &fig.bands {
                        let c = color(b.color);
                        pui.add(
                            FilledArea::new(b.label.clone(), &b.x, &b.lo, &b.hi).fill_color(
                                Color32::from_rgba_unmultiplied(c.r(), c.g(), c.b(), 60),
                            ),
                        );
                    }
                }
                for c in fig.curves.iter().filter(|c| c.group == group) {
                    let col = data_color(c.color);
                    let mut l = Line::new(c.label.clone(), PlotPoints::from(c.points.clone()))
                        .color(col)
                        .width(c.width);
                    if c.dashed {
                        l = l.style(egui_plot::LineStyle::dashed_loose());
                    }
                    pui.line(l);
                    if c.markers {
                        pui.points(
                            Points::new(c.label.clone(), PlotPoints::from(c.points.clone()))
                                .radius(2.5)
                                .color(col),
                        );
                    }
                }
                if group == Group::Fit {
                    for m in &fig.marks {
                        pui.points(
                            Points::new("slope read-off", PlotPoints::from(vec![m.at]))
                                .shape(MarkerShape::Diamond)
                                .radius(6.0)
                                .color(color(m.color)),
                        );
                    }
                }
                if group == Group::Terms {
                    for (t, c) in &fig.terms {
                        let col = color(c.color);
                        pui.line(
                            Line::new(c.label.clone(), PlotPoints::from(c.points.clone()))
                                .color(col)
                                .width(c.width)
                                .style(egui_plot::LineStyle::dashed_loose()),
                        );
                        if let Some(end) = c.points.last() {
                            pui.text(
                                egui_plot::Text::new(
                                    "",
                                    egui_plot::PlotPoint::new(end[0], end[1]),
                                    egui::RichText::new(t.name()).color(col).strong(),
                                )
                                .anchor(egui::Align2::LEFT_BOTTOM),
                            );
                        }
                    }
                }
            }
        });
}

fn traces(app: &mut GyrolabApp, ui: &mut egui::Ui) {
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
        .unwrap_or_else(|| trace::outliers_shown_by_default(removed, s.series.samples.len()));
    ui.horizontal(|ui| {
        ui.checkbox(&mut app.settings.overlay_traces, "overlay (else stacked)");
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
    let width = ui.available_width().max(100.0) as usize;
    let link = egui::Id::unique("traces_x");
    let raw = &s.series.samples;
    let fs = s.series.rate_hz;
    let overlay = app.settings.overlay_traces;
    let model = s
        .analysis
        .as_ref()
        .and_then(|a| a.traces.as_ref().map(|t| (t, a.modelling.rate_hz)));
    let filters = s.filters.as_ref();
    let h = if overlay {
        ui.available_height()
    } else {
        ui.available_height() / 2.0 - 8.0
    };
    let bounds_key = egui::Id::unique("trace_bounds");
    let (x0, x1) = ui
        .ctx()
        .data(|d| d.get_temp::<(f64, f64)>(bounds_key))
        .unwrap_or((0.0, raw.len() as f64 / fs));
    let mut new_bounds = None;
    Plot::new("raw_trace")
        .height(h)
        .link_axis(link, [true, false])
        .legend(Legend::default())
        .x_axis_label("t [s]")
        .y_axis_label(format!("rate [{}]", s.series.units.symbol()))
        .show(ui, |pui| {
            let (i0, i1) = trace::visible_range(raw.len(), fs, x0, x1);
            pui.line(
                Line::new(
                    "raw",
                    PlotPoints::from(s.raw_pyramid.decimate(raw, fs, i0, i1, width)),
                )
                .color(Color32::from_gray(110)),
            );
            if let Some((t, _)) = model
                && show_outliers
            {
                let pre = &t.preprocessed;
                let marks = trace::thin_marks(&pre.outlier_indices, raw, fs, i0, i1, width);
                pui.points(
                    Points::new(
                        format!("removed outliers ({})", pre.outlier_indices.len()),
                        PlotPoints::from(marks),
                    )
                    .color(Color32::RED)
                    .radius(2.0),
                );
            }
            if overlay && let Some((t, fm)) = model {
                overlay_model(pui, t, fm, filters, width, x0, x1);
            }
            new_bounds = Some(pui.plot_bounds());
        });
    if !overlay && let Some((t, fm)) = model {
        Plot::new("model_trace")
            .height(h)
            .link_axis(link, [true, false])
            .legend(Legend::default())
            .x_axis_label("t [s] (modelling series: preprocessed, decimated)")
            .show(ui, |pui| overlay_model(pui, t, fm, filters, width, x0, x1));
    }
    if let Some(b) = new_bounds {
        let v = (b.min()[0], b.max()[0]);
        ui.ctx().data_mut(|d| d.insert_temp(bounds_key, v));
    }
}

fn overlay_model(
    pui: &mut egui_plot::PlotUi<'_>,
    t: &crate::core::pipeline::Traces,
    fm: f64,
    filters: Option<&crate::core::pipeline::FilterRun>,
    width: usize,
    x0: f64,
    x1: f64,
) {
    let (i0, i1) = trace::visible_range(t.modelling.len(), fm, x0, x1);
    pui.line(
        Line::new(
            "preprocessed",
            PlotPoints::from(trace::minmax(&t.modelling, fm, i0, i1, width)),
        )
        .color(Color32::from_rgb(31, 119, 180)),
    );
    let (lp, kal) = match filters {
        Some(f) => (&f.lowpass_out, &f.kalman_out),
        None => (&t.lowpass, &t.kalman),
    };
    pui.line(
        Line::new(
            "low-pass",
            PlotPoints::from(trace::minmax(lp, fm, i0, i1, width)),
        )
        .color(Color32::from_rgb(23, 190, 207)),
    );
    pui.line(
        Line::new(
            "Kalman",
            PlotPoints::from(trace::minmax(kal, fm, i0, i1, width)),
        )
        .color(Color32::from_rgb(188, 189, 34)),
    );
    if let Some(tr) = &t.truth {
        pui.line(
            Line::new(
                "truth",
                PlotPoints::from(trace::minmax(&tr.samples, fm, i0, i1, width)),
            )
            .color(Color32::from_rgb(214, 39, 40)),
        );
    }
}

fn stems(name: &str, v: &[f64], color: Color32) -> (Points<'static>, Vec<[f64; 2]>) {
    let pts: Vec<[f64; 2]> = v
        .iter()
        .enumerate()
        .skip(1)
        .map(|(k, y)| [k as f64, y.clamp(-1.0, 1.0)])
        .collect();
    let clipped: Vec<[f64; 2]> = v
        .iter()
        .enumerate()
        .skip(1)
        .filter(|(_, y)| y.abs() > 1.0)
        .map(|(k, y)| [k as f64, y.signum()])
        .collect();
    (
        Points::new(name.to_string(), PlotPoints::from(pts))
            .stems(0.0)
            .radius(3.0)
            .color(color),
        clipped,
    )
}

fn correlation(app: &mut GyrolabApp, ui: &mut egui::Ui) {
    let Some(s) = &app.session else { return };
    let Some(a) = &s.analysis else {
        ui.label("The modelling branch is still running or failed; see the side panel.");
        return;
    };
    let h = ui.available_height() / 2.0 - 8.0;
    let band = a.band;
    let lags = a.acf.len().saturating_sub(1) as f64;
    let resid = a
        .traces
        .as_ref()
        .and_then(|t| t.residual_correlogram.clone());
    for (title, vals, rv) in [
        ("ACF", &a.acf, resid.as_ref().map(|c| c.acf.clone())),
        (
            "PACF (ywadjusted; |values| > 1 clipped, marked x)",
            &a.pacf,
            resid.as_ref().map(|c| c.pacf.clone()),
        ),
    ] {
        let mut bands = vec![band];
        if title == "ACF" {
            bands.extend(a.bartlett.iter().skip(1).copied());
        }
        let mut shown: Vec<&[f64]> = vec![vals];
        shown.extend(rv.as_deref());
        let (ylo, yhi) = crate::core::figure::correlogram_range(&shown, &bands);
        Plot::new(title)
            .height(h)
            .legend(Legend::default().position(egui_plot::Corner::RightTop))
            .default_y_bounds(ylo, yhi)
            .default_x_bounds(0.5, lags + 0.5)
            .x_axis_label("lag")
            .show(ui, |pui| {
                let (p, clipped) = stems(
                    &format!("{title} of the modelling series"),
                    vals,
                    Color32::from_rgb(31, 119, 180),
                );
                pui.points(p);
                if !clipped.is_empty() {
                    pui.points(
                        Points::new("clipped", PlotPoints::from(clipped))
                            .shape(MarkerShape::Cross)
                            .radius(6.0)
                            .color(Color32::RED),
                    );
                }
                if let Some(r) = &rv {
                    let (p, _) = stems(
                        "residuals of the selected model",
                        r,
                        Color32::from_rgb(214, 39, 40),
                    );
                    pui.points(p);
                }
                pui.line(
                    Line::new(
                        "±1.96/√n",
                        PlotPoints::from(vec![[0.0, band], [lags, band]]),
                    )
                    .color(Color32::GRAY),
                );
                pui.line(
                    Line::new(
                        "±1.96/√n",
                        PlotPoints::from(vec![[0.0, -band], [lags, -band]]),
                    )
                    .color(Color32::GRAY),
                );
                if title == "ACF" {
                    let b: Vec<[f64; 2]> = a
                        .bartlett
                        .iter()
                        .enumerate()
                        .skip(1)
                        .map(|(k, v)| [k as f64, *v])
                        .collect();
                    pui.line(
                        Line::new("Bartlett", PlotPoints::from(b))
                            .color(Color32::from_rgb(255, 127, 14)),
                    );
                }
            });
    }
}

fn stationarity(app: &mut GyrolabApp, ui: &mut egui::Ui) {
    let Some(s) = &app.session else { return };
    let Some(a) = &s.analysis else {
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
    let pts: Vec<[f64; 2]> = st
        .variances
        .iter()
        .enumerate()
        .map(|(i, v)| [i as f64 + 1.0, *v])
        .collect();
    let n = st.variances.len() as f64;
    Plot::new("runtest")
        .legend(Legend::default())
        .x_axis_label("segment")
        .y_axis_label("variance")
        .show(ui, |pui| {
            pui.line(
                Line::new("segment variance", PlotPoints::from(pts.clone()))
                    .color(Color32::from_rgb(31, 119, 180)),
            );
            pui.points(
                Points::new("", PlotPoints::from(pts))
                    .radius(3.0)
                    .color(Color32::from_rgb(31, 119, 180)),
            );
            pui.line(
                Line::new(
                    "threshold",
                    PlotPoints::from(vec![[1.0, st.threshold], [n, st.threshold]]),
                )
                .color(Color32::RED),
            );
        });
}
