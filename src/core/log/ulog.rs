//! PX4 ULog files (<https://docs.px4.io/main/en/dev_log/ulog_file_format.html>), file versions 0
//! (before the flag-bits message, 2016–2017) and 1: the IMU topics `sensor_combined`,
//! `sensor_gyro` and `sensor_accel` (each instance by `multi_id`, with its `device_id`) and
//! `vehicle_imu` (delta angles and delta velocities divided by their integration times).
//!
//! Clocks: `timestamp_sample` where the topic has it (the sensor's sampling time), else
//! `timestamp` (when the driver published). `sensor_combined` has only `timestamp`; its
//! accelerometer samples were taken at `timestamp + accelerometer_timestamp_relative`, which is
//! reported, but gyro and accelerometer share the one time base here.
//!
//! Written by this project rather than taken from a crate: the reader needs the per-instance
//! subscriptions, nested formats, truncated last padding fields, appended data and errors that
//! name the byte offset — about 300 lines, with no further dependencies.

use super::LoadError;
use super::imu::{ByteResult, Bytes, ImuData, ImuSource, ImuStream};
use std::collections::BTreeMap;
use std::path::Path;

pub const MAGIC: [u8; 7] = [b'U', b'L', b'o', b'g', 0x01, 0x12, 0x35];

/// A field of a flattened format: byte offset, base type, array length.
#[derive(Debug, Clone)]
struct Field {
    offset: usize,
    ty: String,
    len: usize,
}

fn base_size(ty: &str) -> Option<usize> {
    Some(match ty {
        "int8_t" | "uint8_t" | "bool" | "char" => 1,
        "int16_t" | "uint16_t" => 2,
        "int32_t" | "uint32_t" | "float" => 4,
        "int64_t" | "uint64_t" | "double" => 8,
        _ => return None,
    })
}

/// Parses "type[n] name" into (type, n, name).
fn parse_field(f: &str) -> ByteResult<(String, usize, String)> {
    let (ty, name) = f
        .trim()
        .split_once(' ')
        .ok_or_else(|| format!("bad field '{f}' in a format"))?;
    let (ty, len) = match ty.split_once('[') {
        Some((t, rest)) => {
            let n = rest
                .trim_end_matches(']')
                .parse::<usize>()
                .map_err(|_| format!("bad array length in '{f}'"))?;
            (t.to_string(), n)
        }
        None => (ty.to_string(), 1),
    };
    Ok((ty, len, name.trim().to_string()))
}

/// Flattens the format `name` into fields by dotted name; returns its size in bytes.
fn flatten(
    formats: &BTreeMap<String, Vec<String>>,
    name: &str,
    base: usize,
    prefix: &str,
    out: &mut BTreeMap<String, Field>,
    depth: usize,
) -> ByteResult<usize> {
    if depth > 16 {
        return Err(format!("format '{name}' nests too deeply (recursive?)"));
    }
    let fields = formats
        .get(name)
        .ok_or_else(|| format!("no format definition for '{name}'"))?;
    let mut off = 0usize;
    for f in fields {
        let (ty, len, fname) = parse_field(f)?;
        if len > u16::MAX as usize {
            return Err(format!(
                "field '{fname}' of '{name}': array of {len} cannot fit a message"
            ));
        }
        let full = format!("{prefix}{fname}");
        let size = match base_size(&ty) {
            Some(s) => {
                out.insert(
                    full,
                    Field {
                        offset: base + off,
                        ty: ty.clone(),
                        len,
                    },
                );
                s
            }
            None => {
                let mut sz = 0;
                for k in 0..len {
                    let p = if len > 1 {
                        format!("{full}[{k}].")
                    } else {
                        format!("{full}.")
                    };
                    sz = flatten(formats, &ty, base + off + k * sz, &p, out, depth + 1)?;
                }
                sz
            }
        };
        off = off
            .checked_add(size.checked_mul(len).ok_or("format too large")?)
            .ok_or("format too large")?;
        if off > u16::MAX as usize {
            return Err(format!(
                "format '{name}' is larger than a ULog message can be"
            ));
        }
    }
    Ok(off)
}

