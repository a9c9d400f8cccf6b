//! The r_c disc communication graph: neighbour lists (uniform grid, deterministic
//! order) and connected components.

use glam::DVec2;

/// Neighbour lists in compressed form: the neighbours of robot i are
/// `list[start[i]..start[i + 1]]`, in increasing index order (so sums over them do
/// not depend on how they were found).
#[derive(Clone, Debug, Default)]
pub(crate) struct Neighbours {
    pub start: Vec<usize>,
    pub list: Vec<u32>,
}

impl Neighbours {
    pub fn of(&self, i: usize) -> &[u32] {
        &self.list[self.start[i]..self.start[i + 1]]
    }
    pub fn robots(&self) -> usize {
        self.start.len().saturating_sub(1)
    }
    /// Each undirected edge once, as (i, j) with i < j, in increasing order.
    pub fn edges(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        (0..self.robots()).flat_map(move |i| {
            self.of(i)
                .iter()
                .map(|&j| j as usize)
                .filter(move |&j| j > i)
                .map(move |j| (i, j))
        })
    }
}

/// Reusable scratch for the grid search, so a talk allocates nothing once warm.
#[derive(Debug, Default)]
pub(crate) struct GridScratch {
    cell_of: Vec<u32>,
    cell_start: Vec<u32>,
    sorted: Vec<u32>,
    fill: Vec<u32>,
    /// Positions in cell order.
    sxy: Vec<[f64; 2]>,
    /// The lists of each parallel part of a search ([`fill_lists`]), kept from search
    /// to search: a swarm's talks would otherwise allocate, fault in and free megabytes
    /// each time.
    parts: Parts,
    /// Large swarms: each robot's place in cell order.
    place: Vec<u32>,
    /// The cell of each robot in cell order.
    sorted_cell: Vec<u32>,
}

/// From this many robots on, the grid search scans robots cell by cell and then moves
/// each list to its robot ([`neighbours_grid`]): scanned in index order, a scattered
/// swarm's robots lie in random cells, and each of their nine cells is a cache miss
/// once the grid outgrows the caches.
pub(crate) const CELL_ORDER_FROM: usize = 50_000;

/// Each parallel part's lists and list ends.
type Parts = Vec<(Vec<u32>, Vec<usize>)>;

/// The cells of a neighbour search: `cols × rows` cells of at least r on each side (so
/// every neighbour within r lies in the 3 × 3 cells around a robot), never more than
/// about 4n whatever the extent: memory is O(n) however far apart robots are.
struct CellGrid {
    cols: usize,
    rows: usize,
    cell: [f64; 2],
}

impl CellGrid {
    fn over(width: f64, height: f64, r: f64, n: usize) -> CellGrid {
        let cap = (4 * n + 16) as f64;
        // Cells of side r where that fits the cap; else fewer, wider cells, shared out
        // by the aspect ratio (an extreme one gets one row or column).
        let count = |extent: f64| {
            let c = libm::floor(extent / r) + 1.0;
            if c.is_finite() {
                c.max(1.0)
            } else {
                1.0
            }
        };
        let (mut cols, mut rows) = (count(width), count(height));
        if cols * rows > cap {
            let c = libm::round(libm::sqrt(cap * cols / rows)).clamp(1.0, cols.min(cap));
            rows = libm::floor(cap / c).clamp(1.0, rows);
            cols = c;
        }
        let side = |extent: f64, k: f64| {
            let s = extent / k;
            if s.is_finite() {
                s.max(r)
            } else {
                f64::INFINITY
            }
        };
        CellGrid {
            cols: cols as usize,
            rows: rows as usize,
            cell: [side(width, cols), side(height, rows)],
        }
    }
}

/// All pairs with |z_i − z_j| ≤ r, via a uniform grid of cells at least r wide: O(n)
/// time for a bounded density and O(n) memory for any extent. The result is identical
/// to [`neighbours_brute`].
///
/// The hottest code of a swarm run (a third of the time at 10^5 robots), in named
/// parts: [`bucket`] (robots into cells, then in cell order), the scan (a closure, as
/// it reads every part of the borrowed scratch), and, for large swarms,
/// [`to_index_order`] (the lists moved from cell order to index order).
pub(crate) fn neighbours_grid(
    xs: &[f64],
    ys: &[f64],
    r: f64,
    scratch: &mut GridScratch,
    out: &mut Neighbours,
) {
    neighbours_grid_from(xs, ys, r, scratch, out, CELL_ORDER_FROM);
}

