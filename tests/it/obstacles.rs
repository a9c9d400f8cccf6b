//! Obstacle avoidance: the sliding law keeps its clearance on discs of 0.75–3 m and the
//! formation re-forms; the review's angle law holds its predicted clearance on a large
//! disc and collides with a small one (the known limitation, pinned).

use formation_sim::frame::Mode;
use formation_sim::sim::Sim;

use crate::common::load_with;

fn disc_on_path(radius: f64, law: &str) -> formation_sim::scenario::Scenario {
    // delta_obstacle's formation (seed 47) travels along y ≈ 1.9; the disc's near edge
    // stays at x = 14 whatever its radius, after the formation has formed (≈ 8.3 s).
    load_with(
        "delta_obstacle",
        &[
            ("obstacles", "radius", radius.into()),
            (
                "obstacles",
                "center",
                toml::Value::Array(vec![(14.0 + radius).into(), 1.9.into()]),
            ),
            ("avoidance", "law", law.into()),
        ],
    )
}

#[test]
fn sliding_law_keeps_clearance_and_the_formation_reforms() {
    for radius in [0.75, 1.5, 3.0] {
        let s = disc_on_path(radius, "sliding");
        let mut sim = Sim::new(&s.sim);
        let n = sim.robot_count();
        let mut entered = vec![false; n];
        while !sim.done() {
            for (i, e) in entered.iter_mut().enumerate() {
                *e |= sim.mode(i) == Mode::Avoid;
            }
            sim.step();
        }
        let sum = sim.summary();
        // "Within a few cm of d_o", both sides: not closer (a dip), and not staying
        // far out (a law that never approaches would pass a lower bound alone).
        // Measured: 0.531, 0.513, 0.504 m at r_o = 0.75, 1.5, 3 m.
        let min = sum.obstacles.min_clearance.expect("one obstacle");
        let d_o = s.sim.avoidance.standoff;
        assert!(
            (min - d_o).abs() <= 0.05,
            "r_o = {radius}: min clearance {min:.3} m, not within 5 cm of d_o = {d_o} m"
        );
        assert!(
            entered.iter().filter(|&&e| e).count() >= 2,
            "r_o = {radius}: fewer than two robots entered AVOID ({entered:?})"
        );
        for i in 0..n {
            assert_eq!(
                sim.mode(i),
                Mode::Form,
                "r_o = {radius}: robot {} still in AVOID",
                i + 1
            );
        }
        assert_eq!(sum.obstacles.collisions, 0, "r_o = {radius}");
        assert!(
            sum.final_.formation_error < 0.05,
            "r_o = {radius}: formation error at the end {} m",
            sum.final_.formation_error
        );
    }
}

#[test]
fn shipped_delta_obstacle_has_two_robots_avoiding() {
    let s = load_with("delta_obstacle", &[]);
    let mut sim = Sim::new(&s.sim);
    let mut entered = vec![false; sim.robot_count()];
    while !sim.done() {
        for (i, e) in entered.iter_mut().enumerate() {
            *e |= sim.mode(i) == Mode::Avoid;
        }
        sim.step();
    }
    let sum = sim.summary();
    let robots = entered.iter().filter(|&&e| e).count();
    assert!(robots >= 2, "robots that entered AVOID: {robots}");
    assert_eq!(sum.obstacles.in_avoid_at_end, 0);
    assert!(sum.formation_converged_at.is_some());
}

#[test]
fn angle_law_holds_its_equilibrium_clearance_on_a_large_disc() {
    let s = load_with("line_obstacle_angle", &[]);
    let c = &s.sim;
    let (d_o, r_s, r_o) = (
        c.avoidance.standoff,
        c.sensor.range,
        c.obstacles[0].as_disc().unwrap().radius,
    );
    let predicted = d_o + (d_o * d_o - r_s * r_s + r_o * r_o).sqrt() - r_o;
    let mut sim = Sim::new(&s.sim);
    // Per robot, the clearance at every step of its (last) AVOID episode.
    let n = sim.robot_count();
    let mut episode: Vec<Vec<f64>> = vec![Vec::new(); n];
    let mut last: Vec<Vec<f64>> = vec![Vec::new(); n];
    while !sim.done() {
        let f = sim.frame();
        for i in 0..n {
            if f.robots[i].mode == Mode::Avoid {
                episode[i].push(f.robots[i].clearance);
            } else if !episode[i].is_empty() {
                last[i] = std::mem::take(&mut episode[i]);
            }
        }
        sim.step();
    }
    let mut checked = 0;
    for (i, c) in last.iter().enumerate() {
        // Steady state: the last second (100 steps) of an episode of at least 3 s.
        if c.len() < 300 {
            continue;
        }
        let tail = &c[c.len() - 100..];
        let mean = tail.iter().sum::<f64>() / tail.len() as f64;
        assert!(
            (mean - predicted).abs() < 0.03,
            "robot {}: steady clearance {mean:.4} m vs predicted {predicted:.4} m",
            i + 1
        );
        checked += 1;
    }
    assert!(
        checked >= 2,
        "only {checked} robots followed the disc for 3 s"
    );
    assert_eq!(sim.summary().obstacles.collisions, 0);
}

#[test]
fn angle_law_collides_with_a_small_disc() {
    // r_o = 0.75 < r_s² / (2 d_o) = 2.25: no tangential equilibrium outside the disc.
    let s = disc_on_path(0.75, "angle");
    let warnings = formation_sim::scenario::warnings(&s);
    assert!(
        warnings.iter().any(|w| w.contains("obstacles.0.radius")),
        "check should warn: {warnings:?}"
    );
    let mut sim = Sim::new(&s.sim);
    sim.run_to_end();
    let sum = sim.summary();
    assert!(
        sum.obstacles.collisions >= 1,
        "expected a collision: {:?}",
        sum.obstacles
    );
    assert!(sum.obstacles.min_clearance.unwrap() < s.sim.robots.body_radius);
}
