//! One step of the core (docs/algorithm.md, "Order of one step"), chunk by chunk:
//! sense, switch modes, decide every robot's (v, w) and gather statistics; then
//! integrate. Chunks are fixed in size and combined in order, so every thread count
//! gives the same bits.

use rayon::prelude::*;

use super::avoidance::{self, Behaviour};
use super::consensus::Consensus;
use super::contact::{self, ContactModel, Crash, Hit};
use super::formation::{self, LawInput, TravelFrame};
use super::robot;
use super::separation::{Reaction, Side};
use super::state::{
    CtlBlock, NonFinite, Quantity, Robot, StepTotals, CRASHED, NEW_CRASH, SEPARATING,
};
use super::{Params, Sim, TravelMode, CHUNK, PAIRS_EVERY_STEP_MAX};
use glam::DVec2;

/// What every chunk of a decision reads.
struct Shared<'a> {
    p: &'a Params,
    /// Whether each robot is first integrated from t − dt with its held controls (step
    /// (6) of the previous step, fused into this pass when no talk lies between).
    integrate_first: bool,
    cons: &'a Consensus,
    offsets: &'a [DVec2],
    /// The heading of the frame of travel of the formation error (mean θ̃).
    mean_theta_c: f64,
    t: f64,
    step: u64,
    /// Whether this sample counts towards the last-5-s means.
    in_window: bool,
    /// Whether this sample's controls will be applied (every sample but the last).
    applied: bool,
    /// Each robot's separation reaction (empty when the law is off).
    reactions: &'a [Reaction],
    /// Each robot's (v, w, target) from a method other than Savkin's (empty for it).
    method_out: &'a [(f64, f64, DVec2)],
    /// Distances within this of an obstacle's boundary count as a touch: R, and R plus
    /// [`contact::TOUCH_TOL`] where bodies rest on boundaries.
    touch: f64,
    /// Whether the branch-free passes are used at all (not [`Sim::set_reference_step`]):
    /// the move of a chunk whose turns are all bang-bang.
    branch_free: bool,
    /// Whether, besides, a chunk of quiet robots ([`Robot::quiet`]) with no obstacle
    /// within reach may take the branch-free law ([`form_chunk`]): Savkin's law, no
    /// separation law, no position noise.
    quiet_ok: bool,
}

