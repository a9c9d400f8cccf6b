// Text: pixel-aligned glyph quads sampling a coverage atlas (R8) rasterised on the CPU
// from the embedded font, so text looks the same on every adapter.
//
// Keep in sync with `GlyphInstance` (the instance layout and its `ATTRIBUTES`) and
// `Globals` in src/render/primitives.rs.

struct Globals {
    viewport: vec2<f32>,
    _pad: vec2<f32>,
};

@group(0) @binding(0) var<uniform> globals: Globals;
@group(0) @binding(1) var atlas: texture_2d<f32>;

struct GlyphIn {
    // Destination rectangle in pixels: x0, y0, x1, y1.
    @location(0) rect: vec4<f32>,
    // Source rectangle in atlas texels: u0, v0, u1, v1.
    @location(1) uv: vec4<f32>,
    // Linear RGBA, straight alpha.
    @location(2) color: vec4<f32>,
};

struct VsOut {
    @builtin(position) pos: vec4<f32>,
    @location(0) texel: vec2<f32>,
    @location(1) @interpolate(flat) color: vec4<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, g: GlyphIn) -> VsOut {
    let corner = vec2<f32>(f32(vi & 1u), f32(vi >> 1u));
    let px = mix(g.rect.xy, g.rect.zw, corner);
    var out: VsOut;
    out.pos = vec4<f32>(px.x / globals.viewport.x * 2.0 - 1.0, 1.0 - px.y / globals.viewport.y * 2.0, 0.0, 1.0);
    out.texel = mix(g.uv.xy, g.uv.zw, corner);
    out.color = g.color;
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    // Quads are pixel aligned and the same size as their glyph, so each fragment reads
    // exactly one texel: no filtering, no adapter-dependent interpolation.
    let t = vec2<i32>(floor(in.texel));
    let a = textureLoad(atlas, t, 0).r;
    if (a <= 0.0) {
        discard;
    }
    return vec4<f32>(in.color.rgb, in.color.a * a);
}
