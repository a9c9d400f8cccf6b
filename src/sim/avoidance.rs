//! Obstacle avoidance (docs/algorithm.md, "Obstacle avoidance"): the FORM/AVOID state
//! machine of each robot and the two boundary-following laws that drive it in AVOID.

use super::sensor::SensorSpec;
use crate::frame::{AvoidAim, Mode};
use crate::geometry::{signed_angle, unit};
use crate::obstacle::Shape;
use glam::DVec2;

/// Which avoidance law drives a robot in AVOID.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AvoidLaw {
    /// Sliding-mode boundary follower (Matveev, Teimoori, Savkin 2011): the default.
    Sliding,
    /// The review's eqs. 10–12: steer the nearest sensed boundary crossing to φ_o.
    Angle,
}

/// Parameters of the avoidance behaviour.
#[derive(Clone, Copy, Debug)]
pub(crate) struct AvoidParams {
    pub law: AvoidLaw,
    /// d_o, the stand-off distance, m.
    pub standoff: f64,
    /// γ, 1/s.
    pub gain: f64,
    /// δ, m.
    pub saturation: f64,
    pub v_max: f64,
    pub w_max: f64,
    pub sensor: SensorSpec,
}

/// The side s of an avoidance manoeuvre, kept for the whole AVOID episode.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Side {
    /// s = +1: the obstacle is left of the heading; the robot circles it
    /// counter-clockwise.
    Left,
    /// s = −1: the obstacle is right of (or straight ahead of) the heading; clockwise.
    Right,
}

impl Side {
    /// s as a number, ±1.
    pub(crate) fn sign(self) -> f64 {
        match self {
            Side::Left => 1.0,
            Side::Right => -1.0,
        }
    }
}

/// A robot's behaviour: forming, or avoiding one obstacle on one side.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Behaviour {
    Form,
    Avoid {
        /// Index of the obstacle being avoided.
        obstacle: u32,
        side: Side,
    },
}

impl Behaviour {
    pub fn mode(self) -> Mode {
        match self {
            Behaviour::Form => Mode::Form,
            Behaviour::Avoid { .. } => Mode::Avoid,
        }
    }
}

/// One robot's step of the state machine: from FORM it enters AVOID for the nearest
/// obstacle among `near` whose entry rule holds (ties: the first in `near`), once its
/// sensor sees something; from AVOID it leaves when the exit rule holds. Returns the
/// new behaviour and whether an AVOID episode began.
pub(crate) fn switch(
    p: &AvoidParams,
    current: Behaviour,
    sensed: bool,
    (z, u, target): (DVec2, DVec2, DVec2),
    near: &[u32],
    obstacles: &[Shape],
) -> (Behaviour, bool) {
    match current {
        Behaviour::Form => {
            let mut best: Option<(f64, u32, Side)> = None;
            if sensed {
                for &k in near {
                    let o = &obstacles[k as usize];
                    if let Some(side) = should_enter(p, z, u, target, o) {
                        let c = o.clearance(z);
                        if best.is_none_or(|(bc, _, _)| c < bc) {
                            best = Some((c, k, side));
                        }
                    }
                }
            }
            match best {
                Some((_, obstacle, side)) => (Behaviour::Avoid { obstacle, side }, true),
                None => (Behaviour::Form, false),
            }
        }
        Behaviour::Avoid { obstacle, .. } => {
            if should_leave(p, z, target, &obstacles[obstacle as usize]) {
                (Behaviour::Form, false)
            } else {
                (current, false)
            }
        }
    }
}

/// Entry rule: the obstacle is seen and both the heading ray and the ray towards the
/// target meet the obstacle enlarged by d_o. Returns the side s ([`Side::Left`] when the
/// nearest boundary point, for a disc the centre, is left of the heading).
pub(crate) fn should_enter(
    p: &AvoidParams,
    z: DVec2,
    u: DVec2,
    target: DVec2,
    o: &Shape,
) -> Option<Side> {
    if p.sensor.sees(z, u, o)
        && o.ray_meets_enlarged(z, u, p.standoff)
        && o.ray_meets_enlarged(z, target - z, p.standoff)
    {
        let towards = match o {
            Shape::Disc(d) => d.center - z,
            _ => o.nearest(z).0 - z,
        };
        Some(if u.perp_dot(towards) > 0.0 {
            Side::Left
        } else {
            Side::Right
        })
    } else {
        None
    }
}

/// Exit rule: the ray towards the target no longer meets the enlarged obstacle.
pub(crate) fn should_leave(p: &AvoidParams, z: DVec2, target: DVec2, o: &Shape) -> bool {
    !o.ray_meets_enlarged(z, target - z, p.standoff)
}

