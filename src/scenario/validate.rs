//! Validation: the serde mirror → [`Scenario`], collecting every problem with its key
//! path and value, and the non-fatal warnings of `check`.

use std::f64::consts::PI;
use std::path::Path;

use rand_chacha::rand_core::{RngCore, SeedableRng};

use super::file::{FormationSection, ScenarioFile};
use super::Scenario;
use crate::error::{Error, Result};
use crate::geometry::V2;
use crate::output::telemetry::TelemetrySettings;
use crate::render::settings::{Camera, Layer, LayerSet, RenderSettings, SensorFill};
use crate::sim::graph::components_of;
use crate::sim::{
    AvoidConfig, AvoidLaw, Disc, Pose, RobotParams, SensorSpec, SimConfig, TravelMode,
};

/// Most robots a scenario may have (checked before anything is allocated).
pub const MAX_ROBOTS: usize = 10_000_000;
/// Most pixels on a side of a rendered frame.
pub const MAX_SIDE: i64 = 16384;
/// Most integration steps in one run.
pub const MAX_STEPS: f64 = 1e9;
/// Tries of the random initial draw before giving up on `require_connected`.
pub const MAX_DRAWS: u32 = 1000;

struct Problems(Vec<String>);

impl Problems {
    fn add(&mut self, key: &str, msg: impl std::fmt::Display) {
        self.0.push(format!("{key}: {msg}"));
    }
    /// A finite number > 0, or the default.
    fn positive(&mut self, key: &str, v: Option<f64>, default: f64) -> f64 {
        match v {
            None => default,
            Some(x) if !x.is_finite() => {
                self.add(key, format!("must be a finite number (got {x})"));
                default
            }
            Some(x) if x <= 0.0 => {
                self.add(key, format!("must be positive (got {x})"));
                default
            }
            Some(x) => x,
        }
    }
    fn finite(&mut self, key: &str, v: f64) -> f64 {
        if !v.is_finite() {
            self.add(key, format!("must be a finite number (got {v})"));
            0.0
        } else {
            v
        }
    }
    fn pair(&mut self, key: &str, v: &[f64]) -> Option<V2> {
        if v.len() != 2 {
            self.add(
                key,
                format!("must be a pair [x, y] (got {} numbers)", v.len()),
            );
            return None;
        }
        if v.iter().any(|x| !x.is_finite()) {
            self.add(key, format!("must be finite numbers (got {v:?})"));
            return None;
        }
        Some(V2::new(v[0], v[1]))
    }
    fn rect(&mut self, key: &str, v: &[Vec<f64>]) -> Option<[V2; 2]> {
        if v.len() != 2 {
            self.add(
                key,
                format!("must be [[x0, y0], [x1, y1]] (got {} pairs)", v.len()),
            );
            return None;
        }
        let a = self.pair(&format!("{key}[0]"), &v[0])?;
        let b = self.pair(&format!("{key}[1]"), &v[1])?;
        if a.x >= b.x || a.y >= b.y {
            self.add(
                key,
                format!(
                    "the first corner must be below and left of the second (got [[{}, {}], [{}, {}]])",
                    a.x, a.y, b.x, b.y
                ),
            );
            return None;
        }
        Some([a, b])
    }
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

/// Parses TOML text and validates it; `path` is used in messages and for the default name.
pub fn from_toml_str(text: &str, path: &Path) -> Result<Scenario> {
    let file: ScenarioFile = toml::from_str(text).map_err(|e| Error::Toml {
        path: path.to_path_buf(),
        message: e.to_string().trim_end().to_string(),
    })?;
    validate(file, path)
}

fn validate(f: ScenarioFile, path: &Path) -> Result<Scenario> {
    let mut p = Problems(Vec::new());

    let name = match f.name {
        Some(n) if n.trim().is_empty() => {
            p.add("name", "must not be empty");
            String::new()
        }
        Some(n) if n.contains(['/', '\\']) || n == "." || n == ".." => {
            p.add(
                "name",
                format!("must not contain path separators (got {n:?})"),
            );
            n
        }
        Some(n) => n,
        None => path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "scenario".into()),
    };

