//! The sections that say what the robots sense and how they decide and move:
//! `[sensor]` with `[avoidance]`, the formation method, `[faults]`, `[physics]` and
//! `[separation]`.

use super::Timing;
use crate::scenario::file::{
    AvoidanceSection, FaultsSection, FormationSection, PhysicsSection, SensorSection,
    SeparationSection,
};
use crate::scenario::limits::MAX_MAGNITUDE;
use crate::scenario::problems::Problems;
use crate::sim::separation;
use crate::sim::{
    AvoidConfig, AvoidLaw, ContactModel, FaultSpec, Method, Physics, PointControl, RobotParams,
    SensorSpec, SeparationSpec,
};

/// The `[sensor]` and `[avoidance]` sections, checked together: the stand-off must
/// leave a robot room to turn away within the sensor range.
pub(super) fn sensing(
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
    let law = p.choice(
        "avoidance.law",
        a.law.as_deref(),
        AvoidLaw::Sliding,
        &[("sliding", AvoidLaw::Sliding), ("angle", AvoidLaw::Angle)],
    );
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
pub(super) fn method(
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
pub(super) fn faults(p: &mut Problems, f: &FaultsSection, timing: &Timing, n: usize) -> FaultSpec {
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
pub(super) fn physics(p: &mut Problems, s: &PhysicsSection) -> Physics {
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
pub(super) fn separation(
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
