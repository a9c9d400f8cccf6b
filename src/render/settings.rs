//! What a run's frames look like: size, rate, camera, layers, sensor fill. The
//! renderer owns these settings; the scenario layer fills them from `[render]`.

use glam::DVec2;

/// The drawable layers, back to front.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Layer {
    /// The metre grid and its axis labels.
    Grid,
    /// Fading trails behind the robots.
    Trails,
    /// Communication edges between current neighbours.
    Edges,
    /// Sensor sectors (arc at r_s; filled per [`SensorFill`]).
    Sensors,
    /// Obstacles and their dashed stand-off outline at d_o.
    Obstacles,
    /// Where each sensing robot's sensing circle meets the obstacle (eqs. 13–17).
    Crossings,
    /// Formation slots: hollow rings at reference point + C_i.
    Slots,
    /// Fictitious targets g_i (crosses).
    Targets,
    /// The fictitious avoidance target T of each robot in AVOID and the ray to it.
    Aims,
    /// Robot bodies, outlines and heading arrows.
    Robots,
    /// Bodies in contact (a white ring), crashed and failed robots (a cross).
    Contacts,
    /// The HUD panels and legend.
    Hud,
}

impl Layer {
    /// Every layer, back to front.
    pub const ALL: [Layer; 12] = [
        Layer::Grid,
        Layer::Trails,
        Layer::Edges,
        Layer::Sensors,
        Layer::Obstacles,
        Layer::Crossings,
        Layer::Slots,
        Layer::Targets,
        Layer::Aims,
        Layer::Robots,
        Layer::Contacts,
        Layer::Hud,
    ];

    /// The name used in `render.layers`.
    pub fn name(self) -> &'static str {
        match self {
            Layer::Grid => "grid",
            Layer::Trails => "trails",
            Layer::Edges => "edges",
            Layer::Sensors => "sensors",
            Layer::Obstacles => "obstacles",
            Layer::Crossings => "crossings",
            Layer::Slots => "slots",
            Layer::Targets => "targets",
            Layer::Aims => "aims",
            Layer::Robots => "robots",
            Layer::Contacts => "contacts",
            Layer::Hud => "hud",
        }
    }

    /// The layer named `name` in `render.layers`; None if there is none.
    pub fn from_name(name: &str) -> Option<Layer> {
        Layer::ALL.into_iter().find(|l| l.name() == name)
    }

    fn bit(self) -> u16 {
        1 << self as u16
    }
}

/// A set of layers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LayerSet(u16);

impl LayerSet {
    /// Every layer.
    pub const ALL: LayerSet = LayerSet((1 << Layer::ALL.len()) - 1);
    pub(crate) const NONE: LayerSet = LayerSet(0);

    /// Just `layer`.
    pub fn only(layer: Layer) -> LayerSet {
        LayerSet(layer.bit())
    }
    /// Whether `layer` is in the set.
    pub fn contains(self, layer: Layer) -> bool {
        self.0 & layer.bit() != 0
    }
    /// The set with `layer` added.
    pub fn with(self, layer: Layer) -> LayerSet {
        LayerSet(self.0 | layer.bit())
    }
    /// The set with `layer` removed.
    pub fn without(self, layer: Layer) -> LayerSet {
        LayerSet(self.0 & !layer.bit())
    }
}

impl FromIterator<Layer> for LayerSet {
    fn from_iter<I: IntoIterator<Item = Layer>>(iter: I) -> Self {
        iter.into_iter().fold(LayerSet::NONE, LayerSet::with)
    }
}

/// How each frame's view is chosen.
#[derive(Clone, Debug, PartialEq)]
pub enum Camera {
    /// Track the formation centroid at a fixed scale.
    Follow,
    /// Frame the whole run's bounding box.
    Fit,
    /// A fixed world rectangle [[x0, y0], [x1, y1]].
    Fixed([DVec2; 2]),
}

/// When a sensor's sector is filled; otherwise only its arc at range r_s is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum SensorFill {
    /// While the sensor sees an obstacle ("sensing"): the sectors light up.
    #[default]
    Sensing,
    /// Always, brighter while sensing ("always"): shows coverage, at a cost in
    /// rendering time (each filled sector is a large translucent area).
    Always,
}

/// Most bytes one frame's readback buffer may take: the buffer size every wgpu adapter
/// allows (256 MiB). The renderer checks the adapter's own limit too.
pub(crate) const MAX_FRAME_BYTES: u64 = 256 << 20;

/// Bytes of the readback buffer of a `width` × `height` frame (rows padded to 256).
pub(crate) fn frame_bytes(width: u32, height: u32) -> u64 {
    (width as u64 * 4).div_ceil(256) * 256 * height as u64
}

/// Why a `width` × `height` frame cannot be rendered within `limit` bytes of readback,
/// with the largest frame of the same shape that can.
pub(crate) fn frame_too_big(width: u32, height: u32, limit: u64) -> Option<String> {
    let need = frame_bytes(width, height);
    if need <= limit {
        return None;
    }
    let k = (limit as f64 / need as f64).sqrt();
    let (mut w, mut h) = ((width as f64 * k) as u32, (height as f64 * k) as u32);
    while w > 1 && h > 1 && frame_bytes(w, h) > limit {
        (w, h) = (w - 1, h - 1);
    }
    Some(format!(
        "a {width}x{height} frame needs {} MiB of readback buffer, more than the {} MiB allowed; \
         the largest frame of this shape is about {w}x{h}",
        need >> 20,
        limit >> 20
    ))
}

/// Render settings from the scenario's `[render]` table.
#[derive(Clone, Debug)]
pub struct RenderSettings {
    /// Frame width, px.
    pub width: u32,
    /// Frame height, px.
    pub height: u32,
    /// Frames per second of simulated time (default 30); also the telemetry rate.
    pub fps: f64,
    /// How each frame's view is chosen.
    pub camera: Camera,
    /// Seconds of trail drawn behind each robot (default 10).
    pub trail: f64,
    /// The layers drawn (default: all).
    pub layers: LayerSet,
    /// When sensor sectors are filled (default: while they see an obstacle).
    pub sensor_fill: SensorFill,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_size_limit_names_a_frame_that_fits() {
        assert_eq!(frame_too_big(1920, 1080, MAX_FRAME_BYTES), None);
        let msg = frame_too_big(16384, 16384, MAX_FRAME_BYTES).unwrap();
        assert!(
            msg.contains("1024 MiB") && msg.contains("8192x8192"),
            "{msg}"
        );
        assert!(frame_too_big(9000, 8000, MAX_FRAME_BYTES).is_some());
    }

    #[test]
    fn layer_names_round_trip_and_sets_hold_what_was_put_in() {
        for l in Layer::ALL {
            assert_eq!(Layer::from_name(l.name()), Some(l));
            assert!(LayerSet::ALL.contains(l));
            assert!(!LayerSet::ALL.without(l).contains(l));
            assert_eq!(LayerSet::only(l).with(l), LayerSet::only(l));
        }
        let set: LayerSet = [Layer::Grid, Layer::Hud].into_iter().collect();
        assert!(set.contains(Layer::Grid) && set.contains(Layer::Hud));
        assert!(!set.contains(Layer::Robots));
        assert_eq!(Layer::from_name("nope"), None);
    }
}
