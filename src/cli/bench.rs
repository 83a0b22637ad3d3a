//! `gyrolab bench`: times the Allan analysis of a file.

use super::*;

#[derive(Args, Debug)]
pub struct BenchArgs {
    #[command(flatten)]
    pub load: LoadArgs,
    /// repetitions (the best time is reported)
    #[arg(long, default_value_t = 3)]
    pub repeat: usize,
    /// time several channels analysed together (as `allan --channels`; the thread count is
    /// RAYON_NUM_THREADS, default the number of cores)
    #[arg(long, conflicts_with = "column")]
    pub channels: Option<String>,
}

pub(crate) fn bench(b: &BenchArgs, out: &mut dyn Write) -> Result<(), CliError> {
    if let Some(c) = &b.channels {
        let sel = c.parse::<ChannelSel>().map_err(CliError)?;
        let (mut best, mut best_load, mut n) = (f64::INFINITY, f64::INFINITY, (0, 0));
        for _ in 0..b.repeat.max(1) {
            let t0 = std::time::Instant::now();
            let series = b.load.load_channels(&sel)?;
            let t1 = t0.elapsed().as_secs_f64();
            let rep = crate::core::noise::channels_report(series, &AllanSettings::default())
                .map_err(CliError::from)?;
            let t = t0.elapsed().as_secs_f64() - t1;
            n = (
                rep.channels.len(),
                rep.channels.first().map(|c| c.samples).unwrap_or(0),
            );
            best = best.min(t);
            best_load = best_load.min(t1);
        }
        writeln!(
            out,
            "{}: {} channels of {} samples, {} thread(s): overlapping octave Allan with intervals + fits of every channel: best {best:.3} s (load best {best_load:.3} s) over {} run(s)",
            b.load.path().display(),
            n.0,
            n.1,
            rayon::current_num_threads(),
            b.repeat.max(1)
        )
        .map_err(io)?;
        return Ok(());
    }
    let mut best = f64::INFINITY;
    let mut best_load = f64::INFINITY;
    let mut n = 0;
    for _ in 0..b.repeat.max(1) {
        let t0 = std::time::Instant::now();
        let series = b.load.load()?;
        let t1 = t0.elapsed().as_secs_f64();
        let rep = crate::core::noise::allan_report(&series, &AllanSettings::default())
            .map_err(CliError::from)?;
        let t = t0.elapsed().as_secs_f64();
        n = rep.input.samples;
        best = best.min(t);
        best_load = best_load.min(t1);
    }
    writeln!(
        out,
        "{}: {n} samples, load + overlapping octave Allan with intervals + fits: best {best:.3} s (load {best_load:.3} s) over {} run(s)",
        b.load.path().display(),
        b.repeat.max(1)
    )
    .map_err(io)?;
    Ok(())
}
