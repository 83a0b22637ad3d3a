//! Reading gyro and accelerometer logs into [`Series`]: samples, sample rate, units, source and
//! warnings; one series per channel with [`load_channels`].
//!
//! Formats: delimited text (`.csv`, `.txt`, `.dat`, and the same gzip-compressed, `.gz`),
//! NumPy `.npy`, and the robot and drone logs ROS 1 bags (`.bag`), MCAP (`.mcap`, ROS 2) and
//! PX4 ULog (`.ulg`), whose IMU sources [`list_sources`] lists. The file holds one of three [`Quantity`]s, all turned into angular rate:
//! rate itself, integrated angle (differenced: N angle samples give N − 1 rates, like phase data
//! in frequency metrology), or angle increments per sample (divided by the sample interval).
//!
//! Policy for bad cells (documented in the README): a row whose chosen cell is empty, NaN, ±Inf or
//! not a number is dropped and reported as a warning with a count and the first few line numbers;
//! when more than 10 % of the rows are bad, or none is good, loading fails with an error instead.

pub mod csv;
pub mod imu;
pub mod mcap;
pub mod npy;
pub mod rosbag;
pub mod ulog;

use crate::core::segments::{Exclusions, Segments};
use crate::core::units::{Sensor, Unit};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// What the numbers in the file measure.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum Quantity {
    /// angular rate, in the declared rate unit
    #[default]
    Rate,
    /// integrated angle, in the angle of the declared rate unit times its time unit (deg for deg/s)
    Angle,
    /// angle increment per sample (delta-angle output), same unit as `Angle`
    Increment,
}

impl std::str::FromStr for Quantity {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_lowercase().as_str() {
            "rate" => Ok(Quantity::Rate),
            "angle" | "phase" => Ok(Quantity::Angle),
            "increment" | "delta" | "delta-angle" => Ok(Quantity::Increment),
            o => Err(format!(
                "unknown quantity '{o}': expected rate, angle or increment"
            )),
        }
    }
}

/// How to pick a column: by header name or by 0-based index.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ColumnSel {
    Name(String),
    Index(usize),
}

impl ColumnSel {
    /// A string that is all digits is an index, anything else a name.
    pub fn parse(s: &str) -> ColumnSel {
        match s.trim().parse::<usize>() {
            Ok(i) => ColumnSel::Index(i),
            Err(_) => ColumnSel::Name(s.trim().to_string()),
        }
    }
}

impl std::fmt::Display for ColumnSel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ColumnSel::Name(n) => write!(f, "'{n}'"),
            ColumnSel::Index(i) => write!(f, "{i}"),
        }
    }
}

/// Options for [`load`].
#[derive(Debug, Clone, Default)]
pub struct LoadOptions {
    pub column: Option<ColumnSel>,
    pub time_column: Option<ColumnSel>,
    /// Sample rate in Hz; overrides the rate derived from a time column.
    pub rate_hz: Option<f64>,
    /// Unit of the data (of gyro channels, with `accel_units` set). Text and .npy files: what the
    /// numbers are in (default deg/s, or m/s² for an accelerometer column). ROS and PX4 logs,
    /// whose units are fixed (rad/s, m/s²): the unit to convert into (default: theirs).
    pub units: Option<Unit>,
    /// Unit of accelerometer channels (as `units`).
    pub accel_units: Option<Unit>,
    pub quantity: Quantity,
    /// The IMU source of a ROS or PX4 log (topic, or `sensor_gyro/1`); default: the one with
    /// the most messages.
    pub topic: Option<String>,
    /// checked per chunk of a text log (the GUI's Cancel)
    pub cancel: Option<crate::core::cancel::Cancel>,
    /// ranges left out, in seconds from the first sample (`--exclude`); they behave as time gaps
    pub exclude: Exclusions,
}

impl LoadOptions {
    /// The unit the user gave for a channel of the given sensor kind (None: not known from its
    /// name), if any.
    pub fn explicit_unit(&self, sensor: Option<Sensor>) -> Option<Unit> {
        let of = |u: Option<Unit>, s: Sensor| u.filter(|u| u.sensor() == s);
        match sensor {
            Some(s) => of(self.units, s).or(of(self.accel_units, s)),
            None => self.units.or(self.accel_units),
        }
    }

    /// The unit for a channel of the given sensor kind (None: not known from its name).
    pub fn unit_for(&self, sensor: Option<Sensor>, file_si: bool) -> Unit {
        let of = |u: Option<Unit>, s: Sensor| u.filter(|u| u.sensor() == s);
        let default = |s: Sensor| {
            if file_si {
                Unit::si(s)
            } else {
                match s {
                    Sensor::Gyro => Unit::DegPerS,
                    Sensor::Accel => Unit::MPerS2,
                }
            }
        };
        match sensor {
            Some(s) => of(self.units, s)
                .or(of(self.accel_units, s))
                .unwrap_or_else(|| default(s)),
            None => self
                .units
                .or(self.accel_units)
                .unwrap_or_else(|| default(Sensor::Gyro)),
        }
    }
}

