//! The one error type of the program; each variant's message says what to do next and
//! maps to an exit code (2 bad input, 1 runtime failure).

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error("{}: cannot read the scenario: {source}", path.display())]
    ReadScenario {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: invalid scenario ({} problem{}):\n{}", path.display(), problems.len(),
        if problems.len() == 1 { "" } else { "s" },
        problems.iter().map(|p| format!("  - {p}")).collect::<Vec<_>>().join("\n"))]
    Invalid {
        path: PathBuf,
        problems: Vec<String>,
    },
    #[error("{}: invalid sweep file ({} problem{}):\n{}", path.display(), problems.len(),
        if problems.len() == 1 { "" } else { "s" },
        problems.iter().map(|p| format!("  - {p}")).collect::<Vec<_>>().join("\n"))]
    InvalidSweep {
        path: PathBuf,
        problems: Vec<String>,
    },
    #[error("{0}")]
    Usage(String),
    #[error("output directory '{}' already exists and is not empty; pass --force to overwrite it or choose another --out", path.display())]
    OutputExists { path: PathBuf },
    #[error("{context}: {source}")]
    Io {
        context: String,
        source: std::io::Error,
    },
    #[error("no GPU adapter found{detail}. formation-sim needs any wgpu adapter, a software one will do: on Debian/Ubuntu run `apt-get install -y mesa-vulkan-drivers` (lavapipe, Vulkan), or make sure Mesa's EGL/GL (llvmpipe) is installed; WGPU_BACKEND=vulkan|gl selects a backend")]
    NoAdapter { detail: String },
    #[error("GPU error: {0}")]
    Gpu(String),
    #[error("{0}")]
    Video(String),
    #[error("{0}")]
    Runtime(String),
    /// Images compared and found different (exit 1, like a failed check).
    #[error("{0}")]
    Mismatch(String),
    /// Stopped by SIGINT / SIGTERM (exit 128 + the signal); `kept` says what was kept
    /// and how to continue.
    #[error("interrupted by {}{}{kept}", signal_name(*signal), if kept.is_empty() { "" } else { ": " })]
    Interrupted { signal: i32, kept: String },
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

pub type Result<T, E = Error> = std::result::Result<T, E>;
