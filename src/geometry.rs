//! Plane geometry in f64: a small vector type, angles, circle and ray intersections.
//!
//! Everything here is closed form and uses `libm` for transcendental functions so that
//! results are bit-identical on every platform (see docs/algorithm.md, "Initial conditions and determinism").

use std::ops::{Add, Mul, Neg, Sub};

/// A point or vector in the plane, in metres.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct V2 {
    pub x: f64,
    pub y: f64,
}

impl V2 {
    pub const fn new(x: f64, y: f64) -> Self {
        Self { x, y }
    }
    /// Unit vector at angle `a` (radians, counter-clockwise from +x).
    pub fn from_angle(a: f64) -> Self {
        Self::new(libm::cos(a), libm::sin(a))
    }
    pub fn dot(self, o: V2) -> f64 {
        self.x * o.x + self.y * o.y
    }
    /// z component of the 3-D cross product: > 0 when `o` is counter-clockwise of `self`.
    pub fn cross(self, o: V2) -> f64 {
        self.x * o.y - self.y * o.x
    }
    pub fn norm2(self) -> f64 {
        self.dot(self)
    }
    pub fn norm(self) -> f64 {
        libm::sqrt(self.norm2())
    }
    /// Perpendicular, rotated +90°.
    pub fn perp(self) -> V2 {
        V2::new(-self.y, self.x)
    }
    pub fn angle(self) -> f64 {
        libm::atan2(self.y, self.x)
    }
}

impl Add for V2 {
    type Output = V2;
    fn add(self, o: V2) -> V2 {
        V2::new(self.x + o.x, self.y + o.y)
    }
}
impl Sub for V2 {
    type Output = V2;
    fn sub(self, o: V2) -> V2 {
        V2::new(self.x - o.x, self.y - o.y)
    }
}
impl Mul<f64> for V2 {
    type Output = V2;
    fn mul(self, k: f64) -> V2 {
        V2::new(self.x * k, self.y * k)
    }
}
impl Neg for V2 {
    type Output = V2;
    fn neg(self) -> V2 {
        V2::new(-self.x, -self.y)
    }
}

/// Wraps an angle to (-π, π].
#[inline]
pub fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::PI;
    if a > -PI && a <= PI {
        return a;
    }
    let two_pi = 2.0 * PI;
    let mut r = a - two_pi * libm::floor((a + PI) / two_pi);
    // r is now in [-π, π); move -π to +π to honour the half-open interval.
    if r <= -PI {
        r += two_pi;
    }
    if r > PI {
        r -= two_pi;
    }
    r
}

/// Signed angle from direction `a` to direction `b`, in (-π, π], positive counter-clockwise.
pub fn signed_angle(a: V2, b: V2) -> f64 {
    libm::atan2(a.cross(b), a.dot(b))
}

/// How two circles meet.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CircleIntersection {
    /// Too far apart to touch.
    Disjoint,
    /// One circle lies strictly inside the other.
    Contained,
    /// Same centre and radius: every point is shared.
    Coincident,
    /// Touching at one point (externally or internally).
    Tangent(V2),
    /// Two crossing points; the first is on the left of the line from `c0` to `c1`.
    Two(V2, V2),
}

/// Closed-form intersection of circle (c0, r0) with circle (c1, r1): the review's
/// eqs. 13–17 for the sensing circle against a disc obstacle.
pub fn circle_circle(c0: V2, r0: f64, c1: V2, r1: f64) -> CircleIntersection {
    let d_vec = c1 - c0;
    let d2 = d_vec.norm2();
    let d = libm::sqrt(d2);
    if d == 0.0 {
        return if r0 == r1 {
            CircleIntersection::Coincident
        } else {
            CircleIntersection::Contained
        };
    }
    if d > r0 + r1 {
        return CircleIntersection::Disjoint;
    }
    if d < (r0 - r1).abs() {
        return CircleIntersection::Contained;
    }
    // a: distance from c0 to the chord's midpoint along c0→c1.
    let a = (d2 + r0 * r0 - r1 * r1) / (2.0 * d);
    let h2 = r0 * r0 - a * a;
    let u = d_vec * (1.0 / d);
    let mid = c0 + u * a;
    if h2 <= 0.0 {
        return CircleIntersection::Tangent(mid);
    }
    let h = libm::sqrt(h2);
    let off = u.perp() * h;
    CircleIntersection::Two(mid + off, mid - off)
}

/// Points where the ray z + t·dir (t ≥ 0, `dir` a unit vector) crosses the circle
/// (o, r), nearest first. At most two.
pub fn ray_circle(z: V2, dir: V2, o: V2, r: f64) -> ([f64; 2], usize) {
    let rel = z - o;
    let b = rel.dot(dir);
    let c = rel.norm2() - r * r;
    let disc = b * b - c;
    if disc < 0.0 {
        return ([0.0; 2], 0);
    }
    let s = libm::sqrt(disc);
    let (t0, t1) = (-b - s, -b + s);
    let mut out = [0.0; 2];
    let mut n = 0;
    for t in [t0, t1] {
        if t >= 0.0 {
            out[n] = t;
            n += 1;
        }
    }
    (out, n)
}

