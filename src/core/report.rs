//! The pipeline as one serialisable report: what `gyrolab allan --json` prints and what the GUI
//! draws. Every float in it is finite; a value that cannot be computed is `null` with a warning.

use crate::core::allan::{self, AllanCurve, AllanOptions, AllanPoint, Estimator};
use crate::core::log::Series;
use crate::core::noise_terms::{self, SlopeReadoff, TermEstimate, TermFit};
use crate::core::preprocess;
use crate::core::units::{RateUnit, Term};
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
    units: RateUnit,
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
