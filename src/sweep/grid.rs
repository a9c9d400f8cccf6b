//! The grid of a sweep: its keys and values, the replicates and the master seed —
//! everything that names and seeds a run, and what `manifest.json` records so that
//! `merge` can check and rebuild the table without the sweep file.

use serde::{Deserialize, Serialize};

use super::key::{self, Shard};

/// One `[grid]` key and its values, in the order written.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GridKey {
    /// The scenario key path as written (`obstacles.0.radius`).
    pub key: String,
    /// Its values, in the order written.
    pub values: Vec<toml::Value>,
}

/// How a grid key's column is typed in `runs.parquet`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum ColumnType {
    Int,
    Float,
    Bool,
    /// Strings, and arrays as TOML text.
    Text,
}

/// What names and seeds the runs: the grid keys, replicates and master seed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunGrid {
    /// In alphabetical order of key: the first varies slowest.
    pub keys: Vec<GridKey>,
    /// Random starts per grid point.
    pub replicates: u64,
    /// The seed every run's seed is derived from.
    pub master_seed: u64,
}

impl RunGrid {
    pub(crate) fn point_count(&self) -> usize {
        self.keys.iter().map(|k| k.values.len()).product()
    }

    pub(crate) fn run_count(&self) -> u64 {
        self.point_count() as u64 * self.replicates
    }

    /// The value index of each key at point `p` (mixed radix, the first key slowest).
    pub(crate) fn choice(&self, p: usize) -> Vec<usize> {
        let mut rest = p;
        let mut c = vec![0; self.keys.len()];
        for (k, g) in self.keys.iter().enumerate().rev() {
            c[k] = rest % g.values.len();
            rest /= g.values.len();
        }
        c
    }

    /// Key `k`'s value at point `p`.
    pub fn value(&self, p: usize, k: usize) -> &toml::Value {
        &self.keys[k].values[self.choice(p)[k]]
    }

    /// The canonical point text (see `key.rs`).
    pub(crate) fn canonical(&self, p: usize) -> String {
        self.keys
            .iter()
            .zip(self.choice(p))
            .map(|(g, c)| format!("{}={}", g.key, key::value_text(&g.values[c])))
            .collect::<Vec<_>>()
            .join(";")
    }

    /// The point in words: `robots.comm_range = 1.5, avoidance.law = "angle"`.
    pub(crate) fn describe(&self, p: usize) -> String {
        if self.keys.is_empty() {
            return "the base scenario".into();
        }
        self.canonical(p).replace('=', " = ").replace(';', ", ")
    }

    /// The point's grid cells as `runs.csv` writes them: strings as they are, other
    /// values as TOML text.
    pub(crate) fn cells(&self, p: usize) -> Vec<String> {
        self.keys
            .iter()
            .zip(self.choice(p))
            .map(|(g, c)| match &g.values[c] {
                toml::Value::String(s) => s.clone(),
                v => key::value_text(v),
            })
            .collect()
    }

    pub(crate) fn column_type(&self, k: usize) -> ColumnType {
        let vs = &self.keys[k].values;
        if vs.iter().all(|v| v.is_integer()) {
            ColumnType::Int
        } else if vs.iter().all(|v| v.is_integer() || v.is_float()) {
            ColumnType::Float
        } else if vs.iter().all(|v| v.is_bool()) {
            ColumnType::Bool
        } else {
            ColumnType::Text
        }
    }

    /// The runs (point, replicate) in run-key order, those of `shard` only if given.
    /// Lazy: nothing proportional to the run count is allocated.
    pub fn runs(&self, shard: Option<Shard>) -> impl Iterator<Item = (u32, u64)> + '_ {
        (0..self.point_count()).flat_map(move |p| {
            let text = self.canonical(p);
            (0..self.replicates).filter_map(move |r| match shard {
                Some(s) if !s.holds(key::run_key_hash(&text, r)) => None,
                _ => Some((p as u32, r)),
            })
        })
    }

    /// The seed of replicate `r` at point `p` (see `key.rs`).
    pub fn seed(&self, p: usize, r: u64) -> u64 {
        key::run_seed(self.master_seed, &self.canonical(p), r)
    }
}
