//! formation-sim: a headless, deterministic simulator of multi-robot formation building
//! with obstacle avoidance (Savkin et al.), rendered off-screen with wgpu.
//!
//! The front door: [`scenario::load`] → [`stream::FrameStream`] over a [`sim::Sim`] →
//! [`frame::Frame`]s → observers (telemetry, plots, [`paint::FramePainter`] → the
//! renderer → frame sinks). `docs/architecture.md` draws the whole data flow and says
//! where each kind of change goes.

pub mod cli;
pub mod commands;
pub mod compare;
pub mod environment;
pub mod error;
pub mod frame;
pub mod geometry;
pub mod interrupt;
pub mod obstacle;
pub mod output;
pub mod paint;
pub mod render;
pub mod scenario;
pub mod sim;
pub mod stream;
pub mod sweep;

pub use error::{Error, Result};
