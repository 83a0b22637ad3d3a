#![allow(clippy::unwrap_used)]
//! ROS 1 bags, MCAP and PX4 ULog: files this project writes (every compression and ULog file
//! version), files no one on the project wrote (../shared/formats, checked against the values
//! their own tools read, EXPECTED_IMU_SAMPLES.json; skipped with a note where absent), and the
//! errors of broken files.

use gyrolab::core::log::imu::ImuStream;
use gyrolab::core::log::mcap::write::{Chunks, mcap};
use gyrolab::core::log::rosbag::write::{Msg, bag, imu_ros1};
use gyrolab::core::log::ulog::write::ULogWriter;
use gyrolab::core::log::{self, ChannelSel, ColumnSel, LoadOptions};
use gyrolab::core::units::Unit;
use std::path::{Path, PathBuf};

fn tmp(name: &str, bytes: &[u8]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gyrolab-imu-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

/// A deterministic IMU signal: sample i of axis k.
fn val(i: usize, k: usize) -> f64 {
    ((i * 7 + k * 13) % 101) as f64 * 1e-3 - 0.05 + k as f64
}

fn gyro(i: usize) -> [f64; 3] {
    [val(i, 0), val(i, 1), val(i, 2)]
}
fn accel(i: usize) -> [f64; 3] {
    [val(i, 3), val(i, 4), val(i, 5) + 9.8]
}

fn only(s: Vec<ImuStream>) -> ImuStream {
    assert_eq!(
        s.len(),
        1,
        "{:?}",
        s.iter().map(|s| &s.source.name).collect::<Vec<_>>()
    );
    s.into_iter().next().unwrap()
}

fn check_written(s: &ImuStream, n: usize, t0: i64, dt: i64) {
    assert_eq!(s.source.messages, n);
    assert_eq!(s.data.t_ns.len(), n);
    for i in 0..n {
        assert_eq!(s.data.t_ns[i], t0 + i as i64 * dt, "t[{i}]");
        for k in 0..3 {
            assert_eq!(s.data.gyro.as_ref().unwrap()[k][i], gyro(i)[k]);
            assert_eq!(s.data.accel.as_ref().unwrap()[k][i], accel(i)[k]);
        }
    }
    let r = s.source.rate_hz.unwrap();
    assert!((r - 1e9 / dt as f64).abs() < 1e-9, "{r}");
}

// ---------------------------------------------------------------- files the project writes

#[test]
fn rosbag_every_compression_reads_back_exactly() {
    let n = 1000;
    let (t0, dt) = (1_700_000_000_123_456_789i64, 5_000_000i64);
    let mut msgs = Vec::new();
    for i in 0..n {
        let t = t0 + i as i64 * dt;
        msgs.push(Msg {
            topic: "/imu".into(),
            msg_type: "sensor_msgs/Imu".into(),
            time_ns: t + 2_000_000, // received 2 ms after the stamp
            data: imu_ros1(i as u32, t, gyro(i), accel(i)),
        });
        if i % 10 == 0 {
            msgs.push(Msg {
                topic: "/odom".into(),
                msg_type: "nav_msgs/Odometry".into(),
                time_ns: t,
                data: vec![1, 2, 3],
            });
        }
    }
    // 128 messages a chunk: 9 chunks; 16: 69, more than one batch of chunks decompressed
    // together (log::rosbag::BATCH_CHUNKS)
    for (comp, per_chunk) in [
        ("none", 128),
        ("bz2", 128),
        ("lz4", 128),
        ("lz4", 16),
        ("none", 16),
    ] {
        let bytes = bag(&msgs, per_chunk, comp).unwrap();
        let p = tmp(&format!("w-{comp}-{per_chunk}.bag"), &bytes);
        let s = only(log::rosbag::read(&p).unwrap());
        assert_eq!(s.source.name, "/imu");
        assert!(s.source.clock.contains("header.stamp"));
        check_written(&s, n, t0, dt);
        // the file streamed and the bytes in memory read alike
        let m = only(log::rosbag::read_bytes(&p, &bytes).unwrap());
        assert_eq!(m.data.t_ns, s.data.t_ns);
        assert_eq!(m.data.gyro, s.data.gyro);
        assert_eq!(m.data.accel, s.data.accel);
    }
}

#[test]
fn rosbag_zero_stamps_fall_back_to_receive_time() {
    let msgs: Vec<Msg> = (0..50)
        .map(|i| Msg {
            topic: "/imu".into(),
            msg_type: "sensor_msgs/Imu".into(),
            time_ns: 1_000_000_000 + i * 10_000_000,
            data: imu_ros1(i as u32, 0, gyro(i as usize), accel(i as usize)),
        })
        .collect();
    let p = tmp("zero.bag", &bag(&msgs, 16, "bz2").unwrap());
    let s = only(log::rosbag::read(&p).unwrap());
    assert!(s.source.clock.contains("receive"));
    assert_eq!(s.data.t_ns[1] - s.data.t_ns[0], 10_000_000);
    assert!(
        s.data
            .warnings
            .iter()
            .any(|w| w.contains("header.stamp is zero"))
    );
}

#[test]
fn mcap_every_compression_reads_back_exactly() {
    let n = 1000;
    let (t0, dt) = (1_700_000_000_000_000_000i64, 2_500_000i64);
    let msgs: Vec<_> = (0..n)
        .map(|i| {
            let t = t0 + i as i64 * dt;
            // log time 4 s after the stamp, as in the rosbags-rs test file
            ((t + 4_000_000_000) as u64, t, gyro(i), accel(i))
        })
        .collect();
    // chunks of 4 kB: 84 of them, more than one batch decompressed together
    for chunks in [Chunks::None, Chunks::Zstd, Chunks::Lz4] {
        let bytes = mcap("/imu/data", &msgs, chunks).unwrap();
        let p = tmp(&format!("w-{chunks:?}.mcap"), &bytes);
        let s = only(log::mcap::read(&p).unwrap());
        assert_eq!(s.source.message_type, "sensor_msgs/msg/Imu");
        check_written(&s, n, t0, dt);
        let m = only(log::mcap::read_bytes(&p, &bytes).unwrap());
        assert_eq!(m.data.t_ns, s.data.t_ns);
        assert_eq!(m.data.gyro, s.data.gyro);
    }
}

const SC_NEW: &str = "sensor_combined:uint64_t timestamp;float[3] gyro_rad;uint32_t gyro_integral_dt;int32_t accelerometer_timestamp_relative;float[3] accelerometer_m_s2;uint32_t accelerometer_integral_dt;uint8_t accelerometer_clipping;uint8_t[3] _padding0;";
const SC_OLD: &str = "sensor_combined:uint64_t timestamp;float[3] gyro_rad;float gyro_integral_dt;int32_t accelerometer_timestamp_relative;float[3] accelerometer_m_s2;float accelerometer_integral_dt;int32_t magnetometer_timestamp_relative;float[3] magnetometer_ga;int32_t baro_timestamp_relative;float baro_alt_meter;float baro_temp_celcius;";
const GYRO: &str = "sensor_gyro:uint64_t timestamp;uint64_t timestamp_sample;uint32_t device_id;float x;float y;float z;float temperature;uint32_t error_count;";
const VIMU: &str = "vehicle_imu:uint64_t timestamp;uint64_t timestamp_sample;uint32_t accel_device_id;uint32_t gyro_device_id;float[3] delta_angle;float[3] delta_velocity;uint16_t delta_angle_dt;uint16_t delta_velocity_dt;uint8_t delta_angle_clipping;uint8_t delta_velocity_clipping;uint8_t accel_calibration_count;uint8_t gyro_calibration_count;";

fn f32s(v: [f64; 3]) -> Vec<u8> {
    v.iter().flat_map(|x| (*x as f32).to_le_bytes()).collect()
}

fn widen(v: [f64; 3]) -> [f64; 3] {
    v.map(|x| x as f32 as f64)
}

/// A ULog with sensor_combined (new or old layout), two sensor_gyro instances and vehicle_imu.
fn ulog_file(version: u8, n: usize, truncate: bool) -> Vec<u8> {
    let mut w = ULogWriter::new(version, 1_000_000);
    w.format(if version == 0 { SC_OLD } else { SC_NEW });
    w.format(GYRO);
    w.format(VIMU);
    w.format("sensor_accel:uint64_t timestamp;uint64_t timestamp_sample;uint32_t device_id;float x;float y;float z;");
    w.subscribe(0, 0, "sensor_combined");
    w.subscribe(0, 1, "sensor_gyro");
    w.subscribe(1, 2, "sensor_gyro");
    w.subscribe(0, 3, "vehicle_imu");
    for i in 0..n {
        let t = 2_000_000u64 + i as u64 * 4000;
        let mut d = t.to_le_bytes().to_vec();
        d.extend(f32s(gyro(i)));
        if version == 0 {
            d.extend(0.004f32.to_le_bytes());
            d.extend(0i32.to_le_bytes());
            d.extend(f32s(accel(i)));
            d.extend(0.004f32.to_le_bytes());
            d.extend([0u8; 4 + 12 + 4 + 4 + 4]);
        } else {
            d.extend(4000u32.to_le_bytes());
            d.extend(100i32.to_le_bytes());
            d.extend(f32s(accel(i)));
            d.extend(4000u32.to_le_bytes());
            d.push(0);
            // the trailing padding is left out, as PX4 does
        }
        w.data(0, &d);
        if i % 10 == 0 {
            for (id, dev) in [(1u16, 111u32), (2, 222)] {
                let mut g = (t + 50).to_le_bytes().to_vec();
                g.extend(t.to_le_bytes()); // timestamp_sample
                g.extend(dev.to_le_bytes());
                g.extend(f32s(gyro(i).map(|v| v * dev as f64)));
                g.extend(25f32.to_le_bytes());
                g.extend(0u32.to_le_bytes());
                w.data(id, &g);
            }
            let mut v = (t + 100).to_le_bytes().to_vec();
            v.extend(t.to_le_bytes());
            v.extend([0u8; 8]);
            v.extend(f32s(gyro(i).map(|x| x * 0.04)));
            v.extend(f32s(accel(i).map(|x| x * 0.04)));
            v.extend(40000u16.to_le_bytes());
            v.extend(40000u16.to_le_bytes());
            v.extend([0u8; 4]);
            w.data(3, &v);
        }
        if i == n / 2 {
            w.dropout(12);
        }
    }
    let mut b = w.buf;
    if truncate {
        b.truncate(b.len() - 7);
    }
    b
}

#[test]
fn ulog_both_file_versions_read_back_exactly() {
    let n = 500;
    for version in [0u8, 1] {
        let p = tmp(&format!("w-v{version}.ulg"), &ulog_file(version, n, false));
        let streams = log::ulog::read(&p).unwrap();
        let names: Vec<&str> = streams.iter().map(|s| s.source.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "sensor_combined",
                "sensor_gyro/0",
                "sensor_gyro/1",
                "vehicle_imu/0"
            ]
        );
        let sc = &streams[0];
        assert_eq!(sc.source.messages, n);
        assert!(sc.source.clock.starts_with("timestamp "));
        for i in [0, 1, n / 2, n - 1] {
            assert_eq!(sc.data.t_ns[i], (2_000_000 + i as i64 * 4000) * 1000);
            for k in 0..3 {
                assert_eq!(sc.data.gyro.as_ref().unwrap()[k][i], widen(gyro(i))[k]);
                assert_eq!(sc.data.accel.as_ref().unwrap()[k][i], widen(accel(i))[k]);
            }
        }
        assert!((sc.source.rate_hz.unwrap() - 250.0).abs() < 1e-9);
        assert!(
            sc.data
                .warnings
                .iter()
                .any(|w| w.contains("1 dropout(s), 12 ms"))
        );
        let g1 = &streams[2];
        assert_eq!(g1.source.detail.as_deref(), Some("device_id 222"));
        assert!(g1.source.clock.starts_with("timestamp_sample"));
        assert_eq!(g1.data.t_ns[1], (2_000_000 + 10 * 4000) * 1000);
        assert_eq!(g1.data.accel, None);
        assert_eq!(
            g1.data.gyro.as_ref().unwrap()[2][3],
            (gyro(30)[2] * 222.0) as f32 as f64
        );
        // vehicle_imu: delta angle 0.04·ω over 40 ms is ω
        let v = &streams[3];
        let got = v.data.gyro.as_ref().unwrap()[1][2];
        let want = (gyro(20)[1] * 0.04) as f32 as f64 / 0.04;
        assert!((got - want).abs() < 1e-12, "{got} {want}");
    }
}

