//! The finishing pass: from the journal, `runs.csv` sorted by run key, `runs.parquet`,
//! `stats.json` and `stats.md`, and what is missing, repeated or unexpected.

use std::fs;
use std::io::{BufWriter, Seek, Write};
use std::path::Path;

use crate::error::{Error, Result};

use super::grid::RunGrid;
use super::journal::{self, open_reader, scan, scan_positions};
use super::key::Shard;
use super::parquet::ParquetRuns;
use super::row::Row;
use super::stats::{self, PointStats, StatsBuilder};
use crate::output::dir::write_atomic;

/// Runs named in a report: the first few, and how many in all.
#[derive(Clone, Debug, Default)]
pub struct RunList {
    /// How many runs in all.
    pub count: u64,
    /// The first few (point, replicate), at most 20.
    pub first: Vec<(u32, u64)>,
}

impl RunList {
    const SHOWN: usize = 20;
    fn add(&mut self, k: (u32, u64)) {
        self.count += 1;
        if self.first.len() < Self::SHOWN {
            self.first.push(k);
        }
    }
    /// `point 3 replicate 17, …, and 40 more`.
    pub(crate) fn describe(&self) -> String {
        let mut s: Vec<String> = self
            .first
            .iter()
            .map(|(p, r)| format!("point {p} replicate {r}"))
            .collect();
        if self.count > self.first.len() as u64 {
            s.push(format!("and {} more", self.count - self.first.len() as u64));
        }
        s.join(", ")
    }
}

/// What [`finish`] found.
#[derive(Debug, Default)]
pub struct Finished {
    /// Rows written to the table (one per expected run).
    pub rows: u64,
    /// Runs expected but not in the journal.
    pub missing: RunList,
    /// Runs present more than once (the first copy is kept).
    pub duplicated: RunList,
    /// Rows that do not belong to the runs meant (another shard's, or another grid's).
    pub unexpected: RunList,
    /// Per grid point statistics, every point.
    pub stats: Vec<PointStats>,
}

/// Writes `runs.csv` (sorted), `runs.parquet`, `stats.json` and `stats.md` from the
/// journal, and returns what is missing or repeated. Rows that are already in order
/// are streamed; otherwise an index of (key, offset) is sorted — 24 bytes a run.
pub fn finish(
    dir: &Path,
    grid: &RunGrid,
    shard: Option<Shard>,
    title: &str,
    reproduce: &str,
) -> Result<Finished> {
    let journal = dir.join("runs.csv");
    let order = run_order(&journal, grid)?;
    let tmp_csv = dir.join(".runs.csv.tmp");
    let tmp_pq = dir.join(".runs.parquet.tmp");
    let io = |p: &Path, e| Error::io(format!("cannot write '{}'", p.display()), e);
    let mut csv_out = BufWriter::new(fs::File::create(&tmp_csv).map_err(|e| io(&tmp_csv, e))?);
    csv_out
        .write_all(journal::csv_line(&journal::header(grid))?.as_bytes())
        .map_err(|e| io(&tmp_csv, e))?;
    let mut pq = ParquetRuns::create(&tmp_pq, grid)?;
    let mut f = Finished::default();
    let mut expected = grid.runs(shard).peekable();
    let mut prev: Option<(u32, u64)> = None;
    in_run_order(&journal, grid, order.as_deref(), |row| {
        let k = row.key();
        if prev == Some(k) {
            f.duplicated.add(k);
            return Ok(());
        }
        prev = Some(k);
        while let Some(e) = expected.next_if(|&e| e < k) {
            f.missing.add(e);
        }
        if expected.next_if_eq(&k).is_none() {
            f.unexpected.add(k);
            return Ok(());
        }
        f.rows += 1;
        csv_out
            .write_all(journal::csv_line(&journal::fields(grid, &row))?.as_bytes())
            .map_err(|e| io(&tmp_csv, e))?;
        pq.push(row)
    })?;
    for e in expected {
        f.missing.add(e);
    }
    csv_out.flush().map_err(|e| io(&tmp_csv, e))?;
    drop(csv_out);
    pq.finish()?;
    f.stats = stats_of(&tmp_csv, grid)?;
    write_stats(dir, &f.stats, grid, title, reproduce)?;
    fs::rename(&tmp_pq, dir.join("runs.parquet")).map_err(|e| io(&tmp_pq, e))?;
    fs::rename(&tmp_csv, &journal).map_err(|e| io(&journal, e))?;
    Ok(f)
}

/// `None` when the journal's rows are already in run-key order (they are streamed);
/// otherwise an index of (key, byte offset), sorted — 24 bytes a run. Stable: of two
/// copies of a run, the first written stays first.
type RunIndex = Vec<((u32, u64), u64)>;

