//! All of gyrolab's computation: pure, deterministic and headless.
//!
//! This module never depends on a GUI toolkit, a file dialog or anything that opens a window;
//! randomness is seeded, and parallel reductions are combined in a fixed order.
//! The pipeline: [`log`] → [`preprocess`] → [`allan`] → [`noise_terms`] → [`pipeline`] (every default and report);
//! [`session`] is one analysis of one source, which the CLI and the window both call;
//! [`simulate`] makes series with known truth; [`units`] holds every unit conversion.

pub mod allan;
pub mod arma;
pub mod batch;
pub mod cancel;
pub mod correlation;
pub mod diagnostics;
pub mod envelope;
pub mod exercise;
pub mod explain;
pub mod export;
pub mod figure;
pub mod kalibr;
pub mod kalman;
pub mod log;
pub mod lowpass;
pub mod motion;
pub mod noise_terms;
pub mod pipeline;
pub mod planner;
pub mod preprocess;
pub mod session;
pub mod simulate;
pub mod spec;
pub mod spectrum;
pub mod stationarity;
pub mod theory;
pub mod trace;
pub mod units;
