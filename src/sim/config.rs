//! What a simulation needs to run, in SI units, already validated: the simulation owns
//! its configuration; the scenario layer above it fills it from a file.

use crate::geometry::V2;

pub use super::avoidance::AvoidLaw;
pub use super::formation::TravelMode;
pub use super::robot::Pose;
pub use super::sensor::{Disc, SensorSpec, Shape};

/// Robot limits and parameters (docs/algorithm.md, "Robots" and "Formation control law").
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
    /// Body radius for collision counting (and drawing), m (default 0.1).
    pub body_radius: f64,
    /// c, the lookahead of the fictitious target, m (default 2 V_M / w_max).
    pub lookahead: f64,
}

/// The avoidance behaviour (docs/algorithm.md, "Obstacle avoidance").
#[derive(Clone, Copy, Debug)]
pub struct AvoidConfig {
    pub law: AvoidLaw,
    /// d_o, the stand-off distance AVOID keeps from a boundary, m (default 0.5). Not to
    /// be confused with a *clearance*, which in this code is always a measured distance
    /// from a robot to an obstacle boundary.
    pub standoff: f64,
    /// γ of the sliding law, 1/s (default 1).
    pub gain: f64,
    /// δ of the sliding law, m (default 0.5).
    pub saturation: f64,
}

/// A whole run's configuration.
#[derive(Clone, Debug)]
pub struct SimConfig {
    /// The run's name (reported in the summary).
    pub name: String,
    /// Simulated time, s: `steps · dt` up to rounding.
    pub duration: f64,
    /// Integration step, s (default 0.01).
    pub dt: f64,
    /// duration / dt.
    pub steps: u64,
    /// T_c / dt: robots talk every this many steps (T_c default 0.1 s).
    pub talk_every: u64,
    pub robots: RobotParams,
    /// C_i = (X_i, Y_i), m, one per robot, in the frame of travel.
    pub offsets: Vec<V2>,
    pub travel: TravelMode,
    /// Initial poses, one per robot (already drawn for random starts).
    pub initial: Vec<Pose>,
    /// r_s and half the field of view.
    pub sensor: SensorSpec,
    pub avoidance: AvoidConfig,
    pub obstacles: Vec<Shape>,
    /// Formation error under which the formation counts as converged, m
    /// ([`super::CONVERGED_ERROR`] for scenarios; a sweep's `criteria.formation_error`).
    pub converged_error: f64,
}

impl SimConfig {
    pub fn robot_count(&self) -> usize {
        self.offsets.len()
    }
}
