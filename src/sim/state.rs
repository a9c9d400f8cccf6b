//! The per-robot state the core keeps between steps: kinematics as structure of
//! arrays, controls, behaviour and statistics as one record per robot, and what one
//! chunk of a step reports back.

use super::avoidance::Behaviour;
use super::robot::{KinSlices, Pose};
use super::CHUNK;
use glam::DVec2;

/// Per-robot behaviour and sensing, one small record per robot (read and written
/// together, and only by the robots near obstacles or bodies; the controls and sums
/// every robot writes each step are in [`Ctl`]).
#[derive(Clone, Copy, Debug)]
pub(super) struct Robot {
    pub behaviour: Behaviour,
    /// The step at which the current AVOID episode began (meaningless in FORM). A step
    /// number, not a time, so it fits the record's padding (runs are far shorter than
    /// 2^32 steps; longer ones saturate).
    pub avoid_since: u32,
    pub sensing: bool,
    /// Whether the body touched an obstacle at the last sample (to count collisions).
    pub touching: bool,
    /// [`CRASHED`], [`NEW_CRASH`], [`SEPARATING`], [`FAILED`].
    pub flags: u8,
    /// Measured distance to the nearest obstacle boundary, m (infinite if none near).
    pub clearance: f64,
}

impl Default for Robot {
    /// In FORM, nothing sensed.
    fn default() -> Self {
        Robot {
            behaviour: Behaviour::Form,
            avoid_since: 0,
            sensing: false,
            touching: false,
            flags: 0,
            clearance: f64::INFINITY,
        }
    }
}

impl Robot {
    /// Whether nothing about it needs the full decision: in FORM, not sensing, not
    /// touching, clearance infinite, neither crashed nor failed nor separating. A chunk
    /// of such robots with no obstacle within reach takes the branch-free law
    /// (`chunk::form_chunk`), which leaves exactly this record as it is.
    #[inline(always)]
    pub fn quiet(&self) -> bool {
        self.behaviour == Behaviour::Form
            && !self.sensing
            && !self.touching
            && self.flags == 0
            && self.clearance == f64::INFINITY
    }
}

/// Each robot's controls (v, w), its law's slot and fictitious target, and its running
/// sums, as structure of arrays within blocks of [`CHUNK`] robots: block c holds robots
/// `c·CHUNK..(c + 1)·CHUNK`, one array per quantity, so the chunk that decides them
/// writes each quantity as one contiguous run (and the compiler can vectorise it), and
/// the chunks can be handed to threads whole.
#[derive(Clone)]
pub(super) struct CtlBlock {
    pub v: [f64; CHUNK],
    pub w: [f64; CHUNK],
    pub slot_x: [f64; CHUNK],
    pub slot_y: [f64; CHUNK],
    pub target_x: [f64; CHUNK],
    pub target_y: [f64; CHUNK],
    /// Sums over the last-5-s window of |θ_i| and v_i.
    pub sum_abs_theta: [f64; CHUNK],
    pub sum_v: [f64; CHUNK],
    /// Sums over every applied sample (all but the last) of v_i and |w_i|: times dt,
    /// the path length (m) and the control effort ∫|w| dt (rad).
    pub sum_v_applied: [f64; CHUNK],
    pub sum_abs_w: [f64; CHUNK],
}

/// The blocks of [`CtlBlock`] of a run: at rest, no statistics yet.
#[derive(Clone)]
pub(super) struct Ctl {
    pub blocks: Vec<CtlBlock>,
}

