//! Scenarios: TOML files parsed into a serde mirror (`file.rs`) and validated into the
//! [`Scenario`] that the rest of the program uses (`validate.rs`).

mod file;
mod validate;

use std::path::{Path, PathBuf};

pub use validate::{from_toml_str, shape_offsets, warnings, MAX_ROBOTS, MAX_SIDE};

use crate::error::{Error, Result};
use crate::sim::{AvoidLaw, Disc, Pose, TravelMode, V2};

/// Robot limits and parameters, SI units.
#[derive(Clone, Debug)]
pub struct RobotParams {
    /// V_M, m/s (default 1.5).
    pub v_max: f64,
    /// V_m, m/s (default 0.2).
    pub v_min: f64,
    /// w_max, rad/s (default 2.0).
    pub w_max: f64,
    /// r_c, m (default 2.0).
    pub comm_range: f64,
    /// Body radius for drawing and collision counting, m (default 0.1).
    pub body_radius: f64,
    /// c, m (default 2 V_M / w_max).
    pub lookahead: f64,
}

/// How initial poses came about (for reports; the poses themselves are resolved).
#[derive(Clone, Debug, PartialEq)]
pub enum InitialMode {
    Explicit,
    Random {
        region: [V2; 2],
        heading_range: [f64; 2],
        require_connected: bool,
        /// Which draw (1-based) gave the poses.
        draws: u32,
    },
}

/// Camera for rendering.
#[derive(Clone, Debug, PartialEq)]
pub enum Camera {
    /// Track the formation centroid at a fixed scale.
    Follow,
    /// Frame the whole run's bounding box.
    Fit,
    /// A fixed world rectangle [[x0, y0], [x1, y1]].
    Fixed([V2; 2]),
}

/// The drawable layers, back to front.
pub const LAYER_NAMES: [&str; 9] = [
    "grid",
    "trails",
    "edges",
    "sensors",
    "obstacles",
    "slots",
    "targets",
    "robots",
    "hud",
];

/// Which layers are drawn; indexed like [`LAYER_NAMES`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layers(pub [bool; 9]);

impl Layers {
    pub const ALL: Layers = Layers([true; 9]);
    pub fn on(&self, name: &str) -> bool {
        LAYER_NAMES
            .iter()
            .position(|&n| n == name)
            .map(|i| self.0[i])
            .unwrap_or(false)
    }
    pub fn without(mut self, name: &str) -> Layers {
        if let Some(i) = LAYER_NAMES.iter().position(|&n| n == name) {
            self.0[i] = false;
        }
        self
    }
}

/// Render settings from the scenario's `[render]` table.
#[derive(Clone, Debug)]
pub struct RenderSettings {
    pub width: u32,
    pub height: u32,
    /// Frames per second of simulated time (default 30); also the telemetry rate.
    pub fps: f64,
    pub camera: Camera,
    /// Seconds of trail drawn behind each robot (default 10).
    pub trail: f64,
    pub layers: Layers,
    /// When sensor sectors are filled (default: while they see an obstacle).
    pub sensor_fill: SensorFill,
}

/// When a sensor's sector is filled; otherwise only its arc at range r_s is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum SensorFill {
    /// While the sensor sees an obstacle ("sensing"): the sectors light up.
    #[default]
    Sensing,
    /// Always, brighter while sensing ("always"): shows coverage, at a cost in
    /// rendering time (each filled sector is a large translucent area).
    Always,
}

/// A validated scenario: every value in range, initial poses resolved.
#[derive(Clone, Debug)]
pub struct Scenario {
    pub name: String,
    /// The file it came from (for messages).
    pub path: PathBuf,
    /// Simulated time, s (default 50).
    pub duration: f64,
    /// Integration step, s (default 0.01).
    pub dt: f64,
    /// T_c, s (default 0.1): a whole number of steps.
    pub comm_period: f64,
    pub seed: u64,
    /// duration / dt.
    pub steps: u64,
    /// comm_period / dt.
    pub talk_every: u64,
    pub robots: RobotParams,
    /// C_i = (X_i, Y_i), m, one per robot.
    pub offsets: Vec<V2>,
    pub travel: TravelMode,
    pub initial: Vec<Pose>,
    pub initial_mode: InitialMode,
    /// r_s, m (default 1.5).
    pub sensor_range: f64,
    /// Field of view, rad (default π, i.e. 180°).
    pub sensor_fov: f64,
    pub law: AvoidLaw,
    /// d_o, m (default 0.5).
    pub clearance: f64,
    /// γ (default 1).
    pub gain: f64,
    /// δ, m (default 0.5).
    pub saturation: f64,
    pub obstacles: Vec<Disc>,
    pub render: RenderSettings,
}

impl Scenario {
    pub fn robot_count(&self) -> usize {
        self.offsets.len()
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
