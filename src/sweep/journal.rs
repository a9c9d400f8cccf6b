//! `runs.csv`, the journal: one row per run, appended as runs finish (flushed every few
//! rows), read back by `--resume` (which drops a last line cut short by a kill) and by
//! `merge`; and its CSV codec, the one form a [`Row`] takes as text.

use std::collections::HashSet;
use std::fs;
use std::io::{BufWriter, Seek, Write};
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

use super::grid::RunGrid;
use super::row::{Failure, Outcome, Row};

/// `runs.csv` open for appending.
pub(crate) struct Journal {
    out: BufWriter<fs::File>,
    path: PathBuf,
    grid: RunGrid,
    /// Rows written since the last flush.
    unflushed: usize,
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
            f.write_all(csv_line(&header(grid))?.as_bytes())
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

    pub(crate) fn append(&mut self, row: &Row) -> Result<()> {
        let line = csv_line(&fields(&self.grid, row))?;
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
pub(crate) fn scan(path: &Path, grid: &RunGrid, mut each: impl FnMut(Row)) -> Result<u64> {
    scan_positions(path, grid, |row, _| each(row))
}

pub(super) fn open_reader(path: &Path, grid: &RunGrid) -> Result<csv::Reader<fs::File>> {
    let bad = |why: String| Error::Usage(format!("'{}': {why}", path.display()));
    let mut rdr = csv::ReaderBuilder::new()
        .flexible(true)
        .from_path(path)
        .map_err(|e| bad(e.to_string()))?;
    let want = header(grid);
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

pub(super) fn scan_positions(
    path: &Path,
    grid: &RunGrid,
    mut each: impl FnMut(Row, u64),
) -> Result<u64> {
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
                let row = parse_row(&rec, grid.keys.len()).map_err(|why| {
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

/// Appends the rows of another folder's journal to this journal (for `merge`).
pub(crate) fn append_from(journal: &mut Journal, dir: &Path, grid: &RunGrid) -> Result<u64> {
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

/// One CSV line (quoted as needed, newline included). Writing into memory cannot fail
/// and the fields are UTF-8, so an error here is a bug in the csv crate, reported.
pub(super) fn csv_line(fields: &[String]) -> Result<String> {
    let bug = |e: &dyn std::fmt::Display| Error::Runtime(format!("cannot encode a CSV row: {e}"));
    let mut w = csv::WriterBuilder::new().from_writer(Vec::new());
    w.write_record(fields).map_err(|e| bug(&e))?;
    let bytes = w.into_inner().map_err(|e| bug(&e))?;
    String::from_utf8(bytes).map_err(|e| bug(&e))
}

/// The columns after the grid keys' (the grid keys' come after `point`).
const TAIL: [&str; 28] = [
    "replicate",
    "seed",
    "converged",
    "converged_at",
    "formation_error",
    "max_abs_heading",
    "min_clearance",
    "collisions",
    "robot_collisions",
    "avoid_episodes",
    "robot_pairs_in_contact",
    "crashed",
    "recovered_at",
    "travel_speed",
    "messages_lost",
    "consensus_settled_at",
    "path_length",
    "control_effort",
    "connected_throughout",
    "max_components",
    "first_disconnected_at",
    "consensus_heading",
    "consensus_speed",
    "consensus_ref_x",
    "consensus_ref_y",
    "digest",
    "failure",
    "wall_ms",
];

fn tail() -> &'static [&'static str] {
    &TAIL
}

/// The header of `runs.csv` for this grid.
pub fn header(grid: &RunGrid) -> Vec<String> {
    let mut h = vec!["point".to_string()];
    h.extend(grid.keys.iter().map(|k| k.key.clone()));
    h.extend(tail().iter().map(|s| s.to_string()));
    h
}

fn opt(v: Option<f64>) -> String {
    v.map(|x| x.to_string()).unwrap_or_default()
}

/// The CSV fields of a row (floats in Rust's shortest round-trip form, so the text
/// reads back to the same bits).
pub fn fields(grid: &RunGrid, row: &Row) -> Vec<String> {
    let mut f = vec![row.point.to_string()];
    f.extend(grid.cells(row.point as usize));
    f.push(row.replicate.to_string());
    f.push(row.seed.to_string());
    f.push(row.converged().to_string());
    match &row.outcome {
        Some(o) => {
            f.push(opt(o.converged_at));
            f.push(o.formation_error.to_string());
            f.push(o.max_abs_heading.to_string());
            f.push(opt(o.min_clearance));
            f.push(o.collisions.to_string());
            f.push(o.robot_collisions.to_string());
            f.push(o.avoid_episodes.to_string());
            f.push(o.robot_pairs_in_contact.to_string());
            f.push(o.crashed.to_string());
            f.push(opt(o.recovered_at));
            f.push(o.travel_speed.to_string());
            f.push(o.messages_lost.to_string());
            f.push(opt(o.consensus_settled_at));
            f.push(o.path_length.to_string());
            f.push(o.control_effort.to_string());
            f.push(o.connected_throughout.to_string());
            f.push(o.max_components.to_string());
            f.push(opt(o.first_disconnected_at));
            f.extend(o.consensus.iter().map(|x| x.to_string()));
            f.push(o.digest.clone());
        }
        None => f.extend(std::iter::repeat_n(String::new(), 23)),
    }
    f.push(row.failure.name().to_string());
    f.push(format!("{:.3}", row.wall_ms));
    f
}

/// Reads a row back from its CSV fields (`n_keys` grid columns after `point`).
pub(crate) fn parse_row(
    rec: &csv::StringRecord,
    n_keys: usize,
) -> std::result::Result<Row, String> {
    let want = 1 + n_keys + tail().len();
    if rec.len() != want {
        return Err(format!("{} fields, expected {want}", rec.len()));
    }
    let at = |i: usize| rec.get(i).unwrap_or("");
    let t = 1 + n_keys;
    fn num<T: std::str::FromStr>(s: &str, what: &str) -> std::result::Result<T, String> {
        s.parse().map_err(|_| format!("{what}: cannot read {s:?}"))
    }
    let optf = |s: &str, what: &str| -> std::result::Result<Option<f64>, String> {
        if s.is_empty() {
            Ok(None)
        } else {
            num(s, what).map(Some)
        }
    };
    let failure = Failure::from_name(at(t + 26))
        .ok_or_else(|| format!("failure: unknown kind {:?}", at(t + 26)))?;
    let outcome = if at(t + 4).is_empty() {
        None
    } else {
        Some(Outcome {
            converged_at: optf(at(t + 3), "converged_at")?,
            formation_error: num(at(t + 4), "formation_error")?,
            max_abs_heading: num(at(t + 5), "max_abs_heading")?,
            min_clearance: optf(at(t + 6), "min_clearance")?,
            collisions: num(at(t + 7), "collisions")?,
            robot_collisions: num(at(t + 8), "robot_collisions")?,
            avoid_episodes: num(at(t + 9), "avoid_episodes")?,
            robot_pairs_in_contact: num(at(t + 10), "robot_pairs_in_contact")?,
            crashed: num(at(t + 11), "crashed")?,
            recovered_at: optf(at(t + 12), "recovered_at")?,
            travel_speed: num(at(t + 13), "travel_speed")?,
            messages_lost: num(at(t + 14), "messages_lost")?,
            consensus_settled_at: optf(at(t + 15), "consensus_settled_at")?,
            path_length: num(at(t + 16), "path_length")?,
            control_effort: num(at(t + 17), "control_effort")?,
            connected_throughout: num(at(t + 18), "connected_throughout")?,
            max_components: num(at(t + 19), "max_components")?,
            first_disconnected_at: optf(at(t + 20), "first_disconnected_at")?,
            consensus: [
                num(at(t + 21), "consensus_heading")?,
                num(at(t + 22), "consensus_speed")?,
                num(at(t + 23), "consensus_ref_x")?,
                num(at(t + 24), "consensus_ref_y")?,
            ],
            digest: at(t + 25).to_string(),
        })
    };
    Ok(Row {
        point: num(at(0), "point")?,
        replicate: num(at(t), "replicate")?,
        seed: num(at(t + 1), "seed")?,
        outcome,
        failure,
        wall_ms: num(at(t + 27), "wall_ms")?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::GridKey;

    #[test]
    fn a_row_reads_back_from_its_csv_fields_bit_for_bit() {
        let grid = RunGrid {
            keys: vec![GridKey {
                key: "avoidance.law".into(),
                values: vec!["sliding".into(), "angle".into()],
            }],
            replicates: 3,
            master_seed: 1,
        };
        let full = Row {
            point: 1,
            replicate: 2,
            seed: (1 << 62) + 12345,
            outcome: Some(Outcome {
                converged_at: Some(24.240000000000002),
                formation_error: 0.1 + 0.2,
                max_abs_heading: 1e-17,
                min_clearance: Some(-0.25),
                collisions: 3,
                robot_collisions: 4,
                avoid_episodes: 5,
                robot_pairs_in_contact: 2,
                crashed: 1,
                recovered_at: Some(7.5),
                travel_speed: 0.85,
                messages_lost: 12,
                consensus_settled_at: Some(4.3),
                path_length: 40.123456789,
                control_effort: 99.99,
                connected_throughout: false,
                max_components: 6,
                first_disconnected_at: Some(0.1),
                consensus: [1.5, 0.75, -2.0, 3.25],
                digest: "0123456789abcdef".into(),
            }),
            failure: Failure::GraphSplit,
            wall_ms: 4.5,
        };
        let empty = Row {
            outcome: None,
            failure: Failure::NoStart,
            ..full.clone()
        };
        for row in [full, empty] {
            let f = fields(&grid, &row);
            assert_eq!(f.len(), header(&grid).len());
            assert_eq!(f[1], "angle");
            let rec = csv::StringRecord::from(f);
            assert_eq!(parse_row(&rec, 1).unwrap(), row);
        }
    }
}
