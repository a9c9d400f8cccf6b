//! The inter-robot separation law (docs/algorithm.md, "Separation"), off unless a
//! scenario has a `[separation]` section. A robot looks at the robots whose centres it
//! sees within `range` and ±`half_fov` of its heading and whose body it is on course to
//! touch (its heading ray meets their disc of radius 2R + margin). If the nearest such
//! robot is within `close`, it slows to V_m and turns at w_max away from it; if it is
//! farther, it only slows to V_m and keeps its law's turn; whatever mode it is in. Its only inputs are the positions a range sensor that sees robots would give:
//! robots within `range` and the field of view, nothing global.
//!
//! Why this law: the robots cannot stop (v ≥ V_m > 0) and turn only at 0 or ±w_max, so
//! the velocity-obstacle family (ORCA, RVO), which needs a robot able to stop or pick
//! any velocity, does not apply as it stands, and a barrier-function filter needs a
//! continuous turn rate. What these robots *can* do is the tightest turn: at V_m and
//! w_max a robot stays on a circle of radius ρ = V_m / w_max, never more than ρ ahead
//! of where it began to turn. So a robot that turns away from `close` ≥ 2R + ρ + V_M·dt
//! never touches a robot standing or moving away ahead of it, and two robots closing
//! head-on never touch when `close` ≥ 2R + 2ρ + 2 V_M·dt ([`Limits`]). Slowing first,
//! before turning, is what lets a robot fall in behind another instead of circling;
//! docs/algorithm.md says what the law does not guarantee.

use glam::DVec2;

/// `[separation]`, validated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SeparationSpec {
    /// How far a robot sees other robots' centres, m.
    pub range: f64,
    /// Half the field in which it sees them, rad.
    pub half_fov: f64,
    /// Within this distance a robot turns away instead of only slowing, m.
    pub close: f64,
    /// 2R plus a margin, m: a robot reacts only to a robot whose disc of this radius
    /// its heading ray meets (one it is on course to touch).
    pub reach: f64,
}

/// What the defaults of `[separation]` derive from: R, V_m, V_M, w_max and dt.
#[derive(Clone, Copy, Debug)]
pub struct Limits {
    /// R, m.
    pub body_radius: f64,
    /// V_m, m/s.
    pub v_min: f64,
    /// V_M, m/s.
    pub v_max: f64,
    /// w_max, rad/s.
    pub w_max: f64,
    /// dt, s.
    pub dt: f64,
}

impl Limits {
    /// 2R + 2ρ + 2 V_M·dt (ρ = V_m / w_max): turning away from this far, two robots
    /// closing head-on never touch (the default `range`).
    pub fn head_on(&self) -> f64 {
        2.0 * self.body_radius + 2.0 * self.v_min / self.w_max + 2.0 * self.v_max * self.dt
    }
    /// 2R + ρ + V_M·dt: turning away from this far, a robot never touches a robot
    /// standing or moving away ahead of it (the default `close`).
    pub fn standing(&self) -> f64 {
        2.0 * self.body_radius + self.v_min / self.w_max + self.v_max * self.dt
    }
}

/// What the law does to a robot's controls at one sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub(crate) enum Reaction {
    /// No robot in view and on course: the law's controls stand.
    #[default]
    None,
    /// The nearest such robot is within `range` but beyond `close`: v = V_m, the law's
    /// turn kept.
    Slow,
    /// It is within `close`: v = V_m and w = +w_max (left) or −w_max (right).
    Turn(Side),
}

/// Which way a [`Reaction::Turn`] turns.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Side {
    /// w = +w_max.
    Left,
    /// w = −w_max.
    Right,
}

/// The reaction of a robot at `z` heading `u` (unit) to the robots at `others`: the
/// nearest one that is within `range`, within ±`half_fov` of the heading, and on course
/// (the heading ray meets its disc of radius `reach`) decides; of equally near ones, the
/// first in `others`. It turns away from that one: right when it is on the left, left
/// when it is on the right or dead ahead.
pub(crate) fn react(
    spec: &SeparationSpec,
    z: DVec2,
    u: DVec2,
    others: impl Iterator<Item = DVec2>,
) -> Reaction {
    let (cos_half, r2) = (libm::cos(spec.half_fov), spec.range * spec.range);
    let mut best: Option<(f64, DVec2)> = None;
    for q in others {
        let rel = q - z;
        let d2 = rel.length_squared();
        if d2 > r2 || d2 == 0.0 {
            continue;
        }
        // In view (the angle between u and rel at most half_fov) and on course.
        if u.dot(rel) < cos_half * libm::sqrt(d2)
            || !crate::geometry::ray_meets_disc(z, u, q, spec.reach)
        {
            continue;
        }
        if best.is_none_or(|(b, _)| d2 < b) {
            best = Some((d2, rel));
        }
    }
    match best {
        None => Reaction::None,
        Some((d2, _)) if d2 > spec.close * spec.close => Reaction::Slow,
        Some((_, rel)) if u.perp_dot(rel) > 0.0 => Reaction::Turn(Side::Right),
        Some(_) => Reaction::Turn(Side::Left),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SPEC: SeparationSpec = SeparationSpec {
        range: 0.5,
        half_fov: std::f64::consts::FRAC_PI_2,
        close: 0.3,
        reach: 0.25,
    };

    fn react_to(q: DVec2) -> Reaction {
        react(&SPEC, DVec2::ZERO, DVec2::X, [q].into_iter())
    }

    #[test]
    fn a_robot_turns_away_from_a_close_robot_on_its_course() {
        // Ahead and on the left: turn right; on the right: left; dead ahead: left.
        assert_eq!(react_to(DVec2::new(0.25, 0.1)), Reaction::Turn(Side::Right));
        assert_eq!(react_to(DVec2::new(0.25, -0.1)), Reaction::Turn(Side::Left));
        assert_eq!(react_to(DVec2::new(0.25, 0.0)), Reaction::Turn(Side::Left));
    }

    #[test]
    fn beyond_close_it_only_slows_and_the_nearest_decides() {
        assert_eq!(react_to(DVec2::new(0.45, 0.1)), Reaction::Slow);
        let two = [DVec2::new(0.45, 0.05), DVec2::new(0.2, -0.05)];
        assert_eq!(
            react(&SPEC, DVec2::ZERO, DVec2::X, two.into_iter()),
            Reaction::Turn(Side::Left)
        );
    }

    #[test]
    fn robots_behind_beside_off_course_or_beyond_range_are_ignored() {
        for q in [
            DVec2::new(-0.2, 0.0),
            DVec2::new(0.0, 0.3),
            // Ahead but the ray passes 0.28 m from it, outside its 0.25 m disc.
            DVec2::new(0.3, 0.28),
            DVec2::new(0.6, 0.0),
        ] {
            assert_eq!(react_to(q), Reaction::None, "{q}");
        }
    }

    #[test]
    fn the_default_distances_are_the_turning_geometry() {
        let l = Limits {
            body_radius: 0.1,
            v_min: 0.2,
            v_max: 1.5,
            w_max: 2.0,
            dt: 0.01,
        };
        assert!((l.head_on() - 0.43).abs() < 1e-12);
        assert!((l.standing() - 0.315).abs() < 1e-12);
    }
}
