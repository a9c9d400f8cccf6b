//! `plot`: the paper's figures as PNG, from one run (no GPU).

use std::path::{Path, PathBuf};
use std::time::Instant;

use super::out_dir;
use crate::error::{Error, Result};
use crate::output::plots::{self, Series};
use crate::scenario;
use crate::stream::FrameStream;

#[derive(Debug, Clone)]
pub struct PlotRequest {
    pub scenario: PathBuf,
    pub out: Option<PathBuf>,
    pub width: u32,
    pub height: u32,
    pub force: bool,
}

/// Checks a plot size: big enough for axes and labels, not absurd.
pub fn check_plot_size(width: u32, height: u32) -> Result<()> {
    for (flag, v) in [("--width", width), ("--height", height)] {
        if !(200..=8192).contains(&v) {
            return Err(Error::Usage(format!(
                "{flag} {v}: plots must be between 200 and 8192 pixels a side"
            )));
        }
    }
    Ok(())
}

/// Where plots go: `DIR/plots`, which must be empty unless `force` (then
/// [`PlotsDir::clear`] empties it, once nothing else can fail first).
pub struct PlotsDir {
    pub path: PathBuf,
    stale: bool,
}

impl PlotsDir {
    pub fn check(root: &Path, force: bool) -> Result<PlotsDir> {
        let path = root.join("plots");
        let mut stale = false;
        if path.is_dir() {
            stale = std::fs::read_dir(&path)
                .map_err(|e| Error::io(format!("cannot read '{}'", path.display()), e))?
                .next()
                .is_some();
            if stale && !force {
                return Err(Error::OutputExists { path });
            }
        }
        Ok(PlotsDir { path, stale })
    }

    /// Removes the old plots (only with `force`, checked in [`PlotsDir::check`]).
    pub fn clear(&mut self) -> Result<()> {
        if self.stale && self.path.exists() {
            std::fs::remove_dir_all(&self.path).map_err(|e| {
                Error::io(format!("cannot remove old '{}'", self.path.display()), e)
            })?;
            self.stale = false;
        }
        Ok(())
    }
}

pub(super) fn run(req: PlotRequest) -> Result<()> {
    let scn = scenario::load(&req.scenario)?;
    let (width, height) = (req.width, req.height);
    check_plot_size(width, height)?;
    let mut dir = PlotsDir::check(&out_dir(&scn, req.out), req.force)?;
    let start = Instant::now();
    let mut series = Series::new(&scn.sim);
    FrameStream::new(&scn.sim, scn.schedule()).run(&mut [&mut series])?;
    dir.clear()?;
    let files = plots::write_all(&scn.sim, &series, &dir.path, width, height)?;
    eprintln!(
        "Wrote {} plots ({width}x{height}) to {} in {:.1} s",
        files.len(),
        dir.path.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