/// A loaded gyro series, always angular rate.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Series {
    /// Angular rate samples in `units`.
    pub samples: Vec<f64>,
    /// Sample rate in Hz.
    pub rate_hz: f64,
    pub units: Unit,
    /// File the series came from.
    pub source: PathBuf,
    /// Name of the column read (header name, or `column N`; `gyro_x` … `accel_z` for ROS and
    /// PX4 logs).
    pub column: String,
    /// The IMU source of a ROS or PX4 log: topic, or topic/instance.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub topic: Option<String>,
    /// What the IMU source of a ROS or PX4 log is: format, type, message count, clock.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub source_info: Option<String>,
    /// Problems found while loading that did not stop it.
    pub warnings: Vec<String>,
    /// Where the samples lie in time: the runs between time gaps and exclusions, and the
    /// dropped cells (default: one run, nothing missing).
    #[serde(default, skip_serializing_if = "Segments::is_trivial")]
    pub segments: Segments,
    /// what the time column says of the clock (None: no time column)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub clock: Option<Clock>,
}

impl Series {
    /// A series of `samples` at `rate_hz` in `units`, read whole (no gaps, no time column),
    /// named `name`: what the simulator's callers, the examples and the tests build.
    pub fn from_samples(samples: Vec<f64>, rate_hz: f64, units: Unit, name: &str) -> Series {
        Series {
            samples,
            rate_hz,
            units,
            source: name.into(),
            column: "x".into(),
            topic: None,
            source_info: None,
            warnings: vec![],
            segments: Segments::default(),
            clock: None,
        }
    }

    /// Sample interval in seconds.
    pub fn tau0_s(&self) -> f64 {
        1.0 / self.rate_hz
    }

    pub fn duration_s(&self) -> f64 {
        self.samples.len() as f64 / self.rate_hz
    }

    /// Leaves out the ranges `ex` (seconds from the first sample), as `--exclude` does when a
    /// file is read; their warnings join the series'. A refusal changes nothing.
    pub fn exclude(&mut self, ex: &Exclusions) -> Result<(), crate::core::segments::SegmentError> {
        let w = self.segments.exclude(&mut self.samples, ex, self.rate_hz)?;
        self.warnings.extend(w);
        Ok(())
    }

    /// The kept runs of the samples (one run when nothing is missing).
    pub fn runs(&self) -> Vec<crate::core::segments::Run> {
        self.segments.runs(self.samples.len())
    }
}

/// Errors from loading. Each names the file; `line` is 1-based where it applies.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    #[error("{path}: cannot read: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: {msg}")]
    Format { path: PathBuf, msg: String },
    #[error("{path}: line {line}: {msg}")]
    Line {
        path: PathBuf,
        line: u64,
        msg: String,
    },
    #[error("{path}: reading cancelled")]
    Cancelled { path: PathBuf },
}

