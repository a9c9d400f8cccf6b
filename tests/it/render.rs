//! The renderer, pixel by pixel, on whatever adapter this machine has (lavapipe in CI).
//! Without an adapter these tests print one line saying so and are skipped, except
//! under FORMATION_SIM_REQUIRE_TOOLS=1 (as CI runs them), where they fail.

use formation_sim::frame::{Frame, Mode, RobotFrame};
use formation_sim::render::camera::{self, View};
use formation_sim::render::scene::{self, HudInfo, Scene, Trails};
use formation_sim::render::settings::{Layer, LayerSet};
use formation_sim::render::style::{Style, ROBOT_HEX};
use formation_sim::render::Renderer;
use formation_sim::sim::Sim;
use formation_sim::Error;
use glam::DVec2;

use crate::common::{load_with, missing_tool, run, scenario_path, stderr, temp_dir};

/// A renderer, or None (with a printed skip) when this machine has no GPU adapter and
/// skips are allowed; any other renderer error fails the test.
pub fn renderer(w: u32, h: u32) -> Option<Renderer> {
    match Renderer::new(w, h, &Style::default()) {
        Ok(r) => Some(r),
        Err(Error::NoAdapter { .. }) => {
            missing_tool(
                "a GPU adapter",
                "apt-get install -y mesa-vulkan-drivers",
                "no wgpu adapter, Vulkan or GL",
            );
            None
        }
        Err(e) => panic!("{e}"),
    }
}

struct Image {
    w: u32,
    rgba: Vec<u8>,
}

impl Image {
    fn px(&self, x: f32, y: f32) -> [u8; 3] {
        let (x, y) = (x.floor() as u32, y.floor() as u32);
        let o = ((y * self.w + x) * 4) as usize;
        [self.rgba[o], self.rgba[o + 1], self.rgba[o + 2]]
    }
}

fn hex(c: u32) -> [u8; 3] {
    [(c >> 16) as u8, (c >> 8) as u8, c as u8]
}

fn near(a: [u8; 3], b: [u8; 3], tol: i32) -> bool {
    a.iter()
        .zip(b)
        .all(|(&x, y)| (x as i32 - y as i32).abs() <= tol)
}

fn draw_with(
    r: &mut Renderer,
    frame: &Frame,
    view: &View,
    trails: &Trails,
    layers: LayerSet,
) -> Image {
    let mut s = Scene::default();
    let hud = HudInfo {
        scenario: "test",
        frame: 0,
        last_frame: 0,
    };
    scene::build(
        &scene::Inputs {
            frame,
            view,
            trails,
            outlines: &scene::Outlines::default(),
            layers,
            style: &Style::default(),
            atlas: &r.atlas,
            hud: &hud,
        },
        &mut s,
    );
    Image {
        w: view.width,
        rgba: r.render_rgba(&s).expect("renders"),
    }
}

fn draw(r: &mut Renderer, frame: &Frame, view: &View, layers: LayerSet) -> Image {
    draw_with(r, frame, view, &Trails::default(), layers)
}

/// delta_obstacle at frame `k` (30 fps), with the camera and trails `render` would use.
fn shipped_frame(k: usize, w: u32, h: u32) -> (Frame, View, Trails) {
    let s = load_with("delta_obstacle", &[]);
    let mut sim = Sim::new(&s.sim);
    let mut trails = Trails::new(s.render.trail, s.render.fps);
    for step in s.schedule().steps().take(k + 1) {
        sim.run_to(step);
        trails.push(&sim.frame());
    }
    let f = sim.frame();
    let plan = camera::plan(&s.render.camera, &s.extent(), w, h, || {
        unreachable!("follow camera")
    });
    let v = plan.view(&f, w, h);
    (f, v, trails)
}

