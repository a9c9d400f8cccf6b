//! `sweep` and `merge`: Monte Carlo and parameter studies (docs/sweeps.md).

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::error::{Error, Result};
use crate::output::{OutputDir, Owned};
use crate::sweep::exec::{self, Progress};
use crate::sweep::finish::{self, Finished};
use crate::sweep::journal::{self, Journal};
use crate::sweep::manifest::{self, Manifest};
use crate::sweep::row::Row;
use crate::sweep::{self as sw, Shard, Sweep};

/// What `sweep` was asked to do.
#[derive(Debug, Clone, clap::Args)]
pub struct SweepRequest {
    /// The sweep file (TOML): base, replicates, master_seed, [grid], [criteria].
    pub sweep: PathBuf,
    /// Output directory [default: output/<sweep name>, or
    /// output/<sweep name>-shard-K-of-N with --shard].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Run only shard K of N (1-based) by run-key hash: for a Slurm job array,
    /// --shard $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT; then `merge`.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<Shard>,
    /// Runs simulated at once [default: the number of CPUs].
    #[arg(long, value_name = "J", value_parser = clap::value_parser!(u32).range(1..))]
    pub jobs: Option<u32>,
    /// Continue the sweep in DIR: skip the runs it already holds.
    #[arg(long)]
    pub resume: bool,
    /// Remove an earlier sweep's files in DIR and start over.
    #[arg(long, conflicts_with = "resume")]
    pub force: bool,
    /// Print the scenario of one run (POINT:REPLICATE, as stats.md names failures)
    /// to stdout, to simulate or render it, and run nothing.
    #[arg(long, value_name = "POINT:REPLICATE")]
    pub print_scenario: Option<RunRef>,
}

/// What `merge` was asked to do.
#[derive(Debug, Clone, clap::Args)]
pub struct MergeRequest {
    /// The shard folders.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// The merged folder.
    #[arg(long)]
    pub out: PathBuf,
    /// Overwrite an existing, non-empty output directory.
    #[arg(long)]
    pub force: bool,
}

/// One run of a sweep, as `--print-scenario` and stats.md name it: `POINT:REPLICATE`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunRef {
    pub point: usize,
    pub replicate: u64,
}

impl std::str::FromStr for RunRef {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        let bad = || {
            "must be POINT:REPLICATE, two whole numbers (see stats.md's failures table)".to_string()
        };
        let (p, r) = s.split_once(':').ok_or_else(bad)?;
        Ok(RunRef {
            point: p.trim().parse().map_err(|_| bad())?,
            replicate: r.trim().parse().map_err(|_| bad())?,
        })
    }
}

fn version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}

/// The default folder: output/<name>, or output/<name>-shard-K-of-N.
fn default_dir(sweep: &Sweep, shard: Option<Shard>) -> PathBuf {
    let name = match shard {
        None => sweep.name.clone(),
        Some(s) => format!("{}-shard-{}-of-{}", sweep.name, s.k, s.n),
    };
    Path::new("output").join(name)
}

/// How to run this sweep again, for messages.
fn command_line(req: &SweepRequest, shard: Option<Shard>, dir: &Path) -> String {
    let mut s = format!(
        "formation-sim sweep {} --out {}",
        req.sweep.display(),
        dir.display()
    );
    if let Some(sh) = shard {
        s.push_str(&format!(" --shard {sh}"));
    }
    s
}

fn manifest_for(sweep: &Sweep, shard: Option<Shard>, total: u64, done: u64) -> Manifest {
    Manifest {
        format: manifest::FORMAT.into(),
        program_version: version(),
        sweep: sweep.name.clone(),
        sweep_file: sweep.path.display().to_string(),
        base_scenario: sweep.base.display().to_string(),
        sweep_hash: format!("{:016x}", sweep.hash),
        grid: sweep.grid.clone(),
        criteria: sweep.criteria,
        duration: sweep.duration,
        shard,
        merged_from: Vec::new(),
        runs_total: total,
        runs_done: done,
        complete: done == total,
    }
}

