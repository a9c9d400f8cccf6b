//! Per grid point statistics of the runs table: `stats.json` and `stats.md`.
//!
//! - converged fraction k/n with the 95 % Wilson score interval;
//! - converged_at over the converged runs: p50, p90, p99, max;
//! - min clearance over the runs that met an obstacle: min, p1, p50;
//! - counts of runs with a collision (criteria), obstacle contact, robot contact, a
//!   crash and a split graph, and each failure kind with one example run.
//!
//! Quantiles interpolate linearly between the closest ranks (numpy's default, R's type
//! 7). Rows come in point order, so one point's values are held at a time.

use serde::Serialize;

use super::grid::RunGrid;
use super::row::{Failure, Row};

/// z for a two-sided 95 % interval.
const Z95: f64 = 1.959_963_984_540_054;

/// The 95 % Wilson score interval for k successes in n trials (0, 1 when n = 0).
pub(crate) fn wilson(k: u64, n: u64) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let (k, n) = (k as f64, n as f64);
    let p = k / n;
    let z2 = Z95 * Z95;
    let denom = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denom;
    let half = Z95 / denom * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

/// The q-quantile of sorted values, linear between closest ranks (None if empty).
pub(crate) fn quantile(sorted: &[f64], q: f64) -> Option<f64> {
    let n = sorted.len();
    if n == 0 {
        return None;
    }
    let h = (n - 1) as f64 * q;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(n - 1);
    Some(sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo]))
}

/// A closed interval [low, high].
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Interval {
    /// Lower end.
    pub low: f64,
    /// Upper end.
    pub high: f64,
}

/// Quantiles of converged_at over the converged runs, s (None when no run converged).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct ConvergedAt {
    /// Median.
    pub p50: Option<f64>,
    /// 90th percentile.
    pub p90: Option<f64>,
    /// 99th percentile.
    pub p99: Option<f64>,
    /// Largest.
    pub max: Option<f64>,
}

/// Quantiles of the least clearance over the runs that met an obstacle, m (None when
/// no run did).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Clearance {
    /// Least.
    pub min: Option<f64>,
    /// 1st percentile.
    pub p1: Option<f64>,
    /// Median.
    pub p50: Option<f64>,
}

/// One failure kind at one point: how many runs, and the first (lowest replicate).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct FailureKind {
    /// The `failure` column's text (`no_start`, `collision`, ...).
    pub kind: &'static str,
    /// Runs with this failure.
    pub runs: u64,
    /// The lowest replicate that failed so.
    pub example_replicate: u64,
    /// That replicate's seed.
    pub example_seed: u64,
}

/// One grid point's statistics (an entry of `stats.json`).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct PointStats {
    /// The grid point's index, 0-based.
    pub point: usize,
    /// RunGrid key → value at this point.
    pub values: serde_json::Map<String, serde_json::Value>,
    /// Runs at this point.
    pub n: u64,
    /// Runs that converged (no failure).
    pub converged: u64,
    /// converged / n; None when n = 0.
    pub converged_fraction: Option<f64>,
    /// 95 % Wilson score interval of the converged fraction ([0, 1] when n = 0).
    pub converged_ci95: Interval,
    /// converged_at quantiles over the converged runs.
    pub converged_at: ConvergedAt,
    /// Least-clearance quantiles over the runs that met an obstacle.
    pub min_clearance: Clearance,
    /// Runs whose least clearance fell below `criteria.min_clearance`.
    pub collision_runs: u64,
    /// Runs in which a robot body touched an obstacle (`collisions` > 0).
    pub obstacle_contact_runs: u64,
    /// Runs in which two robots came closer than two body radii.
    pub robot_contact_runs: u64,
    /// Runs whose communication graph split at some time.
    pub graph_split_runs: u64,
    /// Robot pairs ever closer than two body radii, mean over the runs that started.
    pub robot_pairs_in_contact_mean: Option<f64>,
    /// Runs in which a robot crashed (contact model `stop`).
    pub crash_runs: u64,
    /// The formation's travel speed over the last 5 s, mean over the runs that
    /// started, m/s (a formation that stopped travelling shows here).
    pub travel_speed_mean: Option<f64>,
    /// Runs whose consensus settled (`consensus_settled_at` not null).
    pub consensus_settled_runs: u64,
    /// consensus_settled_at, mean over the runs whose consensus settled, s.
    pub consensus_settled_at_mean: Option<f64>,
    /// Path length per robot, mean over the runs that started, m.
    pub path_length_mean: Option<f64>,
    /// Control effort ∫|w| dt per robot, mean over the runs that started, rad.
    pub control_effort_mean: Option<f64>,
    /// Each failure kind that occurred, with its count and first example, in the order of
    /// [`Failure::ALL`](super::row::Failure::ALL).
    pub failures: Vec<FailureKind>,
}

