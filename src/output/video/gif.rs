//! The native GIF encoder: every Nth frame, scaled down, storing only what changed
//! from one frame to the next (gif crate, a NeuQuant palette per frame).

use std::io::Write;
use std::path::Path;
use std::thread::JoinHandle;

use crossbeam_channel::Receiver;

use super::GifOpts;
use crate::error::{Error, Result};

/// Starts the GIF writer thread for `width`×`height` RGB frames taken from `rx`,
/// written to `tmp`; `fps` and the stride give each frame's delay.
pub(super) fn start(
    tmp: &Path,
    (width, height): (u32, u32),
    fps: f64,
    gif: GifOpts,
    rx: Receiver<Vec<u8>>,
) -> Result<JoinHandle<Result<()>>> {
    let (w, h) = (
        ((width as f64 * gif.scale).round() as u32).max(1),
        ((height as f64 * gif.scale).round() as u32).max(1),
    );
    if w > u16::MAX as u32 || h > u16::MAX as u32 {
        return Err(Error::Usage(format!(
            "GIF frames are at most 65535 px a side (got {w}x{h})"
        )));
    }
    let delay = (100.0 * gif.stride.max(1) as f64 / fps).round().max(1.0) as u16;
    let file = std::fs::File::create(tmp)
        .map_err(|e| Error::io(format!("cannot create '{}'", tmp.display()), e))?;
    Ok(std::thread::spawn(move || {
        let gif_err = |e: gif::EncodingError| Error::Video(format!("GIF encoding failed: {e}"));
        let mut enc = gif::Encoder::new(std::io::BufWriter::new(file), w as u16, h as u16, &[])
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
    }))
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
}
