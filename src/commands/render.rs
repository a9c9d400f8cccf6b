//! `render`: run the scenario once and draw every frame off-screen into a PNG sequence
//! and/or a video (plus summary.json, telemetry.csv and, on request, the plots), with
//! GPU work, readback and encoding overlapped.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

use super::plot::plots_dir;
use super::{check_memory, check_telemetry_volume, out_dir, write_summary, TelemetryArgs};
use crate::environment::Environment;
use crate::error::{Error, Result};
use crate::output::dir::OWNED;
use crate::output::plots::{self, Series};
use crate::output::png_seq::PngSequence;
use crate::output::telemetry::Telemetry;
use crate::output::video::{GifOpts, Video, VideoKind};
use crate::output::{OutputDir, Owned};
use crate::paint::{FramePainter, FrameRange, FrameSelection, FrameSink, PaintSpec};
use crate::render::readback::RowPadding;
use crate::render::style::Style;
use crate::render::{FramePixels, Renderer};
use crate::scenario::{self, Override, Scenario};
use crate::sim::Summary;
use crate::stream::{FrameStream, Observer};

/// What `render` was asked to do: the scenario and the command line's overrides.
#[derive(Debug, Clone, clap::Args)]
pub struct RenderRequest {
    /// The scenario file (TOML).
    pub scenario: PathBuf,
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
    pub frames: Option<FrameSelection>,
    /// Also encode a video while rendering: FILE.mp4 (H.264 through ffmpeg) or
    /// FILE.gif (native).
    #[arg(long, value_name = "FILE")]
    pub video: Option<PathBuf>,
    /// Skip the PNG sequence (with --video or --plots).
    #[arg(long)]
    pub no_frames: bool,
    /// GIF: keep every Nth frame [default: fps / 10, so about 10 GIF frames per second].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    pub gif_stride: Option<u32>,
    /// GIF: scale factor for the frame size, in (0, 1].
    #[arg(long, value_name = "F", default_value_t = 0.5, value_parser = gif_scale)]
    pub gif_scale: f64,
    /// Also write the paper's figures to DIR/plots/ (as the `plot` command does).
    #[arg(long)]
    pub plots: bool,
    /// Telemetry format and sampling (`--telemetry-format`, `--telemetry-every`).
    #[command(flatten)]
    pub telemetry: TelemetryArgs,
    /// Overwrite an existing, non-empty output directory.
    #[arg(long)]
    pub force: bool,
    /// Draw this scenario beside the first, in one frame with one clock (repeat for up
    /// to four panels): each panel is rendered as `render` alone would draw it, under a
    /// label with its scenario and formation method [output: output/A+B].
    #[arg(long, value_name = "SCENARIO")]
    pub beside: Vec<PathBuf>,
}

/// The camera a `--camera` flag may choose.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum CameraArg {
    /// Track the centroid at a fixed scale.
    Follow,
    /// Frame the whole run, still.
    Fit,
}

/// `--gif-scale`: a number in (0, 1].
fn gif_scale(s: &str) -> std::result::Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(f) if f > 0.0 && f <= 1.0 => Ok(f),
        _ => Err("must be a number in (0, 1]".into()),
    }
}

impl RenderRequest {
    /// The scenario key edits the flags make (checked with the file's own rules).
    fn overrides(&self) -> Vec<Override> {
        let mut o = Vec::new();
        if let Some(w) = self.width {
            o.push(Override::set("render.width", w, "--width"));
        }
        if let Some(h) = self.height {
            o.push(Override::set("render.height", h, "--height"));
        }
        if let Some(fps) = self.fps {
            o.push(Override::set("render.fps", fps, "--fps"));
        }
        if let Some(c) = self.camera {
            let name = match c {
                CameraArg::Follow => "follow",
                CameraArg::Fit => "fit",
            };
            o.push(Override::set("render.camera", name, "--camera"));
            // A fixed camera's view does not apply to the camera that replaces it.
            o.push(Override::remove("render.view", "--camera"));
        }
        o.extend(self.telemetry.edits());
        o
    }
}

/// The GIF options the flags ask for.
fn gif_opts(req: &RenderRequest, fps: f64) -> GifOpts {
    GifOpts {
        stride: req
            .gif_stride
            .map_or_else(|| (fps / 10.0).round().max(1.0) as usize, |n| n as usize),
        scale: req.gif_scale,
    }
}

/// A progress bar over the frames drawn, on a terminal only.
struct Progress(Option<indicatif::ProgressBar>);

impl Progress {
    fn new(total: usize) -> Progress {
        if !std::io::stderr().is_terminal() {
            return Progress(None);
        }
        let b = indicatif::ProgressBar::new(total as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} frames ({per_sec}, eta {eta})",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        Progress(Some(b))
    }
    fn finish(&self) {
        if let Some(b) = &self.0 {
            b.finish_and_clear();
        }
    }
}