impl Sim {
    /// Steps (2)–(5) of a step at the current time: sense, switch modes, decide every
    /// robot's (v, w), record statistics. With `integrate_first`, each robot is first
    /// moved from t − dt to t with its held controls (step (6) of the step before, which
    /// depends only on the robot itself), in the same pass over memory.
    pub(super) fn decide(&mut self, integrate_first: bool) {
        let shared = Shared {
            p: &self.p,
            integrate_first,
            cons: &self.cons,
            offsets: &self.offsets,
            mean_theta_c: self.mean_theta_c,
            t: self.time(),
            step: self.step,
            in_window: self.stats.in_window(self.step),
            applied: self.step < self.steps,
            reactions: &self.bodies.reactions,
            method_out: &self.methods.out,
            touch: self.p.body_radius
                + if self.p.physics.obstacles.solid() {
                    contact::TOUCH_TOL
                } else {
                    0.0
                },
            branch_free: !self.reference_step,
            quiet_ok: !self.reference_step
                && self.methods.out.is_empty()
                && self.bodies.reactions.is_empty()
                && self.p.faults.position_noise <= 0.0,
        };
        let chunks = self.robots.len().div_ceil(CHUNK);
        type Chunk<'a> = (
            ((usize, robot::KinSlices<'a>), &'a mut [Robot]),
            &'a mut CtlBlock,
        );
        let work =
            |(((ci, kin), chunk), ctl): Chunk| decide_chunk(&shared, ci * CHUNK, kin, ctl, chunk);
        let mut totals = std::mem::take(&mut self.totals);
        totals.clear();
        let (kin, robots, ctl) = (&mut self.kin, &mut self.robots, &mut self.ctl);
        if chunks <= 1 {
            totals.extend(
                kin.chunks_mut(CHUNK)
                    .enumerate()
                    .zip(robots.chunks_mut(CHUNK))
                    .zip(ctl.blocks.iter_mut())
                    .map(work),
            );
        } else {
            Self::in_pool(&self.pool, || {
                kin.par_chunks_mut(CHUNK)
                    .zip(robots.par_chunks_mut(CHUNK))
                    .zip(ctl.blocks.par_iter_mut())
                    .map(work)
                    .collect_into_vec(&mut totals)
            });
        }
        // Formation error: means combined in chunk order, then the max deviation.
        let n = self.robot_count().max(1) as f64;
        let (mut sum_z, mut sum_c) = (DVec2::ZERO, DVec2::ZERO);
        for o in &totals {
            if let (None, Some((robot, quantity))) = (&self.failure, o.nonfinite) {
                self.failure = Some(NonFinite {
                    robot,
                    step: self.step,
                    t: self.time(),
                    quantity,
                    value: self.quantity(robot, quantity),
                });
            }
            sum_z += o.sum_position;
            sum_c += o.sum_offset;
            self.stats.avoid_episodes += o.episodes;
            if let Some((long, i)) = o.longest_avoid {
                self.stats.longest_avoid(long, i);
            }
            self.stats.collisions += o.collisions;
            self.stats.touching_obstacles(o.touching);
            self.stats.min_clearance = self.stats.min_clearance.min(o.min_clearance);
        }
        let crashed_chunks: Vec<usize> = (0..totals.len())
            .filter(|&c| totals[c].new_crashes > 0)
            .collect();
        self.totals = totals;
        for c in crashed_chunks {
            self.record_obstacle_crashes(c * CHUNK..((c + 1) * CHUNK).min(self.robot_count()));
        }
        let (mz, mc) = (
            DVec2::new(sum_z.x / n, sum_z.y / n),
            DVec2::new(sum_c.x / n, sum_c.y / n),
        );
        let err2 = if self.stats.any_failed() {
            self.survivor_deviation2()
        } else {
            self.max_deviation2(mz, mc)
        };
        self.stats.record(self.step, libm::sqrt(err2));
        if self.step == self.stats.window_start() {
            self.stats.window_centroid = Some(self.survivor_centroid());
        }
        if self.robot_count() <= PAIRS_EVERY_STEP_MAX {
            self.stats.pairs_all(&self.kin.x, &self.kin.y);
        }
    }

    /// The robots of `range` that crashed into an obstacle in this step's move: each
    /// recorded with the obstacle its body touches (the nearest).
    fn record_obstacle_crashes(&mut self, range: std::ops::Range<usize>) {
        for i in range {
            if self.robots[i].flags & NEW_CRASH == 0 {
                continue;
            }
            self.robots[i].flags &= !NEW_CRASH;
            let z = self.position(i);
            let mut best = (f64::INFINITY, 0);
            for &k in self.p.index.near(z) {
                let c = self.p.obstacles[k as usize].clearance(z);
                if c < best.0 {
                    best = (c, k);
                }
            }
            self.stats.crash(Crash {
                robot: i as u32,
                step: self.step,
                hit: Hit::Obstacle(best.1),
            });
        }
    }

