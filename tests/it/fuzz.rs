//! A property test over hostile scenario files (issue 11): the shipped scenarios,
//! mutated — numbers set to extremes, keys deleted or duplicated, arrays resized, the
//! text truncated or sprinkled with random bytes — and run through `check` and, when
//! the run is small enough to finish quickly, `simulate`. For every case: no panic, an
//! exit code of 0, 1 or 2, nothing written on exit 2, and a finite summary on exit 0.
//! 500 cases per run (FUZZ_CASES overrides); failing inputs found once are kept in
//! `tests/fuzz_corpus/` and replayed by `reliability.rs`.

use std::path::Path;

use formation_sim::commands::{self, CheckRequest, Request, SimulateRequest, TelemetryArgs};
use formation_sim::environment::Environment;
use proptest::prelude::*;

use crate::common::{repo, temp_dir};

const SHIPPED: [&str; 8] = [
    "line",
    "delta",
    "delta_obstacle",
    "line_obstacle_angle",
    "delta_consensus",
    "polygon_obstacle",
    "corridor",
    "u_trap",
];

/// Extreme values a number may be replaced with.
const EXTREMES: [&str; 14] = [
    "0",
    "-1",
    "0.0",
    "-0.0",
    "1e308",
    "-1e308",
    "1e-308",
    "nan",
    "inf",
    "-inf",
    "9223372036854775807",
    "-9223372036854775808",
    "1e19",
    "\"fast\"",
];

#[derive(Clone, Debug)]
enum Mutation {
    /// Replace the value of line `line` (if it is `key = value`) by an extreme.
    Extreme { line: usize, value: usize },
    /// Delete a line.
    Delete { line: usize },
    /// Duplicate a line.
    Duplicate { line: usize },
    /// Grow or shrink the first array on a line: repeat or drop elements.
    Resize { line: usize, grow: bool },
    /// Cut the text at a fraction of its length.
    Truncate { at: f64 },
    /// Overwrite a byte.
    Byte { at: f64, byte: u8 },
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        4 => (0..60usize, 0..EXTREMES.len()).prop_map(|(line, value)| Mutation::Extreme { line, value }),
        2 => (0..60usize).prop_map(|line| Mutation::Delete { line }),
        1 => (0..60usize).prop_map(|line| Mutation::Duplicate { line }),
        1 => (0..60usize, any::<bool>()).prop_map(|(line, grow)| Mutation::Resize { line, grow }),
        1 => (0.0..1.0f64).prop_map(|at| Mutation::Truncate { at }),
        1 => (0.0..1.0f64, any::<u8>()).prop_map(|(at, byte)| Mutation::Byte { at, byte }),
    ]
}

fn apply(text: &str, m: &Mutation) -> Vec<u8> {
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    if lines.is_empty() {
        lines.push(String::new());
    }
    let pick = |line: usize, lines: &[String]| line % lines.len().max(1);
    match *m {
        Mutation::Extreme { line, value } => {
            let i = pick(line, &lines);
            if let Some((k, _)) = lines[i].split_once('=') {
                lines[i] = format!("{k}= {}", EXTREMES[value]);
            }
        }
        Mutation::Delete { line } => {
            if !lines.is_empty() {
                let i = pick(line, &lines);
                lines.remove(i);
            }
        }
        Mutation::Duplicate { line } => {
            if !lines.is_empty() {
                let i = pick(line, &lines);
                let l = lines[i].clone();
                lines.insert(i, l);
            }
        }
        Mutation::Resize { line, grow } => {
            let i = pick(line, &lines);
            let l = &lines[i];
            if let (Some(a), Some(b)) = (l.find('['), l.rfind(']')) {
                let inner = l[a + 1..b].to_string();
                let new = if grow {
                    format!("{inner}, {inner}")
                } else {
                    inner
                        .rsplit_once(',')
                        .map(|(x, _)| x.to_string())
                        .unwrap_or_default()
                };
                lines[i] = format!("{}[{new}]{}", &l[..a], &l[b + 1..]);
            }
        }
        Mutation::Truncate { .. } | Mutation::Byte { .. } => {}
    }
    let mut bytes = lines.join("\n").into_bytes();
    match *m {
        Mutation::Truncate { at } => bytes.truncate((bytes.len() as f64 * at) as usize),
        Mutation::Byte { at, byte } if !bytes.is_empty() => {
            let i = ((bytes.len() as f64 * at) as usize).min(bytes.len() - 1);
            bytes[i] = byte;
        }
        _ => {}
    }
    bytes
}

