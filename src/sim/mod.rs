//! The deterministic simulation core (docs/algorithm.md): owns the robots' state, steps
//! it, and hands out [`Frame`] snapshots and a [`Summary`]. No GPU, no image code, no
//! file format here: it runs from a [`SimConfig`].
//!
//! Speed without losing determinism: positions are structure-of-arrays; each step's
//! per-robot work runs over fixed chunks of `CHUNK` robots, in parallel with rayon when
//! there is more than one chunk, and the only cross-robot sums (means for the formation
//! error) are combined chunk by chunk in order, so results are bit-identical for any
//! number of threads. A call that steps (`step`, `run_to`, `run_to_end`) enters the
//! pool once and runs its steps on a worker, so the passes inside fork and join among
//! workers instead of each being handed over from outside. Headings advance by a fixed
//! rotation of (cos θ, sin θ) — the bang-bang laws only ever turn at 0 or ±w_max — so a
//! step calls no trigonometric function.
//!
//! Files: `config.rs` (what a run needs), `state.rs` (the per-robot state), `step.rs`
//! (one step: decide, the contact passes, integrate), `chunk.rs` (one chunk's
//! decision), `robot.rs` (the integrators), `formation.rs` (the law), `consensus.rs`,
//! `avoidance.rs` (the FORM/AVOID state machine and laws), `sensor.rs`, `contact.rs`
//! (contact models and corrections), `separation.rs` (the separation law),
//! `methods.rs` and `method_step.rs` (leader–follower and displacement), `faults.rs`
//! (failures, message loss and noise), `graph.rs` (neighbours, components),
//! `obstacle_index.rs`, `summary.rs` (statistics and `summary.json`).

pub mod avoidance;
mod chunk;
pub mod config;
pub mod consensus;
pub mod contact;
pub mod faults;
pub mod formation;
pub mod graph;
mod method_step;
pub mod methods;
pub(crate) mod obstacle_index;
pub mod robot;
pub mod sensor;
pub mod separation;
mod state;
mod step;
mod summary;

pub use config::{
    AvoidConfig, AvoidLaw, ContactModel, FaultSpec, Method, Physics, PointControl, Pose,
    RobotParams, SensorSpec, SeparationSpec, SimConfig, TravelMode,
};
pub use contact::{Crash, Hit};
pub use summary::{
    ConsensusSummary, ContactSummary, CrashSummary, FaultSummary, FinalSummary, GraphSummary,
    ObstacleSummary, PairSummary, Spread, Summary,
};

use crate::frame::{Frame, RobotFrame};
use crate::obstacle::Shape;
use avoidance::AvoidParams;
use consensus::Consensus;
use formation::LawParams;
use glam::DVec2;
use graph::{ComponentCounter, NeighbourSearch, Neighbours};
use obstacle_index::ObstacleIndex;
use robot::Turn;
use state::{Ctl, Kin, Robot, StepTotals};
pub use state::{NonFinite, Quantity};

/// Formation error under which the formation counts as converged, m.
pub(crate) const CONVERGED_ERROR: f64 = 0.05;

/// Robots per chunk of parallel work. Fixed, so sums do not depend on thread count.
pub(crate) const CHUNK: usize = 1024;

/// Above this many robots, pair distances are checked at talk times over the
/// communication neighbours (within r_c) instead of over all pairs at every step.
pub(crate) const PAIRS_EVERY_STEP_MAX: usize = 64;

/// The parameters one step reads, fixed for the run.
struct Params {
    dt: f64,
    law: LawParams,
    avoid: AvoidParams,
    travel: TravelMode,
    body_radius: f64,
    obstacles: std::sync::Arc<[Shape]>,
    index: ObstacleIndex,
    turn: Turn,
    physics: Physics,
    separation: Option<SeparationSpec>,
    method: Method,
    point: PointControl,
    faults: FaultSpec,
    comm_range: f64,
}

/// The state of the leader–follower and displacement laws and of the faults.
#[derive(Default)]
struct MethodState {
    /// Each robot's controls and target from its method at this sample (empty for
    /// Savkin's law): (v, w, target).
    out: Vec<(f64, f64, DVec2)>,
    /// What each follower last sensed of its leader, and when (s).
    memory: Vec<Option<(methods::LeaderState, f64)>>,
    /// The neighbours each robot heard at the last talk (failed robots and lost
    /// messages taken out); used only when a fault is set.
    heard: Neighbours,
    /// Talks so far (the losses are drawn per talk).
    talks: u64,
    /// Messages lost so far.
    lost: u64,
}

