//! Obstacles of any shape (polygons, walls): the shipped shape scenarios keep their
//! clearance (both bounds) and re-form, the U-shaped pocket is reported as what it is,
//! the headline demo has no robot contact, and the plots draw the shapes.

use formation_sim::sim::{Sim, Summary};

use crate::common::{load_with, run, scenario_path, stderr, temp_dir};

fn summary(name: &str, edits: &[(&str, &str, toml::Value)]) -> Summary {
    let s = load_with(name, edits);
    let mut sim = Sim::new(&s.sim);
    sim.run_to_end();
    sim.summary()
}

/// The sliding law's clearance on a shape scenario lies within [0.45 m, 0.6 m] (d_o =
/// 0.5 m: near d_o, neither inside it by more than 5 cm nor kept far away), nothing is
/// hit, nobody is left in AVOID, and the formation re-forms.
fn holds_clearance_and_reforms(name: &str) -> Summary {
    let s = summary(name, &[]);
    let o = &s.obstacles;
    let least = o.min_clearance.expect("the scenario has obstacles");
    assert!(
        (0.45..=0.6).contains(&least),
        "{name}: least clearance {least} m, expected within [0.45, 0.6]"
    );
    assert_eq!(o.collisions, 0, "{name}");
    assert!(o.avoid_episodes > 0, "{name}: nobody met an obstacle");
    assert_eq!(o.in_avoid_at_end, 0, "{name}");
    assert!(
        s.formation_converged_at.is_some() && s.final_.formation_error < 0.05,
        "{name}: did not re-form (error {} m at the end)",
        s.final_.formation_error
    );
    s
}

#[test]
fn the_rotated_square_is_passed_at_d_o_and_the_delta_reforms() {
    holds_clearance_and_reforms("polygon_obstacle");
}

#[test]
fn the_doorway_is_passed_without_touching_a_wall_or_a_robot() {
    // Bodies and the separation law: the robots fall in behind each other in the gap.
    let s = holds_clearance_and_reforms("corridor");
    assert_eq!(s.robot_pairs_in_contact, 0);
    // Without the separation law the same bodies jam (the start asks robot 1 to cross
    // the line) and never re-form, pressed together for much of the run.
    let jam = summary("corridor", &[("separation", "enabled", false.into())]);
    assert!(jam.formation_converged_at.is_none());
    assert!(jam.contacts.robot_contact_time > 10.0, "{:?}", jam.contacts);
    assert!(jam.contacts.deepest_robot_overlap.unwrap() < 1e-3);
}

#[test]
fn twenty_robots_cross_fifteen_mixed_obstacles_without_touching() {
    // The separation law overrides AVOID near other robots, so the clearance may dip
    // below the sliding law's band, but nothing is hit and no two bodies touch.
    let s = summary("field", &[]);
    let o = &s.obstacles;
    assert_eq!(o.collisions, 0);
    assert!(o.min_clearance.unwrap() > 0.3, "{:?}", o.min_clearance);
    assert!(o.avoid_episodes >= 20, "{}", o.avoid_episodes);
    assert_eq!(s.robot_pairs_in_contact, 0);
    assert!(s.formation_converged_at.is_some());
}

#[test]
fn the_u_pocket_is_reported_not_hidden() {
    // Cut while the robots are in the pocket: all five are still in AVOID, and the
    // longest episode counts up to the end.
    let cut = summary("u_trap", &[("sim", "duration", 16.0.into())]);
    let o = &cut.obstacles;
    assert_eq!(o.in_avoid_at_end, 5);
    assert!(
        o.longest_avoid_episode > 2.0 && o.longest_avoid_episode < 4.0,
        "longest episode {} s",
        o.longest_avoid_episode
    );
    assert!(o.longest_avoid_robot.is_some());
    // The whole run: the nearest-point law cannot turn inside the pocket's 90° concave
    // corners (turning radius 0.75 m > d_o) and hits its back; the summary says so.
    // Bodies stop at the wall (clearance = one body radius, up to rounding) and slide
    // out of the pocket, and the formation re-forms beyond it.
    let full = summary("u_trap", &[]);
    let r = 0.1;
    assert!(full.obstacles.collisions > 0);
    let least = full.obstacles.min_clearance.unwrap();
    assert!((least - r).abs() < 1e-6, "least clearance {least}");
    assert!(full.contacts.obstacle_contact_time > 0.0);
    assert!(full.contacts.deepest_obstacle_penetration.unwrap() < 1e-6);
    assert!(full.obstacles.longest_avoid_episode > o.longest_avoid_episode);
    assert!(full.formation_converged_at.is_some());
    // As point robots they drive into the wall and out through it.
    let points = summary("u_trap", &[("physics", "obstacles", "pass".into())]);
    assert!(points.obstacles.min_clearance.unwrap() < 0.0);
    assert!(points.contacts.deepest_obstacle_penetration.unwrap() > 0.25);
}

