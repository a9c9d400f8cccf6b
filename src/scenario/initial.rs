//! Initial poses (`[initial]`): explicit poses, or a seeded random draw — uniform in a
//! region (`random`) or around each robot's slot (`around_slots`) — repeated until the
//! communication graph is connected (`require_connected`). docs/algorithm.md,
//! "Initial conditions and determinism", describes them.

use std::f64::consts::PI;

use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::file::InitialSection;
use super::problems::Problems;
use crate::geometry::wrap_angle;
use crate::obstacle::Shape;
use crate::sim::contact::TOUCH_TOL;
use crate::sim::graph::components_of;
use crate::sim::Pose;
use glam::DVec2;

/// Tries of the random initial draw before giving up on `require_connected`.
pub(crate) const MAX_DRAWS: u32 = 1000;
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
    /// Whether robots' bodies may not overlap (`physics.robots` is not `pass`): then
    /// overlapping starts are refused or drawn again.
    pub solid_robots: bool,
    pub obstacles: &'a [Shape],
    /// C_i, one per robot (for `around_slots`).
    pub offsets: &'a [DVec2],
}

impl Context<'_> {
    /// Whether a robot's body at `z` is clear of every obstacle.
    fn clear_at(&self, z: DVec2) -> bool {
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
        "random" | "around_slots" => random(p, init, s, mode == "around_slots"),
        other => {
            p.add(
                "initial.mode",
                format!("must be \"random\", \"around_slots\" or \"explicit\" (got {other:?})"),
            );
            None
        }
    }
}