impl LoadError {
    pub fn cancelled(path: &Path) -> Self {
        LoadError::Cancelled {
            path: path.to_path_buf(),
        }
    }
    pub fn format(path: &Path, msg: impl Into<String>) -> Self {
        LoadError::Format {
            path: path.to_path_buf(),
            msg: msg.into(),
        }
    }
    pub fn io(path: &Path, source: std::io::Error) -> Self {
        LoadError::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}

/// Memory the kernel says is available (Linux `MemAvailable`), in bytes.
pub fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Refuses a load that would need more memory than is available (instead of an out-of-memory
/// kill half-way): `need` is the bytes the samples will take.
pub(crate) fn check_memory(path: &Path, need: u128) -> Result<(), LoadError> {
    if let Some(avail) = available_memory()
        && need > avail as u128
    {
        return Err(LoadError::format(
            path,
            format!(
                "needs about {:.1} GB for its samples but only {:.1} GB of memory is available; analyse a part of it, or convert it to float32 .npy",
                need as f64 / 1e9,
                avail as f64 / 1e9
            ),
        ));
    }
    Ok(())
}

/// The raw result of a reader, before the quantity and rate are applied.
#[derive(Debug, Default)]
pub(crate) struct RawColumn {
    pub values: Vec<f64>,
    pub column: String,
    pub time: Option<Vec<f64>>,
    pub warnings: Vec<String>,
    /// rows dropped for a bad cell (their count)
    pub dropped: usize,
    /// the time stamps of rows dropped for a bad data cell at a good time stamp (files with a
    /// time column): dropped cells, not time gaps
    pub dropped_times: Vec<f64>,
}

/// Loads a log, choosing the reader by extension (`.npy`, otherwise delimited text, gzip if
/// the name ends in `.gz` or the content starts with the gzip magic).
pub fn load(path: &Path, opts: &LoadOptions) -> Result<Series, LoadError> {
    precheck(path, opts)?;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    if let Some(c) = container(path) {
        let stream = imu::choose(
            path,
            read_streams(path, c, opts.cancel.as_ref())?,
            opts.topic.as_deref(),
        )?;
        let name = match &opts.column {
            None => stream
                .data
                .channel_names()
                .into_iter()
                .next()
                .unwrap_or_default(),
            Some(sel) => channel_name(sel),
        };
        return stream_series(path, stream, &[name], opts)?
            .pop()
            .ok_or_else(|| LoadError::format(path, "no channel read"));
    }
    let raw = if name.ends_with(".npy") {
        npy::read_column(path, opts.column.as_ref())?
    } else {
        csv::read_column(path, opts)?
    };
    finish(path, raw, opts)
}

/// Refuses a directory and a rate that is not a positive number before anything is read.
fn precheck(path: &Path, opts: &LoadOptions) -> Result<(), LoadError> {
    let meta = std::fs::metadata(path).map_err(|e| LoadError::io(path, e))?;
    if meta.is_dir() {
        return Err(LoadError::format(path, "is a directory, not a log file"));
    }
    if let Some(r) = opts.rate_hz
        && !(r.is_finite() && r > 0.0)
    {
        return Err(LoadError::format(
            path,
            format!("rate must be a positive number of Hz, got {r}"),
        ));
    }
    Ok(())
}

/// The file name extensions of the logs gyrolab reads (the window's file dialogs offer these):
/// delimited text, plain or gzip; NumPy arrays; ROS 1 bags; MCAP; PX4 ULog.
pub const EXTENSIONS: [&str; 8] = ["csv", "gz", "txt", "dat", "npy", "bag", "mcap", "ulg"];

/// The robot and drone log formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Container {
    RosBag,
    Mcap,
    ULog,
}

/// The container format of a file, by its first bytes (or, for an unreadable file, its name).
pub fn container(path: &Path) -> Option<Container> {
    let mut head = [0u8; 16];
    let n = std::fs::File::open(path)
        .and_then(|mut f| std::io::Read::read(&mut f, &mut head))
        .unwrap_or(0);
    let head = &head[..n];
    if head.starts_with(b"#ROSBAG") {
        return Some(Container::RosBag);
    }
    if head.starts_with(b"\x89MCAP") {
        return Some(Container::Mcap);
    }
    if head.starts_with(b"ULog") {
        return Some(Container::ULog);
    }
    let name = path.to_string_lossy().to_ascii_lowercase();
    if name.ends_with(".bag") {
        Some(Container::RosBag)
    } else if name.ends_with(".mcap") {
        Some(Container::Mcap)
    } else if name.ends_with(".ulg") {
        Some(Container::ULog)
    } else {
        None
    }
}

/// The IMU streams of a ROS or PX4 log; each reader checks `cancel` every
/// [`crate::core::cancel::CHECK_EVERY`] records.
fn read_streams(
    path: &Path,
    c: Container,
    cancel: Option<&crate::core::cancel::Cancel>,
) -> Result<Vec<imu::ImuStream>, LoadError> {
    match c {
        Container::RosBag => rosbag::read_cancellable(path, cancel),
        Container::Mcap => mcap::read_cancellable(path, cancel),
        Container::ULog => ulog::read_cancellable(path, cancel),
    }
}

/// Whether a binary reader should stop at record `i`.
pub(crate) fn stop_at(i: usize, cancel: Option<&crate::core::cancel::Cancel>) -> bool {
    i.is_multiple_of(crate::core::cancel::CHECK_EVERY) && crate::core::cancel::cancelled(cancel)
}

/// The IMU sources of a ROS or PX4 log; for text and .npy files, one source whose channels are
/// the data columns.
pub fn list_sources(path: &Path) -> Result<Vec<imu::ImuSource>, LoadError> {
    if let Some(streams) = read_imu_streams(path, None)? {
        return Ok(streams.into_iter().map(|s| s.source).collect());
    }
    let mut src = imu::ImuSource::new(
        path.display().to_string(),
        imu::SourceFormat::Columns,
        String::new(),
        String::new(),
        None,
    );
    src.channels = columns(path)?;
    Ok(vec![src])
}

/// Every IMU source of a ROS or PX4 log with its samples, read once; None for text and .npy.
/// `cancel` stops the reader between records.
pub fn read_imu_streams(
    path: &Path,
    cancel: Option<&crate::core::cancel::Cancel>,
) -> Result<Option<Vec<imu::ImuStream>>, LoadError> {
    container(path)
        .map(|c| read_streams(path, c, cancel))
        .transpose()
}

/// A channel named by a selector: a name, or an index into [`imu::CHANNELS`].
fn channel_name(sel: &ColumnSel) -> String {
    match sel {
        ColumnSel::Name(n) => n.clone(),
        ColumnSel::Index(i) => imu::CHANNELS
            .get(*i)
            .map(|s| s.to_string())
            .unwrap_or_else(|| i.to_string()),
    }
}

/// The data column names of a text or .npy file (`column N` for .npy and headerless text).
fn columns(path: &Path) -> Result<Vec<String>, LoadError> {
    let name = path.to_string_lossy().to_ascii_lowercase();
    if name.ends_with(".npy") {
        let n = npy::column_count(path)?;
        return Ok((0..n).map(|i| format!("column {i}")).collect());
    }
    match csv::header_names(path)? {
        Some(h) => Ok(h
            .into_iter()
            .filter(|c| csv::time_name_scale(c).is_none())
            .collect()),
        None => Err(LoadError::format(
            path,
            "the file has no header row, so its columns have no names; give them by 0-based index",
        )),
    }
}

fn container_series(
    path: &Path,
    s: &imu::ImuStream,
    name: &str,
    values: Vec<f64>,
    timing: &StreamTiming,
    opts: &LoadOptions,
) -> Result<Series, LoadError> {
    let sensor = if name.starts_with("accel") {
        Sensor::Accel
    } else {
        Sensor::Gyro
    };
    let unit = opts.unit_for(Some(sensor), true);
    let k = Unit::si(sensor).factor_to(unit);
    let mut values = values;
    values.iter_mut().for_each(|v| *v *= k);
    let mut warnings = s.data.warnings.clone();
    warnings.extend(timing.warnings.iter().cloned());
    let info = format!(
        "{} '{}' ({}, {} messages); clock: {}{}",
        s.source.format,
        s.source.name,
        s.source.message_type,
        s.source.messages,
        s.source.clock,
        s.source
            .detail
            .as_ref()
            .map(|d| format!("; {d}"))
            .unwrap_or_default()
    );
    let mut o = opts.clone();
    o.units = Some(unit);
    o.accel_units = None;
    let mut series = finish_timed(
        path,
        values,
        name.to_string(),
        warnings,
        Some(timing.clock.clone()),
        timing.segments.clone(),
        0,
        &o,
    )?;
    series.topic = Some(s.source.name.clone());
    series.source_info = Some(info);
    Ok(series)
}

/// What a stream's time stamps say, worked out once for all its channels.
struct StreamTiming {
    clock: Clock,
    segments: Segments,
    warnings: Vec<String>,
}

/// The channels `names` of a ROS or PX4 source, each a [`Series`]: the names checked first
/// (each present; rates, not angles), then the clock read once, then each channel's samples
/// moved out of the stream (copied only for a name asked for twice).
fn stream_series(
    path: &Path,
    mut s: imu::ImuStream,
    names: &[String],
    opts: &LoadOptions,
) -> Result<Vec<Series>, LoadError> {
    for name in names {
        if s.data.channel(name).is_none() {
            return Err(LoadError::format(
                path,
                format!(
                    "IMU source '{}' has no channel '{name}'; it has: {}",
                    s.source.name,
                    s.data.channel_names().join(", ")
                ),
            ));
        }
        if opts.quantity != Quantity::Rate {
            return Err(LoadError::format(
                path,
                "--quantity applies to text and .npy logs; ROS and PX4 IMU messages hold rates (vehicle_imu's delta angles are divided by their dt)",
            ));
        }
    }
    let mut warnings = Vec::new();
    let (clock, segments) = clock_of(path, &s.data.times_s(), &[], opts, &mut warnings)?;
    let timing = StreamTiming {
        clock,
        segments,
        warnings,
    };
    let mut out = Vec::with_capacity(names.len());
    for (i, name) in names.iter().enumerate() {
        let again = names[i + 1..].contains(name);
        let values = if again {
            s.data.channel(name).map(<[f64]>::to_vec)
        } else {
            s.data.take_channel(name)
        }
        .unwrap_or_default();
        out.push(container_series(path, &s, name, values, &timing, opts)?);
    }
    Ok(out)
}

/// Which channels to analyse together.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ChannelSel {
    Gyro,
    Accel,
    All,
    /// column or channel names (or 0-based indices)
    List(Vec<ColumnSel>),
}