#[test]
fn the_angle_law_is_trapped_by_the_square_and_simulate_says_so() {
    let dir = temp_dir("shapes-angle-trap");
    let scn = dir.join("polygon_angle.toml");
    let text = std::fs::read_to_string(scenario_path("polygon_obstacle"))
        .unwrap()
        .replace("law = \"sliding\"", "law = \"angle\"")
        // As point robots: with bodies the angle law's robots slide along the square
        // instead of staying trapped inside it.
        + "\n[physics]\nobstacles = \"pass\"\nrobots = \"pass\"\n";
    std::fs::write(&scn, text).unwrap();
    let out = run(&[
        "simulate",
        scn.to_str().unwrap(),
        "--out",
        dir.join("out").to_str().unwrap(),
        "--force",
        "--telemetry-every",
        "0",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(
        err.contains("robots are still in AVOID at the end"),
        "simulate should warn about robots stuck in AVOID:\n{err}"
    );
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("out/summary.json")).unwrap()).unwrap();
    let o = &summary["obstacles"];
    assert!(o["in_avoid_at_end"].as_u64().unwrap() > 0);
    assert!(o["longest_avoid_episode"].as_f64().unwrap() > 20.0, "{o}");
}

#[test]
fn the_headline_demo_has_no_robot_contact() {
    let s = load_with("delta_obstacle", &[]);
    let body = s.sim.robots.body_radius;
    let mut sim = Sim::new(&s.sim);
    sim.run_to_end();
    let sum = sim.summary();
    assert_eq!(sum.robot_collisions, 0);
    let least = sum.robots_min_distance.unwrap();
    assert!(
        least >= 2.0 * body,
        "two robots came {least} m apart, under two body radii ({} m)",
        2.0 * body
    );
}

#[test]
fn the_trajectory_plot_draws_polygons_and_walls() {
    // The same run plotted with and without its obstacles: the obstacle fill colour
    // (120, 128, 145) appears only with them.
    let fill_pixels = |name: &str, text: &str| -> usize {
        let dir = temp_dir(&format!("shapes-plot-{name}"));
        let scn = dir.join(format!("{name}.toml"));
        std::fs::write(&scn, text).unwrap();
        let out = run(&[
            "plot",
            scn.to_str().unwrap(),
            "--out",
            dir.to_str().unwrap(),
            "--width",
            "800",
            "--height",
            "450",
            "--force",
        ]);
        assert!(out.status.success(), "{}", stderr(&out));
        let img = image_rgb(&dir.join("plots/trajectories.png"));
        img.chunks_exact(3)
            .filter(|p| p[0] == 120 && p[1] == 128 && p[2] == 145)
            .count()
    };
    let short = |name: &str| {
        std::fs::read_to_string(scenario_path(name))
            .unwrap()
            .replace("duration = 60.0", "duration = 25.0")
            .replace("duration = 50.0", "duration = 25.0")
    };
    let corridor = short("corridor");
    let without = corridor
        .split("\n[[obstacles]]")
        .next()
        .unwrap()
        .to_string();
    let with_walls = fill_pixels("walls", &corridor);
    assert!(with_walls > 500, "walls: {with_walls} fill pixels");
    assert_eq!(fill_pixels("none", &without), 0);
    let square = fill_pixels("square", &short("polygon_obstacle"));
    assert!(square > 500, "square: {square} fill pixels");
}

fn image_rgb(path: &std::path::Path) -> Vec<u8> {
    formation_sim::output::png_file::read_png(path)
        .unwrap()
        .data
}

