//! ROS 1 bags (format 2.0, <http://wiki.ros.org/Bags/Format/2.0>): `sensor_msgs/Imu` topics,
//! in uncompressed, bz2 or lz4 chunks.
//!
//! The file is read record by record from the start (not through the index at its end), so a bag
//! whose index was never written (a recording that was killed) reads the same as a closed one.
//! It is streamed: what is held is the samples and a few chunks at a time (compressed chunks are
//! decompressed in parallel, [`BATCH_CHUNKS`] at a time, and parsed in file order), never the
//! file. Samples carry the message's `header.stamp` (the sensor's time); where every stamp of a
//! topic is zero (a driver that does not fill it in) the bag's receive time is used instead, with
//! a warning.

use super::LoadError;
use super::imu::{ByteResult, Bytes, ImuData, ImuSource, ImuStream, Stream};
use std::collections::BTreeMap;
use std::io::Read;
use std::path::Path;

pub const MAGIC: &[u8] = b"#ROSBAG V2.0\n";
/// md5sum of the `sensor_msgs/Imu` definition the decoder follows.
pub const IMU_MD5: &str = "6a62c6daae103f4ff57a132d6f95cec2";

const OP_MSG_DATA: u8 = 0x02;
const OP_CHUNK: u8 = 0x05;
const OP_CONNECTION: u8 = 0x07;

/// Compressed chunks decompressed together (in parallel) before they are parsed in order; with
/// rosbag's default chunk of 768 KiB this holds a few MB.
pub const BATCH_CHUNKS: usize = 16;

/// A decoded `sensor_msgs/Imu`: header stamp (ns), angular velocity, linear acceleration.
pub struct ImuMsg {
    pub stamp_ns: i64,
    pub gyro: [f64; 3],
    pub accel: [f64; 3],
}

/// Decodes a ROS 1-serialised `sensor_msgs/Imu` (also used for MCAP channels in `ros1` encoding).
pub fn decode_imu_ros1(data: &[u8]) -> ByteResult<ImuMsg> {
    let mut b = Bytes::new(data);
    let _seq = b.u32()?;
    let sec = b.u32()?;
    let nsec = b.u32()?;
    let flen = b.u32()? as usize;
    b.take(flen)?;
    let (gyro, accel) = imu_body(&mut b)?;
    Ok(ImuMsg {
        stamp_ns: sec as i64 * 1_000_000_000 + nsec as i64,
        gyro,
        accel,
    })
}

/// The part of `sensor_msgs/Imu` after the header, the same in ROS 1 and CDR (aligned): orientation
/// and its covariance (skipped), angular velocity, its covariance, linear acceleration, its
/// covariance.
pub(crate) fn imu_body(b: &mut Bytes) -> ByteResult<([f64; 3], [f64; 3])> {
    b.take(4 * 8 + 9 * 8)?;
    let gyro = b.f64_3()?;
    b.take(9 * 8)?;
    let accel = b.f64_3()?;
    b.take(9 * 8)?;
    Ok((gyro, accel))
}

/// The header fields of a record that the reader looks at (`name=value` entries, each prefixed
/// by its length), borrowed from the header: no allocation per record.
#[derive(Default)]
struct Fields<'a> {
    op: Option<u8>,
    conn: Option<&'a [u8]>,
    time: Option<&'a [u8]>,
    topic: Option<&'a [u8]>,
    compression: Option<&'a [u8]>,
    size: Option<&'a [u8]>,
    ty: Option<&'a [u8]>,
    md5sum: Option<&'a [u8]>,
}

