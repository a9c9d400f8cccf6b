//! Scenarios: TOML files parsed into a serde mirror (`file.rs`) and validated into the
//! [`Scenario`] the commands use: a simulation configuration, render settings and
//! telemetry settings, each owned by the layer that uses it. `validate.rs` checks the
//! sections in order, collecting every problem (`problems.rs`), with the
//! formation shapes in `shapes.rs` and the initial poses in `initial.rs`;
//! `warnings.rs` holds the non-fatal findings of `check`.

mod file;
mod initial;
mod problems;
mod shapes;
mod validate;
mod warnings;

use std::path::Path;

pub use shapes::shape_offsets;
pub use validate::{from_toml_str, MAX_ROBOTS, MAX_SIDE};
pub use warnings::warnings;

use crate::error::{Error, Result};
use crate::frame::FrameSchedule;
use crate::geometry::V2;
use crate::output::telemetry::TelemetrySettings;
use crate::render::camera::Extent;
use crate::render::settings::RenderSettings;
use crate::sim::SimConfig;

/// A validated scenario: every value in range, initial poses resolved.
#[derive(Clone, Debug)]
pub struct Scenario {
    /// The output folder name (default: the file stem).
    pub name: String,
    pub sim: SimConfig,
    pub render: RenderSettings,
    pub telemetry: TelemetrySettings,
}

impl Scenario {
    pub fn robot_count(&self) -> usize {
        self.sim.robot_count()
    }

    /// The frames of a run at `render.fps` (telemetry is sampled at the same rate).
    pub fn schedule(&self) -> FrameSchedule {
        FrameSchedule::new(self.sim.duration, self.sim.dt, self.sim.steps, self.render.fps)
    }

    /// What the cameras keep in view besides the robots.
    pub fn extent(&self) -> Extent {
        Extent::new(
            self.sim.offsets.iter().copied(),
            self.sim.initial.iter().map(|p| V2::new(p.x, p.y)),
            self.sim.sensor.range,
        )
    }
}

/// Reads and validates a scenario file.
pub fn load(path: &Path) -> Result<Scenario> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::ReadScenario {
        path: path.to_path_buf(),
        source,
    })?;
    from_toml_str(&text, path)
}
