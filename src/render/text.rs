//! HUD text: glyphs of the embedded DejaVu Sans subset (assets/fonts, licence beside it)
//! rasterised on the CPU with fontdue into one coverage atlas, and laid out on whole
//! pixels, so text is identical on every machine and adapter.

use std::collections::HashMap;

use super::primitives::GlyphInstance;

/// The embedded font: DejaVu Sans, subset to the characters the HUD uses.
pub(crate) const FONT_BYTES: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans-subset.ttf");

/// Characters rasterised into the atlas; others are drawn as '?'.
const CHARSET: &str = " !\"#$%&'()*+,-./0123456789:;<=>?@ABCDEFGHIJKLMNOPQRSTUVWXYZ[\\]^_`abcdefghijklmnopqrstuvwxyz{|}~°±²·×ΔΘαβγδθπφψω–—−→≈≤≥";

#[derive(Clone, Copy, Debug)]
struct Glyph {
    /// Atlas texel rectangle.
    u: u32,
    v: u32,
    w: u32,
    h: u32,
    /// Offset of the bitmap's top-left from the pen position on the baseline, px.
    dx: i32,
    dy: i32,
    advance: f32,
}

/// A font size's metrics, px.
#[derive(Clone, Copy, Debug)]
pub struct SizeMetrics {
    /// The font size, px.
    pub px: f32,
    /// Height of the ascent above the baseline, px.
    pub ascent: f32,
    /// Baseline-to-baseline distance, px.
    pub line_height: f32,
}

/// Glyph bitmaps for a few sizes, packed into one R8 texture.
pub struct Atlas {
    /// Texture width, texels (1024).
    pub width: u32,
    /// Texture height, texels (a power of two).
    pub height: u32,
    /// Coverage, one byte per texel, row by row.
    pub data: Vec<u8>,
    glyphs: HashMap<(usize, char), Glyph>,
    /// Each size's metrics, in the order given to [`Atlas::new`] (a glyph's size index).
    pub sizes: Vec<SizeMetrics>,
}

impl Atlas {
    /// Rasterises the charset at each size (px).
    pub fn new(sizes_px: &[f32]) -> Result<Atlas, String> {
        let font = fontdue::Font::from_bytes(FONT_BYTES, fontdue::FontSettings::default())
            .map_err(|e| format!("embedded font: {e}"))?;
        let width = 1024u32;
        let mut rows: Vec<(char, usize, fontdue::Metrics, Vec<u8>)> = Vec::new();
        let mut sizes = Vec::new();
        for (si, &px) in sizes_px.iter().enumerate() {
            let lm = font
                .horizontal_line_metrics(px)
                .ok_or("embedded font has no horizontal metrics")?;
            sizes.push(SizeMetrics {
                px,
                ascent: lm.ascent,
                line_height: lm.new_line_size,
            });
            for ch in CHARSET.chars() {
                let (m, bmp) = font.rasterize(ch, px);
                rows.push((ch, si, m, bmp));
            }
        }
        // Shelf packing, one texel of padding.
        let (mut x, mut y, mut shelf) = (1u32, 1u32, 0u32);
        let mut placed = Vec::with_capacity(rows.len());
        for (_, _, m, _) in &rows {
            let (w, h) = (m.width as u32, m.height as u32);
            if x + w + 1 > width {
                x = 1;
                y += shelf + 1;
                shelf = 0;
            }
            placed.push((x, y));
            x += w + 1;
            shelf = shelf.max(h);
        }
        let height = (y + shelf + 1).next_power_of_two();
        let mut data = vec![0u8; (width * height) as usize];
        let mut glyphs = HashMap::new();
        for ((ch, si, m, bmp), (gx, gy)) in rows.into_iter().zip(placed) {
            for row in 0..m.height {
                let dst = ((gy as usize + row) * width as usize) + gx as usize;
                data[dst..dst + m.width].copy_from_slice(&bmp[row * m.width..(row + 1) * m.width]);
            }
            glyphs.insert(
                (si, ch),
                Glyph {
                    u: gx,
                    v: gy,
                    w: m.width as u32,
                    h: m.height as u32,
                    dx: m.xmin,
                    dy: -(m.ymin + m.height as i32),
                    advance: m.advance_width,
                },
            );
        }
        Ok(Atlas {
            width,
            height,
            data,
            glyphs,
            sizes,
        })
    }

    fn glyph(&self, size: usize, ch: char) -> Option<&Glyph> {
        self.glyphs
            .get(&(size, ch))
            .or_else(|| self.glyphs.get(&(size, '?')))
    }

    /// Width of `text` at `size`, px.
    pub(crate) fn measure(&self, size: usize, text: &str) -> f32 {
        text.chars()
            .filter_map(|c| self.glyph(size, c))
            .map(|g| g.advance.round())
            .sum()
    }

    /// Appends quads for `text` with its baseline at `baseline` and its left edge at `x`
    /// (both rounded to whole pixels). Returns the advance, px.
    pub(crate) fn layout(
        &self,
        size: usize,
        text: &str,
        x: f32,
        baseline: f32,
        color: [f32; 4],
        out: &mut Vec<GlyphInstance>,
    ) -> f32 {
        let (x0, by) = (x.round(), baseline.round());
        let mut pen = x0;
        for ch in text.chars() {
            let Some(g) = self.glyph(size, ch) else {
                continue;
            };
            if g.w > 0 && g.h > 0 {
                let gx = pen + g.dx as f32;
                let gy = by + g.dy as f32;
                out.push(GlyphInstance {
                    rect: [gx, gy, gx + g.w as f32, gy + g.h as f32],
                    uv: [
                        g.u as f32,
                        g.v as f32,
                        (g.u + g.w) as f32,
                        (g.v + g.h) as f32,
                    ],
                    color,
                });
            }
            pen += g.advance.round();
        }
        pen - x0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atlas_holds_every_character_and_layout_advances() {
        let a = Atlas::new(&[14.0, 10.0]).unwrap();
        for ch in CHARSET.chars() {
            assert!(a.glyphs.contains_key(&(0, ch)), "{ch:?} missing");
        }
        let mut out = Vec::new();
        let w = a.layout(0, "t = 1.00 s", 10.3, 20.0, [1.0; 4], &mut out);
        assert_eq!(out.len(), 7, "spaces draw nothing");
        assert_eq!(w, a.measure(0, "t = 1.00 s"));
        // Quads are pixel aligned and exactly glyph-sized (1:1 texel mapping).
        for g in &out {
            assert_eq!(g.rect[0].fract(), 0.0);
            assert_eq!(g.rect[2] - g.rect[0], g.uv[2] - g.uv[0]);
            assert_eq!(g.rect[3] - g.rect[1], g.uv[3] - g.uv[1]);
        }
        assert!(a.measure(1, "abc") < a.measure(0, "abc"));
    }
}
