//! Golden images: reference frames of every shipped scenario, rendered through the same
//! path as `render` (320×180) and compared pixel by pixel.
//!
//! Tolerance, chosen by measurement (`compare::Tolerance::default()`: a pixel differs
//! when a channel differs by more than 6/255; at most 8 such pixels):
//!
//! - lavapipe (Vulkan) vs llvmpipe through GL (`WGPU_BACKEND=gl`), Mesa with LLVM 15,
//!   on the 2-core development machine, the references measured (17 of them then): 0–3
//!   pixels differ at all, by at most 1/255 (`compare --threshold 0`). Text is rasterised on
//!   the CPU, so it is identical everywhere.
//! - No hardware GPU was available to these sessions; SDF coverage is analytic, so a GPU
//!   differs by float rounding at anti-aliased edges (typically 1–2 levels), well
//!   under the threshold.
//! - What must fail (asserted below on delta_obstacle at t = 13.2 s, every layer in
//!   view): one robot moved by 2 px; a colour changed by 10/255 in one channel on one
//!   layer (the obstacle fill); any one layer dropped; the HUD text changed. Measured:
//!   robot moved 442 pixels over the threshold; fill +10 → 1839; layers dropped 104
//!   (targets) to 4639 (HUD); HUD formation error +1 mm → 34. The smallest (34) is
//!   four times the allowed 8, the adapters' largest (0) far below it.
//!
//! On failure each frame writes `<name>.new.png` and `<name>.diff.png` beside its
//! reference (git-ignored) and the test prints the command that accepts the new frames.

use std::path::PathBuf;

use formation_sim::compare::{self, Tolerance};
use formation_sim::frame::Frame;
use formation_sim::output::png_file::{encode_png, read_png, Rgb};
use formation_sim::paint::{FramePainter, FrameRange, FrameSink, PaintSpec};
use formation_sim::render::camera::View;
use formation_sim::render::settings::{Layer, LayerSet};
use formation_sim::render::style::{srgb, Style};
use formation_sim::render::FramePixels;
use formation_sim::scenario::{self, Scenario};
use formation_sim::stream::{FrameStream, Observer};

use crate::common::{repo, run, scenario_path, stderr, temp_dir};
use crate::render::renderer;

/// (scenario, t in seconds): forming, avoiding with lit sensors, re-formed.
pub const GOLDENS: [(&str, f64); 29] = [
    ("line", 0.5),
    ("line", 6.0),
    ("line", 40.0),
    ("delta", 0.5),
    ("delta", 6.0),
    ("delta", 40.0),
    ("delta_obstacle", 3.0),
    ("delta_obstacle", 13.2),
    ("delta_obstacle", 14.9),
    ("delta_obstacle", 40.0),
    ("line_obstacle_angle", 3.0),
    ("line_obstacle_angle", 22.0),
    ("line_obstacle_angle", 26.0),
    ("line_obstacle_angle", 45.0),
    ("delta_consensus", 0.5),
    ("delta_consensus", 6.0),
    ("delta_consensus", 30.0),
    ("polygon_obstacle", 3.0),
    ("polygon_obstacle", 13.5),
    ("polygon_obstacle", 40.0),
    ("corridor", 21.7),
    ("corridor", 23.0),
    ("corridor", 45.0),
    ("u_trap", 19.0),
    ("u_trap", 20.5),
    ("u_trap", 45.0),
    ("field", 5.0),
    ("field", 40.0),
    ("field", 85.0),
];

pub const WIDTH: u32 = 320;
pub const HEIGHT: u32 = 180;

fn reference(name: &str, t: f64) -> PathBuf {
    repo()
        .join("tests/golden")
        .join(format!("{name}_t{t:.1}.png"))
}

fn sibling(path: &std::path::Path, ext: &str) -> PathBuf {
    path.with_extension(ext)
}

fn shipped(name: &str) -> Scenario {
    let mut s = scenario::load(&scenario_path(name)).expect("shipped scenario");
    s.render.width = WIDTH;
    s.render.height = HEIGHT;
    s
}

/// Keeps the last frame it is given.
struct Capture(Option<Rgb>);

impl FrameSink for Capture {
    fn accept(&mut self, f: &FramePixels) -> formation_sim::Result<()> {
        let mut data = Vec::new();
        f.unpad_rgb(&mut data);
        self.0 = Some(Rgb {
            width: f.pad.width,
            height: f.pad.height,
            data,
        });
        Ok(())
    }
}