/// Scratch of the body contacts and the separation law, reused from step to step.
#[derive(Default)]
struct BodyScratch {
    /// Pairs within 2R, found again at each pass of the correction.
    search: NeighbourSearch,
    pairs: Neighbours,
    /// Each robot's push in the current pass.
    pushes: Vec<DVec2>,
    /// The robots pushed in the current pass, with their first partner.
    hits: Vec<(usize, u32)>,
    /// Robots whose push in this step met an obstacle: their partners take the whole
    /// of a later pass's push.
    pinned: Vec<bool>,
    /// Every robot's position before this step's move, and whether it was put back
    /// there (a pair the passes could not part).
    before: Vec<DVec2>,
    put_back: Vec<bool>,
    /// The robots a round of the put-back sends back.
    back: Vec<usize>,
    /// Robots within the separation range.
    sep_search: NeighbourSearch,
    sep_pairs: Neighbours,
    /// Each robot's separation reaction at this sample.
    reactions: Vec<separation::Reaction>,
}

/// The whole simulation state. After [`Sim::new`] and after every [`Sim::step`] the
/// state is a *sample*: time t = step·dt with the controls for [t, t + dt] decided.
pub struct Sim {
    p: Params,
    steps: u64,
    talk_every: u64,
    comm_range: f64,
    offsets: Vec<DVec2>,
    name: String,
    step: u64,
    kin: Kin,
    robots: Vec<Robot>,
    ctl: Ctl,
    cons: Consensus,
    /// Mean of θ̃ over robots, refreshed at each talk: the heading of the frame of
    /// travel that the formation error and the expected offsets use
    /// ([`formation::TravelFrame::expected_offset`]).
    mean_theta_c: f64,
    nb: Neighbours,
    search: NeighbourSearch,
    components: ComponentCounter,
    stats: summary::Stats,
    pool: Option<rayon::ThreadPool>,
    /// Per-chunk results of a step, reused so a step allocates nothing.
    totals: Vec<StepTotals>,
    /// Set when a robot's state stops being finite; the run stops there.
    failure: Option<NonFinite>,
    bodies: BodyScratch,
    methods: MethodState,
    /// Every robot decided and moved one by one, as before the branch-free passes
    /// ([`Sim::set_reference_step`]).
    reference_step: bool,
}

impl Sim {
    /// Sets up the initial state and decides the controls at t = 0, using rayon's
    /// global thread pool.
    pub fn new(cfg: &SimConfig) -> Sim {
        Self::build(cfg, None)
    }

