//! The `[[obstacles]]` list: discs, walls and polygons, each checked on its own.

use crate::geometry::segments_touch;
use crate::obstacle::{Disc, Polygon, Shape, Wall};
use crate::scenario::file::ObstacleSection;
use crate::scenario::limits::MAX_VERTICES;
use crate::scenario::problems::Problems;
use glam::DVec2;

/// The `[[obstacles]]` tables: each a disc (`center`, `radius`), a `polygon` or a `wall`
/// with `thickness`. One that is not valid is left out (with its problems).
pub(super) fn obstacles(p: &mut Problems, list: &[ObstacleSection]) -> Vec<Shape> {
    let mut obstacles = Vec::new();
    for (k, o) in list.iter().enumerate() {
        let key = format!("obstacles.{k}");
        let disc = o.center.is_some() || o.radius.is_some();
        let given: Vec<&str> = [
            (disc, "center/radius"),
            (o.polygon.is_some(), "polygon"),
            (o.wall.is_some(), "wall"),
        ]
        .iter()
        .filter(|g| g.0)
        .map(|g| g.1)
        .collect();
        if given.len() > 1 {
            p.add(
                &key,
                format!(
                    "takes one shape: a disc (center and radius), a polygon, or a wall (got {})",
                    given.join(" and ")
                ),
            );
            continue;
        }
        if o.thickness.is_some() && o.wall.is_none() {
            p.add(
                &format!("{key}.thickness"),
                "belongs to a wall (wall = [[x, y], ...])",
            );
        }
        let shape = if let Some(vs) = &o.polygon {
            polygon(p, &format!("{key}.polygon"), vs).map(|v| Shape::Polygon(Polygon::new(v)))
        } else if let Some(vs) = &o.wall {
            let thickness = match o.thickness {
                Some(_) => Some(p.positive(&format!("{key}.thickness"), o.thickness, 1.0)),
                None => {
                    p.add(&format!("{key}.thickness"), "is required for a wall (m)");
                    None
                }
            };
            let line = polyline(p, &format!("{key}.wall"), vs, 2);
            line.zip(thickness)
                .map(|(v, w)| Shape::Wall(Wall::new(v, w)))
        } else {
            let center = match &o.center {
                Some(c) => p.pair(&format!("{key}.center"), c),
                None => {
                    p.add(
                        &format!("{key}.center"),
                        "is required (or give polygon = [[x, y], ...] or wall = [[x, y], ...])",
                    );
                    None
                }
            };
            let radius = match o.radius {
                Some(_) => p.positive(&format!("{key}.radius"), o.radius, 1.0),
                None => {
                    p.add(&format!("{key}.radius"), "is required");
                    1.0
                }
            };
            center.map(|center| Shape::Disc(Disc { center, radius }))
        };
        obstacles.extend(shape);
    }
    obstacles
}

/// A list of at least `min` points, finite, no two consecutive equal, at most
/// [`MAX_VERTICES`].
fn polyline(p: &mut Problems, key: &str, vs: &[Vec<f64>], min: usize) -> Option<Vec<DVec2>> {
    if vs.len() > MAX_VERTICES {
        p.add(
            key,
            format!("has {} vertices; at most {MAX_VERTICES}", vs.len()),
        );
        return None;
    }
    let mut out = Vec::with_capacity(vs.len());
    let mut ok = true;
    for (i, v) in vs.iter().enumerate() {
        match p.pair(&format!("{key}.{i}"), v) {
            Some(q) if out.last() == Some(&q) => {
                p.add(
                    &format!("{key}.{i}"),
                    format!("repeats the vertex before it ({}, {})", q.x, q.y),
                );
                ok = false;
            }
            Some(q) => out.push(q),
            None => ok = false,
        }
    }
    if !ok {
        return None;
    }
    if out.len() < min {
        p.add(
            key,
            format!("needs at least {min} distinct vertices (got {})", out.len()),
        );
        return None;
    }
    Some(out)
}

/// A simple polygon: at least 3 distinct vertices (a last vertex equal to the first is
/// dropped), no edge crossing or touching another except at their shared vertex, and no
/// edge doubling back on the one before.
fn polygon(p: &mut Problems, key: &str, vs: &[Vec<f64>]) -> Option<Vec<DVec2>> {
    let mut v = polyline(p, key, vs, 3)?;
    if v.len() > 3 && v.first() == v.last() {
        v.pop();
    }
    let n = v.len();
    if n < 3 || v.first() == v.last() {
        p.add(
            key,
            format!("needs at least 3 distinct vertices (got {})", n.min(2)),
        );
        return None;
    }
    let edge = |i: usize| (v[i], v[(i + 1) % n]);
    for i in 0..n {
        let (a, b) = edge(i);
        let (_, c) = edge((i + 1) % n);
        let (e, f) = (b - a, c - b);
        if e.perp_dot(f) == 0.0 && e.dot(f) < 0.0 {
            p.add(
                &format!("{key}.{}", (i + 1) % n),
                "the polygon doubles back on itself here (its edges overlap); a polygon must be simple",
            );
            return None;
        }
        for j in i + 2..n {
            if i == 0 && j == n - 1 {
                continue;
            }
            let (c, d) = edge(j);
            if segments_touch(a, b, c, d) {
                p.add(
                    &format!("{key}.{i}"),
                    format!(
                        "the edge from vertex {i} to {} meets the edge from vertex {j} to {}; a polygon must be simple (no self-intersection)",
                        (i + 1) % n,
                        (j + 1) % n
                    ),
                );
                return None;
            }
        }
    }
    Some(v)
}