    /// The robot–robot contacts after every robot moved (contact model `stop` or
    /// `slide`), by simultaneous passes: each pass finds the pairs within 2R, computes
    /// every robot's push from the positions at the start of the pass
    /// ([`contact::push_from`], summed over its partners in index order) and applies all
    /// of them, each push followed by the body's obstacle correction. Passes repeat
    /// while some pair overlaps by more than [`contact::TOUCH_TOL`], up to
    /// [`contact::MAX_PASSES`]. Crashed robots do not move, and a robot whose push met
    /// an obstacle counts as fixed for its partners in the later passes of the step. Under `stop`, every robot
    /// pushed in a pass crashes, recorded against its first partner in index order.
    /// The result depends only on positions and indices, not on threads.
    pub(super) fn resolve_bodies(&mut self) {
        let n = self.robot_count();
        let r = self.p.body_radius;
        let stop = self.p.physics.robots == ContactModel::Stop;
        // Disjoint borrows: the scratch is used in place, not moved out and back (it is
        // large, and a 5-robot sweep steps millions of times).
        let (p, pool, step) = (&self.p, &self.pool, self.step);
        let (kin, robots, stats, b) = (
            &mut self.kin,
            &mut self.robots,
            &mut self.stats,
            &mut self.bodies,
        );
        b.pinned.clear();
        b.pinned.resize(n, false);
        // Whether `b.pairs` holds the pairs at the current positions (a pass that
        // found nothing to push moved nothing), so the put-back need not search again.
        let mut settled = false;
        for _pass in 0..contact::MAX_PASSES {
            {
                let kin = &*kin;
                let (search, pairs) = (&mut b.search, &mut b.pairs);
                Self::in_pool(pool, || search.find(&kin.x, &kin.y, 2.0 * r, pairs));
            }
            if b.pairs.list.is_empty() {
                settled = true;
                break;
            }
            b.pushes.clear();
            b.pushes.resize(n, DVec2::ZERO);
            b.hits.clear();
            for i in 0..n {
                if robots[i].halted() || b.pairs.of(i).is_empty() {
                    continue;
                }
                let zi = kin.position(i);
                let mut sum = DVec2::ZERO;
                let mut first = None;
                for &j in b.pairs.of(i) {
                    let j_fixed = robots[j as usize].halted() || b.pinned[j as usize];
                    let push =
                        contact::push_from(zi, kin.position(j as usize), i, j as usize, r, j_fixed);
                    if push != DVec2::ZERO {
                        sum += push;
                        first.get_or_insert(j);
                    }
                }
                if let Some(j) = first {
                    b.pushes[i] = sum;
                    b.hits.push((i, j));
                }
            }
            if b.hits.is_empty() {
                settled = true;
                break;
            }
            for &(i, j) in &b.hits {
                let safe = kin.position(i);
                let mut z = safe + b.pushes[i];
                if p.physics.obstacles.solid() {
                    let near = p.index.near(z);
                    if let Some((q, k)) = contact::push_out(&p.obstacles, near, z, safe, r) {
                        z = q;
                        b.pinned[i] = true;
                        if p.physics.obstacles == ContactModel::Stop && !robots[i].crashed() {
                            robots[i].flags |= CRASHED;
                            stats.crash(Crash {
                                robot: i as u32,
                                step,
                                hit: Hit::Obstacle(k),
                            });
                        }
                    }
                }
                kin.x[i] = z.x;
                kin.y[i] = z.y;
                if stop && !robots[i].crashed() {
                    robots[i].flags |= CRASHED;
                    stats.crash(Crash {
                        robot: i as u32,
                        step,
                        hit: Hit::Robot(j),
                    });
                }
            }
        }
        Self::put_back_unparted(pool, 2.0 * r, settled, kin, b);
    }

    /// The last resort of the robot correction: every robot of a pair the passes left
    /// overlapping by more than [`contact::PUT_BACK_TOL`] goes back to where it was
    /// before this step's move (it stalls for a step), all such robots at once, until
    /// no such pair is left. Where they were, nothing overlapped, so this ends, at worst
    /// with every robot back in place; a wedge of walls that two bodies are pushed into
    /// is where it is needed. `contact` is 2R; with `searched`, `b.pairs` already holds
    /// the pairs within it at the current positions.
    fn put_back_unparted(
        pool: &Option<rayon::ThreadPool>,
        contact: f64,
        searched: bool,
        kin: &mut super::state::Kin,
        b: &mut super::BodyScratch,
    ) {
        let n = kin.x.len();
        if b.before.len() != n {
            return;
        }
        let limit = contact - contact::PUT_BACK_TOL;
        b.put_back.clear();
        b.put_back.resize(n, false);
        let mut searched = searched;
        loop {
            if !std::mem::take(&mut searched) {
                let kin = &*kin;
                let (search, pairs) = (&mut b.search, &mut b.pairs);
                Self::in_pool(pool, || search.find(&kin.x, &kin.y, contact, pairs));
            }
            b.back.clear();
            for (i, j) in b.pairs.edges() {
                if kin.position(i).distance(kin.position(j)) < limit {
                    for k in [i, j] {
                        if !b.put_back[k] && kin.position(k) != b.before[k] {
                            b.back.push(k);
                        }
                    }
                }
            }
            if b.back.is_empty() {
                return;
            }
            for &k in &b.back {
                b.put_back[k] = true;
                (kin.x[k], kin.y[k]) = (b.before[k].x, b.before[k].y);
            }
        }
    }

