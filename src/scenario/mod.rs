//! Scenarios: TOML files parsed into a serde mirror (`file.rs`) and validated into the
//! [`Scenario`] the commands use: a simulation configuration, render settings and
//! telemetry settings, each owned by the layer that uses it. `validate/` checks the
//! sections in order, collecting every problem (`problems.rs`), with the
//! formation shapes in `shapes.rs` and the initial poses in `initial.rs`;
//! `warnings.rs` holds the non-fatal findings of `check`.

mod file;
mod initial;
mod limits;
mod overrides;
mod problems;
mod schema;
mod shapes;
mod validate;
mod warnings;

use std::path::Path;

pub use limits::{
    folder_name_problem, MAX_FILE_BYTES, MAX_MAGNITUDE, MAX_NAME_BYTES, MAX_ROBOTS, MAX_SIDE,
    MAX_STEPS, MAX_VERTICES,
};
pub use overrides::Override;
pub use schema::{leaf as key_at, line_col, set as set_key, Leaf};
pub use shapes::shape_offsets;
pub use validate::{from_toml_str, from_toml_with, syntax_problem};
pub use warnings::warnings;

use crate::error::{Error, Result};
use crate::frame::FrameSchedule;
use crate::output::telemetry::TelemetrySettings;
use crate::render::camera::Extent;
use crate::render::settings::RenderSettings;
use crate::sim::SimConfig;
use glam::DVec2;

/// A validated scenario: every value in range, initial poses resolved.
#[derive(Clone, Debug)]
pub struct Scenario {
    /// The output folder name (default: the file stem).
    pub name: String,
    /// What the simulation runs.
    pub sim: SimConfig,
    /// From `[render]`: size, rate, camera, layers.
    pub render: RenderSettings,
    /// From `[telemetry]`: format and sampling.
    pub telemetry: TelemetrySettings,
}

impl Scenario {
    /// Number of robots.
    pub fn robot_count(&self) -> usize {
        self.sim.robot_count()
    }

    /// The frames of a run at `render.fps` (telemetry is sampled at the same rate).
    pub fn schedule(&self) -> FrameSchedule {
        FrameSchedule::new(
            self.sim.duration,
            self.sim.dt,
            self.sim.steps,
            self.render.fps,
        )
    }

    /// What the cameras keep in view besides the robots.
    pub fn extent(&self) -> Extent {
        Extent::new(
            self.sim.offsets.iter().copied(),
            self.sim.initial.iter().map(|p| DVec2::new(p.x, p.y)),
            self.sim.sensor.range,
        )
    }
}

/// Reads and validates a scenario file: a regular file (not a FIFO or device, which
/// could block or never end) of at most [`MAX_FILE_BYTES`], in UTF-8.
pub fn load(path: &Path) -> Result<Scenario> {
    load_with(path, &[])
}

/// [`load`] with command-line overrides of the file's keys, validated with them.
pub fn load_with(path: &Path, overrides: &[Override]) -> Result<Scenario> {
    let text =
        read_text(path, MAX_FILE_BYTES, "a scenario").map_err(|source| Error::ReadScenario {
            path: path.to_path_buf(),
            source,
        })?;
    from_toml_with(&text, path, overrides)
}

/// The UTF-8 text of a regular file of at most `max` bytes (`what` names the kind of
/// file in the messages: "a scenario", "a sweep file").
pub(crate) fn read_text(path: &Path, max: u64, what: &str) -> std::io::Result<String> {
    use std::io::{Error as IoError, ErrorKind, Read};
    let bad = |why: String| IoError::new(ErrorKind::InvalidInput, why);
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(bad("not a regular file".into()));
    }
    let limit = if max >= 1 << 20 {
        format!("{} MiB", max >> 20)
    } else {
        format!("{} KiB", max >> 10)
    };
    if meta.len() > max {
        return Err(bad(format!(
            "{} bytes, more than the {limit} {what} may have",
            meta.len()
        )));
    }
    let mut bytes = Vec::new();
    std::fs::File::open(path)?
        .take(max + 1)
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > max {
        return Err(bad(format!("more than the {limit} {what} may have")));
    }
    String::from_utf8(bytes).map_err(|e| {
        bad(format!(
            "not UTF-8 text (invalid byte at offset {})",
            e.utf8_error().valid_up_to()
        ))
    })
}
