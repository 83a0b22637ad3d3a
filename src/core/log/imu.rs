//! What the robot and drone log readers ([`super::rosbag`], [`super::mcap`], [`super::ulog`])
//! have in common: a list of IMU sources, each with a clock and up to six axes, a bounds-checked
//! little-endian byte cursor for their binary records, and a checked stream of a file's bytes
//! read in order ([`Stream`]: the readers hold records, never the file).
//!
//! Units are the formats' own, fixed by their message definitions: rad/s for angular velocity
//! and m/s² for linear acceleration (ROS REP 103, PX4 uORB).

use super::LoadError;
use serde::{Deserialize, Serialize};
use std::io::Read;
use std::path::Path;

/// The six channel names, in order: gyro x, y, z, accel x, y, z.
pub const CHANNELS: [&str; 6] = [
    "gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z",
];

/// One IMU topic (ROS) or topic instance (PX4) found in a file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct ImuSource {
    /// the name to select it by (`--topic`): a ROS topic, or `sensor_gyro/1` for PX4 instances
    pub name: String,
    /// container format, written as "ROS 1 bag", "MCAP (cdr)", "PX4 ULog v1" or "columns"
    #[schemars(with = "String")]
    pub format: SourceFormat,
    pub message_type: String,
    pub messages: usize,
    /// from the median time step; None with fewer than 2 messages
    pub rate_hz: Option<f64>,
    /// the channels it holds, from [`CHANNELS`]
    pub channels: Vec<String>,
    /// which timestamp the samples carry, and why
    pub clock: String,
    /// e.g. a PX4 device id
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub detail: Option<String>,
}

impl ImuSource {
    /// A source before its data are counted (see [`ImuStream::new`]).
    pub fn new(
        name: String,
        format: SourceFormat,
        message_type: String,
        clock: String,
        detail: Option<String>,
    ) -> Self {
        ImuSource {
            name,
            format,
            message_type,
            messages: 0,
            rate_hz: None,
            channels: Vec::new(),
            clock,
            detail,
        }
    }
}

/// The container a source was found in. Written (JSON, the window, `gyrolab allan --list`) as
/// its name: "ROS 1 bag", "MCAP (ENCODING)", "PX4 ULog vVERSION", or "columns" for the
/// columns of a text log.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(into = "String", try_from = "String")]
pub enum SourceFormat {
    RosBag,
    /// with the messages' encoding (`cdr`, `ros1`)
    Mcap {
        encoding: String,
    },
    /// with the file's version byte
    ULog {
        version: u8,
    },
    /// the columns of a delimited text log
    Columns,
}

impl std::fmt::Display for SourceFormat {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SourceFormat::RosBag => f.write_str("ROS 1 bag"),
            SourceFormat::Mcap { encoding } => write!(f, "MCAP ({encoding})"),
            SourceFormat::ULog { version } => write!(f, "PX4 ULog v{version}"),
            SourceFormat::Columns => f.write_str("columns"),
        }
    }
}

impl From<SourceFormat> for String {
    fn from(f: SourceFormat) -> String {
        f.to_string()
    }
}

/// A source format's name that is none of [`SourceFormat`]'s.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0:?} is not a source format (ROS 1 bag, MCAP (ENCODING), PX4 ULog vN, columns)")]
pub struct UnknownFormat(pub String);

impl TryFrom<String> for SourceFormat {
    type Error = UnknownFormat;
    /// The inverse of `Display`.
    fn try_from(s: String) -> Result<Self, UnknownFormat> {
        let parsed = match s.as_str() {
            "ROS 1 bag" => Some(SourceFormat::RosBag),
            "columns" => Some(SourceFormat::Columns),
            _ => s
                .strip_prefix("MCAP (")
                .and_then(|r| r.strip_suffix(')'))
                .map(|e| SourceFormat::Mcap {
                    encoding: e.to_string(),
                })
                .or_else(|| {
                    s.strip_prefix("PX4 ULog v")
                        .and_then(|v| v.parse().ok())
                        .map(|version| SourceFormat::ULog { version })
                }),
        };
        parsed.ok_or(UnknownFormat(s))
    }
}

