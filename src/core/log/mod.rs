//! Reading gyro logs into a [`Series`]: samples, sample rate, units, source and warnings.
//!
//! Formats: delimited text (`.csv`, `.txt`, `.dat`, and the same gzip-compressed, `.gz`) and
//! NumPy `.npy`. The file holds one of three [`Quantity`]s, all turned into angular rate:
//! rate itself, integrated angle (differenced: N angle samples give N − 1 rates, like phase data
//! in frequency metrology), or angle increments per sample (divided by the sample interval).
//!
//! Policy for bad cells (documented in the README): a row whose chosen cell is empty, NaN, ±Inf or
//! not a number is dropped and reported as a warning with a count and the first few line numbers;
//! when more than 10 % of the rows are bad, or none is good, loading fails with an error instead.

pub mod csv;
pub mod npy;

use crate::core::units::RateUnit;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// What the numbers in the file measure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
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
    pub units: RateUnit,
    pub quantity: Quantity,
}

/// A loaded gyro series, always angular rate.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Series {
    /// Angular rate samples in `units`.
    pub samples: Vec<f64>,
    /// Sample rate in Hz.
    pub rate_hz: f64,
    pub units: RateUnit,
    /// File the series came from.
    pub source: PathBuf,
    /// Name of the column read (header name, or `column N`).
    pub column: String,
    /// Problems found while loading that did not stop it.
    pub warnings: Vec<String>,
}

impl Series {
    /// Sample interval in seconds.
    pub fn tau0_s(&self) -> f64 {
        1.0 / self.rate_hz
    }

    pub fn duration_s(&self) -> f64 {
        self.samples.len() as f64 / self.rate_hz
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
}

impl LoadError {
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
}

/// Loads a log, choosing the reader by extension (`.npy`, otherwise delimited text, gzip if
/// the name ends in `.gz` or the content starts with the gzip magic).
pub fn load(path: &Path, opts: &LoadOptions) -> Result<Series, LoadError> {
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
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let raw = if name.ends_with(".npy") {
        npy::read_column(path, opts.column.as_ref())?
    } else {
        csv::read_column(path, opts)?
    };
    finish(path, raw, opts)
}

/// Applies time column, rate and quantity to a reader's output.
pub(crate) fn finish(path: &Path, raw: RawColumn, opts: &LoadOptions) -> Result<Series, LoadError> {
    let RawColumn {
        mut values,
        column,
        time,
        mut warnings,
    } = raw;
    let rate_from_time = match &time {
        Some(t) => Some(rate_from_timestamps(path, t, &mut warnings)?),
        None => None,
    };
    let rate_hz = match (opts.rate_hz, rate_from_time) {
        (Some(r), Some(rt)) => {
            if ((r - rt) / r).abs() > 0.01 {
                warnings.push(format!(
                    "--rate {r} Hz differs from the time column's median rate {rt:.6} Hz; using --rate"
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
            for i in 0..values.len() - 1 {
                values[i] = (values[i + 1] - values[i]) / tau0;
            }
            values.pop();
        }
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
    if let Some(hint) = unit_hint(&column)
        && hint != opts.units
    {
        warnings.push(format!(
            "the column name '{column}' suggests {hint}, but the data are read as {} (set the units if that is wrong)",
            opts.units
        ));
    }
    Ok(Series {
        samples: values,
        rate_hz,
        units: opts.units,
        source: path.to_path_buf(),
        column,
        warnings,
    })
}

/// The rate unit a column name suggests (`gyro_x_rad_s`, `wx [dps]`, `rate_deg_h` …), if any.
fn unit_hint(column: &str) -> Option<RateUnit> {
    let c = column.to_ascii_lowercase();
    if c.contains("rad") {
        Some(RateUnit::RadPerS)
    } else if c.contains("deg_h") || c.contains("deg/h") || c.contains("dph") {
        Some(RateUnit::DegPerH)
    } else if c.contains("dps") || c.contains("deg_s") || c.contains("deg/s") {
        Some(RateUnit::DegPerS)
    } else {
        None
    }
}

/// Rate from the time column: the mean step where the clock is regular, else the median step;
/// gaps, repeats and backward steps become warnings.
fn rate_from_timestamps(
    path: &Path,
    t: &[f64],
    warnings: &mut Vec<String>,
) -> Result<f64, LoadError> {
    if t.len() < 2 {
        return Err(LoadError::format(
            path,
            "need at least 2 timestamps to derive the sample rate; give --rate",
        ));
    }
    let mut steps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let mut sorted = steps.clone();
    sorted.sort_by(f64::total_cmp);
    let median = sorted[sorted.len() / 2];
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
    if !gaps.is_empty() {
        warnings.push(fmt("gaps (step > 1.5 × median)", &gaps));
    }
    if !repeats.is_empty() {
        warnings.push(fmt("repeated timestamps", &repeats));
    }
    if !backward.is_empty() {
        warnings.push(fmt("backward timestamps", &backward));
    }
    if gaps.is_empty() && repeats.is_empty() && backward.is_empty() {
        // a regular clock: the mean step averages out the rounding of printed timestamps
        let span = t[t.len() - 1] - t[0];
        if span > 0.0 {
            return Ok((t.len() - 1) as f64 / span);
        }
    }
    Ok(1.0 / median)
}

/// Records rows dropped for bad cells; turns them into one warning, or an error past 10 %.
#[derive(Debug, Default)]
pub(crate) struct BadRows {
    pub count: u64,
    pub first: Vec<(u64, String)>,
}

impl BadRows {
    pub fn push(&mut self, line: u64, why: String) {
        self.count += 1;
        if self.first.len() < 5 {
            self.first.push((line, why));
        }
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
