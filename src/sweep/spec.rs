//! The sweep file: a base scenario, what varies (`[grid]`), how many random starts per
//! grid point (`replicates`), the master seed and what "converged" means
//! (`[criteria]`). Validated like a scenario: every problem at once with its key, and
//! every grid point's scenario validated before the first run.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::scenario::{self, Scenario};

use super::grid::{GridKey, RunGrid};
use super::key;

/// Most runs one sweep may hold (its run list is walked lazily, but the counts and
/// seeds must stay well inside 64 bits).
pub(crate) const MAX_RUNS: u64 = 1 << 40;
/// Most grid points (each point's scenario is validated and kept in memory).
pub(crate) const MAX_POINTS: usize = 100_000;
/// Largest sweep file read, bytes.
const MAX_FILE_BYTES: u64 = 1 << 20;

/// What a run must reach to count as converged.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Criteria {
    /// The formation error must be below this from `converged_at` to the end, m.
    pub formation_error: f64,
    /// A run whose least obstacle clearance is below this counts a collision and has
    /// not converged, m.
    pub min_clearance: f64,
}

impl Default for Criteria {
    fn default() -> Self {
        Criteria {
            formation_error: crate::sim::CONVERGED_ERROR,
            min_clearance: 0.0,
        }
    }
}

/// One grid point: a value for each grid key, and the scenario that results.
#[derive(Clone, Debug)]
pub struct Point {
    /// 0-based, in the grid's order (the first key varies slowest).
    pub index: usize,
    /// `key=value` pairs, keys in alphabetical order, values as TOML writes them: what
    /// the seeds and run keys hash.
    pub canonical: String,
    /// The base scenario's table with this point's values set.
    pub table: toml::Table,
}

/// A validated sweep file.
#[derive(Clone, Debug)]
pub struct Sweep {
    /// The sweep file's path, as given.
    pub path: PathBuf,
    /// The sweep's name (default: the file stem); the default output is `output/<name>`.
    pub name: String,
    /// The base scenario file, resolved against the sweep file's folder.
    pub base: PathBuf,
    /// Keys (in alphabetical order), replicates and master seed.
    pub grid: RunGrid,
    /// What counts as converged.
    pub criteria: Criteria,
    /// Every grid point, in the grid's order.
    pub points: Vec<Point>,
    /// FNV-1a of the sweep file's and the base scenario's bytes: two shards or a
    /// resume belong to the same sweep when this agrees.
    pub hash: u64,
    /// The base scenario as validated (for messages and counts).
    pub base_scenario: Scenario,
    /// The longest run's simulated time over the grid points, s.
    pub duration: f64,
}

impl Sweep {
    pub(crate) fn run_count(&self) -> u64 {
        self.grid.run_count()
    }

    /// The scenario of one run: the point's table with `sim.seed` set to the run's
    /// seed, validated exactly as `simulate` validates a file.
    pub fn scenario(&self, point: &Point, seed: u64) -> Result<Scenario> {
        let text = self.scenario_text(point, seed, None)?;
        scenario::from_toml_str(&text, &self.base)
    }

    /// The TOML text of one run's scenario (`--print-scenario`); `simulate` on it gives
    /// the run's digest.
    pub(crate) fn scenario_text(
        &self,
        point: &Point,
        seed: u64,
        name: Option<&str>,
    ) -> Result<String> {
        let mut t = point.table.clone();
        if let Some(n) = name {
            t.insert("name".into(), toml::Value::String(n.into()));
        }
        // Run seeds are 63-bit (key::run_seed), so they fit TOML's signed integers.
        let seed = i64::try_from(seed)
            .map_err(|_| Error::Runtime(format!("run seed {seed} does not fit a TOML integer")))?;
        let base = || self.base.display();
        scenario::set_key(&mut t, "sim.seed", toml::Value::Integer(seed))
            .map_err(|why| Error::Runtime(format!("{}: cannot set sim.seed: {why}", base())))?;
        toml::to_string(&t)
            .map_err(|e| Error::Runtime(format!("{}: cannot write a run's scenario: {e}", base())))
    }
}

/// Reads and validates a sweep file and its base scenario.
pub fn load(path: &Path) -> Result<Sweep> {
    let text = scenario::read_text(path, MAX_FILE_BYTES, "a sweep file").map_err(|source| {
        Error::ReadScenario {
            path: path.to_path_buf(),
            source,
        }
    })?;
    parse(&text, path)
}

