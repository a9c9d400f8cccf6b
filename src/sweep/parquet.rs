//! `runs.parquet`: the runs table as typed columns (zstd), the same columns in the same
//! order as `runs.csv`, written row group by row group from rows in run-key order.

use std::path::Path;

use parquet::data_type::ByteArray;

use crate::error::{Error, Result};
use crate::output::parquet::{write_error, Column, Kind, Table, Values};

use super::grid::{ColumnType, RunGrid};
use super::row::{Outcome, Row};

/// Rows per Parquet row group (its encoded pages stay in memory until it is full).
pub(crate) const ROW_GROUP: usize = 4096;
/// Rows handed to the Parquet writer at a time.
const BATCH: usize = 1024;

/// Writes `runs.parquet` from rows in order, `ROW_GROUP` at a time.
pub(crate) struct ParquetRuns {
    grid: RunGrid,
    writer: Table<std::fs::File>,
    pending: Vec<Row>,
    path: std::path::PathBuf,
}

/// The measured columns after the grid keys: name, type, nullable.
const MEASURED: &[(&str, Kind, bool)] = &[
    ("replicate", Kind::U64, false),
    ("seed", Kind::U64, false),
    ("converged", Kind::Bool, false),
    ("converged_at", Kind::F64, true),
    ("formation_error", Kind::F64, true),
    ("max_abs_heading", Kind::F64, true),
    ("min_clearance", Kind::F64, true),
    ("collisions", Kind::U64, true),
    ("robot_collisions", Kind::U64, true),
    ("avoid_episodes", Kind::U64, true),
    ("robot_pairs_in_contact", Kind::U64, true),
    ("crashed", Kind::U64, true),
    ("recovered_at", Kind::F64, true),
    ("travel_speed", Kind::F64, true),
    ("messages_lost", Kind::U64, true),
    ("consensus_settled_at", Kind::F64, true),
    ("path_length", Kind::F64, true),
    ("control_effort", Kind::F64, true),
    ("connected_throughout", Kind::Bool, true),
    ("max_components", Kind::U64, true),
    ("first_disconnected_at", Kind::F64, true),
    ("consensus_heading", Kind::F64, true),
    ("consensus_speed", Kind::F64, true),
    ("consensus_ref_x", Kind::F64, true),
    ("consensus_ref_y", Kind::F64, true),
    ("digest", Kind::Utf8, true),
    ("failure", Kind::Utf8, false),
    ("wall_ms", Kind::F64, false),
];

impl ColumnType {
    /// The Parquet column type of a grid key's values.
    fn kind(self) -> Kind {
        match self {
            ColumnType::Int => Kind::I64,
            ColumnType::Float => Kind::F64,
            ColumnType::Bool => Kind::Bool,
            ColumnType::Text => Kind::Utf8,
        }
    }
}

/// One batch's column of values, owned until the writer has taken them.
enum Owned {
    F64(Vec<f64>),
    F64Opt(Vec<Option<f64>>),
    I64(Vec<i64>),
    U64(Vec<u64>),
    U64Opt(Vec<Option<u64>>),
    Bool(Vec<bool>),
    BoolOpt(Vec<Option<bool>>),
    Utf8(Vec<ByteArray>),
    Utf8Opt(Vec<Option<ByteArray>>),
}

impl Owned {
    fn values(&self) -> Values<'_> {
        match self {
            Owned::F64(v) => Values::F64(v),
            Owned::F64Opt(v) => Values::F64Opt(v),
            Owned::I64(v) => Values::I64(v),
            Owned::U64(v) => Values::U64(v),
            Owned::U64Opt(v) => Values::U64Opt(v),
            Owned::Bool(v) => Values::Bool(v),
            Owned::BoolOpt(v) => Values::BoolOpt(v),
            Owned::Utf8(v) => Values::Utf8(v),
            Owned::Utf8Opt(v) => Values::Utf8Opt(v),
        }
    }
}

/// A non-null column's values: an error names the column if one is missing.
fn required<T>(name: &str, values: Vec<Option<T>>) -> Result<Vec<T>> {
    values
        .into_iter()
        .collect::<Option<Vec<T>>>()
        .ok_or_else(|| {
            Error::Runtime(format!(
                "runs.parquet: column '{name}' is missing a value in a row"
            ))
        })
}

fn text(s: String) -> ByteArray {
    s.into_bytes().into()
}