    /// The separation law's reaction of every robot at the current positions (nothing
    /// when the law is off).
    pub(super) fn separation_turns(&mut self) {
        let Some(spec) = self.p.separation else {
            return;
        };
        let n = self.robot_count();
        let (kin, pool, b) = (&self.kin, &self.pool, &mut self.bodies);
        {
            let (search, pairs) = (&mut b.sep_search, &mut b.sep_pairs);
            Self::in_pool(pool, || search.find(&kin.x, &kin.y, spec.range, pairs));
        }
        b.reactions.clear();
        b.reactions.extend((0..n).map(|i| {
            let others = b.sep_pairs.of(i).iter().map(|&j| kin.position(j as usize));
            super::separation::react(&spec, kin.position(i), kin.heading(i), others)
        }));
    }

    /// Robot i's `quantity` now.
    fn quantity(&self, i: usize, quantity: Quantity) -> f64 {
        match quantity {
            Quantity::X => self.kin.x[i],
            Quantity::Y => self.kin.y[i],
            Quantity::Theta => self.kin.th[i],
            Quantity::V => self.ctl.v(i),
            Quantity::W => self.ctl.w(i),
            Quantity::ThetaC => self.cons.theta_c[i],
            Quantity::VC => self.cons.v_c[i],
            Quantity::RefX => self.cons.ref_x[i],
            Quantity::RefY => self.cons.ref_y[i],
        }
    }

    /// max_i |(z_i − mean z) − (R C_i − mean R C)|², the square of the formation error.
    fn max_deviation2(&self, mz: DVec2, mc: DVec2) -> f64 {
        let n = self.robot_count();
        let frame = TravelFrame::of_formation(self.p.travel, self.mean_theta_c);
        let dev = |start: usize| {
            let mut worst: f64 = 0.0;
            for i in start..(start + CHUNK).min(n) {
                let rc = frame.expected_offset(self.offsets[i]);
                let d = (DVec2::new(self.kin.x[i], self.kin.y[i]) - mz) - (rc - mc);
                worst = worst.max(d.length_squared());
            }
            worst
        };
        if n <= CHUNK {
            dev(0)
        } else {
            // max is exact in any order.
            Self::in_pool(&self.pool, || {
                (0..n)
                    .into_par_iter()
                    .step_by(CHUNK)
                    .map(dev)
                    .reduce(|| 0.0, f64::max)
            })
        }
    }

