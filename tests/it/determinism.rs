//! Determinism: reruns are bit-identical, and each shipped scenario's final-state digest
//! matches the committed one in tests/digests.txt.

use std::collections::BTreeMap;

use formation_sim::sim::Sim;

use crate::common::{load_with, repo, scenario_path};

const SCENARIOS: [&str; 11] = [
    "line",
    "delta",
    "delta_around_c",
    "delta_obstacle",
    "line_obstacle_angle",
    "delta_consensus",
    "polygon_obstacle",
    "corridor",
    "u_trap",
    "field",
    "dense",
];

#[test]
fn two_runs_are_bit_identical_at_every_step() {
    let s = load_with("delta_obstacle", &[]);
    let (mut a, mut b) = (Sim::new(&s.sim), Sim::new(&s.sim));
    while !a.done() {
        let (fa, fb) = (a.frame(), b.frame());
        for (ra, rb) in fa.robots.iter().zip(&fb.robots) {
            assert_eq!(ra.x.to_bits(), rb.x.to_bits(), "step {}", fa.step);
            assert_eq!(ra.y.to_bits(), rb.y.to_bits(), "step {}", fa.step);
            assert_eq!(ra.theta.to_bits(), rb.theta.to_bits(), "step {}", fa.step);
        }
        a.step();
        b.step();
    }
    assert_eq!(a.digest(), b.digest());
}

#[test]
fn seeds_give_different_runs() {
    let d = |seed: i64| {
        let mut sim = Sim::new(&load_with("delta", &[("sim", "seed", seed.into())]).sim);
        sim.run_to_end();
        sim.digest()
    };
    assert_ne!(d(1), d(2));
}

#[test]
fn shipped_scenarios_match_their_committed_digests() {
    let path = repo().join("tests").join("digests.txt");
    let mut got = BTreeMap::new();
    for name in SCENARIOS {
        let scn = formation_sim::scenario::load(&scenario_path(name)).expect("shipped scenario");
        let mut sim = Sim::new(&scn.sim);
        sim.run_to_end();
        got.insert(name.to_string(), format!("{:016x}", sim.digest()));
    }
    let update = match std::env::var("UPDATE_DIGESTS").as_deref() {
        Err(_) | Ok("") | Ok("0") => false,
        Ok("1") => true,
        Ok(other) => panic!("UPDATE_DIGESTS must be 1 or 0 (got {other:?})"),
    };
    if update {
        let text: String = got.iter().map(|(k, v)| format!("{k} {v}\n")).collect();
        std::fs::write(&path, text).expect("write tests/digests.txt");
        return;
    }
    let text = std::fs::read_to_string(&path).unwrap_or_default();
    let want: BTreeMap<String, String> = text
        .lines()
        .filter_map(|l| l.split_once(' '))
        .map(|(k, v)| (k.to_string(), v.trim().to_string()))
        .collect();
    for (name, digest) in &got {
        assert_eq!(
            want.get(name),
            Some(digest),
            "scenario {name}: final-state digest changed (committed {:?}, now {digest}). \
             If the change in behaviour is intended, re-mint with \
             `UPDATE_DIGESTS=1 cargo test --test it determinism` and commit tests/digests.txt",
            want.get(name)
        );
    }
}
