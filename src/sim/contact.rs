//! Bodies (docs/algorithm.md, "Bodies and contact"): what happens when a robot's disc
//! of radius R meets an obstacle or another robot's disc, chosen per scenario and
//! separately for obstacles and robots ([`Physics`]):
//!
//! - `slide`: non-penetration. After a step, a body inside an obstacle is moved to the
//!   nearest point at distance R from the boundary (the tangential part of its motion
//!   is kept); overlapping bodies are pushed apart along the line of their centres, half
//!   each, by a fixed rule of simultaneous passes (`MAX_PASSES`).
//! - `stop`: the same correction to the contact boundary, and the robot is *crashed*:
//!   it halts there for good (v = w = 0), stays a body others can hit, and keeps
//!   talking (its radio works).
//! - `pass`: the paper's point robots: nothing is corrected, contacts are only counted.
//!
//! Positions are corrected, never headings or the controls the law chose.

use crate::obstacle::Shape;
use glam::DVec2;

/// What a body does when it meets an obstacle or another body.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ContactModel {
    /// Halt for good at the contact boundary (a crash).
    Stop,
    /// Non-penetration: corrected to the contact boundary, sliding along it.
    #[default]
    Slide,
    /// Point robots: pass through, contacts only counted.
    Pass,
}

impl ContactModel {
    /// Every model, as scenario files spell them.
    pub const ALL: [ContactModel; 3] =
        [ContactModel::Stop, ContactModel::Slide, ContactModel::Pass];

    /// The name scenario files and summaries use.
    pub fn name(self) -> &'static str {
        match self {
            ContactModel::Stop => "stop",
            ContactModel::Slide => "slide",
            ContactModel::Pass => "pass",
        }
    }

    /// The model named `s`, if any.
    pub fn from_name(s: &str) -> Option<ContactModel> {
        Self::ALL.into_iter().find(|m| m.name() == s)
    }

    /// Whether bodies are kept apart (`stop` or `slide`).
    pub fn solid(self) -> bool {
        self != ContactModel::Pass
    }
}

/// The contact model of a run (`[physics]`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Physics {
    /// Robot against obstacle (default slide).
    pub obstacles: ContactModel,
    /// Robot against robot (default slide).
    pub robots: ContactModel,
}

impl Physics {
    /// The paper's point robots: both `pass`.
    pub const POINTS: Physics = Physics {
        obstacles: ContactModel::Pass,
        robots: ContactModel::Pass,
    };
}

/// Distances within this of contact count as contact, m: a corrected body rests at the
/// contact boundary up to rounding, on either side of it.
pub const TOUCH_TOL: f64 = 1e-9;

/// Simultaneous passes of the robot–robot correction in one step, at most (each pass
/// finds the overlapping pairs again). An isolated pair is resolved in one pass; the
/// passes only run while some pair still overlaps by more than [`TOUCH_TOL`].
pub(crate) const MAX_PASSES: usize = 16;

/// A pair the passes leave overlapping by more than this is put back where it was
/// before the step, m (`Sim::put_back_unparted`).
pub(crate) const PUT_BACK_TOL: f64 = 1e-4;

/// Passes of the obstacle correction of one body (a body in a concave corner may be
/// pushed out of one edge into another).
const OBSTACLE_PASSES: usize = 4;

/// What a crashed robot hit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Hit {
    /// Obstacle k (0-based, as the scenario's `obstacles.k`).
    Obstacle(u32),
    /// Robot j (0-based).
    Robot(u32),
}

/// A robot that crashed (contact model `stop`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crash {
    /// The robot, 0-based.
    pub robot: u32,
    /// The step at which it crashed.
    pub step: u64,
    /// What it hit.
    pub hit: Hit,
}

/// A body of radius `r` moved to `z` from `safe` (a position clear of every obstacle):
/// `None` when it is clear of the obstacles `near` (by [`TOUCH_TOL`]); otherwise where
/// it ends up and the first obstacle it pressed into. Each obstacle it is inside or
/// closer than r to moves it to its nearest point at distance r from the boundary,
/// along the boundary's normal, which keeps the motion along the boundary; obstacles
/// are taken in `near` order, for up to [`OBSTACLE_PASSES`] passes. If that does not
/// free it (a pocket narrower than the body), it stays at `safe`.
pub(crate) fn push_out(
    obstacles: &[Shape],
    near: &[u32],
    z: DVec2,
    safe: DVec2,
    r: f64,
) -> Option<(DVec2, u32)> {
    let limit = r - TOUCH_TOL;
    let mut q = z;
    let mut hit = None;
    for _ in 0..OBSTACLE_PASSES {
        let mut moved = false;
        for &k in near {
            let o = &obstacles[k as usize];
            if o.clearance(q) >= limit {
                continue;
            }
            let (p, d) = o.nearest(q);
            // The outward normal at p: from p to q outside, from q to p inside; on the
            // boundary itself, back towards where the body came from.
            let n = if d > 0.0 {
                (q - p) / d
            } else if d < 0.0 {
                (p - q) / -d
            } else {
                (safe - q).normalize_or_zero()
            };
            hit.get_or_insert(k);
            q = p + n * r;
            moved = true;
        }
        if !moved {
            return hit.map(|k| (q, k));
        }
    }
    let clear = near
        .iter()
        .all(|&k| obstacles[k as usize].clearance(q) >= limit);
    hit.map(|k| (if clear { q } else { safe }, k))
}