#[test]
fn ulog_cut_off_while_recording_keeps_what_it_has() {
    let p = tmp("cut.ulg", &ulog_file(1, 100, true));
    let s = log::ulog::read(&p).unwrap();
    assert_eq!(s[0].source.messages, 99);
    assert!(
        s[0].data
            .warnings
            .iter()
            .any(|w| w.contains("ends inside a message"))
    );
}

#[test]
fn load_picks_source_channel_and_converts_units() {
    let p = tmp("pick.ulg", &ulog_file(1, 300, false));
    // default: the source with the most messages, first gyro axis, rad/s
    let s = log::load(&p, &LoadOptions::default()).unwrap();
    assert_eq!(s.topic.as_deref(), Some("sensor_combined"));
    assert_eq!(s.column, "gyro_x");
    assert_eq!(s.units, Unit::RadPerS);
    assert_eq!(s.samples[5], widen(gyro(5))[0]);
    assert!(s.warnings.iter().any(|w| w.contains("4 IMU sources")));
    let info = s.source_info.as_deref().unwrap();
    assert!(
        info.contains("PX4 ULog v1 'sensor_combined'") && info.contains("clock: timestamp"),
        "{info}"
    );
    // a named source and channel, converted to deg/s
    let s = log::load(
        &p,
        &LoadOptions {
            topic: Some("sensor_gyro/1".into()),
            column: Some(ColumnSel::Name("gyro_z".into())),
            units: Some(Unit::DegPerS),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(s.samples.len(), 30);
    let want = (gyro(10)[2] * 222.0) as f32 as f64 * 180.0 / std::f64::consts::PI;
    assert!((s.samples[1] - want).abs() < 1e-12);
    // accel in mg
    let s = log::load_channels(
        &p,
        &LoadOptions {
            accel_units: Some(Unit::MilliG),
            ..Default::default()
        },
        &ChannelSel::Accel,
    )
    .unwrap();
    assert_eq!(s.len(), 3);
    assert_eq!(s[2].units, Unit::MilliG);
    let want = widen(accel(7))[2] / 9.80665e-3;
    assert!((s[2].samples[7] - want).abs() < 1e-9);
    // errors name what the file has
    let e = log::load(
        &p,
        &LoadOptions {
            topic: Some("/imu".into()),
            ..Default::default()
        },
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("no IMU source '/imu'") && e.contains("sensor_gyro/1"),
        "{e}"
    );
    let e = log::load(
        &p,
        &LoadOptions {
            topic: Some("sensor_gyro".into()),
            column: Some(ColumnSel::Name("accel_x".into())),
            ..Default::default()
        },
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("has no channel 'accel_x'"), "{e}");
}

#[test]
fn broken_files_give_clear_errors() {
    let msgs: Vec<Msg> = (0..300)
        .map(|i| Msg {
            topic: "/imu".into(),
            msg_type: "sensor_msgs/Imu".into(),
            time_ns: 1_000_000_000 + i * 10_000_000,
            data: imu_ros1(i as u32, 1_000_000_000 + i * 10_000_000, [0.0; 3], [0.0; 3]),
        })
        .collect();
    let good = bag(&msgs, 100, "bz2").unwrap();
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        ("trunc.bag", good[..good.len() / 2].to_vec(), "truncated"),
        ("v12.bag", b"#ROSBAG V1.2\n....".to_vec(), "another version"),
        ("junk.bag", b"hello world".to_vec(), "not a ROS 1 bag"),
        ("junk.mcap", b"\x89MCAP0\r\nrubbish".to_vec(), "MCAP"),
        ("junk.ulg", b"ULog\x01\x12".to_vec(), "not a ULog"),
        ("empty.ulg", ulog_empty(), "no IMU data"),
    ];
    for (name, bytes, want) in cases {
        let p = tmp(name, &bytes);
        let e = log::load(&p, &LoadOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains(name), "{e}");
        assert!(e.contains(want), "{name}: {e}");
    }
    // found by `cargo fuzz run imu_readers` (rebuilt here from scratch, not the fuzzer's file):
    // an uncompressed MCAP chunk that runs past the end of the file and holds a record claiming
    // u64::MAX − 3 bytes made the mcap crate panic (overflow) instead of failing
    let mut m = b"\x89MCAP0\r\n".to_vec();
    let mut rec = |op: u8, body: &[u8], claimed: Option<u64>| {
        m.push(op);
        m.extend(claimed.unwrap_or(body.len() as u64).to_le_bytes());
        m.extend(body);
    };
    let mut header = Vec::new();
    for s in ["ros2", "gyrolab-test"] {
        header.extend((s.len() as u32).to_le_bytes());
        header.extend(s.as_bytes());
    }
    rec(0x01, &header, None);
    let mut chunk = Vec::new();
    chunk.extend(0u64.to_le_bytes());
    chunk.extend(0u64.to_le_bytes());
    chunk.extend(100u64.to_le_bytes());
    chunk.extend(0u32.to_le_bytes());
    chunk.extend(0u32.to_le_bytes()); // no compression
    chunk.extend(100u64.to_le_bytes());
    chunk.push(0x05);
    chunk.extend((u64::MAX - 3).to_le_bytes());
    rec(0x06, &chunk, Some(1000));
    let p = tmp("overrun.mcap", &m);
    let e = log::load(&p, &LoadOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("runs past the end"), "{e}");
    // also found by the fuzzer: an attachment record too short for its own header made the
    // crate slice out of bounds; attachments are not read at all now
    let mut m = b"\x89MCAP0\r\n".to_vec();
    m.push(0x09);
    m.extend(5u64.to_le_bytes());
    m.extend([0u8; 5]);
    m.extend(b"\x89MCAP0\r\n");
    let p = tmp("attach.mcap", &m);
    let e = log::load(&p, &LoadOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("no IMU data"), "{e}");
    // a corrupt byte inside a bz2 chunk
    let mut bad = good.clone();
    let at = bad.len() - 2000;
    bad[at] ^= 0x55;
    let p = tmp("flip.bag", &bad);
    assert!(log::load(&p, &LoadOptions::default()).is_err());
}

/// Found by `cargo fuzz run imu_readers`: a damaged format declaring signed timestamps gave
/// times from −9·10¹⁸ to +9·10¹⁸ ns, whose step overflowed.
#[test]
fn timestamps_spanning_more_than_i64_do_not_overflow() {
    let mut w = ULogWriter::new(1, 0);
    w.format("sensor_gyro:int64_t timestamp;int64_t timestamp_sample;uint32_t device_id;float x;float y;float z;");
    w.subscribe(0, 0, "sensor_gyro");
    for t in [i64::MIN / 2, i64::MAX / 2, 5] {
        let mut g = t.to_le_bytes().to_vec();
        g.extend(t.to_le_bytes());
        g.extend(1u32.to_le_bytes());
        g.extend(f32s([0.1, 0.2, 0.3]));
        w.data(0, &g);
    }
    let s = only(log::ulog::read_bytes(Path::new("x.ulg"), &w.buf).unwrap());
    assert_eq!(s.source.messages, 3);
    let _ = s.data.times_s();
    let p = tmp("span.ulg", &w.buf);
    // loads or fails, with a clear message either way
    if let Err(e) = log::load(&p, &LoadOptions::default()) {
        assert!(e.to_string().contains("span.ulg"), "{e}");
    }
}

fn ulog_empty() -> Vec<u8> {
    let mut w = ULogWriter::new(1, 0);
    w.format(GYRO);
    w.buf
}

/// Files written by other tools from known values (tests/data/imu/make_fixtures.py): ROS 1 bags
/// with lz4 (roslz4) and bz2 chunks by rosbags 0.11.9, an MCAP with lz4 chunks by mcap 1.6.0.
#[test]
fn files_written_by_rosbags_and_mcap_read_back_exactly() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/imu");
    let (t0, dt) = (1_700_000_000_000_000_000i64, 5_000_000i64);
    for f in ["rosbags_lz4.bag", "rosbags_bz2.bag", "mcap_lz4.mcap"] {
        let s = only(read_any(&dir.join(f)));
        assert_eq!(s.source.name, "/imu", "{f}");
        check_written(&s, 200, t0, dt);
    }
}

