//! The four consensus variables of docs/algorithm.md ("Consensus") and their synchronous update.

use super::graph::Neighbours;

/// Per-robot consensus variables, structure of arrays: heading θ̃ (`theta_c`, rad),
/// speed ṽ (`v_c`, m/s) and the reference point (X̃, Ỹ) (`ref_x`, `ref_y`, m). The
/// same names are used in frames, telemetry and plots.
#[derive(Clone, Debug, Default)]
pub(crate) struct Consensus {
    pub theta_c: Vec<f64>,
    pub v_c: Vec<f64>,
    pub ref_x: Vec<f64>,
    pub ref_y: Vec<f64>,
    // Double buffer: every robot updates from the values at talk k, never in place.
    next: [Vec<f64>; 4],
    /// Scratch of a talk: (θ̃, ṽ, X̃, Ỹ) of each robot side by side.
    packed: Vec<[f64; 4]>,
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
            packed: Vec::new(),
        }
    }

    /// One talk: each variable becomes the mean of the robot's own value and its
    /// neighbours' values. Sums run own value first, then neighbours in increasing index
    /// order, so the result does not depend on how neighbours were found.
    ///
    /// The four variables are gathered together: a packed copy holds each robot's four
    /// values side by side, so a neighbour costs one read of 32 bytes, not four reads
    /// from four arrays.
    pub fn update(&mut self, nb: &Neighbours) {
        use rayon::prelude::*;
        let n = self.theta_c.len();
        self.packed.clear();
        self.packed
            .extend((0..n).map(|i| [self.theta_c[i], self.v_c[i], self.ref_x[i], self.ref_y[i]]));
        let packed = &self.packed;
        let chunk = super::CHUNK;
        // Each output depends only on its own robot's neighbours: the same result
        // however the chunks are spread over threads.
        let work = |(ci, (((a, b), c), d)): (usize, Quad)| {
            for k in 0..a.len() {
                let i = ci * chunk + k;
                let ns = nb.of(i);
                let mut sum = packed[i];
                for &j in ns {
                    let q = &packed[j as usize];
                    for (s, q) in sum.iter_mut().zip(q) {
                        *s += q;
                    }
                }
                let m = (1 + ns.len()) as f64;
                (a[k], b[k], c[k], d[k]) = (sum[0] / m, sum[1] / m, sum[2] / m, sum[3] / m);
            }
        };
        let [a, b, c, d] = &mut self.next;
        if n <= chunk {
            work((0, (((&mut a[..], &mut b[..]), &mut c[..]), &mut d[..])));
        } else {
            a.par_chunks_mut(chunk)
                .zip(b.par_chunks_mut(chunk))
                .zip(c.par_chunks_mut(chunk))
                .zip(d.par_chunks_mut(chunk))
                .enumerate()
                .for_each(work);
        }
        // The packed copy is rebuilt at every talk; between talks its memory (32 bytes a
        // robot) is better given back, so it does not add to the peak of the next
        // neighbour search.
        self.packed = Vec::new();
        std::mem::swap(&mut self.theta_c, &mut self.next[0]);
        std::mem::swap(&mut self.v_c, &mut self.next[1]);
        std::mem::swap(&mut self.ref_x, &mut self.next[2]);
        std::mem::swap(&mut self.ref_y, &mut self.next[3]);
    }
}

impl Consensus {
    /// The spreads (max − min over robots) of θ̃, ṽ, X̃, Ỹ.
    pub(crate) fn spreads(&self) -> [f64; 4] {
        self.variables().map(spread)
    }

    /// Whether the spread of each variable is at most its `tolerance`: the same answer
    /// as comparing [`Consensus::spreads`], but it stops at the first robot that
    /// proves a variable unsettled (a talk of a swarm that has not agreed yet reads a
    /// few values, not 4n).
    pub(crate) fn spreads_within(&self, tolerance: [f64; 4]) -> bool {
        self.variables().iter().zip(tolerance).all(|(v, tol)| {
            let Some(&first) = v.first() else {
                return true;
            };
            let (mut lo, mut hi) = (first, first);
            v.iter().all(|&x| {
                (lo, hi) = (lo.min(x), hi.max(x));
                hi - lo <= tol
            })
        })
    }

    fn variables(&self) -> [&[f64]; 4] {
        [&self.theta_c, &self.v_c, &self.ref_x, &self.ref_y]
    }
}

/// Four output slices of one chunk, as rayon zips them.
type Quad<'a> = (
    ((&'a mut [f64], &'a mut [f64]), &'a mut [f64]),
    &'a mut [f64],
);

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
    fn spreads_within_agrees_with_the_spreads() {
        let c = Consensus::new(
            vec![0.5, 0.2, 0.9],
            vec![1.0, 1.0, 1.0],
            vec![3.0, -1.0, 2.0],
            vec![0.0, 0.0, 1e-9],
        );
        let s = c.spreads();
        assert_eq!(s, [0.9 - 0.2, 0.0, 4.0, 1e-9]);
        assert!(c.spreads_within(s));
        for k in 0..4 {
            let mut tol = s;
            tol[k] = s[k] * 0.999;
            // A variable whose spread is 0 is within any tolerance ≥ 0.
            assert_eq!(c.spreads_within(tol), s[k] == 0.0, "variable {k}");
        }
        assert!(Consensus::new(vec![], vec![], vec![], vec![]).spreads_within([0.0; 4]));
    }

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