/// The painter `render` uses, observing through the same `FramePainter::observe`, with
/// each drawn frame changed by `tweak` (given the view of the unchanged frame).
struct Tweaked<'p, 'a, F> {
    painter: &'p mut FramePainter<'a>,
    tweak: F,
}

impl<F: FnMut(&mut Frame, &View)> Observer for Tweaked<'_, '_, F> {
    fn frame(&mut self, k: usize, frame: &Frame) -> formation_sim::Result<()> {
        self.painter.observe(k, frame, Some(&mut self.tweak))
    }
}

/// Renders frame t of `scn` exactly as `render` would, in `style`, with each frame
/// changed by `tweak` first. None only when the GPU tests are skipped (said so on
/// stderr); a t outside the run is an error.
fn render_at(
    scn: &Scenario,
    t: f64,
    style: &Style,
    tweak: impl FnMut(&mut Frame, &View),
) -> Option<Rgb> {
    let mut r = renderer(WIDTH, HEIGHT)?;
    let k = (t * scn.render.fps).round() as usize;
    let count = scn.schedule().len();
    assert!(
        k < count,
        "golden t = {t} s of {} is frame {k}, past the run's {count} frames",
        scn.name
    );
    let range = FrameRange {
        start: k,
        end: k + 1,
    };
    let spec = PaintSpec::for_scenario(scn, range)
        .expect("camera plan")
        .restyled(style);
    let mut capture = Capture(None);
    let mut painter = FramePainter::new(&mut r, spec, vec![&mut capture]).unwrap();
    let mut tweaked = Tweaked {
        painter: &mut painter,
        tweak,
    };
    FrameStream::new(&scn.sim, scn.schedule())
        .run(&mut [&mut tweaked])
        .expect("renders");
    assert_eq!(painter.finish().expect("renders"), 1, "one frame drawn");
    Some(capture.0.expect("the drawn frame reached the sink"))
}

fn update_requested() -> bool {
    match std::env::var("UPDATE_GOLDEN").as_deref() {
        Err(_) | Ok("") | Ok("0") => false,
        Ok("1") => true,
        Ok(v) => panic!("UPDATE_GOLDEN must be 1 (accept new references) or 0 (got {v:?})"),
    }
}

