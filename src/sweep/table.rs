//! The runs table: one [`Row`] per run, written as `runs.csv` (the journal a sweep
//! appends to as runs finish, and the file `--resume` reads) and, at the end, as
//! `runs.parquet` (typed columns, zstd). Both have the same columns in the same order,
//! sorted by run key (point, then replicate).

use std::path::Path;
use std::sync::Arc;

use arrow_array::builder::{
    BooleanBuilder, Float64Builder, Int64Builder, StringBuilder, UInt64Builder,
};
use arrow_array::{ArrayRef, RecordBatch};
use arrow_schema::{DataType, Field, Schema};

use crate::error::{Error, Result};

use super::grid::RunGrid;

/// Why a run did not converge (the first that applies; see `run::judge`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Failure {
    /// Converged: no failure.
    None,
    /// The random start could not be drawn for this seed.
    NoStart,
    /// A robot's state stopped being finite.
    NonFinite,
    /// The least clearance fell below `criteria.min_clearance`.
    Collision,
    /// Not converged, and the communication graph split during the run.
    GraphSplit,
    /// Not converged, with a final error within twice the threshold.
    NearThreshold,
    /// Not converged, for no reason above.
    NotConverged,
}

impl Failure {
    pub const ALL: [Failure; 7] = [
        Failure::None,
        Failure::NoStart,
        Failure::NonFinite,
        Failure::Collision,
        Failure::GraphSplit,
        Failure::NearThreshold,
        Failure::NotConverged,
    ];

    /// The `failure` column's text (empty for a converged run).
    pub fn name(self) -> &'static str {
        match self {
            Failure::None => "",
            Failure::NoStart => "no_start",
            Failure::NonFinite => "non_finite",
            Failure::Collision => "collision",
            Failure::GraphSplit => "graph_split",
            Failure::NearThreshold => "near_threshold",
            Failure::NotConverged => "not_converged",
        }
    }

    pub fn from_name(s: &str) -> Option<Failure> {
        Failure::ALL.into_iter().find(|f| f.name() == s)
    }
}

/// What a run that started measured.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    pub converged_at: Option<f64>,
    pub formation_error: f64,
    pub max_abs_heading: f64,
    pub min_clearance: Option<f64>,
    pub collisions: u64,
    pub robot_collisions: u64,
    pub avoid_episodes: u64,
    pub connected_throughout: bool,
    pub max_components: u64,
    /// First talk time at which the graph had more than one component, s.
    pub first_disconnected_at: Option<f64>,
    /// Robot 1's θ̃, ṽ, X̃, Ỹ at the end.
    pub consensus: [f64; 4],
    pub digest: String,
}

/// One run.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    pub point: u32,
    pub replicate: u64,
    pub seed: u64,
    /// None when the run could not start.
    pub outcome: Option<Outcome>,
    pub failure: Failure,
    /// Wall-clock time of the run, ms (the only column that differs between two
    /// computations of the same run).
    pub wall_ms: f64,
}

impl Row {
    pub fn key(&self) -> (u32, u64) {
        (self.point, self.replicate)
    }
    pub fn converged(&self) -> bool {
        self.failure == Failure::None
    }
}

/// The columns after the grid keys' (the grid keys' come after `point`).
const TAIL: [&str; 20] = [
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
            f.push(o.connected_throughout.to_string());
            f.push(o.max_components.to_string());
            f.push(opt(o.first_disconnected_at));
            f.extend(o.consensus.iter().map(|x| x.to_string()));
            f.push(o.digest.clone());
        }
        None => f.extend(std::iter::repeat_n(String::new(), 15)),
    }
    f.push(row.failure.name().to_string());
    f.push(format!("{:.3}", row.wall_ms));
    f
}

