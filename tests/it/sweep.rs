//! Issue 12: sweeps. Seeds and digests agree with `simulate`; shards merge into the
//! unsharded table; a killed or interrupted sweep resumes into the uninterrupted one;
//! bad sweep files exit 2 and write nothing; the cluster scripts work as documented.

use std::path::{Path, PathBuf};
use std::process::Output;

use crate::common::{bin, stderr, temp_dir, toml_with};

/// A short delta_obstacle (12 s, the disc moved into the path) for quick runs.
fn base(dir: &Path) -> PathBuf {
    let mut t: toml::Table = toml_with("delta_obstacle", &[("sim", "duration", 12.0.into())])
        .parse()
        .unwrap();
    let obstacles = t["obstacles"].as_array_mut().unwrap();
    obstacles[0]["center"] = toml::Value::Array(vec![7.0.into(), 1.9.into()]);
    let path = dir.join("base.toml");
    std::fs::write(&path, toml::to_string(&t).unwrap()).unwrap();
    path
}

/// A fresh folder `tag` with a sweep file of `replicates` over [`GRID`], swept once
/// into `whole/` there: (folder, sweep file, that output).
fn swept(tag: &str, replicates: u64) -> (PathBuf, PathBuf, PathBuf) {
    let dir = temp_dir(tag);
    let file = sweep_file(&dir, "s", replicates, GRID);
    let whole = dir.join("whole");
    assert!(sweep(&[s(&file), "--out", s(&whole)]).status.success());
    (dir, file, whole)
}

/// Writes a sweep file over `base.toml` in `dir`.
fn sweep_file(dir: &Path, name: &str, replicates: u64, grid: &str) -> PathBuf {
    base(dir);
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(
        &path,
        format!("base = \"base.toml\"\nreplicates = {replicates}\nmaster_seed = 7\n[grid]\n{grid}"),
    )
    .unwrap();
    path
}

const GRID: &str =
    "\"avoidance.law\" = [\"sliding\", \"angle\"]\n\"robots.comm_range\" = [1.5, 2.5]\n";