/// [`neighbours_grid`], scanning in cell order from `cell_order_from` robots on (tests
/// set it low to check that both orders give the same lists).
pub(crate) fn neighbours_grid_from(
    xs: &[f64],
    ys: &[f64],
    r: f64,
    scratch: &mut GridScratch,
    out: &mut Neighbours,
    cell_order_from: usize,
) {
    let n = xs.len();
    out.start.clear();
    out.list.clear();
    out.start.push(0);
    if n == 0 {
        return;
    }
    if n <= SMALL {
        all_pairs(xs, ys, r, out);
        return;
    }
    // In cell order, the k-th list is that of robot sorted[k]; in index order, of k.
    let in_cell_order = n >= cell_order_from;
    let (cols, rows) = bucket(xs, ys, r, in_cell_order, scratch);
    let GridScratch {
        cell_of,
        cell_start,
        sorted,
        sxy,
        parts,
        place,
        sorted_cell,
        ..
    } = scratch;
    let r2 = r * r;
    // Each robot's list depends only on the grid: chunks of robots scan in parallel
    // and are concatenated in order, so the result is the same for any thread count.
    let (cell_of, cell_start, sorted, sorted_cell, sxy) =
        (&*cell_of, &*cell_start, &*sorted, &*sorted_cell, &*sxy);
    let scan = |range: std::ops::Range<usize>, list: &mut Vec<u32>, ends: &mut Vec<usize>| {
        for k in range {
            // In cell order, robot i's cell and position are read where the scan is
            // (in sequence), not at i (at random).
            let (i, c, (xi, yi)) = if in_cell_order {
                let p = sxy[k];
                (sorted[k] as usize, sorted_cell[k] as usize, (p[0], p[1]))
            } else {
                (k, cell_of[k] as usize, (xs[k], ys[k]))
            };
            let (cx, cy) = (c % cols, c / cols);
            let first = list.len();
            let (x_lo, x_hi) = (cx.saturating_sub(1), (cx + 1).min(cols - 1));
            let (y_lo, y_hi) = (cy.saturating_sub(1), (cy + 1).min(rows - 1));
            // The three cells of a row are consecutive: one contiguous run per row.
            let run = |ny: usize| {
                cell_start[ny * cols + x_lo] as usize..cell_start[ny * cols + x_hi + 1] as usize
            };
            let candidates: usize = (y_lo..=y_hi).map(|ny| run(ny).len()).sum();
            // Room for every candidate, then branch-free writes: each candidate is
            // written and kept only if it is within r (and not robot i itself).
            list.resize(first + candidates, 0);
            let mut kept = first;
            for ny in y_lo..=y_hi {
                let r = run(ny);
                for (&j, p) in sorted[r.clone()].iter().zip(&sxy[r]) {
                    let (dx, dy) = (xi - p[0], yi - p[1]);
                    list[kept] = j;
                    kept += usize::from((dx * dx + dy * dy <= r2) & (j as usize != i));
                }
            }
            list.truncate(kept);
            list[first..].sort_unstable();
            ends.push(list.len());
        }
    };
    if in_cell_order {
        // Lists in cell order (the nine cells of neighbouring robots are neighbours in
        // memory too), left in the parts, then each moved to its robot's place.
        scan_parts(n, parts, scan);
        to_index_order(sorted, parts, place, out);
    } else {
        fill_lists(n, out, parts, scan);
    }
}

/// A handful of robots: every pair, no grid and no allocation once warm (the same
/// lists as the grid's: increasing order, the same distance test).
fn all_pairs(xs: &[f64], ys: &[f64], r: f64, out: &mut Neighbours) {
    let (n, r2) = (xs.len(), r * r);
    for i in 0..n {
        let (xi, yi) = (xs[i], ys[i]);
        for j in 0..n {
            let (dx, dy) = (xi - xs[j], yi - ys[j]);
            if (dx * dx + dy * dy <= r2) & (j != i) {
                out.list.push(j as u32);
            }
        }
        out.start.push(out.list.len());
    }
}