pub(super) fn run(req: SweepRequest) -> Result<()> {
    let shard = req.shard;
    let sweep = sw::load(&req.sweep)?;
    if let Some(which) = req.print_scenario {
        return print_scenario(&sweep, which);
    }
    let dir = req
        .out
        .clone()
        .unwrap_or_else(|| default_dir(&sweep, shard));
    let held = OutputDir::holds_anything(&dir)?;
    let resume = req.resume && held;
    if resume {
        let m = Manifest::read(&dir).map_err(|e| {
            Error::Usage(format!(
                "--resume: '{}' holds no sweep to resume ({e}); choose another --out, or pass --force to start over",
                dir.display()
            ))
        })?;
        let hash = format!("{:016x}", sweep.hash);
        if m.sweep_hash != hash || m.program_version != version() || m.shard != shard {
            return Err(Error::Usage(format!(
                "--resume: '{}' holds another sweep (sweep hash {}, version {}, shard {}) than this one (hash {hash}, version {}, shard {}); the sweep file or its base scenario changed. Choose another --out, or pass --force to start over",
                dir.display(),
                m.sweep_hash,
                m.program_version,
                m.shard.map_or("none".into(), |s| s.to_string()),
                version(),
                shard.map_or("none".into(), |s| s.to_string()),
            )));
        }
    } else if held && !req.force {
        return Err(Error::Usage(format!(
            "output directory '{}' already exists and is not empty; pass --resume to continue the sweep there, --force to start over, or choose another --out",
            dir.display()
        )));
    }
    // Resuming keeps every file; starting over removes the earlier sweep's files only.
    let owned = if resume {
        &[][..]
    } else {
        &manifest::OWNED[..]
    };
    OutputDir::check(&dir, true, Owned::Names(owned))?.create()?;
    let (mut journal, done) = Journal::open(&dir, &sweep.grid, resume)?;
    let total = sweep.grid.runs(shard).count() as u64;
    manifest_for(&sweep, shard, total, 0).write(&dir)?;

    let jobs = req.jobs.map(|j| j as usize).unwrap_or_else(|| {
        std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
    });
    eprintln!(
        "Sweep {}: {} grid point{} × {} replicates = {} runs{}, {jobs} job{} → {}",
        sweep.name,
        sweep.points.len(),
        if sweep.points.len() == 1 { "" } else { "s" },
        sweep.grid.replicates,
        sweep.run_count(),
        shard.map_or(String::new(), |s| format!(" (shard {s}: {total})")),
        if jobs == 1 { "" } else { "s" },
        dir.display()
    );
    let start = Instant::now();
    let mut progress = Shown::new();
    let ran = exec::execute(&sweep, shard, jobs, &mut journal, &done, &mut progress)?;
    drop(journal);
    let secs = start.elapsed().as_secs_f64();
    let again = command_line(&req, shard, &dir);
    let reproduce = format!("formation-sim sweep {}", req.sweep.display());
    let fin = finish::finish(&dir, &sweep.grid, shard, &sweep.name, &reproduce)?;
    let mut m = manifest_for(&sweep, shard, total, fin.rows);
    m.complete = fin.rows == total && fin.missing.count == 0;
    m.write(&dir)?;
    figures(&dir, &m)?;
    eprintln!(
        "Ran {} runs in {secs:.2} s ({:.0} runs/s){}; {} of {total} in {}: runs.csv, runs.parquet, stats.json, stats.md, plots/",
        ran.written,
        ran.written as f64 / secs.max(1e-9),
        if ran.resumed > 0 {
            format!(", {} were already there", ran.resumed)
        } else {
            String::new()
        },
        fin.rows,
        dir.display()
    );
    print_points(&sweep.grid, &fin);
    if let Some(signal) = ran.interrupted {
        return Err(Error::Interrupted {
            signal,
            kept: format!(
                "kept {} of {total} runs in {} (its stats cover them); continue with `{again} --resume`",
                fin.rows,
                dir.display()
            ),
        });
    }
    Ok(())
}

/// DIR/plots/ anew: the figures of `plot SWEEP_DIR` at the default size.
fn figures(dir: &Path, m: &Manifest) -> Result<()> {
    let plots = super::plot::plots_dir(dir, true)?;
    plots.create()?;
    super::plot::sweep_figures(dir, m, plots.path(), crate::output::plots::DEFAULT_SIZE)?;
    Ok(())
}

