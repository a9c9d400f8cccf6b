//! From the frame stream to pixels and on to the sinks: the one path that `render` and
//! the golden-image tests share. [`FramePainter`] observes a [`crate::stream::FrameStream`],
//! keeps the trails, builds each frame's scene, hands it to the [`Renderer`] and passes
//! every finished frame, in order, to each [`FrameSink`] (PNG sequence, video, golden
//! capture, progress).

use crate::error::{Error, Result};
use crate::frame::Frame;
use crate::render::camera::{self, CameraPlan, View};
use crate::render::scene::{self, HudInfo, Outlines, Scene, Trails};
use crate::render::settings::{Layer, LayerSet};
use crate::render::style::Style;
pub use crate::render::FrameSink;
use crate::render::{FramePixels, Renderer};
use crate::scenario::Scenario;
use crate::sim::Sim;
use crate::stream::{FrameStream, Observer};
use glam::DVec2;

/// Frames `start..end` (end exclusive) of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FrameRange {
    /// First frame.
    pub start: usize,
    /// One past the last frame.
    pub end: usize,
}

impl FrameRange {
    /// Whether frame `k` is in the range.
    pub fn contains(&self, k: usize) -> bool {
        (self.start..self.end).contains(&k)
    }
}

/// Which frames `--frames` asks for, before the run's frame count is known: `A..B` (B
/// excluded), `A..=B`, `A..`, `..B` or a single `A` (the default: every frame).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FrameSelection {
    /// The first frame (0 if not given).
    pub start: usize,
    /// One past the last frame, if given.
    pub end: Option<usize>,
}

/// How to write `--frames` (in every message about it).
const FRAMES_FORMS: &str = "use A..B (B excluded), A..=B, A.. or ..B";

impl std::str::FromStr for FrameSelection {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        let bad = |why: &str| format!("{why}; {FRAMES_FORMS}");
        let num = |t: &str| -> std::result::Result<Option<usize>, String> {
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
            (num(a)?.unwrap_or(0), Some(b.saturating_add(1)))
        } else if let Some((a, b)) = s.split_once("..") {
            (num(a)?.unwrap_or(0), num(b)?)
        } else {
            let a = num(s)?.ok_or_else(|| bad("empty"))?;
            (a, Some(a.saturating_add(1)))
        };
        if end.is_some_and(|e| start >= e) {
            return Err(bad("the range is empty"));
        }
        Ok(FrameSelection { start, end })
    }
}

impl FrameSelection {
    /// The frames of a run of `count` frames this selects; an error (naming the flag)
    /// when it selects none or goes past the end.
    pub(crate) fn resolve(self, count: usize) -> Result<FrameRange> {
        let end = self.end.unwrap_or(count);
        let bad = |why: String| {
            Error::Usage(format!(
                "--frames {}..{end}: {why}; {FRAMES_FORMS} with frames 0..{count}",
                self.start
            ))
        };
        if end > count {
            return Err(bad(format!("the run has only {count} frames")));
        }
        if self.start >= end {
            return Err(bad("the range is empty".into()));
        }
        Ok(FrameRange {
            start: self.start,
            end,
        })
    }
}

/// What the painter draws and how it looks, fixed for a run.
pub struct PaintSpec<'a> {
    /// The scenario's name, for the HUD.
    pub name: &'a str,
    /// How many frames the whole run has (the HUD shows "frame k / last").
    pub frame_count: usize,
    /// The frames drawn.
    pub range: FrameRange,
    /// How each frame's view is chosen.
    pub camera: CameraPlan,
    /// The layers drawn.
    pub layers: LayerSet,
    /// Colours and widths.
    pub style: Style,
    /// Seconds of trail drawn behind each robot.
    pub trail: f64,
    /// Frames per second of simulated time, at which the trail history is kept.
    pub fps: f64,
}

/// Draws the frames of `spec.range` and feeds the sinks. Every frame of the stream
/// extends the trails, so frames drawn from the middle of a run look the same as in a
/// whole run.
pub struct FramePainter<'a> {
    renderer: &'a mut Renderer,
    spec: PaintSpec<'a>,
    trails: Trails,
    outlines: Outlines,
    scene: Scene,
    sinks: Vec<&'a mut dyn FrameSink>,
    drawn: usize,
}

