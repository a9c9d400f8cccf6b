//! Videos, streamed while frames are rendered: MP4 through a watched `ffmpeg` child
//! (`mp4.rs`) and GIF encoded natively (`gif.rs`). Both write under a temporary name
//! and rename on success, so a failure leaves no file under the final name.

mod gif;
mod mp4;

use std::path::{Path, PathBuf};
use std::thread::JoinHandle;

use crossbeam_channel::{bounded, Sender};

pub use self::gif::resample;

use super::dir::temp_name;
use crate::error::{Error, Result};
use crate::render::FramePixels;
use crate::render::FrameSink;

/// Which encoder a `--video` path asks for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum VideoKind {
    Mp4,
    Gif,
}

impl VideoKind {
    pub fn of(path: &Path) -> Result<VideoKind> {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase())
        {
            Some(e) if e == "mp4" => Ok(VideoKind::Mp4),
            Some(e) if e == "gif" => Ok(VideoKind::Gif),
            _ => Err(Error::Usage(format!(
                "--video '{}': the file must end in .mp4 or .gif",
                path.display()
            ))),
        }
    }
}

/// GIF options: keep every `stride`-th frame, scaled by `scale`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct GifOpts {
    pub stride: usize,
    pub scale: f64,
}

enum Encoder {
    Mp4(mp4::Mp4),
    Gif {
        tx: Option<Sender<Vec<u8>>>,
        worker: Option<JoinHandle<Result<()>>>,
    },
}

/// A running video encoder fed with frames in order.
pub(crate) struct Video {
    path: PathBuf,
    tmp: PathBuf,
    encoder: Option<Encoder>,
    fed: usize,
    stride: usize,
    pub frames_written: usize,
    /// One frame's tight RGB rows, unpadded from the renderer's rows.
    scratch: Vec<u8>,
}

/// The last `n` bytes of text, on a line boundary where possible.
fn tail(s: &str, n: usize) -> String {
    if s.len() <= n {
        return s.trim().to_string();
    }
    let mut cut = s.len() - n;
    while !s.is_char_boundary(cut) {
        cut += 1;
    }
    let t = &s[cut..];
    t.find('\n')
        .map(|i| &t[i + 1..])
        .unwrap_or(t)
        .trim()
        .to_string()
}

impl Video {
    /// Starts an encoder for `width`×`height` RGB frames at `fps`.
    pub fn start(
        path: &Path,
        (width, height): (u32, u32),
        fps: f64,
        gif: GifOpts,
        stall_timeout: std::time::Duration,
    ) -> Result<Video> {
        let kind = VideoKind::of(path)?;
        let tmp = temp_name(path);
        let (encoder, stride) = match kind {
            VideoKind::Mp4 => (
                Encoder::Mp4(mp4::Mp4::start(&tmp, width, height, fps, stall_timeout)?),
                1,
            ),
            VideoKind::Gif => {
                let (tx, rx) = bounded::<Vec<u8>>(4);
                let worker = gif::start(&tmp, (width, height), fps, gif, rx)?;
                (
                    Encoder::Gif {
                        tx: Some(tx),
                        worker: Some(worker),
                    },
                    gif.stride.max(1),
                )
            }
        };
        Ok(Video {
            path: path.to_path_buf(),
            tmp,
            encoder: Some(encoder),
            fed: 0,
            stride,
            frames_written: 0,
            scratch: Vec::new(),
        })
    }

    /// Feeds the next rendered frame (RGB rows); GIFs keep every stride-th.
    pub fn push(&mut self, rgb: &[u8]) -> Result<()> {
        let keep = self.fed.is_multiple_of(self.stride);
        self.fed += 1;
        if !keep {
            return Ok(());
        }
        let res = match self.encoder.as_mut() {
            None => Err(Error::Video("the video was already finished".into())),
            Some(Encoder::Mp4(m)) => m.push(rgb),
            Some(Encoder::Gif { tx, .. }) => match tx.as_ref().map(|t| t.send(rgb.to_vec())) {
                Some(Ok(())) => Ok(()),
                // The worker stopped: its error says why.
                _ => Err(self.gif_error()),
            },
        };
        match res {
            Ok(()) => {
                self.frames_written += 1;
                Ok(())
            }
            Err(e) => {
                self.discard();
                Err(Error::Video(format!(
                    "{} was not written: {e}",
                    self.path.display()
                )))
            }
        }
    }

    /// The GIF worker's error, once it has stopped.
    fn gif_error(&mut self) -> Error {
        if let Some(Encoder::Gif { tx, worker }) = self.encoder.as_mut() {
            tx.take();
            match worker.take().map(|w| w.join()) {
                Some(Ok(Err(e))) => return e,
                Some(Err(_)) => return Error::Video("the GIF writer thread panicked".into()),
                _ => {}
            }
        }
        Error::Video("the GIF writer stopped".into())
    }

    /// Stops the encoder and removes the temporary file.
    fn discard(&mut self) {
        self.encoder = None;
        let _ = std::fs::remove_file(&self.tmp);
    }

    /// Waits for the encoder, checks it wrote every frame, and moves the file into
    /// place. On failure the error names the file that was not written.
    pub fn finish(mut self) -> Result<PathBuf> {
        let frames = self.frames_written;
        let res = match self.encoder.take() {
            None => Err(Error::Video("the video was already finished".into())),
            Some(Encoder::Mp4(m)) => m.finish(frames),
            Some(Encoder::Gif { tx, worker }) => {
                drop(tx);
                match worker.map(|w| w.join()) {
                    Some(Ok(r)) => r,
                    _ => Err(Error::Video("the GIF writer thread panicked".into())),
                }
            }
        };
        let res = res.and_then(|()| {
            std::fs::rename(&self.tmp, &self.path)
                .map_err(|e| Error::io(format!("cannot write '{}'", self.path.display()), e))
        });
        match res {
            Ok(()) => Ok(self.path.clone()),
            Err(e) => {
                self.discard();
                Err(Error::Video(format!(
                    "{} was not written: {e}",
                    self.path.display()
                )))
            }
        }
    }
}

impl FrameSink for Video {
    fn accept(&mut self, frame: &FramePixels) -> Result<()> {
        let mut rgb = std::mem::take(&mut self.scratch);
        frame.unpad_rgb(&mut rgb);
        let res = self.push(&rgb);
        self.scratch = rgb;
        res
    }
}

impl Drop for Video {
    fn drop(&mut self) {
        if self.encoder.is_some() {
            // Abandoned (an error elsewhere, an interrupt): no half file left behind.
            self.discard();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinds_by_extension() {
        assert_eq!(VideoKind::of(Path::new("a/b.MP4")).unwrap(), VideoKind::Mp4);
        assert_eq!(VideoKind::of(Path::new("x.gif")).unwrap(), VideoKind::Gif);
        assert!(VideoKind::of(Path::new("x.avi")).is_err());
        assert!(VideoKind::of(Path::new("x")).is_err());
    }

    #[test]
    fn tail_keeps_whole_lines() {
        assert_eq!(tail("a\nbb\nccc\n", 5), "ccc");
        assert_eq!(tail("short", 100), "short");
    }
}
