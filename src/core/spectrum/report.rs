//! The spectrum report: what `gyrolab psd --json` prints.

use crate::core::log::Series;
use crate::core::noise::report::InputInfo;
use crate::core::spectrum::{Psd, SpectrumError, WelchOptions, welch_series};
use serde::{Deserialize, Serialize};

/// `gyrolab psd --json`: the input and its Welch PSD.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
pub struct PsdReport {
    pub input: InputInfo,
    pub psd: Psd,
}

/// Welch's PSD of the series as read (raw, at its full rate: where an internal filter,
/// vibration lines and aliasing show).
pub fn psd_report(series: &Series, opts: &WelchOptions) -> Result<PsdReport, SpectrumError> {
    Ok(PsdReport {
        input: InputInfo::of(series),
        psd: welch_series(series, opts)?,
    })
}