impl ParquetRuns {
    pub(crate) fn create(path: &Path, grid: &RunGrid) -> Result<ParquetRuns> {
        let mut columns = vec![Column::new("point", Kind::U64, false)];
        for (k, g) in grid.keys.iter().enumerate() {
            columns.push(Column::new(&g.key, grid.column_type(k).kind(), false));
        }
        for &(name, kind, nullable) in MEASURED {
            columns.push(Column::new(name, kind, nullable));
        }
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
            .set_dictionary_enabled(false);
        let writer = Table::new(file, columns, props).map_err(|e| write_error(path, e))?;
        Ok(ParquetRuns {
            grid: grid.clone(),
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
        let u64s = |f: &dyn Fn(&Row) -> Option<u64>| Owned::U64Opt(rows.iter().map(f).collect());
        let f64s = |f: &dyn Fn(&Row) -> Option<f64>| Owned::F64Opt(rows.iter().map(f).collect());
        fn o(r: &Row) -> Option<&Outcome> {
            r.outcome.as_ref()
        }
        let g = &self.grid;
        let mut cols = vec![Owned::U64(
            rows.iter().map(|r| u64::from(r.point)).collect(),
        )];
        for (k, key) in g.keys.iter().enumerate() {
            let at = |r: &Row| g.value(r.point as usize, k);
            cols.push(match g.column_type(k) {
                ColumnType::Int => Owned::I64(required(
                    &key.key,
                    rows.iter().map(|r| at(r).as_integer()).collect(),
                )?),
                ColumnType::Float => Owned::F64(required(
                    &key.key,
                    rows.iter()
                        .map(|r| {
                            let v = at(r);
                            v.as_float().or(v.as_integer().map(|i| i as f64))
                        })
                        .collect(),
                )?),
                ColumnType::Bool => Owned::Bool(required(
                    &key.key,
                    rows.iter().map(|r| at(r).as_bool()).collect(),
                )?),
                ColumnType::Text => Owned::Utf8(
                    rows.iter()
                        .map(|r| text(g.cells(r.point as usize).swap_remove(k)))
                        .collect(),
                ),
            });
        }
        cols.push(Owned::U64(rows.iter().map(|r| r.replicate).collect()));
        cols.push(Owned::U64(rows.iter().map(|r| r.seed).collect()));
        cols.push(Owned::Bool(rows.iter().map(Row::converged).collect()));
        cols.push(f64s(&|r| o(r).and_then(|o| o.converged_at)));
        cols.push(f64s(&|r| o(r).map(|o| o.formation_error)));
        cols.push(f64s(&|r| o(r).map(|o| o.max_abs_heading)));
        cols.push(f64s(&|r| o(r).and_then(|o| o.min_clearance)));
        cols.push(u64s(&|r| o(r).map(|o| o.collisions)));
        cols.push(u64s(&|r| o(r).map(|o| o.robot_collisions)));
        cols.push(u64s(&|r| o(r).map(|o| o.avoid_episodes)));
        cols.push(u64s(&|r| o(r).map(|o| o.robot_pairs_in_contact)));
        cols.push(u64s(&|r| o(r).map(|o| o.crashed)));
        cols.push(f64s(&|r| o(r).and_then(|o| o.recovered_at)));
        cols.push(f64s(&|r| o(r).map(|o| o.travel_speed)));
        cols.push(u64s(&|r| o(r).map(|o| o.messages_lost)));
        cols.push(f64s(&|r| o(r).and_then(|o| o.consensus_settled_at)));
        cols.push(f64s(&|r| o(r).map(|o| o.path_length)));
        cols.push(f64s(&|r| o(r).map(|o| o.control_effort)));
        cols.push(Owned::BoolOpt(
            rows.iter()
                .map(|r| o(r).map(|o| o.connected_throughout))
                .collect(),
        ));
        cols.push(u64s(&|r| o(r).map(|o| o.max_components)));
        cols.push(f64s(&|r| o(r).and_then(|o| o.first_disconnected_at)));
        for i in 0..4 {
            cols.push(f64s(&|r| o(r).map(|o| o.consensus[i])));
        }
        cols.push(Owned::Utf8Opt(
            rows.iter()
                .map(|r| o(r).map(|o| text(o.digest.clone())))
                .collect(),
        ));
        cols.push(Owned::Utf8(
            rows.iter()
                .map(|r| text(r.failure.name().to_string()))
                .collect(),
        ));
        cols.push(Owned::F64(rows.iter().map(|r| r.wall_ms).collect()));
        let batch: Vec<Values<'_>> = cols.iter().map(Owned::values).collect();
        self.writer
            .write(&batch)
            .map_err(|e| write_error(&self.path, e))
    }

    pub fn finish(mut self) -> Result<()> {
        self.flush()?;
        self.writer.close().map_err(|e| write_error(&self.path, e))
    }
}
