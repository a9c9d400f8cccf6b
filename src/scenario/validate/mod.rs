//! Validation: the serde mirror → [`Scenario`], section by section, collecting every
//! problem (see `problems.rs`) before failing. Here: the entry points, `[sim]` and
//! `[robots]`; `control.rs` reads what the robots sense and how they decide and move,
//! `obstacles.rs` the obstacles, `output.rs` `[render]` and `[telemetry]`. The
//! `[formation]` section is read in `shapes.rs` and `[initial]` in `initial.rs`.

mod control;
mod obstacles;
mod output;

use std::path::Path;

use super::file::{RobotsSection, ScenarioFile, SimSection};
use super::initial::{self, initial_poses};
use super::limits::{folder_name_problem, MAX_STEPS};
use super::overrides::Override;
use super::problems::Problems;
use super::schema;
use super::shapes::formation;
use super::Scenario;
use crate::error::{Error, Result};
use crate::sim::{RobotParams, SimConfig};

/// A TOML syntax error as a problem line: where, what, and for a duplicate key (whose
/// message names neither) the key as written and the table it is in.
pub fn syntax_problem(text: &str, e: &toml::de::Error) -> String {
    let span = e.span().unwrap_or(0..0);
    let (line, col) = schema::line_col(text, span.start);
    let msg = e.message().lines().next().unwrap_or("").trim();
    let key = text.get(span.clone()).map(str::trim).unwrap_or("");
    if msg == "duplicate key" && !key.is_empty() {
        // The nearest table header above the key, if any (a line such as `[sim]` or
        // `[[obstacles]]`; an array row such as `[1.0, 2.0],` is not one).
        let header = text
            .get(..span.start)
            .unwrap_or("")
            .lines()
            .rev()
            .map(str::trim)
            .find(|l| {
                let name = l.trim_start_matches('[');
                l.starts_with('[')
                    && name.starts_with(|c: char| c.is_alphabetic() || "_\"'".contains(c))
            });
        let table = match header {
            Some(h) => format!("in {}", h.split('#').next().unwrap_or(h).trim()),
            None => "at the top level".to_string(),
        };
        return format!("line {line}, column {col}: duplicate key `{key}` {table}");
    }
    format!("line {line}, column {col}: {msg}")
}

/// Parses TOML text and validates it; `path` is used in messages and for the default name.
///
/// Every problem is reported at once: syntax errors, unknown keys and values of the
/// wrong type (with line and column, see `schema.rs`), then the problems of the values
/// themselves; the keys found wrong are left out of the second pass.
pub fn from_toml_str(text: &str, path: &Path) -> Result<Scenario> {
    from_toml_with(text, path, &[])
}

/// [`from_toml_str`] with command-line overrides applied to the file's keys before the
/// values are validated, so a flag is checked by the same rules as the key it sets; a
/// problem with an overridden key names the flag.
pub fn from_toml_with(text: &str, path: &Path, overrides: &[Override]) -> Result<Scenario> {
    let invalid = |problems: Vec<String>| Error::Invalid {
        path: path.to_path_buf(),
        problems: problems
            .into_iter()
            .map(|p| Override::annotate(overrides, p))
            .collect(),
    };
    let (doc, syntax) = toml::de::DeTable::parse_recoverable(text);
    let mut problems: Vec<String> = syntax.iter().map(|e| syntax_problem(text, e)).collect();
    let shape = schema::check(text, doc.get_ref());
    problems.extend(shape.problems);
    if !syntax.is_empty() {
        return Err(invalid(problems));
    }
    let mut table: toml::Table =
        toml::from_str(text).map_err(|e| invalid(vec![e.message().to_string()]))?;
    // Last first, so that removing an array item does not shift the ones still to go.
    for p in shape.drop.iter().rev() {
        schema::remove(&mut table, p);
    }
    for o in overrides {
        if let Err(why) = o.apply(&mut table) {
            problems.push(format!("{}: {why}", o.key));
        }
    }
    let file: ScenarioFile = match table.try_into() {
        Ok(f) => f,
        Err(e) => {
            let e: toml::de::Error = e;
            problems.push(e.message().to_string());
            return Err(invalid(problems));
        }
    };
    // With keys dropped, the robot count or the start may be off: the initial poses are
    // resolved only for a file whose shape was right, so no false problem follows.
    match validate(file, path, problems.is_empty()) {
        Ok(s) if problems.is_empty() => Ok(s),
        Ok(_) => Err(invalid(problems)),
        Err(Error::Invalid { problems: more, .. }) => {
            problems.extend(more);
            Err(invalid(problems))
        }
        Err(e) => Err(e),
    }
}

