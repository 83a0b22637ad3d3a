//! Arbitrary bytes as a ROS 1 bag, an MCAP file and a PX4 ULog: each reader returns data or an
//! error, never panics, and never allocates what a damaged header claims. Seed it with files the
//! project writes (tests/imu_formats.rs) or those in ../shared/formats.
#![no_main]
use gyrolab::core::log;
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let p = Path::new("fuzz-input");
    let _ = log::rosbag::read_bytes(p, data);
    let _ = log::mcap::read_bytes(p, data);
    let _ = log::ulog::read_bytes(p, data);
});