const TOP_KEYS: [&str; 6] = [
    "name",
    "base",
    "replicates",
    "master_seed",
    "grid",
    "criteria",
];

/// Parses and validates sweep text; `path` is used in messages and to find the base.
/// Every problem of the sweep file is reported at once, then the base scenario's, then
/// every grid point's.
pub fn parse(text: &str, path: &Path) -> Result<Sweep> {
    let invalid = |problems: Vec<String>| Error::InvalidSweep {
        path: path.to_path_buf(),
        problems,
    };
    let doc: toml::Table = toml::from_str(text).map_err(|e: toml::de::Error| {
        invalid(vec![match e.span() {
            Some(_) => scenario::syntax_problem(text, &e),
            None => e.message().lines().next().unwrap_or("").trim().to_string(),
        }])
    })?;
    let mut p: Vec<String> = Vec::new();
    let head = header(&doc, path, &mut p);
    let npoints = point_count(&head.keys, head.replicates, &mut p);
    let Some(base) = head.base else {
        return Err(invalid(p));
    };
    if !p.is_empty() {
        return Err(invalid(p));
    }

    // The base scenario, as `simulate` would read it (its own problems name its file).
    let base_text =
        scenario::read_text(&base, scenario::MAX_FILE_BYTES, "a scenario").map_err(|source| {
            invalid(vec![format!(
                "base: cannot read the base scenario '{}': {source}",
                base.display()
            )])
        })?;
    let base_scenario = scenario::from_toml_str(&base_text, &base)?;
    let base_table: toml::Table =
        toml::from_str(&base_text).map_err(|e| invalid(vec![format!("base: {}", e.message())]))?;
    let grid = RunGrid {
        keys: head.keys,
        replicates: head.replicates,
        master_seed: head.master_seed,
    };
    let points = points(&base_table, &grid, npoints).map_err(|why| invalid(vec![why]))?;
    let mut sweep = Sweep {
        path: path.to_path_buf(),
        name: head.name,
        base: base.clone(),
        grid,
        criteria: head.criteria,
        points,
        hash: key::fnv1a(&[text.as_bytes(), b"\0", base_text.as_bytes()]),
        duration: base_scenario.sim.duration,
        base_scenario,
    };
    sweep.duration = check_points(&sweep, &mut p);
    if !p.is_empty() {
        return Err(invalid(p));
    }
    Ok(sweep)
}

/// What the sweep file itself says, before its base is read.
struct Header {
    name: String,
    base: Option<PathBuf>,
    replicates: u64,
    master_seed: u64,
    criteria: Criteria,
    /// The grid's keys, sorted by name.
    keys: Vec<GridKey>,
}

/// The sweep file's keys, each checked, with every problem added to `p`.
fn header(doc: &toml::Table, path: &Path, p: &mut Vec<String>) -> Header {
    for k in doc.keys() {
        if !TOP_KEYS.contains(&k.as_str()) {
            p.push(format!(
                "{k}: unknown key; a sweep file takes {}",
                TOP_KEYS.join(", ")
            ));
        }
    }
    let name = match doc.get("name") {
        None => path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "sweep".into()),
        Some(toml::Value::String(s)) => {
            if let Some(why) = scenario::folder_name_problem(s) {
                p.push(format!("name: {why}"));
            }
            s.clone()
        }
        Some(v) => {
            p.push(format!("name: must be text, a folder name (got {v})"));
            String::new()
        }
    };
    let base = match doc.get("base") {
        Some(toml::Value::String(s)) if !s.is_empty() => {
            Some(path.parent().unwrap_or(Path::new("")).join(s))
        }
        Some(v) => {
            p.push(format!(
                "base: must be the path of the base scenario, relative to the sweep file (got {v})"
            ));
            None
        }
        None => {
            p.push("base: is required: the scenario file the runs start from, relative to the sweep file".into());
            None
        }
    };
    let mut keys = grid(p, doc.get("grid"));
    keys.sort_by(|a, b| a.key.cmp(&b.key));
    Header {
        name,
        base,
        replicates: whole(doc, p, "replicates", 1, None),
        master_seed: whole(doc, p, "master_seed", 0, Some(1)),
        criteria: criteria(p, doc.get("criteria")),
        keys,
    }
}

