//! The PNG frame sequence: encoding on worker threads behind a bounded queue (memory
//! stays flat however many frames), each file written under a temporary name and
//! renamed, so an interrupted run never leaves a truncated PNG.

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use crossbeam_channel::{bounded, Sender};

use super::dir::write_atomic;
use super::png_fast::FrameEncoder;
use crate::error::{Error, Result};
use crate::render::FramePixels;
use crate::render::FrameSink;

/// The file name of frame k: `frame_000042.png`.
pub(crate) fn frame_name(k: usize) -> String {
    format!("frame_{k:06}.png")
}

/// RGBA rows, `stride` bytes apart (the readback buffer's padded layout), wherever
/// they live: a GPU staging buffer is encoded in place.
pub(crate) type Rows = Box<dyn AsRef<[u8]> + Send>;

struct Job {
    path: PathBuf,
    rows: Rows,
}

/// A pool of PNG encoders, each reading the frame where it lies (a GPU staging buffer).
pub(crate) struct PngSequence {
    width: u32,
    height: u32,
    stride: usize,
    dir: PathBuf,
    jobs: Option<Sender<Job>>,
    workers: Vec<JoinHandle<()>>,
    error: Arc<Mutex<Option<Error>>>,
    pub written: usize,
    pub bytes: u64,
    bytes_acc: Arc<Mutex<u64>>,
    threads: usize,
}

impl PngSequence {
    /// How many frames `threads` writers hold at most: those waiting in the queue
    /// ([`PngSequence::queue_len`]) and one each being encoded.
    fn frames_held_by(threads: usize) -> usize {
        Self::queue_len(threads) + threads.max(1)
    }

    /// Frames that may wait for a writer.
    fn queue_len(threads: usize) -> usize {
        2 * threads.max(1)
    }

    /// Starts `threads` encoders writing into `dir`; at most
    /// [`PngSequence::queue_len`] frames wait. Frames arrive as RGBA rows `stride` bytes
    /// apart.
    pub fn new(dir: &Path, width: u32, height: u32, stride: usize, threads: usize) -> PngSequence {
        let threads = threads.max(1);
        let (tx, rx) = bounded::<Job>(Self::queue_len(threads));
        let error = Arc::new(Mutex::new(None));
        let bytes_acc = Arc::new(Mutex::new(0u64));
        let workers = (0..threads)
            .map(|_| {
                let rx = rx.clone();
                let error = error.clone();
                let bytes_acc = bytes_acc.clone();
                std::thread::spawn(move || {
                    let mut png = Vec::new();
                    let mut encoder = FrameEncoder::new();
                    for job in rx {
                        let res = encoder
                            .encode_rgba(width, height, (*job.rows).as_ref(), stride, &mut png)
                            .and_then(|_| write_atomic(&job.path, &png));
                        match res {
                            Ok(()) => {
                                if let Ok(mut b) = bytes_acc.lock() {
                                    *b += png.len() as u64;
                                }
                            }
                            Err(e) => {
                                if let Ok(mut slot) = error.lock() {
                                    slot.get_or_insert(e);
                                }
                            }
                        }
                    }
                })
            })
            .collect();
        PngSequence {
            width,
            height,
            stride,
            dir: dir.to_path_buf(),
            jobs: Some(tx),
            workers,
            error,
            written: 0,
            bytes: 0,
            bytes_acc,
            threads,
        }
    }

    fn check(&self) -> Result<()> {
        match self.error.lock() {
            Ok(mut e) => match e.take() {
                Some(err) => Err(err),
                None => Ok(()),
            },
            Err(_) => Err(Error::Runtime("PNG writer poisoned".into())),
        }
    }

    /// Queues frame `k` (blocks while the queue is full). The rows are dropped, and a
    /// staging buffer they live in is released, as soon as the frame is encoded.
    pub fn push(&mut self, k: usize, rows: impl AsRef<[u8]> + Send + 'static) -> Result<()> {
        self.check()?;
        let need = self.stride * (self.height as usize - 1) + self.width as usize * 4;
        let have = rows.as_ref().len();
        if have < need {
            return Err(Error::Runtime(format!(
                "frame {k}: {have} bytes of rows, {need} needed"
            )));
        }
        let path = self.dir.join(frame_name(k));
        self.jobs
            .as_ref()
            .ok_or_else(|| Error::Runtime("PNG writer already finished".into()))?
            .send(Job {
                path,
                rows: Box::new(rows),
            })
            .map_err(|_| Error::Runtime("PNG writer threads stopped".into()))?;
        self.written += 1;
        Ok(())
    }

    /// Waits for every queued frame to be on disk.
    pub fn finish(mut self) -> Result<(usize, u64)> {
        self.jobs.take();
        for w in self.workers.drain(..) {
            w.join()
                .map_err(|_| Error::Runtime("a PNG writer thread panicked".into()))?;
        }
        self.check()?;
        // A writer that panicked was reported above; a poisoned count is still a count.
        self.bytes = match self.bytes_acc.lock() {
            Ok(b) => *b,
            Err(poisoned) => *poisoned.into_inner(),
        };
        Ok((self.written, self.bytes))
    }
}

impl FrameSink for PngSequence {
    fn frames_held(&self) -> usize {
        Self::frames_held_by(self.threads)
    }
    fn accept(&mut self, frame: &FramePixels) -> Result<()> {
        self.push(frame.k, frame.clone())
    }
}

impl Drop for PngSequence {
    fn drop(&mut self) {
        self.jobs.take();
        for w in self.workers.drain(..) {
            let _ = w.join();
        }
    }
}
