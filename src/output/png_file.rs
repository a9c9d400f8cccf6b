//! PNG files outside the frame stream: every PNG the program or its tests read
//! ([`read_png`], through the `image` crate), and the small, strongly compressed PNGs of
//! plots, goldens and diff images ([`encode_png`]), both through the `image` crate. The
//! frame sequence has its own fast encoder (`png_fast.rs`).

use std::path::Path;

use crate::error::{Error, Result};

/// An 8-bit RGB image, rows top to bottom, 3 bytes a pixel.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rgb {
    /// Width, px.
    pub width: u32,
    /// Height, px.
    pub height: u32,
    /// The pixels, width × height × 3 bytes.
    pub data: Vec<u8>,
}

impl Rgb {
    /// The pixel at column `x`, row `y`.
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 3] {
        let o = ((y * self.width + x) * 3) as usize;
        [self.data[o], self.data[o + 1], self.data[o + 2]]
    }
}

/// Decodes the PNG at `path` (any colour type and depth; alpha dropped, 16-bit channels
/// scaled to 8) to RGB. An unreadable or broken file is a usage error naming it.
pub fn read_png(path: &Path) -> Result<Rgb> {
    let bad = |e: &dyn std::fmt::Display| {
        Error::Usage(format!("{}: cannot read the PNG: {e}", path.display()))
    };
    let bytes = std::fs::read(path).map_err(|e| bad(&e))?;
    decode_png(&bytes).map_err(|e| bad(&e))
}

/// Decodes PNG bytes to RGB as [`read_png`] does.
pub(crate) fn decode_png(bytes: &[u8]) -> std::result::Result<Rgb, image::ImageError> {
    let img = image::load_from_memory_with_format(bytes, image::ImageFormat::Png)?.into_rgb8();
    Ok(Rgb {
        width: img.width(),
        height: img.height(),
        data: img.into_raw(),
    })
}

/// Encodes RGB as a small PNG (strong compression: for plots, references and diff
/// images, not frame streams): `image`'s PNG encoder at its best compression with
/// adaptive filtering, which is the png crate's `High` preset, byte for byte.
pub fn encode_png(img: &Rgb) -> Result<Vec<u8>> {
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    use image::ImageEncoder;
    let mut out = Vec::new();
    PngEncoder::new_with_quality(&mut out, CompressionType::Best, FilterType::Adaptive)
        .write_image(
            &img.data,
            img.width,
            img.height,
            image::ExtendedColorType::Rgb8,
        )
        .map_err(|e| Error::Runtime(format!("PNG encoding failed: {e}")))?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_encoded_image_reads_back_the_same() {
        let img = Rgb {
            width: 3,
            height: 2,
            data: (0..18).map(|v| v * 14).collect(),
        };
        let dir = std::env::temp_dir().join(format!("png-file-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("a.png");
        std::fs::write(&path, encode_png(&img).unwrap()).unwrap();
        assert_eq!(read_png(&path).unwrap(), img);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_file_that_is_not_a_png_is_named_in_the_error() {
        let path = std::env::temp_dir().join(format!("not-png-{}.png", std::process::id()));
        std::fs::write(&path, b"hello").unwrap();
        let e = read_png(&path).unwrap_err().to_string();
        assert!(
            e.contains("cannot read the PNG") && e.contains("not-png"),
            "{e}"
        );
        std::fs::remove_file(&path).unwrap();
    }
}
