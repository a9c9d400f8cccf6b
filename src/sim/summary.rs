//! Run statistics gathered every step, and the `summary.json` contract (README.md, "Output files").

use serde::Serialize;

use super::contact::{Crash, Hit, Physics};
use super::faults::FaultSpec;
use super::formation::TravelFrame;
use super::graph::Neighbours;
use crate::frame::Mode;

/// Max − min over robots of each consensus variable at the end.
#[derive(Clone, Debug, Serialize)]
pub struct Spread {
    /// Spread of θ̃, rad.
    pub heading: f64,
    /// Spread of ṽ, m/s.
    pub speed: f64,
    /// Spread of X̃, m.
    pub ref_x: f64,
    /// Spread of Ỹ, m.
    pub ref_y: f64,
}

/// `consensus`: robot 1's consensus variables at the end, and their spread.
#[derive(Clone, Debug, Serialize)]
pub struct ConsensusSummary {
    /// Robot 1's θ̃ at the end, rad.
    pub heading: f64,
    /// Robot 1's ṽ, m/s.
    pub speed: f64,
    /// Robot 1's X̃, m.
    pub ref_x: f64,
    /// Robot 1's Ỹ, m.
    pub ref_y: f64,
    /// max − min over robots of each variable.
    pub spread: Spread,
}

/// `final`: the state at the last sample.
#[derive(Clone, Debug, Serialize)]
pub struct FinalSummary {
    /// The formation error at the last sample, m.
    pub formation_error: f64,
    /// max_i |θ_i| at the last sample, rad.
    pub max_abs_heading: f64,
    /// Max over robots of the time mean of |θ_i| over the last 5 s, rad.
    pub mean_abs_heading_last_5s: f64,
    /// Time mean of v_i over the last 5 s, per robot, m/s.
    pub mean_speed_last_5s: Vec<f64>,
    /// How fast the formation as a whole travelled over the last 5 s: the distance its
    /// centroid (of the robots still working) moved, over the time, m/s.
    pub travel_speed_last_5s: f64,
}

/// `graph`: the communication graph's components, counted at t = 0 and at every talk.
#[derive(Clone, Debug, Serialize)]
pub struct GraphSummary {
    /// Whether the graph never had more than one component.
    pub connected_throughout: bool,
    /// The first of those times with more than one component, s; None if there was none.
    pub first_disconnected_at: Option<f64>,
    /// The largest component count.
    pub max_components: usize,
}

/// `obstacles`: clearance, contacts and AVOID episodes.
#[derive(Clone, Debug, Serialize)]
pub struct ObstacleSummary {
    /// Least distance from a robot centre to an obstacle boundary over all steps, m.
    pub min_clearance: Option<f64>,
    /// Times a robot's body came to touch an obstacle (clearance < body_radius).
    pub collisions: usize,
    /// FORM → AVOID switches, all robots together.
    pub avoid_episodes: usize,
    /// Robots still in AVOID at the end (0 when every episode ended).
    pub in_avoid_at_end: usize,
    /// The longest AVOID episode of any robot, s (one still running at the end counts
    /// up to the end); 0 when there was none.
    pub longest_avoid_episode: f64,
    /// Which robot (1-based) had it; null when there was none.
    pub longest_avoid_robot: Option<usize>,
}

/// `faults`: the robot that failed, the lost messages, and the recovery.
#[derive(Clone, Debug, Serialize)]
pub struct FaultSummary {
    /// The formation law: `savkin`, `leader_follower` or `displacement`.
    pub method: &'static str,
    /// The robot that failed (1-based) and when, s; null when none did.
    pub failed_robot: Option<usize>,
    /// When it failed, s.
    pub failed_at: Option<f64>,
    /// The largest formation error (over the robots still working) from the failure to
    /// the end, m.
    pub max_error_after_failure: Option<f64>,
    /// When the formation was back: the later of the failure and
    /// `formation_converged_at`; null when it did not converge.
    pub recovered_at: Option<f64>,
    /// The probability of losing a message.
    pub message_loss: f64,
    /// Messages lost, all talks together.
    pub messages_lost: u64,
}

/// One robot that crashed (contact model `stop`).
#[derive(Clone, Debug, Serialize)]
pub struct CrashSummary {
    /// The robot, 1-based.
    pub robot: usize,
    /// When, s.
    pub t: f64,
    /// The obstacle it hit, 0-based as the scenario's `obstacles.k`; null when it hit a
    /// robot.
    pub obstacle: Option<usize>,
    /// The robot it hit, 1-based; null when it hit an obstacle.
    pub other_robot: Option<usize>,
}

