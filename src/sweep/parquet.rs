//! `runs.parquet`: the runs table as typed columns (zstd), the same columns in the same
//! order as `runs.csv`, written row group by row group from rows in run-key order.

use std::path::Path;
use std::sync::Arc;

use arrow_array::builder::{
    BooleanBuilder, Float64Builder, Int64Builder, StringBuilder, UInt64Builder,
};
use arrow_array::{ArrayRef, RecordBatch};
use arrow_schema::{DataType, Field, Schema};

use crate::error::{Error, Result};

use super::grid::RunGrid;
use super::row::{Outcome, Row};

/// Rows per Parquet row group (its encoded pages stay in memory until it is full).
pub(crate) const ROW_GROUP: usize = 4096;
/// Rows handed to the Parquet writer at a time.
const BATCH: usize = 1024;

/// Writes `runs.parquet` from rows in order, `ROW_GROUP` at a time.
pub(crate) struct ParquetRuns {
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
    pub(crate) fn create(path: &Path, grid: &RunGrid) -> Result<ParquetRuns> {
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
            u64n("robot_pairs_in_contact"),
            u64n("crashed"),
            f64n("recovered_at", true),
            f64n("travel_speed", true),
            u64n("messages_lost"),
            f64n("consensus_settled_at", true),
            f64n("path_length", true),
            f64n("control_effort", true),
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
        cols.push(u64col(&|r| o(r).map(|o| o.robot_pairs_in_contact)));
        cols.push(u64col(&|r| o(r).map(|o| o.crashed)));
        cols.push(f64col(&|r| o(r).and_then(|o| o.recovered_at)));
        cols.push(f64col(&|r| o(r).map(|o| o.travel_speed)));
        cols.push(u64col(&|r| o(r).map(|o| o.messages_lost)));
        cols.push(f64col(&|r| o(r).and_then(|o| o.consensus_settled_at)));
        cols.push(f64col(&|r| o(r).map(|o| o.path_length)));
        cols.push(f64col(&|r| o(r).map(|o| o.control_effort)));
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
