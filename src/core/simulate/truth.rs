//! The simulator's truth file (FILE.truth.json), typed: what `gyrolab simulate` writes beside a
//! log and what `analyze --truth` and the GUI read back to compare the filters with the truth.

use crate::core::noise::fit::{TermEstimate, TermSet};
use crate::core::simulate::{self, SimSpec, Simulated};
use crate::core::units::Term;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The contents of a truth file.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
pub struct TruthFile {
    pub generator: String,
    /// everything needed to regenerate the deterministic part of the signal
    pub spec: SimSpec,
    pub samples: usize,
    pub rate_hz: f64,
    pub units: String,
    /// the five terms as simulated (lo = hi = value)
    #[serde(flatten)]
    pub terms: TermSet,
    pub outlier_indices: Vec<usize>,
}

/// A truth file that cannot be used, naming it.
#[derive(Debug, thiserror::Error)]
pub enum TruthError {
    #[error("{path}: cannot read: {source}")]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: not a gyrolab truth file: {source}")]
    Parse {
        path: PathBuf,
        #[source]
        source: serde_json::Error,
    },
    #[error("{path}: the truth is for {truth_hz} Hz, the log is read at {log_hz} Hz")]
    Rate {
        path: PathBuf,
        truth_hz: f64,
        log_hz: f64,
    },
}

impl TruthFile {
    /// The truth of a simulation.
    pub fn of(spec: &SimSpec, sim: &Simulated) -> Self {
        TruthFile {
            generator: "gyrolab simulate".into(),
            spec: spec.clone(),
            samples: sim.samples.len(),
            rate_hz: spec.rate_hz,
            units: spec.units.symbol().into(),
            terms: TermSet::new(
                Term::ALL
                    .iter()
                    .map(|&t| TermEstimate::exact(t, spec.terms[t], spec.units)),
            ),
            outlier_indices: sim.outlier_indices.clone(),
        }
    }

    /// Reads a truth file.
    pub fn read(path: &Path) -> Result<Self, TruthError> {
        let text = std::fs::read_to_string(path).map_err(|source| TruthError::Read {
            path: path.into(),
            source,
        })?;
        serde_json::from_str(&text).map_err(|source| TruthError::Parse {
            path: path.into(),
            source,
        })
    }

    /// The deterministic signal (motion + bias + ramp, see [`simulate::true_signal`]) at `n`
    /// samples of a log read at `rate_hz`.
    pub fn signal(&self, path: &Path, n: usize, rate_hz: f64) -> Result<Vec<f64>, TruthError> {
        if (self.spec.rate_hz - rate_hz).abs() > 1e-6 * rate_hz {
            return Err(TruthError::Rate {
                path: path.into(),
                truth_hz: self.spec.rate_hz,
                log_hz: rate_hz,
            });
        }
        Ok(simulate::true_signal(&self.spec, n))
    }
}

/// Reads a truth file and regenerates its signal for a log of `n` samples at `rate_hz`.
pub fn read_truth(path: &Path, n: usize, rate_hz: f64) -> Result<Vec<f64>, TruthError> {
    TruthFile::read(path)?.signal(path, n, rate_hz)
}

/// The truth file beside a log (FILE.truth.json), if there is a readable one.
pub fn truth_beside(log: &Path, n: usize, rate_hz: f64) -> Option<Vec<f64>> {
    read_truth(&simulate::truth_path(log), n, rate_hz).ok()
}