/// Every section in file order (the order of the problems reported), then `[initial]`.
fn validate(f: ScenarioFile, path: &Path, resolve_initial: bool) -> Result<Scenario> {
    let mut p = Problems::new();
    let name = name(&mut p, f.name, path);
    let timing = timing(&mut p, &f.sim);
    let robots = robots(&mut p, &f.robots);
    let (offsets, travel) = formation(&mut p, f.formation.as_ref(), &f.initial);
    let (sensor, avoidance) = control::sensing(&mut p, &f.sensor, &f.avoidance, &robots);
    let (method, point) = control::method(&mut p, f.formation.as_ref(), &robots, offsets.len());
    let faults = control::faults(&mut p, &f.faults, &timing, offsets.len());
    let physics = control::physics(&mut p, &f.physics);
    let separation = control::separation(&mut p, f.separation.as_ref(), &robots, timing.dt);
    let obstacles = obstacles::obstacles(&mut p, &f.obstacles);
    let render = output::render(&mut p, &f.render);
    let telemetry = output::telemetry(&mut p, &f.telemetry);

    // [initial]: resolved last, and only when everything above is valid: it needs the
    // robot count, the speeds, the communication range and the obstacles.
    let mut initial = Vec::new();
    if p.is_empty() && !offsets.is_empty() && resolve_initial {
        let context = initial::Context {
            n: offsets.len(),
            seed: timing.seed,
            speeds: [robots.v_min, robots.v_max],
            comm_range: robots.comm_range,
            body_radius: robots.body_radius,
            solid_robots: physics.robots.solid(),
            obstacles: &obstacles,
            offsets: &offsets,
        };
        if let Some(poses) = initial_poses(&mut p, &f.initial, &context) {
            initial = poses;
        }
    }

    if !p.is_empty() {
        return Err(Error::Invalid {
            path: path.to_path_buf(),
            problems: p.into_messages(),
        });
    }
    Ok(Scenario {
        sim: SimConfig {
            name: name.clone(),
            duration: timing.duration,
            dt: timing.dt,
            steps: timing.steps,
            talk_every: timing.talk_every,
            robots,
            offsets,
            travel,
            initial,
            sensor,
            avoidance,
            obstacles,
            physics,
            separation,
            method,
            point,
            faults,
            converged_error: crate::sim::CONVERGED_ERROR,
        },
        name,
        render,
        telemetry,
    })
}

/// `name`, or the file stem.
fn name(p: &mut Problems, name: Option<String>, path: &Path) -> String {
    match name {
        Some(n) => {
            if let Some(why) = folder_name_problem(&n) {
                p.add("name", why);
            }
            n
        }
        None => path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "scenario".into()),
    }
}

/// The `[sim]` section, with the step counts it implies.
struct Timing {
    duration: f64,
    dt: f64,
    /// duration / dt (0 after a problem).
    steps: u64,
    /// comm_period / dt.
    talk_every: u64,
    seed: u64,
}

/// Whether `total / step` is a whole number (to within rounding of decimal inputs).
fn whole_steps(total: f64, step: f64) -> Option<u64> {
    let k = total / step;
    let r = k.round();
    if r >= 1.0 && (k - r).abs() <= 1e-9 * r.max(1.0) {
        Some(r as u64)
    } else {
        None
    }
}

