//! The whole method: `gyrolab analyze`. The Allan branch (see [`crate::core::noise::report`]) and the modelling
//! branch of the paper's sections 3.1–5: preprocessing, decimation, the run test, ACF/PACF, the
//! ARMA table by AIC, the Kalman and low-pass filters and their comparison.

use super::settings::{Decimate, Settings};
use crate::core::cancel::Cancel;
use crate::core::filter::compare::{
    FilterAllan, FilterError, FilterKnobs, FilterRun, FilterSettings, Filters, KalmanSection,
    LowpassSection, Truth, run_filters_kept,
};
use crate::core::log::Series;
use crate::core::noise::fit::TermSet;
use crate::core::noise::report::{AllanReport, ReportError, allan_report};
use crate::core::preprocess;
use crate::core::spectrum::PSD_PER_DECADE;
use crate::core::spectrum::{self, Psd};
use crate::core::timeseries::arma::{self, ArmaFit, ArmaGrid, Order};
use crate::core::timeseries::correlation::{self, Correlogram};
use crate::core::timeseries::diagnostics::{self, Diagnostics};
use crate::core::timeseries::stationarity::{self, RunTest};
use crate::core::units::Term;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
pub struct PreprocessSection {
    pub applied: bool,
    pub outliers_removed: usize,
    pub trend_order: usize,
    pub trend_coefficients: Vec<f64>,
}

#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ModellingSection {
    /// the block length used
    pub decimate: usize,
    /// how it was chosen: "auto" (block means to about 10 Hz) or the length asked for
    pub decimate_rule: Decimate,
    pub rate_hz: f64,
    pub samples: usize,
    /// kept runs of the modelling series, each modelled from its own start (1 without gaps)
    #[serde(default = "one")]
    pub ranges: usize,
}

fn one() -> usize {
    1
}

#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ArmaSection {
    pub fits: Vec<ArmaFit>,
    pub best_aic: Order,
    pub best_bic: Order,
    pub selected: Order,
}

/// What `gyrolab analyze --json` prints: the Allan report plus the modelling branch.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
pub struct AnalyzeReport {
    #[serde(flatten)]
    pub allan_report: AllanReport,
    pub preprocess: PreprocessSection,
    pub modelling: ModellingSection,
    pub stationarity: RunTest,
    pub acf: Vec<f64>,
    pub pacf: Vec<f64>,
    pub band: f64,
    pub bartlett: Vec<f64>,
    pub arma: ArmaSection,
    pub kalman: KalmanSection,
    pub lowpass: LowpassSection,
    pub filters: Filters,
    pub filter_allan: FilterAllan,
    /// Welch's PSD of the raw series at its full rate, core's defaults (null: too short)
    pub psd: Option<crate::core::spectrum::Psd>,
    /// it averaged in log frequency for plotting ([`plotted`])
    #[serde(skip)]
    pub psd_plot: Option<crate::core::spectrum::Psd>,
    /// Welch's PSD of the modelling series (preprocessed, decimated)
    pub psd_modelling: Option<crate::core::spectrum::Psd>,
    /// it averaged in log frequency for plotting
    #[serde(skip)]
    pub psd_modelling_plot: Option<crate::core::spectrum::Psd>,
    /// the selected ARMA model against the data: its theoretical ACF, PACF and Allan curve, its
    /// residual diagnostics
    #[serde(flatten)]
    pub model: ModelView,
    /// the five-term model's and the selected ARMA model's PSD, on the plotted frequencies
    pub model_psd: ModelPsd,
    pub warnings: Vec<String>,
    /// the Kalman R the sliders scale (N² · fs/K, or the series' variance) and its source
    #[serde(skip)]
    pub base_r: f64,
    #[serde(skip)]
    pub base_r_source: String,
    /// series for drawing (not serialised): modelling series, low-pass and Kalman outputs,
    /// the truth at the modelling rate where given, and the residual correlogram of the model
    #[serde(skip)]
    pub traces: Option<Traces>,
}