fn read_num(ty: &str, b: &[u8]) -> Option<f64> {
    let a = |n: usize| b.get(..n);
    Some(match ty {
        "float" => f32::from_le_bytes(a(4)?.try_into().ok()?) as f64,
        "double" => f64::from_le_bytes(a(8)?.try_into().ok()?),
        "uint8_t" | "bool" | "char" => *b.first()? as f64,
        "int8_t" => *b.first()? as i8 as f64,
        "uint16_t" => u16::from_le_bytes(a(2)?.try_into().ok()?) as f64,
        "int16_t" => i16::from_le_bytes(a(2)?.try_into().ok()?) as f64,
        "uint32_t" => u32::from_le_bytes(a(4)?.try_into().ok()?) as f64,
        "int32_t" => i32::from_le_bytes(a(4)?.try_into().ok()?) as f64,
        "uint64_t" => u64::from_le_bytes(a(8)?.try_into().ok()?) as f64,
        "int64_t" => i64::from_le_bytes(a(8)?.try_into().ok()?) as f64,
        _ => return None,
    })
}

/// How to pull IMU samples out of one topic's messages.
#[derive(Debug, Clone)]
enum Kind {
    Combined,
    Gyro,
    Accel,
    VehicleImu,
}

#[derive(Debug)]
struct Sub {
    name: String,
    kind: Kind,
    fields: BTreeMap<String, Field>,
    data: ImuData,
    detail: Option<String>,
    accel_rel_us: (f64, f64),
    bad_dt: usize,
}

impl Sub {
    fn get(&self, d: &[u8], name: &str, k: usize) -> ByteResult<f64> {
        let f = self
            .fields
            .get(name)
            .ok_or_else(|| format!("{}: no field '{name}'", self.name))?;
        if k >= f.len {
            return Err(format!(
                "{}: field '{name}' has {} element(s), not {}",
                self.name,
                f.len,
                k + 1
            ));
        }
        let size = base_size(&f.ty).unwrap_or(1);
        let at = f.offset + k * size;
        d.get(at..at + size)
            .and_then(|b| read_num(&f.ty, b))
            .ok_or_else(|| {
                format!(
                    "{}: a data message of {} bytes is too short for field '{name}'",
                    self.name,
                    d.len()
                )
            })
    }

    fn has(&self, name: &str) -> bool {
        self.fields.contains_key(name)
    }

    fn time_field(&self) -> &'static str {
        if self.has("timestamp_sample") {
            "timestamp_sample"
        } else {
            "timestamp"
        }
    }

    fn vec3(&self, d: &[u8], names: &[&str]) -> ByteResult<[f64; 3]> {
        if let Some(arr) = names.iter().find(|n| self.has(n)) {
            return Ok([
                self.get(d, arr, 0)?,
                self.get(d, arr, 1)?,
                self.get(d, arr, 2)?,
            ]);
        }
        Ok([
            self.get(d, "x", 0)?,
            self.get(d, "y", 0)?,
            self.get(d, "z", 0)?,
        ])
    }

    fn message(&mut self, d: &[u8]) -> ByteResult<()> {
        let t_us = self.get(d, self.time_field(), 0)?;
        let t_ns = (t_us * 1000.0) as i64;
        if self.detail.is_none() && self.has("device_id") {
            self.detail = Some(format!("device_id {}", self.get(d, "device_id", 0)?));
        }
        match self.kind {
            Kind::Combined => {
                let g = self.vec3(d, &["gyro_rad", "gyro_rad_s"])?;
                let a = self.vec3(d, &["accelerometer_m_s2"])?;
                if self.has("accelerometer_timestamp_relative") {
                    let r = self.get(d, "accelerometer_timestamp_relative", 0)?;
                    self.accel_rel_us.0 = self.accel_rel_us.0.min(r);
                    self.accel_rel_us.1 = self.accel_rel_us.1.max(r);
                }
                self.data.push(t_ns, Some(g), Some(a));
            }
            Kind::Gyro => {
                let g = self.vec3(d, &[])?;
                self.data.push(t_ns, Some(g), None);
            }
            Kind::Accel => {
                let a = self.vec3(d, &[])?;
                self.data.push(t_ns, None, Some(a));
            }
            Kind::VehicleImu => {
                let da = self.vec3(d, &["delta_angle"])?;
                let dv = self.vec3(d, &["delta_velocity"])?;
                let dta = self.get(d, "delta_angle_dt", 0)? * 1e-6;
                let dtv = self.get(d, "delta_velocity_dt", 0)? * 1e-6;
                if dta <= 0.0 || dtv <= 0.0 {
                    self.bad_dt += 1;
                    return Ok(());
                }
                self.data
                    .push(t_ns, Some(da.map(|v| v / dta)), Some(dv.map(|v| v / dtv)));
            }
        }
        Ok(())
    }
}

