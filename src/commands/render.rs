//! `render`: run the scenario and draw every frame off-screen into a PNG sequence (plus
//! summary.json and telemetry.csv), with GPU work, readback and encoding overlapped.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

use crate::error::{Error, Result};
use crate::frame::frame_steps;
use crate::output::png_seq::PngSequence;
use crate::output::telemetry::Telemetry;
use crate::output::video::{GifOpts, Video, VideoKind};
use crate::output::OutputDir;
use crate::render::camera::{self, CameraPlan};
use crate::render::readback::RowPadding;
use crate::render::scene::{self, HudInfo, Scene, Trails};
use crate::render::style::Style;
use crate::render::{Readback, Renderer};
use crate::scenario::{self, Scenario};
use crate::sim::{Sim, Summary, V2};

use super::{out_dir, run_with_frames, write_summary};

/// Command-line overrides of `[render]` and what to write (the `render` flags).
#[derive(Debug, Clone, clap::Args)]
pub struct RenderOpts {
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
    #[arg(long, value_parser = ["follow", "fit"])]
    pub camera: Option<String>,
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
    /// Telemetry rows every Nth frame (0: header only, for big swarms).
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub telemetry_every: usize,
    /// Overwrite an existing, non-empty output directory.
    #[arg(long)]
    pub force: bool,
}

/// Frames `start..end` (end exclusive) of a run with `count` frames.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FrameRange {
    pub start: usize,
    pub end: usize,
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
        (
            num(a)?.unwrap_or(0),
            num(b)?
                .map(|b| b + 1)
                .ok_or_else(|| bad("..= needs an end"))?,
        )
    } else if let Some((a, b)) = s.split_once("..") {
        (num(a)?.unwrap_or(0), num(b)?.unwrap_or(count))
    } else {
        let a = num(s)?.ok_or_else(|| bad("empty"))?;
        (a, a + 1)
    };
    if start >= end {
        return Err(bad("the range is empty"));
    }
    if end > count {
        return Err(bad(&format!("the run has only {count} frames")));
    }
    Ok(FrameRange { start, end })
}

/// Applies command-line overrides to the scenario's render settings, with the same
/// limits as the scenario file.
pub fn apply_overrides(scn: &mut Scenario, opts: &RenderOpts) -> Result<()> {
    let max = scenario::MAX_SIDE as u32;
    for (flag, v) in [("--width", opts.width), ("--height", opts.height)] {
        if let Some(v) = v {
            if v == 0 || v > max {
                return Err(Error::Usage(format!(
                    "{flag} {v}: must be between 1 and {max} pixels"
                )));
            }
        }
    }
    if let Some(fps) = opts.fps {
        if !(fps.is_finite() && fps > 0.0 && fps <= 1000.0) {
            return Err(Error::Usage(format!(
                "--fps {fps}: must be above 0 and at most 1000"
            )));
        }
        scn.render.fps = fps;
    }
    match opts.camera.as_deref() {
        None => {}
        Some("follow") => scn.render.camera = crate::scenario::Camera::Follow,
        Some("fit") => scn.render.camera = crate::scenario::Camera::Fit,
        Some(other) => {
            return Err(Error::Usage(format!(
                "--camera {other:?}: must be follow or fit"
            )))
        }
    }
    scn.render.width = opts.width.unwrap_or(scn.render.width);
    scn.render.height = opts.height.unwrap_or(scn.render.height);
    Ok(())
}

/// The whole run's bounding box of robot positions (at frame times) and obstacles.
pub fn run_bounds(scn: &Scenario) -> (V2, V2) {
    let mut sim = Sim::new(scn);
    let (mut lo, mut hi) = (V2::new(f64::MAX, f64::MAX), V2::new(f64::MIN, f64::MIN));
    let mut add = |x: f64, y: f64, r: f64| {
        lo = V2::new(lo.x.min(x - r), lo.y.min(y - r));
        hi = V2::new(hi.x.max(x + r), hi.y.max(y + r));
    };
    for o in &scn.obstacles {
        add(o.center.x, o.center.y, o.radius);
    }
    for step in frame_steps(scn.duration, scn.dt, scn.steps, scn.render.fps) {
        sim.run_to(step);
        for r in sim.frame().robots {
            add(r.x, r.y, 0.0);
        }
    }
    (lo, hi)
}

