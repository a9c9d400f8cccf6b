//! The decentralised formation control law with the fictitious target
//! (docs/algorithm.md, "Formation control law"; the review's eqs. 6–9).

use crate::geometry::unit;
use glam::DVec2;

/// Which way the formation travels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TravelMode {
    /// Along +x, as in the review's theorem (headings → 0).
    XAxis,
    /// Along each robot's consensus heading θ̃_i (an extension).
    Consensus,
}

/// The frame of travel: along-track unit `e` and cross-track unit `n` (n = e rotated +90°).
pub(crate) fn travel_frame(mode: TravelMode, consensus_heading: f64) -> (DVec2, DVec2) {
    match mode {
        TravelMode::XAxis => (DVec2::new(1.0, 0.0), DVec2::new(0.0, 1.0)),
        TravelMode::Consensus => {
            let e = unit(consensus_heading);
            (e, e.perp())
        }
    }
}

/// The frame of travel in which the configuration vector C is laid out when the
/// formation as a whole is judged: the formation error, the expected pair offsets of
/// the summary and the plots' reference lines. One choice of heading everywhere: the
/// mean over robots of θ̃_i at that sample (with `x_axis` travel the frame is fixed and
/// the heading does not matter). Each robot's own law uses its own θ̃_i instead.
#[derive(Clone, Copy, Debug)]
pub(crate) struct TravelFrame {
    pub e: DVec2,
    pub n: DVec2,
}

impl TravelFrame {
    pub(crate) fn of_formation(mode: TravelMode, mean_theta_c: f64) -> TravelFrame {
        let (e, n) = travel_frame(mode, mean_theta_c);
        TravelFrame { e, n }
    }

    /// R C_i: slot offset `c` = (X_i, Y_i) expressed in the world.
    pub(crate) fn expected_offset(&self, c: DVec2) -> DVec2 {
        self.e * c.x + self.n * c.y
    }
}

/// Inputs of the law for one robot at time t.
#[derive(Clone, Copy, Debug)]
pub struct LawInput {
    /// Position z_i = (x_i, y_i), m.
    pub z: DVec2,
    /// Heading as a unit vector (cos θ, sin θ).
    pub u: DVec2,
    /// Reference point (X̃_i, Ỹ_i).
    pub reference: DVec2,
    /// Consensus speed ṽ_i.
    pub speed: f64,
    /// Slot offset C_i = (X_i, Y_i) in the frame of travel.
    pub offset: DVec2,
    /// Along-track unit vector e of the frame of travel.
    pub e: DVec2,
    /// Cross-track unit vector n (e turned +90°).
    pub n: DVec2,
    /// Time since the start of the run, s.
    pub t: f64,
}

/// What the law decides for one robot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LawOutput {
    /// The robot's slot in the world: reference point + C_i, travelling at ṽ.
    pub slot: DVec2,
    /// The fictitious target g_i.
    pub target: DVec2,
    /// Forward speed: V_M behind or level with the slot, V_m ahead of it, m/s.
    pub v: f64,
    /// Turn rate w_max · F (F ∈ {−1, 0, +1}), rad/s.
    pub w: f64,
}

/// Limits and lookahead: V_M, V_m, w_max, c.
#[derive(Clone, Copy, Debug)]
pub struct LawParams {
    /// V_M, top speed, m/s.
    pub v_max: f64,
    /// V_m, least speed, m/s.
    pub v_min: f64,
    /// w_max, largest turn rate, rad/s.
    pub w_max: f64,
    /// c, the fictitious target's lookahead, m.
    pub lookahead: f64,
}