/// `contacts`: what bodies did (docs/algorithm.md, "Bodies and contact"). Contact
/// counts themselves are `obstacles.collisions`, `robot_collisions` and
/// `robot_pairs_in_contact`.
#[derive(Clone, Debug, Serialize)]
pub struct ContactSummary {
    /// The contact model against obstacles: `stop`, `slide` or `pass`.
    pub obstacles: &'static str,
    /// The contact model between robots.
    pub robots: &'static str,
    /// Robots that crashed, in time order (then robot order).
    pub crashed: Vec<CrashSummary>,
    /// Robot-seconds with a body touching an obstacle, s.
    pub obstacle_contact_time: f64,
    /// Pair-seconds with two bodies touching, s (measured where `robots_min_distance`
    /// is: every step up to 64 robots, at talk times for larger swarms).
    pub robot_contact_time: f64,
    /// The deepest a body ever was inside an obstacle, R − least clearance, m (0 when
    /// none was; null without obstacles).
    pub deepest_obstacle_penetration: Option<f64>,
    /// The most two bodies ever overlapped, 2R − least centre distance, m (0 when none
    /// did; null when no two robots were ever measured).
    pub deepest_robot_overlap: Option<f64>,
}

/// Consecutive robots i, j = i + 1 at the last sample: their offset and the offset
/// R (C_i − C_j) the formation asks for (R: the frame of travel at the mean θ̃).
#[derive(Clone, Debug, Serialize)]
pub struct PairSummary {
    /// Robot i, 1-based.
    pub i: usize,
    /// Robot j = i + 1, 1-based.
    pub j: usize,
    /// x_i − x_j, m.
    pub dx: f64,
    /// y_i − y_j, m.
    pub dy: f64,
    /// x of R (C_i − C_j), m.
    pub expected_dx: f64,
    /// y of R (C_i − C_j), m.
    pub expected_dy: f64,
}

/// `summary.json`: README.md ("Output files") and docs/algorithm.md define every field.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// The scenario's name.
    pub scenario: String,
    /// Number of robots.
    pub robots: usize,
    /// The run's step count (duration / dt).
    pub steps: u64,
    /// The run's duration, steps · dt, s.
    pub duration: f64,
    /// 64-bit FNV-1a hash of the final state, 16 hex digits.
    pub digest: String,
    /// Robot 1's consensus variables at the end, and their spread.
    pub consensus: ConsensusSummary,
    /// The state at the last sample (`final` in the JSON).
    #[serde(rename = "final")]
    pub final_: FinalSummary,
    /// The first time from which the formation error stays below the threshold up to the
    /// last sample, s (0 if it never was at or above it); None if the last sample is not
    /// below it.
    pub formation_converged_at: Option<f64>,
    /// The communication graph's components.
    pub graph: GraphSummary,
    /// Obstacle clearance, contacts and AVOID episodes.
    pub obstacles: ObstacleSummary,
    /// What bodies did: the contact models, crashes, time in contact, depths.
    pub contacts: ContactSummary,
    /// The formation law, the failed robot and the lost messages.
    pub faults: FaultSummary,
    /// Least centre distance between two robots, m: over all pairs and steps for up to
    /// 64 robots; over communication neighbours at talk times for larger swarms (null
    /// when no two robots were ever neighbours).
    pub robots_min_distance: Option<f64>,
    /// Times a pair of robots came to touch (centres closer than 2 body_radius, or
    /// within 10⁻⁹ m of it where bodies are solid).
    pub robot_collisions: usize,
    /// Distinct pairs of robots that ever came closer than 2 body_radius (counted
    /// where `robots_min_distance` is measured).
    pub robot_pairs_in_contact: usize,
    /// The consensus settling time, s: the first talk after which the spread of every
    /// consensus variable (θ̃, ṽ, X̃, Ỹ) stays at most 10⁻⁶ of its spread at t = 0;
    /// null when the last talk's spreads were not.
    pub consensus_settled_at: Option<f64>,
    /// Per robot: the length of its path, m (Σ v·dt over the applied controls).
    pub path_length: Vec<f64>,
    /// Per robot: its control effort ∫|w| dt, rad.
    pub control_effort: Vec<f64>,
    /// Consecutive robots' offsets at the last sample, against the expected ones.
    pub pairs: Vec<PairSummary>,
}