    /// Step (6): every robot to t + dt with its controls held, and (contact model
    /// `stop` or `slide`) its body against the obstacles.
    pub(super) fn integrate(&mut self) {
        let (p, robots, step, ctl) = (&self.p, &mut self.robots, self.step, &self.ctl);
        let n = robots.len();
        let branch_free = !self.reference_step;
        if !p.physics.obstacles.solid() && !p.faults.noisy() {
            let work = |((_, k), c): ((usize, robot::KinSlices), &CtlBlock)| {
                robot::rotate_chunk(&p.turn, k, branch_free, |i| (c.v[i], c.w[i]));
            };
            if n <= CHUNK {
                self.kin
                    .chunks_mut(CHUNK)
                    .enumerate()
                    .zip(ctl.blocks.iter())
                    .for_each(work);
            } else {
                let kin = &mut self.kin;
                Self::in_pool(&self.pool, || {
                    kin.par_chunks_mut(CHUNK)
                        .zip(ctl.blocks.par_iter())
                        .for_each(work)
                });
            }
            return;
        }
        type Chunk<'a> = (
            ((usize, robot::KinSlices<'a>), &'a mut [Robot]),
            &'a CtlBlock,
        );
        let work = |(((ci, mut k), rs), c): Chunk| {
            for (j, r) in rs.iter_mut().enumerate() {
                move_body(p, (ci * CHUNK + j, step), j, &mut k, r, (c.v[j], c.w[j]));
            }
        };
        if n <= CHUNK {
            self.kin
                .chunks_mut(CHUNK)
                .enumerate()
                .zip(robots.chunks_mut(CHUNK))
                .zip(ctl.blocks.iter())
                .for_each(work);
        } else {
            let kin = &mut self.kin;
            Self::in_pool(&self.pool, || {
                kin.par_chunks_mut(CHUNK)
                    .zip(robots.par_chunks_mut(CHUNK))
                    .zip(ctl.blocks.par_iter())
                    .for_each(work)
            });
        }
    }
}

/// Step (6) for robot `k` of a chunk with its held controls `(v, w)`, then, when
/// obstacles are solid, its body against the obstacles near it ([`contact::push_out`],
/// from where it was); under `stop` a body that touched one crashes. A crashed robot
/// does not move (v = w = 0).
#[inline(always)]
fn move_body(
    p: &Params,
    (i, step): (usize, u64),
    k: usize,
    kin: &mut robot::KinSlices,
    r: &mut Robot,
    (v, w): (f64, f64),
) {
    let safe = DVec2::new(kin.x[k], kin.y[k]);
    robot::advance(
        &p.turn,
        (&mut kin.x[k], &mut kin.y[k], &mut kin.theta[k]),
        (&mut kin.cos[k], &mut kin.sin[k]),
        v,
        w,
    );
    let f = &p.faults;
    if f.noisy() && !r.halted() {
        // Slip: the robot ends off where its controls put it (docs/algorithm.md,
        // "Faults").
        let root_dt = libm::sqrt(p.dt);
        if f.motion_noise > 0.0 {
            kin.x[k] += f.motion_noise * root_dt * f.gauss(step, i, 1);
            kin.y[k] += f.motion_noise * root_dt * f.gauss(step, i, 2);
        }
        if f.heading_noise > 0.0 {
            let th = crate::geometry::wrap_angle(
                kin.theta[k] + f.heading_noise * root_dt * f.gauss(step, i, 3),
            );
            kin.theta[k] = th;
            kin.cos[k] = libm::cos(th);
            kin.sin[k] = libm::sin(th);
        }
    }
    if !p.physics.obstacles.solid() || r.halted() {
        return;
    }
    let z = DVec2::new(kin.x[k], kin.y[k]);
    let near = p.index.near(z);
    if near.is_empty() {
        return;
    }
    if let Some((q, _)) = contact::push_out(&p.obstacles, near, z, safe, p.body_radius) {
        kin.x[k] = q.x;
        kin.y[k] = q.y;
        if p.physics.obstacles == ContactModel::Stop {
            r.flags |= CRASHED | NEW_CRASH;
        }
    }
}

