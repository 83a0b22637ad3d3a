//! MCAP files (<https://mcap.dev>; uncompressed, zstd and lz4 chunks): `sensor_msgs/msg/Imu`
//! channels in CDR (ROS 2), and `sensor_msgs/Imu` in `ros1` encoding.
//!
//! The data section is parsed here, record by record from the start, as a stream: what is held
//! is the samples and a batch of chunks (inflated in parallel, parsed in file order), never the
//! file. Every length is checked against what is left of the file or chunk before anything is
//! allocated for it, and a chunk may not claim more than half the memory available or 1000× its
//! compressed size (the `mcap` crate, which this reader replaced, allocated 2.8·10¹⁴ bytes for a
//! damaged chunk size, overflowed on a record running past its chunk and sliced out of bounds on
//! a short attachment: cases kept in tests/imu_formats.rs). Summary, index, attachment and
//! metadata records are passed over; CRCs are not checked. The `mcap` crate writes the tests'
//! files ([`write`]).
//!
//! Samples carry the message's `header.stamp` (the sensor's time), not the MCAP `log_time` (when
//! the recorder received it; the two can differ by seconds). Where every stamp of a channel is
//! zero, `log_time` is used, with a warning.

use super::LoadError;
use super::imu::{ByteResult, Bytes, ImuData, ImuSource, ImuStream};
use super::rosbag::{ImuMsg, decode_imu_ros1, imu_body};
use std::collections::BTreeMap;
use std::path::Path;

/// Decodes a CDR-serialised ROS 2 `sensor_msgs/msg/Imu` (little-endian plain CDR, as every
/// ROS 2 middleware writes it). Alignment counts from the end of the 4-byte encapsulation header.
pub fn decode_imu_cdr(data: &[u8]) -> ByteResult<ImuMsg> {
    let mut b = Bytes::new(data);
    let enc = b.take(4)?;
    match enc[1] {
        0x01 => {}
        0x00 => return Err("big-endian CDR is not supported".into()),
        k => return Err(format!("CDR encapsulation kind {k} is not plain CDR")),
    }
    let origin = 4;
    let sec = b.i32()?;
    let nsec = b.u32()?;
    let flen = b.u32()? as usize;
    b.take(flen)?;
    b.align(origin, 8)?;
    let (gyro, accel) = imu_body(&mut b)?;
    Ok(ImuMsg {
        stamp_ns: sec as i64 * 1_000_000_000 + nsec as i64,
        gyro,
        accel,
    })
}

/// Every IMU channel of an MCAP file, with its samples, read from the file as a stream.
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

/// An MCAP file already in memory (tests, the fuzz target).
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

const MAGIC: &[u8] = b"\x89MCAP0\r\n";
const OP_FOOTER: u8 = 0x02;
const OP_SCHEMA: u8 = 0x03;
const OP_CHANNEL: u8 = 0x04;
const OP_MESSAGE: u8 = 0x05;
const OP_CHUNK: u8 = 0x06;
const OP_DATA_END: u8 = 0x0F;

/// A string field: u32 length, then UTF-8 bytes.
fn string<'a>(b: &mut Bytes<'a>) -> ByteResult<std::borrow::Cow<'a, str>> {
    let n = b.u32()? as usize;
    Ok(String::from_utf8_lossy(b.take(n)?))
}

/// A channel as its record defines it, with its topic's slot when it holds IMU messages.
struct Channel {
    topic: String,
    schema: String,
    slot: Option<usize>,
}

/// One IMU topic's samples by header stamp, and the MCAP log times while every stamp so far is
/// zero (dropped at the first real stamp).
struct Topic {
    name: String,
    ty: String,
    encoding: String,
    data: ImuData,
    log_ns: Vec<i64>,
    all_zero: bool,
}

#[derive(Default)]
struct State {
    schemas: BTreeMap<u16, String>,
    channels: BTreeMap<u16, Channel>,
    topics: Vec<Topic>,
    /// messages seen (IMU or not)
    messages: usize,
    cancel: Option<crate::core::cancel::Cancel>,
    stopped: bool,
    /// half the memory available: no chunk may claim more
    avail: u64,
    /// chunk buffers parsed and free to be read into again
    spare: Vec<Vec<u8>>,
}

/// A chunk read but not yet parsed: where it starts, its compression, declared size and the
/// bytes of its records.
struct Pending {
    at: u64,
    compression: String,
    size: u64,
    /// the chunk record's body; its records are `body[records.0..records.1]`
    body: Vec<u8>,
    records: (usize, usize),
}

