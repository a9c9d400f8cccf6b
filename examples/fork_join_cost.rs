//! What a parallel pass costs besides its work, on this machine: `cargo run --release
//! --example fork_join_cost -- [N] [THREADS]`. One pass is a rayon `par_chunks_mut`
//! over N doubles (default 10^4, in chunks of 1024 as the simulation's), on a pool of
//! THREADS threads (default 2). It is timed three ways: entered from outside the pool
//! each time (what a simulation step did before its steps ran inside the pool), entered
//! from a worker (all passes inside one `install`, as `Sim::step`, `run_to` and
//! `run_to_end` now run them), and the same work on the calling thread alone. The
//! difference between the first two is the hand-over to the pool and the sleep until
//! it is done; `sim/mod.rs::Sim::on_worker` says why the steps run inside.

#![allow(
    clippy::print_stdout,
    clippy::unwrap_used,
    reason = "a measuring tool: prints its numbers and stops on a broken set-up"
)]

use std::time::Instant;

use rayon::prelude::*;

/// The work of one chunk.
fn work(c: &mut [f64]) {
    for x in c.iter_mut() {
        *x = *x * 1.000_000_1 + 1e-9;
    }
}

/// One parallel pass over `v`.
fn pass(v: &mut [f64]) {
    v.par_chunks_mut(1024).for_each(work);
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let arg = |i: usize, d: usize| args.get(i).and_then(|a| a.parse().ok()).unwrap_or(d);
    let (n, threads) = (arg(0, 10_000), arg(1, 2).max(1));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let mut v = vec![1.0f64; n];
    let reps = 20_000;
    let micros = |t: Instant| t.elapsed().as_secs_f64() / reps as f64 * 1e6;
    for round in 1..=5 {
        let t = Instant::now();
        for _ in 0..reps {
            pool.install(|| pass(&mut v));
        }
        let outside = micros(t);
        let t = Instant::now();
        pool.install(|| {
            for _ in 0..reps {
                pass(&mut v);
            }
        });
        let inside = micros(t);
        let t = Instant::now();
        for _ in 0..reps {
            v.chunks_mut(1024).for_each(work);
        }
        let alone = micros(t);
        println!(
            "round {round}: n={n} threads={threads}: a pass entered from outside the pool \
             {outside:.2} µs, from a worker {inside:.2} µs, the work on one thread \
             {alone:.2} µs"
        );
    }
    // Keep the work observable.
    println!("(checksum {})", v.iter().sum::<f64>());
}