/// The model's Allan deviation at the modelling rate `fs`, on its own grid: m = 1 … `samples`/4
/// modelling samples, ten a decade (τ = m/fs), like the Allan curve's range.
pub fn model_allan(m: &arma::ArmaModel, samples: usize, fs: f64) -> Vec<ModelAllanPoint> {
    let top = (samples / 4).max(1);
    let mut ms: Vec<usize> = (0..)
        .map(|i| 10f64.powf(i as f64 / 10.0).round() as usize)
        .take_while(|&k| k <= top)
        .collect();
    ms.dedup();
    match arma::model_avar(m, &ms) {
        Some(v) => ms
            .iter()
            .zip(v)
            .filter(|(_, a)| a.is_finite() && *a > 0.0)
            .map(|(k, a)| ModelAllanPoint {
                tau_s: *k as f64 / fs,
                adev: a.sqrt(),
            })
            .collect(),
        None => vec![],
    }
}

/// One τ of [`AnalyzeReport::model_allan`].
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, schemars::JsonSchema)]
pub struct ModelAllanPoint {
    pub tau_s: f64,
    /// in the series' rate units
    pub adev: f64,
}

/// One model's curves and diagnostics: what the workbench draws for the model selected in the
/// AIC table.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ModelView {
    #[serde(skip)]
    pub order: Order,
    /// the model's theoretical ACF and PACF at the lags of `acf` (null: its AR part is not
    /// stationary)
    pub model_acf: Option<Vec<f64>>,
    pub model_pacf: Option<Vec<f64>>,
    /// the Allan deviation the model implies at the modelling rate (closed form from its
    /// autocovariances, [`arma::model_avar`]), ten τ a decade up to a quarter of the modelling
    /// series
    pub model_allan: Vec<ModelAllanPoint>,
    /// Ljung–Box by lag, Jarque–Bera, roots and cancelling pairs (see [`diagnostics`])
    pub diagnostics: Diagnostics,
    /// its one-sided PSD at the modelling rate, on the modelling series' plotted frequencies
    #[serde(skip)]
    pub psd: Option<PsdCurve>,
    /// the residuals' ACF/PACF and the standardised residuals
    #[serde(skip)]
    pub residual_correlogram: Option<Correlogram>,
    #[serde(skip)]
    pub standardised: Vec<f64>,
    /// their normal Q–Q points ([`diagnostics::qq_points`])
    #[serde(skip)]
    pub qq: Vec<[f64; 2]>,
    /// where each kept run's residuals begin (the model restarts there; `[0]` without gaps)
    #[serde(skip)]
    pub range_starts: Vec<usize>,
}

/// A model's PSD on a frequency grid.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, schemars::JsonSchema)]
pub struct PsdCurve {
    /// which model: "five-term" or "ARMA(p,q)"
    pub model: String,
    /// the rate of the series it describes
    pub rate_hz: f64,
    pub freq_hz: Vec<f64>,
    /// one-sided, unit²/Hz
    pub psd: Vec<f64>,
}

/// `model_psd` of `analyze --json`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, schemars::JsonSchema)]
pub struct ModelPsd {
    /// the five-term fit's PSD on the raw PSD's plotted frequencies (null: no fit)
    pub five_term: Option<PsdCurve>,
    /// the selected ARMA model's on the modelling PSD's plotted frequencies
    pub arma: Option<PsdCurve>,
}

/// A PSD averaged in log frequency as the figures plot it ([`PSD_PER_DECADE`]).
pub fn plotted(p: &Psd) -> Psd {
    p.log_averaged(PSD_PER_DECADE)
}

/// The positive frequencies of a plotted PSD ([`plotted`]).
fn plotted_frequencies(plot: &Psd) -> Vec<f64> {
    plot.freq_hz
        .iter()
        .copied()
        .filter(|f| f.is_finite() && *f > 0.0)
        .collect()
}

/// The five-term fit's PSD on the frequencies of `psd_plot`, a plotted PSD (None: no fit or no
/// positive term).
pub fn five_term_curve(fit: Option<&TermSet>, psd_plot: Option<&Psd>) -> Option<PsdCurve> {
    let (fit, psd) = (fit?, psd_plot?);
    let freq_hz = plotted_frequencies(psd);
    let v = spectrum::five_term_psd(fit, &freq_hz, 1.0 / psd.rate_hz);
    v.iter().any(|x| *x > 0.0).then(|| PsdCurve {
        model: "five-term".into(),
        rate_hz: psd.rate_hz,
        freq_hz,
        psd: v,
    })
}

