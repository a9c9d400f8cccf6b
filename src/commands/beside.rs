//! `render A.toml --beside B.toml [--beside C.toml [--beside D.toml]]`: two to four
//! scenarios in one frame with one clock. Each scenario is rendered alone, at its
//! panel's size and with its own camera, exactly as `render` would draw it
//! (`DIR/panels/N_name/`: frames, summary.json, telemetry); the panels are then laid
//! side by side (two) or two by two (three, four), each under a label strip naming
//! the scenario and its formation method, into `DIR/frames/` and the video.

use std::path::{Path, PathBuf};

use crate::environment::Environment;
use crate::error::{Error, Result};
use crate::output::png_file::{encode_png, read_png, Rgb};
use crate::output::video::{GifOpts, Video, VideoKind};
use crate::output::{OutputDir, Owned};
use crate::render::style::Style;
use crate::scenario::{self, Scenario};

use super::render::RenderRequest;

/// What a side-by-side render writes into its folder.
const OWNED: [&str; 2] = ["frames", "panels"];

/// The label strip's height at a 720 px frame, px (scaled with the frame).
const LABEL_AT_720: f64 = 28.0;

/// The layout of `n` panels in a `width` × `height` frame: columns, rows, the label
/// strip's height and each panel's size (the frame's size is the layout's, which may
/// be a few pixels smaller than asked, so that every panel has the same size).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Layout {
    pub cols: u32,
    pub rows: u32,
    pub label: u32,
    pub panel: (u32, u32),
}

impl Layout {
    pub(crate) fn of(n: usize, width: u32, height: u32) -> Layout {
        let (cols, rows) = if n <= 2 { (2, 1) } else { (2, 2) };
        let label = ((height as f64 * LABEL_AT_720 / 720.0).round() as u32).max(12);
        // Even panel sizes: the MP4 encoder wants even frame sizes.
        let even = |v: u32| v - v % 2;
        let pw = even(width / cols);
        let ph = even((height / rows).saturating_sub(label));
        Layout {
            cols,
            rows,
            label,
            panel: (pw, ph),
        }
    }

    /// The whole frame's size.
    pub(crate) fn size(&self) -> (u32, u32) {
        (
            self.cols * self.panel.0,
            self.rows * (self.panel.1 + self.label),
        )
    }

    /// Where panel `i`'s pixels start (its label strip is the `label` rows above).
    pub(crate) fn origin(&self, i: usize) -> (u32, u32) {
        let (c, r) = (i as u32 % self.cols, i as u32 / self.cols);
        (
            c * self.panel.0,
            r * (self.panel.1 + self.label) + self.label,
        )
    }
}

/// `render` with `--beside`: see the module's doc.
pub(super) fn run(req: RenderRequest, env: &Environment) -> Result<()> {
    let plan = plan(&req)?;
    let dir = OutputDir::check(&plan.root, req.force, Owned::Names(&OWNED))?;
    let mut video = match &req.video {
        Some(v) => Some(start_video(v, &req, &plan, env)?),
        None => None,
    };
    dir.create()?;
    // Each panel: exactly `render` of its scenario at the panel's size.
    let mut panels = Vec::new();
    for (i, (p, s)) in plan.paths.iter().zip(&plan.scns).enumerate() {
        let out = dir.join("panels").join(format!("{}_{}", i + 1, s.name));
        let one = RenderRequest {
            scenario: p.clone(),
            out: Some(out.clone()),
            width: Some(plan.layout.panel.0),
            height: Some(plan.layout.panel.1),
            video: None,
            beside: Vec::new(),
            force: true,
            ..req.clone()
        };
        super::render::run(one, env)?;
        panels.push(out.join("frames"));
    }
    let labels: Vec<String> = plan
        .scns
        .iter()
        .map(|s| format!("{}  -  {}", s.name, s.sim.method.name()))
        .collect();
    let frames = dir.subdir("frames")?;
    let written = compose(&plan.layout, &panels, &labels, &frames, video.as_mut())?;
    if let Some(v) = video {
        let path = v.finish()?;
        eprintln!("Wrote {}", path.display());
    }
    let (w, h) = plan.layout.size();
    eprintln!(
        "Wrote {written} frames ({w}x{h}, {} panels side by side) to {}",
        plan.paths.len(),
        frames.display()
    );
    Ok(())
}