/// The whole number ≥ `min` at `key` (or `default`), with a problem if it is not one.
fn whole(doc: &toml::Table, p: &mut Vec<String>, key: &str, min: i64, default: Option<i64>) -> u64 {
    match doc.get(key) {
        None => match default {
            Some(d) => d as u64,
            None => {
                p.push(format!("{key}: is required (a whole number ≥ {min})"));
                0
            }
        },
        Some(toml::Value::Integer(n)) if *n >= min => *n as u64,
        Some(v) => {
            p.push(format!("{key}: must be a whole number ≥ {min} (got {v})"));
            0
        }
    }
}

/// How many grid points the keys make, within [`MAX_POINTS`] and, with the replicates,
/// [`MAX_RUNS`] (0 with a problem otherwise).
fn point_count(keys: &[GridKey], replicates: u64, p: &mut Vec<String>) -> usize {
    let n = keys
        .iter()
        .try_fold(1usize, |acc, g| acc.checked_mul(g.values.len()));
    let n = match n {
        Some(n) if n <= MAX_POINTS => n,
        _ => {
            p.push(format!(
                "grid: more than {MAX_POINTS} grid points (the product of the value counts)"
            ));
            0
        }
    };
    if (n as u64).saturating_mul(replicates) > MAX_RUNS {
        p.push(format!(
            "replicates: {n} grid points × {replicates} replicates is more than {MAX_RUNS} runs"
        ));
    }
    n
}

/// Every grid point's scenario table: the base with the point's values set. A key that
/// cannot be set fails the same way at every point: the first failure is the answer.
fn points(base: &toml::Table, grid: &RunGrid, n: usize) -> std::result::Result<Vec<Point>, String> {
    let mut points = Vec::with_capacity(n);
    for index in 0..n {
        let mut table = base.clone();
        for (g, c) in grid.keys.iter().zip(grid.choice(index)) {
            scenario::set_key(&mut table, &g.key, g.values[c].clone())
                .map_err(|why| format!("grid.\"{}\": {why}", g.key))?;
        }
        points.push(Point {
            index,
            canonical: grid.canonical(index),
            table,
        });
    }
    Ok(points)
}

/// Validates every point's scenario before any run, adding each problem (named by its
/// point) to `p`; returns the longest duration among them.
fn check_points(sweep: &Sweep, p: &mut Vec<String>) -> f64 {
    let mut longest: f64 = 0.0;
    for pt in &sweep.points {
        let seed = key::run_seed(sweep.grid.master_seed, &pt.canonical, 0);
        match sweep.scenario(pt, seed) {
            Ok(s) => longest = longest.max(s.sim.duration),
            Err(e) => {
                let why = match e {
                    Error::Invalid { problems, .. } => problems,
                    other => vec![other.to_string()],
                };
                for w in why {
                    p.push(format!(
                        "grid point {} ({}): {w}",
                        pt.index,
                        sweep.grid.describe(pt.index)
                    ));
                }
            }
        }
    }
    longest
}

fn criteria(p: &mut Vec<String>, v: Option<&toml::Value>) -> Criteria {
    let mut c = Criteria::default();
    let Some(v) = v else { return c };
    let Some(t) = v.as_table() else {
        p.push(format!("criteria: must be a table (got {})", v.type_str()));
        return c;
    };
    for (k, v) in t {
        let num = match v {
            toml::Value::Float(f) => Some(*f),
            toml::Value::Integer(i) => Some(*i as f64),
            _ => None,
        };
        match (k.as_str(), num) {
            ("formation_error", Some(x)) if x.is_finite() && x > 0.0 => c.formation_error = x,
            ("formation_error", _) => p.push(format!(
                "criteria.formation_error: must be a positive number of metres (got {v})"
            )),
            ("min_clearance", Some(x)) if x.is_finite() => c.min_clearance = x,
            ("min_clearance", _) => p.push(format!(
                "criteria.min_clearance: must be a finite number of metres (got {v})"
            )),
            _ => p.push(format!(
                "criteria.{k}: unknown key; [criteria] takes formation_error, min_clearance"
            )),
        }
    }
    c
}

/// Keys a grid may not vary, and why.
fn fixed_key(key: &str) -> Option<&'static str> {
    if key == "sim.seed" {
        Some("the sweep sets each run's seed from master_seed (vary `replicates` instead)")
    } else if key == "name" || key.starts_with("render.") || key.starts_with("telemetry.") {
        Some("has no effect on a sweep run (runs are not rendered and keep no telemetry)")
    } else {
        None
    }
}

