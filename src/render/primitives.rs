//! The instance types a scene is made of ([`ShapeInstance`], [`GlyphInstance`]) and what
//! the GPU reads: `#[repr(C)]` Pod twins of the WGSL structs (`ShapeGpu`,
//! [`GlyphInstance`], `Globals`).
//!
//! Keep in sync with shaders/shapes.wgsl (`Globals`, `ShapeIn`) and shaders/text.wgsl
//! (`GlyphIn`). All coordinates are pixels, y down, origin at the top-left corner.

use bytemuck::{Pod, Zeroable};
use glam::Vec2;

/// Uniforms shared by both pipelines.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub(crate) struct Globals {
    pub viewport: [f32; 2],
    pub _pad: [f32; 2],
}

/// What a [`ShapeInstance`] draws: one pipeline each, indexed by the number. The
/// renderer batches runs of one kind into one draw; the shaders never see the kind
/// (each pipeline has its own entry points).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[repr(u32)]
pub enum Kind {
    /// A filled disc (robot bodies).
    Disc = 0,
    /// A ring drawn as a 96-triangle strip, for rings 40 px across or more (slots, disc
    /// obstacles' outlines); smaller ones are [`Kind::SmallRing`].
    Ring = 1,
    /// A line segment with round caps (edges, target crosses, outlines).
    Capsule = 2,
    /// An annular sector (sensor sectors).
    Sector = 3,
    /// An anti-aliased triangle (heading arrows).
    Triangle = 4,
    /// A dashed ring (a disc obstacle's stand-off outline).
    DashedRing = 5,
    /// A line segment with flat ends (trails).
    Segment = 6,
    /// An opaque pixel-aligned rectangle, drawn without blending (grid lines, HUD
    /// panels).
    Fill = 7,
    /// A ring small enough that its bounding box beats the 96-triangle strip.
    SmallRing = 8,
    /// A triangle with hard edges grown by half a pixel, for tessellated fills: the
    /// triangles of one polygon share edges, which anti-aliased triangles would show as
    /// seams; the polygon's outline stroke covers its outer edge.
    Solid = 9,
}

impl Kind {
    /// Every kind, in pipeline-index order.
    pub const ALL: [Kind; 10] = [
        Kind::Disc,
        Kind::Ring,
        Kind::Capsule,
        Kind::Sector,
        Kind::Triangle,
        Kind::DashedRing,
        Kind::Segment,
        Kind::Fill,
        Kind::SmallRing,
        Kind::Solid,
    ];

    /// Vertex and fragment entry points in shapes.wgsl.
    pub fn entry_points(self) -> (&'static str, &'static str) {
        match self {
            Kind::Disc => ("vs_box", "fs_disc"),
            Kind::Ring => ("vs_ring", "fs_ring"),
            Kind::Capsule => ("vs_line", "fs_capsule"),
            Kind::Sector => ("vs_sector", "fs_sector"),
            Kind::Triangle => ("vs_box", "fs_triangle"),
            Kind::DashedRing => ("vs_ring", "fs_dashed_ring"),
            Kind::Segment => ("vs_line", "fs_segment"),
            Kind::Fill => ("vs_box", "fs_flat"),
            Kind::SmallRing => ("vs_box", "fs_ring"),
            Kind::Solid => ("vs_box", "fs_solid"),
        }
    }

    /// Whether the kind blends over what is below. The opaque kinds overwrite: on a
    /// software rasteriser with an sRGB target, blending (read, decode, mix, encode)
    /// costs as much as the rest of the pixel.
    pub(crate) fn blends(self) -> bool {
        self != Kind::Fill
    }

    /// Vertices of the covering strip: keep in sync with RING_SEGMENTS and
    /// SECTOR_SEGMENTS in shapes.wgsl.
    pub(crate) fn vertex_count(self) -> u32 {
        match self {
            Kind::Ring | Kind::DashedRing => 2 * (48 + 1),
            Kind::Sector => 2 * (4 + 1),
            _ => 4,
        }
    }
}