// ------------------------------------------------------------------------ ../shared/formats

fn shared() -> Option<PathBuf> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/formats");
    if p.join("EXPECTED_IMU_SAMPLES.json").is_file() {
        Some(p)
    } else {
        eprintln!("note: {} absent; conformance tests skipped", p.display());
        None
    }
}

fn read_any(p: &Path) -> Vec<ImuStream> {
    let name = p.to_string_lossy();
    if name.ends_with(".bag") {
        log::rosbag::read(p).unwrap()
    } else if name.ends_with(".mcap") {
        log::mcap::read(p).unwrap()
    } else {
        log::ulog::read(p).unwrap()
    }
}

fn f3(v: &serde_json::Value) -> [f64; 3] {
    let a = v.as_array().unwrap();
    [0, 1, 2].map(|i| a[i].as_f64().unwrap())
}

#[test]
fn conformance_with_the_tools_that_wrote_the_files() {
    let Some(dir) = shared() else { return };
    let exp: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("EXPECTED_IMU_SAMPLES.json")).unwrap(),
    )
    .unwrap();
    let mut checked = 0;
    for (file, spec) in exp.as_object().unwrap() {
        let p = dir.join(file);
        assert_eq!(
            std::fs::metadata(&p).unwrap().len(),
            spec["size"].as_u64().unwrap()
        );
        let streams = read_any(&p);
        for t in spec["topics"].as_array().unwrap() {
            let topic = t["topic"].as_str().unwrap();
            let name = match t.get("multi_id").and_then(|m| m.as_u64()) {
                Some(0) if topic == "sensor_combined" => topic.to_string(),
                Some(m) => format!("{topic}/{m}"),
                None => topic.to_string(),
            };
            let s = streams
                .iter()
                .find(|s| s.source.name == name)
                .unwrap_or_else(|| panic!("{file}: no source {name}"));
            assert_eq!(
                s.source.messages as u64,
                t["count"].as_u64().unwrap(),
                "{file} {name}"
            );
            for (i, m) in t["first3"].as_array().unwrap().iter().enumerate() {
                let want_t = if let Some(st) = m.get("header_stamp") {
                    st[0].as_i64().unwrap() * 1_000_000_000 + st[1].as_i64().unwrap()
                } else if let Some(ts) = m.get("timestamp_sample_us") {
                    ts.as_i64().unwrap() * 1000
                } else {
                    m["timestamp_us"].as_i64().unwrap() * 1000
                };
                assert_eq!(s.data.t_ns[i], want_t, "{file} {name} t[{i}]");
                let g = m.get("angular_velocity_rad_s").or(m.get("gyro_rad_s"));
                let a = m.get("linear_acceleration_m_s2").or(m.get("accel_m_s2"));
                let (g, a) = match (g, a, m.get("xyz")) {
                    (Some(g), Some(a), _) => (Some(f3(g)), Some(f3(a))),
                    (_, _, Some(x)) if topic == "sensor_gyro" => (Some(f3(x)), None),
                    (_, _, Some(x)) => (None, Some(f3(x))),
                    _ => panic!("{file}: sample without values"),
                };
                for k in 0..3 {
                    if let Some(g) = g {
                        assert_eq!(
                            s.data.gyro.as_ref().unwrap()[k][i],
                            g[k],
                            "{file} {name} gyro"
                        );
                    }
                    if let Some(a) = a {
                        assert_eq!(
                            s.data.accel.as_ref().unwrap()[k][i],
                            a[k],
                            "{file} {name} accel"
                        );
                    }
                }
                if let Some(d) = m.get("device_id") {
                    assert_eq!(
                        s.source.detail.as_deref(),
                        Some(format!("device_id {}", d.as_u64().unwrap()).as_str())
                    );
                }
            }
            // the median step, where the file's tool gives it on our clock
            if let Some(ms) = t.get("median_dt_ms").and_then(|v| v.as_f64()) {
                let r = s.source.rate_hz.unwrap();
                assert!(
                    (1e3 / r - ms).abs() < 1e-5,
                    "{file}: median dt {} ms vs {ms}",
                    1e3 / r
                );
            }
            if topic == "sensor_combined"
                && let Some(us) = t.get("median_dt_us").and_then(|v| v.as_f64())
            {
                let r = s.source.rate_hz.unwrap();
                assert!(
                    (1e6 / r - us).abs() < 1e-6,
                    "{file}: median dt {} µs vs {us}",
                    1e6 / r
                );
            }
            checked += 1;
        }
    }
    assert!(checked >= 11, "{checked} topics checked");
}

