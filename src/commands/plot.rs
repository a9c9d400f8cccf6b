//! `plot`: the paper's figures as PNG, from one run (no GPU).

use std::path::{Path, PathBuf};
use std::time::Instant;

use super::out_dir;
use crate::error::{Error, Result};
use crate::output::plots::{self, Series};
use crate::output::{OutputDir, Owned};
use crate::scenario;
use crate::stream::FrameStream;

/// What `plot` was asked to do.
#[derive(Debug, Clone, clap::Args)]
pub struct PlotRequest {
    /// The scenario file (TOML).
    pub scenario: PathBuf,
    /// Output directory [default: output/<scenario name>]; plots go to DIR/plots/.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Plot width in pixels.
    #[arg(long, default_value_t = crate::output::plots::DEFAULT_SIZE.0)]
    pub width: u32,
    /// Plot height in pixels.
    #[arg(long, default_value_t = crate::output::plots::DEFAULT_SIZE.1)]
    pub height: u32,
    /// Replace existing plots in DIR/plots/.
    #[arg(long)]
    pub force: bool,
}

/// Checks a plot size: big enough for axes and labels, not absurd.
pub(crate) fn check_plot_size(width: u32, height: u32) -> Result<()> {
    for (flag, v) in [("--width", width), ("--height", height)] {
        if !(200..=8192).contains(&v) {
            return Err(Error::Usage(format!(
                "{flag} {v}: plots must be between 200 and 8192 pixels a side"
            )));
        }
    }
    Ok(())
}

/// Where plots go: `DIR/plots`, which must be empty unless `force`; the program owns
/// the whole folder, and [`OutputDir::create`] empties it once nothing else can fail.
pub(crate) fn plots_dir(root: &Path, force: bool) -> Result<OutputDir> {
    OutputDir::check(&root.join("plots"), force, Owned::Everything)
}

pub(super) fn run(req: PlotRequest) -> Result<()> {
    if req.scenario.is_dir() {
        return sweep_plots(&req);
    }
    let scn = scenario::load(&req.scenario)?;
    let (width, height) = (req.width, req.height);
    check_plot_size(width, height)?;
    let dir = plots_dir(&out_dir(&scn, req.out), req.force)?;
    let start = Instant::now();
    let mut series = Series::new(&scn.sim);
    FrameStream::new(&scn.sim, scn.schedule()).run(&mut [&mut series])?;
    dir.create()?;
    let files = plots::write_all(&scn.sim, &series, dir.path(), width, height)?;
    eprintln!(
        "Wrote {} plots ({width}x{height}) to {} in {:.1} s",
        files.len(),
        dir.path().display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

/// `plot SWEEP_DIR`: the sweep's figures from its runs table.
fn sweep_plots(req: &PlotRequest) -> Result<()> {
    use crate::sweep::manifest::Manifest;
    let dir = &req.scenario;
    check_plot_size(req.width, req.height)?;
    let m = Manifest::read(dir).map_err(|e| {
        Error::Usage(format!(
            "plot: '{}' is a folder but not a sweep's output ({e}); give a scenario file or a folder `sweep` wrote",
            dir.display()
        ))
    })?;
    let plots_dir = plots_dir(req.out.as_deref().unwrap_or(dir), req.force)?;
    let start = Instant::now();
    plots_dir.create()?;
    let (files, runs) = sweep_figures(dir, &m, plots_dir.path(), (req.width, req.height))?;
    eprintln!(
        "Wrote {} sweep plots ({}x{}) from {runs} runs to {} in {:.1} s",
        files.len(),
        req.width,
        req.height,
        plots_dir.path().display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

/// Most runs per grid point whose values a figure draws: a point with more draws
/// every k-th run (in replicate order), so that drawing stays flat in memory too. The
/// numbers in the figures' intervals and in stats.md are always over every run.
pub(crate) const PLOTTED_RUNS: u64 = 4096;

/// Draws the figures of the sweep in `dir` into `plots` (created); returns the files
/// and the number of runs in the table.
pub(super) fn sweep_figures(
    dir: &Path,
    m: &crate::sweep::manifest::Manifest,
    plots: &Path,
    (width, height): (u32, u32),
) -> Result<(Vec<PathBuf>, u64)> {
    use crate::sweep::finish::stats_of;
    use crate::sweep::journal::scan;
    let table = dir.join("runs.csv");
    // The statistics as `sweep` wrote them (recomputed: the table is the record).
    let stats = stats_of(&table, &m.grid)?;
    let n = m.grid.point_count();
    let stride: Vec<u64> = stats
        .iter()
        .map(|st| st.n.div_ceil(PLOTTED_RUNS).max(1))
        .collect();
    let mut seen = vec![0u64; n];
    let mut sampled = vec![0u64; n];
    let mut at = vec![Vec::new(); n];
    let mut clear = vec![Vec::new(); n];
    let mut count = 0u64;
    scan(&table, &m.grid, |r| {
        count += 1;
        let p = r.point as usize;
        if p >= n {
            return;
        }
        seen[p] += 1;
        if !(seen[p] - 1).is_multiple_of(stride[p]) {
            return;
        }
        sampled[p] += 1;
        if let Some(o) = &r.outcome {
            if r.converged() {
                at[p].extend(o.converged_at);
            }
            clear[p].extend(o.min_clearance);
        }
    })?;
    for v in at.iter_mut().chain(clear.iter_mut()) {
        v.sort_by(f64::total_cmp);
    }
    let g = &m.grid;
    let axes = g
        .keys
        .iter()
        .map(|k| plots::SweepAxis {
            key: k.key.clone(),
            values: k
                .values
                .iter()
                .map(|v| match v {
                    toml::Value::String(s) => s.clone(),
                    v => v.to_string(),
                })
                .collect(),
        })
        .collect();
    let points = stats
        .iter()
        .zip(at.into_iter().zip(clear))
        .map(|(st, (converged_at, clearance))| plots::SweepPoint {
            label: g.describe(st.point),
            choice: g.choice(st.point),
            runs_drawn: sampled[st.point],
            converged_fraction: st.converged_fraction,
            ci95: (st.converged_ci95.low, st.converged_ci95.high),
            converged_at,
            clearance,
        })
        .collect();
    let data = plots::SweepData {
        name: &m.sweep,
        axes,
        points,
        duration: m.duration,
        min_clearance: m.criteria.min_clearance,
    };
    let files = plots::write_sweep(&data, plots, width, height)?;
    Ok((files, count))
}
