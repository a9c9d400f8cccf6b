//! Bodies (`[physics]`, docs/algorithm.md "Bodies and contact"): property tests over
//! generated scenes — with `slide` no body is ever inside an obstacle or overlapping
//! another by more than 1 mm; with `stop` a crashed robot never moves again — and the
//! same bits for 1, 2 and 4 threads; the point-robot digests kept under `pass`; the
//! separation law on the dense scenario.

use std::path::Path;

use formation_sim::scenario;
use formation_sim::sim::{Sim, SimConfig};
use proptest::prelude::*;

use crate::common::{digests_per_step, load_with, repo, scenario_path};

/// 1 mm: how far a body may be inside an obstacle or another body.
const SLACK: f64 = 1e-3;

/// A generated scene: robots in a small square among a few obstacles of every kind.
#[derive(Clone, Debug)]
struct Scene {
    robots: usize,
    seed: u64,
    side: f64,
    discs: Vec<(f64, f64, f64)>,
    /// An axis-aligned box (x, y, half width, half height), turned by `turn` rad.
    boxes: Vec<(f64, f64, f64, f64, f64)>,
    walls: Vec<[(f64, f64); 3]>,
    separation: bool,
}

fn scene() -> impl Strategy<Value = Scene> {
    let disc = (0.0..6.0, -2.0..4.0, 0.2..1.2);
    let boxed = (1.0..6.0, -2.0..4.0, 0.2..1.0, 0.2..1.0, 0.0..3.2);
    let wall = prop::array::uniform3((1.0..7.0, -2.0..4.0));
    (
        2usize..9,
        0u64..1000,
        1.5..3.0,
        prop::collection::vec(disc, 0..3),
        prop::collection::vec(boxed, 0..2),
        prop::collection::vec(wall, 0..2),
        any::<bool>(),
    )
        .prop_map(
            |(robots, seed, side, discs, boxes, walls, separation)| Scene {
                robots,
                seed,
                side,
                discs,
                boxes,
                walls,
                separation,
            },
        )
}

/// The scene as a scenario: robots start at random in [0, side]² (drawn clear of the
/// obstacles and of each other) and build a line through the obstacles.
fn toml(s: &Scene, obstacles: &str, robots: &str) -> String {
    let mut t = format!(
        "[sim]\nduration = 6.0\nseed = {}\n[formation]\nshape = \"line\"\ncount = {}\nspacing = 0.3\n\
         [initial]\nregion = [[0.0, 0.0], [{side}, {side}]]\nrequire_connected = false\n\
         [physics]\nobstacles = \"{obstacles}\"\nrobots = \"{robots}\"\n",
        s.seed,
        s.robots,
        side = s.side
    );
    if s.separation {
        t += "[separation]\n";
    }
    for &(x, y, r) in &s.discs {
        t += &format!(
            "[[obstacles]]\ncenter = [{}, {}]\nradius = {r}\n",
            x + 2.0,
            y
        );
    }
    for &(x, y, w, h, a) in &s.boxes {
        let (c, sn) = (a.cos(), a.sin());
        let corner = |dx: f64, dy: f64| {
            format!("[{}, {}]", x + 2.0 + c * dx - sn * dy, y + sn * dx + c * dy)
        };
        t += &format!(
            "[[obstacles]]\npolygon = [{}, {}, {}, {}]\n",
            corner(-w, -h),
            corner(w, -h),
            corner(w, h),
            corner(-w, h)
        );
    }
    for w in &s.walls {
        let pts: Vec<String> = w
            .iter()
            .map(|(x, y)| format!("[{}, {y}]", x + 2.0))
            .collect();
        t += &format!(
            "[[obstacles]]\nwall = [{}]\nthickness = 0.2\n",
            pts.join(", ")
        );
    }
    t
}

/// The scene's configuration, or None when its start cannot be drawn (an obstacle
/// covering the start square, or an invalid shape such as a self-touching wall).
fn config(s: &Scene, obstacles: &str, robots: &str) -> Option<SimConfig> {
    scenario::from_toml_str(&toml(s, obstacles, robots), Path::new("scene.toml"))
        .ok()
        .map(|s| s.sim)
}

