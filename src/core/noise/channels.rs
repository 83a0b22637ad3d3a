//! Several channels at once: `gyrolab allan --channels`, the GUI's all-axes view and Kalibr's
//! file. Also the rule for what counts as a multi-axis log.

use super::report::{AllanReport, AllanSection, NoiseSection, ReportError, allan_report_owned};
use super::settings::AllanSettings;
use crate::core::log::{self, ChannelSel, LoadError, LoadOptions, Series, imu::ImuSource};
use crate::core::units::Sensor;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The file several channels came from.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
pub struct MultiInput {
    pub path: String,
    /// the IMU source of a ROS or PX4 log
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub topic: Option<String>,
    /// the IMU source (format, type, count, clock)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub imu_source: Option<String>,
    pub warnings: Vec<String>,
}

/// One channel's Allan branch, as in the single-series report.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ChannelReport {
    pub name: String,
    pub samples: usize,
    pub rate_hz: f64,
    pub units: crate::core::units::Unit,
    pub sensor: Sensor,
    pub allan: AllanSection,
    pub noise: NoiseSection,
    /// problems of this channel's column that are not shared by the others
    pub warnings: Vec<String>,
}

/// What `gyrolab allan --channels … --json` prints.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
pub struct MultiReport {
    pub input: MultiInput,
    pub channels: Vec<ChannelReport>,
}

impl MultiReport {
    /// A one-channel report of a single series' Allan report (the window's single log), for
    /// [`crate::core::noise::spec::check`]; nothing is computed again.
    pub fn of_one(r: &super::AllanReport, sensor: Sensor) -> Self {
        MultiReport {
            input: MultiInput {
                path: r.input.path.clone(),
                topic: None,
                imu_source: r.input.imu_source.clone(),
                warnings: vec![],
            },
            channels: vec![ChannelReport {
                name: r.input.column.clone(),
                samples: r.input.samples,
                rate_hz: r.input.rate_hz,
                units: r.input.units,
                sensor,
                allan: r.allan.clone(),
                noise: r.noise.clone(),
                warnings: r.input.warnings.clone(),
            }],
        }
    }

    /// Whether the log moved ([`crate::core::preprocess::motion`]): the first axis whose statistic says so,
    /// as "AXIS: warning" (one moving axis means the whole IMU moved).
    pub fn motion(&self) -> Option<String> {
        self.channels.iter().find_map(|c| {
            c.allan.motion.as_ref().map(|m| {
                format!(
                    "{}: {}",
                    c.name,
                    crate::core::preprocess::motion::motion_text(m)
                )
            })
        })
    }
}

/// The Allan branch of each channel, independent channels in parallel (rayon; each channel's
/// result is exactly what it is alone, so the report does not depend on the thread count).
pub fn channels_report(
    series: Vec<Series>,
    settings: &AllanSettings,
) -> Result<MultiReport, ReportError> {
    use rayon::prelude::*;
    let path = series
        .first()
        .map(|s| s.source.display().to_string())
        .unwrap_or_default();
    let topic = series.first().and_then(|s| s.topic.clone());
    let imu_source = series.first().and_then(|s| s.source_info.clone());
    // warnings every channel has belong to the input
    let shared: Vec<String> = series
        .first()
        .map(|s| {
            s.warnings
                .iter()
                .filter(|w| series.iter().all(|o| o.warnings.contains(w)))
                .cloned()
                .collect()
        })
        .unwrap_or_default();
    let meta: Vec<(String, Sensor, Vec<String>)> = series
        .iter()
        .map(|s| {
            (
                s.column.clone(),
                s.units.sensor(),
                s.warnings
                    .iter()
                    .filter(|w| !shared.contains(w))
                    .cloned()
                    .collect(),
            )
        })
        .collect();
    let reports: Vec<AllanReport> = series
        .into_par_iter()
        .map(|s| allan_report_owned(s, settings))
        .collect::<Result<_, _>>()?;
    let channels = reports
        .into_iter()
        .zip(meta)
        .map(|(r, (name, sensor, warnings))| ChannelReport {
            name,
            samples: r.input.samples,
            rate_hz: r.input.rate_hz,
            units: r.input.units,
            sensor,
            allan: r.allan,
            noise: r.noise,
            warnings,
        })
        .collect();
    Ok(MultiReport {
        input: MultiInput {
            path,
            topic,
            imu_source,
            warnings: shared,
        },
        channels,
    })
}

/// Errors of the all-axes analysis.
#[derive(Debug, thiserror::Error)]
pub enum AxesError {
    #[error(transparent)]
    Load(#[from] LoadError),
    #[error(transparent)]
    Report(#[from] ReportError),
    #[error("{0}")]
    Selection(String),
}

/// Every axis of a log, where it is a multi-axis log: a ROS or PX4 IMU source (read once, for
/// its source list and its channels), or a text/.npy log with at least two columns whose names
/// say gyro or accelerometer (or the channels named by `channels`). `Ok(None)` for a log with
/// one channel. The column choice of `opts` is ignored.
pub fn axes_report(
    path: &Path,
    opts: &LoadOptions,
    channels: Option<&str>,
    settings: &AllanSettings,
) -> Result<(Vec<ImuSource>, Option<MultiReport>), AxesError> {
    let mut opts = opts.clone();
    opts.column = None;
    let named = channels.map(str::trim).filter(|c| !c.is_empty());
    let sel = match named {
        Some(c) => c.parse::<ChannelSel>().map_err(AxesError::Selection)?,
        None => ChannelSel::All,
    };
    let mut sources = Vec::new();
    let series = match log::read_imu_streams(path, opts.cancel.as_ref())? {
        Some(streams) => {
            sources = streams.iter().map(|s| s.source.clone()).collect();
            log::channels_of_streams(path, streams, &opts, &sel)?
        }
        None => {
            let sensor_columns = log::list_sources(path)?
                .first()
                .map(|s| {
                    s.channels
                        .iter()
                        .filter(|c| log::classify_column(c).is_some())
                        .count()
                })
                .unwrap_or(0);
            if named.is_none() && sensor_columns < 2 {
                return Ok((sources, None));
            }
            log::load_channels(path, &opts, &sel)?
        }
    };
    if series.len() < 2 {
        return Ok((sources, None));
    }
    Ok((sources, Some(channels_report(series, settings)?)))
}