/// What a side-by-side render will draw, checked before anything runs or is written.
struct Plan {
    paths: Vec<PathBuf>,
    scns: Vec<Scenario>,
    layout: Layout,
    /// The one frame rate of every panel.
    fps: f64,
    root: PathBuf,
}

/// Checks the request and loads every scenario: at most four, frames only, a panel
/// size that can be drawn, and one frame rate for all.
fn plan(req: &RenderRequest) -> Result<Plan> {
    let paths: Vec<PathBuf> = std::iter::once(req.scenario.clone())
        .chain(req.beside.iter().cloned())
        .collect();
    if paths.len() > 4 {
        return Err(Error::Usage(format!(
            "--beside: at most 4 scenarios side by side (got {})",
            paths.len()
        )));
    }
    if req.plots || req.no_frames {
        return Err(Error::Usage(
            "--beside draws frames and a video; --plots and --no-frames do not apply (render each scenario alone for them)".into(),
        ));
    }
    if let Some(v) = &req.video {
        VideoKind::of(v)?;
    }
    let scns: Vec<Scenario> = paths
        .iter()
        .map(|p| scenario::load(p))
        .collect::<Result<_>>()?;
    let first = &scns[0];
    let width = req.width.unwrap_or(first.render.width);
    let height = req.height.unwrap_or(first.render.height);
    let layout = Layout::of(paths.len(), width, height);
    if layout.panel.0 < 64 || layout.panel.1 < 64 {
        return Err(Error::Usage(format!(
            "--width/--height {width}x{height}: too small for {} panels",
            paths.len()
        )));
    }
    let fps = |s: &Scenario| req.fps.unwrap_or(s.render.fps);
    for (p, s) in paths.iter().zip(&scns).skip(1) {
        if fps(s) != fps(first) {
            return Err(Error::Usage(format!(
                "--beside {}: render.fps = {} differs from {}'s {} (one clock for all panels: give --fps)",
                p.display(),
                fps(s),
                paths[0].display(),
                fps(first)
            )));
        }
    }
    let names: Vec<&str> = scns.iter().map(|s| s.name.as_str()).collect();
    let root = req
        .out
        .clone()
        .unwrap_or_else(|| Path::new("output").join(names.join("+")));
    Ok(Plan {
        fps: fps(first),
        paths,
        scns,
        layout,
        root,
    })
}

/// Starts the side-by-side video at `path` (its folder created).
fn start_video(path: &Path, req: &RenderRequest, plan: &Plan, env: &Environment) -> Result<Video> {
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)
            .map_err(|e| Error::io(format!("cannot create '{}'", parent.display()), e))?;
    }
    let stride = req.gif_stride.map_or_else(
        || (plan.fps / 10.0).round().max(1.0) as usize,
        |n| n as usize,
    );
    let gif = GifOpts {
        stride,
        scale: req.gif_scale,
    };
    Video::start(path, plan.layout.size(), plan.fps, gif, env.encoder_timeout)
}

/// Lays the panels' frames out, frame by frame (a panel whose run is shorter holds its
/// last frame), writes each to `out` and feeds the video. Returns the frame count.
fn compose(
    layout: &Layout,
    panels: &[PathBuf],
    labels: &[String],
    out: &Path,
    mut video: Option<&mut Video>,
) -> Result<usize> {
    let lists: Vec<Vec<PathBuf>> = panels
        .iter()
        .map(|p| frame_files(p))
        .collect::<Result<_>>()?;
    let names: Vec<String> = {
        let mut all: Vec<String> = lists
            .iter()
            .flatten()
            .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
            .collect();
        all.sort();
        all.dedup();
        all
    };
    let style = Style::default();
    let strip = label_strips(layout, labels, &style)?;
    for name in &names {
        let mut canvas = strip.clone();
        for (i, list) in lists.iter().enumerate() {
            let pick = list
                .iter()
                .rfind(|p| {
                    p.file_name()
                        .is_some_and(|n| n.to_string_lossy().as_ref() <= name.as_str())
                })
                .or(list.first());
            let Some(path) = pick else { continue };
            let img = read_png(path)?;
            blit(&mut canvas, &img, layout.origin(i));
        }
        let target = out.join(name);
        std::fs::write(&target, encode_png(&canvas)?)
            .map_err(|e| Error::io(format!("cannot write '{}'", target.display()), e))?;
        if let Some(v) = video.as_deref_mut() {
            v.push(&canvas.data)?;
        }
        crate::interrupt::check()?;
    }
    Ok(names.len())
}

