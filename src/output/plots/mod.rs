//! The paper's figures as PNG plots (plotters, bitmap backend, the embedded font):
//! headings θ_i(t) (review Fig. 10), consensus variables against the talk index k
//! (Figs. 11–14), relative positions against their targets (Figs. 17–18), formation
//! error and obstacle clearance against time, and the trajectories (the review's Figs. 8–9, or Fig. 16 with obstacles).
//!
//! [`Series`] records a run (`series.rs`), `figures.rs` decides which figures are made
//! from it and [`write_all`] writes them, drawn with the plotters helpers of `draw.rs`.

mod draw;
mod figures;
mod series;
mod sweep;

pub use figures::write_all;
pub use series::Series;
pub use sweep::{write_sweep, SweepAxis, SweepData, SweepPoint};

/// Plots draw at most this many robots (legends beyond it are unreadable).
pub(crate) const MAX_PLOTTED: usize = 12;

/// Default plot size, px.
pub(crate) const DEFAULT_SIZE: (u32, u32) = (1200, 700);
