//! What a simulation needs to run, in SI units, already validated: the simulation owns
//! its configuration; the scenario layer above it fills it from a file.

use glam::DVec2;

pub use super::avoidance::AvoidLaw;
pub use super::contact::{ContactModel, Physics};
pub use super::faults::FaultSpec;
pub use super::formation::TravelMode;
pub use super::methods::{Method, PointControl};
pub use super::robot::Pose;
pub use super::sensor::SensorSpec;
pub use super::separation::SeparationSpec;
use crate::obstacle::Shape;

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
    /// Body radius R, m (default 0.1): the disc that contacts use (`[physics]`) and
    /// that is drawn.
    pub body_radius: f64,
    /// c, the lookahead of the fictitious target, m (default 2 V_M / w_max).
    pub lookahead: f64,
}

/// The avoidance behaviour (docs/algorithm.md, "Obstacle avoidance").
#[derive(Clone, Copy, Debug)]
pub struct AvoidConfig {
    /// Which law drives a robot in AVOID (default sliding).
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
    /// Robot limits and parameters.
    pub robots: RobotParams,
    /// C_i = (X_i, Y_i), m, one per robot, in the frame of travel.
    pub offsets: Vec<DVec2>,
    /// Which way the formation travels (`formation.heading`, default along +x).
    pub travel: TravelMode,
    /// Initial poses, one per robot (already drawn for random starts).
    pub initial: Vec<Pose>,
    /// r_s and half the field of view.
    pub sensor: SensorSpec,
    /// The avoidance behaviour.
    pub avoidance: AvoidConfig,
    /// The obstacles (they do not move); empty when there are none.
    pub obstacles: Vec<Shape>,
    /// What bodies do on contact with obstacles and with each other (`[physics]`).
    pub physics: Physics,
    /// The inter-robot separation law, when the scenario turns it on.
    pub separation: Option<SeparationSpec>,
    /// The formation law (`formation.method`, default Savkin's).
    pub method: Method,
    /// Gain and off-axle distance of the leader–follower and displacement laws.
    pub point: PointControl,
    /// A robot that fails, and lost messages (`[faults]`).
    pub faults: FaultSpec,
    /// Formation error under which the formation counts as converged, m
    /// (`super::CONVERGED_ERROR` for scenarios; a sweep's `criteria.formation_error`).
    pub converged_error: f64,
}

impl SimConfig {
    /// Number of robots (one per offset).
    pub fn robot_count(&self) -> usize {
        self.offsets.len()
    }
}

/// Bytes a robot costs a run at least, whatever its neighbours: its state, the
/// consensus copies, the neighbour grid and the per-frame snapshot (measured: 10^6
/// robots scattered peak at 487 MiB, about 510 bytes a robot).
const BYTES_PER_ROBOT: u64 = 512;
/// Bytes each neighbour within r_c adds to a robot (candidate lists and edges;
/// measured: swarm_100k, about 200 neighbours a robot, peaks at 489 MB).
const BYTES_PER_NEIGHBOUR: u64 = 22;
/// What a run holds besides its robots (code, thread stacks, buffers).
const BASE_BYTES: u64 = 64 << 20;

impl SimConfig {
    /// About how many bytes a run of this configuration holds at its peak, from the robot
    /// count and the mean number of neighbours within r_c at the start (the density of
    /// the initial poses' bounding box). An estimate to refuse a run that cannot fit
    /// before anything big is allocated, not a bound.
    pub(crate) fn memory_estimate(&self) -> u64 {
        let n = self.robot_count() as u64;
        let (mut lo, mut hi) = (DVec2::splat(f64::MAX), DVec2::splat(f64::MIN));
        for p in &self.initial {
            lo = lo.min(DVec2::new(p.x, p.y));
            hi = hi.max(DVec2::new(p.x, p.y));
        }
        let r = self.robots.comm_range;
        let disc = std::f64::consts::PI * r * r;
        let area = ((hi.x - lo.x).max(0.0) * (hi.y - lo.y).max(0.0)).max(disc);
        let neighbours = (n as f64 * disc / area).min(n.saturating_sub(1) as f64);
        let per_robot = BYTES_PER_ROBOT as f64 + BYTES_PER_NEIGHBOUR as f64 * neighbours;
        BASE_BYTES.saturating_add((n as f64 * per_robot) as u64)
    }
}
