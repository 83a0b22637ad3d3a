//! The time-series model of the paper's section 4: is the series stationary ([`stationarity`],
//! the run test of section 3.2), how it is correlated ([`correlation`]: ACF and PACF), which ARMA
//! model describes it ([`arma`]: exact maximum likelihood, the AIC/BIC table) and whether that
//! model's residuals are white ([`diagnostics`]).
//!
//! Depends on `allan` (the mean), `cancel` and `units` only.

pub mod arma;
pub mod correlation;
pub mod diagnostics;
pub mod stationarity;