impl std::str::FromStr for ChannelSel {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim() {
            "gyro" => Ok(ChannelSel::Gyro),
            "accel" => Ok(ChannelSel::Accel),
            "all" => Ok(ChannelSel::All),
            "" => Err("no channels given".into()),
            l => Ok(ChannelSel::List(
                l.split(',').map(ColumnSel::parse).collect(),
            )),
        }
    }
}

/// The sensor kind and axis a column name suggests: `gyro_x_dps` is a gyro, `acc_y_g` an
/// accelerometer.
pub fn classify_column(name: &str) -> Option<Sensor> {
    let n = name.to_ascii_lowercase();
    if n.contains("acc") {
        Some(Sensor::Accel)
    } else if n.contains("gyr") || n.contains("omega") {
        Some(Sensor::Gyro)
    } else {
        None
    }
}

/// The axis (`x`, `y` or `z`) a channel name names: `gyro_x`, `acc_y_g`, `wz` …
pub fn axis_of(name: &str) -> Option<char> {
    let n = name.to_ascii_lowercase();
    let tokens: Vec<&str> = n.split(|c: char| !c.is_ascii_alphanumeric()).collect();
    if let Some(t) = tokens.iter().find(|t| matches!(**t, "x" | "y" | "z")) {
        return t.chars().next();
    }
    // a trailing axis letter on the first token: gyrox, wz, accy
    let first = tokens.first()?;
    let last = first.chars().last()?;
    (first.len() > 1 && matches!(last, 'x' | 'y' | 'z')).then_some(last)
}

