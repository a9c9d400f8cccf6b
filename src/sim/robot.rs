//! Unicycle kinematics (docs/algorithm.md, "Robots"): both integrators of the exact
//! zero-order-hold step — the general one with sin/cos, and the fast one for the turn
//! rates the bang-bang laws use (0 and ±w_max), which advances (cos θ, sin θ) by a
//! fixed rotation and calls no trigonometric function.

use crate::geometry::wrap_angle;
use glam::DVec2;

/// A robot's pose and the controls applied to it, SI units (m, rad, m/s, rad/s).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Pose {
    /// Position x, m.
    pub x: f64,
    /// Position y, m.
    pub y: f64,
    /// Heading, radians counter-clockwise from +x, wrapped to (-π, π].
    pub theta: f64,
    /// Forward speed, m/s.
    pub v: f64,
}

/// Integrates ẋ = v cos θ, ẏ = v sin θ, θ̇ = w exactly over `dt` with (v, w) held
/// constant: a circular arc of radius v/w, or a straight segment when w = 0.
pub(crate) fn unicycle_step(
    x: f64,
    y: f64,
    theta: f64,
    v: f64,
    w: f64,
    dt: f64,
) -> (f64, f64, f64) {
    if w != 0.0 {
        let th1 = theta + w * dt;
        let k = v / w;
        let nx = x + k * (libm::sin(th1) - libm::sin(theta));
        let ny = y - k * (libm::cos(th1) - libm::cos(theta));
        (nx, ny, wrap_angle(th1))
    } else {
        (
            x + v * libm::cos(theta) * dt,
            y + v * libm::sin(theta) * dt,
            theta,
        )
    }
}

/// The fixed rotation of the fast integrator: cos and sin of w_max·dt.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Turn {
    pub w_max: f64,
    pub dt: f64,
    cos: f64,
    sin: f64,
}

impl Turn {
    pub fn new(w_max: f64, dt: f64) -> Turn {
        let a = w_max * dt;
        Turn {
            w_max,
            dt,
            cos: libm::cos(a),
            sin: libm::sin(a),
        }
    }
}

/// A chunk of the kinematic state, structure of arrays: position, heading θ and the
/// heading's unit vector (cos θ, sin θ), which the fast step advances by rotation.
pub(crate) struct KinSlices<'a> {
    pub x: &'a mut [f64],
    pub y: &'a mut [f64],
    pub theta: &'a mut [f64],
    pub cos: &'a mut [f64],
    pub sin: &'a mut [f64],
}

impl KinSlices<'_> {
    /// Robot k's position (k within the chunk), as [`super::state::Kin::position`].
    #[inline(always)]
    pub fn position(&self, k: usize) -> DVec2 {
        DVec2::new(self.x[k], self.y[k])
    }

    /// Robot k's unit heading (cos θ, sin θ), as [`super::state::Kin::heading`].
    #[inline(always)]
    pub fn heading(&self, k: usize) -> DVec2 {
        DVec2::new(self.cos[k], self.sin[k])
    }

    /// The same chunk, borrowed again (to hand to [`rotate_chunk`] and keep).
    pub fn reborrow(&mut self) -> KinSlices<'_> {
        KinSlices {
            x: self.x,
            y: self.y,
            theta: self.theta,
            cos: self.cos,
            sin: self.sin,
        }
    }
}

/// The exact step for every robot of a chunk with controls `vw(i)` held over `turn.dt`.
/// Turns of exactly 0 or ±w_max rotate (cos θ, sin θ) by the precomputed rotation and
/// renormalise it; any other turn rate falls back to [`unicycle_step`]. With
/// `branch_free`, a chunk whose turns are all bang-bang takes [`advance_bang`] (the same
/// bits; off only to measure the difference).
pub(crate) fn rotate_chunk(
    turn: &Turn,
    k: KinSlices,
    branch_free: bool,
    vw: impl Fn(usize) -> (f64, f64),
) {
    let n = k.x.len();
    let w_max = turn.w_max;
    if branch_free
        && (0..n).all(|i| {
            let w = vw(i).1;
            (w == 0.0) | (w == w_max) | (w == -w_max)
        })
    {
        // Every turn is bang-bang (the usual case): the same step with no branch on
        // which turn it is (the law's turn is a coin toss for the branch predictor).
        for i in 0..n {
            let (v, w) = vw(i);
            advance_bang(
                turn,
                (&mut k.x[i], &mut k.y[i], &mut k.theta[i]),
                (&mut k.cos[i], &mut k.sin[i]),
                v,
                w,
            );
        }
        return;
    }
    for i in 0..n {
        let (v, w) = vw(i);
        advance(
            turn,
            (&mut k.x[i], &mut k.y[i], &mut k.theta[i]),
            (&mut k.cos[i], &mut k.sin[i]),
            v,
            w,
        );
    }
}

