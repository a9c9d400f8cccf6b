//! SIGINT and SIGTERM: the first asks the run to stop cleanly at the next frame (the
//! stream checks [`check`]); a second exits at once. Installed by the binary only.

use std::sync::atomic::{AtomicUsize, Ordering};

use crate::error::{Error, Result};

/// The signal received, 0 while none.
static SIGNAL: AtomicUsize = AtomicUsize::new(0);

/// Installs the handlers (the binary calls this once, before any work).
pub fn install() -> Result<()> {
    #[cfg(unix)]
    {
        use signal_hook::consts::{SIGINT, SIGTERM};
        use std::sync::atomic::AtomicBool;
        use std::sync::Arc;
        let seen = Arc::new(AtomicBool::new(false));
        let fail =
            |e: std::io::Error| Error::Runtime(format!("cannot install signal handlers: {e}"));
        for sig in [SIGINT, SIGTERM] {
            // Registered first, so it sees the flag as the earlier signal left it: a
            // second signal exits at once with 128 + its number.
            signal_hook::flag::register_conditional_shutdown(sig, 128 + sig, seen.clone())
                .map_err(fail)?;
            signal_hook::flag::register(sig, seen.clone()).map_err(fail)?;
            signal_hook::flag::register_usize(sig, &SIGNAL, sig as usize).map_err(fail)?;
        }
    }
    Ok(())
}

/// An error once a signal has asked the run to stop.
pub fn check() -> Result<()> {
    match SIGNAL.load(Ordering::SeqCst) {
        0 => Ok(()),
        s => Err(Error::Interrupted {
            signal: s as i32,
            kept: String::new(),
        }),
    }
}