#[test]
fn each_robot_colour_is_where_its_telemetry_puts_it() {
    let Some(mut r) = renderer(320, 180) else {
        return;
    };
    // t = 12 s: formed, before the obstacle; robots 0.5 m ≈ 12 px apart.
    let (f, v, _) = shipped_frame(360, 320, 180);
    let only_robots = LayerSet::only(Layer::Robots);
    let img = draw(&mut r, &f, &v, only_robots);
    for (i, rb) in f.robots.iter().enumerate() {
        let [x, y] = v.to_px(rb.x, rb.y).to_array();
        // Just behind the centre, clear of the heading arrow.
        let (bx, by) = (
            x - 1.5 * rb.theta.cos() as f32,
            y + 1.5 * rb.theta.sin() as f32,
        );
        let got = img.px(bx, by);
        assert!(
            near(got, hex(ROBOT_HEX[i]), 6),
            "robot {} at ({x}, {y}): {got:?}",
            i + 1
        );
    }
    // Mirrored in y (as a flipped axis would put them), the colours are not there.
    let mirrored = f.robots.iter().enumerate().filter(|(i, rb)| {
        let [x, y] = v.to_px(rb.x, rb.y).to_array();
        let y2 = 180.0 - y;
        (y2 - y).abs() > 6.0 && near(img.px(x, y2), hex(ROBOT_HEX[*i]), 6)
    });
    assert_eq!(mirrored.count(), 0);
    // Far from every robot: background, no robot colour.
    let bg = img.px(5.0, 5.0);
    assert!(ROBOT_HEX.iter().all(|&c| !near(bg, hex(c), 20)), "{bg:?}");
}

#[test]
fn obstacle_fill_at_its_centre_and_layers_switch_off() {
    let Some(mut r) = renderer(320, 180) else {
        return;
    };
    let (f, v, trails) = shipped_frame(520, 320, 180); // t ≈ 17.3 s: robots around the disc
    let o = f.obstacles[0].as_disc().expect("delta_obstacle has a disc");
    let [ox, oy] = v.to_px(o.center.x, o.center.y).to_array();
    let fill = [57u8, 65, 84]; // Style::obstacle_fill, #394154
    let obstacles_only = LayerSet::only(Layer::Obstacles);
    let img = draw(&mut r, &f, &v, obstacles_only);
    assert!(near(img.px(ox, oy), fill, 3), "{:?}", img.px(ox, oy));
    // All layers: the robots are drawn; without the robots layer their pixels go.
    let all = draw_with(&mut r, &f, &v, &trails, LayerSet::ALL);
    let no_robots = draw_with(
        &mut r,
        &f,
        &v,
        &trails,
        LayerSet::ALL.without(Layer::Robots),
    );
    let mut changed = 0;
    for (i, rb) in f.robots.iter().enumerate() {
        let [x, y] = v.to_px(rb.x, rb.y).to_array();
        let (bx, by) = (
            x - 1.5 * rb.theta.cos() as f32,
            y + 1.5 * rb.theta.sin() as f32,
        );
        if near(all.px(bx, by), hex(ROBOT_HEX[i]), 8) {
            assert!(
                !near(no_robots.px(bx, by), hex(ROBOT_HEX[i]), 8),
                "robot {} still drawn",
                i + 1
            );
            changed += 1;
        }
    }
    assert!(changed >= 3, "robots visible in the full frame: {changed}");
    // Without the obstacles layer the disc's centre shows no fill.
    let no_obstacles = draw(&mut r, &f, &v, obstacles_only.without(Layer::Obstacles));
    assert!(!near(no_obstacles.px(ox, oy), fill, 3));
    // Every layer leaves pixels of its own: dropping any one changes the frame (robot 1
    // touching something and robot 2 crashed, so that the contacts layer draws).
    let mut marked = f.clone();
    marked.robots[0].contact.robot = true;
    marked.robots[1].crashed = true;
    let all = draw_with(&mut r, &marked, &v, &trails, LayerSet::ALL);
    for layer in Layer::ALL {
        let name = layer.name();
        let without = draw_with(&mut r, &marked, &v, &trails, LayerSet::ALL.without(layer));
        let changed = without
            .rgba
            .iter()
            .zip(&all.rgba)
            .filter(|(a, b)| a != b)
            .count();
        assert!(changed > 0, "dropping layer {name} changed nothing");
    }
}

