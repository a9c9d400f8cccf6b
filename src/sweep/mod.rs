//! Sweeps: Monte Carlo over random starts and parameter grids, sharded over machines.
//!
//! A sweep file (`spec.rs`) names a base scenario, a `[grid]` of scenario keys and
//! values, `replicates` random starts per grid point and a master seed. Each run
//! (grid point, replicate) gets a seed and a shard from stable hashes (`key.rs`), runs
//! in-process with no telemetry (`run.rs`, `exec.rs`), and becomes one row of the runs
//! table (`table.rs`); the output folder (`out.rs`) keeps the rows as a journal that
//! `--resume` continues and `merge` unites, and writes the statistics (`stats.rs`).
//! docs/sweeps.md is the user's guide; docs/cluster.md shows Slurm and GNU parallel.

pub mod exec;
pub mod grid;
pub mod key;
pub mod out;
pub mod run;
pub mod spec;
pub mod stats;
pub mod table;

pub use grid::{GridKey, RunGrid};
pub use key::Shard;
pub use spec::{load, Criteria, Point, Sweep};