fn run_order(journal: &Path, grid: &RunGrid) -> Result<Option<RunIndex>> {
    let mut sorted = true;
    let mut last: Option<(u32, u64)> = None;
    scan(journal, grid, |row| {
        let k = row.key();
        if last.is_some_and(|l| l >= k) {
            sorted = false;
        }
        last = Some(k);
    })?;
    if sorted {
        return Ok(None);
    }
    let mut index = RunIndex::new();
    scan_positions(journal, grid, |row, at| index.push((row.key(), at)))?;
    index.sort_by_key(|e| e.0);
    Ok(Some(index))
}

/// Calls `take` with the journal's rows in run-key order: as written, or by `index`.
/// Stops at the first error.
fn in_run_order(
    journal: &Path,
    grid: &RunGrid,
    index: Option<&[((u32, u64), u64)]>,
    mut take: impl FnMut(Row) -> Result<()>,
) -> Result<()> {
    let Some(index) = index else {
        let mut err = Ok(());
        scan(journal, grid, |row| {
            if err.is_ok() {
                err = take(row);
            }
        })?;
        return err;
    };
    let bad = |e: csv::Error| Error::Runtime(format!("cannot read '{}': {e}", journal.display()));
    let mut rdr = open_reader(journal, grid)?;
    let mut rec = csv::StringRecord::new();
    for (_, at) in index {
        let mut pos = csv::Position::new();
        pos.set_byte(*at);
        rdr.seek(pos).map_err(bad)?;
        rdr.read_record(&mut rec).map_err(bad)?;
        take(journal::parse_row(&rec, grid.keys.len()).map_err(Error::Runtime)?)?;
    }
    Ok(())
}

/// `stats.json` and `stats.md`.
fn write_stats(
    dir: &Path,
    stats: &[PointStats],
    grid: &RunGrid,
    title: &str,
    reproduce: &str,
) -> Result<()> {
    let mut json = serde_json::to_string_pretty(stats)
        .map_err(|e| Error::Runtime(format!("cannot encode stats.json: {e}")))?;
    json.push('\n');
    write_atomic(&dir.join("stats.json"), json.as_bytes())?;
    write_atomic(
        &dir.join("stats.md"),
        stats::markdown(title, grid, stats, reproduce).as_bytes(),
    )
}

/// The per-point statistics of a runs table sorted by point (`runs.csv` as written):
/// one pass, then a few more over the rows of any point with more values than
/// [`stats::KEPT`], so memory does not grow with the run count.
pub(crate) fn stats_of(path: &Path, grid: &RunGrid) -> Result<Vec<PointStats>> {
    let mut st = StatsBuilder::new(grid);
    // Byte range of each point's rows.
    let mut ranges: Vec<(u64, u64)> = vec![(0, 0); grid.point_count()];
    let mut last: Option<usize> = None;
    let end = scan_positions(path, grid, |row, at| {
        let p = row.point as usize;
        if let Some(l) = last {
            if l != p && l < ranges.len() {
                ranges[l].1 = at;
            }
        }
        if last != Some(p) && p < ranges.len() {
            ranges[p].0 = at;
        }
        last = Some(p);
        if p < ranges.len() {
            st.add(&row);
        }
    })?;
    if let Some(l) = last.filter(|&l| l < ranges.len()) {
        ranges[l].1 = end;
    }
    let (mut stats, pending) = st.finish();
    if pending.is_empty() {
        return Ok(stats);
    }
    let mut failed: Option<Error> = None;
    let n_keys = grid.keys.len();
    stats::refine(&mut stats, &pending, &mut |point, metric, f| {
        let (a, b) = ranges[point];
        let mut read = || -> Result<()> {
            let io = |e| Error::io(format!("cannot read '{}'", path.display()), e);
            let mut file = fs::File::open(path).map_err(io)?;
            file.seek(std::io::SeekFrom::Start(a)).map_err(io)?;
            let mut rdr = csv::ReaderBuilder::new()
                .has_headers(false)
                .from_reader(std::io::Read::take(file, b - a));
            let mut rec = csv::StringRecord::new();
            while rdr
                .read_record(&mut rec)
                .map_err(|e| Error::Runtime(format!("cannot read '{}': {e}", path.display())))?
            {
                let row = journal::parse_row(&rec, n_keys).map_err(Error::Runtime)?;
                if let Some(x) = metric.of(&row) {
                    f(x);
                }
            }
            Ok(())
        };
        if failed.is_none() {
            if let Err(e) = read() {
                failed = Some(e);
            }
        }
    });
    match failed {
        Some(e) => Err(e),
        None => Ok(stats),
    }
}