/// Puts the robots into the cells of a grid over their bounding box: the scratch's
/// `cell_of` (each robot's cell), `cell_start` (where each cell's robots begin in cell
/// order), `sorted` (the robots in cell order, by a stable counting sort), with
/// `cell_order` also `sorted_cell` (their cells, for a scan in cell order), and `sxy`
/// (their positions in cell order, so candidates are read from memory in sequence).
/// Returns the grid's columns and rows.
fn bucket(
    xs: &[f64],
    ys: &[f64],
    r: f64,
    cell_order: bool,
    scratch: &mut GridScratch,
) -> (usize, usize) {
    let n = xs.len();
    let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
    for i in 0..n {
        x0 = x0.min(xs[i]);
        y0 = y0.min(ys[i]);
        x1 = x1.max(xs[i]);
        y1 = y1.max(ys[i]);
    }
    let g = CellGrid::over(x1 - x0, y1 - y0, r, n);
    let (cols, rows, cells) = (g.cols, g.rows, g.cols * g.rows);
    let GridScratch {
        cell_of,
        cell_start,
        sorted,
        fill,
        sxy,
        sorted_cell,
        ..
    } = scratch;
    cell_of.clear();
    cell_start.clear();
    cell_start.resize(cells + 1, 0);
    for (&x, &y) in xs.iter().zip(ys) {
        let cx = (((x - x0) / g.cell[0]) as usize).min(cols - 1);
        let cy = (((y - y0) / g.cell[1]) as usize).min(rows - 1);
        let c = (cy * cols + cx) as u32;
        cell_of.push(c);
        cell_start[c as usize + 1] += 1;
    }
    for c in 0..cells {
        cell_start[c + 1] += cell_start[c];
    }
    sorted.clear();
    sorted.resize(n, 0);
    // Counting sort, stable: robots in a cell stay in increasing index order.
    fill.clear();
    fill.extend_from_slice(&cell_start[..cells]);
    sorted_cell.clear();
    if cell_order {
        sorted_cell.resize(n, 0);
        for (i, &c) in cell_of.iter().enumerate() {
            let c = c as usize;
            sorted[fill[c] as usize] = i as u32;
            sorted_cell[fill[c] as usize] = c as u32;
            fill[c] += 1;
        }
    } else {
        for (i, &c) in cell_of.iter().enumerate() {
            sorted[fill[c as usize] as usize] = i as u32;
            fill[c as usize] += 1;
        }
    }
    sxy.clear();
    sxy.extend(sorted.iter().map(|&j| [xs[j as usize], ys[j as usize]]));
    (cols, rows)
}

/// Moves the lists that [`scan_parts`] left in `parts` in cell order (the k-th list is
/// that of robot `sorted[k]`) into `out` in index order, in parallel parts of
/// [`PAR_CHUNK`] robots that each copy into their own run of the list.
fn to_index_order(sorted: &[u32], parts: &Parts, place: &mut Vec<u32>, out: &mut Neighbours) {
    use rayon::prelude::*;
    let n = sorted.len();
    place.clear();
    place.resize(n, 0);
    for (k, &i) in sorted.iter().enumerate() {
        place[i as usize] = k as u32;
    }
    // The list of the robot k-th in cell order.
    let by_cell = |k: usize| {
        let (list, ends) = &parts[k / PAR_CHUNK];
        let j = k % PAR_CHUNK;
        &list[if j == 0 { 0 } else { ends[j - 1] }..ends[j]]
    };
    out.start.extend((0..n).scan(0, |end, i| {
        *end += by_cell(place[i] as usize).len();
        Some(*end)
    }));
    out.list.resize(out.start[n], 0);
    let mut runs = Vec::with_capacity(n.div_ceil(PAR_CHUNK));
    let mut rest = &mut out.list[..];
    for first in (0..n).step_by(PAR_CHUNK) {
        let last = (first + PAR_CHUNK).min(n);
        let (run, tail) = rest.split_at_mut(out.start[last] - out.start[first]);
        runs.push((first..last, run));
        rest = tail;
    }
    let place = &*place;
    runs.into_par_iter().for_each(|(robots, run)| {
        let mut at = 0;
        for i in robots {
            let list = by_cell(place[i] as usize);
            run[at..at + list.len()].copy_from_slice(list);
            at += list.len();
        }
    });
}

/// Up to this many robots, a list search checks every pair (a sweep of 5-robot runs
/// searches millions of times; the grid's set-up would cost more than its pairs).
const SMALL: usize = 16;

/// Robots per parallel part of a list search.
const PAR_CHUNK: usize = 4096;

/// Fills `out` with every robot's list, `scan(range, list, ends)` appending the lists
/// of robots `range` in order: in parallel parts that are concatenated in order, so
/// the result is the same for any thread count.
fn fill_lists(
    n: usize,
    out: &mut Neighbours,
    parts: &mut Parts,
    scan: impl Fn(std::ops::Range<usize>, &mut Vec<u32>, &mut Vec<usize>) + Sync,
) {
    if n <= PAR_CHUNK {
        // One part, straight into `out` (its list starts empty, so the ends are exact).
        scan(0..n, &mut out.list, &mut out.start);
    } else {
        scan_parts(n, parts, scan);
        for (list, ends) in parts.iter() {
            let base = out.list.len();
            out.list.extend_from_slice(list);
            out.start.extend(ends.iter().map(|e| e + base));
        }
    }
}

/// The lists of robots `0..n` in parts of [`PAR_CHUNK`], scanned in parallel: part k
/// holds the lists of robots `k·PAR_CHUNK..` and their ends within it.
fn scan_parts(
    n: usize,
    parts: &mut Parts,
    scan: impl Fn(std::ops::Range<usize>, &mut Vec<u32>, &mut Vec<usize>) + Sync,
) {
    use rayon::prelude::*;
    parts.resize_with(n.div_ceil(PAR_CHUNK), Default::default);
    parts
        .par_iter_mut()
        .enumerate()
        .for_each(|(k, (list, ends))| {
            let range = k * PAR_CHUNK..((k + 1) * PAR_CHUNK).min(n);
            list.clear();
            ends.clear();
            scan(range, list, ends);
        });
}

