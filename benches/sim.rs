//! `cargo bench --bench sim`: simulation throughput (robot-steps per second, reported by
//! criterion as elements/s) for n = 5 … 10^6 robots, formation only and with 100
//! obstacles, at the density of the numpy baseline (side = 1.2·√n).

#![allow(
    missing_docs,
    reason = "criterion_group! generates `pub fn benches`; a macro call takes no doc comment"
)]

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use formation_sim::scenario;
use formation_sim::sim::Sim;

/// A scattered grid formation of `n` robots among `obstacles` discs, with the contact
/// model `physics` (`pass`: point robots, as the numpy baseline; `slide`: bodies).
fn scenario(n: usize, obstacles: usize, physics: &str) -> scenario::Scenario {
    let side = (n as f64).sqrt() * 1.2;
    let mut toml = format!(
        "[sim]\nduration = 100000.0\n[formation]\nshape = \"grid\"\ncount = {n}\nspacing = 1.0\n\
         [initial]\nregion = [[0.0, 0.0], [{side}, {side}]]\nrequire_connected = false\n\
         [physics]\nobstacles = \"{physics}\"\nrobots = \"{physics}\"\n"
    );
    let k = (obstacles as f64).sqrt().ceil() as usize;
    for o in 0..obstacles {
        let (gx, gy) = ((o % k) as f64 + 0.5, (o / k) as f64 + 0.5);
        toml.push_str(&format!(
            "[[obstacles]]\ncenter = [{}, {}]\nradius = {}\n",
            side * gx / k as f64 + side * 0.5,
            side * gy / k as f64,
            0.5 + (o % 3) as f64 * 0.5
        ));
    }
    scenario::from_toml_str(&toml, std::path::Path::new("bench.toml"))
        .expect("valid bench scenario")
}

fn bench(c: &mut Criterion) {
    for (obstacles, physics) in [(0usize, "pass"), (100, "pass"), (0, "slide")] {
        let mut g = c.benchmark_group(match (obstacles, physics) {
            (0, "pass") => "sim_formation",
            (0, _) => "sim_formation_bodies",
            _ => "sim_100_obstacles",
        });
        g.sample_size(10);
        // Five robots cannot share their 2.7 m square with 100 obstacles.
        let sizes: &[usize] = if obstacles == 0 {
            &[5, 1_000, 10_000, 100_000, 1_000_000]
        } else {
            &[1_000, 10_000, 100_000, 1_000_000]
        };
        for &n in sizes {
            // Ten steps per iteration: one talk (neighbour search + consensus) each.
            let steps = 10u64;
            g.throughput(Throughput::Elements(n as u64 * steps));
            let scn = scenario(n, obstacles, physics);
            let mut sim = Sim::new(&scn.sim);
            g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
                b.iter(|| {
                    if sim.steps() - sim.step_index() < steps {
                        // Rare (10^7 steps): start over so every iteration steps.
                        sim = Sim::new(&scn.sim);
                    }
                    for _ in 0..steps {
                        sim.step();
                    }
                })
            });
        }
        g.finish();
    }
    // The step as it is (branch-free passes over chunks of robots in FORM away from
    // obstacles) next to the robot-by-robot step it replaced (`Sim::set_reference_step`:
    // the same bits), point robots without obstacles.
    let mut g = c.benchmark_group("sim_step");
    g.sample_size(10);
    for &n in &[1_000usize, 10_000, 100_000] {
        let steps = 10u64;
        g.throughput(Throughput::Elements(n as u64 * steps));
        let scn = scenario(n, 0, "pass");
        for (name, reference) in [("branch_free", false), ("robot_by_robot", true)] {
            let mut sim = Sim::new(&scn.sim);
            sim.set_reference_step(reference);
            g.bench_with_input(BenchmarkId::new(name, n), &n, |b, _| {
                b.iter(|| {
                    if sim.steps() - sim.step_index() < steps {
                        sim = Sim::new(&scn.sim);
                        sim.set_reference_step(reference);
                    }
                    for _ in 0..steps {
                        sim.step();
                    }
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
