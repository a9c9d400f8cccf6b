//! Validation: the serde mirror → [`Scenario`], section by section, collecting every
//! problem (see `problems.rs`) before failing. The `[formation]` section is read in
//! `shapes.rs` and `[initial]` in `initial.rs`; the rest is here.

use std::path::Path;

use super::file::{
    AvoidanceSection, FaultsSection, FormationSection, ObstacleSection, PhysicsSection,
    RenderSection, RobotsSection, ScenarioFile, SensorSection, SeparationSection, SimSection,
};
use super::initial::{self, initial_poses};
use super::limits::{folder_name_problem, MAX_MAGNITUDE, MAX_SIDE, MAX_STEPS, MAX_VERTICES};
use super::overrides::Override;
use super::problems::Problems;
use super::schema;
use super::shapes::formation;
use super::Scenario;
use crate::error::{Error, Result};
use crate::geometry::segments_touch;
use crate::obstacle::{Disc, Shape};
use crate::obstacle::{Polygon, Wall};
use crate::output::telemetry::{TelemetryFormat, TelemetrySettings};
use crate::render::settings::{
    frame_too_big, Camera, Layer, LayerSet, RenderSettings, SensorFill, MAX_FRAME_BYTES,
};
use crate::sim::separation;
use crate::sim::{
    AvoidConfig, AvoidLaw, ContactModel, FaultSpec, Method, Physics, PointControl, RobotParams,
    SensorSpec, SeparationSpec, SimConfig,
};
use glam::DVec2;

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
    let (sensor, avoidance) = sensing(&mut p, &f.sensor, &f.avoidance, &robots);
    let (method, point) = method(&mut p, f.formation.as_ref(), &robots, offsets.len());
    let faults = faults(&mut p, &f.faults, &timing, offsets.len());
    let physics = physics(&mut p, &f.physics);
    let separation = separation(&mut p, f.separation.as_ref(), &robots, timing.dt);
    let obstacles = obstacles(&mut p, &f.obstacles);
    let render = render(&mut p, &f.render);
    let mut telemetry = match f.telemetry.every {
        None => TelemetrySettings::default(),
        Some(n) if (0..=1_000_000_000).contains(&n) => TelemetrySettings {
            every: n as usize,
            chosen: true,
            ..TelemetrySettings::default()
        },
        Some(n) => {
            p.add(
                "telemetry.every",
                format!("must be a whole number of frames, 0 (header only) or more (got {n})"),
            );
            TelemetrySettings::default()
        }
    };
    telemetry.format = match f.telemetry.format.as_deref() {
        None | Some("csv") => TelemetryFormat::Csv,
        Some("parquet") => TelemetryFormat::Parquet,
        Some(other) => {
            p.add(
                "telemetry.format",
                format!("must be \"csv\" or \"parquet\" (got {other:?})"),
            );
            TelemetryFormat::Csv
        }
    };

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

/// The `[sensor]` and `[avoidance]` sections, checked together: the stand-off must
/// leave a robot room to turn away within the sensor range.
fn sensing(
    p: &mut Problems,
    s: &SensorSection,
    a: &AvoidanceSection,
    robots: &RobotParams,
) -> (SensorSpec, AvoidConfig) {
    let (v_max, w_max) = (robots.v_max, robots.w_max);
    let sensor_range = p.positive("sensor.range", s.range, 1.5);
    let fov_deg = p.positive("sensor.fov", s.fov, 180.0);
    if fov_deg > 360.0 {
        p.add(
            "sensor.fov",
            format!("must be at most 360 degrees (got {fov_deg})"),
        );
    }
    let law = match a.law.as_deref() {
        None | Some("sliding") => AvoidLaw::Sliding,
        Some("angle") => AvoidLaw::Angle,
        Some(other) => {
            p.add(
                "avoidance.law",
                format!("must be \"sliding\" or \"angle\" (got {other:?})"),
            );
            AvoidLaw::Sliding
        }
    };
    // d_o: the file calls it `avoidance.clearance`; in code it is the stand-off.
    let standoff = p.positive("avoidance.clearance", a.clearance, 0.5);
    let gain = p.positive("avoidance.gain", a.gain, 1.0);
    let saturation = p.positive("avoidance.saturation", a.saturation, 0.5);
    let d_min = sensor_range - v_max / w_max;
    if d_min <= 0.0 {
        p.add(
            "sensor.range",
            format!(
                "must exceed the minimum turning radius robots.v_max / robots.w_max = {} m (got {sensor_range})",
                v_max / w_max
            ),
        );
    } else if standoff > d_min {
        p.add(
            "avoidance.clearance",
            format!(
                "must be at most sensor.range − v_max / w_max = {d_min} m, or a robot cannot turn away in time (got {standoff})"
            ),
        );
    }
    let sensor = SensorSpec {
        range: sensor_range,
        half_fov: fov_deg.to_radians() / 2.0,
    };
    let avoidance = AvoidConfig {
        law,
        standoff,
        gain,
        saturation,
    };
    (sensor, avoidance)
}