/// The names among `names` that say they are of `sensor`.
fn pick(names: &[String], sensor: Sensor) -> Vec<String> {
    names
        .iter()
        .filter(|n| classify_column(n) == Some(sensor))
        .cloned()
        .collect()
}

/// The channels of a ROS or PX4 log already read with [`read_imu_streams`]: the source chosen by
/// `opts.topic`, the channels by `sel`.
pub fn channels_of_streams(
    path: &Path,
    streams: Vec<imu::ImuStream>,
    opts: &LoadOptions,
    sel: &ChannelSel,
) -> Result<Vec<Series>, LoadError> {
    let stream = imu::choose(path, streams, opts.topic.as_deref())?;
    let have = stream.data.channel_names();
    let names: Vec<String> = match sel {
        ChannelSel::All => have.clone(),
        ChannelSel::Gyro => pick(&have, Sensor::Gyro),
        ChannelSel::Accel => pick(&have, Sensor::Accel),
        ChannelSel::List(l) => l.iter().map(channel_name).collect(),
    };
    if names.is_empty() {
        return Err(LoadError::format(
            path,
            format!(
                "IMU source '{}' has none of the channels asked for; it has: {}",
                stream.source.name,
                have.join(", ")
            ),
        ));
    }
    stream_series(path, stream, &names, opts)
}

/// Loads several channels of one log, each as its own [`Series`] (files are read once for ROS
/// and PX4 logs; a text file is read once, every column in the same pass, an .npy's columns in
/// parallel). The channels share the file's clock.
pub fn load_channels(
    path: &Path,
    opts: &LoadOptions,
    sel: &ChannelSel,
) -> Result<Vec<Series>, LoadError> {
    use rayon::prelude::*;
    if let Some(streams) = read_imu_streams(path, opts.cancel.as_ref())? {
        return channels_of_streams(path, streams, opts, sel);
    }
    let cols: Vec<ColumnSel> = match sel {
        ChannelSel::List(l) => l.clone(),
        // no header (a plain column of numbers): its first column, as reading the file alone
        // takes it
        _ if *sel != ChannelSel::Accel
            && !path
                .to_string_lossy()
                .to_ascii_lowercase()
                .ends_with(".npy")
            && csv::header_names(path)?.is_none() =>
        {
            vec![ColumnSel::Index(0)]
        }
        _ => {
            let have = columns(path)?;
            let names = match sel {
                ChannelSel::Gyro => pick(&have, Sensor::Gyro),
                ChannelSel::Accel => pick(&have, Sensor::Accel),
                _ => have
                    .iter()
                    .filter(|n| classify_column(n).is_some())
                    .cloned()
                    .collect(),
            };
            // one data column and no sensor names (gyrolab's own `simulate` output, a plain
            // rate log): that column, as reading the file alone takes it
            if names.is_empty() && have.len() == 1 && *sel != ChannelSel::Accel {
                // an .npy's columns are named by index; a text file's by its header (whose
                // time column `have` leaves out, so the index would be off)
                if path
                    .to_string_lossy()
                    .to_ascii_lowercase()
                    .ends_with(".npy")
                {
                    vec![ColumnSel::Index(0)]
                } else {
                    vec![ColumnSel::Name(have[0].clone())]
                }
            } else {
                if names.is_empty() {
                    return Err(LoadError::format(
                        path,
                        format!(
                            "no column names say gyro or accelerometer (looked for 'gyr', 'acc'); name the columns with --channels A,B,…; the columns are: {}",
                            have.join(", ")
                        ),
                    ));
                }
                names.into_iter().map(ColumnSel::Name).collect()
            }
        }
    };
    // each column as loading it alone would (its own unit)
    let column_opts = |c: &ColumnSel| {
        let sensor = match c {
            ColumnSel::Name(n) => classify_column(n),
            ColumnSel::Index(_) => None,
        };
        let mut o = opts.clone();
        o.column = Some(c.clone());
        o.units = opts.explicit_unit(sensor);
        o.accel_units = None;
        o
    };
    if path
        .to_string_lossy()
        .to_ascii_lowercase()
        .ends_with(".npy")
    {
        return cols
            .par_iter()
            .map(|c| load(path, &column_opts(c)))
            .collect();
    }
    // a text log: read once, every column in the same pass
    precheck(path, opts)?;
    let sels: Vec<Option<ColumnSel>> = cols.iter().cloned().map(Some).collect();
    let raws = csv::read_columns(path, opts, &sels)?;
    // columns that kept the same rows share their time stamps: their clock is read once
    let shared = raws.first().and_then(|r| {
        let t = r.time.as_ref()?;
        let mut w = Vec::new();
        let (clock, segments) = clock_of(path, t, &r.dropped_times, opts, &mut w).ok()?;
        Some((t.clone(), r.dropped_times.clone(), clock, segments, w))
    });
    raws.into_par_iter()
        .zip(cols.par_iter())
        .map(|(raw, c)| match &shared {
            Some((t, dropped_times, clock, segments, w))
                if raw.time.as_ref() == Some(t) && raw.dropped_times == *dropped_times =>
            {
                let mut warnings = raw.warnings;
                warnings.extend(w.iter().cloned());
                finish_timed(
                    path,
                    raw.values,
                    raw.column,
                    warnings,
                    Some(clock.clone()),
                    segments.clone(),
                    raw.dropped,
                    &column_opts(c),
                )
            }
            _ => finish(path, raw, &column_opts(c)),
        })
        .collect()
}