impl Pending {
    fn records(&self) -> &[u8] {
        &self.body[self.records.0..self.records.1]
    }
}

impl State {
    fn schema(&mut self, body: &[u8]) -> ByteResult<()> {
        let mut b = Bytes::new(body);
        let id = b.u16()?;
        let name = string(&mut b)?.into_owned();
        self.schemas.insert(id, name);
        Ok(())
    }

    fn channel(&mut self, body: &[u8]) -> ByteResult<()> {
        let mut b = Bytes::new(body);
        let id = b.u16()?;
        let schema_id = b.u16()?;
        let topic = string(&mut b)?.into_owned();
        let encoding = string(&mut b)?.into_owned();
        let schema = self.schemas.get(&schema_id).cloned().unwrap_or_default();
        let imu = matches!(
            (schema.as_str(), encoding.as_str()),
            ("sensor_msgs/msg/Imu", "cdr") | ("sensor_msgs/Imu", "ros1")
        );
        let slot = imu.then(|| {
            match self
                .topics
                .iter()
                .position(|t| t.name == topic && t.ty == schema && t.encoding == encoding)
            {
                Some(i) => i,
                None => {
                    self.topics.push(Topic {
                        name: topic.clone(),
                        ty: schema.clone(),
                        encoding,
                        data: ImuData::with(true, true),
                        log_ns: Vec::new(),
                        all_zero: true,
                    });
                    self.topics.len() - 1
                }
            }
        });
        self.channels.insert(
            id,
            Channel {
                topic,
                schema,
                slot,
            },
        );
        Ok(())
    }

    fn message(&mut self, body: &[u8]) -> ByteResult<()> {
        let i = self.messages;
        self.messages += 1;
        if super::stop_at(self.messages, self.cancel.as_ref()) {
            self.stopped = true;
            return Err("cancelled".into());
        }
        let mut b = Bytes::new(body);
        let id = b.u16()?;
        let _sequence = b.u32()?;
        let log_time = b.u64()?;
        let _publish_time = b.u64()?;
        let data = &body[b.pos..];
        let Some(c) = self.channels.get(&id) else {
            return Err(format!("message {i} on channel {id} before its definition"));
        };
        let Some(slot) = c.slot else {
            return Ok(());
        };
        let t = &mut self.topics[slot];
        let m = if t.encoding == "cdr" {
            decode_imu_cdr(data)
        } else {
            decode_imu_ros1(data)
        }
        .map_err(|e| format!("topic {}, message {i}: {}: {e}", c.topic, c.schema))?;
        t.data.push(m.stamp_ns, Some(m.gyro), Some(m.accel));
        if t.all_zero {
            if m.stamp_ns == 0 {
                t.log_ns.push(log_time as i64);
            } else {
                t.all_zero = false;
                t.log_ns = Vec::new();
            }
        }
        Ok(())
    }

    /// A schema, channel or message record (at the top level or in a chunk).
    fn record(&mut self, op: u8, body: &[u8]) -> ByteResult<()> {
        match op {
            OP_SCHEMA => self.schema(body),
            OP_CHANNEL => self.channel(body),
            OP_MESSAGE => self.message(body),
            _ => Ok(()),
        }
    }

    /// The records of a chunk once decompressed: schemas, channels and messages only, each
    /// within the chunk.
    fn chunk_records(&mut self, inner: &[u8]) -> ByteResult<()> {
        let mut r = Bytes::new(inner);
        while r.remaining() > 0 {
            let op = r.u8()?;
            if !matches!(op, OP_SCHEMA..=OP_MESSAGE) {
                return Err(format!("record type 0x{op:02x} inside a chunk"));
            }
            let len = r.u64()?;
            let body = r
                .take(len.min(usize::MAX as u64) as usize)
                .map_err(|_| "a record overruns the chunk".to_string())?;
            self.record(op, body)?;
        }
        Ok(())
    }

    /// A chunk's header, its records' bytes left in the body.
    fn chunk(&self, at: u64, body: Vec<u8>) -> ByteResult<Pending> {
        let mut c = Bytes::new(&body);
        c.u64()?;
        c.u64()?;
        let size = c.u64()?;
        c.u32()?;
        let compression = string(&mut c)?.into_owned();
        let rlen = c.u64()?;
        let start = c.pos;
        c.take(rlen.min(usize::MAX as u64) as usize)?;
        let limit = self.avail.min(rlen.saturating_mul(1000).max(1 << 24));
        if size > limit {
            return Err(format!(
                "claims {size} bytes uncompressed from {rlen} compressed"
            ));
        }
        Ok(Pending {
            at,
            compression,
            size,
            records: (start, start + rlen as usize),
            body,
        })
    }

