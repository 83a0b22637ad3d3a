//! The rules a front end used to decide for itself: how the ARMA table ranks its models and how
//! much support each has, when residuals count as white, which τ grid a log gets, and how a
//! noise term and its interval read in each unit system. The CLI prints them and the window
//! draws them; neither has a threshold of its own.

use crate::core::noise::fit::TermEstimate;
use crate::core::session::analyze::ArmaSection;
use crate::core::timeseries::arma::{ArmaFit, Order};
use crate::core::units::{Sensor, Unit};
use serde::{Deserialize, Serialize};

/// ΔIC below this: the data give no reason to prefer the best model over this one (Burnham &
/// Anderson, *Model Selection and Multimodel Inference*, 2nd ed., §2.6: "substantial support").
pub const DELTA_AS_GOOD: f64 = 2.0;
/// ΔIC above this: essentially no support against the best (Burnham & Anderson, §2.6).
pub const DELTA_NO_SUPPORT: f64 = 10.0;

/// What the ΔIC thresholds mean, for a hover text or a table's footnote.
pub const DELTA_HELP: &str = "Δ under 2: the data give no reason to prefer the best model over this one. Over 10: essentially no support for this one against the best (Burnham & Anderson).";

/// The criterion the ARMA table is ranked by.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum Criterion {
    /// the paper's (section 4.1)
    #[default]
    Aic,
    Bic,
}

impl Criterion {
    pub fn name(self) -> &'static str {
        match self {
            Criterion::Aic => "AIC",
            Criterion::Bic => "BIC",
        }
    }

    pub fn of(self, f: &ArmaFit) -> f64 {
        match self {
            Criterion::Aic => f.aic,
            Criterion::Bic => f.bic,
        }
    }
}

/// How much support a model has against the best, by its ΔIC.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Support {
    /// Δ < 2
    AsGood,
    /// 2 ≤ Δ ≤ 10
    Less,
    /// Δ > 10
    None,
}

impl Support {
    pub fn of(delta: f64) -> Support {
        if delta < DELTA_AS_GOOD {
            Support::AsGood
        } else if delta > DELTA_NO_SUPPORT {
            Support::None
        } else {
            Support::Less
        }
    }

    pub fn text(self) -> &'static str {
        match self {
            Support::AsGood => "as good as the best",
            Support::Less => "less support than the best",
            Support::None => "no support against the best",
        }
    }
}

/// One cell of the ARMA table.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmaCell {
    pub order: Order,
    /// the criterion's value
    pub value: f64,
    /// the criterion's value less the best's (NaN where the fit has none)
    pub delta: f64,
    pub support: Support,
    pub best_aic: bool,
    pub best_bic: bool,
}

/// The ARMA table ranked by a criterion: every fitted order with its Δ and support.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmaTable {
    pub criterion: Criterion,
    /// the best finite value of the criterion
    pub best: f64,
    pub p_max: usize,
    pub q_max: usize,
    pub cells: Vec<ArmaCell>,
}

impl ArmaTable {
    pub fn cell(&self, o: Order) -> Option<&ArmaCell> {
        self.cells.iter().find(|c| c.order == o)
    }

    /// The order with the smallest criterion (the first in table order on a tie).
    pub fn best_order(&self) -> Option<Order> {
        self.cells
            .iter()
            .filter(|c| c.value.is_finite())
            .min_by(|a, b| a.value.total_cmp(&b.value))
            .map(|c| c.order)
    }
}

/// The ARMA section ranked by `criterion`.
pub fn arma_table(a: &ArmaSection, criterion: Criterion) -> ArmaTable {
    let best = a
        .fits
        .iter()
        .map(|f| criterion.of(f))
        .filter(|v| v.is_finite())
        .fold(f64::INFINITY, f64::min);
    let (p_max, q_max) = a
        .fits
        .iter()
        .fold((0, 0), |m, f| (m.0.max(f.p), m.1.max(f.q)));
    let cells = a
        .fits
        .iter()
        .map(|f| {
            let value = criterion.of(f);
            let delta = value - best;
            ArmaCell {
                order: f.order(),
                value,
                delta,
                support: if delta.is_finite() {
                    Support::of(delta)
                } else {
                    Support::None
                },
                best_aic: a.best_aic == f.order(),
                best_bic: a.best_bic == f.order(),
            }
        })
        .collect();
    ArmaTable {
        criterion,
        best,
        p_max,
        q_max,
        cells,
    }
}

/// The significance of the residual whiteness verdict (Ljung–Box).
pub const WHITENESS_ALPHA: f64 = 0.05;

/// Whether residuals with Ljung–Box p-value `p` are white at [`WHITENESS_ALPHA`], in words.
pub fn whiteness_text(p: f64) -> &'static str {
    if p < WHITENESS_ALPHA {
        "not white"
    } else {
        "white at 5 %"
    }
}

/// Which unit system a table shows noise terms in.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, schemars::JsonSchema,
)]
pub enum UnitSystem {
    /// the log's own units (IEEE 952's coefficients)
    #[default]
    Native,
    /// the paper's (gyro) or the customary accelerometer units
    Paper,
    /// Kalibr's SI
    Kalibr,
}

/// A noise term with its interval in one unit system.
#[derive(Debug, Clone, PartialEq)]
pub struct Shown {
    pub value: Option<f64>,
    pub lo: Option<f64>,
    pub hi: Option<f64>,
    pub unit: String,
}

/// `e` (native units of `u`) and its interval in unit system `sys`.
pub fn shown(e: &TermEstimate, sys: UnitSystem, u: Unit) -> Shown {
    let with = |f: &dyn Fn(f64) -> Option<f64>, unit: String| Shown {
        value: e.value.and_then(f),
        lo: e.lo.and_then(f),
        hi: e.hi.and_then(f),
        unit,
    };
    match sys {
        UnitSystem::Native => with(&|x| Some(x), e.unit.clone()),
        UnitSystem::Paper => match u.sensor() {
            Sensor::Gyro => with(
                &|x| Some(e.term.to_paper(x, u)),
                e.paper.as_ref().map(|c| c.unit.clone()).unwrap_or_default(),
            ),
            Sensor::Accel => match e.term.customary(1.0, u).first() {
                Some(&(k, unit)) => with(&|x| Some(x * k), unit.into()),
                None => with(&|_| None, String::new()),
            },
        },
        UnitSystem::Kalibr => match e.term.kalibr_for(u.sensor()) {
            Some((_, unit)) => with(&|x| e.term.to_kalibr(x, u), unit.into()),
            None => with(&|_| None, "— (not in Kalibr's model)".into()),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn support_follows_burnham_and_andersons_thresholds() {
        assert_eq!(Support::of(0.0), Support::AsGood);
        assert_eq!(Support::of(1.99), Support::AsGood);
        assert_eq!(Support::of(2.0), Support::Less);
        assert_eq!(Support::of(10.0), Support::Less);
        assert_eq!(Support::of(10.01), Support::None);
    }

    #[test]
    fn whiteness_is_judged_at_five_percent() {
        assert_eq!(whiteness_text(0.049), "not white");
        assert_eq!(whiteness_text(0.05), "white at 5 %");
    }
}
