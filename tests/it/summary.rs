//! The summary's performance measures (path length, control effort, contact pairs,
//! consensus settling) on runs whose answer is known without the simulator.

use std::path::Path;

use formation_sim::scenario;
use formation_sim::sim::{Sim, Summary};

fn load(text: &str) -> scenario::Scenario {
    scenario::from_toml_str(text, Path::new("case.toml")).unwrap_or_else(|e| panic!("{e}"))
}

fn run(text: &str) -> Summary {
    let mut sim = Sim::new(&load(text).sim);
    sim.run_to_end();
    sim.summary()
}

fn explicit(poses: &str, offsets: &str) -> String {
    format!(
        "[sim]\nduration = 10.0\n[formation]\noffsets = {offsets}\n\
         [initial]\nmode = \"explicit\"\nposes = {poses}\n"
    )
}

#[test]
fn a_robot_on_its_slot_line_drives_straight_with_no_effort() {
    // One robot at the origin heading +x, slot on the x axis: its target always lies
    // dead ahead, so w = 0 at every step and the path is the straight segment it drove.
    let text = explicit("[[0.0, 0.0, 0.0, 1.5]]", "[[0.0, 0.0]]");
    let mut sim = Sim::new(&load(&text).sim);
    sim.run_to_end();
    let sum = sim.summary();
    let frame = sim.frame();
    let end = frame.robots[0];
    assert_eq!(end.y, 0.0, "the run left the x axis");
    assert!(
        (sum.path_length[0] - end.x).abs() < 1e-9,
        "path length {} m, distance driven {} m",
        sum.path_length[0],
        end.x
    );
    assert!(end.x > 10.0 * 0.2, "it moved at least at V_m");
    assert_eq!(sum.control_effort, [0.0]);
    // One robot has nothing to agree with: every spread is 0 from the start, so the
    // consensus counts as settled at the first talk (t = T_c = 0.1 s).
    assert_eq!(sum.consensus_settled_at, Some(0.1));
    assert_eq!(sum.robot_pairs_in_contact, 0);
}

#[test]
fn bang_bang_turning_costs_w_max_per_second() {
    // Two robots heading away from their targets turn at |w| = w_max until aligned;
    // every applied step costs at most w_max·dt, so the effort is at most w_max·T.
    let text = explicit(
        "[[0.0, 0.0, 3.0, 1.0], [0.0, 1.0, -3.0, 1.0]]",
        "[[0.0, 0.0], [0.0, 1.0]]",
    );
    let s = run(&text);
    for (i, e) in s.control_effort.iter().enumerate() {
        assert!(
            *e > 2.0 * 1.0,
            "robot {}: effort {e} rad, but it had to turn round",
            i + 1
        );
        assert!(
            *e <= 2.0 * 10.0 + 1e-9,
            "robot {}: effort {e} rad > w_max·T",
            i + 1
        );
    }
}

#[test]
fn pairs_in_contact_count_each_pair_once() {
    // Point robots 1 and 2 start 0.15 m apart (closer than 2 × 0.1 m) and drive apart
    // to slots 1 m apart; robot 3 stays clear. One pair touched, however long.
    let text = explicit(
        "[[0.0, 0.0, 0.0, 1.0], [0.0, 0.15, 0.0, 1.0], [0.0, -1.5, 0.0, 1.0]]",
        "[[0.0, 0.0], [0.0, 1.0], [0.0, -1.5]]",
    ) + "[physics]\nrobots = \"pass\"\n";
    let s = run(&text);
    assert!(s.robot_collisions >= 1);
    assert_eq!(s.robot_pairs_in_contact, 1);
}

#[test]
fn consensus_settles_when_the_spreads_fall_a_millionfold() {
    let s = run(&explicit(
        "[[0.0, 0.0, 0.5, 1.0], [1.0, 0.0, 1.5, 0.4]]",
        "[[0.0, 0.0], [0.0, 1.0]]",
    ));
    // Two neighbours average to the same values at the first talk: settled at 0.1 s.
    assert_eq!(s.consensus_settled_at, Some(0.1));
    assert!(s.consensus.spread.heading <= 1e-6 * 1.0);
}

#[test]
fn initial_speeds_are_drawn_from_speed_range() {
    // One value for every robot: the speed consensus is that value exactly, whatever
    // the graph does (every average of equal numbers is the number).
    let text = "[formation]\nshape = \"line\"\n[initial]\nspeed_range = [0.375, 0.375]\n";
    let s = run(text);
    assert_eq!(s.consensus.speed, 0.375);
    assert_eq!(s.consensus.spread.speed, 0.0);
    // The default draws v(0) in [V_m, V_M): robot 1's first talk mixes values from it.
    let d = run("[formation]\nshape = \"line\"\n");
    assert!(
        (0.2..1.5).contains(&d.consensus.speed),
        "{}",
        d.consensus.speed
    );
}
