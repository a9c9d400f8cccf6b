//! A PNG encoder tuned for rendered frames: 8-bit RGB, one IDAT chunk, each row
//! filtered with Up or Sub (whichever leaves fewer non-zero bytes), and compressed with
//! fdeflate's fixed-Huffman + zero-run coder. It reads the padded RGBA rows of the
//! readback buffer and drops alpha while it filters, so packing RGB costs no pass of its
//! own.
//!
//! Why not the `image` crate's PNG encoder (which is the `png` crate's): measured with
//! `examples/png_cost.rs` on eight 1280×720 delta_obstacle frames (t = 3.3 s to 50 s),
//! three runs, medians, the 2-core development machine, December 22; packing RGBA to
//! RGB counted for image, as frames arrive in RGBA:
//!
//! | encoder | ms/frame | KiB/frame |
//! |---|---|---|
//! | this one | 1.29 (1.67 before equal blocks skipped their arithmetic) | 126 |
//! | image, fast, adaptive filter | 2.29 (+78 %) | 117 |
//! | image, fast, Sub filter | 1.52 (+18 %) | 213 |
//! | image, fast, Up filter | 1.38 (+7 %) | 223 |
//!
//! The adaptive filter, the only one that compresses as well, tries all five filters on
//! every row and is three quarters slower; the single filters are slower too and write
//! 1.7× the bytes (delta_obstacle's 1501 frames: about 300 MiB instead of 185 MiB).
//! Any of them would also change every frame's bytes. So frames keep this encoder;
//! everything else that writes or reads a PNG goes through `image` (`png_file.rs`).

use std::io::Write;

use crate::error::{Error, Result};

const SIGNATURE: [u8; 8] = [137, 80, 78, 71, 13, 10, 26, 10];
const FILTER_SUB: u8 = 1;
const FILTER_UP: u8 = 2;

/// Reusable scratch rows, so encoding a frame allocates nothing once warm.
#[derive(Default)]
pub struct FrameEncoder {
    /// One filtered row: the filter byte, then the RGB residuals.
    row: Vec<u8>,
    /// The compressed stream, kept for its capacity.
    idat: Vec<u8>,
}

/// How many 16-byte blocks (four RGBA pixels) differ between `a` and `b`: about where
/// a filter that subtracts `b` from `a` leaves non-zero bytes. fdeflate codes runs of
/// zeros almost for free and every other byte as a literal, so this ranks filters
/// nearly as well as counting bytes, at a fraction of the cost (one vector compare per
/// block).
fn differing_blocks(a: &[u8], b: &[u8]) -> u32 {
    let (ca, cb) = (a.chunks_exact(16), b.chunks_exact(16));
    let tail = (ca.remainder() != cb.remainder()) as u32;
    ca.zip(cb).map(|(x, y)| (x != y) as u32).sum::<u32>() + tail
}

const HI: u64 = 0x8080_8080_8080_8080;

/// Byte-wise wrapping `x − y` of eight lanes at once (SWAR).
fn sub_bytes(x: u64, y: u64) -> u64 {
    ((x | HI).wrapping_sub(y & !HI)) ^ ((x ^ !y) & HI)
}

/// The RGB bytes of two RGBA pixels, in the low six bytes.
fn pack2(x: u64) -> u64 {
    (x & 0x00ff_ffff) | ((x >> 8) & 0x0000_ffff_ff00_0000)
}

/// Four RGBA pixels as two little-endian words (pixels 0–1, pixels 2–3).
fn words(b: &[u8; 16]) -> (u64, u64) {
    let x = u128::from_le_bytes(*b);
    (x as u64, (x >> 64) as u64)
}

