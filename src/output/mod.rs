//! Output sinks: telemetry CSV and Parquet, summary JSON, and safe output directories.

pub mod dir;
pub(crate) mod parquet;
pub mod plots;
pub mod png_fast;
pub mod png_file;
pub(crate) mod png_seq;
pub mod telemetry;
pub mod video;

pub use dir::{OutputDir, Owned};