/// The neighbour search of a run: the exact lists within r at every talk, from
/// candidate lists (Verlet lists) within r + skin that are reused while they are
/// certain to hold every neighbour, and filtered exactly at each talk. The lists it
/// returns are always identical to [`neighbours_grid`]'s, so the trajectory does not
/// depend on when candidates are rebuilt.
///
/// Why reuse is exact: if every robot's displacement since the build, d_i, lies within
/// skin/2 of one common vector d̄, then |(z_i − z_j) − (b_i − b_j)| = |d_i − d_j| ≤ skin,
/// so a pair within r now was within r + skin at the build. d̄ is the centre of the
/// displacements' bounding box, so a formation moving together keeps its candidates
/// however far it travels. Where robots move every which way (a scattered start), the
/// candidates would not outlive a talk: after a build that lasted one talk, the next
/// few talks search within r directly, then candidates are tried again.
#[derive(Debug, Default)]
pub(crate) struct NeighbourSearch {
    scratch: GridScratch,
    candidates: Neighbours,
    /// Positions at the last build, and the skin it used; `None` before the first.
    base: Option<(Vec<f64>, Vec<f64>, f64)>,
    /// Talks the current candidates have served.
    served: u32,
    /// Direct searches left before candidates are tried again.
    direct_left: u32,
    /// Candidate builds so far (tests and profiles).
    pub builds: u64,
}

/// Skin of the candidate lists, as a fraction of r.
const SKIN: f64 = 0.1;
/// Direct searches after candidates that served a single talk.
const DIRECT_TALKS: u32 = 8;

impl NeighbourSearch {
    /// The exact neighbour lists within r of the robots at (xs, ys).
    pub fn find(&mut self, xs: &[f64], ys: &[f64], r: f64, out: &mut Neighbours) {
        if xs.len() <= SMALL {
            // Every pair directly: cheaper than checking whether candidates still hold.
            neighbours_grid(xs, ys, r, &mut self.scratch, out);
            return;
        }
        if self.valid(xs, ys) {
            self.served += 1;
            filter(xs, ys, r, &self.candidates, out, &mut self.scratch);
            return;
        }
        if self.base.is_some() && self.served <= 1 && self.direct_left == 0 {
            self.direct_left = DIRECT_TALKS;
        }
        if self.direct_left > 0 {
            self.direct_left -= 1;
            // Candidates that do not pay are not kept either: their memory (about
            // 1.6 lists and two coordinates per robot) goes back.
            self.base = None;
            self.candidates = Neighbours::default();
            self.served = 0;
            neighbours_grid(xs, ys, r, &mut self.scratch, out);
            return;
        }
        let skin = SKIN * r;
        neighbours_grid(xs, ys, r + skin, &mut self.scratch, &mut self.candidates);
        self.builds += 1;
        let (mut bx, mut by, _) = self.base.take().unwrap_or_default();
        bx.clear();
        bx.extend_from_slice(xs);
        by.clear();
        by.extend_from_slice(ys);
        self.base = Some((bx, by, skin));
        self.served = 1;
        filter(xs, ys, r, &self.candidates, out, &mut self.scratch);
    }

    /// Whether the candidates still hold every pair within r (see the type's doc).
    fn valid(&self, xs: &[f64], ys: &[f64]) -> bool {
        let Some((bx, by, skin)) = &self.base else {
            return false;
        };
        if bx.len() != xs.len() {
            return false;
        }
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for i in 0..xs.len() {
            let (dx, dy) = (xs[i] - bx[i], ys[i] - by[i]);
            x0 = x0.min(dx);
            x1 = x1.max(dx);
            y0 = y0.min(dy);
            y1 = y1.max(dy);
        }
        // Half the diagonal bounds every |d_i − d̄|; NaN fails the test.
        let (hx, hy) = ((x1 - x0) * 0.5, (y1 - y0) * 0.5);
        hx * hx + hy * hy <= skin * skin * 0.25
    }
}

/// The pairs of `candidates` within r, in the candidates' (increasing) order.
fn filter(
    xs: &[f64],
    ys: &[f64],
    r: f64,
    candidates: &Neighbours,
    out: &mut Neighbours,
    scratch: &mut GridScratch,
) {
    out.start.clear();
    out.list.clear();
    out.start.push(0);
    let r2 = r * r;
    // Positions interleaved: one load (and one bounds check) per candidate.
    let xy = &mut scratch.sxy;
    xy.clear();
    xy.extend(xs.iter().zip(ys).map(|(&x, &y)| [x, y]));
    let xy = &*xy;
    fill_lists(xs.len(), out, &mut scratch.parts, |range, list, ends| {
        for i in range {
            let cand = candidates.of(i);
            let first = list.len();
            list.resize(first + cand.len(), 0);
            let dst = &mut list[first..];
            let mut kept = 0;
            let [xi, yi] = xy[i];
            for &j in cand {
                let [xj, yj] = xy[j as usize];
                let (dx, dy) = (xi - xj, yi - yj);
                dst[kept] = j;
                kept += usize::from(dx * dx + dy * dy <= r2);
            }
            list.truncate(first + kept);
            ends.push(first + kept);
        }
    });
}

