//! The pipeline as one serialisable report: what `gyrolab allan --json` prints and what the GUI
//! draws. Every float in it is finite; a value that cannot be computed is `null` with a warning.

use crate::core::allan::{self, AllanCurve, AllanOptions, AllanPoint, Estimator};
use crate::core::log::Series;
use crate::core::noise_terms::{self, SlopeReadoff, TermEstimate, TermFit};
use crate::core::preprocess;
use crate::core::units::{Term, Unit};
use serde::{Deserialize, Serialize};
use std::borrow::Cow;

/// Which series the Allan branch analysed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum AllanInput {
    #[default]
    Raw,
    OutliersRemoved,
    Preprocessed,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct InputInfo {
    pub path: String,
    pub column: String,
    /// the IMU source of a ROS or PX4 log (format, type, count, clock)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub imu_source: Option<String>,
    pub samples: usize,
    pub rate_hz: f64,
    pub units: String,
    pub warnings: Vec<String>,
}

impl InputInfo {
    pub fn of(s: &Series) -> Self {
        InputInfo {
            path: s.source.display().to_string(),
            column: s.column.clone(),
            imu_source: s.source_info.clone(),
            samples: s.samples.len(),
            rate_hz: s.rate_hz,
            units: s.units.symbol().into(),
            warnings: s.warnings.clone(),
        }
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct AllanSection {
    pub estimator: Estimator,
    pub input: AllanInput,
    pub taus: String,
    pub points: Vec<AllanPoint>,
    pub warnings: Vec<String>,
}

/// The five fitted terms by name, in slope order.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[allow(non_snake_case)]
pub struct FitTerms {
    pub Q: TermEstimate,
    pub N: TermEstimate,
    pub B: TermEstimate,
    pub K: TermEstimate,
    pub R: TermEstimate,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[allow(non_snake_case)]
pub struct SlopeTerms {
    pub N: TermEstimate,
    pub K: TermEstimate,
    pub B: TermEstimate,
    pub sigma_min: Option<f64>,
    pub tau_at_min_s: Option<f64>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct NoiseSection {
    /// None where the curve has too few points (see `warnings`)
    pub fit: Option<FitTerms>,
    /// the fit's coefficients C_{−2..2} (native units² · sⁿ)
    pub coefficients: Option<[f64; 5]>,
    pub slopes: SlopeTerms,
    /// weights of the fit and how its intervals were obtained
    pub fit_weights: noise_terms::FitWeights,
    pub fit_interval: Option<String>,
    pub warnings: Vec<String>,
}

/// What `gyrolab allan --json` prints.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct AllanReport {
    pub input: InputInfo,
    pub allan: AllanSection,
    pub noise: NoiseSection,
    /// the curve and fit, for drawing (not serialised)
    #[serde(skip)]
    pub curve: Option<AllanCurve>,
    #[serde(skip)]
    pub term_fit: Option<TermFit>,
}

/// Settings of the Allan branch.
#[derive(Debug, Clone, Copy, Default)]
pub struct AllanSettings {
    pub allan: AllanOptions,
    pub input: AllanInput,
    pub fit_weights: noise_terms::FitWeights,
    pub trend_order: usize,
}

/// Errors of the pipeline.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error("{path}: {source}")]
    Allan {
        path: String,
        #[source]
        source: allan::AllanError,
    },
    #[error("{path}: {source}")]
    Preprocess {
        path: String,
        #[source]
        source: preprocess::PreprocessError,
    },
}

fn fit_terms(f: &TermFit) -> FitTerms {
    FitTerms {
        Q: f.get(Term::Q).clone(),
        N: f.get(Term::N).clone(),
        B: f.get(Term::B).clone(),
        K: f.get(Term::K).clone(),
        R: f.get(Term::R).clone(),
    }
}

fn slope_terms(s: SlopeReadoff) -> SlopeTerms {
    SlopeTerms {
        N: s.n,
        K: s.k,
        B: s.b,
        sigma_min: s.sigma_min,
        tau_at_min_s: s.tau_at_min_s,
    }
}

/// Runs the Allan branch on a series.
pub fn allan_report(series: &Series, settings: &AllanSettings) -> Result<AllanReport, ReportError> {
    run_allan(
        InputInfo::of(series),
        Cow::Borrowed(&series.samples),
        series.rate_hz,
        series.units,
        settings,
    )
}

/// As [`allan_report`], consuming the series so that the Allan analysis reuses its memory
/// (the command line's path: peak memory about one array).
pub fn allan_report_owned(
    series: Series,
    settings: &AllanSettings,
) -> Result<AllanReport, ReportError> {
    let info = InputInfo::of(&series);
    run_allan(
        info,
        Cow::Owned(series.samples),
        series.rate_hz,
        series.units,
        settings,
    )
}

fn run_allan(
    input: InputInfo,
    samples: Cow<[f64]>,
    rate_hz: f64,
    units: Unit,
    settings: &AllanSettings,
) -> Result<AllanReport, ReportError> {
    let path = input.path.clone();
    let mut warnings = Vec::new();
    let data: Cow<[f64]> = match settings.input {
        AllanInput::Raw => samples,
        AllanInput::OutliersRemoved => {
            let (y, out) = preprocess::remove_outliers(&samples);
            if !out.is_empty() {
                warnings.push(format!(
                    "{} outlier(s) beyond 3σ removed before the Allan analysis; the samples after each are moved up in time",
                    out.len()
                ));
            }
            Cow::Owned(y)
        }
        AllanInput::Preprocessed => {
            let p = preprocess::preprocess(&samples, rate_hz, settings.trend_order).map_err(
                |source| ReportError::Preprocess {
                    path: path.clone(),
                    source,
                },
            )?;
            warnings.push(format!(
                "Allan analysis of the preprocessed series: the order-{} trend removal also removes the rate ramp R",
                settings.trend_order
            ));
            Cow::Owned(p.samples)
        }
    };
    let curve = match data {
        Cow::Borrowed(y) => allan::allan_deviation(y, rate_hz, units, &settings.allan),
        Cow::Owned(y) => allan::allan_deviation_owned(y, rate_hz, units, &settings.allan),
    }
    .map_err(|source| ReportError::Allan {
        path: path.clone(),
        source,
    })?;
    warnings.extend(curve.warnings.iter().cloned());
    let mut noise_warnings = Vec::new();
    let fit = match noise_terms::fit_terms(&curve, settings.fit_weights) {
        Ok(f) => Some(f),
        Err(e) => {
            noise_warnings.push(e.to_string());
            None
        }
    };
    let slopes = noise_terms::read_slopes(&curve);
    Ok(AllanReport {
        input,
        allan: AllanSection {
            estimator: settings.allan.estimator,
            input: settings.input,
            taus: settings.allan.grid.to_string(),
            points: curve.points.clone(),
            warnings,
        },
        noise: NoiseSection {
            fit: fit.as_ref().map(fit_terms),
            coefficients: fit.as_ref().map(|f| f.coefficients),
            slopes: slope_terms(slopes),
            fit_weights: settings.fit_weights,
            fit_interval: fit.as_ref().map(|f| f.interval_method.clone()),
            warnings: noise_warnings,
        },
        curve: Some(curve),
        term_fit: fit,
    })
}

// ---------------------------------------------------------------------------------------------
// Several channels at once: `gyrolab allan --channels`.

/// The file several channels came from.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MultiInput {
    pub path: String,
    /// the IMU source of a ROS or PX4 log
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub topic: Option<String>,
    /// the IMU source (format, type, count, clock)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub imu_source: Option<String>,
    pub warnings: Vec<String>,
}

/// One channel's Allan branch, as in the single-series report.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ChannelReport {
    pub name: String,
    pub samples: usize,
    pub rate_hz: f64,
    pub units: String,
    pub sensor: crate::core::units::Sensor,
    pub allan: AllanSection,
    pub noise: NoiseSection,
    /// problems of this channel's column that are not shared by the others
    pub warnings: Vec<String>,
    #[serde(skip)]
    pub curve: Option<AllanCurve>,
    #[serde(skip)]
    pub term_fit: Option<TermFit>,
}