/// `mode = "explicit"`: `initial.poses`, one `[x, y, theta, v]` per robot.
fn explicit(p: &mut Problems, init: &InitialSection, s: &Context) -> Option<Vec<Pose>> {
    for (key, given) in [
        ("region", init.region.is_some()),
        ("center", init.center.is_some()),
        ("jitter", init.jitter.is_some()),
        ("heading_range", init.heading_range.is_some()),
        ("speed_range", init.speed_range.is_some()),
        ("require_connected", init.require_connected.is_some()),
    ] {
        if given {
            p.add(
                &format!("initial.{key}"),
                "only applies to mode = \"random\" or \"around_slots\"",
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
    let mut placed = Placed::new(s);
    for (i, q) in list.iter().enumerate() {
        if let Some(pose) = explicit_pose(p, i, q, s) {
            let z = DVec2::new(pose.x, pose.y);
            if let Some(j) = placed.overlapping(z) {
                p.add(
                    &format!("initial.poses[{i}]"),
                    format!(
                        "robot {}'s body overlaps robot {}'s: their centres are {:.3} m apart, less than 2 × robots.body_radius = {} m (physics.robots = \"pass\" allows it)",
                        i + 1,
                        j + 1,
                        z.distance(placed.at[j]),
                        2.0 * s.body_radius
                    ),
                );
            }
            placed.insert(z);
            poses.push(pose);
        }
    }
    Some(poses)
}

/// The robots placed so far, bucketed in cells of 2R, to tell whether a new body
/// overlaps one of them (only when robots are solid; otherwise nothing overlaps).
struct Placed {
    solid: bool,
    /// 2R.
    reach: f64,
    at: Vec<DVec2>,
    cells: std::collections::HashMap<(i64, i64), Vec<u32>>,
}

impl Placed {
    fn new(s: &Context) -> Placed {
        Placed {
            solid: s.solid_robots,
            reach: 2.0 * s.body_radius,
            at: Vec::new(),
            cells: std::collections::HashMap::new(),
        }
    }

    fn cell(&self, z: DVec2) -> (i64, i64) {
        (
            libm::floor(z.x / self.reach) as i64,
            libm::floor(z.y / self.reach) as i64,
        )
    }

    /// The first placed robot (by index) whose body a body at `z` would overlap (by
    /// more than [`TOUCH_TOL`]: bodies may touch).
    fn overlapping(&self, z: DVec2) -> Option<usize> {
        if !self.solid {
            return None;
        }
        let (cx, cy) = self.cell(z);
        let mut first: Option<u32> = None;
        for dx in -1..=1 {
            for dy in -1..=1 {
                let Some(list) = self
                    .cells
                    .get(&(cx.saturating_add(dx), cy.saturating_add(dy)))
                else {
                    continue;
                };
                for &j in list {
                    if z.distance(self.at[j as usize]) < self.reach - TOUCH_TOL
                        && first.is_none_or(|f| j < f)
                    {
                        first = Some(j);
                    }
                }
            }
        }
        first.map(|j| j as usize)
    }

    fn insert(&mut self, z: DVec2) {
        if self.solid {
            let c = self.cell(z);
            self.cells.entry(c).or_default().push(self.at.len() as u32);
        }
        self.at.push(z);
    }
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
    let z = DVec2::new(q[0], q[1]);
    for (k, o) in s.obstacles.iter().enumerate() {
        if o.clearance(z) < s.body_radius {
            p.add(
                &key,
                format!(
                    "robot {} at ({}, {}) starts inside obstacles.{k} ({}): its centre is {:.3} m from the boundary, less than robots.body_radius = {} m",
                    i + 1, z.x, z.y, describe(o), o.clearance(z), s.body_radius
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

/// Where a random start puts robots.
#[derive(Clone, Copy, Debug)]
enum Place {
    /// Uniform in the rectangle (`random`).
    Region([DVec2; 2]),
    /// Robot i uniform in the disc of radius `jitter` around `center + C_i`
    /// (`around_slots`, the review's "random initial conditions around C").
    AroundSlots { center: DVec2, jitter: f64 },
}

/// Where and how a random start draws.
struct Draw {
    place: Place,
    heading_range: [f64; 2],
    /// v(0) is uniform in [low, high), m/s.
    speed_range: [f64; 2],
    require_connected: bool,
}

/// The largest initial speed `initial.speed_range` accepts, m/s.
const MAX_INITIAL_SPEED: f64 = 1000.0;

/// Default `initial.jitter` of `around_slots`, m.
pub(crate) const DEFAULT_JITTER: f64 = 0.5;

/// Where `random` (`initial.region`) or `around_slots` (`initial.center`,
/// `initial.jitter`) puts robots; each mode's keys are refused in the other.
fn place(p: &mut Problems, init: &InitialSection, around: bool) -> Option<Place> {
    let refused: &[(&str, bool, &str)] = if around {
        &[("region", init.region.is_some(), "random")]
    } else {
        &[
            ("center", init.center.is_some(), "around_slots"),
            ("jitter", init.jitter.is_some(), "around_slots"),
        ]
    };
    for &(key, given, mode) in refused {
        if given {
            p.add(
                &format!("initial.{key}"),
                format!("only applies to mode = \"{mode}\""),
            );
        }
    }
    if !around {
        return Some(Place::Region(match &init.region {
            None => [DVec2::new(0.0, 0.0), DVec2::new(4.0, 4.0)],
            Some(r) => p.rect("initial.region", r)?,
        }));
    }
    let center = match &init.center {
        None => DVec2::ZERO,
        Some(c) => p.pair("initial.center", c)?,
    };
    let jitter = match init.jitter {
        None => DEFAULT_JITTER,
        Some(0.0) => 0.0,
        Some(j) => p.positive("initial.jitter", Some(j), DEFAULT_JITTER),
    };
    Some(Place::AroundSlots { center, jitter })
}

/// `mode = "random"` or `"around_slots"`: draws from `sim.seed`.
fn random(p: &mut Problems, init: &InitialSection, s: &Context, around: bool) -> Option<Vec<Pose>> {
    if init.poses.is_some() {
        p.add("initial.poses", "only applies to mode = \"explicit\"");
    }
    let place = place(p, init, around)?;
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
    let speed_range = match &init.speed_range {
        None => s.speeds,
        Some(v)
            if v.len() == 2
                && v.iter().all(|x| x.is_finite())
                && 0.0 <= v[0]
                && v[0] <= v[1]
                && v[1] <= MAX_INITIAL_SPEED =>
        {
            [v[0], v[1]]
        }
        Some(v) => {
            p.add(
                "initial.speed_range",
                format!(
                    "must be [low, high] in m/s, 0 ≤ low ≤ high ≤ {MAX_INITIAL_SPEED} (got {v:?})"
                ),
            );
            return None;
        }
    };
    let d = Draw {
        place,
        heading_range,
        speed_range,
        require_connected: init.require_connected.unwrap_or(true),
    };
    draw(p, &d, s)
}

/// The random draw: robot by robot x, y (drawn again while the body would overlap an
/// obstacle), θ, v; the whole draw repeated, continuing the stream, until connected.
fn draw(p: &mut Problems, d: &Draw, s: &Context) -> Option<Vec<Pose>> {
    let n = s.n;
    let [v_min, v_max] = d.speed_range;
    let [h0, h1] = d.heading_range;
    let mut rng = ChaCha8Rng::seed_from_u64(s.seed);
    let mut draws = MAX_DRAWS;
    if let (Place::AroundSlots { center, jitter }, true) = (d.place, d.require_connected) {
        // No draw can connect slots that are apart by more than r_c + 2·jitter: say so
        // at once instead of drawing in vain; with no jitter every draw is the same.
        let slots: Vec<DVec2> = s.offsets.iter().map(|&c| center + c).collect();
        let comps = components_of(&slots, s.comm_range + 2.0 * jitter);
        if comps > 1 {
            p.add(
                "initial.require_connected",
                format!(
                    "the slots are too far apart for a connected start: even {jitter} m closer the graph has {comps} components at comm_range {}; raise robots.comm_range or initial.jitter, or set require_connected = false",
                    s.comm_range
                ),
            );
            return None;
        }
        if jitter == 0.0 {
            draws = 1;
        }
    }
    for _draw in 1..=draws {
        let mut poses = Vec::with_capacity(n);
        let mut placed = Placed::new(s);
        for i in 0..n {
            // A region covered by obstacles (or robots) ends here, after MAX_REDRAWS
            // redraws.
            let Some(z) = free_position(&mut rng, d.place, i, s, &placed) else {
                let key = match d.place {
                    Place::Region(_) => "initial.region",
                    Place::AroundSlots { .. } => "initial.jitter",
                };
                p.add(
                    key,
                    format!(
                        "robot {}: found no point outside the obstacles{} in {MAX_REDRAWS} tries",
                        i + 1,
                        if s.solid_robots && i > 0 {
                            " and the other robots' bodies"
                        } else {
                            ""
                        }
                    ),
                );
                return None;
            };
            placed.insert(z);
            let theta = h0 + (h1 - h0) * unit(&mut rng);
            let v = v_min + (v_max - v_min) * unit(&mut rng);
            poses.push(Pose {
                x: z.x,
                y: z.y,
                theta: wrap_angle(theta),
                v,
            });
        }
        let pts: Vec<DVec2> = poses.iter().map(|q| DVec2::new(q.x, q.y)).collect();
        if !d.require_connected || components_of(&pts, s.comm_range) == 1 {
            return Some(poses);
        }
    }
    let (where_, fix) = match d.place {
        Place::Region([a, b]) => (
            format!("in {:?}", [[a.x, a.y], [b.x, b.y]]),
            "shrink initial.region",
        ),
        Place::AroundSlots { jitter, .. } => (
            format!("within {jitter} m of their slots"),
            "reduce initial.jitter",
        ),
        // (With jitter 0 the slots themselves are disconnected, caught above.)
    };
    p.add(
        "initial.require_connected",
        format!(
            "no connected draw of {n} robots {where_} with comm_range {} in {draws} tries; {fix}, raise robots.comm_range or set require_connected = false",
            s.comm_range
        ),
    );
    None
}

/// An obstacle in words, for messages.
fn describe(o: &Shape) -> String {
    match o {
        Shape::Disc(d) => format!(
            "disc, centre ({}, {}), radius {}",
            d.center.x, d.center.y, d.radius
        ),
        Shape::Polygon(p) => format!("polygon of {} vertices", p.vertices().len()),
        Shape::Wall(w) => format!(
            "wall of {} vertices, thickness {}",
            w.vertices().len(),
            w.thickness()
        ),
    }
}

/// A uniform position for robot `i` clear of the obstacles and (solid robots) of the
/// bodies `placed` so far: the first draw and up to [`MAX_REDRAWS`] more, or `None`.
fn free_position(
    rng: &mut ChaCha8Rng,
    place: Place,
    i: usize,
    s: &Context,
    placed: &Placed,
) -> Option<DVec2> {
    let mut tries = 0;
    loop {
        let z = match place {
            Place::Region([a, b]) => {
                DVec2::new(a.x + (b.x - a.x) * unit(rng), a.y + (b.y - a.y) * unit(rng))
            }
            Place::AroundSlots { center, jitter } => {
                center + s.offsets[i] + in_unit_disc(rng) * jitter
            }
        };
        if s.clear_at(z) && placed.overlapping(z).is_none() {
            return Some(z);
        }
        tries += 1;
        if tries > MAX_REDRAWS {
            return None;
        }
    }
}

/// A point uniform in the unit disc, by rejection from the square (no trigonometry, so
/// the same bits everywhere).
fn in_unit_disc(rng: &mut ChaCha8Rng) -> DVec2 {
    loop {
        let q = DVec2::new(2.0 * unit(rng) - 1.0, 2.0 * unit(rng) - 1.0);
        if q.length_squared() <= 1.0 {
            return q;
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

    fn context(obstacles: &[Shape]) -> Context<'_> {
        Context {
            n: 4,
            seed: 7,
            speeds: [0.2, 1.5],
            comm_range: 2.0,
            body_radius: 0.1,
            solid_robots: false,
            obstacles,
            offsets: &OFFSETS,
        }
    }

    const OFFSETS: [DVec2; 4] = [
        DVec2 { x: 0.0, y: 0.0 },
        DVec2 { x: 0.0, y: 0.5 },
        DVec2 { x: -0.5, y: 0.0 },
        DVec2 { x: -0.5, y: 0.5 },
    ];

    #[test]
    fn around_slots_starts_each_robot_near_its_own_slot() {
        let init = InitialSection {
            mode: Some("around_slots".into()),
            center: Some(vec![10.0, -3.0]),
            jitter: Some(0.2),
            ..Default::default()
        };
        let mut p = Problems::new();
        let a = initial_poses(&mut p, &init, &context(&[])).unwrap();
        let b = initial_poses(&mut p, &init, &context(&[])).unwrap();
        assert!(p.is_empty(), "{:?}", p.into_messages());
        for (i, (q, r)) in a.iter().zip(&b).enumerate() {
            assert_eq!((q.x, q.y, q.theta, q.v), (r.x, r.y, r.theta, r.v));
            let slot = DVec2::new(10.0, -3.0) + OFFSETS[i];
            let off = (DVec2::new(q.x, q.y) - slot).length();
            assert!(off <= 0.2, "robot {i} is {off} m from its slot");
            assert!((0.0..PI).contains(&q.theta) && (0.2..1.5).contains(&q.v));
        }
        // Jitter 0: exactly on the slots.
        let exact = InitialSection {
            jitter: Some(0.0),
            ..init
        };
        let mut p = Problems::new();
        let e = initial_poses(&mut p, &exact, &context(&[])).unwrap();
        for (i, q) in e.iter().enumerate() {
            assert_eq!((q.x, q.y), (10.0 + OFFSETS[i].x, -3.0 + OFFSETS[i].y));
        }
    }

    #[test]
    fn each_start_mode_refuses_the_others_keys() {
        let mut p = Problems::new();
        let init = InitialSection {
            mode: Some("around_slots".into()),
            region: Some(vec![vec![0.0, 0.0], vec![1.0, 1.0]]),
            jitter: Some(-1.0),
            ..Default::default()
        };
        initial_poses(&mut p, &init, &context(&[]));
        let init = InitialSection {
            center: Some(vec![0.0, 0.0]),
            ..Default::default()
        };
        initial_poses(&mut p, &init, &context(&[]));
        assert_eq!(
            p.into_messages(),
            [
                "initial.region: only applies to mode = \"random\"",
                "initial.jitter: must be positive (got -1)",
                "initial.center: only applies to mode = \"around_slots\"",
            ]
        );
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
        let pts: Vec<DVec2> = a.iter().map(|q| DVec2::new(q.x, q.y)).collect();
        assert_eq!(components_of(&pts, 2.0), 1);
    }

    #[test]
    fn a_covered_region_is_reported_not_looped_on() {
        let big = [Shape::Disc(crate::obstacle::Disc {
            center: DVec2::new(2.0, 2.0),
            radius: 10.0,
        })];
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
                "initial.require_connected: only applies to mode = \"random\" or \"around_slots\"",
                "initial.poses[1]: must be [x, y, theta, v] (got 3 numbers)",
                "initial.poses[2]: must be a finite number (got NaN)",
                "initial.poses[2]: speed must be within [robots.v_min, robots.v_max] = [0.2, 1.5] (got 9)",
            ]
        );
    }

    #[test]
    fn solid_robots_refuse_overlapping_explicit_poses() {
        let init = InitialSection {
            poses: Some(vec![
                vec![0.0, 0.0, 0.0, 1.0],
                vec![0.15, 0.0, 0.0, 1.0],
                vec![0.5, 0.0, 0.0, 1.0],
                vec![0.7, 0.0, 0.0, 1.0],
            ]),
            ..Default::default()
        };
        let solid = Context {
            solid_robots: true,
            ..context(&[])
        };
        let mut p = Problems::new();
        initial_poses(&mut p, &init, &solid);
        assert_eq!(
            p.into_messages(),
            ["initial.poses[1]: robot 2's body overlaps robot 1's: their centres are 0.150 m apart, less than 2 × robots.body_radius = 0.2 m (physics.robots = \"pass\" allows it)"],
            "robots 3 and 4 touch (0.2 m apart) but do not overlap"
        );
        let mut p = Problems::new();
        assert!(initial_poses(&mut p, &init, &context(&[])).is_some());
        assert!(p.is_empty(), "point robots may overlap");
    }

    #[test]
    fn solid_robots_are_drawn_apart_and_point_robots_keep_their_draw() {
        // 40 robots in a 1.5 m square: bodies of 0.1 m overlap in most draws.
        let offsets = vec![DVec2::ZERO; 40];
        let init = InitialSection {
            region: Some(vec![vec![0.0, 0.0], vec![1.5, 1.5]]),
            ..Default::default()
        };
        let points = Context {
            n: 40,
            offsets: &offsets,
            ..context(&[])
        };
        let solid = Context {
            solid_robots: true,
            ..points
        };
        let draw = |c: &Context| {
            let mut p = Problems::new();
            let poses = initial_poses(&mut p, &init, c).expect("drawn");
            poses
                .iter()
                .map(|q| DVec2::new(q.x, q.y))
                .collect::<Vec<_>>()
        };
        let least = |z: &[DVec2]| {
            let mut m = f64::INFINITY;
            for i in 0..z.len() {
                for j in i + 1..z.len() {
                    m = m.min(z[i].distance(z[j]));
                }
            }
            m
        };
        let (a, b) = (draw(&points), draw(&solid));
        assert!(least(&a) < 0.2, "the point draw overlaps ({})", least(&a));
        assert!(least(&b) >= 0.2, "solid bodies overlap ({})", least(&b));
        // Robot 1 is never drawn again: it has nothing to overlap.
        assert_eq!(a[0], b[0]);
    }
}