fn header_fields(h: &[u8]) -> ByteResult<Fields<'_>> {
    let mut b = Bytes::new(h);
    let mut f = Fields::default();
    while b.remaining() > 0 {
        let len = b.u32()? as usize;
        let e = b.take(len)?;
        let eq = memchr::memchr(b'=', e).ok_or("header field without '='")?;
        let v = &e[eq + 1..];
        match &e[..eq] {
            b"op" => f.op = v.first().copied(),
            b"conn" => f.conn = Some(v),
            b"time" => f.time = Some(v),
            b"topic" => f.topic = Some(v),
            b"compression" => f.compression = Some(v),
            b"size" => f.size = Some(v),
            b"type" => f.ty = Some(v),
            b"md5sum" => f.md5sum = Some(v),
            _ => {}
        }
    }
    Ok(f)
}

fn field_u32(v: Option<&[u8]>, k: &str) -> ByteResult<u32> {
    let v = v.ok_or_else(|| format!("record without '{k}'"))?;
    Bytes::new(v).u32()
}

struct Conn {
    topic: String,
    /// the topic's slot in [`State::topics`]; None for a connection that is not `sensor_msgs/Imu`
    slot: Option<usize>,
}

/// One IMU topic's samples by header stamp, and the bag's record times while every stamp so far
/// is zero (a driver that fills none in; dropped at the first real stamp).
struct Topic {
    name: String,
    data: ImuData,
    record_ns: Vec<i64>,
    all_zero: bool,
}

#[derive(Default)]
struct State {
    conns: BTreeMap<u32, Conn>,
    topics: Vec<Topic>,
    md5_warning: Option<String>,
    cancel: Option<crate::core::cancel::Cancel>,
    /// records parsed so far (for the cancel check)
    seen: usize,
    /// the parse stopped at a cancel
    stopped: bool,
    /// chunk buffers parsed and free to be read into again
    spare: Vec<Vec<u8>>,
}

impl State {
    fn connection(&mut self, fields: &Fields, data: &[u8]) -> ByteResult<()> {
        let id = field_u32(fields.conn, "conn")?;
        let topic = fields
            .topic
            .map(|t| String::from_utf8_lossy(t).into_owned())
            .unwrap_or_default();
        let inner = header_fields(data)?;
        let is_imu = inner.ty == Some(b"sensor_msgs/Imu".as_slice());
        if is_imu
            && let Some(md5) = inner.md5sum
            && md5 != IMU_MD5.as_bytes()
            && md5 != b"*"
        {
            self.md5_warning = Some(format!(
                "topic {topic}: sensor_msgs/Imu md5sum {} differs from the standard {IMU_MD5}; decoded with the standard layout",
                String::from_utf8_lossy(md5)
            ));
        }
        let slot = is_imu.then(|| match self.topics.iter().position(|t| t.name == topic) {
            Some(i) => i,
            None => {
                self.topics.push(Topic {
                    name: topic.clone(),
                    data: ImuData::with(true, true),
                    record_ns: Vec::new(),
                    all_zero: true,
                });
                self.topics.len() - 1
            }
        });
        self.conns.insert(id, Conn { topic, slot });
        Ok(())
    }

    fn message(&mut self, fields: &Fields, data: &[u8]) -> ByteResult<()> {
        let id = field_u32(fields.conn, "conn")?;
        let Some(c) = self.conns.get(&id) else {
            return Err(format!("message on connection {id} before its definition"));
        };
        let Some(slot) = c.slot else {
            return Ok(());
        };
        let time = fields.time.ok_or("message record without 'time'")?;
        let mut tb = Bytes::new(time);
        let rec_ns = tb.u32()? as i64 * 1_000_000_000 + tb.u32()? as i64;
        let m = decode_imu_ros1(data)
            .map_err(|e| format!("topic {}: sensor_msgs/Imu: {e}", c.topic))?;
        let t = &mut self.topics[slot];
        t.data.push(m.stamp_ns, Some(m.gyro), Some(m.accel));
        if t.all_zero {
            if m.stamp_ns == 0 {
                t.record_ns.push(rec_ns);
            } else {
                t.all_zero = false;
                t.record_ns = Vec::new();
            }
        }
        Ok(())
    }

