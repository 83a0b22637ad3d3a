//! Every figure of one analysed log, as `gyrolab analyze --figures DIR` and the window's
//! exports write them, and the writer of one figure file (SVG or PNG, written atomically).

use super::allan::{AllanLayers, AxisCurve, allan_figure, axes_figure};
use super::model::Figure;
use super::plots::{
    CorrelogramInput, ModelTraces, TraceInput, correlogram_figures, runtest_figure, traces_figures,
};
use super::svg::{Page, figure_svg};
use crate::core::filter::FilterRun;
use crate::core::log::Series;
use crate::core::noise::AllanReport;
use crate::core::noise::MultiReport;
use crate::core::session::AnalyzeReport;
use crate::core::session::ModelView;
use crate::core::units::Sensor;
use std::path::{Path, PathBuf};

/// The figures' names (file stems), in the order they are written. `allan_axes` only for a
/// multi-axis log; `acf`, `pacf`, `runtest` and `traces_model` only with the modelling branch.
pub const FIGURE_NAMES: [&str; 13] = [
    "allan",
    "allan_axes",
    "psd",
    "traces_raw",
    "traces_model",
    "acf",
    "pacf",
    "runtest",
    "resid",
    "resid_hist",
    "qq",
    "ljung_box",
    "roots",
];

/// Pixel columns of an exported trace (two min/max points each).
pub const EXPORT_TRACE_COLUMNS: usize = 1600;

/// A figure file's format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FigureFormat {
    Png,
    Svg,
}

impl FigureFormat {
    pub fn extension(self) -> &'static str {
        match self {
            FigureFormat::Png => "png",
            FigureFormat::Svg => "svg",
        }
    }

    /// The format a path's extension names (`.png`, `.svg`, any case).
    pub fn of_path(p: &Path) -> Option<Self> {
        match p.extension()?.to_str()?.to_ascii_lowercase().as_str() {
            "png" => Some(FigureFormat::Png),
            "svg" => Some(FigureFormat::Svg),
            _ => None,
        }
    }
}

impl std::str::FromStr for FigureFormat {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "png" => Ok(FigureFormat::Png),
            "svg" => Ok(FigureFormat::Svg),
            _ => Err(format!("{s:?}: a figure format is png or svg")),
        }
    }
}

impl std::fmt::Display for FigureFormat {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.extension())
    }
}

