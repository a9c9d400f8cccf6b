//! Plane geometry in f64 over `glam::DVec2`: angles, circle and ray intersections.
//!
//! Everything here is closed form and uses `libm` for transcendental functions so that
//! results are bit-identical on every platform (see docs/algorithm.md, "Initial conditions and determinism").

use glam::DVec2;

/// Unit vector at angle `a` (radians, counter-clockwise from +x), as `(cos a, sin a)`
/// with `libm::cos` and `libm::sin` called separately.
///
/// Kept instead of `DVec2::from_angle`: with glam's `libm` feature that one calls
/// `libm::sincos`, a different routine whose last bit is not promised to match, and the
/// committed digests (tests/digests.txt) were made with separate `cos` and `sin`.
#[inline]
pub(crate) fn unit(a: f64) -> DVec2 {
    DVec2::new(libm::cos(a), libm::sin(a))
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
pub(crate) fn signed_angle(a: DVec2, b: DVec2) -> f64 {
    libm::atan2(a.perp_dot(b), a.dot(b))
}

/// How two circles meet.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum CircleIntersection {
    /// Too far apart to touch.
    Disjoint,
    /// One circle lies strictly inside the other.
    Contained,
    /// Same centre and radius: every point is shared.
    Coincident,
    /// Touching at one point (externally or internally).
    Tangent(DVec2),
    /// Two crossing points; the first is on the left of the line from `c0` to `c1`.
    Two(DVec2, DVec2),
}

