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

/// An observer that records how many edges each frame it is shown carries.
struct EdgeCounts {
    wants: bool,
    seen: Vec<usize>,
}

impl formation_sim::stream::Observer for EdgeCounts {
    fn wants_edges(&self) -> bool {
        self.wants
    }
    fn frame(
        &mut self,
        _k: usize,
        f: &formation_sim::frame::Frame,
    ) -> formation_sim::error::Result<()> {
        self.seen.push(f.edges.len());
        Ok(())
    }
}

#[test]
fn frames_built_without_edges_differ_only_in_their_edges() {
    let s = load_with("delta_obstacle", &[]);
    let mut sim = Sim::new(&s.sim);
    let mut with_edges = 0;
    while !sim.done() {
        let (full, lean) = (sim.frame(), sim.frame_with_edges(false));
        assert!(lean.edges.is_empty(), "step {}", full.step);
        with_edges += usize::from(!full.edges.is_empty());
        assert_eq!(full.robots, lean.robots, "step {}", full.step);
        assert_eq!(
            (full.t, full.step, full.formation_error.to_bits()),
            (lean.t, lean.step, lean.formation_error.to_bits())
        );
        assert_eq!(
            full.crossings.len(),
            lean.crossings.len(),
            "step {}",
            full.step
        );
        sim.run_to(sim.step_index() + 25);
    }
    assert!(
        with_edges > 0,
        "delta_obstacle's robots talk: some frame has edges"
    );
}

#[test]
fn a_stream_builds_edges_only_when_an_observer_reads_them() {
    use formation_sim::stream::FrameStream;
    let s = load_with("delta_obstacle", &[("sim", "duration", 5.0.into())]);
    let run = |wants: &[bool]| -> Vec<Vec<usize>> {
        let mut obs: Vec<EdgeCounts> = wants
            .iter()
            .map(|&w| EdgeCounts {
                wants: w,
                seen: Vec::new(),
            })
            .collect();
        let mut refs: Vec<&mut dyn formation_sim::stream::Observer> = obs
            .iter_mut()
            .map(|o| o as &mut dyn formation_sim::stream::Observer)
            .collect();
        FrameStream::new(&s.sim, s.schedule())
            .run(&mut refs)
            .expect("the run");
        obs.into_iter().map(|o| o.seen).collect()
    };
    let none = run(&[false]);
    assert!(none[0].iter().all(|&n| n == 0), "{:?}", none[0]);
    // One observer that reads edges: every observer's frames carry them.
    let some = run(&[false, true]);
    assert_eq!(some[0], some[1]);
    assert!(some[1].iter().any(|&n| n > 0), "{:?}", some[1]);
    assert_eq!(some[1].len(), none[0].len());
}
