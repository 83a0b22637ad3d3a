//! `gyrolab plan`: how long to record, from core's planner.

use super::*;

#[derive(Args, Debug)]
pub struct PlanArgs {
    #[command(flatten)]
    pub terms: TermArgs,
    /// sample rate (Hz; default: the bundled sample's)
    #[arg(long, default_value_t = crate::core::session::defaults::rate_hz())]
    pub rate: f64,
    /// the record length to judge (s; default: the bundled sample's)
    #[arg(long, default_value_t = crate::core::session::defaults::duration_s())]
    pub duration: f64,
    /// the term to plan for: Q, N, B, K or R (default: every term set)
    #[arg(long, value_parser = parse_term)]
    pub term: Option<Term>,
    /// the target: the term's 68 % interval within ±PCT % of its value
    #[arg(long, value_name = "PCT", conflicts_with = "resolved")]
    pub within: Option<f64>,
    /// the target: the term resolved (68 % interval excludes 0, half-width under 50 %); the
    /// default
    #[arg(long)]
    pub resolved: bool,
    #[arg(long, default_value = "deg/s")]
    pub units: Unit,
    /// also write the figure: each term's interval against record length, the target, this
    /// record
    #[arg(long, value_name = "FILE.png|FILE.svg")]
    pub plot: Option<PathBuf>,
    /// JSON: {"sentence", "plans": [{"term", "target", "duration_s", "current", "proposed",
    /// "curve"}]}
    #[arg(long)]
    pub json: bool,
}

pub(crate) fn plan_cmd(p: &PlanArgs, out: &mut dyn Write) -> Result<(), CliError> {
    use crate::core::noise::planner::{self, Target};
    use crate::core::units::sig;
    let spec = p.terms.theory_spec(p.rate, p.duration);
    spec.check().map_err(|e| CliError(format!("plan: {e}")))?;
    let target = match p.within {
        Some(pct) if !(pct.is_finite() && pct > 0.0 && pct < 100.0) => {
            return Err(CliError(format!(
                "plan: --within is a percentage in (0, 100), got {pct}"
            )));
        }
        Some(pct) => Target::Within(pct / 100.0),
        None => Target::Resolved,
    };
    let rep = planner::plan_report(&spec, p.term, target, p.units.symbol()).map_err(|e| {
        CliError(match e {
            planner::PlanError::NoTerms => {
                "plan: no terms set (give --q, --n, --b, --k or --r)".into()
            }
            e => format!("plan: {e}"),
        })
    })?;
    if let Some(path) = &p.plot {
        let format = plot_format(path)?;
        let fig = crate::core::figure::planner::plan_figure(&rep.plans, p.duration);
        write_figure(&fig, format, path).map_err(CliError::from)?;
    }
    if p.json {
        return crate::core::export::write_json(&mut *out, &rep).map_err(CliError::from);
    }
    let (plans, sentence) = (&rep.plans, &rep.sentence);
    let print = |out: &mut dyn Write| -> std::io::Result<()> {
        for pl in plans.iter() {
            let name = pl.term.name();
            match (pl.duration_s, pl.proposed) {
                (Some(d), Some(pr)) => writeln!(
                    out,
                    "{name} {}: record about {} ({} s), read at τ = {} s ({} clusters, EDF {:.1}): 68 % interval {:.3}…{:.3} × {name}",
                    pl.target.describe(),
                    planner::say_duration(d),
                    sig(d, 3),
                    sig(pr.tau_s, 3),
                    pr.clusters,
                    pr.edf,
                    pr.rel_lo,
                    pr.rel_hi
                )?,
                _ => writeln!(
                    out,
                    "{name} {}: not within {}",
                    pl.target.describe(),
                    planner::say_duration(planner::MAX_PLAN_S)
                )?,
            }
            match pl.current {
                Some(c) => writeln!(
                    out,
                    "  at {}: ±{} %{}",
                    planner::say_duration(p.duration),
                    sig(100.0 * c.half_width, 2),
                    if c.at_end {
                        " (the floor lies beyond the record: an upper bound)"
                    } else {
                        ""
                    }
                )?,
                None => writeln!(
                    out,
                    "  at {}: cannot be read",
                    planner::say_duration(p.duration)
                )?,
            }
        }
        writeln!(out, "{sentence}")
    };
    print(out).map_err(io)
}