/// Eqs. 6–9: robots behind their slot run at V_M towards a target c ahead of the slot;
/// robots ahead of it crawl at V_m towards a target c ahead of themselves on the slot's
/// cross-track line.
#[inline]
pub fn control(p: &LawParams, inp: &LawInput) -> LawOutput {
    let along = inp.z.dot(inp.e);
    let ref_along = inp.reference.dot(inp.e);
    let ref_cross = inp.reference.dot(inp.n);
    let h = ref_along + inp.offset.x + inp.t * inp.speed;
    let cross = ref_cross + inp.offset.y;
    let behind = along <= h;
    let target_along = if behind {
        h + p.lookahead
    } else {
        along + p.lookahead
    };
    let target = inp.e * target_along + inp.n * cross;
    let slot = inp.e * h + inp.n * cross;
    let v = if behind { p.v_max } else { p.v_min };
    let w = p.w_max * turn_sign(inp.u, target - inp.z);
    LawOutput { slot, target, v, w }
}

/// F: the sign of the angle from the heading `u` (a unit vector) to `d`: +1
/// counter-clockwise, −1 clockwise, 0 when aligned; +1 when `d` points exactly
/// backwards (turn rather than stall).
#[inline]
pub(crate) fn turn_sign(u: DVec2, d: DVec2) -> f64 {
    let cr = u.perp_dot(d);
    // Branch-free (the sign of a bang-bang law is a coin toss for the branch
    // predictor): +1, −1, or the backwards tie; NaN gives 0 as the comparisons do.
    let sign = i32::from(cr > 0.0) - i32::from(cr < 0.0);
    let backwards = i32::from(cr == 0.0 && u.dot(d) < 0.0);
    f64::from(sign + backwards)
}

#[cfg(test)]
mod tests {
    use super::*;

    const P: LawParams = LawParams {
        v_max: 1.5,
        v_min: 0.2,
        w_max: 2.0,
        lookahead: 1.5,
    };

    fn input(z: DVec2, theta: f64) -> LawInput {
        let (e, n) = travel_frame(TravelMode::XAxis, 0.0);
        LawInput {
            z,
            u: unit(theta),
            reference: DVec2::new(1.0, 2.0),
            speed: 0.5,
            offset: DVec2::new(-0.5, 0.5),
            e,
            n,
            t: 2.0,
        }
    }

    #[test]
    fn behind_the_slot_runs_fast_to_a_target_ahead_of_the_slot() {
        // h = 1 − 0.5 + 2·0.5 = 1.5; cross = 2.5.
        let out = control(&P, &input(DVec2::new(0.0, 0.0), 0.0));
        assert_eq!(out.slot, DVec2::new(1.5, 2.5));
        assert_eq!(out.target, DVec2::new(3.0, 2.5));
        assert_eq!(out.v, 1.5);
        assert_eq!(out.w, 2.0); // target is up-left of +x: turn counter-clockwise
    }

    #[test]
    fn ahead_of_the_slot_crawls_to_a_target_ahead_of_itself() {
        let out = control(&P, &input(DVec2::new(4.0, 3.0), 0.0));
        assert_eq!(out.target, DVec2::new(5.5, 2.5));
        assert_eq!(out.v, 0.2);
        assert_eq!(out.w, -2.0);
    }

    #[test]
    fn turn_sign_cases() {
        assert_eq!(turn_sign(DVec2::new(1.0, 0.0), DVec2::new(1.0, 0.0)), 0.0);
        assert_eq!(turn_sign(DVec2::new(1.0, 0.0), DVec2::new(-1.0, 0.0)), 1.0);
        assert_eq!(turn_sign(DVec2::new(1.0, 0.0), DVec2::new(1.0, -0.1)), -1.0);
        assert_eq!(turn_sign(DVec2::new(1.0, 0.0), DVec2::new(0.0, 0.0)), 0.0);
    }

    #[test]
    fn consensus_frame_rotates_slots() {
        let (e, n) = travel_frame(TravelMode::Consensus, std::f64::consts::FRAC_PI_2);
        assert!((e - DVec2::new(0.0, 1.0)).length() < 1e-15);
        assert!((n - DVec2::new(-1.0, 0.0)).length() < 1e-15);
    }
}
