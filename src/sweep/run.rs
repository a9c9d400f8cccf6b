//! One run of a sweep: the point's scenario with the run's seed, simulated to the end
//! with no telemetry and nothing kept per step, reduced to one [`Row`].

use std::time::Instant;

use crate::error::{Error, Result};
use crate::sim::Sim;

use super::row::{Failure, Outcome, Row};
use super::spec::{Criteria, Point, Sweep};

/// Steps between checks for an interrupt (a 5-robot step takes about a microsecond).
const CHECK_EVERY: u64 = 4096;

/// Simulates replicate `r` at `point`. An interrupt (SIGINT/SIGTERM) stops the run and
/// returns the error: a run in flight is not kept.
pub fn run(sweep: &Sweep, point: &Point, r: u64) -> Result<Row> {
    let seed = super::key::run_seed(sweep.grid.master_seed, &point.canonical, r);
    let start = Instant::now();
    let mut row = Row {
        point: point.index as u32,
        replicate: r,
        seed,
        outcome: None,
        failure: Failure::NoStart,
        wall_ms: 0.0,
    };
    let scn = match sweep.scenario(point, seed) {
        Ok(s) => s,
        // A random start that cannot be drawn for this seed (say, no connected start in
        // the tries allowed: only `initial.*` problems, as every other value was checked
        // at every point before the sweep began) is a failed run, not a failed sweep.
        Err(Error::Invalid { problems, .. })
            if problems.iter().all(|p| p.starts_with("initial.")) =>
        {
            row.wall_ms = start.elapsed().as_secs_f64() * 1e3;
            return Ok(row);
        }
        Err(e) => return Err(e),
    };
    let mut cfg = scn.sim;
    cfg.converged_error = sweep.criteria.formation_error;
    let mut sim = Sim::new(&cfg);
    while !sim.done() {
        sim.run_to(sim.step_index() + CHECK_EVERY);
        crate::interrupt::check()?;
    }
    let s = sim.summary();
    let (outcome, failure) = judge(&s, sim.failure().is_some(), &sweep.criteria);
    row.outcome = Some(outcome);
    row.failure = failure;
    row.wall_ms = start.elapsed().as_secs_f64() * 1e3;
    Ok(row)
}

/// The mean of per-robot values, summed in robot order (0 for no robots).
fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

/// The row's values from a summary, and the first failure that applies: a state that
/// stopped being finite, a crash (a robot halted by contact model `stop`), a collision (clearance below `criteria.min_clearance`), then,
/// for a formation that did not converge, a split graph, an error within twice the
/// threshold (the heading-lattice band, docs/algorithm.md), or plainly not converged.
pub(crate) fn judge(s: &crate::sim::Summary, non_finite: bool, c: &Criteria) -> (Outcome, Failure) {
    let collided = s
        .obstacles
        .min_clearance
        .is_some_and(|m| m < c.min_clearance);
    let failure = if non_finite {
        Failure::NonFinite
    } else if !s.contacts.crashed.is_empty() {
        Failure::Crash
    } else if collided {
        Failure::Collision
    } else if s.formation_converged_at.is_some() {
        Failure::None
    } else if !s.graph.connected_throughout {
        Failure::GraphSplit
    } else if s.final_.formation_error < 2.0 * c.formation_error {
        Failure::NearThreshold
    } else {
        Failure::NotConverged
    };
    let outcome = Outcome {
        converged_at: s.formation_converged_at,
        formation_error: s.final_.formation_error,
        max_abs_heading: s.final_.max_abs_heading,
        min_clearance: s.obstacles.min_clearance,
        collisions: s.obstacles.collisions as u64,
        robot_collisions: s.robot_collisions as u64,
        avoid_episodes: s.obstacles.avoid_episodes as u64,
        robot_pairs_in_contact: s.robot_pairs_in_contact as u64,
        crashed: s.contacts.crashed.len() as u64,
        recovered_at: s.faults.recovered_at,
        travel_speed: s.final_.travel_speed_last_5s,
        messages_lost: s.faults.messages_lost,
        consensus_settled_at: s.consensus_settled_at,
        path_length: mean(&s.path_length),
        control_effort: mean(&s.control_effort),
        connected_throughout: s.graph.connected_throughout,
        max_components: s.graph.max_components as u64,
        first_disconnected_at: s.graph.first_disconnected_at,
        consensus: [
            s.consensus.heading,
            s.consensus.speed,
            s.consensus.ref_x,
            s.consensus.ref_y,
        ],
        digest: s.digest.clone(),
    };
    (outcome, failure)
}