/// What `gyrolab allan --channels … --json` prints.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MultiReport {
    pub input: MultiInput,
    pub channels: Vec<ChannelReport>,
}

/// The Allan branch of each channel, independent channels in parallel (rayon; each channel's
/// result is exactly what it is alone, so the report does not depend on the thread count).
pub fn channels_report(
    series: Vec<Series>,
    settings: &AllanSettings,
) -> Result<MultiReport, ReportError> {
    use rayon::prelude::*;
    let path = series
        .first()
        .map(|s| s.source.display().to_string())
        .unwrap_or_default();
    let topic = series.first().and_then(|s| s.topic.clone());
    let imu_source = series.first().and_then(|s| s.source_info.clone());
    // warnings every channel has belong to the input
    let shared: Vec<String> = series
        .first()
        .map(|s| {
            s.warnings
                .iter()
                .filter(|w| series.iter().all(|o| o.warnings.contains(w)))
                .cloned()
                .collect()
        })
        .unwrap_or_default();
    let meta: Vec<(String, crate::core::units::Sensor, Vec<String>)> = series
        .iter()
        .map(|s| {
            (
                s.column.clone(),
                s.units.sensor(),
                s.warnings
                    .iter()
                    .filter(|w| !shared.contains(w))
                    .cloned()
                    .collect(),
            )
        })
        .collect();
    let reports: Vec<AllanReport> = series
        .into_par_iter()
        .map(|s| allan_report_owned(s, settings))
        .collect::<Result<_, _>>()?;
    let channels = reports
        .into_iter()
        .zip(meta)
        .map(|(r, (name, sensor, warnings))| ChannelReport {
            name,
            samples: r.input.samples,
            rate_hz: r.input.rate_hz,
            units: r.input.units.clone(),
            sensor,
            allan: r.allan,
            noise: r.noise,
            warnings,
            curve: r.curve,
            term_fit: r.term_fit,
        })
        .collect();
    Ok(MultiReport {
        input: MultiInput {
            path,
            topic,
            imu_source,
            warnings: shared,
        },
        channels,
    })
}

