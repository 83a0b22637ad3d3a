//! Every default and policy of the pipeline, in one place. The command line's flags take their
//! defaults from here (`default_value_t = …`), and the GUI maps its widgets onto these types:
//! neither decides a default of its own, so the window and `gyrolab analyze` model the same
//! series and an export from one equals the output of the other.

use crate::core::allan::{AllanOptions, TauGrid};
use crate::core::arma::Order;
use crate::core::kalman::KalmanForm;
use crate::core::noise_terms::FitWeights;
use crate::core::stationarity::Threshold;
use serde::{Deserialize, Serialize};

/// Which series the Allan branch analysed.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, schemars::JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum AllanInput {
    #[default]
    Raw,
    OutliersRemoved,
    Preprocessed,
}

impl AllanInput {
    pub fn name(self) -> &'static str {
        match self {
            AllanInput::Raw => "raw",
            AllanInput::OutliersRemoved => "outliers-removed",
            AllanInput::Preprocessed => "preprocessed",
        }
    }
}

/// The cap on the `all` τ grid: above `above` samples it becomes `log:to`. Every m of a long
/// log costs O(n) each (10⁶ samples: 2.5·10⁵ τ values, 10¹¹ operations); `log:50` already
/// resolves every slope change.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct AllGridCap {
    pub above: usize,
    pub to: u32,
}

/// The default cap: `all` above 20 000 samples is `log:50`.
pub const ALL_GRID_CAP: AllGridCap = AllGridCap {
    above: 20_000,
    to: 50,
};

/// Settings of the Allan branch.
#[derive(Debug, Clone, PartialEq)]
pub struct AllanSettings {
    pub allan: AllanOptions,
    pub input: AllanInput,
    pub fit_weights: FitWeights,
    pub trend_order: usize,
    /// None: `all` means every m whatever the length
    pub all_grid_cap: Option<AllGridCap>,
    /// the other members of the Allan family computed beside the Allan curve, on its τ grid
    pub deviations: Vec<crate::core::allan::family::FamilyEstimator>,
    /// the curve the report's noise terms come from: None, the Allan curve (the five-term fit
    /// and IEEE 952's read-off); or MDEV, HDEV or OHDEV with its own relations
    /// ([`crate::core::allan::family::term_basis`]), computed even when not in `deviations`
    pub terms_from: Option<crate::core::allan::family::FamilyEstimator>,
    /// whether the Allan curve itself is computed: false when `--estimator` names only other
    /// members (`allan --estimator ohdev`), which then cost no OADEV; the report's
    /// `allan.points` is empty and says why
    pub allan_curve: bool,
}

/// Parses `--terms-from NAME` against the estimators asked for: an Allan name must be the
/// report's own Allan deviation (None); MDEV, HDEV, OHDEV and the bias-corrected TOTDEV,
/// HTOTDEV, Thêo1 and ThêoH have noise terms; TDEV, MTOTDEV, TTOTDEV, MTIE and TIE rms have none.
pub fn parse_terms_from(
    name: &str,
    list: &crate::core::allan::family::EstimatorList,
) -> Result<Option<crate::core::allan::family::FamilyEstimator>, String> {
    use crate::core::allan::family::FamilyEstimator as F;
    if let Ok(e) = name.parse::<crate::core::allan::Estimator>() {
        if e != list.allan {
            return Err(format!(
                "--terms-from {name}: the report's Allan deviation is {} (--estimator); take the terms from it or from mdev, hdev, ohdev, totdev, htotdev, theo1 or theoh",
                list.allan.short_name()
            ));
        }
        return Ok(None);
    }
    match name.parse::<F>()? {
        f @ (F::Mdev | F::Hdev | F::Ohdev | F::Totdev | F::Htotdev | F::Theo1 | F::Theoh) => {
            Ok(Some(f))
        }
        F::Tdev => Err(format!(
            "--terms-from {name}: TDEV is MDEV scaled by τ/√3 and has no noise terms of its own; take them from mdev"
        )),
        F::Mtotdev | F::Ttotdev => Err(format!(
            "--terms-from {name}: MTOTDEV is reported raw (its bias depends on the noise type), so its noise terms are not fitted; take them from mdev, totdev or theoh"
        )),
        f => Err(format!(
            "--terms-from {}: an angle-error statistic with no noise-term relations; take the terms from {}, mdev, hdev, ohdev, totdev or theoh",
            f.name(),
            list.allan.short_name()
        )),
    }
}

impl Default for AllanSettings {
    fn default() -> Self {
        AllanSettings {
            allan: AllanOptions::default(),
            input: AllanInput::Raw,
            fit_weights: FitWeights::Edf,
            trend_order: DEFAULT_TREND_ORDER,
            all_grid_cap: Some(ALL_GRID_CAP),
            deviations: vec![],
            terms_from: None,
            allan_curve: true,
        }
    }
}

impl AllanSettings {
    /// Takes what `--estimator` and `--terms-from` ask for: the Allan deviation and the others;
    /// a list naming no Allan deviation skips the Allan curve and, unless `terms_from` says
    /// otherwise, takes the noise terms from its first member that has them.
    pub fn set_estimators(
        &mut self,
        list: &crate::core::allan::family::EstimatorList,
        terms_from: Option<crate::core::allan::family::FamilyEstimator>,
    ) {
        self.allan.estimator = list.allan;
        self.deviations = list.others.clone();
        self.terms_from = terms_from.or(list.default_terms_from());
        self.allan_curve = list.allan_asked;
    }

    /// The τ grid used on `n` samples, with a warning where the cap changed it.
    pub fn grid_for(&self, n: usize) -> (TauGrid, Option<String>) {
        match (self.allan.grid, self.all_grid_cap) {
            (TauGrid::All, Some(cap)) if n > cap.above => (
                TauGrid::Log(cap.to),
                Some(format!(
                    "τ grid 'all' is log:{} above {} samples (this log has {n}); the setting all_grid_cap = 0 keeps every m",
                    cap.to, cap.above
                )),
            ),
            (g, _) => (g, None),
        }
    }
}

/// The order of the polynomial trend removed by preprocessing (the paper's section 3.1: linear).
pub const DEFAULT_TREND_ORDER: usize = 1;
/// The modelling rate `--decimate auto` aims at (Hz): the paper models its gyro at 10 Hz, where
/// white noise no longer hides the correlation an ARMA model describes, and the grid fits in
/// seconds.
pub const AUTO_MODELLING_RATE_HZ: f64 = 10.0;
/// The low-pass cut-off as a fraction of the modelling rate.
pub const DEFAULT_LOWPASS_FRACTION: f64 = 0.1;
/// The largest cut-off, as a fraction of the modelling rate (below Nyquist's 0.5).
pub const MAX_LOWPASS_FRACTION: f64 = 0.49;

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

/// The low-pass cut-off.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum Cutoff {
    /// a fraction of the modelling rate
    Fraction(f64),
    /// Hz
    Hz(f64),
}

impl Default for Cutoff {
    fn default() -> Self {
        Cutoff::Fraction(DEFAULT_LOWPASS_FRACTION)
    }
}

impl Cutoff {
    /// The cut-off in Hz at modelling rate `fs` (a fraction is kept below Nyquist).
    pub fn hz(self, fs: f64) -> f64 {
        match self {
            Cutoff::Fraction(f) => f.min(MAX_LOWPASS_FRACTION) * fs,
            Cutoff::Hz(h) => h,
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
