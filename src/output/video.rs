//! Videos, streamed while frames are rendered: MP4 through an `ffmpeg` child process
//! (raw RGB on stdin, H.264, yuv420p) and GIF encoded natively (gif crate, NeuQuant
//! palette per frame). Both write under a temporary name and rename on success, so a
//! failure leaves no half file under the final name.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::thread::JoinHandle;

use crossbeam_channel::{bounded, Sender};

use super::dir::temp_name;
use crate::error::{Error, Result};
use crate::pipeline::FrameSink;
use crate::render::FramePixels;

/// Which encoder a `--video` path asks for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VideoKind {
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
pub struct GifOpts {
    pub stride: usize,
    pub scale: f64,
}

/// A running video encoder fed with RGB frames in order.
pub struct Video {
    path: PathBuf,
    tmp: PathBuf,
    tx: Option<Sender<Vec<u8>>>,
    worker: Option<JoinHandle<Result<()>>>,
    child: Option<Child>,
    stderr: Option<JoinHandle<String>>,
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
    pub fn start(path: &Path, width: u32, height: u32, fps: f64, gif: GifOpts) -> Result<Video> {
        let kind = VideoKind::of(path)?;
        let tmp = temp_name(path);
        let (tx, rx) = bounded::<Vec<u8>>(4);
        let mut video = Video {
            path: path.to_path_buf(),
            tmp: tmp.clone(),
            tx: Some(tx),
            worker: None,
            child: None,
            stderr: None,
            fed: 0,
            stride: if kind == VideoKind::Gif {
                gif.stride.max(1)
            } else {
                1
            },
            frames_written: 0,
            scratch: Vec::new(),
        };
        match kind {
            VideoKind::Mp4 => {
                let mut child = Command::new("ffmpeg")
                    .args(["-hide_banner", "-loglevel", "error", "-y", "-f", "rawvideo", "-pix_fmt", "rgb24"])
                    .args(["-s", &format!("{width}x{height}"), "-r", &format!("{fps}"), "-i", "-"])
                    // yuv420p needs even sizes: pad odd ones by a pixel.
                    .args(["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "libx264", "-preset", "veryfast"])
                    .args(["-crf", "20", "-pix_fmt", "yuv420p", "-movflags", "+faststart", "-f", "mp4"])
                    .arg(&tmp)
                    .stdin(Stdio::piped())
                    .stdout(Stdio::null())
                    .stderr(Stdio::piped())
                    .spawn()
                    .map_err(|e| {
                        if e.kind() == std::io::ErrorKind::NotFound {
                            Error::Video(
                                "ffmpeg not found: MP4 output needs it on PATH (Debian/Ubuntu: apt-get install -y ffmpeg), or use --video FILE.gif".into(),
                            )
                        } else {
                            Error::Video(format!("cannot start ffmpeg: {e}"))
                        }
                    })?;
                let mut stdin: ChildStdin = child
                    .stdin
                    .take()
                    .ok_or_else(|| Error::Video("ffmpeg has no stdin".into()))?;
                let mut err = child
                    .stderr
                    .take()
                    .ok_or_else(|| Error::Video("ffmpeg has no stderr".into()))?;
                video.stderr = Some(std::thread::spawn(move || {
                    let mut s = String::new();
                    let _ = err.read_to_string(&mut s);
                    s
                }));
                video.child = Some(child);
                video.worker = Some(std::thread::spawn(move || {
                    for frame in rx {
                        stdin.write_all(&frame).map_err(|e| {
                            Error::Video(format!("ffmpeg stopped taking frames: {e}"))
                        })?;
                    }
                    Ok(())
                }));
            }
            VideoKind::Gif => {
                let (w, h) = (
                    ((width as f64 * gif.scale).round() as u32).max(1),
                    ((height as f64 * gif.scale).round() as u32).max(1),
                );
                if w > u16::MAX as u32 || h > u16::MAX as u32 {
                    return Err(Error::Usage(format!(
                        "GIF frames are at most 65535 px a side (got {w}x{h})"
                    )));
                }
                let delay = (100.0 * video.stride as f64 / fps).round().max(1.0) as u16;
                let file = std::fs::File::create(&tmp)
                    .map_err(|e| Error::io(format!("cannot create '{}'", tmp.display()), e))?;
                video.worker = Some(std::thread::spawn(move || {
                    let gif_err =
                        |e: gif::EncodingError| Error::Video(format!("GIF encoding failed: {e}"));
                    let mut enc =
                        gif::Encoder::new(std::io::BufWriter::new(file), w as u16, h as u16, &[])
                            .map_err(gif_err)?;
                    enc.set_repeat(gif::Repeat::Infinite).map_err(gif_err)?;
                    let mut delta = GifDelta::default();
                    for frame in rx {
                        let small = resample(&frame, width, height, w, h);
                        let mut f = delta.frame(&small, w, h);
                        f.delay = delay;
                        enc.write_frame(&f).map_err(gif_err)?;
                    }
                    enc.into_inner()
                        .map_err(|e| Error::Video(format!("GIF write failed: {e}")))?
                        .flush()
                        .map_err(|e| Error::Video(format!("GIF write failed: {e}")))?;
                    Ok(())
                }));
            }
        }
        Ok(video)
    }

    /// Feeds the next rendered frame (RGB rows); GIFs keep every stride-th.
    pub fn push(&mut self, rgb: &[u8]) -> Result<()> {
        let keep = self.fed % self.stride == 0;
        self.fed += 1;
        if !keep {
            return Ok(());
        }
        let tx = self
            .tx
            .as_ref()
            .ok_or_else(|| Error::Video("video already finished".into()))?;
        if tx.send(rgb.to_vec()).is_err() {
            // The worker stopped: finish() reports why.
            return self.fail();
        }
        self.frames_written += 1;
        Ok(())
    }

    fn fail(&mut self) -> Result<()> {
        self.tx.take();
        let worker = self.worker.take().map(|w| w.join());
        let mut msg = match worker {
            Some(Ok(Err(e))) => e.to_string(),
            Some(Err(_)) => "the video writer thread panicked".into(),
            _ => "the video encoder stopped".into(),
        };
        if let Some(mut c) = self.child.take() {
            let _ = c.kill();
            let _ = c.wait();
        }
        if let Some(s) = self.stderr.take().and_then(|h| h.join().ok()) {
            if !s.trim().is_empty() {
                msg = format!("{msg}; ffmpeg said:\n{}", tail(&s, 1500));
            }
        }
        let _ = std::fs::remove_file(&self.tmp);
        Err(Error::Video(msg))
    }

    /// Waits for the encoder and moves the file into place.
    pub fn finish(mut self) -> Result<PathBuf> {
        self.tx.take();
        let worker = self.worker.take().map(|w| w.join());
        match worker {
            Some(Ok(Ok(()))) => {}
            Some(Ok(Err(e))) => {
                self.worker = None;
                let _ = std::fs::remove_file(&self.tmp);
                if let Some(mut c) = self.child.take() {
                    let _ = c.kill();
                    let _ = c.wait();
                }
                let said = self
                    .stderr
                    .take()
                    .and_then(|h| h.join().ok())
                    .unwrap_or_default();
                return Err(Error::Video(if said.trim().is_empty() {
                    e.to_string()
                } else {
                    format!("{e}; ffmpeg said:\n{}", tail(&said, 1500))
                }));
            }
            _ => return self.fail().map(|_| PathBuf::new()),
        }
        if let Some(mut c) = self.child.take() {
            let status = c
                .wait()
                .map_err(|e| Error::Video(format!("waiting for ffmpeg: {e}")))?;
            let said = self
                .stderr
                .take()
                .and_then(|h| h.join().ok())
                .unwrap_or_default();
            if !status.success() {
                let _ = std::fs::remove_file(&self.tmp);
                return Err(Error::Video(format!(
                    "ffmpeg failed ({status}):\n{}",
                    tail(&said, 1500)
                )));
            }
        }
        std::fs::rename(&self.tmp, &self.path)
            .map_err(|e| Error::io(format!("cannot write '{}'", self.path.display()), e))?;
        Ok(self.path.clone())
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
        if self.worker.is_some() || self.child.is_some() {
            self.tx.take();
            if let Some(mut c) = self.child.take() {
                let _ = c.kill();
                let _ = c.wait();
            }
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Turns RGB frames into GIF frames that only carry what changed: pixels within 2/255
/// of the previous source frame become transparent (the viewer keeps the old pixel), the
/// frame is cropped to the changed rectangle, and its 255-colour NeuQuant palette is
/// trained on the changed pixels only. Index 255 is the transparent one.
#[derive(Default)]
struct GifDelta {
    prev: Option<Vec<u8>>,
}

impl GifDelta {
    fn frame(&mut self, rgb: &[u8], w: u32, h: u32) -> gif::Frame<'static> {
        const TRANSPARENT: u8 = 255;
        let n = (w * h) as usize;
        let changed: Vec<bool> = match &self.prev {
            None => vec![true; n],
            Some(p) => (0..n)
                .map(|i| (0..3).any(|c| rgb[i * 3 + c].abs_diff(p[i * 3 + c]) > 2))
                .collect(),
        };
        // Keep the reference only where the viewer shows new pixels, so slow drifts
        // below the tolerance still get drawn once they add up.
        let mut prev = self.prev.take().unwrap_or_else(|| rgb.to_vec());
        let (mut x0, mut y0, mut x1, mut y1) = (w, h, 0, 0);
        for (i, &c) in changed.iter().enumerate() {
            if c {
                let (x, y) = (i as u32 % w, i as u32 / w);
                (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x + 1), y1.max(y + 1));
                prev[i * 3..i * 3 + 3].copy_from_slice(&rgb[i * 3..i * 3 + 3]);
            }
        }
        self.prev = Some(prev);
        if x1 <= x0 {
            // Nothing changed: one transparent pixel keeps the timing.
            return gif::Frame::from_palette_pixels(
                1,
                1,
                vec![TRANSPARENT],
                vec![0u8; 256 * 3],
                Some(TRANSPARENT),
            );
        }
        let mut train: Vec<u8> = Vec::new();
        for (i, &c) in changed.iter().enumerate() {
            if c {
                train.extend_from_slice(&[rgb[i * 3], rgb[i * 3 + 1], rgb[i * 3 + 2], 255]);
            }
        }
        if train.len() < 4 * 64 {
            // Too few samples for the network: train on the whole frame.
            train = rgb
                .chunks_exact(3)
                .flat_map(|p| [p[0], p[1], p[2], 255])
                .collect();
        }
        let nq = color_quant::NeuQuant::new(10, 255, &train);
        let mut palette = nq.color_map_rgb();
        palette.resize(256 * 3, 0);
        let (cw, ch) = (x1 - x0, y1 - y0);
        let mut idx = Vec::with_capacity((cw * ch) as usize);
        for y in y0..y1 {
            for x in x0..x1 {
                let i = (y * w + x) as usize;
                if changed[i] {
                    idx.push(nq.index_of(&[rgb[i * 3], rgb[i * 3 + 1], rgb[i * 3 + 2], 255]) as u8);
                } else {
                    idx.push(TRANSPARENT);
                }
            }
        }
        let mut f =
            gif::Frame::from_palette_pixels(cw as u16, ch as u16, idx, palette, Some(TRANSPARENT));
        f.left = x0 as u16;
        f.top = y0 as u16;
        f.dispose = gif::DisposalMethod::Keep;
        f
    }
}

/// Area-average resampling of RGB rows from `sw`×`sh` to `dw`×`dh` (downscaling).
pub fn resample(src: &[u8], sw: u32, sh: u32, dw: u32, dh: u32) -> Vec<u8> {
    if (sw, sh) == (dw, dh) {
        return src.to_vec();
    }
    let mut out = vec![0u8; (dw * dh * 3) as usize];
    let (fx, fy) = (sw as f64 / dw as f64, sh as f64 / dh as f64);
    for y in 0..dh {
        let (y0, y1) = (
            (y as f64 * fy) as u32,
            (((y + 1) as f64 * fy).ceil() as u32).clamp(1, sh),
        );
        for x in 0..dw {
            let (x0, x1) = (
                (x as f64 * fx) as u32,
                (((x + 1) as f64 * fx).ceil() as u32).clamp(1, sw),
            );
            let mut acc = [0u32; 3];
            let mut n = 0;
            for sy in y0..y1.max(y0 + 1) {
                for sx in x0..x1.max(x0 + 1) {
                    let o = ((sy * sw + sx) * 3) as usize;
                    for c in 0..3 {
                        acc[c] += src[o + c] as u32;
                    }
                    n += 1;
                }
            }
            let o = ((y * dw + x) * 3) as usize;
            for c in 0..3 {
                out[o + c] = ((acc[c] + n / 2) / n) as u8;
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resample_averages_blocks() {
        // 2×2 → 1×1: the mean of four pixels.
        let src = [0, 0, 0, 100, 100, 100, 200, 200, 200, 100, 100, 100];
        assert_eq!(resample(&src, 2, 2, 1, 1), vec![100, 100, 100]);
        assert_eq!(resample(&src, 2, 2, 2, 2), src.to_vec());
    }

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
