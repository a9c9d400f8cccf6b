//! The HUD's static panels ([`StaticLayer`]) in a frame-sized texture of each lane,
//! drawn again only when they change, and copied into each frame where they show: a
//! copy costs far less than shading the same pixels again on a software rasteriser.

use super::gpu::Gpu;
use super::pipelines::{begin_pass, draw_target, Painter};
use super::scene::StaticLayer;
use crate::error::Result;

/// The panels' texture (created on first use) and what was last drawn into it.
#[derive(Default)]
pub(super) struct PanelCache {
    texture: Option<(wgpu::Texture, wgpu::TextureView)>,
    drawn: Option<StaticLayer>,
}

/// Whole-pixel rectangles x0, y0, x1, y1 of a frame `width` × `height` for `visible`
/// (rounded, clipped to the frame; empty ones dropped): the pixels whose centres they
/// hold.
pub(super) fn copy_rects(visible: &[[f32; 4]], width: u32, height: u32) -> Vec<[u32; 4]> {
    let (w, h) = (width as f32, height as f32);
    let clip = |v: f32, max: f32| v.round().clamp(0.0, max) as u32;
    visible
        .iter()
        .map(|r| [clip(r[0], w), clip(r[1], h), clip(r[2], w), clip(r[3], h)])
        .filter(|r| r[2] > r[0] && r[3] > r[1])
        .collect()
}

impl PanelCache {
    /// Makes the texture hold `panels` over `clear`, drawing them (as a submission of
    /// its own, ahead of the frame's) unless it already does.
    pub(super) fn update(
        &mut self,
        gpu: &Gpu,
        painter: &mut Painter,
        panels: &StaticLayer,
        (width, height): (u32, u32),
        clear: wgpu::Color,
    ) -> Result<()> {
        if self.drawn.as_ref() == Some(panels) {
            return Ok(());
        }
        if self.texture.is_none() {
            let texture = gpu.scoped("creating the HUD texture", |device| {
                draw_target(
                    device,
                    "hud",
                    (width, height),
                    wgpu::TextureUsages::COPY_SRC,
                )
            })?;
            let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
            self.texture = Some((texture, view));
        }
        painter.upload_shapes(gpu, &[&panels.shapes[..]]);
        let [glyphs] = painter.upload_glyphs(gpu, [&panels.glyphs[..]]);
        let mut enc = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("hud") });
        if let Some((_, view)) = &self.texture {
            let mut pass = begin_pass(&mut enc, view, wgpu::LoadOp::Clear(clear));
            painter.draw_shapes(&mut pass);
            painter.draw_glyphs(&mut pass, glyphs);
        }
        gpu.queue.submit([enc.finish()]);
        self.drawn = Some(panels.clone());
        gpu.take_error()
    }

    /// Records the copies of `rects` (see [`copy_rects`]) from the texture into the same
    /// place of `target`.
    pub(super) fn copy(
        &self,
        enc: &mut wgpu::CommandEncoder,
        target: &wgpu::Texture,
        rects: &[[u32; 4]],
    ) {
        let Some((texture, _)) = &self.texture else {
            return;
        };
        for &[x0, y0, x1, y1] in rects {
            let at = wgpu::Origin3d { x: x0, y: y0, z: 0 };
            enc.copy_texture_to_texture(
                wgpu::TexelCopyTextureInfo {
                    texture,
                    mip_level: 0,
                    origin: at,
                    aspect: wgpu::TextureAspect::All,
                },
                wgpu::TexelCopyTextureInfo {
                    texture: target,
                    mip_level: 0,
                    origin: at,
                    aspect: wgpu::TextureAspect::All,
                },
                wgpu::Extent3d {
                    width: x1 - x0,
                    height: y1 - y0,
                    depth_or_array_layers: 1,
                },
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn copies_are_whole_pixels_inside_the_frame() {
        let r = copy_rects(
            &[
                [10.4, 10.6, 99.5, 40.0],
                [-5.0, 100.0, 700.0, 400.0],
                [50.0, 50.0, 50.3, 80.0],
            ],
            640,
            360,
        );
        assert_eq!(r, vec![[10, 11, 100, 40], [0, 100, 640, 360]]);
    }
}
