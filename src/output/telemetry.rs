//! `telemetry.csv` or `telemetry.parquet`: one row per robot per sample (the columns
//! are a contract, see README.md "Output files"), written as an observer of the frame
//! stream. Parquet has the same columns, typed (`robot` an unsigned integer, `mode` a
//! string, `clearance` null without obstacles), zstd-compressed, for large runs.

use bytes::Bytes;
use parquet::data_type::ByteArray;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use super::dir::temp_name;
use super::parquet::{write_error, Column, Kind, Table, Values};
use crate::error::{Error, Result};
use crate::frame::Frame;
use crate::stream::Observer;

/// The telemetry file's format.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TelemetryFormat {
    /// `telemetry.csv` (the default: small runs, any tool).
    #[default]
    Csv,
    /// `telemetry.parquet`: typed columns, zstd (pandas, polars, DuckDB).
    Parquet,
}

impl TelemetryFormat {
    /// The file the format writes: `telemetry.csv` or `telemetry.parquet`.
    pub fn file_name(self) -> &'static str {
        match self {
            TelemetryFormat::Csv => "telemetry.csv",
            TelemetryFormat::Parquet => "telemetry.parquet",
        }
    }
    /// About how many bytes a row takes, on the high side.
    pub(crate) fn bytes_per_row(self) -> f64 {
        match self {
            TelemetryFormat::Csv => 256.0,
            // Measured about 40 (delta_obstacle: 303 kB for 7505 rows).
            TelemetryFormat::Parquet => 64.0,
        }
    }
}

/// Which samples become telemetry rows, and in which format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TelemetrySettings {
    /// Rows every Nth frame (default 1: every frame; 0: the header only).
    pub every: usize,
    /// Whether `every` was chosen (`[telemetry] every` or `--telemetry-every`) rather
    /// than defaulted: a chosen rate may write a large file.
    pub chosen: bool,
    /// CSV or Parquet (default CSV).
    pub format: TelemetryFormat,
}

impl Default for TelemetrySettings {
    fn default() -> Self {
        TelemetrySettings {
            every: 1,
            chosen: false,
            format: TelemetryFormat::Csv,
        }
    }
}

pub(crate) const HEADER: &str =
    "t,robot,x,y,theta,v,w,mode,theta_c,v_c,ref_x,ref_y,target_x,target_y,clearance,phi,phi_o,delta_phi,avoid_x,avoid_y,contact,crashed,separating";

enum Sink {
    Csv(BufWriter<File>),
    Parquet(Box<ParquetRows>),
}

/// Streams rows to a temporary file; [`Telemetry::finish`] renames it into place.
pub(crate) struct Telemetry {
    /// None once finished.
    out: Option<Sink>,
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
    /// `dir/telemetry.csv` or `dir/telemetry.parquet` (by `settings.format`), rows
    /// every `settings.every` frames (1: every frame; 0: header only).
    pub(crate) fn create(dir: &Path, settings: TelemetrySettings) -> Result<Telemetry> {
        let every = settings.every;
        let path = dir.join(settings.format.file_name());
        let tmp = temp_name(&path);
        let f = File::create(&tmp)
            .map_err(|e| Error::io(format!("cannot create '{}'", tmp.display()), e))?;
        let out = match settings.format {
            TelemetryFormat::Csv => {
                let mut w = BufWriter::with_capacity(1 << 16, f);
                writeln!(w, "{HEADER}")
                    .map_err(|e| Error::io(format!("cannot write '{}'", tmp.display()), e))?;
                Sink::Csv(w)
            }
            TelemetryFormat::Parquet => Sink::Parquet(Box::new(ParquetRows::new(f, &tmp)?)),
        };
        Ok(Telemetry {
            out: Some(out),
            every,
            last_step: None,
            finished: false,
            tmp,
            path,
        })
    }

    fn err(&self, e: std::io::Error) -> Error {
        Error::io(format!("cannot write '{}'", self.tmp.display()), e)
    }

    /// Rows for every robot of `frame` (robot indices 1-based; `clearance` empty
    /// without obstacles). Numbers print in Rust's shortest round-trip form.
    pub fn write(&mut self, frame: &Frame) -> Result<()> {
        let out = match &mut self.out {
            Some(Sink::Parquet(p)) => return p.frame(frame),
            Some(Sink::Csv(out)) => out,
            None => return Ok(()),
        };
        for (i, r) in frame.robots.iter().enumerate() {
            let res = write!(
                out,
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
                    write!(out, "{}", r.clearance)?;
                }
                let cell = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
                match &r.aim {
                    Some(a) => write!(
                        out,
                        ",{},{},{},{},{}",
                        cell(a.phi),
                        cell(a.phi_o),
                        a.delta_phi,
                        a.target[0],
                        a.target[1]
                    )?,
                    None => write!(out, ",,,,,")?,
                }
                writeln!(
                    out,
                    ",{},{},{}",
                    r.contact.code(),
                    u8::from(r.crashed),
                    u8::from(r.separating)
                )
            });
            res.map_err(|e| Error::io(format!("cannot write '{}'", self.tmp.display()), e))?;
        }
        Ok(())
    }

    pub fn finish(mut self) -> Result<()> {
        match self.out.take() {
            Some(Sink::Csv(mut w)) => w.flush().map_err(|e| self.err(e))?,
            Some(Sink::Parquet(p)) => p.finish()?,
            None => {}
        }
        std::fs::rename(&self.tmp, &self.path)
            .map_err(|e| Error::io(format!("cannot write '{}'", self.path.display()), e))?;
        self.finished = true;
        Ok(())
    }
}

