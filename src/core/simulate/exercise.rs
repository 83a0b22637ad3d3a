//! Exercises for a course: a simulated log without its truth, and a separate
//! answer file with the truth and gyrolab's own reading of that log (the five-term fit and the
//! slope read-off, each with its 68 % interval), so a teacher can hand out the one and mark with
//! the other. The log is static: the five terms only, no motion, bias or outliers.

use crate::core::files::{atomic_write, write_rate_csv};
use crate::core::log::Series;
use crate::core::noise::AllanSettings;
use crate::core::noise::allan_report;
use crate::core::noise::fit::{SlopeReadoff, TermSet};
use crate::core::simulate::truth::TruthFile;
use crate::core::simulate::{self, SimSpec};
use crate::core::units::{Sensor, Term};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The exercise's log in its folder.
pub const LOG_NAME: &str = "exercise.csv";
/// The answer file in its folder.
pub const ANSWER_NAME: &str = "answer.json";

/// What the answer file holds.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Answer {
    pub generator: String,
    /// the log it answers (a file name in the same folder)
    pub log: String,
    /// the task as a student reads it
    pub task: String,
    /// the simulator's truth: the five terms (lo = hi = value), the spec that regenerates the log
    pub truth: TruthFile,
    /// gyrolab's own reading of the log: the five-term fit (None: too few points) and the
    /// slope read-off, with their 68 % intervals
    pub gyrolab_fit: Option<TermSet>,
    pub gyrolab_slopes: SlopeReadoff,
    /// the warnings of gyrolab's analysis (terms not found, read-offs extrapolated, …)
    pub warnings: Vec<String>,
}

/// The files an exercise was written to.
#[derive(Debug, Clone, PartialEq)]
pub struct Written {
    pub log: PathBuf,
    pub answer: PathBuf,
    pub samples: usize,
}

/// The static spec of an exercise: `spec`'s five terms, rate, length, unit and seed alone.
pub fn exercise_spec(spec: &SimSpec) -> SimSpec {
    SimSpec {
        rate_hz: spec.rate_hz,
        duration_s: spec.duration_s,
        units: spec.units,
        terms: spec.terms,
        seed: spec.seed,
        ..Default::default()
    }
}

/// Why no exercise was made or written.
#[derive(Debug, thiserror::Error)]
pub enum ExerciseError {
    #[error("every term is 0: the log would be all zeros (set at least one of Q, N, B, K, R)")]
    NoTerms,
    #[error(transparent)]
    Sim(#[from] crate::core::simulate::SimError),
    #[error(transparent)]
    Report(#[from] crate::core::noise::ReportError),
    #[error("{} exists: choose another folder or replace it (--force)", .0.display())]
    Exists(PathBuf),
    #[error("{}: {source}", path.display())]
    Folder {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("the answer as JSON: {0}")]
    Json(#[source] serde_json::Error),
    #[error(transparent)]
    Write(#[from] crate::core::files::WriteError),
}

/// Simulates the exercise of `spec` (see [`exercise_spec`]) and reads it as gyrolab reads any
/// log. Returns the samples and the answer.
pub fn exercise(spec: &SimSpec) -> Result<(Vec<f64>, Answer), ExerciseError> {
    let spec = exercise_spec(spec);
    if Term::ALL.iter().all(|&t| spec.terms[t] == 0.0) {
        return Err(ExerciseError::NoTerms);
    }
    let sim = simulate::simulate(&spec)?;
    let sensor = spec.units.sensor();
    let mut truth = TruthFile::of(&spec, &sim);
    truth.generator = "gyrolab exercise".into();
    let samples = sim.samples.len();
    let series = Series {
        samples: sim.samples,
        rate_hz: spec.rate_hz,
        units: spec.units,
        source: PathBuf::from(LOG_NAME),
        column: "rate".into(),
        topic: None,
        source_info: None,
        warnings: vec![],
        segments: Default::default(),
        clock: None,
    };
    let rep = allan_report(&series, &AllanSettings::default())?;
    let mut warnings: Vec<String> = rep.allan.warnings.clone();
    warnings.extend(rep.noise.warnings.iter().cloned());
    for e in rep.noise.fit.iter().flat_map(|f| f.iter()) {
        warnings.extend(
            e.warnings
                .iter()
                .map(|w| format!("fit {}: {w}", e.term.name())),
        );
    }
    for e in rep.noise.slopes.terms.iter() {
        warnings.extend(
            e.warnings
                .iter()
                .map(|w| format!("read-off {}: {w}", e.term.name())),
        );
    }
    let answer = Answer {
        generator: format!("gyrolab {} exercise", env!("CARGO_PKG_VERSION")),
        log: LOG_NAME.into(),
        task: format!(
            "{LOG_NAME} is a static {} log of {} samples at {} Hz in {} (columns t_s, rate). Compute its Allan deviation, read the {} N, the {} B and the {} K off it with 68 % intervals, and say which of them the record is long enough to resolve.",
            match sensor {
                Sensor::Gyro => "gyro",
                Sensor::Accel => "accelerometer",
            },
            samples,
            spec.rate_hz,
            spec.units.symbol(),
            Term::N.long_name_for(sensor),
            Term::B.long_name_for(sensor),
            Term::K.long_name_for(sensor),
        ),
        truth,
        gyrolab_fit: rep.noise.fit.clone(),
        gyrolab_slopes: rep.noise.slopes.clone(),
        warnings,
    };
    Ok((series.samples, answer))
}

/// Writes the exercise of `spec` into `dir` (made if missing): [`LOG_NAME`] and [`ANSWER_NAME`],
/// each atomically. Refuses to replace either file unless `force`, so an earlier exercise (and
/// its answers) is not lost.
pub fn write_exercise(dir: &Path, spec: &SimSpec, force: bool) -> Result<Written, ExerciseError> {
    let log = dir.join(LOG_NAME);
    let answer_path = dir.join(ANSWER_NAME);
    if !force {
        for p in [&log, &answer_path] {
            if p.exists() {
                return Err(ExerciseError::Exists(p.clone()));
            }
        }
    }
    let (y, answer) = exercise(spec)?;
    std::fs::create_dir_all(dir).map_err(|source| ExerciseError::Folder {
        path: dir.to_path_buf(),
        source,
    })?;
    let json = serde_json::to_string_pretty(&answer).map_err(ExerciseError::Json)?;
    atomic_write(&log, |w| write_rate_csv(w, &y, spec.rate_hz, None))?;
    atomic_write(&answer_path, |w| w.write_all(json.as_bytes()))?;
    Ok(Written {
        log,
        answer: answer_path,
        samples: y.len(),
    })
}
