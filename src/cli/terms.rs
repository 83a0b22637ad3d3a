//! The five noise terms as flags (`--q … --r`), shared by simulate, theory, plan, envelope and exercise.

use super::*;

/// The five noise terms, in native units (the rate's unit U), as `simulate`, `theory` and
/// `envelope` take them (0: absent).
#[derive(Args, Debug, Clone, Copy)]
pub struct TermArgs {
    /// quantization noise Q (native units, e.g. deg)
    #[arg(long, default_value_t = 0.0)]
    pub q: f64,
    /// angle random walk N (e.g. deg/√s)
    #[arg(long, default_value_t = 0.0)]
    pub n: f64,
    /// bias instability B (e.g. deg/s)
    #[arg(long, default_value_t = 0.0)]
    pub b: f64,
    /// rate random walk K (e.g. deg/s/√s)
    #[arg(long, default_value_t = 0.0)]
    pub k: f64,
    /// rate ramp R (e.g. deg/s²)
    #[arg(long, default_value_t = 0.0)]
    pub r: f64,
}

impl TermArgs {
    /// The five flags' values.
    pub fn terms(&self) -> crate::core::units::Terms<f64> {
        crate::core::units::Terms([self.q, self.n, self.b, self.k, self.r])
    }

    /// A static simulation of these terms.
    pub fn sim_spec(&self, rate_hz: f64, duration_s: f64, units: Unit, seed: u64) -> SimSpec {
        SimSpec {
            rate_hz,
            duration_s,
            units,
            seed,
            terms: self.terms(),
            ..Default::default()
        }
    }

    /// The theory of these terms (no Gauss–Markov term, no sine).
    pub fn theory_spec(
        &self,
        rate_hz: f64,
        duration_s: f64,
    ) -> crate::core::noise::theory::TheorySpec {
        crate::core::noise::theory::TheorySpec {
            rate_hz,
            duration_s,
            terms: self.terms(),
            ..Default::default()
        }
    }
}

pub(crate) fn parse_term(s: &str) -> Result<Term, String> {
    Term::ALL
        .into_iter()
        .find(|t| t.name().eq_ignore_ascii_case(s.trim()))
        .ok_or_else(|| format!("{s:?} is not a noise term (Q, N, B, K or R)"))
}