/// `formation.method` and the keys of the other methods: `leader` (1-based, default 1)
/// and `leader_speed` (default (V_m + V_M) / 2) for leader–follower, `gain` (1/s,
/// default 1) and `point_distance` (m, default 0.25) for both.
fn method(
    p: &mut Problems,
    f: Option<&FormationSection>,
    robots: &RobotParams,
    n: usize,
) -> (Method, PointControl) {
    let d = FormationSection::default();
    let f = f.unwrap_or(&d);
    let point = PointControl {
        gain: p.positive("formation.gain", f.gain, 1.0),
        offset: p.positive("formation.point_distance", f.point_distance, 0.25),
        v_min: robots.v_min,
        v_max: robots.v_max,
        w_max: robots.w_max,
    };
    let name = f.method.as_deref().unwrap_or("savkin");
    let lf_keys = [
        ("leader", f.leader.is_some()),
        ("leader_speed", f.leader_speed.is_some()),
    ];
    if name != "leader_follower" {
        for (key, given) in lf_keys {
            if given {
                p.add(
                    &format!("formation.{key}"),
                    "only applies to method = \"leader_follower\"",
                );
            }
        }
    }
    let method = match name {
        "savkin" => Method::Savkin,
        "displacement" => Method::Displacement,
        "leader_follower" => {
            let leader = match f.leader {
                None => 0,
                Some(k) if k >= 1 && (k as u64) <= n.max(1) as u64 => (k - 1) as usize,
                Some(k) => {
                    p.add(
                        "formation.leader",
                        format!("must be a robot, 1 to {n} (got {k})"),
                    );
                    0
                }
            };
            let mid = 0.5 * (robots.v_min + robots.v_max);
            let speed = p.positive("formation.leader_speed", f.leader_speed, mid);
            if speed < robots.v_min || speed > robots.v_max {
                p.add(
                    "formation.leader_speed",
                    format!(
                        "must be within [robots.v_min, robots.v_max] = [{}, {}] (got {speed})",
                        robots.v_min, robots.v_max
                    ),
                );
            }
            Method::LeaderFollower { leader, speed }
        }
        other => {
            p.add(
                "formation.method",
                format!(
                    "must be \"savkin\", \"leader_follower\" or \"displacement\" (got {other:?})"
                ),
            );
            Method::Savkin
        }
    };
    (method, point)
}

