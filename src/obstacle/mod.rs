//! Obstacle shapes (docs/algorithm.md, "Obstacles of any shape"): discs, simple polygons
//! and walls (polylines swept by a disc), each answering the same exact geometric
//! queries, so the sensor, the mode switch and both avoidance laws never ask which shape
//! they face:
//!
//! - [`Shape::nearest`]: the nearest boundary point and the signed distance (negative
//!   inside);
//! - `Shape::ray_meets_enlarged`: whether a ray comes within d_o of the obstacle;
//! - `Shape::circle_crossings`: where a circle (the sensing circle) meets the boundary,
//!   and `Shape::meets_sector`: whether any boundary point lies in a sector (the
//!   sensor's view).
//!
//! Everything is closed form in f64 with `libm`, so it is bit-identical everywhere. The
//! renderer and the plots draw the same shapes from `Shape::outline`, the level set
//! at a given distance (the boundary itself, or the clearance outline at d_o), computed
//! in `outline.rs`; the segment, ray and circle primitives are in `crate::geometry`.
//!
//! This module is plain geometry: it knows nothing of robots or control laws.

mod outline;

use crate::geometry::{
    circle_circle, closest_on_segment, in_view, ray_circle, ray_segment_distance, segment_circle,
    segment_meets_sector, signed_area, unit, CircleIntersection,
};

use glam::DVec2;

/// A disc obstacle: centre (m) and radius r_o (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Disc {
    /// Centre o, m (world frame).
    pub center: DVec2,
    /// Radius r_o, m.
    pub radius: f64,
}

impl Disc {
    /// Distance from `z` to the boundary; negative inside.
    pub fn clearance(&self, z: DVec2) -> f64 {
        (self.center - z).length() - self.radius
    }
}

/// A closed simple polygon (convex or not, either winding), at least 3 vertices.
#[derive(Clone, Debug, PartialEq)]
pub struct Polygon {
    vertices: Vec<DVec2>,
    /// Whether the vertices run counter-clockwise (positive signed area).
    ccw: bool,
}

impl Polygon {
    /// A polygon through `vertices` (validated by the scenario loader: at least 3
    /// distinct vertices, no self-intersection).
    pub fn new(vertices: Vec<DVec2>) -> Polygon {
        let ccw = signed_area(&vertices) > 0.0;
        Polygon { vertices, ccw }
    }
    /// The vertices, in the order given.
    pub fn vertices(&self) -> &[DVec2] {
        &self.vertices
    }
    /// Edge k, from vertex k to vertex k + 1 (the last closes the polygon).
    fn edge(&self, k: usize) -> (DVec2, DVec2) {
        let n = self.vertices.len();
        (self.vertices[k], self.vertices[(k + 1) % n])
    }
    fn edges(&self) -> impl Iterator<Item = (DVec2, DVec2)> + '_ {
        (0..self.vertices.len()).map(|k| self.edge(k))
    }
    /// Whether `z` lies strictly inside (crossing number; points on the boundary may go
    /// either way, which only decides the sign of a zero distance).
    pub fn contains(&self, z: DVec2) -> bool {
        let mut inside = false;
        for (a, b) in self.edges() {
            if (a.y > z.y) != (b.y > z.y) {
                let x = a.x + (z.y - a.y) * (b.x - a.x) / (b.y - a.y);
                if z.x < x {
                    inside = !inside;
                }
            }
        }
        inside
    }
}

/// A wall: the polyline through `vertices` swept by a disc of diameter `thickness` (a
/// chain of capsules, round at the ends and at every joint).
#[derive(Clone, Debug, PartialEq)]
pub struct Wall {
    vertices: Vec<DVec2>,
    thickness: f64,
}

