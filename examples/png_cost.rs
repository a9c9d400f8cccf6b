//! PNG encoders on real frames: `cargo run --release --example png_cost -- FRAME.png...`
//! prints ms/frame and KiB/frame for the image crate's PNG encoder at its fast setting
//! with three filters (packing RGBA to the RGB it takes included) and for FrameEncoder (from RGBA rows, as the renderer hands them over). `ENC=name,...`
//! picks encoders.

#![allow(
    clippy::print_stdout,
    clippy::print_stderr,
    clippy::unwrap_used,
    reason = "a measuring tool: prints its numbers and stops on a broken set-up"
)]
use formation_sim::output::png_fast::FrameEncoder;
use std::time::Instant;

fn main() {
    let frames: Vec<(u32, u32, Vec<u8>)> = std::env::args()
        .skip(1)
        .map(|p| {
            let img = formation_sim::output::png_file::read_png(std::path::Path::new(&p)).unwrap();
            // to RGBA like the readback
            let rgba: Vec<u8> = img
                .data
                .chunks_exact(3)
                .flat_map(|p| [p[0], p[1], p[2], 255])
                .collect();
            (img.width, img.height, rgba)
        })
        .collect();
    let reps = 20;
    let mut out = Vec::new();
    let mut enc = FrameEncoder::new();
    let mut rgb = Vec::new();
    let names: Vec<String> = std::env::var("ENC")
        .map(|s| s.split(",").map(String::from).collect())
        .unwrap_or(vec![
            "image Fast (adaptive)".into(),
            "image Fast+Sub".into(),
            "image Fast+Up".into(),
            "FrameEncoder (rgba in)".into(),
        ]);
    for name in names.iter().map(String::as_str) {
        let t = Instant::now();
        let mut bytes = 0;
        for _ in 0..reps {
            for (w, h, rgba) in &frames {
                if let Some(filter) = name.strip_prefix("image ") {
                    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
                    use image::ImageEncoder;
                    out.clear();
                    let filter = if filter.contains("Sub") {
                        FilterType::Sub
                    } else if filter.contains("Up") {
                        FilterType::Up
                    } else {
                        FilterType::Adaptive
                    };
                    // image takes packed RGB: the packing is part of its cost here, as
                    // FrameEncoder's includes it (frames arrive as RGBA rows).
                    rgb.clear();
                    rgb.extend(rgba.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]));
                    PngEncoder::new_with_quality(&mut out, CompressionType::Fast, filter)
                        .write_image(&rgb, *w, *h, image::ExtendedColorType::Rgb8)
                        .unwrap();
                } else if name.starts_with("FrameEncoder") {
                    enc.encode_rgba(*w, *h, rgba, *w as usize * 4, &mut out)
                        .unwrap();
                } else {
                    panic!("unknown encoder {name:?}: ENC takes the names printed by default");
                }
                bytes += out.len();
            }
        }
        let n = (reps * frames.len()) as f64;
        println!(
            "{name:>24}: {:.2} ms/frame, {:.0} KiB/frame",
            1e3 * t.elapsed().as_secs_f64() / n,
            bytes as f64 / n / 1024.0
        );
    }
}