/// Cases per property: 48, or `CONTACT_CASES`.
fn config_cases() -> ProptestConfig {
    ProptestConfig {
        cases: std::env::var("CONTACT_CASES")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(48),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(config_cases())]

    #[test]
    fn sliding_bodies_never_enter_obstacles_or_each_other(s in scene()) {
        let Some(cfg) = config(&s, "slide", "slide") else { return Ok(()); };
        let r = cfg.robots.body_radius;
        let mut sim = Sim::new(&cfg);
        loop {
            let f = sim.frame();
            for (i, a) in f.robots.iter().enumerate() {
                for (k, o) in f.obstacles.iter().enumerate() {
                    let d = o.clearance(glam::DVec2::new(a.x, a.y));
                    prop_assert!(d >= r - SLACK,
                        "step {}: robot {} is {} m inside obstacles.{k}", f.step, i + 1, r - d);
                }
                for (j, b) in f.robots.iter().enumerate().skip(i + 1) {
                    let d = ((a.x - b.x).powi(2) + (a.y - b.y).powi(2)).sqrt();
                    prop_assert!(d >= 2.0 * r - SLACK,
                        "step {}: robots {} and {} overlap by {} m", f.step, i + 1, j + 1, 2.0 * r - d);
                }
            }
            if sim.done() {
                break;
            }
            sim.step();
        }
    }

    #[test]
    fn a_crashed_robot_never_moves_again(s in scene()) {
        let Some(cfg) = config(&s, "stop", "stop") else { return Ok(()); };
        let mut sim = Sim::new(&cfg);
        let mut held: Vec<Option<(u64, u64)>> = vec![None; cfg.robot_count()];
        loop {
            let f = sim.frame();
            for (i, rb) in f.robots.iter().enumerate() {
                let bits = (rb.x.to_bits(), rb.y.to_bits());
                match held[i] {
                    Some(p) => {
                        prop_assert!(rb.crashed, "robot {} came back from a crash", i + 1);
                        prop_assert_eq!(p, bits, "crashed robot {} moved at step {}", i + 1, f.step);
                        prop_assert!(rb.v == 0.0 && rb.w == 0.0);
                    }
                    None if rb.crashed => held[i] = Some(bits),
                    None => {}
                }
            }
            if sim.done() {
                break;
            }
            sim.step();
        }
        // What the summary lists is what the frames showed.
        let crashed = held.iter().filter(|h| h.is_some()).count();
        prop_assert_eq!(sim.summary().contacts.crashed.len(), crashed);
    }
}

#[test]
fn contacts_give_the_same_bits_for_one_two_and_four_threads() {
    // 3000 robots (three chunks of parallel work) packed at 1.6 per m² with a disc in
    // their way: bodies meet from the first steps; slide and the separation law on.
    let text =
        "[sim]\nduration = 0.6\n[formation]\nshape = \"grid\"\ncount = 3000\nspacing = 0.5\n\
        [initial]\nregion = [[0.0, 0.0], [45.0, 42.0]]\nrequire_connected = false\n\
        [separation]\n\
        [[obstacles]]\ncenter = [20.0, 20.0]\nradius = 3.0\n";
    let cfg = scenario::from_toml_str(text, Path::new("packed.toml"))
        .unwrap_or_else(|e| panic!("{e}"))
        .sim;
    let trace = |threads: usize| digests_per_step(&cfg, threads);
    let (one, s) = trace(1);
    assert!(s.robot_collisions > 0, "no contact: the test tests nothing");
    assert_eq!(one, trace(2).0, "2 threads differ from 1");
    assert_eq!(one, trace(4).0, "4 threads differ from 1");
}

#[test]
fn point_robots_keep_the_digests_from_before_bodies() {
    // tests/digests_points.txt: each scenario's digest as committed before contact
    // physics existed. Under `pass` (and without the separation law) every one is
    // reproduced bit for bit.
    let text = std::fs::read_to_string(repo().join("tests/digests_points.txt")).unwrap();
    for line in text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.is_empty())
    {
        let (name, want) = line.split_once(' ').unwrap();
        let s = load_with(
            name,
            &[
                ("physics", "obstacles", "pass".into()),
                ("physics", "robots", "pass".into()),
                ("separation", "enabled", false.into()),
            ],
        );
        let mut sim = Sim::new(&s.sim);
        sim.run_to_end();
        assert_eq!(format!("{:016x}", sim.digest()), want, "{name}");
    }
}