/// The O(n²) reference search the grid search is tested against.
#[cfg(test)]
pub(crate) fn neighbours_brute(xs: &[f64], ys: &[f64], r: f64) -> Neighbours {
    let n = xs.len();
    let mut out = Neighbours {
        start: vec![0],
        list: Vec::new(),
    };
    let r2 = r * r;
    for i in 0..n {
        for j in 0..n {
            if j != i {
                let (dx, dy) = (xs[i] - xs[j], ys[i] - ys[j]);
                if dx * dx + dy * dy <= r2 {
                    out.list.push(j as u32);
                }
            }
        }
        out.start.push(out.list.len());
    }
    out
}

/// Union–find over robot indices with path halving; a union keeps the smaller root,
/// so the result does not depend on the order of unions. Counts the sets.
struct UnionFind {
    parent: Vec<u32>,
    sets: usize,
}

impl UnionFind {
    fn new(n: usize) -> UnionFind {
        UnionFind {
            parent: (0..n as u32).collect(),
            sets: n,
        }
    }

    fn find(&mut self, mut a: u32) -> u32 {
        let p = &mut self.parent;
        while p[a as usize] != a {
            p[a as usize] = p[p[a as usize] as usize];
            a = p[a as usize];
        }
        a
    }

    fn union(&mut self, a: u32, b: u32) {
        let (a, b) = (self.find(a), self.find(b));
        if a != b {
            self.parent[a.max(b) as usize] = a.min(b);
            self.sets -= 1;
        }
    }
}

/// Number of connected components of the graph.
pub(crate) fn components(nb: &Neighbours) -> usize {
    count_components(nb, &mut ComponentScratch::default())
}

/// Counts the components of the graph at every talk, exactly, and cheaply while a
/// connected graph stays connected: after a search that finds one component it keeps a
/// spanning tree made only of edges no longer than [`TREE_REACH`]·r (when those alone
/// connect the graph). At the next talk, if every tree edge is still within r, every
/// tree edge is an edge of the new graph, so the graph is connected: one pass over n − 1
/// pairs instead of a search over every list. Otherwise it searches again. Robots have
/// to move about 0.2·r relative to each other to break a tree edge, so in a formation
/// the search is rare.
#[derive(Debug, Default)]
pub(crate) struct ComponentCounter {
    scratch: ComponentScratch,
    /// (robot, its parent in the tree), n − 1 pairs; empty when there is no certificate.
    tree: Vec<(u32, u32)>,
    /// Full searches so far (tests and profiles).
    pub searches: u64,
}

/// How long, as a fraction of r, the edges of the spanning tree may be.
pub(crate) const TREE_REACH: f64 = 0.8;

impl ComponentCounter {
    /// Number of components of `nb`, the exact lists within r of robots at (xs, ys).
    pub fn count(&mut self, nb: &Neighbours, xs: &[f64], ys: &[f64], r: f64) -> usize {
        let n = nb.robots();
        let within = |(a, b): (u32, u32), reach2: f64| {
            let (dx, dy) = (
                xs[a as usize] - xs[b as usize],
                ys[a as usize] - ys[b as usize],
            );
            dx * dx + dy * dy <= reach2
        };
        if n > 1 && self.tree.len() + 1 == n && self.tree.iter().all(|&e| within(e, r * r)) {
            return 1;
        }
        self.tree.clear();
        self.searches += 1;
        let count = count_components(nb, &mut self.scratch);
        if count == 1 && n > 1 {
            // The certificate: a depth-first tree over the short edges only.
            let reach2 = (TREE_REACH * r) * (TREE_REACH * r);
            let ComponentScratch { seen, stack } = &mut self.scratch;
            seen.clear();
            seen.resize(n, false);
            seen[0] = true;
            stack.clear();
            stack.push(0);
            while let Some(i) = stack.pop() {
                for &j in nb.of(i as usize) {
                    if !seen[j as usize] && within((i, j), reach2) {
                        seen[j as usize] = true;
                        self.tree.push((j, i));
                        stack.push(j);
                    }
                }
            }
            if self.tree.len() + 1 != n {
                self.tree.clear();
            }
        }
        count
    }
}

/// Reusable scratch of [`count_components`], so a talk allocates nothing once warm.
#[derive(Debug, Default)]
pub(crate) struct ComponentScratch {
    seen: Vec<bool>,
    stack: Vec<u32>,
}

