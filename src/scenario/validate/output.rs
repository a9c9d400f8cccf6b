//! The output sections: `[render]` (the frames) and `[telemetry]`.

use crate::output::telemetry::{TelemetryFormat, TelemetrySettings};
use crate::render::settings::{
    frame_too_big, Camera, Layer, LayerSet, RenderSettings, SensorFill, MAX_FRAME_BYTES,
};
use crate::scenario::file::{RenderSection, TelemetrySection};
use crate::scenario::limits::{MAX_MAGNITUDE, MAX_SIDE};
use crate::scenario::problems::Problems;

/// The `[render]` section.
pub(super) fn render(p: &mut Problems, r: &RenderSection) -> RenderSettings {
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
    let sensor_fill = p.choice(
        "render.sensor_fill",
        r.sensor_fill.as_deref(),
        SensorFill::Sensing,
        &[
            ("sensing", SensorFill::Sensing),
            ("always", SensorFill::Always),
        ],
    );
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

/// The `[telemetry]` section.
pub(super) fn telemetry(p: &mut Problems, t: &TelemetrySection) -> TelemetrySettings {
    let mut telemetry = match t.every {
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
    telemetry.format = p.choice(
        "telemetry.format",
        t.format.as_deref(),
        TelemetryFormat::Csv,
        &[
            ("csv", TelemetryFormat::Csv),
            ("parquet", TelemetryFormat::Parquet),
        ],
    );
    telemetry
}
