//! A sweep's output folder: `manifest.json` (which sweep, which shard, how far),
//! `runs.csv` (the journal: rows appended as runs finish, read back by `--resume` and
//! `merge`), and at the end `runs.parquet`, `stats.json` and `stats.md`, all written
//! from the journal in run-key order.

use std::collections::HashSet;
use std::fs;
use std::io::{BufWriter, Seek, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::output::dir::write_atomic;

use super::grid::RunGrid;
use super::key::Shard;
use super::spec::Criteria;
use super::stats::{self, PointStats, StatsBuilder};
use super::table::{self, ParquetRuns, Row};

/// The manifest's `format`.
pub const FORMAT: &str = "formation-sim sweep 1";

/// Files this program writes in a sweep folder (`--force` removes these only).
pub const OWNED: [&str; 6] = [
    "manifest.json",
    "runs.csv",
    "runs.parquet",
    "stats.json",
    "stats.md",
    "plots",
];

/// `manifest.json`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Manifest {
    pub format: String,
    pub program_version: String,
    /// The sweep's name.
    pub sweep: String,
    pub sweep_file: String,
    pub base_scenario: String,
    /// FNV-1a of the sweep file and the base scenario (16 hex digits).
    pub sweep_hash: String,
    pub grid: RunGrid,
    pub criteria: Criteria,
    /// The longest run's simulated time, s (the time axis of the plots).
    pub duration: f64,
    /// This folder's shard, or null for a whole sweep (or a merge).
    pub shard: Option<Shard>,
    /// The shards a merge was made of.
    #[serde(default)]
    pub merged_from: Vec<Option<Shard>>,
    /// Runs this folder is meant to hold (its shard's, or all).
    pub runs_total: u64,
    /// Distinct runs it holds.
    pub runs_done: u64,
    /// Whether every run meant is here.
    pub complete: bool,
}

impl Manifest {
    pub fn read(dir: &Path) -> Result<Manifest> {
        let path = dir.join("manifest.json");
        let text = fs::read_to_string(&path)
            .map_err(|e| Error::io(format!("cannot read '{}'", path.display()), e))?;
        let m: Manifest = serde_json::from_str(&text).map_err(|e| {
            Error::Usage(format!(
                "'{}' is not a sweep manifest of this program: {e}",
                path.display()
            ))
        })?;
        if m.format != FORMAT {
            return Err(Error::Usage(format!(
                "'{}': format {:?}, this program reads {FORMAT:?}",
                path.display(),
                m.format
            )));
        }
        // A hand-edited manifest must still describe a grid this program could have
        // written (an empty value list would leave no grid point to divide by).
        let points = m
            .grid
            .keys
            .iter()
            .try_fold(1usize, |acc, k| acc.checked_mul(k.values.len()));
        let why = if m.grid.keys.iter().any(|k| k.values.is_empty()) {
            Some("a grid key has no values")
        } else if points.is_none_or(|n| n > super::spec::MAX_POINTS) {
            Some("the grid has too many points")
        } else if m.grid.replicates == 0
            || (points.unwrap_or(0) as u64)
                .checked_mul(m.grid.replicates)
                .is_none_or(|n| n > super::spec::MAX_RUNS)
        {
            Some("replicates is 0 or the run count is too large")
        } else if !(m.duration.is_finite() && m.duration > 0.0) {
            Some("duration is not a positive number")
        } else {
            None
        };
        if let Some(why) = why {
            return Err(Error::Usage(format!(
                "'{}' is damaged: {why}; run the sweep again into a new folder, or with --force",
                path.display()
            )));
        }
        Ok(m)
    }

    pub fn write(&self, dir: &Path) -> Result<()> {
        let mut json = serde_json::to_string_pretty(self)
            .map_err(|e| Error::Runtime(format!("cannot encode manifest.json: {e}")))?;
        json.push('\n');
        write_atomic(&dir.join("manifest.json"), json.as_bytes())
    }
}

/// `runs.csv` open for appending.
pub struct Journal {
    out: BufWriter<fs::File>,
    path: PathBuf,
    grid: RunGrid,
    /// Rows written since the last flush.
    unflushed: usize,
}

fn csv_line(fields: &[String]) -> String {
    let mut w = csv::WriterBuilder::new().from_writer(Vec::new());
    let _ = w.write_record(fields);
    String::from_utf8(w.into_inner().unwrap_or_default()).unwrap_or_default()
}