/// Every IMU topic instance of a ULog file, with its samples, read from the file as a stream
/// (a message at a time: each is at most 64 KiB).
pub fn read(path: &Path) -> Result<Vec<ImuStream>, LoadError> {
    read_cancellable(path, None)
}

/// As [`read`], stopping every [`crate::core::cancel::CHECK_EVERY`] messages once `cancel` is set.
pub fn read_cancellable(
    path: &Path,
    cancel: Option<&crate::core::cancel::Cancel>,
) -> Result<Vec<ImuStream>, LoadError> {
    let (r, len) = super::imu::open_stream(path)?;
    read_from(path, r, len, cancel)
}

/// A ULog file already in memory (tests, the fuzz target).
pub fn read_bytes(path: &Path, buf: &[u8]) -> Result<Vec<ImuStream>, LoadError> {
    read_bytes_cancellable(path, buf, None)
}

/// As [`read_bytes`], stopping every [`crate::core::cancel::CHECK_EVERY`] messages once `cancel`
/// is set.
pub fn read_bytes_cancellable(
    path: &Path,
    buf: &[u8],
    cancel: Option<&crate::core::cancel::Cancel>,
) -> Result<Vec<ImuStream>, LoadError> {
    read_from(path, buf, buf.len() as u64, cancel)
}

/// The file's messages from `r` (`len` bytes), in order.
fn read_from<R: std::io::Read>(
    path: &Path,
    r: R,
    len: u64,
    cancel: Option<&crate::core::cancel::Cancel>,
) -> Result<Vec<ImuStream>, LoadError> {
    let err = |m: String| LoadError::format(path, format!("ULog: {m}"));
    let mut src = super::imu::Stream::new(r, len);
    let mut head = Vec::new();
    if len < 16 || src.exact(&mut head, 16).is_err() || head[..7] != MAGIC {
        return Err(err("not a ULog file (no 'ULog' header)".into()));
    }
    let version = head[7];
    let mut body = Vec::new();
    let mut formats: BTreeMap<String, Vec<String>> = BTreeMap::new();
    let mut subs: BTreeMap<u16, Sub> = BTreeMap::new();
    let mut done: Vec<Sub> = Vec::new();
    let mut dropouts = (0usize, 0f64);
    let mut truncated = None;
    let mut seen = 0usize;
    while src.left() > 0 {
        seen += 1;
        if super::stop_at(seen, cancel) {
            return Err(LoadError::cancelled(path));
        }
        let at = src.pos;
        if src.left() < 3 {
            truncated = Some(at);
            break;
        }
        let [s0, s1, ty] = src.array::<3>().map_err(&err)?;
        let size = u16::from_le_bytes([s0, s1]) as u64;
        if size > src.left() || src.exact(&mut body, size).is_err() {
            truncated = Some(at);
            break;
        }
        let body = body.as_slice();
        let step = (|| -> ByteResult<()> {
            match ty {
                b'B' => {
                    let mut m = Bytes::new(body);
                    m.take(8)?;
                    let incompat = m.take(8)?;
                    if incompat[0] & !1 != 0 || incompat[1..].iter().any(|v| *v != 0) {
                        return Err(
                            "incompatible flag bits set: written by a newer ULog version".into(),
                        );
                    }
                }
                b'F' => {
                    let s = String::from_utf8_lossy(body);
                    let (name, rest) = s.split_once(':').ok_or("format message without ':'")?;
                    let fields = rest
                        .split(';')
                        .filter(|f| !f.trim().is_empty())
                        .map(|f| f.to_string())
                        .collect();
                    formats.insert(name.to_string(), fields);
                }
                b'A' => {
                    let mut m = Bytes::new(body);
                    let multi = m.u8()?;
                    let id = m.u16()?;
                    let name = String::from_utf8_lossy(&body[3..]).into_owned();
                    let kind = match name.as_str() {
                        "sensor_combined" => Kind::Combined,
                        "sensor_gyro" => Kind::Gyro,
                        "sensor_accel" => Kind::Accel,
                        "vehicle_imu" => Kind::VehicleImu,
                        _ => return Ok(()),
                    };
                    let mut fields = BTreeMap::new();
                    flatten(&formats, &name, 0, "", &mut fields, 0)?;
                    let label = match kind {
                        Kind::Combined if multi == 0 => name.clone(),
                        _ => format!("{name}/{multi}"),
                    };
                    let data = match kind {
                        Kind::Combined | Kind::VehicleImu => ImuData::with(true, true),
                        Kind::Gyro => ImuData::with(true, false),
                        Kind::Accel => ImuData::with(false, true),
                    };
                    let sub = Sub {
                        name: label,
                        kind,
                        fields,
                        data,
                        detail: None,
                        accel_rel_us: (f64::INFINITY, f64::NEG_INFINITY),
                        bad_dt: 0,
                    };
                    if let Some(old) = subs.insert(id, sub) {
                        done.push(old);
                    }
                }
                b'D' => {
                    let mut m = Bytes::new(body);
                    let id = m.u16()?;
                    if let Some(s) = subs.get_mut(&id) {
                        s.message(&body[2..])?;
                    }
                }
                b'O' => {
                    let mut m = Bytes::new(body);
                    dropouts.0 += 1;
                    dropouts.1 += m.u16()? as f64;
                }
                _ => {}
            }
            Ok(())
        })();
        step.map_err(|e| err(format!("message '{}' at byte {at}: {e}", ty as char)))?;
    }
    done.extend(subs.into_values());
    let mut out = Vec::new();
    for s in done {
        if s.data.t_ns.is_empty() {
            continue;
        }
        let tf = s.time_field();
        let mut clock = match tf {
            "timestamp_sample" => "timestamp_sample (the sensor's sampling time)".to_string(),
            _ => "timestamp (the topic has no timestamp_sample)".to_string(),
        };
        let mut data = s.data;
        if s.accel_rel_us.0.is_finite() {
            clock.push_str(&format!(
                "; accelerometer samples taken {}…{} µs after it (accelerometer_timestamp_relative)",
                s.accel_rel_us.0, s.accel_rel_us.1
            ));
        }
        if s.bad_dt > 0 {
            data.warnings.push(format!(
                "{}: {} message(s) with a zero integration time skipped",
                s.name, s.bad_dt
            ));
        }
        if dropouts.0 > 0 {
            data.warnings.push(format!(
                "the log reports {} dropout(s), {} ms in all: samples are missing there",
                dropouts.0, dropouts.1
            ));
        }
        if let Some(at) = truncated {
            data.warnings.push(format!(
                "the file ends inside a message at byte {at} (a log cut off while recording); the samples before it are kept"
            ));
        }
        let message_type = s.name.split('/').next().unwrap_or("").to_string();
        out.push(ImuStream::new(
            ImuSource::new(
                s.name,
                super::imu::SourceFormat::ULog { version },
                message_type,
                clock,
                s.detail,
            ),
            data,
        ));
    }
    out.sort_by(|a, b| a.source.name.cmp(&b.source.name));
    Ok(out)
}

