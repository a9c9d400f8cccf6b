//! The world layers that change with every frame, as shapes: communication edges,
//! sensor sectors, obstacles, formation slots, fictitious targets and the robots (the
//! trails are in `trails.rs`).

use super::{Ctx, EDGE_BUDGET};
use crate::frame::Mode;
use crate::render::primitives::ShapeInstance;
use crate::render::settings::SensorFill;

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
        let dir = [rb.theta.cos() as f32, -(rb.theta.sin() as f32)];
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

/// Layer 4: obstacles: fill, outline, dashed ring at clearance d_o.
pub(super) fn obstacles(c: &Ctx, out: &mut Vec<ShapeInstance>) {
    let Ctx {
        frame,
        view,
        style,
        k,
        ..
    } = *c;
    for o in &frame.obstacles {
        let c = view.to_px(o.x, o.y);
        let r = (o.radius * view.scale) as f32;
        out.push(ShapeInstance::disc(c, r, style.obstacle_fill));
        out.push(ShapeInstance::ring(c, r, 1.5 * k, style.obstacle_outline));
        let rc = ((o.radius + frame.standoff) * view.scale) as f32;
        let dashes = (std::f32::consts::TAU * rc / (14.0 * k)).round().max(8.0);
        out.push(ShapeInstance::dashed_ring(
            c,
            rc,
            1.4 * k,
            dashes,
            0.55,
            style.standoff_ring,
        ));
    }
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
        let w = style.marker_width * c.k;
        out.push(ShapeInstance::capsule(
            [p[0] - h, p[1] - h],
            [p[0] + h, p[1] + h],
            w,
            col,
        ));
        out.push(ShapeInstance::capsule(
            [p[0] - h, p[1] + h],
            [p[0] + h, p[1] - h],
            w,
            col,
        ));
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
        let u = [rb.theta.cos() as f32, -(rb.theta.sin() as f32)];
        let p = [-u[1], u[0]];
        let at = |along: f32, across: f32| {
            [
                c[0] + u[0] * along * body + p[0] * across * body,
                c[1] + u[1] * along * body + p[1] * across * body,
            ]
        };
        out.push(ShapeInstance::triangle(
            at(0.88, 0.0),
            at(0.18, 0.48),
            at(0.18, -0.48),
            style.arrow,
        ));
    }
}