impl Journal {
    /// Opens `dir/runs.csv`: a new one with its header, or (`resume`) the one there,
    /// whose runs are returned so they are not run again. A last line cut short by a
    /// kill is dropped.
    pub fn open(
        dir: &Path,
        grid: &RunGrid,
        resume: bool,
    ) -> Result<(Journal, HashSet<(u32, u64)>)> {
        let path = dir.join("runs.csv");
        let io = |what: &str, e| Error::io(format!("cannot {what} '{}'", path.display()), e);
        let mut done = HashSet::new();
        let file = if resume && path.exists() {
            let keep = scan(&path, grid, |row| {
                done.insert(row.key());
            })?;
            let f = fs::OpenOptions::new()
                .read(true)
                .write(true)
                .open(&path)
                .map_err(|e| io("open", e))?;
            f.set_len(keep).map_err(|e| io("truncate", e))?;
            let mut f = f;
            f.seek(std::io::SeekFrom::End(0))
                .map_err(|e| io("seek", e))?;
            f
        } else {
            let mut f = fs::File::create(&path).map_err(|e| io("create", e))?;
            f.write_all(csv_line(&table::header(grid)).as_bytes())
                .map_err(|e| io("write", e))?;
            f
        };
        Ok((
            Journal {
                out: BufWriter::new(file),
                path,
                grid: grid.clone(),
                unflushed: 0,
            },
            done,
        ))
    }

    pub fn append(&mut self, row: &Row) -> Result<()> {
        let line = csv_line(&table::fields(&self.grid, row));
        self.unflushed += 1;
        self.out
            .write_all(line.as_bytes())
            .map_err(|e| Error::io(format!("cannot write '{}'", self.path.display()), e))
    }

    /// Hands the rows written so far to the operating system.
    pub fn flush(&mut self) -> Result<()> {
        if self.unflushed == 0 {
            return Ok(());
        }
        self.unflushed = 0;
        self.out
            .flush()
            .map_err(|e| Error::io(format!("cannot write '{}'", self.path.display()), e))
    }
}

/// Reads every complete row of a journal in file order; returns the byte length of
/// the complete part (a last line without its newline is not counted).
pub fn scan(path: &Path, grid: &RunGrid, mut each: impl FnMut(Row)) -> Result<u64> {
    scan_positions(path, grid, |row, _| each(row))
}

fn open_reader(path: &Path, grid: &RunGrid) -> Result<csv::Reader<fs::File>> {
    let bad = |why: String| Error::Usage(format!("'{}': {why}", path.display()));
    let mut rdr = csv::ReaderBuilder::new()
        .flexible(true)
        .from_path(path)
        .map_err(|e| bad(e.to_string()))?;
    let want = table::header(grid);
    let got: Vec<String> = rdr
        .headers()
        .map_err(|e| bad(e.to_string()))?
        .iter()
        .map(str::to_string)
        .collect();
    if got != want {
        return Err(bad(format!(
            "its columns are not this sweep's (got {}, expected {})",
            got.join(","),
            want.join(",")
        )));
    }
    Ok(rdr)
}

fn scan_positions(path: &Path, grid: &RunGrid, mut each: impl FnMut(Row, u64)) -> Result<u64> {
    let bad = |why: String| Error::Usage(format!("'{}': {why}", path.display()));
    let len = fs::metadata(path)
        .map_err(|e| Error::io(format!("cannot read '{}'", path.display()), e))?
        .len();
    let mut rdr = open_reader(path, grid)?;
    let mut rec = csv::StringRecord::new();
    let mut keep = rdr.position().byte();
    loop {
        let at = rdr.position().byte();
        match rdr.read_record(&mut rec) {
            Ok(false) => break,
            Ok(true) => {
                let end = rdr.position().byte();
                // The last line of a killed sweep may be cut short: no newline at its
                // end. It is dropped (and run again).
                if end >= len && !ends_with_newline(path, len)? {
                    break;
                }
                let row = table::parse_row(&rec, grid.keys.len()).map_err(|why| {
                    bad(format!(
                        "line {}: {why}",
                        rec.position().map_or(0, |p| p.line())
                    ))
                })?;
                each(row, at);
                keep = end;
            }
            Err(e) => return Err(bad(e.to_string())),
        }
    }
    Ok(keep)
}

fn ends_with_newline(path: &Path, len: u64) -> Result<bool> {
    use std::io::Read;
    if len == 0 {
        return Ok(false);
    }
    let mut f = fs::File::open(path)
        .map_err(|e| Error::io(format!("cannot read '{}'", path.display()), e))?;
    f.seek(std::io::SeekFrom::Start(len - 1))
        .map_err(|e| Error::io(format!("cannot read '{}'", path.display()), e))?;
    let mut b = [0u8; 1];
    f.read_exact(&mut b)
        .map_err(|e| Error::io(format!("cannot read '{}'", path.display()), e))?;
    Ok(b[0] == b'\n')
}