/// Reads a row back from its CSV fields (`n_keys` grid columns after `point`).
pub fn parse_row(rec: &csv::StringRecord, n_keys: usize) -> std::result::Result<Row, String> {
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
    let failure = Failure::from_name(at(t + 18))
        .ok_or_else(|| format!("failure: unknown kind {:?}", at(t + 18)))?;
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
            connected_throughout: num(at(t + 10), "connected_throughout")?,
            max_components: num(at(t + 11), "max_components")?,
            first_disconnected_at: optf(at(t + 12), "first_disconnected_at")?,
            consensus: [
                num(at(t + 13), "consensus_heading")?,
                num(at(t + 14), "consensus_speed")?,
                num(at(t + 15), "consensus_ref_x")?,
                num(at(t + 16), "consensus_ref_y")?,
            ],
            digest: at(t + 17).to_string(),
        })
    };
    Ok(Row {
        point: num(at(0), "point")?,
        replicate: num(at(t), "replicate")?,
        seed: num(at(t + 1), "seed")?,
        outcome,
        failure,
        wall_ms: num(at(t + 19), "wall_ms")?,
    })
}

/// Rows per Parquet row group (its encoded pages stay in memory until it is full).
pub const ROW_GROUP: usize = 4096;
/// Rows handed to the Parquet writer at a time.
const BATCH: usize = 1024;

/// Writes `runs.parquet` from rows in order, `ROW_GROUP` at a time.
pub struct ParquetRuns {
    grid: RunGrid,
    schema: Arc<Schema>,
    writer: parquet::arrow::ArrowWriter<std::fs::File>,
    pending: Vec<Row>,
    path: std::path::PathBuf,
}

fn pq_err(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Runtime(format!("cannot write '{}': {e}", path.display()))
}

impl ParquetRuns {
    pub fn create(path: &Path, grid: &RunGrid) -> Result<ParquetRuns> {
        let mut fields = vec![Field::new("point", DataType::UInt64, false)];
        for (k, g) in grid.keys.iter().enumerate() {
            fields.push(Field::new(&g.key, grid.column_type(k).arrow(), false));
        }
        let f64n = |n: &str, null: bool| Field::new(n, DataType::Float64, null);
        let u64n = |n: &str| Field::new(n, DataType::UInt64, true);
        let booln = |n: &str, null: bool| Field::new(n, DataType::Boolean, null);
        fields.extend([
            Field::new("replicate", DataType::UInt64, false),
            Field::new("seed", DataType::UInt64, false),
            booln("converged", false),
            f64n("converged_at", true),
            f64n("formation_error", true),
            f64n("max_abs_heading", true),
            f64n("min_clearance", true),
            u64n("collisions"),
            u64n("robot_collisions"),
            u64n("avoid_episodes"),
            booln("connected_throughout", true),
            u64n("max_components"),
            f64n("first_disconnected_at", true),
            f64n("consensus_heading", true),
            f64n("consensus_speed", true),
            f64n("consensus_ref_x", true),
            f64n("consensus_ref_y", true),
            Field::new("digest", DataType::Utf8, true),
            Field::new("failure", DataType::Utf8, false),
            f64n("wall_ms", false),
        ]);
        let schema = Arc::new(Schema::new(fields));
        let file = std::fs::File::create(path)
            .map_err(|e| Error::io(format!("cannot create '{}'", path.display()), e))?;
        let props = parquet::file::properties::WriterProperties::builder()
            .set_compression(parquet::basic::Compression::ZSTD(
                parquet::basic::ZstdLevel::default(),
            ))
            .set_max_row_group_size(ROW_GROUP)
            // No statistics and no page index: the writer keeps them for every row group
            // until it closes, so they would grow with the run count.
            .set_statistics_enabled(parquet::file::properties::EnabledStatistics::None)
            .set_offset_index_disabled(true)
            // Seeds, digests and measured values are nearly all distinct: a dictionary
            // would only cost memory; zstd takes the repeats.
            .set_dictionary_enabled(false)
            .build();
        let writer = parquet::arrow::ArrowWriter::try_new(file, schema.clone(), Some(props))
            .map_err(|e| pq_err(path, e))?;
        Ok(ParquetRuns {
            grid: grid.clone(),
            schema,
            writer,
            pending: Vec::with_capacity(BATCH),
            path: path.to_path_buf(),
        })
    }

    pub fn push(&mut self, row: Row) -> Result<()> {
        self.pending.push(row);
        if self.pending.len() >= BATCH {
            self.flush()?;
        }
        Ok(())
    }