/// Gathers one point's rows.
#[derive(Default)]
struct Acc {
    n: u64,
    converged: u64,
    at: Sample,
    clearance: Sample,
    collision: u64,
    contact: u64,
    robot: u64,
    split: u64,
    crash: u64,
    travel_sum: f64,
    /// Runs that started, and their sums of pairs in contact, path length and effort.
    started: u64,
    pairs_sum: f64,
    path_sum: f64,
    effort_sum: f64,
    settled: u64,
    settled_sum: f64,
    failures: Vec<FailureKind>,
}

impl Acc {
    fn add(&mut self, r: &Row) {
        self.n += 1;
        if r.converged() {
            self.converged += 1;
        }
        if r.failure == Failure::Collision {
            self.collision += 1;
        }
        if let Some(o) = &r.outcome {
            if r.converged() {
                if let Some(t) = o.converged_at {
                    self.at.push(t);
                }
            }
            if let Some(c) = o.min_clearance {
                self.clearance.push(c);
            }
            self.contact += u64::from(o.collisions > 0);
            self.robot += u64::from(o.robot_collisions > 0);
            self.split += u64::from(!o.connected_throughout);
            self.crash += u64::from(o.crashed > 0);
            self.travel_sum += o.travel_speed;
            self.started += 1;
            self.pairs_sum += o.robot_pairs_in_contact as f64;
            self.path_sum += o.path_length;
            self.effort_sum += o.control_effort;
            if let Some(t) = o.consensus_settled_at {
                self.settled += 1;
                self.settled_sum += t;
            }
        }
        if r.failure != Failure::None {
            match self
                .failures
                .iter_mut()
                .find(|f| f.kind == r.failure.name())
            {
                Some(f) => {
                    f.runs += 1;
                    if r.replicate < f.example_replicate {
                        f.example_replicate = r.replicate;
                        f.example_seed = r.seed;
                    }
                }
                None => self.failures.push(FailureKind {
                    kind: r.failure.name(),
                    runs: 1,
                    example_replicate: r.replicate,
                    example_seed: r.seed,
                }),
            }
        }
    }