impl FrameSink for Progress {
    fn accept(&mut self, _frame: &FramePixels) -> Result<()> {
        if let Some(b) = &self.0 {
            b.inc(1);
        }
        Ok(())
    }
}

/// What an interrupted render kept, and how to go on.
fn interrupted(
    signal: i32,
    frames: Option<&std::path::Path>,
    range: FrameRange,
    written: usize,
) -> Error {
    let kept = match frames {
        Some(dir) if written > 0 => {
            let next = range.start + written;
            format!(
                "kept frames {}..{next} (complete) in {}, no video, telemetry or summary; \
                 run again with --force to start over, or render the rest with --frames {next}.. --out ANOTHER_DIR",
                range.start,
                dir.display()
            )
        }
        _ => "no frames were complete; nothing kept. Run again with --force".into(),
    };
    Error::Interrupted { signal, kept }
}

/// A render request, checked: everything decided, nothing written yet.
struct Job {
    req: RenderRequest,
    scn: Scenario,
    range: FrameRange,
    gif: GifOpts,
    env: Environment,
    dir: OutputDir,
    plots_dir: Option<OutputDir>,
    /// False with --no-frames and no video: the run feeds only the plots, no GPU.
    draw: bool,
    /// PNG writer threads.
    threads: usize,
}

/// Checks the request and the scenario. No side effect: bad input leaves nothing.
fn prepare(req: RenderRequest, env: &Environment) -> Result<Job> {
    let scn = scenario::load_with(&req.scenario, &req.overrides())?;
    check_memory(&scn)?;
    check_telemetry_volume(&scn)?;
    super::print_warnings(&req.scenario, &scn);
    let count = scn.schedule().len();
    let range = req.frames.unwrap_or_default().resolve(count)?;
    if let Some(v) = &req.video {
        VideoKind::of(v)?;
    }
    if req.no_frames && req.video.is_none() && !req.plots {
        return Err(Error::Usage(
            "--no-frames leaves nothing to render: add --video FILE.mp4|FILE.gif or --plots".into(),
        ));
    }
    let gif = gif_opts(&req, scn.render.fps);
    let dir = OutputDir::check(
        &out_dir(&scn, req.out.clone()),
        req.force,
        Owned::Names(&OWNED),
    )?;
    let plots_dir = match req.plots {
        true => Some(plots_dir(dir.path(), req.force)?),
        false => None,
    };
    let threads = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(2);
    Ok(Job {
        draw: !req.no_frames || req.video.is_some(),
        req,
        scn,
        range,
        gif,
        env: *env,
        dir,
        plots_dir,
        threads,
    })
}

/// Everything a render writes to, opened in the order that leaves a machine without a
/// GPU or ffmpeg untouched: those first, then the output directory.
struct Outputs {
    renderer: Option<Renderer>,
    video: Option<Video>,
    frames_dir: Option<PathBuf>,
    pngs: Option<PngSequence>,
    telemetry: Telemetry,
    series: Option<Series>,
    progress: Progress,
}

fn open(job: &mut Job) -> Result<Outputs> {
    let (w, h) = (job.scn.render.width, job.scn.render.height);
    let renderer = match job.draw {
        true => Some(Renderer::with_lanes(
            w,
            h,
            &Style::default(),
            job.env.lanes,
        )?),
        false => None,
    };
    let video = match &job.req.video {
        Some(v) => {
            if let Some(parent) = v.parent().filter(|p| !p.as_os_str().is_empty()) {
                std::fs::create_dir_all(parent)
                    .map_err(|e| Error::io(format!("cannot create '{}'", parent.display()), e))?;
            }
            Some(Video::start(
                v,
                (w, h),
                job.scn.render.fps,
                job.gif,
                job.env.encoder_timeout,
            )?)
        }
        None => None,
    };
    job.dir.create()?;
    if let Some(p) = &job.plots_dir {
        p.create()?;
    }
    let frames_dir = match job.req.no_frames {
        true => None,
        false => Some(job.dir.subdir("frames")?),
    };
    let stride = RowPadding::new(w, h).padded as usize;
    Ok(Outputs {
        renderer,
        video,
        pngs: frames_dir
            .as_ref()
            .map(|d| PngSequence::new(d, w, h, stride, job.threads)),
        frames_dir,
        telemetry: Telemetry::create(job.dir.path(), job.scn.telemetry)?,
        series: job.plots_dir.as_ref().map(|_| Series::new(&job.scn.sim)),
        progress: Progress::new(job.range.end - job.range.start),
    })
}

