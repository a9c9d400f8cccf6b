// Instanced SDF primitives with analytic anti-aliasing, in pixel space (y down).
//
// One pipeline per kind of primitive, all from this module: each vertex entry point
// builds tight covering geometry for its kind (a box, an oriented quad along a segment,
// a strip around a large ring or over a sector) so a software rasteriser
// shades few wasted pixels,
// and each fragment entry point evaluates one signed distance and turns it into coverage
// over one pixel.
//
// Keep in sync with `ShapeGpu` (the instance layout and its vertex attributes), `Kind`
// (entry points, strip vertex counts) and `Globals` in src/render/primitives.rs.

struct Globals {
    // Target size in pixels.
    viewport: vec2<f32>,
    _pad: vec2<f32>,
};

@group(0) @binding(0) var<uniform> globals: Globals;

// One instance: `ShapeGpu` in src/render/primitives.rs, field for field, and
// `ShapeGpu::ATTRIBUTES` there (keep in sync). The kind of shape is not here: each kind
// has a pipeline of its own.
struct ShapeIn {
    // Pixel bounding box: x0, y0, x1, y1 (used by the box-shaped kinds).
    @location(0) bbox: vec4<f32>,
    // Kind-specific parameters (see src/render/primitives.rs).
    @location(1) p: vec4<f32>,
    @location(2) q: vec4<f32>,
    // Linear RGBA, straight alpha.
    @location(3) color: vec4<f32>,
};

struct VsOut {
    @builtin(position) pos: vec4<f32>,
    @location(0) px: vec2<f32>,
    @location(1) @interpolate(flat) p: vec4<f32>,
    @location(2) @interpolate(flat) q: vec4<f32>,
    @location(3) @interpolate(flat) color: vec4<f32>,
};

const TAU: f32 = 6.283185307179586;
const PI: f32 = 3.141592653589793;
// Anti-aliasing margin of the covering geometry, px.
const AA: f32 = 1.5;
// Segments of the ring and sector strips (vertex counts 2 × (N + 1) in primitives.rs).
const RING_SEGMENTS: u32 = 48u;
const SECTOR_SEGMENTS: u32 = 4u;

fn out_at(px: vec2<f32>, inst: ShapeIn) -> VsOut {
    var out: VsOut;
    out.pos = vec4<f32>(px.x / globals.viewport.x * 2.0 - 1.0, 1.0 - px.y / globals.viewport.y * 2.0, 0.0, 1.0);
    out.px = px;
    out.p = inst.p;
    out.q = inst.q;
    out.color = inst.color;
    return out;
}

fn cross2(a: vec2<f32>, b: vec2<f32>) -> f32 {
    return a.x * b.y - a.y * b.x;
}

fn coverage(d: f32, color: vec4<f32>) -> vec4<f32> {
    // One pixel of analytic anti-aliasing.
    let c = clamp(0.5 - d, 0.0, 1.0);
    if (c <= 0.0) {
        discard;
    }
    return vec4<f32>(color.rgb, color.a * c);
}

// ---- covering geometry ----

// The bounding box as a 4-vertex strip: discs, triangles, rectangles.
@vertex
fn vs_box(@builtin(vertex_index) vi: u32, inst: ShapeIn) -> VsOut {
    let corner = vec2<f32>(f32(vi & 1u), f32(vi >> 1u));
    return out_at(mix(inst.bbox.xy, inst.bbox.zw, corner), inst);
}

// An oriented quad along segment p.xy → p.zw, half width q.x, extended by q.y at the
// ends (the cap radius for capsules, 0 for flat-ended segments), plus AA.
@vertex
fn vs_line(@builtin(vertex_index) vi: u32, inst: ShapeIn) -> VsOut {
    let a = inst.p.xy;
    let b = inst.p.zw;
    let d = b - a;
    let len = length(d);
    var u = vec2<f32>(1.0, 0.0);
    if (len > 1e-6) {
        u = d / len;
    }
    let n = vec2<f32>(-u.y, u.x);
    let ext = inst.q.y + AA;
    let hw = inst.q.x + AA;
    let along = select(-ext, len + ext, (vi & 1u) == 1u);
    let across = select(-hw, hw, (vi >> 1u) == 1u);
    return out_at(a + u * along + n * across, inst);
}

// A strip around a ring: p = centre, radius, half width.
@vertex
fn vs_ring(@builtin(vertex_index) vi: u32, inst: ShapeIn) -> VsOut {
    let seg = vi / 2u;
    let outer = (vi & 1u) == 1u;
    let a = f32(seg % RING_SEGMENTS) / f32(RING_SEGMENTS) * TAU;
    let r_in = max(inst.p.z - inst.p.w - AA, 0.0);
    // The outer polygon circumscribes the outer circle.
    let r_out = (inst.p.z + inst.p.w + AA) / cos(PI / f32(RING_SEGMENTS));
    let r = select(r_in, r_out, outer);
    return out_at(inst.p.xy + vec2<f32>(cos(a), sin(a)) * r, inst);
}

// A strip over an annular sector: p = centre, inner, outer radius; q = unit direction,
// (cos, sin) of the half angle.
@vertex
fn vs_sector(@builtin(vertex_index) vi: u32, inst: ShapeIn) -> VsOut {
    let seg = vi / 2u;
    let outer = (vi & 1u) == 1u;
    let half = atan2(inst.q.w, inst.q.z);
    let r_out_aa = inst.p.w + AA;
    // Widen the angle by the AA margin at the rim, but never past a full turn (a seam
    // would blend twice).
    let spread = min(half + AA / max(r_out_aa, 1.0), PI);
    let step = 2.0 * spread / f32(SECTOR_SEGMENTS);
    let base = atan2(inst.q.y, inst.q.x) - spread;
    let a = base + f32(seg) * step;
    let r_in = max(inst.p.z - AA, 0.0);
    let r_out = r_out_aa / cos(0.5 * step);
    let r = select(r_in, r_out, outer);
    return out_at(inst.p.xy + vec2<f32>(cos(a), sin(a)) * r, inst);
}

