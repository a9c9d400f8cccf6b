//! One chunk's decision (docs/algorithm.md, "Order of one step", steps (2)–(5)):
//! sense, switch modes and decide every robot's (v, w), gathering the chunk's
//! statistics. A chunk of quiet robots takes branch-free passes over its arrays
//! ([`form_chunk`]); any other the full decision, robot by robot ([`decide_chunk`]).
//! `step.rs` runs the chunks and combines their totals in order.

use super::avoidance::{self, Behaviour};
use super::consensus::Consensus;
use super::contact::{self, ContactModel};
use super::formation::{self, LawInput, TravelFrame};
use super::robot;
use super::separation::{Reaction, Side};
use super::state::{CtlBlock, Quantity, Robot, StepTotals, CRASHED, NEW_CRASH, SEPARATING};
use super::{Params, TravelMode};
use glam::DVec2;

/// What every chunk of a decision reads.
pub(super) struct Shared<'a> {
    pub(super) p: &'a Params,
    /// Whether each robot is first integrated from t − dt with its held controls (step
    /// (6) of the previous step, fused into this pass when no talk lies between).
    pub(super) integrate_first: bool,
    pub(super) cons: &'a Consensus,
    pub(super) offsets: &'a [DVec2],
    /// The heading of the frame of travel of the formation error (mean θ̃).
    pub(super) mean_theta_c: f64,
    pub(super) t: f64,
    pub(super) step: u64,
    /// Whether this sample counts towards the last-5-s means.
    pub(super) in_window: bool,
    /// Whether this sample's controls will be applied (every sample but the last).
    pub(super) applied: bool,
    /// Each robot's separation reaction (empty when the law is off).
    pub(super) reactions: &'a [Reaction],
    /// Each robot's (v, w, target) from a method other than Savkin's (empty for it).
    pub(super) method_out: &'a [(f64, f64, DVec2)],
    /// Distances within this of an obstacle's boundary count as a touch: R, and R plus
    /// [`contact::TOUCH_TOL`] where bodies rest on boundaries.
    pub(super) touch: f64,
    /// Whether the branch-free passes are used at all (not [`super::Sim::set_reference_step`]):
    /// the move of a chunk whose turns are all bang-bang.
    pub(super) branch_free: bool,
    /// Whether, besides, a chunk of quiet robots ([`Robot::quiet`]) with no obstacle
    /// within reach may take the branch-free law ([`form_chunk`]): Savkin's law, no
    /// separation law, no position noise.
    pub(super) quiet_ok: bool,
}

/// Step (6) for robot `k` of a chunk with its held controls `(v, w)`, then, when
/// obstacles are solid, its body against the obstacles near it ([`contact::push_out`],
/// from where it was); under `stop` a body that touched one crashes. A crashed robot
/// does not move (v = w = 0).
#[inline(always)]
pub(super) fn move_body(
    p: &Params,
    (i, step): (usize, u64),
    k: usize,
    kin: &mut robot::KinSlices,
    r: &mut Robot,
    (v, w): (f64, f64),
) {
    let safe = kin.position(k);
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
    let z = kin.position(k);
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
pub(super) fn decide_chunk(
    s: &Shared,
    first: usize,
    kin: robot::KinSlices,
    ctl: &mut CtlBlock,
    chunk: &mut [Robot],
) -> StepTotals {
    let p = s.p;
    let mut kin = kin;
    if s.integrate_first {
        integrate_chunk(s, first, &mut kin, ctl, chunk);
    }
    let no_obstacles = p.obstacles.is_empty();
    if s.quiet_ok
        && chunk
            .iter()
            .enumerate()
            .all(|(k, r)| r.quiet() && (no_obstacles || p.index.near(kin.position(k)).is_empty()))
    {
        return form_chunk(s, first, &kin, ctl, chunk.len());
    }
    let mut out = StepTotals::default();
    let formation_frame = TravelFrame::of_formation(p.travel, s.mean_theta_c);
    for (k, r) in chunk.iter_mut().enumerate() {
        let i = first + k;
        out.new_crashes += usize::from(r.flags & NEW_CRASH != 0);
        let z = kin.position(k);
        let u = kin.heading(k);
        let th = kin.theta[k];
        let law = law_of(s, i, z, u);
        (ctl.slot_x[k], ctl.slot_y[k]) = (law.slot.x, law.slot.y);
        (ctl.target_x[k], ctl.target_y[k]) = (law.target.x, law.target.y);
        let near: &[u32] = if no_obstacles { &[] } else { p.index.near(z) };
        let (least, vw) = if near.is_empty() && r.behaviour == Behaviour::Form {
            // Nothing within reach: nothing sensed, and FORM stays FORM.
            r.sensing = false;
            r.clearance = f64::INFINITY;
            (f64::INFINITY, (law.v, law.w))
        } else {
            sense_and_switch(s, i, (z, u), &law, near, r, &mut out)
        };
        let (v, w) = react(s, i, r, vw);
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

/// Moves every robot of a chunk from t − dt with its held controls (step (6) of the
/// step before). Each robot's move reads only itself, so moving the whole chunk before
/// deciding any of it gives the same bits as moving and deciding robot by robot.
#[inline(always)]
fn integrate_chunk(
    s: &Shared,
    first: usize,
    kin: &mut robot::KinSlices,
    ctl: &CtlBlock,
    chunk: &mut [Robot],
) {
    let p = s.p;
    if !p.physics.obstacles.solid() && !p.faults.noisy() {
        // The move alone (`move_body` does nothing more here).
        let (v, w) = (&ctl.v, &ctl.w);
        robot::rotate_chunk(&p.turn, kin.reborrow(), s.branch_free, |i| (v[i], w[i]));
    } else {
        for (k, r) in chunk.iter_mut().enumerate() {
            move_body(p, (first + k, s.step), k, kin, r, (ctl.v[k], ctl.w[k]));
        }
    }
}

/// Robot `i`'s formation law at position `z`, heading `u`: Savkin's law (reading its
/// position through the position noise, when set), or the controls another method
/// decided before this pass (`method_controls`).
#[inline(always)]
fn law_of(s: &Shared, i: usize, z: DVec2, u: DVec2) -> formation::LawOutput {
    let p = s.p;
    if let Some(&(v, w, target)) = s.method_out.get(i) {
        return formation::LawOutput {
            slot: target,
            target,
            v,
            w,
        };
    }
    // What the law reads of its own position (position noise, when set).
    let z_law = if p.faults.position_noise > 0.0 {
        let f = &p.faults;
        z + DVec2::new(f.gauss(s.step, i, 4), f.gauss(s.step, i, 5)) * f.position_noise
    } else {
        z
    };
    let theta_c = match p.travel {
        TravelMode::XAxis => 0.0,
        TravelMode::Consensus => s.cons.theta_c[i],
    };
    let (e, nrm) = formation::travel_frame(p.travel, theta_c);
    formation::control(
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
    )
}

/// Robot `i`'s controls after its separation reaction (when the law is on: slow, or
/// turn away at full rate, at v_min) and its halt (a halted robot stands still).
#[inline(always)]
fn react(s: &Shared, i: usize, r: &mut Robot, (mut v, mut w): (f64, f64)) -> (f64, f64) {
    let p = s.p;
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
    (v, w)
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

/// [`form_chunk`]'s law over a chunk's arrays (`own`: positions and headings; `read`:
/// the consensus references, speeds and offsets), each robot's frame of travel from
/// `frame`: slot, target and (v, w) into `ctl`.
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
