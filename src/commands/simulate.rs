//! `simulate`: run a scenario and write summary.json and its telemetry (CSV or Parquet).

use std::path::PathBuf;
use std::time::Instant;

use super::{check_memory, check_telemetry_volume, out_dir, print_claims, write_summary};
use crate::error::{Error, Result};
use crate::output::telemetry::{Telemetry, TelemetrySettings};
use crate::output::OutputDir;
use crate::scenario;
use crate::stream::FrameStream;

#[derive(Debug, Clone)]
pub struct SimulateRequest {
    pub scenario: PathBuf,
    pub out: Option<PathBuf>,
    /// `--telemetry-every`, if given.
    pub telemetry_every: Option<usize>,
    /// `--telemetry-format`, if given.
    pub telemetry_format: Option<crate::output::telemetry::TelemetryFormat>,
    pub force: bool,
}

pub(super) fn run(req: SimulateRequest) -> Result<()> {
    let mut scn = scenario::load(&req.scenario)?;
    if let Some(every) = req.telemetry_every {
        scn.telemetry = TelemetrySettings {
            every,
            chosen: true,
            ..scn.telemetry
        };
    }
    if let Some(format) = req.telemetry_format {
        scn.telemetry.format = format;
    }
    check_memory(&scn)?;
    check_telemetry_volume(&scn)?;
    super::print_warnings(&req.scenario, &scn);
    let dir = OutputDir::check(&out_dir(&scn, req.out), req.force)?;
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
