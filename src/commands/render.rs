//! `render`: run the scenario once and draw every frame off-screen into a PNG sequence
//! and/or a video (plus summary.json, telemetry.csv and, on request, the plots), with
//! GPU work, readback and encoding overlapped.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

use super::plot::PlotsDir;
use super::{check_memory, check_telemetry_volume, out_dir, write_summary};
use crate::error::{Error, Result};
use crate::output::plots::{self, Series};
use crate::output::png_seq::PngSequence;
use crate::output::telemetry::{Telemetry, TelemetrySettings};
use crate::output::video::{GifOpts, Video, VideoKind};
use crate::output::OutputDir;
use crate::pipeline::{FramePainter, FrameRange, FrameSink, PaintSpec};
use crate::render::readback::RowPadding;
use crate::render::settings::{frame_too_big, Camera, MAX_FRAME_BYTES};
use crate::render::style::Style;
use crate::render::{FramePixels, Lanes, Renderer};
use crate::scenario::{self, Scenario};
use crate::sim::Summary;
use crate::stream::{FrameStream, Observer};

/// What `render` was asked to do: the scenario and the command line's overrides.
#[derive(Debug, Clone)]
pub struct RenderRequest {
    pub scenario: PathBuf,
    pub out: Option<PathBuf>,
    pub width: Option<u32>,
    pub height: Option<u32>,
    pub camera: Option<Camera>,
    pub fps: Option<f64>,
    /// `A..B`, `A..=B`, `A..`, `..B` or `A` (see [`parse_frames`]).
    pub frames: Option<String>,
    pub video: Option<PathBuf>,
    pub no_frames: bool,
    pub gif_stride: Option<usize>,
    pub gif_scale: f64,
    pub plots: bool,
    /// `--telemetry-every`, if given.
    pub telemetry_every: Option<usize>,
    /// `--telemetry-format`, if given.
    pub telemetry_format: Option<crate::output::telemetry::TelemetryFormat>,
    pub force: bool,
    /// `FORMATION_SIM_LANES` as the environment gave it: "1" or "2" devices.
    pub lanes: Option<String>,
}

/// Parses `A..B` (B excluded), `A..=B`, `A..`, `..B` or a single `A`.
pub fn parse_frames(s: &str, count: usize) -> Result<FrameRange> {
    let bad = |why: &str| {
        Error::Usage(format!(
            "--frames {s:?}: {why}; use A..B (B excluded), A..=B, A.. or ..B with frames 0..{count}"
        ))
    };
    let num = |t: &str| -> Result<Option<usize>> {
        if t.is_empty() {
            Ok(None)
        } else {
            t.trim()
                .parse::<usize>()
                .map(Some)
                .map_err(|_| bad("not a frame number"))
        }
    };
    let (start, end) = if let Some((a, b)) = s.split_once("..=") {
        let b = num(b)?.ok_or_else(|| bad("..= needs an end"))?;
        (num(a)?.unwrap_or(0), b.saturating_add(1))
    } else if let Some((a, b)) = s.split_once("..") {
        (num(a)?.unwrap_or(0), num(b)?.unwrap_or(count))
    } else {
        let a = num(s)?.ok_or_else(|| bad("empty"))?;
        (a, a.saturating_add(1))
    };
    if start >= end {
        return Err(bad("the range is empty"));
    }
    if end > count {
        return Err(bad(&format!("the run has only {count} frames")));
    }
    Ok(FrameRange { start, end })
}

/// The renderer's device count from `FORMATION_SIM_LANES`.
fn parse_lanes(v: Option<&str>) -> Result<Lanes> {
    match v {
        None => Ok(Lanes::Auto),
        Some("1") => Ok(Lanes::Fixed(1)),
        Some("2") => Ok(Lanes::Fixed(2)),
        Some(other) => Err(Error::Usage(format!(
            "FORMATION_SIM_LANES={other:?}: must be 1 or 2"
        ))),
    }
}

/// Applies command-line overrides to the scenario's render settings, with the same
/// limits as the scenario file.
pub fn apply_overrides(scn: &mut Scenario, req: &RenderRequest) -> Result<()> {
    let max = scenario::MAX_SIDE as u32;
    for (flag, v) in [("--width", req.width), ("--height", req.height)] {
        if let Some(v) = v {
            if v == 0 || v > max {
                return Err(Error::Usage(format!(
                    "{flag} {v}: must be between 1 and {max} pixels"
                )));
            }
        }
    }
    if let Some(fps) = req.fps {
        if !(fps.is_finite() && fps > 0.0 && fps <= 1000.0) {
            return Err(Error::Usage(format!(
                "--fps {fps}: must be above 0 and at most 1000"
            )));
        }
        scn.render.fps = fps;
    }
    if let Some(c) = &req.camera {
        scn.render.camera = c.clone();
    }
    scn.render.width = req.width.unwrap_or(scn.render.width);
    scn.render.height = req.height.unwrap_or(scn.render.height);
    let (w, h) = (scn.render.width, scn.render.height);
    if let Some(why) = frame_too_big(w, h, MAX_FRAME_BYTES) {
        return Err(Error::Usage(format!("--width {w} --height {h}: {why}")));
    }
    if let Some(every) = req.telemetry_every {
        scn.telemetry = TelemetrySettings {
            every,
            chosen: true,
            ..scn.telemetry
        };
    }
    if let Some(format) = req.telemetry_format {
        scn.telemetry.format = format;
    }
    Ok(())
}

