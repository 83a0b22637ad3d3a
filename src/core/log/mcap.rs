//! MCAP files (<https://mcap.dev>) through the `mcap` crate (uncompressed, zstd and lz4 chunks):
//! `sensor_msgs/msg/Imu` channels in CDR (ROS 2), and `sensor_msgs/Imu` in `ros1` encoding.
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

/// Every IMU channel of an MCAP file, with its samples.
pub fn read(path: &Path) -> Result<Vec<ImuStream>, LoadError> {
    let buf = super::imu::read_file(path)?;
    read_bytes(path, &buf)
}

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
    // The mcap crate (0.26) can panic on some damaged files (an arithmetic overflow when a record
    // overruns its chunk, found by tests/imu_formats.rs); a damaged file must be an error here.
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        read_inner(path, buf, cancel)
    }))
    .unwrap_or_else(|_| {
        Err(LoadError::format(
            path,
            "MCAP: the file is damaged (its records overrun their chunks); the mcap reader stopped",
        ))
    })
}

/// The records the messages need (header, schemas, channels, messages, chunks), each checked,
/// copied into a minimal MCAP file for the mcap crate; attachments, metadata, indexes and the
/// summary are left out. Found by fuzzing: the crate allocated 2.8·10¹⁴ bytes for a damaged chunk
/// size, overflowed on a record running past its chunk and sliced out of bounds on a short
/// attachment; none of those reach it now.
fn sanitize(path: &Path, buf: &[u8]) -> Result<Vec<u8>, LoadError> {
    const MAGIC: &[u8] = b"\x89MCAP0\r\n";
    let err = |m: String| LoadError::format(path, format!("MCAP: {m}"));
    if !buf.starts_with(MAGIC) {
        return Err(err("not an MCAP file (no MCAP magic)".into()));
    }
    let avail = super::available_memory().unwrap_or(u64::MAX);
    let mut out = MAGIC.to_vec();
    let mut b = Bytes::new(buf);
    b.pos = MAGIC.len();
    while b.remaining() > 0 {
        let at = b.pos;
        if b.remaining() < 9 {
            if buf[at..].starts_with(&MAGIC[..b.remaining().min(MAGIC.len())]) {
                break; // the end magic
            }
            return Err(err(format!("truncated record at byte {at}")));
        }
        let op = b.u8().map_err(&err)?;
        let len = b.u64().map_err(&err)?;
        let Ok(body) = b.take(len.min(usize::MAX as u64) as usize) else {
            return Err(err(format!(
                "the record at byte {at} ({len} bytes) runs past the end of the file: truncated or damaged"
            )));
        };
        match op {
            0x02 | 0x0F => break, // footer, data end: the data section is over
            0x06 => check_chunk(body, avail)
                .map_err(|e| err(format!("the chunk at byte {at}: {e}: the file is damaged")))?,
            0x01 | 0x03 | 0x04 | 0x05 => {}
            _ => continue, // attachments, metadata, indexes, statistics: not needed
        }
        out.extend_from_slice(&buf[at..b.pos]);
    }
    // data end (crc 0: not checked), footer (no summary), end magic
    out.push(0x0F);
    out.extend_from_slice(&4u64.to_le_bytes());
    out.extend_from_slice(&0u32.to_le_bytes());
    out.push(0x02);
    out.extend_from_slice(&20u64.to_le_bytes());
    out.extend_from_slice(&[0u8; 20]);
    out.extend_from_slice(MAGIC);
    Ok(out)
}

/// One chunk: its declared size within reason, its content decompressing to that size, and every
/// record inside it within the chunk.
fn check_chunk(body: &[u8], avail: u64) -> ByteResult<()> {
    use std::io::Read;
    let mut c = Bytes::new(body);
    c.u64()?;
    c.u64()?;
    let size = c.u64()?;
    c.u32()?;
    let clen = c.u32()? as usize;
    let comp = String::from_utf8_lossy(c.take(clen)?).into_owned();
    let rlen = c.u64()?;
    let records = c.take(rlen.min(usize::MAX as u64) as usize)?;
    let limit = (avail / 2).min((records.len() as u64).saturating_mul(1000).max(1 << 24));
    if size > limit {
        return Err(format!(
            "claims {size} bytes uncompressed from {} compressed",
            records.len()
        ));
    }
    let size = size as usize;
    let inner: std::borrow::Cow<[u8]> = match comp.as_str() {
        "" => records.into(),
        "zstd" => zstd::bulk::decompress(records, size)
            .map_err(|e| format!("zstd: {e}"))?
            .into(),
        "lz4" => {
            let mut out = Vec::with_capacity(size);
            lz4::Decoder::new(records)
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
    let mut r = Bytes::new(&inner);
    while r.remaining() > 0 {
        let op = r.u8()?;
        if !matches!(op, 0x03..=0x05) {
            return Err(format!("record type 0x{op:02x} inside a chunk"));
        }
        let len = r.u64()?;
        r.take(len.min(usize::MAX as u64) as usize)
            .map_err(|_| "a record overruns the chunk".to_string())?;
    }
    Ok(())
}

fn read_inner(
    path: &Path,
    buf: &[u8],
    cancel: Option<&crate::core::cancel::Cancel>,
) -> Result<Vec<ImuStream>, LoadError> {
    let clean = sanitize(path, buf)?;
    let stream = ::mcap::MessageStream::new(&clean)
        .map_err(|e| LoadError::format(path, format!("MCAP: {e}")))?;
    // per topic: data, log times, type, encoding
    let mut topics: BTreeMap<String, (ImuData, Vec<i64>, String, String)> = BTreeMap::new();
    for (i, m) in stream.enumerate() {
        if super::stop_at(i + 1, cancel) {
            return Err(LoadError::cancelled(path));
        }
        let m = m.map_err(|e| LoadError::format(path, format!("MCAP, message {i}: {e}")))?;
        let schema = m
            .channel
            .schema
            .as_ref()
            .map(|s| s.name.as_str())
            .unwrap_or("");
        let enc = m.channel.message_encoding.as_str();
        let decoded = match (schema, enc) {
            ("sensor_msgs/msg/Imu", "cdr") => decode_imu_cdr(&m.data),
            ("sensor_msgs/Imu", "ros1") => decode_imu_ros1(&m.data),
            _ => continue,
        }
        .map_err(|e| {
            LoadError::format(
                path,
                format!(
                    "MCAP, topic {}, message {i}: {schema}: {e}",
                    m.channel.topic
                ),
            )
        })?;
        let e = topics.entry(m.channel.topic.clone()).or_insert_with(|| {
            (
                ImuData::with(true, true),
                Vec::new(),
                schema.to_string(),
                enc.to_string(),
            )
        });
        e.0.push(decoded.stamp_ns, Some(decoded.gyro), Some(decoded.accel));
        e.1.push(m.log_time as i64);
    }
    let mut out = Vec::new();
    for (topic, (mut data, log_times, ty, enc)) in topics {
        let mut clock = "header.stamp (the sensor's time; not the MCAP log_time)".to_string();
        if data.t_ns.iter().all(|t| *t == 0) {
            data.t_ns = log_times;
            clock = "MCAP log_time (every header.stamp is zero)".into();
            data.warnings.push(format!(
                "{topic}: every header.stamp is zero; using the MCAP log times, which carry transport jitter"
            ));
        }
        out.push(ImuStream::new(
            ImuSource::new(
                topic,
                super::imu::SourceFormat::Mcap {
                    encoding: enc.to_string(),
                },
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