    fn finish(mut self, grid: &RunGrid, point: usize, pending: &mut Vec<Pending>) -> PointStats {
        let (low, high) = wilson(self.converged, self.n);
        let mut values = serde_json::Map::new();
        for (k, g) in grid.keys.iter().enumerate() {
            let v = serde_json::to_value(grid.value(point, k)).unwrap_or(serde_json::Value::Null);
            values.insert(g.key.clone(), v);
        }
        self.failures.sort_by_key(|f| Failure::from_name(f.kind));
        for (metric, sample) in [
            (Metric::ConvergedAt, &self.at),
            (Metric::Clearance, &self.clearance),
        ] {
            if sample.kept.is_none() {
                pending.push(Pending {
                    point,
                    metric,
                    n: sample.n,
                    lo: sample.min,
                    hi: sample.max,
                });
            }
        }
        let q = |s: &mut Sample, qs: &[f64]| -> Vec<Option<f64>> {
            match &mut s.kept {
                Some(v) => {
                    v.sort_by(f64::total_cmp);
                    qs.iter().map(|&q| quantile(v, q)).collect()
                }
                None => vec![None; qs.len()],
            }
        };
        let at = q(&mut self.at, &AT_QUANTILES);
        let cl = q(&mut self.clearance, &CLEARANCE_QUANTILES);
        PointStats {
            point,
            values,
            n: self.n,
            converged: self.converged,
            converged_fraction: (self.n > 0).then(|| self.converged as f64 / self.n as f64),
            converged_ci95: Interval { low, high },
            converged_at: ConvergedAt {
                p50: at[0],
                p90: at[1],
                p99: at[2],
                max: (self.at.n > 0).then_some(self.at.max),
            },
            min_clearance: Clearance {
                min: (self.clearance.n > 0).then_some(self.clearance.min),
                p1: cl[0],
                p50: cl[1],
            },
            collision_runs: self.collision,
            obstacle_contact_runs: self.contact,
            robot_contact_runs: self.robot,
            graph_split_runs: self.split,
            robot_pairs_in_contact_mean: mean(self.pairs_sum, self.started),
            crash_runs: self.crash,
            travel_speed_mean: mean(self.travel_sum, self.started),
            consensus_settled_runs: self.settled,
            consensus_settled_at_mean: mean(self.settled_sum, self.settled),
            path_length_mean: mean(self.path_sum, self.started),
            control_effort_mean: mean(self.effort_sum, self.started),
            failures: self.failures,
        }
    }
}

/// sum / n, None when n = 0.
fn mean(sum: f64, n: u64) -> Option<f64> {
    (n > 0).then(|| sum / n as f64)
}

/// Folds rows in point order into per-point statistics (every point, n = 0 included).
pub(crate) struct StatsBuilder<'g> {
    grid: &'g RunGrid,
    current: usize,
    acc: Acc,
    out: Vec<PointStats>,
    pending: Vec<Pending>,
}

impl<'g> StatsBuilder<'g> {
    pub fn new(grid: &'g RunGrid) -> Self {
        StatsBuilder {
            grid,
            current: 0,
            acc: Acc::default(),
            out: Vec::new(),
            pending: Vec::new(),
        }
    }

    /// The next row; rows must come in point order.
    pub(crate) fn add(&mut self, r: &Row) {
        let p = r.point as usize;
        while self.current < p {
            let acc = std::mem::take(&mut self.acc);
            self.out
                .push(acc.finish(self.grid, self.current, &mut self.pending));
            self.current += 1;
        }
        self.acc.add(r);
    }

    /// Every point's statistics, and the quantiles still to find for the points whose
    /// values were too many to keep ([`refine`] finds them).
    pub fn finish(mut self) -> (Vec<PointStats>, Vec<Pending>) {
        let total = self.grid.point_count();
        while self.current < total {
            let acc = std::mem::take(&mut self.acc);
            self.out
                .push(acc.finish(self.grid, self.current, &mut self.pending));
            self.current += 1;
        }
        (self.out, self.pending)
    }
}

/// Values of one metric kept per grid point before they are read again instead:
/// memory stays flat however many runs a point has.
pub(crate) const KEPT: usize = 4096;

/// The quantiles reported.
const AT_QUANTILES: [f64; 3] = [0.5, 0.9, 0.99];
const CLEARANCE_QUANTILES: [f64; 2] = [0.01, 0.5];

/// Which per-run value a quantile is of.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Metric {
    /// converged_at of a converged run.
    ConvergedAt,
    /// min_clearance of a run that met an obstacle.
    Clearance,
}

impl Metric {
    /// The value of this metric in a row, if the row has one.
    pub fn of(self, r: &Row) -> Option<f64> {
        let o = r.outcome.as_ref()?;
        match self {
            Metric::ConvergedAt if r.converged() => o.converged_at,
            Metric::ConvergedAt => None,
            Metric::Clearance => o.min_clearance,
        }
    }
}

