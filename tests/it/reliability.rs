//! Issue 11: no input crashes, hangs or exhausts the program; interrupts leave nothing
//! misleading. Each case is built from an input that once failed.

use std::time::Duration;

use crate::common::{bin, scenario_path, stderr, temp_dir};
use crate::render::renderer;

/// SIGINT or SIGTERM at a few moments of a render: exit 130 / 143, a message saying
/// what was kept and how to continue, only complete frames, no temporary file.
#[test]
#[cfg(unix)]
fn an_interrupted_render_keeps_only_complete_frames() {
    if renderer(16, 16).is_none() {
        return;
    }
    let dir = temp_dir("interrupt");
    for (k, (delay_ms, signal, code)) in [(300, "INT", 130), (900, "TERM", 143), (1500, "INT", 130)]
        .into_iter()
        .enumerate()
    {
        let out = dir.join(format!("run{k}"));
        let child = bin()
            .args(["render", scenario_path("delta_obstacle").to_str().unwrap()])
            .args([
                "--out",
                out.to_str().unwrap(),
                "--width",
                "320",
                "--height",
                "180",
            ])
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(delay_ms));
        let killed = std::process::Command::new("kill")
            .args([&format!("-{signal}"), &child.id().to_string()])
            .status()
            .unwrap();
        assert!(killed.success());
        let o = child.wait_with_output().unwrap();
        let msg = stderr(&o);
        if o.status.code() == Some(0) {
            continue; // finished before the signal: nothing to check
        }
        assert_eq!(o.status.code(), Some(code), "{msg}");
        assert!(msg.contains("interrupted by SIG"), "{msg}");
        let mut files: Vec<String> = walk(&out);
        files.sort();
        assert!(
            files
                .iter()
                .all(|f| !f.contains(".part") && !f.rsplit('/').next().unwrap().starts_with('.')),
            "temporary files left: {files:?}"
        );
        let frames: Vec<&String> = files.iter().filter(|f| f.ends_with(".png")).collect();
        if !frames.is_empty() {
            let n = frames.len();
            assert!(
                msg.contains(&format!("kept frames 0..{n} (complete)")),
                "{msg}"
            );
            assert!(msg.contains(&format!("--frames {n}..")), "{msg}");
            for (i, f) in frames.iter().enumerate() {
                assert!(f.ends_with(&format!("frame_{i:06}.png")), "{f}");
                let bytes = std::fs::read(f).unwrap();
                assert_eq!(
                    &bytes[bytes.len() - 8..bytes.len() - 4],
                    b"IEND",
                    "{f} truncated"
                );
            }
        }
        assert!(!out.join("summary.json").exists() && !out.join("telemetry.csv").exists());
    }
}

fn walk(dir: &std::path::Path) -> Vec<String> {
    let mut out = Vec::new();
    if let Ok(rd) = std::fs::read_dir(dir) {
        for e in rd.flatten() {
            let p = e.path();
            if p.is_dir() {
                out.extend(walk(&p));
            } else {
                out.push(p.to_string_lossy().into_owned());
            }
        }
    }
    out
}

/// A run whose state stops being finite (validation keeps scenario files from getting
/// there, so the configuration is built in code) stops with an error naming robot,
/// step, time and quantity; it never yields a summary.
#[test]
fn a_state_that_stops_being_finite_is_a_runtime_error() {
    let mut scn = crate::common::load_with("delta", &[]);
    scn.sim.robots.v_max = 1e308;
    scn.sim.robots.v_min = 1e307;
    scn.sim.robots.lookahead = 1e308;
    let err = formation_sim::stream::FrameStream::new(&scn.sim, scn.schedule())
        .run(&mut [])
        .expect_err("an overflowing run fails");
    let msg = err.to_string();
    assert_eq!(err.exit_code(), 1, "{msg}");
    assert!(
        msg.contains("robot ") && msg.contains("at step ") && msg.contains("t = "),
        "{msg}"
    );
}

