//! [`Series`]: the observer of a run's frame stream that records what the figures plot.

use crate::error::Result;
use crate::frame::Frame;
use crate::sim::SimConfig;
use crate::stream::Observer;

use super::MAX_PLOTTED;

/// Everything the figures need, recorded from one run as an observer of its frame
/// stream: frame samples for the time plots, talk samples for the consensus plots.
pub struct Series {
    /// Robots recorded (the first [`MAX_PLOTTED`]).
    n: usize,
    /// Clearances beyond this (2 r_s) are left out: only the near field is of interest.
    near: f64,
    /// The step of the last frame sample (frames may repeat a step).
    last_step: Option<u64>,
    /// Frame-rate samples: t and per-robot values.
    pub(super) t: Vec<f64>,
    /// Headings, NaN where a robot's heading wrapped through ±π.
    pub(super) theta: Vec<Vec<f64>>,
    pub(super) x: Vec<Vec<f64>>,
    pub(super) y: Vec<Vec<f64>>,
    /// Obstacle clearances, NaN beyond `near`.
    pub(super) clearance: Vec<Vec<f64>>,
    pub(super) error: Vec<f64>,
    /// The heading of the formation's frame of travel at the last frame sample.
    pub(super) travel_heading: f64,
    /// Talk samples k = 0, 1, …: consensus variables.
    pub(super) k: Vec<f64>,
    pub(super) theta_c: Vec<Vec<f64>>,
    pub(super) v_c: Vec<Vec<f64>>,
    pub(super) ref_x: Vec<Vec<f64>>,
    pub(super) ref_y: Vec<Vec<f64>>,
}

impl Series {
    /// An empty record for a run of `cfg` (its first `MAX_PLOTTED` robots).
    pub fn new(cfg: &SimConfig) -> Series {
        let n = cfg.robot_count().min(MAX_PLOTTED);
        let empty = || vec![Vec::new(); n];
        Series {
            n,
            near: 2.0 * cfg.sensor.range,
            last_step: None,
            t: Vec::new(),
            theta: empty(),
            x: empty(),
            y: empty(),
            clearance: empty(),
            error: Vec::new(),
            travel_heading: 0.0,
            k: Vec::new(),
            theta_c: empty(),
            v_c: empty(),
            ref_x: empty(),
            ref_y: empty(),
        }
    }

    /// Robots recorded.
    pub(super) fn robots(&self) -> usize {
        self.x.len()
    }
}

impl Observer for Series {
    fn wants_talks(&self) -> bool {
        true
    }
    fn wants_edges(&self) -> bool {
        false
    }

    fn talk(&mut self, talk: u64, f: &Frame) -> Result<()> {
        self.k.push(talk as f64);
        for (i, r) in f.robots.iter().take(self.n).enumerate() {
            self.theta_c[i].push(r.theta_c);
            self.v_c[i].push(r.v_c);
            self.ref_x[i].push(r.ref_x);
            self.ref_y[i].push(r.ref_y);
        }
        Ok(())
    }

    fn frame(&mut self, _k: usize, f: &Frame) -> Result<()> {
        if self.last_step == Some(f.step) {
            return Ok(());
        }
        self.last_step = Some(f.step);
        self.t.push(f.t);
        self.error.push(f.formation_error);
        self.travel_heading = f.travel_heading;
        for (i, r) in f.robots.iter().take(self.n).enumerate() {
            // A wrap through ±π would draw a vertical line across the plot: leave a
            // one-sample gap instead.
            let wrapped = self.theta[i]
                .last()
                .is_some_and(|p: &f64| (r.theta - p).abs() > std::f64::consts::PI);
            self.theta[i].push(if wrapped { f64::NAN } else { r.theta });
            self.x[i].push(r.x);
            self.y[i].push(r.y);
            let c = if r.clearance <= self.near {
                r.clearance
            } else {
                f64::NAN
            };
            self.clearance[i].push(c);
        }
        Ok(())
    }
}