impl Wall {
    /// A wall along `vertices` (at least 2, no two consecutive equal) of `thickness` > 0.
    pub fn new(vertices: Vec<DVec2>, thickness: f64) -> Wall {
        Wall {
            vertices,
            thickness,
        }
    }
    /// The centre line's vertices, in order.
    pub fn vertices(&self) -> &[DVec2] {
        &self.vertices
    }
    /// The wall's thickness (the sweeping disc's diameter), m.
    pub fn thickness(&self) -> f64 {
        self.thickness
    }
    fn half(&self) -> f64 {
        0.5 * self.thickness
    }
    fn segments(&self) -> impl Iterator<Item = (DVec2, DVec2)> + '_ {
        self.vertices.windows(2).map(|w| (w[0], w[1]))
    }
    /// The nearest point of the centre line to `z` and its squared distance (ties: the
    /// first segment).
    fn nearest_on_line(&self, z: DVec2) -> (DVec2, f64, usize) {
        let mut best = (self.vertices[0], f64::INFINITY, 0);
        for (k, (a, b)) in self.segments().enumerate() {
            let (q, d2) = closest_on_segment(z, a, b);
            if d2 < best.1 {
                best = (q, d2, k);
            }
        }
        best
    }
    /// Distance from `z` to the centre line.
    fn line_distance(&self, z: DVec2) -> f64 {
        libm::sqrt(self.nearest_on_line(z).1)
    }
    /// Whether a point lies on the boundary rather than strictly inside another capsule
    /// of the chain (the test that trims the candidate pieces of the boundary).
    fn on_boundary(&self, p: DVec2, radius: f64) -> bool {
        self.line_distance(p) >= radius * (1.0 - 1e-9)
    }
}

/// An obstacle of any shape.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// A disc.
    Disc(Disc),
    /// A closed simple polygon.
    Polygon(Polygon),
    /// A polyline swept by a disc.
    Wall(Wall),
}

impl From<Disc> for Shape {
    fn from(d: Disc) -> Shape {
        Shape::Disc(d)
    }
}