#[test]
fn the_husky_bag_and_its_mcap_conversion_give_identical_series() {
    let Some(dir) = shared() else { return };
    let bag = dir.join("rosbag1/cra-ros-pkg-robot_localization/test1.bag");
    let mc = dir.join("mcap/husky-test1-converted/husky_mcap.mcap");
    let a = log::load_channels(&bag, &LoadOptions::default(), &ChannelSel::All).unwrap();
    let b = log::load_channels(&mc, &LoadOptions::default(), &ChannelSel::All).unwrap();
    assert_eq!(a.len(), 6);
    assert_eq!(b.len(), 6);
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.column, y.column);
        assert_eq!(x.samples.len(), 11_865);
        assert_eq!(x.samples, y.samples, "{}", x.column);
        assert_eq!(x.rate_hz, y.rate_hz);
    }
    let ta = only(log::rosbag::read(&bag).unwrap()).data.t_ns;
    let tb = only(log::mcap::read(&mc).unwrap()).data.t_ns;
    assert_eq!(ta, tb);
}

#[test]
fn the_synthetic_mcap_uses_header_stamps_not_log_times() {
    let Some(dir) = shared() else { return };
    let p = dir.join("mcap/geocamxyz-rosbags-rs/test_bag_mcap/test_bag_mcap.mcap");
    let s = only(log::mcap::read(&p).unwrap());
    assert_eq!(
        s.data.t_ns,
        [1_749_315_324_953_324_032, 1_749_315_325_013_542_912]
    );
}

