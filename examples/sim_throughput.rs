//! Simulation throughput: `cargo run --release --example sim_throughput -- N STEPS
//! [OBSTACLES] [THREADS] [BODIES] [TALK_EVERY] [REFERENCE]` builds an N-robot grid
//! formation scattered at the density of the numpy baseline (scripts/formation_numpy.py:
//! side = 1.2·√N), optionally with OBSTACLES random discs, runs STEPS steps and prints
//! robot-steps per second. Point robots (`[physics]` pass), as the baseline is, unless
//! BODIES is 1 (slide). Robots talk every TALK_EVERY steps (default 10, as the
//! baseline); a TALK_EVERY of STEPS or more leaves only the law and the move (the
//! floor of a step). REFERENCE 1 decides and moves every robot one by one
//! (`Sim::set_reference_step`) instead of the branch-free passes.

#![allow(
    clippy::print_stdout,
    clippy::print_stderr,
    clippy::unwrap_used,
    reason = "a measuring tool: prints its numbers and stops on a broken set-up"
)]

use std::time::Instant;

use formation_sim::scenario;
use formation_sim::sim::Sim;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let arg = |i: usize, d: usize| args.get(i).and_then(|a| a.parse().ok()).unwrap_or(d);
    let (n, steps, obstacles, threads) = (arg(0, 10_000), arg(1, 100), arg(2, 0), arg(3, 0));
    let physics = if arg(4, 0) == 1 { "slide" } else { "pass" };
    let (talk_every, reference) = (arg(5, 10).max(1), arg(6, 0) == 1);
    let side = (n as f64).sqrt() * 1.2;
    let mut toml = format!(
        "name = \"throughput\"\n[sim]\nduration = {}\ndt = 0.01\ncomm_period = {}\n[formation]\nshape = \"grid\"\ncount = {n}\nspacing = 1.0\n\
         [initial]\nregion = [[0.0, 0.0], [{side}, {side}]]\nrequire_connected = false\n\
         [physics]\nobstacles = \"{physics}\"\nrobots = \"{physics}\"\n",
        steps as f64 * 0.01,
        talk_every as f64 * 0.01
    );
    // Obstacles on a regular lattice (cell centres) over the right half of the region
    // and beyond, radius 0.5, 1 or 1.5 m in turn.
    let k = (obstacles as f64).sqrt().ceil() as usize;
    for o in 0..obstacles {
        let (gx, gy) = ((o % k) as f64 + 0.5, (o / k) as f64 + 0.5);
        let r = 0.5 + (o % 3) as f64 * 0.5;
        toml.push_str(&format!(
            "[[obstacles]]\ncenter = [{}, {}]\nradius = {r}\n",
            side * gx / k as f64 + side * 0.5,
            side * gy / k as f64
        ));
    }
    let t0 = Instant::now();
    let scn = match scenario::from_toml_str(&toml, std::path::Path::new("throughput.toml")) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    let mut sim = if threads > 0 {
        Sim::with_threads(&scn.sim, threads)
    } else {
        Sim::new(&scn.sim)
    };
    sim.set_reference_step(reference);
    let setup = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    sim.run_to_end();
    let el = t1.elapsed().as_secs_f64();
    println!(
        "rust n={n} steps={steps} obstacles={obstacles} talk_every={talk_every}{} threads={} {el:.3} s  {:.2} M robot-steps/s  (setup {setup:.2} s, digest {:016x})",
        if reference { " reference" } else { "" },
        if threads > 0 { threads } else { rayon::current_num_threads() },
        n as f64 * steps as f64 / el / 1e6,
        sim.digest()
    );
}