/// Sense, switch modes and decide the controls of robots `first..first + chunk.len()`
/// (first integrating each from t − dt when `s.integrate_first`). A chunk of quiet
/// robots with no obstacle within reach takes [`form_chunk`]; any other the full
/// decision, robot by robot.
fn decide_chunk(
    s: &Shared,
    first: usize,
    kin: robot::KinSlices,
    ctl: &mut CtlBlock,
    chunk: &mut [Robot],
) -> StepTotals {
    let p = s.p;
    let mut kin = kin;
    if s.integrate_first {
        // Each robot's move reads only itself, so moving the whole chunk before deciding
        // any of it gives the same bits as moving and deciding robot by robot.
        if !p.physics.obstacles.solid() && !p.faults.noisy() {
            // The move alone (`move_body` does nothing more here).
            let (v, w) = (&ctl.v, &ctl.w);
            robot::rotate_chunk(&p.turn, kin.reborrow(), s.branch_free, |i| (v[i], w[i]));
        } else {
            for (k, r) in chunk.iter_mut().enumerate() {
                move_body(p, (first + k, s.step), k, &mut kin, r, (ctl.v[k], ctl.w[k]));
            }
        }
    }
    let no_obstacles = p.obstacles.is_empty();
    if s.quiet_ok
        && chunk.iter().enumerate().all(|(k, r)| {
            r.quiet() && (no_obstacles || p.index.near(DVec2::new(kin.x[k], kin.y[k])).is_empty())
        })
    {
        return form_chunk(s, first, &kin, ctl, chunk.len());
    }
    let mut out = StepTotals::default();
    let fixed = formation::travel_frame(p.travel, 0.0);
    let formation_frame = TravelFrame::of_formation(p.travel, s.mean_theta_c);
    for (k, r) in chunk.iter_mut().enumerate() {
        let i = first + k;
        out.new_crashes += usize::from(r.flags & NEW_CRASH != 0);
        let (xs, ys, ths, coss, sins) = (&kin.x, &kin.y, &kin.theta, &kin.cos, &kin.sin);
        let z = DVec2::new(xs[k], ys[k]);
        let u = DVec2::new(coss[k], sins[k]);
        // What the law reads of its own position (position noise, when set).
        let z_law = if p.faults.position_noise > 0.0 {
            let f = &p.faults;
            z + DVec2::new(f.gauss(s.step, i, 4), f.gauss(s.step, i, 5)) * f.position_noise
        } else {
            z
        };
        let th = ths[k];
        let (e, nrm) = match p.travel {
            TravelMode::XAxis => fixed,
            TravelMode::Consensus => formation::travel_frame(p.travel, s.cons.theta_c[i]),
        };
        let law = match s.method_out.get(i) {
            // Another method decided the controls before this pass (`method_controls`).
            Some(&(v, w, target)) => formation::LawOutput {
                slot: target,
                target,
                v,
                w,
            },
            None => formation::control(
                &p.law,
                &LawInput {
                    z: z_law,
                    u,
                    reference: DVec2::new(s.cons.ref_x[i], s.cons.ref_y[i]),
                    speed: s.cons.v_c[i],
                    offset: s.offsets[i],
                    e,
                    n: nrm,
                    t: s.t,
                },
            ),
        };
        (ctl.slot_x[k], ctl.slot_y[k]) = (law.slot.x, law.slot.y);
        (ctl.target_x[k], ctl.target_y[k]) = (law.target.x, law.target.y);
        let near: &[u32] = if no_obstacles { &[] } else { p.index.near(z) };
        let (least, (mut v, mut w)) = if near.is_empty() && r.behaviour == Behaviour::Form {
            // Nothing within reach: nothing sensed, and FORM stays FORM.
            r.sensing = false;
            r.clearance = f64::INFINITY;
            (f64::INFINITY, (law.v, law.w))
        } else {
            sense_and_switch(s, i, (z, u), &law, near, r, &mut out)
        };
        if let Some(&reaction) = s.reactions.get(i) {
            let turn = match reaction {
                Reaction::None => None,
                Reaction::Slow => Some(w),
                Reaction::Turn(Side::Left) => Some(p.law.w_max),
                Reaction::Turn(Side::Right) => Some(-p.law.w_max),
            };
            match turn {
                Some(turn) => {
                    (v, w) = (p.law.v_min, turn);
                    r.flags |= SEPARATING;
                }
                None => r.flags &= !SEPARATING,
            }
        }
        if r.halted() {
            (v, w) = (0.0, 0.0);
        }
        (ctl.v[k], ctl.w[k]) = (v, w);
        // Statistics.
        if s.in_window {
            ctl.sum_abs_theta[k] += th.abs();
            ctl.sum_v[k] += v;
        }
        if s.applied {
            ctl.sum_v_applied[k] += v;
            ctl.sum_abs_w[k] += w.abs();
        }
        out.min_clearance = out.min_clearance.min(least);
        let touch = least < s.touch;
        if touch && !r.touching {
            out.collisions += 1;
        }
        out.touching += usize::from(touch);
        r.touching = touch;
        let rc = formation_frame.expected_offset(s.offsets[i]);
        out.sum_position += z;
        out.sum_offset += rc;
        if out.nonfinite.is_none() {
            out.nonfinite = first_nonfinite(&state_of(s, i, (z, th), (v, w))).map(|q| (i, q));
        }
    }
    out
}

