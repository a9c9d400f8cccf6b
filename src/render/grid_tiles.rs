//! How a scene's metre [`MetreGrid`] is drawn: where its lines are a whole number of pixels
//! apart, as a window of one periodic tile texture (drawn once, copied into each frame);
//! otherwise, or where the adapter cannot hold the tile, as 1-px lines from
//! [`grid_lines`], the one generator of grid lines.

use wgpu::util::DeviceExt;

use super::gpu::Gpu;
use super::pipelines::FORMAT;
use super::primitives::ShapeInstance;
use super::scene::MetreGrid;
use super::style::to_srgb8;
use crate::error::Result;

/// The grid as one opaque 1-px rectangle per line within the view: columns, then rows.
pub(super) fn grid_lines(grid: &MetreGrid, out: &mut Vec<ShapeInstance>) {
    let (view, step) = (&grid.view, grid.step);
    let (lo, hi) = view.world_rect();
    let (w, h) = (view.width as f32, view.height as f32);
    let mut x = (lo.x / step).ceil() * step;
    while x <= hi.x {
        let px = view.to_px(x, 0.0).x.floor();
        out.push(ShapeInstance::fill(
            px,
            0.0,
            px + 1.0,
            h,
            grid.line_color(x),
        ));
        x += step;
    }
    let mut y = (lo.y / step).ceil() * step;
    while y <= hi.y {
        let py = view.to_px(0.0, y).y.floor();
        out.push(ShapeInstance::fill(
            0.0,
            py,
            w,
            py + 1.0,
            grid.line_color(y),
        ));
        y += step;
    }
}

/// A grid whose lines are a whole number of pixels apart, so that every frame's grid
/// is a window into one periodic texture: the renderer draws that texture once and
/// copies the window into each frame, which on a software rasteriser costs less than
/// clearing the frame, let alone drawing its lines.
#[derive(Clone, Copy, Debug, PartialEq)]
struct GridTile {
    /// Pixels between lines, and between major lines (see [`GridTile::line_at`]); the
    /// pattern repeats every `period()`.
    minor: u32,
    major: u32,
    /// The pixel column and row of world (0, 0) (lines pass through it), possibly
    /// outside the frame.
    origin: [i64; 2],
    background: [f32; 4],
    minor_color: [f32; 4],
    major_color: [f32; 4],
}

/// Longest pattern period a [`GridTile`] may have, px.
const MAX_TILE_PERIOD: u32 = 1024;

impl GridTile {
    /// The tile of `grid`, when its view's scale makes both its line spacings whole
    /// pixels (whole metres at whole pixels per metre) and the pattern is short enough.
    fn for_grid(grid: &MetreGrid) -> Option<GridTile> {
        let view = &grid.view;
        let whole = |m: f64| {
            let px = m * view.scale;
            (px >= 1.0 && (px - px.round()).abs() < 1e-9 && px <= MAX_TILE_PERIOD as f64)
                .then_some(px.round() as u32)
        };
        let tile = GridTile {
            minor: whole(grid.step)?,
            major: whole(grid.major)?,
            origin: {
                let o = view.to_px_f64(0.0, 0.0);
                [o[0].floor() as i64, o[1].floor() as i64]
            },
            background: grid.background,
            minor_color: grid.minor_color,
            major_color: grid.major_color,
        };
        (tile.period() <= MAX_TILE_PERIOD).then_some(tile)
    }

    /// Pixels after which the pattern (minor and major lines) repeats.
    fn period(&self) -> u32 {
        let gcd = |mut a: u32, mut b: u32| {
            while b != 0 {
                (a, b) = (b, a % b);
            }
            a
        };
        self.minor / gcd(self.minor, self.major) * self.major
    }

    /// Where frame pixel (0, 0) lies in a tile texture whose lines are at multiples of
    /// `minor` (majors at multiples of `major`) from its top-left corner.
    fn offset(&self) -> [u32; 2] {
        let q = self.period() as i64;
        [
            (-self.origin[0]).rem_euclid(q) as u32,
            (-self.origin[1]).rem_euclid(q) as u32,
        ]
    }

    /// Whether pixel column (or row) `u` of the tile texture is on a line: 0 off, 1
    /// minor, 2 major. Lines are every `minor` px; a line is major where it also falls
    /// on a multiple of `major` (as a 2 m grid with labels every 5 m has major lines
    /// every 10 m).
    fn line_at(&self, u: u32) -> u8 {
        if !u.is_multiple_of(self.minor) {
            0
        } else if u.is_multiple_of(self.major) {
            2
        } else {
            1
        }
    }

    /// Whether two tiles make the same texture (they may differ in origin).
    fn same_texture(&self, other: &GridTile) -> bool {
        GridTile {
            origin: [0, 0],
            ..*self
        } == GridTile {
            origin: [0, 0],
            ..*other
        }
    }

    /// The tile texture for frames `width` × `height`: that size plus one period each
    /// way, as sRGB RGBA8 rows. Rows are drawn over columns, as [`grid_lines`] does.
    fn texture(&self, width: u32, height: u32) -> (u32, u32, Vec<u8>) {
        let q = self.period();
        let (tw, th) = (width + q, height + q);
        let colors = [self.background, self.minor_color, self.major_color].map(to_srgb8);
        let mut px = Vec::with_capacity(tw as usize * th as usize * 4);
        for v in 0..th {
            let row = self.line_at(v);
            for u in 0..tw {
                let c = if row > 0 { row } else { self.line_at(u) };
                px.extend_from_slice(&colors[c as usize]);
            }
        }
        (tw, th, px)
    }
}