pub(super) struct Stats {
    /// The formation error that counts as converged, m.
    converged_error: f64,
    window_start: u64,
    window_count: u64,
    pub last_error: f64,
    last_bad_step: Option<u64>,
    last_step: u64,
    pub first_disconnected_at: Option<f64>,
    pub max_components: usize,
    pub min_clearance: f64,
    pub collisions: usize,
    pub avoid_episodes: usize,
    /// The longest AVOID episode that ended, s, and its robot (0-based).
    pub longest_avoid: Option<(f64, usize)>,
    pub min_distance: Option<f64>,
    touching_pairs: Vec<(u32, u32)>,
    new_pairs: Vec<(u32, u32)>,
    pub robot_collisions: usize,
    /// Every pair that began a contact (with repeats; sorted and deduplicated when
    /// counted).
    contact_pairs: Vec<(u32, u32)>,
    /// Squared centre distance under which two robots touch.
    touch2: f64,
    /// Time each pair check stands for: dt every step, T_c at talks, s.
    pair_interval: [f64; 2],
    /// Robot-steps touching an obstacle, and pair-seconds touching.
    obstacle_touch_steps: u64,
    robot_contact_time: f64,
    /// Robots that crashed, in the order found.
    crashes: Vec<Crash>,
    physics: Physics,
    body_radius: f64,
    dt: f64,
    /// The robot that failed and the step; the largest error since.
    failed: Option<(usize, u64)>,
    peak_after_failure: f64,
    /// The centroid of the working robots when the last-5-s window began.
    pub window_centroid: Option<glam::DVec2>,
    faults: FaultSpec,
    /// [`SETTLED_FRACTION`] times the spreads (max − min over robots) of θ̃, ṽ, X̃, Ỹ
    /// at t = 0.
    settle_tolerance: [f64; 4],
    /// The first talk of the current run of talks at which every spread was at most
    /// [`SETTLED_FRACTION`] of its initial value; None while the last talk's was not.
    settled_since: Option<f64>,
}

/// A consensus variable has settled when its spread is at most this fraction of its
/// spread at t = 0.
const SETTLED_FRACTION: f64 = 1e-6;

impl Stats {
    pub fn new(steps: u64, dt: f64, converged_error: f64) -> Self {
        let window = libm::round(5.0 / dt) as u64;
        Stats {
            converged_error,
            window_start: steps.saturating_sub(window),
            window_count: 0,
            last_error: 0.0,
            last_bad_step: None,
            last_step: 0,
            first_disconnected_at: None,
            max_components: 1,
            min_clearance: f64::INFINITY,
            collisions: 0,
            avoid_episodes: 0,
            longest_avoid: None,
            min_distance: None,
            touching_pairs: Vec::new(),
            new_pairs: Vec::new(),
            robot_collisions: 0,
            contact_pairs: Vec::new(),
            touch2: 0.0,
            pair_interval: [dt, dt],
            obstacle_touch_steps: 0,
            robot_contact_time: 0.0,
            crashes: Vec::new(),
            physics: Physics::default(),
            body_radius: 0.0,
            dt,
            failed: None,
            peak_after_failure: 0.0,
            window_centroid: None,
            faults: FaultSpec::default(),
            settle_tolerance: [0.0; 4],
            settled_since: None,
        }
    }

    /// Sets how contacts are judged: bodies of radius `body_radius` touch within 2R
    /// (within 2R + [`super::contact::TOUCH_TOL`] when robots are solid, as resting
    /// contacts sit at 2R up to rounding).
    pub(crate) fn contacts_as(&mut self, physics: Physics, body_radius: f64, talk_every: u64) {
        let tol = if physics.robots.solid() {
            super::contact::TOUCH_TOL
        } else {
            0.0
        };
        let touch = 2.0 * body_radius + tol;
        self.touch2 = touch * touch;
        self.pair_interval = [self.dt, talk_every as f64 * self.dt];
        self.physics = physics;
        self.body_radius = body_radius;
    }

    /// The run's faults.
    pub(crate) fn faults_as(&mut self, faults: FaultSpec) {
        self.faults = faults;
    }

    /// Robot `i` failed at `step`.
    pub(crate) fn failed(&mut self, i: usize, step: u64) {
        self.failed = Some((i, step));
    }

    /// Whether a robot has failed.
    pub(crate) fn any_failed(&self) -> bool {
        self.failed.is_some()
    }

    /// `count` robots touch an obstacle at this sample.
    pub(crate) fn touching_obstacles(&mut self, count: usize) {
        self.obstacle_touch_steps += count as u64;
    }

