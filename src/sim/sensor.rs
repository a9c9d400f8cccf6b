//! The range sensor (docs/algorithm.md, "Obstacle avoidance"): a field of view centred on the heading with
//! range r_s, against disc obstacles, in closed form.

use crate::geometry::{circle_circle, ray_circle, signed_angle, CircleIntersection, V2};

/// A disc obstacle: centre (m) and radius r_o (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Disc {
    pub center: V2,
    pub radius: f64,
}

impl Disc {
    /// Distance from `z` to the boundary; negative inside.
    pub fn clearance(&self, z: V2) -> f64 {
        (self.center - z).norm() - self.radius
    }
}

/// The sensor's geometry: range r_s (m) and half the field of view (rad).
#[derive(Clone, Copy, Debug)]
pub struct SensorSpec {
    pub range: f64,
    pub half_fov: f64,
}

impl SensorSpec {
    /// Whether the point `p` is within the field of view of a robot at `z` heading `u`.
    pub fn in_view(&self, z: V2, u: V2, p: V2) -> bool {
        let rel = p - z;
        if rel.norm2() == 0.0 {
            return true;
        }
        signed_angle(u, rel).abs() <= self.half_fov
    }

    fn in_range(&self, z: V2, p: V2) -> bool {
        (p - z).norm2() <= self.range * self.range
    }

    /// Whether any boundary point of `disc` lies within range and field of view.
    ///
    /// The boundary points within range form one arc A of the obstacle circle and the
    /// field of view is a cone K bounded by two rays from the robot. A ∩ K is non-empty
    /// iff an end of A lies in K, or A crosses one of K's rays, or (A the whole circle)
    /// its nearest point lies in K: so testing those finitely many points is exact.
    pub fn sees(&self, z: V2, u: V2, disc: &Disc) -> bool {
        let rel = disc.center - z;
        let dist = rel.norm();
        // Nearest boundary point beyond range, or the whole boundary beyond range from
        // deep inside: nothing to see.
        if dist - disc.radius > self.range || disc.radius - dist > self.range {
            return false;
        }
        let ok = |p: V2| self.in_range(z, p) && self.in_view(z, u, p);
        let nearest = if dist > 0.0 {
            disc.center - rel * (disc.radius / dist)
        } else {
            disc.center + u * disc.radius
        };
        if ok(nearest) {
            return true;
        }
        match circle_circle(z, self.range, disc.center, disc.radius) {
            CircleIntersection::Two(p, q) if ok(p) || ok(q) => return true,
            CircleIntersection::Tangent(p) if ok(p) => return true,
            _ => {}
        }
        let a = u.angle();
        for edge in [a + self.half_fov, a - self.half_fov] {
            let dir = V2::from_angle(edge);
            let (ts, k) = ray_circle(z, dir, disc.center, disc.radius);
            if ts[..k].iter().any(|&t| t <= self.range) {
                return true;
            }
        }
        false
    }

    /// The points where the sensing circle meets the obstacle boundary and that lie in
    /// the field of view (zero, one or two).
    pub fn boundary_crossings(&self, z: V2, u: V2, disc: &Disc) -> ([V2; 2], usize) {
        let mut out = [V2::default(); 2];
        let mut n = 0;
        let mut push = |p: V2| {
            if self.in_view(z, u, p) {
                out[n] = p;
                n += 1;
            }
        };
        match circle_circle(z, self.range, disc.center, disc.radius) {
            CircleIntersection::Two(p, q) => {
                push(p);
                push(q);
            }
            CircleIntersection::Tangent(p) => push(p),
            _ => {}
        }
        (out, n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    const S: SensorSpec = SensorSpec {
        range: 1.5,
        half_fov: FRAC_PI_2,
    };
    const EAST: V2 = V2::new(1.0, 0.0);

    fn disc(x: f64, y: f64, r: f64) -> Disc {
        Disc {
            center: V2::new(x, y),
            radius: r,
        }
    }

    #[test]
    fn sees_ahead_not_behind() {
        let z = V2::new(0.0, 0.0);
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
        let z = V2::new(0.0, 0.0);
        let d = disc(-0.2, 1.0, 0.5);
        if let CircleIntersection::Two(p, q) = circle_circle(z, S.range, d.center, d.radius) {
            assert!(!S.in_view(z, EAST, p) && !S.in_view(z, EAST, q));
        } else {
            panic!("the sensing circle should cross this disc twice");
        }
        let nearest = d.center - (d.center - z) * (d.radius / (d.center - z).norm());
        assert!(!S.in_view(z, EAST, nearest));
        assert!(S.sees(z, EAST, &d));
        // Facing west instead, the same disc is plainly visible; facing south it is not.
        assert!(S.sees(z, -EAST, &d));
        assert!(!S.sees(z, V2::new(0.0, -1.0), &d));
    }

    #[test]
    fn fov_filtering_of_crossings() {
        let z = V2::new(0.0, 0.0);
        // The sensing circle meets this disc at two points, both ahead.
        let d = disc(1.5, 0.0, 0.5);
        assert_eq!(S.boundary_crossings(z, EAST, &d).1, 2);
        assert_eq!(S.boundary_crossings(z, -EAST, &d).1, 0);
        // Facing north, the two crossings straddle the edge: x ≈ 1.42 > 0, y = ±0.48.
        let (pts, n) = S.boundary_crossings(z, V2::new(0.0, 1.0), &d);
        assert_eq!(n, 1);
        assert!(pts[0].y > 0.0);
        // A narrow 60° field of view sees neither crossing when they are ±19° off.
        let narrow = SensorSpec {
            range: 1.5,
            half_fov: 10f64.to_radians(),
        };
        assert_eq!(narrow.boundary_crossings(z, EAST, &d).1, 0);
        assert!(narrow.sees(z, EAST, &d));
    }

    #[test]
    fn small_obstacle_wholly_in_range() {
        let z = V2::new(0.0, 0.0);
        let d = disc(0.8, 0.0, 0.2);
        assert!(S.sees(z, EAST, &d));
        assert_eq!(S.boundary_crossings(z, EAST, &d).1, 0);
    }
}