/// Whether the ray from `z` along `dir` (any length > 0) passes through the open disc
/// (o, r) ahead of the robot: the closest approach lies ahead (t* > 0) and is closer than
/// r. A robot on or inside the disc whose ray points away from the centre does not meet
/// it; that is what lets a boundary follower at clearance ≈ d_o leave AVOID.
pub fn ray_meets_disc(z: V2, dir: V2, o: V2, r: f64) -> bool {
    let len = dir.norm();
    if len == 0.0 {
        return false;
    }
    let u = dir * (1.0 / len);
    let rel = o - z;
    let t_star = rel.dot(u);
    if t_star <= 0.0 {
        return false;
    }
    let perp2 = rel.norm2() - t_star * t_star;
    perp2 < r * r
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn close(a: V2, b: V2) -> bool {
        (a - b).norm() < 1e-12
    }

    #[test]
    fn two_point_intersection_is_on_both_circles() {
        let (c0, r0, c1, r1) = (V2::new(0.0, 0.0), 1.5, V2::new(2.0, 0.5), 1.0);
        match circle_circle(c0, r0, c1, r1) {
            CircleIntersection::Two(p, q) => {
                for pt in [p, q] {
                    assert!(((pt - c0).norm() - r0).abs() < 1e-12);
                    assert!(((pt - c1).norm() - r1).abs() < 1e-12);
                }
                // First point is left of c0→c1.
                assert!((c1 - c0).cross(p - c0) > 0.0);
                assert!((c1 - c0).cross(q - c0) < 0.0);
            }
            other => panic!("expected two points, got {other:?}"),
        }
    }

    #[test]
    fn symmetric_intersection_has_known_coordinates() {
        // Circles of radius 1 centred at (0,0) and (1,0) meet at (1/2, ±√3/2).
        let r = circle_circle(V2::new(0.0, 0.0), 1.0, V2::new(1.0, 0.0), 1.0);
        let h = libm::sqrt(3.0) / 2.0;
        assert_eq!(
            r,
            CircleIntersection::Two(V2::new(0.5, h), V2::new(0.5, -h))
        );
    }

    #[test]
    fn tangent_external_and_internal() {
        match circle_circle(V2::new(0.0, 0.0), 1.0, V2::new(3.0, 0.0), 2.0) {
            CircleIntersection::Tangent(p) => assert!(close(p, V2::new(1.0, 0.0))),
            other => panic!("external tangent, got {other:?}"),
        }
        match circle_circle(V2::new(0.0, 0.0), 3.0, V2::new(1.0, 0.0), 2.0) {
            CircleIntersection::Tangent(p) => assert!(close(p, V2::new(3.0, 0.0))),
            other => panic!("internal tangent, got {other:?}"),
        }
    }

    #[test]
    fn contained_disjoint_coincident() {
        assert_eq!(
            circle_circle(V2::new(0.0, 0.0), 3.0, V2::new(0.5, 0.0), 1.0),
            CircleIntersection::Contained
        );
        assert_eq!(
            circle_circle(V2::new(0.0, 0.0), 0.5, V2::new(0.2, 0.0), 2.0),
            CircleIntersection::Contained
        );
        assert_eq!(
            circle_circle(V2::new(0.0, 0.0), 1.0, V2::new(5.0, 0.0), 1.0),
            CircleIntersection::Disjoint
        );
        assert_eq!(
            circle_circle(V2::new(1.0, 1.0), 1.0, V2::new(1.0, 1.0), 1.0),
            CircleIntersection::Coincident
        );
    }

    #[test]
    fn ray_meets_disc_ahead_only() {
        let o = V2::new(3.0, 0.4);
        assert!(ray_meets_disc(V2::new(0.0, 0.0), V2::new(1.0, 0.0), o, 0.5));
        assert!(!ray_meets_disc(
            V2::new(0.0, 0.0),
            V2::new(-1.0, 0.0),
            o,
            0.5
        ));
        assert!(!ray_meets_disc(
            V2::new(0.0, 0.0),
            V2::new(1.0, 0.0),
            o,
            0.3
        ));
        // On the boundary, pointing tangentially: does not meet.
        assert!(!ray_meets_disc(
            V2::new(3.0, -0.1),
            V2::new(1.0, 0.0),
            o,
            0.5
        ));
    }

    #[test]
    fn ray_circle_distances() {
        let (t, n) = ray_circle(V2::new(0.0, 0.0), V2::new(1.0, 0.0), V2::new(3.0, 0.0), 1.0);
        assert_eq!(n, 2);
        assert!((t[0] - 2.0).abs() < 1e-12 && (t[1] - 4.0).abs() < 1e-12);
        let (_, n) = ray_circle(V2::new(0.0, 0.0), V2::new(0.0, 1.0), V2::new(3.0, 0.0), 1.0);
        assert_eq!(n, 0);
    }

    #[test]
    fn wrap_keeps_half_open_interval() {
        assert_eq!(wrap_angle(PI), PI);
        assert_eq!(wrap_angle(-PI), PI);
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(PI + 0.1) - (-PI + 0.1)).abs() < 1e-12);
        assert_eq!(wrap_angle(0.3), 0.3);
        assert!((signed_angle(V2::new(1.0, 0.0), V2::new(0.0, 1.0)) - PI / 2.0).abs() < 1e-15);
    }
}