/// Number of connected components, by depth-first search over the lists: each robot
/// is visited once and each list read once.
pub(crate) fn count_components(nb: &Neighbours, s: &mut ComponentScratch) -> usize {
    let n = nb.robots();
    s.seen.clear();
    s.seen.resize(n, false);
    s.stack.clear();
    let mut count = 0;
    for root in 0..n {
        if s.seen[root] {
            continue;
        }
        count += 1;
        s.seen[root] = true;
        s.stack.push(root as u32);
        while let Some(i) = s.stack.pop() {
            for &j in nb.of(i as usize) {
                if !s.seen[j as usize] {
                    s.seen[j as usize] = true;
                    s.stack.push(j);
                }
            }
        }
    }
    count
}

/// Components of the disc graph over `points` (radius r) without building its edges,
/// for one-off checks (validation, warnings): O(n log n) time and O(n) memory even
/// where every robot neighbours every other (a dense start has n² edges).
///
/// Points are binned into cells of side just under r/√2, so any two points of a cell
/// are neighbours; a cell's points are joined at once, and two cells up to two apart
/// are joined by the first pair within r found between them, if they are not joined
/// already.
pub(crate) fn components_of(points: &[DVec2], r: f64) -> usize {
    // A point that is not finite is nobody's neighbour: a component of its own.
    let finite: Vec<DVec2> = points
        .iter()
        .copied()
        .filter(|p| p.x.is_finite() && p.y.is_finite())
        .collect();
    let lone = points.len() - finite.len();
    let points = &finite[..];
    let n = points.len();
    if n == 0 {
        return lone;
    }
    let side = r / std::f64::consts::SQRT_2 * (1.0 - 1e-9);
    let lo = points.iter().fold(DVec2::new(f64::MAX, f64::MAX), |m, p| {
        DVec2::new(m.x.min(p.x), m.y.min(p.y))
    });
    let hi = points.iter().fold(DVec2::new(f64::MIN, f64::MIN), |m, p| {
        DVec2::new(m.x.max(p.x), m.y.max(p.y))
    });
    // Cell indices must be exact integers; where the extent is too many cells for
    // that (a tiny r over a wide spread), count over the exact neighbour lists instead.
    if !((hi.x - lo.x) / side < 1e15 && (hi.y - lo.y) / side < 1e15) {
        let xs: Vec<f64> = points.iter().map(|p| p.x).collect();
        let ys: Vec<f64> = points.iter().map(|p| p.y).collect();
        let mut nb = Neighbours::default();
        neighbours_grid(&xs, &ys, r, &mut GridScratch::default(), &mut nb);
        return components(&nb) + lone;
    }
    let cell = |p: DVec2| -> (i64, i64) {
        (
            libm::floor((p.x - lo.x) / side) as i64,
            libm::floor((p.y - lo.y) / side) as i64,
        )
    };
    let mut order: Vec<u32> = (0..n as u32).collect();
    let keys: Vec<(i64, i64)> = points.iter().map(|&p| cell(p)).collect();
    order.sort_unstable_by_key(|&i| (keys[i as usize], i));
    // Runs of one cell in `order`: (key, start, end).
    let mut cells: Vec<((i64, i64), usize, usize)> = Vec::new();
    for (pos, &i) in order.iter().enumerate() {
        match cells.last_mut() {
            Some((k, _, end)) if *k == keys[i as usize] => *end = pos + 1,
            _ => cells.push((keys[i as usize], pos, pos + 1)),
        }
    }
    let mut uf = UnionFind::new(n);
    for &(_, a, b) in &cells {
        for k in a + 1..b {
            uf.union(order[a], order[k]);
        }
    }
    let r2 = r * r;
    // Touching cells first: in a dense swarm they join everything, and the costlier
    // cells two apart (few of whose pairs are within r) are then skipped.
    for ring in 1..=2i64 {
        // Cells are sorted by (column, row), so as this cell advances, the first cell at
        // or after (column + dx, row − ring) only moves forward: one cursor per column
        // offset makes the scan linear (no search per neighbour cell).
        let mut cursor = [0usize; 3];
        for &((cx, cy), a0, a1) in &cells {
            for dx in 0..=ring {
                let col = cx.saturating_add(dx);
                let from = (col, cy.saturating_sub(ring));
                let at = &mut cursor[dx as usize];
                while *at < cells.len() && cells[*at].0 < from {
                    *at += 1;
                }
                for &((kx, ky), b0, b1) in cells[*at..]
                    .iter()
                    .take_while(|c| c.0 .0 == col && c.0 .1 <= cy.saturating_add(ring))
                {
                    let dy = ky - cy;
                    // Each pair of cells once (only those after this one), at this ring.
                    if (kx, ky) <= (cx, cy) || dx.max(dy.abs()) != ring {
                        continue;
                    }
                    join_first_pair(&mut uf, points, r2, &order[a0..a1], &order[b0..b1]);
                }
            }
        }
    }
    uf.sets + lone
}