/// The PNG frames of a panel, in order.
fn frame_files(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| Error::io(format!("cannot read '{}'", dir.display()), e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "png"))
        .collect();
    v.sort();
    Ok(v)
}

/// Copies `img` into `canvas` with its top-left corner at `at`.
fn blit(canvas: &mut Rgb, img: &Rgb, (x0, y0): (u32, u32)) {
    let cw = canvas.width as usize;
    let w = (img.width.min(canvas.width.saturating_sub(x0))) as usize;
    for y in 0..img.height.min(canvas.height.saturating_sub(y0)) as usize {
        let src = &img.data[y * img.width as usize * 3..][..w * 3];
        let at = ((y0 as usize + y) * cw + x0 as usize) * 3;
        canvas.data[at..at + w * 3].copy_from_slice(src);
    }
}

/// The frame before any panel is drawn in: the HUD's panel colour, and each panel's
/// label in the HUD's text colour, on the strip above it.
fn label_strips(layout: &Layout, labels: &[String], style: &Style) -> Result<Rgb> {
    let (w, h) = layout.size();
    let to8 = |c: [f32; 4]| c.map(|v| (srgb_encode(v) * 255.0).round() as u8);
    let bg = to8(style.hud_panel);
    let fg = to8(style.hud_text);
    let mut canvas = Rgb {
        width: w,
        height: h,
        data: [bg[0], bg[1], bg[2]].repeat((w * h) as usize),
    };
    let font = fontdue::Font::from_bytes(
        crate::render::text::FONT_BYTES,
        fontdue::FontSettings::default(),
    )
    .map_err(|e| Error::Runtime(format!("embedded font: {e}")))?;
    let px = layout.label as f32 * 0.6;
    for (i, text) in labels.iter().enumerate() {
        let (x0, y0) = layout.origin(i);
        let baseline = y0 as f32 - layout.label as f32 * 0.3;
        let mut pen = x0 as f32 + layout.label as f32 * 0.4;
        for ch in text.chars() {
            let (m, cov) = font.rasterize(ch, px);
            let gx = (pen + m.xmin as f32).round() as i64;
            let gy = (baseline - m.height as f32 - m.ymin as f32).round() as i64;
            for yy in 0..m.height {
                for xx in 0..m.width {
                    let (x, y) = (gx + xx as i64, gy + yy as i64);
                    if x < 0 || y < 0 || x >= w as i64 || y >= h as i64 {
                        continue;
                    }
                    let a = cov[yy * m.width + xx] as u32;
                    let at = ((y as usize) * w as usize + x as usize) * 3;
                    for (px, &f) in canvas.data[at..at + 3].iter_mut().zip(&fg[..3]) {
                        *px = ((f as u32 * a + *px as u32 * (255 - a)) / 255) as u8;
                    }
                }
            }
            pen += m.advance_width;
        }
    }
    Ok(canvas)
}

/// Linear colour → sRGB byte scale (the style holds linear colours, as the GPU wants).
fn srgb_encode(v: f32) -> f32 {
    let v = v.clamp(0.0, 1.0);
    if v <= 0.003_130_8 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn panels_tile_the_frame() {
        let two = Layout::of(2, 1280, 720);
        assert_eq!(two.panel, (640, 692));
        assert_eq!(two.size(), (1280, 720));
        assert_eq!(two.origin(1), (640, 28));
        let four = Layout::of(4, 1280, 720);
        assert_eq!(four.panel, (640, 332));
        assert_eq!(four.origin(3), (640, 360 + 28));
        assert_eq!(four.size(), (1280, 720));
    }
}