/// Applies time column, rate and quantity to a reader's output.
pub(crate) fn finish(path: &Path, raw: RawColumn, opts: &LoadOptions) -> Result<Series, LoadError> {
    let RawColumn {
        values,
        column,
        time,
        mut warnings,
        dropped,
        dropped_times,
    } = raw;
    let (clock, segments) = match &time {
        Some(t) => {
            let (clock, segments) = clock_of(path, t, &dropped_times, opts, &mut warnings)?;
            (Some(clock), segments)
        }
        None => (None, Segments::default()),
    };
    finish_timed(
        path, values, column, warnings, clock, segments, dropped, opts,
    )
}

/// What time stamps `t` say: the clock and the runs between time gaps (its warnings pushed).
fn clock_of(
    path: &Path,
    t: &[f64],
    dropped_times: &[f64],
    opts: &LoadOptions,
    warnings: &mut Vec<String>,
) -> Result<(Clock, Segments), LoadError> {
    let clock = rate_from_timestamps(path, t, warnings)?;
    let (segments, caught_up) = time_segments(
        t,
        clock.median_step_s,
        dropped_times,
        opts.quantity,
        warnings,
    );
    Ok((Clock { caught_up, ..clock }, segments))
}

/// [`finish`] once the time stamps have been read: rate, quantity, exclusions and units.
#[allow(clippy::too_many_arguments)]
fn finish_timed(
    path: &Path,
    mut values: Vec<f64>,
    column: String,
    mut warnings: Vec<String>,
    clock: Option<Clock>,
    mut segments: Segments,
    dropped: usize,
    opts: &LoadOptions,
) -> Result<Series, LoadError> {
    let rate_from_time = clock.as_ref().map(|c| c.rate_hz);
    if opts.quantity != Quantity::Angle {
        // (an angle's dropped cell is a time gap: its neighbours' difference spans two steps)
        segments.add_dropped(dropped);
    }
    let rate_hz = match (opts.rate_hz, rate_from_time) {
        (Some(r), Some(rt)) => {
            if ((r - rt) / r).abs() > 0.01 {
                warnings.push(format!(
                    "the rate given ({r} Hz) differs from the time column's median rate {rt:.6} Hz; using the rate given"
                ));
            }
            r
        }
        (Some(r), None) => r,
        (None, Some(rt)) => rt,
        (None, None) => {
            return Err(LoadError::format(
                path,
                "no time column found: give the sample rate with --rate HZ (or name the time column with --time-column)",
            ));
        }
    };
    let tau0 = 1.0 / rate_hz;
    match opts.quantity {
        Quantity::Rate => {}
        Quantity::Increment => values.iter_mut().for_each(|v| *v /= tau0),
        Quantity::Angle => {
            if values.len() < 2 {
                return Err(LoadError::format(
                    path,
                    "an angle series needs at least 2 samples to give a rate",
                ));
            }
            let angles = if segments.is_contiguous() {
                Vec::new()
            } else {
                segments
                    .runs(values.len())
                    .iter()
                    .map(|r| values[r.start])
                    .collect()
            };
            for i in 0..values.len() - 1 {
                values[i] = (values[i + 1] - values[i]) / tau0;
            }
            // no rate spans a gap: each run's last angle sample has none
            if segments.is_contiguous() {
                values.pop();
            } else {
                // (the angles themselves still say the phase across a gap)
                segments.link_angles(&angles);
                let ends = segments.run_ends();
                let mut e = ends.iter().peekable();
                let mut i = 0usize;
                values.retain(|_| {
                    let drop = e.peek().is_some_and(|&&k| k == i);
                    if drop {
                        e.next();
                    }
                    i += 1;
                    !drop
                });
                segments = segments.differenced();
            }
        }
    }
    if !opts.exclude.is_empty() {
        let w = segments
            .exclude(&mut values, &opts.exclude, rate_hz)
            .map_err(|e| LoadError::format(path, e.to_string()))?;
        warnings.extend(w);
    }
    if values.is_empty() {
        return Err(LoadError::format(path, "no samples"));
    }
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        return Err(LoadError::format(
            path,
            format!("sample {i} is not finite after conversion to rate (values too large?)"),
        ));
    }
    // units: the user's; else what the column name says (`gyro_x_rad_s`, `acc_y_g`), stated;
    // else deg/s or m/s²
    let sensor = classify_column(&column);
    let hint = unit_hint(&column);
    let units = match (opts.explicit_unit(sensor), hint) {
        (Some(u), Some(h)) if h != u => {
            warnings.push(format!(
                "the column name '{column}' suggests {h}, but the data are read as {u}, as the units given say"
            ));
            u
        }
        (Some(u), _) => u,
        (None, Some(h)) => {
            if h != opts.unit_for(sensor, false) {
                warnings.push(format!(
                    "units {h} taken from the column name '{column}' (give the units to override)"
                ));
            }
            h
        }
        (None, None) => opts.unit_for(sensor, false),
    };
    Ok(Series {
        samples: values,
        rate_hz,
        units,
        source: path.to_path_buf(),
        column,
        topic: None,
        source_info: None,
        warnings,
        segments,
        clock,
    })
}

