//! The non-fatal findings of `check` on a valid scenario.

use super::Scenario;
use crate::sim::graph::components_of;
use crate::sim::AvoidLaw;
use glam::DVec2;

/// Most robots whose start `check` searches for a disconnected graph (about half a
/// second at 10^6 on the 2-core development machine).
pub(crate) const GRAPH_WARNING_MAX: usize = 1_000_000;

/// Non-fatal findings of `check`: each a sentence naming the key.
pub fn warnings(s: &Scenario) -> Vec<String> {
    warnings_up_to(s, GRAPH_WARNING_MAX)
}

/// [`warnings`], searching the start's graph only up to `graph_max` robots.
fn warnings_up_to(s: &Scenario, graph_max: usize) -> Vec<String> {
    let mut w = Vec::new();
    let c = &s.sim;
    if c.avoidance.law == AvoidLaw::Angle {
        let r_min = c.sensor.range * c.sensor.range / (2.0 * c.avoidance.standoff);
        for (k, o) in c.obstacles.iter().enumerate() {
            let Some(o) = o.as_disc() else { continue };
            if o.radius <= r_min {
                w.push(format!(
                    "obstacles.{k}.radius: the angle law holds its clearance only on discs with r_o > r_s² / (2 d_o) = {r_min:.3} m; robots will likely collide with this one (radius {}); use avoidance.law = \"sliding\"",
                    o.radius
                ));
            }
        }
    }
    if c.talk_every >= c.steps.max(1) {
        w.push(format!(
            "sim.comm_period: robots first talk at t = {} s, not before the run ends at {} s: no consensus forms",
            c.talk_every as f64 * c.dt,
            c.duration
        ));
    }
    if let Some((i, j)) = shared_slot(&c.offsets) {
        w.push(format!(
            "formation: robots {} and {} have the same slot ({}, {}); they will be driven onto each other",
            i + 1,
            j + 1,
            c.offsets[i].x,
            c.offsets[i].y
        ));
    }
    if c.initial.len() > graph_max {
        w.push(format!(
            "initial: whether the communication graph at t = 0 is connected is not checked above {graph_max} robots ({} here, to keep `check` quick); summary.json reports it after a run (graph.connected_throughout, graph.first_disconnected_at)",
            c.initial.len()
        ));
        return w;
    }
    let pts: Vec<DVec2> = c.initial.iter().map(|q| DVec2::new(q.x, q.y)).collect();
    let comps = components_of(&pts, c.robots.comm_range);
    if comps > 1 {
        w.push(format!(
            "initial: the communication graph at t = 0 has {comps} components (comm_range {} m); consensus is not guaranteed",
            c.robots.comm_range
        ));
    }
    w
}

/// The first two robots (by index) given the same slot C_i, if any: O(n log n).
fn shared_slot(offsets: &[DVec2]) -> Option<(usize, usize)> {
    let mut order: Vec<usize> = (0..offsets.len()).collect();
    let key = |i: usize| (offsets[i].x.to_bits(), offsets[i].y.to_bits());
    order.sort_unstable_by_key(|&i| (key(i), i));
    order
        .windows(2)
        .filter(|w| key(w[0]) == key(w[1]))
        .map(|w| (w[0], w[1]))
        .min()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn scattered() -> Scenario {
        let text = "[formation]\nshape = \"line\"\ncount = 3\nspacing = 0.5\n\
                    [initial]\nmode = \"explicit\"\n\
                    poses = [[0.0, 0.0, 0.0, 1.0], [0.0, 10.0, 0.0, 1.0], [0.0, 20.0, 0.0, 1.0]]\n";
        super::super::from_toml_str(text, Path::new("scattered.toml")).unwrap()
    }

    #[test]
    fn a_disconnected_start_is_reported_up_to_the_size_and_skipped_above_it_saying_so() {
        let s = scattered();
        let within = warnings_up_to(&s, 3);
        assert!(
            within.iter().any(|w| w.contains("has 3 components")),
            "{within:?}"
        );
        let above = warnings_up_to(&s, 2);
        assert!(
            above
                .iter()
                .any(|w| w.contains("not checked above 2 robots (3 here")),
            "{above:?}"
        );
        assert!(
            !above.iter().any(|w| w.contains("components (")),
            "{above:?}"
        );
    }
}