/// Robot i's state quantities in telemetry's order.
#[inline(always)]
fn state_of(
    s: &Shared,
    i: usize,
    (z, th): (DVec2, f64),
    (v, w): (f64, f64),
) -> [(Quantity, f64); 9] {
    [
        (Quantity::X, z.x),
        (Quantity::Y, z.y),
        (Quantity::Theta, th),
        (Quantity::V, v),
        (Quantity::W, w),
        (Quantity::ThetaC, s.cons.theta_c[i]),
        (Quantity::VC, s.cons.v_c[i]),
        (Quantity::RefX, s.cons.ref_x[i]),
        (Quantity::RefY, s.cons.ref_y[i]),
    ]
}

/// The first quantity that is NaN or infinite. One sum tells whether anything is (or
/// overflows together); only then look at which.
#[inline(always)]
fn first_nonfinite(state: &[(Quantity, f64); 9]) -> Option<Quantity> {
    if state.iter().map(|q| q.1).sum::<f64>().is_finite() {
        return None;
    }
    state.iter().find(|q| !q.1.is_finite()).map(|q| q.0)
}

/// The decision of a chunk of `n` quiet robots (FORM, nothing sensed or touched,
/// nothing halted) with no obstacle within reach, under Savkin's law: exactly what
/// [`decide_chunk`]'s robot-by-robot path computes for them, in passes over the
/// chunk's arrays with no branch per robot: the law, the sums, then the chunk's totals
/// (in robot order, as there). The robots' records stay as they are.
fn form_chunk(
    s: &Shared,
    first: usize,
    kin: &robot::KinSlices,
    ctl: &mut CtlBlock,
    n: usize,
) -> StepTotals {
    let p = s.p;
    let end = first + n;
    let (xs, ys, ths) = (&kin.x[..n], &kin.y[..n], &kin.theta[..n]);
    let (coss, sins) = (&kin.cos[..n], &kin.sin[..n]);
    let cons = s.cons;
    let (ref_x, ref_y, v_c) = (
        &cons.ref_x[first..end],
        &cons.ref_y[first..end],
        &cons.v_c[first..end],
    );
    let offsets = &s.offsets[first..end];
    // One pass per travel mode, each with its frame inlined.
    #[inline(always)]
    fn law_pass(
        s: &Shared,
        ctl: &mut CtlBlock,
        (xs, ys, coss, sins): (&[f64], &[f64], &[f64], &[f64]),
        (ref_x, ref_y, v_c, offsets): (&[f64], &[f64], &[f64], &[DVec2]),
        frame: impl Fn(usize) -> (DVec2, DVec2),
    ) {
        for k in 0..xs.len() {
            let (e, nrm) = frame(k);
            let law = formation::control(
                &s.p.law,
                &LawInput {
                    z: DVec2::new(xs[k], ys[k]),
                    u: DVec2::new(coss[k], sins[k]),
                    reference: DVec2::new(ref_x[k], ref_y[k]),
                    speed: v_c[k],
                    offset: offsets[k],
                    e,
                    n: nrm,
                    t: s.t,
                },
            );
            ctl.slot_x[k] = law.slot.x;
            ctl.slot_y[k] = law.slot.y;
            ctl.target_x[k] = law.target.x;
            ctl.target_y[k] = law.target.y;
            ctl.v[k] = law.v;
            ctl.w[k] = law.w;
        }
    }
    let own = (xs, ys, coss, sins);
    let read = (ref_x, ref_y, v_c, offsets);
    match p.travel {
        TravelMode::XAxis => {
            let fixed = formation::travel_frame(p.travel, 0.0);
            law_pass(s, ctl, own, read, |_| fixed);
        }
        TravelMode::Consensus => {
            let theta_c = &cons.theta_c[first..end];
            law_pass(s, ctl, own, read, |k| {
                formation::travel_frame(p.travel, theta_c[k])
            });
        }
    }
    if s.in_window {
        let sums = ctl.sum_abs_theta[..n].iter_mut().zip(&mut ctl.sum_v[..n]);
        for ((a, v_sum), (th, v)) in sums.zip(ths.iter().zip(&ctl.v[..n])) {
            *a += th.abs();
            *v_sum += v;
        }
    }
    if s.applied {
        let sums = ctl.sum_v_applied[..n]
            .iter_mut()
            .zip(&mut ctl.sum_abs_w[..n]);
        for ((v_sum, w_sum), (v, w)) in sums.zip(ctl.v[..n].iter().zip(&ctl.w[..n])) {
            *v_sum += v;
            *w_sum += w.abs();
        }
    }
    let mut out = StepTotals::default();
    let formation_frame = TravelFrame::of_formation(p.travel, s.mean_theta_c);
    let mut finite = true;
    for k in 0..n {
        out.sum_position += DVec2::new(xs[k], ys[k]);
        out.sum_offset += formation_frame.expected_offset(offsets[k]);
        let i = first + k;
        finite &= xs[k].is_finite()
            & ys[k].is_finite()
            & ths[k].is_finite()
            & ctl.v[k].is_finite()
            & ctl.w[k].is_finite()
            & cons.theta_c[i].is_finite()
            & v_c[k].is_finite()
            & ref_x[k].is_finite()
            & ref_y[k].is_finite();
    }
    if !finite {
        out.nonfinite = (0..n).find_map(|k| {
            let z = DVec2::new(xs[k], ys[k]);
            let state = state_of(s, first + k, (z, ths[k]), (ctl.v[k], ctl.w[k]));
            first_nonfinite(&state).map(|q| (first + k, q))
        });
    }
    out
}