    /// As [`Sim::new`] with a dedicated pool of `threads` threads, used for every
    /// parallel part of a step (results are identical for any count).
    pub fn with_threads(cfg: &SimConfig, threads: usize) -> Sim {
        // A pool that cannot be built (the system refuses threads) leaves the work on
        // the global pool: the same bits (they do not depend on the thread count), on
        // other threads.
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads.max(1))
            .build()
            .ok();
        Self::build(cfg, pool)
    }

    fn build(cfg: &SimConfig, pool: Option<rayon::ThreadPool>) -> Sim {
        let n = cfg.robot_count();
        let kin = Kin::new(&cfg.initial);
        let v: Vec<f64> = cfg.initial.iter().map(|p| p.v).collect();
        let cons = Consensus::new(kin.th.clone(), v, kin.x.clone(), kin.y.clone());
        let r = &cfg.robots;
        let avoid = AvoidParams {
            law: cfg.avoidance.law,
            standoff: cfg.avoidance.standoff,
            gain: cfg.avoidance.gain,
            saturation: cfg.avoidance.saturation,
            v_max: r.v_max,
            w_max: r.w_max,
            sensor: cfg.sensor,
        };
        let mut sim = Sim {
            p: Params {
                dt: cfg.dt,
                law: LawParams {
                    v_max: r.v_max,
                    v_min: r.v_min,
                    w_max: r.w_max,
                    lookahead: r.lookahead,
                },
                avoid,
                travel: cfg.travel,
                body_radius: r.body_radius,
                obstacles: cfg.obstacles.clone().into(),
                // Sensing reaches r_s + d_o; a body's contact reaches R.
                index: ObstacleIndex::new(
                    &cfg.obstacles,
                    (cfg.sensor.range + cfg.avoidance.standoff).max(r.body_radius),
                ),
                turn: Turn::new(r.w_max, cfg.dt),
                physics: cfg.physics,
                separation: cfg.separation,
                method: cfg.method,
                point: cfg.point,
                faults: cfg.faults,
                comm_range: r.comm_range,
            },
            steps: cfg.steps,
            talk_every: cfg.talk_every,
            comm_range: r.comm_range,
            offsets: cfg.offsets.clone(),
            name: cfg.name.clone(),
            step: 0,
            kin,
            robots: vec![Robot::default(); n],
            ctl: Ctl::new(n),
            cons,
            mean_theta_c: 0.0,
            nb: Neighbours::default(),
            search: NeighbourSearch::default(),
            components: ComponentCounter::default(),
            stats: summary::Stats::new(cfg.steps, cfg.dt, cfg.converged_error),
            pool,
            totals: Vec::new(),
            failure: None,
            bodies: BodyScratch::default(),
            methods: MethodState::default(),
            reference_step: false,
        };
        // The set-up's passes run in the pool, as a step's do.
        sim.on_worker(|sim| {
            sim.mean_theta_c = sim.chunked_mean(|c, i| c.cons.theta_c[i]);
            // The graph at t = 0 (no talk happens then, but it is drawn and checked).
            sim.find_neighbours();
            sim.stats.graph_at(0.0, graph::components(&sim.nb));
            sim.stats.initial_spreads(sim.cons.spreads());
            sim.stats
                .contacts_as(cfg.physics, r.body_radius, cfg.talk_every);
            sim.stats.faults_as(cfg.faults);
            sim.fail_if_due();
            sim.separation_turns();
            sim.method_controls();
            sim.decide(false);
        });
        sim
    }

    /// Number of robots.
    pub fn robot_count(&self) -> usize {
        self.kin.x.len()
    }
    /// With `true`, every later step decides and moves each robot one by one (the full
    /// decision, the integrator that branches on the turn) instead of taking the
    /// branch-free passes over chunks of robots in FORM away from obstacles. The
    /// trajectory is the same bit for bit (tests/it/scale.rs checks it); this exists to
    /// measure what the passes gain (`cargo bench --bench sim`).
    #[doc(hidden)]
    pub fn set_reference_step(&mut self, on: bool) {
        self.reference_step = on;
    }
    /// Every robot's position now: x and y, robot by robot.
    pub fn positions(&self) -> (&[f64], &[f64]) {
        (&self.kin.x, &self.kin.y)
    }
    /// Current step index s (t = s·dt).
    pub fn step_index(&self) -> u64 {
        self.step
    }
    /// Steps in the whole run (duration / dt).
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// Current time t = step · dt, s.
    pub fn time(&self) -> f64 {
        self.step as f64 * self.p.dt
    }
    /// Whether the run is over: at t = duration, or stopped by a [`Sim::failure`].
    pub fn done(&self) -> bool {
        self.step >= self.steps || self.failure.is_some()
    }

    /// Why the run stopped early, if it did: a state that stopped being finite.
    pub fn failure(&self) -> Option<&NonFinite> {
        self.failure.as_ref()
    }
    /// Robots talk every this many steps.
    pub(crate) fn talk_every(&self) -> u64 {
        self.talk_every
    }

    /// Runs `f` on a worker thread of this sim's pool (or rayon's global one) when a
    /// step has parallel passes (more than one chunk of robots), else right here. A
    /// parallel pass entered from outside the pool hands its work to the pool's threads
    /// and sleeps until they are done: about 10 µs on a 2-core machine, several times a
    /// step. Entered from a worker, the same pass forks and joins among the workers
    /// for about 2 µs (`examples/fork_join_cost.rs`). So the steps run inside the pool,
    /// entered once per call.
    fn on_worker(&mut self, f: impl FnOnce(&mut Sim) + Send) {
        if self.robot_count() <= CHUNK {
            return f(self);
        }
        // Taken out while `f` runs (`f` borrows the whole sim); its passes run in the
        // pool of the worker they are on, this very one.
        let pool = self.pool.take();
        match &pool {
            Some(p) => p.install(|| f(self)),
            None => rayon::scope(|_| f(self)),
        }
        self.pool = pool;
    }

    /// Integrates to the next sample and decides its controls. No-op once done.
    pub fn step(&mut self) {
        self.on_worker(Sim::step_here);
    }

    /// [`Sim::step`] on the current thread.
    fn step_here(&mut self) {
        if self.done() {
            return;
        }
        self.step += 1;
        let talk = self.step.is_multiple_of(self.talk_every);
        self.fail_if_due();
        let others = self.p.method != Method::Savkin || self.p.separation.is_some();
        if talk || self.p.physics.robots.solid() || others {
            // The talk, the bodies' contacts and the separation law read other robots'
            // new positions: integrate all of them first.
            if self.p.physics.robots.solid() {
                let b = &mut self.bodies;
                b.before.clear();
                b.before.extend(
                    self.kin
                        .x
                        .iter()
                        .zip(&self.kin.y)
                        .map(|(&x, &y)| DVec2::new(x, y)),
                );
            }
            self.integrate();
            if self.p.physics.robots.solid() {
                self.resolve_bodies();
            }
            if talk {
                self.talk();
            }
            self.separation_turns();
            self.method_controls();
            self.decide(false);
        } else {
            // Integration and the decision fused, robot by robot.
            self.decide(true);
        }
    }

    /// Step (1) of a talk time: neighbours, the consensus update, graph statistics.
    fn talk(&mut self) {
        self.find_neighbours();
        self.methods.talks += 1;
        let heard = self.hear();
        let nb = if heard { &self.methods.heard } else { &self.nb };
        self.cons.update(nb);
        self.mean_theta_c = self.chunked_mean(|c, i| c.cons.theta_c[i]);
        let t = self.time();
        let count = self
            .components
            .count(&self.nb, &self.kin.x, &self.kin.y, self.comm_range);
        self.stats.graph_at(t, count);
        let settled = self.cons.spreads_within(self.stats.settle_tolerance());
        self.stats.consensus_at(t, settled);
        if self.robot_count() > PAIRS_EVERY_STEP_MAX {
            self.stats.pairs_over(&self.kin.x, &self.kin.y, &self.nb);
        }
    }

    /// Runs to t = duration.
    pub fn run_to_end(&mut self) {
        self.on_worker(|sim| {
            while !sim.done() {
                sim.step_here();
            }
        });
    }

    /// Runs until the given step (clamped to the end; stops early on a failure).
    pub fn run_to(&mut self, step: u64) {
        self.on_worker(|sim| {
            while sim.step < step.min(sim.steps) && sim.failure.is_none() {
                sim.step_here();
            }
        });
    }

    fn find_neighbours(&mut self) {
        self.search
            .find(&self.kin.x, &self.kin.y, self.comm_range, &mut self.nb);
    }

    /// Mean over robots of `f(self, i)`, summed chunk by chunk in order.
    fn chunked_mean(&self, f: impl Fn(&Sim, usize) -> f64) -> f64 {
        let n = self.robot_count();
        if n == 0 {
            return 0.0;
        }
        let mut total = 0.0;
        for start in (0..n).step_by(CHUNK) {
            let mut s = 0.0;
            for i in start..(start + CHUNK).min(n) {
                s += f(self, i);
            }
            total += s;
        }
        total / n as f64
    }

    /// Robot i's mode now.
    pub fn mode(&self, i: usize) -> crate::frame::Mode {
        self.robots[i].behaviour.mode()
    }

    fn position(&self, i: usize) -> DVec2 {
        self.kin.position(i)
    }

    /// The unit heading the step's decision used.
    fn heading(&self, i: usize) -> DVec2 {
        self.kin.heading(i)
    }

    /// Where each sensing robot's sensing circle meets the boundary of each obstacle it
    /// sees, within its field of view (robots in index order, obstacles in `near` order).
    fn crossings(&self) -> Vec<(u32, [f64; 2])> {
        let mut out = Vec::new();
        let sensor = &self.p.avoid.sensor;
        for (i, r) in self.robots.iter().enumerate() {
            if !r.sensing {
                continue;
            }
            let (z, u) = (self.position(i), self.heading(i));
            for &k in self.p.index.near(z) {
                let o = &self.p.obstacles[k as usize];
                if sensor.sees(z, u, o) {
                    sensor.boundary_crossings(z, u, o, |q| out.push((i as u32, [q.x, q.y])));
                }
            }
        }
        out
    }

    /// Whether each robot's body touches another's now (centres within 2R + 10⁻⁹ m).
    fn robot_contacts(&self) -> Vec<bool> {
        let n = self.robot_count();
        let mut touching = vec![false; n];
        let mut pairs = Neighbours::default();
        let touch = 2.0 * self.p.body_radius + contact::TOUCH_TOL;
        graph::neighbours_grid(
            &self.kin.x,
            &self.kin.y,
            touch,
            &mut graph::GridScratch::default(),
            &mut pairs,
        );
        for (i, j) in pairs.edges() {
            if self.position(i).distance(self.position(j)) < touch {
                touching[i] = true;
                touching[j] = true;
            }
        }
        touching
    }

    /// The snapshot of the current sample.
    pub fn frame(&self) -> Frame {
        self.frame_with_edges(true)
    }

    /// The snapshot of the current sample, its communication edges left empty unless
    /// `edges`: a swarm has tens of edges a robot, and most consumers (telemetry, the
    /// plots, a render without the edges layer) never read them.
    pub fn frame_with_edges(&self, edges: bool) -> Frame {
        let touching = self.robot_contacts();
        let touch_obstacle = self.p.body_radius + contact::TOUCH_TOL;
        let robots = (0..self.robot_count())
            .map(|i| {
                let r = &self.robots[i];
                RobotFrame {
                    x: self.kin.x[i],
                    y: self.kin.y[i],
                    theta: self.kin.th[i],
                    v: self.ctl.v(i),
                    w: self.ctl.w(i),
                    mode: r.behaviour.mode(),
                    theta_c: self.cons.theta_c[i],
                    v_c: self.cons.v_c[i],
                    ref_x: self.cons.ref_x[i],
                    ref_y: self.cons.ref_y[i],
                    slot: self.ctl.slot(i).to_array(),
                    target: self.ctl.target(i).to_array(),
                    sensing: r.sensing,
                    clearance: r.clearance,
                    aim: match r.behaviour {
                        avoidance::Behaviour::Avoid { obstacle, side } => avoidance::aim(
                            &self.p.avoid,
                            self.position(i),
                            self.heading(i),
                            side,
                            &self.p.obstacles[obstacle as usize],
                        ),
                        avoidance::Behaviour::Form => None,
                    },
                    contact: crate::frame::Contact {
                        obstacle: r.clearance < touch_obstacle,
                        robot: touching[i],
                    },
                    crashed: r.crashed(),
                    separating: r.flags & state::SEPARATING != 0,
                    failed: r.flags & state::FAILED != 0,
                }
            })
            .collect();
        Frame {
            t: self.time(),
            step: self.step,
            robots,
            edges: if edges {
                self.nb.edges().map(|(i, j)| (i as u32, j as u32)).collect()
            } else {
                Vec::new()
            },
            crossings: self.crossings(),
            obstacles: self.p.obstacles.clone(),
            formation_error: self.stats.last_error,
            travel_heading: self.mean_theta_c,
            sensor_range: self.p.avoid.sensor.range,
            sensor_half_fov: self.p.avoid.sensor.half_fov,
            standoff: self.p.avoid.standoff,
            body_radius: self.p.body_radius,
        }
    }

    /// A stable 64-bit FNV-1a hash of the current state's bits (poses, controls,
    /// consensus variables, modes): same scenario ⇒ same digest.
    pub fn digest(&self) -> u64 {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        let mut eat = |bits: u64| {
            for b in bits.to_le_bytes() {
                h ^= b as u64;
                h = h.wrapping_mul(0x0000_0100_0000_01b3);
            }
        };
        eat(self.step);
        for i in 0..self.robot_count() {
            let r = &self.robots[i];
            for val in [
                self.kin.x[i],
                self.kin.y[i],
                self.kin.th[i],
                self.ctl.v(i),
                self.ctl.w(i),
                self.cons.theta_c[i],
                self.cons.v_c[i],
                self.cons.ref_x[i],
                self.cons.ref_y[i],
            ] {
                eat(val.to_bits());
            }
            eat(r.behaviour.mode() as u64);
        }
        h
    }
}