#[test]
fn heading_arrows_point_the_way_theta_says() {
    let Some(mut r) = renderer(200, 120) else {
        return;
    };
    let robot = |x: f64, theta: f64| RobotFrame {
        x,
        y: 0.0,
        theta,
        v: 1.0,
        w: 0.0,
        mode: Mode::Form,
        theta_c: 0.0,
        v_c: 1.0,
        ref_x: 0.0,
        ref_y: 0.0,
        slot: [x, 0.0],
        target: [x, 0.0],
        sensing: false,
        clearance: f64::INFINITY,
        aim: None,
        contact: Default::default(),
        crashed: false,
        separating: false,
        failed: false,
    };
    // Robot 1 heads up (+y), robot 2 heads right (+x); 20 px bodies.
    let f = Frame {
        t: 0.0,
        step: 0,
        robots: vec![robot(-0.25, std::f64::consts::FRAC_PI_2), robot(0.25, 0.0)],
        edges: vec![],
        crossings: vec![],
        obstacles: Vec::new().into(),
        formation_error: 0.0,
        travel_heading: 0.0,
        sensor_range: 1.5,
        sensor_half_fov: std::f64::consts::FRAC_PI_2,
        standoff: 0.5,
        body_radius: 0.1,
    };
    let v = View {
        center: DVec2::new(0.0, 0.0),
        scale: 200.0,
        width: 200,
        height: 120,
    };
    let img = draw(&mut r, &f, &v, LayerSet::only(Layer::Robots));
    // The arrow is dark over the bright body (all channels well below the body's).
    let dark = |p: [u8; 3]| p.iter().all(|&c| c < 100);
    let body = |i: usize| hex(ROBOT_HEX[i]);
    let [x1, y1] = v.to_px(-0.25, 0.0).to_array();
    // Up the image (smaller pixel y) is the arrow; below the centre is body colour.
    assert!(dark(img.px(x1, y1 - 10.0)), "{:?}", img.px(x1, y1 - 10.0));
    assert!(
        near(img.px(x1, y1 + 10.0), body(0), 6),
        "{:?}",
        img.px(x1, y1 + 10.0)
    );
    assert!(near(img.px(x1 + 10.0, y1), body(0), 6));
    let [x2, y2] = v.to_px(0.25, 0.0).to_array();
    assert!(dark(img.px(x2 + 10.0, y2)), "{:?}", img.px(x2 + 10.0, y2));
    assert!(near(img.px(x2 - 10.0, y2), body(1), 6));
    assert!(near(img.px(x2, y2 - 10.0), body(1), 6));
}

fn decode(path: &std::path::Path) -> (u32, u32, Vec<u8>) {
    let img = formation_sim::output::png_file::read_png(path).unwrap();
    (img.width, img.height, img.data)
}

#[test]
fn render_command_end_to_end() {
    if renderer(16, 16).is_none() {
        return;
    }
    let dir = temp_dir("render-e2e");
    let path = dir.join("short.toml");
    std::fs::write(
        &path,
        crate::common::toml_with("delta_obstacle", &[("sim", "duration", 2.0.into())]),
    )
    .unwrap();
    let args = |out: &str| {
        vec![
            "render".to_string(),
            path.to_str().unwrap().to_string(),
            "--out".into(),
            dir.join(out).to_str().unwrap().to_string(),
            "--width".into(),
            "320".into(),
            "--height".into(),
            "180".into(),
            "--fps".into(),
            "10".into(),
        ]
    };
    // One device, then two taking alternate frames (the default on a software
    // adapter): the frames must not depend on it.
    let with_lanes = |out: &str, lanes: &str| {
        crate::common::bin()
            .args(args(out))
            .env("FORMATION_SIM_LANES", lanes)
            .output()
            .expect("runs")
    };
    let o = with_lanes("a", "1");
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("Wrote 21 frames (320x180)"),
        "{}",
        stderr(&o)
    );
    let frames = dir.join("a/frames");
    let mut names: Vec<String> = std::fs::read_dir(&frames)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names.len(), 21, "2 s at 10 fps, both ends included");
    assert_eq!(names[0], "frame_000000.png");
    assert_eq!(names[20], "frame_000020.png");
    let (w, h, px) = decode(&frames.join(&names[5]));
    assert_eq!((w, h), (320, 180));
    assert!(px.chunks(3).any(|p| p != &px[..3]), "frame is blank");
    assert!(dir.join("a/summary.json").exists() && dir.join("a/telemetry.csv").exists());
    // Same scenario, same adapter: identical bytes, with one device or two.
    let o = with_lanes("b", "2");
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    for n in &names {
        let (x, y) = (
            std::fs::read(frames.join(n)).unwrap(),
            std::fs::read(dir.join("b/frames").join(n)).unwrap(),
        );
        assert!(x == y, "{n} differs between one device and two");
    }
    // --frames renders only part of the run.
    let mut c: Vec<String> = args("c");
    c.extend(["--frames".into(), "5..8".into()]);
    let o = run(&c.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let got: Vec<_> = std::fs::read_dir(dir.join("c/frames")).unwrap().collect();
    assert_eq!(got.len(), 3);
    // The same frame with and without the frames before it in the range: identical
    // (trails come from the simulation, not from what was rendered).
    let x = std::fs::read(frames.join("frame_000006.png")).unwrap();
    let y = std::fs::read(dir.join("c/frames/frame_000006.png")).unwrap();
    assert!(x == y, "frame 6 depends on --frames");
}

