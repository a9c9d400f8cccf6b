//! The outline of an obstacle at a distance outside it (0: its boundary; d_o: the
//! clearance outline the renderer and the plots dash): the candidate curves (offset
//! edges and the arcs round every vertex) trimmed where they come nearer than the offset
//! to the shape, with the ends found by bisection, and chained into as few polylines as
//! possible. Pure: the caller keeps what it reuses.

use super::{sides, Shape};
use crate::geometry::{closest_on_segment, lerp, unit};
use glam::DVec2;

/// The outline of `shape` at `offset` ≥ 0, points at most `step` (> 0) apart; see
/// [`Shape::outline`].
pub(super) fn outline(shape: &Shape, offset: f64, step: f64) -> Vec<Vec<DVec2>> {
    match shape {
        Shape::Disc(d) => vec![arc_points(d.center, d.radius + offset, 0.0, step)],
        Shape::Polygon(poly) if offset == 0.0 => {
            let mut ring: Vec<DVec2> = Vec::new();
            for (a, b) in poly.edges() {
                let n = ((b - a).length() / step).ceil().max(1.0) as usize;
                for k in 0..n {
                    ring.push(lerp(a, b, k as f64 / n as f64));
                }
            }
            ring.push(poly.vertices[0]);
            vec![ring]
        }
        Shape::Polygon(poly) => {
            let sign = if poly.ccw { -1.0 } else { 1.0 };
            let edges: Vec<(DVec2, DVec2)> = poly.edges().collect();
            let mut pieces = Vec::new();
            for &(a, b) in &edges {
                let t = b - a;
                let out = t.perp() * (sign * offset / t.length());
                let (p, q) = (a + out, b + out);
                let near = Near::of(&edges, box_of(&[p, q], 0.0), offset);
                trimmed(
                    &mut pieces,
                    |s| lerp(p, q, s),
                    samples(t.length(), step),
                    &|x| near.clear_of(x, offset),
                );
            }
            let n = poly.vertices.len();
            for k in 0..n {
                let (a, v, c) = (
                    poly.vertices[(k + n - 1) % n],
                    poly.vertices[k],
                    poly.vertices[(k + 1) % n],
                );
                // Traversed counter-clockwise, the outside of a convex turn is the
                // outward side; clockwise, the reverse.
                let hint = if poly.ccw {
                    outside_of_turn(a, v, c)
                } else {
                    outside_of_turn(c, v, a)
                };
                let near = Near::of(&edges, box_of(&[v], offset), offset);
                trimmed_circle(&mut pieces, (v, offset), hint, step, &|x| {
                    near.clear_of(x, offset)
                });
            }
            chain(pieces, offset.max(step) * 1e-5)
        }
        Shape::Wall(w) => {
            let radius = w.half() + offset;
            let segments: Vec<(DVec2, DVec2)> = w.segments().collect();
            let mut pieces = Vec::new();
            for &(a, b) in &segments {
                for (p, q) in sides(a, b, radius) {
                    let near = Near::of(&segments, box_of(&[p, q], 0.0), radius);
                    trimmed(
                        &mut pieces,
                        |s| lerp(p, q, s),
                        samples((q - p).length(), step),
                        &|x| near.clear_of(x, radius),
                    );
                }
            }
            let vs = &w.vertices;
            for (k, &v) in vs.iter().enumerate() {
                // Ends: the cap's middle points away from the wall; joints: the
                // outside of the turn.
                let hint = if k == 0 {
                    (vs[0] - vs[1]).to_angle()
                } else if k == vs.len() - 1 {
                    (vs[k] - vs[k - 1]).to_angle()
                } else {
                    outside_of_turn(vs[k - 1], v, vs[k + 1])
                };
                let near = Near::of(&segments, box_of(&[v], radius), radius);
                trimmed_circle(&mut pieces, (v, radius), hint, step, &|x| {
                    near.clear_of(x, radius)
                });
            }
            chain(pieces, radius.max(step) * 1e-5)
        }
    }
}