/// A model's curves and diagnostics: `lags` as the ACF, Ljung–Box at 1…`lb_lags`, the Allan
/// curve up to a quarter of `fit`'s residuals at `fs`, the PSD on the frequencies of
/// `modelling_plot` (the modelling series' plotted PSD) below the modelling Nyquist.
pub fn model_view(
    fit: &arma::ArmaFit,
    lags: usize,
    lb_lags: usize,
    fs: f64,
    modelling_plot: Option<&Psd>,
) -> ModelView {
    let m = fit.model();
    let label = format!("ARMA({},{})", fit.p, fit.q);
    let standardised = diagnostics::standardised_residuals(fit);
    let psd = modelling_plot.map(|p| {
        let freq_hz: Vec<f64> = plotted_frequencies(p)
            .into_iter()
            .filter(|f| *f < fs / 2.0)
            .collect();
        PsdCurve {
            model: label,
            rate_hz: fs,
            psd: freq_hz
                .iter()
                .map(|f| spectrum::arma_psd(&m, *f, fs))
                .collect(),
            freq_hz,
        }
    });
    ModelView {
        order: fit.order(),
        model_acf: arma::model_acf(&m, lags),
        model_pacf: arma::model_pacf(&m, lags),
        model_allan: model_allan(&m, fit.residuals.len(), fs),
        diagnostics: diagnostics::diagnose(fit, lb_lags, &standardised),
        psd,
        residual_correlogram: correlation::correlogram(&fit.residuals, lags).ok(),
        qq: diagnostics::qq_points(&standardised),
        standardised,
        range_starts: fit.residual_starts.clone(),
    }
}

/// The modelling-rate series behind an [`AnalyzeReport`].
#[derive(Debug, Clone)]
pub struct Traces {
    pub modelling: Vec<f64>,
    pub lowpass: Vec<f64>,
    pub kalman: Vec<f64>,
    pub truth: Option<Truth>,
    pub preprocessed: preprocess::Preprocessed,
    /// where the modelling samples lie in time: its kept runs at the modelling rate (trivial
    /// for a series without gaps)
    pub mask: crate::core::segments::Segments,
}

/// Errors of the modelling branch, naming the file and the stage.
#[derive(Debug, thiserror::Error)]
pub enum AnalyzeError {
    #[error(transparent)]
    Allan(#[from] ReportError),
    #[error("{path}: {stage}: {msg}")]
    Stage {
        path: String,
        stage: &'static str,
        msg: String,
    },
    #[error("{path}: filters: {source}")]
    Filters {
        path: String,
        #[source]
        source: FilterError,
    },
    #[error("cancelled")]
    Cancelled,
}

impl AnalyzeReport {
    /// The filter settings for the sliders' knobs: the model chosen in the table, the default
    /// Kalman R (N² · fs/K) and Q scaled by 10^knob, the low-pass cut-off.
    pub fn filter_settings(&self, k: &FilterKnobs) -> Result<FilterSettings, FilterError> {
        let fit = self
            .arma
            .fits
            .iter()
            .find(|f| f.order() == k.order)
            .ok_or(FilterError::NoModel(k.order))?;
        let (base_r, src) = (self.base_r, &self.base_r_source);
        let r_scale = 10f64.powf(k.r_log_scale);
        Ok(FilterSettings {
            model: fit.model(),
            order: k.order,
            form: self.kalman.form,
            r: base_r * r_scale,
            r_source: if k.r_log_scale == 0.0 {
                src.clone()
            } else {
                format!("{src} × {}", crate::core::units::sig(r_scale, 4))
            },
            q_scale: 10f64.powf(k.q_log_scale),
            lowpass_hz: k.lowpass.hz(self.modelling.rate_hz),
            lowpass_order: self.lowpass.order,
        })
    }

    /// Another model of the table's curves and diagnostics (None: not in the table).
    pub fn model_view_of(&self, order: Order, lb_lags: usize) -> Option<ModelView> {
        let fit = self.arma.fits.iter().find(|f| f.order() == order)?;
        Some(model_view(
            fit,
            self.acf.len().saturating_sub(1),
            lb_lags,
            self.modelling.rate_hz,
            self.psd_modelling_plot.as_ref(),
        ))
    }