/// Writes the RGB residuals `cur − reference` of a row of RGBA pixels into `dst`
/// (3 bytes a pixel), four pixels per step. Four pixels equal to their reference (most
/// of a frame: flat background under Sub, rows much like the one above under Up) leave
/// twelve zeros without the arithmetic: a fifth off the encoding time of delta_obstacle
/// frames.
fn residual_rgb(cur: &[u8], reference: &[u8], dst: &mut [u8]) {
    let (mut out, (c4, c_rest), (r4, r_rest)) = (
        dst.chunks_exact_mut(12),
        cur.as_chunks::<16>(),
        reference.as_chunks::<16>(),
    );
    for ((o, c), r) in (&mut out).zip(c4).zip(r4) {
        if c == r {
            o.fill(0);
            continue;
        }
        let ((c0, c1), (r0, r1)) = (words(c), words(r));
        let a = pack2(sub_bytes(c0, r0));
        let b = pack2(sub_bytes(c1, r1));
        o[..8].copy_from_slice(&(a | (b << 48)).to_le_bytes());
        o[8..].copy_from_slice(&((b >> 16) as u32).to_le_bytes());
    }
    for ((o, c), r) in out
        .into_remainder()
        .chunks_exact_mut(3)
        .zip(c_rest.chunks_exact(4))
        .zip(r_rest.chunks_exact(4))
    {
        for i in 0..3 {
            o[i] = c[i].wrapping_sub(r[i]);
        }
    }
}

fn chunk(out: &mut Vec<u8>, kind: &[u8; 4], data: &[u8]) {
    out.extend_from_slice(&(data.len() as u32).to_be_bytes());
    out.extend_from_slice(kind);
    out.extend_from_slice(data);
    let mut crc = crc32fast::Hasher::new();
    crc.update(kind);
    crc.update(data);
    out.extend_from_slice(&crc.finalize().to_be_bytes());
}

impl FrameEncoder {
    /// An encoder with empty scratch rows (they grow on first use).
    pub fn new() -> FrameEncoder {
        FrameEncoder::default()
    }