// ---------------------------------------------------------------------------------------------
// The whole method: `gyrolab analyze`.

use crate::core::arma::{self, ArmaFit, ArmaGrid};
use crate::core::correlation::{self, Correlogram};
use crate::core::kalman::{self, KalmanForm, KalmanInit, KalmanSettings};
use crate::core::lowpass;
use crate::core::stationarity::{self, RunTest, Threshold};

/// An ARMA order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Order {
    pub p: usize,
    pub q: usize,
}

/// Settings of the modelling branch (sections 3.1–5 of the paper).
#[derive(Debug, Clone)]
pub struct ModelSettings {
    /// run the section 3.1 preprocessing (else only the mean is removed)
    pub preprocess: bool,
    pub trend_order: usize,
    pub decimate: usize,
    pub arma_max: Order,
    pub segments: usize,
    pub alpha: f64,
    pub threshold: Threshold,
    pub lags: usize,
    /// Kalman R (units² per modelling sample); None: N² · fs/K from the Allan analysis
    pub kalman_r: Option<f64>,
    pub kalman_q_scale: f64,
    pub kalman_form: KalmanForm,
    /// the model for the filter; None: best by AIC
    pub model: Option<Order>,
    /// low-pass cut-off (Hz); None: a tenth of the modelling rate
    pub lowpass_hz: Option<f64>,
    pub lowpass_order: usize,
}

