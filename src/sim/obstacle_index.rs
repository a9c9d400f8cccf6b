//! A uniform grid over the obstacles, so sensing costs little however many there are:
//! each cell lists the obstacles whose bounding box, enlarged by the reach that matters
//! (sensor range plus the stand-off distance d_o), overlaps it. Any shape works, through
//! its bounding box.

use crate::obstacle::Shape;
use glam::DVec2;

/// Up to this many obstacles every robot simply checks all of them (exact clearances
/// at any distance, as telemetry reports them).
pub(crate) const BRUTE_MAX: usize = 8;

#[derive(Clone, Debug, Default)]
pub(crate) struct ObstacleIndex {
    all: Vec<u32>,
    origin: DVec2,
    cell: f64,
    cols: usize,
    rows: usize,
    start: Vec<u32>,
    list: Vec<u32>,
}

impl ObstacleIndex {
    pub fn new(obstacles: &[Shape], reach: f64) -> ObstacleIndex {
        let all = (0..obstacles.len() as u32).collect();
        if obstacles.len() <= BRUTE_MAX {
            return ObstacleIndex {
                all,
                ..Default::default()
            };
        }
        let boxes: Vec<(DVec2, DVec2)> = obstacles
            .iter()
            .map(|o| {
                let (lo, hi) = o.bbox();
                (lo - DVec2::new(reach, reach), hi + DVec2::new(reach, reach))
            })
            .collect();
        let lo = boxes.iter().fold(DVec2::new(f64::MAX, f64::MAX), |a, b| {
            DVec2::new(a.x.min(b.0.x), a.y.min(b.0.y))
        });
        let hi = boxes.iter().fold(DVec2::new(f64::MIN, f64::MIN), |a, b| {
            DVec2::new(a.x.max(b.1.x), a.y.max(b.1.y))
        });
        // About as many cells as obstacles, never smaller than the reach.
        let area = (hi.x - lo.x) * (hi.y - lo.y);
        let cell = libm::sqrt(area / obstacles.len() as f64)
            .max(reach)
            .max(1e-6);
        let cols = ((hi.x - lo.x) / cell) as usize + 1;
        let rows = ((hi.y - lo.y) / cell) as usize + 1;
        let mut per_cell: Vec<Vec<u32>> = vec![Vec::new(); cols * rows];
        for (k, (a, b)) in boxes.iter().enumerate() {
            let (cx0, cy0) = (
                ((a.x - lo.x) / cell) as usize,
                ((a.y - lo.y) / cell) as usize,
            );
            let (cx1, cy1) = (
                (((b.x - lo.x) / cell) as usize).min(cols - 1),
                (((b.y - lo.y) / cell) as usize).min(rows - 1),
            );
            for cy in cy0..=cy1 {
                for cx in cx0..=cx1 {
                    per_cell[cy * cols + cx].push(k as u32);
                }
            }
        }
        let mut start = vec![0u32];
        let mut list = Vec::new();
        for c in per_cell {
            list.extend(c);
            start.push(list.len() as u32);
        }
        ObstacleIndex {
            all,
            origin: lo,
            cell,
            cols,
            rows,
            start,
            list,
        }
    }

    /// The obstacles that can matter to a robot at `z`, in increasing index order.
    pub fn near(&self, z: DVec2) -> &[u32] {
        if self.cols == 0 {
            return &self.all;
        }
        let (fx, fy) = (
            (z.x - self.origin.x) / self.cell,
            (z.y - self.origin.y) / self.cell,
        );
        if !(fx >= 0.0 && fy >= 0.0) || fx >= self.cols as f64 || fy >= self.rows as f64 {
            return &[];
        }
        let c = fy as usize * self.cols + fx as usize;
        &self.list[self.start[c] as usize..self.start[c + 1] as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::obstacle::{Disc, Polygon, Wall};
    use rand_chacha::rand_core::{RngCore, SeedableRng};

    #[test]
    fn index_finds_every_obstacle_within_reach() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut u = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        let obstacles: Vec<Shape> = (0..100)
            .map(|k| {
                let c = DVec2::new(u() * 200.0, u() * 100.0);
                let r = 0.3 + u() * 2.0;
                match k % 3 {
                    0 => Shape::Disc(Disc {
                        center: c,
                        radius: r,
                    }),
                    1 => Shape::Polygon(Polygon::new(vec![
                        c,
                        c + DVec2::new(r, 0.2),
                        c + DVec2::new(0.5 * r, 2.0 * r),
                    ])),
                    _ => Shape::Wall(Wall::new(vec![c, c + DVec2::new(3.0 * r, -r)], 0.3)),
                }
            })
            .collect();
        let reach = 2.0;
        let idx = ObstacleIndex::new(&obstacles, reach);
        for _ in 0..5000 {
            let z = DVec2::new(u() * 220.0 - 10.0, u() * 120.0 - 10.0);
            let near = idx.near(z);
            for (k, o) in obstacles.iter().enumerate() {
                if o.clearance(z) <= reach {
                    assert!(near.contains(&(k as u32)), "obstacle {k} missed at {z:?}");
                }
            }
            assert!(near.windows(2).all(|w| w[0] < w[1]));
        }
    }
}