/// One metric's values at one point: count, range, and the values while few.
struct Sample {
    n: u64,
    min: f64,
    max: f64,
    /// None once more than [`KEPT`] came.
    kept: Option<Vec<f64>>,
}

impl Default for Sample {
    fn default() -> Self {
        Sample {
            n: 0,
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
            kept: Some(Vec::new()),
        }
    }
}

impl Sample {
    fn push(&mut self, x: f64) {
        self.n += 1;
        self.min = self.min.min(x);
        self.max = self.max.max(x);
        if let Some(v) = &mut self.kept {
            if v.len() < KEPT {
                v.push(x);
            } else {
                self.kept = None;
            }
        }
    }
}

/// Quantiles still to find: a metric of a point with more than [`KEPT`] values.
#[derive(Clone, Debug)]
pub(crate) struct Pending {
    pub point: usize,
    pub metric: Metric,
    n: u64,
    lo: f64,
    hi: f64,
}

/// Calls its argument with every value once: one pass over the values.
pub(crate) type Pass<'a> = dyn FnMut(&mut dyn FnMut(f64)) + 'a;
/// Calls its argument with every value of a metric at a point.
pub(crate) type PointPass<'a> = dyn FnMut(usize, Metric, &mut dyn FnMut(f64)) + 'a;

/// The value of 0-based rank `rank` among the values `pass` yields (each call of
/// `pass` yields them all again), all within [lo, hi]: a histogram of 1024 bins
/// narrows the range until at most [`KEPT`] values fall in it, which are then sorted.
/// Exact, in memory independent of the count; about two passes per 10^5 values.
fn select(rank: u64, mut lo: f64, mut hi: f64, pass: &mut Pass) -> f64 {
    const BINS: usize = 1024;
    loop {
        let width = (hi - lo) / BINS as f64;
        let mut below = 0u64;
        let mut inside: Option<Vec<f64>> = Some(Vec::new());
        let mut count = [0u64; BINS];
        let mut bmin = [f64::INFINITY; BINS];
        let mut bmax = [f64::NEG_INFINITY; BINS];
        pass(&mut |x| {
            if x < lo {
                below += 1;
            } else if x <= hi {
                if let Some(v) = &mut inside {
                    if v.len() < KEPT {
                        v.push(x);
                    } else {
                        inside = None;
                    }
                }
                // Monotonic in x, so the bins split the values in order.
                let b = if width > 0.0 {
                    (((x - lo) / width) as usize).min(BINS - 1)
                } else {
                    0
                };
                count[b] += 1;
                bmin[b] = bmin[b].min(x);
                bmax[b] = bmax[b].max(x);
            }
        });
        if let Some(mut v) = inside {
            v.sort_by(f64::total_cmp);
            let k = rank.saturating_sub(below) as usize;
            return v.get(k).or(v.last()).copied().unwrap_or(lo);
        }
        if lo >= hi {
            return lo;
        }
        let mut acc = below;
        let mut found = false;
        for b in 0..BINS {
            if acc + count[b] > rank {
                (lo, hi) = (bmin[b], bmax[b]);
                found = true;
                break;
            }
            acc += count[b];
        }
        if !found || lo >= hi {
            return lo;
        }
    }
}

/// The q-quantile (linear between closest ranks) of n values by [`select`].
fn quantile_by(n: u64, q: f64, lo: f64, hi: f64, pass: &mut Pass) -> Option<f64> {
    if n == 0 {
        return None;
    }
    let h = (n - 1) as f64 * q;
    let k = h.floor() as u64;
    let a = select(k, lo, hi, pass);
    let frac = h - k as f64;
    if frac == 0.0 || k + 1 >= n {
        return Some(a);
    }
    let b = select(k + 1, lo, hi, pass);
    Some(a + frac * (b - a))
}