/// Runs named in a report: the first few, and how many in all.
#[derive(Clone, Debug, Default)]
pub struct RunList {
    pub count: u64,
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
    pub fn describe(&self) -> String {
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
    pub rows: u64,
    pub missing: RunList,
    pub duplicated: RunList,
    /// Rows that do not belong to the runs meant (another shard's, or another grid's).
    pub unexpected: RunList,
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
    let mut sorted = true;
    let mut last: Option<(u32, u64)> = None;
    scan(&journal, grid, |row| {
        let k = row.key();
        if last.is_some_and(|l| l >= k) {
            sorted = false;
        }
        last = Some(k);
    })?;
    let mut index: Vec<((u32, u64), u64)> = Vec::new();
    if !sorted {
        scan_positions(&journal, grid, |row, at| index.push((row.key(), at)))?;
        // Stable: of two copies of a run, the first written stays first.
        index.sort_by_key(|e| e.0);
    }

    let tmp_csv = dir.join(".runs.csv.tmp");
    let tmp_pq = dir.join(".runs.parquet.tmp");
    let io = |p: &Path, e| Error::io(format!("cannot write '{}'", p.display()), e);
    let mut csv_out = BufWriter::new(fs::File::create(&tmp_csv).map_err(|e| io(&tmp_csv, e))?);
    csv_out
        .write_all(csv_line(&table::header(grid)).as_bytes())
        .map_err(|e| io(&tmp_csv, e))?;
    let mut pq = ParquetRuns::create(&tmp_pq, grid)?;
    let mut f = Finished::default();
    let mut expected = grid.runs(shard).peekable();
    let mut prev: Option<(u32, u64)> = None;
    let mut take = |row: Row, f: &mut Finished| -> Result<()> {
        let k = row.key();
        if prev == Some(k) {
            f.duplicated.add(k);
            return Ok(());
        }
        prev = Some(k);
        while let Some(&e) = expected.peek() {
            if e < k {
                f.missing.add(e);
                expected.next();
            } else {
                break;
            }
        }
        if expected.peek() == Some(&k) {
            expected.next();
        } else {
            f.unexpected.add(k);
            return Ok(());
        }
        f.rows += 1;
        csv_out
            .write_all(csv_line(&table::fields(grid, &row)).as_bytes())
            .map_err(|e| io(&tmp_csv, e))?;
        pq.push(row)
    };
    if sorted {
        let mut err = Ok(());
        scan(&journal, grid, |row| {
            if err.is_ok() {
                err = take(row, &mut f);
            }
        })?;
        err?;
    } else {
        let mut rdr = open_reader(&journal, grid)?;
        let mut rec = csv::StringRecord::new();
        for (_, at) in &index {
            let mut pos = csv::Position::new();
            pos.set_byte(*at);
            rdr.seek(pos)
                .map_err(|e| Error::Runtime(format!("cannot read '{}': {e}", journal.display())))?;
            rdr.read_record(&mut rec)
                .map_err(|e| Error::Runtime(format!("cannot read '{}': {e}", journal.display())))?;
            let row = table::parse_row(&rec, grid.keys.len()).map_err(Error::Runtime)?;
            take(row, &mut f)?;
        }
    }
    // (The closure's last use ends its borrows of `expected` and the writers.)
    for e in expected {
        f.missing.add(e);
    }
    csv_out.flush().map_err(|e| io(&tmp_csv, e))?;
    drop(csv_out);
    pq.finish()?;
    f.stats = stats_of(&tmp_csv, grid)?;
    let mut json = serde_json::to_string_pretty(&f.stats)
        .map_err(|e| Error::Runtime(format!("cannot encode stats.json: {e}")))?;
    json.push('\n');
    write_atomic(&dir.join("stats.json"), json.as_bytes())?;
    write_atomic(
        &dir.join("stats.md"),
        stats::markdown(title, grid, &f.stats, reproduce).as_bytes(),
    )?;
    fs::rename(&tmp_pq, dir.join("runs.parquet")).map_err(|e| io(&tmp_pq, e))?;
    fs::rename(&tmp_csv, &journal).map_err(|e| io(&journal, e))?;
    Ok(f)
}

/// The per-point statistics of a runs table sorted by point (`runs.csv` as written):
/// one pass, then a few more over the rows of any point with more values than
/// [`stats::KEPT`], so memory does not grow with the run count.
pub fn stats_of(path: &Path, grid: &RunGrid) -> Result<Vec<PointStats>> {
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
                let row = table::parse_row(&rec, n_keys).map_err(Error::Runtime)?;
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

/// Rows of a finished `runs.csv`, in file order (for plots and tests).
pub fn read_rows(dir: &Path, grid: &RunGrid) -> Result<Vec<Row>> {
    let mut rows = Vec::new();
    scan(&dir.join("runs.csv"), grid, |r| rows.push(r))?;
    Ok(rows)
}

/// Appends the rows of another folder's journal to this journal (for `merge`).
pub fn append_from(journal: &mut Journal, dir: &Path, grid: &RunGrid) -> Result<u64> {
    let mut n = 0;
    let mut err = Ok(());
    scan(&dir.join("runs.csv"), grid, |row| {
        if err.is_ok() {
            n += 1;
            err = journal.append(&row);
        }
    })?;
    err?;
    journal.flush()?;
    Ok(n)
}
