//! All of gyrolab's computation: pure, deterministic and headless.
//!
//! This module never depends on a GUI toolkit, a file dialog or anything that opens a window;
//! randomness is seeded, and parallel reductions are combined in a fixed order.
//!
//! The rooms follow the method, each depending only on rooms listed before it:
//! [`units`], [`cancel`], [`files`] and [`segments`] (the kept sample ranges) → [`log`] (reading logs into series) → [`allan`] (the Allan
//! family of estimators) → [`preprocess`] (3σ, trend, zero mean, the motion guard) →
//! [`timeseries`] (run test, ACF/PACF, ARMA, diagnostics) → [`filter`] (Kalman, low-pass, the
//! comparison) → [`noise`] (the five-term fit, theory, planner, guided reading, datasheet check)
//! → [`spectrum`] (Welch PSD) → [`simulate`] (known truth, envelopes, exercises) → [`session`]
//! (one analysis of one source, every default, lots) → [`figure`] (one model per plot) →
//! [`export`] (JSON with its schema, CSV, HTML).

pub mod allan;
pub mod cancel;
pub mod export;
pub mod figure;
pub mod files;
pub mod filter;
pub mod log;
pub mod noise;
pub mod preprocess;
pub mod segments;
pub mod session;
pub mod simulate;
pub mod spectrum;
pub mod timeseries;
pub mod units;