#[test]
fn the_separation_law_keeps_the_dense_start_apart() {
    let run = |edits: &[(&str, &str, toml::Value)]| {
        let mut sim = Sim::new(&load_with("dense", edits).sim);
        sim.run_to_end();
        sim.summary()
    };
    let bodies = run(&[]);
    assert!(
        bodies.robot_pairs_in_contact >= 5,
        "the dense start should crowd: {} pairs",
        bodies.robot_pairs_in_contact
    );
    assert!(bodies.contacts.deepest_robot_overlap.unwrap() < SLACK);
    let apart = run(&[("separation", "enabled", true.into())]);
    assert_eq!(apart.robot_pairs_in_contact, 0);
    assert!(scenario_path("dense").exists());
}

#[test]
fn no_shipped_scenario_with_bodies_shows_a_body_inside_a_wall_or_another() {
    // Every shipped scenario that does not ask for point robots, run to its end (the
    // swarms of 10^4 and more are left to their headers: minutes each).
    let mut checked = 0;
    for entry in std::fs::read_dir(repo().join("scenarios")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        let s = scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let p = s.sim.physics;
        if !p.obstacles.solid() || !p.robots.solid() || s.robot_count() > 2000 {
            continue;
        }
        let mut sim = Sim::new(&s.sim);
        sim.run_to_end();
        let c = sim.summary().contacts;
        let inside = c.deepest_obstacle_penetration.unwrap_or(0.0);
        let overlap = c.deepest_robot_overlap.unwrap_or(0.0);
        assert!(
            inside < SLACK,
            "{name}: a body {inside} m inside an obstacle"
        );
        assert!(overlap < SLACK, "{name}: two bodies overlap by {overlap} m");
        checked += 1;
    }
    assert!(checked >= 7, "only {checked} scenarios with bodies");
}

#[test]
fn crashed_robots_of_the_dense_start_stay_where_they_crashed() {
    // A fixed case beside the generated ones, so the property is known to be exercised.
    let s = load_with("dense", &[("physics", "robots", "stop".into())]);
    let mut sim = Sim::new(&s.sim);
    let mut at: Vec<Option<(f64, f64)>> = vec![None; s.robot_count()];
    while !sim.done() {
        sim.step();
        for (i, rb) in sim.frame().robots.iter().enumerate() {
            match at[i] {
                Some(p) => assert_eq!(p, (rb.x, rb.y), "robot {} moved after its crash", i + 1),
                None if rb.crashed => at[i] = Some((rb.x, rb.y)),
                None => {}
            }
        }
    }
    let summary = sim.summary();
    assert!(!summary.contacts.crashed.is_empty(), "nobody crashed");
    assert_eq!(
        summary.contacts.crashed.len(),
        at.iter().filter(|a| a.is_some()).count()
    );
}

#[test]
fn bodies_pushed_into_a_wedge_of_walls_do_not_overlap() {
    // A case proptest found: six robots driven into the acute corner of a bent wall,
    // where the passes alone left two bodies 1.7 mm into each other; the robots that
    // cannot be parted stall where they were.
    let text = std::fs::read_to_string(repo().join("tests/contact_wedge.toml")).unwrap();
    let cfg = scenario::from_toml_str(&text, Path::new("contact_wedge.toml"))
        .unwrap_or_else(|e| panic!("{e}"))
        .sim;
    let r = cfg.robots.body_radius;
    let mut sim = Sim::new(&cfg);
    while !sim.done() {
        sim.step();
        let f = sim.frame();
        for (i, a) in f.robots.iter().enumerate() {
            for b in &f.robots[i + 1..] {
                let d = ((a.x - b.x).powi(2) + (a.y - b.y).powi(2)).sqrt();
                assert!(
                    d >= 2.0 * r - SLACK,
                    "step {}: overlap {}",
                    f.step,
                    2.0 * r - d
                );
            }
        }
    }
}
