//! One step of the core (docs/algorithm.md, "Order of one step"), chunk by chunk:
//! sense, switch modes, decide every robot's (v, w) and gather statistics (each
//! chunk's decision is `chunk.rs`'s); then resolve the bodies' contacts and
//! integrate. Chunks are fixed in size and combined in order, so every thread count
//! gives the same bits.

use rayon::prelude::*;

use super::chunk::{decide_chunk, move_body, Shared};
use super::contact::{self, ContactModel, Crash, Hit};
use super::formation::TravelFrame;
use super::robot;
use super::state::{CtlBlock, NonFinite, Quantity, Robot, CRASHED, NEW_CRASH};
use super::{Sim, CHUNK, PAIRS_EVERY_STEP_MAX};
use glam::DVec2;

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
            kin.par_chunks_mut(CHUNK)
                .zip(robots.par_chunks_mut(CHUNK))
                .zip(ctl.blocks.par_iter_mut())
                .map(work)
                .collect_into_vec(&mut totals);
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
        let (p, step) = (&self.p, self.step);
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
            b.search.find(&kin.x, &kin.y, 2.0 * r, &mut b.pairs);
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
        Self::put_back_unparted(2.0 * r, settled, kin, b);
    }

    /// The last resort of the robot correction: every robot of a pair the passes left
    /// overlapping by more than [`contact::PUT_BACK_TOL`] goes back to where it was
    /// before this step's move (it stalls for a step), all such robots at once, until
    /// no such pair is left. Where they were, nothing overlapped, so this ends, at worst
    /// with every robot back in place; a wedge of walls that two bodies are pushed into
    /// is where it is needed. `contact` is 2R; with `searched`, `b.pairs` already holds
    /// the pairs within it at the current positions.
    fn put_back_unparted(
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
                b.search.find(&kin.x, &kin.y, contact, &mut b.pairs);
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
        let (kin, b) = (&self.kin, &mut self.bodies);
        b.sep_search
            .find(&kin.x, &kin.y, spec.range, &mut b.sep_pairs);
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
            (0..n)
                .into_par_iter()
                .step_by(CHUNK)
                .map(dev)
                .reduce(|| 0.0, f64::max)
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
                self.kin
                    .par_chunks_mut(CHUNK)
                    .zip(ctl.blocks.par_iter())
                    .for_each(work);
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
            self.kin
                .par_chunks_mut(CHUNK)
                .zip(robots.par_chunks_mut(CHUNK))
                .zip(ctl.blocks.par_iter())
                .for_each(work);
        }
    }
}