/// Robot `i` with obstacles within reach (or leaving AVOID): sense (the nearest
/// boundary, and whether any is in the sensor's view), switch FORM/AVOID, and decide
/// the controls of the mode it is in. Returns its clearance and (v, w). Inlined: as a
/// call it cost 2 % more instructions with 100 obstacles (callgrind, 10^4 robots).
#[inline(always)]
fn sense_and_switch(
    s: &Shared,
    i: usize,
    (z, u): (DVec2, DVec2),
    law: &formation::LawOutput,
    near: &[u32],
    r: &mut Robot,
    out: &mut StepTotals,
) -> (f64, (f64, f64)) {
    let p = s.p;
    let mut seen = false;
    let mut least = f64::INFINITY;
    for &o in near {
        let o = &p.obstacles[o as usize];
        least = least.min(o.clearance(z));
        seen = seen || p.avoid.sensor.sees(z, u, o);
    }
    r.sensing = seen;
    r.clearance = least;
    let (behaviour, entered) = avoidance::switch(
        &p.avoid,
        r.behaviour,
        seen,
        (z, u, law.target),
        near,
        &p.obstacles,
    );
    if entered {
        r.avoid_since = u32::try_from(s.step).unwrap_or(u32::MAX);
    } else if behaviour == Behaviour::Form && r.behaviour != Behaviour::Form {
        let long = s.step.saturating_sub(u64::from(r.avoid_since)) as f64 * p.dt;
        if out.longest_avoid.is_none_or(|(l, _)| long > l) {
            out.longest_avoid = Some((long, i));
        }
    }
    r.behaviour = behaviour;
    out.episodes += usize::from(entered);
    let vw = match behaviour {
        Behaviour::Form => (law.v, law.w),
        Behaviour::Avoid { obstacle, side } => {
            avoidance::avoid_controls(&p.avoid, z, u, side, &p.obstacles[obstacle as usize])
        }
    };
    (least, vw)
}