/// Renders frames `range` of the scenario, handing each frame's padded RGBA rows to
/// `sink(k, rows, padding)` in order. The rows stay in the GPU's staging buffer; a sink
/// may keep them (send them to another thread) for a while, as the PNG writers do. Also writes telemetry if given. This is the one
/// path both `render` and the golden-image tests use.
///
/// `tweak` may edit each drawn frame before it becomes a scene (the golden tests use it
/// to prove that a moved robot or a changed HUD value is caught); `render` passes a
/// no-op.
#[allow(clippy::too_many_arguments)]
pub fn render_frames(
    scn: &Scenario,
    renderer: &mut Renderer,
    range: FrameRange,
    telemetry: Option<&mut Telemetry>,
    style: &Style,
    mut tweak: impl FnMut(&mut crate::frame::Frame, &crate::render::camera::View),
    mut sink: impl FnMut(usize, Readback, &RowPadding) -> Result<()>,
    mut progress: impl FnMut(usize),
) -> Result<Summary> {
    let (w, h) = (scn.render.width, scn.render.height);
    let style = &Style {
        sensor_fill: scn.render.sensor_fill,
        ..style.clone()
    };
    let plan: CameraPlan = camera::plan(scn, w, h, || run_bounds(scn));
    let mut trails = Trails::new(scn.render.trail, scn.render.fps);
    let last_frame = frame_steps(scn.duration, scn.dt, scn.steps, scn.render.fps).len() - 1;
    let mut scene = Scene::default();
    let pad = renderer.pad;
    let mut done = |frame: Readback| sink(frame.tag as usize, frame, &pad);
    let mut at_frame = |k: usize, frame: &mut crate::frame::Frame| {
        trails.push(frame);
        if k < range.start || k >= range.end {
            return Ok(());
        }
        let view = plan.view(frame, w, h);
        tweak(frame, &view);
        let hud = HudInfo {
            scenario: &scn.name,
            frame: k,
            last_frame,
        };
        scene::build(
            frame,
            &view,
            &trails,
            scn.render.layers,
            style,
            &renderer.atlas,
            &hud,
            &mut scene,
        );
        renderer.submit(&scene, k as u64, &mut done)?;
        progress(k);
        Ok(())
    };
    let summary = run_with_frames(scn, telemetry, Some(&mut at_frame))?;
    renderer.flush(&mut done)?;
    Ok(summary)
}

