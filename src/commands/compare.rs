//! `compare`: the golden-image comparison as a command.

use std::path::PathBuf;

use crate::compare::{self, Tolerance};
use crate::error::{Error, Result};
use crate::output::dir::write_atomic;
use crate::output::png_file::{encode_png, read_png};

#[derive(Debug, Clone)]
pub struct CompareRequest {
    pub expected: PathBuf,
    pub actual: PathBuf,
    pub diff: Option<PathBuf>,
    pub threshold: u8,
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
