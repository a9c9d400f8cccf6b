//! Micro-benchmark of what each primitive costs the rasteriser: renders synthetic scenes
//! at 1280x720 and prints CPU ms per frame (all threads) and wall ms per frame.

#![allow(
    clippy::print_stdout,
    clippy::print_stderr,
    clippy::unwrap_used,
    reason = "a measuring tool: prints its numbers and stops on a broken set-up"
)]
use formation_sim::render::primitives::ShapeInstance;
use formation_sim::render::scene::Scene;
use formation_sim::render::{style::Style, Renderer};
use std::time::Instant;

fn cpu_s() -> f64 {
    let s = std::fs::read_to_string("/proc/self/stat").unwrap();
    let f: Vec<&str> = s.rsplit(')').next().unwrap().split_whitespace().collect();
    (f[11].parse::<f64>().unwrap() + f[12].parse::<f64>().unwrap()) / 100.0
}

fn main() {
    let (w, h) = (1280u32, 720u32);
    let mut r = Renderer::new(w, h, &Style::default()).unwrap();
    let n = 400;
    let c = [0.8, 0.6, 0.2, 0.5];
    let mut scenes: Vec<(&str, Vec<ShapeInstance>)> = vec![
        ("empty", vec![]),
        (
            "fullscreen rect a=1",
            vec![ShapeInstance::fill(
                0.0,
                0.0,
                1280.0,
                720.0,
                [0.8, 0.6, 0.2, 1.0],
            )],
        ),
        (
            "fullscreen rect a=.5",
            vec![ShapeInstance::fill(0.0, 0.0, 1280.0, 720.0, c)],
        ),
        (
            "fullscreen disc a=.5",
            vec![ShapeInstance::disc(
                glam::Vec2::new(640.0, 360.0),
                2000.0,
                c,
            )],
        ),
        (
            "disc r=360 a=.5",
            vec![ShapeInstance::disc(glam::Vec2::new(640.0, 360.0), 360.0, c)],
        ),
        (
            "half sector r=360",
            vec![ShapeInstance::sector(
                glam::Vec2::new(640.0, 360.0),
                0.0,
                360.0,
                glam::Vec2::new(1.0, 0.0),
                std::f32::consts::FRAC_PI_2,
                c,
            )],
        ),
        (
            "5 half sectors r=155",
            (0..5)
                .map(|i| {
                    ShapeInstance::sector(
                        glam::Vec2::new(300.0 + 60.0 * i as f32, 360.0),
                        0.0,
                        155.0,
                        glam::Vec2::new(1.0, 0.0),
                        std::f32::consts::FRAC_PI_2,
                        c,
                    )
                })
                .collect(),
        ),
        (
            "40 hlines 1px",
            (0..40)
                .map(|i| {
                    ShapeInstance::fill(
                        0.0,
                        10.0 + 17.0 * i as f32,
                        1280.0,
                        11.0 + 17.0 * i as f32,
                        c,
                    )
                })
                .collect(),
        ),
        (
            "40 vlines 1px",
            (0..40)
                .map(|i| {
                    ShapeInstance::fill(
                        10.0 + 31.0 * i as f32,
                        0.0,
                        11.0 + 31.0 * i as f32,
                        720.0,
                        c,
                    )
                })
                .collect(),
        ),
    ];
    let args: Vec<String> = std::env::args().skip(1).collect();
    if !args.is_empty() {
        scenes.retain(|(n, _)| args.iter().any(|a| n.contains(a.as_str())));
    }
    for (name, shapes) in scenes {
        let scene = Scene {
            shapes,
            ..Default::default()
        };
        for k in 0..20 {
            r.submit(&scene, k).unwrap();
        }
        r.flush().unwrap();
        let (t, c0) = (Instant::now(), cpu_s());
        for k in 0..n {
            r.submit(&scene, k).unwrap();
        }
        r.flush().unwrap();
        let (wall, cpu) = (t.elapsed().as_secs_f64(), cpu_s() - c0);
        println!(
            "{name:>24}: cpu {:.2} ms/frame, wall {:.2} ms/frame",
            1e3 * cpu / n as f64,
            1e3 * wall / n as f64
        );
    }
}