/// One line per grid point (the first 20) on stderr.
fn print_points(grid: &sw::RunGrid, fin: &Finished) {
    const SHOWN: usize = 20;
    for st in fin.stats.iter().take(SHOWN) {
        let conv = match st.converged_fraction {
            Some(f) => format!(
                "{:.1} % converged (95 % CI {:.1}–{:.1} %)",
                100.0 * f,
                100.0 * st.converged_ci95.low,
                100.0 * st.converged_ci95.high
            ),
            None => "no runs".into(),
        };
        let t = st
            .converged_at
            .p50
            .map_or(String::new(), |t| format!(", converged_at p50 {t:.2} s"));
        eprintln!(
            "  point {} ({}): n = {}, {conv}{t}",
            st.point,
            grid.describe(st.point),
            st.n
        );
    }
    if fin.stats.len() > SHOWN {
        eprintln!("  … {} more points in stats.md", fin.stats.len() - SHOWN);
    }
}

fn print_scenario(sweep: &Sweep, which: RunRef) -> Result<()> {
    let RunRef {
        point: p,
        replicate: r,
    } = which;
    if p >= sweep.points.len() || r >= sweep.grid.replicates {
        return Err(Error::Usage(format!(
            "--print-scenario {p}:{r}: must be POINT:REPLICATE with POINT below {} and REPLICATE below {} (see stats.md's failures table)",
            sweep.points.len(),
            sweep.grid.replicates
        )));
    }
    let point = &sweep.points[p];
    let seed = sweep.grid.seed(p, r);
    let name = format!("{}_p{p}_r{r}", sweep.name);
    let text = sweep.scenario_text(point, seed, Some(&name))?;
    println!(
        "# Run {p}:{r} of sweep {} ({}): point {p} = {}, replicate {r}, seed {seed}.\n# `formation-sim simulate` on this file gives the run's digest (runs.csv).\n{text}",
        sweep.name,
        sweep.path.display(),
        sweep.grid.describe(p),
    );
    Ok(())
}

pub(super) fn merge(req: MergeRequest) -> Result<()> {
    let manifests = shards_of_one_sweep(&req)?;
    let first = &manifests[0];
    OutputDir::check(&req.out, req.force, Owned::Names(&manifest::OWNED))?.create()?;
    let grid = first.grid.clone();
    let (mut journal, _) = Journal::open(&req.out, &grid, false)?;
    let mut read = 0;
    for d in &req.dirs {
        read += journal::append_from(&mut journal, d, &grid)?;
    }
    drop(journal);
    let total = grid.run_count();
    let mut m = first.clone();
    m.shard = None;
    m.merged_from = manifests.iter().map(|m| m.shard).collect();
    m.runs_total = total;
    m.runs_done = 0;
    m.complete = false;
    m.write(&req.out)?;
    let again = format!("formation-sim sweep {}", first.sweep_file);
    let fin = finish::finish(&req.out, &grid, None, &first.sweep, &again)?;
    m.runs_done = fin.rows;
    m.complete = fin.missing.count == 0 && fin.duplicated.count == 0;
    m.write(&req.out)?;
    figures(&req.out, &m)?;
    eprintln!(
        "Merged {} folders ({read} rows) into {}: {} of {total} runs",
        req.dirs.len(),
        req.out.display(),
        fin.rows
    );
    print_points(&grid, &fin);
    let wrong = what_is_wrong(&fin);
    if !wrong.is_empty() {
        return Err(Error::Runtime(format!(
            "merge wrote {} but the shards do not make the whole sweep: {}. Run the missing shards (or `formation-sim sweep … --resume` on them) and merge again",
            req.out.display(),
            wrong.join("; ")
        )));
    }
    Ok(())
}