/// One robot's exact step ([`rotate_chunk`]): position and heading, and the heading's
/// unit vector, with (v, w) held over `turn.dt`.
#[inline(always)]
pub(crate) fn advance(
    turn: &Turn,
    (x, y, th): (&mut f64, &mut f64, &mut f64),
    (c, s): (&mut f64, &mut f64),
    v: f64,
    w: f64,
) {
    let (cd, sd, dt, w_max) = (turn.cos, turn.sin, turn.dt, turn.w_max);
    if w == 0.0 {
        *x += v * *c * dt;
        *y += v * *s * dt;
    } else if w == w_max || w == -w_max {
        let sd = sd * 1.0_f64.copysign(w);
        let nc = *c * cd - *s * sd;
        let ns = *s * cd + *c * sd;
        let k = v / w;
        *x += k * (ns - *s);
        *y -= k * (nc - *c);
        // Back to unit length: the rotation keeps |(c, s)| within rounding of 1, where
        // one Newton step for 1/√q, (3 − q)/2, is exact to rounding; no sqrt, no divide.
        let inv = 1.5 - 0.5 * (nc * nc + ns * ns);
        *c = nc * inv;
        *s = ns * inv;
        *th = wrap_angle(*th + w * dt);
    } else {
        let (nx, ny, nth) = unicycle_step(*x, *y, *th, v, w, dt);
        *x = nx;
        *y = ny;
        *th = nth;
        *c = libm::cos(nth);
        *s = libm::sin(nth);
    }
}