/// Writing ULog files, for tests: header, formats, subscriptions and data messages.
pub mod write {
    use super::MAGIC;

    pub struct ULogWriter {
        pub buf: Vec<u8>,
    }

    impl ULogWriter {
        /// A file of `version` (0: no flag bits; 1: with an empty flag-bits message).
        pub fn new(version: u8, t0_us: u64) -> Self {
            let mut buf = MAGIC.to_vec();
            buf.push(version);
            buf.extend_from_slice(&t0_us.to_le_bytes());
            let mut w = ULogWriter { buf };
            if version >= 1 {
                w.msg(b'B', &[0u8; 40]);
            }
            w
        }

        pub fn msg(&mut self, ty: u8, body: &[u8]) {
            self.buf
                .extend_from_slice(&(body.len() as u16).to_le_bytes());
            self.buf.push(ty);
            self.buf.extend_from_slice(body);
        }

        /// A format "name:type field;…".
        pub fn format(&mut self, f: &str) {
            self.msg(b'F', f.as_bytes());
        }

        pub fn subscribe(&mut self, multi_id: u8, msg_id: u16, name: &str) {
            let mut b = vec![multi_id];
            b.extend_from_slice(&msg_id.to_le_bytes());
            b.extend_from_slice(name.as_bytes());
            self.msg(b'A', &b);
        }

        pub fn data(&mut self, msg_id: u16, payload: &[u8]) {
            let mut b = msg_id.to_le_bytes().to_vec();
            b.extend_from_slice(payload);
            self.msg(b'D', &b);
        }

        pub fn dropout(&mut self, ms: u16) {
            self.msg(b'O', &ms.to_le_bytes());
        }
    }
}