    /// Decompresses the waiting chunks in parallel and parses them in order.
    fn flush(&mut self, batch: &mut Vec<Pending>) -> Result<(), String> {
        use rayon::prelude::*;
        let inner: Vec<ByteResult<std::borrow::Cow<[u8]>>> =
            batch.par_iter().map(decompress).collect();
        for (p, inner) in batch.iter().zip(inner) {
            let at = p.at;
            inner.and_then(|b| self.chunk_records(&b)).map_err(|e| {
                if self.stopped {
                    e
                } else {
                    format!("the chunk at byte {at}: {e}: the file is damaged")
                }
            })?;
        }
        self.spare.extend(batch.drain(..).map(|p| p.body));
        Ok(())
    }
}

/// A chunk's records, decompressed and checked against the size its header declares.
fn decompress(p: &Pending) -> ByteResult<std::borrow::Cow<'_, [u8]>> {
    use std::io::Read;
    let size = p.size as usize;
    let inner: std::borrow::Cow<[u8]> = match p.compression.as_str() {
        "" => p.records().into(),
        "zstd" => zstd::bulk::decompress(p.records(), size)
            .map_err(|e| format!("zstd: {e}"))?
            .into(),
        "lz4" => {
            let mut out = Vec::with_capacity(size);
            lz4::Decoder::new(p.records())
                .map_err(|e| format!("lz4: {e}"))?
                .take(size as u64)
                .read_to_end(&mut out)
                .map_err(|e| format!("lz4: {e}"))?;
            out.into()
        }
        o => return Err(format!("unknown compression '{o}'")),
    };
    if inner.len() != size {
        return Err(format!(
            "decompresses to {} bytes, its header says {size}",
            inner.len()
        ));
    }
    Ok(inner)
}

/// The file's data section from `r` (`len` bytes), in order, to the data end or footer record;
/// attachments, metadata, indexes and the summary are passed over. Chunks wait in a batch of
/// [`super::rosbag::BATCH_CHUNKS`]; a record outside any chunk first empties the batch.
fn read_from<R: std::io::Read>(
    path: &Path,
    r: R,
    len: u64,
    cancel: Option<&crate::core::cancel::Cancel>,
) -> Result<Vec<ImuStream>, LoadError> {
    let err = |m: String| LoadError::format(path, format!("MCAP: {m}"));
    let mut src = super::imu::Stream::new(r, len);
    let mut head = Vec::new();
    src.exact(&mut head, (MAGIC.len() as u64).min(len))
        .map_err(&err)?;
    if head != MAGIC {
        return Err(err("not an MCAP file (no MCAP magic)".into()));
    }
    let mut st = State {
        cancel: cancel.cloned(),
        avail: super::available_memory().unwrap_or(u64::MAX) / 2,
        ..Default::default()
    };
    let mut batch: Vec<Pending> = Vec::new();
    let mut body = Vec::new();
    let result = (|| -> Result<(), String> {
        while src.left() > 0 {
            let at = src.pos;
            if src.left() < 9 {
                let mut tail = Vec::new();
                src.exact(&mut tail, src.left())?;
                if MAGIC.starts_with(&tail) {
                    break; // the end magic
                }
                return Err(format!("truncated record at byte {at}"));
            }
            let [op] = src.array::<1>()?;
            let len = u64::from_le_bytes(src.array::<8>()?);
            if len > src.left() {
                return Err(format!(
                    "the record at byte {at} ({len} bytes) runs past the end of the file: truncated or damaged"
                ));
            }
            match op {
                OP_FOOTER | OP_DATA_END => break, // the data section is over
                OP_CHUNK => {
                    let mut bytes = st.spare.pop().unwrap_or_default();
                    src.exact(&mut bytes, len)?;
                    let p = st
                        .chunk(at, bytes)
                        .map_err(|e| format!("the chunk at byte {at}: {e}: the file is damaged"))?;
                    batch.push(p);
                    if batch.len() >= super::rosbag::BATCH_CHUNKS {
                        st.flush(&mut batch)?;
                    }
                }
                OP_SCHEMA | OP_CHANNEL | OP_MESSAGE => {
                    st.flush(&mut batch)?;
                    src.exact(&mut body, len)?;
                    st.record(op, &body)
                        .map_err(|e| format!("the record at byte {at}: {e}"))?;
                }
                _ => src.skip(len)?, // header, attachments, metadata, indexes, statistics
            }
        }
        st.flush(&mut batch)
    })();
    if let Err(e) = result {
        return Err(if st.stopped {
            LoadError::cancelled(path)
        } else {
            err(e)
        });
    }
    let mut out = Vec::new();
    let mut topics = std::mem::take(&mut st.topics);
    topics.sort_by(|a, b| a.name.cmp(&b.name));
    for t in topics {
        let Topic {
            name: topic,
            ty,
            encoding,
            mut data,
            log_ns,
            all_zero,
        } = t;
        if data.t_ns.is_empty() {
            continue;
        }
        let mut clock = "header.stamp (the sensor's time; not the MCAP log_time)".to_string();
        if all_zero {
            data.t_ns = log_ns;
            clock = "MCAP log_time (every header.stamp is zero)".into();
            data.warnings.push(format!(
                "{topic}: every header.stamp is zero; using the MCAP log times, which carry transport jitter"
            ));
        }
        out.push(ImuStream::new(
            ImuSource::new(
                topic,
                super::imu::SourceFormat::Mcap { encoding },
                ty,
                clock,
                None,
            ),
            data,
        ));
    }
    Ok(out)
}