/// The GIF options the flags ask for.
fn gif_opts(req: &RenderRequest, fps: f64) -> Result<GifOpts> {
    let gif = GifOpts {
        stride: req
            .gif_stride
            .unwrap_or_else(|| (fps / 10.0).round().max(1.0) as usize),
        scale: req.gif_scale,
    };
    if gif.stride == 0 {
        return Err(Error::Usage("--gif-stride 0: must be at least 1".into()));
    }
    if !(gif.scale > 0.0 && gif.scale <= 1.0) {
        return Err(Error::Usage(format!(
            "--gif-scale {}: must be in (0, 1]",
            gif.scale
        )));
    }
    Ok(gif)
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
    lanes: Lanes,
    dir: OutputDir,
    plots_dir: Option<PlotsDir>,
    /// False with --no-frames and no video: the run feeds only the plots, no GPU.
    draw: bool,
    /// PNG writer threads.
    threads: usize,
}

/// Checks the request and the scenario. No side effect: bad input leaves nothing.
fn prepare(req: RenderRequest) -> Result<Job> {
    let mut scn = scenario::load(&req.scenario)?;
    apply_overrides(&mut scn, &req)?;
    check_memory(&scn)?;
    check_telemetry_volume(&scn)?;
    super::print_warnings(&req.scenario, &scn);
    let count = scn.schedule().len();
    let range = match &req.frames {
        Some(s) => parse_frames(s, count)?,
        None => FrameRange {
            start: 0,
            end: count,
        },
    };
    if let Some(v) = &req.video {
        VideoKind::of(v)?;
    }
    if req.no_frames && req.video.is_none() && !req.plots {
        return Err(Error::Usage(
            "--no-frames leaves nothing to render: add --video FILE.mp4|FILE.gif or --plots".into(),
        ));
    }
    let gif = gif_opts(&req, scn.render.fps)?;
    let lanes = parse_lanes(req.lanes.as_deref())?;
    let dir = OutputDir::check(&out_dir(&scn, req.out.clone()), req.force)?;
    let plots_dir = match req.plots {
        true => Some(PlotsDir::check(dir.path(), req.force)?),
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
        lanes,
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
    // The PNG writers hold frames in their queue and while they encode them; the
    // renderer keeps staging buffers for them so drawing does not wait.
    let held = match job.req.no_frames {
        true => 0,
        false => PngSequence::frames_held_by(job.threads),
    };
    let renderer = match job.draw {
        true => Some(Renderer::with_options(
            w,
            h,
            &Style::default(),
            held,
            job.lanes,
        )?),
        false => None,
    };
    let video = match &job.req.video {
        Some(v) => {
            if let Some(parent) = v.parent().filter(|p| !p.as_os_str().is_empty()) {
                std::fs::create_dir_all(parent)
                    .map_err(|e| Error::io(format!("cannot create '{}'", parent.display()), e))?;
            }
            Some(Video::start(v, w, h, job.scn.render.fps, job.gif)?)
        }
        None => None,
    };
    job.dir.create()?;
    if let Some(p) = job.plots_dir.as_mut() {
        p.clear()?;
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
        .map(|r| FramePainter::new(r, spec, sinks));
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
            let written = out.pngs.take().and_then(|p| p.finish().ok());
            let written = written.map_or(0, |(n, _)| n);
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
        let files = plots::write_all(&job.scn.sim, &s, &pd.path, pw, ph)?;
        eprintln!("Wrote {} plots to {}", files.len(), pd.path.display());
    }
    Ok(())
}

pub(super) fn run(req: RenderRequest) -> Result<()> {
    let mut job = prepare(req)?;
    let mut out = open(&mut job)?;
    let start = Instant::now();
    let (summary, drawn) = stream(&job, &mut out)?;
    finish(job, out, summary, drawn, start)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_ranges() {
        let r = |start, end| FrameRange { start, end };
        assert_eq!(parse_frames("10..20", 100).unwrap(), r(10, 20));
        assert_eq!(parse_frames("10..=20", 100).unwrap(), r(10, 21));
        assert_eq!(parse_frames("90..", 100).unwrap(), r(90, 100));
        assert_eq!(parse_frames("..5", 100).unwrap(), r(0, 5));
        assert_eq!(parse_frames("7", 100).unwrap(), r(7, 8));
        for bad in ["5..5", "a..b", "0..101", "..=", "20..10"] {
            assert!(parse_frames(bad, 100).is_err(), "{bad}");
        }
    }

    #[test]
    fn lanes_override() {
        assert_eq!(parse_lanes(None).unwrap(), Lanes::Auto);
        assert_eq!(parse_lanes(Some("2")).unwrap(), Lanes::Fixed(2));
        assert!(parse_lanes(Some("3")).is_err());
    }
}
