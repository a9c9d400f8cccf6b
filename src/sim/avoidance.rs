//! Obstacle avoidance (docs/algorithm.md, "Obstacle avoidance"): the FORM/AVOID state
//! machine of each robot and the two boundary-following laws that drive it in AVOID.

use super::sensor::SensorSpec;
use crate::frame::Mode;
use crate::geometry::signed_angle;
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

/// ψ ∈ {−1, 0, +1} for a robot at `z` heading `u` in AVOID on side `side`.
pub(crate) fn psi(p: &AvoidParams, z: DVec2, u: DVec2, side: Side, o: &Shape) -> f64 {
    match p.law {
        AvoidLaw::Sliding => {
            let (d, d_dot) = clearance_and_rate(o, z, u, p.v_max);
            let lim = p.gain * p.saturation;
            let chi = (p.gain * (d - p.standoff)).clamp(-lim, lim);
            if d_dot + chi >= 0.0 {
                1.0
            } else {
                -1.0
            }
        }
        AvoidLaw::Angle => {
            let phi_o = libm::asin(p.standoff / p.sensor.range);
            let mut phi = f64::INFINITY;
            let mut n = 0;
            p.sensor.boundary_crossings(z, u, o, |q| {
                n += 1;
                phi = phi.min(side.sign() * signed_angle(u, q - z));
            });
            if n == 0 || phi >= phi_o {
                1.0
            } else {
                -1.0
            }
        }
    }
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
    use crate::geometry::unit;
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