/// The `[faults]` section: `fail_robot` (1-based; 0 for none) with `fail_at` (s, from 0
/// to the duration), `message_loss` (a probability), and the standard deviations
/// `motion_noise` (m/√s), `heading_noise` (rad/√s) and `position_noise` (m).
fn faults(p: &mut Problems, f: &FaultsSection, timing: &Timing, n: usize) -> FaultSpec {
    let mut spec = FaultSpec {
        seed: timing.seed,
        ..FaultSpec::default()
    };
    match (f.fail_robot, f.fail_at) {
        // 0: no robot fails (so that a sweep can vary the key).
        (None, None) | (Some(0), _) => {}
        (Some(k), Some(at)) => {
            let ok_robot = k >= 1 && (k as u64) <= n as u64;
            if !ok_robot {
                p.add(
                    "faults.fail_robot",
                    format!("must be a robot, 1 to {n} (got {k})"),
                );
            }
            let ok_time = at.is_finite() && at >= 0.0 && at <= timing.duration;
            if !ok_time {
                p.add(
                    "faults.fail_at",
                    format!(
                        "must be a time from 0 to sim.duration = {} s (got {at})",
                        timing.duration
                    ),
                );
            }
            if ok_robot && ok_time {
                spec.fail = Some(((k - 1) as usize, libm::round(at / timing.dt) as u64));
            }
        }
        (Some(_), None) => p.add("faults.fail_at", "is required with faults.fail_robot"),
        (None, Some(_)) => p.add("faults.fail_robot", "is required with faults.fail_at"),
    }
    for (key, value, slot) in [
        (
            "faults.motion_noise",
            f.motion_noise,
            &mut spec.motion_noise,
        ),
        (
            "faults.heading_noise",
            f.heading_noise,
            &mut spec.heading_noise,
        ),
        (
            "faults.position_noise",
            f.position_noise,
            &mut spec.position_noise,
        ),
    ] {
        match value {
            None => {}
            Some(v) if v.is_finite() && (0.0..=MAX_MAGNITUDE).contains(&v) => *slot = v,
            Some(v) => p.add(
                key,
                format!("must be a standard deviation of 0 or more (got {v})"),
            ),
        }
    }
    if let Some(q) = f.message_loss {
        if q.is_finite() && (0.0..=1.0).contains(&q) {
            spec.message_loss = q;
        } else {
            p.add(
                "faults.message_loss",
                format!("must be a probability from 0 to 1 (got {q})"),
            );
        }
    }
    spec
}

/// The `[physics]` section: the contact model against obstacles and between robots.
fn physics(p: &mut Problems, s: &PhysicsSection) -> Physics {
    let mut model = |key: &str, v: &Option<String>| match v.as_deref() {
        None => ContactModel::default(),
        Some(name) => ContactModel::from_name(name).unwrap_or_else(|| {
            p.add(
                key,
                format!("must be \"stop\", \"slide\" or \"pass\" (got {name:?})"),
            );
            ContactModel::default()
        }),
    };
    Physics {
        obstacles: model("physics.obstacles", &s.obstacles),
        robots: model("physics.robots", &s.robots),
    }
}

/// The `[separation]` section: on when present (unless `enabled = false`). `range`
/// (default 2R + 2ρ + 2 V_M·dt) must exceed two body radii, `close` (default
/// 2R + ρ + V_M·dt, at most `range`) too; `fov` in degrees (default 180); `margin` ≥ 0
/// (default 0.05 m).
fn separation(
    p: &mut Problems,
    s: Option<&SeparationSection>,
    robots: &RobotParams,
    dt: f64,
) -> Option<SeparationSpec> {
    let s = s?;
    let limits = separation::Limits {
        body_radius: robots.body_radius,
        v_min: robots.v_min,
        v_max: robots.v_max,
        w_max: robots.w_max,
        dt,
    };
    let two_r = 2.0 * robots.body_radius;
    let range = p.positive("separation.range", s.range, limits.head_on());
    let close = p.positive("separation.close", s.close, limits.standing().min(range));
    for (key, v) in [("separation.range", range), ("separation.close", close)] {
        if v <= two_r {
            p.add(
                key,
                format!(
                    "must exceed 2 × robots.body_radius = {two_r} m, or robots touch before they react (got {v})"
                ),
            );
        }
    }
    if close > range {
        p.add(
            "separation.close",
            // The default range is a sum of products: shown to the nanometre.
            format!(
                "must be at most separation.range = {} m (got {close})",
                libm::round(range * 1e9) / 1e9
            ),
        );
    }
    let fov = p.positive("separation.fov", s.fov, 180.0);
    if fov > 360.0 {
        p.add(
            "separation.fov",
            format!("must be at most 360 degrees (got {fov})"),
        );
    }
    let margin = match s.margin {
        None => 0.05,
        Some(m) if m.is_finite() && m >= 0.0 => m,
        Some(m) => {
            p.add(
                "separation.margin",
                format!("must be a distance of 0 m or more (got {m})"),
            );
            0.05
        }
    };
    s.enabled.unwrap_or(true).then(|| SeparationSpec {
        range,
        half_fov: fov.min(360.0).to_radians() / 2.0,
        close,
        reach: two_r + margin,
    })
}