    /// A robot crashed.
    pub(crate) fn crash(&mut self, c: Crash) {
        self.crashes.push(c);
    }

    /// Whether samples at `step` count towards the last-5-s means.
    pub(crate) fn in_window(&self, step: u64) -> bool {
        step >= self.window_start
    }

    /// The first step of the last-5-s window.
    pub(crate) fn window_start(&self) -> u64 {
        self.window_start
    }

    pub(crate) fn window_count(&self) -> u64 {
        self.window_count
    }

    /// Sets the scale settling is judged against from the consensus spreads at t = 0.
    pub(crate) fn initial_spreads(&mut self, spreads: [f64; 4]) {
        self.settle_tolerance = spreads.map(|s0| SETTLED_FRACTION * s0);
    }

    /// The largest spread of each consensus variable that counts as settled.
    pub(crate) fn settle_tolerance(&self) -> [f64; 4] {
        self.settle_tolerance
    }

    /// Whether every consensus spread was within [`Stats::settle_tolerance`] after the
    /// talk at `t`.
    pub(crate) fn consensus_at(&mut self, t: f64, settled: bool) {
        if !settled {
            self.settled_since = None;
        } else if self.settled_since.is_none() {
            self.settled_since = Some(t);
        }
    }

    /// Distinct robot pairs that ever came closer than two body radii.
    fn pairs_in_contact(&self) -> usize {
        let mut pairs = self.contact_pairs.clone();
        pairs.sort_unstable();
        pairs.dedup();
        pairs.len()
    }

    pub(crate) fn graph_at(&mut self, t: f64, components: usize) {
        self.max_components = self.max_components.max(components);
        if components > 1 && self.first_disconnected_at.is_none() {
            self.first_disconnected_at = Some(t);
        }
    }

    /// Once per sample, after every robot's statistics.
    /// An AVOID episode of `long` s by robot `i` ended; the first of equal lengths is
    /// kept.
    pub(crate) fn longest_avoid(&mut self, long: f64, i: usize) {
        if self.longest_avoid.is_none_or(|(l, _)| long > l) {
            self.longest_avoid = Some((long, i));
        }
    }

    pub(crate) fn record(&mut self, step: u64, error: f64) {
        self.last_step = step;
        self.last_error = error;
        if self.failed.is_some() {
            self.peak_after_failure = self.peak_after_failure.max(error);
        }
        if error >= self.converged_error {
            self.last_bad_step = Some(step);
        }
        if self.in_window(step) {
            self.window_count += 1;
        }
    }

    /// Every pair, every step (small groups).
    pub(crate) fn pairs_all(&mut self, x: &[f64], y: &[f64]) {
        let n = x.len();
        self.pairs_from((0..n).flat_map(|i| (i + 1..n).map(move |j| (i, j))), x, y);
    }

    /// The communication neighbours' pairs (swarms, at talk times), robots in parallel
    /// chunks whose results are joined in order (min is exact in any order; contacts
    /// stay sorted).
    pub(crate) fn pairs_over(&mut self, x: &[f64], y: &[f64], nb: &Neighbours) {
        use rayon::prelude::*;
        let n = nb.robots();
        let contact2 = self.touch2;
        let chunk = |range: std::ops::Range<usize>, contacts: &mut Vec<(u32, u32)>| {
            let mut best = f64::INFINITY;
            for i in range {
                let (xi, yi) = (x[i], y[i]);
                // Lists are sorted: the pairs with j > i are a tail.
                let list = nb.of(i);
                let later = &list[list.partition_point(|&j| j as usize <= i)..];
                for &j in later {
                    let (dx, dy) = (xi - x[j as usize], yi - y[j as usize]);
                    let d2 = dx * dx + dy * dy;
                    best = best.min(d2);
                    if d2 < contact2 {
                        contacts.push((i as u32, j));
                    }
                }
            }
            best
        };
        self.new_pairs.clear();
        const PART: usize = 4096;
        let best = if n <= PART {
            chunk(0..n, &mut self.new_pairs)
        } else {
            let parts: Vec<(f64, Vec<(u32, u32)>)> = (0..n.div_ceil(PART))
                .into_par_iter()
                .map(|k| {
                    let mut contacts = Vec::new();
                    let best = chunk(k * PART..((k + 1) * PART).min(n), &mut contacts);
                    (best, contacts)
                })
                .collect();
            let mut best = f64::INFINITY;
            for (b, contacts) in parts {
                best = best.min(b);
                self.new_pairs.extend(contacts);
            }
            best
        };
        self.finish_pairs(best, self.pair_interval[1]);
    }

