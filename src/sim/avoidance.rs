//! Obstacle avoidance (docs/algorithm.md, "Obstacle avoidance"): the FORM/AVOID state
//! machine of each robot and the two boundary-following laws that drive it in AVOID.

use super::sensor::{Disc, SensorSpec};
use crate::frame::Mode;
use crate::geometry::{ray_meets_disc, signed_angle, V2};

/// Which avoidance law drives a robot in AVOID.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum AvoidLaw {
    /// Sliding-mode boundary follower (Matveev, Teimoori, Savkin 2011): the default.
    Sliding,
    /// The review's eqs. 10–12: steer the nearest sensed boundary crossing to φ_o.
    Angle,
}

/// Parameters of the avoidance behaviour.
#[derive(Clone, Copy, Debug)]
pub struct AvoidParams {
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
pub enum Side {
    /// s = +1: the obstacle is left of the heading; the robot circles it
    /// counter-clockwise.
    Left,
    /// s = −1: the obstacle is right of (or straight ahead of) the heading; clockwise.
    Right,
}

impl Side {
    /// s as a number, ±1.
    pub fn sign(self) -> f64 {
        match self {
            Side::Left => 1.0,
            Side::Right => -1.0,
        }
    }
}

/// A robot's behaviour: forming, or avoiding one obstacle on one side.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Behaviour {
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
pub fn switch(
    p: &AvoidParams,
    current: Behaviour,
    sensed: bool,
    (z, u, target): (V2, V2, V2),
    near: &[u32],
    obstacles: &[Disc],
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
/// target meet the disc enlarged by d_o. Returns the side s ([`Side::Left`] when the
/// centre is left of the heading).
pub fn should_enter(p: &AvoidParams, z: V2, u: V2, target: V2, disc: &Disc) -> Option<Side> {
    let big = disc.radius + p.standoff;
    if p.sensor.sees(z, u, disc)
        && ray_meets_disc(z, u, disc.center, big)
        && ray_meets_disc(z, target - z, disc.center, big)
    {
        Some(if u.cross(disc.center - z) > 0.0 {
            Side::Left
        } else {
            Side::Right
        })
    } else {
        None
    }
}

/// Exit rule: the ray towards the target no longer meets the enlarged disc.
pub fn should_leave(p: &AvoidParams, z: V2, target: V2, disc: &Disc) -> bool {
    !ray_meets_disc(z, target - z, disc.center, disc.radius + p.standoff)
}

/// ψ ∈ {−1, 0, +1} for a robot at `z` heading `u` in AVOID on side `side`.
pub fn psi(p: &AvoidParams, z: V2, u: V2, side: Side, disc: &Disc) -> f64 {
    match p.law {
        AvoidLaw::Sliding => {
            let rel = disc.center - z;
            let dist = rel.norm();
            let d = dist - disc.radius;
            let d_dot = if dist > 0.0 {
                -p.v_max * u.dot(rel) / dist
            } else {
                0.0
            };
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
            let (pts, n) = p.sensor.boundary_crossings(z, u, disc);
            let phi = pts[..n]
                .iter()
                .map(|&q| side.sign() * signed_angle(u, q - z))
                .fold(f64::INFINITY, f64::min);
            if n == 0 || phi >= phi_o {
                1.0
            } else {
                -1.0
            }
        }
    }
}

/// The controls in AVOID: v = V_M, w = s·w_max·ψ.
pub fn avoid_controls(p: &AvoidParams, z: V2, u: V2, side: Side, disc: &Disc) -> (f64, f64) {
    (p.v_max, side.sign() * p.w_max * psi(p, z, u, side, disc))
}

#[cfg(test)]
mod tests {
    use super::*;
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
        let z = V2::new(0.0, 0.0);
        let u = V2::new(1.0, 0.0);
        let above = Disc {
            center: V2::new(1.8, 0.3),
            radius: 0.75,
        };
        assert_eq!(
            should_enter(&p, z, u, V2::new(5.0, 0.0), &above),
            Some(Side::Left)
        );
        let below = Disc {
            center: V2::new(1.8, -0.3),
            radius: 0.75,
        };
        assert_eq!(
            should_enter(&p, z, u, V2::new(5.0, 0.0), &below),
            Some(Side::Right)
        );
        // The target ray clears the enlarged disc: no need to avoid.
        assert_eq!(should_enter(&p, z, u, V2::new(1.0, -3.0), &above), None);
    }

    #[test]
    fn sliding_turns_away_when_closing_fast() {
        let p = params(AvoidLaw::Sliding);
        let disc = Disc {
            center: V2::new(1.5, 0.5),
            radius: 0.75,
        };
        // Heading straight at it: ḋ ≈ −1.5, χ = +0.25·… saturated at most 0.5 → ψ = −1.
        let z = V2::new(0.0, 0.0);
        let u = (disc.center - z) * (1.0 / (disc.center - z).norm());
        assert_eq!(psi(&p, z, u, Side::Left, &disc), -1.0);
        // Moving tangentially too far out: ḋ = 0, χ > 0 → turn towards it.
        let z = V2::new(1.5, 0.5 - 0.75 - 1.0);
        assert_eq!(psi(&p, z, V2::new(1.0, 0.0), Side::Left, &disc), 1.0);
    }

    #[test]
    fn angle_law_without_crossings_turns_towards() {
        let p = params(AvoidLaw::Angle);
        let disc = Disc {
            center: V2::new(0.0, 5.0),
            radius: 0.5,
        };
        assert_eq!(
            psi(&p, V2::new(0.0, 0.0), V2::new(1.0, 0.0), Side::Left, &disc),
            1.0
        );
    }
}
