//! The off-screen wgpu renderer. It knows nothing of the control law: it draws
//! [`crate::frame::Frame`]s through [`scene::build`] and reads the pixels back.
//!
//! The scene says what to draw (and which parts are static); how is decided here: the
//! [`Renderer`] deals frames to one or two lanes (`lane.rs`, one device each), which
//! draw with `pipelines.rs`, copy the grid from a tile texture (`grid.rs`) and the HUD
//! panels from a cached texture (`panels.rs`), and read frames back through a ring of
//! staging buffers (`ring.rs`).

pub mod camera;
pub(crate) mod gpu;
mod grid_tiles;
mod lane;
mod panels;
mod pipelines;
pub mod primitives;
pub mod readback;
mod ring;
pub mod scene;
pub mod settings;
pub mod style;
pub mod text;

use std::sync::atomic::AtomicUsize;
use std::sync::Arc;

use crate::error::{Error, Result};
use lane::Lane;
use readback::RowPadding;
pub use ring::{FramePixels, FrameSink};
use scene::Scene;
use style::Style;
use text::Atlas;

/// Draws scenes into off-screen `Rgba8UnormSrgb` textures and hands back the pixels of
/// each frame, in order, with several frames in flight.
///
/// On a software adapter (lavapipe) it drives two devices and gives them alternate
/// frames: each device runs its copies and command setup on a single thread, so one
/// device leaves cores idle that a second one fills. Both run the same JIT-compiled
/// shaders, so the frames are the same as from one device.
pub struct Renderer {
    lanes: Vec<Lane>,
    next: usize,
    /// The frame size and the row padding of its readback.
    pub pad: RowPadding,
    /// The glyph atlas (each lane holds the same one on its device).
    pub atlas: Atlas,
}

/// How many devices draw frames.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Lanes {
    /// Two on a software Vulkan adapter, one otherwise.
    #[default]
    Auto,
    /// Exactly this many (1 or 2).
    Fixed(usize),
}

impl Renderer {
    /// A renderer for frames of `width` × `height` whose consumers hold no frame after
    /// taking it (they copy what they need).
    pub fn new(width: u32, height: u32, style: &Style) -> Result<Renderer> {
        Self::with_lanes(width, height, style, Lanes::Auto)
    }

    /// A renderer drawing with `lanes` devices. Its consumers hold no frame until
    /// `Renderer::reserve` says otherwise.
    pub fn with_lanes(width: u32, height: u32, style: &Style, lanes: Lanes) -> Result<Renderer> {
        let atlas = Atlas::new(&scene::font_sizes(height)).map_err(Error::Runtime)?;
        let alive = Arc::new(AtomicUsize::new(0));
        let first = Lane::new(width, height, style, &atlas, alive.clone())?;
        let software = first.gpu.info.device_type == wgpu::DeviceType::Cpu
            && first.gpu.info.backend != wgpu::Backend::Gl;
        let count = match lanes {
            Lanes::Fixed(n) => n.clamp(1, 2),
            Lanes::Auto if software => 2,
            Lanes::Auto => 1,
        };
        let pad = first.pad;
        let mut all = vec![first];
        for _ in 1..count {
            all.push(Lane::new(width, height, style, &atlas, alive.clone())?);
        }
        Ok(Renderer {
            lanes: all,
            next: 0,
            pad,
            atlas,
        })
    }

    /// Lets the consumers keep up to `held` frames alive at once (the PNG writers'
    /// queue, say): the renderer adds that many staging buffers beyond the few its own
    /// pipeline needs, so drawing does not wait for encoding, and reports an error
    /// rather than hang when consumers keep more. Between runs only; it never shrinks.
    pub(crate) fn reserve(&mut self, held: usize) -> Result<()> {
        // The spare buffers are shared out: each lane holds every other frame.
        let per_lane = held.div_ceil(self.lanes.len());
        for lane in &mut self.lanes {
            lane.reserve(per_lane, held)?;
        }
        Ok(())
    }

    /// "name (type, backend)" of the adapter in use.
    pub(crate) fn adapter_name(&self) -> String {
        self.lanes[0].adapter_name()
    }

    /// Draws `scene` as frame `k`. Returns the frames finished on the way (at most one),
    /// in the order they were submitted.
    pub fn submit(&mut self, scene: &Scene, k: usize) -> Result<Option<FramePixels>> {
        let i = self.next;
        self.next = (i + 1) % self.lanes.len();
        // Each lane hands out its own frames in order; with frames dealt round robin,
        // so do all of them together.
        self.lanes[i].submit(scene, k as u64)
    }

    /// Finishes every frame still in flight and returns them, in order.
    pub fn flush(&mut self) -> Result<Vec<FramePixels>> {
        let mut out = Vec::new();
        loop {
            let next = self
                .lanes
                .iter()
                .enumerate()
                .filter_map(|(l, lane)| lane.oldest().map(|(tag, slot)| (tag, l, slot)))
                .min();
            let Some((_, l, slot)) = next else { break };
            out.extend(self.lanes[l].collect(slot)?);
        }
        for lane in &self.lanes {
            lane.gpu.take_error()?;
        }
        Ok(out)
    }

    /// Renders one scene and returns its pixels as tight RGBA8 rows (for tests, goldens).
    pub fn render_rgba(&mut self, scene: &Scene) -> Result<Vec<u8>> {
        let mut out = Vec::new();
        self.flush()?;
        let mut frames: Vec<FramePixels> = self.submit(scene, 0)?.into_iter().collect();
        frames.extend(self.flush()?);
        if let Some(f) = frames.last() {
            f.unpad_rgba(&mut out);
        }
        Ok(out)
    }
}
