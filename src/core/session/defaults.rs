//! The defaults of the simulated and theoretical sources, once: `gyrolab simulate`, `theory`,
//! `plan`, `envelope` and `exercise` take the terms alone and the window's simulate form and
//! Teach view start from the same spec. Rate, length and units are the bundled sample's
//! ([`crate::core::simulate::sample_spec`]: 100 Hz, 2 h, deg/s), so a spec typed without them
//! describes a log like the one gyrolab ships.

use crate::core::simulate::{self, SimSpec};
use crate::core::units::Unit;

/// The sample rate a simulation or a theory takes when none is given (Hz): the sample's.
pub fn rate_hz() -> f64 {
    simulate::sample_spec().rate_hz
}

/// The record length a simulation, theory or plan takes when none is given (s): the sample's.
pub fn duration_s() -> f64 {
    simulate::sample_spec().duration_s
}

/// The units of a simulation or theory when none are given: the sample's.
pub fn units() -> Unit {
    simulate::sample_spec().units
}

/// The seed of `gyrolab simulate` and `envelope`'s first run.
pub const SEED: u64 = 0;
/// The seed of `gyrolab exercise` (another than the sample's, so an exercise is not the sample).
pub const EXERCISE_SEED: u64 = 1;
/// Simulated runs of `gyrolab envelope` and the Teach view's envelope.
pub const ENVELOPE_RUNS: usize = 200;
pub use crate::core::noise::theory::THEORY_PER_DECADE;

/// A spec with no noise at the default rate, length, units and seed: the terms are set on it.
pub fn spec() -> SimSpec {
    SimSpec {
        rate_hz: rate_hz(),
        duration_s: duration_s(),
        units: units(),
        seed: SEED,
        ..SimSpec::default()
    }
}

/// What the window's simulate form starts from: the sample's terms, rate and length (its seed
/// is the simulate command's).
pub fn form_spec() -> SimSpec {
    SimSpec {
        seed: SEED,
        ..simulate::sample_spec()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::units::Term;

    #[test]
    fn the_defaults_are_the_samples_rate_and_length() {
        let s = simulate::sample_spec();
        assert_eq!(spec().rate_hz, s.rate_hz);
        assert_eq!(spec().duration_s, s.duration_s);
        assert_eq!(form_spec().terms[Term::N], s.terms[Term::N]);
        assert_eq!(spec().terms[Term::N], 0.0);
    }
}