/// Rows buffered per column and written as Parquet batches.
struct ParquetRows {
    writer: Table<File>,
    t: Vec<f64>,
    robot: Vec<u32>,
    /// x, y, theta, v, w, theta_c, v_c, ref_x, ref_y, target_x, target_y.
    num: [Vec<f64>; 11],
    mode: Vec<ByteArray>,
    clearance: Vec<Option<f64>>,
    /// phi, phi_o, delta_phi, avoid_x, avoid_y (null outside AVOID).
    aim: [Vec<Option<f64>>; 5],
    /// contact (0–3), crashed, separating.
    contact: Vec<u8>,
    crashed: Vec<bool>,
    separating: Vec<bool>,
    tmp: PathBuf,
}

/// Rows per batch handed to the writer.
const PARQUET_BATCH: usize = 1 << 16;

impl ParquetRows {
    fn new(f: File, tmp: &Path) -> Result<ParquetRows> {
        let mut columns = Vec::new();
        for name in HEADER.split(',') {
            let (kind, null) = match name {
                "robot" => (Kind::U32, false),
                "mode" => (Kind::Utf8, false),
                "contact" => (Kind::U8, false),
                "crashed" | "separating" => (Kind::Bool, false),
                "clearance" | "phi" | "phi_o" | "delta_phi" | "avoid_x" | "avoid_y" => {
                    (Kind::F64, true)
                }
                _ => (Kind::F64, false),
            };
            columns.push(Column::new(name, kind, null));
        }
        let props = parquet::file::properties::WriterProperties::builder()
            .set_compression(parquet::basic::Compression::ZSTD(
                parquet::basic::ZstdLevel::default(),
            ))
            .set_max_row_group_size(4 * PARQUET_BATCH);
        let writer = Table::new(f, columns, props).map_err(|e| write_error(tmp, e))?;
        Ok(ParquetRows {
            writer,
            t: Vec::new(),
            robot: Vec::new(),
            num: Default::default(),
            mode: Vec::new(),
            clearance: Vec::new(),
            aim: Default::default(),
            contact: Vec::new(),
            crashed: Vec::new(),
            separating: Vec::new(),
            tmp: tmp.to_path_buf(),
        })
    }

    fn frame(&mut self, frame: &Frame) -> Result<()> {
        for (i, r) in frame.robots.iter().enumerate() {
            self.t.push(frame.t);
            self.robot.push(i as u32 + 1);
            let vals = [
                r.x,
                r.y,
                r.theta,
                r.v,
                r.w,
                r.theta_c,
                r.v_c,
                r.ref_x,
                r.ref_y,
                r.target[0],
                r.target[1],
            ];
            for (col, v) in self.num.iter_mut().zip(vals) {
                col.push(v);
            }
            self.mode
                .push(Bytes::from_static(r.mode.as_str().as_bytes()).into());
            self.clearance
                .push(r.clearance.is_finite().then_some(r.clearance));
            let a = r.aim.as_ref();
            let vals = [
                a.and_then(|a| a.phi),
                a.and_then(|a| a.phi_o),
                a.map(|a| a.delta_phi),
                a.map(|a| a.target[0]),
                a.map(|a| a.target[1]),
            ];
            for (col, v) in self.aim.iter_mut().zip(vals) {
                col.push(v);
            }
            self.contact.push(r.contact.code());
            self.crashed.push(r.crashed);
            self.separating.push(r.separating);
            if self.t.len() >= PARQUET_BATCH {
                self.flush()?;
            }
        }
        Ok(())
    }

    fn flush(&mut self) -> Result<()> {
        if self.t.is_empty() {
            return Ok(());
        }
        let [x, y, th, v, w, tc, vc, rx, ry, tx, ty] = &self.num;
        let [phi, phi_o, delta_phi, ax, ay] = &self.aim;
        let mut cols = vec![Values::F64(&self.t), Values::U32(&self.robot)];
        cols.extend([x, y, th, v, w].map(|c| Values::F64(c)));
        cols.push(Values::Utf8(&self.mode));
        cols.extend([tc, vc, rx, ry, tx, ty].map(|c| Values::F64(c)));
        cols.push(Values::F64Opt(&self.clearance));
        cols.extend([phi, phi_o, delta_phi, ax, ay].map(|c| Values::F64Opt(c)));
        cols.push(Values::U8(&self.contact));
        cols.push(Values::Bool(&self.crashed));
        cols.push(Values::Bool(&self.separating));
        let written = self.writer.write(&cols);
        written.map_err(|e| write_error(&self.tmp, e))?;
        self.t.clear();
        self.robot.clear();
        self.num.iter_mut().for_each(Vec::clear);
        self.mode.clear();
        self.clearance.clear();
        self.aim.iter_mut().for_each(Vec::clear);
        self.contact.clear();
        self.crashed.clear();
        self.separating.clear();
        Ok(())
    }

    fn finish(mut self) -> Result<()> {
        self.flush()?;
        let tmp = self.tmp.clone();
        self.writer.close().map_err(|e| write_error(&tmp, e))
    }
}

impl Observer for Telemetry {
    fn wants_frame(&self, k: usize) -> bool {
        self.every > 0 && k.is_multiple_of(self.every)
    }
    fn wants_edges(&self) -> bool {
        false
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
