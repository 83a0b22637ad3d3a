//! The Allan branch's settings and defaults: the estimator and τ grid, what series is analysed,
//! the fit's weights, the `all` grid's cap and the family members asked for. The command line's
//! flags take their defaults from here and the window maps its widgets onto these types.

use crate::core::allan::{AllanOptions, TauGrid};
use crate::core::noise::fit::FitWeights;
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
    /// ([`crate::core::noise::family::term_basis`]), computed even when not in `deviations`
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
) -> Result<Option<crate::core::allan::family::FamilyEstimator>, TermsFromError> {
    use crate::core::allan::family::FamilyEstimator as F;
    if let Ok(e) = name.parse::<crate::core::allan::Estimator>() {
        if e != list.allan {
            return Err(TermsFromError::OtherAllan {
                name: name.to_string(),
                allan: list.allan.short_name(),
            });
        }
        return Ok(None);
    }
    let name = name.to_string();
    match name.parse::<F>().map_err(TermsFromError::Unknown)? {
        f @ (F::Mdev | F::Hdev | F::Ohdev | F::Totdev | F::Htotdev | F::Theo1 | F::Theoh) => {
            Ok(Some(f))
        }
        F::Tdev => Err(TermsFromError::Tdev(name)),
        F::Mtotdev | F::Ttotdev => Err(TermsFromError::Mtotdev(name)),
        f => Err(TermsFromError::AngleError {
            name: f.name(),
            allan: list.allan.short_name(),
        }),
    }
}

/// Why `--terms-from` names no curve with noise terms ([`parse_terms_from`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TermsFromError {
    #[error("{0}")]
    Unknown(String),
    #[error(
        "--terms-from {name}: the report's Allan deviation is {allan} (--estimator); take the terms from it or from mdev, hdev, ohdev, totdev, htotdev, theo1 or theoh"
    )]
    OtherAllan { name: String, allan: &'static str },
    #[error(
        "--terms-from {0}: TDEV is MDEV scaled by τ/√3 and has no noise terms of its own; take them from mdev"
    )]
    Tdev(String),
    #[error(
        "--terms-from {0}: MTOTDEV is reported raw (its bias depends on the noise type), so its noise terms are not fitted; take them from mdev, totdev or theoh"
    )]
    Mtotdev(String),
    #[error(
        "--terms-from {name}: an angle-error statistic with no noise-term relations; take the terms from {allan}, mdev, hdev, ohdev, totdev or theoh"
    )]
    AngleError {
        name: &'static str,
        allan: &'static str,
    },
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