/// One SDF primitive: what it is ([`Kind`], which picks the pipeline) and its
/// parameters, which the shaders read as `ShapeGpu`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShapeInstance {
    /// Pixel bounding box x0, y0, x1, y1 (already inflated for anti-aliasing).
    pub bbox: [f32; 4],
    /// Kind-specific parameters, px: centre x, y, then radius and half stroke width
    /// (discs, rings) or inner and outer radius (sectors); or the ends a, b (lines) or
    /// vertices a, b (triangles); zero for fills.
    pub p: [f32; 4],
    /// More kind-specific parameters: half width and end cap (lines), dash count and duty
    /// (dashed rings), the third vertex (triangles), or the direction and cos, sin of the
    /// half angle (sectors); unused (zero) otherwise.
    pub q: [f32; 4],
    /// Linear RGBA, straight alpha.
    pub color: [f32; 4],
    kind: Kind,
}

/// What the shaders read of a [`ShapeInstance`]: the instance buffer's layout.
///
/// Keep in sync with `ShapeIn` in shaders/shapes.wgsl and with [`ShapeGpu::ATTRIBUTES`]
/// (one vertex attribute per field, locations in field order).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub(crate) struct ShapeGpu {
    pub bbox: [f32; 4],
    pub p: [f32; 4],
    pub q: [f32; 4],
    pub color: [f32; 4],
}

impl ShapeGpu {
    /// The vertex attributes of the fields, `@location(0)` to `@location(3)` of `ShapeIn`.
    pub(crate) const ATTRIBUTES: [wgpu::VertexAttribute; 4] =
        wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4, 2 => Float32x4, 3 => Float32x4];
}

impl From<&ShapeInstance> for ShapeGpu {
    fn from(s: &ShapeInstance) -> ShapeGpu {
        ShapeGpu {
            bbox: s.bbox,
            p: s.p,
            q: s.q,
            color: s.color,
        }
    }
}

/// Anti-aliasing margin added to every bounding box, px.
const AA: f32 = 1.5;

impl ShapeInstance {
    fn new(kind: Kind, bbox: [f32; 4], p: [f32; 4], q: [f32; 4], color: [f32; 4]) -> Self {
        ShapeInstance {
            bbox: [bbox[0] - AA, bbox[1] - AA, bbox[2] + AA, bbox[3] + AA],
            p,
            q,
            color,
            kind,
        }
    }

    /// What it draws (the pipeline it needs).
    pub fn kind(&self) -> Kind {
        self.kind
    }

    /// A filled disc of radius `r` (px) centred at `c`.
    pub fn disc(c: Vec2, r: f32, color: [f32; 4]) -> Self {
        Self::new(
            Kind::Disc,
            [c.x - r, c.y - r, c.x + r, c.y + r],
            [c.x, c.y, r, 0.0],
            [0.0; 4],
            color,
        )
    }

    /// A ring of radius `r` and stroke `width` (px) centred at `c`.
    pub fn ring(c: Vec2, r: f32, width: f32, color: [f32; 4]) -> Self {
        let o = r + width / 2.0;
        // Below ~40 px across, the box shades fewer pixels than the strip costs triangles.
        let kind = if o < 20.0 {
            Kind::SmallRing
        } else {
            Kind::Ring
        };
        Self::new(
            kind,
            [c.x - o, c.y - o, c.x + o, c.y + o],
            [c.x, c.y, r, width / 2.0],
            [0.0; 4],
            color,
        )
    }

    pub(crate) fn dashed_ring(
        c: Vec2,
        r: f32,
        width: f32,
        dashes: f32,
        duty: f32,
        color: [f32; 4],
    ) -> Self {
        let o = r + width / 2.0;
        Self::new(
            Kind::DashedRing,
            [c.x - o, c.y - o, c.x + o, c.y + o],
            [c.x, c.y, r, width / 2.0],
            [dashes.max(1.0), duty, 0.0, 0.0],
            color,
        )
    }

    /// A line segment of the given width with round caps.
    pub(crate) fn capsule(a: Vec2, b: Vec2, width: f32, color: [f32; 4]) -> Self {
        Self::line(Kind::Capsule, a, b, width / 2.0, width / 2.0, color)
    }

    /// A line segment with flat ends (for polylines such as trails).
    pub fn segment(a: Vec2, b: Vec2, width: f32, color: [f32; 4]) -> Self {
        Self::line(Kind::Segment, a, b, width / 2.0, 0.0, color)
    }

