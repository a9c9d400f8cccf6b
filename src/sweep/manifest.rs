//! `manifest.json`: which sweep a folder holds (its file's hash, the program version,
//! the shard), how far it got, and how to reproduce it; and the files a sweep owns in
//! its folder.

use std::fs;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::output::dir::write_atomic;

use super::grid::RunGrid;
use super::key::Shard;
use super::spec::Criteria;

/// The manifest's `format`.
pub(crate) const FORMAT: &str = "formation-sim sweep 1";

/// Files this program writes in a sweep folder (`--force` removes these only).
pub(crate) const OWNED: [&str; 6] = [
    "manifest.json",
    "runs.csv",
    "runs.parquet",
    "stats.json",
    "stats.md",
    "plots",
];

/// `manifest.json`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub(crate) struct Manifest {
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