    /// One record count for the cancel check.
    fn tick(&mut self) -> Result<(), String> {
        self.seen += 1;
        if super::stop_at(self.seen, self.cancel.as_ref()) {
            self.stopped = true;
            return Err("cancelled".into());
        }
        Ok(())
    }

    /// Parses the records of a decompressed chunk.
    fn chunk_records(&mut self, buf: &[u8]) -> Result<(), String> {
        let mut b = Bytes::new(buf);
        while b.remaining() > 0 {
            self.tick()?;
            let at = b.pos;
            let rec = (|| -> ByteResult<()> {
                let hlen = b.u32()? as usize;
                let h = b.take(hlen)?;
                let dlen = b.u32()? as usize;
                let data = b.take(dlen)?;
                let fields = header_fields(h)?;
                match fields.op.ok_or("record without 'op'")? {
                    OP_CONNECTION => self.connection(&fields, data),
                    OP_MSG_DATA => self.message(&fields, data),
                    _ => Ok(()), // a chunk holds no chunk; anything else is not needed
                }
            })();
            rec.map_err(|e| format!("record at chunk offset {at}: {e}"))?;
        }
        Ok(())
    }
}

fn decompress(comp: &str, data: &[u8], size: usize) -> ByteResult<Vec<u8>> {
    // the declared size bounds the allocation: a corrupt field cannot ask for more than
    // a generous multiple of the compressed bytes
    let cap = size.min(data.len().saturating_mul(64).max(1 << 16));
    let mut out = Vec::with_capacity(cap);
    match comp {
        "bz2" => bzip2::read::BzDecoder::new(data)
            .take(size as u64)
            .read_to_end(&mut out)
            .map_err(|e| format!("bz2 chunk: {e}"))?,
        "lz4" => lz4::Decoder::new(data)
            .map_err(|e| format!("lz4 chunk: {e}"))?
            .take(size as u64)
            .read_to_end(&mut out)
            .map_err(|e| format!("lz4 chunk: {e}"))?,
        o => return Err(format!("unknown chunk compression '{o}'")),
    };
    if out.len() != size {
        return Err(format!(
            "{comp} chunk decompressed to {} bytes, its header says {size}",
            out.len()
        ));
    }
    Ok(out)
}

/// A chunk read but not yet parsed: where it starts, its compression, declared size and bytes.
struct Pending {
    at: u64,
    compression: String,
    size: usize,
    data: Vec<u8>,
}

/// Every `sensor_msgs/Imu` topic of a bag, with its samples, read from the file as a stream.
pub fn read(path: &Path) -> Result<Vec<ImuStream>, LoadError> {
    read_cancellable(path, None)
}

/// As [`read`], stopping every [`crate::core::cancel::CHECK_EVERY`] records once `cancel` is set.
pub fn read_cancellable(
    path: &Path,
    cancel: Option<&crate::core::cancel::Cancel>,
) -> Result<Vec<ImuStream>, LoadError> {
    let (r, len) = super::imu::open_stream(path)?;
    read_from(path, r, len, cancel)
}

/// A bag already in memory (tests, the fuzz target).
pub fn read_bytes(path: &Path, buf: &[u8]) -> Result<Vec<ImuStream>, LoadError> {
    read_bytes_cancellable(path, buf, None)
}

/// As [`read_bytes`], stopping every [`crate::core::cancel::CHECK_EVERY`] records once `cancel`
/// is set.
pub fn read_bytes_cancellable(
    path: &Path,
    buf: &[u8],
    cancel: Option<&crate::core::cancel::Cancel>,
) -> Result<Vec<ImuStream>, LoadError> {
    read_from(path, buf, buf.len() as u64, cancel)
}

