//! `gyrolab exercise`: a log without its truth and its answer file.

use super::*;

#[derive(Args, Debug)]
pub struct ExerciseArgs {
    /// the folder to write exercise.csv and answer.json into (made if missing)
    #[arg(long)]
    pub out: PathBuf,
    #[command(flatten)]
    pub terms: TermArgs,
    /// sample rate (Hz; default: the bundled sample's)
    #[arg(long, default_value_t = crate::core::session::defaults::rate_hz())]
    pub rate: f64,
    /// duration in seconds (default: the bundled sample's)
    #[arg(long, default_value_t = crate::core::session::defaults::duration_s())]
    pub duration: f64,
    #[arg(long, default_value = "deg/s")]
    pub units: Unit,
    #[arg(long, default_value_t = crate::core::session::defaults::EXERCISE_SEED)]
    pub seed: u64,
    /// replace an exercise already in the folder
    #[arg(long)]
    pub force: bool,
}

pub(crate) fn exercise_cmd(e: &ExerciseArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let spec = e.terms.sim_spec(e.rate, e.duration, e.units, e.seed);
    let w = crate::core::simulate::exercise::write_exercise(&e.out, &spec, e.force)
        .map_err(|m| CliError(format!("exercise: {m}")))?;
    writeln!(
        out,
        "wrote {} ({} samples at {} Hz) and {} (the truth and gyrolab's reading: keep it from the students)",
        w.log.display(),
        w.samples,
        e.rate,
        w.answer.display()
    )
    .map_err(io)
}