impl<'a> FramePainter<'a> {
    /// A painter drawing through `renderer` into `sinks`; the renderer keeps as many
    /// spare staging buffers as the sinks declare they hold
    /// ([`FrameSink::frames_held`]).
    pub fn new(
        renderer: &'a mut Renderer,
        spec: PaintSpec<'a>,
        sinks: Vec<&'a mut dyn FrameSink>,
    ) -> Result<FramePainter<'a>> {
        renderer.reserve(sinks.iter().map(|s| s.frames_held()).sum())?;
        Ok(FramePainter {
            trails: Trails::new(spec.trail, spec.fps),
            outlines: Outlines::default(),
            renderer,
            spec,
            scene: Scene::default(),
            sinks,
            drawn: 0,
        })
    }

    /// The view frame `frame` is drawn with.
    pub fn view(&self, frame: &Frame) -> View {
        let pad = self.renderer.pad;
        self.spec.camera.view(frame, pad.width, pad.height)
    }

    fn deliver(&mut self, frames: impl IntoIterator<Item = FramePixels>) -> Result<()> {
        for f in frames {
            for s in self.sinks.iter_mut() {
                s.accept(&f)?;
            }
        }
        Ok(())
    }

    /// Finishes the frames still in flight and hands them to the sinks. Returns how
    /// many frames were drawn.
    pub fn finish(mut self) -> Result<usize> {
        let rest = self.renderer.flush()?;
        self.deliver(rest)?;
        Ok(self.drawn)
    }
}

impl FramePainter<'_> {
    /// Adds frame `frame` to the trails (every frame of the run, drawn or not).
    pub(crate) fn remember(&mut self, frame: &Frame) {
        self.trails.push(frame);
    }

    /// Draws `frame` as frame `k` through `view` and passes what the renderer finished
    /// on to the sinks.
    pub fn draw(&mut self, k: usize, frame: &Frame, view: &View) -> Result<()> {
        let hud = HudInfo {
            scenario: self.spec.name,
            frame: k,
            last_frame: self.spec.frame_count.saturating_sub(1),
        };
        scene::build(
            &scene::Inputs {
                frame,
                view,
                trails: &self.trails,
                outlines: &self.outlines,
                layers: self.spec.layers,
                style: &self.spec.style,
                atlas: &self.renderer.atlas,
                hud: &hud,
            },
            &mut self.scene,
        );
        let done = self.renderer.submit(&self.scene, k)?;
        self.drawn += 1;
        self.deliver(done)
    }

    /// Whether frame k is to be drawn.
    pub(crate) fn in_range(&self, k: usize) -> bool {
        self.spec.range.contains(k)
    }
}

/// A change to a frame before it is drawn (see [`FramePainter::observe`]).
pub(crate) type FrameEdit<'e> = dyn FnMut(&mut Frame, &View) + 'e;

impl FramePainter<'_> {
    /// Frame `k` of the stream: it joins the trails, and if it is in range it is drawn
    /// through the view the camera gives it, first changed by `edit` when one is given
    /// (the golden tests' mutations: the trails and the view still see the unchanged
    /// frame). The one path from a stream's frame to pixels.
    pub fn observe(
        &mut self,
        k: usize,
        frame: &Frame,
        edit: Option<&mut FrameEdit<'_>>,
    ) -> Result<()> {
        self.remember(frame);
        if !self.in_range(k) {
            return Ok(());
        }
        let view = self.view(frame);
        match edit {
            None => self.draw(k, frame, &view),
            Some(edit) => {
                let mut changed = frame.clone();
                edit(&mut changed, &view);
                self.draw(k, &changed, &view)
            }
        }
    }
}

impl Observer for FramePainter<'_> {
    fn frame(&mut self, k: usize, frame: &Frame) -> Result<()> {
        self.observe(k, frame, None)
    }
    /// Only the edges layer draws them.
    fn wants_edges(&self) -> bool {
        self.spec.layers.contains(Layer::Edges)
    }
}

impl<'a> PaintSpec<'a> {
    /// The same spec drawn in `style`, keeping the scenario's sensor fill (a style is
    /// colours and widths; what is filled is the scenario's choice).
    pub fn restyled(self, style: &Style) -> PaintSpec<'a> {
        let sensor_fill = self.style.sensor_fill;
        PaintSpec {
            style: Style {
                sensor_fill,
                ..style.clone()
            },
            ..self
        }
    }

    /// The spec of `scn`'s frames `range`, with the scenario's camera, layers and sensor
    /// fill. A `fit` camera needs the whole run's bounds: one pre-pass of the
    /// simulation, without frames (see `run_bounds`).
    pub fn for_scenario(scn: &'a Scenario, range: FrameRange) -> Result<PaintSpec<'a>> {
        let r = &scn.render;
        let mut bounds_err = None;
        let camera = camera::plan(&r.camera, &scn.extent(), r.width, r.height, || {
            run_bounds(scn).unwrap_or_else(|e| {
                bounds_err = Some(e);
                (DVec2::ZERO, DVec2::ZERO)
            })
        });
        if let Some(e) = bounds_err {
            return Err(e);
        }
        Ok(PaintSpec {
            name: &scn.name,
            frame_count: scn.schedule().len(),
            range,
            camera,
            layers: r.layers,
            style: Style {
                sensor_fill: r.sensor_fill,
                ..Style::default()
            },
            trail: r.trail,
            fps: r.fps,
        })
    }
}

