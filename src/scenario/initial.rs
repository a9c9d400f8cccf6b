//! Initial poses (`[initial]`): explicit poses, or a seeded random draw repeated until
//! the communication graph is connected (`require_connected`). docs/algorithm.md,
//! "Initial conditions and determinism", describes both.

use std::f64::consts::PI;

use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::file::InitialSection;
use super::problems::Problems;
use crate::geometry::{wrap_angle, V2};
use crate::sim::graph::components_of;
use crate::sim::{Disc, Pose};

/// Tries of the random initial draw before giving up on `require_connected`.
pub const MAX_DRAWS: u32 = 1000;
/// Redraws of one robot's position (while it lands on an obstacle) before giving up.
const MAX_REDRAWS: u32 = 10_000;

/// What the initial poses depend on besides `[initial]`, all validated already.
pub(super) struct Context<'a> {
    /// Robots (formation slots), at least 1.
    pub n: usize,
    /// `sim.seed`.
    pub seed: u64,
    /// [robots.v_min, robots.v_max].
    pub speeds: [f64; 2],
    pub comm_range: f64,
    pub body_radius: f64,
    pub obstacles: &'a [Disc],
}

impl Context<'_> {
    /// Whether a robot's body at `z` is clear of every obstacle.
    fn clear_at(&self, z: V2) -> bool {
        self.obstacles
            .iter()
            .all(|o| o.clearance(z) >= self.body_radius)
    }
}

/// The `[initial]` section: one pose per robot, or `None` after a problem.
pub(super) fn initial_poses(
    p: &mut Problems,
    init: &InitialSection,
    s: &Context,
) -> Option<Vec<Pose>> {
    let mode = init.mode.as_deref().unwrap_or(if init.poses.is_some() {
        "explicit"
    } else {
        "random"
    });
    match mode {
        "explicit" => explicit(p, init, s),
        "random" => random(p, init, s),
        other => {
            p.add(
                "initial.mode",
                format!("must be \"random\" or \"explicit\" (got {other:?})"),
            );
            None
        }
    }
}

/// `mode = "explicit"`: `initial.poses`, one `[x, y, theta, v]` per robot.
fn explicit(p: &mut Problems, init: &InitialSection, s: &Context) -> Option<Vec<Pose>> {
    for (key, given) in [
        ("region", init.region.is_some()),
        ("heading_range", init.heading_range.is_some()),
        ("require_connected", init.require_connected.is_some()),
    ] {
        if given {
            p.add(
                &format!("initial.{key}"),
                "only applies to mode = \"random\"",
            );
        }
    }
    let Some(list) = &init.poses else {
        p.add(
            "initial.poses",
            "is required with mode = \"explicit\": [[x, y, theta, v], ...]",
        );
        return None;
    };
    let n = s.n;
    if list.len() != n {
        p.add(
            "initial.poses",
            format!(
                "lists {} robots but the formation has {n} offsets",
                list.len()
            ),
        );
        return None;
    }
    let mut poses = Vec::with_capacity(n);
    for (i, q) in list.iter().enumerate() {
        if let Some(pose) = explicit_pose(p, i, q, s) {
            poses.push(pose);
        }
    }
    Some(poses)
}

/// `initial.poses[i]`: `None` only when it is not four numbers (other problems are
/// recorded and the pose kept, so that every robot's problems are reported).
fn explicit_pose(p: &mut Problems, i: usize, q: &[f64], s: &Context) -> Option<Pose> {
    let key = format!("initial.poses[{i}]");
    if q.len() != 4 {
        p.add(
            &key,
            format!("must be [x, y, theta, v] (got {} numbers)", q.len()),
        );
        return None;
    }
    let q: Vec<f64> = q.iter().map(|&x| p.finite(&key, x)).collect();
    let [v_min, v_max] = s.speeds;
    if q[3] < v_min || q[3] > v_max {
        p.add(
            &key,
            format!(
                "speed must be within [robots.v_min, robots.v_max] = [{v_min}, {v_max}] (got {})",
                q[3]
            ),
        );
    }
    let z = V2::new(q[0], q[1]);
    for (k, o) in s.obstacles.iter().enumerate() {
        if o.clearance(z) < s.body_radius {
            p.add(
                &key,
                format!(
                    "robot {} at ({}, {}) starts inside obstacles[{k}] (centre ({}, {}), radius {})",
                    i + 1, z.x, z.y, o.center.x, o.center.y, o.radius
                ),
            );
        }
    }
    Some(Pose {
        x: q[0],
        y: q[1],
        theta: wrap_angle(q[2]),
        v: q[3],
    })
}

/// Where and how `mode = "random"` draws.
struct Draw {
    region: [V2; 2],
    heading_range: [f64; 2],
    require_connected: bool,
}

/// `mode = "random"`: draws from `sim.seed` in `initial.region`.
fn random(p: &mut Problems, init: &InitialSection, s: &Context) -> Option<Vec<Pose>> {
    if init.poses.is_some() {
        p.add("initial.poses", "only applies to mode = \"explicit\"");
    }
    let region = match &init.region {
        None => [V2::new(0.0, 0.0), V2::new(4.0, 4.0)],
        Some(r) => p.rect("initial.region", r)?,
    };
    let heading_range = match &init.heading_range {
        None => [0.0, PI],
        Some(h)
            if h.len() == 2
                && h.iter().all(|x| x.is_finite() && x.abs() <= 100.0)
                && h[0] <= h[1] =>
        {
            [h[0], h[1]]
        }
        Some(h) => {
            p.add(
                "initial.heading_range",
                format!("must be [low, high] in radians, low ≤ high, each within ±100 (got {h:?})"),
            );
            return None;
        }
    };
    let d = Draw {
        region,
        heading_range,
        require_connected: init.require_connected.unwrap_or(true),
    };
    draw(p, &d, s)
}

