//! Cooperative cancellation of long computations.
//!
//! A [`Cancel`] token is shared between whoever started a computation (the GUI's job) and the
//! computation itself, which checks it at its loops: the ARMA grid between and inside fits (each
//! likelihood evaluation), the filters per block of samples, the loaders per chunk of input.
//! A cancelled computation returns its module's `Cancelled` error; nothing partial escapes.
//! The token never changes a result that is not cancelled, so determinism is kept.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// A shared flag: `cancel()` from any thread, `is_cancelled()` at the loops.
#[derive(Debug, Clone, Default)]
pub struct Cancel(Arc<AtomicBool>);

impl Cancel {
    pub fn new() -> Self {
        Cancel::default()
    }
    pub fn cancel(&self) {
        self.0.store(true, Ordering::Relaxed);
    }
    pub fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

/// `Some(token)` is cancelled; `None` never is.
pub fn cancelled(c: Option<&Cancel>) -> bool {
    c.is_some_and(Cancel::is_cancelled)
}

/// Samples between two checks of the token in per-sample loops (filters, loaders).
pub const CHECK_EVERY: usize = 1 << 14;