    /// The filters of this analysis rerun with other knobs (on the modelling series it kept).
    pub fn rerun_filters(
        &self,
        k: &FilterKnobs,
        units: crate::core::units::Unit,
        cancel: Option<&Cancel>,
    ) -> Result<FilterRun, FilterError> {
        let f = self.filter_settings(k)?;
        let (empty, no_mask) = (Vec::new(), Default::default());
        let (z, mask, truth) = match &self.traces {
            Some(t) => (&t.modelling, &t.mask, t.truth.as_ref()),
            None => (&empty, &no_mask, None),
        };
        run_filters_kept(z, mask, truth, self.modelling.rate_hz, units, &f, cancel)
    }
}

/// The truth at the modelling rate: the deterministic signal put through the data's
/// preprocessing and decimation. Where nothing but a polynomial of the trend's order is left
/// (a static log: its bias and ramp are what the trend removal takes out), there is no motion
/// to lag behind, and the delay is not defined.
fn modelling_truth(t: &[f64], pre: &preprocess::Preprocessed, rate_hz: f64, k: usize) -> Truth {
    let samples = correlation::decimate(&pre.apply_to(t, rate_hz), k);
    // the test is on the truth itself, at its own times (the kept samples of the data are not
    // evenly spaced once outliers are deleted)
    let order = pre.trend_order;
    let scale = t.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let times: Vec<f64> = (0..t.len()).map(|i| i as f64 / rate_hz).collect();
    let resid_rms = preprocess::fit_polynomial(&times, t, order).ok().map(|c| {
        (t.iter()
            .zip(&times)
            .map(|(v, x)| (v - preprocess::polyval(&c, *x)).powi(2))
            .sum::<f64>()
            / t.len().max(1) as f64)
            .sqrt()
    });
    let still = resid_rms.is_none_or(|r| r <= 1e-9 * scale.max(f64::MIN_POSITIVE));
    Truth {
        samples,
        no_motion: still.then(|| {
            format!(
                "the truth has no motion left after preprocessing (it is a polynomial of order ≤ {order}: bias and ramp), so there is nothing to lag behind; RMSE only"
            )
        }),
    }
}

/// The whole method on a series: the Allan branch (as [`allan_report`]) and the modelling branch
/// (preprocessing, decimation, run test, ACF/PACF, ARMA grid, Kalman and low-pass filters and their
/// comparison). `truth` is the deterministic signal at the original samples
/// ([`crate::core::simulate::true_signal`]), where known; `cancel` is checked at the long loops.
pub fn analyze(
    series: &Series,
    settings: &Settings,
    truth: Option<&[f64]>,
    cancel: Option<&Cancel>,
) -> Result<AnalyzeReport, AnalyzeError> {
    analyze_with(series, settings, truth, cancel, Precomputed::default())
}

/// Products of the same series and settings already made elsewhere (the session's), which
/// [`analyze_with`] takes instead of computing them again.
#[derive(Debug, Clone, Default)]
pub struct Precomputed {
    /// the Allan report of `series` with `settings.allan`
    pub allan: Option<AllanReport>,
    /// Welch's PSD of `series` with the default options (inner None: too short for one)
    pub psd: Option<Option<Psd>>,
}

/// As [`analyze`], with the products in `pre` taken as made.
pub fn analyze_with(
    series: &Series,
    settings: &Settings,
    truth: Option<&[f64]>,
    cancel: Option<&Cancel>,
    pre_made: Precomputed,
) -> Result<AnalyzeReport, AnalyzeError> {
    let ms = &settings.model;
    let path = series.source.display().to_string();
    let stage = |stage: &'static str, msg: String| AnalyzeError::Stage {
        path: path.clone(),
        stage,
        msg,
    };
    let allan_report = match pre_made.allan {
        Some(a) => a,
        None => allan_report(series, &settings.allan)?,
    };
    if crate::core::cancel::cancelled(cancel) {
        return Err(AnalyzeError::Cancelled);
    }
    let mut warnings = Vec::new();
    // a series with gaps, exclusions or dropped cells: every stage on its kept runs, each
    // sample at its place in time (a 3σ outlier a dropped cell); without, the paper's way
    let kept_path = !series.segments.is_contiguous();
    let n = series.samples.len();
    let pre = if ms.preprocess {
        if kept_path {
            let times: Vec<f64> = series
                .segments
                .positions(n)
                .iter()
                .map(|p| *p as f64 / series.rate_hz)
                .collect();
            preprocess::preprocess_at(&series.samples, times, ms.trend_order)
        } else {
            preprocess::preprocess(&series.samples, series.rate_hz, ms.trend_order)
        }
        .map_err(|e| stage("preprocessing", e.to_string()))?
    } else {
        preprocess::Preprocessed::mean_only(&series.samples)
    };
    let k = ms.decimate.factor(series.rate_hz);
    if k == 0 {
        return Err(stage("decimation", "--decimate must be at least 1".into()));
    }
    let fs = series.rate_hz / k as f64;
    let mut pre_mask = series.segments.clone();
    if kept_path {
        pre_mask.remove_samples(n, &pre.outlier_indices);
    }
    let (z, zmask) = if kept_path {
        correlation::decimate_kept(&pre.samples, &pre_mask, k)
    } else {
        (correlation::decimate(&pre.samples, k), Default::default())
    };
    if !pre.outlier_indices.is_empty() && k > 1 && !kept_path {
        warnings.push(format!(
            "{} outliers were deleted before decimation: blocks spanning them average {} consecutive kept samples",
            pre.outlier_indices.len(),
            k
        ));
    }
    let scale = series
        .samples
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()))
        .max(f64::MIN_POSITIVE);
    let zstd = (z.iter().map(|v| v * v).sum::<f64>() / z.len().max(1) as f64).sqrt();
    if zstd <= 1e-12 * scale {
        return Err(stage(
            "modelling",
            format!(
                "the modelling series is constant to rounding (std {zstd:.1e} against values up to {scale:.3e}): no noise to model"
            ),
        ));
    }
    let truth_z = truth.map(|t| {
        let mut tz = modelling_truth(t, &pre, series.rate_hz, k);
        if kept_path {
            tz.samples =
                correlation::decimate_kept(&pre.apply_to(t, series.rate_hz), &pre_mask, k).0;
        }
        tz
    });
    let run_test = stationarity::run_test_kept(&z, &zmask, ms.segments, ms.alpha, ms.threshold)
        .map_err(|e| stage("run test", e.to_string()))?;
    if run_test.dropped > 0 {
        warnings.push(format!(
            "the run test: {} of its {} segments straddle a gap or an exclusion and are left out",
            run_test.dropped,
            run_test.dropped + run_test.segments
        ));
    }
    if !run_test.stationary {
        warnings.push(format!(
            "the run test rejects stationarity (r = {} outside ({:?}, {:?})): ARMA models assume it",
            run_test.runs, run_test.lower, run_test.upper
        ));
    }
    let corr = if kept_path {
        correlation::correlogram_kept(&z, &zmask, ms.lags)
    } else {
        correlation::correlogram(&z, ms.lags)
    }
    .map_err(|e| stage("ACF/PACF", e.to_string()))?;
    let zgrids: Vec<Vec<f64>> = if kept_path {
        zmask
            .runs(z.len())
            .iter()
            .map(|r| zmask.grid_of(&z, r))
            .collect()
    } else {
        Vec::new()
    };
    let zranges: Vec<&[f64]> = if kept_path {
        zgrids.iter().map(|g| g.as_slice()).collect()
    } else {
        vec![z.as_slice()]
    };
    let grid: ArmaGrid =
        arma::arma_grid_ranges(&zranges, 0..=ms.arma_max.p, 0..=ms.arma_max.q, cancel).map_err(
            |e| match e {
                arma::ArmaError::Cancelled => AnalyzeError::Cancelled,
                e => stage("ARMA", e.to_string()),
            },
        )?;
    let selected = ms.model.unwrap_or(grid.best_aic);
    let fit = grid.get(selected).ok_or_else(|| {
        stage(
            "ARMA",
            format!(
                "model ({selected}) is outside the grid 0..={}, 0..={}",
                ms.arma_max.p, ms.arma_max.q
            ),
        )
    })?;
    // R: the white-noise level of the Allan analysis at the modelling rate
    let n_fit = allan_report
        .noise
        .fit
        .as_ref()
        .and_then(|f| f.get(Term::N))
        .and_then(|e| e.value)
        .filter(|v| *v > 0.0);
    let n_slope = allan_report
        .noise
        .slopes
        .terms
        .get(Term::N)
        .and_then(|e| e.value)
        .filter(|v| *v > 0.0);
    let (base_r, base_r_source) = match (n_fit, n_slope) {
        (Some(n), _) => (n * n * fs, "N² · fs/K from the five-term fit".to_string()),
        (None, Some(n)) => (n * n * fs, "N² · fs/K from the slope read-off".to_string()),
        (None, None) => {
            let v = z.iter().map(|v| v * v).sum::<f64>() / z.len() as f64;
            warnings
                .push("no white-noise level N found: Kalman R set to the series' variance".into());
            (v, "variance of the modelling series".to_string())
        }
    };
    let (r, r_source) = match ms.kalman_r {
        Some(r) => (r, "the kalman_r setting".to_string()),
        None => (base_r, base_r_source.clone()),
    };
    let fset = FilterSettings {
        model: fit.model(),
        order: selected,
        form: ms.kalman_form,
        r,
        r_source,
        q_scale: ms.kalman_q_scale,
        lowpass_hz: ms.lowpass.hz(fs),
        lowpass_order: ms.lowpass_order,
    };
    let run = run_filters_kept(
        &z,
        &zmask,
        truth_z.as_ref(),
        fs,
        series.units,
        &fset,
        cancel,
    )
    .map_err(|source| match source {
        FilterError::Cancelled => AnalyzeError::Cancelled,
        source => AnalyzeError::Filters {
            path: path.clone(),
            source,
        },
    })?;
    let psd = match pre_made.psd {
        Some(p) => p,
        None => spectrum::welch_series(series, &Default::default()).ok(),
    };
    let psd_modelling = spectrum::welch_ranges(
        &z,
        &zmask.pieces(z.len()),
        fs,
        series.units,
        &Default::default(),
    )
    .ok();
    let psd_plot = psd.as_ref().map(plotted);
    let psd_modelling_plot = psd_modelling.as_ref().map(plotted);
    let model = model_view(
        fit,
        ms.lags,
        ms.ljung_box_lags,
        fs,
        psd_modelling_plot.as_ref(),
    );
    if model.diagnostics.ljung_box.len() < ms.ljung_box_lags {
        warnings.push(format!(
            "Ljung–Box: {} lags asked, {} computed (the residuals' ACF needs fewer lags than residuals)",
            ms.ljung_box_lags,
            model.diagnostics.ljung_box.len()
        ));
    }
    let model_psd = ModelPsd {
        five_term: five_term_curve(allan_report.noise.fit.as_ref(), psd_plot.as_ref()),
        arma: model.psd.clone(),
    };
    Ok(AnalyzeReport {
        allan_report,
        preprocess: PreprocessSection {
            applied: ms.preprocess,
            outliers_removed: pre.outlier_indices.len(),
            trend_order: pre.trend_order,
            trend_coefficients: pre.trend_coefficients.clone(),
        },
        modelling: ModellingSection {
            decimate: k,
            decimate_rule: ms.decimate,
            rate_hz: fs,
            samples: z.len(),
            ranges: zmask.runs(z.len()).len(),
        },
        stationarity: run_test,
        acf: corr.acf.clone(),
        pacf: corr.pacf.clone(),
        band: corr.band,
        bartlett: corr.bartlett.clone(),
        arma: ArmaSection {
            best_aic: grid.best_aic,
            best_bic: grid.best_bic,
            selected,
            fits: grid.fits.clone(),
        },
        kalman: run.kalman,
        lowpass: run.lowpass,
        filters: run.filters,
        filter_allan: run.filter_allan,
        psd,
        psd_plot,
        psd_modelling,
        psd_modelling_plot,
        model,
        model_psd,
        warnings,
        base_r,
        base_r_source,
        traces: Some(Traces {
            modelling: z,
            lowpass: run.lowpass_out,
            kalman: run.kalman_out,
            truth: truth_z,
            preprocessed: pre,
            mask: zmask,
        }),
    })
}
