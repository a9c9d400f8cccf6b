//! Scale: swarm scenarios load, and parallel stepping is bit-identical for any number
//! of threads (chunks are fixed, cross-robot sums are combined in chunk order).

use formation_sim::scenario;
use formation_sim::sim::Sim;

use crate::common::{digests_of, digests_per_step, load_with, scenario_path};

#[test]
fn one_two_and_four_threads_give_the_same_bits() {
    // 6000 robots: six chunks of parallel work, 60 steps with 6 talks; 12 obstacles
    // so the obstacle index is used too.
    let mut s = load_with(
        "swarm_10k_scattered",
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
        .map(|k| {
            formation_sim::obstacle::Shape::Disc(formation_sim::obstacle::Disc {
                center: glam::DVec2::new(5.0 + 5.0 * k as f64, 31.0),
                radius: 1.0,
            })
        })
        .collect();
    let (one, s1) = digests_per_step(&s.sim, 1);
    for threads in [2, 4] {
        let (other, sn) = digests_per_step(&s.sim, threads);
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
fn threads_give_the_same_bits_when_candidate_lists_are_reused() {
    // A swarm around its slots moves together, so the neighbour search reuses its
    // candidate lists across talks (every 2 steps here): still the same bits for any
    // number of threads.
    let s = load_with(
        "swarm_10k",
        &[
            ("formation", "count", 5000.into()),
            ("sim", "duration", 0.4.into()),
        ],
    );
    let (one, _) = digests_per_step(&s.sim, 1);
    let (two, _) = digests_per_step(&s.sim, 2);
    assert_eq!(one, two, "2 threads differ from 1 thread at some step");
}

#[test]
fn steps_run_in_one_call_give_the_bits_of_steps_run_one_by_one() {
    // A call that runs many steps (`run_to`, `run_to_end`) enters the thread pool once
    // and runs its steps there; `step` enters it for one step. 3000 robots (three
    // chunks, so the steps have parallel passes), bodies, talks every 2 steps; on
    // rayon's global pool and on a dedicated one. The state after 17 steps, after 40,
    // and at the end, and the summary, are those of the step-by-step run.
    let s = load_with(
        "swarm_10k",
        &[
            ("formation", "count", 3000.into()),
            ("sim", "duration", 0.6.into()),
        ],
    );
    let (by_step, summary) = digests_per_step(&s.sim, 2);
    let summary = serde_json::to_string(&summary).expect("summary serialises");
    for mut sim in [Sim::new(&s.sim), Sim::with_threads(&s.sim, 2)] {
        sim.run_to(17);
        assert_eq!((sim.step_index(), sim.digest()), (17, by_step[16]));
        sim.run_to(40);
        assert_eq!((sim.step_index(), sim.digest()), (40, by_step[39]));
        sim.run_to_end();
        assert_eq!(sim.digest(), *by_step.last().expect("the run has steps"));
        let whole = serde_json::to_string(&sim.summary()).expect("summary serialises");
        assert_eq!(whole, summary, "the summaries differ");
    }
}

#[test]
fn the_thousand_robot_swarm_builds_its_formation_connected() {
    // swarm_1k's header promises it: formation error below 0.05 m before the end of
    // the run, and one connected graph throughout.
    let s = scenario::load(&scenario_path("swarm_1k")).unwrap_or_else(|e| panic!("{e}"));
    let mut sim = Sim::new(&s.sim);
    sim.run_to_end();
    let summary = sim.summary();
    assert!(summary.graph.connected_throughout, "{:?}", summary.graph);
    let at = summary
        .formation_converged_at
        .unwrap_or_else(|| panic!("not converged: error {}", summary.final_.formation_error));
    assert!(at < s.sim.steps as f64 * s.sim.dt, "converged at {at} s");
    assert!(summary.final_.formation_error < 0.05);
    // Bodies: touching, never overlapping.
    assert!(summary.contacts.deepest_robot_overlap.unwrap() < 1e-3);
}

#[test]
fn swarm_scenarios_are_valid_and_connected_at_start() {
    for name in ["swarm_1k", "swarm_10k", "swarm_10k_scattered", "swarm_100k"] {
        let s = scenario::load(&scenario_path(name)).unwrap_or_else(|e| panic!("{e}"));
        assert!(s.robot_count() >= 1000);
        assert!(
            scenario::warnings(&s).is_empty(),
            "{name}: {:?}",
            scenario::warnings(&s)
        );
    }
}

/// A run too big for the memory it may use is refused before it allocates: exit 2 with
/// the estimate and the limit, and no output folder (under `ulimit -v`, a failed
/// allocation would otherwise abort the process).
#[test]
fn a_run_too_big_for_the_address_space_limit_is_refused_not_aborted() {
    let dir = crate::common::temp_dir("memory-refusal");
    let path = dir.join("big.toml");
    // A short run: without the refusal it would end (or abort) quickly, not hang.
    let text = crate::common::toml_with(
        "swarm_10k",
        &[
            ("formation", "count", 1_000_000.into()),
            ("sim", "duration", 0.05.into()),
        ],
    );
    std::fs::write(&path, text).unwrap();
    let out = dir.join("out");
    let cmd = format!(
        "ulimit -v 1200000 && exec \"{}\" simulate \"{}\" --out \"{}\"",
        env!("CARGO_BIN_EXE_formation-sim"),
        path.display(),
        out.display()
    );
    let o = std::process::Command::new("sh")
        .args(["-c", &cmd])
        .output()
        .unwrap();
    let err = crate::common::stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("a run of 1000000 robots needs about") && err.contains("ulimit -v"),
        "{err}"
    );
    assert!(!out.exists(), "nothing is written");
}

/// The digest after every step and the summary, with the branch-free passes or with
/// every robot decided and moved one by one.
fn trace(cfg: &formation_sim::sim::SimConfig, reference: bool) -> (Vec<u64>, String) {
    let mut sim = Sim::with_threads(cfg, 2);
    sim.set_reference_step(reference);
    let (digests, summary) = digests_of(sim);
    let summary = serde_json::to_string(&summary).expect("summary serialises");
    (digests, summary)
}

#[test]
fn the_branch_free_passes_give_the_bits_of_the_robot_by_robot_step() {
    // 3000 scattered point robots, three chunks; 40 obstacle discs in one corner, so
    // chunks with robots near them take the full decision and the others the
    // branch-free one, and robots pass from one to the other; 1 s, so the last-5-s
    // sums and every applied sample are summed. Both travel modes. Every step's state
    // and the whole summary (the sums: path length, effort, last-5-s means) agree.
    for heading in ["x_axis", "consensus"] {
        let mut s = load_with(
            "swarm_10k_scattered",
            &[
                ("formation", "count", 3000.into()),
                ("formation", "heading", heading.into()),
                (
                    "initial",
                    "region",
                    toml::Value::Array(vec![
                        toml::Value::Array(vec![0.0.into(), 0.0.into()]),
                        toml::Value::Array(vec![44.0.into(), 44.0.into()]),
                    ]),
                ),
                ("initial", "require_connected", false.into()),
                ("sim", "duration", 1.0.into()),
                ("physics", "obstacles", "pass".into()),
                ("physics", "robots", "pass".into()),
            ],
        );
        s.sim.obstacles = (0..40)
            .map(|k| {
                formation_sim::obstacle::Shape::Disc(formation_sim::obstacle::Disc {
                    center: glam::DVec2::new(
                        2.0 + 3.0 * (k % 5) as f64,
                        2.0 + 3.0 * (k / 5) as f64,
                    ),
                    radius: 0.6,
                })
            })
            .collect();
        let (fast, fast_summary) = trace(&s.sim, false);
        let (reference, reference_summary) = trace(&s.sim, true);
        let first = fast.iter().zip(&reference).position(|(a, b)| a != b);
        assert_eq!(
            first, None,
            "{heading}: the state differs from step {first:?} on"
        );
        assert_eq!(
            fast_summary, reference_summary,
            "{heading}: the summaries differ"
        );
    }
}
