//! `check`: validate scenarios and print their warnings; writes nothing.

use std::path::PathBuf;

use crate::error::{Error, Result};
use crate::scenario;

/// What `check` was asked to do.
#[derive(Debug, Clone, clap::Args)]
pub struct CheckRequest {
    /// One or more scenario files.
    #[arg(required = true)]
    pub scenarios: Vec<PathBuf>,
}

pub(super) fn run(req: CheckRequest) -> Result<()> {
    let paths = &req.scenarios;
    let mut bad = 0;
    for p in paths {
        match scenario::load(p) {
            Ok(s) => {
                let obstacles = s.sim.obstacles.len();
                // "3 obstacles" when all are discs; "3 obstacles: 1 disc, 2 polygons"
                // when shapes are mixed in.
                let kinds: Vec<String> = ["disc", "polygon", "wall"]
                    .iter()
                    .filter_map(|kind| {
                        let n = s.sim.obstacles.iter().filter(|o| o.kind() == *kind).count();
                        (n > 0).then(|| format!("{n} {kind}{}", if n == 1 { "" } else { "s" }))
                    })
                    .collect();
                let detail = if s.sim.obstacles.iter().all(|o| o.as_disc().is_some()) {
                    String::new()
                } else {
                    format!(": {}", kinds.join(", "))
                };
                println!(
                    "ok: {} ({}: {} robots, {} s, {} obstacle{}{detail})",
                    p.display(),
                    s.name,
                    s.robot_count(),
                    s.sim.duration,
                    obstacles,
                    if obstacles == 1 { "" } else { "s" }
                );
                let mut warnings = scenario::warnings(&s);
                let b = super::telemetry_bytes(&s);
                if b > super::TELEMETRY_LIMIT_BYTES && !s.telemetry.chosen {
                    warnings.push(format!(
                        "telemetry: {} would take about {} at every frame; simulate and render refuse that without [telemetry] every or --telemetry-every",
                        s.telemetry.format.file_name(),
                        super::bytes_text(b)
                    ));
                }
                for w in warnings {
                    println!("warning: {}: {w}", p.display());
                }
            }
            Err(e) => {
                bad += 1;
                eprintln!("error: {e}");
            }
        }
    }
    if bad > 0 {
        return Err(Error::Usage(format!(
            "{bad} of {} scenario{} invalid",
            paths.len(),
            if paths.len() == 1 { " is" } else { "s are" }
        )));
    }
    Ok(())
}
