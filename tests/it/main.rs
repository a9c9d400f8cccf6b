//! The one integration-test binary (so wgpu links once). Index:
//!
//! - `claims`      the paper's claims (review eq. 5, Table 5) over many seeds
//! - `contact`     bodies: no penetration or overlap (proptest), crashes stay put, threads, point-robot digests
//! - `methods`     leader–follower and displacement build the delta; message loss and failures
//! - `obstacles`   avoidance: clearance, AVOID episodes, re-forming; the angle law's limits
//! - `shapes`      polygons and walls: clearance both ways, re-forming, the U trap reported, no contact in the demo, plots
//! - `validation`  bad scenarios: each message names its key; exit code 2; nothing written
//! - `determinism` bit-identical reruns and the committed per-scenario digests
//! - `fuzz`        500 mutated scenarios: no panic, exit 0/1/2, exit 2 writes nothing
//! - `cli`         the `simulate`/`check` contracts: files, fields, header, --force
//! - `golden`      reference frames, the tolerance and the four mutations it must catch
//! - `video`       MP4 (ffprobe), GIF frame count, the plots and their colours
//! - `scale`       swarms: 1, 2 and 4 threads bit-identical
//! - `reliability` issue 11: hostile input, interrupts, non-finite state
//! - `render`      pixels where telemetry says, layers, arrows; the `render` command end to end
//! - `shaders`     the WGSL shaders validate with naga, no adapter needed
//! - `summary`     the summary's performance measures on runs with a known answer
//! - `sweep`       sweeps: digests = simulate, shards + merge = whole, resume, bad files, Slurm scripts

#![allow(
    clippy::unwrap_used,
    clippy::print_stderr,
    reason = "test helpers panic with the failure; skips and measured margins are printed for the reader"
)]

mod claims;
mod cli;
mod common;
mod contact;
mod determinism;
mod fuzz;
mod golden;
mod methods;
mod obstacles;
mod reliability;
mod render;
mod scale;
mod shaders;
mod shapes;
mod summary;
mod sweep;
mod validation;
mod video;
