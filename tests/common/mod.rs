//! Helpers shared by the integration tests.
#![allow(dead_code)]

/// A minimal NumPy .npy file (format 1.0) with the given dtype, shape and raw data bytes.
pub fn npy(descr: &str, shape: &str, data: &[u8]) -> Vec<u8> {
    let mut h = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
    while (10 + h.len() + 1) % 64 != 0 {
        h.push(' ');
    }
    h.push('\n');
    let mut v = b"\x93NUMPY\x01\x00".to_vec();
    v.extend_from_slice(&(h.len() as u16).to_le_bytes());
    v.extend_from_slice(h.as_bytes());
    v.extend_from_slice(data);
    v
}

/// A simulated series as `load` would return it (source "simulated", column "rate").
#[allow(clippy::unwrap_used)]
pub fn series_of(spec: &gyrolab::core::simulate::SimSpec) -> gyrolab::core::log::Series {
    gyrolab::core::log::Series {
        samples: gyrolab::core::simulate::simulate(spec).unwrap().samples,
        rate_hz: spec.rate_hz,
        units: spec.units,
        source: std::path::PathBuf::from("simulated"),
        column: "rate".into(),
        topic: None,
        source_info: None,
        warnings: vec![],
    }
}