/// Runs the simulation once, every output observing it; returns the summary and the
/// frames drawn. Interrupted, it keeps the complete frames and says so.
fn stream(job: &Job, out: &mut Outputs) -> Result<(Summary, usize)> {
    let spec = match PaintSpec::for_scenario(&job.scn, job.range) {
        Ok(s) => s,
        // Interrupted in the `fit` camera's pre-pass: nothing drawn yet.
        Err(Error::Interrupted { signal, .. }) => {
            return Err(interrupted(signal, None, job.range, 0))
        }
        Err(e) => return Err(e),
    };
    let mut sinks: Vec<&mut dyn FrameSink> = Vec::new();
    if let Some(v) = out.video.as_mut() {
        sinks.push(v);
    }
    if let Some(p) = out.pngs.as_mut() {
        sinks.push(p);
    }
    sinks.push(&mut out.progress);
    let mut painter = out
        .renderer
        .as_mut()
        .map(|r| FramePainter::new(r, spec, sinks))
        .transpose()?;
    let mut observers: Vec<&mut dyn Observer> = vec![&mut out.telemetry];
    if let Some(p) = painter.as_mut() {
        observers.push(p);
    }
    if let Some(s) = out.series.as_mut() {
        observers.push(s);
    }
    let mut result = FrameStream::new(&job.scn.sim, job.scn.schedule()).run(&mut observers);
    drop(observers);
    // A signal that also reached a sink (say an encoder) shows as that sink's error:
    // the run was still interrupted, and says so.
    if let (Err(e), Err(Error::Interrupted { signal, kept })) = (&result, crate::interrupt::check())
    {
        if !matches!(e, Error::Interrupted { .. }) {
            result = Err(Error::Interrupted { signal, kept });
        }
    }
    match result {
        Ok(summary) => Ok((summary, painter.map_or(Ok(0), |p| p.finish())?)),
        Err(Error::Interrupted { signal, .. }) => {
            // Finish the frames in flight, keep every complete one; the video and the
            // telemetry are dropped with their temporary files.
            let _ = painter.map(|p| p.finish());
            out.progress.finish();
            let written = match out.pngs.take().map(PngSequence::finish) {
                None => 0,
                Some(Ok((n, _))) => n,
                // The frames on disk cannot be vouched for: say so, not "nothing kept".
                Some(Err(e)) => {
                    return Err(Error::Interrupted {
                        signal,
                        kept: format!(
                            "the PNG writers failed while stopping ({e}); the frames in {} may be incomplete. Run again with --force",
                            out.frames_dir.as_deref().map_or("the frames folder".into(), |d| d.display().to_string())
                        ),
                    })
                }
            };
            Err(interrupted(
                signal,
                out.frames_dir.as_deref(),
                job.range,
                written,
            ))
        }
        Err(e) => Err(e),
    }
}

/// Closes every output, writes the summary and the plots, and says what was written.
fn finish(job: Job, out: Outputs, summary: Summary, drawn: usize, start: Instant) -> Result<()> {
    let (written, bytes) = match out.pngs {
        Some(p) => p.finish()?,
        None => (0, 0),
    };
    let video = match out.video {
        Some(v) => {
            let n = v.frames_written;
            Some((v.finish()?, n))
        }
        None => None,
    };
    out.telemetry.finish()?;
    write_summary(&job.dir, &summary)?;
    out.progress.finish();
    let secs = start.elapsed().as_secs_f64();
    let (w, h) = (job.scn.render.width, job.scn.render.height);
    let adapter = out
        .renderer
        .as_ref()
        .map(|r| r.adapter_name())
        .unwrap_or_default();
    match &out.frames_dir {
        Some(fd) => eprintln!(
            "Wrote {written} frames ({w}x{h}) to {} in {secs:.1} s ({:.0} frames/s, {:.1} MiB, {adapter})",
            fd.display(),
            written as f64 / secs.max(1e-9),
            bytes as f64 / (1 << 20) as f64,
        ),
        None if job.draw => {
            eprintln!("Rendered {drawn} frames ({w}x{h}) in {secs:.1} s ({adapter})")
        }
        None => {}
    }
    if let Some((p, n)) = video {
        let size = std::fs::metadata(&p).map(|m| m.len()).unwrap_or(0);
        eprintln!(
            "Wrote {} ({n} frames, {:.1} MiB)",
            p.display(),
            size as f64 / (1 << 20) as f64
        );
    }
    if let (Some(pd), Some(s)) = (job.plots_dir, out.series) {
        let (pw, ph) = plots::DEFAULT_SIZE;
        let files = plots::write_all(&job.scn.sim, &s, pd.path(), pw, ph)?;
        eprintln!("Wrote {} plots to {}", files.len(), pd.path().display());
    }
    Ok(())
}

/// `render` of one scenario (`--beside` is `beside::run`'s).
pub(super) fn run(req: RenderRequest, env: &Environment) -> Result<()> {
    let mut job = prepare(req, env)?;
    let mut out = open(&mut job)?;
    let start = Instant::now();
    let (summary, drawn) = stream(&job, &mut out)?;
    finish(job, out, summary, drawn, start)
}
