//! From the frame stream to pixels and on to the sinks: the one path that `render` and
//! the golden-image tests share. [`FramePainter`] observes a [`crate::stream::FrameStream`],
//! keeps the trails, builds each frame's scene, hands it to the [`Renderer`] and passes
//! every finished frame, in order, to each [`FrameSink`] (PNG sequence, video, golden
//! capture, progress).

use crate::error::Result;
use crate::frame::Frame;
use crate::render::camera::{self, CameraPlan, View};
use crate::render::scene::{self, HudInfo, Outlines, Scene, Trails};
use crate::render::settings::LayerSet;
use crate::render::style::Style;
pub use crate::render::FrameSink;
use crate::render::{FramePixels, Renderer};
use crate::scenario::Scenario;
use crate::stream::{FrameStream, Observer};
use glam::DVec2;

/// Frames `start..end` (end exclusive) of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FrameRange {
    pub start: usize,
    pub end: usize,
}

impl FrameRange {
    pub fn contains(&self, k: usize) -> bool {
        (self.start..self.end).contains(&k)
    }
}

/// What the painter draws and how it looks, fixed for a run.
pub struct PaintSpec<'a> {
    /// The scenario's name, for the HUD.
    pub name: &'a str,
    /// How many frames the whole run has (the HUD shows "frame k / last").
    pub frame_count: usize,
    pub range: FrameRange,
    pub camera: CameraPlan,
    pub layers: LayerSet,
    pub style: Style,
    /// Seconds of trail, and the frame rate the trail history is kept at.
    pub trail: f64,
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
    pub fn new(
        renderer: &'a mut Renderer,
        spec: PaintSpec<'a>,
        sinks: Vec<&'a mut dyn FrameSink>,
    ) -> FramePainter<'a> {
        FramePainter {
            trails: Trails::new(spec.trail, spec.fps),
            outlines: Outlines::default(),
            renderer,
            spec,
            scene: Scene::default(),
            sinks,
            drawn: 0,
        }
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
    pub fn remember(&mut self, frame: &Frame) {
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
    pub fn in_range(&self, k: usize) -> bool {
        self.spec.range.contains(k)
    }
}

impl Observer for FramePainter<'_> {
    fn frame(&mut self, k: usize, frame: &Frame) -> Result<()> {
        self.remember(frame);
        if !self.in_range(k) {
            return Ok(());
        }
        let view = self.view(frame);
        self.draw(k, frame, &view)
    }
}

impl<'a> PaintSpec<'a> {
    /// The spec of `scn`'s frames `range`, with the scenario's camera, layers and sensor
    /// fill. A `fit` camera needs the whole run's bounds: one pre-pass of the
    /// simulation, without frames (see [`run_bounds`]).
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
pub fn run_bounds(scn: &Scenario) -> Result<(DVec2, DVec2)> {
    struct Bounds {
        lo: DVec2,
        hi: DVec2,
    }
    impl Bounds {
        fn add(&mut self, x: f64, y: f64, r: f64) {
            self.lo = DVec2::new(self.lo.x.min(x - r), self.lo.y.min(y - r));
            self.hi = DVec2::new(self.hi.x.max(x + r), self.hi.y.max(y + r));
        }
    }
    impl Observer for Bounds {
        fn frame(&mut self, _k: usize, frame: &Frame) -> Result<()> {
            for r in &frame.robots {
                self.add(r.x, r.y, 0.0);
            }
            Ok(())
        }
    }
    let mut b = Bounds {
        lo: DVec2::new(f64::MAX, f64::MAX),
        hi: DVec2::new(f64::MIN, f64::MIN),
    };
    for o in &scn.sim.obstacles {
        let (lo, hi) = o.bbox();
        b.add(lo.x, lo.y, 0.0);
        b.add(hi.x, hi.y, 0.0);
    }
    FrameStream::new(&scn.sim, scn.schedule()).run(&mut [&mut b])?;
    Ok((b.lo, b.hi))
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
    let mut painter = FramePainter::new(renderer, spec, sinks);
    let mut observers: Vec<&mut dyn Observer> = vec![&mut painter];
    observers.extend(others.iter_mut().map(|o| &mut **o as &mut dyn Observer));
    let summary = FrameStream::new(&scn.sim, scn.schedule()).run(&mut observers)?;
    drop(observers);
    let drawn = painter.finish()?;
    Ok((summary, drawn))
}
