//! The range sensor (docs/algorithm.md, "Obstacle avoidance"): a field of view centred on the heading with
//! range r_s, against obstacles of any shape, through the exact queries of
//! [`crate::obstacle::Shape`].

use crate::obstacle::Shape;
use glam::DVec2;

/// The sensor's geometry: range r_s (m) and half the field of view (rad).
#[derive(Clone, Copy, Debug)]
pub struct SensorSpec {
    /// Range r_s, m.
    pub range: f64,
    /// Half the field of view, rad (the field of view is centred on the heading).
    pub half_fov: f64,
}

impl SensorSpec {
    /// Whether the point `p` is within the field of view of a robot at `z` heading `u`.
    pub(crate) fn in_view(&self, z: DVec2, u: DVec2, p: DVec2) -> bool {
        crate::geometry::in_view(z, u, self.half_fov, p)
    }

    /// Whether any boundary point of the obstacle lies within range and field of view.
    pub(crate) fn sees(&self, z: DVec2, u: DVec2, o: &Shape) -> bool {
        o.meets_sector(z, u, self.range, self.half_fov)
    }

    /// Calls `f` with each point where the sensing circle meets the obstacle boundary
    /// within the field of view.
    pub(crate) fn boundary_crossings(
        &self,
        z: DVec2,
        u: DVec2,
        o: &Shape,
        mut f: impl FnMut(DVec2),
    ) {
        o.circle_crossings(z, self.range, |p| {
            if self.in_view(z, u, p) {
                f(p)
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{circle_circle, CircleIntersection};
    use crate::obstacle::Disc;
    use std::f64::consts::FRAC_PI_2;

    const S: SensorSpec = SensorSpec {
        range: 1.5,
        half_fov: FRAC_PI_2,
    };
    const EAST: DVec2 = DVec2::new(1.0, 0.0);

    fn disc(x: f64, y: f64, r: f64) -> Shape {
        Shape::Disc(Disc {
            center: DVec2::new(x, y),
            radius: r,
        })
    }

    fn crossings(s: &SensorSpec, z: DVec2, u: DVec2, o: &Shape) -> Vec<DVec2> {
        let mut out = Vec::new();
        s.boundary_crossings(z, u, o, |p| out.push(p));
        out
    }

    #[test]
    fn sees_ahead_not_behind() {
        let z = DVec2::new(0.0, 0.0);
        assert!(S.sees(z, EAST, &disc(2.0, 0.0, 1.0)));
        assert!(!S.sees(z, -EAST, &disc(2.0, 0.0, 1.0)));
        // Out of range.
        assert!(!S.sees(z, EAST, &disc(3.0, 0.0, 1.0)));
    }

    #[test]
    fn sees_only_through_a_fov_edge() {
        // A disc to the left whose in-range arc bulges into view only between its ends:
        // both ends of the arc, (-0.46, 1.43) and (-0.13, 1.49), and the nearest point
        // (-0.10, 0.51) are behind the robot, but the +90° edge ray crosses it at 0.54 m.
        let z = DVec2::new(0.0, 0.0);
        let o = disc(-0.2, 1.0, 0.5);
        let d = *o.as_disc().unwrap();
        if let CircleIntersection::Two(p, q) = circle_circle(z, S.range, d.center, d.radius) {
            assert!(!S.in_view(z, EAST, p) && !S.in_view(z, EAST, q));
        } else {
            panic!("the sensing circle should cross this disc twice");
        }
        let nearest = d.center - (d.center - z) * (d.radius / (d.center - z).length());
        assert!(!S.in_view(z, EAST, nearest));
        assert!(S.sees(z, EAST, &o));
        // Facing west instead, the same disc is plainly visible; facing south it is not.
        assert!(S.sees(z, -EAST, &o));
        assert!(!S.sees(z, DVec2::new(0.0, -1.0), &o));
    }

    #[test]
    fn fov_filtering_of_crossings() {
        let z = DVec2::new(0.0, 0.0);
        // The sensing circle meets this disc at two points, both ahead.
        let d = disc(1.5, 0.0, 0.5);
        assert_eq!(crossings(&S, z, EAST, &d).len(), 2);
        assert_eq!(crossings(&S, z, -EAST, &d).len(), 0);
        // Facing north, the two crossings straddle the edge: x ≈ 1.42 > 0, y = ±0.48.
        let pts = crossings(&S, z, DVec2::new(0.0, 1.0), &d);
        assert_eq!(pts.len(), 1);
        assert!(pts[0].y > 0.0);
        // A narrow 60° field of view sees neither crossing when they are ±19° off.
        let narrow = SensorSpec {
            range: 1.5,
            half_fov: 10f64.to_radians(),
        };
        assert_eq!(crossings(&narrow, z, EAST, &d).len(), 0);
        assert!(narrow.sees(z, EAST, &d));
    }

    #[test]
    fn small_obstacle_wholly_in_range() {
        let z = DVec2::new(0.0, 0.0);
        let d = disc(0.8, 0.0, 0.2);
        assert!(S.sees(z, EAST, &d));
        assert_eq!(crossings(&S, z, EAST, &d).len(), 0);
    }
}