/// A lane's tile texture: that of the last grid drawn as a tile, or `None` where the
/// adapter cannot hold it.
#[derive(Default)]
pub(super) struct TileCache {
    last: Option<(GridTile, Option<wgpu::Texture>)>,
}

/// A frame-sized window of a tile texture, from texel `origin`: the grid of one frame.
pub(super) struct TileWindow<'a> {
    pub texture: &'a wgpu::Texture,
    pub origin: [u32; 2],
}

impl TileCache {
    /// The window of a tile texture that is `grid` in frames `width` × `height` (the
    /// texture made first if the grid needs another), or `None`: draw [`grid_lines`].
    pub(super) fn window(
        &mut self,
        gpu: &Gpu,
        grid: &MetreGrid,
        width: u32,
        height: u32,
    ) -> Result<Option<TileWindow<'_>>> {
        let Some(tile) = GridTile::for_grid(grid) else {
            return Ok(None);
        };
        if !self
            .last
            .as_ref()
            .is_some_and(|(t, _)| t.same_texture(&tile))
        {
            self.last = Some((tile, tile_texture(gpu, &tile, width, height)?));
        }
        Ok(self
            .last
            .as_ref()
            .and_then(|(_, t)| t.as_ref())
            .map(|texture| TileWindow {
                texture,
                origin: tile.offset(),
            }))
    }
}

/// The texture of a grid tile, or `None` where it exceeds the adapter's limit.
fn tile_texture(
    gpu: &Gpu,
    tile: &GridTile,
    width: u32,
    height: u32,
) -> Result<Option<wgpu::Texture>> {
    let (tw, th, pixels) = tile.texture(width, height);
    let max = gpu.device.limits().max_texture_dimension_2d;
    if tw > max || th > max {
        return Ok(None);
    }
    let texture = gpu.scoped("creating the grid texture", |device| {
        device.create_texture_with_data(
            &gpu.queue,
            &wgpu::TextureDescriptor {
                label: Some("grid tile"),
                size: wgpu::Extent3d {
                    width: tw,
                    height: th,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: FORMAT,
                usage: wgpu::TextureUsages::COPY_SRC | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            },
            wgpu::util::TextureDataOrder::LayerMajor,
            &pixels,
        )
    })?;
    Ok(Some(texture))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::camera::View;
    use crate::render::style::Style;
    use glam::DVec2;

    /// A grid with lines every `step` m, majors every `major` m, at `scale` px/m, whose
    /// world (0, 0) lies a quarter pixel into pixel `origin`.
    fn grid(scale: f64, step: f64, major: f64, (w, h): (u32, u32), origin: [i64; 2]) -> MetreGrid {
        let st = Style::default();
        let at = |o: i64, half: u32| (o as f64 + 0.25 - half as f64 / 2.0) / scale;
        MetreGrid {
            view: View {
                center: DVec2::new(-at(origin[0], w), at(origin[1], h)),
                scale,
                width: w,
                height: h,
            },
            step,
            major,
            background: st.background,
            minor_color: st.grid_minor,
            major_color: st.grid_major,
        }
    }

    #[test]
    fn the_grid_tile_window_is_the_grid_drawn_as_lines() {
        let st = Style::default();
        let (w, h) = (200u32, 120u32);
        for origin in [[-37i64, 413i64], [0, 0], [199, -1], [1013, 57]] {
            // 1 m lines, majors every 5 m, at 20 px/m: every 20 px, majors every 100.
            let g = grid(20.0, 1.0, 5.0, (w, h), origin);
            let tile = GridTile::for_grid(&g).expect("whole pixels");
            assert_eq!(tile.origin, origin);
            assert_eq!(tile.period(), 100);
            // The lines, rasterised by hand in drawing order (columns, then rows).
            let mut want = vec![to_srgb8(st.background); (w * h) as usize];
            let mut lines = Vec::new();
            grid_lines(&g, &mut lines);
            assert!(lines.len() >= 10 + 6 - 2, "{} lines", lines.len());
            for l in lines {
                let [x0, y0, x1, y1] = l.bbox.map(|v| v as u32);
                for y in y0..y1.min(h) {
                    for x in x0..x1.min(w) {
                        want[(y * w + x) as usize] = to_srgb8(l.color);
                    }
                }
            }
            let (tw, th, px) = tile.texture(w, h);
            let [ox, oy] = tile.offset();
            assert!(ox + w <= tw && oy + h <= th);
            for y in 0..h {
                for x in 0..w {
                    let i = (((oy + y) * tw + ox + x) * 4) as usize;
                    assert_eq!(
                        px[i..i + 4],
                        want[(y * w + x) as usize],
                        "pixel ({x}, {y}) with world (0, 0) at {origin:?}"
                    );
                }
            }
            // World (0, 0) is on a major line both ways.
            let o = [origin[0].rem_euclid(100), origin[1].rem_euclid(100)];
            let at = |x: i64, y: i64| want[(y * w as i64 + x) as usize];
            if o[0] < w as i64 && o[1] < h as i64 {
                assert_eq!(at(o[0], o[1]), to_srgb8(st.grid_major));
            }
        }
    }

    #[test]
    fn the_grid_is_a_tile_only_at_whole_pixels_per_metre() {
        let g = |scale: f64, major: f64| grid(scale, 1.0, major, (640, 360), [320, 180]);
        assert!(GridTile::for_grid(&g(40.0, 2.0)).is_some());
        assert!(GridTile::for_grid(&g(40.5, 2.0)).is_none());
        // A pattern longer than the limit is drawn as lines.
        assert!(GridTile::for_grid(&g(300.0, 5.0)).is_none());
    }
}