pub fn render(path: &std::path::Path, opts: RenderOpts) -> Result<()> {
    let mut scn = scenario::load(path)?;
    apply_overrides(&mut scn, &opts)?;
    let count = frame_steps(scn.duration, scn.dt, scn.steps, scn.render.fps).len();
    let range = match &opts.frames {
        Some(s) => parse_frames(s, count)?,
        None => FrameRange {
            start: 0,
            end: count,
        },
    };
    if let Some(v) = &opts.video {
        VideoKind::of(v)?;
    }
    if opts.no_frames && opts.video.is_none() && !opts.plots {
        return Err(Error::Usage(
            "--no-frames leaves nothing to render: add --video FILE.mp4|FILE.gif or --plots".into(),
        ));
    }
    let gif = GifOpts {
        stride: opts
            .gif_stride
            .unwrap_or_else(|| (scn.render.fps / 10.0).round().max(1.0) as usize),
        scale: opts.gif_scale,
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
    let dir = OutputDir::check(&out_dir(&scn, opts.out.clone()), opts.force)?;
    let plots_dir = if opts.plots {
        Some(super::plots_dir(dir.path(), opts.force)?)
    } else {
        None
    };
    let (w, h) = (scn.render.width, scn.render.height);
    // The GPU and ffmpeg come before any file, so a machine without them is left
    // untouched.
    let threads = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(2);
    // The PNG writers hold frames in their queue and while they encode them; give them
    // staging buffers of their own so drawing does not wait on them.
    let spare = if opts.no_frames {
        0
    } else {
        PngSequence::frames_held(threads)
    };
    let mut renderer = Renderer::with_spare_readbacks(w, h, &Style::default(), spare)?;
    let mut video = match &opts.video {
        Some(v) => {
            if let Some(parent) = v.parent().filter(|p| !p.as_os_str().is_empty()) {
                std::fs::create_dir_all(parent)
                    .map_err(|e| Error::io(format!("cannot create '{}'", parent.display()), e))?;
            }
            Some(Video::start(v, w, h, scn.render.fps, gif)?)
        }
        None => None,
    };
    dir.create()?;
    let frames_dir = if opts.no_frames {
        None
    } else {
        Some(dir.subdir("frames")?)
    };
    let start = Instant::now();
    let mut tel = Telemetry::create(&dir.join("telemetry.csv"), opts.telemetry_every)?;
    let mut pngs = frames_dir
        .as_ref()
        .map(|d| PngSequence::new(d, w, h, renderer.pad.padded as usize, threads));
    let total = range.end - range.start;
    let bar = if std::io::stderr().is_terminal() {
        let b = indicatif::ProgressBar::new(total as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} frames ({per_sec}, eta {eta})",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        Some(b)
    } else {
        None
    };
    let mut scratch = Vec::new();
    let summary = render_frames(
        &scn,
        &mut renderer,
        range,
        Some(&mut tel),
        &Style::default(),
        |_, _| {},
        |k, rows, pad| {
            if let Some(v) = video.as_mut() {
                pad.unpad_rgb(&rows, &mut scratch);
                v.push(&scratch)?;
            }
            if let Some(p) = pngs.as_mut() {
                p.push(k, rows)?;
            }
            Ok(())
        },
        |_| {
            if let Some(b) = &bar {
                b.inc(1);
            }
        },
    )?;
    let (written, bytes) = match pngs {
        Some(p) => p.finish()?,
        None => (0, 0),
    };
    let video_path = match video {
        Some(v) => {
            let n = v.frames_written;
            Some((v.finish()?, n))
        }
        None => None,
    };
    tel.finish()?;
    write_summary(&dir, &summary)?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let secs = start.elapsed().as_secs_f64();
    match &frames_dir {
        Some(fd) => eprintln!(
            "Wrote {written} frames ({w}x{h}) to {} in {secs:.1} s ({:.0} frames/s, {:.1} MiB, {})",
            fd.display(),
            written as f64 / secs.max(1e-9),
            bytes as f64 / (1 << 20) as f64,
            renderer.adapter_name()
        ),
        None => eprintln!(
            "Rendered {total} frames ({w}x{h}) in {secs:.1} s ({})",
            renderer.adapter_name()
        ),
    }
    if let Some((p, n)) = video_path {
        let size = std::fs::metadata(&p).map(|m| m.len()).unwrap_or(0);
        eprintln!(
            "Wrote {} ({n} frames, {:.1} MiB)",
            p.display(),
            size as f64 / (1 << 20) as f64
        );
    }
    if let Some(pd) = plots_dir {
        let files = crate::output::plots::write_all(
            &scn,
            &pd,
            crate::output::plots::DEFAULT_SIZE.0,
            crate::output::plots::DEFAULT_SIZE.1,
        )?;
        eprintln!("Wrote {} plots to {}", files.len(), pd.display());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_ranges() {
        assert_eq!(
            parse_frames("10..20", 100).unwrap(),
            FrameRange { start: 10, end: 20 }
        );
        assert_eq!(
            parse_frames("10..=20", 100).unwrap(),
            FrameRange { start: 10, end: 21 }
        );
        assert_eq!(
            parse_frames("90..", 100).unwrap(),
            FrameRange {
                start: 90,
                end: 100
            }
        );
        assert_eq!(
            parse_frames("..5", 100).unwrap(),
            FrameRange { start: 0, end: 5 }
        );
        assert_eq!(
            parse_frames("7", 100).unwrap(),
            FrameRange { start: 7, end: 8 }
        );
        for bad in ["5..5", "a..b", "0..101", "..=", "20..10"] {
            assert!(parse_frames(bad, 100).is_err(), "{bad}");
        }
    }
}