/// The samples of one source: times in ns, gyro in rad/s, accel in m/s² (either may be absent).
#[derive(Debug, Clone, Default)]
pub struct ImuData {
    pub t_ns: Vec<i64>,
    pub gyro: Option<[Vec<f64>; 3]>,
    pub accel: Option<[Vec<f64>; 3]>,
    pub warnings: Vec<String>,
}

impl ImuData {
    pub fn with(gyro: bool, accel: bool) -> Self {
        ImuData {
            gyro: gyro.then(Default::default),
            accel: accel.then(Default::default),
            ..Default::default()
        }
    }

    pub fn push(&mut self, t_ns: i64, gyro: Option<[f64; 3]>, accel: Option<[f64; 3]>) {
        self.t_ns.push(t_ns);
        if let (Some(g), Some(v)) = (self.gyro.as_mut(), gyro) {
            (0..3).for_each(|i| g[i].push(v[i]));
        }
        if let (Some(a), Some(v)) = (self.accel.as_mut(), accel) {
            (0..3).for_each(|i| a[i].push(v[i]));
        }
    }

    /// The named channel's samples.
    pub fn channel(&self, name: &str) -> Option<&[f64]> {
        let i = CHANNELS.iter().position(|c| *c == name)?;
        let set = if i < 3 { &self.gyro } else { &self.accel };
        set.as_ref().map(|s| s[i % 3].as_slice())
    }

    /// The named channel's samples, moved out (the channel is left empty).
    pub fn take_channel(&mut self, name: &str) -> Option<Vec<f64>> {
        let i = CHANNELS.iter().position(|c| *c == name)?;
        let set = if i < 3 {
            &mut self.gyro
        } else {
            &mut self.accel
        };
        set.as_mut().map(|s| std::mem::take(&mut s[i % 3]))
    }

    pub fn channel_names(&self) -> Vec<String> {
        let mut v = Vec::new();
        if self.gyro.is_some() {
            v.extend(CHANNELS[..3].iter().map(|s| s.to_string()));
        }
        if self.accel.is_some() {
            v.extend(CHANNELS[3..].iter().map(|s| s.to_string()));
        }
        v
    }

    /// Times in seconds from the first sample.
    pub fn times_s(&self) -> Vec<f64> {
        let t0 = self.t_ns.first().copied().unwrap_or(0);
        self.t_ns
            .iter()
            .map(|t| (*t as i128 - t0 as i128) as f64 * 1e-9)
            .collect()
    }

    /// Rate from the median positive time step.
    pub fn median_rate_hz(&self) -> Option<f64> {
        // saturating: a damaged file's timestamps may span more than i64 (found by fuzzing)
        let mut d: Vec<i64> = self
            .t_ns
            .windows(2)
            .map(|w| w[1].saturating_sub(w[0]))
            .collect();
        if d.is_empty() {
            return None;
        }
        let k = d.len() / 2;
        let m = *d.select_nth_unstable(k).1;
        (m > 0).then(|| 1e9 / m as f64)
    }
}

/// A source and its samples, as a reader returns them.
#[derive(Debug, Clone)]
pub struct ImuStream {
    pub source: ImuSource,
    pub data: ImuData,
}

impl ImuStream {
    /// Fills in the count, rate and channels of the source from its data.
    pub fn new(mut source: ImuSource, data: ImuData) -> Self {
        source.messages = data.t_ns.len();
        source.rate_hz = data.median_rate_hz();
        source.channels = data.channel_names();
        ImuStream { source, data }
    }
}

