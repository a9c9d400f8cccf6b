//! The command line (clap derive; the doc comments are the help text). The clap types
//! live here only: [`Command::into_request`] turns them into the request structs that
//! `commands` consumes.

use std::path::PathBuf;

use clap::{Parser, Subcommand};

use crate::commands::{
    CheckRequest, CompareRequest, MergeRequest, PlotRequest, RenderRequest, Request,
    SimulateRequest, SweepRequest,
};
use crate::render::settings::Camera;

/// Headless, deterministic simulator of multi-robot formation building with obstacle
/// avoidance (Savkin et al.). Exit codes: 0 success, 2 bad input, 1 runtime failure.
#[derive(Debug, Parser)]
#[command(name = "formation-sim", version, about)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a scenario and render every frame off-screen to frames/frame_NNNNNN.png, plus
    /// summary.json and telemetry.csv. Works on any wgpu adapter, a CPU one included.
    Render {
        /// The scenario file (TOML).
        scenario: PathBuf,
        #[command(flatten)]
        args: RenderArgs,
    },
    /// Run a scenario and write summary.json and telemetry.csv (no GPU needed).
    Simulate {
        /// The scenario file (TOML).
        scenario: PathBuf,
        /// Output directory [default: output/<scenario name>].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Telemetry rows every Nth frame (0: header only, for big swarms) [default: 1;
        /// a run whose telemetry would exceed 1 GiB needs it given explicitly].
        #[arg(long, value_name = "N")]
        telemetry_every: Option<usize>,
        /// Telemetry file format: csv (telemetry.csv) or parquet (telemetry.parquet:
        /// typed columns, zstd) [default: telemetry.format, csv].
        #[arg(long, value_enum, value_name = "FORMAT")]
        telemetry_format: Option<TelemetryFormatArg>,
        /// Overwrite an existing, non-empty output directory.
        #[arg(long)]
        force: bool,
    },
    /// Compare two PNG frames as the golden-image test does: prints the number of
    /// differing pixels and the largest channel difference. Exit 0 within tolerance,
    /// 1 when not, 2 for unreadable input.
    Compare {
        /// The expected (reference) image.
        expected: PathBuf,
        /// The actual image.
        actual: PathBuf,
        /// Write a diff image here: differences in red over a faded expected frame.
        #[arg(long)]
        diff: Option<PathBuf>,
        /// A pixel differs when a channel differs by more than this (0–255).
        #[arg(long, default_value_t = crate::compare::Tolerance::default().threshold)]
        threshold: u8,
        /// Most differing pixels still within tolerance.
        #[arg(long, default_value_t = crate::compare::Tolerance::default().max_pixels)]
        max_pixels: usize,
    },
    /// Plot the paper's figures for a scenario into DIR/plots/: headings θ_i(t),
    /// consensus variables against k, x_i − x_j and y_i − y_j against their targets,
    /// formation error and clearance against t, trajectories. No GPU needed.
    Plot {
        /// The scenario file (TOML).
        scenario: PathBuf,
        /// Output directory [default: output/<scenario name>]; plots go to DIR/plots/.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Plot width in pixels.
        #[arg(long, default_value_t = crate::output::plots::DEFAULT_SIZE.0)]
        width: u32,
        /// Plot height in pixels.
        #[arg(long, default_value_t = crate::output::plots::DEFAULT_SIZE.1)]
        height: u32,
        /// Replace existing plots in DIR/plots/.
        #[arg(long)]
        force: bool,
    },
    /// Run a sweep: every grid point × replicate of a sweep file, in parallel, into
    /// DIR: runs.csv and runs.parquet (one row per run), stats.json and stats.md (per
    /// grid point: converged fraction with a 95 % Wilson interval, converged_at and
    /// clearance quantiles, failures) and manifest.json. No GPU needed.
    Sweep {
        /// The sweep file (TOML): base, replicates, master_seed, [grid], [criteria].
        sweep: PathBuf,
        /// Output directory [default: output/<sweep name>, or
        /// output/<sweep name>-shard-K-of-N with --shard].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Run only shard K of N (1-based) by run-key hash: for a Slurm job array,
        /// --shard $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT; then `merge`.
        #[arg(long, value_name = "K/N")]
        shard: Option<String>,
        /// Runs simulated at once [default: the number of CPUs].
        #[arg(long, value_name = "J")]
        jobs: Option<usize>,
        /// Continue the sweep in DIR: skip the runs it already holds.
        #[arg(long)]
        resume: bool,
        /// Remove an earlier sweep's files in DIR and start over.
        #[arg(long, conflicts_with = "resume")]
        force: bool,
        /// Print the scenario of one run (POINT:REPLICATE, as stats.md names failures)
        /// to stdout, to simulate or render it, and run nothing.
        #[arg(long, value_name = "POINT:REPLICATE")]
        print_scenario: Option<String>,
    },
    /// Merge the folders of a sharded sweep into one: refuses folders of different
    /// sweeps or versions; writes the same files as an unsharded sweep and exits 1,
    /// naming them, when runs are missing or duplicated.
    Merge {
        /// The shard folders.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// The merged folder.
        #[arg(long)]
        out: PathBuf,
        /// Overwrite an existing, non-empty output directory.
        #[arg(long)]
        force: bool,
    },
    /// Validate scenarios and print warnings; writes nothing.
    Check {
        /// One or more scenario files.
        #[arg(required = true)]
        scenarios: Vec<PathBuf>,
    },
}

