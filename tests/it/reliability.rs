//! Issue 11: no input crashes, hangs or exhausts the program; interrupts leave nothing
//! misleading. Each case is built from an input that once failed.

use std::time::Duration;

use crate::common::{bin, scenario_path, stderr, temp_dir, toml_with};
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

/// A run whose state overflows stops with exit 1 naming robot, step, time and
/// quantity; it never reports convergence over NaN.
#[test]
fn a_state_that_stops_being_finite_is_a_runtime_error() {
    let dir = temp_dir("nonfinite");
    let path = dir.join("huge.toml");
    std::fs::write(
        &path,
        toml_with(
            "delta",
            &[
                ("robots", "v_max", 1e308.into()),
                ("robots", "v_min", 1e307.into()),
                ("robots", "w_max", 1e308.into()),
                ("robots", "lookahead", 1e308.into()),
            ],
        ),
    )
    .unwrap();
    let out = dir.join("out");
    let o = bin()
        .args([
            "simulate",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let msg = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{msg}");
    assert!(
        msg.contains("robot ") && msg.contains("at step ") && msg.contains("t = "),
        "{msg}"
    );
    assert!(!msg.contains("converged"), "{msg}");
    assert!(!out.join("summary.json").exists());
}