/// Closed-form intersection of circle (c0, r0) with circle (c1, r1): the review's
/// eqs. 13–17 for the sensing circle against a disc obstacle.
pub(crate) fn circle_circle(c0: DVec2, r0: f64, c1: DVec2, r1: f64) -> CircleIntersection {
    let d_vec = c1 - c0;
    let d2 = d_vec.length_squared();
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
pub(crate) fn ray_circle(z: DVec2, dir: DVec2, o: DVec2, r: f64) -> ([f64; 2], usize) {
    let rel = z - o;
    let b = rel.dot(dir);
    let c = rel.length_squared() - r * r;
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
pub(crate) fn ray_meets_disc(z: DVec2, dir: DVec2, o: DVec2, r: f64) -> bool {
    let len = dir.length();
    if len == 0.0 {
        return false;
    }
    let u = dir * (1.0 / len);
    let rel = o - z;
    let t_star = rel.dot(u);
    if t_star <= 0.0 {
        return false;
    }
    let perp2 = rel.length_squared() - t_star * t_star;
    perp2 < r * r
}

/// The point a fraction `s` of the way from `a` to `b` (exactly `b` at s ≥ 1).
pub(crate) fn lerp(a: DVec2, b: DVec2, s: f64) -> DVec2 {
    if s >= 1.0 {
        b
    } else {
        a + (b - a) * s
    }
}

/// The signed area of a closed polygon, positive counter-clockwise (shoelace).
pub(crate) fn signed_area(vs: &[DVec2]) -> f64 {
    let n = vs.len();
    (0..n).map(|k| vs[k].perp_dot(vs[(k + 1) % n])).sum::<f64>() * 0.5
}

/// The point of segment a–b nearest to `z`, and its squared distance.
pub(crate) fn closest_on_segment(z: DVec2, a: DVec2, b: DVec2) -> (DVec2, f64) {
    let t = b - a;
    let len2 = t.length_squared();
    let s = if len2 > 0.0 {
        ((z - a).dot(t) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let q = if s <= 0.0 {
        a
    } else if s >= 1.0 {
        b
    } else {
        a + t * s
    };
    (q, (z - q).length_squared())
}

/// Whether the closed segments a–b and c–d have a point in common.
pub(crate) fn segments_touch(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> bool {
    let orient = |p: DVec2, q: DVec2, r: DVec2| {
        let x = (q - p).perp_dot(r - p);
        if x > 0.0 {
            1
        } else if x < 0.0 {
            -1
        } else {
            0
        }
    };
    let on = |p: DVec2, q: DVec2, r: DVec2| {
        r.x >= p.x.min(q.x) && r.x <= p.x.max(q.x) && r.y >= p.y.min(q.y) && r.y <= p.y.max(q.y)
    };
    let (o1, o2, o3, o4) = (
        orient(a, b, c),
        orient(a, b, d),
        orient(c, d, a),
        orient(c, d, b),
    );
    if o1 != o2 && o3 != o4 {
        return true;
    }
    (o1 == 0 && on(a, b, c))
        || (o2 == 0 && on(a, b, d))
        || (o3 == 0 && on(c, d, a))
        || (o4 == 0 && on(c, d, b))
}

/// Where the ray z + t·u (t ≥ 0, `u` unit) first meets segment a–b. A segment lying
/// along the ray is met at its nearest point ahead.
pub(crate) fn ray_segment(z: DVec2, u: DVec2, a: DVec2, b: DVec2) -> Option<f64> {
    let e = b - a;
    let denom = u.perp_dot(e);
    let w = a - z;
    if denom == 0.0 {
        // Parallel: met only if collinear, then at the nearest endpoint ahead (or at z).
        if w.perp_dot(u) != 0.0 {
            return None;
        }
        let (ta, tb) = (w.dot(u), (b - z).dot(u));
        let (lo, hi) = (ta.min(tb), ta.max(tb));
        return if hi < 0.0 { None } else { Some(lo.max(0.0)) };
    }
    let t = w.perp_dot(e) / denom;
    let s = w.perp_dot(u) / denom;
    if t >= 0.0 && (0.0..=1.0).contains(&s) {
        Some(t)
    } else {
        None
    }
}

/// Distance from `p` to the ray z + t·u (t ≥ 0, `u` unit).
fn ray_point_distance(z: DVec2, u: DVec2, p: DVec2) -> f64 {
    let w = p - z;
    let t = w.dot(u);
    if t <= 0.0 {
        w.length()
    } else {
        libm::fabs(u.perp_dot(w))
    }
}

/// Distance between the ray z + t·u (t ≥ 0, `u` unit) and segment a–b: zero if they
/// meet, else attained at an end of one of them.
pub(crate) fn ray_segment_distance(z: DVec2, u: DVec2, a: DVec2, b: DVec2) -> f64 {
    if ray_segment(z, u, a, b).is_some() {
        return 0.0;
    }
    let at_z = libm::sqrt(closest_on_segment(z, a, b).1);
    at_z.min(ray_point_distance(z, u, a))
        .min(ray_point_distance(z, u, b))
}

/// The parameter interval of segment a–b (a + s (b − a), s ∈ [0, 1]) inside the closed
/// disc (c, r), if any.
pub(crate) fn segment_in_disc(a: DVec2, b: DVec2, c: DVec2, r: f64) -> Option<(f64, f64)> {
    let e = b - a;
    let w = a - c;
    let qa = e.length_squared();
    let qb = w.dot(e);
    let qc = w.length_squared() - r * r;
    let disc = qb * qb - qa * qc;
    if disc < 0.0 || qa == 0.0 {
        return if qc <= 0.0 { Some((0.0, 1.0)) } else { None };
    }
    let sq = libm::sqrt(disc);
    let (s0, s1) = ((-qb - sq) / qa, (-qb + sq) / qa);
    let (lo, hi) = (s0.max(0.0), s1.min(1.0));
    (lo <= hi).then_some((lo, hi))
}

/// Calls `f` with the points where segment a–b crosses the circle (c, r).
pub(crate) fn segment_circle(a: DVec2, b: DVec2, c: DVec2, r: f64, f: &mut impl FnMut(DVec2)) {
    let e = b - a;
    let w = a - c;
    let qa = e.length_squared();
    if qa == 0.0 {
        return;
    }
    let qb = w.dot(e);
    let qc = w.length_squared() - r * r;
    let disc = qb * qb - qa * qc;
    if disc < 0.0 {
        return;
    }
    let sq = libm::sqrt(disc);
    let s0 = (-qb - sq) / qa;
    let s1 = (-qb + sq) / qa;
    if (0.0..=1.0).contains(&s0) {
        f(a + e * s0);
    }
    if sq > 0.0 && (0.0..=1.0).contains(&s1) {
        f(a + e * s1);
    }
}

/// Whether `p` is within `half_fov` of the unit heading `u` seen from `z` (the point
/// `z` itself counts as in view).
pub(crate) fn in_view(z: DVec2, u: DVec2, half_fov: f64, p: DVec2) -> bool {
    let rel = p - z;
    rel.length_squared() == 0.0 || signed_angle(u, rel).abs() <= half_fov
}

/// Whether segment a–b has a point within `r` of `z` and within `half_fov` of `u`. The
/// part within range is one sub-segment; it meets the cone iff an end lies in the cone
/// or it crosses one of the cone's two edge rays.
pub(crate) fn segment_meets_sector(
    a: DVec2,
    b: DVec2,
    z: DVec2,
    u: DVec2,
    r: f64,
    half_fov: f64,
) -> bool {
    let Some((s0, s1)) = segment_in_disc(a, b, z, r) else {
        return false;
    };
    let (p0, p1) = (lerp(a, b, s0), lerp(a, b, s1));
    if in_view(z, u, half_fov, p0) || in_view(z, u, half_fov, p1) {
        return true;
    }
    let heading = u.to_angle();
    [heading + half_fov, heading - half_fov]
        .iter()
        .any(|&edge| ray_segment(z, unit(edge), p0, p1).is_some())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn close(a: DVec2, b: DVec2) -> bool {
        (a - b).length() < 1e-12
    }

    #[test]
    fn two_point_intersection_is_on_both_circles() {
        let (c0, r0, c1, r1) = (DVec2::new(0.0, 0.0), 1.5, DVec2::new(2.0, 0.5), 1.0);
        match circle_circle(c0, r0, c1, r1) {
            CircleIntersection::Two(p, q) => {
                for pt in [p, q] {
                    assert!(((pt - c0).length() - r0).abs() < 1e-12);
                    assert!(((pt - c1).length() - r1).abs() < 1e-12);
                }
                // First point is left of c0→c1.
                assert!((c1 - c0).perp_dot(p - c0) > 0.0);
                assert!((c1 - c0).perp_dot(q - c0) < 0.0);
            }
            other => panic!("expected two points, got {other:?}"),
        }
    }

    #[test]
    fn symmetric_intersection_has_known_coordinates() {
        // Circles of radius 1 centred at (0,0) and (1,0) meet at (1/2, ±√3/2).
        let r = circle_circle(DVec2::new(0.0, 0.0), 1.0, DVec2::new(1.0, 0.0), 1.0);
        let h = libm::sqrt(3.0) / 2.0;
        assert_eq!(
            r,
            CircleIntersection::Two(DVec2::new(0.5, h), DVec2::new(0.5, -h))
        );
    }

    #[test]
    fn tangent_external_and_internal() {
        match circle_circle(DVec2::new(0.0, 0.0), 1.0, DVec2::new(3.0, 0.0), 2.0) {
            CircleIntersection::Tangent(p) => assert!(close(p, DVec2::new(1.0, 0.0))),
            other => panic!("external tangent, got {other:?}"),
        }
        match circle_circle(DVec2::new(0.0, 0.0), 3.0, DVec2::new(1.0, 0.0), 2.0) {
            CircleIntersection::Tangent(p) => assert!(close(p, DVec2::new(3.0, 0.0))),
            other => panic!("internal tangent, got {other:?}"),
        }
    }

    #[test]
    fn contained_disjoint_coincident() {
        assert_eq!(
            circle_circle(DVec2::new(0.0, 0.0), 3.0, DVec2::new(0.5, 0.0), 1.0),
            CircleIntersection::Contained
        );
        assert_eq!(
            circle_circle(DVec2::new(0.0, 0.0), 0.5, DVec2::new(0.2, 0.0), 2.0),
            CircleIntersection::Contained
        );
        assert_eq!(
            circle_circle(DVec2::new(0.0, 0.0), 1.0, DVec2::new(5.0, 0.0), 1.0),
            CircleIntersection::Disjoint
        );
        assert_eq!(
            circle_circle(DVec2::new(1.0, 1.0), 1.0, DVec2::new(1.0, 1.0), 1.0),
            CircleIntersection::Coincident
        );
    }

    #[test]
    fn ray_meets_disc_ahead_only() {
        let o = DVec2::new(3.0, 0.4);
        assert!(ray_meets_disc(
            DVec2::new(0.0, 0.0),
            DVec2::new(1.0, 0.0),
            o,
            0.5
        ));
        assert!(!ray_meets_disc(
            DVec2::new(0.0, 0.0),
            DVec2::new(-1.0, 0.0),
            o,
            0.5
        ));
        assert!(!ray_meets_disc(
            DVec2::new(0.0, 0.0),
            DVec2::new(1.0, 0.0),
            o,
            0.3
        ));
        // On the boundary, pointing tangentially: does not meet.
        assert!(!ray_meets_disc(
            DVec2::new(3.0, -0.1),
            DVec2::new(1.0, 0.0),
            o,
            0.5
        ));
    }

    #[test]
    fn ray_circle_distances() {
        let (t, n) = ray_circle(
            DVec2::new(0.0, 0.0),
            DVec2::new(1.0, 0.0),
            DVec2::new(3.0, 0.0),
            1.0,
        );
        assert_eq!(n, 2);
        assert!((t[0] - 2.0).abs() < 1e-12 && (t[1] - 4.0).abs() < 1e-12);
        let (_, n) = ray_circle(
            DVec2::new(0.0, 0.0),
            DVec2::new(0.0, 1.0),
            DVec2::new(3.0, 0.0),
            1.0,
        );
        assert_eq!(n, 0);
    }

    #[test]
    fn wrap_keeps_half_open_interval() {
        assert_eq!(wrap_angle(PI), PI);
        assert_eq!(wrap_angle(-PI), PI);
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(PI + 0.1) - (-PI + 0.1)).abs() < 1e-12);
        assert_eq!(wrap_angle(0.3), 0.3);
        assert!(
            (signed_angle(DVec2::new(1.0, 0.0), DVec2::new(0.0, 1.0)) - PI / 2.0).abs() < 1e-15
        );
    }
}