impl Shape {
    /// The shape's name as scenario files spell it.
    pub fn kind(&self) -> &'static str {
        match self {
            Shape::Disc(_) => "disc",
            Shape::Polygon(_) => "polygon",
            Shape::Wall(_) => "wall",
        }
    }

    /// The disc, if this is one.
    pub fn as_disc(&self) -> Option<&Disc> {
        match self {
            Shape::Disc(d) => Some(d),
            _ => None,
        }
    }

    /// Signed distance from `z` to the boundary: positive outside, negative inside.
    pub fn clearance(&self, z: DVec2) -> f64 {
        match self {
            Shape::Disc(d) => d.clearance(z),
            _ => self.nearest(z).1,
        }
    }

    /// The nearest boundary point p(z) and the signed distance d(z) = ±|z − p|. Where
    /// several boundary points are nearest, the one on the edge (segment) of smallest
    /// index. Inside a wall the distance is −(w/2 − distance to the centre line), the
    /// depth below the nearest capsule's surface.
    pub fn nearest(&self, z: DVec2) -> (DVec2, f64) {
        match self {
            Shape::Disc(d) => {
                let rel = z - d.center;
                let len = rel.length();
                let p = if len > 0.0 {
                    d.center + rel * (d.radius / len)
                } else {
                    d.center + DVec2::new(d.radius, 0.0)
                };
                (p, d.clearance(z))
            }
            Shape::Polygon(poly) => {
                let mut best = (poly.vertices[0], f64::INFINITY);
                for (a, b) in poly.edges() {
                    let (q, d2) = closest_on_segment(z, a, b);
                    if d2 < best.1 {
                        best = (q, d2);
                    }
                }
                let d = libm::sqrt(best.1);
                (best.0, if poly.contains(z) { -d } else { d })
            }
            Shape::Wall(w) => {
                let (q, d2, k) = w.nearest_on_line(z);
                let dist = libm::sqrt(d2);
                let h = w.half();
                let p = if dist > 0.0 {
                    q + (z - q) * (h / dist)
                } else {
                    let (a, b) = (w.vertices[k], w.vertices[k + 1]);
                    let t = b - a;
                    q + t.perp() * (h / t.length())
                };
                (p, dist - h)
            }
        }
    }

    /// Whether the ray from `z` along `dir` (any length > 0) meets the obstacle enlarged
    /// by `d_o`: some point ahead on the ray is closer than d_o to the obstacle and closer
    /// than `z` is. A robot near the boundary whose ray runs parallel to it or away from
    /// it does not meet it; that is what lets a boundary follower leave AVOID. For a disc
    /// this is exactly `geometry::ray_meets_disc` with radius r_o + d_o (outside the
    /// disc); from inside a polygon or a wall (a robot that has collided) every ray meets
    /// it, so the robot stays in AVOID until it is out again.
    pub(crate) fn ray_meets_enlarged(&self, z: DVec2, dir: DVec2, d_o: f64) -> bool {
        if let Shape::Disc(d) = self {
            return crate::geometry::ray_meets_disc(z, dir, d.center, d.radius + d_o);
        }
        let len = dir.length();
        if len == 0.0 {
            return false;
        }
        let u = dir * (1.0 / len);
        match self {
            Shape::Disc(_) => unreachable!("handled above"),
            Shape::Polygon(poly) => {
                let here = self.clearance(z);
                if here < 0.0 {
                    return true;
                }
                let bar = d_o.min(here);
                poly.edges()
                    .any(|(a, b)| ray_segment_distance(z, u, a, b) < bar)
            }
            Shape::Wall(w) => {
                let here = w.line_distance(z);
                if here < w.half() {
                    return true;
                }
                let bar = (w.half() + d_o).min(here);
                w.segments()
                    .any(|(a, b)| ray_segment_distance(z, u, a, b) < bar)
            }
        }
    }

    /// Calls `f` with every point where the circle (c, r) meets the boundary.
    pub(crate) fn circle_crossings(&self, c: DVec2, r: f64, mut f: impl FnMut(DVec2)) {
        match self {
            Shape::Disc(d) => match circle_circle(c, r, d.center, d.radius) {
                CircleIntersection::Two(p, q) => {
                    f(p);
                    f(q);
                }
                CircleIntersection::Tangent(p) => f(p),
                _ => {}
            },
            Shape::Polygon(poly) => {
                for (a, b) in poly.edges() {
                    segment_circle(a, b, c, r, &mut f);
                }
            }
            Shape::Wall(w) => {
                let h = w.half();
                let mut g = |p: DVec2| {
                    if w.on_boundary(p, h) {
                        f(p)
                    }
                };
                for &v in &w.vertices {
                    match circle_circle(c, r, v, h) {
                        CircleIntersection::Two(p, q) => {
                            g(p);
                            g(q);
                        }
                        CircleIntersection::Tangent(p) => g(p),
                        _ => {}
                    }
                }
                for (a, b) in w.segments() {
                    for (p, q) in sides(a, b, h) {
                        segment_circle(p, q, c, r, &mut g);
                    }
                }
            }
        }
    }

    /// Whether some boundary point lies in the sector of radius `r` around `z`, within
    /// `half_fov` of the unit heading `u` (for a robot outside the obstacle).
    ///
    /// From outside, the sector (star-shaped from `z`) meets the boundary iff it meets
    /// the obstacle; a wall is a union of capsules, each bounded by two side segments and
    /// two circles, so testing those pieces is exact without trimming them.
    pub(crate) fn meets_sector(&self, z: DVec2, u: DVec2, r: f64, half_fov: f64) -> bool {
        match self {
            Shape::Disc(d) => disc_meets_sector(d, z, u, r, half_fov),
            Shape::Polygon(poly) => poly
                .edges()
                .any(|(a, b)| segment_meets_sector(a, b, z, u, r, half_fov)),
            Shape::Wall(w) => {
                let h = w.half();
                w.vertices.iter().any(|&v| {
                    disc_meets_sector(
                        &Disc {
                            center: v,
                            radius: h,
                        },
                        z,
                        u,
                        r,
                        half_fov,
                    )
                }) || w.segments().any(|(a, b)| {
                    sides(a, b, h)
                        .into_iter()
                        .any(|(p, q)| segment_meets_sector(p, q, z, u, r, half_fov))
                })
            }
        }
    }

    /// The axis-aligned bounding box (lower-left, upper-right).
    pub(crate) fn bbox(&self) -> (DVec2, DVec2) {
        let points = |vs: &[DVec2], pad: f64| {
            let (mut lo, mut hi) = (
                DVec2::new(f64::MAX, f64::MAX),
                DVec2::new(f64::MIN, f64::MIN),
            );
            for v in vs {
                lo = DVec2::new(lo.x.min(v.x), lo.y.min(v.y));
                hi = DVec2::new(hi.x.max(v.x), hi.y.max(v.y));
            }
            (lo - DVec2::new(pad, pad), hi + DVec2::new(pad, pad))
        };
        match self {
            Shape::Disc(d) => {
                let r = DVec2::new(d.radius, d.radius);
                (d.center - r, d.center + r)
            }
            Shape::Polygon(p) => points(&p.vertices, 0.0),
            Shape::Wall(w) => points(&w.vertices, w.half()),
        }
    }

    /// The outline at distance `offset` ≥ 0 outside the obstacle (0: the boundary; d_o:
    /// the clearance outline, with round joins at convex corners), as polylines whose
    /// points lie on it and are at most `step` apart. Closed loops repeat their first
    /// point. Pieces of the candidate curves that lie nearer than `offset` to the shape
    /// are trimmed, with their ends found by bisection, so the outline is exact to
    /// rounding at the points and to the chord error step²/(8 r) between them.
    ///
    /// Computed afresh on each call (a shape of thousands of vertices takes
    /// milliseconds): the renderer keeps the ones it draws every frame
    /// (`render::scene::Outlines`).
    pub(crate) fn outline(&self, offset: f64, step: f64) -> Vec<Vec<DVec2>> {
        outline::outline(self, offset, step.max(1e-6))
    }
}