/// Joins the cells holding points `a` and `b` by the first pair within √r2 found, unless
/// they are joined already.
fn join_first_pair(uf: &mut UnionFind, points: &[DVec2], r2: f64, a: &[u32], b: &[u32]) {
    if uf.find(a[0]) == uf.find(b[0]) {
        return;
    }
    for &i in a {
        for &j in b {
            if (points[i as usize] - points[j as usize]).length_squared() <= r2 {
                uf.union(i, j);
                return;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_chacha::rand_core::{RngCore, SeedableRng};

    #[test]
    fn grid_equals_brute_force_on_random_swarms() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for trial in 0..30 {
            let n = 1 + (rng.next_u32() % 400) as usize;
            let side = 1.0 + (rng.next_u32() % 60) as f64;
            let mut u = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
            let xs: Vec<f64> = (0..n).map(|_| u() * side - side / 3.0).collect();
            let ys: Vec<f64> = (0..n).map(|_| u() * side * 0.5).collect();
            let r = 0.5 + (trial % 5) as f64 * 0.7;
            let mut got = Neighbours::default();
            neighbours_grid(&xs, &ys, r, &mut GridScratch::default(), &mut got);
            let want = neighbours_brute(&xs, &ys, r);
            assert_eq!(got.start, want.start, "trial {trial}");
            assert_eq!(got.list, want.list, "trial {trial}");
        }
    }

    #[test]
    fn the_cell_ordered_scan_gives_the_same_lists() {
        // Both orders of the grid scan (cell order is for swarms of 5·10^4 and more),
        // over sizes of one and several parallel parts, against the brute force.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for n in [17, 900, 9000] {
            let side = (n as f64).sqrt() * 1.2;
            let mut u = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
            let xs: Vec<f64> = (0..n).map(|_| u() * side).collect();
            let ys: Vec<f64> = (0..n).map(|_| u() * side).collect();
            let mut got = Neighbours::default();
            let mut scratch = GridScratch::default();
            neighbours_grid_from(&xs, &ys, 2.0, &mut scratch, &mut got, 0);
            let want = neighbours_brute(&xs, &ys, 2.0);
            assert_eq!(got.start, want.start, "n = {n}");
            assert_eq!(got.list, want.list, "n = {n}");
        }
    }

    #[test]
    fn parallel_grid_search_equals_brute_force_on_a_big_swarm() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let mut u = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        let n = 9000; // more than one parallel chunk
        let xs: Vec<f64> = (0..n).map(|_| u() * 110.0).collect();
        let ys: Vec<f64> = (0..n).map(|_| u() * 110.0).collect();
        let mut got = Neighbours::default();
        neighbours_grid(&xs, &ys, 2.0, &mut GridScratch::default(), &mut got);
        let want = neighbours_brute(&xs, &ys, 2.0);
        assert_eq!(got.start, want.start);
        assert_eq!(got.list, want.list);
    }

    #[test]
    fn extreme_extents_keep_the_grid_small_and_the_answer_exact() {
        // Issue 11: a region of [[0, 0], [4, 1e308]] overflowed the row count (a panic),
        // and [[0, 0], [4, 9.2e18]] asked for tens of GB of cells.
        for (w, h) in [(4.0, 1e308), (4.0, 9.2e18), (1e19, 3.0), (1e300, 1e300)] {
            let xs = [0.0, 1.0, w, w * 0.5, 0.5];
            let ys = [0.0, 1.0, h, h * 0.25, 0.5];
            let g = CellGrid::over(w, h, 2.0, xs.len());
            assert!(
                g.cols * g.rows <= 4 * xs.len() + 16,
                "{w} × {h}: {} cells",
                g.cols * g.rows
            );
            assert!(g.cell[0] >= 2.0 && g.cell[1] >= 2.0);
            let mut got = Neighbours::default();
            neighbours_grid(&xs, &ys, 2.0, &mut GridScratch::default(), &mut got);
            let want = neighbours_brute(&xs, &ys, 2.0);
            assert_eq!((got.start, got.list), (want.start, want.list), "{w} × {h}");
        }
        // Non-finite points are components of their own; a tiny r over a wide spread
        // joins nothing by accident.
        let odd = [
            DVec2::new(f64::NAN, 0.0),
            DVec2::new(f64::NAN, 0.0),
            DVec2::new(f64::INFINITY, 0.0),
        ];
        assert_eq!(components_of(&odd, 2.0), 3);
        let far = [DVec2::new(1e7, 0.0), DVec2::new(2e7, 0.0)];
        assert_eq!(components_of(&far, 1e-12), 2);
        // Non-finite positions do not panic either (the simulation reports them).
        let xs = [0.0, f64::INFINITY, f64::NAN];
        let mut nb = Neighbours::default();
        neighbours_grid(&xs, &[0.0; 3], 2.0, &mut GridScratch::default(), &mut nb);
        assert_eq!(nb.robots(), 3);
    }

    #[test]
    fn components_without_edges_equal_components_of_the_full_graph() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for trial in 0..40 {
            let n = 1 + (rng.next_u32() % 300) as usize;
            let side = 1.0 + (rng.next_u32() % 40) as f64;
            let mut u = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
            let pts: Vec<DVec2> = (0..n)
                .map(|_| DVec2::new(u() * side, u() * side - 3.0))
                .collect();
            let r = 0.3 + (trial % 7) as f64 * 0.4;
            let xs: Vec<f64> = pts.iter().map(|p| p.x).collect();
            let ys: Vec<f64> = pts.iter().map(|p| p.y).collect();
            let want = components(&neighbours_brute(&xs, &ys, r));
            assert_eq!(components_of(&pts, r), want, "trial {trial}");
        }
    }

    #[test]
    fn reused_candidates_give_the_exact_lists_as_robots_move() {
        // A swarm drifting together (candidates reused over many talks) with some
        // robots wandering off, then scattering fast (direct searches): every talk's
        // lists equal the brute-force ones.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(13);
        let mut u = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        let n = 600;
        let mut xs: Vec<f64> = (0..n).map(|_| u() * 30.0).collect();
        let mut ys: Vec<f64> = (0..n).map(|_| u() * 30.0).collect();
        let vel: Vec<(f64, f64)> = (0..n).map(|_| (u() - 0.5, u() - 0.5)).collect();
        let mut search = NeighbourSearch::default();
        let mut got = Neighbours::default();
        for talk in 0..80 {
            let jitter = if talk < 50 { 0.004 } else { 0.3 };
            for i in 0..n {
                xs[i] += 0.12 + jitter * vel[i].0;
                ys[i] += 0.05 + jitter * vel[i].1;
            }
            search.find(&xs, &ys, 2.0, &mut got);
            let want = neighbours_brute(&xs, &ys, 2.0);
            assert_eq!(
                (&got.start, &got.list),
                (&want.start, &want.list),
                "talk {talk}"
            );
        }
        assert!(search.builds < 20, "{} builds in 80 talks", search.builds);
    }

    #[test]
    fn the_tree_certificate_counts_exactly_as_robots_drift_and_split() {
        // Robots on a line 1 m apart (r = 2) drift; from talk 30 on the last 20 move
        // away, which must split the graph at the talk their gap passes r, not later.
        let n = 100;
        let mut xs: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let mut ys = vec![0.0; n];
        let mut counter = ComponentCounter::default();
        let mut nb = Neighbours::default();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
        for talk in 0..60 {
            for i in 0..n {
                let wobble = (rng.next_u32() % 1000) as f64 * 1e-5;
                xs[i] += 0.1 + wobble + if talk >= 30 && i >= 80 { 0.05 } else { 0.0 };
                ys[i] += wobble;
            }
            nb = neighbours_brute(&xs, &ys, 2.0);
            assert_eq!(
                counter.count(&nb, &xs, &ys, 2.0),
                components(&nb),
                "talk {talk}"
            );
        }
        assert_eq!(components(&nb), 2);
        assert!(
            counter.searches < 40,
            "{} searches in 60 talks",
            counter.searches
        );
    }

    #[test]
    fn search_and_union_find_count_the_same_components() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        for trial in 0..40 {
            let n = 1 + (rng.next_u32() % 500) as usize;
            let side = 1.0 + (rng.next_u32() % 80) as f64;
            let mut u = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
            let xs: Vec<f64> = (0..n).map(|_| u() * side).collect();
            let ys: Vec<f64> = (0..n).map(|_| u() * side).collect();
            let nb = neighbours_brute(&xs, &ys, 1.0 + (trial % 3) as f64);
            let mut uf = UnionFind::new(n);
            for (i, j) in nb.edges() {
                uf.union(i as u32, j as u32);
            }
            assert_eq!(components(&nb), uf.sets, "trial {trial}");
        }
    }

    #[test]
    fn components_of_path_and_split() {
        let pts = [
            DVec2::new(0.0, 0.0),
            DVec2::new(1.5, 0.0),
            DVec2::new(3.0, 0.0),
        ];
        assert_eq!(components_of(&pts, 2.0), 1);
        let pts = [
            DVec2::new(0.0, 0.0),
            DVec2::new(1.5, 0.0),
            DVec2::new(9.0, 0.0),
        ];
        assert_eq!(components_of(&pts, 2.0), 2);
        // Exactly at r_c counts as a neighbour (|z_i − z_j| ≤ r_c).
        let pts = [DVec2::new(0.0, 0.0), DVec2::new(2.0, 0.0)];
        assert_eq!(components_of(&pts, 2.0), 1);
    }
}
