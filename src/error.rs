//! The one error type of the program; each variant's message says what to do next and
//! maps to an exit code (2 bad input, 1 runtime failure).

use std::path::PathBuf;

/// Everything that can go wrong; see [`Error::exit_code`].
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The scenario file could not be read (missing, not a regular file, too large, not
    /// UTF-8).
    #[error("{}: cannot read the scenario: {source}", path.display())]
    ReadScenario {
        /// The scenario file, as given.
        path: PathBuf,
        /// Why it could not be read.
        source: std::io::Error,
    },
    /// The scenario is invalid: every problem found, each naming its key.
    #[error("{}: invalid scenario ({} problem{}):\n{}", path.display(), problems.len(),
        if problems.len() == 1 { "" } else { "s" },
        problems.iter().map(|p| format!("  - {p}")).collect::<Vec<_>>().join("\n"))]
    Invalid {
        /// The scenario file, as given.
        path: PathBuf,
        /// One message per problem, in the order found.
        problems: Vec<String>,
    },
    /// The sweep file is invalid: every problem found, each naming its key.
    #[error("{}: invalid sweep file ({} problem{}):\n{}", path.display(), problems.len(),
        if problems.len() == 1 { "" } else { "s" },
        problems.iter().map(|p| format!("  - {p}")).collect::<Vec<_>>().join("\n"))]
    InvalidSweep {
        /// The sweep file, as given.
        path: PathBuf,
        /// One message per problem, in the order found.
        problems: Vec<String>,
    },
    /// Other bad input: a flag, an environment variable, an input file or folder that
    /// cannot be used, a frame size this adapter cannot draw (the message says which).
    #[error("{0}")]
    Usage(String),
    /// The output directory exists, is not empty, and `--force` was not given.
    #[error("output directory '{}' already exists and is not empty; pass --force to overwrite it or choose another --out", path.display())]
    OutputExists {
        /// The output directory.
        path: PathBuf,
    },
    /// An I/O operation failed.
    #[error("{context}: {source}")]
    Io {
        /// What was being done (`cannot write 'x'`).
        context: String,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// No wgpu adapter that gives a device was found.
    #[error("no GPU adapter found{detail}. formation-sim needs any wgpu adapter, a software one will do: on Debian/Ubuntu run `apt-get install -y mesa-vulkan-drivers` (lavapipe, Vulkan), or make sure Mesa's EGL/GL (llvmpipe) is installed; WGPU_BACKEND=vulkan|gl selects a backend")]
    NoAdapter {
        /// Which adapters were looked for, or the last device error, as a phrase that
        /// follows "no GPU adapter found" (starts with a space; empty for none).
        detail: String,
    },
    /// The GPU reported an error (a wgpu error while drawing, or a failed readback).
    #[error("GPU error: {0}")]
    Gpu(String),
    /// Writing the MP4 through ffmpeg failed (ffmpeg missing, did not start, or failed).
    #[error("{0}")]
    Video(String),
    /// Any other failure while running (writing a table, drawing a plot, ...).
    #[error("{0}")]
    Runtime(String),
    /// Images compared and found different (exit 1, like a failed check).
    #[error("{0}")]
    Mismatch(String),
    /// Stopped by SIGINT / SIGTERM (exit 128 + the signal); `kept` says what was kept
    /// and how to continue.
    #[error("interrupted by {}{}{kept}", signal_name(*signal), if kept.is_empty() { "" } else { ": " })]
    Interrupted {
        /// The signal number (2 SIGINT, 15 SIGTERM).
        signal: i32,
        /// What was kept and how to continue; empty when there is nothing to say.
        kept: String,
    },
}

impl Error {
    /// 2 for bad input (usage, unreadable or invalid scenario), 1 for runtime failures,
    /// 128 + the signal when interrupted (130 for SIGINT, 143 for SIGTERM).
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Interrupted { signal, .. } => 128 + signal,
            Error::ReadScenario { .. }
            | Error::Invalid { .. }
            | Error::InvalidSweep { .. }
            | Error::Usage(_)
            | Error::OutputExists { .. } => 2,
            Error::Io { .. }
            | Error::NoAdapter { .. }
            | Error::Gpu(_)
            | Error::Video(_)
            | Error::Runtime(_)
            | Error::Mismatch(_) => 1,
        }
    }

    /// An I/O failure, with `context` saying what was being done (`cannot write 'x'`).
    pub fn io(context: impl Into<String>, source: std::io::Error) -> Self {
        Error::Io {
            context: context.into(),
            source,
        }
    }
}

/// The signal's name, for messages.
pub(crate) fn signal_name(signal: i32) -> &'static str {
    match signal {
        2 => "SIGINT",
        15 => "SIGTERM",
        _ => "a signal",
    }
}

/// The program's result type: [`Error`] unless given.
pub type Result<T, E = Error> = std::result::Result<T, E>;
