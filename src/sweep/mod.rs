//! Sweeps: Monte Carlo over random starts and parameter grids, sharded over machines.
//!
//! A sweep file (`spec.rs`) names a base scenario, a `[grid]` of scenario keys and
//! values, `replicates` random starts per grid point and a master seed. Each run
//! (grid point, replicate) gets a seed and a shard from stable hashes (`key.rs`), runs
//! in-process with no telemetry (`run.rs`, `exec.rs`), and becomes one [`row::Row`]
//! of the runs table. The output folder holds `manifest.json` (`manifest.rs`) and the
//! rows as a journal, `runs.csv` (`journal.rs`), that `--resume` continues and `merge`
//! unites; the finishing pass (`finish.rs`) sorts it and writes `runs.parquet`
//! (`parquet.rs`) and the statistics (`stats.rs`).
//! docs/sweeps.md is the user's guide; docs/cluster.md shows Slurm and GNU parallel.

pub mod exec;
pub mod finish;
pub mod grid;
pub mod journal;
pub mod key;
pub mod manifest;
pub mod parquet;
pub mod row;
pub mod run;
pub mod spec;
pub mod stats;

pub use grid::{GridKey, RunGrid};
pub use key::Shard;
pub use spec::{load, Criteria, Point, Sweep};
