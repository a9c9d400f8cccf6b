//! Colours and sizes of everything drawn. Colours are given in sRGB hex, as a designer
//! would, and converted to linear RGB for the sRGB render target.

use super::settings::SensorFill;

/// sRGB hex (0xRRGGBB) and alpha → linear RGBA with straight alpha.
pub fn srgb(hex: u32, alpha: f32) -> [f32; 4] {
    let c = |v: u32| {
        let s = v as f32 / 255.0;
        if s <= 0.04045 {
            s / 12.92
        } else {
            ((s + 0.055) / 1.055).powf(2.4)
        }
    };
    [
        c((hex >> 16) & 0xff),
        c((hex >> 8) & 0xff),
        c(hex & 0xff),
        alpha,
    ]
}

/// Linear RGBA → 8-bit sRGB with alpha, as an sRGB render target stores it.
pub(crate) fn to_srgb8(c: [f32; 4]) -> [u8; 4] {
    let e = |v: f32| {
        let v = v.clamp(0.0, 1.0);
        let s = if v <= 0.003_130_8 {
            v * 12.92
        } else {
            1.055 * v.powf(1.0 / 2.4) - 0.055
        };
        (s * 255.0).round() as u8
    };
    [
        e(c[0]),
        e(c[1]),
        e(c[2]),
        (c[3].clamp(0.0, 1.0) * 255.0).round() as u8,
    ]
}

/// The Okabe–Ito colour-blind-safe palette (without black), in an order where
/// neighbours contrast: robot i uses `ROBOT_HEX[(i - 1) % 7]`.
pub const ROBOT_HEX: [u32; 7] = [
    0xE69F00, // orange
    0x56B4E9, // sky blue
    0x009E73, // bluish green
    0xF0E442, // yellow
    0x0072B2, // blue
    0xD55E00, // vermillion
    0xCC79A7, // reddish purple
];

/// The colours and the main widths of a frame (the finer strokes of the HUD and the
/// obstacle dashes are sized in `scene/`, scaled with the frame).
#[derive(Clone, Debug)]
pub struct Style {
    /// The background, behind everything.
    pub background: [f32; 4],
    /// Grid lines (the minor ones).
    pub grid_minor: [f32; 4],
    /// Major grid lines, where the axis labels are.
    pub grid_major: [f32; 4],
    /// The grid's axis labels.
    pub axis_label: [f32; 4],
    /// Communication edges.
    pub edge: [f32; 4],
    /// Obstacle interiors.
    pub obstacle_fill: [f32; 4],
    /// Obstacle boundaries.
    pub obstacle_outline: [f32; 4],
    /// The dashed stand-off outline at d_o around each obstacle.
    pub standoff_ring: [f32; 4],
    /// The dark outline of a robot in FORM.
    pub robot_outline: [f32; 4],
    /// The bright outline of a robot in AVOID.
    pub avoid_outline: [f32; 4],
    /// Heading arrows on the robots.
    pub arrow: [f32; 4],
    /// The ring around a body in contact with an obstacle or another body.
    pub contact: [f32; 4],
    /// The cross over a crashed robot.
    pub crashed: [f32; 4],
    /// HUD panels (opaque).
    pub hud_panel: [f32; 4],
    /// HUD text.
    pub hud_text: [f32; 4],
    /// Dimmer HUD text (the formation-error line).
    pub hud_dim: [f32; 4],
    /// Sensor sector fill alpha while idle and while it sees an obstacle.
    pub sensor_alpha: [f32; 2],
    /// Alpha of the arc at range r_s, idle and sensing.
    pub sensor_arc_alpha: [f32; 2],
    /// When sectors are filled (the scenario's `render.sensor_fill`).
    pub sensor_fill: SensorFill,
    /// Communication edge width, px at 720 px frame height (every width here is scaled
    /// with the frame).
    pub edge_width: f32,
    /// Trail width, px at 720 px frame height.
    pub trail_width: f32,
    /// Slot ring and target cross stroke width, px at 720 px frame height.
    pub marker_width: f32,
}

impl Default for Style {
    fn default() -> Self {
        Style {
            background: srgb(0x0E1117, 1.0),
            grid_minor: srgb(0x1B2230, 1.0),
            grid_major: srgb(0x2A3346, 1.0),
            axis_label: srgb(0x7D8799, 1.0),
            edge: srgb(0xB8C2D6, 0.45),
            obstacle_fill: srgb(0x394154, 1.0),
            obstacle_outline: srgb(0x9AA5BA, 1.0),
            standoff_ring: srgb(0xE8D9A8, 0.75),
            robot_outline: srgb(0x05070A, 1.0),
            avoid_outline: srgb(0xFF2D55, 1.0),
            arrow: srgb(0x0E1117, 0.9),
            contact: srgb(0xF2F4F8, 0.95),
            crashed: srgb(0xF2F4F8, 1.0),
            // Opaque: the HUD panels are `ShapeInstance::fill` rectangles, drawn without
            // blending (`Kind::Fill`), which ignore alpha.
            hud_panel: srgb(0x0A0D12, 1.0),
            hud_text: srgb(0xE6EAF2, 1.0),
            hud_dim: srgb(0x9AA3B5, 1.0),
            sensor_alpha: [0.06, 0.2],
            sensor_arc_alpha: [0.45, 0.9],
            sensor_fill: SensorFill::Sensing,
            edge_width: 1.6,
            trail_width: 2.0,
            marker_width: 1.6,
        }
    }
}

/// [`ROBOT_HEX`] in linear RGB, converted once: [`Style::robot`] is asked for every dot
/// and trail segment of a frame (40 000 in a swarm_10k frame, three `powf` each).
static ROBOT_LINEAR: std::sync::LazyLock<[[f32; 3]; ROBOT_HEX.len()]> =
    std::sync::LazyLock::new(|| {
        ROBOT_HEX.map(|hex| {
            let [r, g, b, _] = srgb(hex, 1.0);
            [r, g, b]
        })
    });

impl Style {
    /// Robot i's (0-based) colour with the given alpha.
    pub fn robot(&self, i: usize, alpha: f32) -> [f32; 4] {
        let [r, g, b] = ROBOT_LINEAR[i % ROBOT_HEX.len()];
        [r, g, b, alpha]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn robot_colours_are_the_palette_converted_bit_for_bit() {
        let style = Style::default();
        for i in 0..3 * ROBOT_HEX.len() {
            for alpha in [0.0, 0.25, 0.55, 1.0] {
                let (got, want) = (
                    style.robot(i, alpha),
                    srgb(ROBOT_HEX[i % ROBOT_HEX.len()], alpha),
                );
                assert_eq!(got.map(f32::to_bits), want.map(f32::to_bits), "robot {i}");
            }
        }
    }

    #[test]
    fn srgb_round_trips_through_the_standard_curve() {
        assert_eq!(srgb(0x000000, 1.0), [0.0, 0.0, 0.0, 1.0]);
        assert_eq!(srgb(0xFFFFFF, 0.5), [1.0, 1.0, 1.0, 0.5]);
        let mid = srgb(0x808080, 1.0)[0];
        assert!((mid - 0.2158).abs() < 1e-3, "{mid}");
    }
}
