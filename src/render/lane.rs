//! A lane: one device drawing scenes into its own off-screen frame texture, with several
//! frames in flight in its [`Ring`]. This is where a scene's parts meet the strategies
//! that make them cheap on a software rasteriser: the grid tile, the cached HUD panels.

use std::sync::atomic::AtomicUsize;
use std::sync::Arc;

use super::gpu::Gpu;
use super::grid_tiles::{grid_lines, TileCache, TileWindow};
use super::panels::{copy_rects, PanelCache};
use super::pipelines::{begin_pass, draw_target, Painter};
use super::primitives::ShapeInstance;
use super::readback::RowPadding;
use super::ring::{FramePixels, Ring};
use super::scene::Scene;
use super::style::Style;
use super::text::Atlas;
use crate::error::{Error, Result};

/// One device drawing frames into its own off-screen `Rgba8UnormSrgb` texture, with
/// several frames in flight. A [`super::Renderer`] drives one or more.
pub(super) struct Lane {
    pub gpu: Gpu,
    pub pad: RowPadding,
    target: wgpu::Texture,
    target_view: wgpu::TextureView,
    painter: Painter,
    ring: Ring,
    /// The background, in linear space for the sRGB target.
    clear: wgpu::Color,
    tiles: TileCache,
    panels: PanelCache,
    /// Scratch: the grid's lines, when the grid is drawn as lines.
    grid_lines: Vec<ShapeInstance>,
}

impl Lane {
    /// A lane with the staging buffers its own pipeline needs; see [`Lane::reserve`].
    pub fn new(
        width: u32,
        height: u32,
        style: &Style,
        atlas: &Atlas,
        alive: Arc<AtomicUsize>,
    ) -> Result<Lane> {
        let gpu = Gpu::new()?;
        let max = gpu.device.limits().max_texture_dimension_2d;
        if width > max || height > max {
            return Err(Error::Usage(format!(
                "{width}x{height} exceeds this adapter's texture limit of {max} px a side ({})",
                gpu.adapter_name()
            )));
        }
        let limit = gpu.device.limits().max_buffer_size;
        if let Some(why) = super::settings::frame_too_big(width, height, limit) {
            return Err(Error::Usage(format!(
                "{why} on this adapter ({})",
                gpu.adapter_name()
            )));
        }
        let pad = RowPadding::new(width, height);
        let (target, painter) = gpu.scoped("creating the pipelines", |device| {
            let target = draw_target(
                device,
                "frame",
                (width, height),
                wgpu::TextureUsages::COPY_SRC | wgpu::TextureUsages::COPY_DST,
            );
            (target, Painter::new(&gpu, width, height, atlas))
        })?;
        let target_view = target.create_view(&wgpu::TextureViewDescriptor::default());
        let ring = Ring::new(&gpu.device, pad, alive);
        let bg = style.background;
        // The clear colour is given in linear space for an sRGB target.
        let clear = wgpu::Color {
            r: bg[0] as f64,
            g: bg[1] as f64,
            b: bg[2] as f64,
            a: 1.0,
        };
        gpu.take_error()?;
        Ok(Lane {
            gpu,
            pad,
            target,
            target_view,
            painter,
            ring,
            clear,
            tiles: TileCache::default(),
            panels: PanelCache::default(),
            grid_lines: Vec::new(),
        })
    }

    /// "name (type, backend)" of the adapter in use.
    pub(crate) fn adapter_name(&self) -> String {
        self.gpu.adapter_name()
    }

    /// Adds `n` staging buffers for consumers that may hold `budget` frames in all;
    /// only before the first frame.
    pub(crate) fn reserve(&mut self, n: usize, budget: usize) -> Result<()> {
        self.ring.reserve(&self.gpu.device, n, budget)
    }

    /// Draws `scene` as frame `tag`, and returns the frame submitted a few frames
    /// earlier on this lane, if any. Before reusing a staging buffer it waits until the
    /// frame last handed out from it is dropped.
    ///
    /// A frame is: the backdrop (a window of the grid tile copied in, cheaper than a
    /// clear on a software rasteriser, else a clear and the grid as lines under
    /// everything), one pass with the shapes back to front and their text, the HUD
    /// panels copied in from their texture, a second pass with the HUD's text over
    /// them, and the copy into the staging buffer.
    pub fn submit(&mut self, scene: &Scene, tag: u64) -> Result<Option<FramePixels>> {
        let (w, h) = (self.pad.width, self.pad.height);
        let slot = self.ring.claim(tag)?;
        let mut enc = self
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("frame"),
            });
        let mut load = wgpu::LoadOp::Clear(self.clear);
        self.grid_lines.clear();
        if let Some(grid) = &scene.grid {
            match self.tiles.window(&self.gpu, grid, w, h)? {
                Some(TileWindow { texture, origin }) => {
                    enc.copy_texture_to_texture(
                        wgpu::TexelCopyTextureInfo {
                            texture,
                            mip_level: 0,
                            origin: wgpu::Origin3d {
                                x: origin[0],
                                y: origin[1],
                                z: 0,
                            },
                            aspect: wgpu::TextureAspect::All,
                        },
                        self.target.as_image_copy(),
                        wgpu::Extent3d {
                            width: w,
                            height: h,
                            depth_or_array_layers: 1,
                        },
                    );
                    load = wgpu::LoadOp::Load;
                }
                None => grid_lines(grid, &mut self.grid_lines),
            }
        }
        // The HUD's panels, drawn again only when they change (normally once).
        let hud = &scene.hud;
        let copies = copy_rects(&hud.visible, w, h);
        if !copies.is_empty() {
            self.panels.update(
                &self.gpu,
                &mut self.painter,
                &hud.panels,
                (w, h),
                self.clear,
            )?;
        }
        self.painter
            .upload_shapes(&self.gpu, &[&self.grid_lines[..], &scene.shapes[..]]);
        let [scene_glyphs, hud_glyphs] = self
            .painter
            .upload_glyphs(&self.gpu, [&scene.glyphs[..], &hud.glyphs[..]]);
        {
            let mut pass = begin_pass(&mut enc, &self.target_view, load);
            self.painter.draw_shapes(&mut pass);
            self.painter.draw_glyphs(&mut pass, scene_glyphs);
        }
        self.panels.copy(&mut enc, &self.target, &copies);
        if !hud_glyphs.is_empty() {
            let mut pass = begin_pass(&mut enc, &self.target_view, wgpu::LoadOp::Load);
            self.painter.draw_glyphs(&mut pass, hud_glyphs);
        }
        self.ring.copy_in(&mut enc, &self.target, slot);
        let index = self.gpu.queue.submit([enc.finish()]);
        self.ring.submitted(slot, tag, index);
        self.gpu.take_error()?;
        let due = self.ring.due_after(slot);
        self.ring.collect(&self.gpu.device, due)
    }

    /// Waits for the frame in staging buffer `slot`, if one is pending there.
    pub fn collect(&mut self, slot: usize) -> Result<Option<FramePixels>> {
        self.ring.collect(&self.gpu.device, slot)
    }

    /// The staging buffer of the oldest frame still in flight, with its tag.
    pub(crate) fn oldest(&self) -> Option<(u64, usize)> {
        self.ring.oldest()
    }
}