/// The `[[obstacles]]` tables: each a disc (`center`, `radius`), a `polygon` or a `wall`
/// with `thickness`. One that is not valid is left out (with its problems).
fn obstacles(p: &mut Problems, list: &[ObstacleSection]) -> Vec<Shape> {
    let mut obstacles = Vec::new();
    for (k, o) in list.iter().enumerate() {
        let key = format!("obstacles.{k}");
        let disc = o.center.is_some() || o.radius.is_some();
        let given: Vec<&str> = [
            (disc, "center/radius"),
            (o.polygon.is_some(), "polygon"),
            (o.wall.is_some(), "wall"),
        ]
        .iter()
        .filter(|g| g.0)
        .map(|g| g.1)
        .collect();
        if given.len() > 1 {
            p.add(
                &key,
                format!(
                    "takes one shape: a disc (center and radius), a polygon, or a wall (got {})",
                    given.join(" and ")
                ),
            );
            continue;
        }
        if o.thickness.is_some() && o.wall.is_none() {
            p.add(
                &format!("{key}.thickness"),
                "belongs to a wall (wall = [[x, y], ...])",
            );
        }
        let shape = if let Some(vs) = &o.polygon {
            polygon(p, &format!("{key}.polygon"), vs).map(|v| Shape::Polygon(Polygon::new(v)))
        } else if let Some(vs) = &o.wall {
            let thickness = match o.thickness {
                Some(_) => Some(p.positive(&format!("{key}.thickness"), o.thickness, 1.0)),
                None => {
                    p.add(&format!("{key}.thickness"), "is required for a wall (m)");
                    None
                }
            };
            let line = polyline(p, &format!("{key}.wall"), vs, 2);
            line.zip(thickness)
                .map(|(v, w)| Shape::Wall(Wall::new(v, w)))
        } else {
            let center = match &o.center {
                Some(c) => p.pair(&format!("{key}.center"), c),
                None => {
                    p.add(
                        &format!("{key}.center"),
                        "is required (or give polygon = [[x, y], ...] or wall = [[x, y], ...])",
                    );
                    None
                }
            };
            let radius = match o.radius {
                Some(_) => p.positive(&format!("{key}.radius"), o.radius, 1.0),
                None => {
                    p.add(&format!("{key}.radius"), "is required");
                    1.0
                }
            };
            center.map(|center| Shape::Disc(Disc { center, radius }))
        };
        obstacles.extend(shape);
    }
    obstacles
}

/// A list of at least `min` points, finite, no two consecutive equal, at most
/// [`MAX_VERTICES`].
fn polyline(p: &mut Problems, key: &str, vs: &[Vec<f64>], min: usize) -> Option<Vec<DVec2>> {
    if vs.len() > MAX_VERTICES {
        p.add(
            key,
            format!("has {} vertices; at most {MAX_VERTICES}", vs.len()),
        );
        return None;
    }
    let mut out = Vec::with_capacity(vs.len());
    let mut ok = true;
    for (i, v) in vs.iter().enumerate() {
        match p.pair(&format!("{key}.{i}"), v) {
            Some(q) if out.last() == Some(&q) => {
                p.add(
                    &format!("{key}.{i}"),
                    format!("repeats the vertex before it ({}, {})", q.x, q.y),
                );
                ok = false;
            }
            Some(q) => out.push(q),
            None => ok = false,
        }
    }
    if !ok {
        return None;
    }
    if out.len() < min {
        p.add(
            key,
            format!("needs at least {min} distinct vertices (got {})", out.len()),
        );
        return None;
    }
    Some(out)
}