/// Writing MCAP files, for tests: CDR `sensor_msgs/msg/Imu` messages with the `mcap` crate.
pub mod write {
    /// A CDR-serialised `sensor_msgs/msg/Imu` with frame id `frame`.
    pub fn imu_cdr(stamp_ns: i64, frame: &str, gyro: [f64; 3], accel: [f64; 3]) -> Vec<u8> {
        let mut m = vec![0u8, 1, 0, 0];
        m.extend_from_slice(&((stamp_ns.div_euclid(1_000_000_000)) as i32).to_le_bytes());
        m.extend_from_slice(&((stamp_ns.rem_euclid(1_000_000_000)) as u32).to_le_bytes());
        m.extend_from_slice(&((frame.len() + 1) as u32).to_le_bytes());
        m.extend_from_slice(frame.as_bytes());
        m.push(0);
        while (m.len() - 4) % 8 != 0 {
            m.push(0);
        }
        crate::core::log::rosbag::write::imu_body(&mut m, gyro, accel);
        m
    }

    /// Compression of the chunks.
    #[derive(Debug, Clone, Copy)]
    pub enum Chunks {
        None,
        Zstd,
        Lz4,
    }

    /// An MCAP file with one `sensor_msgs/msg/Imu` channel on `topic`: (log time, stamp, gyro,
    /// accel) per message.
    pub fn mcap(
        topic: &str,
        msgs: &[(u64, i64, [f64; 3], [f64; 3])],
        chunks: Chunks,
    ) -> ::mcap::McapResult<Vec<u8>> {
        let comp = match chunks {
            Chunks::None => None,
            Chunks::Zstd => Some(::mcap::Compression::Zstd),
            Chunks::Lz4 => Some(::mcap::Compression::Lz4),
        };
        let mut w = ::mcap::WriteOptions::new()
            .compression(comp)
            .profile("ros2")
            .chunk_size(Some(4096))
            .create(std::io::Cursor::new(Vec::new()))?;
        let schema = w.add_schema(
            "sensor_msgs/msg/Imu",
            "ros2msg",
            b"std_msgs/Header header\ngeometry_msgs/Quaternion orientation\nfloat64[9] orientation_covariance\ngeometry_msgs/Vector3 angular_velocity\nfloat64[9] angular_velocity_covariance\ngeometry_msgs/Vector3 linear_acceleration\nfloat64[9] linear_acceleration_covariance\n",
        )?;
        let ch = w.add_channel(schema, topic, "cdr", &Default::default())?;
        for (i, (log_time, stamp, g, a)) in msgs.iter().enumerate() {
            w.write_to_known_channel(
                &::mcap::records::MessageHeader {
                    channel_id: ch,
                    sequence: i as u32,
                    log_time: *log_time,
                    publish_time: *log_time,
                },
                &imu_cdr(*stamp, "imu_link", *g, *a),
            )?;
        }
        w.finish()?;
        Ok(w.into_inner().into_inner())
    }
}
