//! Formation shapes: the `[formation]` section (listed offsets or a generated shape,
//! and the heading mode) and the generators of `shape_offsets`.

use std::f64::consts::PI;

use super::file::{FormationSection, InitialSection};
use super::limits::MAX_ROBOTS;
use super::problems::Problems;
use crate::sim::TravelMode;
use glam::DVec2;

/// The generated shapes (docs/algorithm.md, "Formation control law", has every formula).
/// With i = 1..n the robot's number and s the spacing:
///
/// - `line`: the review's Table 2 line, generalised: X_i = 0, Y_i = (i − n)·s, so robot n
///   is at Y = 0 and robot 1 at −(n − 1)·s (Table 2 at n = 5, s = 0.5: Y = −2 … 0);
/// - `delta`: the review's Table 2 delta, generalised: with the apex a = ⌈n/2⌉,
///   X_i = 2s·(a − 1 − |i − a|), Y_i = (i − a − 1)·s (Table 2 at n = 5, s = 0.5:
///   C = [0 −1.5; 1 −1; 2 −0.5; 1 0; 0 0.5], robot 3 at the apex, 2 m ahead of 1 and 5);
/// - `wedge`: robot 1 at the apex (0, 0), the others in pairs behind it, (−r·s, ±r·s)
///   with r = ⌈k/2⌉ for k = i − 1 and the + sign for odd k (the delta shipped before
///   the literal Table 2 was known);
/// - `grid` and `circle` as written below.
pub fn shape_offsets(
    shape: &str,
    count: usize,
    spacing: f64,
    columns: usize,
) -> Option<Vec<DVec2>> {
    let s = spacing;
    let n = count as f64;
    let out = match shape {
        "line" => (0..count)
            .map(|k| DVec2::new(0.0, (k as f64 + 1.0 - n) * s))
            .collect(),
        "delta" => {
            let apex = count.div_ceil(2) as f64;
            (0..count)
                .map(|k| {
                    let i = k as f64 + 1.0;
                    DVec2::new(
                        2.0 * s * (apex - 1.0 - (i - apex).abs()),
                        (i - apex - 1.0) * s,
                    )
                })
                .collect()
        }
        "wedge" => (0..count)
            .map(|i| {
                if i == 0 {
                    DVec2::new(0.0, 0.0)
                } else {
                    let row = i.div_ceil(2) as f64;
                    let side = if i % 2 == 1 { 1.0 } else { -1.0 };
                    DVec2::new(-row * s, side * row * s)
                }
            })
            .collect(),
        "grid" => {
            let cols = columns.max(1);
            (0..count)
                .map(|i| DVec2::new(-((i / cols) as f64) * s, (i % cols) as f64 * s))
                .collect()
        }
        "circle" => {
            // Circumference count·spacing, so neighbours on the circle are `spacing` apart.
            let radius = count as f64 * s / (2.0 * PI);
            (0..count)
                .map(|i| {
                    let a = 2.0 * PI * i as f64 / count as f64;
                    DVec2::new(radius * libm::cos(a), radius * libm::sin(a))
                })
                .collect()
        }
        _ => return None,
    };
    Some(out)
}

/// The names [`shape_offsets`] knows.
const SHAPES: [&str; 5] = ["line", "delta", "wedge", "grid", "circle"];

/// The shape names, quoted, joined by `sep` and the last by `last`.
fn shape_names(sep: &str, last: &str) -> String {
    let [head @ .., tail] = SHAPES;
    let head: Vec<String> = head.iter().map(|s| format!("{s:?}")).collect();
    format!("{}{last}{tail:?}", head.join(sep))
}

/// The `[formation]` section: the slot offsets C_i (empty after a problem) and the
/// frame of travel. `initial` gives the default count: as many robots as it lists poses.
pub(super) fn formation(
    p: &mut Problems,
    f: Option<&FormationSection>,
    initial: &InitialSection,
) -> (Vec<DVec2>, TravelMode) {
    let Some(f) = f else {
        p.add(
            "formation",
            format!(
                "is required: give formation.offsets = [[x, y], ...] or formation.shape = {}",
                shape_names(" | ", " | ")
            ),
        );
        return (Vec::new(), TravelMode::XAxis);
    };
    let travel = p.choice(
        "formation.heading",
        f.heading.as_deref(),
        TravelMode::XAxis,
        &[
            ("x_axis", TravelMode::XAxis),
            ("consensus", TravelMode::Consensus),
        ],
    );
    let offsets = match (&f.offsets, &f.shape) {
        (Some(_), Some(_)) => {
            p.add("formation", "give either offsets or shape, not both");
            Vec::new()
        }
        (Some(list), None) => listed(p, f, list),
        (None, Some(shape)) => generated(p, f, shape, initial),
        (None, None) => {
            p.add(
                "formation",
                format!(
                    "needs offsets = [[x, y], ...] or shape = {}",
                    shape_names(" | ", " | ")
                ),
            );
            Vec::new()
        }
    };
    (offsets, travel)
}

