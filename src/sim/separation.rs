//! The inter-robot separation law (docs/algorithm.md, "Separation"), off unless a
//! scenario has a `[separation]` section: a robot that sees another robot's centre
//! within `range` and within ±`half_fov` of its heading slows to V_m and turns at w_max
//! away from the nearest one it sees (right when that one is on its left, left when it
//! is on its right or dead ahead), whatever mode it is in; otherwise its law's controls
//! stand. Its only inputs are the positions a range sensor that sees robots would give:
//! robots within `range` and the field of view, nothing global.
//!
//! Why this law: the robots cannot stop (v ≥ V_m > 0) and turn only at 0 or ±w_max, so
//! the velocity-obstacle family (ORCA, RVO), which needs a robot able to stop or pick
//! any velocity, does not apply as it stands, and a barrier-function filter needs a
//! continuous turn rate. What these robots *can* do is the tightest turn: at V_m and
//! w_max a robot stays on a circle of radius ρ = V_m / w_max, never more than ρ ahead
//! of where it began to turn. So with `range` ≥ 2R + 2ρ + 2 V_M·dt, two robots that see
//! each other ahead, or one that sees a robot standing or moving away, never touch;
//! docs/algorithm.md says what it does not guarantee.

use glam::DVec2;

/// `[separation]`, validated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SeparationSpec {
    /// How far a robot sees other robots' centres, m.
    pub range: f64,
    /// Half the field in which it sees them, rad.
    pub half_fov: f64,
}

impl SeparationSpec {
    /// The least range that gives the head-on guarantee for these robots: 2R + 2ρ +
    /// 2 V_M·dt, ρ = V_m / w_max.
    pub fn safe_range(body_radius: f64, v_min: f64, v_max: f64, w_max: f64, dt: f64) -> f64 {
        2.0 * body_radius + 2.0 * v_min / w_max + 2.0 * v_max * dt
    }
}

/// The turn the law imposes on a robot at `z` heading `u` (unit) among the robots at
/// `others`: +1 (left, w = +w_max), −1 (right), or 0 when no robot is in view. The
/// nearest one in view decides; of equally near ones, the first in `others`.
pub(crate) fn turn(
    spec: &SeparationSpec,
    z: DVec2,
    u: DVec2,
    others: impl Iterator<Item = DVec2>,
) -> i8 {
    let (cos_half, r2) = (libm::cos(spec.half_fov), spec.range * spec.range);
    let mut best: Option<(f64, DVec2)> = None;
    for q in others {
        let rel = q - z;
        let d2 = rel.length_squared();
        if d2 > r2 || d2 == 0.0 {
            continue;
        }
        // In view: the angle between u and rel at most half_fov.
        if u.dot(rel) < cos_half * libm::sqrt(d2) {
            continue;
        }
        if best.is_none_or(|(b, _)| d2 < b) {
            best = Some((d2, rel));
        }
    }
    match best {
        None => 0,
        Some((_, rel)) if u.perp_dot(rel) > 0.0 => -1,
        Some(_) => 1,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SPEC: SeparationSpec = SeparationSpec {
        range: 0.5,
        half_fov: std::f64::consts::FRAC_PI_3,
    };

    #[test]
    fn a_robot_turns_away_from_the_nearest_robot_it_sees() {
        let (z, u) = (DVec2::ZERO, DVec2::X);
        // On the left, ahead: turn right.
        assert_eq!(turn(&SPEC, z, u, [DVec2::new(0.3, 0.1)].into_iter()), -1);
        // On the right: turn left; dead ahead: left too.
        assert_eq!(turn(&SPEC, z, u, [DVec2::new(0.3, -0.1)].into_iter()), 1);
        assert_eq!(turn(&SPEC, z, u, [DVec2::new(0.3, 0.0)].into_iter()), 1);
        // The nearer decides.
        let two = [DVec2::new(0.4, 0.05), DVec2::new(0.2, -0.05)];
        assert_eq!(turn(&SPEC, z, u, two.into_iter()), 1);
    }

    #[test]
    fn robots_behind_beside_or_beyond_range_are_not_seen() {
        let (z, u) = (DVec2::ZERO, DVec2::X);
        for q in [
            DVec2::new(-0.2, 0.0),
            DVec2::new(0.0, 0.3),
            DVec2::new(0.1, 0.3),
            DVec2::new(0.6, 0.0),
        ] {
            assert_eq!(turn(&SPEC, z, u, [q].into_iter()), 0, "{q}");
        }
    }
}