/// The bag's records from `r` (`len` bytes), in order.
fn read_from<R: Read>(
    path: &Path,
    r: R,
    len: u64,
    cancel: Option<&crate::core::cancel::Cancel>,
) -> Result<Vec<ImuStream>, LoadError> {
    let mut src = Stream::new(r, len);
    let mut head = Vec::new();
    src.exact(&mut head, (MAGIC.len() as u64).min(len))
        .map_err(|e| LoadError::format(path, format!("ROS bag: {e}")))?;
    if head != MAGIC {
        let what = if head.starts_with(b"#ROSBAG V") {
            "a ROS bag of another version than 2.0 (only 2.0 is read; `rosbag fix` converts 1.2 bags)"
        } else {
            "not a ROS 1 bag (no '#ROSBAG V2.0' line)"
        };
        return Err(LoadError::format(path, what));
    }
    let mut st = State {
        cancel: cancel.cloned(),
        ..Default::default()
    };
    st.records(&mut src).map_err(|e| {
        if st.stopped {
            LoadError::cancelled(path)
        } else {
            LoadError::format(path, format!("ROS bag: {e}"))
        }
    })?;
    let mut topics = std::mem::take(&mut st.topics);
    topics.sort_by(|a, b| a.name.cmp(&b.name));
    let mut out = Vec::new();
    for t in topics {
        let Topic {
            name: topic,
            mut data,
            record_ns,
            all_zero,
        } = t;
        if data.t_ns.is_empty() {
            continue;
        }
        let mut clock = "header.stamp (the sensor's time)".to_string();
        if all_zero {
            data.t_ns = record_ns;
            clock = "bag receive time (every header.stamp is zero)".into();
            data.warnings.push(format!(
                "{topic}: every header.stamp is zero; using the bag's receive times, which carry transport jitter"
            ));
        }
        if let Some(w) = &st.md5_warning {
            data.warnings.push(w.clone());
        }
        out.push(ImuStream::new(
            ImuSource::new(
                topic,
                super::imu::SourceFormat::RosBag,
                "sensor_msgs/Imu".into(),
                clock,
                None,
            ),
            data,
        ));
    }
    Ok(out)
}

/// Why a top-level record failed: the record itself (its byte offset is added), or a chunk
/// parsed on the way, whose message already says where (or the cancel).
enum Failure {
    Record(String),
    Located(String),
}

impl From<String> for Failure {
    fn from(e: String) -> Self {
        Failure::Record(e)
    }
}

impl From<&str> for Failure {
    fn from(e: &str) -> Self {
        Failure::Record(e.into())
    }
}

impl State {
    /// The file's records after the magic line. Chunks wait in a batch of [`BATCH_CHUNKS`]; a
    /// record outside any chunk (a connection, a message) first empties the batch, so
    /// everything is parsed in file order.
    fn records<R: Read>(&mut self, src: &mut Stream<R>) -> Result<(), String> {
        let mut header = Vec::new();
        let mut data = Vec::new();
        let mut batch: Vec<Pending> = Vec::new();
        while src.left() > 0 {
            self.tick()?;
            let at = src.pos;
            let rec = (|| -> Result<(), Failure> {
                let hlen = src.u32()?;
                src.exact(&mut header, hlen as u64)?;
                let dlen = src.u32()? as u64;
                let fields = header_fields(&header)?;
                match fields.op.ok_or("record without 'op'")? {
                    op @ (OP_CONNECTION | OP_MSG_DATA) => {
                        self.flush(&mut batch).map_err(Failure::Located)?;
                        src.exact(&mut data, dlen)?;
                        Ok(if op == OP_CONNECTION {
                            self.connection(&fields, &data)
                        } else {
                            self.message(&fields, &data)
                        }?)
                    }
                    OP_CHUNK => {
                        let compression = fields
                            .compression
                            .map(|c| String::from_utf8_lossy(c).into_owned())
                            .unwrap_or_else(|| "none".into());
                        let size = field_u32(fields.size, "size")? as usize;
                        let mut bytes = self.spare.pop().unwrap_or_default();
                        src.exact(&mut bytes, dlen)?;
                        batch.push(Pending {
                            at,
                            compression,
                            size,
                            data: bytes,
                        });
                        if batch.len() >= BATCH_CHUNKS {
                            self.flush(&mut batch).map_err(Failure::Located)?;
                        }
                        Ok(())
                    }
                    _ => Ok(src.skip(dlen)?), // bag header, index data, chunk info
                }
            })();
            rec.map_err(|e| match e {
                Failure::Record(e) => format!("record at byte {at}: {e}"),
                Failure::Located(e) => e,
            })?;
        }
        self.flush(&mut batch)
    }