/// Every reader on damaged copies of a good file (bytes flipped, cut short at many places)
/// returns data or an error, and never panics.
#[test]
fn damaged_files_never_panic() {
    let msgs: Vec<Msg> = (0..200)
        .map(|i| Msg {
            topic: "/imu".into(),
            msg_type: "sensor_msgs/Imu".into(),
            time_ns: 1_000_000_000 + i * 10_000_000,
            data: imu_ros1(
                i as u32,
                1_000_000_000 + i * 10_000_000,
                gyro(i as usize),
                accel(i as usize),
            ),
        })
        .collect();
    let mc: Vec<_> = (0..200)
        .map(|i| (i as u64 * 1000, i as i64 * 1000, gyro(i), accel(i)))
        .collect();
    let files: Vec<(&str, Vec<u8>)> = vec![
        ("bag", bag(&msgs, 50, "none").unwrap()),
        ("bag", bag(&msgs, 50, "lz4").unwrap()),
        ("mcap", mcap("/imu", &mc, Chunks::None).unwrap()),
        ("mcap", mcap("/imu", &mc, Chunks::Zstd).unwrap()),
        ("ulg", ulog_file(1, 200, false)),
        ("ulg", ulog_file(0, 200, false)),
    ];
    let p = Path::new("damaged");
    let read = |kind: &str, b: &[u8]| {
        let _ = match kind {
            "bag" => log::rosbag::read_bytes(p, b),
            "mcap" => log::mcap::read_bytes(p, b),
            _ => log::ulog::read_bytes(p, b),
        };
    };
    let mut state = 0x9E37_79B9_7F4A_7C15u64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    for (kind, good) in &files {
        for cut in (0..good.len()).step_by((good.len() / 97).max(1)) {
            read(kind, &good[..cut]);
        }
        for _ in 0..300 {
            let mut b = good.clone();
            for _ in 0..1 + next() % 4 {
                let at = (next() as usize) % b.len();
                b[at] = next() as u8;
            }
            read(kind, &b);
        }
    }
}

