//! The four consensus variables of docs/algorithm.md ("Consensus") and their synchronous update.

use super::graph::Neighbours;

/// Per-robot consensus variables, structure of arrays: heading θ̃ (`theta_c`, rad),
/// speed ṽ (`v_c`, m/s) and the reference point (X̃, Ỹ) (`ref_x`, `ref_y`, m). The
/// same names are used in frames, telemetry and plots.
#[derive(Clone, Debug, Default)]
pub struct Consensus {
    pub theta_c: Vec<f64>,
    pub v_c: Vec<f64>,
    pub ref_x: Vec<f64>,
    pub ref_y: Vec<f64>,
    // Double buffer: every robot updates from the values at talk k, never in place.
    next: [Vec<f64>; 4],
}

impl Consensus {
    /// θ̃_i(0) = θ_i(0), ṽ_i(0) = v_i(0), (X̃_i, Ỹ_i)(0) = z_i(0).
    pub fn new(theta_c: Vec<f64>, v_c: Vec<f64>, ref_x: Vec<f64>, ref_y: Vec<f64>) -> Self {
        let n = theta_c.len();
        Self {
            theta_c,
            v_c,
            ref_x,
            ref_y,
            next: std::array::from_fn(|_| vec![0.0; n]),
        }
    }

    /// One talk: each variable becomes the mean of the robot's own value and its
    /// neighbours' values. Sums run own value first, then neighbours in increasing index
    /// order, so the result does not depend on how neighbours were found.
    pub fn update(&mut self, nb: &Neighbours) {
        use rayon::prelude::*;
        let cur = [&self.theta_c, &self.v_c, &self.ref_x, &self.ref_y];
        let chunk = super::CHUNK;
        for (var, next) in cur.iter().zip(self.next.iter_mut()) {
            // Each output depends only on its own robot's neighbours: the same result
            // however the chunks are spread over threads.
            let work = |(ci, out): (usize, &mut [f64])| {
                for (k, slot) in out.iter_mut().enumerate() {
                    let i = ci * chunk + k;
                    let ns = nb.of(i);
                    let mut s = var[i];
                    for &j in ns {
                        s += var[j as usize];
                    }
                    *slot = s / (1 + ns.len()) as f64;
                }
            };
            if next.len() <= chunk {
                next.chunks_mut(chunk).enumerate().for_each(work);
            } else {
                next.par_chunks_mut(chunk).enumerate().for_each(work);
            }
        }
        std::mem::swap(&mut self.theta_c, &mut self.next[0]);
        std::mem::swap(&mut self.v_c, &mut self.next[1]);
        std::mem::swap(&mut self.ref_x, &mut self.next[2]);
        std::mem::swap(&mut self.ref_y, &mut self.next[3]);
    }
}

/// max − min of a slice (0 for an empty one).
pub fn spread(v: &[f64]) -> f64 {
    let (lo, hi) = v
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
            (lo.min(x), hi.max(x))
        });
    if v.is_empty() {
        0.0
    } else {
        hi - lo
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::graph::neighbours_brute;

    #[test]
    fn path_graph_reaches_the_degree_weighted_fixed_point() {
        // Path 1–2–3: m = (2, 3, 2). The update matrix W = D⁻¹(I + A) is row-stochastic
        // with left eigenvector π ∝ m, so every variable converges to Σ m_i x_i / Σ m_i.
        let nb = neighbours_brute(&[0.0, 1.0, 2.0], &[0.0; 3], 1.5);
        let init = vec![3.0, -1.0, 7.0];
        let mut c = Consensus::new(init.clone(), init.clone(), init.clone(), init.clone());
        // One step by hand: robot 2 averages all three.
        c.update(&nb);
        assert_eq!(
            c.theta_c,
            vec![
                (3.0 - 1.0) / 2.0,
                (3.0 - 1.0 + 7.0) / 3.0,
                (-1.0 + 7.0) / 2.0
            ]
        );
        for _ in 0..200 {
            c.update(&nb);
        }
        let want = (2.0 * 3.0 - 3.0 + 2.0 * 7.0) / 7.0;
        for v in [&c.theta_c, &c.v_c, &c.ref_x, &c.ref_y] {
            for &x in v.iter() {
                assert!((x - want).abs() < 1e-12, "{x} vs {want}");
            }
        }
        assert!(spread(&c.v_c) < 1e-12);
    }
}
