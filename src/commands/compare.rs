//! `compare`: the golden-image comparison as a command.

use std::path::PathBuf;

use crate::compare::{self, Tolerance};
use crate::error::{Error, Result};
use crate::output::dir::write_atomic;
use crate::output::png_file::{encode_png, read_png};

/// What `compare` was asked to do.
#[derive(Debug, Clone, clap::Args)]
pub struct CompareRequest {
    /// The expected (reference) image.
    pub expected: PathBuf,
    /// The actual image.
    pub actual: PathBuf,
    /// Write a diff image here: differences in red over a faded expected frame.
    #[arg(long)]
    pub diff: Option<PathBuf>,
    /// A pixel differs when a channel differs by more than this (0–255).
    #[arg(long, default_value_t = Tolerance::default().threshold)]
    pub threshold: u8,
    /// Most differing pixels still within tolerance.
    #[arg(long, default_value_t = Tolerance::default().max_pixels)]
    pub max_pixels: usize,
}

pub(super) fn run(req: CompareRequest) -> Result<()> {
    let (expected, actual, threshold) = (&req.expected, &req.actual, req.threshold);
    let (a, b) = (read_png(expected)?, read_png(actual)?);
    // Different sizes are a difference, not unreadable input: exit 1.
    let c = compare::compare(&a, &b, threshold).map_err(|e| {
        Error::Mismatch(format!(
            "{} vs {}: {e}",
            expected.display(),
            actual.display()
        ))
    })?;
    if let Some(path) = &req.diff {
        let img = compare::diff_image(&a, &b, threshold);
        write_atomic(path, &encode_png(&img)?)?;
    }
    let tol = Tolerance {
        threshold,
        max_pixels: req.max_pixels,
    };
    println!(
        "{} of {} pixels differ by more than {threshold} (max channel difference {}); allowed {}",
        c.differing, c.total, c.max_diff, req.max_pixels
    );
    if c.within(&tol) {
        Ok(())
    } else {
        Err(Error::Mismatch(format!(
            "{} and {} differ beyond tolerance",
            expected.display(),
            actual.display()
        )))
    }
}