/// The runs of a log with time stamps `t` (nominal step `period`, the median): time gaps by
/// [`crate::core::segments::find_gaps`]. A long step that rows dropped for a bad cell
/// (`dropped_times`) account for wholly is those dropped cells — holes inside the run, their
/// places in time kept — and a gap where samples are missing besides (the dropped rows join it);
/// for angle input every dropped cell is a gap. Long steps that the next samples catch up are
/// stamp jitter, said in a warning; returns the runs and the count of those steps.
fn time_segments(
    t: &[f64],
    period: f64,
    dropped_times: &[f64],
    quantity: Quantity,
    warnings: &mut Vec<String>,
) -> (Segments, usize) {
    let mut gaps = crate::core::segments::find_gaps(t, period);
    let mut holes = Vec::new();
    if quantity != Quantity::Angle && !dropped_times.is_empty() {
        let mut sorted = dropped_times.to_vec();
        sorted.sort_by(f64::total_cmp);
        gaps.retain(|g| {
            let (a, b) = (t[g.before - 1], t[g.before]);
            let lo = sorted.partition_point(|v| *v <= a);
            let hi = sorted.partition_point(|v| *v < b);
            let dropped = (hi - lo) as u64;
            if dropped > 0 && g.missing <= dropped {
                holes.push([g.before, g.missing as usize]);
                false
            } else {
                true
            }
        });
    }
    let long = t.windows(2).filter(|w| w[1] - w[0] > 1.5 * period).count();
    let caught_up = long.saturating_sub(gaps.len() + holes.len());
    if caught_up > 0 {
        warnings.push(format!(
            "{caught_up} step(s) longer than 1.5 × the median step that the next samples catch up: stamp jitter, not missing samples"
        ));
    }
    (
        Segments::with_gaps_and_holes(t.len(), &gaps, &holes),
        caught_up,
    )
}

/// The unit a column name suggests (`gyro_x_rad_s`, `wx [dps]`, `rate_deg_h`, `acc_x_g`,
/// `accel_m_s2` …), if any.
fn unit_hint(column: &str) -> Option<Unit> {
    let c = column.to_ascii_lowercase();
    if classify_column(&c) == Some(Sensor::Accel) {
        return if c.contains("m_s2") || c.contains("m/s") || c.contains("mps2") {
            Some(Unit::MPerS2)
        } else if c.ends_with("_mg") || c.ends_with("[mg]") || c.ends_with("(mg)") {
            Some(Unit::MilliG)
        } else if c.ends_with("_g") || c.ends_with("[g]") || c.ends_with("(g)") {
            Some(Unit::G)
        } else {
            None
        };
    }
    if c.contains("rad") {
        Some(Unit::RadPerS)
    } else if c.contains("deg_h") || c.contains("deg/h") || c.contains("dph") {
        Some(Unit::DegPerH)
    } else if c.contains("dps") || c.contains("deg_s") || c.contains("deg/s") {
        Some(Unit::DegPerS)
    } else {
        None
    }
}

/// Rate from the time column: the mean step where the clock is regular, else the median step;
/// repeats and backward steps become warnings (gaps are [`time_segments`]'). Returns the rate and
/// the median step.
fn rate_from_timestamps(
    path: &Path,
    t: &[f64],
    warnings: &mut Vec<String>,
) -> Result<Clock, LoadError> {
    if t.len() < 2 {
        return Err(LoadError::format(
            path,
            "need at least 2 timestamps to derive the sample rate; give --rate",
        ));
    }
    let mut steps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    // the order statistics a sort would give, by selection (linear, not n log n)
    let mut order = steps.clone();
    let mut nth = |k: usize| *order.select_nth_unstable_by(k, f64::total_cmp).1;
    let last = steps.len() - 1;
    let at = |p: f64| (last as f64 * p).round() as usize;
    let median = nth(steps.len() / 2);
    let (p1, p99) = (nth(at(0.01)), nth(at(0.99)));
    if !(median.is_finite() && median > 0.0) {
        return Err(LoadError::format(
            path,
            format!(
                "the median time step is {median}, not positive: the time column cannot give a rate; give --rate"
            ),
        ));
    }
    let (mut gaps, mut repeats, mut backward) = (Vec::new(), Vec::new(), Vec::new());
    for (i, s) in steps.iter_mut().enumerate() {
        if *s > 1.5 * median {
            gaps.push(i + 1);
        } else if *s == 0.0 {
            repeats.push(i + 1);
        } else if *s < 0.0 {
            backward.push(i + 1);
        }
    }
    let fmt = |what: &str, v: &[usize]| {
        let first: Vec<String> = v.iter().take(5).map(|i| i.to_string()).collect();
        format!(
            "{} {what} in the time column (at sample{} {}{}); samples are kept in file order",
            v.len(),
            if v.len() > 1 { "s" } else { "" },
            first.join(", "),
            if v.len() > 5 { ", …" } else { "" }
        )
    };
    if !repeats.is_empty() {
        warnings.push(fmt("repeated timestamps", &repeats));
    }
    if !backward.is_empty() {
        warnings.push(fmt("backward timestamps", &backward));
    }
    let mut clock = Clock {
        rate_hz: 1.0 / median,
        median_step_s: median,
        p1_step_s: p1,
        p99_step_s: p99,
        repeated: repeats.len(),
        repeated_at: repeats.iter().take(5).copied().collect(),
        backward: backward.len(),
        backward_at: backward.iter().take(5).copied().collect(),
        caught_up: 0,
    };
    if gaps.is_empty() && repeats.is_empty() && backward.is_empty() {
        // a regular clock: the mean step averages out the rounding of printed timestamps
        let span = t[t.len() - 1] - t[0];
        if span > 0.0 {
            clock.rate_hz = (t.len() - 1) as f64 / span;
        }
    }
    Ok(clock)
}

