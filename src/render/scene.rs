//! Scene building: a [`Frame`] + style + view → instance arrays, back to front. Pure CPU
//! code, unit-tested without a GPU; the GPU layer only executes what this produces.

use std::collections::VecDeque;

use super::camera::View;
use super::primitives::{GlyphInstance, ShapeInstance};
use super::settings::{Layer, LayerSet, SensorFill};
use super::style::{to_srgb8, Style};
use super::text::Atlas;
use crate::frame::{Frame, Mode};
use crate::geometry::V2;

/// Above this many robots the scene switches to level of detail.
pub const LOD_ROBOTS: usize = 2000;
/// Most communication edges drawn in level-of-detail mode.
pub const EDGE_BUDGET: usize = 20_000;

/// Text shown in the HUD besides what the frame carries.
#[derive(Clone, Debug)]
pub struct HudInfo<'a> {
    pub scenario: &'a str,
    /// Frame number and the last frame number of the run.
    pub frame: usize,
    pub last_frame: usize,
}

/// Past robot positions at frame times, for the fading trails.
#[derive(Clone, Debug, Default)]
pub struct Trails {
    /// Newest last; each entry holds every robot's (x, y).
    history: VecDeque<Vec<[f64; 2]>>,
    capacity: usize,
}

impl Trails {
    /// Keeps `seconds` of history at `fps` frames per second.
    pub fn new(seconds: f64, fps: f64) -> Trails {
        Trails {
            history: VecDeque::new(),
            capacity: (seconds * fps).round() as usize + 1,
        }
    }
    pub fn push(&mut self, frame: &Frame) {
        if self.capacity <= 1 {
            return;
        }
        let mut entry = if self.history.len() == self.capacity {
            self.history.pop_front().unwrap_or_default()
        } else {
            Vec::new()
        };
        entry.clear();
        entry.extend(frame.robots.iter().map(|r| [r.x, r.y]));
        self.history.push_back(entry);
    }
    pub fn len(&self) -> usize {
        self.history.len()
    }
    pub fn is_empty(&self) -> bool {
        self.history.is_empty()
    }
}

/// Everything one frame draws.
#[derive(Clone, Debug, Default)]
pub struct Scene {
    /// What the frame starts from, under every shape.
    pub backdrop: Backdrop,
    pub shapes: Vec<ShapeInstance>,
    pub glyphs: Vec<GlyphInstance>,
    /// Over all of that: the HUD.
    pub hud: HudLayer,
    /// How many shapes each layer produced, indexed by [`Layer`] (the HUD's are its
    /// fixed shapes); see [`Scene::count`].
    layer_counts: [usize; 9],
}

impl Scene {
    /// How many shapes `layer` produced.
    pub fn count(&self, layer: Layer) -> usize {
        self.layer_counts[layer as usize]
    }
}

/// Everything [`build`] draws from.
pub struct Inputs<'a> {
    pub frame: &'a Frame,
    pub view: &'a View,
    pub trails: &'a Trails,
    pub layers: LayerSet,
    pub style: &'a Style,
    pub atlas: &'a Atlas,
    pub hud: &'a HudInfo<'a>,
}

/// The HUD, drawn over the scene in two parts: opaque panels with everything that
/// stays the same from frame to frame (the legend with its samples and labels) are
/// drawn once into a frame-sized texture, and rectangles of it are copied into each
/// frame; the status text is drawn over them. A copy costs far less than shading the
/// same pixels again on a software rasteriser.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HudLayer {
    /// Drawn into the fixed texture (again only when they change).
    pub fixed_shapes: Vec<ShapeInstance>,
    pub fixed_glyphs: Vec<GlyphInstance>,
    /// Rectangles of the fixed texture copied into the frame at the same place: x0, y0,
    /// x1, y1 in whole pixels inside the frame.
    pub copies: Vec<[u32; 4]>,
    /// Text drawn over the copies.
    pub glyphs: Vec<GlyphInstance>,
}

impl HudLayer {
    fn clear(&mut self) {
        self.fixed_shapes.clear();
        self.fixed_glyphs.clear();
        self.copies.clear();
        self.glyphs.clear();
    }

    /// Copies `r` (x0, y0, x1, y1, rounded to whole pixels and clipped to the frame).
    fn copy(&mut self, r: [f32; 4], width: f32, height: f32) {
        let clip = |v: f32, max: f32| v.round().clamp(0.0, max) as u32;
        let r = [
            clip(r[0], width),
            clip(r[1], height),
            clip(r[2], width),
            clip(r[3], height),
        ];
        if r[2] > r[0] && r[3] > r[1] {
            self.copies.push(r);
        }
    }
}

/// What a frame starts from.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Backdrop {
    /// The background colour (a grid, if any, is among the shapes).
    #[default]
    Clear,
    /// The background with a metre grid, copied from a cached texture.
    Grid(GridTile),
}

/// A metre grid whose lines are a whole number of pixels apart, so that every frame's
/// grid is a window into one periodic texture: the renderer draws that texture once and
/// copies the window into each frame, which on a software rasteriser costs less than
/// clearing the frame, let alone drawing its lines.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridTile {
    /// Pixels between lines, and between labels (see [`GridTile::line_at`]); the
    /// pattern repeats every `period()`.
    pub minor: u32,
    pub major: u32,
    /// The pixel column and row of world (0, 0) (lines pass through it), possibly
    /// outside the frame.
    pub origin: [i64; 2],
    pub background: [f32; 4],
    pub minor_color: [f32; 4],
    pub major_color: [f32; 4],
}