/// Errors of writing a figure.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    #[error(transparent)]
    Png(#[from] super::png::PngError),
    #[error(transparent)]
    Write(#[from] crate::core::files::WriteError),
    #[error("{0}: not a figure file name (use .png or .svg)")]
    Extension(PathBuf),
}

/// Writes `fig` to `path` in `format` (2× scale for PNG), atomically: a failure leaves no file.
pub fn write_figure(fig: &Figure, format: FigureFormat, path: &Path) -> Result<(), FigureError> {
    let svg = figure_svg(fig, Page::default());
    let bytes = match format {
        FigureFormat::Svg => svg.into_bytes(),
        FigureFormat::Png => super::png::svg_to_png(&svg, 2.0)?,
    };
    crate::core::files::atomic_write(path, |w| w.write_all(&bytes))?;
    Ok(())
}

/// The Allan figure of every `sensor` axis of a multi-axis report (None: it has none), titled
/// with the log's `name`.
/// The Allan figure of a report: its curve with the fit's layers (and the filter outputs'
/// curves, where given), titled "NAME: Allan deviation (ESTIMATOR)". The window's Allan tab and
/// `allan --plot` start from it.
pub fn report_figure(
    rep: &AllanReport,
    name: &str,
    layers: AllanLayers,
    filter_allan: Option<&crate::core::filter::compare::FilterAllan>,
) -> Figure {
    allan_figure(
        &rep.allan.points,
        rep.input.units.symbol(),
        &rep.noise,
        layers,
        filter_allan,
    )
    .figure(
        "allan",
        &format!("{name}: Allan deviation ({})", rep.allan.estimator.name()),
    )
}

/// What `gyrolab allan --plot` draws: [`report_figure`] with the other family members over it
/// and, with `explain`, the guided reading's marks.
pub fn allan_plot(rep: &AllanReport, name: &str, explain: bool) -> Figure {
    let mut fig = report_figure(rep, name, AllanLayers::default(), None);
    super::allan::overlay_deviations(&mut fig, &rep.deviations);
    if explain {
        super::allan::overlay_reading(&mut fig, &crate::core::noise::explain::reading(rep));
    }
    fig
}

/// The axes figure a multi-axis report draws alone (`allan --channels --plot`): the gyro axes
/// where it has any, else the accelerometer's.
pub fn axes_plot(ch: &MultiReport, name: &str) -> Option<Figure> {
    axes_figure_of(ch, crate::core::session::checked_sensor(ch), name)
}

pub fn axes_figure_of(ch: &MultiReport, sensor: Sensor, name: &str) -> Option<Figure> {
    let axes: Vec<AxisCurve<'_>> = ch
        .channels
        .iter()
        .filter(|c| c.sensor == sensor)
        .map(|c| AxisCurve {
            name: &c.name,
            points: &c.allan.points,
            unit: c.units.symbol(),
            noise: &c.noise,
        })
        .collect();
    (!axes.is_empty()).then(|| {
        axes_figure(
            &axes,
            &format!("{name}: Allan deviation of every {} axis", sensor.name()),
        )
    })
}

/// What a log's figures are made from.
pub struct FigureSource<'a> {
    /// the file's name, for titles
    pub name: &'a str,
    pub series: &'a Series,
    pub allan: &'a AllanReport,
    pub analysis: Option<&'a AnalyzeReport>,
    /// the sliders' filter run (else the analysis's own)
    pub filters: Option<&'a FilterRun>,
    pub channels: Option<&'a MultiReport>,
    pub layers: AllanLayers,
    pub show_outliers: bool,
    /// all axes of a multi-axis log: which sensor
    pub axes_sensor: Sensor,
    /// Welch's PSD of the raw series
    pub psd: Option<&'a crate::core::spectrum::Psd>,
    /// it averaged in log frequency for plotting (None: averaged when drawn)
    pub psd_plot: Option<&'a crate::core::spectrum::Psd>,
    /// the curves and diagnostics of the model chosen in the AIC table (None: the analysis's own
    /// selection's)
    pub view: Option<&'a ModelView>,
}