#[test]
fn a_cancelled_token_stops_every_binary_reader() {
    use gyrolab::core::cancel::Cancel;
    let n = 40_000; // a few CHECK_EVERY blocks of records
    let (t0, dt) = (1_700_000_000_000_000_000i64, 5_000_000i64);
    let msgs: Vec<Msg> = (0..n)
        .map(|i| {
            let t = t0 + i as i64 * dt;
            Msg {
                topic: "/imu".into(),
                msg_type: "sensor_msgs/Imu".into(),
                time_ns: t,
                data: imu_ros1(i as u32, t, gyro(i), accel(i)),
            }
        })
        .collect();
    let mc: Vec<_> = (0..n)
        .map(|i| {
            let t = t0 + i as i64 * dt;
            (t as u64, t, gyro(i), accel(i))
        })
        .collect();
    let files = [
        tmp("cancel.bag", &bag(&msgs, 1000, "none").unwrap()),
        tmp(
            "cancel.mcap",
            &mcap("/imu/data", &mc, Chunks::None).unwrap(),
        ),
        tmp("cancel.ulg", &ulog_file(1, n, false)),
    ];
    let stopped = Cancel::new();
    stopped.cancel();
    for p in &files {
        let live = log::LoadOptions {
            cancel: Some(Cancel::new()),
            ..Default::default()
        };
        // a live token reads the whole file
        assert_eq!(
            log::load(p, &live).unwrap().samples.len(),
            n,
            "{}",
            p.display()
        );
        let opts = log::LoadOptions {
            cancel: Some(stopped.clone()),
            ..Default::default()
        };
        assert!(
            matches!(log::load(p, &opts), Err(log::LoadError::Cancelled { .. })),
            "{}",
            p.display()
        );
    }
}
