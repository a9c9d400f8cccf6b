//! `telemetry.csv`: one row per robot per sample (the header is a contract, see
//! README.md "Output files"), written as an observer of the frame stream.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use super::dir::temp_name;
use crate::error::{Error, Result};
use crate::frame::Frame;
use crate::stream::Observer;

/// Which samples become telemetry rows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TelemetrySettings {
    /// Rows every Nth frame (default 1: every frame; 0: the header only).
    pub every: usize,
    /// Whether `every` was chosen (`[telemetry] every` or `--telemetry-every`) rather
    /// than defaulted: a chosen rate may write a large file.
    pub chosen: bool,
}

impl Default for TelemetrySettings {
    fn default() -> Self {
        TelemetrySettings {
            every: 1,
            chosen: false,
        }
    }
}

pub const HEADER: &str =
    "t,robot,x,y,theta,v,w,mode,theta_c,v_c,ref_x,ref_y,target_x,target_y,clearance";

/// Streams rows to a temporary file; [`Telemetry::finish`] renames it into place.
pub struct Telemetry {
    out: BufWriter<File>,
    /// Write every Nth frame's rows (0: header only).
    every: usize,
    /// The step of the last rows written: frames that show the same step (fps above
    /// 1 / dt) give one set of rows.
    last_step: Option<u64>,
    finished: bool,
    tmp: PathBuf,
    path: PathBuf,
}

impl Telemetry {
    /// Rows every `settings.every` frames (1: every frame; 0: header only).
    pub fn create(path: &Path, settings: TelemetrySettings) -> Result<Telemetry> {
        let every = settings.every;
        let tmp = temp_name(path);
        let f = File::create(&tmp)
            .map_err(|e| Error::io(format!("cannot create '{}'", tmp.display()), e))?;
        let mut t = Telemetry {
            out: BufWriter::with_capacity(1 << 16, f),
            every,
            last_step: None,
            finished: false,
            tmp,
            path: path.to_path_buf(),
        };
        writeln!(t.out, "{HEADER}").map_err(|e| t.err(e))?;
        Ok(t)
    }

    fn err(&self, e: std::io::Error) -> Error {
        Error::io(format!("cannot write '{}'", self.tmp.display()), e)
    }

    /// Rows for every robot of `frame` (robot indices 1-based; `clearance` empty
    /// without obstacles). Numbers print in Rust's shortest round-trip form.
    pub fn write(&mut self, frame: &Frame) -> Result<()> {
        for (i, r) in frame.robots.iter().enumerate() {
            let res = write!(
                self.out,
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{},",
                frame.t,
                i + 1,
                r.x,
                r.y,
                r.theta,
                r.v,
                r.w,
                r.mode.as_str(),
                r.theta_c,
                r.v_c,
                r.ref_x,
                r.ref_y,
                r.target[0],
                r.target[1]
            )
            .and_then(|_| {
                if r.clearance.is_finite() {
                    writeln!(self.out, "{}", r.clearance)
                } else {
                    writeln!(self.out)
                }
            });
            res.map_err(|e| self.err(e))?;
        }
        Ok(())
    }

    pub fn finish(mut self) -> Result<()> {
        self.out.flush().map_err(|e| self.err(e))?;
        std::fs::rename(&self.tmp, &self.path)
            .map_err(|e| Error::io(format!("cannot write '{}'", self.path.display()), e))?;
        self.finished = true;
        Ok(())
    }
}

impl Observer for Telemetry {
    fn wants_frame(&self, k: usize) -> bool {
        self.every > 0 && k % self.every == 0
    }
    fn frame(&mut self, _k: usize, frame: &Frame) -> Result<()> {
        if self.last_step == Some(frame.step) {
            return Ok(());
        }
        self.last_step = Some(frame.step);
        self.write(frame)
    }
}

impl Drop for Telemetry {
    fn drop(&mut self) {
        if !self.finished {
            // A failed or abandoned run: leave no partial file behind.
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}
