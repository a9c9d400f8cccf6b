//! Golden-image comparison: count pixels whose largest channel
//! difference exceeds a threshold, and draw a diff image (differences in red over a
//! faded copy of the expected frame).

use crate::error::{Error, Result};
use crate::output::png_file::Rgb;

/// Per-pixel threshold and allowed count; see tests/it/golden.rs for the measurements
/// that chose the defaults.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tolerance {
    /// A pixel differs when a channel differs by more than this (0–255).
    pub threshold: u8,
    /// The images match when at most this many pixels differ.
    pub max_pixels: usize,
}

impl Default for Tolerance {
    fn default() -> Self {
        Tolerance {
            threshold: 6,
            max_pixels: 8,
        }
    }
}

/// What a comparison found.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Comparison {
    /// Pixels whose largest channel difference exceeds the threshold.
    pub differing: usize,
    /// The largest channel difference over all pixels (0–255).
    pub max_diff: u8,
    /// Pixels compared (width × height).
    pub total: usize,
}

impl Comparison {
    /// Whether the images match: at most `tol.max_pixels` pixels differ.
    pub fn within(&self, tol: &Tolerance) -> bool {
        self.differing <= tol.max_pixels
    }
}

/// Compares `actual` against `expected`; sizes must match.
pub fn compare(expected: &Rgb, actual: &Rgb, threshold: u8) -> Result<Comparison> {
    if (expected.width, expected.height) != (actual.width, actual.height) {
        return Err(Error::Runtime(format!(
            "size mismatch: expected {}x{}, got {}x{}",
            expected.width, expected.height, actual.width, actual.height
        )));
    }
    let mut differing = 0;
    let mut max_diff = 0u8;
    for (a, b) in expected
        .data
        .chunks_exact(3)
        .zip(actual.data.chunks_exact(3))
    {
        let d = (0..3).map(|c| a[c].abs_diff(b[c])).max().unwrap_or(0);
        max_diff = max_diff.max(d);
        if d > threshold {
            differing += 1;
        }
    }
    Ok(Comparison {
        differing,
        max_diff,
        total: (expected.width * expected.height) as usize,
    })
}

/// The diff image: the expected frame faded to a quarter towards grey, with differing
/// pixels in bright red (channel difference above `threshold`) or amber (any difference).
pub fn diff_image(expected: &Rgb, actual: &Rgb, threshold: u8) -> Rgb {
    let data = expected
        .data
        .chunks_exact(3)
        .zip(actual.data.chunks_exact(3))
        .flat_map(|(a, b)| {
            let d = (0..3).map(|c| a[c].abs_diff(b[c])).max().unwrap_or(0);
            if d > threshold {
                [255, 32, 48]
            } else if d > 0 {
                [230, 170, 40]
            } else {
                let faded = |v: u8| (96 + v as u16 / 4) as u8;
                [faded(a[0]), faded(a[1]), faded(a[2])]
            }
        })
        .collect();
    Rgb {
        width: expected.width,
        height: expected.height,
        data,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn img(w: u32, h: u32, v: u8) -> Rgb {
        Rgb {
            width: w,
            height: h,
            data: vec![v; (w * h * 3) as usize],
        }
    }

    #[test]
    fn counts_pixels_above_the_threshold() {
        let a = img(4, 4, 100);
        let mut b = a.clone();
        b.data[0] = 107; // pixel 0, red +7
        b.data[5] = 103; // pixel 1, blue +3
        let c = compare(&a, &b, 6).unwrap();
        assert_eq!(
            c,
            Comparison {
                differing: 1,
                max_diff: 7,
                total: 16
            }
        );
        assert!(c.within(&Tolerance {
            threshold: 6,
            max_pixels: 1
        }));
        assert!(!c.within(&Tolerance {
            threshold: 6,
            max_pixels: 0
        }));
        let d = diff_image(&a, &b, 6);
        assert_eq!(d.pixel(0, 0), [255, 32, 48]);
        assert_eq!(d.pixel(1, 0), [230, 170, 40]);
        assert_eq!(d.pixel(2, 0), [121, 121, 121]);
    }

    #[test]
    fn size_mismatch_is_an_error() {
        assert!(compare(&img(4, 4, 0), &img(4, 5, 0), 6).is_err());
    }
}
