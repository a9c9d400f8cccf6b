//! The trails layer: past robot positions ([`Trails`]) drawn as fading polylines of few
//! flat-ended segments.

use super::Ctx;
use crate::frame::Frame;
use crate::render::camera::View;
use crate::render::primitives::ShapeInstance;
use crate::render::style::Style;

/// Past robot positions at frame times, for the fading trails.
///
/// Robot-major: robot i's positions are one ring of `slots` slots,
/// `points[i * slots..][..slots]`, the oldest at slot `oldest` once the ring is full.
/// Drawing reads every robot's whole trail, so each trail is one run of memory; a push
/// writes one slot a robot. (Frame-major entries would make a swarm frame gather each
/// robot's points from an array of every robot per frame, a cache miss a point.) The
/// rings grow, doubling, up to `capacity` as frames come: a trail longer than the run
/// (`render.trail` may be up to 10^9 s) holds only the frames there are.
#[derive(Clone, Debug, Default)]
pub struct Trails {
    points: Vec<[f64; 2]>,
    robots: usize,
    slots: usize,
    capacity: usize,
    oldest: usize,
    len: usize,
}

impl Trails {
    /// Keeps `seconds` of history at `fps` frames per second.
    pub fn new(seconds: f64, fps: f64) -> Trails {
        Trails {
            capacity: (seconds * fps).round() as usize + 1,
            ..Trails::default()
        }
    }
    /// Records every robot's position in `frame`, dropping the oldest frame when full
    /// (keeps nothing when the capacity is one frame or less). A frame with another
    /// number of robots than the last starts the history afresh (a run's frames all
    /// have the same robots).
    pub fn push(&mut self, frame: &Frame) {
        let cap = self.capacity;
        if cap <= 1 {
            return;
        }
        let n = frame.robots.len();
        if n != self.robots {
            self.points.clear();
            (self.robots, self.slots, self.oldest, self.len) = (n, 0, 0, 0);
        }
        if self.len == self.slots && self.slots < cap {
            self.grow();
        }
        let slot = if self.len == cap {
            let slot = self.oldest;
            self.oldest = (slot + 1) % cap;
            slot
        } else {
            self.len += 1;
            self.len - 1
        };
        for (ring, r) in self.points.chunks_exact_mut(self.slots).zip(&frame.robots) {
            ring[slot] = [r.x, r.y];
        }
    }
    /// Doubles every robot's ring (at least 4 slots, at most `capacity`), keeping its
    /// points. Only while the rings are not full, so their points are in order from
    /// slot 0.
    fn grow(&mut self) {
        let slots = (2 * self.slots).max(4).min(self.capacity);
        let mut points = vec![[0.0; 2]; self.robots * slots];
        if self.slots > 0 {
            let old = self.points.chunks_exact(self.slots);
            for (new, old) in points.chunks_exact_mut(slots).zip(old) {
                new[..self.len].copy_from_slice(&old[..self.len]);
            }
        }
        (self.points, self.slots) = (points, slots);
    }
    /// Number of frames held.
    pub fn len(&self) -> usize {
        self.len
    }
    /// Whether no frame is held.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
    /// Robot i's positions, oldest first (none for a robot the frames do not have).
    fn of(&self, i: usize) -> impl Iterator<Item = &[f64; 2]> {
        let ring: &[[f64; 2]] = match i < self.robots {
            true => &self.points[i * self.slots..(i + 1) * self.slots],
            false => &[],
        };
        // Full, the ring wraps at `oldest`: slots before it hold the newest points.
        let (newer, older) = match self.len == self.capacity && !ring.is_empty() {
            true => ring.split_at(self.oldest),
            false => (&ring[..self.len.min(ring.len())], &ring[..0]),
        };
        older.iter().chain(newer)
    }
}

/// Layer 1: every robot's trail, fading from transparent (oldest) to 0.55 alpha (newest).
pub(super) fn draw(c: &Ctx, out: &mut Vec<ShapeInstance>) {
    if c.trails.len() < 2 {
        return;
    }
    let look = TrailLook::new(
        if c.lod {
            1.0
        } else {
            c.style.trail_width * c.k
        },
        if c.lod { 4.0 } else { 24.0 },
        c.trails.len(),
    );
    // One robot's points at a time, in a buffer kept across robots (a swarm frame would
    // otherwise allocate once a robot).
    let mut pts = Vec::with_capacity(c.trails.len());
    for i in 0..c.frame.robots.len() {
        trail_segments(c.trails, i, c.view, &look, c.style, &mut pts, out);
    }
}

/// How a trail is drawn: its width, px, and the alpha of each point of a trail of
/// `n` points (the fade's steps, oldest first).
struct TrailLook {
    width: f32,
    alpha: Vec<f32>,
}

impl TrailLook {
    /// A trail `width` px wide whose fade has `levels` alpha steps, over `n` points.
    fn new(width: f32, levels: f32, n: usize) -> TrailLook {
        let alpha_of = |s: usize| (0.55 * s as f32 / (n - 1) as f32 * levels).ceil() / levels;
        TrailLook {
            width,
            alpha: (0..n).map(alpha_of).collect(),
        }
    }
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
    let (w, alpha) = (look.width, &look.alpha);
    pts.clear();
    pts.extend(trails.of(i).map(|p| view.to_px(p[0], p[1])));
    if pts.len() < 2 {
        return;
    }
    let mut a = 0;
    while a + 1 < pts.len() {
        let level = alpha[a + 1];
        let mut b = a + 1;
        // Extend while the next point keeps every skipped point near the chord.
        while b + 1 < pts.len() && alpha[b + 1] == level {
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
    fn a_full_history_keeps_the_newest_frames_oldest_first() {
        let mut f = frame();
        let mut trails = Trails::new(0.1, 30.0); // 4 frames
        let xs = |t: &Trails, i: usize| t.of(i).map(|p| p[0]).collect::<Vec<_>>();
        for k in 0..10usize {
            for (i, r) in f.robots.iter_mut().enumerate() {
                r.x = k as f64 + 100.0 * i as f64;
            }
            trails.push(&f);
            let first = k.saturating_sub(3);
            let want: Vec<f64> = (first..=k).map(|j| j as f64).collect();
            assert_eq!(xs(&trails, 0), want, "after frame {k}");
            assert_eq!(trails.len(), want.len());
        }
        assert_eq!(xs(&trails, 1), [106.0, 107.0, 108.0, 109.0]);
        assert!(xs(&trails, f.robots.len()).is_empty(), "no such robot");
        // Robot 0's trail after `frames` frames at x = 0, 1, 2, …
        let after = |mut t: Trails, frames: usize| {
            let mut g = f.clone();
            for k in 0..frames {
                g.robots[0].x = k as f64;
                t.push(&g);
            }
            xs(&t, 0)
        };
        let upto = |a: usize, b: usize| (a..b).map(|j| j as f64).collect::<Vec<_>>();
        // A trail of 10^9 s holds the frames there are, in order, growing its rings.
        assert_eq!(after(Trails::new(1e9, 1000.0), 10), upto(0, 10));
        // Rings grown twice (4, 8, then 10 slots), then full and wrapping.
        assert_eq!(after(Trails::new(0.3, 30.0), 15), upto(5, 15));
        // Another number of robots starts the history afresh.
        f.robots.truncate(1);
        trails.push(&f);
        assert_eq!((trails.len(), xs(&trails, 0)), (1, vec![9.0]));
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
        let look = TrailLook::new(2.0, 24.0, trails.len());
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
