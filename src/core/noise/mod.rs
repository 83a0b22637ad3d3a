//! The noise terms: what an Allan curve says about a sensor.
//!
//! - [`fit`]: the five-term fit (Q N B K R) of an Allan curve or any family member's points
//!   (`TermSet`, `TermEstimate`) and the slope read-off (`SlopeReadoff`);
//! - [`family`]: the terms from the Allan family's other members (their basis rows and read-off);
//! - [`settings`] and [`report`]: the Allan branch of one series with its defaults → `AllanReport`;
//!   [`channels`]: every channel of a log → `MultiReport`, and what counts as a multi-axis log;
//! - [`theory`]: the closed-form Allan variance of each term, Gauss–Markov and a sine;
//! - [`planner`]: how precisely a record pins each term down, and the length a target needs;
//! - [`explain`]: the guided reading of a report; [`spec`]: the datasheet check;
//!   [`kalibr`]: the terms in Kalibr's `imu.yaml` convention.
//!
//! Depends on `allan`, `log`, `preprocess` and `units`; nothing here simulates, models or draws.

pub mod channels;
pub mod dynamic;
pub mod explain;
pub mod family;
pub mod fit;
pub mod kalibr;
pub mod planner;
pub mod report;
pub mod settings;
pub mod spec;
pub mod theory;

pub use channels::{ChannelReport, MultiInput, MultiReport, axes_report, channels_report};
pub use report::{
    AllanReport, AllanSection, InputInfo, NoiseSection, ReportError, allan_report,
    allan_report_owned,
};
pub use settings::{AllanInput, AllanSettings};