    /// Least distance and new contacts over `pairs` (i < j, in increasing order).
    fn pairs_from(&mut self, pairs: impl Iterator<Item = (usize, usize)>, x: &[f64], y: &[f64]) {
        self.new_pairs.clear();
        let mut best = f64::INFINITY;
        let contact2 = self.touch2;
        for (i, j) in pairs {
            let (dx, dy) = (x[i] - x[j], y[i] - y[j]);
            let d2 = dx * dx + dy * dy;
            best = best.min(d2);
            if d2 < contact2 {
                self.new_pairs.push((i as u32, j as u32));
            }
        }
        self.finish_pairs(best, self.pair_interval[0]);
    }

    /// The pairs in `new_pairs` touch now, a check that stands for `interval` s.
    fn finish_pairs(&mut self, best2: f64, interval: f64) {
        self.robot_contact_time += self.new_pairs.len() as f64 * interval;
        if best2.is_finite() {
            let d = libm::sqrt(best2);
            self.min_distance = Some(self.min_distance.map_or(d, |m| m.min(d)));
        }
        // Both lists are sorted (i, j): count pairs in contact now but not before.
        let (mut a, old) = (0, &self.touching_pairs);
        for p in &self.new_pairs {
            while a < old.len() && old[a] < *p {
                a += 1;
            }
            if a >= old.len() || old[a] != *p {
                self.robot_collisions += 1;
                self.contact_pairs.push(*p);
            }
        }
        std::mem::swap(&mut self.touching_pairs, &mut self.new_pairs);
    }

    /// First t after which the error stays below the threshold; None if it is not
    /// below it at the last recorded sample.
    pub fn converged_at(&self, dt: f64) -> Option<f64> {
        match self.last_bad_step {
            None => Some(0.0),
            Some(s) if s >= self.last_step => None,
            Some(s) => Some((s + 1) as f64 * dt),
        }
    }
}

impl super::Sim {
    /// The run's summary so far (call at the end for the `summary.json` contract).
    pub fn summary(&self) -> Summary {
        let st = &self.stats;
        Summary {
            scenario: self.name.clone(),
            robots: self.robot_count(),
            steps: self.steps,
            duration: self.steps as f64 * self.p.dt,
            digest: format!("{:016x}", self.digest()),
            consensus: self.consensus_summary(),
            final_: self.final_summary(),
            formation_converged_at: st.converged_at(self.p.dt),
            graph: GraphSummary {
                connected_throughout: st.first_disconnected_at.is_none(),
                first_disconnected_at: st.first_disconnected_at,
                max_components: st.max_components,
            },
            obstacles: self.obstacle_summary(),
            contacts: self.contact_summary(),
            faults: self.fault_summary(),
            robots_min_distance: st.min_distance,
            robot_collisions: st.robot_collisions,
            robot_pairs_in_contact: st.pairs_in_contact(),
            consensus_settled_at: st.settled_since,
            path_length: (0..self.robot_count())
                .map(|i| self.ctl.sum(i, |b| &b.sum_v_applied) * self.p.dt)
                .collect(),
            control_effort: (0..self.robot_count())
                .map(|i| self.ctl.sum(i, |b| &b.sum_abs_w) * self.p.dt)
                .collect(),
            pairs: self.pair_summaries(),
        }
    }

    /// The `consensus` section: robot 1's consensus variables and their spread.
    fn consensus_summary(&self) -> ConsensusSummary {
        use super::consensus::spread;
        let c = &self.cons;
        let first = |v: &[f64]| v.first().copied().unwrap_or(0.0);
        ConsensusSummary {
            heading: first(&c.theta_c),
            speed: first(&c.v_c),
            ref_x: first(&c.ref_x),
            ref_y: first(&c.ref_y),
            spread: Spread {
                heading: spread(&c.theta_c),
                speed: spread(&c.v_c),
                ref_x: spread(&c.ref_x),
                ref_y: spread(&c.ref_y),
            },
        }
    }

