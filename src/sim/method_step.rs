//! The parts of a step that the other formation methods and the faults add
//! (docs/algorithm.md, "Other formation methods" and "Faults"): a robot failing on
//! time, the messages each robot hears at a talk, the controls of leader–follower and
//! displacement robots, and the formation error over the robots still working.

use glam::DVec2;

use super::formation::TravelFrame;
use super::methods::{self, LeaderState, Method};
use super::state::FAILED;
use super::{Sim, CHUNK};

impl Sim {
    /// Fails the robot `[faults]` names once its time has come (from that sample on
    /// it neither moves nor talks; as a body it stays).
    pub(super) fn fail_if_due(&mut self) {
        if let Some((i, step)) = self.p.faults.fail {
            if self.step == step && self.robots[i].flags & FAILED == 0 {
                self.robots[i].flags |= FAILED;
                self.stats.failed(i, self.step);
            }
        }
    }

    /// The neighbours each robot hears at this talk: the r_c neighbours less failed
    /// robots (which neither send nor receive) and lost messages. Returns false, and
    /// builds nothing, when no fault is set: then every neighbour is heard.
    pub(super) fn hear(&mut self) -> bool {
        let f = self.p.faults;
        if !f.drops_messages() {
            return false;
        }
        let talk = self.methods.talks;
        let n = self.robot_count();
        let heard = &mut self.methods.heard;
        heard.start.clear();
        heard.list.clear();
        heard.start.push(0);
        let mut lost = 0;
        for i in 0..n {
            if self.robots[i].flags & FAILED == 0 {
                for &j in self.nb.of(i) {
                    if self.robots[j as usize].flags & FAILED != 0 {
                        continue;
                    }
                    if f.lost(talk, i as u32, j) {
                        lost += 1;
                    } else {
                        heard.list.push(j);
                    }
                }
            }
            heard.start.push(heard.list.len());
        }
        self.methods.lost += lost;
        true
    }

    /// The controls and target of every robot under leader–follower or displacement
    /// (nothing for Savkin's law, whose controls `decide` computes itself). Reads every
    /// robot's current pose, so it runs after the move and before the decision.
    pub(super) fn method_controls(&mut self) {
        if self.p.method == Method::Savkin {
            return;
        }
        let frame = TravelFrame::of_formation(self.p.travel, self.mean_theta_c);
        let mut out = std::mem::take(&mut self.methods.out);
        out.clear();
        match self.p.method {
            Method::Savkin => {}
            Method::LeaderFollower { leader, speed } => {
                self.leader_follower_controls(leader, speed, &frame, &mut out)
            }
            Method::Displacement => self.displacement_controls(&frame, &mut out),
        }
        self.methods.out = out;
    }

    /// [`Self::method_controls`] under leader–follower: the chain's leader steers along
    /// the frame of travel; each follower follows its leader as last sensed.
    fn leader_follower_controls(
        &mut self,
        leader: usize,
        speed: f64,
        frame: &TravelFrame,
        out: &mut Vec<(f64, f64, DVec2)>,
    ) {
        let n = self.robot_count();
        let t = self.time();
        let c = self.p.point;
        if self.methods.memory.len() != n {
            // At the start every follower is told its leader's pose and speed
            // (the set-up briefing); from then on it only knows what it senses.
            self.methods.memory = (0..n)
                .map(|i| {
                    methods::chain_leader(i, leader).map(|l| {
                        let state = LeaderState {
                            z: self.position(l),
                            u: self.heading(l),
                            v: self.ctl.v(l),
                            w: 0.0,
                        };
                        (state, t)
                    })
                })
                .collect();
        }
        for i in 0..n {
            let (z, u) = (self.sensed_position(i), self.heading(i));
            let Some(l) = methods::chain_leader(i, leader) else {
                // The leader: along the frame of travel at its fixed speed,
                // turning at w = k·(angle to the frame's axis), clamped: a
                // smooth turn, since its followers feed its w forward.
                let target = z + frame.e * self.p.law.lookahead;
                let w =
                    (c.gain * crate::geometry::signed_angle(u, frame.e)).clamp(-c.w_max, c.w_max);
                out.push((speed.clamp(c.v_min, c.v_max), w, target));
                continue;
            };
            // The leader is sensed when within r_c (its pose and motion now);
            // out of range, it is assumed to move as the whole formation does
            // (along the frame of travel at the leader's speed) from where it
            // was last sensed.
            let lz = self.position(l);
            if lz.distance(z) <= self.p.comm_range {
                let state = LeaderState {
                    z: lz,
                    u: self.heading(l),
                    v: self.ctl.v(l),
                    w: self.ctl.w(l),
                };
                self.methods.memory[i] = Some((state, t));
            }
            match self.methods.memory[i] {
                Some((s, at)) => {
                    let guess = if at == t {
                        s
                    } else {
                        LeaderState {
                            z: s.z + frame.e * (speed * (t - at)),
                            u: frame.e,
                            v: speed,
                            w: 0.0,
                        }
                    };
                    let rel = self.offsets[i] - self.offsets[l];
                    let (v, w, target) = methods::follow(&c, z, u, rel, &guess);
                    out.push((v, w, target));
                }
                None => {
                    // Never sensed: along the frame of travel at V_m.
                    let target = z + frame.e * self.p.law.lookahead;
                    let w = self.p.law.w_max * super::formation::turn_sign(u, target - z);
                    out.push((c.v_min, w, target));
                }
            }
        }
    }