/// The two side segments of the capsule around a → b with radius `h` (left, right).
pub(super) fn sides(a: DVec2, b: DVec2, h: f64) -> [(DVec2, DVec2); 2] {
    let t = b - a;
    let n = t.perp() * (h / t.length());
    [(a + n, b + n), (a - n, b - n)]
}

/// Whether the circle of disc `d` has a point within `r` of `z` and within `half_fov`
/// of `u`: the boundary points within range form one arc; it meets the cone iff an end
/// of the arc (or, for a whole circle in range, its nearest point) lies in the cone, or
/// it crosses one of the cone's edge rays within range.
fn disc_meets_sector(d: &Disc, z: DVec2, u: DVec2, r: f64, half_fov: f64) -> bool {
    let rel = d.center - z;
    let dist = rel.length();
    if dist - d.radius > r || d.radius - dist > r {
        return false;
    }
    let ok = |p: DVec2| (p - z).length_squared() <= r * r && in_view(z, u, half_fov, p);
    let nearest = if dist > 0.0 {
        d.center - rel * (d.radius / dist)
    } else {
        d.center + u * d.radius
    };
    if ok(nearest) {
        return true;
    }
    match circle_circle(z, r, d.center, d.radius) {
        CircleIntersection::Two(p, q) if ok(p) || ok(q) => return true,
        CircleIntersection::Tangent(p) if ok(p) => return true,
        _ => {}
    }
    let a = u.to_angle();
    for edge in [a + half_fov, a - half_fov] {
        let dir = unit(edge);
        let (ts, k) = ray_circle(z, dir, d.center, d.radius);
        if ts[..k].iter().any(|&t| t <= r) {
            return true;
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::signed_angle;
    use rand_chacha::rand_core::{RngCore, SeedableRng};
    use std::f64::consts::{FRAC_PI_2, PI};

    struct Rng(rand_chacha::ChaCha8Rng);
    impl Rng {
        fn new(seed: u64) -> Rng {
            Rng(rand_chacha::ChaCha8Rng::seed_from_u64(seed))
        }
        fn unit(&mut self) -> f64 {
            (self.0.next_u64() >> 11) as f64 / (1u64 << 53) as f64
        }
        fn in_box(&mut self, lo: f64, hi: f64) -> DVec2 {
            DVec2::new(lo + (hi - lo) * self.unit(), lo + (hi - lo) * self.unit())
        }
    }

    /// A square of side 2 rotated 30° about (0, 0) (counter-clockwise vertices).
    fn rotated_square() -> Shape {
        let (c, s) = (libm::cos(PI / 6.0), libm::sin(PI / 6.0));
        let rot = |x: f64, y: f64| DVec2::new(c * x - s * y, s * x + c * y);
        Shape::Polygon(Polygon::new(vec![
            rot(-1.0, -1.0),
            rot(1.0, -1.0),
            rot(1.0, 1.0),
            rot(-1.0, 1.0),
        ]))
    }

    /// A U open towards −x (clockwise vertices, to test the other winding).
    fn u_shape() -> Shape {
        let ccw = vec![
            DVec2::new(0.0, -2.0),
            DVec2::new(2.0, -2.0),
            DVec2::new(2.0, 2.0),
            DVec2::new(0.0, 2.0),
            DVec2::new(0.0, 1.4),
            DVec2::new(1.4, 1.4),
            DVec2::new(1.4, -1.4),
            DVec2::new(0.0, -1.4),
        ];
        Shape::Polygon(Polygon::new(ccw.into_iter().rev().collect()))
    }

    fn zigzag_wall() -> Shape {
        Shape::Wall(Wall::new(
            vec![
                DVec2::new(-2.0, 0.0),
                DVec2::new(0.0, 1.0),
                DVec2::new(1.0, -1.0),
                DVec2::new(2.5, -0.5),
            ],
            0.4,
        ))
    }

    fn disc() -> Shape {
        Shape::Disc(Disc {
            center: DVec2::new(0.3, -0.2),
            radius: 1.1,
        })
    }

    fn shapes() -> Vec<Shape> {
        vec![disc(), rotated_square(), u_shape(), zigzag_wall()]
    }

    /// Dense samples of each shape's boundary, by brute force from its definition: the
    /// polygon's edges, and for a wall the points of the capsules' surfaces that no other
    /// capsule covers; with whether a point is inside (membership by definition).
    fn boundary_samples(shape: &Shape, n: usize) -> Vec<DVec2> {
        match shape {
            Shape::Disc(d) => (0..n)
                .map(|k| d.center + unit(2.0 * PI * k as f64 / n as f64) * d.radius)
                .collect(),
            Shape::Polygon(p) => p
                .edges()
                .flat_map(|(a, b)| (0..n).map(move |k| a + (b - a) * (k as f64 / n as f64)))
                .collect(),
            Shape::Wall(w) => {
                let h = w.half();
                let mut out = Vec::new();
                for (a, b) in w.segments() {
                    for (p, q) in sides(a, b, h) {
                        out.extend((0..n).map(|k| p + (q - p) * (k as f64 / n as f64)));
                    }
                }
                for &v in &w.vertices {
                    out.extend((0..n).map(|k| v + unit(2.0 * PI * k as f64 / n as f64) * h));
                }
                out.retain(|&p| !inside_by_definition(shape, p, 1e-9));
                out
            }
        }
    }

    /// Whether `p` lies inside the shape by more than `eps` (membership by definition:
    /// the disc's radius, the polygon's winding number, the wall's capsules).
    fn inside_by_definition(shape: &Shape, p: DVec2, eps: f64) -> bool {
        match shape {
            Shape::Disc(d) => (p - d.center).length() < d.radius - eps,
            Shape::Polygon(poly) => {
                // Winding number by summed angles.
                let wind: f64 = poly.edges().map(|(a, b)| signed_angle(a - p, b - p)).sum();
                let near_edge = poly
                    .edges()
                    .any(|(a, b)| closest_on_segment(p, a, b).1 < eps * eps);
                wind.abs() > PI && !near_edge
            }
            Shape::Wall(w) => w
                .segments()
                .any(|(a, b)| libm::sqrt(closest_on_segment(p, a, b).1) < w.half() - eps),
        }
    }

    #[test]
    fn signed_distance_matches_brute_force_sampling() {
        let mut rng = Rng::new(11);
        for shape in shapes() {
            let samples = boundary_samples(&shape, 2000);
            for _ in 0..400 {
                let z = rng.in_box(-4.0, 4.0);
                let (p, d) = shape.nearest(z);
                let brute = samples
                    .iter()
                    .map(|&q| (q - z).length())
                    .fold(f64::INFINITY, f64::min);
                // The sampled boundary is within a sample spacing of the true one.
                assert!(
                    (d.abs() - brute).abs() < 3e-3,
                    "{}: |d| = {} but sampling gives {brute} at {z:?}",
                    shape.kind(),
                    d.abs()
                );
                assert!(((p - z).length() - d.abs()).abs() < 1e-9);
                let inside = inside_by_definition(&shape, z, 0.0);
                assert_eq!(d < 0.0, inside, "{}: sign at {z:?}", shape.kind());
                assert_eq!(shape.clearance(z), d);
            }
        }
    }

    #[test]
    fn nearest_ties_pick_the_first_edge() {
        // Inside a square, on the diagonal: two edges equally near; the first one wins.
        let sq = Shape::Polygon(Polygon::new(vec![
            DVec2::new(0.0, 0.0),
            DVec2::new(2.0, 0.0),
            DVec2::new(2.0, 2.0),
            DVec2::new(0.0, 2.0),
        ]));
        let (p, d) = sq.nearest(DVec2::new(0.5, 0.5));
        assert_eq!(p, DVec2::new(0.5, 0.0));
        assert_eq!(d, -0.5);
    }

    #[test]
    fn enlarged_ray_test_matches_sampling_along_the_ray() {
        let mut rng = Rng::new(13);
        let d_o = 0.5f64;
        let mut met = [0, 0];
        for shape in shapes() {
            for _ in 0..600 {
                let z = rng.in_box(-4.0, 4.0);
                let here = shape.clearance(z);
                if here < 1e-3 {
                    continue;
                }
                let u = unit(2.0 * PI * rng.unit());
                // Brute force: the least clearance along the ray, sampled.
                let least = (1..6000)
                    .map(|k| shape.clearance(z + u * (k as f64 * 2e-3)).max(0.0))
                    .fold(f64::INFINITY, f64::min);
                let bar = d_o.min(here);
                let got = shape.ray_meets_enlarged(z, u * 3.0, d_o);
                met[usize::from(got)] += 1;
                if (least - bar).abs() > 2e-3 {
                    assert_eq!(
                        got,
                        least < bar,
                        "{} from {z:?} along {u:?}: least {least}, bar {bar}",
                        shape.kind()
                    );
                }
            }
        }
        assert!(met[0] > 100 && met[1] > 100, "{met:?}");
    }

    #[test]
    fn disc_enlarged_rule_is_the_disc_ray_test() {
        // The general rule (a point ahead closer than d_o and than z) is what
        // ray_meets_disc decides for a disc seen from outside.
        let d = Disc {
            center: DVec2::new(2.0, 0.3),
            radius: 0.75,
        };
        let poly_like = |z: DVec2, u: DVec2| {
            let here = d.clearance(z);
            let least = (1..20000)
                .map(|k| d.clearance(z + u * (k as f64 * 1e-3)).max(0.0))
                .fold(f64::INFINITY, f64::min);
            least < 0.5f64.min(here)
        };
        let mut rng = Rng::new(14);
        for _ in 0..500 {
            let z = rng.in_box(-2.0, 5.0);
            if d.clearance(z) < 1e-2 {
                continue;
            }
            let u = unit(2.0 * PI * rng.unit());
            let exact = Shape::Disc(d).ray_meets_enlarged(z, u, 0.5);
            let perp = libm::fabs(u.perp_dot(d.center - z));
            if (perp - 1.25).abs() > 1e-2 && (u.dot(d.center - z)).abs() > 1e-2 {
                assert_eq!(exact, poly_like(z, u), "at {z:?} along {u:?}");
            }
        }
    }

    #[test]
    fn circle_crossings_lie_on_the_boundary_and_circle_and_are_all_found() {
        let mut rng = Rng::new(15);
        for shape in shapes() {
            let samples = boundary_samples(&shape, 4000);
            for _ in 0..200 {
                let c = rng.in_box(-4.0, 4.0);
                let r = 0.3 + 2.0 * rng.unit();
                let mut got = Vec::new();
                shape.circle_crossings(c, r, |p| got.push(p));
                for &p in &got {
                    assert!(((p - c).length() - r).abs() < 1e-9);
                    assert!(shape.clearance(p).abs() < 1e-9, "{}", shape.kind());
                }
                // Brute force: the boundary samples where |q − c| − r changes sign
                // along the boundary lie next to a reported crossing.
                let side: Vec<bool> = samples.iter().map(|&q| (q - c).length() < r).collect();
                for k in 1..samples.len() {
                    let (a, b) = (samples[k - 1], samples[k]);
                    if side[k] != side[k - 1] && (a - b).length() < 0.01 {
                        assert!(
                            got.iter().any(|&p| (p - a).length() < 0.011),
                            "{}: a crossing near {a:?} missed (circle {c:?}, {r})",
                            shape.kind()
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn sector_test_matches_sampling_the_boundary() {
        let mut rng = Rng::new(16);
        let mut seen = [0, 0];
        for shape in shapes() {
            let samples = boundary_samples(&shape, 3000);
            for _ in 0..400 {
                let z = rng.in_box(-4.0, 4.0);
                if shape.clearance(z) < 1e-3 {
                    continue;
                }
                let u = unit(2.0 * PI * rng.unit());
                let (r, half) = (1.5, if rng.unit() < 0.5 { FRAC_PI_2 } else { 0.4 });
                let got = shape.meets_sector(z, u, r, half);
                seen[usize::from(got)] += 1;
                let inside = |q: DVec2, slack: f64| {
                    (q - z).length() <= r + slack
                        && signed_angle(u, q - z).abs() <= half + slack / (q - z).length()
                };
                let strict = samples.iter().any(|&q| inside(q, -3e-3));
                let loose = samples.iter().any(|&q| inside(q, 3e-3));
                if strict {
                    assert!(got, "{}: missed at {z:?} {u:?}", shape.kind());
                }
                if !loose {
                    assert!(!got, "{}: false sighting at {z:?} {u:?}", shape.kind());
                }
            }
        }
        assert!(seen[0] > 100 && seen[1] > 100, "{seen:?}");
    }

    #[test]
    fn outlines_lie_at_their_distance_and_cover_it() {
        for shape in shapes() {
            for offset in [0.0, 0.5] {
                let pieces = shape.outline(offset, 0.01);
                assert!(!pieces.is_empty());
                for piece in pieces.iter() {
                    for &p in piece {
                        assert!(
                            (shape.clearance(p) - offset).abs() < 1e-6,
                            "{} at {offset}: {p:?} is at {}",
                            shape.kind(),
                            shape.clearance(p)
                        );
                    }
                }
                // Coverage: points at that distance found by marching out from the
                // boundary along rays from the centre are near some outline point.
                let (lo, hi) = shape.bbox();
                let mid = (lo + hi) * 0.5;
                let points: Vec<DVec2> = pieces.iter().flatten().copied().collect();
                for k in 0..90 {
                    let u = unit(2.0 * PI * k as f64 / 90.0);
                    let far = mid + u * 10.0;
                    // Walk in from far away to the first point at the distance, then
                    // bisect.
                    let out = |t: f64| shape.clearance(far - u * t) > offset;
                    let coarse = (0..2000)
                        .map(|i| i as f64 * 1e-2)
                        .find(|&t| !out(t))
                        .expect("reaches the outline");
                    let (mut a, mut b) = (coarse - 1e-2, coarse);
                    for _ in 0..40 {
                        let m = 0.5 * (a + b);
                        if out(m) {
                            a = m;
                        } else {
                            b = m;
                        }
                    }
                    let q = far - u * b;
                    assert!(
                        points.iter().any(|&p| (p - q).length() < 0.011),
                        "{} at {offset}: outline misses {q:?}",
                        shape.kind()
                    );
                }
            }
        }
    }

    #[test]
    fn winding_does_not_matter() {
        let a = rotated_square();
        let Shape::Polygon(p) = &a else {
            unreachable!()
        };
        let b = Shape::Polygon(Polygon::new(p.vertices().iter().rev().copied().collect()));
        let mut rng = Rng::new(17);
        for _ in 0..200 {
            let z = rng.in_box(-3.0, 3.0);
            assert!((a.clearance(z) - b.clearance(z)).abs() < 1e-12);
            let u = unit(2.0 * PI * rng.unit());
            assert_eq!(
                a.ray_meets_enlarged(z, u, 0.5),
                b.ray_meets_enlarged(z, u, 0.5)
            );
        }
        let pa = a.outline(0.5, 0.01);
        let pb = b.outline(0.5, 0.01);
        let len = |ps: &[Vec<DVec2>]| -> f64 {
            ps.iter()
                .map(|p| p.windows(2).map(|w| (w[1] - w[0]).length()).sum::<f64>())
                .sum()
        };
        // Perimeter of the rounded square: 4·2 + 2π·0.5.
        let want = 8.0 + PI;
        assert!((len(&pa) - want).abs() < 1e-3, "{}", len(&pa));
        assert!((len(&pb) - want).abs() < 1e-3, "{}", len(&pb));
    }

    #[test]
    fn clearance_outlines_come_back_as_closed_loops() {
        // A convex polygon's, a straight wall's and the U's (its mouth, 2.8 m, is wider
        // than 2 d_o, so the outline runs into the pocket and out again) clearance
        // outline is one closed loop, whatever the winding.
        let count_loops = |shape: &Shape| {
            let pieces = shape.outline(0.5, 0.01);
            for p in pieces.iter() {
                assert!(
                    (p[0] - p[p.len() - 1]).length() < 1e-6,
                    "{}: an open piece",
                    shape.kind()
                );
            }
            pieces.len()
        };
        assert_eq!(count_loops(&rotated_square()), 1);
        assert_eq!(count_loops(&u_shape()), 1);
        assert_eq!(count_loops(&zigzag_wall()), 1);
        let line = Shape::Wall(Wall::new(
            vec![DVec2::new(0.0, 0.0), DVec2::new(3.0, 0.0)],
            0.4,
        ));
        assert_eq!(count_loops(&line), 1);
        // A polygon of many sides: still one loop (the dash pattern runs on round it).
        let many = Shape::Polygon(Polygon::new(
            (0..512)
                .map(|k| unit(2.0 * PI * k as f64 / 512.0) * 3.0)
                .collect(),
        ));
        assert_eq!(count_loops(&many), 1);
    }
}