/// The whole run's bounding box of robot positions (at frame times) and obstacles.
/// Reads the positions straight from the simulation at each frame time: the same
/// samples as a [`FrameStream`] would hand out, without building a frame for each (for
/// a swarm a frame's edges, contacts and sensor crossings cost more than its steps).
pub(crate) fn run_bounds(scn: &Scenario) -> Result<(DVec2, DVec2)> {
    let (mut lo, mut hi) = (
        DVec2::new(f64::MAX, f64::MAX),
        DVec2::new(f64::MIN, f64::MIN),
    );
    let mut add = |x: f64, y: f64| {
        lo = DVec2::new(lo.x.min(x), lo.y.min(y));
        hi = DVec2::new(hi.x.max(x), hi.y.max(y));
    };
    for o in &scn.sim.obstacles {
        let (a, b) = o.bbox();
        add(a.x, a.y);
        add(b.x, b.y);
    }
    let mut sim = Sim::new(&scn.sim);
    let failed = |sim: &Sim| match sim.failure() {
        Some(f) => Err(Error::Runtime(f.to_string())),
        None => Ok(()),
    };
    let schedule = scn.schedule();
    for k in 0..schedule.len() {
        let step = schedule.step_of(k);
        if step != sim.step_index() {
            // As the stream: frames up to the end of the run, the run stopped by a
            // failure, checked (and Ctrl-C) after each stretch of steps.
            if step > sim.steps() || sim.done() {
                break;
            }
            sim.run_to(step);
            failed(&sim)?;
            crate::interrupt::check()?;
        }
        let (xs, ys) = sim.positions();
        for (&x, &y) in xs.iter().zip(ys) {
            add(x, y);
        }
    }
    sim.run_to_end();
    failed(&sim)?;
    Ok((lo, hi))
}

/// Runs `scn` once and paints frames `range` into `sinks`, showing the stream to
/// `others` too (telemetry, say). Returns the summary and the number of frames drawn.
pub fn paint_scenario<'a>(
    scn: &'a Scenario,
    renderer: &'a mut Renderer,
    range: FrameRange,
    sinks: Vec<&'a mut dyn FrameSink>,
    others: &mut [&mut dyn Observer],
) -> Result<(crate::sim::Summary, usize)> {
    let spec = PaintSpec::for_scenario(scn, range)?;
    let mut painter = FramePainter::new(renderer, spec, sinks)?;
    let mut observers: Vec<&mut dyn Observer> = vec![&mut painter];
    observers.extend(others.iter_mut().map(|o| &mut **o as &mut dyn Observer));
    let summary = FrameStream::new(&scn.sim, scn.schedule()).run(&mut observers)?;
    drop(observers);
    let drawn = painter.finish()?;
    Ok((summary, drawn))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_selections_parse_and_resolve() {
        let r = |start, end| FrameRange { start, end };
        let sel = |s: &str| s.parse::<FrameSelection>().unwrap().resolve(100).unwrap();
        assert_eq!(sel("10..20"), r(10, 20));
        assert_eq!(sel("10..=20"), r(10, 21));
        assert_eq!(sel("90.."), r(90, 100));
        assert_eq!(sel("..5"), r(0, 5));
        assert_eq!(sel("7"), r(7, 8));
        assert_eq!(FrameSelection::default().resolve(100).unwrap(), r(0, 100));
        for bad in ["5..5", "a..b", "..=", "20..10"] {
            assert!(bad.parse::<FrameSelection>().is_err(), "{bad}");
        }
        for past in ["0..101", "100..", "150"] {
            let e = past
                .parse::<FrameSelection>()
                .unwrap()
                .resolve(100)
                .unwrap_err();
            assert_eq!(e.exit_code(), 2, "{past}: {e}");
        }
    }
}