/// The clearance d and its rate ḋ = v u·∇d for a robot at `z` moving at `v` along `u`.
/// Outside, ∇d = −n̂ with n̂ the unit vector from `z` to the nearest boundary point p, so
/// ḋ = −v u·n̂ as for a disc; inside (d < 0, a collision) ∇d = +n̂.
fn clearance_and_rate(o: &Shape, z: DVec2, u: DVec2, v: f64) -> (f64, f64) {
    match o {
        Shape::Disc(disc) => {
            let rel = disc.center - z;
            let dist = rel.length();
            let d = dist - disc.radius;
            let d_dot = if dist > 0.0 {
                -v * u.dot(rel) / dist
            } else {
                0.0
            };
            (d, d_dot)
        }
        _ => {
            let (near, d) = o.nearest(z);
            // ∇d = (z − p) / d on both sides of the boundary.
            let d_dot = if d != 0.0 {
                v * u.dot(z - near) / d
            } else {
                0.0
            };
            (d, d_dot)
        }
    }
}

/// The sliding law's two terms: ḋ and χ(d − d_o); ψ = sign(ḋ + χ).
fn sliding_terms(p: &AvoidParams, z: DVec2, u: DVec2, o: &Shape) -> (f64, f64) {
    let (d, d_dot) = clearance_and_rate(o, z, u, p.v_max);
    let lim = p.gain * p.saturation;
    let chi = (p.gain * (d - p.standoff)).clamp(-lim, lim);
    (d_dot, chi)
}

/// The angle law's φ: the smallest bearing, measured from the heading towards side s,
/// of the points where the sensing circle meets the boundary in view; None if none is.
fn nearest_crossing_bearing(
    p: &AvoidParams,
    z: DVec2,
    u: DVec2,
    side: Side,
    o: &Shape,
) -> Option<f64> {
    let mut phi = f64::INFINITY;
    let mut n = 0;
    p.sensor.boundary_crossings(z, u, o, |q| {
        n += 1;
        phi = phi.min(side.sign() * signed_angle(u, q - z));
    });
    (n > 0).then_some(phi)
}

/// φ_o = asin(d_o / r_s).
fn phi_o(p: &AvoidParams) -> f64 {
    libm::asin(p.standoff / p.sensor.range)
}

/// ψ ∈ {−1, 0, +1} for a robot at `z` heading `u` in AVOID on side `side`.
pub(crate) fn psi(p: &AvoidParams, z: DVec2, u: DVec2, side: Side, o: &Shape) -> f64 {
    match p.law {
        AvoidLaw::Sliding => {
            let (d_dot, chi) = sliding_terms(p, z, u, o);
            if d_dot + chi >= 0.0 {
                1.0
            } else {
                -1.0
            }
        }
        AvoidLaw::Angle => match nearest_crossing_bearing(p, z, u, side, o) {
            Some(phi) if phi < phi_o(p) => -1.0,
            _ => 1.0,
        },
    }
}

/// The fictitious avoidance target T of a robot at `z` heading `u` in AVOID on side
/// `side` (docs/algorithm.md, "The avoidance target T"): at range r_s and angle Δφ
/// from the heading, towards side s, where
/// - `angle` law: Δφ = φ − φ_o (None while no crossing is in view);
/// - `sliding` law: Δφ = asin(χ/V_M) − asin(−ḋ/V_M), the turn from the current heading
///   to one whose clearance rate would equal the sliding reference −χ(d − d_o).
///
/// In both, sign Δφ = ψ (ties aside), so the robot turns towards T.
pub(crate) fn aim(p: &AvoidParams, z: DVec2, u: DVec2, side: Side, o: &Shape) -> Option<AvoidAim> {
    let (phi, phi_o, delta_phi) = match p.law {
        AvoidLaw::Angle => {
            let phi = nearest_crossing_bearing(p, z, u, side, o)?;
            let phi_o = phi_o(p);
            (Some(phi), Some(phi_o), phi - phi_o)
        }
        AvoidLaw::Sliding => {
            let (d_dot, chi) = sliding_terms(p, z, u, o);
            let asin = |x: f64| libm::asin(x.clamp(-1.0, 1.0));
            (None, None, asin(chi / p.v_max) - asin(-d_dot / p.v_max))
        }
    };
    let t = z + unit(libm::atan2(u.y, u.x) + side.sign() * delta_phi) * p.sensor.range;
    Some(AvoidAim {
        phi,
        phi_o,
        delta_phi,
        target: [t.x, t.y],
    })
}

