//! The serde mirror of a scenario file: exactly what TOML may say, nothing validated.
//! Unknown keys are errors (with line and column, from the toml crate). Every field is
//! optional here; defaults are applied where each key is validated (`validate/`,
//! `shapes.rs` for `[formation]`, `initial.rs` for `[initial]`).

use serde::Deserialize;

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ScenarioFile {
    pub name: Option<String>,
    #[serde(default)]
    pub sim: SimSection,
    #[serde(default)]
    pub robots: RobotsSection,
    pub formation: Option<FormationSection>,
    #[serde(default)]
    pub initial: InitialSection,
    #[serde(default)]
    pub sensor: SensorSection,
    #[serde(default)]
    pub avoidance: AvoidanceSection,
    #[serde(default)]
    pub physics: PhysicsSection,
    pub separation: Option<SeparationSection>,
    #[serde(default)]
    pub faults: FaultsSection,
    #[serde(default)]
    pub obstacles: Vec<ObstacleSection>,
    #[serde(default)]
    pub render: RenderSection,
    #[serde(default)]
    pub telemetry: TelemetrySection,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TelemetrySection {
    pub every: Option<i64>,
    pub format: Option<String>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SimSection {
    pub duration: Option<f64>,
    pub dt: Option<f64>,
    pub comm_period: Option<f64>,
    pub seed: Option<i64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RobotsSection {
    pub v_max: Option<f64>,
    pub v_min: Option<f64>,
    pub w_max: Option<f64>,
    pub comm_range: Option<f64>,
    pub body_radius: Option<f64>,
    pub lookahead: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct FormationSection {
    pub offsets: Option<Vec<Vec<f64>>>,
    pub shape: Option<String>,
    pub count: Option<i64>,
    pub spacing: Option<f64>,
    pub columns: Option<i64>,
    pub heading: Option<String>,
    pub method: Option<String>,
    pub leader: Option<i64>,
    pub leader_speed: Option<f64>,
    pub gain: Option<f64>,
    pub point_distance: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct InitialSection {
    pub mode: Option<String>,
    pub poses: Option<Vec<Vec<f64>>>,
    pub region: Option<Vec<Vec<f64>>>,
    pub center: Option<Vec<f64>>,
    pub jitter: Option<f64>,
    pub heading_range: Option<Vec<f64>>,
    pub speed_range: Option<Vec<f64>>,
    pub require_connected: Option<bool>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SensorSection {
    pub range: Option<f64>,
    pub fov: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct AvoidanceSection {
    pub law: Option<String>,
    pub clearance: Option<f64>,
    pub gain: Option<f64>,
    pub saturation: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PhysicsSection {
    pub obstacles: Option<String>,
    pub robots: Option<String>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct FaultsSection {
    pub fail_robot: Option<i64>,
    pub fail_at: Option<f64>,
    pub message_loss: Option<f64>,
    pub motion_noise: Option<f64>,
    pub heading_noise: Option<f64>,
    pub position_noise: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SeparationSection {
    pub enabled: Option<bool>,
    pub range: Option<f64>,
    pub fov: Option<f64>,
    pub close: Option<f64>,
    pub margin: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ObstacleSection {
    pub center: Option<Vec<f64>>,
    pub radius: Option<f64>,
    pub polygon: Option<Vec<Vec<f64>>>,
    pub wall: Option<Vec<Vec<f64>>>,
    pub thickness: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RenderSection {
    pub width: Option<i64>,
    pub height: Option<i64>,
    pub fps: Option<f64>,
    pub camera: Option<String>,
    pub view: Option<Vec<Vec<f64>>>,
    pub trail: Option<f64>,
    pub layers: Option<Vec<String>>,
    pub sensor_fill: Option<String>,
}
