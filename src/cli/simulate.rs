//! `gyrolab simulate`: a log with known noise terms and its truth file.

use super::*;

#[derive(Args, Debug)]
pub struct SimulateArgs {
    /// output file: .csv, .csv.gz or .npy (the truth goes to OUT.truth.json)
    #[arg(long)]
    pub out: PathBuf,
    /// sample rate (Hz; default: the bundled sample's)
    #[arg(long, default_value_t = crate::core::session::defaults::rate_hz())]
    pub rate: f64,
    /// duration in seconds (default: the bundled sample's)
    #[arg(long, default_value_t = crate::core::session::defaults::duration_s())]
    pub duration: f64,
    #[command(flatten)]
    pub terms: TermArgs,
    /// constant bias (rate units)
    #[arg(long, default_value_t = 0.0)]
    pub bias: f64,
    /// an ARMA component, "ar=a1,a2;ma=b1;sigma2=s"
    #[arg(long)]
    pub arma: Option<ArmaSpec>,
    /// fraction of samples made outliers
    #[arg(long, default_value_t = 0.0)]
    pub outliers: f64,
    #[arg(long, default_value = "deg/s")]
    pub units: Unit,
    #[arg(long, default_value_t = crate::core::session::defaults::SEED)]
    pub seed: u64,
    /// a motion profile: "sine:AMP,HZ" or "steps:DUR=RATE,DUR=RATE,…" (adds a true_rate column)
    #[arg(long)]
    pub motion: Option<sim::Motion>,
}

pub(crate) fn simulate_cmd(s: &SimulateArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let spec = SimSpec {
        rate_hz: s.rate,
        duration_s: s.duration,
        units: s.units,
        terms: s.terms.terms(),
        bias: s.bias,
        arma: s.arma.clone(),
        outliers: s.outliers,
        seed: s.seed,
        motion: s.motion.clone(),
    };
    let sim = sim::simulate(&spec).map_err(|e| CliError(format!("simulate: {e}")))?;
    let name = s.out.to_string_lossy().to_ascii_lowercase();
    let y = &sim.samples;
    let truth = spec
        .motion
        .as_ref()
        .map(|_| sim::true_signal(&spec, y.len()));
    let truth = truth.as_deref();
    if name.ends_with(".npy") {
        atomic_write(&s.out, |w| log::npy::write_f64(w, y)).map_err(CliError::from)?;
    } else if name.ends_with(".gz") {
        atomic_write(&s.out, |w| {
            let mut gz = flate2::write::GzEncoder::new(w, flate2::Compression::default());
            write_csv(&mut gz, y, spec.rate_hz, truth)?;
            gz.finish()?;
            Ok(())
        })
        .map_err(CliError::from)?;
    } else if name.ends_with(".csv") || name.ends_with(".txt") {
        atomic_write(&s.out, |w| write_csv(w, y, spec.rate_hz, truth)).map_err(CliError::from)?;
    } else {
        return Err(CliError(format!(
            "{}: unknown output format: use .csv, .csv.gz or .npy",
            s.out.display()
        )));
    }
    let truth = sim::truth_path(&s.out);
    let json = serde_json::to_string_pretty(&TruthFile::of(&spec, &sim)).map_err(CliError::from)?;
    atomic_write(&truth, |w| w.write_all(json.as_bytes())).map_err(CliError::from)?;
    writeln!(
        out,
        "wrote {} ({} samples at {} Hz) and {}",
        s.out.display(),
        y.len(),
        spec.rate_hz,
        truth.display()
    )
    .map_err(io)?;
    Ok(())
}