    /// Decompresses the waiting chunks in parallel and parses them in order.
    fn flush(&mut self, batch: &mut Vec<Pending>) -> Result<(), String> {
        use rayon::prelude::*;
        let inner: Vec<ByteResult<std::borrow::Cow<[u8]>>> = batch
            .par_iter()
            .map(|p| {
                if p.compression == "none" {
                    if p.data.len() != p.size {
                        return Err(format!(
                            "uncompressed chunk of {} bytes, its header says {}",
                            p.data.len(),
                            p.size
                        ));
                    }
                    Ok(std::borrow::Cow::Borrowed(p.data.as_slice()))
                } else {
                    decompress(&p.compression, &p.data, p.size).map(std::borrow::Cow::Owned)
                }
            })
            .collect();
        for (p, inner) in batch.iter().zip(inner) {
            let at = p.at;
            inner.and_then(|b| self.chunk_records(&b)).map_err(|e| {
                if self.stopped {
                    e
                } else {
                    format!("in the chunk at byte {at}: {e}")
                }
            })?;
        }
        self.spare.extend(batch.drain(..).map(|p| p.data));
        Ok(())
    }
}

/// Writing bags, for tests and examples: a minimal ROS 1 bag writer (no index; readers that scan
/// records, like this one and `rosbag reindex`, accept it).
pub mod write {
    use super::*;

    fn field(out: &mut Vec<u8>, name: &str, value: &[u8]) {
        out.extend_from_slice(&((name.len() + 1 + value.len()) as u32).to_le_bytes());
        out.extend_from_slice(name.as_bytes());
        out.push(b'=');
        out.extend_from_slice(value);
    }

    fn record(out: &mut Vec<u8>, fields: &[(&str, Vec<u8>)], data: &[u8]) {
        let mut h = Vec::new();
        for (n, v) in fields {
            field(&mut h, n, v);
        }
        out.extend_from_slice(&(h.len() as u32).to_le_bytes());
        out.extend_from_slice(&h);
        out.extend_from_slice(&(data.len() as u32).to_le_bytes());
        out.extend_from_slice(data);
    }

    /// A ROS 1-serialised `sensor_msgs/Imu`.
    pub fn imu_ros1(seq: u32, stamp_ns: i64, gyro: [f64; 3], accel: [f64; 3]) -> Vec<u8> {
        let mut m = Vec::new();
        m.extend_from_slice(&seq.to_le_bytes());
        m.extend_from_slice(&((stamp_ns / 1_000_000_000) as u32).to_le_bytes());
        m.extend_from_slice(&((stamp_ns % 1_000_000_000) as u32).to_le_bytes());
        let frame = b"imu_link";
        m.extend_from_slice(&(frame.len() as u32).to_le_bytes());
        m.extend_from_slice(frame);
        imu_body(&mut m, gyro, accel);
        m
    }

    /// Writes what [`super::imu_body`] reads: identity orientation, zero covariances.
    pub(crate) fn imu_body(m: &mut Vec<u8>, gyro: [f64; 3], accel: [f64; 3]) {
        let mut f = |v: f64| m.extend_from_slice(&v.to_le_bytes());
        [0.0, 0.0, 0.0, 1.0].into_iter().for_each(&mut f);
        (0..9).for_each(|_| f(0.0));
        gyro.into_iter().for_each(&mut f);
        (0..9).for_each(|_| f(0.0));
        accel.into_iter().for_each(&mut f);
        (0..9).for_each(|_| f(0.0));
    }

