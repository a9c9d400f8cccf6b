//! The review's claims (eq. 5, Tables 3–5) for the line and delta formations, over the
//! first 8 seeds whose communication graph stays connected.

use formation_sim::sim::{Sim, Summary};

use crate::common::load_with;

fn run(name: &str, seed: i64, dt: f64) -> Summary {
    let s = load_with(
        name,
        &[("sim", "seed", seed.into()), ("sim", "dt", dt.into())],
    );
    let mut sim = Sim::new(&s.sim);
    sim.run_to_end();
    sim.summary()
}

/// The first `k` seeds (from 1) whose graph stays connected throughout.
fn connected_runs(name: &str, k: usize, dt: f64) -> Vec<(i64, Summary)> {
    let mut out = Vec::new();
    for seed in 1..200 {
        let s = run(name, seed, dt);
        if s.graph.connected_throughout {
            out.push((seed, s));
            if out.len() == k {
                return out;
            }
        }
    }
    panic!("fewer than {k} connected seeds of {name} in 1..200");
}

fn assert_eq5(name: &str, seed: i64, s: &Summary) {
    let f = &s.final_;
    assert!(
        f.formation_error < 0.05,
        "{name} seed {seed}: formation error at t = 50 s is {} m (want < 0.05)",
        f.formation_error
    );
    assert!(
        f.mean_abs_heading_last_5s < 0.05,
        "{name} seed {seed}: mean |θ| over the last 5 s is {} rad (want < 0.05)",
        f.mean_abs_heading_last_5s
    );
    for (i, v) in f.mean_speed_last_5s.iter().enumerate() {
        assert!(
            (v - s.consensus.speed).abs() < 0.03,
            "{name} seed {seed}: robot {} mean speed {v} m/s vs ṽ_o = {} m/s",
            i + 1,
            s.consensus.speed
        );
    }
    let sp = &s.consensus.spread;
    for (var, x) in [
        ("heading", sp.heading),
        ("speed", sp.speed),
        ("ref_x", sp.ref_x),
        ("ref_y", sp.ref_y),
    ] {
        assert!(
            x < 1e-9,
            "{name} seed {seed}: consensus spread of {var} is {x}"
        );
    }
}

#[test]
fn line_formation_reaches_the_claims_of_eq5() {
    for (seed, s) in connected_runs("line", 8, 0.01) {
        assert_eq5("line", seed, &s);
        // Table 5: x_1 − x_2 → 0, y_1 − y_2 → −0.5. At dt = 0.01 the bang-bang heading
        // moves on a lattice of w_max·dt = 0.02 rad, which leaves each robot a steady
        // cross-track offset of up to c·w_max·dt / 2 = 0.015 m (measured: up to 0.014),
        // so a pair may differ by up to c·w_max·dt = 0.03 m. The ±0.02 of Table 5 is
        // checked at dt = 0.005 below.
        let p = &s.pairs[0];
        assert!(p.dx.abs() < 0.02, "line seed {seed}: x_1 − x_2 = {}", p.dx);
        assert!(
            (p.dy + 0.5).abs() < 0.03,
            "line seed {seed}: y_1 − y_2 = {} (want −0.5 ± c·w_max·dt)",
            p.dy
        );
    }
}

#[test]
fn line_formation_meets_table5_at_half_the_step() {
    for (seed, s) in connected_runs("line", 8, 0.005) {
        assert_eq5("line@dt=0.005", seed, &s);
        let p = &s.pairs[0];
        assert!(p.dx.abs() < 0.02, "seed {seed}: x_1 − x_2 = {}", p.dx);
        assert!(
            (p.dy + 0.5).abs() < 0.02,
            "seed {seed}: y_1 − y_2 = {}",
            p.dy
        );
    }
}

/// Robot `i` minus robot `j` (1-based) at the end, from the consecutive pairs.
fn difference(s: &Summary, i: usize, j: usize) -> (f64, f64) {
    assert!(i < j);
    s.pairs[i - 1..j - 1]
        .iter()
        .fold((0.0, 0.0), |(x, y), p| (x + p.dx, y + p.dy))
}

#[test]
fn the_shipped_delta_ends_in_table_2s_delta() {
    // Table 2: C_1 = (0, −1.5), C_3 = (2, −0.5), C_5 = (0, 0.5): robot 3 is the apex.
    // Each robot sits within c·w_max·dt / 2 = 0.015 m of its slot across the track
    // (the heading lattice), so a difference may be off by twice that.
    let s = run("delta", 1, 0.01);
    let (dx, dy) = difference(&s, 1, 3);
    assert!((dx + 2.0).abs() < 0.03, "x_1 − x_3 = {dx} (want −2)");
    assert!((dy + 1.0).abs() < 0.03, "y_1 − y_3 = {dy} (want −1)");
    let (dx, dy) = difference(&s, 1, 5);
    assert!(dx.abs() < 0.03, "x_1 − x_5 = {dx} (want 0)");
    assert!((dy + 2.0).abs() < 0.03, "y_1 − y_5 = {dy} (want −2)");
    let (dx, dy) = difference(&s, 2, 4);
    assert!(
        dx.abs() < 0.03 && (dy + 1.0).abs() < 0.03,
        "robots 2–4: ({dx}, {dy})"
    );
}

#[test]
fn the_shipped_line_ends_in_table_2s_line() {
    // Table 2: Y_1 = −2 … Y_5 = 0, X_i = 0: robot 1 is 2 m to the right of robot 5.
    let s = run("line", 1, 0.01);
    let (dx, dy) = difference(&s, 1, 5);
    assert!(dx.abs() < 0.03, "x_1 − x_5 = {dx} (want 0)");
    assert!((dy + 2.0).abs() < 0.03, "y_1 − y_5 = {dy} (want −2)");
    for p in &s.pairs {
        assert!(
            (p.dy + 0.5).abs() < 0.03,
            "y_{} − y_{} = {}",
            p.i,
            p.j,
            p.dy
        );
    }
}

#[test]
fn delta_formation_reaches_the_claims_of_eq5() {
    for (seed, s) in connected_runs("delta", 8, 0.01) {
        assert_eq5("delta", seed, &s);
        for p in &s.pairs {
            let (ex, ey) = (p.dx - p.expected_dx, p.dy - p.expected_dy);
            assert!(
                ex.abs() < 0.03 && ey.abs() < 0.03,
                "delta seed {seed}: robots {}–{} off their relative slot by ({ex}, {ey})",
                p.i,
                p.j
            );
        }
    }
}

#[test]
fn consensus_travel_mode_heads_along_the_agreed_heading() {
    let s = load_with("delta_consensus", &[]);
    let mut sim = Sim::new(&s.sim);
    sim.run_to_end();
    let sum = sim.summary();
    assert!(
        sum.final_.formation_error < 0.05,
        "{}",
        sum.final_.formation_error
    );
    let f = sim.frame();
    for r in &f.robots {
        let off = formation_sim::geometry::wrap_angle(r.theta - sum.consensus.heading);
        assert!(
            off.abs() < 0.05,
            "heading {} vs θ̃ {}",
            r.theta,
            sum.consensus.heading
        );
    }
}