fn grid(p: &mut Vec<String>, v: Option<&toml::Value>) -> Vec<GridKey> {
    let Some(v) = v else { return Vec::new() };
    let Some(t) = v.as_table() else {
        p.push(format!("grid: must be a table (got {})", v.type_str()));
        return Vec::new();
    };
    let mut out = Vec::new();
    for (k, v) in t {
        let at = format!("grid.\"{k}\"");
        if let Some(why) = fixed_key(k) {
            p.push(format!("{at}: {why}"));
            continue;
        }
        let leaf = match scenario::key_at(k) {
            Ok(l) => l,
            Err(why) => {
                p.push(format!("{at}: {why}"));
                continue;
            }
        };
        let Some(values) = v.as_array() else {
            p.push(format!(
                "{at}: must be an array of the values to try (got {})",
                v.type_str()
            ));
            continue;
        };
        if values.is_empty() {
            p.push(format!("{at}: must list at least one value"));
            continue;
        }
        let mut ok = true;
        for (i, x) in values.iter().enumerate() {
            if let Err(why) = leaf.accepts(x) {
                p.push(format!("{at}[{i}]: {why}"));
                ok = false;
            } else if let toml::Value::Float(f) = x {
                if !f.is_finite() {
                    p.push(format!("{at}[{i}]: must be finite (got {f})"));
                    ok = false;
                }
            }
        }
        let texts: Vec<String> = values.iter().map(key::value_text).collect();
        for (i, t) in texts.iter().enumerate() {
            if texts[..i].contains(t) {
                p.push(format!("{at}[{i}]: {t} is listed twice"));
                ok = false;
            }
        }
        if ok {
            out.push(GridKey {
                key: k.clone(),
                values: values.clone(),
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn problems(text: &str) -> Vec<String> {
        let dir = std::env::temp_dir().join(format!("fs-sweep-spec-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("base.toml"),
            "[formation]\nshape = \"delta\"\n[[obstacles]]\ncenter = [20, 0]\nradius = 1.0\n",
        )
        .unwrap();
        match parse(text, &dir.join("s.toml")) {
            Err(Error::InvalidSweep { problems, .. }) => problems,
            other => panic!("expected problems, got {other:?}"),
        }
    }

    #[test]
    fn every_problem_of_the_file_at_once() {
        let p = problems(
            "base = \"base.toml\"\nreplicates = 0\nbogus = 1\n[grid]\n\"robots.range\" = [1]\n\"sim.seed\" = [1, 2]\n\"avoidance.law\" = [\"angle\", 3]\n\"robots.comm_range\" = [1.5, 1.5]\n[criteria]\nformation_error = -1\n",
        );
        let joined = p.join("\n");
        for want in [
            "bogus: unknown key",
            "replicates: must be a whole number ≥ 1 (got 0)",
            "criteria.formation_error: must be a positive number",
            "grid.\"robots.range\": no scenario key `range`",
            "grid.\"sim.seed\": the sweep sets each run's seed",
            "grid.\"avoidance.law\"[1]: must be a string (got integer)",
            "grid.\"robots.comm_range\"[1]: 1.5 is listed twice",
        ] {
            assert!(joined.contains(want), "missing {want:?} in\n{joined}");
        }
    }

    #[test]
    fn every_grid_point_is_validated_before_a_run() {
        let p = problems(
            "base = \"base.toml\"\nreplicates = 2\n[grid]\n\"robots.comm_range\" = [2.0, -1.0]\n\"obstacles.0.radius\" = [1.0, 2.0]\n",
        );
        assert_eq!(p.len(), 2, "{p:?}");
        assert!(
            p[0].starts_with(
                "grid point 1 (obstacles.0.radius = 1.0, robots.comm_range = -1.0): robots.comm_range: must be"
            ),
            "{p:?}"
        );
        assert!(
            p[1].starts_with("grid point 3 (obstacles.0.radius = 2.0, robots.comm_range = -1.0)")
        );
        let p = problems(
            "base = \"base.toml\"\nreplicates = 2\n[grid]\n\"obstacles.1.radius\" = [1.0]\n",
        );
        assert!(p[0].contains("there is no item 1"), "{p:?}");
    }
}