    /// The `final` section: the formation error, headings and speeds at the end and
    /// over the last 5 s.
    fn final_summary(&self) -> FinalSummary {
        let st = &self.stats;
        let k = st.window_count().max(1) as f64;
        FinalSummary {
            formation_error: st.last_error,
            max_abs_heading: self.kin.th.iter().fold(0.0, |m: f64, t| m.max(t.abs())),
            mean_abs_heading_last_5s: (0..self.robot_count()).fold(0.0, |m: f64, i| {
                m.max(self.ctl.sum(i, |b| &b.sum_abs_theta) / k)
            }),
            mean_speed_last_5s: (0..self.robot_count())
                .map(|i| self.ctl.sum(i, |b| &b.sum_v) / k)
                .collect(),
            travel_speed_last_5s: st.window_centroid.map_or(0.0, |c0| {
                let span = self.step.saturating_sub(st.window_start()) as f64 * self.p.dt;
                if span > 0.0 {
                    self.survivor_centroid().distance(c0) / span
                } else {
                    0.0
                }
            }),
        }
    }

    /// The `obstacles` section. Episodes still running at the end count up to now.
    fn obstacle_summary(&self) -> ObstacleSummary {
        let st = &self.stats;
        let mut longest = st.longest_avoid;
        for (i, r) in self.robots.iter().enumerate() {
            if r.behaviour.mode() == Mode::Avoid {
                let long = self.step.saturating_sub(u64::from(r.avoid_since)) as f64 * self.p.dt;
                if longest.is_none_or(|(l, _)| long > l) {
                    longest = Some((long, i));
                }
            }
        }
        ObstacleSummary {
            min_clearance: if self.p.obstacles.is_empty() || !st.min_clearance.is_finite() {
                None
            } else {
                Some(st.min_clearance)
            },
            collisions: st.collisions,
            avoid_episodes: st.avoid_episodes,
            in_avoid_at_end: self
                .robots
                .iter()
                .filter(|r| r.behaviour.mode() == Mode::Avoid)
                .count(),
            longest_avoid_episode: longest.map_or(0.0, |l| l.0),
            longest_avoid_robot: longest.map(|l| l.1 + 1),
        }
    }

    /// Each consecutive pair's offset against the formation's, in the frame of travel.
    fn pair_summaries(&self) -> Vec<PairSummary> {
        let frame = TravelFrame::of_formation(self.p.travel, self.mean_theta_c);
        let expected = |i: usize| frame.expected_offset(self.offsets[i]);
        (1..self.robot_count())
            .map(|j| {
                let i = j - 1;
                let (ei, ej) = (expected(i), expected(j));
                PairSummary {
                    i: i + 1,
                    j: j + 1,
                    dx: self.kin.x[i] - self.kin.x[j],
                    dy: self.kin.y[i] - self.kin.y[j],
                    expected_dx: ei.x - ej.x,
                    expected_dy: ei.y - ej.y,
                }
            })
            .collect()
    }
}

impl super::Sim {
    /// The `contacts` section.
    fn contact_summary(&self) -> ContactSummary {
        let st = &self.stats;
        let r = st.body_radius;
        let mut crashes = st.crashes.clone();
        crashes.sort_by_key(|c| (c.step, c.robot));
        ContactSummary {
            obstacles: st.physics.obstacles.name(),
            robots: st.physics.robots.name(),
            crashed: crashes
                .iter()
                .map(|c| CrashSummary {
                    robot: c.robot as usize + 1,
                    t: c.step as f64 * self.p.dt,
                    obstacle: match c.hit {
                        Hit::Obstacle(k) => Some(k as usize),
                        Hit::Robot(_) => None,
                    },
                    other_robot: match c.hit {
                        Hit::Robot(j) => Some(j as usize + 1),
                        Hit::Obstacle(_) => None,
                    },
                })
                .collect(),
            obstacle_contact_time: st.obstacle_touch_steps as f64 * self.p.dt,
            robot_contact_time: st.robot_contact_time,
            deepest_obstacle_penetration: (!self.p.obstacles.is_empty()).then(|| {
                if st.min_clearance.is_finite() {
                    (r - st.min_clearance).max(0.0)
                } else {
                    0.0
                }
            }),
            deepest_robot_overlap: st.min_distance.map(|d| (2.0 * r - d).max(0.0)),
        }
    }
}

impl super::Sim {
    /// The `faults` section.
    fn fault_summary(&self) -> FaultSummary {
        let st = &self.stats;
        let failed_at = st.failed.map(|(_, step)| step as f64 * self.p.dt);
        let converged = st.converged_at(self.p.dt);
        FaultSummary {
            method: self.p.method.name(),
            failed_robot: st.failed.map(|(i, _)| i + 1),
            failed_at,
            max_error_after_failure: st.failed.map(|_| st.peak_after_failure),
            recovered_at: failed_at.and_then(|f| converged.map(|c| c.max(f))),
            message_loss: st.faults.message_loss,
            messages_lost: self.methods.lost,
        }
    }
}
