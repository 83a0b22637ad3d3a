//! What the exports write: the JSON report (the same object `gyrolab analyze --json` prints, plus
//! the settings in use) and the coefficients as CSV. Files are written by
//! [`crate::core::files::atomic_write`].

use crate::core::filter::compare::{FilterKnobs, FilterRun};
use crate::core::noise::fit::TermEstimate;
use crate::core::noise::report::AllanReport;
use crate::core::session::analyze::AnalyzeReport;
use crate::core::session::settings::Settings;
use serde::Serialize;

/// The settings an export was made with (the `settings` key of the exported JSON).
#[derive(Debug, Clone, Serialize, schemars::JsonSchema)]
pub struct SettingsRecord {
    pub estimator: crate::core::allan::Estimator,
    pub taus: String,
    pub decimate: String,
    pub arma_max: crate::core::timeseries::arma::Order,
    pub selected: Option<crate::core::timeseries::arma::Order>,
    pub kalman_r: Option<f64>,
    pub kalman_q_scale: f64,
    pub lowpass_hz: Option<f64>,
}

/// The JSON export of an analysis (or, while the modelling branch runs or where it failed, of
/// the Allan branch alone), with the filter sections of `filters` (the sliders' current run)
/// where given, and a `settings` key.
pub fn report_json(
    allan: &AllanReport,
    analysis: Option<&AnalyzeReport>,
    settings: &Settings,
    knobs: Option<&FilterKnobs>,
    filters: Option<&FilterRun>,
) -> Result<String, serde_json::Error> {
    let mut v = match analysis {
        Some(a) => serde_json::to_value(a)?,
        None => serde_json::to_value(allan)?,
    };
    if analysis.is_some()
        && let Some(f) = filters
    {
        v["kalman"] = serde_json::to_value(&f.kalman)?;
        v["lowpass"] = serde_json::to_value(&f.lowpass)?;
        v["filters"] = serde_json::to_value(&f.filters)?;
        v["filter_allan"] = serde_json::to_value(&f.filter_allan)?;
    }
    let kalman = match (filters, analysis) {
        (Some(f), Some(_)) => Some(&f.kalman),
        (_, a) => a.map(|a| &a.kalman),
    };
    let record = SettingsRecord {
        estimator: settings.allan.allan.estimator,
        taus: settings.allan.allan.grid.to_string(),
        decimate: settings.model.decimate.to_string(),
        arma_max: settings.model.arma_max,
        selected: knobs.map(|k| k.order),
        kalman_r: kalman.map(|k| k.r),
        kalman_q_scale: kalman
            .map(|k| k.q_scale)
            .unwrap_or(settings.model.kalman_q_scale),
        lowpass_hz: match (filters, analysis) {
            (Some(f), Some(_)) => Some(f.lowpass.cutoff_hz),
            (_, a) => a.map(|a| a.lowpass.cutoff_hz),
        },
    };
    v["settings"] = serde_json::to_value(record)?;
    v["schema_version"] = crate::core::export::SCHEMA_VERSION.into();
    Ok(v.to_string())
}

/// The coefficients as CSV (native units, with the paper's and Kalibr's).
pub fn coefficients_csv(a: &AllanReport) -> String {
    let mut s = String::from(
        "method,term,value,lo,hi,unit,paper_value,paper_unit,kalibr_value,kalibr_unit\n",
    );
    let mut row = |method: &str, e: &TermEstimate| {
        let o = |v: Option<f64>| v.map(|x| x.to_string()).unwrap_or_default();
        let (kv, ku) = e
            .kalibr
            .as_ref()
            .map(|k| (o(k.value), k.unit.clone()))
            .unwrap_or_default();
        s.push_str(&format!(
            "{method},{},{},{},{},{},{},{},{kv},{ku}\n",
            e.term.name(),
            o(e.value),
            o(e.lo),
            o(e.hi),
            e.unit,
            o(e.alt().and_then(|c| c.value)),
            e.alt().map(|c| c.unit.as_str()).unwrap_or("")
        ));
    };
    for e in a.noise.fit.iter().flatten() {
        row("fit", e);
    }
    for e in &a.noise.slopes.terms {
        row("slope", e);
    }
    s
}