impl Default for ModelSettings {
    fn default() -> Self {
        ModelSettings {
            preprocess: true,
            trend_order: 1,
            decimate: 1,
            arma_max: Order { p: 3, q: 2 },
            segments: 20,
            alpha: 0.05,
            threshold: Threshold::Midrange,
            lags: 40,
            kalman_r: None,
            kalman_q_scale: 1.0,
            kalman_form: KalmanForm::Harvey,
            model: None,
            lowpass_hz: None,
            lowpass_order: 2,
        }
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PreprocessSection {
    pub applied: bool,
    pub outliers_removed: usize,
    pub trend_order: usize,
    pub trend_coefficients: Vec<f64>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ModellingSection {
    pub decimate: usize,
    pub rate_hz: f64,
    pub samples: usize,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ArmaSection {
    pub fits: Vec<ArmaFit>,
    pub best_aic: Order,
    pub best_bic: Order,
    pub selected: Order,
}

/// Mean, standard deviation and (with a truth) RMSE and delay of one filter's output.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct FilterStats {
    pub mean: f64,
    pub std: f64,
    pub rmse: Option<f64>,
    pub delay_s: Option<f64>,
    /// Ljung–Box p-value of the filter's innovations at 10 lags, where it has them
    pub innovations_ljung_box_p: Option<f64>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Filters {
    pub raw: FilterStats,
    pub lowpass: FilterStats,
    pub kalman: FilterStats,
    /// a centred moving average whose length L = round(fs/(2 f_c)) puts its first null at twice
    /// the low-pass cut-off (the simplest digital filter, for reference)
    pub moving_average: FilterStats,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct KalmanSection {
    pub form: KalmanForm,
    pub model: Order,
    pub r: f64,
    /// where R came from
    pub r_source: String,
    pub q_scale: f64,
    pub steady_gain: Option<Vec<f64>>,
    pub converged_at: Option<usize>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct LowpassSection {
    pub cutoff_hz: f64,
    pub order: usize,
}

/// Allan deviations of the three outputs at the modelling rate.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FilterAllan {
    pub raw: Vec<AllanPoint>,
    pub lowpass: Vec<AllanPoint>,
    pub kalman: Vec<AllanPoint>,
}

/// What `gyrolab analyze --json` prints: the Allan report plus the modelling branch.
#[derive(Debug, Clone, Serialize, Deserialize)]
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
    pub warnings: Vec<String>,
    /// series for drawing (not serialised): modelling series, low-pass and Kalman outputs,
    /// the truth at the modelling rate where given, and the residual correlogram of the model
    #[serde(skip)]
    pub traces: Option<Traces>,
}

/// The modelling-rate series behind an [`AnalyzeReport`].
#[derive(Debug, Clone)]
pub struct Traces {
    pub modelling: Vec<f64>,
    pub lowpass: Vec<f64>,
    pub kalman: Vec<f64>,
    pub truth: Option<Vec<f64>>,
    pub residual_correlogram: Option<Correlogram>,
    pub preprocessed: preprocess::Preprocessed,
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
}

fn stats(y: &[f64], truth: Option<&[f64]>, rate_hz: f64) -> FilterStats {
    let n = y.len().max(1) as f64;
    let mean = y.iter().sum::<f64>() / n;
    let std = (y.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt();
    let (rmse, delay_s) = match truth {
        Some(t) if t.len() == y.len() && !t.is_empty() => {
            let rmse = (y.iter().zip(t).map(|(a, b)| (a - b).powi(2)).sum::<f64>() / n).sqrt();
            (Some(rmse), delay(y, t, rate_hz).map(|d| d / rate_hz))
        }
        _ => (None, None),
    };
    FilterStats {
        mean,
        std,
        rmse,
        delay_s,
        innovations_ljung_box_p: None,
    }
}

/// The lag (samples, fractional; positive = `y` lags `truth`) that maximises their cross-covariance (the
/// biased 1/n estimate, which favours the shortest of equal peaks of a periodic truth), within
/// ±min(n/4, 10 s) samples; None for a constant truth.
fn delay(y: &[f64], truth: &[f64], rate_hz: f64) -> Option<f64> {
    let n = y.len();
    let my = y.iter().sum::<f64>() / n as f64;
    let mt = truth.iter().sum::<f64>() / n as f64;
    let var_t: f64 = truth.iter().map(|v| (v - mt).powi(2)).sum();
    if var_t <= 0.0 {
        return None;
    }
    let max_lag = ((n / 4) as f64).min(10.0 * rate_hz).max(1.0) as i64;
    let cov = |lag: i64| -> f64 {
        let mut s = 0.0;
        for i in 0..n {
            let j = i as i64 - lag;
            if j >= 0 && j < n as i64 {
                s += (y[i] - my) * (truth[j as usize] - mt);
            }
        }
        s / n as f64
    };
    let covs: Vec<f64> = (-max_lag..=max_lag).map(cov).collect();
    let (imax, _) = covs
        .iter()
        .enumerate()
        .fold((0usize, f64::NEG_INFINITY), |b, (i, v)| {
            if *v > b.1 { (i, *v) } else { b }
        });
    // sub-sample peak by a parabola through the maximum and its neighbours
    let frac = if imax > 0 && imax + 1 < covs.len() {
        let (a, b, c) = (covs[imax - 1], covs[imax], covs[imax + 1]);
        let d = a - 2.0 * b + c;
        if d < 0.0 { 0.5 * (a - c) / d } else { 0.0 }
    } else {
        0.0
    };
    Some((imax as i64 - max_lag) as f64 + frac)
}

/// The filter knobs (what the GUI's sliders move).
#[derive(Debug, Clone)]
pub struct FilterSettings {
    pub model: arma::ArmaModel,
    pub order: Order,
    pub form: KalmanForm,
    pub r: f64,
    pub r_source: String,
    pub q_scale: f64,
    pub lowpass_hz: f64,
    pub lowpass_order: usize,
}

/// The outputs of [`run_filters`].
#[derive(Debug, Clone)]
pub struct FilterRun {
    pub kalman: KalmanSection,
    pub lowpass: LowpassSection,
    pub filters: Filters,
    pub filter_allan: FilterAllan,
    pub lowpass_out: Vec<f64>,
    pub kalman_out: Vec<f64>,
}

/// The Kalman and low-pass filters on the modelling series `z` (rate `fs`), their comparison
/// (against `truth` where given) and the Allan deviation of each output: the part of
/// [`analyze`] that the GUI reruns when a slider moves.
pub fn run_filters(
    z: &[f64],
    truth: Option<&[f64]>,
    fs: f64,
    units: crate::core::units::Unit,
    f: &FilterSettings,
) -> Result<FilterRun, String> {
    let ks = KalmanSettings {
        form: f.form,
        r: f.r,
        q_scale: f.q_scale,
        init: KalmanInit::Paper,
    };
    let fa = |y: &[f64]| {
        allan::allan_deviation(y, fs, units, &AllanOptions::default())
            .map(|c| c.points)
            .unwrap_or_default()
    };
    // The Kalman branch and the low-pass branch are independent: the Kalman filter, its
    // statistics and its Allan curve run on a second thread (each result is exactly what it would
    // be alone, so this changes nothing but the time).
    let (kal_branch, lp_branch) = std::thread::scope(|sc| {
        let h = sc.spawn(|| -> Result<_, String> {
            let kal =
                kalman::kalman_filter(z, &f.model, &ks).map_err(|e| format!("Kalman: {e}"))?;
            let mut kstats = stats(&kal.filtered, truth, fs);
            kstats.innovations_ljung_box_p = arma::ljung_box(&kal.innovations, 10, 0).1;
            let allan = fa(&kal.filtered);
            Ok((kal, kstats, allan))
        });
        let lp_branch = (|| -> Result<_, String> {
            let lp = lowpass::lowpass(z, f.lowpass_order, f.lowpass_hz, fs)
                .map_err(|e| format!("low-pass: {e}"))?;
            let ma_len = ((fs / (2.0 * f.lowpass_hz)).round() as usize).max(1);
            let ma =
                lowpass::moving_average(z, ma_len).map_err(|e| format!("moving average: {e}"))?;
            let lp_stats = stats(&lp, truth, fs);
            let ma_stats = stats(&ma, truth, fs);
            let raw_stats = stats(z, truth, fs);
            let (lp_allan, raw_allan) = (fa(&lp), fa(z));
            Ok((lp, lp_stats, ma_stats, raw_stats, lp_allan, raw_allan))
        })();
        let kal_branch = h
            .join()
            .unwrap_or_else(|_| Err("Kalman: the filter thread failed".into()));
        (kal_branch, lp_branch)
    });
    let (kal, kstats, kal_allan) = kal_branch?;
    let (lp, lp_stats, ma_stats, raw_stats, lp_allan, raw_allan) = lp_branch?;
    let filters = Filters {
        raw: raw_stats,
        lowpass: lp_stats,
        kalman: kstats,
        moving_average: ma_stats,
    };
    let filter_allan = FilterAllan {
        raw: raw_allan,
        lowpass: lp_allan,
        kalman: kal_allan,
    };
    Ok(FilterRun {
        kalman: KalmanSection {
            form: f.form,
            model: f.order,
            r: f.r,
            r_source: f.r_source.clone(),
            q_scale: f.q_scale,
            steady_gain: kal.steady_gain.clone(),
            converged_at: kal.converged_at,
        },
        lowpass: LowpassSection {
            cutoff_hz: f.lowpass_hz,
            order: f.lowpass_order,
        },
        filters,
        filter_allan,
        lowpass_out: lp,
        kalman_out: kal.filtered,
    })
}

/// The whole method on a series: the Allan branch (as [`allan_report`]) and the modelling branch
/// (preprocessing, decimation, run test, ACF/PACF, ARMA grid, Kalman and low-pass filters and their
/// comparison). `truth` is the noise-free signal at the original samples, where known.
pub fn analyze(
    series: &Series,
    allan_settings: &AllanSettings,
    ms: &ModelSettings,
    truth: Option<&[f64]>,
) -> Result<AnalyzeReport, AnalyzeError> {
    let path = series.source.display().to_string();
    let stage = |stage: &'static str, msg: String| AnalyzeError::Stage {
        path: path.clone(),
        stage,
        msg,
    };
    let allan_report = allan_report(series, allan_settings)?;
    let mut warnings = Vec::new();
    let pre = if ms.preprocess {
        preprocess::preprocess(&series.samples, series.rate_hz, ms.trend_order)
            .map_err(|e| stage("preprocessing", e.to_string()))?
    } else {
        preprocess::Preprocessed::mean_only(&series.samples)
    };
    if ms.decimate == 0 {
        return Err(stage("decimation", "--decimate must be at least 1".into()));
    }
    let k = ms.decimate;
    let fs = series.rate_hz / k as f64;
    let z = correlation::decimate(&pre.samples, k);
    if !pre.outlier_indices.is_empty() && k > 1 {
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
    let truth_z = truth.map(|t| correlation::decimate(&pre.apply_to(t, series.rate_hz), k));
    let run_test = stationarity::run_test(&z, ms.segments, ms.alpha, ms.threshold)
        .map_err(|e| stage("run test", e.to_string()))?;
    if !run_test.stationary {
        warnings.push(format!(
            "the run test rejects stationarity (r = {} outside ({:?}, {:?})): ARMA models assume it",
            run_test.runs, run_test.lower, run_test.upper
        ));
    }
    let corr =
        correlation::correlogram(&z, ms.lags).map_err(|e| stage("ACF/PACF", e.to_string()))?;
    let grid: ArmaGrid = arma::arma_grid(&z, 0..=ms.arma_max.p, 0..=ms.arma_max.q)
        .map_err(|e| stage("ARMA", e.to_string()))?;
    let (bp, bq) = grid.best_aic;
    let selected = ms.model.unwrap_or(Order { p: bp, q: bq });
    let fit = grid.get(selected.p, selected.q).ok_or_else(|| {
        stage(
            "ARMA",
            format!(
                "model ({}, {}) is outside the grid 0..={}, 0..={}",
                selected.p, selected.q, ms.arma_max.p, ms.arma_max.q
            ),
        )
    })?;
    // R: the white-noise level of the Allan analysis at the modelling rate
    let n_fit = allan_report
        .noise
        .fit
        .as_ref()
        .and_then(|f| f.N.value)
        .filter(|v| *v > 0.0);
    let n_slope = allan_report.noise.slopes.N.value.filter(|v| *v > 0.0);
    let (r, r_source) = match (ms.kalman_r, n_fit, n_slope) {
        (Some(r), _, _) => (r, "--kalman-r".to_string()),
        (None, Some(n), _) => (n * n * fs, "N² · fs/K from the five-term fit".to_string()),
        (None, None, Some(n)) => (n * n * fs, "N² · fs/K from the slope read-off".to_string()),
        (None, None, None) => {
            let v = z.iter().map(|v| v * v).sum::<f64>() / z.len() as f64;
            warnings
                .push("no white-noise level N found: Kalman R set to the series' variance".into());
            (v, "variance of the modelling series".to_string())
        }
    };
    let fset = FilterSettings {
        model: fit.model(),
        order: selected,
        form: ms.kalman_form,
        r,
        r_source,
        q_scale: ms.kalman_q_scale,
        lowpass_hz: ms.lowpass_hz.unwrap_or(fs / 10.0),
        lowpass_order: ms.lowpass_order,
    };
    let run = run_filters(&z, truth_z.as_deref(), fs, series.units, &fset)
        .map_err(|e| stage("filters", e))?;
    let residual_correlogram = correlation::correlogram(&fit.residuals, ms.lags).ok();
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
            rate_hz: fs,
            samples: z.len(),
        },
        stationarity: run_test,
        acf: corr.acf.clone(),
        pacf: corr.pacf.clone(),
        band: corr.band,
        bartlett: corr.bartlett.clone(),
        arma: ArmaSection {
            best_aic: Order { p: bp, q: bq },
            best_bic: Order {
                p: grid.best_bic.0,
                q: grid.best_bic.1,
            },
            selected,
            fits: grid.fits.clone(),
        },
        kalman: run.kalman,
        lowpass: run.lowpass,
        filters: run.filters,
        filter_allan: run.filter_allan,
        warnings,
        traces: Some(Traces {
            modelling: z,
            lowpass: run.lowpass_out,
            kalman: run.kalman_out,
            truth: truth_z,
            residual_correlogram,
            preprocessed: pre,
        }),
    })
}