/// Every number in summary.json is finite; null only where the contract allows it.
fn assert_finite(v: &serde_json::Value, key: &str) {
    const NULLABLE: [&str; 13] = [
        "failed_robot",
        "failed_at",
        "max_error_after_failure",
        "recovered_at",
        "formation_converged_at",
        "first_disconnected_at",
        "min_clearance",
        "robots_min_distance",
        "longest_avoid_robot",
        "deepest_obstacle_penetration",
        "deepest_robot_overlap",
        "obstacle",
        "other_robot",
    ];
    match v {
        serde_json::Value::Null => assert!(NULLABLE.contains(&key), "{key} is null"),
        serde_json::Value::Number(n) => {
            assert!(n.as_f64().is_some_and(f64::is_finite), "{key} = {n}")
        }
        serde_json::Value::Array(a) => a.iter().for_each(|x| assert_finite(x, key)),
        serde_json::Value::Object(o) => o.iter().for_each(|(k, x)| assert_finite(x, k)),
        _ => {}
    }
}

/// Runs one mutated file through check and (small runs only) simulate.
fn run_case(dir: &Path, case: usize, bytes: &[u8]) {
    let path = dir.join(format!("case{case}.toml"));
    std::fs::write(&path, bytes).unwrap();
    let code = |r: formation_sim::Result<()>| r.err().map_or(0, |e| e.exit_code());
    let check = std::panic::catch_unwind(|| {
        code(commands::run(
            Request::Check(CheckRequest {
                scenarios: vec![path.clone()],
            }),
            &Environment::default(),
        ))
    });
    let check = check.unwrap_or_else(|_| panic!("check panicked on {}", path.display()));
    assert!([0, 2].contains(&check), "check exit {check}");
    if check != 0 {
        return;
    }
    // Simulate only what finishes in well under a second.
    let scn = formation_sim::scenario::load(&path).unwrap();
    let work = scn.robot_count() as f64 * scn.sim.steps as f64;
    if work > 5e5 {
        return;
    }
    let out = dir.join(format!("out{case}"));
    let sim = std::panic::catch_unwind(|| {
        code(commands::run(
            Request::Simulate(SimulateRequest {
                scenario: path.clone(),
                out: Some(out.clone()),
                telemetry: TelemetryArgs {
                    telemetry_every: Some(10),
                    telemetry_format: None,
                },
                force: false,
            }),
            &Environment::default(),
        ))
    });
    let sim = sim.unwrap_or_else(|_| panic!("simulate panicked on {}", path.display()));
    assert!([0, 1, 2].contains(&sim), "simulate exit {sim}");
    match sim {
        2 => assert!(!out.exists(), "exit 2 wrote {}", out.display()),
        0 => {
            let s: serde_json::Value =
                serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
            assert_finite(&s, "summary");
        }
        _ => {}
    }
    let _ = std::fs::remove_dir_all(&out);
}

fn cases() -> u32 {
    std::env::var("FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(500)
}

#[test]
fn mutated_scenarios_never_crash_and_exit_cleanly() {
    let dir = temp_dir("fuzz");
    let texts: Vec<String> = SHIPPED
        .iter()
        .map(|n| std::fs::read_to_string(repo().join(format!("scenarios/{n}.toml"))).unwrap())
        .collect();
    let case = std::cell::Cell::new(0usize);
    let config = ProptestConfig {
        cases: cases(),
        failure_persistence: None,
        ..ProptestConfig::default()
    };
    proptest!(config, |(which in 0..SHIPPED.len(), muts in proptest::collection::vec(mutation(), 1..4))| {
        let mut bytes = texts[which].clone().into_bytes();
        for m in &muts {
            let text = String::from_utf8_lossy(&bytes).into_owned();
            bytes = apply(&text, m);
        }
        case.set(case.get() + 1);
        run_case(&dir, case.get(), &bytes);
    });
}
