//! What each subcommand does, from a request the command line has already parsed.
//! Library code returns values; printing happens here and in `main.rs` only.

#![allow(
    clippy::print_stdout,
    clippy::print_stderr,
    reason = "the commands are where the program talks to its user"
)]

mod beside;
mod check;
mod compare;
mod plot;
pub mod render;
mod simulate;
mod sweep;

use std::path::{Path, PathBuf};

use crate::environment::Environment;
use crate::error::{Error, Result};
use crate::output::dir::write_atomic;
use crate::output::OutputDir;
use crate::scenario::{Override, Scenario};
use crate::sim::Summary;

pub use check::CheckRequest;
pub use compare::CompareRequest;
pub use plot::PlotRequest;
pub use render::RenderRequest;
pub use simulate::SimulateRequest;
pub use sweep::{MergeRequest, SweepRequest};

/// One invocation of the program: the subcommand and its arguments.
#[derive(Debug, Clone, clap::Subcommand)]
pub enum Request {
    /// Run a scenario and render every frame off-screen to frames/frame_NNNNNN.png, plus
    /// summary.json and telemetry.csv. Works on any wgpu adapter, a CPU one included.
    Render(RenderRequest),
    /// Run a scenario and write summary.json and telemetry.csv (no GPU needed).
    Simulate(SimulateRequest),
    /// Compare two PNG frames as the golden-image test does: prints the number of
    /// differing pixels and the largest channel difference. Exit 0 within tolerance,
    /// 1 when not, 2 for unreadable input.
    Compare(CompareRequest),
    /// Plot the paper's figures for a scenario into DIR/plots/: headings θ_i(t),
    /// consensus variables against k, x_i − x_j and y_i − y_j against their targets,
    /// formation error and clearance against t, trajectories. No GPU needed.
    Plot(PlotRequest),
    /// Validate scenarios and print warnings; writes nothing.
    Check(CheckRequest),
    /// Run a sweep: every grid point × replicate of a sweep file, in parallel, into
    /// DIR: runs.csv and runs.parquet (one row per run), stats.json and stats.md (per
    /// grid point: converged fraction with a 95 % Wilson interval, converged_at and
    /// clearance quantiles, failures) and manifest.json. No GPU needed.
    Sweep(SweepRequest),
    /// Merge the folders of a sharded sweep into one: refuses folders of different
    /// sweeps or versions; writes the same files as an unsharded sweep and exits 1,
    /// naming them, when runs are missing or duplicated.
    Merge(MergeRequest),
}

/// Runs one request in the environment `env` (parsed once, in `main.rs`).
pub fn run(req: Request, env: &Environment) -> Result<()> {
    match req {
        Request::Render(r) if !r.beside.is_empty() => beside::run(r, env),
        Request::Render(r) => render::run(r, env),
        Request::Simulate(r) => simulate::run(r),
        Request::Compare(r) => compare::run(r),
        Request::Plot(r) => plot::run(r),
        Request::Check(r) => check::run(r),
        Request::Sweep(r) => sweep::run(r),
        Request::Merge(r) => sweep::merge(r),
    }
}

/// The format a `--telemetry-format` flag may choose.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum TelemetryFormatArg {
    /// telemetry.csv
    Csv,
    /// telemetry.parquet (typed columns, zstd)
    Parquet,
}

impl TelemetryFormatArg {
    /// The `telemetry.format` value it stands for.
    fn key_value(self) -> &'static str {
        match self {
            TelemetryFormatArg::Csv => "csv",
            TelemetryFormatArg::Parquet => "parquet",
        }
    }
}

/// The telemetry flags `render` and `simulate` share.
#[derive(Debug, Clone, clap::Args)]
pub struct TelemetryArgs {
    /// Telemetry rows every Nth frame (0: header only, for big swarms) [default: 1; a
    /// run whose telemetry would exceed 1 GiB needs it given explicitly].
    #[arg(long, value_name = "N")]
    pub telemetry_every: Option<u32>,
    /// Telemetry file format: csv (telemetry.csv) or parquet (telemetry.parquet: typed
    /// columns, zstd) [default: telemetry.format, csv].
    #[arg(long, value_enum, value_name = "FORMAT")]
    pub telemetry_format: Option<TelemetryFormatArg>,
}

