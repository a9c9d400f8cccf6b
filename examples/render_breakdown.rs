//! Where a render's time goes: `cargo run --release --example render_breakdown --
//! SCENARIO [WIDTH HEIGHT]` renders the whole run three ways and prints frames/s for
//! each: drawing and readback only, plus a copy of the rows, plus PNG encoding in memory
//! (single-threaded, no files). `MODES=draw+readback,+copy,+png` picks the ways;
//! `LAYERS_OFF=sensors,hud` switches layers off.

#![allow(
    clippy::print_stdout,
    clippy::print_stderr,
    clippy::unwrap_used,
    reason = "a measuring tool: prints its numbers and stops on a broken set-up"
)]

use std::time::Instant;

use formation_sim::output::png_fast::FrameEncoder;
use formation_sim::paint::{paint_scenario, FrameRange, FrameSink};
use formation_sim::render::settings::Layer;
use formation_sim::render::{style::Style, FramePixels, Renderer};
use formation_sim::scenario;

/// What each mode does with a finished frame.
struct Consume<'a> {
    mode: &'a str,
    rgb: Vec<u8>,
    png: Vec<u8>,
    enc: FrameEncoder,
    bytes: usize,
}

impl FrameSink for Consume<'_> {
    fn accept(&mut self, f: &FramePixels) -> formation_sim::Result<()> {
        let rows = f.rows();
        if self.mode == "+copy" {
            self.rgb.clear();
            self.rgb.extend_from_slice(rows);
        }
        if self.mode == "+png" {
            let (w, h) = (f.pad.width, f.pad.height);
            self.enc
                .encode_rgba(w, h, rows, f.pad.padded as usize, &mut self.png)?;
            self.bytes += self.png.len();
        }
        Ok(())
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let path = args
        .first()
        .map(String::as_str)
        .unwrap_or("scenarios/delta_obstacle.toml");
    let mut scn = match scenario::load(std::path::Path::new(path)) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    if let (Some(w), Some(h)) = (args.get(1), args.get(2)) {
        scn.render.width = w.parse().expect("width");
        scn.render.height = h.parse().expect("height");
    }
    if let Ok(off) = std::env::var("LAYERS_OFF") {
        for l in off.split(',').filter(|l| !l.is_empty()) {
            match Layer::from_name(l) {
                Some(l) => scn.render.layers = scn.render.layers.without(l),
                None => {
                    eprintln!("LAYERS_OFF: unknown layer {l:?}");
                    std::process::exit(2);
                }
            }
        }
    }
    let mut renderer = match Renderer::new(scn.render.width, scn.render.height, &Style::default()) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    let count = scn.schedule().len();
    let range = FrameRange {
        start: 0,
        end: count,
    };
    let modes = std::env::var("MODES").unwrap_or_else(|_| "draw+readback,+copy,+png".into());
    for mode in modes.split(',') {
        let mut sink = Consume {
            mode,
            rgb: Vec::new(),
            png: Vec::new(),
            enc: FrameEncoder::new(),
            bytes: 0,
        };
        let t = Instant::now();
        let res = paint_scenario(&scn, &mut renderer, range, vec![&mut sink], &mut []);
        let bytes = sink.bytes;
        if let Err(e) = res {
            eprintln!("{e}");
            std::process::exit(1);
        }
        let s = t.elapsed().as_secs_f64();
        println!(
            "{mode:>14}: {count} frames in {s:.2} s, {:.1} frames/s, {:.2} ms/frame, {:.0} KiB/frame",
            count as f64 / s,
            1000.0 * s / count as f64,
            bytes as f64 / count as f64 / 1024.0
        );
    }
}