/// The manifests of `merge`'s folders, refused unless they are shards of one sweep
/// file and base scenario, written by this version, and `--out` is none of them.
fn shards_of_one_sweep(req: &MergeRequest) -> Result<Vec<Manifest>> {
    if req.dirs.is_empty() {
        return Err(Error::Usage(
            "merge: name the shard folders to merge".into(),
        ));
    }
    let manifests = req
        .dirs
        .iter()
        .map(|d| Manifest::read(d))
        .collect::<Result<Vec<_>>>()?;
    let first = &manifests[0];
    for (d, m) in req.dirs.iter().zip(&manifests).skip(1) {
        if m.sweep_hash != first.sweep_hash || m.grid != first.grid || m.criteria != first.criteria
        {
            return Err(Error::Usage(format!(
                "merge: '{}' holds another sweep ({} with hash {}) than '{}' ({} with hash {}); only shards of one sweep file and base scenario merge",
                d.display(), m.sweep, m.sweep_hash, req.dirs[0].display(), first.sweep, first.sweep_hash
            )));
        }
        if m.program_version != first.program_version {
            return Err(Error::Usage(format!(
                "merge: '{}' was written by version {} and '{}' by version {}; rerun the shards with one version",
                d.display(), m.program_version, req.dirs[0].display(), first.program_version
            )));
        }
    }
    if first.program_version != version() {
        return Err(Error::Usage(format!(
            "merge: the shards were written by version {}, this is {}",
            first.program_version,
            version()
        )));
    }
    let out_abs = std::fs::canonicalize(&req.out).ok();
    if out_abs.is_some()
        && req
            .dirs
            .iter()
            .any(|d| std::fs::canonicalize(d).ok() == out_abs)
    {
        return Err(Error::Usage(format!(
            "merge: --out '{}' is one of the folders being merged; choose a new folder",
            req.out.display()
        )));
    }
    Ok(manifests)
}

/// The runs a merge found missing, repeated or foreign, one sentence each.
fn what_is_wrong(fin: &Finished) -> Vec<String> {
    let mut wrong = Vec::new();
    for (list, one, many, what) in [
        (&fin.missing, "run is", "runs are", "missing"),
        (
            &fin.duplicated,
            "run came",
            "runs came",
            "more than once (one copy kept)",
        ),
        (
            &fin.unexpected,
            "row is",
            "rows are",
            "not of this sweep's grid (left out)",
        ),
    ] {
        if list.count > 0 {
            let noun = if list.count == 1 { one } else { many };
            wrong.push(format!("{} {noun} {what}: {}", list.count, list.describe()));
        }
    }
    wrong
}

/// A progress bar on a terminal; otherwise one line every 10 s.
struct Shown {
    bar: Option<indicatif::ProgressBar>,
    total: u64,
    done: u64,
    /// Rows written by this process (not resumed).
    new: u64,
    failed: u64,
    start: Instant,
    last_line: Instant,
}

impl Shown {
    fn new() -> Shown {
        let now = Instant::now();
        Shown {
            bar: None,
            total: 0,
            done: 0,
            new: 0,
            failed: 0,
            start: now,
            last_line: now,
        }
    }
}

impl Progress for Shown {
    fn begin(&mut self, total: u64, done: u64) {
        self.total = total;
        self.done = done;
        self.start = Instant::now();
        self.last_line = self.start;
        if std::io::stderr().is_terminal() {
            let b = indicatif::ProgressBar::new(total);
            b.set_style(
                indicatif::ProgressStyle::with_template(
                    "{spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} runs ({per_sec}, eta {eta}) {msg}",
                )
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            b.set_position(done);
            b.reset_eta();
            self.bar = Some(b);
        }
    }

    fn advance(&mut self, row: &Row) {
        self.done += 1;
        self.new += 1;
        if !row.converged() {
            self.failed += 1;
        }
        if let Some(b) = &self.bar {
            b.inc(1);
            if !row.converged() {
                b.set_message(format!("{} not converged", self.failed));
            }
        } else if self.last_line.elapsed().as_secs_f64() >= 10.0 {
            self.last_line = Instant::now();
            let secs = self.start.elapsed().as_secs_f64();
            let rate = self.new as f64 / secs.max(1e-9);
            let left = self.total.saturating_sub(self.done) as f64 / rate.max(1e-9);
            eprintln!(
                "sweep: {}/{} runs ({:.0} %), {rate:.0} runs/s, {} not converged, eta {left:.0} s",
                self.done,
                self.total,
                100.0 * self.done as f64 / self.total.max(1) as f64,
                self.failed
            );
        }
    }

    fn end(&mut self) {
        if let Some(b) = self.bar.take() {
            b.finish_and_clear();
        }
    }
}
