//! The filters of the paper's sections 4.2 and 5: the [`kalman`] filter on the ARMA model's state
//! space, the Butterworth [`lowpass`] it is compared with, and [`compare`]: both run on one series,
//! their statistics, delays and Allan curves, and the comparison against a simulator's truth.
//!
//! Depends on `timeseries` (the ARMA model), `allan`, `cancel` and `units`.

pub mod compare;
pub mod kalman;
pub mod lowpass;

pub use compare::{
    Cutoff, FilterKnobs, FilterRun, FilterSettings, FilterStats, Truth, run_filters,
};