    /// Encodes `height` rows of `width` RGBA pixels as an RGB PNG (alpha dropped:
    /// frames are opaque) into `out`, cleared first. Row `y` starts at byte `y * stride`
    /// of `rgba`, so the padded rows of a readback buffer go in as they are.
    pub fn encode_rgba(
        &mut self,
        width: u32,
        height: u32,
        rgba: &[u8],
        stride: usize,
        out: &mut Vec<u8>,
    ) -> Result<()> {
        let (w, h) = (width as usize, height as usize);
        let row_in = w * 4;
        if w == 0 || h == 0 || stride < row_in || rgba.len() < stride * (h - 1) + row_in {
            return Err(Error::Runtime(format!(
                "PNG encoding failed: {width}x{height} RGBA rows at stride {stride} do not \
                 fit {} bytes",
                rgba.len()
            )));
        }
        let row = w * 3;
        let fail = |e: std::io::Error| Error::Runtime(format!("PNG encoding failed: {e}"));
        // Each filtered row goes to the compressor while it is still in L1: on a machine
        // with little memory bandwidth, a frame-sized filtered buffer costs more than
        // the filtering.
        let mut z = fdeflate::Compressor::new(std::mem::take(&mut self.idat)).map_err(fail)?;
        self.row.resize(row + 1, 0);
        let dst = &mut self.row[..];
        let mut prev: &[u8] = &[];
        for y in 0..h {
            let cur = &rgba[y * stride..y * stride + row_in];
            // Alpha lanes are equal everywhere, so the counts see only RGB. The first
            // row has no row above (Up would be the raw row), so it takes Sub.
            let (up_cost, sub_cost) = if y == 0 {
                (u32::MAX, 0)
            } else if cur == prev {
                (0, u32::MAX)
            } else {
                (
                    differing_blocks(cur, prev),
                    differing_blocks(&cur[4..], &cur[..row_in - 4]) + 1,
                )
            };
            let (filter, body) = dst.split_at_mut(1);
            if up_cost == 0 {
                filter[0] = FILTER_UP;
                body.fill(0);
            } else if up_cost <= sub_cost {
                filter[0] = FILTER_UP;
                residual_rgb(cur, prev, body);
            } else {
                filter[0] = FILTER_SUB;
                // The first pixel has nothing to its left: its residual is itself.
                body[..3].copy_from_slice(&cur[..3]);
                residual_rgb(&cur[4..], &cur[..row_in - 4], &mut body[3..]);
            }
            z.write_data(dst).map_err(fail)?;
            prev = cur;
        }
        let idat = z.finish().map_err(fail)?;

        out.clear();
        out.reserve(idat.len() + 64);
        out.write_all(&SIGNATURE).map_err(fail)?;
        let mut ihdr = [0u8; 13];
        ihdr[..4].copy_from_slice(&width.to_be_bytes());
        ihdr[4..8].copy_from_slice(&height.to_be_bytes());
        ihdr[8] = 8; // bit depth
        ihdr[9] = 2; // colour type: RGB
        chunk(out, b"IHDR", &ihdr);
        chunk(out, b"IDAT", &idat);
        chunk(out, b"IEND", &[]);
        self.idat = idat;
        self.idat.clear();
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn decode(png_bytes: &[u8]) -> (u32, u32, Vec<u8>) {
        // The header says 8-bit RGB (IHDR's depth and colour type bytes).
        assert_eq!(&png_bytes[24..26], &[8, 2], "bit depth 8, colour type RGB");
        let img = crate::output::png_file::decode_png(png_bytes).expect("a valid PNG");
        (img.width, img.height, img.data)
    }

    /// A frame-like test image: flat background, grid lines, a gradient disc and noise.
    fn image(w: usize, h: usize, seed: u32) -> Vec<u8> {
        let mut s = seed.wrapping_mul(2654435761).wrapping_add(1);
        let mut rgba = vec![0u8; w * h * 4];
        for y in 0..h {
            for x in 0..w {
                s ^= s << 13;
                s ^= s >> 17;
                s ^= s << 5;
                let (dx, dy) = (x as f32 - w as f32 / 2.0, y as f32 - h as f32 / 3.0);
                let px = if (dx * dx + dy * dy).sqrt() < w as f32 / 4.0 {
                    [(x * 7) as u8, (y * 3) as u8, 200, 255]
                } else if x % 16 == 0 || y % 9 == 0 {
                    [60, 64, 70, 255]
                } else if x % 23 == 5 {
                    [s as u8, (s >> 8) as u8, (s >> 16) as u8, 255]
                } else {
                    [12, 14, 20, 255]
                };
                rgba[(y * w + x) * 4..][..4].copy_from_slice(&px);
            }
        }
        rgba
    }

    #[test]
    fn decodes_to_the_same_pixels_from_rgba_rows_with_padding() {
        let mut enc = FrameEncoder::new();
        let mut out = Vec::new();
        for (w, h) in [(1, 1), (2, 3), (63, 5), (64, 64), (100, 37), (320, 180)] {
            let rgba = image(w, h, (w * h) as u32);
            // Padded rows, as the readback buffer holds them; the padding is garbage.
            let stride = (w * 4).div_ceil(256) * 256;
            let mut padded = vec![0xAB; stride * h];
            for y in 0..h {
                padded[y * stride..][..w * 4].copy_from_slice(&rgba[y * w * 4..][..w * 4]);
            }
            enc.encode_rgba(w as u32, h as u32, &padded, stride, &mut out)
                .unwrap();
            let (dw, dh, rgb) = decode(&out);
            assert_eq!((dw, dh), (w as u32, h as u32));
            let expected: Vec<u8> = rgba
                .chunks_exact(4)
                .flat_map(|p| [p[0], p[1], p[2]])
                .collect();
            assert!(rgb == expected, "pixels differ at {w}x{h}");
        }
    }

    #[test]
    fn a_flat_frame_compresses_far_below_raw() {
        let (w, h) = (1280, 720);
        let rgba = vec![17u8; w * h * 4];
        let mut out = Vec::new();
        FrameEncoder::new()
            .encode_rgba(w as u32, h as u32, &rgba, w * 4, &mut out)
            .unwrap();
        // Raw RGB is 2.7 MB; zero runs code at well under a bit per byte.
        assert!(out.len() < 20_000, "{} bytes", out.len());
        assert!(decode(&out).2 == vec![17u8; w * h * 3]);
    }

    #[test]
    fn short_input_is_an_error_not_a_panic() {
        let mut out = Vec::new();
        let err = FrameEncoder::new()
            .encode_rgba(10, 10, &[0; 399], 40, &mut out)
            .unwrap_err();
        assert!(err.to_string().contains("do not fit"), "{err}");
    }
}