/// Fills in the quantiles of `pending`; `pass(point, metric, f)` calls `f` with every
/// value of that metric at that point.
pub(crate) fn refine(stats: &mut [PointStats], pending: &[Pending], pass: &mut PointPass) {
    for p in pending {
        let mut once = |f: &mut dyn FnMut(f64)| pass(p.point, p.metric, f);
        let Some(st) = stats.iter_mut().find(|s| s.point == p.point) else {
            continue;
        };
        match p.metric {
            Metric::ConvergedAt => {
                let q: Vec<Option<f64>> = AT_QUANTILES
                    .iter()
                    .map(|&q| quantile_by(p.n, q, p.lo, p.hi, &mut once))
                    .collect();
                (
                    st.converged_at.p50,
                    st.converged_at.p90,
                    st.converged_at.p99,
                ) = (q[0], q[1], q[2]);
            }
            Metric::Clearance => {
                let q: Vec<Option<f64>> = CLEARANCE_QUANTILES
                    .iter()
                    .map(|&q| quantile_by(p.n, q, p.lo, p.hi, &mut once))
                    .collect();
                (st.min_clearance.p1, st.min_clearance.p50) = (q[0], q[1]);
            }
        }
    }
}

fn fmt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "–".into(), |x| format!("{x:.digits$}"))
}