#[test]
fn render_rejects_bad_input_without_writing() {
    let dir = temp_dir("render-bad");
    let out = dir.join("out");
    let scn = scenario_path("delta");
    for args in [
        vec!["--width", "0"],
        vec!["--frames", "10..5"],
        vec!["--frames", "0..99999"],
        vec!["--fps", "-3"],
    ] {
        let mut all = vec![
            "render",
            scn.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ];
        all.extend(args.iter().copied());
        let o = run(&all);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(!out.exists(), "{args:?} created the output directory");
    }
}

/// A sink that keeps more frames than it declares gets an error, never a hang: the
/// renderer cannot reuse a staging buffer it still holds.
#[test]
fn a_sink_keeping_undeclared_frames_is_an_error_not_a_hang() {
    use formation_sim::paint::{paint_scenario, FrameRange, FrameSink};
    use formation_sim::render::FramePixels;
    struct Hoarder(Vec<FramePixels>);
    impl FrameSink for Hoarder {
        fn accept(&mut self, f: &FramePixels) -> formation_sim::Result<()> {
            self.0.push(f.clone());
            Ok(())
        }
    }
    let Some(mut r) = renderer(64, 36) else {
        return;
    };
    let mut s = load_with("delta", &[("sim", "duration", 2.0.into())]);
    (s.render.width, s.render.height) = (64, 36);
    let range = FrameRange { start: 0, end: 61 };
    let mut hoarder = Hoarder(Vec::new());
    let Err(err) = paint_scenario(&s, &mut r, range, vec![&mut hoarder], &mut []) else {
        panic!("keeping every frame cannot work with a bounded ring");
    };
    assert!(
        err.to_string().contains("more than the 0 they declared"),
        "{err}"
    );
}

#[test]
fn side_by_side_panels_match_single_renders_pixel_for_pixel() {
    if renderer(16, 16).is_none() {
        return;
    }
    let dir = temp_dir("render-beside");
    let pair = crate::common::repo().join("scenarios/compare_leader_failure");
    let (a, b) = (pair.join("savkin.toml"), pair.join("leader_follower.toml"));
    let run = |args: &[&str]| {
        let o = crate::common::bin().args(args).output().expect("runs");
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        stderr(&o)
    };
    let out = dir.join("pair");
    // 640 × 200: two panels of 320 × 188 under a 12 px label strip, 3 s at 10 fps.
    let said = run(&[
        "render",
        a.to_str().unwrap(),
        "--beside",
        b.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--width",
        "640",
        "--height",
        "200",
        "--fps",
        "10",
        "--frames",
        "..31",
    ]);
    assert!(
        said.contains("Wrote 31 frames (640x200, 2 panels side by side)"),
        "{said}"
    );
    for (i, scn) in [a, b].iter().enumerate() {
        let alone = dir.join(format!("alone{i}"));
        run(&[
            "render",
            scn.to_str().unwrap(),
            "--out",
            alone.to_str().unwrap(),
            "--width",
            "320",
            "--height",
            "188",
            "--fps",
            "10",
            "--frames",
            "..31",
        ]);
        for k in [0, 15, 30] {
            let name = format!("frame_{k:06}.png");
            let whole =
                formation_sim::output::png_file::read_png(&out.join("frames").join(&name)).unwrap();
            let single =
                formation_sim::output::png_file::read_png(&alone.join("frames").join(&name))
                    .unwrap();
            let x0 = 320 * i;
            for y in 0..188usize {
                let row = &whole.data[((y + 12) * 640 + x0) * 3..][..320 * 3];
                let want = &single.data[y * 320 * 3..][..320 * 3];
                assert!(row == want, "panel {} frame {k}: row {y} differs", i + 1);
            }
        }
    }
}