/// The push robot i gets from robot j in one pass of the robot–robot correction: the
/// overlap 2R − d along the line of centres, shared by the bodies that can move (half
/// each; all of it when j cannot move). Coincident centres part along ±x by index.
#[inline]
pub(crate) fn push_from(zi: DVec2, zj: DVec2, i: usize, j: usize, r: f64, j_fixed: bool) -> DVec2 {
    let rel = zi - zj;
    let d = rel.length();
    let overlap = 2.0 * r - d;
    if overlap <= TOUCH_TOL {
        return DVec2::ZERO;
    }
    let n = if d > 0.0 {
        rel / d
    } else if i < j {
        DVec2::NEG_X
    } else {
        DVec2::X
    };
    let share = if j_fixed { 1.0 } else { 0.5 };
    n * (overlap * share)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::obstacle::{Disc, Polygon};

    fn disc() -> Shape {
        Shape::Disc(Disc {
            center: DVec2::ZERO,
            radius: 1.0,
        })
    }

    #[test]
    fn a_body_inside_a_disc_lands_on_its_contact_circle_keeping_its_direction() {
        let o = [disc()];
        let (q, k) =
            push_out(&o, &[0], DVec2::new(1.05, 0.0), DVec2::new(1.2, 0.0), 0.1).expect("touching");
        assert_eq!(k, 0);
        assert!((q - DVec2::new(1.1, 0.0)).length() < 1e-12, "{q}");
        assert!(push_out(&o, &[0], DVec2::new(1.2, 0.0), DVec2::new(1.2, 0.0), 0.1).is_none());
    }

    #[test]
    fn a_body_pressed_into_a_wall_slides_along_it() {
        // A square; the body moves diagonally into its top edge and keeps its x motion.
        let sq = Shape::Polygon(Polygon::new(vec![
            DVec2::new(-1.0, -1.0),
            DVec2::new(1.0, -1.0),
            DVec2::new(1.0, 1.0),
            DVec2::new(-1.0, 1.0),
        ]));
        let o = [sq];
        let (q, _) =
            push_out(&o, &[0], DVec2::new(0.3, 1.05), DVec2::new(0.29, 1.1), 0.1).expect("touch");
        assert!((q - DVec2::new(0.3, 1.1)).length() < 1e-12, "{q}");
    }

    #[test]
    fn a_pocket_narrower_than_the_body_leaves_it_where_it_was() {
        // Two discs 0.15 m apart: no place for a 0.1 m body between them.
        let o = [
            Shape::Disc(Disc {
                center: DVec2::new(-1.075, 0.0),
                radius: 1.0,
            }),
            Shape::Disc(Disc {
                center: DVec2::new(1.075, 0.0),
                radius: 1.0,
            }),
        ];
        let safe = DVec2::new(0.0, 1.0);
        let (q, _) = push_out(&o, &[0, 1], DVec2::new(0.0, 0.0), safe, 0.1).expect("touch");
        assert_eq!(q, safe);
    }

    #[test]
    fn overlapping_bodies_part_half_each_or_all_from_a_fixed_one() {
        let (a, b) = (DVec2::new(0.0, 0.0), DVec2::new(0.15, 0.0));
        let pa = push_from(a, b, 0, 1, 0.1, false);
        let pb = push_from(b, a, 1, 0, 0.1, false);
        assert!((((a + pa) - (b + pb)).length() - 0.2).abs() < 1e-12);
        assert!((pa + pb).length() < 1e-15);
        let all = push_from(a, b, 0, 1, 0.1, true);
        assert!((((a + all) - b).length() - 0.2).abs() < 1e-12);
        assert_eq!(
            push_from(a, DVec2::new(0.3, 0.0), 0, 1, 0.1, false),
            DVec2::ZERO
        );
    }
}