    /// A segment a → b of half width `h`, extended by `cap` at both ends (q.y, read by
    /// vs_line).
    fn line(kind: Kind, a: Vec2, b: Vec2, h: f32, cap: f32, color: [f32; 4]) -> Self {
        Self::new(
            kind,
            [
                a.x.min(b.x) - h,
                a.y.min(b.y) - h,
                a.x.max(b.x) + h,
                a.y.max(b.y) + h,
            ],
            [a.x, a.y, b.x, b.y],
            [h, cap, 0.0, 0.0],
            color,
        )
    }

    /// An annular sector around unit direction `dir` (pixel space) with half angle
    /// `half` (radians, ≤ π), between radii `r_in` and `r_out`.
    pub fn sector(c: Vec2, r_in: f32, r_out: f32, dir: Vec2, half: f32, color: [f32; 4]) -> Self {
        Self::new(
            Kind::Sector,
            [c.x - r_out, c.y - r_out, c.x + r_out, c.y + r_out],
            [c.x, c.y, r_in, r_out],
            [dir.x, dir.y, half.cos(), half.sin()],
            color,
        )
    }

    pub(crate) fn triangle(a: Vec2, b: Vec2, c: Vec2, color: [f32; 4]) -> Self {
        Self::new(
            Kind::Triangle,
            [
                a.x.min(b.x).min(c.x),
                a.y.min(b.y).min(c.y),
                a.x.max(b.x).max(c.x),
                a.y.max(b.y).max(c.y),
            ],
            [a.x, a.y, b.x, b.y],
            [c.x, c.y, 0.0, 0.0],
            color,
        )
    }

    /// A hard-edged triangle (see [`Kind::Solid`]).
    pub(crate) fn solid(a: Vec2, b: Vec2, c: Vec2, color: [f32; 4]) -> Self {
        let mut t = Self::triangle(a, b, c, color);
        t.kind = Kind::Solid;
        t
    }

    /// An opaque rectangle snapped to whole pixels, no AA margin; alpha is ignored.
    pub fn fill(x0: f32, y0: f32, x1: f32, y1: f32, color: [f32; 4]) -> Self {
        ShapeInstance {
            bbox: [x0.round(), y0.round(), x1.round(), y1.round()],
            p: [0.0; 4],
            q: [0.0; 4],
            color,
            kind: Kind::Fill,
        }
    }
}

/// One glyph quad. Layout mirrors `GlyphIn` in text.wgsl, and its fields match
/// `GlyphInstance::ATTRIBUTES`: keep the three in sync.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct GlyphInstance {
    /// Destination rectangle x0, y0, x1, y1 in pixels (integers).
    pub rect: [f32; 4],
    /// Source rectangle in atlas texels.
    pub uv: [f32; 4],
    /// Linear RGBA, straight alpha.
    pub color: [f32; 4],
}

impl GlyphInstance {
    /// The vertex attributes of the fields, `@location(0)` to `@location(2)` of `GlyphIn`.
    pub(crate) const ATTRIBUTES: [wgpu::VertexAttribute; 3] =
        wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4, 2 => Float32x4];
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layouts_match_the_wgsl_strides() {
        // ShapeIn: 4 × vec4<f32>; GlyphIn: 3 × vec4<f32>; one attribute per vec4.
        assert_eq!(size_of::<ShapeGpu>(), 64);
        assert_eq!(ShapeGpu::ATTRIBUTES.len() * 16, 64);
        assert_eq!(size_of::<GlyphInstance>(), 48);
        assert_eq!(GlyphInstance::ATTRIBUTES.len() * 16, 48);
        assert_eq!(size_of::<Globals>(), 16);
    }

    #[test]
    fn bounding_boxes_cover_the_shape_plus_aa() {
        let d = ShapeInstance::disc(Vec2::new(10.0, 20.0), 5.0, [1.0; 4]);
        assert_eq!(d.bbox, [3.5, 13.5, 16.5, 26.5]);
        let c = ShapeInstance::capsule(Vec2::ZERO, Vec2::new(10.0, -4.0), 2.0, [1.0; 4]);
        assert_eq!(c.bbox, [-2.5, -6.5, 12.5, 2.5]);
    }
}
