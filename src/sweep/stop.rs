//! Clean stops: SIGINT (Ctrl-C) or SIGTERM (Slurm at its time limit, then SIGKILL after
//! KillWait, 30 s by default) asks the running sweep to stop. The sweep then starts no
//! further case and cuts the running ones at their next step (their rows are not
//! written: `--resume` runs them again from the start, with the values an uninterrupted
//! run gives); it flushes every case that had finished and exits non-zero. A second
//! signal exits at once.

use std::sync::atomic::{AtomicI32, Ordering};

/// The signal that asked for the stop, 0 while none has.
static SIGNAL: AtomicI32 = AtomicI32::new(0);

extern "C" fn on_signal(signal: libc::c_int) {
    // Only async-signal-safe work here: an atomic swap, and `_exit` on the second.
    if SIGNAL.swap(signal, Ordering::SeqCst) != 0 {
        unsafe { libc::_exit(128 + signal) };
    }
}

/// Installs the handler for SIGINT and SIGTERM (idempotent).
pub fn install() {
    let handler = on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
    // SAFETY: the handler does only async-signal-safe work.
    unsafe {
        libc::signal(libc::SIGINT, handler);
        libc::signal(libc::SIGTERM, handler);
    }
}

/// The signal that asked the sweep to stop, if one has.
pub fn requested() -> Option<Signal> {
    match SIGNAL.load(Ordering::SeqCst) {
        0 => None,
        s if s == libc::SIGINT => Some(Signal::Interrupt),
        _ => Some(Signal::Terminate),
    }
}

/// The flag a case's recorder polls at every step.
pub fn flag() -> &'static AtomicI32 {
    &SIGNAL
}

/// Which signal stopped a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Signal {
    Interrupt,
    Terminate,
}

impl Signal {
    pub fn name(self) -> &'static str {
        match self {
            Signal::Interrupt => "SIGINT",
            Signal::Terminate => "SIGTERM",
        }
    }
}
