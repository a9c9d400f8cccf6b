//! The world layers that change with every frame, as shapes: communication edges,
//! sensor sectors, obstacles, formation slots, fictitious targets and the robots (the
//! trails are in `trails.rs`).

use super::{Ctx, EDGE_BUDGET};
use crate::frame::Mode;
use crate::obstacle::Shape;
use crate::render::primitives::ShapeInstance;
use crate::render::settings::SensorFill;
use crate::render::style::Style;
use glam::{DVec2, Vec2};

/// Layer 2: one capsule per communication edge; none in level-of-detail mode once there
/// are more than [`EDGE_BUDGET`].
pub(super) fn edges(c: &Ctx, out: &mut Vec<ShapeInstance>) {
    let Ctx {
        frame, view, style, ..
    } = *c;
    if c.lod && frame.edges.len() > EDGE_BUDGET {
        return;
    }
    for &(i, j) in &frame.edges {
        let (a, b) = (&frame.robots[i as usize], &frame.robots[j as usize]);
        out.push(ShapeInstance::capsule(
            view.to_px(a.x, a.y),
            view.to_px(b.x, b.y),
            style.edge_width * c.k,
            style.edge,
        ));
    }
}

/// Layer 3: sensor sectors: the arc at range r_s across the field of view, and the whole
/// sector filled while the sensor sees an obstacle (or always, with
/// `render.sensor_fill = "always"`). A filled sector is the largest translucent area of a
/// frame, which is what a software rasteriser pays for.
pub(super) fn sensors(c: &Ctx, out: &mut Vec<ShapeInstance>) {
    let Ctx {
        frame,
        view,
        style,
        k,
        lod,
        ..
    } = *c;
    let r = (frame.sensor_range * view.scale) as f32;
    let arc_w = (1.5 * k).max(1.0);
    for (i, rb) in frame.robots.iter().enumerate() {
        if lod && !rb.sensing {
            continue;
        }
        let lit = usize::from(rb.sensing);
        // Pixel y is down, so a world angle θ points along (cos θ, −sin θ).
        let dir = Vec2::new(rb.theta.cos() as f32, -(rb.theta.sin() as f32));
        let (c, half) = (view.to_px(rb.x, rb.y), frame.sensor_half_fov as f32);
        if rb.sensing || style.sensor_fill == SensorFill::Always {
            out.push(ShapeInstance::sector(
                c,
                0.0,
                r - arc_w,
                dir,
                half,
                style.robot(i, style.sensor_alpha[lit]),
            ));
        }
        if !lod {
            out.push(ShapeInstance::sector(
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

/// Layer 4: obstacles: fill, outline, and the clearance outline at d_o dashed. Discs
/// are SDF discs and rings; polygons are tessellated (lyon) into hard-edged triangles
/// under an anti-aliased outline stroke; walls are capsules. The clearance outline of a
/// polygon or wall is the exact offset curve (round at convex corners), dashed along its
/// length.
pub(super) fn obstacles(c: &Ctx, out: &mut Vec<ShapeInstance>) {
    let Ctx {
        frame,
        view,
        style,
        k,
        ..
    } = *c;
    // Outline points about 2 px apart (the chord error of an arc of radius r px is
    // then 0.5 / r px).
    let step = 2.0 / view.scale;
    let px = |p: &DVec2| view.to_px(p.x, p.y);
    let stroke = (1.5 * k).max(1.5);
    let margin = 8.0 * k;
    let dash = Dash {
        period: 14.0 * k,
        duty: 0.55,
        width: 1.4 * k,
        color: style.standoff_ring,
        clip: [
            -margin,
            -margin,
            view.width as f32 + margin,
            view.height as f32 + margin,
        ],
    };
    for (index, o) in frame.obstacles.iter().enumerate() {
        match o {
            Shape::Disc(d) => {
                let c = view.to_px(d.center.x, d.center.y);
                let r = (d.radius * view.scale) as f32;
                out.push(ShapeInstance::disc(c, r, style.obstacle_fill));
                out.push(ShapeInstance::ring(c, r, 1.5 * k, style.obstacle_outline));
                let rc = ((d.radius + frame.standoff) * view.scale) as f32;
                let dashes = (std::f32::consts::TAU * rc / (14.0 * k)).round().max(8.0);
                out.push(ShapeInstance::dashed_ring(
                    c,
                    rc,
                    1.4 * k,
                    dashes,
                    0.55,
                    style.standoff_ring,
                ));
                continue;
            }
            Shape::Polygon(p) => {
                let corners: Vec<Vec2> = p.vertices().iter().map(px).collect();
                for [a, b, c] in tessellate(&corners) {
                    out.push(ShapeInstance::solid(a, b, c, style.obstacle_fill));
                }
                for (i, &a) in corners.iter().enumerate() {
                    let b = corners[(i + 1) % corners.len()];
                    out.push(ShapeInstance::capsule(a, b, stroke, style.obstacle_outline));
                }
            }
            Shape::Wall(w) => {
                let width = (w.thickness() * view.scale) as f32;
                for s in w.vertices().windows(2) {
                    out.push(ShapeInstance::capsule(
                        px(&s[0]),
                        px(&s[1]),
                        width,
                        style.obstacle_fill,
                    ));
                }
                for piece in c.outlines.get(index, o, 0.0, step).iter() {
                    for s in piece.windows(2) {
                        let (a, b) = (px(&s[0]), px(&s[1]));
                        if clip_segment(a, b, dash.clip).is_some() {
                            out.push(ShapeInstance::capsule(a, b, stroke, style.obstacle_outline));
                        }
                    }
                }
            }
        }
        for piece in c.outlines.get(index, o, frame.standoff, step).iter() {
            let points: Vec<Vec2> = piece.iter().map(px).collect();
            dash.along(&points, out);
        }
    }
}

/// The triangles of a simple polygon (pixel corners, either winding); none if the
/// tessellator gives up (the outline is still drawn).
fn tessellate(corners: &[Vec2]) -> Vec<[Vec2; 3]> {
    use lyon_tessellation::math::point;
    use lyon_tessellation::path::Path;
    use lyon_tessellation::{BuffersBuilder, FillOptions, FillTessellator, FillVertex};
    let mut b = Path::builder();
    b.begin(point(corners[0].x, corners[0].y));
    for c in &corners[1..] {
        b.line_to(point(c.x, c.y));
    }
    b.end(true);
    let path = b.build();
    let mut geom: lyon_tessellation::VertexBuffers<Vec2, u32> =
        lyon_tessellation::VertexBuffers::new();
    let ok = FillTessellator::new().tessellate_path(
        &path,
        &FillOptions::default(),
        &mut BuffersBuilder::new(&mut geom, |v: FillVertex| {
            Vec2::from(v.position().to_array())
        }),
    );
    if ok.is_err() {
        return Vec::new();
    }
    geom.indices
        .chunks_exact(3)
        .map(|t| {
            [
                geom.vertices[t[0] as usize],
                geom.vertices[t[1] as usize],
                geom.vertices[t[2] as usize],
            ]
        })
        .collect()
}

/// A dash pattern for polylines: `period` px, the first `duty` of each period drawn,
/// as flat-ended segments `width` px wide; nothing outside `clip` (x0, y0, x1, y1 px) is
/// emitted, so a wall kilometres long costs only what is on screen.
struct Dash {
    period: f32,
    duty: f32,
    width: f32,
    color: [f32; 4],
    clip: [f32; 4],
}

impl Dash {
    /// Dashes along the polyline `points`, the pattern starting at its first point.
    fn along(&self, points: &[Vec2], out: &mut Vec<ShapeInstance>) {
        let on = self.period * self.duty;
        let mut phase = 0.0f32;
        for s in points.windows(2) {
            let (a, b) = (s[0], s[1]);
            let len = ((b.x - a.x).powi(2) + (b.y - a.y).powi(2)).sqrt();
            if len <= 0.0 || !len.is_finite() {
                continue;
            }
            let Some((t0, t1)) = clip_segment(a, b, self.clip) else {
                phase = (phase + len) % self.period;
                continue;
            };
            let at = |d: f32| Vec2::new(a.x + (b.x - a.x) * d / len, a.y + (b.y - a.y) * d / len);
            let (mut d, stop) = (t0 * len, t1 * len);
            phase = (phase + d) % self.period;
            while d < stop {
                let in_period = phase % self.period;
                let (drawn, left) = if in_period < on {
                    (true, on - in_period)
                } else {
                    (false, self.period - in_period)
                };
                let end = (d + left.max(1e-3)).min(stop);
                if drawn {
                    out.push(ShapeInstance::segment(
                        at(d),
                        at(end),
                        self.width,
                        self.color,
                    ));
                }
                phase = (phase + end - d) % self.period;
                d = end;
            }
            phase = (phase + (len - stop)) % self.period;
        }
    }
}

/// The part t ∈ [t0, t1] ⊆ [0, 1] of segment a → b inside the rectangle `r` (x0, y0,
/// x1, y1), if any (Liang–Barsky).
fn clip_segment(a: Vec2, b: Vec2, r: [f32; 4]) -> Option<(f32, f32)> {
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let (mut t0, mut t1) = (0.0f32, 1.0f32);
    for (p, q) in [
        (-dx, a.x - r[0]),
        (dx, r[2] - a.x),
        (-dy, a.y - r[1]),
        (dy, r[3] - a.y),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    (t0 <= t1).then_some((t0, t1))
}

/// Layer 5: formation slots, hollow rings (not in level-of-detail mode).
pub(super) fn slots(c: &Ctx, out: &mut Vec<ShapeInstance>) {
    let Ctx {
        frame, view, style, ..
    } = *c;
    if c.lod {
        return;
    }
    for (i, rb) in frame.robots.iter().enumerate() {
        out.push(ShapeInstance::ring(
            view.to_px(rb.slot[0], rb.slot[1]),
            c.body * 1.45,
            style.marker_width * c.k,
            style.robot(i, 0.9),
        ));
    }
}

/// Layer 6: fictitious targets g_i, small crosses (not in level-of-detail mode).
pub(super) fn targets(c: &Ctx, out: &mut Vec<ShapeInstance>) {
    let Ctx {
        frame, view, style, ..
    } = *c;
    if c.lod {
        return;
    }
    let h = c.body * 0.75;
    for (i, rb) in frame.robots.iter().enumerate() {
        let p = view.to_px(rb.target[0], rb.target[1]);
        let col = style.robot(i, 0.9);
        cross(p, h, style.marker_width * c.k, col, out);
    }
}

/// The sensing circle's crossing points with the obstacles it sees (the review's
/// eqs. 13–17, Fig. 15): a small light dot with a dark rim on the sensor arc.
pub(super) fn crossings(c: &Ctx, out: &mut Vec<ShapeInstance>) {
    let Ctx {
        frame, view, style, ..
    } = *c;
    if c.lod {
        return;
    }
    let r = (c.body * 0.45).max(2.0);
    for &(_, [x, y]) in &frame.crossings {
        crossing_mark(view.to_px(x, y), r, c.k, style, out);
    }
}

/// A crossing mark of radius `r` px at `p`: a light dot in a dark rim `k` px wide.
pub(super) fn crossing_mark(p: Vec2, r: f32, k: f32, style: &Style, out: &mut Vec<ShapeInstance>) {
    out.push(ShapeInstance::disc(p, r + k, style.background));
    out.push(ShapeInstance::disc(p, r, style.hud_text));
}

/// The outline of a diamond centred on `t`, `h` px from centre to corner, in strokes
/// `width` px wide: the mark of an avoidance target T.
pub(super) fn diamond(t: Vec2, h: f32, width: f32, colour: [f32; 4], out: &mut Vec<ShapeInstance>) {
    let q = [
        Vec2::new(t.x, t.y - h),
        Vec2::new(t.x + h, t.y),
        Vec2::new(t.x, t.y + h),
        Vec2::new(t.x - h, t.y),
    ];
    for k in 0..4 {
        out.push(ShapeInstance::capsule(q[k], q[(k + 1) % 4], width, colour));
    }
}

/// The fictitious avoidance target T of each robot in AVOID (the review's Figs. 5–6):
/// the ray from the robot to T, in the robot's colour, and a diamond at T.
pub(super) fn aims(c: &Ctx, out: &mut Vec<ShapeInstance>) {
    let Ctx {
        frame, view, style, ..
    } = *c;
    if c.lod {
        return;
    }
    let w = style.marker_width * c.k;
    let h = c.body * 0.7;
    for (i, rb) in frame.robots.iter().enumerate() {
        let Some(aim) = &rb.aim else { continue };
        let (z, t) = (
            view.to_px(rb.x, rb.y),
            view.to_px(aim.target[0], aim.target[1]),
        );
        out.push(ShapeInstance::capsule(z, t, w * 0.6, style.robot(i, 0.6)));
        diamond(t, h, w, style.robot(i, 0.95), out);
    }
}

/// Layer 7: robots: outline (bright in AVOID), body, heading arrow. Drawn in three passes
/// (AVOID rings, then outline + body discs, then arrows) so each is one draw call; only
/// overlapping robots could tell the difference. In level-of-detail mode, one dot each.
pub(super) fn robots(c: &Ctx, out: &mut Vec<ShapeInstance>) {
    let Ctx {
        frame,
        view,
        style,
        k,
        body,
        ..
    } = *c;
    if c.lod {
        for (i, rb) in frame.robots.iter().enumerate() {
            let c = view.to_px(rb.x, rb.y);
            let colour = if rb.mode == Mode::Avoid {
                style.avoid_outline
            } else {
                style.robot(i, 1.0)
            };
            out.push(ShapeInstance::disc(c, body, colour));
        }
        return;
    }
    for rb in frame.robots.iter().filter(|r| r.mode == Mode::Avoid) {
        let w = (2.6 * k).max(1.5);
        out.push(ShapeInstance::ring(
            view.to_px(rb.x, rb.y),
            body + w * 0.9,
            w,
            style.avoid_outline,
        ));
    }
    for (i, rb) in frame.robots.iter().enumerate() {
        let c = view.to_px(rb.x, rb.y);
        if rb.mode == Mode::Form {
            out.push(ShapeInstance::disc(c, body + 1.0, style.robot_outline));
        }
        out.push(ShapeInstance::disc(c, body, style.robot(i, 1.0)));
    }
    for rb in &frame.robots {
        let c = view.to_px(rb.x, rb.y);
        let u = Vec2::new(rb.theta.cos() as f32, -(rb.theta.sin() as f32));
        let p = u.perp();
        let at = |along: f32, across: f32| {
            Vec2::new(
                c.x + u.x * along * body + p.x * across * body,
                c.y + u.y * along * body + p.y * across * body,
            )
        };
        out.push(ShapeInstance::triangle(
            at(0.88, 0.0),
            at(0.18, 0.48),
            at(0.18, -0.48),
            style.arrow,
        ));
    }
}

/// Bodies in contact, crashed and failed robots: a white ring around each body that
/// touches an obstacle or another body, and a white cross on a dark rim over each
/// crashed or failed robot. Drawn at every level of detail: a contact is what a viewer
/// must not miss.
pub(super) fn contacts(c: &Ctx, out: &mut Vec<ShapeInstance>) {
    let Ctx {
        frame,
        view,
        style,
        k,
        body,
        ..
    } = *c;
    let w = (2.0 * k).max(1.2);
    for rb in &frame.robots {
        if rb.contact.obstacle || rb.contact.robot {
            // Outside the AVOID ring (body + 0.9 × 2.6 k), so both show.
            out.push(ShapeInstance::ring(
                view.to_px(rb.x, rb.y),
                body + 3.6 * w,
                w,
                style.contact,
            ));
        }
    }
    for rb in frame.robots.iter().filter(|r| r.crashed || r.failed) {
        crash_mark(view.to_px(rb.x, rb.y), body, w, style, out);
    }
}

/// The mark of a crashed robot at `p`: a light cross `h` px from centre to tip, strokes
/// `w` px wide on a dark rim.
pub(super) fn crash_mark(p: Vec2, h: f32, w: f32, style: &Style, out: &mut Vec<ShapeInstance>) {
    let h = h * 0.75;
    for (colour, width) in [(style.arrow, w * 2.2), (style.crashed, w)] {
        cross(p, h, width, colour, out);
    }
}

/// An × centred on `c`, `h` px from centre to each tip along both axes, strokes `width`
/// px wide (the target marker and the crash mark).
pub(super) fn cross(c: Vec2, h: f32, width: f32, colour: [f32; 4], out: &mut Vec<ShapeInstance>) {
    out.push(ShapeInstance::capsule(
        Vec2::new(c.x - h, c.y - h),
        Vec2::new(c.x + h, c.y + h),
        width,
        colour,
    ));
    out.push(ShapeInstance::capsule(
        Vec2::new(c.x - h, c.y + h),
        Vec2::new(c.x + h, c.y - h),
        width,
        colour,
    ));
}
