//! Scale: swarm scenarios load, and parallel stepping is bit-identical for any number
//! of threads (chunks are fixed, cross-robot sums are combined in chunk order).

use formation_sim::scenario;
use formation_sim::sim::Sim;

use crate::common::{load_with, scenario_path};

#[test]
fn one_two_and_four_threads_give_the_same_bits() {
    // 6000 robots: three chunks of parallel work, 60 steps with 6 talks; 12 obstacles
    // so the obstacle index is used too.
    let mut s = load_with(
        "swarm_10k",
        &[
            ("formation", "count", 6000.into()),
            (
                "initial",
                "region",
                toml::Value::Array(vec![
                    toml::Value::Array(vec![0.0.into(), 0.0.into()]),
                    toml::Value::Array(vec![62.0.into(), 62.0.into()]),
                ]),
            ),
            ("sim", "duration", 0.6.into()),
        ],
    );
    s.sim.obstacles = (0..12)
        .map(|k| formation_sim::sim::Disc {
            center: formation_sim::geometry::V2::new(5.0 + 5.0 * k as f64, 31.0),
            radius: 1.0,
        })
        .collect();
    let run = |threads: usize| {
        let mut sim = Sim::with_threads(&s.sim, threads);
        let mut trace = Vec::new();
        while !sim.done() {
            sim.step();
            trace.push(sim.digest());
        }
        (trace, sim.summary())
    };
    let (one, s1) = run(1);
    for threads in [2, 4] {
        let (other, sn) = run(threads);
        assert_eq!(
            one, other,
            "{threads} threads differ from 1 thread at some step"
        );
        assert_eq!(
            s1.final_.formation_error.to_bits(),
            sn.final_.formation_error.to_bits()
        );
        assert_eq!(s1.obstacles.min_clearance, sn.obstacles.min_clearance);
        assert_eq!(s1.robots_min_distance, sn.robots_min_distance);
    }
}

#[test]
fn swarm_scenarios_are_valid_and_connected_at_start() {
    for name in ["swarm_10k", "swarm_100k"] {
        let s = scenario::load(&scenario_path(name)).unwrap_or_else(|e| panic!("{e}"));
        assert!(s.robot_count() >= 10_000);
        assert!(
            scenario::warnings(&s).is_empty(),
            "{name}: {:?}",
            scenario::warnings(&s)
        );
    }
}
