//! Formation methods and faults (docs/algorithm.md, "Other formation methods",
//! "Faults"): each method builds Table 2's delta from the shipped start; message loss
//! 0 is no loss at all; losses and failures give the same bits on any thread count;
//! a failed robot stays put and stops talking; a failed leader stops its followers.

use formation_sim::sim::{Sim, Summary};

use crate::common::{digests_per_step, load_with};

fn run(edits: &[(&str, &str, toml::Value)]) -> Summary {
    let mut sim = Sim::new(&load_with("delta", edits).sim);
    sim.run_to_end();
    sim.summary()
}

#[test]
fn every_method_builds_table_2s_delta_from_the_shipped_start() {
    for method in ["savkin", "leader_follower", "displacement"] {
        let s = run(&[("formation", "method", method.into())]);
        assert_eq!(s.faults.method, method);
        assert!(
            s.formation_converged_at.is_some(),
            "{method}: not converged"
        );
        for p in &s.pairs {
            assert!(
                (p.dx - p.expected_dx).abs() < 0.03 && (p.dy - p.expected_dy).abs() < 0.03,
                "{method}: robots {} and {} at ({}, {}), expected ({}, {})",
                p.i,
                p.j,
                p.dx,
                p.dy,
                p.expected_dx,
                p.expected_dy
            );
        }
        // The formation travels at about its speed: ṽ for the consensus laws, the
        // leader's (V_m + V_M) / 2 for leader–follower.
        assert!(
            (s.final_.travel_speed_last_5s - s.consensus.speed).abs() < 0.1
                || method == "leader_follower",
            "{method}: travels at {}",
            s.final_.travel_speed_last_5s
        );
    }
}

#[test]
fn a_loss_probability_of_zero_is_no_loss_at_every_step() {
    for method in ["savkin", "displacement"] {
        let plain = load_with("delta", &[("formation", "method", method.into())]);
        let zero = load_with(
            "delta",
            &[
                ("formation", "method", method.into()),
                ("faults", "message_loss", 0.0.into()),
                ("faults", "motion_noise", 0.0.into()),
                ("faults", "heading_noise", 0.0.into()),
                ("faults", "position_noise", 0.0.into()),
            ],
        );
        let (mut a, mut b) = (Sim::new(&plain.sim), Sim::new(&zero.sim));
        while !a.done() {
            a.step();
            b.step();
            assert_eq!(a.digest(), b.digest(), "{method}: step {}", a.step_index());
        }
        assert_eq!(b.summary().faults.messages_lost, 0);
    }
}

#[test]
fn losses_and_a_failure_give_the_same_bits_for_one_two_and_four_threads() {
    // 3000 robots, so talks run in parallel chunks; 30 % of messages lost and robot 7
    // failing at 0.2 s.
    let s = load_with(
        "swarm_10k",
        &[
            ("formation", "count", 3000.into()),
            ("sim", "duration", 0.6.into()),
            ("faults", "message_loss", 0.3.into()),
            ("faults", "fail_robot", 7.into()),
            ("faults", "fail_at", 0.2.into()),
            ("faults", "motion_noise", 0.05.into()),
            ("faults", "heading_noise", 0.1.into()),
            ("faults", "position_noise", 0.02.into()),
        ],
    );
    let trace = |threads: usize| digests_per_step(&s.sim, threads);
    let (one, summary) = trace(1);
    assert!(
        summary.faults.messages_lost > 1000,
        "{}",
        summary.faults.messages_lost
    );
    assert_eq!(summary.faults.failed_robot, Some(7));
    assert_eq!(one, trace(2).0, "2 threads differ from 1");
    assert_eq!(one, trace(4).0, "4 threads differ from 1");
}

#[test]
fn a_failed_robot_stays_put_and_stops_talking() {
    let s = load_with(
        "delta",
        &[
            ("faults", "fail_robot", 2.into()),
            ("faults", "fail_at", 3.0.into()),
        ],
    );
    let mut sim = Sim::new(&s.sim);
    sim.run_to(300);
    let at = sim.frame().robots[1];
    sim.run_to_end();
    let end = sim.frame().robots[1];
    assert_eq!((at.x, at.y, at.theta), (end.x, end.y, end.theta));
    // Its consensus values froze when it failed: nobody's messages reach it.
    assert_eq!(
        (at.theta_c, at.v_c, at.ref_x),
        (end.theta_c, end.v_c, end.ref_x)
    );
    assert_eq!((end.v, end.w), (0.0, 0.0));
    let sum = sim.summary();
    assert_eq!(sum.faults.failed_at, Some(3.0));
    // The other four build their part of the delta and travel on.
    assert!(sum.faults.recovered_at.is_some(), "{:?}", sum.faults);
    assert!(sum.final_.travel_speed_last_5s > 0.5);
}

#[test]
fn a_failed_leader_stops_its_followers() {
    let edits = |fail: i64| {
        vec![
            ("formation", "shape", "line".into()),
            ("formation", "method", "leader_follower".into()),
            ("faults", "fail_robot", fail.into()),
            ("faults", "fail_at", 5.0.into()),
        ]
    };
    let ok = run(&edits(0));
    assert!(
        ok.final_.travel_speed_last_5s > 0.8,
        "{}",
        ok.final_.travel_speed_last_5s
    );
    let failed = run(&edits(1));
    assert!(
        failed.final_.travel_speed_last_5s < 0.5,
        "the followers travel on at {}",
        failed.final_.travel_speed_last_5s
    );
}

#[test]
fn noise_moves_the_robots_and_the_law_still_forms() {
    // 2 cm of position noise and 0.1 rad/√s of heading noise: the delta still forms
    // within 10 cm, and the run differs from the noiseless one.
    let plain = run(&[]);
    let noisy = run(&[
        ("faults", "position_noise", 0.02.into()),
        ("faults", "heading_noise", 0.1.into()),
    ]);
    assert_ne!(plain.digest, noisy.digest);
    assert!(
        noisy.final_.formation_error < 0.1,
        "{}",
        noisy.final_.formation_error
    );
    // Repeatable: the same seed, the same noise.
    let again = run(&[
        ("faults", "position_noise", 0.02.into()),
        ("faults", "heading_noise", 0.1.into()),
    ]);
    assert_eq!(noisy.digest, again.digest);
}