/// Every input in `tests/fuzz_corpus/` (the cases of issue 11 and what the fuzz test
/// found): `check` answers in time with exit 2 naming the key, or exit 0 with the
/// warning; where `check` accepts, `simulate` refuses what would be unbounded.
#[test]
fn the_fuzz_corpus_is_rejected_or_warned_about() {
    // (file, check's exit, text check prints, simulate's exit when check passes)
    let expect: [(&str, i32, &str, Option<i32>); 15] = [
        (
            "case01_region_1e308",
            2,
            "initial.region[1]: must be between",
            None,
        ),
        (
            "case02_region_i64_max",
            2,
            "initial.region[1]: must be between",
            None,
        ),
        (
            "case02_explicit_poses_1e19_apart",
            2,
            "initial.poses[1]: must be between",
            None,
        ),
        (
            "case03_duration_1e7_at_1000fps",
            0,
            "telemetry.csv would take about",
            Some(2),
        ),
        (
            // 10^4 bodies of radius 0.1 m cover twice the 16 m² square: with solid
            // robots (the default) the draw is refused, naming the first that found no
            // room.
            "case04_grid_10000_in_4m",
            2,
            "found no point outside the obstacles and the other robots' bodies",
            None,
        ),
        (
            "case05_region_1e308_both_ways",
            2,
            "initial.region[0]: must be between",
            None,
        ),
        (
            "case05_speeds_1e308",
            2,
            "robots.v_max: must be at most 1e9",
            None,
        ),
        (
            "case06_many_problems",
            2,
            "sim.dt (line 4, column 6): must be a number",
            None,
        ),
        (
            "case09_frame_16384",
            2,
            "render.width: a 16384x16384 frame needs 1024 MiB",
            None,
        ),
        (
            "case10_name_with_nul",
            2,
            "name: must not contain control characters",
            None,
        ),
        (
            "case10_name_300_chars",
            2,
            "name: must be at most 200 bytes",
            None,
        ),
        (
            "case11_comm_period_after_the_end",
            0,
            "sim.comm_period: robots first talk at t = 2 s",
            Some(0),
        ),
        (
            "case11_duration_1e7_at_30fps",
            0,
            "telemetry.csv would take about 384 GB",
            Some(2),
        ),
        (
            "case11_shared_slot",
            0,
            "robots 1 and 2 have the same slot",
            Some(0),
        ),
        (
            "fuzz_inf_expected_offsets",
            2,
            "formation.offsets[0]: must be between",
            None,
        ),
    ];
    let corpus = crate::common::repo().join("tests/fuzz_corpus");
    let files = std::fs::read_dir(&corpus).unwrap().count();
    assert_eq!(
        files,
        expect.len(),
        "every corpus file has an expectation here"
    );
    let dir = temp_dir("corpus");
    for (name, code, says, simulate) in expect {
        let path = corpus.join(format!("{name}.toml"));
        let start = std::time::Instant::now();
        let o = bin()
            .args(["check", path.to_str().unwrap()])
            .output()
            .unwrap();
        let all = format!("{}{}", String::from_utf8_lossy(&o.stdout), stderr(&o));
        assert_eq!(o.status.code(), Some(code), "{name}: {all}");
        assert!(all.contains(says), "{name}: {says:?} not in {all}");
        // Not a timing assertion on speed: a bound on hanging (check is instant here).
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "{name}: check hung"
        );
        if let Some(want) = simulate {
            let out = dir.join(name);
            let o = bin()
                .args([
                    "simulate",
                    path.to_str().unwrap(),
                    "--out",
                    out.to_str().unwrap(),
                ])
                .output()
                .unwrap();
            assert_eq!(o.status.code(), Some(want), "{name}: {}", stderr(&o));
            if want == 2 {
                assert!(!out.exists(), "{name}: exit 2 wrote {}", out.display());
            }
        }
    }
}

/// `--out` below a regular file is bad input (exit 2), not a runtime failure.
#[test]
fn an_output_path_below_a_file_is_bad_input() {
    let dir = temp_dir("out-below-file");
    let file = dir.join("file");
    std::fs::write(&file, "x").unwrap();
    let o = bin()
        .args(["simulate", scenario_path("delta").to_str().unwrap()])
        .args(["--out", file.join("sub").to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("is a file, not a directory"),
        "{}",
        stderr(&o)
    );
}

/// `check` on a device or a FIFO answers at once instead of reading forever.
#[test]
#[cfg(unix)]
fn a_scenario_path_that_is_not_a_regular_file_is_refused() {
    let o = bin().args(["check", "/dev/zero"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("not a regular file"), "{}", stderr(&o));
}