impl TelemetryArgs {
    /// The scenario key edits these flags make.
    fn edits(&self) -> Vec<Override> {
        let mut e = Vec::new();
        if let Some(n) = self.telemetry_every {
            e.push(Override::set("telemetry.every", n, "--telemetry-every"));
        }
        if let Some(f) = self.telemetry_format {
            e.push(Override::set(
                "telemetry.format",
                f.key_value(),
                "--telemetry-format",
            ));
        }
        e
    }
}

/// `output/<name>` unless `--out` says otherwise.
pub fn out_dir(scn: &Scenario, out: Option<PathBuf>) -> PathBuf {
    out.unwrap_or_else(|| Path::new("output").join(&scn.name))
}

pub(crate) fn write_summary(dir: &OutputDir, summary: &Summary) -> Result<()> {
    let mut json = serde_json::to_string_pretty(summary)
        .map_err(|e| Error::Runtime(format!("cannot encode summary.json: {e}")))?;
    json.push('\n');
    write_atomic(&dir.join("summary.json"), json.as_bytes())
}

/// A short human-readable digest of the summary on stderr.
fn print_claims(s: &Summary) {
    let conv = s
        .formation_converged_at
        .map(|t| format!("converged at {t:.2} s"))
        .unwrap_or_else(|| "not converged".into());
    eprintln!(
        "  formation error {:.4} m ({conv}); mean |θ| last 5 s {:.4} rad; ṽ = {:.4} m/s",
        s.final_.formation_error, s.final_.mean_abs_heading_last_5s, s.consensus.speed
    );
    let g = &s.graph;
    if !g.connected_throughout {
        eprintln!(
            "  warning: the communication graph split at t = {:.2} s (up to {} components)",
            g.first_disconnected_at.unwrap_or(0.0),
            g.max_components
        );
    }
    if let Some(c) = s.obstacles.min_clearance {
        eprintln!(
            "  obstacles: min clearance {c:.3} m, {} AVOID episodes, {} collisions",
            s.obstacles.avoid_episodes, s.obstacles.collisions
        );
    }
    let o = &s.obstacles;
    if let Some(r) = o.longest_avoid_robot {
        eprintln!(
            "  longest AVOID episode {:.2} s (robot {r}); {} robots still in AVOID at the end",
            o.longest_avoid_episode, o.in_avoid_at_end
        );
    }
    if o.in_avoid_at_end > 0 {
        eprintln!(
            "  warning: {} robots are still in AVOID at the end: a robot that stays there is trapped (longest episode {:.1} s)",
            o.in_avoid_at_end, o.longest_avoid_episode
        );
    }
    let c = &s.contacts;
    if s.robot_pairs_in_contact > 0 || s.obstacles.collisions > 0 || !c.crashed.is_empty() {
        let kind = if c.robots == "pass" {
            "overlapped (point robots)"
        } else {
            "touched"
        };
        eprintln!(
            "  bodies ({} against obstacles, {} between robots): {} robot pairs {kind}, {:.1} pair-s; {:.1} robot-s against obstacles",
            c.obstacles,
            c.robots,
            s.robot_pairs_in_contact,
            c.robot_contact_time,
            c.obstacle_contact_time
        );
    }
    if let Some(first) = c.crashed.first() {
        let hit = match (first.obstacle, first.other_robot) {
            (Some(k), _) => format!("obstacles.{k}"),
            (_, Some(j)) => format!("robot {j}"),
            _ => "something".into(),
        };
        eprintln!(
            "  warning: {} robots crashed (physics = \"stop\"); the first, robot {}, hit {hit} at t = {:.2} s",
            c.crashed.len(),
            first.robot,
            first.t
        );
    }
    eprintln!("  digest {}", s.digest);
}

/// Above this, telemetry is refused unless asked for explicitly.
pub(crate) const TELEMETRY_LIMIT_BYTES: f64 = (1u64 << 30) as f64;