/// The format a `--telemetry-format` flag may choose.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum TelemetryFormatArg {
    /// telemetry.csv
    Csv,
    /// telemetry.parquet (typed columns, zstd)
    Parquet,
}

impl From<TelemetryFormatArg> for crate::output::telemetry::TelemetryFormat {
    fn from(a: TelemetryFormatArg) -> Self {
        match a {
            TelemetryFormatArg::Csv => Self::Csv,
            TelemetryFormatArg::Parquet => Self::Parquet,
        }
    }
}

/// The camera a `--camera` flag may choose.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum CameraArg {
    /// Track the centroid at a fixed scale.
    Follow,
    /// Frame the whole run, still.
    Fit,
}

/// Command-line overrides of `[render]` and what to write (the `render` flags).
#[derive(Debug, Clone, clap::Args)]
pub struct RenderArgs {
    /// Output directory [default: output/<scenario name>].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Frame width in pixels [default: render.width, 1280].
    #[arg(long)]
    pub width: Option<u32>,
    /// Frame height in pixels [default: render.height, 720].
    #[arg(long)]
    pub height: Option<u32>,
    /// Camera: follow (centroid, fixed scale) or fit (the whole run, still)
    /// [default: render.camera].
    #[arg(long, value_enum)]
    pub camera: Option<CameraArg>,
    /// Frames per second of simulated time [default: render.fps, 30].
    #[arg(long)]
    pub fps: Option<f64>,
    /// Only these frames: A..B (B excluded), A..=B, A.. or ..B. Trails still
    /// cover the frames before A.
    #[arg(long)]
    pub frames: Option<String>,
    /// Also encode a video while rendering: FILE.mp4 (H.264 through ffmpeg) or
    /// FILE.gif (native).
    #[arg(long, value_name = "FILE")]
    pub video: Option<PathBuf>,
    /// Skip the PNG sequence (with --video or --plots).
    #[arg(long)]
    pub no_frames: bool,
    /// GIF: keep every Nth frame [default: fps / 10, so about 10 GIF frames per second].
    #[arg(long, value_name = "N")]
    pub gif_stride: Option<usize>,
    /// GIF: scale factor for the frame size, in (0, 1].
    #[arg(long, value_name = "F", default_value_t = 0.5)]
    pub gif_scale: f64,
    /// Also write the paper's figures to DIR/plots/ (as the `plot` command does).
    #[arg(long)]
    pub plots: bool,
    /// Telemetry rows every Nth frame (0: header only, for big swarms) [default: 1; a
    /// run whose telemetry would exceed 1 GiB needs it given explicitly].
    #[arg(long, value_name = "N")]
    pub telemetry_every: Option<usize>,
    /// Telemetry file format: csv or parquet [default: telemetry.format, csv].
    #[arg(long, value_enum, value_name = "FORMAT")]
    pub telemetry_format: Option<TelemetryFormatArg>,
    /// Overwrite an existing, non-empty output directory.
    #[arg(long)]
    pub force: bool,
}

impl Command {
    /// The request this command line makes. `lanes` is the `FORMATION_SIM_LANES`
    /// override of the renderer's device count, as the environment gave it.
    pub fn into_request(self, lanes: Option<String>) -> Request {
        match self {
            Command::Render { scenario, args } => Request::Render(RenderRequest {
                scenario,
                out: args.out,
                width: args.width,
                height: args.height,
                camera: args.camera.map(|c| match c {
                    CameraArg::Follow => Camera::Follow,
                    CameraArg::Fit => Camera::Fit,
                }),
                fps: args.fps,
                frames: args.frames,
                video: args.video,
                no_frames: args.no_frames,
                gif_stride: args.gif_stride,
                gif_scale: args.gif_scale,
                plots: args.plots,
                telemetry_every: args.telemetry_every,
                telemetry_format: args.telemetry_format.map(Into::into),
                force: args.force,
                lanes,
            }),
            Command::Simulate {
                scenario,
                out,
                telemetry_every,
                telemetry_format,
                force,
            } => Request::Simulate(SimulateRequest {
                scenario,
                out,
                telemetry_every,
                telemetry_format: telemetry_format.map(Into::into),
                force,
            }),
            Command::Compare {
                expected,
                actual,
                diff,
                threshold,
                max_pixels,
            } => Request::Compare(CompareRequest {
                expected,
                actual,
                diff,
                threshold,
                max_pixels,
            }),
            Command::Plot {
                scenario,
                out,
                width,
                height,
                force,
            } => Request::Plot(PlotRequest {
                scenario,
                out,
                width,
                height,
                force,
            }),
            Command::Check { scenarios } => Request::Check(CheckRequest { scenarios }),
            Command::Sweep {
                sweep,
                out,
                shard,
                jobs,
                resume,
                force,
                print_scenario,
            } => Request::Sweep(SweepRequest {
                sweep,
                out,
                shard,
                jobs,
                resume,
                force,
                print_scenario,
            }),
            Command::Merge { dirs, out, force } => {
                Request::Merge(MergeRequest { dirs, out, force })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_command_line_definition_is_consistent() {
        use clap::CommandFactory;
        Cli::command().debug_assert();
    }
}