/// The segments (polygon edges or a wall's centre line) that may come within `reach` of
/// a candidate piece of an outline, found by bounding boxes: a point of the piece is on
/// the outline iff none of them is nearer than `reach` (for an outward offset, a point
/// that fell inside the shape has some edge nearer than the offset too), so testing
/// these alone is exact and keeps a shape of thousands of vertices cheap to draw.
struct Near(Vec<(DVec2, DVec2)>);

impl Near {
    fn of(segments: &[(DVec2, DVec2)], (lo, hi): (DVec2, DVec2), reach: f64) -> Near {
        let pad = reach * (1.0 + 1e-6) + 1e-9;
        Near(
            segments
                .iter()
                .filter(|(a, b)| {
                    a.x.min(b.x) <= hi.x + pad
                        && a.x.max(b.x) >= lo.x - pad
                        && a.y.min(b.y) <= hi.y + pad
                        && a.y.max(b.y) >= lo.y - pad
                })
                .copied()
                .collect(),
        )
    }
    /// Whether `p` is at least `reach` (less rounding) from every segment.
    fn clear_of(&self, p: DVec2, reach: f64) -> bool {
        let bar = reach * (1.0 - 1e-12);
        self.0
            .iter()
            .all(|&(a, b)| libm::sqrt(closest_on_segment(p, a, b).1) >= bar)
    }
}

/// Joins pieces whose ends meet (within `tol`) into as few polylines as possible, so a
/// dash pattern runs on across the joins (pieces may be joined either way round).
/// Ends are bucketed on a grid of cell `tol` and looked up with their neighbours, so
/// this is linear in the number of pieces.
fn chain(pieces: Vec<Vec<DVec2>>, tol: f64) -> Vec<Vec<DVec2>> {
    use std::collections::BTreeMap;
    let cell = |p: DVec2| ((p.x / tol).floor() as i64, (p.y / tol).floor() as i64);
    // Each piece's two ends: (piece, whether it is the last point).
    let mut ends: BTreeMap<(i64, i64), Vec<(usize, bool)>> = BTreeMap::new();
    for (k, p) in pieces.iter().enumerate() {
        for (at_end, q) in [(false, p[0]), (true, p[p.len() - 1])] {
            ends.entry(cell(q)).or_default().push((k, at_end));
        }
    }
    let mut used = vec![false; pieces.len()];
    let find = |used: &[bool], q: DVec2| -> Option<(usize, bool)> {
        let (cx, cy) = cell(q);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for &(k, at_end) in ends.get(&(cx + dx, cy + dy)).into_iter().flatten() {
                    let p = &pieces[k];
                    let e = if at_end { p[p.len() - 1] } else { p[0] };
                    if !used[k] && (e - q).length() <= tol {
                        return Some((k, at_end));
                    }
                }
            }
        }
        None
    };
    let mut out = Vec::new();
    for start in 0..pieces.len() {
        if used[start] {
            continue;
        }
        used[start] = true;
        let mut line = pieces[start].clone();
        while let Some((k, at_end)) = find(&used, line[line.len() - 1]) {
            used[k] = true;
            let next = &pieces[k];
            if at_end {
                line.extend(next.iter().rev().skip(1));
            } else {
                line.extend(next.iter().skip(1));
            }
        }
        out.push(line);
    }
    out
}

/// The bounding box of `points` grown by `pad`.
fn box_of(points: &[DVec2], pad: f64) -> (DVec2, DVec2) {
    let (mut lo, mut hi) = (points[0], points[0]);
    for p in points {
        lo = DVec2::new(lo.x.min(p.x), lo.y.min(p.y));
        hi = DVec2::new(hi.x.max(p.x), hi.y.max(p.y));
    }
    (lo - DVec2::new(pad, pad), hi + DVec2::new(pad, pad))
}