impl Ctl {
    pub fn new(n: usize) -> Ctl {
        const ZERO: [f64; CHUNK] = [0.0; CHUNK];
        let block = CtlBlock {
            v: ZERO,
            w: ZERO,
            slot_x: ZERO,
            slot_y: ZERO,
            target_x: ZERO,
            target_y: ZERO,
            sum_abs_theta: ZERO,
            sum_v: ZERO,
            sum_v_applied: ZERO,
            sum_abs_w: ZERO,
        };
        let mut blocks = Vec::new();
        blocks.resize(n.div_ceil(CHUNK), block);
        Ctl { blocks }
    }
    #[inline(always)]
    fn at(&self, i: usize) -> (&CtlBlock, usize) {
        (&self.blocks[i / CHUNK], i % CHUNK)
    }
    /// Robot i's forward speed, m/s.
    #[inline(always)]
    pub fn v(&self, i: usize) -> f64 {
        let (b, k) = self.at(i);
        b.v[k]
    }
    /// Robot i's turn rate, rad/s.
    #[inline(always)]
    pub fn w(&self, i: usize) -> f64 {
        let (b, k) = self.at(i);
        b.w[k]
    }
    /// Robot i's slot and fictitious target at the last decision.
    pub fn slot(&self, i: usize) -> DVec2 {
        let (b, k) = self.at(i);
        DVec2::new(b.slot_x[k], b.slot_y[k])
    }
    pub fn target(&self, i: usize) -> DVec2 {
        let (b, k) = self.at(i);
        DVec2::new(b.target_x[k], b.target_y[k])
    }
    /// One of the per-robot sums of robot i.
    pub fn sum(&self, i: usize, which: fn(&CtlBlock) -> &[f64; CHUNK]) -> f64 {
        let (b, k) = self.at(i);
        which(b)[k]
    }
}

/// [`Robot::flags`]: the robot crashed (contact model `stop`) and never moves again.
pub(super) const CRASHED: u8 = 1;
/// [`Robot::flags`]: it crashed into an obstacle in this step's move, not recorded yet.
pub(super) const NEW_CRASH: u8 = 2;
/// [`Robot::flags`]: the separation law sets its controls at this sample.
pub(super) const SEPARATING: u8 = 4;
/// [`Robot::flags`]: the robot failed (`[faults]`): it neither moves nor talks.
pub(super) const FAILED: u8 = 8;

impl Robot {
    /// Whether it crashed.
    pub fn crashed(&self) -> bool {
        self.flags & CRASHED != 0
    }
    /// Whether it stands still for good: crashed or failed.
    pub fn halted(&self) -> bool {
        self.flags & (CRASHED | FAILED) != 0
    }
}

/// Positions and headings, structure of arrays.
#[derive(Clone, Debug, Default)]
pub(super) struct Kin {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub th: Vec<f64>,
    /// cos θ and sin θ, advanced by rotation and renormalised every step.
    pub cos: Vec<f64>,
    pub sin: Vec<f64>,
}

impl Kin {
    pub fn new(initial: &[Pose]) -> Kin {
        let th: Vec<f64> = initial.iter().map(|p| p.theta).collect();
        Kin {
            x: initial.iter().map(|p| p.x).collect(),
            y: initial.iter().map(|p| p.y).collect(),
            cos: th.iter().map(|&t| libm::cos(t)).collect(),
            sin: th.iter().map(|&t| libm::sin(t)).collect(),
            th,
        }
    }

    /// Robot i's position.
    #[inline(always)]
    pub fn position(&self, i: usize) -> DVec2 {
        DVec2::new(self.x[i], self.y[i])
    }

    /// Robot i's unit heading (cos θ, sin θ).
    #[inline(always)]
    pub fn heading(&self, i: usize) -> DVec2 {
        DVec2::new(self.cos[i], self.sin[i])
    }

    /// The arrays as one chunk per `size` robots, in order.
    pub(crate) fn chunks_mut(&mut self, size: usize) -> impl Iterator<Item = KinSlices<'_>> {
        self.x
            .chunks_mut(size)
            .zip(self.y.chunks_mut(size))
            .zip(self.th.chunks_mut(size))
            .zip(self.cos.chunks_mut(size))
            .zip(self.sin.chunks_mut(size))
            .map(|((((x, y), theta), cos), sin)| KinSlices {
                x,
                y,
                theta,
                cos,
                sin,
            })
    }
}