/// Picks a source: the one named (exactly, or `NAME/0` for the first instance of a PX4 topic),
/// else the one with the most messages; errors list what the file has.
pub fn choose(
    path: &Path,
    mut streams: Vec<ImuStream>,
    topic: Option<&str>,
) -> Result<ImuStream, LoadError> {
    let list = |s: &[ImuStream]| {
        s.iter()
            .map(|s| format!("{} ({} msgs)", s.source.name, s.source.messages))
            .collect::<Vec<_>>()
            .join(", ")
    };
    if streams.is_empty() {
        return Err(LoadError::format(
            path,
            "no IMU data found (looked for sensor_msgs/Imu messages, or PX4 sensor_combined, sensor_gyro, sensor_accel, vehicle_imu)",
        ));
    }
    let idx = match topic {
        Some(t) => streams
            .iter()
            .position(|s| s.source.name == t)
            .or_else(|| {
                let t0 = format!("{t}/0");
                streams.iter().position(|s| s.source.name == t0)
            })
            .ok_or_else(|| {
                LoadError::format(
                    path,
                    format!("no IMU source '{t}'; the file has: {}", list(&streams)),
                )
            })?,
        None => {
            let mut best = 0;
            for (i, s) in streams.iter().enumerate() {
                if s.source.messages > streams[best].source.messages {
                    best = i;
                }
            }
            best
        }
    };
    let n = streams.len();
    let mut s = streams.swap_remove(idx);
    if topic.is_none() && n > 1 {
        s.data.warnings.push(format!(
            "{n} IMU sources in the file; using {} (the most messages; choose another by its topic (gyrolab --topic, the window's IMU source list); list them with gyrolab --channels list)",
            s.source.name
        ));
    }
    if s.source.messages == 0 {
        return Err(LoadError::format(
            path,
            format!("IMU source '{}' has no messages", s.source.name),
        ));
    }
    Ok(s)
}

/// A little-endian reader over a byte slice whose every read is bounds-checked: a record that
/// claims more bytes than it has gives an error, never a panic.
#[derive(Debug, Clone)]
pub struct Bytes<'a> {
    pub buf: &'a [u8],
    pub pos: usize,
}

pub type ByteResult<T> = Result<T, String>;

impl<'a> Bytes<'a> {
    pub fn new(buf: &'a [u8]) -> Self {
        Bytes { buf, pos: 0 }
    }

    pub fn remaining(&self) -> usize {
        self.buf.len().saturating_sub(self.pos)
    }

    pub fn take(&mut self, n: usize) -> ByteResult<&'a [u8]> {
        if n > self.remaining() {
            return Err(format!(
                "truncated: needs {n} bytes at offset {}, {} left",
                self.pos,
                self.remaining()
            ));
        }
        let s = &self.buf[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }

    fn arr<const N: usize>(&mut self) -> ByteResult<[u8; N]> {
        let s = self.take(N)?;
        let mut a = [0u8; N];
        a.copy_from_slice(s);
        Ok(a)
    }

    pub fn u8(&mut self) -> ByteResult<u8> {
        Ok(self.arr::<1>()?[0])
    }
    pub fn u16(&mut self) -> ByteResult<u16> {
        Ok(u16::from_le_bytes(self.arr()?))
    }
    pub fn u32(&mut self) -> ByteResult<u32> {
        Ok(u32::from_le_bytes(self.arr()?))
    }
    pub fn i32(&mut self) -> ByteResult<i32> {
        Ok(i32::from_le_bytes(self.arr()?))
    }
    pub fn u64(&mut self) -> ByteResult<u64> {
        Ok(u64::from_le_bytes(self.arr()?))
    }
    pub fn f64(&mut self) -> ByteResult<f64> {
        Ok(f64::from_le_bytes(self.arr()?))
    }
    pub fn f64_3(&mut self) -> ByteResult<[f64; 3]> {
        Ok([self.f64()?, self.f64()?, self.f64()?])
    }
    /// Skips to the next multiple of `n` counted from `origin`.
    pub fn align(&mut self, origin: usize, n: usize) -> ByteResult<()> {
        let rel = self.pos.saturating_sub(origin);
        let pad = (n - rel % n) % n;
        self.take(pad).map(|_| ())
    }
}