/// `stats.md`: one table row per grid point, then each failure kind with an example.
pub(crate) fn markdown(
    title: &str,
    grid: &RunGrid,
    stats: &[PointStats],
    reproduce: &str,
) -> String {
    use std::fmt::Write;
    let mut s = format!("# {title}\n\n");
    let keys: Vec<&str> = grid.keys.iter().map(|k| k.key.as_str()).collect();
    let _ = writeln!(
        s,
        "Converged: formation error below the criterion from `converged_at` to the end, no collision. \
         95 % Wilson interval. converged_at over converged runs, s; min clearance over runs that met an obstacle, m. \
         Robot contacts: runs with two robots closer than two body radii; pairs: robot pairs in contact, mean per run. \
         Settled: runs whose consensus settled (every spread below 10⁻⁶ of its start) and their mean settling time, s. \
         Path and effort (∫|w| dt): per robot, mean over runs, m and rad. Travel: how fast the formation (its working robots' centroid) moved over the last 5 s, mean over runs, m/s.\n"
    );
    let mut head = vec!["point"];
    head.extend(&keys);
    head.extend([
        "n",
        "converged",
        "95 % CI",
        "t p50",
        "t p90",
        "t p99",
        "t max",
        "clear min",
        "clear p1",
        "clear p50",
        "collisions",
        "robot contacts",
        "pairs",
        "crashes",
        "splits",
        "settled",
        "settled at",
        "path",
        "effort",
        "travel",
    ]);
    let _ = writeln!(s, "| {} |", head.join(" | "));
    let _ = writeln!(s, "|{}", "---|".repeat(head.len()));
    for st in stats {
        let mut cells = vec![st.point.to_string()];
        cells.extend(grid.cells(st.point));
        cells.extend([
            st.n.to_string(),
            st.converged_fraction
                .map_or_else(|| "–".into(), |f| format!("{:.2} %", 100.0 * f)),
            format!(
                "{:.2}–{:.2} %",
                100.0 * st.converged_ci95.low,
                100.0 * st.converged_ci95.high
            ),
            fmt(st.converged_at.p50, 2),
            fmt(st.converged_at.p90, 2),
            fmt(st.converged_at.p99, 2),
            fmt(st.converged_at.max, 2),
            fmt(st.min_clearance.min, 3),
            fmt(st.min_clearance.p1, 3),
            fmt(st.min_clearance.p50, 3),
            st.collision_runs.to_string(),
            st.robot_contact_runs.to_string(),
            fmt(st.robot_pairs_in_contact_mean, 2),
            st.crash_runs.to_string(),
            st.graph_split_runs.to_string(),
            st.consensus_settled_runs.to_string(),
            fmt(st.consensus_settled_at_mean, 2),
            fmt(st.path_length_mean, 1),
            fmt(st.control_effort_mean, 1),
            fmt(st.travel_speed_mean, 2),
        ]);
        let _ = writeln!(s, "| {} |", cells.join(" | "));
    }
    let failures: Vec<(&PointStats, &FailureKind)> = stats
        .iter()
        .flat_map(|st| st.failures.iter().map(move |f| (st, f)))
        .collect();
    let _ = writeln!(s, "\n## Failures\n");
    if failures.is_empty() {
        let _ = writeln!(s, "None: every run converged.");
    } else {
        let _ = writeln!(
            s,
            "Each kind with its first run; reproduce one with `{reproduce} --print-scenario POINT:REPLICATE > run.toml` and `formation-sim render run.toml`.\n"
        );
        let _ = writeln!(s, "| point | kind | runs | example replicate | seed |");
        let _ = writeln!(s, "|---|---|---|---|---|");
        for (st, f) in failures {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} |",
                st.point, f.kind, f.runs, f.example_replicate, f.example_seed
            );
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_published_values() {
        // Wilson (1927) / Newcombe (1998), method 3: 81/263 → 0.2553–0.3662.
        let (lo, hi) = wilson(81, 263);
        assert!(
            (lo - 0.2553).abs() < 5e-4 && (hi - 0.3662).abs() < 5e-4,
            "{lo} {hi}"
        );
        // All successes: the upper bound is 1, the lower n / (n + z²).
        let (lo, hi) = wilson(10, 10);
        assert!((hi - 1.0).abs() < 1e-12);
        assert!((lo - 10.0 / (10.0 + Z95 * Z95)).abs() < 1e-12);
        assert_eq!(wilson(0, 0), (0.0, 1.0));
    }

    #[test]
    fn quantiles_interpolate_like_numpy() {
        let v = [1.0, 2.0, 3.0, 4.0];
        // numpy.quantile([1, 2, 3, 4], [0.5, 0.9, 0.01]) = 2.5, 3.7, 1.03
        assert_eq!(quantile(&v, 0.5), Some(2.5));
        assert!((quantile(&v, 0.9).unwrap() - 3.7).abs() < 1e-12);
        assert!((quantile(&v, 0.01).unwrap() - 1.03).abs() < 1e-12);
        assert_eq!(quantile(&[], 0.5), None);
        assert_eq!(quantile(&[7.0], 0.99), Some(7.0));
    }

    #[test]
    fn selection_over_passes_equals_sorting_and_keeps_memory_flat() {
        // 50 000 values with many repeats and a wide range, beyond what is kept.
        let mut x: u64 = 12345;
        let vals: Vec<f64> = (0..50_000)
            .map(|i| {
                x = x
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                if i % 7 == 0 {
                    0.5
                } else {
                    ((x >> 11) as f64 / (1u64 << 53) as f64 - 0.3) * 10f64.powi(i % 5)
                }
            })
            .collect();
        let mut sorted = vals.clone();
        sorted.sort_by(f64::total_cmp);
        let (lo, hi) = (sorted[0], sorted[sorted.len() - 1]);
        let mut passes = 0;
        let mut pass = |f: &mut dyn FnMut(f64)| {
            passes += 1;
            vals.iter().for_each(|&v| f(v));
        };
        for q in [0.0, 0.01, 0.5, 0.9, 0.99, 1.0] {
            let want = quantile(&sorted, q);
            let got = quantile_by(vals.len() as u64, q, lo, hi, &mut pass);
            assert_eq!(got, want, "q = {q}");
        }
        assert!(passes < 60, "{passes} passes");
        // All equal: one value.
        let mut same = |f: &mut dyn FnMut(f64)| (0..10_000).for_each(|_| f(2.5));
        assert_eq!(quantile_by(10_000, 0.5, 2.5, 2.5, &mut same), Some(2.5));
    }
}