/// The `[sim]` section.
fn timing(p: &mut Problems, s: &SimSection) -> Timing {
    let duration = p.positive("sim.duration", s.duration, 50.0);
    let dt = p.positive("sim.dt", s.dt, 0.01);
    let comm_period = p.positive("sim.comm_period", s.comm_period, 0.1);
    let seed = match s.seed {
        None => 1,
        Some(s) if s < 0 => {
            p.add(
                "sim.seed",
                format!("must be a non-negative integer (got {s})"),
            );
            1
        }
        Some(s) => s as u64,
    };
    let mut steps = 0;
    if duration / dt > MAX_STEPS {
        p.add(
            "sim.duration",
            format!("{duration} s at dt = {dt} s is more than {MAX_STEPS:e} steps"),
        );
    } else {
        match whole_steps(duration, dt) {
            Some(s) => steps = s,
            None => p.add(
                "sim.duration",
                format!(
                    "must be a whole number of steps of sim.dt (got {duration} s with dt = {dt} s)"
                ),
            ),
        }
    }
    let talk_every = match whole_steps(comm_period, dt) {
        Some(k) => k,
        None => {
            p.add(
                "sim.comm_period",
                format!("must be a whole number (≥ 1) of steps of sim.dt (got {comm_period} s with dt = {dt} s)"),
            );
            1
        }
    };
    Timing {
        duration,
        dt,
        steps,
        talk_every,
        seed,
    }
}

/// The `[robots]` section.
fn robots(p: &mut Problems, r: &RobotsSection) -> RobotParams {
    let v_max = p.positive("robots.v_max", r.v_max, 1.5);
    let v_min = p.positive("robots.v_min", r.v_min, 0.2);
    let w_max = p.positive("robots.w_max", r.w_max, 2.0);
    let comm_range = p.positive("robots.comm_range", r.comm_range, 2.0);
    let body_radius = p.positive("robots.body_radius", r.body_radius, 0.1);
    let lookahead = p.positive("robots.lookahead", r.lookahead, 2.0 * v_max / w_max);
    if v_min >= v_max {
        p.add(
            "robots.v_min",
            format!("must be below robots.v_max (got {v_min} ≥ {v_max})"),
        );
    }
    RobotParams {
        v_max,
        v_min,
        w_max,
        comm_range,
        body_radius,
        lookahead,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn problems(text: &str) -> Vec<String> {
        match from_toml_str(text, Path::new("x.toml")) {
            Err(Error::Invalid { problems, .. }) => problems,
            other => panic!("expected problems, got {other:?}"),
        }
    }

    #[test]
    fn problems_come_in_file_order_and_hold_back_the_initial_poses() {
        let got = problems(
            r#"
            [sim]
            seed = -1
            [robots]
            v_min = 2.0
            [formation]
            shape = "star"
            [initial]
            mode = "bogus"
            [render]
            layers = ["nope"]
            "#,
        );
        let keys: Vec<&str> = got.iter().map(|m| m.split(':').next().unwrap()).collect();
        assert_eq!(
            keys,
            [
                "sim.seed",
                "robots.v_min",
                "formation.shape",
                "render.layers[0]"
            ]
        );
        let got = problems("[formation]\nshape = \"line\"\n[initial]\nmode = \"bogus\"\n");
        assert_eq!(
            got,
            ["initial.mode: must be \"random\", \"around_slots\" or \"explicit\" (got \"bogus\")"]
        );
    }

    #[test]
    fn defaults_fill_a_minimal_file() {
        let s =
            from_toml_str("[formation]\nshape = \"line\"\n", Path::new("dir/min.toml")).unwrap();
        assert_eq!(s.name, "min");
        let c = &s.sim;
        assert_eq!((c.steps, c.talk_every, c.robot_count()), (5000, 10, 5));
        assert_eq!(c.robots.lookahead, 1.5);
        assert_eq!(c.initial.len(), 5);
        assert_eq!((s.render.width, s.render.height), (1280, 720));
    }
}