/// Longest pattern period a [`GridTile`] may have, px.
const MAX_TILE_PERIOD: u32 = 1024;

impl GridTile {
    /// The tile for a grid with lines every `step` m and major lines every `major` m
    /// (both whole metres), when the view's scale makes both whole pixels.
    fn for_view(view: &View, step: f64, major: f64, style: &Style) -> Option<GridTile> {
        let whole = |m: f64| {
            let px = m * view.scale;
            (px >= 1.0 && (px - px.round()).abs() < 1e-9 && px <= MAX_TILE_PERIOD as f64)
                .then_some(px.round() as u32)
        };
        let tile = GridTile {
            minor: whole(step)?,
            major: whole(major)?,
            origin: {
                let o = view.to_px_f64(0.0, 0.0);
                [o[0].floor() as i64, o[1].floor() as i64]
            },
            background: style.background,
            minor_color: style.grid_minor,
            major_color: style.grid_major,
        };
        (tile.period() <= MAX_TILE_PERIOD).then_some(tile)
    }

    /// Pixels after which the pattern (minor and major lines) repeats.
    pub fn period(&self) -> u32 {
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
    pub fn offset(&self) -> [u32; 2] {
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
    pub fn line_at(&self, u: u32) -> u8 {
        if u % self.minor != 0 {
            0
        } else if u % self.major == 0 {
            2
        } else {
            1
        }
    }

    /// Whether two tiles make the same texture (they may differ in origin).
    pub fn same_texture(&self, other: &GridTile) -> bool {
        GridTile {
            origin: [0, 0],
            ..*self
        } == GridTile {
            origin: [0, 0],
            ..*other
        }
    }

    /// The tile texture for frames `width` × `height`: that size plus one period each
    /// way, as sRGB RGBA8 rows. Rows are drawn over columns, as the line shapes are.
    pub fn texture(&self, width: u32, height: u32) -> (u32, u32, Vec<u8>) {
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

    /// The same grid as 1-px opaque rectangles, for an adapter that cannot hold the
    /// tile texture.
    pub fn lines(&self, width: u32, height: u32) -> Vec<ShapeInstance> {
        let mut out = Vec::new();
        let first = |o: i64| o.rem_euclid(self.minor as i64);
        let color = |p: i64, o: i64| {
            if (p - o).rem_euclid(self.major as i64) == 0 {
                self.major_color
            } else {
                self.minor_color
            }
        };
        let (w, h) = (width as f32, height as f32);
        let mut x = first(self.origin[0]);
        while x < width as i64 {
            let c = color(x, self.origin[0]);
            out.push(ShapeInstance::fill(x as f32, 0.0, x as f32 + 1.0, h, c));
            x += self.minor as i64;
        }
        let mut y = first(self.origin[1]);
        while y < height as i64 {
            let c = color(y, self.origin[1]);
            out.push(ShapeInstance::fill(0.0, y as f32, w, y as f32 + 1.0, c));
            y += self.minor as i64;
        }
        out
    }
}

/// Font sizes the atlas must hold for a frame height: HUD text, small labels.
pub fn font_sizes(height: u32) -> [f32; 2] {
    let hud = (height as f32 / 46.0).clamp(9.0, 30.0).round();
    let small = (hud * 0.8).round().max(8.0);
    [hud, small]
}

/// Builds the instance arrays of one frame into `out` (cleared first).
pub fn build(inp: &Inputs, out: &mut Scene) {
    let Inputs {
        frame,
        view,
        trails,
        layers,
        style,
        atlas,
        hud,
    } = *inp;
    out.shapes.clear();
    out.glyphs.clear();
    out.layer_counts = [0; 9];
    out.backdrop = Backdrop::Clear;
    out.hud.clear();
    // Widths scale with the frame so small goldens and big videos look alike.
    let k = (view.height as f32 / 720.0).max(0.35);
    let raw_body = (frame.body_radius * view.scale) as f32;
    // Level of detail: when robots are a few pixels across (or there are thousands),
    // draw each as one dot, sensor sectors only while they see something, no slots,
    // targets or arrows, and edges only while they stay under EDGE_BUDGET.
    let lod = raw_body < 2.5 || frame.robots.len() > LOD_ROBOTS;
    let body = if lod {
        raw_body.clamp(1.2, 3.0)
    } else {
        raw_body.max(3.0)
    };
    let mark = |out: &mut Scene, layer: Layer, start: usize| {
        out.layer_counts[layer as usize] += out.shapes.len() - start;
    };

    // 0: grid (and its axis labels, drawn with the text pass).
    let start = out.shapes.len();
    if layers.contains(Layer::Grid) {
        // Axis labels stay clear of the HUD's status panel when it is drawn.
        let top = if layers.contains(Layer::Hud) {
            hud_panel_bottom(atlas)
        } else {
            0.0
        };
        grid(view, style, atlas, k, top, out);
    }
    mark(out, Layer::Grid, start);

    // 1: trails, fading from transparent (oldest) to 0.55 alpha (newest).
    let start = out.shapes.len();
    if layers.contains(Layer::Trails) && trails.len() >= 2 {
        let w = if lod { 1.0 } else { style.trail_width * k };
        let levels = if lod { 4.0 } else { 24.0 };
        for i in 0..frame.robots.len() {
            trail_segments(trails, i, view, w, levels, style, &mut out.shapes);
        }
    }
    mark(out, Layer::Trails, start);

    // 2: communication edges.
    let start = out.shapes.len();
    if layers.contains(Layer::Edges) && !(lod && frame.edges.len() > EDGE_BUDGET) {
        for &(i, j) in &frame.edges {
            let (a, b) = (&frame.robots[i as usize], &frame.robots[j as usize]);
            out.shapes.push(ShapeInstance::capsule(
                view.to_px(a.x, a.y),
                view.to_px(b.x, b.y),
                style.edge_width * k,
                style.edge,
            ));
        }
    }
    mark(out, Layer::Edges, start);

    // 3: sensor sectors: the arc at range r_s across the field of view, and the whole
    // sector filled while the sensor sees an obstacle (or always, with
    // `render.sensor_fill = "always"`). A filled sector is the largest translucent
    // area of a frame, which is what a software rasteriser pays for.
    let start = out.shapes.len();
    if layers.contains(Layer::Sensors) {
        let r = (frame.sensor_range * view.scale) as f32;
        let arc_w = (1.5 * k).max(1.0);
        for (i, rb) in frame.robots.iter().enumerate() {
            if lod && !rb.sensing {
                continue;
            }
            let lit = usize::from(rb.sensing);
            // Pixel y is down, so a world angle θ points along (cos θ, −sin θ).
            let dir = [rb.theta.cos() as f32, -(rb.theta.sin() as f32)];
            let (c, half) = (view.to_px(rb.x, rb.y), frame.sensor_half_fov as f32);
            if rb.sensing || style.sensor_fill == SensorFill::Always {
                out.shapes.push(ShapeInstance::sector(
                    c,
                    0.0,
                    r - arc_w,
                    dir,
                    half,
                    style.robot(i, style.sensor_alpha[lit]),
                ));
            }
            if !lod {
                out.shapes.push(ShapeInstance::sector(
                    c,
                    r - arc_w,
                    r,
                    dir,
                    half,
                    style.robot(i, style.sensor_arc_alpha[lit]),
                ));
            }
        }
    }
    mark(out, Layer::Sensors, start);

    // 4: obstacles: fill, outline, dashed ring at clearance d_o.
    let start = out.shapes.len();
    if layers.contains(Layer::Obstacles) {
        for o in &frame.obstacles {
            let c = view.to_px(o.x, o.y);
            let r = (o.radius * view.scale) as f32;
            out.shapes
                .push(ShapeInstance::disc(c, r, style.obstacle_fill));
            out.shapes
                .push(ShapeInstance::ring(c, r, 1.5 * k, style.obstacle_outline));
            let rc = ((o.radius + frame.standoff) * view.scale) as f32;
            let dashes = (std::f32::consts::TAU * rc / (14.0 * k)).round().max(8.0);
            out.shapes.push(ShapeInstance::dashed_ring(
                c,
                rc,
                1.4 * k,
                dashes,
                0.55,
                style.clearance_ring,
            ));
        }
    }
    mark(out, Layer::Obstacles, start);

    // 5: formation slots, hollow rings.
    let start = out.shapes.len();
    if layers.contains(Layer::Slots) && !lod {
        for (i, rb) in frame.robots.iter().enumerate() {
            out.shapes.push(ShapeInstance::ring(
                view.to_px(rb.slot[0], rb.slot[1]),
                body * 1.45,
                style.marker_width * k,
                style.robot(i, 0.9),
            ));
        }
    }
    mark(out, Layer::Slots, start);

    // 6: fictitious targets g_i, small crosses.
    let start = out.shapes.len();
    if layers.contains(Layer::Targets) && !lod {
        let h = body * 0.75;
        for (i, rb) in frame.robots.iter().enumerate() {
            let c = view.to_px(rb.target[0], rb.target[1]);
            let col = style.robot(i, 0.9);
            let w = style.marker_width * k;
            out.shapes.push(ShapeInstance::capsule(
                [c[0] - h, c[1] - h],
                [c[0] + h, c[1] + h],
                w,
                col,
            ));
            out.shapes.push(ShapeInstance::capsule(
                [c[0] - h, c[1] + h],
                [c[0] + h, c[1] - h],
                w,
                col,
            ));
        }
    }
    mark(out, Layer::Targets, start);

    // 7: robots: outline (bright in AVOID), body, heading arrow. Drawn in three passes
    // (AVOID rings, then outline + body discs, then arrows) so each is one draw call;
    // only overlapping robots could tell the difference.
    let start = out.shapes.len();
    if layers.contains(Layer::Robots) && lod {
        for (i, rb) in frame.robots.iter().enumerate() {
            let c = view.to_px(rb.x, rb.y);
            let colour = if rb.mode == Mode::Avoid {
                style.avoid_outline
            } else {
                style.robot(i, 1.0)
            };
            out.shapes.push(ShapeInstance::disc(c, body, colour));
        }
    } else if layers.contains(Layer::Robots) {
        for rb in frame.robots.iter().filter(|r| r.mode == Mode::Avoid) {
            let w = (2.6 * k).max(1.5);
            out.shapes.push(ShapeInstance::ring(
                view.to_px(rb.x, rb.y),
                body + w * 0.9,
                w,
                style.avoid_outline,
            ));
        }
        for (i, rb) in frame.robots.iter().enumerate() {
            let c = view.to_px(rb.x, rb.y);
            if rb.mode == Mode::Form {
                out.shapes
                    .push(ShapeInstance::disc(c, body + 1.0, style.robot_outline));
            }
            out.shapes
                .push(ShapeInstance::disc(c, body, style.robot(i, 1.0)));
        }
        for rb in &frame.robots {
            let c = view.to_px(rb.x, rb.y);
            let u = [rb.theta.cos() as f32, -(rb.theta.sin() as f32)];
            let p = [-u[1], u[0]];
            let at = |along: f32, across: f32| {
                [
                    c[0] + u[0] * along * body + p[0] * across * body,
                    c[1] + u[1] * along * body + p[1] * across * body,
                ]
            };
            out.shapes.push(ShapeInstance::triangle(
                at(0.88, 0.0),
                at(0.18, 0.48),
                at(0.18, -0.48),
                style.arrow,
            ));
        }
    }
    mark(out, Layer::Robots, start);

    // 8: HUD (its own instance lists; counted by its fixed shapes).
    if layers.contains(Layer::Hud) {
        hud_panels(frame, view, style, atlas, hud, k, out);
    }
    out.layer_counts[Layer::Hud as usize] = out.hud.fixed_shapes.len();
}

/// Robot i's trail as few flat-ended segments: points are merged while the path stays
/// straight to within a quarter pixel and the fade stays within one of 24 alpha steps.
fn trail_segments(
    trails: &Trails,
    i: usize,
    view: &View,
    w: f32,
    levels: f32,
    style: &Style,
    out: &mut Vec<ShapeInstance>,
) {
    let n = trails.history.len();
    let alpha_of = |s: usize| (0.55 * s as f32 / (n - 1) as f32 * levels).ceil() / levels;
    let pts: Vec<[f32; 2]> = trails
        .history
        .iter()
        .filter_map(|h| h.get(i).map(|p| view.to_px(p[0], p[1])))
        .collect();
    if pts.len() < 2 {
        return;
    }
    let mut a = 0;
    while a + 1 < pts.len() {
        let level = alpha_of(a + 1);
        let mut b = a + 1;
        // Extend while the next point keeps every skipped point near the chord.
        while b + 1 < pts.len() && alpha_of(b + 1) == level {
            let (p, q) = (pts[a], pts[b + 1]);
            let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
            let len = (dx * dx + dy * dy).sqrt();
            let straight = (a + 1..=b).all(|m| {
                let r = pts[m];
                len < 1e-3 || ((r[0] - p[0]) * dy - (r[1] - p[1]) * dx).abs() / len < 0.25
            });
            if !straight {
                break;
            }
            b += 1;
        }
        if level > 0.0 {
            out.push(ShapeInstance::segment(
                pts[a],
                pts[b],
                w,
                style.robot(i, level),
            ));
        }
        a = b;
    }
}

/// A "nice" step (1, 2 or 5 × 10^k metres) at least `min` metres.
fn nice_step(min: f64) -> f64 {
    let mut step = 1.0;
    while step < min {
        for m in [2.0, 2.5, 2.0] {
            step *= m;
            if step >= min {
                break;
            }
        }
    }
    step
}

fn grid(view: &View, style: &Style, atlas: &Atlas, k: f32, top: f32, out: &mut Scene) {
    let (lo, hi) = view.world_rect();
    // Lines every metre unless that is under 12 px apart; labels at least 70 px apart.
    let step = nice_step(12.0 / view.scale);
    let label_step = nice_step(70.0 * k as f64 / view.scale).max(step);
    let line = |major: bool| {
        if major {
            style.grid_major
        } else {
            style.grid_minor
        }
    };
    let is_major =
        |v: f64| ((v / label_step).round() * label_step - v).abs() < 1e-6 * label_step.max(1.0);
    if let Some(tile) = GridTile::for_view(view, step, label_step, style) {
        out.backdrop = Backdrop::Grid(tile);
    } else {
        grid_lines(view, lo, hi, step, &line, &is_major, out);
    }
    axis_labels(view, style, atlas, k, top, lo, hi, label_step, out);
}

/// The grid as one opaque 1-px rectangle per line.
fn grid_lines(
    view: &View,
    lo: V2,
    hi: V2,
    step: f64,
    line: &dyn Fn(bool) -> [f32; 4],
    is_major: &dyn Fn(f64) -> bool,
    out: &mut Scene,
) {
    let (w, h) = (view.width as f32, view.height as f32);
    let mut x = (lo.x / step).ceil() * step;
    while x <= hi.x {
        let px = view.to_px(x, 0.0)[0].floor();
        out.shapes
            .push(ShapeInstance::fill(px, 0.0, px + 1.0, h, line(is_major(x))));
        x += step;
    }
    let mut y = (lo.y / step).ceil() * step;
    while y <= hi.y {
        let py = view.to_px(0.0, y)[1].floor();
        out.shapes
            .push(ShapeInstance::fill(0.0, py, w, py + 1.0, line(is_major(y))));
        y += step;
    }
}

/// Axis labels in metres along the bottom and left edges, clear of the status panel
/// (whose bottom edge is `top`).
#[allow(clippy::too_many_arguments)]
fn axis_labels(
    view: &View,
    style: &Style,
    atlas: &Atlas,
    k: f32,
    top: f32,
    lo: V2,
    hi: V2,
    label_step: f64,
    out: &mut Scene,
) {
    let (w, h) = (view.width as f32, view.height as f32);
    let size = 1;
    let m = atlas.sizes[size];
    let mut x = (lo.x / label_step).ceil() * label_step;
    while x <= hi.x {
        let px = view.to_px(x, 0.0)[0];
        let text = label(x);
        let tw = atlas.measure(size, &text);
        if px - tw / 2.0 > 2.0 && px + tw / 2.0 < w - 2.0 {
            atlas.layout(
                size,
                &text,
                px - tw / 2.0,
                h - 4.0 * k,
                style.axis_label,
                &mut out.glyphs,
            );
        }
        x += label_step;
    }
    let mut y = (lo.y / label_step).ceil() * label_step;
    while y <= hi.y {
        let py = view.to_px(0.0, y)[1];
        if py > (m.ascent + 2.0).max(top + m.ascent) && py < h - m.line_height * 1.5 {
            atlas.layout(
                size,
                &label(y),
                4.0 * k,
                py + m.ascent / 2.0,
                style.axis_label,
                &mut out.glyphs,
            );
        }
        y += label_step;
    }
}

fn label(v: f64) -> String {
    let v = if v.abs() < 1e-9 { 0.0 } else { v };
    if (v - v.round()).abs() < 1e-9 {
        format!("{} m", v.round() as i64)
    } else {
        format!("{v:.1} m")
    }
}

/// Padding of the HUD panels and the number of status lines.
fn hud_pad(atlas: &Atlas) -> f32 {
    (atlas.sizes[0].px * 0.6).round()
}
const HUD_LINES: usize = 3;

/// The bottom edge of the status panel, px.
fn hud_panel_bottom(atlas: &Atlas) -> f32 {
    let pad = hud_pad(atlas);
    pad + pad * 2.0 + atlas.sizes[0].line_height * HUD_LINES as f32
}

/// The top-left status panel and the legend along the bottom.
fn hud_panels(
    frame: &Frame,
    view: &View,
    style: &Style,
    atlas: &Atlas,
    hud: &HudInfo,
    k: f32,
    out: &mut Scene,
) {
    let big = atlas.sizes[0];
    let pad = hud_pad(atlas);
    let avoiding = frame
        .robots
        .iter()
        .filter(|r| r.mode == Mode::Avoid)
        .count();
    let lines: [(String, [f32; 4]); HUD_LINES] = [
        (hud.scenario.to_string(), style.hud_text),
        (
            format!(
                "t = {:.2} s    frame {} / {}",
                frame.t, hud.frame, hud.last_frame
            ),
            style.hud_text,
        ),
        (
            format!(
                "formation error {:.3} m    AVOID {} / {}",
                frame.formation_error,
                avoiding,
                frame.robots.len()
            ),
            style.hud_dim,
        ),
    ];
    let text_w = lines
        .iter()
        .map(|(t, _)| atlas.measure(0, t))
        .fold(0.0, f32::max);
    let (x0, y0) = (pad, pad);
    let panel_h = pad * 2.0 + big.line_height * lines.len() as f32;
    let (fw, fh) = (view.width as f32, view.height as f32);
    // The status panel's width follows its text, so the fixed layer holds the widest it
    // can be and each frame copies as much as it needs.
    let hud = &mut out.hud;
    let status = [x0, y0, fw - pad, y0 + panel_h];
    hud.fixed_shapes.push(ShapeInstance::fill(
        status[0],
        status[1],
        status[2],
        status[3],
        style.hud_panel,
    ));
    hud.copy([x0, y0, x0 + text_w + 2.0 * pad, y0 + panel_h], fw, fh);
    for (row, (text, color)) in lines.iter().enumerate() {
        let baseline = y0 + pad + big.ascent + row as f32 * big.line_height;
        atlas.layout(0, text, x0 + pad, baseline, *color, &mut hud.glyphs);
    }

    // Legend: a sample of each mark and its name, flowing right to left along the
    // bottom, wrapping upwards when the frame is narrow.
    let small = atlas.sizes[1];
    let sw = small.px * 1.6; // sample width
    let items: [(&str, u8); 7] = [
        ("robot, heading", 0),
        ("AVOID mode", 1),
        ("slot", 2),
        ("target g_i", 3),
        ("sensor r_s", 4),
        ("comm. edge", 5),
        ("clearance d_o", 6),
    ];
    let gap = small.px * 1.1;
    let widths: Vec<f32> = items
        .iter()
        .map(|(t, _)| sw + small.px * 0.4 + atlas.measure(1, t))
        .collect();
    let max_row = view.width as f32 - 2.0 * pad - 2.0 * pad;
    let mut rows: Vec<Vec<usize>> = vec![Vec::new()];
    let mut row_w = 0.0;
    for (i, w) in widths.iter().enumerate() {
        if row_w > 0.0 && row_w + gap + w > max_row {
            rows.push(Vec::new());
            row_w = 0.0;
        }
        row_w += if row_w > 0.0 { gap } else { 0.0 } + w;
        rows.last_mut().expect("at least one row").push(i);
    }
    let row_h = small.line_height * 1.25;
    let legend_w = rows
        .iter()
        .map(|r| {
            r.iter().map(|&i| widths[i]).sum::<f32>() + gap * (r.len().saturating_sub(1)) as f32
        })
        .fold(0.0, f32::max);
    let lh = row_h * rows.len() as f32 + pad;
    let lx0 = view.width as f32 - pad - legend_w - pad * 2.0;
    let ly0 = view.height as f32 - pad - lh - small.line_height * 1.4;
    let legend = [lx0, ly0, lx0 + legend_w + pad * 2.0, ly0 + lh];
    hud.fixed_shapes.push(ShapeInstance::fill(
        legend[0],
        legend[1],
        legend[2],
        legend[3],
        style.hud_panel,
    ));
    hud.copy(legend, fw, fh);
    let colour = style.robot(0, 1.0);
    let samples = hud.fixed_shapes.len();
    for (r, row) in rows.iter().enumerate() {
        let mut x = lx0 + pad;
        let cy = ly0 + pad * 0.5 + row_h * (r as f32 + 0.5);
        for &i in row {
            let (text, kind) = items[i];
            let c = [x + sw / 2.0, cy];
            let s = small.px * 0.38;
            match kind {
                0 => {
                    hud.fixed_shapes.push(ShapeInstance::disc(c, s, colour));
                    hud.fixed_shapes.push(ShapeInstance::triangle(
                        [c[0] + s * 0.88, c[1]],
                        [c[0] + s * 0.18, c[1] - s * 0.48],
                        [c[0] + s * 0.18, c[1] + s * 0.48],
                        style.arrow,
                    ));
                }
                1 => {
                    hud.fixed_shapes.push(ShapeInstance::ring(
                        c,
                        s + 2.0 * k,
                        (2.0 * k).max(1.2),
                        style.avoid_outline,
                    ));
                    hud.fixed_shapes.push(ShapeInstance::disc(c, s, colour));
                }
                2 => hud.fixed_shapes.push(ShapeInstance::ring(
                    c,
                    s * 1.2,
                    style.marker_width * k,
                    colour,
                )),
                3 => {
                    let h = s * 0.8;
                    hud.fixed_shapes.push(ShapeInstance::capsule(
                        [c[0] - h, c[1] - h],
                        [c[0] + h, c[1] + h],
                        style.marker_width * k,
                        colour,
                    ));
                    hud.fixed_shapes.push(ShapeInstance::capsule(
                        [c[0] - h, c[1] + h],
                        [c[0] + h, c[1] - h],
                        style.marker_width * k,
                        colour,
                    ));
                }
                4 => hud.fixed_shapes.push(ShapeInstance::sector(
                    [c[0] - s * 1.2, c[1]],
                    0.0,
                    s * 2.4,
                    [1.0, 0.0],
                    std::f32::consts::FRAC_PI_2,
                    style.robot(0, 0.45),
                )),
                5 => hud.fixed_shapes.push(ShapeInstance::capsule(
                    [c[0] - sw / 2.0, c[1]],
                    [c[0] + sw / 2.0, c[1]],
                    style.edge_width * k,
                    style.edge,
                )),
                _ => hud.fixed_shapes.push(ShapeInstance::dashed_ring(
                    c,
                    s * 1.1,
                    1.3 * k,
                    8.0,
                    0.55,
                    style.clearance_ring,
                )),
            }
            let tx = x + sw + small.px * 0.4;
            atlas.layout(
                1,
                text,
                tx,
                cy + small.ascent * 0.4,
                style.hud_text,
                &mut hud.fixed_glyphs,
            );
            x += widths[i] + gap;
        }
    }
    // Legend samples never overlap one another except a disc under its arrow or inside
    // its ring: a stable sort by kind keeps that order and makes few draws.
    hud.fixed_shapes[samples..].sort_by_key(|s| s.kind);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::{ObstacleFrame, RobotFrame};
    use crate::geometry::V2;
    use crate::render::primitives::Kind;

    fn robot(x: f64, y: f64, theta: f64, mode: Mode, sensing: bool) -> RobotFrame {
        RobotFrame {
            x,
            y,
            theta,
            v: 1.0,
            w: 0.0,
            mode,
            theta_c: 0.0,
            v_c: 1.0,
            ref_x: 0.0,
            ref_y: 0.0,
            slot: [x, y],
            target: [x + 1.5, y],
            sensing,
            clearance: 1.0,
        }
    }

    fn frame() -> Frame {
        Frame {
            t: 1.0,
            step: 100,
            robots: vec![
                robot(0.0, 0.0, 0.0, Mode::Form, false),
                robot(1.0, 0.5, std::f64::consts::FRAC_PI_2, Mode::Avoid, true),
                robot(-1.0, -0.5, 0.0, Mode::Form, false),
            ],
            edges: vec![(0, 1), (0, 2)],
            obstacles: vec![ObstacleFrame {
                x: 3.0,
                y: 0.0,
                radius: 1.0,
            }],
            formation_error: 0.1,
            travel_heading: 0.0,
            sensor_range: 1.5,
            sensor_half_fov: std::f64::consts::FRAC_PI_2,
            standoff: 0.5,
            body_radius: 0.1,
        }
    }

    fn view() -> View {
        View {
            center: V2::new(0.0, 0.0),
            scale: 40.0,
            width: 640,
            height: 360,
        }
    }

    fn built(layers: LayerSet) -> Scene {
        built_with(layers, &Style::default())
    }

    fn built_with(layers: LayerSet, style: &Style) -> Scene {
        let atlas = Atlas::new(&font_sizes(360)).unwrap();
        let mut trails = Trails::new(1.0, 10.0);
        let f = frame();
        for _ in 0..4 {
            trails.push(&f);
        }
        let mut s = Scene::default();
        let hud = HudInfo {
            scenario: "test",
            frame: 3,
            last_frame: 10,
        };
        build(
            &Inputs {
                frame: &f,
                view: &view(),
                trails: &trails,
                layers,
                style,
                atlas: &atlas,
                hud: &hud,
            },
            &mut s,
        );
        s
    }

    #[test]
    fn instance_counts_per_layer() {
        let s = built(LayerSet::ALL);
        assert_eq!(
            s.count(Layer::Trails),
            3 * 3,
            "trails: 3 robots × (4 samples − 1) segments"
        );
        assert_eq!(s.count(Layer::Edges), 2, "one capsule per edge");
        assert_eq!(
            s.count(Layer::Sensors),
            4,
            "an arc per robot, and robot 2's sector, filled: it senses"
        );
        assert_eq!(
            s.count(Layer::Obstacles),
            3,
            "fill, outline and clearance ring"
        );
        assert_eq!(s.count(Layer::Slots), 3, "one slot ring per robot");
        assert_eq!(s.count(Layer::Targets), 6, "two strokes per target cross");
        assert_eq!(
            s.count(Layer::Robots),
            9,
            "outline, body and arrow per robot"
        );
        assert_eq!(
            s.count(Layer::Grid),
            0,
            "at whole pixels per metre the grid is the backdrop"
        );
        assert!(matches!(s.backdrop, Backdrop::Grid(_)));
        assert!(s.count(Layer::Hud) > 5);
        assert_eq!(
            Layer::ALL[..8].iter().map(|&l| s.count(l)).sum::<usize>(),
            s.shapes.len()
        );
        assert_eq!(s.count(Layer::Hud), s.hud.fixed_shapes.len());
        assert_eq!(s.hud.copies.len(), 2, "the status panel and the legend");
        assert!(!s.glyphs.is_empty());
    }

    #[test]
    fn switching_a_layer_off_removes_only_its_instances() {
        let all = built(LayerSet::ALL);
        let no_edges = built(LayerSet::ALL.without(Layer::Edges));
        assert_eq!(no_edges.count(Layer::Edges), 0);
        assert_eq!(no_edges.shapes.len(), all.shapes.len() - 2);
        let no_hud = built(LayerSet::ALL.without(Layer::Hud).without(Layer::Grid));
        assert!(
            no_hud.glyphs.is_empty(),
            "HUD and axis labels are the only text"
        );
    }

    #[test]
    fn sensor_sector_points_along_the_heading_with_y_up() {
        let s = built(LayerSet::only(Layer::Sensors));
        let sectors: Vec<&ShapeInstance> = s
            .shapes
            .iter()
            .filter(|i| i.kind() == Kind::Sector as u32)
            .collect();
        // Robot 1 (idle): its arc only; robot 2 (sensing): the filled sector, then its arc.
        let (arc1, fill2, arc2) = (sectors[0], sectors[1], sectors[2]);
        // Robot 2 heads +y (world), i.e. up the image: direction (0, −1) in pixels.
        for s in [fill2, arc2] {
            assert!(s.q[0].abs() < 1e-6 && (s.q[1] + 1.0).abs() < 1e-6);
        }
        // Half-angle 90°: cos = 0, sin = 1.
        assert!(arc1.q[2].abs() < 1e-6 && (arc1.q[3] - 1.0).abs() < 1e-6);
        // The arcs end at r_s in pixels; the fill runs from the centre to the arc.
        assert_eq!((arc1.p[3], arc2.p[3]), (60.0, 60.0));
        assert!(arc1.p[2] > 55.0, "an idle sensor is drawn as a thin arc");
        assert_eq!((fill2.p[2], fill2.p[3]), (0.0, arc2.p[2]));
        // The sensing robot's arc is brighter.
        assert!(arc2.color[3] > arc1.color[3]);
    }

    #[test]
    fn always_filled_sectors_on_request() {
        let st = Style {
            sensor_fill: SensorFill::Always,
            ..Style::default()
        };
        let s = built_with(LayerSet::only(Layer::Sensors), &st);
        let fills: Vec<&ShapeInstance> = s.shapes.iter().filter(|i| i.p[2] == 0.0).collect();
        assert_eq!(fills.len(), 3, "every robot's sector is filled");
        assert!(
            fills[1].color[3] > fills[0].color[3],
            "brighter while sensing"
        );
    }

    #[test]
    fn the_grid_tile_window_is_the_grid_drawn_as_lines() {
        let st = Style::default();
        let (w, h) = (200u32, 120u32);
        for origin in [[-37i64, 413i64], [0, 0], [199, -1], [1013, 57]] {
            let tile = GridTile {
                minor: 20,
                major: 50,
                origin,
                background: st.background,
                minor_color: st.grid_minor,
                major_color: st.grid_major,
            };
            assert_eq!(tile.period(), 100);
            // The lines, rasterised by hand in drawing order (columns, then rows).
            let mut want = vec![to_srgb8(st.background); (w * h) as usize];
            for l in tile.lines(w, h) {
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
        let st = Style::default();
        let v = |scale: f64| View { scale, ..view() };
        assert!(GridTile::for_view(&v(40.0), 1.0, 2.0, &st).is_some());
        assert!(GridTile::for_view(&v(40.5), 1.0, 2.0, &st).is_none());
        // A pattern longer than the limit is drawn as lines.
        assert!(GridTile::for_view(&v(300.0), 1.0, 5.0, &st).is_none());
    }

    #[test]
    fn avoid_mode_gets_the_avoid_outline() {
        let s = built(LayerSet::only(Layer::Robots));
        let st = Style::default();
        let rings: Vec<&ShapeInstance> = s
            .shapes
            .iter()
            .filter(|i| i.kind() == Kind::Ring as u32 || i.kind() == Kind::SmallRing as u32)
            .collect();
        assert_eq!(rings.len(), 1, "only robot 2 is in AVOID");
        assert_eq!(rings[0].color, st.avoid_outline);
        assert_eq!([rings[0].p[0], rings[0].p[1]], view().to_px(1.0, 0.5));
    }

    #[test]
    fn arrow_tip_is_ahead_of_the_body_centre() {
        let s = built(LayerSet::only(Layer::Robots));
        let tris: Vec<&ShapeInstance> = s
            .shapes
            .iter()
            .filter(|i| i.kind() == Kind::Triangle as u32)
            .collect();
        let c0 = view().to_px(0.0, 0.0);
        assert!(tris[0].p[0] > c0[0], "robot 1 heads +x: tip to the right");
        let c1 = view().to_px(1.0, 0.5);
        assert!(
            tris[1].p[1] < c1[1],
            "robot 2 heads +y: tip above (smaller pixel y)"
        );
    }

    #[test]
    fn straight_trails_merge_into_few_segments() {
        let mut f = frame();
        let mut trails = Trails::new(10.0, 30.0);
        for k in 0..301 {
            for r in f.robots.iter_mut() {
                r.x = -4.0 + k as f64 * 0.02;
            }
            trails.push(&f);
        }
        let mut shapes = Vec::new();
        trail_segments(
            &trails,
            0,
            &view(),
            2.0,
            24.0,
            &Style::default(),
            &mut shapes,
        );
        // 300 steps along a line: one segment per alpha level at most.
        assert!(
            !shapes.is_empty() && shapes.len() <= 24,
            "{} segments",
            shapes.len()
        );
        // They cover the whole path, end to end.
        assert_eq!([shapes[0].p[0], shapes[0].p[1]], view().to_px(-4.0, 0.0));
        let last = shapes.last().unwrap();
        assert_eq!(
            [last.p[2], last.p[3]],
            view().to_px(-4.0 + 300.0 * 0.02, 0.0)
        );
    }

    #[test]
    fn thousands_of_robots_switch_to_level_of_detail() {
        let mut f = frame();
        let one = f.robots[0];
        f.robots = (0..3000)
            .map(|k| RobotFrame {
                x: (k % 60) as f64 * 0.2,
                y: (k / 60) as f64 * 0.2,
                sensing: k == 7,
                ..one
            })
            .collect();
        f.edges = (0..2999).map(|k| (k, k + 1)).collect();
        let atlas = Atlas::new(&font_sizes(360)).unwrap();
        let mut s = Scene::default();
        let hud = HudInfo {
            scenario: "swarm",
            frame: 0,
            last_frame: 0,
        };
        build(
            &Inputs {
                frame: &f,
                view: &view(),
                trails: &Trails::default(),
                layers: LayerSet::ALL,
                style: &Style::default(),
                atlas: &atlas,
                hud: &hud,
            },
            &mut s,
        );
        assert_eq!(s.count(Layer::Robots), 3000, "one dot per robot");
        assert_eq!(
            s.count(Layer::Sensors),
            1,
            "only the sensing robot's sector"
        );
        assert_eq!(
            s.count(Layer::Slots) + s.count(Layer::Targets),
            0,
            "no slots or targets"
        );
        assert_eq!(
            s.count(Layer::Edges),
            2999,
            "edges within the budget are drawn"
        );
    }

    #[test]
    fn nice_steps() {
        assert_eq!(nice_step(0.3), 1.0);
        assert_eq!(nice_step(1.5), 2.0);
        assert_eq!(nice_step(3.0), 5.0);
        assert_eq!(nice_step(7.0), 10.0);
        assert_eq!(nice_step(11.0), 20.0);
    }
}