/// A file opened for [`Stream`]: buffered, with its length.
pub fn open_stream(path: &Path) -> Result<(std::io::BufReader<std::fs::File>, u64), LoadError> {
    let f = std::fs::File::open(path).map_err(|e| LoadError::io(path, e))?;
    let len = f.metadata().map_err(|e| LoadError::io(path, e))?.len();
    Ok((std::io::BufReader::with_capacity(1 << 20, f), len))
}

/// A byte source of known length, read in order: every read is checked against what is left,
/// so a record that claims more bytes than the file has is an error before anything is
/// allocated for it.
pub struct Stream<R> {
    r: R,
    pub pos: u64,
    pub len: u64,
}

impl<R: Read> Stream<R> {
    pub fn new(r: R, len: u64) -> Self {
        Stream { r, pos: 0, len }
    }

    pub fn left(&self) -> u64 {
        self.len.saturating_sub(self.pos)
    }

    /// Reads `n` bytes into `buf` (replacing what it held).
    pub fn exact(&mut self, buf: &mut Vec<u8>, n: u64) -> ByteResult<()> {
        if n > self.left() {
            return Err(format!(
                "truncated: needs {n} bytes at offset {}, {} left",
                self.pos,
                self.left()
            ));
        }
        // a buffer read into again is not zeroed again: only its growth is
        let n_us = n as usize;
        if buf.len() < n_us {
            buf.resize(n_us, 0);
        } else {
            buf.truncate(n_us);
        }
        self.r
            .read_exact(buf)
            .map_err(|e| format!("reading {n} bytes at offset {}: {e}", self.pos))?;
        self.pos += n;
        Ok(())
    }

    pub fn array<const N: usize>(&mut self) -> ByteResult<[u8; N]> {
        if N as u64 > self.left() {
            return Err(format!(
                "truncated: needs {N} bytes at offset {}, {} left",
                self.pos,
                self.left()
            ));
        }
        let mut a = [0u8; N];
        self.r
            .read_exact(&mut a)
            .map_err(|e| format!("reading {N} bytes at offset {}: {e}", self.pos))?;
        self.pos += N as u64;
        Ok(a)
    }

    pub fn u32(&mut self) -> ByteResult<u32> {
        self.array().map(u32::from_le_bytes)
    }

    /// Passes over `n` bytes.
    pub fn skip(&mut self, n: u64) -> ByteResult<()> {
        if n > self.left() {
            return Err(format!(
                "truncated: needs {n} bytes at offset {}, {} left",
                self.pos,
                self.left()
            ));
        }
        let got = std::io::copy(&mut (&mut self.r).take(n), &mut std::io::sink())
            .map_err(|e| format!("reading at offset {}: {e}", self.pos))?;
        if got != n {
            return Err(format!("truncated at offset {}", self.pos + got));
        }
        self.pos += n;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The format's name in JSON reads back as the same format; any other name is an error.
    #[test]
    fn a_source_format_reads_back_from_its_name() {
        for f in [
            SourceFormat::RosBag,
            SourceFormat::Mcap {
                encoding: "cdr".into(),
            },
            SourceFormat::ULog { version: 1 },
            SourceFormat::Columns,
        ] {
            let json = serde_json::to_string(&f).unwrap();
            assert_eq!(json, format!("\"{f}\""));
            assert_eq!(serde_json::from_str::<SourceFormat>(&json).unwrap(), f);
        }
        assert_eq!(
            SourceFormat::Mcap {
                encoding: "ros1".into()
            }
            .to_string(),
            "MCAP (ros1)"
        );
        for bad in ["ROS 2 bag", "PX4 ULog vx", "MCAP cdr", ""] {
            assert_eq!(
                SourceFormat::try_from(bad.to_string()),
                Err(UnknownFormat(bad.into()))
            );
        }
    }
}