    fn flush(&mut self) -> Result<()> {
        if self.pending.is_empty() {
            return Ok(());
        }
        let rows = std::mem::take(&mut self.pending);
        let mut cols: Vec<ArrayRef> = Vec::new();
        let u64col = |f: &dyn Fn(&Row) -> Option<u64>| -> ArrayRef {
            let mut b = UInt64Builder::with_capacity(rows.len());
            for r in &rows {
                b.append_option(f(r));
            }
            Arc::new(b.finish())
        };
        let f64col = |f: &dyn Fn(&Row) -> Option<f64>| -> ArrayRef {
            let mut b = Float64Builder::with_capacity(rows.len());
            for r in &rows {
                b.append_option(f(r));
            }
            Arc::new(b.finish())
        };
        let boolcol = |f: &dyn Fn(&Row) -> Option<bool>| -> ArrayRef {
            let mut b = BooleanBuilder::with_capacity(rows.len());
            for r in &rows {
                b.append_option(f(r));
            }
            Arc::new(b.finish())
        };
        let strcol = |f: &dyn Fn(&Row) -> Option<String>| -> ArrayRef {
            let mut b = StringBuilder::new();
            for r in &rows {
                b.append_option(f(r));
            }
            Arc::new(b.finish())
        };
        cols.push(u64col(&|r| Some(u64::from(r.point))));
        for k in 0..self.grid.keys.len() {
            let g = &self.grid;
            let col: ArrayRef = match g.column_type(k) {
                super::grid::ColumnType::Int => {
                    let mut b = Int64Builder::with_capacity(rows.len());
                    for r in &rows {
                        b.append_option(g.value(r.point as usize, k).as_integer());
                    }
                    Arc::new(b.finish())
                }
                super::grid::ColumnType::Float => f64col(&|r| {
                    let v = g.value(r.point as usize, k);
                    v.as_float().or(v.as_integer().map(|i| i as f64))
                }),
                super::grid::ColumnType::Bool => {
                    boolcol(&|r| g.value(r.point as usize, k).as_bool())
                }
                super::grid::ColumnType::Text => {
                    strcol(&|r| Some(g.cells(r.point as usize).swap_remove(k)))
                }
            };
            cols.push(col);
        }
        fn o(r: &Row) -> Option<&Outcome> {
            r.outcome.as_ref()
        }
        cols.push(u64col(&|r| Some(r.replicate)));
        cols.push(u64col(&|r| Some(r.seed)));
        cols.push(boolcol(&|r| Some(r.converged())));
        cols.push(f64col(&|r| o(r).and_then(|o| o.converged_at)));
        cols.push(f64col(&|r| o(r).map(|o| o.formation_error)));
        cols.push(f64col(&|r| o(r).map(|o| o.max_abs_heading)));
        cols.push(f64col(&|r| o(r).and_then(|o| o.min_clearance)));
        cols.push(u64col(&|r| o(r).map(|o| o.collisions)));
        cols.push(u64col(&|r| o(r).map(|o| o.robot_collisions)));
        cols.push(u64col(&|r| o(r).map(|o| o.avoid_episodes)));
        cols.push(boolcol(&|r| o(r).map(|o| o.connected_throughout)));
        cols.push(u64col(&|r| o(r).map(|o| o.max_components)));
        cols.push(f64col(&|r| o(r).and_then(|o| o.first_disconnected_at)));
        for i in 0..4 {
            cols.push(f64col(&|r| o(r).map(|o| o.consensus[i])));
        }
        cols.push(strcol(&|r| o(r).map(|o| o.digest.clone())));
        cols.push(strcol(&|r| Some(r.failure.name().to_string())));
        cols.push(f64col(&|r| Some(r.wall_ms)));
        let batch =
            RecordBatch::try_new(self.schema.clone(), cols).map_err(|e| pq_err(&self.path, e))?;
        self.writer.write(&batch).map_err(|e| pq_err(&self.path, e))
    }

    pub fn finish(mut self) -> Result<()> {
        self.flush()?;
        self.writer.close().map_err(|e| pq_err(&self.path, e))?;
        Ok(())
    }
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
