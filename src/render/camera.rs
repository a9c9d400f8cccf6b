//! Cameras: which world rectangle a frame shows, and the world → pixel transform
//! (world y up, pixel y down, aspect ratio preserved).

use super::settings::Camera;
use crate::frame::Frame;
use glam::{DVec2, Vec2};

/// A view: world point at the frame centre and pixels per metre.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    /// World point at the frame centre, m.
    pub center: DVec2,
    /// Pixels per metre (same on both axes).
    pub scale: f64,
    /// Frame width, px.
    pub width: u32,
    /// Frame height, px.
    pub height: u32,
}

impl View {
    /// The view that shows the world rectangle `[lo, hi]` whole, centred, with the frame's
    /// aspect ratio (the rectangle grows along one axis).
    pub(crate) fn fitting(lo: DVec2, hi: DVec2, width: u32, height: u32) -> View {
        let (w, h) = ((hi.x - lo.x).max(1e-6), (hi.y - lo.y).max(1e-6));
        let scale = (width as f64 / w).min(height as f64 / h);
        View {
            center: (lo + hi) * 0.5,
            scale,
            width,
            height,
        }
    }

    /// World (m) → pixel (px, y down, origin top-left, pixel centres at .5): computed in
    /// f64 and rounded once to f32, the precision of everything drawn in pixel space.
    pub fn to_px(&self, x: f64, y: f64) -> Vec2 {
        let [px, py] = self.to_px_f64(x, y);
        Vec2::new(px as f32, py as f32)
    }

    /// [`View::to_px`] in full precision (for positions far outside the frame).
    pub(crate) fn to_px_f64(self, x: f64, y: f64) -> [f64; 2] {
        [
            self.width as f64 / 2.0 + (x - self.center.x) * self.scale,
            self.height as f64 / 2.0 - (y - self.center.y) * self.scale,
        ]
    }

    /// The world rectangle shown: (lower-left, upper-right).
    pub(crate) fn world_rect(&self) -> (DVec2, DVec2) {
        let hw = self.width as f64 / 2.0 / self.scale;
        let hh = self.height as f64 / 2.0 / self.scale;
        (
            DVec2::new(self.center.x - hw, self.center.y - hh),
            DVec2::new(self.center.x + hw, self.center.y + hh),
        )
    }
}

/// How each frame's view is chosen, resolved once per run.
#[derive(Clone, Debug)]
pub enum CameraPlan {
    /// Centre on the robots' centroid at this scale (px/m).
    Follow {
        /// Pixels per metre.
        scale: f64,
    },
    /// The same view for every frame (`fit` after its pre-pass, or `fixed`).
    Still(View),
}

impl CameraPlan {
    /// The view of `frame` in a `width` × `height` px frame.
    pub fn view(&self, frame: &Frame, width: u32, height: u32) -> View {
        match self {
            CameraPlan::Still(v) => *v,
            CameraPlan::Follow { scale } => {
                let n = frame.robots.len().max(1) as f64;
                let c = frame
                    .robots
                    .iter()
                    .fold(DVec2::ZERO, |acc, r| acc + DVec2::new(r.x, r.y))
                    * (1.0 / n);
                View {
                    center: c,
                    scale: *scale,
                    width,
                    height,
                }
            }
        }
    }
}

/// What the cameras must keep in view besides the robots' positions: the formation's
/// extent (the span of C), where the robots start, and how far their sensors reach.
#[derive(Clone, Copy, Debug)]
pub struct Extent {
    /// Width and height of the configuration vector's bounding box, m.
    pub formation: DVec2,
    /// Width and height of the initial positions' bounding box, m.
    pub initial: DVec2,
    /// r_s, m.
    pub sensor_range: f64,
}

impl Extent {
    /// The extent of the formation offsets C_i and the initial positions (zero when empty),
    /// and the sensor range r_s (m).
    pub fn new(
        offsets: impl Iterator<Item = DVec2>,
        initial: impl Iterator<Item = DVec2>,
        sensor_range: f64,
    ) -> Extent {
        let span = |pts: &mut dyn Iterator<Item = DVec2>| {
            let (mut lo, mut hi) = (
                DVec2::new(f64::MAX, f64::MAX),
                DVec2::new(f64::MIN, f64::MIN),
            );
            for p in pts {
                lo = DVec2::new(lo.x.min(p.x), lo.y.min(p.y));
                hi = DVec2::new(hi.x.max(p.x), hi.y.max(p.y));
            }
            if lo.x > hi.x {
                DVec2::ZERO
            } else {
                hi - lo
            }
        };
        let (mut offsets, mut initial) = (offsets, initial);
        Extent {
            formation: span(&mut offsets),
            initial: span(&mut initial),
            sensor_range,
        }
    }
}