impl Kin {
    /// As [`Kin::chunks_mut`], for rayon: `(chunk index, chunk)`.
    pub(crate) fn par_chunks_mut(
        &mut self,
        size: usize,
    ) -> impl rayon::iter::IndexedParallelIterator<Item = (usize, KinSlices<'_>)> {
        use rayon::prelude::*;
        self.x
            .par_chunks_mut(size)
            .zip(self.y.par_chunks_mut(size))
            .zip(self.th.par_chunks_mut(size))
            .zip(self.cos.par_chunks_mut(size))
            .zip(self.sin.par_chunks_mut(size))
            .enumerate()
            .map(|(i, ((((x, y), theta), cos), sin))| {
                (
                    i,
                    KinSlices {
                        x,
                        y,
                        theta,
                        cos,
                        sin,
                    },
                )
            })
    }
}

/// What one chunk of a step reports back; chunks are combined in order.
#[derive(Clone, Copy, Debug)]
pub(super) struct StepTotals {
    /// FORM → AVOID switches.
    pub episodes: usize,
    /// The longest AVOID episode that ended in this step (s) and its robot.
    pub longest_avoid: Option<(f64, usize)>,
    /// Robots whose body came to touch an obstacle.
    pub collisions: usize,
    /// Robots whose body touches an obstacle at this sample.
    pub touching: usize,
    /// Robots that crashed into an obstacle in this step's move.
    pub new_crashes: usize,
    pub min_clearance: f64,
    /// Σ z_i and Σ R C_i over the chunk (for the formation error's means).
    pub sum_position: DVec2,
    pub sum_offset: DVec2,
    /// The first robot of the chunk whose state stopped being finite, and which
    /// quantity.
    pub nonfinite: Option<(usize, Quantity)>,
}

impl Default for StepTotals {
    fn default() -> Self {
        StepTotals {
            episodes: 0,
            longest_avoid: None,
            collisions: 0,
            touching: 0,
            new_crashes: 0,
            min_clearance: f64::INFINITY,
            sum_position: DVec2::ZERO,
            sum_offset: DVec2::ZERO,
            nonfinite: None,
        }
    }
}

/// A robot's state quantity, named as telemetry names its column.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// Position x, m.
    X,
    /// Position y, m.
    Y,
    /// Heading θ, rad.
    Theta,
    /// Forward speed v, m/s.
    V,
    /// Turn rate w, rad/s.
    W,
    /// Consensus heading θ̃, rad.
    ThetaC,
    /// Consensus speed ṽ, m/s.
    VC,
    /// Reference point X̃, m.
    RefX,
    /// Reference point Ỹ, m.
    RefY,
}

impl Quantity {
    /// The telemetry column name.
    pub fn name(self) -> &'static str {
        match self {
            Quantity::X => "x",
            Quantity::Y => "y",
            Quantity::Theta => "theta",
            Quantity::V => "v",
            Quantity::W => "w",
            Quantity::ThetaC => "theta_c",
            Quantity::VC => "v_c",
            Quantity::RefX => "ref_x",
            Quantity::RefY => "ref_y",
        }
    }
}

/// A run stopped because a robot's state stopped being a finite number (an overflow, or
/// a NaN from values the scenario let through): which robot, where, what.
#[derive(Clone, Debug, PartialEq)]
pub struct NonFinite {
    /// 0-based robot index.
    pub robot: usize,
    /// The step at which it was found.
    pub step: u64,
    /// That step's time, s.
    pub t: f64,
    /// The quantity that stopped being finite.
    pub quantity: Quantity,
    /// The value it took (infinite or NaN).
    pub value: f64,
}

impl std::fmt::Display for NonFinite {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "the simulation stopped at step {} (t = {} s): robot {}'s {} became {} (the scenario's numbers overflow; use smaller values)",
            self.step,
            self.t,
            self.robot + 1,
            self.quantity.name(),
            self.value
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_per_robot_state_stays_small() {
        // 10^6 robots must simulate in under 500 MiB (README, "Performance"); each byte
        // here is a megabyte there. The record is 24 bytes (the behaviour, the AVOID
        // bookkeeping, the flags and the clearance), the controls' block 80 bytes a robot.
        assert!(
            size_of::<Robot>() <= 24,
            "Robot is {} bytes",
            size_of::<Robot>()
        );
        assert!(size_of::<CtlBlock>() <= 80 * CHUNK);
    }
}
