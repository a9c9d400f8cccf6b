//! Shared helpers: load shipped scenarios with overrides, run the binary.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use formation_sim::scenario::{self, Scenario};
use formation_sim::sim::{Sim, SimConfig, Summary};

pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn scenario_path(name: &str) -> PathBuf {
    repo().join("scenarios").join(format!("{name}.toml"))
}

/// A shipped scenario's TOML with some keys replaced, e.g. `[("sim", "seed", 3.into())]`.
pub fn toml_with(name: &str, edits: &[(&str, &str, toml::Value)]) -> String {
    let text = std::fs::read_to_string(scenario_path(name)).expect("shipped scenario exists");
    let mut table: toml::Table = text.parse().expect("shipped scenario parses");
    for (section, key, value) in edits {
        if section.is_empty() {
            table.insert(key.to_string(), value.clone());
            continue;
        }
        let sec = table
            .entry(section.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        match sec {
            toml::Value::Table(t) => {
                t.insert(key.to_string(), value.clone());
            }
            toml::Value::Array(a) => {
                // [[obstacles]]: edit the first one.
                if let Some(toml::Value::Table(t)) = a.first_mut() {
                    t.insert(key.to_string(), value.clone());
                }
            }
            _ => panic!("{section} is not a table"),
        }
    }
    toml::to_string(&table).expect("serialises")
}

pub fn load_with(name: &str, edits: &[(&str, &str, toml::Value)]) -> Scenario {
    let text = toml_with(name, edits);
    scenario::from_toml_str(&text, Path::new(&format!("{name}.toml")))
        .unwrap_or_else(|e| panic!("{e}"))
}

pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_formation-sim"))
}

pub fn run(args: &[&str]) -> Output {
    bin()
        .args(args)
        .current_dir(repo())
        .output()
        .expect("binary runs")
}

/// A fresh temporary directory under target/ (removed first if left over).
pub fn temp_dir(name: &str) -> PathBuf {
    let d = repo().join("target").join("it-tmp").join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Whether every test must run: CI sets FORMATION_SIM_REQUIRE_TOOLS=1 (see `.ci/run`),
/// under which a missing system tool fails the test that needs it instead of skipping.
pub fn tools_required() -> bool {
    match std::env::var("FORMATION_SIM_REQUIRE_TOOLS").as_deref() {
        Err(_) | Ok("") | Ok("0") => false,
        Ok("1") => true,
        Ok(v) => panic!("FORMATION_SIM_REQUIRE_TOOLS must be 0 or 1 (got {v:?})"),
    }
}

/// Reports that `tool` is missing: one line on stderr and the caller skips, or a
/// failure under FORMATION_SIM_REQUIRE_TOOLS=1.
pub fn missing_tool(tool: &str, install: &str, detail: &str) {
    let detail = detail.lines().next().unwrap_or_default();
    if tools_required() {
        panic!("{tool} is missing ({detail}); FORMATION_SIM_REQUIRE_TOOLS=1 forbids skipping: install it with `{install}`");
    }
    // Straight to the stderr handle, past libtest's capture, so the skip shows in a
    // passing run too.
    use std::io::Write;
    let _ = writeln!(
        std::io::stderr(),
        "skipped: {tool} is missing ({detail}); install it with `{install}`"
    );
}

/// Whether the program `name` runs (`name -version`), reporting it missing otherwise.
pub fn have_program(name: &str, install: &str) -> bool {
    let ok = Command::new(name)
        .arg("-version")
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    if !ok {
        missing_tool(name, install, &format!("`{name}` not found on PATH"));
    }
    ok
}

/// The state's digest after every step of a run on `threads` threads, and its summary.
pub fn digests_per_step(cfg: &SimConfig, threads: usize) -> (Vec<u64>, Summary) {
    digests_of(Sim::with_threads(cfg, threads))
}

/// The digest after every step of `sim` to the end of its run, and its summary.
pub fn digests_of(mut sim: Sim) -> (Vec<u64>, Summary) {
    let mut trace = Vec::new();
    while !sim.done() {
        sim.step();
        trace.push(sim.digest());
    }
    (trace, sim.summary())
}
