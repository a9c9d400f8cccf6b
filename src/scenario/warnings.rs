//! The non-fatal findings of `check` on a valid scenario.

use super::Scenario;
use crate::geometry::V2;
use crate::sim::graph::components_of;
use crate::sim::AvoidLaw;

/// Non-fatal findings of `check`: each a sentence naming the key.
pub fn warnings(s: &Scenario) -> Vec<String> {
    let mut w = Vec::new();
    let c = &s.sim;
    if c.avoidance.law == AvoidLaw::Angle {
        let r_min = c.sensor.range * c.sensor.range / (2.0 * c.avoidance.standoff);
        for (k, o) in c.obstacles.iter().enumerate() {
            if o.radius <= r_min {
                w.push(format!(
                    "obstacles[{k}].radius: the angle law holds its clearance only on discs with r_o > r_s² / (2 d_o) = {r_min:.3} m; robots will likely collide with this one (radius {}); use avoidance.law = \"sliding\"",
                    o.radius
                ));
            }
        }
    }
    let pts: Vec<V2> = c.initial.iter().map(|q| V2::new(q.x, q.y)).collect();
    let comps = components_of(&pts, c.robots.comm_range);
    if comps > 1 {
        w.push(format!(
            "initial: the communication graph at t = 0 has {comps} components (comm_range {} m); consensus is not guaranteed",
            c.robots.comm_range
        ));
    }
    w
}