    /// A message to write: topic, receive time (ns), serialised data.
    pub struct Msg {
        pub topic: String,
        pub msg_type: String,
        pub time_ns: i64,
        pub data: Vec<u8>,
    }

    /// A bag with the messages in chunks of `per_chunk`, compressed with `compression`
    /// ("none", "bz2" or "lz4").
    pub fn bag(msgs: &[Msg], per_chunk: usize, compression: &str) -> std::io::Result<Vec<u8>> {
        let mut out = MAGIC.to_vec();
        let mut topics: Vec<(String, String)> = Vec::new();
        for m in msgs {
            if !topics.iter().any(|(t, _)| *t == m.topic) {
                topics.push((m.topic.clone(), m.msg_type.clone()));
            }
        }
        let conn_rec = |out: &mut Vec<u8>, id: u32, topic: &str, ty: &str| {
            let mut d = Vec::new();
            field(&mut d, "topic", topic.as_bytes());
            field(&mut d, "type", ty.as_bytes());
            let md5 = if ty == "sensor_msgs/Imu" {
                IMU_MD5
            } else {
                "*"
            };
            field(&mut d, "md5sum", md5.as_bytes());
            record(
                out,
                &[
                    ("op", vec![OP_CONNECTION]),
                    ("conn", id.to_le_bytes().to_vec()),
                    ("topic", topic.as_bytes().to_vec()),
                ],
                &d,
            );
        };
        // bag header record, padded to 4096 bytes as rosbag does
        let hdr_fields = [
            ("op", vec![0x03]),
            ("index_pos", 0u64.to_le_bytes().to_vec()),
            ("conn_count", (topics.len() as u32).to_le_bytes().to_vec()),
            ("chunk_count", 0u32.to_le_bytes().to_vec()),
        ];
        let mut hdr = Vec::new();
        record(&mut hdr, &hdr_fields, &[]);
        let pad = vec![b' '; 4096usize.saturating_sub(hdr.len())];
        hdr.clear();
        record(&mut hdr, &hdr_fields, &pad);
        out.extend_from_slice(&hdr);
        let mut first = true;
        for chunk in msgs.chunks(per_chunk.max(1)) {
            let mut inner = Vec::new();
            if first {
                for (i, (t, ty)) in topics.iter().enumerate() {
                    conn_rec(&mut inner, i as u32, t, ty);
                }
                first = false;
            }
            for m in chunk {
                let id = topics.iter().position(|(t, _)| *t == m.topic).unwrap_or(0) as u32;
                let mut time = ((m.time_ns / 1_000_000_000) as u32).to_le_bytes().to_vec();
                time.extend_from_slice(&((m.time_ns % 1_000_000_000) as u32).to_le_bytes());
                record(
                    &mut inner,
                    &[
                        ("op", vec![OP_MSG_DATA]),
                        ("conn", id.to_le_bytes().to_vec()),
                        ("time", time),
                    ],
                    &m.data,
                );
            }
            let data = match compression {
                "bz2" => {
                    let mut e =
                        bzip2::write::BzEncoder::new(Vec::new(), bzip2::Compression::best());
                    std::io::Write::write_all(&mut e, &inner)?;
                    e.finish()?
                }
                "lz4" => {
                    let mut e = lz4::EncoderBuilder::new().build(Vec::new())?;
                    std::io::Write::write_all(&mut e, &inner)?;
                    let (v, r) = e.finish();
                    r?;
                    v
                }
                _ => inner.clone(),
            };
            record(
                &mut out,
                &[
                    ("op", vec![OP_CHUNK]),
                    ("compression", compression.as_bytes().to_vec()),
                    ("size", (inner.len() as u32).to_le_bytes().to_vec()),
                ],
                &data,
            );
        }
        // connection records after the chunks, as rosbag writes them with the index
        for (i, (t, ty)) in topics.iter().enumerate() {
            conn_rec(&mut out, i as u32, t, ty);
        }
        Ok(out)
    }
}