impl FigureSource<'_> {
    /// The selected model's curves and diagnostics.
    pub fn view(&self) -> Option<&ModelView> {
        self.view.or(self.analysis.map(|a| &a.model))
    }

    /// The Allan figure of the series, with the fit's layers and the filter outputs' curves.
    pub fn allan(&self) -> Figure {
        let filter_allan = self
            .filters
            .map(|f| &f.filter_allan)
            .or(self.analysis.map(|a| &a.filter_allan));
        let mut fig = report_figure(self.allan, self.name, self.layers, filter_allan);
        // the Allan deviation the chosen ARMA model implies at the modelling rate (closed form)
        if let Some(v) = self.view() {
            let order = v.order;
            let curve = &v.model_allan;
            let pts: Vec<[f64; 2]> = curve
                .iter()
                .map(|p| [p.tau_s.log10(), p.adev.log10()])
                .collect();
            if pts.len() >= 2 {
                fig.items.push(crate::core::figure::model::Item::new(
                    Some(&format!("ARMA({},{}) model", order.p, order.q)),
                    super::plots::MODEL_COLOR,
                    crate::core::figure::model::Shape::Line {
                        points: pts,
                        width: 2.0,
                        dashed: true,
                    },
                ));
                fig.place_legend();
            }
        }
        super::allan::overlay_deviations(&mut fig, &self.allan.deviations);
        fig
    }

    /// Every axis of the chosen sensor kind, where the log has several.
    pub fn allan_axes(&self) -> Option<Figure> {
        axes_figure_of(self.channels?, self.axes_sensor, self.name)
    }

    /// The traces over [t0, t1] s at `columns` pixel columns (see [`traces_figures`]).
    pub fn traces(&self, overlay: bool, t: (f64, f64), columns: usize) -> Vec<Figure> {
        self.traces_with(None, overlay, t, columns)
    }

    /// As [`Self::traces`], with the raw series' pyramid for long logs.
    pub fn traces_with(
        &self,
        pyramid: Option<&crate::core::figure::trace::MinMaxPyramid>,
        overlay: bool,
        t: (f64, f64),
        columns: usize,
    ) -> Vec<Figure> {
        let model = self.analysis.and_then(|a| {
            a.traces.as_ref().map(|tr| {
                let (lowpass, kalman) = match self.filters {
                    Some(f) => (&f.lowpass_out[..], &f.kalman_out[..]),
                    None => (&tr.lowpass[..], &tr.kalman[..]),
                };
                ModelTraces {
                    traces: tr,
                    rate_hz: a.modelling.rate_hz,
                    lowpass,
                    kalman,
                }
            })
        });
        traces_figures(
            &TraceInput {
                name: self.name,
                raw: &self.series.samples,
                raw_rate_hz: self.series.rate_hz,
                pyramid,
                unit: self.series.units.symbol(),
                model,
                show_outliers: self.show_outliers,
                mask: Some(&self.series.segments),
            },
            overlay,
            t,
            columns,
        )
    }

    /// The ACF and PACF figures, with the selected model's residual correlograms.
    pub fn correlograms(&self) -> Option<[Figure; 2]> {
        let a = self.analysis?;
        let v = self.view();
        let resid = v.and_then(|v| v.residual_correlogram.as_ref());
        let model = v.and_then(|v| match (&v.model_acf, &v.model_pacf) {
            (Some(acf), Some(pacf)) => Some((
                format!("ARMA({},{})", v.order.p, v.order.q),
                acf.clone(),
                pacf.clone(),
            )),
            _ => None,
        });
        Some(correlogram_figures(&CorrelogramInput {
            name: self.name,
            acf: &a.acf,
            pacf: &a.pacf,
            band: a.band,
            bartlett: &a.bartlett,
            residual: resid.map(|c| (&c.acf[..], &c.pacf[..])),
            model,
        }))
    }

    /// The spectrum with the five-term fit's term PSDs.
    pub fn spectrum(&self) -> Option<Figure> {
        let psd = self.psd?;
        Some(super::plots::psd_figure(&super::plots::PsdInput {
            name: self.name,
            psd,
            // the one kept beside the PSD given, or the analysis's of the same raw series
            psd_plot: self
                .psd_plot
                .or(self.analysis.and_then(|a| a.psd_plot.as_ref())),
            modelling: self.analysis.and_then(|a| a.psd_modelling_plot.as_ref()),
            fit: self.allan.noise.fit.as_ref(),
            arma: self.view().and_then(|v| v.psd.as_ref()),
        }))
    }

    /// The selected model's residual diagnostics, the residuals over time at `columns` pixel
    /// columns.
    pub fn diagnostics(&self, columns: usize) -> Option<Vec<Figure>> {
        let a = self.analysis?;
        let v = self.view()?;
        Some(super::diagnostics::diagnostics_figures(
            &super::diagnostics::DiagnosticsInput {
                name: self.name,
                diagnostics: &v.diagnostics,
                standardised: &v.standardised,
                qq: &v.qq,
                rate_hz: a.modelling.rate_hz,
                range_starts: &v.range_starts,
            },
            columns,
        ))
    }

    pub fn runtest(&self) -> Option<Figure> {
        let a = self.analysis?;
        Some(runtest_figure(
            self.name,
            &a.stationarity,
            self.series.units.symbol(),
        ))
    }

    /// Every figure, in [`FIGURE_NAMES`]' order; the traces over the whole log.
    pub fn all(&self) -> Vec<Figure> {
        let mut out = vec![self.allan()];
        out.extend(self.allan_axes());
        out.extend(self.spectrum());
        let full = (0.0, self.series.samples.len() as f64 / self.series.rate_hz);
        out.extend(self.traces(false, full, EXPORT_TRACE_COLUMNS));
        if let Some(c) = self.correlograms() {
            out.extend(c);
        }
        out.extend(self.runtest());
        out.extend(self.diagnostics(EXPORT_TRACE_COLUMNS).unwrap_or_default());
        out
    }
}

/// The check's figure of a multi-axis report (the lot view's units too).
pub fn check_figure(rep: &MultiReport, sp: &crate::core::noise::spec::Spec) -> Option<Figure> {
    let sensor = crate::core::session::checked_sensor(rep);
    axes_figure_of(rep, sensor, "check").map(|mut fig| {
        if let Some(u) = rep
            .channels
            .iter()
            .find(|c| c.sensor == sensor)
            .map(|c| c.units)
        {
            super::allan::overlay_spec(&mut fig, sp, u);
        }
        fig
    })
}