/// The random draw: robot by robot x, y (drawn again while the body would overlap an
/// obstacle), θ, v; the whole draw repeated, continuing the stream, until connected.
fn draw(p: &mut Problems, d: &Draw, s: &Context) -> Option<Vec<Pose>> {
    let n = s.n;
    let [v_min, v_max] = s.speeds;
    let [h0, h1] = d.heading_range;
    let mut rng = ChaCha8Rng::seed_from_u64(s.seed);
    for _draw in 1..=MAX_DRAWS {
        let mut poses = Vec::with_capacity(n);
        for i in 0..n {
            // A region covered by obstacles ends here, after MAX_REDRAWS redraws.
            let Some(z) = free_position(&mut rng, d.region, s) else {
                p.add(
                    "initial.region",
                    format!(
                        "robot {}: found no point outside the obstacles in {MAX_REDRAWS} tries",
                        i + 1
                    ),
                );
                return None;
            };
            let theta = h0 + (h1 - h0) * unit(&mut rng);
            let v = v_min + (v_max - v_min) * unit(&mut rng);
            poses.push(Pose {
                x: z.x,
                y: z.y,
                theta: wrap_angle(theta),
                v,
            });
        }
        let pts: Vec<V2> = poses.iter().map(|q| V2::new(q.x, q.y)).collect();
        if !d.require_connected || components_of(&pts, s.comm_range) == 1 {
            return Some(poses);
        }
    }
    let [a, b] = d.region;
    p.add(
        "initial.require_connected",
        format!(
            "no connected draw of {n} robots in {:?} with comm_range {} in {MAX_DRAWS} tries; shrink initial.region, raise robots.comm_range or set require_connected = false",
            [[a.x, a.y], [b.x, b.y]],
            s.comm_range
        ),
    );
    None
}

/// A uniform position in `region` clear of the obstacles: the first draw and up to
/// [`MAX_REDRAWS`] more, or `None`.
fn free_position(rng: &mut ChaCha8Rng, region: [V2; 2], s: &Context) -> Option<V2> {
    let [a, b] = region;
    let mut tries = 0;
    loop {
        let z = V2::new(a.x + (b.x - a.x) * unit(rng), a.y + (b.y - a.y) * unit(rng));
        if s.clear_at(z) {
            return Some(z);
        }
        tries += 1;
        if tries > MAX_REDRAWS {
            return None;
        }
    }
}

/// A uniform draw in [0, 1) from the top 53 bits: value-stable across versions, unlike
/// a library's distribution code.
fn unit(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn context(obstacles: &[Disc]) -> Context<'_> {
        Context {
            n: 4,
            seed: 7,
            speeds: [0.2, 1.5],
            comm_range: 2.0,
            body_radius: 0.1,
            obstacles,
        }
    }

    #[test]
    fn a_random_draw_is_repeatable_connected_and_in_range() {
        let init = InitialSection::default();
        let s = context(&[]);
        let mut p = Problems::new();
        let a = initial_poses(&mut p, &init, &s).unwrap();
        let b = initial_poses(&mut p, &init, &s).unwrap();
        assert!(p.is_empty());
        assert_eq!(a.len(), 4);
        for (q, r) in a.iter().zip(&b) {
            assert_eq!((q.x, q.y, q.theta, q.v), (r.x, r.y, r.theta, r.v));
            assert!((0.0..4.0).contains(&q.x) && (0.0..4.0).contains(&q.y));
            assert!((0.0..PI).contains(&q.theta) && (0.2..1.5).contains(&q.v));
        }
        let pts: Vec<V2> = a.iter().map(|q| V2::new(q.x, q.y)).collect();
        assert_eq!(components_of(&pts, 2.0), 1);
    }

    #[test]
    fn a_covered_region_is_reported_not_looped_on() {
        let big = [Disc {
            center: V2::new(2.0, 2.0),
            radius: 10.0,
        }];
        let mut p = Problems::new();
        assert!(initial_poses(&mut p, &InitialSection::default(), &context(&big)).is_none());
        assert_eq!(
            p.into_messages(),
            ["initial.region: robot 1: found no point outside the obstacles in 10000 tries"]
        );
    }

    #[test]
    fn explicit_poses_report_every_robot() {
        let init = InitialSection {
            poses: Some(vec![
                vec![0.0, 0.0, 4.0, 1.0],
                vec![0.0, 0.0, 0.0],
                vec![0.0, f64::NAN, 0.0, 9.0],
                vec![1.0, 1.0, 0.0, 1.0],
            ]),
            require_connected: Some(false),
            ..Default::default()
        };
        let mut p = Problems::new();
        let poses = initial_poses(&mut p, &init, &context(&[])).unwrap();
        assert_eq!(poses.len(), 3);
        assert!((poses[0].theta - (4.0 - 2.0 * PI)).abs() < 1e-12);
        assert_eq!(
            p.into_messages(),
            [
                "initial.require_connected: only applies to mode = \"random\"",
                "initial.poses[1]: must be [x, y, theta, v] (got 3 numbers)",
                "initial.poses[2]: must be a finite number (got NaN)",
                "initial.poses[2]: speed must be within [robots.v_min, robots.v_max] = [0.2, 1.5] (got 9)",
            ]
        );
    }
}
