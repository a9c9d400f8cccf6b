//! The plain-data snapshot the simulation hands to the renderer, telemetry and plots
//! (the only thing they share), and the frame schedule: which step each frame shows.

use crate::obstacle::Shape;

/// Robot behaviour mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Building the formation (the formation control law).
    Form,
    /// Avoiding an obstacle (the avoidance law).
    Avoid,
}

impl Mode {
    /// The mode's name as telemetry writes it: `FORM` or `AVOID`.
    pub fn as_str(self) -> &'static str {
        match self {
            Mode::Form => "FORM",
            Mode::Avoid => "AVOID",
        }
    }
}

/// The avoidance geometry of a robot in AVOID, as the review draws it (Figs. 5–6,
/// eqs. 10–12): the fictitious avoidance target T at range r_s and signed angle Δφ
/// from the heading, towards the side s of the manoeuvre. The robot turns towards T
/// (ψ = sign Δφ, +1 at 0). docs/algorithm.md ("The avoidance target T") defines Δφ for
/// each law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AvoidAim {
    /// φ, rad: the smallest bearing, towards side s, of a point where the sensing circle
    /// meets the obstacle in view (`angle` law; None for `sliding`).
    pub phi: Option<f64>,
    /// φ_o = asin(d_o / r_s), rad (`angle` law; None for `sliding`).
    pub phi_o: Option<f64>,
    /// Δφ, rad, positive towards side s.
    pub delta_phi: f64,
    /// T, world coordinates, m.
    pub target: [f64; 2],
}

/// One robot at one sample: pose, controls from t to t + dt, consensus variables and
/// what the law aims at.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotFrame {
    /// Position x, m (world frame).
    pub x: f64,
    /// Position y, m (world frame).
    pub y: f64,
    /// Heading θ, rad, wrapped to (−π, π].
    pub theta: f64,
    /// Forward speed v applied from t to t + dt, m/s.
    pub v: f64,
    /// Turn rate w applied from t to t + dt, rad/s.
    pub w: f64,
    /// FORM or AVOID.
    pub mode: Mode,
    /// θ̃_i, the consensus heading, rad.
    pub theta_c: f64,
    /// ṽ_i, the consensus speed, m/s.
    pub v_c: f64,
    /// X̃_i, the reference point's x, m.
    pub ref_x: f64,
    /// Ỹ_i, the reference point's y, m.
    pub ref_y: f64,
    /// The current slot: reference point + C_i (in the frame of travel), travelling.
    pub slot: [f64; 2],
    /// The fictitious target g_i.
    pub target: [f64; 2],
    /// Whether the range sensor sees an obstacle.
    pub sensing: bool,
    /// Measured clearance: least distance to an obstacle boundary, m (infinite when no
    /// obstacle is near).
    pub clearance: f64,
    /// In AVOID, the fictitious avoidance target T and its angles; None in FORM, and
    /// for the `angle` law while no crossing point is in view (then ψ = +1).
    pub aim: Option<AvoidAim>,
    /// Whether its body touches (or is inside) an obstacle, and another robot's body.
    pub contact: Contact,
    /// Whether it crashed (contact model `stop`): halted for good.
    pub crashed: bool,
    /// Whether the separation law set its controls at this sample.
    pub separating: bool,
    /// Whether it failed (`[faults]`): it neither moves nor talks.
    pub failed: bool,
}

/// What a robot's body touches at a sample: within 10⁻⁹ m of contact, or overlapping.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Contact {
    /// An obstacle.
    pub obstacle: bool,
    /// Another robot.
    pub robot: bool,
}

impl Contact {
    /// Telemetry's `contact` column: 0 none, 1 an obstacle, 2 a robot, 3 both.
    pub fn code(self) -> u8 {
        u8::from(self.obstacle) | (u8::from(self.robot) << 1)
    }
}

/// Everything needed to draw the world at one instant.
#[derive(Clone, Debug)]
pub struct Frame {
    /// Simulation time, s.
    pub t: f64,
    /// Simulation step index (t = step · dt).
    pub step: u64,
    /// Every robot, in index order (robot 1 first).
    pub robots: Vec<RobotFrame>,
    /// Current communication edges (i < j, 0-based), from the last talk. Empty in the
    /// frames of a stream none of whose observers reads them
    /// ([`crate::stream::Observer::wants_edges`]; [`crate::sim::Sim::frame_with_edges`]).
    pub edges: Vec<(u32, u32)>,
    /// The points where each sensing robot's sensing circle meets a sensed obstacle's
    /// boundary within its field of view (the review's eqs. 13–17): (robot, point, m).
    pub crossings: Vec<(u32, [f64; 2])>,
    /// The obstacles (shared: they do not move).
    pub obstacles: std::sync::Arc<[Shape]>,
    /// The formation error (docs/algorithm.md), m.
    pub formation_error: f64,
    /// The heading of the frame of travel the formation is judged in (mean θ̃, rad; see
    /// `sim::formation::TravelFrame`).
    pub travel_heading: f64,
    /// Sensor range r_s, m.
    pub sensor_range: f64,
    /// Half the sensor's field of view, rad.
    pub sensor_half_fov: f64,
    /// d_o, the stand-off distance AVOID keeps, m.
    pub standoff: f64,
    /// Robot body radius, m (contacts are counted against it; robots are drawn this size).
    pub body_radius: f64,
}

/// Which step each frame shows: frame k shows the state at the step nearest to
/// t = k / fps, for k = 0 … floor(duration · fps) (fps need not divide the step).
/// Computed on demand, never stored whole: a long run at a high rate has many frames.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameSchedule {
    dt: f64,
    steps: u64,
    fps: f64,
    count: usize,
}

impl FrameSchedule {
    /// The schedule for a run of `duration` (s) in `steps` steps of `dt` (s), at `fps`
    /// frames per second (no frames when duration · fps is not finite or negative).
    pub fn new(duration: f64, dt: f64, steps: u64, fps: f64) -> FrameSchedule {
        let last = libm::floor(duration * fps + 1e-9);
        let count = if last.is_finite() && last >= 0.0 {
            (last as u64).saturating_add(1).min(usize::MAX as u64) as usize
        } else {
            0
        };
        FrameSchedule {
            dt,
            steps,
            fps,
            count,
        }
    }

    /// Number of frames.
    pub fn len(&self) -> usize {
        self.count
    }

    /// Whether there are no frames.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Frames per second of simulated time.
    pub fn fps(&self) -> f64 {
        self.fps
    }

    /// The step frame k shows (non-decreasing in k, at most the last step).
    pub(crate) fn step_of(&self, k: usize) -> u64 {
        (libm::round(k as f64 / self.fps / self.dt) as u64).min(self.steps)
    }

    /// The steps of every frame, in order.
    pub fn steps(&self) -> impl Iterator<Item = u64> + '_ {
        (0..self.count).map(|k| self.step_of(k))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_schedule_covers_the_run() {
        let sched = FrameSchedule::new(50.0, 0.01, 5000, 30.0);
        let s: Vec<u64> = sched.steps().collect();
        assert_eq!(s.len(), 1501);
        assert_eq!(sched.len(), 1501);
        assert_eq!(s[0], 0);
        assert_eq!(s[1], 3); // 1/30 s = 3.33 steps → 3
        assert_eq!(s[2], 7); // 6.67 → 7
        assert_eq!(*s.last().unwrap(), 5000);
        // fps need not divide the step: 7 fps over 1 s gives 8 frames.
        assert_eq!(FrameSchedule::new(1.0, 0.01, 100, 7.0).len(), 8);
    }
}
