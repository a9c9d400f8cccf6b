//! The HUD: the status panel (top left: scenario, time, formation error) and the legend
//! (bottom right: a sample of each mark and its name). Their panels and the legend are
//! static; the status text changes every frame.

use super::Ctx;
use crate::frame::Mode;
use crate::render::primitives::{GlyphInstance, ShapeInstance};
use crate::render::settings::Layer;
use crate::render::style::Style;
use crate::render::text::Atlas;
use glam::Vec2;

/// Text shown in the HUD besides what the frame carries.
#[derive(Clone, Debug)]
pub struct HudInfo<'a> {
    /// The scenario's name, the status panel's first line.
    pub scenario: &'a str,
    /// The frame's number, 0-based.
    pub frame: usize,
    /// The run's last frame number (frame count − 1).
    pub last_frame: usize,
}

/// Shapes and text that stay the same from frame to frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StaticLayer {
    /// The shapes, drawn first.
    pub shapes: Vec<ShapeInstance>,
    /// The text, over the shapes.
    pub glyphs: Vec<GlyphInstance>,
}

/// The HUD, over everything else: opaque panels, and the status text over them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Hud {
    /// Static: the panels (each at the largest it can be) with the legend's samples and
    /// labels.
    pub panels: StaticLayer,
    /// Per frame: the parts of `panels` shown, x0, y0, x1, y1 px; nothing of `panels`
    /// shows outside them. One per panel: the status panel's width follows its text.
    pub visible: Vec<[f32; 4]>,
    /// Per frame: the status text, over the panels.
    pub glyphs: Vec<GlyphInstance>,
}

impl Hud {
    pub(super) fn clear(&mut self) {
        self.panels.shapes.clear();
        self.panels.glyphs.clear();
        self.visible.clear();
        self.glyphs.clear();
    }
}

/// Lines of status text.
const STATUS_LINES: usize = 3;

/// Padding of the HUD panels, px.
fn hud_pad(atlas: &Atlas) -> f32 {
    (atlas.sizes[0].px * 0.6).round()
}

/// The bottom edge of the status panel, px.
pub(super) fn status_panel_bottom(atlas: &Atlas) -> f32 {
    let pad = hud_pad(atlas);
    pad + pad * 2.0 + atlas.sizes[0].line_height * STATUS_LINES as f32
}

/// Layer 8: the status panel and the legend, into `out` (cleared before).
pub(super) fn build(c: &Ctx, atlas: &Atlas, info: &HudInfo, out: &mut Hud) {
    status_panel(c, atlas, info, out);
    legend(c, atlas, out);
}