/// What a log's time column says of its clock (`gyrolab inspect`): the step's median and its
/// 1st and 99th percentiles (s), the rate it gives, repeated and backward stamps (counts and
/// the first five sample indices), and the long steps that the samples after caught up.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Clock {
    pub rate_hz: f64,
    pub median_step_s: f64,
    pub p1_step_s: f64,
    pub p99_step_s: f64,
    pub repeated: usize,
    pub repeated_at: Vec<usize>,
    pub backward: usize,
    pub backward_at: Vec<usize>,
    pub caught_up: usize,
}

/// Records rows dropped for bad cells; turns them into one warning, or an error past 10 %.
#[derive(Debug, Default)]
pub(crate) struct BadRows {
    pub count: u64,
    pub first: Vec<(u64, String)>,
}

impl BadRows {
    /// How many dropped rows are named in the message.
    const NAMED: usize = 5;

    pub fn push(&mut self, line: u64, why: String) {
        self.count += 1;
        if self.first.len() < Self::NAMED {
            self.first.push((line, why));
        }
    }

    /// The rows `next` dropped from later lines, its line numbers counted on from `base`.
    pub fn append(&mut self, next: BadRows, base: u64) {
        self.count += next.count;
        let room = Self::NAMED.saturating_sub(self.first.len());
        self.first.extend(
            next.first
                .into_iter()
                .take(room)
                .map(|(line, why)| (line + base, why)),
        );
    }

    pub fn finish(
        self,
        path: &Path,
        good: usize,
        warnings: &mut Vec<String>,
    ) -> Result<(), LoadError> {
        if self.count == 0 {
            return Ok(());
        }
        let list: Vec<String> = self
            .first
            .iter()
            .map(|(l, w)| format!("line {l}: {w}"))
            .collect();
        let msg = format!(
            "{} row(s) dropped for bad cells ({})",
            self.count,
            list.join("; ")
        );
        let total = good as u64 + self.count;
        if (good == 0 || self.count * 10 > total)
            && let Some((line, why)) = self.first.first()
        {
            {
                return Err(LoadError::Line {
                    path: path.to_path_buf(),
                    line: *line,
                    msg: format!(
                        "{why} ({} of {total} rows bad, more than the 10 % gyrolab skips)",
                        self.count
                    ),
                });
            }
        }
        warnings.push(msg);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The clock's median and percentile steps, found by selection, are those of a full sort
    /// (the slow reference) on jittery stamps with repeats, backward steps and gaps.
    #[test]
    fn the_clock_s_order_statistics_are_those_of_a_sort() {
        let mut state = 0x2545_F491_4F6C_DD1Du64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for n in [2usize, 3, 7, 100, 10_001] {
            let mut t = vec![0.0];
            for i in 1..n {
                let step = match i % 97 {
                    5 => 0.0,
                    9 => -0.003,
                    13 => 0.05,
                    _ => 0.01 + 0.001 * (next() - 0.5),
                };
                t.push(t[i - 1] + step);
            }
            let mut w = Vec::new();
            let Ok(c) = rate_from_timestamps(Path::new("x"), &t, &mut w) else {
                continue;
            };
            let mut sorted: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
            sorted.sort_by(f64::total_cmp);
            let pct = |p: f64| sorted[((sorted.len() - 1) as f64 * p).round() as usize];
            assert_eq!(
                c.median_step_s.to_bits(),
                sorted[sorted.len() / 2].to_bits()
            );
            assert_eq!(c.p1_step_s.to_bits(), pct(0.01).to_bits(), "n {n}");
            assert_eq!(c.p99_step_s.to_bits(), pct(0.99).to_bits(), "n {n}");
        }
    }
}
