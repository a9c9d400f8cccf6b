//! The metre grid a scene asks for ([`MetreGrid`]: spacing and colours, chosen from the
//! view) and its axis labels. How the grid is drawn is the renderer's business
//! (`render/grid.rs`).

use super::Ctx;
use crate::render::camera::View;
use crate::render::primitives::GlyphInstance;
use crate::render::text::Atlas;
use glam::DVec2;

/// The metre grid under everything, seen through `view`: 1-px lines every `step` metres,
/// brighter (major) where they fall on a multiple of `major` metres, where the axis
/// labels are. Its pattern is the same from frame to frame; only the view moves it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MetreGrid {
    /// The view the grid is seen through.
    pub view: View,
    /// Metres between lines.
    pub step: f64,
    /// Metres between major lines, where the axis labels are (at least `step`).
    pub major: f64,
    /// Linear RGBA of the background between lines.
    pub background: [f32; 4],
    /// Linear RGBA of the (minor) lines.
    pub minor_color: [f32; 4],
    /// Linear RGBA of the major lines.
    pub major_color: [f32; 4],
}

impl MetreGrid {
    /// Whether the line at `v` metres (along either axis) is a major one.
    pub(crate) fn is_major(&self, v: f64) -> bool {
        let m = self.major;
        ((v / m).round() * m - v).abs() < 1e-6 * m.max(1.0)
    }

    /// The colour of the line at `v` metres.
    pub(crate) fn line_color(&self, v: f64) -> [f32; 4] {
        if self.is_major(v) {
            self.major_color
        } else {
            self.minor_color
        }
    }
}

/// The grid of this view, with its axis labels appended to `glyphs`, clear of the status
/// panel, whose bottom edge is `top`.
pub(super) fn grid(c: &Ctx, atlas: &Atlas, top: f32, glyphs: &mut Vec<GlyphInstance>) -> MetreGrid {
    let (view, style) = (c.view, c.style);
    // Lines every metre unless that is under 12 px apart; labels at least 70 px apart.
    let step = nice_step(12.0 / view.scale);
    let label_step = nice_step(70.0 * c.k as f64 / view.scale).max(step);
    let grid = MetreGrid {
        view: *view,
        step,
        major: label_step,
        background: style.background,
        minor_color: style.grid_minor,
        major_color: style.grid_major,
    };
    axis_labels(c, atlas, top, label_step, glyphs);
    grid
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

/// Axis labels in metres every `label_step` along the bottom and left edges, clear of
/// the status panel (whose bottom edge is `top`).
fn axis_labels(c: &Ctx, atlas: &Atlas, top: f32, label_step: f64, out: &mut Vec<GlyphInstance>) {
    let (view, style, k) = (c.view, c.style, c.k);
    let (lo, hi): (DVec2, DVec2) = view.world_rect();
    let (w, h) = (view.width as f32, view.height as f32);
    let size = 1;
    let m = atlas.sizes[size];
    let mut x = (lo.x / label_step).ceil() * label_step;
    while x <= hi.x {
        let px = view.to_px(x, 0.0).x;
        let text = label(x);
        let tw = atlas.measure(size, &text);
        if px - tw / 2.0 > 2.0 && px + tw / 2.0 < w - 2.0 {
            atlas.layout(
                size,
                &text,
                px - tw / 2.0,
                h - 4.0 * k,
                style.axis_label,
                out,
            );
        }
        x += label_step;
    }
    let mut y = (lo.y / label_step).ceil() * label_step;
    while y <= hi.y {
        let py = view.to_px(0.0, y).y;
        if py > (m.ascent + 2.0).max(top + m.ascent) && py < h - m.line_height * 1.5 {
            atlas.layout(
                size,
                &label(y),
                4.0 * k,
                py + m.ascent / 2.0,
                style.axis_label,
                out,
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_steps() {
        assert_eq!(nice_step(0.3), 1.0);
        assert_eq!(nice_step(1.5), 2.0);
        assert_eq!(nice_step(3.0), 5.0);
        assert_eq!(nice_step(7.0), 10.0);
        assert_eq!(nice_step(11.0), 20.0);
    }
}
