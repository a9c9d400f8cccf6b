//! Where a render's time goes: `cargo run --release --example render_breakdown --
//! SCENARIO [WIDTH HEIGHT]` renders the whole run three ways and prints frames/s for
//! each: drawing and readback only, plus a copy of the rows, plus PNG encoding in memory
//! (single-threaded, no files). `MODES=draw+readback,+copy,+png` picks the ways;
//! `LAYERS_OFF=sensors,hud` switches layers off.

use std::time::Instant;

use formation_sim::commands::render::{render_frames, FrameRange};
use formation_sim::render::{style::Style, Renderer};
use formation_sim::scenario;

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
            scn.render.layers = scn.render.layers.without(l);
        }
    }
    let mut renderer = match Renderer::new(scn.render.width, scn.render.height, &Style::default()) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    let count =
        formation_sim::frame::frame_steps(scn.duration, scn.dt, scn.steps, scn.render.fps).len();
    let range = FrameRange {
        start: 0,
        end: count,
    };
    let (w, h) = (scn.render.width, scn.render.height);
    let modes = std::env::var("MODES").unwrap_or_else(|_| "draw+readback,+copy,+png".into());
    for mode in modes.split(',') {
        let mut rgb = Vec::new();
        let mut png = Vec::new();
        let mut enc = formation_sim::output::png_fast::FrameEncoder::new();
        let mut bytes = 0usize;
        let t = Instant::now();
        let res = render_frames(
            &scn,
            &mut renderer,
            range,
            None,
            &Style::default(),
            |_, _| {},
            |_, rows, pad| {
                if mode == "+copy" {
                    rgb.clear();
                    rgb.extend_from_slice(&rows);
                }
                if mode == "+png" {
                    enc.encode_rgba(w, h, &rows, pad.padded as usize, &mut png)?;
                    bytes += png.len();
                }
                Ok(())
            },
            |_| {},
        );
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