/// `formation.offsets = [[x, y], ...]`.
fn listed(p: &mut Problems, f: &FormationSection, list: &[Vec<f64>]) -> Vec<DVec2> {
    if f.count.is_some() || f.spacing.is_some() || f.columns.is_some() {
        p.add(
            "formation",
            "count, spacing and columns go with shape, not with offsets",
        );
    }
    if list.is_empty() {
        p.add("formation.offsets", "must list at least one robot");
    }
    if list.len() > MAX_ROBOTS {
        p.add(
            "formation.offsets",
            format!("more than {MAX_ROBOTS} robots"),
        );
        return Vec::new();
    }
    let mut out = Vec::with_capacity(list.len());
    for (i, o) in list.iter().enumerate() {
        if let Some(v) = p.pair(&format!("formation.offsets[{i}]"), o) {
            out.push(v);
        }
    }
    out
}

/// `formation.shape` with `count`, `spacing` and `columns`.
fn generated(
    p: &mut Problems,
    f: &FormationSection,
    shape: &str,
    initial: &InitialSection,
) -> Vec<DVec2> {
    let default_count = initial.poses.as_ref().map(|v| v.len() as i64).unwrap_or(5);
    let count = f.count.unwrap_or(default_count);
    if count < 1 || count as usize > MAX_ROBOTS {
        p.add(
            "formation.count",
            format!("must be between 1 and {MAX_ROBOTS} (got {count})"),
        );
        return Vec::new();
    }
    let count = count as usize;
    let spacing = p.positive("formation.spacing", f.spacing, 0.5);
    let columns = match f.columns {
        None => (count as f64).sqrt().ceil() as usize,
        Some(c) if c >= 1 => c as usize,
        Some(c) => {
            p.add("formation.columns", format!("must be at least 1 (got {c})"));
            1
        }
    };
    if f.columns.is_some() && shape != "grid" {
        p.add("formation.columns", "only applies to shape = \"grid\"");
    }
    match shape_offsets(shape, count, spacing, columns) {
        Some(v) => v,
        None => {
            p.add(
                "formation.shape",
                format!("must be {} (got {shape:?})", shape_names(", ", " or ")),
            );
            Vec::new()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn xy(v: &[DVec2]) -> Vec<(f64, f64)> {
        v.iter().map(|o| (o.x, o.y)).collect()
    }

    #[test]
    fn line_and_delta_at_five_robots_are_table_2() {
        // The review's Table 2, rows (X_i, Y_i) for robots 1..5, typed from the paper.
        let line = shape_offsets("line", 5, 0.5, 0).unwrap();
        assert_eq!(
            xy(&line),
            [
                (0.0, -2.0),
                (0.0, -1.5),
                (0.0, -1.0),
                (0.0, -0.5),
                (0.0, 0.0)
            ]
        );
        let delta = shape_offsets("delta", 5, 0.5, 0).unwrap();
        assert_eq!(
            xy(&delta),
            [
                (0.0, -1.5),
                (1.0, -1.0),
                (2.0, -0.5),
                (1.0, 0.0),
                (0.0, 0.5)
            ]
        );
    }

    #[test]
    fn shapes_follow_their_formulas() {
        let line = shape_offsets("line", 3, 0.5, 0).unwrap();
        assert_eq!(xy(&line), [(0.0, -1.0), (0.0, -0.5), (0.0, 0.0)]);
        // Other counts keep the apex in the middle (robot ⌈n/2⌉), rows 2s apart.
        let delta = shape_offsets("delta", 3, 0.5, 0).unwrap();
        assert_eq!(xy(&delta), [(0.0, -1.0), (1.0, -0.5), (0.0, 0.0)]);
        let delta = shape_offsets("delta", 7, 1.0, 0).unwrap();
        assert_eq!(xy(&delta)[3], (6.0, -1.0));
        assert_eq!(xy(&delta)[0], (0.0, -4.0));
        let wedge = shape_offsets("wedge", 5, 0.5, 0).unwrap();
        assert_eq!(
            xy(&wedge),
            [
                (0.0, 0.0),
                (-0.5, 0.5),
                (-0.5, -0.5),
                (-1.0, 1.0),
                (-1.0, -1.0)
            ]
        );
        let grid = shape_offsets("grid", 5, 1.0, 2).unwrap();
        assert_eq!(
            xy(&grid),
            [
                (0.0, 0.0),
                (0.0, 1.0),
                (-1.0, 0.0),
                (-1.0, 1.0),
                (-2.0, 0.0)
            ]
        );
        let circle = shape_offsets("circle", 6, 1.0, 0).unwrap();
        for k in 0..6 {
            let (a, b) = (circle[k], circle[(k + 1) % 6]);
            assert!(((a.x - b.x).hypot(a.y - b.y) - 1.0).abs() < 0.1);
        }
        assert!(shape_offsets("star", 4, 0.5, 0).is_none());
        for name in SHAPES {
            assert!(shape_offsets(name, 4, 0.5, 2).is_some(), "{name}");
        }
        assert_eq!(
            shape_names(", ", " or "),
            "\"line\", \"delta\", \"wedge\", \"grid\" or \"circle\""
        );
    }

    #[test]
    fn the_default_count_is_the_number_of_listed_poses() {
        let f = FormationSection {
            shape: Some("line".into()),
            ..Default::default()
        };
        let init = InitialSection {
            poses: Some(vec![vec![0.0; 4]; 3]),
            ..Default::default()
        };
        let mut p = Problems::new();
        let (offsets, _) = formation(&mut p, Some(&f), &init);
        assert_eq!(offsets.len(), 3);
        let (offsets, _) = formation(&mut p, Some(&f), &InitialSection::default());
        assert_eq!(offsets.len(), 5);
        assert!(p.is_empty());
    }
}
