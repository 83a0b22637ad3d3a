//! The modelling branch's settings and defaults (preprocessing, decimation, the run test, the
//! ARMA grid, the Kalman filter, the low-pass filter) and `Settings`, the whole method's. The
//! command line's flags take their defaults from here (`default_value_t = …`), and the window maps
//! its widgets onto these types: neither decides a default of its own. The Allan branch's are in
//! [`crate::core::noise::settings`], the low-pass cut-off's in [`crate::core::filter::compare`].

pub use crate::core::filter::compare::{Cutoff, DEFAULT_LOWPASS_FRACTION, MAX_LOWPASS_FRACTION};
use crate::core::filter::kalman::KalmanForm;
pub use crate::core::noise::settings::{
    ALL_GRID_CAP, AllGridCap, AllanInput, AllanSettings, DEFAULT_TREND_ORDER, parse_terms_from,
};
use crate::core::timeseries::arma::Order;
use crate::core::timeseries::stationarity::Threshold;
use serde::{Deserialize, Serialize};
/// The modelling rate `--decimate auto` aims at (Hz): the paper models its gyro at 10 Hz, where
/// white noise no longer hides the correlation an ARMA model describes, and the grid fits in
/// seconds.
pub const AUTO_MODELLING_RATE_HZ: f64 = 10.0;

/// The decimation before modelling: block means of k samples.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum Decimate {
    /// block means down to about [`AUTO_MODELLING_RATE_HZ`] (k = round(fs/10), at least 1)
    #[default]
    Auto,
    /// block means of k samples (1: none)
    By(usize),
}

impl Decimate {
    /// The block length for a log at `rate_hz`.
    pub fn factor(self, rate_hz: f64) -> usize {
        match self {
            Decimate::Auto => {
                let k = (rate_hz / AUTO_MODELLING_RATE_HZ).round();
                if k.is_finite() && k >= 1.0 {
                    k as usize
                } else {
                    1
                }
            }
            Decimate::By(k) => k,
        }
    }
}

impl std::fmt::Display for Decimate {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Decimate::Auto => f.write_str("auto"),
            Decimate::By(k) => write!(f, "{k}"),
        }
    }
}

impl std::str::FromStr for Decimate {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim() {
            "auto" => Ok(Decimate::Auto),
            v => match v.parse::<usize>() {
                Ok(k) if k >= 1 => Ok(Decimate::By(k)),
                _ => Err(format!(
                    "'{s}': expected auto or a block length of at least 1"
                )),
            },
        }
    }
}

/// Settings of the modelling branch (sections 3.1–5 of the paper).
#[derive(Debug, Clone)]
pub struct ModelSettings {
    /// run the section 3.1 preprocessing (else only the mean is removed)
    pub preprocess: bool,
    pub trend_order: usize,
    pub decimate: Decimate,
    /// the AIC table covers p = 0..=arma_max.p, q = 0..=arma_max.q
    pub arma_max: Order,
    pub segments: usize,
    pub alpha: f64,
    pub threshold: Threshold,
    pub lags: usize,
    /// Ljung–Box p-values by lag 1…ljung_box_lags in the residual diagnostics
    pub ljung_box_lags: usize,
    /// Kalman R (units² per modelling sample); None: N² · fs/K from the Allan analysis
    pub kalman_r: Option<f64>,
    pub kalman_q_scale: f64,
    pub kalman_form: KalmanForm,
    /// the model for the filter; None: best by AIC
    pub model: Option<Order>,
    pub lowpass: Cutoff,
    pub lowpass_order: usize,
}

/// The run test's segments (the paper's 20).
pub const DEFAULT_SEGMENTS: usize = 20;
/// The run test's significance.
pub const DEFAULT_ALPHA: f64 = 0.05;
/// Lags of the ACF/PACF.
pub const DEFAULT_LAGS: usize = 40;
/// Lags of the residual diagnostics' Ljung–Box table (the AIC table's own column uses 10).
pub const DEFAULT_LJUNG_BOX_LAGS: usize = 20;
/// The factor on the ARMA model's σ² in the Kalman filter's Q.
pub const DEFAULT_KALMAN_Q_SCALE: f64 = 1.0;
/// The largest orders of the AIC table.
pub const DEFAULT_ARMA_MAX: Order = Order { p: 3, q: 2 };

impl Default for ModelSettings {
    fn default() -> Self {
        ModelSettings {
            preprocess: true,
            trend_order: DEFAULT_TREND_ORDER,
            decimate: Decimate::Auto,
            arma_max: DEFAULT_ARMA_MAX,
            segments: DEFAULT_SEGMENTS,
            alpha: DEFAULT_ALPHA,
            threshold: Threshold::Midrange,
            lags: DEFAULT_LAGS,
            ljung_box_lags: DEFAULT_LJUNG_BOX_LAGS,
            kalman_r: None,
            kalman_q_scale: DEFAULT_KALMAN_Q_SCALE,
            kalman_form: KalmanForm::Harvey,
            model: None,
            lowpass: Cutoff::default(),
            lowpass_order: 2,
        }
    }
}

/// The Allan and modelling settings together: what one run of `analyze` uses.
#[derive(Debug, Clone, Default)]
pub struct Settings {
    pub allan: AllanSettings,
    pub model: ModelSettings,
}