fn sweep(args: &[&str]) -> Output {
    bin().arg("sweep").args(args).output().unwrap()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// runs.csv without its last column (wall_ms, the only one that may differ).
fn table(dir: &Path) -> Vec<String> {
    std::fs::read_to_string(dir.join("runs.csv"))
        .unwrap()
        .lines()
        .map(|l| l.rsplit_once(',').unwrap().0.to_string())
        .collect()
}

fn column(dir: &Path, name: &str) -> Vec<String> {
    let mut r = csv::Reader::from_path(dir.join("runs.csv")).unwrap();
    let at = r.headers().unwrap().iter().position(|h| h == name).unwrap();
    r.records().map(|x| x.unwrap()[at].to_string()).collect()
}

#[test]
fn a_runs_seed_and_digest_are_those_simulate_gives() {
    let dir = temp_dir("sweep-digest");
    let file = sweep_file(&dir, "s", 3, GRID);
    let out = dir.join("out");
    let o = sweep(&[s(&file), "--out", s(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (points, reps) = (column(&out, "point"), column(&out, "replicate"));
    let (seeds, digests) = (column(&out, "seed"), column(&out, "digest"));
    assert_eq!(digests.len(), 12);
    for row in [0, 5, 11] {
        let which = format!("{}:{}", points[row], reps[row]);
        let o = sweep(&[s(&file), "--print-scenario", &which]);
        assert!(o.status.success(), "{}", stderr(&o));
        let text = String::from_utf8(o.stdout).unwrap();
        let run: toml::Table = text.parse().unwrap();
        assert_eq!(
            run["sim"]["seed"].as_integer().unwrap().to_string(),
            seeds[row]
        );
        let file = dir.join(format!("run{row}.toml"));
        std::fs::write(&file, &text).unwrap();
        let sim_out = dir.join(format!("sim{row}"));
        let o = bin()
            .args(["simulate", s(&file), "--out", s(&sim_out)])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(sim_out.join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(
            summary["digest"].as_str().unwrap(),
            digests[row],
            "run {which}"
        );
    }
    // Seeds are hashed, not counted: no two consecutive.
    let seeds: Vec<u64> = seeds.iter().map(|x| x.parse().unwrap()).collect();
    assert!(seeds.windows(2).all(|w| w[1] != w[0] + 1));
}

#[test]
fn more_replicates_or_grid_values_leave_existing_runs_unchanged_and_jobs_do_not_matter() {
    let dir = temp_dir("sweep-stable");
    let small = sweep_file(&dir, "small", 2, "\"robots.comm_range\" = [1.5]\n");
    let big = sweep_file(&dir, "big", 4, "\"robots.comm_range\" = [2.5, 1.5]\n");
    let (a, b, c) = (dir.join("a"), dir.join("b"), dir.join("c"));
    assert!(sweep(&[s(&small), "--out", s(&a), "--jobs", "1"])
        .status
        .success());
    assert!(sweep(&[s(&big), "--out", s(&b), "--jobs", "3"])
        .status
        .success());
    assert!(sweep(&[s(&big), "--out", s(&c), "--jobs", "1"])
        .status
        .success());
    assert_eq!(table(&b), table(&c), "thread count changed the rows");
    // Point 0 of `small` (comm_range 1.5) is point 1 of `big`: same seeds and digests
    // for replicates 0 and 1, whatever else the grid holds.
    let key = |d: &Path, point: &str| -> Vec<(String, String)> {
        let (p, r, sd, dg) = (
            column(d, "point"),
            column(d, "replicate"),
            column(d, "seed"),
            column(d, "digest"),
        );
        (0..p.len())
            .filter(|&i| p[i] == point && r[i].parse::<u64>().unwrap() < 2)
            .map(|i| (sd[i].clone(), dg[i].clone()))
            .collect()
    };
    assert_eq!(key(&a, "0"), key(&b, "1"));
    assert_eq!(key(&a, "0").len(), 2);
}

#[test]
fn three_shards_merged_equal_the_unsharded_sweep() {
    let (dir, file, whole) = swept("sweep-shards", 5);
    let mut shards = Vec::new();
    let mut sizes = Vec::new();
    for k in 1..=3 {
        let d = dir.join(format!("shard{k}"));
        let o = sweep(&[s(&file), "--out", s(&d), "--shard", &format!("{k}/3")]);
        assert!(o.status.success(), "{}", stderr(&o));
        sizes.push(table(&d).len() - 1);
        shards.push(d);
    }
    assert_eq!(
        sizes.iter().sum::<usize>(),
        20,
        "shards {sizes:?} do not partition 20 runs"
    );
    let merged = dir.join("merged");
    let o = bin()
        .arg("merge")
        .args(shards.iter().map(|d| s(d)))
        .args(["--out", s(&merged)])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(table(&merged), table(&whole));
    for f in ["stats.json", "stats.md"] {
        assert_eq!(
            std::fs::read_to_string(merged.join(f)).unwrap(),
            std::fs::read_to_string(whole.join(f)).unwrap(),
            "{f}"
        );
    }
    // The Parquet table holds the same runs, typed.
    let pq = parquet_digests(&merged.join("runs.parquet"));
    assert_eq!(pq, column(&whole, "digest"));

    // Two of three shards: exit 1, the missing runs named, the union still written.
    let partial = dir.join("partial");
    let o = bin()
        .args(["merge", s(&shards[0]), s(&shards[2]), "--out", s(&partial)])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let msg = stderr(&o);
    assert!(
        msg.contains(&format!("{} runs are missing: point", sizes[1])),
        "{msg}"
    );
    assert_eq!(table(&partial).len() - 1, sizes[0] + sizes[2]);
    // A shard twice: duplicates named.
    let o = bin()
        .args([
            "merge",
            s(&shards[0]),
            s(&shards[0]),
            s(&shards[1]),
            s(&shards[2]),
        ])
        .args(["--out", s(&dir.join("dup"))])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("more than once"), "{}", stderr(&o));
    // A shard of another sweep: refused before anything is written.
    let other = sweep_file(&dir, "other", 5, "\"robots.comm_range\" = [1.5, 2.5]\n");
    let od = dir.join("other-out");
    assert!(sweep(&[s(&other), "--out", s(&od), "--shard", "1/3"])
        .status
        .success());
    let refused = dir.join("refused");
    let o = bin()
        .args(["merge", s(&shards[0]), s(&od), "--out", s(&refused)])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("holds another sweep"), "{}", stderr(&o));
    assert!(!refused.exists());
}

fn parquet_digests(path: &Path) -> Vec<String> {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    use parquet::record::Field;
    let reader = SerializedFileReader::new(std::fs::File::open(path).unwrap()).unwrap();
    // Grid keys are typed columns.
    let schema = reader.metadata().file_metadata().schema_descr_ptr();
    let range = schema
        .columns()
        .iter()
        .find(|c| c.name() == "robots.comm_range");
    assert_eq!(range.unwrap().physical_type(), parquet::basic::Type::DOUBLE);
    let mut out = Vec::new();
    for row in reader {
        let row = row.unwrap();
        let digest = row.get_column_iter().find(|(name, _)| *name == "digest");
        match digest.unwrap().1 {
            Field::Str(d) => out.push(d.clone()),
            other => panic!("digest {other:?}"),
        }
    }
    out
}

#[test]
fn a_killed_sweep_resumed_equals_an_uninterrupted_one() {
    let (dir, file, whole) = swept("sweep-resume", 6);
    // As a kill -9 leaves it: the journal cut in the middle of a row, no stats.
    let killed = dir.join("killed");
    assert!(sweep(&[s(&file), "--out", s(&killed)]).status.success());
    let text = std::fs::read_to_string(killed.join("runs.csv")).unwrap();
    let cut = text.len() / 2;
    std::fs::write(killed.join("runs.csv"), &text.as_bytes()[..cut]).unwrap();
    for f in ["runs.parquet", "stats.json", "stats.md"] {
        std::fs::remove_file(killed.join(f)).unwrap();
    }
    // Without --resume the folder is not touched.
    let o = sweep(&[s(&file), "--out", s(&killed)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--resume"), "{}", stderr(&o));
    let o = sweep(&[s(&file), "--out", s(&killed), "--resume"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("were already there"), "{}", stderr(&o));
    assert_eq!(table(&killed), table(&whole));
    assert_eq!(
        std::fs::read_to_string(killed.join("stats.json")).unwrap(),
        std::fs::read_to_string(whole.join("stats.json")).unwrap()
    );
    // Resuming a folder of another sweep is refused.
    let other = sweep_file(&dir, "other", 7, GRID);
    let o = sweep(&[s(&other), "--out", s(&killed), "--resume"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("holds another sweep"), "{}", stderr(&o));
}

#[test]
#[cfg(unix)]
fn sigint_stops_a_sweep_cleanly_and_resume_finishes_it() {
    let (dir, file, whole) = swept("sweep-sigint", 60);
    let out = dir.join("out");
    let child = bin()
        .args(["sweep", s(&file), "--out", s(&out)])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Wait for some rows, then interrupt.
    let journal = out.join("runs.csv");
    let t0 = std::time::Instant::now();
    while std::fs::read_to_string(&journal)
        .map(|t| t.lines().count())
        .unwrap_or(0)
        < 20
        && t0.elapsed().as_secs() < 60
    {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let killed = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let o = child.wait_with_output().unwrap();
    let msg = stderr(&o);
    if o.status.code() != Some(0) {
        assert_eq!(o.status.code(), Some(130), "{msg}");
        assert!(msg.contains("interrupted by SIGINT: kept"), "{msg}");
        assert!(msg.contains("--resume"), "{msg}");
        // What was kept is a consistent, finished folder.
        let kept = table(&out).len() - 1;
        assert!((19..240).contains(&kept), "{kept} rows kept");
        let m: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap())
                .unwrap();
        assert_eq!(m["complete"], false);
        assert_eq!(m["runs_done"].as_u64().unwrap() as usize, kept);
    }
    let o = sweep(&[s(&file), "--out", s(&out), "--resume"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(table(&out), table(&whole));
}

#[test]
fn bad_sweep_files_exit_2_name_every_problem_and_write_nothing() {
    let dir = temp_dir("sweep-bad");
    base(&dir);
    let cases: [(&str, &[&str]); 5] = [
        (
            "replicates = 0\nbase = \"base.toml\"\n[grid]\n\"robots.range\" = [1.0]\n\"avoidance.law\" = [\"sliding\", 2]\n",
            &[
                "replicates: must be a whole number ≥ 1 (got 0)",
                "grid.\"robots.range\": no scenario key `range`",
                "grid.\"avoidance.law\"[1]: must be a string (got integer)",
            ],
        ),
        (
            "base = \"base.toml\"\nreplicates = 2\n[grid]\n\"robots.comm_range\" = [2.0, -1.0]\n",
            &["grid point 1 (robots.comm_range = -1.0): robots.comm_range: must be"],
        ),
        (
            "base = \"base.toml\"\nreplicates = 2\n[grid]\n\"obstacles.3.radius\" = [2.0]\n",
            &["grid.\"obstacles.3.radius\": the base scenario has 1 item in `obstacles`, so there is no item 3"],
        ),
        (
            "base = \"missing.toml\"\nreplicates = 2\n",
            &["base: cannot read the base scenario"],
        ),
        ("base = \"base.toml\"\nreplicates = 2\n[grid\n", &["line 3"]),
    ];
    for (k, (text, wants)) in cases.iter().enumerate() {
        let file = dir.join(format!("bad{k}.toml"));
        std::fs::write(&file, text).unwrap();
        let out = dir.join(format!("out{k}"));
        let o = sweep(&[s(&file), "--out", s(&out)]);
        let msg = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "case {k}: {msg}");
        assert!(
            msg.contains(s(&file)),
            "case {k} does not name the file: {msg}"
        );
        for w in *wants {
            assert!(msg.contains(w), "case {k}: missing {w:?} in\n{msg}");
        }
        assert!(!out.exists(), "case {k} wrote {}", out.display());
    }
    let file = sweep_file(&dir, "ok", 2, GRID);
    for (args, want) in [
        (vec!["--shard", "4/3"], "--shard \"4/3\": must be K/N"),
        (vec!["--jobs", "0"], "0 is not in 1.."),
        (vec!["--print-scenario", "9:0"], "must be POINT:REPLICATE"),
    ] {
        let out = dir.join("flags");
        let o = sweep(&[&[s(&file), "--out", s(&out)], args.as_slice()].concat());
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(stderr(&o).contains(want), "{args:?}: {}", stderr(&o));
        assert!(!out.exists());
    }
}

#[test]
#[cfg(unix)]
fn the_slurm_scripts_run_shards_one_after_another_and_merge() {
    let (dir, file, whole) = swept("sweep-slurm", 4);
    let out = dir.join("cluster");
    let scripts = crate::common::repo().join("scripts");
    let envs = |c: &mut std::process::Command| {
        c.env("SWEEP", &file)
            .env("OUT", &out)
            .env("FORMATION_SIM", env!("CARGO_BIN_EXE_formation-sim"))
            .env("SLURM_CPUS_PER_TASK", "2");
    };
    for k in 1..=3 {
        let mut c = std::process::Command::new("bash");
        c.arg(scripts.join("slurm_sweep.sbatch"))
            .env("SLURM_ARRAY_TASK_ID", k.to_string())
            .env("SLURM_ARRAY_TASK_COUNT", "3");
        envs(&mut c);
        let o = c.output().unwrap();
        assert!(o.status.success(), "task {k}: {}", stderr(&o));
    }
    // A requeued task (pre-empted, run again) resumes and adds nothing.
    let mut c = std::process::Command::new("bash");
    c.arg(scripts.join("slurm_sweep.sbatch"))
        .env("SLURM_ARRAY_TASK_ID", "2")
        .env("SLURM_ARRAY_TASK_COUNT", "3");
    envs(&mut c);
    let o = c.output().unwrap();
    assert!(
        o.status.success() && stderr(&o).contains("Ran 0 runs"),
        "{}",
        stderr(&o)
    );
    let mut c = std::process::Command::new("bash");
    c.arg(scripts.join("slurm_merge.sh")).env("SHARDS", "3");
    envs(&mut c);
    let o = c.output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(table(&out.join("merged")), table(&whole));
    assert!(out.join("merged/plots/converged_fraction.png").exists());
}

#[test]
fn plot_draws_a_sweep_folder() {
    let (dir, _, out) = swept("sweep-plot", 3);
    // The sweep drew its figures; `plot` draws them again at another size (--force:
    // they are there).
    let names = [
        "converged_at.png",
        "min_clearance.png",
        "converged_fraction.png",
    ];
    for f in names {
        assert_eq!(image_size(&out.join("plots").join(f)), (1200, 700), "{f}");
    }
    let o = bin().args(["plot", s(&out)]).output().unwrap();
    assert_eq!(
        o.status.code(),
        Some(2),
        "existing plots overwritten without --force"
    );
    let o = bin()
        .args([
            "plot",
            s(&out),
            "--width",
            "600",
            "--height",
            "400",
            "--force",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    for f in names {
        assert_eq!(image_size(&out.join("plots").join(f)), (600, 400), "{f}");
    }
    // A folder that is not a sweep's: a clear error.
    let o = bin().args(["plot", s(&dir)]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("not a sweep's output"),
        "{}",
        stderr(&o)
    );
}

fn image_size(path: &Path) -> (u32, u32) {
    let img = formation_sim::output::png_file::read_png(path).unwrap();
    (img.width, img.height)
}

/// Hostile sweep files: each is bad input (exit 2 with a message naming it), never a
/// panic or a hang, and nothing is written.
#[test]
fn hostile_sweep_files_are_refused_without_a_panic() {
    let dir = temp_dir("sweep-hostile");
    base(&dir);
    let cases = [
        "base = \"base.toml\"\nreplicates = 1000000000000\n[grid]\n\"robots.comm_range\" = [1.0, 2.0]\n",
        "base = \"base.toml\"\nreplicates = 2\n[grid]\n\"obstacles.99999999999999999999.radius\" = [1.0]\n",
        "base = \".\"\nreplicates = 2\n",
        "base = \"self.toml\"\nreplicates = 2\n",
        "base = \"base.toml\"\nreplicates = 2\nmaster_seed = -5\n[criteria]\nformation_error = \"x\"\nmin_clearance = nan\n",
        "base = \"base.toml\"\nreplicates = 2\ngrid = 5\n",
        "base = \"base.toml\"\nreplicates = 2\n[grid]\n\"robots.comm_range\" = []\n\"sensor.fov\" = [inf]\n",
        "base = \"base.toml\"\nreplicates = 2\n[grid]\n\"robots.v_max\" = [1e300]\n",
        "base = \"base.toml\"\nreplicates = 2\n[grid]\n\"sim.duration\" = [1e9]\n",
        "base = \"base.toml\"\nreplicates = 2\n[grid]\n\"initial.mode\" = [\"explicit\"]\n\"initial.poses\" = [[[0, 0, 0, 1]]]\n",
        "base = \"base.toml\"\nreplicates = 1\n[grid]\n\"robots.comm_range\" = [1.0,1.1,1.2,1.3,1.4,1.5,1.6,1.7,1.8,1.9]\n\"robots.v_max\" = [1.5,1.6,1.7,1.8,1.9,2.0,2.1,2.2,2.3,2.4]\n\"robots.w_max\" = [2.0,2.1,2.2,2.3,2.4,2.5,2.6,2.7,2.8,2.9]\n\"robots.lookahead\" = [1.0,1.1,1.2,1.3,1.4,1.5,1.6,1.7,1.8,1.9]\n\"sensor.range\" = [1.5,1.6,1.7,1.8,1.9,2.0,2.1,2.2,2.3,2.4]\n\"sensor.fov\" = [90,100,110,120,130,140,150,160,170,180]\n",
        "\u{0}\u{1}binary",
        "base = \"base.toml\"\nreplicates = 2\n[grid]\n\"a.b.c.d.e.f\" = [1]\n\"\" = [1]\n\"robots..v_max\" = [1]\n",
    ];
    for (k, text) in cases.iter().enumerate() {
        let file = if k == 3 {
            dir.join("self.toml")
        } else {
            dir.join(format!("h{k}.toml"))
        };
        std::fs::write(&file, text).unwrap();
        let out = dir.join(format!("out{k}"));
        let o = sweep(&[s(&file), "--out", s(&out)]);
        let msg = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "case {k}: {msg}");
        assert!(
            msg.starts_with("error: ") && !msg.contains("panicked"),
            "case {k}: {msg}"
        );
        assert!(!out.exists(), "case {k} wrote {}", out.display());
    }
}

/// A damaged manifest (hand-edited, truncated) is bad input for merge, plot and
/// resume, never a panic.
#[test]
fn a_damaged_manifest_is_refused() {
    let (dir, file, out) = swept("sweep-damaged", 2);
    let path = out.join("manifest.json");
    let good = std::fs::read_to_string(&path).unwrap();
    let mut m: serde_json::Value = serde_json::from_str(&good).unwrap();
    m["grid"]["keys"][0]["values"] = serde_json::json!([]);
    let damaged = [
        m.to_string(),
        good[..good.len() / 2].to_string(),
        "[]".to_string(),
    ];
    for (k, text) in damaged.iter().enumerate() {
        std::fs::write(&path, text).unwrap();
        for args in [
            vec!["merge", s(&out), "--out", s(&dir.join("m"))],
            vec!["plot", s(&out), "--force"],
            vec!["sweep", s(&file), "--out", s(&out), "--resume"],
        ] {
            let o = bin().args(&args).output().unwrap();
            assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
            if k == 0 {
                assert!(
                    stderr(&o).contains("a grid key has no values"),
                    "{}",
                    stderr(&o)
                );
            }
        }
    }
    assert!(!dir.join("m").exists());
}

#[test]
fn every_shipped_sweep_file_is_valid_as_typed() {
    // A study must run on a fresh clone: its file, its base scenario and every grid
    // point's scenario validate (what `sweep` checks before its first run).
    let dir = crate::common::repo().join("sweeps");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 9, "{files:?}");
    for f in files {
        let o = sweep(&[s(&f), "--print-scenario", "0:0"]);
        assert_eq!(o.status.code(), Some(0), "{}: {}", f.display(), stderr(&o));
    }
}