/// The top-left status panel: scenario, time and frame, formation error and how many
/// robots avoid.
fn status_panel(c: &Ctx, atlas: &Atlas, info: &HudInfo, out: &mut Hud) {
    let Ctx {
        frame, view, style, ..
    } = *c;
    let big = atlas.sizes[0];
    let pad = hud_pad(atlas);
    let avoiding = frame
        .robots
        .iter()
        .filter(|r| r.mode == Mode::Avoid)
        .count();
    let lines: [(String, [f32; 4]); STATUS_LINES] = [
        (info.scenario.to_string(), style.hud_text),
        (
            format!(
                "t = {:.2} s    frame {} / {}",
                frame.t, info.frame, info.last_frame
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
    let fw = view.width as f32;
    // The panel's width follows its text: the static panel reaches the frame's right
    // margin, the widest it can be, and each frame shows as much as its text needs.
    out.panels.shapes.push(ShapeInstance::fill(
        x0,
        y0,
        fw - pad,
        y0 + panel_h,
        style.hud_panel,
    ));
    out.visible
        .push([x0, y0, x0 + text_w + 2.0 * pad, y0 + panel_h]);
    for (row, (text, color)) in lines.iter().enumerate() {
        let baseline = y0 + pad + big.ascent + row as f32 * big.line_height;
        atlas.layout(0, text, x0 + pad, baseline, *color, &mut out.glyphs);
    }
}

/// What the legend explains, in its order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum LegendItem {
    Robot,
    Avoid,
    Slot,
    Target,
    Aim,
    Sensor,
    Crossing,
    Edge,
    Obstacle,
    Clearance,
    Contact,
    Crashed,
}

impl LegendItem {
    const ALL: [LegendItem; 12] = [
        LegendItem::Robot,
        LegendItem::Avoid,
        LegendItem::Slot,
        LegendItem::Target,
        LegendItem::Aim,
        LegendItem::Sensor,
        LegendItem::Crossing,
        LegendItem::Edge,
        LegendItem::Obstacle,
        LegendItem::Clearance,
        LegendItem::Contact,
        LegendItem::Crashed,
    ];

    /// Whether the frame shows this mark: its layer is drawn (and, for slots and
    /// targets, not hidden by the level of detail).
    fn shown(self, c: &Ctx) -> bool {
        match self {
            LegendItem::Robot | LegendItem::Avoid => c.layers.contains(Layer::Robots),
            LegendItem::Slot => c.layers.contains(Layer::Slots) && !c.lod,
            LegendItem::Target => c.layers.contains(Layer::Targets) && !c.lod,
            LegendItem::Sensor => c.layers.contains(Layer::Sensors),
            // Only where there is something to avoid or to sense.
            LegendItem::Aim => {
                c.layers.contains(Layer::Aims) && !c.lod && !c.frame.obstacles.is_empty()
            }
            LegendItem::Crossing => {
                c.layers.contains(Layer::Crossings) && !c.lod && !c.frame.obstacles.is_empty()
            }
            LegendItem::Edge => c.layers.contains(Layer::Edges),
            // A grey disc explains itself; polygons and walls get an entry, which also
            // tells a reader that the shapes are obstacles, not map features.
            LegendItem::Obstacle => {
                c.layers.contains(Layer::Obstacles)
                    && c.frame.obstacles.iter().any(|o| o.as_disc().is_none())
            }
            LegendItem::Clearance => c.layers.contains(Layer::Obstacles),
            // Last, and only while the frame shows one: a run without contacts keeps
            // its legend, and one that has them does not shift the entries above.
            LegendItem::Contact => {
                c.layers.contains(Layer::Contacts)
                    && c.frame
                        .robots
                        .iter()
                        .any(|r| r.contact.obstacle || r.contact.robot)
            }
            LegendItem::Crashed => {
                c.layers.contains(Layer::Contacts)
                    && c.frame.robots.iter().any(|r| r.crashed || r.failed)
            }
        }
    }

    fn label(self) -> &'static str {
        match self {
            LegendItem::Robot => "robot, heading",
            LegendItem::Avoid => "AVOID mode",
            LegendItem::Slot => "slot",
            LegendItem::Target => "target g_i",
            LegendItem::Aim => "avoid target T",
            LegendItem::Crossing => "sensor crossing",
            LegendItem::Sensor => "sensor r_s",
            LegendItem::Edge => "comm. edge",
            LegendItem::Obstacle => "obstacle",
            LegendItem::Clearance => "clearance d_o",
            LegendItem::Contact => "body in contact",
            LegendItem::Crashed => "crashed / failed",
        }
    }

    /// The sample mark centred on `c`, `s` px in radius, in a slot `sw` px wide, drawn
    /// as the layers draw the real thing.
    fn sample(self, c: Vec2, s: f32, sw: f32, k: f32, style: &Style, out: &mut Vec<ShapeInstance>) {
        let colour = style.robot(0, 1.0);
        match self {
            LegendItem::Robot => {
                out.push(ShapeInstance::disc(c, s, colour));
                out.push(ShapeInstance::triangle(
                    Vec2::new(c.x + s * 0.88, c.y),
                    Vec2::new(c.x + s * 0.18, c.y - s * 0.48),
                    Vec2::new(c.x + s * 0.18, c.y + s * 0.48),
                    style.arrow,
                ));
            }
            LegendItem::Avoid => {
                out.push(ShapeInstance::ring(
                    c,
                    s + 2.0 * k,
                    (2.0 * k).max(1.2),
                    style.avoid_outline,
                ));
                out.push(ShapeInstance::disc(c, s, colour));
            }
            LegendItem::Slot => out.push(ShapeInstance::ring(
                c,
                s * 1.2,
                style.marker_width * k,
                colour,
            )),
            LegendItem::Target => {
                super::layers::cross(c, s * 0.8, style.marker_width * k, colour, out)
            }
            LegendItem::Aim => {
                out.push(ShapeInstance::capsule(
                    Vec2::new(c.x - sw / 2.0, c.y),
                    Vec2::new(c.x, c.y),
                    style.marker_width * k * 0.6,
                    style.robot(0, 0.6),
                ));
                super::layers::diamond(c, s * 0.8, style.marker_width * k, colour, out);
            }
            LegendItem::Crossing => super::layers::crossing_mark(c, s * 0.6, k, style, out),
            LegendItem::Sensor => out.push(ShapeInstance::sector(
                Vec2::new(c.x - s * 1.2, c.y),
                0.0,
                s * 2.4,
                Vec2::new(1.0, 0.0),
                std::f32::consts::FRAC_PI_2,
                style.robot(0, 0.45),
            )),
            LegendItem::Edge => out.push(ShapeInstance::capsule(
                Vec2::new(c.x - sw / 2.0, c.y),
                Vec2::new(c.x + sw / 2.0, c.y),
                style.edge_width * k,
                style.edge,
            )),
            LegendItem::Obstacle => square(c, s * 0.9, k, style, out),
            LegendItem::Clearance => out.push(ShapeInstance::dashed_ring(
                c,
                s * 1.1,
                1.3 * k,
                8.0,
                0.55,
                style.standoff_ring,
            )),
            LegendItem::Contact => {
                let w = (2.0 * k).max(1.2);
                out.push(ShapeInstance::disc(c, s, colour));
                out.push(ShapeInstance::ring(c, s + w, w, style.contact));
            }
            LegendItem::Crashed => {
                out.push(ShapeInstance::disc(c, s, colour));
                super::layers::crash_mark(c, s, (2.0 * k).max(1.2), style, out);
            }
        }
    }
}

/// The obstacle's legend mark: a square of half-side `h` centred on `c`, drawn as the
/// obstacles layer draws a polygon (fill, then outline).
fn square(c: Vec2, h: f32, k: f32, style: &Style, out: &mut Vec<ShapeInstance>) {
    let q = [
        Vec2::new(c.x - h, c.y - h),
        Vec2::new(c.x + h, c.y - h),
        Vec2::new(c.x + h, c.y + h),
        Vec2::new(c.x - h, c.y + h),
    ];
    out.push(ShapeInstance::solid(q[0], q[1], q[2], style.obstacle_fill));
    out.push(ShapeInstance::solid(q[0], q[2], q[3], style.obstacle_fill));
    for i in 0..4 {
        out.push(ShapeInstance::capsule(
            q[i],
            q[(i + 1) % 4],
            (1.5 * k).max(1.5),
            style.obstacle_outline,
        ));
    }
}

/// Splits items `widths` px wide into rows at most `max_row` px wide, `gap` px apart
/// (each row holds at least one item). Returns the items' indices, row by row.
fn flow(widths: &[f32], gap: f32, max_row: f32) -> Vec<Vec<usize>> {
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
    rows
}

/// The legend: a sample of each mark and its name, flowing right to left along the
/// bottom, wrapping upwards when the frame is narrow. All of it is static.
fn legend(c: &Ctx, atlas: &Atlas, out: &mut Hud) {
    let Ctx { view, style, k, .. } = *c;
    let pad = hud_pad(atlas);
    let small = atlas.sizes[1];
    let sw = small.px * 1.6; // sample width
    let gap = small.px * 1.1;
    let items: Vec<LegendItem> = LegendItem::ALL
        .into_iter()
        .filter(|item| item.shown(c))
        .collect();
    if items.is_empty() {
        return;
    }
    let widths: Vec<f32> = items
        .iter()
        .map(|item| sw + small.px * 0.4 + atlas.measure(1, item.label()))
        .collect();
    let max_row = view.width as f32 - 2.0 * pad - 2.0 * pad;
    let rows = flow(&widths, gap, max_row);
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
    let panel = [lx0, ly0, lx0 + legend_w + pad * 2.0, ly0 + lh];
    let layer = &mut out.panels;
    layer.shapes.push(ShapeInstance::fill(
        panel[0],
        panel[1],
        panel[2],
        panel[3],
        style.hud_panel,
    ));
    out.visible.push(panel);
    let samples = layer.shapes.len();
    for (r, row) in rows.iter().enumerate() {
        let mut x = lx0 + pad;
        let cy = ly0 + pad * 0.5 + row_h * (r as f32 + 0.5);
        for &i in row {
            let item = items[i];
            let s = small.px * 0.38;
            item.sample(
                Vec2::new(x + sw / 2.0, cy),
                s,
                sw,
                k,
                style,
                &mut layer.shapes,
            );
            let tx = x + sw + small.px * 0.4;
            atlas.layout(
                1,
                item.label(),
                tx,
                cy + small.ascent * 0.4,
                style.hud_text,
                &mut layer.glyphs,
            );
            x += widths[i] + gap;
        }
    }
    // Legend samples never overlap one another except a disc under its arrow or inside
    // its ring: a stable sort by kind keeps that order and makes few draws.
    layer.shapes[samples..].sort_by_key(|s| s.kind());
}