#[test]
fn golden_frames_match_their_references() {
    let update = update_requested();
    let tol = Tolerance::default();
    let mut failures = Vec::new();
    for (name, t) in GOLDENS {
        let Some(got) = render_at(&shipped(name), t, &Style::default(), |_, _| {}) else {
            return;
        };
        let path = reference(name, t);
        let new = sibling(&path, "new.png");
        if update {
            std::fs::write(&path, encode_png(&got).unwrap()).unwrap();
            let _ = std::fs::remove_file(&new);
            let _ = std::fs::remove_file(sibling(&path, "diff.png"));
            continue;
        }
        if !path.exists() {
            std::fs::write(&new, encode_png(&got).unwrap()).unwrap();
            failures.push(format!(
                "{}: no reference (wrote {})",
                path.display(),
                new.display()
            ));
            continue;
        }
        let want = read_png(&path).unwrap();
        let c = compare::compare(&want, &got, tol.threshold).unwrap();
        if !c.within(&tol) {
            std::fs::write(&new, encode_png(&got).unwrap()).unwrap();
            let diff = sibling(&path, "diff.png");
            std::fs::write(
                &diff,
                encode_png(&compare::diff_image(&want, &got, tol.threshold)).unwrap(),
            )
            .unwrap();
            failures.push(format!(
                "{}: {} pixels differ by more than {} (max {}); see {} and {}",
                path.display(),
                c.differing,
                tol.threshold,
                c.max_diff,
                new.display(),
                diff.display()
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "golden frames changed:\n  {}\nIf the change is intended, accept the new frames with\n  UPDATE_GOLDEN=1 cargo test --test it golden\nand commit tests/golden/.",
        failures.join("\n  ")
    );
}

/// The reference the mutation tests use: every layer is in view at t = 13.2 s.
fn mutation_reference() -> Rgb {
    let path = reference("delta_obstacle", 13.2);
    read_png(&path).unwrap_or_else(|e| panic!("{e}: run the golden test first"))
}

fn rejected(what: &str, got: &Rgb) -> usize {
    let tol = Tolerance::default();
    let c = compare::compare(&mutation_reference(), got, tol.threshold).unwrap();
    eprintln!(
        "mutation '{what}': {} pixels differ (max {})",
        c.differing, c.max_diff
    );
    assert!(
        !c.within(&tol),
        "mutation '{what}' passed the golden comparison: {c:?}"
    );
    c.differing
}

#[test]
fn the_unmutated_frame_passes() {
    let Some(got) = render_at(
        &shipped("delta_obstacle"),
        13.2,
        &Style::default(),
        |_, _| {},
    ) else {
        return;
    };
    let c = compare::compare(&mutation_reference(), &got, Tolerance::default().threshold).unwrap();
    assert!(c.within(&Tolerance::default()), "{c:?}");
}

#[test]
fn a_robot_moved_by_two_pixels_is_caught() {
    let move_robot = |f: &mut Frame, v: &View| f.robots[0].x += 2.0 / v.scale;
    let Some(got) = render_at(
        &shipped("delta_obstacle"),
        13.2,
        &Style::default(),
        move_robot,
    ) else {
        return;
    };
    rejected("robot 1 moved 2 px", &got);
}

#[test]
fn a_colour_changed_by_ten_levels_on_one_layer_is_caught() {
    // Obstacle fill #394154 → #434154: red channel +10/255.
    let style = Style {
        obstacle_fill: srgb(0x434154, 1.0),
        ..Style::default()
    };
    let Some(got) = render_at(&shipped("delta_obstacle"), 13.2, &style, |_, _| {}) else {
        return;
    };
    rejected("obstacle fill red +10", &got);
}

#[test]
fn any_one_layer_dropped_is_caught() {
    // The reference frame has no contact: the contacts layer is checked on a frame with
    // one body in contact and one crashed robot, against itself with the layer.
    let mark = |f: &mut Frame, _: &View| {
        f.robots[0].contact.obstacle = true;
        f.robots[4].crashed = true;
    };
    let with = |layers: LayerSet| {
        let mut s = shipped("delta_obstacle");
        s.render.layers = layers;
        render_at(&s, 13.2, &Style::default(), mark)
    };
    let (Some(all), Some(without)) = (
        with(LayerSet::ALL),
        with(LayerSet::ALL.without(Layer::Contacts)),
    ) else {
        return;
    };
    let tol = Tolerance::default();
    let c = compare::compare(&all, &without, tol.threshold).unwrap();
    assert!(
        !c.within(&tol),
        "dropping the contacts layer was not caught: {c:?}"
    );
    for layer in Layer::ALL.into_iter().filter(|&l| l != Layer::Contacts) {
        let mut s = shipped("delta_obstacle");
        s.render.layers = LayerSet::ALL.without(layer);
        let Some(got) = render_at(&s, 13.2, &Style::default(), |_, _| {}) else {
            return;
        };
        rejected(&format!("layer {} dropped", layer.name()), &got);
    }
}

#[test]
fn changed_hud_text_is_caught() {
    // The HUD prints the formation error to the millimetre: 1 mm more changes a digit.
    let bump = |f: &mut Frame, _: &View| f.formation_error += 0.001;
    let Some(got) = render_at(&shipped("delta_obstacle"), 13.2, &Style::default(), bump) else {
        return;
    };
    rejected("HUD formation error +1 mm", &got);
}

#[test]
fn compare_command_exit_codes_and_diff_image() {
    let dir = temp_dir("golden-compare");
    let a = reference("delta_obstacle", 13.2);
    let b = reference("delta_obstacle", 14.9);
    let diff = dir.join("d.png");
    let o = run(&["compare", a.to_str().unwrap(), a.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).starts_with("0 of 57600 pixels differ"));
    let o = run(&[
        "compare",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--diff",
        diff.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let d = read_png(&diff).unwrap();
    assert_eq!((d.width, d.height), (WIDTH, HEIGHT));
    assert!(
        d.data.chunks(3).any(|p| p == [255, 32, 48]),
        "no highlighted pixel"
    );
    let junk = dir.join("junk.png");
    std::fs::write(&junk, b"not a png").unwrap();
    let o = run(&["compare", a.to_str().unwrap(), junk.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("junk.png: cannot read the PNG"),
        "{}",
        stderr(&o)
    );
}