/// A simple polygon: at least 3 distinct vertices (a last vertex equal to the first is
/// dropped), no edge crossing or touching another except at their shared vertex, and no
/// edge doubling back on the one before.
fn polygon(p: &mut Problems, key: &str, vs: &[Vec<f64>]) -> Option<Vec<DVec2>> {
    let mut v = polyline(p, key, vs, 3)?;
    if v.len() > 3 && v.first() == v.last() {
        v.pop();
    }
    let n = v.len();
    if n < 3 || v.first() == v.last() {
        p.add(
            key,
            format!("needs at least 3 distinct vertices (got {})", n.min(2)),
        );
        return None;
    }
    let edge = |i: usize| (v[i], v[(i + 1) % n]);
    for i in 0..n {
        let (a, b) = edge(i);
        let (_, c) = edge((i + 1) % n);
        let (e, f) = (b - a, c - b);
        if e.perp_dot(f) == 0.0 && e.dot(f) < 0.0 {
            p.add(
                &format!("{key}.{}", (i + 1) % n),
                "the polygon doubles back on itself here (its edges overlap); a polygon must be simple",
            );
            return None;
        }
        for j in i + 2..n {
            if i == 0 && j == n - 1 {
                continue;
            }
            let (c, d) = edge(j);
            if segments_touch(a, b, c, d) {
                p.add(
                    &format!("{key}.{i}"),
                    format!(
                        "the edge from vertex {i} to {} meets the edge from vertex {j} to {}; a polygon must be simple (no self-intersection)",
                        (i + 1) % n,
                        (j + 1) % n
                    ),
                );
                return None;
            }
        }
    }
    Some(v)
}

/// The `[render]` section.
fn render(p: &mut Problems, r: &RenderSection) -> RenderSettings {
    let side = |p: &mut Problems, key: &str, v: Option<i64>, d: u32| match v {
        None => d,
        Some(x) if (1..=MAX_SIDE).contains(&x) => x as u32,
        Some(x) => {
            p.add(
                key,
                format!("must be between 1 and {MAX_SIDE} pixels (got {x})"),
            );
            d
        }
    };
    let width = side(p, "render.width", r.width, 1280);
    let height = side(p, "render.height", r.height, 720);
    if let Some(why) = frame_too_big(width, height, MAX_FRAME_BYTES) {
        p.add("render.width", why);
    }
    let fps = p.positive("render.fps", r.fps, 30.0);
    if fps > 1000.0 {
        p.add("render.fps", format!("must be at most 1000 (got {fps})"));
    }
    let trail = match r.trail {
        None => 10.0,
        Some(t) if t.is_finite() && (0.0..=MAX_MAGNITUDE).contains(&t) => t,
        Some(t) => {
            p.add(
                "render.trail",
                format!(
                    "must be a non-negative number of seconds, at most {MAX_MAGNITUDE:e} (got {t})"
                ),
            );
            10.0
        }
    };
    let camera = match (r.camera.as_deref(), &r.view) {
        (None | Some("follow"), None) => Camera::Follow,
        (Some("fit"), None) => Camera::Fit,
        (Some("fixed"), Some(v)) => match p.rect("render.view", v) {
            Some(rect) => Camera::Fixed(rect),
            None => Camera::Follow,
        },
        (Some("fixed"), None) => {
            p.add("render.view", "is required with camera = \"fixed\"");
            Camera::Follow
        }
        (None | Some("follow") | Some("fit"), Some(_)) => {
            p.add("render.view", "only applies to camera = \"fixed\"");
            Camera::Follow
        }
        (Some(other), _) => {
            p.add(
                "render.camera",
                format!("must be \"follow\", \"fit\" or \"fixed\" (got {other:?})"),
            );
            Camera::Follow
        }
    };
    let layers = match &r.layers {
        None => LayerSet::ALL,
        Some(list) => {
            let mut on = LayerSet::NONE;
            for (k, name) in list.iter().enumerate() {
                match Layer::from_name(name) {
                    Some(l) => on = on.with(l),
                    None => p.add(
                        &format!("render.layers[{k}]"),
                        format!(
                            "unknown layer {name:?}; the layers are {}",
                            Layer::ALL.map(Layer::name).join(", ")
                        ),
                    ),
                }
            }
            on
        }
    };
    let sensor_fill = match r.sensor_fill.as_deref() {
        None | Some("sensing") => SensorFill::Sensing,
        Some("always") => SensorFill::Always,
        Some(other) => {
            p.add(
                "render.sensor_fill",
                format!("must be \"sensing\" or \"always\" (got {other:?})"),
            );
            SensorFill::Sensing
        }
    };
    RenderSettings {
        width,
        height,
        fps,
        camera,
        trail,
        layers,
        sensor_fill,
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