/// About how many bytes the telemetry of `scn` will take, on the high side: 256 per CSV
/// row (rows measure 190–210), 64 per Parquet row (they measure about 40), one set of rows per distinct step
/// among the kept frames.
pub(crate) fn telemetry_bytes(scn: &Scenario) -> f64 {
    let every = scn.telemetry.every;
    if every == 0 {
        return 100.0;
    }
    let kept = scn.schedule().len().div_ceil(every) as f64;
    let samples = kept.min(scn.sim.steps as f64 + 1.0);
    samples * scn.robot_count() as f64 * scn.telemetry.format.bytes_per_row()
}

/// Human units: "225 GB", "3.1 MB".
pub(crate) fn bytes_text(b: f64) -> String {
    match b {
        b if b >= 1e9 => format!("{:.0} GB", b / 1e9),
        b if b >= 1e6 => format!("{:.0} MB", b / 1e6),
        b => format!("{:.0} kB", b / 1e3),
    }
}

/// Refuses a run whose telemetry would exceed [`TELEMETRY_LIMIT_BYTES`] unless the
/// user chose the telemetry rate (`[telemetry] every` or `--telemetry-every`).
fn check_telemetry_volume(scn: &Scenario) -> Result<()> {
    let b = telemetry_bytes(scn);
    if b > TELEMETRY_LIMIT_BYTES && !scn.telemetry.chosen {
        return Err(Error::Usage(format!(
            "{} would take about {} ({} robots × {} frames); set [telemetry] every = N \
             in the scenario or pass --telemetry-every N for every Nth frame (0: the header only), \
             or --telemetry-every 1 to write it all anyway",
            scn.telemetry.format.file_name(),
            bytes_text(b),
            scn.robot_count(),
            scn.schedule().len()
        )));
    }
    Ok(())
}

/// Refuses a run whose estimated memory ([`crate::sim::SimConfig::memory_estimate`])
/// exceeds what this process can get (the memory available, or what the address-space
/// limit, `ulimit -v`, leaves), before anything big is allocated: a failed allocation
/// would abort the process instead.
fn check_memory(scn: &Scenario) -> Result<()> {
    let need = scn.sim.memory_estimate();
    let Some((have, what)) = memory_available() else {
        return Ok(());
    };
    if need > have {
        return Err(Error::Usage(format!(
            "a run of {} robots needs about {} of memory, more than the {} {what}; \
             use fewer robots (formation.count)",
            scn.robot_count(),
            bytes_text(need as f64),
            bytes_text(have as f64)
        )));
    }
    Ok(())
}

/// The bytes this process can still allocate and what bounds them: the smaller of the
/// system's available memory and the room the address-space limit leaves. `None` where
/// neither can be read (not Linux).
fn memory_available() -> Option<(u64, &'static str)> {
    let field = |text: &str, name: &str| -> Option<u64> {
        let line = text.lines().find(|l| l.starts_with(name))?;
        line[name.len()..].split_whitespace().next()?.parse().ok()
    };
    let meminfo = std::fs::read_to_string("/proc/meminfo").ok();
    let avail = meminfo
        .as_deref()
        .and_then(|t| field(t, "MemAvailable:"))
        .map(|kib| (kib * 1024, "available on this machine"));
    let limits = std::fs::read_to_string("/proc/self/limits").ok();
    let status = std::fs::read_to_string("/proc/self/status").ok();
    let address = limits
        .as_deref()
        .and_then(|t| field(t, "Max address space"))
        .and_then(|limit| {
            let used = status.as_deref().and_then(|t| field(t, "VmSize:"))? * 1024;
            Some((
                limit.saturating_sub(used),
                "left under the address-space limit (ulimit -v)",
            ))
        });
    match (avail, address) {
        (Some(a), Some(b)) => Some(if b.0 < a.0 { b } else { a }),
        (a, b) => a.or(b),
    }
}

/// The scenario's warnings, once, at the start of a run (as `check` prints them).
fn print_warnings(path: &Path, scn: &Scenario) {
    for w in crate::scenario::warnings(scn) {
        eprintln!("warning: {}: {w}", path.display());
    }
}