/// One robot on y = −1.5 meets the 6 m front face (x = 6) of a quadrilateral whose top
/// vertex (6, 3) has interior angle `alpha`, as scripts/corner_dip.py sets it up.
fn corner_run(alpha_deg: f64, law: &str) -> Summary {
    let a = alpha_deg.to_radians();
    let b = (6.0 + 3.0 * a.sin(), 3.0 - 3.0 * a.cos());
    let text = format!(
        "[sim]\nduration = 16.0\n[formation]\noffsets = [[0.0, 0.0]]\n\
         [initial]\nmode = \"explicit\"\nposes = [[0.0, -1.5, 0.0, 1.0]]\n\
         [avoidance]\nlaw = \"{law}\"\n\
         [[obstacles]]\npolygon = [[6.0, -3.0], [6.0, 3.0], [{}, {}], [{}, -3.0]]\n",
        b.0, b.1, b.0
    );
    let s = formation_sim::scenario::from_toml_str(&text, std::path::Path::new("corner.toml"))
        .expect("valid corner scenario");
    let mut sim = Sim::new(&s.sim);
    sim.run_to_end();
    sim.summary()
}

#[test]
fn the_sliding_law_rounds_convex_corners_without_dipping_below_d_o() {
    for alpha in [30.0, 60.0, 90.0, 120.0, 150.0] {
        let o = corner_run(alpha, "sliding").obstacles;
        let least = o.min_clearance.unwrap();
        assert!(
            (0.5..0.53).contains(&least),
            "corner of {alpha}°: least clearance {least} m"
        );
        assert_eq!(o.collisions, 0);
        assert_eq!(o.in_avoid_at_end, 0);
    }
    // The angle law, on the same flat face, cuts in and hits it.
    assert!(corner_run(90.0, "angle").obstacles.collisions > 0);
}

#[test]
fn a_fine_polygon_and_a_one_point_wall_behave_as_the_disc_they_approximate() {
    // delta_obstacle's disc (centre (16, 1.9), r = 1) as a circumscribed 256-gon and as
    // a wall of thickness 2 along a 1 µm segment: the same clearance within 2 mm and
    // the same re-forming time within 0.1 s (the bits differ).
    let n = 256;
    let r = 1.0 / (std::f64::consts::PI / n as f64).cos();
    let ring: Vec<toml::Value> = (0..n)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            toml::Value::Array(vec![
                (16.0 + r * a.cos()).into(),
                (1.9 + r * a.sin()).into(),
            ])
        })
        .collect();
    let disc = summary("delta_obstacle", &[]);
    let as_shape = |key: &str, value: toml::Value, extra: Option<(&str, toml::Value)>| {
        let mut text = crate::common::toml_with("delta_obstacle", &[]);
        let mut doc: toml::Table = text.parse().unwrap();
        let obstacle = doc["obstacles"].as_array_mut().unwrap()[0]
            .as_table_mut()
            .unwrap();
        obstacle.clear();
        obstacle.insert(key.into(), value);
        if let Some((k, v)) = extra {
            obstacle.insert(k.into(), v);
        }
        text = toml::to_string(&doc).unwrap();
        let s =
            formation_sim::scenario::from_toml_str(&text, std::path::Path::new("d.toml")).unwrap();
        let mut sim = Sim::new(&s.sim);
        sim.run_to_end();
        sim.summary()
    };
    let poly = as_shape("polygon", toml::Value::Array(ring), None);
    let point = |x: f64| toml::Value::Array(vec![x.into(), 1.9.into()]);
    let wall = as_shape(
        "wall",
        toml::Value::Array(vec![point(16.0), point(16.000001)]),
        Some(("thickness", 2.0.into())),
    );
    for (name, s) in [("polygon", &poly), ("wall", &wall)] {
        let (a, b) = (
            disc.obstacles.min_clearance.unwrap(),
            s.obstacles.min_clearance.unwrap(),
        );
        assert!(
            (a - b).abs() < 2e-3,
            "{name}: least clearance {b} m, disc {a} m"
        );
        let (ca, cb) = (
            disc.formation_converged_at.unwrap(),
            s.formation_converged_at.unwrap(),
        );
        assert!(
            (ca - cb).abs() < 0.1,
            "{name}: re-formed at {cb} s, disc {ca} s"
        );
        assert_eq!(s.obstacles.collisions, 0, "{name}");
    }
}