/// [`advance`] for a turn rate of exactly 0 or ±w_max, computed without a branch on
/// which: both results are formed and one is kept, bit for bit what [`advance`] gives.
#[inline(always)]
fn advance_bang(
    turn: &Turn,
    (x, y, th): (&mut f64, &mut f64, &mut f64),
    (c, s): (&mut f64, &mut f64),
    v: f64,
    w: f64,
) {
    let (cd, dt) = (turn.cos, turn.dt);
    let turning = w != 0.0;
    // Straight: as `advance` with w = 0.
    let (sx, sy) = (*x + v * *c * dt, *y + v * *s * dt);
    // Turning at ±w_max: as `advance` (k is not finite when w = 0, and is not kept).
    let sd = turn.sin * 1.0_f64.copysign(w);
    let nc = *c * cd - *s * sd;
    let ns = *s * cd + *c * sd;
    let k = v / w;
    let (tx, ty) = (*x + k * (ns - *s), *y - k * (nc - *c));
    let inv = 1.5 - 0.5 * (nc * nc + ns * ns);
    let a = *th + w * dt;
    let wrapped = if a > -std::f64::consts::PI && a <= std::f64::consts::PI {
        a
    } else {
        wrap_angle(a)
    };
    *x = if turning { tx } else { sx };
    *y = if turning { ty } else { sy };
    *c = if turning { nc * inv } else { *c };
    *s = if turning { ns * inv } else { *s };
    *th = if turning { wrapped } else { *th };
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn constant_turn_stays_on_the_analytic_arc() {
        // Start at the origin heading +x, v = 1, w = 0.5: the arc's centre is (0, 2),
        // radius 2. After any number of steps the robot lies on that circle and its
        // heading equals w·t exactly as the analytic solution says.
        let (v, w, dt) = (1.0, 0.5, 0.01);
        let (mut x, mut y, mut th) = (0.0, 0.0, 0.0);
        for k in 1..=400 {
            (x, y, th) = unicycle_step(x, y, th, v, w, dt);
            let t = k as f64 * dt;
            let (ax, ay) = (2.0 * libm::sin(w * t), 2.0 - 2.0 * libm::cos(w * t));
            assert!((x - ax).abs() < 1e-12 && (y - ay).abs() < 1e-12, "step {k}");
            assert!((th - wrap_angle(w * t)).abs() < 1e-12);
        }
        // A full revolution (t = 4π) returns to the start: no Euler drift.
        let steps = (4.0 * PI / dt) as usize;
        let (mut x, mut y, mut th) = (0.0, 0.0, 0.0);
        for _ in 0..steps {
            (x, y, th) = unicycle_step(x, y, th, v, w, dt);
        }
        let rest = 4.0 * PI - steps as f64 * dt;
        (x, y, _) = unicycle_step(x, y, th, v, w, rest);
        assert!(x.abs() < 1e-9 && y.abs() < 1e-9, "({x}, {y})");
    }

    #[test]
    fn straight_step() {
        let (x, y, th) = unicycle_step(1.0, 2.0, PI / 2.0, 2.0, 0.0, 0.5);
        assert!((x - 1.0).abs() < 1e-15 && (y - 3.0).abs() < 1e-15);
        assert_eq!(th, PI / 2.0);
    }

    #[test]
    fn rotation_step_matches_the_trigonometric_step() {
        // The fixed-rotation integrator against unicycle_step over 5000 steps of
        // bang-bang turning: the same trajectory to rounding.
        let turn = Turn::new(2.0, 0.01);
        let (mut x, mut y, mut th, mut c, mut s) =
            ([0.3], [-0.2], [1.0], [libm::cos(1.0)], [libm::sin(1.0)]);
        let (mut rx, mut ry, mut rth) = (0.3, -0.2, 1.0);
        for k in 0..5000u32 {
            let w =
                [2.0, -2.0, 0.0, 2.0, 2.0][(k % 5) as usize] * if k % 7 == 0 { -1.0 } else { 1.0 };
            let v = if k % 3 == 0 { 1.5 } else { 0.2 };
            let kin = KinSlices {
                x: &mut x,
                y: &mut y,
                theta: &mut th,
                cos: &mut c,
                sin: &mut s,
            };
            rotate_chunk(&turn, kin, k % 2 == 0, |_| (v, w));
            (rx, ry, rth) = unicycle_step(rx, ry, rth, v, w, 0.01);
        }
        assert!(
            (x[0] - rx).abs() < 1e-9 && (y[0] - ry).abs() < 1e-9,
            "({}, {}) vs ({rx}, {ry})",
            x[0],
            y[0]
        );
        assert!((wrap_angle(th[0] - rth)).abs() < 1e-9);
        assert!((c[0] - libm::cos(th[0])).abs() < 1e-9 && (s[0] - libm::sin(th[0])).abs() < 1e-9);
    }

    #[test]
    fn the_branch_free_bang_step_is_the_step_bit_for_bit() {
        // Every turn of 0 and ±w_max from headings all round the circle (crossing ±π
        // included), speeds of both laws and zero: the same bits as `advance`.
        let turn = Turn::new(2.0, 0.01);
        for k in 0..2000u32 {
            let th0 = -PI + (k as f64) * (2.0 * PI / 1999.0);
            for w in [0.0, 2.0, -2.0] {
                for v in [1.5, 0.2, 0.0] {
                    let mut a = (0.3 + k as f64, -7.0, th0, libm::cos(th0), libm::sin(th0));
                    let mut b = a;
                    advance(
                        &turn,
                        (&mut a.0, &mut a.1, &mut a.2),
                        (&mut a.3, &mut a.4),
                        v,
                        w,
                    );
                    advance_bang(
                        &turn,
                        (&mut b.0, &mut b.1, &mut b.2),
                        (&mut b.3, &mut b.4),
                        v,
                        w,
                    );
                    let bits =
                        |t: (f64, f64, f64, f64, f64)| [t.0, t.1, t.2, t.3, t.4].map(f64::to_bits);
                    assert_eq!(bits(a), bits(b), "θ = {th0}, v = {v}, w = {w}");
                }
            }
        }
    }

    #[test]
    fn heading_wraps_past_pi() {
        let (_, _, th) = unicycle_step(0.0, 0.0, PI - 0.01, 1.0, 2.0, 0.01);
        assert!((th - (-PI + 0.01)).abs() < 1e-12);
    }
}
