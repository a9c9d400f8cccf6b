//! `simulate`: run a scenario and write summary.json and its telemetry (CSV or Parquet).

use std::path::PathBuf;
use std::time::Instant;

use super::{
    check_memory, check_telemetry_volume, out_dir, print_claims, write_summary, TelemetryArgs,
};
use crate::error::{Error, Result};
use crate::output::dir::OWNED;
use crate::output::telemetry::Telemetry;
use crate::output::{OutputDir, Owned};
use crate::scenario;
use crate::stream::FrameStream;

/// What `simulate` was asked to do.
#[derive(Debug, Clone, clap::Args)]
pub struct SimulateRequest {
    /// The scenario file (TOML).
    pub scenario: PathBuf,
    /// Output directory [default: output/<scenario name>].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Telemetry format and sampling (`--telemetry-format`, `--telemetry-every`).
    #[command(flatten)]
    pub telemetry: TelemetryArgs,
    /// Overwrite an existing, non-empty output directory.
    #[arg(long)]
    pub force: bool,
}

pub(super) fn run(req: SimulateRequest) -> Result<()> {
    let scn = scenario::load_with(&req.scenario, &req.telemetry.edits())?;
    check_memory(&scn)?;
    check_telemetry_volume(&scn)?;
    super::print_warnings(&req.scenario, &scn);
    let dir = OutputDir::check(&out_dir(&scn, req.out), req.force, Owned::Names(&OWNED))?;
    dir.create()?;
    let start = Instant::now();
    let mut tel = Telemetry::create(dir.path(), scn.telemetry)?;
    let tel_name = scn.telemetry.format.file_name();
    let summary = FrameStream::new(&scn.sim, scn.schedule())
        .run(&mut [&mut tel])
        .map_err(|e| match e {
            Error::Interrupted { signal, .. } => Error::Interrupted {
                signal,
                kept: format!("nothing kept (summary.json and {tel_name} are written at the end); run again with --force"),
            },
            e => e,
        })?;
    tel.finish()?;
    write_summary(&dir, &summary)?;
    eprintln!(
        "Simulated {} ({} robots, {} steps) in {:.2} s; wrote summary.json and {tel_name} to {}",
        scn.name,
        summary.robots,
        summary.steps,
        start.elapsed().as_secs_f64(),
        dir.path().display()
    );
    print_claims(&summary);
    Ok(())
}