    /// [`Self::method_controls`] under displacement: each robot's control from its
    /// neighbours' positions against the formation's offsets.
    fn displacement_controls(&self, frame: &TravelFrame, out: &mut Vec<(f64, f64, DVec2)>) {
        let n = self.robot_count();
        let c = self.p.point;
        let heard = self.p.faults.drops_messages();
        for i in 0..n {
            let (z, u) = (self.sensed_position(i), self.heading(i));
            let nb = if heard && self.methods.talks > 0 {
                self.methods.heard.of(i)
            } else {
                self.nb.of(i)
            };
            let ci = frame.expected_offset(self.offsets[i]);
            let others = nb.iter().map(|&j| {
                let j = j as usize;
                (self.position(j), frame.expected_offset(self.offsets[j]))
            });
            let drift = frame.e * self.cons.v_c[i];
            out.push(methods::displace(&c, z, u, ci, others, drift));
        }
    }

    /// Robot `i`'s position as its own law reads it: with `faults.position_noise`, off
    /// by a fresh Gaussian per axis (the same draw Savkin's law takes in `decide`).
    fn sensed_position(&self, i: usize) -> DVec2 {
        let f = &self.p.faults;
        let z = self.position(i);
        if f.position_noise > 0.0 {
            z + DVec2::new(f.gauss(self.step, i, 4), f.gauss(self.step, i, 5)) * f.position_noise
        } else {
            z
        }
    }

    /// The mean position of the robots that have not failed (all robots' mean when
    /// none has).
    pub(super) fn survivor_centroid(&self) -> DVec2 {
        let (mut sum, mut k) = (DVec2::ZERO, 0usize);
        for i in 0..self.robot_count() {
            if self.robots[i].flags & FAILED == 0 {
                sum += self.position(i);
                k += 1;
            }
        }
        sum / k.max(1) as f64
    }

    /// The squared formation error over the robots that have not failed: the same
    /// formula as `max_deviation2`, its means taken over those robots only.
    pub(super) fn survivor_deviation2(&self) -> f64 {
        let frame = TravelFrame::of_formation(self.p.travel, self.mean_theta_c);
        let alive = |i: &usize| self.robots[*i].flags & FAILED == 0;
        let n = self.robot_count();
        let (mut sz, mut sc, mut k) = (DVec2::ZERO, DVec2::ZERO, 0usize);
        for start in (0..n).step_by(CHUNK) {
            for i in (start..(start + CHUNK).min(n)).filter(alive) {
                sz += self.position(i);
                sc += frame.expected_offset(self.offsets[i]);
                k += 1;
            }
        }
        let k = k.max(1) as f64;
        let (mz, mc) = (sz / k, sc / k);
        (0..n)
            .filter(alive)
            .map(|i| {
                let rc = frame.expected_offset(self.offsets[i]);
                ((self.position(i) - mz) - (rc - mc)).length_squared()
            })
            .fold(0.0, f64::max)
    }
}