// ---- signed distances ----

@fragment
fn fs_disc(in: VsOut) -> @location(0) vec4<f32> {
    // p: centre, radius.
    return coverage(length(in.px - in.p.xy) - in.p.z, in.color);
}

@fragment
fn fs_ring(in: VsOut) -> @location(0) vec4<f32> {
    // p: centre, radius, half width.
    return coverage(abs(length(in.px - in.p.xy) - in.p.z) - in.p.w, in.color);
}

@fragment
fn fs_dashed_ring(in: VsOut) -> @location(0) vec4<f32> {
    // p: centre, radius, half width; q: dash count, duty (0–1), phase (turns).
    let rel = in.px - in.p.xy;
    let d_ring = abs(length(rel) - in.p.z) - in.p.w;
    let turns = atan2(rel.y, rel.x) / TAU;
    // Offset from the nearest dash centre, in dash periods.
    var g = turns * in.q.x + in.q.z - 0.5 * in.q.y;
    g = g - floor(g + 0.5);
    let period_px = TAU * in.p.z / in.q.x;
    let d_dash = (abs(g) - 0.5 * in.q.y) * period_px;
    return coverage(max(d_ring, d_dash), in.color);
}

@fragment
fn fs_capsule(in: VsOut) -> @location(0) vec4<f32> {
    // p: a, b; q.x: half width. Round caps.
    let pa = in.px - in.p.xy;
    let ba = in.p.zw - in.p.xy;
    let h = clamp(dot(pa, ba) / max(dot(ba, ba), 1e-12), 0.0, 1.0);
    return coverage(length(pa - ba * h) - in.q.x, in.color);
}

@fragment
fn fs_segment(in: VsOut) -> @location(0) vec4<f32> {
    // p: a, b; q.x: half width. Flat (butt) ends, for polylines such as trails.
    let ba = in.p.zw - in.p.xy;
    let len = max(length(ba), 1e-6);
    let u = ba / len;
    let rel = in.px - in.p.xy;
    let along = dot(rel, u);
    let across = abs(cross2(u, rel));
    return coverage(max(across - in.q.x, max(-along, along - len)), in.color);
}

@fragment
fn fs_sector(in: VsOut) -> @location(0) vec4<f32> {
    let rel = in.px - in.p.xy;
    let r = length(rel);
    let d_ann = max(r - in.p.w, in.p.z - r);
    let dir = in.q.xy;
    let c = in.q.zw;
    var d_wedge = -1e9; // a full circle
    if (c.x > -0.9999) {
        // Into the sector's frame (direction along +x), folded to the upper half; the
        // signed distance to the wedge edge, negative inside.
        let loc = vec2<f32>(dot(rel, dir), abs(cross2(dir, rel)));
        let edge = loc - c * max(dot(loc, c), 0.0);
        d_wedge = select(-length(edge), length(edge), cross2(c, loc) > 0.0);
    }
    return coverage(max(d_ann, d_wedge), in.color);
}

// Signed distance to triangle (a, b, c), negative inside (after Inigo Quilez).
fn sd_triangle(x: vec2<f32>, a: vec2<f32>, b: vec2<f32>, c: vec2<f32>) -> f32 {
    let e0 = b - a; let e1 = c - b; let e2 = a - c;
    let v0 = x - a; let v1 = x - b; let v2 = x - c;
    let pq0 = v0 - e0 * clamp(dot(v0, e0) / dot(e0, e0), 0.0, 1.0);
    let pq1 = v1 - e1 * clamp(dot(v1, e1) / dot(e1, e1), 0.0, 1.0);
    let pq2 = v2 - e2 * clamp(dot(v2, e2) / dot(e2, e2), 0.0, 1.0);
    let s = sign(cross2(e0, e2));
    let d0 = vec2<f32>(dot(pq0, pq0), s * cross2(v0, e0));
    let d1 = vec2<f32>(dot(pq1, pq1), s * cross2(v1, e1));
    let d2 = vec2<f32>(dot(pq2, pq2), s * cross2(v2, e2));
    let d = min(min(d0, d1), d2);
    return -sqrt(d.x) * sign(d.y);
}

@fragment
fn fs_triangle(in: VsOut) -> @location(0) vec4<f32> {
    // p: a, b; q: c.
    return coverage(sd_triangle(in.px, in.p.xy, in.p.zw, in.q.xy), in.color);
}

@fragment
fn fs_solid(in: VsOut) -> @location(0) vec4<f32> {
    // p: a, b; q: c. Hard edges grown by half a pixel (tessellated fills: neighbouring
    // triangles overlap instead of leaving anti-aliased seams).
    if (sd_triangle(in.px, in.p.xy, in.p.zw, in.q.xy) > 0.5) {
        discard;
    }
    return in.color;
}

@fragment
fn fs_flat(in: VsOut) -> @location(0) vec4<f32> {
    // Opaque pixel-aligned rectangles (grid lines, HUD panels): no anti-aliasing,
    // and drawn without blending.
    return vec4<f32>(in.color.rgb, 1.0);
}