/// The follow camera's fixed scale: the formation plus a sensor range around it, or the
/// initial spread of the robots if larger, fits the frame with a margin.
pub(crate) fn follow_scale(e: &Extent, width: u32, height: u32) -> f64 {
    let margin = 1.0;
    let need_w = (e.formation.x + 2.0 * e.sensor_range).max(e.initial.x) + 2.0 * margin;
    let need_h = (e.formation.y + 2.0 * e.sensor_range).max(e.initial.y) + 2.0 * margin;
    (width as f64 / need_w).min(height as f64 / need_h)
}

/// Resolves the camera; `fit` runs `bounds` (the whole run's bounding box of robots and
/// obstacles, from a pre-pass) through `View::fitting`.
pub fn plan(
    camera: &Camera,
    extent: &Extent,
    width: u32,
    height: u32,
    bounds: impl FnOnce() -> (DVec2, DVec2),
) -> CameraPlan {
    let still = |v: View| {
        CameraPlan::Still(View {
            scale: whole_pixels_per_metre(v.scale),
            ..v
        })
    };
    match camera {
        Camera::Follow => CameraPlan::Follow {
            scale: whole_pixels_per_metre(follow_scale(extent, width, height)),
        },
        Camera::Fixed([lo, hi]) => still(View::fitting(*lo, *hi, width, height)),
        Camera::Fit => {
            let (lo, hi) = bounds();
            let m = DVec2::new(extent.sensor_range + 0.5, extent.sensor_range + 0.5);
            still(View::fitting(lo - m, hi + m, width, height))
        }
    }
}

/// Rounds a scale of at least 16 px/m down to whole pixels per metre (at most 6 %
/// smaller, so what had to fit still fits): every metre-grid line then falls on a
/// whole pixel, crisp and evenly spaced, and the grid repeats exactly — which also lets
/// the renderer copy it from one cached texture. Smaller scales, for huge swarms, are
/// left alone.
pub(crate) fn whole_pixels_per_metre(scale: f64) -> f64 {
    if scale >= 16.0 {
        scale.floor()
    } else {
        scale
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn world_y_points_up_and_x_right() {
        let v = View::fitting(DVec2::new(0.0, 0.0), DVec2::new(16.0, 9.0), 320, 180);
        assert_eq!(v.scale, 20.0);
        assert_eq!(v.to_px(0.0, 0.0), Vec2::new(0.0, 180.0)); // lower-left world → bottom-left pixel
        assert_eq!(v.to_px(16.0, 9.0), Vec2::new(320.0, 0.0));
        let up = v.to_px(8.0, 5.0);
        let down = v.to_px(8.0, 4.0);
        assert!(up.y < down.y, "larger y must be higher in the image");
    }

    #[test]
    fn scales_snap_down_to_whole_pixels_per_metre() {
        assert_eq!(whole_pixels_per_metre(103.4), 103.0);
        assert_eq!(whole_pixels_per_metre(16.9), 16.0);
        // Huge swarms keep their scale: rounding would change it too much.
        assert_eq!(whole_pixels_per_metre(3.7), 3.7);
    }

    #[test]
    fn fitting_preserves_aspect_and_shows_the_whole_rectangle() {
        // A tall rectangle in a wide frame: height decides the scale, width grows.
        let v = View::fitting(DVec2::new(-1.0, -5.0), DVec2::new(1.0, 5.0), 1280, 720);
        assert_eq!(v.scale, 72.0);
        let (lo, hi) = v.world_rect();
        assert!(
            lo.x <= -1.0 && hi.x >= 1.0 && (lo.y + 5.0).abs() < 1e-9 && (hi.y - 5.0).abs() < 1e-9
        );
        assert!(((hi.x - lo.x) / (hi.y - lo.y) - 16.0 / 9.0).abs() < 1e-9);
    }
}
