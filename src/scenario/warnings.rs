//! The non-fatal findings of `check` on a valid scenario.

use super::Scenario;
use crate::sim::graph::components_of;
use crate::sim::AvoidLaw;
use glam::DVec2;

/// Non-fatal findings of `check`: each a sentence naming the key.
pub fn warnings(s: &Scenario) -> Vec<String> {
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
