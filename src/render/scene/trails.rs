//! The trails layer: past robot positions ([`Trails`]) drawn as fading polylines of few
//! flat-ended segments.

use std::collections::VecDeque;

use super::Ctx;
use crate::frame::Frame;
use crate::render::camera::View;
use crate::render::primitives::ShapeInstance;
use crate::render::style::Style;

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
    /// Records every robot's position in `frame`, dropping the oldest entry when full
    /// (keeps nothing when the capacity is one frame or less).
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
    /// Number of frames held.
    pub fn len(&self) -> usize {
        self.history.len()
    }
    /// Whether no frame is held.
    pub fn is_empty(&self) -> bool {
        self.history.is_empty()
    }
}

/// Layer 1: every robot's trail, fading from transparent (oldest) to 0.55 alpha (newest).
pub(super) fn draw(c: &Ctx, out: &mut Vec<ShapeInstance>) {
    if c.trails.len() < 2 {
        return;
    }
    let look = TrailLook {
        width: if c.lod {
            1.0
        } else {
            c.style.trail_width * c.k
        },
        levels: if c.lod { 4.0 } else { 24.0 },
    };
    // One robot's points at a time, in a buffer kept across robots (a swarm frame would
    // otherwise allocate once a robot).
    let mut pts = Vec::with_capacity(c.trails.len());
    for i in 0..c.frame.robots.len() {
        trail_segments(c.trails, i, c.view, &look, c.style, &mut pts, out);
    }
}

/// How a trail is drawn: its width, px, and how many alpha steps its fade has.
struct TrailLook {
    width: f32,
    levels: f32,
}

/// Robot i's trail as few flat-ended segments: points are merged while the path stays
/// straight to within a quarter pixel and the fade stays within one of the alpha steps.
fn trail_segments(
    trails: &Trails,
    i: usize,
    view: &View,
    look: &TrailLook,
    style: &Style,
    pts: &mut Vec<glam::Vec2>,
    out: &mut Vec<ShapeInstance>,
) {
    let TrailLook { width: w, levels } = *look;
    let n = trails.history.len();
    let alpha_of = |s: usize| (0.55 * s as f32 / (n - 1) as f32 * levels).ceil() / levels;
    pts.clear();
    pts.extend(
        trails
            .history
            .iter()
            .filter_map(|h| h.get(i).map(|p| view.to_px(p[0], p[1]))),
    );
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
            let (dx, dy) = (q.x - p.x, q.y - p.y);
            let len = (dx * dx + dy * dy).sqrt();
            let straight = (a + 1..=b).all(|m| {
                let r = pts[m];
                len < 1e-3 || ((r.x - p.x) * dy - (r.y - p.y) * dx).abs() / len < 0.25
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::scene::tests::{frame, view};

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
        let look = TrailLook {
            width: 2.0,
            levels: 24.0,
        };
        trail_segments(
            &trails,
            0,
            &view(),
            &look,
            &Style::default(),
            &mut Vec::new(),
            &mut shapes,
        );
        // 300 steps along a line: one segment per alpha level at most.
        assert!(
            !shapes.is_empty() && shapes.len() <= 24,
            "{} segments",
            shapes.len()
        );
        // They cover the whole path, end to end.
        assert_eq!(
            glam::Vec2::new(shapes[0].p[0], shapes[0].p[1]),
            view().to_px(-4.0, 0.0)
        );
        let last = shapes.last().unwrap();
        assert_eq!(
            glam::Vec2::new(last.p[2], last.p[3]),
            view().to_px(-4.0 + 300.0 * 0.02, 0.0)
        );
    }
}
