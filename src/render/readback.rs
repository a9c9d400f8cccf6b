//! Row padding for texture → buffer copies: wgpu wants each row of a copy to start at
//! a multiple of 256 bytes. This one struct owns that arithmetic.

/// Bytes per row of an RGBA8 image, before and after padding.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RowPadding {
    /// Image width, px.
    pub width: u32,
    /// Image height, px.
    pub height: u32,
    /// width × 4.
    pub unpadded: u32,
    /// `unpadded` rounded up to a multiple of 256.
    pub padded: u32,
}

/// wgpu::COPY_BYTES_PER_ROW_ALIGNMENT, restated so this stays testable without wgpu.
pub(crate) const ALIGN: u32 = 256;

impl RowPadding {
    /// The padding of a `width` × `height` RGBA8 image.
    pub fn new(width: u32, height: u32) -> Self {
        let unpadded = width * 4;
        let padded = unpadded.div_ceil(ALIGN) * ALIGN;
        RowPadding {
            width,
            height,
            unpadded,
            padded,
        }
    }

    /// Size of the staging buffer, bytes.
    pub(crate) fn buffer_size(&self) -> u64 {
        self.padded as u64 * self.height as u64
    }

    /// Copies the padded rows in `src` into tightly packed RGB8 (alpha dropped: frames
    /// are opaque) appended to `dst`.
    pub fn unpad_rgb(&self, src: &[u8], dst: &mut Vec<u8>) {
        let row_out = self.width as usize * 3;
        dst.resize(row_out * self.height as usize, 0);
        let rows = src
            .chunks_exact(self.padded as usize)
            .take(self.height as usize);
        for (row, out) in rows.zip(dst.chunks_exact_mut(row_out)) {
            for (px, o) in row[..self.unpadded as usize]
                .chunks_exact(4)
                .zip(out.chunks_exact_mut(3))
            {
                o.copy_from_slice(&px[..3]);
            }
        }
    }

    /// Copies the padded rows in `src` into tightly packed RGBA8.
    pub(crate) fn unpad_rgba(&self, src: &[u8], dst: &mut Vec<u8>) {
        dst.clear();
        dst.reserve(self.unpadded as usize * self.height as usize);
        for row in src
            .chunks_exact(self.padded as usize)
            .take(self.height as usize)
        {
            dst.extend_from_slice(&row[..self.unpadded as usize]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn padding_at_awkward_widths() {
        for (w, padded) in [
            (1, 256),
            (63, 256),
            (64, 256),
            (65, 512),
            (100, 512),
            (1280, 5120),
        ] {
            let r = RowPadding::new(w, 3);
            assert_eq!(r.unpadded, w * 4, "width {w}");
            assert_eq!(r.padded, padded, "width {w}");
            assert_eq!(r.padded % ALIGN, 0);
            assert!(r.padded >= r.unpadded && r.padded - r.unpadded < ALIGN);
            assert_eq!(r.buffer_size(), padded as u64 * 3);
        }
    }

    #[test]
    fn unpadding_keeps_pixels_and_drops_padding() {
        for w in [1u32, 63, 64, 100] {
            let r = RowPadding::new(w, 2);
            let mut src = vec![0xEEu8; r.buffer_size() as usize];
            for y in 0..2u32 {
                for x in 0..w {
                    let o = (y * r.padded + x * 4) as usize;
                    src[o..o + 4].copy_from_slice(&[x as u8, y as u8, 7, 255]);
                }
            }
            let mut rgba = Vec::new();
            r.unpad_rgba(&src, &mut rgba);
            assert_eq!(rgba.len(), (w * 2 * 4) as usize);
            assert!(!rgba.contains(&0xEE), "padding leaked at width {w}");
            let mut rgb = Vec::new();
            r.unpad_rgb(&src, &mut rgb);
            assert_eq!(rgb.len(), (w * 2 * 3) as usize);
            let last = &rgb[rgb.len() - 3..];
            assert_eq!(last, &[(w - 1) as u8, 1, 7]);
        }
    }
}