    // [sim]
    let duration = p.positive("sim.duration", f.sim.duration, 50.0);
    let dt = p.positive("sim.dt", f.sim.dt, 0.01);
    let comm_period = p.positive("sim.comm_period", f.sim.comm_period, 0.1);
    let seed = match f.sim.seed {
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

    // [robots]
    let r = &f.robots;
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

    // [formation]
    let (offsets, travel) = formation(&mut p, f.formation.as_ref(), &f.initial);

    // [sensor], [avoidance]
    let sensor_range = p.positive("sensor.range", f.sensor.range, 1.5);
    let fov_deg = p.positive("sensor.fov", f.sensor.fov, 180.0);
    if fov_deg > 360.0 {
        p.add(
            "sensor.fov",
            format!("must be at most 360 degrees (got {fov_deg})"),
        );
    }
    let law = match f.avoidance.law.as_deref() {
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
    let clearance = p.positive("avoidance.clearance", f.avoidance.clearance, 0.5);
    let gain = p.positive("avoidance.gain", f.avoidance.gain, 1.0);
    let saturation = p.positive("avoidance.saturation", f.avoidance.saturation, 0.5);
    let d_min = sensor_range - v_max / w_max;
    if d_min <= 0.0 {
        p.add(
            "sensor.range",
            format!(
                "must exceed the minimum turning radius robots.v_max / robots.w_max = {} m (got {sensor_range})",
                v_max / w_max
            ),
        );
    } else if clearance > d_min {
        p.add(
            "avoidance.clearance",
            format!(
                "must be at most sensor.range − v_max / w_max = {d_min} m, or a robot cannot turn away in time (got {clearance})"
            ),
        );
    }

    // [[obstacles]]
    let mut obstacles = Vec::new();
    for (k, o) in f.obstacles.iter().enumerate() {
        let key = format!("obstacles[{k}]");
        let center = match &o.center {
            Some(c) => p.pair(&format!("{key}.center"), c),
            None => {
                p.add(&format!("{key}.center"), "is required");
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
        if let Some(center) = center {
            obstacles.push(Disc { center, radius });
        }
    }

    // [render]
    let render = render(&mut p, &f.render);

    // [initial]: resolved last, it needs everything above to be sane.
    let n = offsets.len();
    let mut initial = Vec::new();
    if p.0.is_empty() && n > 0 {
        if let Some(poses) = initial_poses(
            &mut p,
            &f.initial,
            n,
            seed,
            [v_min, v_max],
            comm_range,
            body_radius,
            &obstacles,
        ) {
            initial = poses;
        }
    }

    if !p.0.is_empty() {
        return Err(Error::Invalid {
            path: path.to_path_buf(),
            problems: p.0,
        });
    }
    Ok(Scenario {
        sim: SimConfig {
            name: name.clone(),
            duration,
            dt,
            steps,
            talk_every,
            robots: RobotParams {
                v_max,
                v_min,
                w_max,
                comm_range,
                body_radius,
                lookahead,
            },
            offsets,
            travel,
            initial,
            sensor: SensorSpec {
                range: sensor_range,
                half_fov: fov_deg.to_radians() / 2.0,
            },
            avoidance: AvoidConfig {
                law,
                standoff: clearance,
                gain,
                saturation,
            },
            obstacles,
        },
        name,
        render,
        telemetry: TelemetrySettings::default(),
    })
}

/// The seed's Table 2 configuration vectors, as reconstructed here: `line` puts robots
/// abreast, Y_i = (i − 1)·spacing (so y_1 − y_2 = −0.5 at the default spacing, as in
/// Table 5); `delta` is a wedge led by robot 1 with the others in pairs behind it.
pub fn shape_offsets(shape: &str, count: usize, spacing: f64, columns: usize) -> Option<Vec<V2>> {
    let s = spacing;
    let out = match shape {
        "line" => (0..count).map(|i| V2::new(0.0, i as f64 * s)).collect(),
        "delta" => (0..count)
            .map(|i| {
                if i == 0 {
                    V2::new(0.0, 0.0)
                } else {
                    let row = i.div_ceil(2) as f64;
                    let side = if i % 2 == 1 { 1.0 } else { -1.0 };
                    V2::new(-row * s, side * row * s)
                }
            })
            .collect(),
        "grid" => {
            let cols = columns.max(1);
            (0..count)
                .map(|i| V2::new(-((i / cols) as f64) * s, (i % cols) as f64 * s))
                .collect()
        }
        "circle" => {
            // Circumference count·spacing, so neighbours on the circle are `spacing` apart.
            let radius = count as f64 * s / (2.0 * PI);
            (0..count)
                .map(|i| {
                    let a = 2.0 * PI * i as f64 / count as f64;
                    V2::new(radius * libm::cos(a), radius * libm::sin(a))
                })
                .collect()
        }
        _ => return None,
    };
    Some(out)
}

fn formation(
    p: &mut Problems,
    f: Option<&FormationSection>,
    initial: &super::file::InitialSection,
) -> (Vec<V2>, TravelMode) {
    let Some(f) = f else {
        p.add(
            "formation",
            "is required: give formation.offsets = [[x, y], ...] or formation.shape = \"line\" | \"delta\" | \"grid\" | \"circle\"",
        );
        return (Vec::new(), TravelMode::XAxis);
    };
    let travel = match f.heading.as_deref() {
        None | Some("x_axis") => TravelMode::XAxis,
        Some("consensus") => TravelMode::Consensus,
        Some(other) => {
            p.add(
                "formation.heading",
                format!("must be \"x_axis\" or \"consensus\" (got {other:?})"),
            );
            TravelMode::XAxis
        }
    };
    let offsets = match (&f.offsets, &f.shape) {
        (Some(_), Some(_)) => {
            p.add("formation", "give either offsets or shape, not both");
            Vec::new()
        }
        (Some(list), None) => {
            if f.count.is_some() || f.spacing.is_some() || f.columns.is_some() {
                p.add(
                    "formation",
                    "count, spacing and columns go with shape, not with offsets",
                );
            }
            if list.is_empty() {
                p.add("formation.offsets", "must list at least one robot");
            }
            if list.len() > super::validate::MAX_ROBOTS {
                p.add(
                    "formation.offsets",
                    format!("more than {MAX_ROBOTS} robots"),
                );
                return (Vec::new(), travel);
            }
            let mut out = Vec::with_capacity(list.len());
            for (i, o) in list.iter().enumerate() {
                if let Some(v) = p.pair(&format!("formation.offsets[{i}]"), o) {
                    out.push(v);
                }
            }
            out
        }
        (None, Some(shape)) => {
            let default_count = initial.poses.as_ref().map(|v| v.len() as i64).unwrap_or(5);
            let count = f.count.unwrap_or(default_count);
            if count < 1 || count as usize > MAX_ROBOTS {
                p.add(
                    "formation.count",
                    format!("must be between 1 and {MAX_ROBOTS} (got {count})"),
                );
                return (Vec::new(), travel);
            }
            let count = count as usize;
            let spacing = p.positive("formation.spacing", f.spacing, 0.5);
            let columns = match f.columns {
                None => (count as f64).sqrt().ceil() as usize,
                Some(c) if c >= 1 => c as usize,
                Some(c) => {
                    p.add("formation.columns", format!("must be at least 1 (got {c})"));
                    1
                }
            };
            if f.columns.is_some() && shape != "grid" {
                p.add("formation.columns", "only applies to shape = \"grid\"");
            }
            match shape_offsets(shape, count, spacing, columns) {
                Some(v) => v,
                None => {
                    p.add(
                        "formation.shape",
                        format!(
                            "must be \"line\", \"delta\", \"grid\" or \"circle\" (got {shape:?})"
                        ),
                    );
                    Vec::new()
                }
            }
        }
        (None, None) => {
            p.add(
                "formation",
                "needs offsets = [[x, y], ...] or shape = \"line\" | \"delta\" | \"grid\" | \"circle\"",
            );
            Vec::new()
        }
    };
    (offsets, travel)
}

fn render(p: &mut Problems, r: &super::file::RenderSection) -> RenderSettings {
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
    let fps = p.positive("render.fps", r.fps, 30.0);
    if fps > 1000.0 {
        p.add("render.fps", format!("must be at most 1000 (got {fps})"));
    }
    let trail = match r.trail {
        None => 10.0,
        Some(t) if t.is_finite() && t >= 0.0 => t,
        Some(t) => {
            p.add(
                "render.trail",
                format!("must be a non-negative number of seconds (got {t})"),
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

/// A uniform draw in [0, 1) from the top 53 bits: value-stable across versions, unlike
/// a library's distribution code.
fn unit(rng: &mut rand_chacha::ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

#[allow(clippy::too_many_arguments)]
fn initial_poses(
    p: &mut Problems,
    init: &super::file::InitialSection,
    n: usize,
    seed: u64,
    speeds: [f64; 2],
    comm_range: f64,
    body_radius: f64,
    obstacles: &[Disc],
) -> Option<Vec<Pose>> {
    let mode = init.mode.as_deref().unwrap_or(if init.poses.is_some() {
        "explicit"
    } else {
        "random"
    });
    match mode {
        "explicit" => {
            for key in ["region", "heading_range", "require_connected"] {
                let given = match key {
                    "region" => init.region.is_some(),
                    "heading_range" => init.heading_range.is_some(),
                    _ => init.require_connected.is_some(),
                };
                if given {
                    p.add(
                        &format!("initial.{key}"),
                        "only applies to mode = \"random\"",
                    );
                }
            }
            let Some(list) = &init.poses else {
                p.add(
                    "initial.poses",
                    "is required with mode = \"explicit\": [[x, y, theta, v], ...]",
                );
                return None;
            };
            if list.len() != n {
                p.add(
                    "initial.poses",
                    format!(
                        "lists {} robots but the formation has {n} offsets",
                        list.len()
                    ),
                );
                return None;
            }
            let mut poses = Vec::with_capacity(n);
            for (i, q) in list.iter().enumerate() {
                let key = format!("initial.poses[{i}]");
                if q.len() != 4 {
                    p.add(
                        &key,
                        format!("must be [x, y, theta, v] (got {} numbers)", q.len()),
                    );
                    continue;
                }
                let q: Vec<f64> = q.iter().map(|&x| p.finite(&key, x)).collect();
                if q[3] < speeds[0] || q[3] > speeds[1] {
                    p.add(
                        &key,
                        format!(
                            "speed must be within [robots.v_min, robots.v_max] = [{}, {}] (got {})",
                            speeds[0], speeds[1], q[3]
                        ),
                    );
                }
                let z = V2::new(q[0], q[1]);
                for (k, o) in obstacles.iter().enumerate() {
                    if o.clearance(z) < body_radius {
                        p.add(
                            &key,
                            format!(
                                "robot {} at ({}, {}) starts inside obstacles[{k}] (centre ({}, {}), radius {})",
                                i + 1, z.x, z.y, o.center.x, o.center.y, o.radius
                            ),
                        );
                    }
                }
                poses.push(Pose {
                    x: q[0],
                    y: q[1],
                    theta: crate::geometry::wrap_angle(q[2]),
                    v: q[3],
                });
            }
            Some(poses)
        }
        "random" => {
            if init.poses.is_some() {
                p.add("initial.poses", "only applies to mode = \"explicit\"");
            }
            let region = match &init.region {
                None => [V2::new(0.0, 0.0), V2::new(4.0, 4.0)],
                Some(r) => p.rect("initial.region", r)?,
            };
            let heading_range = match &init.heading_range {
                None => [0.0, PI],
                Some(h) if h.len() == 2 && h.iter().all(|x| x.is_finite()) && h[0] <= h[1] => {
                    [h[0], h[1]]
                }
                Some(h) => {
                    p.add(
                        "initial.heading_range",
                        format!("must be [low, high] in radians with low ≤ high (got {h:?})"),
                    );
                    return None;
                }
            };
            let require_connected = init.require_connected.unwrap_or(true);
            // Fail early if obstacles cover the whole region (the per-robot redraw below
            // would never end).
            let corners_free = |z: V2| obstacles.iter().all(|o| o.clearance(z) >= body_radius);
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            for _draw in 1..=MAX_DRAWS {
                let mut poses = Vec::with_capacity(n);
                for i in 0..n {
                    let mut tries = 0;
                    let z = loop {
                        let z = V2::new(
                            region[0].x + (region[1].x - region[0].x) * unit(&mut rng),
                            region[0].y + (region[1].y - region[0].y) * unit(&mut rng),
                        );
                        if corners_free(z) {
                            break z;
                        }
                        tries += 1;
                        if tries > 10_000 {
                            p.add(
                                "initial.region",
                                format!(
                                    "robot {}: found no point outside the obstacles in 10000 tries",
                                    i + 1
                                ),
                            );
                            return None;
                        }
                    };
                    let theta =
                        heading_range[0] + (heading_range[1] - heading_range[0]) * unit(&mut rng);
                    let v = speeds[0] + (speeds[1] - speeds[0]) * unit(&mut rng);
                    poses.push(Pose {
                        x: z.x,
                        y: z.y,
                        theta: crate::geometry::wrap_angle(theta),
                        v,
                    });
                }
                let pts: Vec<V2> = poses.iter().map(|q| V2::new(q.x, q.y)).collect();
                if !require_connected || components_of(&pts, comm_range) == 1 {
                    return Some(poses);
                }
            }
            p.add(
                "initial.require_connected",
                format!(
                    "no connected draw of {n} robots in {:?} with comm_range {comm_range} in {MAX_DRAWS} tries; shrink initial.region, raise robots.comm_range or set require_connected = false",
                    [[region[0].x, region[0].y], [region[1].x, region[1].y]]
                ),
            );
            None
        }
        other => {
            p.add(
                "initial.mode",
                format!("must be \"random\" or \"explicit\" (got {other:?})"),
            );
            None
        }
    }
}

/// Non-fatal findings of `check`: each a sentence naming the key.
pub fn warnings(s: &Scenario) -> Vec<String> {
    let mut w = Vec::new();
    let c = &s.sim;
    if c.avoidance.law == AvoidLaw::Angle {
        let r_min = c.sensor.range * c.sensor.range / (2.0 * c.avoidance.standoff);
        for (k, o) in c.obstacles.iter().enumerate() {
            if o.radius <= r_min {
                w.push(format!(
                    "obstacles[{k}].radius: the angle law holds its clearance only on discs with r_o > r_s² / (2 d_o) = {r_min:.3} m; robots will likely collide with this one (radius {}); use avoidance.law = \"sliding\"",
                    o.radius
                ));
            }
        }
    }
    let pts: Vec<V2> = c.initial.iter().map(|q| V2::new(q.x, q.y)).collect();
    let comps = components_of(&pts, c.robots.comm_range);
    if comps > 1 {
        w.push(format!(
            "initial: the communication graph at t = 0 has {comps} components (comm_range {} m); consensus is not guaranteed",
            c.robots.comm_range
        ));
    }
    w
}