/// The controls in AVOID: v = V_M, w = s·w_max·ψ.
pub(crate) fn avoid_controls(
    p: &AvoidParams,
    z: DVec2,
    u: DVec2,
    side: Side,
    o: &Shape,
) -> (f64, f64) {
    (p.v_max, side.sign() * p.w_max * psi(p, z, u, side, o))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::obstacle::{Disc, Polygon};
    use std::f64::consts::FRAC_PI_2;

    fn params(law: AvoidLaw) -> AvoidParams {
        AvoidParams {
            law,
            standoff: 0.5,
            gain: 1.0,
            saturation: 0.5,
            v_max: 1.5,
            w_max: 2.0,
            sensor: SensorSpec {
                range: 1.5,
                half_fov: FRAC_PI_2,
            },
        }
    }

    #[test]
    fn angle_law_target_matches_a_hand_computed_case() {
        // Robot at the origin heading +x; disc of radius 1 at (0, 2), on the left (s = +1).
        // The sensing circle x² + y² = 1.5² meets it where 4y − 4 = 1.25: y = 1.3125,
        // x = ±0.72618…; only x > 0 is in view. φ = atan2(1.3125, 0.72618) = 1.065436,
        // φ_o = asin(0.5 / 1.5) = 0.339837, Δφ = 0.725599, T = 1.5 (cos Δφ, sin Δφ).
        let p = params(AvoidLaw::Angle);
        let o = Shape::Disc(Disc {
            center: DVec2::new(0.0, 2.0),
            radius: 1.0,
        });
        let a = aim(&p, DVec2::ZERO, DVec2::X, Side::Left, &o).unwrap();
        let close = |a: f64, b: f64| (a - b).abs() < 1e-9;
        assert!(close(a.phi.unwrap(), 1.0654358165107394), "φ = {:?}", a.phi);
        assert!(close(a.phi_o.unwrap(), 0.3398369094541219));
        assert!(
            close(a.delta_phi, 0.7255989070566174),
            "Δφ = {}",
            a.delta_phi
        );
        assert!(close(a.target[0], 1.1221531968814575) && close(a.target[1], 0.9953754079384948));
        // Δφ > 0: the law turns towards the obstacle side, towards T.
        assert_eq!(psi(&p, DVec2::ZERO, DVec2::X, Side::Left, &o), 1.0);
        // The same disc mirrored below, avoided on the right: T mirrors too.
        let o = Shape::Disc(Disc {
            center: DVec2::new(0.0, -2.0),
            radius: 1.0,
        });
        let b = aim(&p, DVec2::ZERO, DVec2::X, Side::Right, &o).unwrap();
        assert!(close(b.delta_phi, a.delta_phi));
        assert!(close(b.target[0], a.target[0]) && close(b.target[1], -a.target[1]));
    }

    #[test]
    fn both_laws_turn_towards_their_target() {
        // sign Δφ = ψ over many poses round a disc, for both laws.
        let o = Shape::Disc(Disc {
            center: DVec2::new(0.0, 0.0),
            radius: 1.0,
        });
        for law in [AvoidLaw::Sliding, AvoidLaw::Angle] {
            let p = params(law);
            for k in 0..72 {
                for r in [1.3, 1.5, 1.8, 2.2] {
                    let a = k as f64 * 5f64.to_radians();
                    let z = unit(a) * r;
                    for (h, side) in [(a + 1.2, Side::Left), (a - 1.2, Side::Right)] {
                        let u = unit(h);
                        let Some(t) = aim(&p, z, u, side, &o) else {
                            continue;
                        };
                        if t.delta_phi != 0.0 {
                            let psi = psi(&p, z, u, side, &o);
                            assert_eq!(psi, t.delta_phi.signum(), "{law:?} at {z:?}");
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn enters_on_the_side_of_the_centre() {
        let p = params(AvoidLaw::Sliding);
        let z = DVec2::new(0.0, 0.0);
        let u = DVec2::new(1.0, 0.0);
        let above = Disc {
            center: DVec2::new(1.8, 0.3),
            radius: 0.75,
        };
        assert_eq!(
            should_enter(&p, z, u, DVec2::new(5.0, 0.0), &Shape::Disc(above)),
            Some(Side::Left)
        );
        let below = Disc {
            center: DVec2::new(1.8, -0.3),
            radius: 0.75,
        };
        assert_eq!(
            should_enter(&p, z, u, DVec2::new(5.0, 0.0), &Shape::Disc(below)),
            Some(Side::Right)
        );
        // The target ray clears the enlarged disc: no need to avoid.
        assert_eq!(
            should_enter(&p, z, u, DVec2::new(1.0, -3.0), &Shape::Disc(above)),
            None
        );
    }

    #[test]
    fn sliding_turns_away_when_closing_fast() {
        let p = params(AvoidLaw::Sliding);
        let disc = Disc {
            center: DVec2::new(1.5, 0.5),
            radius: 0.75,
        };
        // Heading straight at it: ḋ ≈ −1.5, χ = +0.25·… saturated at most 0.5 → ψ = −1.
        let z = DVec2::new(0.0, 0.0);
        let u = (disc.center - z) * (1.0 / (disc.center - z).length());
        assert_eq!(psi(&p, z, u, Side::Left, &Shape::Disc(disc)), -1.0);
        // Moving tangentially too far out: ḋ = 0, χ > 0 → turn towards it.
        let z = DVec2::new(1.5, 0.5 - 0.75 - 1.0);
        assert_eq!(
            psi(&p, z, DVec2::new(1.0, 0.0), Side::Left, &Shape::Disc(disc)),
            1.0
        );
    }

    #[test]
    fn angle_law_without_crossings_turns_towards() {
        let p = params(AvoidLaw::Angle);
        let disc = Disc {
            center: DVec2::new(0.0, 5.0),
            radius: 0.5,
        };
        assert_eq!(
            psi(
                &p,
                DVec2::new(0.0, 0.0),
                DVec2::new(1.0, 0.0),
                Side::Left,
                &Shape::Disc(disc)
            ),
            1.0
        );
    }

    /// The square [2, 4] × [−1, 1].
    fn square() -> Shape {
        Shape::Polygon(Polygon::new(vec![
            DVec2::new(2.0, -1.0),
            DVec2::new(4.0, -1.0),
            DVec2::new(4.0, 1.0),
            DVec2::new(2.0, 1.0),
        ]))
    }

    #[test]
    fn enters_a_polygon_on_the_side_of_its_nearest_point() {
        let p = params(AvoidLaw::Sliding);
        let u = DVec2::new(1.0, 0.0);
        let goal = DVec2::new(8.0, 0.0);
        // Seen at 1.2 m, heading and target rays both through the square.
        let z = DVec2::new(0.8, 0.2);
        // Nearest point (2, 0.2) is straight ahead, on the heading: s = −1 (right).
        assert_eq!(should_enter(&p, z, u, goal, &square()), Some(Side::Right));
        // Heading a little up: the nearest point is right of the heading → s = −1;
        // heading a little down → s = +1.
        let up = unit(0.2);
        let down = unit(-0.2);
        assert_eq!(should_enter(&p, z, up, goal, &square()), Some(Side::Right));
        assert_eq!(should_enter(&p, z, down, goal, &square()), Some(Side::Left));
        // Out of sensor range (1.7 m), nothing happens.
        assert_eq!(
            should_enter(&p, DVec2::new(0.3, 0.2), u, goal, &square()),
            None
        );
        // The heading ray passes 0.6 m above the corner (more than d_o): no entry.
        let z = DVec2::new(0.8, 1.6);
        assert_eq!(
            should_enter(&p, z, u, DVec2::new(8.0, 1.6), &square()),
            None
        );
        // ... and 0.4 m above it (within d_o) with the target beyond: entry, s = −1.
        let z = DVec2::new(0.8, 1.4);
        assert_eq!(
            should_enter(&p, z, u, DVec2::new(8.0, 1.4), &square()),
            Some(Side::Right)
        );
    }

    #[test]
    fn leaves_a_polygon_once_the_target_ray_clears_it() {
        let p = params(AvoidLaw::Sliding);
        // Following the top edge at d_o = 0.5, travelling +x.
        let z = DVec2::new(3.0, 1.5);
        // Target below the far side: the ray passes within d_o → stay.
        assert!(!should_leave(&p, z, DVec2::new(6.0, 0.0), &square()));
        // Target straight ahead along the edge, parallel at the same clearance: leave.
        assert!(should_leave(&p, z, DVec2::new(6.0, 1.5), &square()));
        // Target up and away: leave.
        assert!(should_leave(&p, z, DVec2::new(6.0, 3.0), &square()));
        // Past the corner, the target behind the square's far side but above it: the
        // ray runs away from the corner → leave.
        assert!(should_leave(
            &p,
            DVec2::new(4.2, 1.4),
            DVec2::new(8.0, 0.0),
            &square()
        ));
    }

    #[test]
    fn sliding_on_a_polygon_edge_holds_the_clearance() {
        let p = params(AvoidLaw::Sliding);
        let u = DVec2::new(1.0, 0.0);
        // Travelling along the top edge (s = +1 would circle counter-clockwise; along
        // +x above the square the obstacle is to the right: s = −1).
        // Too far out (0.9 m): ḋ = 0, χ > 0 → ψ = +1, i.e. turn towards (w = s·w·ψ < 0).
        assert_eq!(
            psi(&p, DVec2::new(3.0, 1.9), u, Side::Right, &square()),
            1.0
        );
        // Too close (0.2 m): χ < 0 → ψ = −1, turn away.
        assert_eq!(
            psi(&p, DVec2::new(3.0, 1.2), u, Side::Right, &square()),
            -1.0
        );
    }
}