/// Points of the circle (c, r) from angle `a0` round, at most `step` apart, closed.
fn arc_points(c: DVec2, r: f64, a0: f64, step: f64) -> Vec<DVec2> {
    let n = ((std::f64::consts::TAU * r / step).ceil() as usize).clamp(12, 4096);
    (0..=n)
        .map(|k| {
            let a = a0 + std::f64::consts::TAU * (k % n) as f64 / n as f64;
            c + unit(a) * r
        })
        .collect()
}

/// Samples of a segment of length `len` at most `step` apart.
fn samples(len: f64, step: f64) -> usize {
    ((len / step).ceil() as usize).clamp(1, 1 << 16)
}

/// Appends to `out` the runs of the curve `at(s)`, s ∈ [0, 1], sampled at `n` + 1
/// evenly spaced points, where `keep` holds; each run's ends are refined by bisection to
/// where `keep` changes.
fn trimmed(
    out: &mut Vec<Vec<DVec2>>,
    at: impl Fn(f64) -> DVec2,
    n: usize,
    keep: &impl Fn(DVec2) -> bool,
) {
    let edge = |kept: f64, dropped: f64| {
        let (mut k, mut d) = (kept, dropped);
        for _ in 0..48 {
            let m = 0.5 * (k + d);
            if keep(at(m)) {
                k = m;
            } else {
                d = m;
            }
        }
        k
    };
    let mut run: Vec<DVec2> = Vec::new();
    let mut prev: Option<(f64, bool)> = None;
    for i in 0..=n {
        let s = i as f64 / n as f64;
        let k = keep(at(s));
        match (prev, k) {
            (Some((ps, false)), true) => run.push(at(edge(s, ps))),
            (Some((ps, true)), false) => {
                run.push(at(edge(ps, s)));
                out.push(std::mem::take(&mut run));
            }
            _ => {}
        }
        if k {
            run.push(at(s));
        }
        prev = Some((s, k));
    }
    if run.len() >= 2 {
        out.push(run);
    }
}

/// [`trimmed`] over the whole circle (c, r), sampled on a grid of angles through `hint`
/// (a direction known to lie in the kept arc, if there is one, so that an arc narrower
/// than the sample spacing is not missed), starting where `keep` fails so that a kept
/// arc is not cut in two at the start (a circle kept whole comes back closed).
fn trimmed_circle(
    out: &mut Vec<Vec<DVec2>>,
    (c, r): (DVec2, f64),
    hint: f64,
    step: f64,
    keep: &impl Fn(DVec2) -> bool,
) {
    if r <= 0.0 {
        return;
    }
    let n = ((std::f64::consts::TAU * r / step).ceil() as usize).clamp(12, 4096);
    let angle = |k: usize| hint + std::f64::consts::TAU * k as f64 / n as f64;
    let start = (0..n).find(|&k| !keep(c + unit(angle(k)) * r));
    match start {
        None => out.push(arc_points(c, r, hint, step)),
        Some(k0) => {
            let a0 = angle(k0);
            let at = |s: f64| c + unit(a0 + std::f64::consts::TAU * s) * r;
            trimmed(out, at, n, keep);
        }
    }
}

/// The direction, from the joint b of a → b → c, of the middle of the arc that rounds the
/// joint on the outside of its turn (for a polygon traversed counter-clockwise, its
/// convex side).
fn outside_of_turn(a: DVec2, b: DVec2, c: DVec2) -> f64 {
    let (d1, d2) = (b - a, c - b);
    let (n1, n2) = (
        d1.perp() * (1.0 / d1.length()),
        d2.perp() * (1.0 / d2.length()),
    );
    let mid = n1 + n2;
    let mid = if mid.length_squared() > 0.0 { mid } else { d1 };
    // Turning left, the outside is on the right.
    if d1.perp_dot(d2) > 0.0 {
        (-mid).to_angle()
    } else {
        mid.to_angle()
    }
}
