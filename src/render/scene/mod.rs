//! Scene building: a [`Frame`] + style + view → what one frame draws, back to front, as
//! instance arrays. Pure CPU code, unit-tested without a GPU. The scene says what is
//! drawn and which parts are static (the grid, the HUD panels and legend); how they are
//! drawn (cached textures, copies, fallbacks) is the renderer's business.

mod grid;
mod hud;
mod layers;
mod outlines;
mod trails;

pub use grid::MetreGrid;
pub use hud::{Hud, HudInfo, StaticLayer};
pub use outlines::{Outline, Outlines};
pub use trails::Trails;

use super::camera::View;
use super::primitives::{GlyphInstance, ShapeInstance};
use super::settings::{Layer, LayerSet};
use super::style::Style;
use super::text::Atlas;
use crate::frame::Frame;

/// Above this many robots the scene switches to level of detail.
pub(crate) const LOD_ROBOTS: usize = 2000;
/// Most communication edges drawn in level-of-detail mode.
pub(crate) const EDGE_BUDGET: usize = 20_000;

/// Everything one frame draws, back to front: the grid, the world's shapes and their
/// text (the axis labels), then the HUD.
///
/// Static, the same from frame to frame (a renderer may draw them once and reuse them):
/// the grid's pattern (the view only moves it) and the HUD's panels. Everything else
/// changes per frame.
#[derive(Clone, Debug, Default)]
pub struct Scene {
    /// The metre grid under everything, if drawn.
    pub grid: Option<MetreGrid>,
    /// The world layers' shapes, back to front.
    pub shapes: Vec<ShapeInstance>,
    /// Text over the shapes: the grid's axis labels.
    pub glyphs: Vec<GlyphInstance>,
    /// Over all of that: the HUD.
    pub hud: Hud,
    /// How many shapes each layer produced; see [`Scene::count`].
    pub counts: LayerCounts,
}

/// How many shapes each layer of a [`Scene`] produced (filled in by [`build`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LayerCounts([usize; Layer::ALL.len()]);

impl LayerCounts {
    /// How many shapes `layer` produced: the grid is no shapes, the HUD counts its
    /// panels' shapes.
    pub fn get(&self, layer: Layer) -> usize {
        self.0[layer as usize]
    }
}

impl Scene {
    /// How many shapes `layer` produced (see [`LayerCounts::get`]).
    pub fn count(&self, layer: Layer) -> usize {
        self.counts.get(layer)
    }

    fn clear(&mut self) {
        self.grid = None;
        self.shapes.clear();
        self.glyphs.clear();
        self.hud.clear();
        self.counts = LayerCounts::default();
    }
}

/// Everything [`build`] draws from.
pub struct Inputs<'a> {
    /// The snapshot drawn.
    pub frame: &'a Frame,
    /// World-to-pixel view of this frame.
    pub view: &'a View,
    /// Past robot positions, for the trails layer.
    pub trails: &'a Trails,
    /// The obstacle outlines computed so far in this run (kept across frames).
    pub outlines: &'a Outlines,
    /// The layers drawn.
    pub layers: LayerSet,
    /// Colours and widths.
    pub style: &'a Style,
    /// The glyph atlas the text is laid out with.
    pub atlas: &'a Atlas,
    /// The HUD's text besides what the frame carries.
    pub hud: &'a HudInfo<'a>,
}

/// Font sizes the atlas must hold for a frame height: HUD text, small labels.
pub(crate) fn font_sizes(height: u32) -> [f32; 2] {
    let hud = (height as f32 / 46.0).clamp(9.0, 30.0).round();
    let small = (hud * 0.8).round().max(8.0);
    [hud, small]
}

/// What every layer draws from: the inputs and the sizes derived from them.
#[derive(Clone, Copy)]
struct Ctx<'a> {
    frame: &'a Frame,
    view: &'a View,
    style: &'a Style,
    trails: &'a Trails,
    outlines: &'a Outlines,
    /// Widths scale with the frame (by `k`) so small goldens and big videos look alike.
    k: f32,
    /// Level of detail: robots are a few pixels across, or there are thousands.
    lod: bool,
    /// Robot body radius, px.
    body: f32,
    /// The layers drawn (the legend explains only what is drawn).
    layers: LayerSet,
}

impl<'a> Ctx<'a> {
    fn new(inp: &Inputs<'a>) -> Ctx<'a> {
        let (frame, view) = (inp.frame, inp.view);
        let k = (view.height as f32 / 720.0).max(0.35);
        let raw_body = (frame.body_radius * view.scale) as f32;
        // Level of detail: when robots are a few pixels across (or there are thousands),
        // draw each as one dot, sensor sectors only while they see something, no slots,
        // targets or arrows, and edges only while they stay under EDGE_BUDGET.
        let lod = raw_body < 2.5 || frame.robots.len() > LOD_ROBOTS;
        let body = if lod {
            raw_body.clamp(1.2, 3.0)
        } else {
            raw_body.max(3.0)
        };
        Ctx {
            frame,
            view,
            style: inp.style,
            trails: inp.trails,
            outlines: inp.outlines,
            k,
            lod,
            body,
            layers: inp.layers,
        }
    }
}

/// The layers drawn as shapes, back to front, each with what draws it.
type LayerFn = fn(&Ctx, &mut Vec<ShapeInstance>);
const SHAPE_LAYERS: [(Layer, LayerFn); 10] = [
    (Layer::Trails, trails::draw),
    (Layer::Edges, layers::edges),
    (Layer::Sensors, layers::sensors),
    (Layer::Obstacles, layers::obstacles),
    (Layer::Crossings, layers::crossings),
    (Layer::Slots, layers::slots),
    (Layer::Targets, layers::targets),
    (Layer::Aims, layers::aims),
    (Layer::Robots, layers::robots),
    (Layer::Contacts, layers::contacts),
];

/// Builds what one frame draws into `out` (cleared first).
pub fn build(inp: &Inputs, out: &mut Scene) {
    out.clear();
    let c = Ctx::new(inp);
    // Layer 0: the grid (its axis labels drawn with the text over the shapes).
    if inp.layers.contains(Layer::Grid) {
        // Axis labels stay clear of the HUD's status panel when it is drawn.
        let top = if inp.layers.contains(Layer::Hud) {
            hud::status_panel_bottom(inp.atlas)
        } else {
            0.0
        };
        out.grid = Some(grid::grid(&c, inp.atlas, top, &mut out.glyphs));
    }
    // Layers 1–7.
    for (layer, draw) in SHAPE_LAYERS {
        if inp.layers.contains(layer) {
            let start = out.shapes.len();
            draw(&c, &mut out.shapes);
            out.counts.0[layer as usize] = out.shapes.len() - start;
        }
    }
    // Layer 8: the HUD (its own instance lists).
    if inp.layers.contains(Layer::Hud) {
        hud::build(&c, inp.atlas, inp.hud, &mut out.hud);
    }
    out.counts.0[Layer::Hud as usize] = out.hud.panels.shapes.len();
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use crate::frame::{AvoidAim, Mode, RobotFrame};
    use crate::geometry::unit;
    use crate::obstacle::{Disc, Shape};
    use crate::render::primitives::Kind;
    use crate::render::settings::SensorFill;
    use glam::DVec2;

    fn robot(x: f64, y: f64, theta: f64, mode: Mode, sensing: bool) -> RobotFrame {
        RobotFrame {
            x,
            y,
            theta,
            v: 1.0,
            w: 0.0,
            mode,
            theta_c: 0.0,
            v_c: 1.0,
            ref_x: 0.0,
            ref_y: 0.0,
            slot: [x, y],
            target: [x + 1.5, y],
            sensing,
            clearance: 1.0,
            aim: None,
            contact: Default::default(),
            crashed: false,
            separating: false,
            failed: false,
        }
    }

    pub(crate) fn frame() -> Frame {
        Frame {
            t: 1.0,
            step: 100,
            robots: vec![
                robot(0.0, 0.0, 0.0, Mode::Form, false),
                RobotFrame {
                    aim: Some(AvoidAim {
                        phi: None,
                        phi_o: None,
                        delta_phi: 0.3,
                        target: [1.4, 1.9],
                    }),
                    ..robot(1.0, 0.5, std::f64::consts::FRAC_PI_2, Mode::Avoid, true)
                },
                robot(-1.0, -0.5, 0.0, Mode::Form, false),
            ],
            edges: vec![(0, 1), (0, 2)],
            crossings: vec![(1, [2.1, 0.6]), (1, [2.2, -0.4])],
            obstacles: vec![Shape::Disc(Disc {
                center: DVec2::new(3.0, 0.0),
                radius: 1.0,
            })]
            .into(),
            formation_error: 0.1,
            travel_heading: 0.0,
            sensor_range: 1.5,
            sensor_half_fov: std::f64::consts::FRAC_PI_2,
            standoff: 0.5,
            body_radius: 0.1,
        }
    }

    pub(crate) fn view() -> View {
        View {
            center: DVec2::new(0.0, 0.0),
            scale: 40.0,
            width: 640,
            height: 360,
        }
    }

    fn built(layers: LayerSet) -> Scene {
        built_with(layers, &Style::default())
    }

    fn built_with(layers: LayerSet, style: &Style) -> Scene {
        built_from(&frame(), layers, style)
    }

    /// `f` drawn with four samples of trail, as frame 3 of 10.
    fn built_from(f: &Frame, layers: LayerSet, style: &Style) -> Scene {
        let atlas = Atlas::new(&font_sizes(360)).unwrap();
        let mut trails = Trails::new(1.0, 10.0);
        for _ in 0..4 {
            trails.push(f);
        }
        let mut s = Scene::default();
        let hud = HudInfo {
            scenario: "test",
            frame: 3,
            last_frame: 10,
        };
        build(
            &Inputs {
                frame: f,
                view: &view(),
                trails: &trails,
                outlines: &Outlines::default(),
                layers,
                style,
                atlas: &atlas,
                hud: &hud,
            },
            &mut s,
        );
        s
    }

    #[test]
    fn huge_and_many_sided_obstacles_draw_only_what_is_on_screen() {
        // A wall 10^7 m long through the view and a 1024-gon of radius 3 m in it: the
        // obstacles layer stays a few thousand shapes (the wall's outline and dashes are
        // clipped to the view; the polygon is one chained outline).
        let mut f = frame();
        let ring: Vec<DVec2> = (0..1024)
            .map(|k| unit(std::f64::consts::TAU * k as f64 / 1024.0) * 3.0)
            .collect();
        f.obstacles = vec![
            Shape::Wall(crate::obstacle::Wall::new(
                vec![DVec2::new(-5e6, 2.0), DVec2::new(5e6, 2.0)],
                0.4,
            )),
            Shape::Polygon(crate::obstacle::Polygon::new(ring)),
        ]
        .into();
        let s = built_from(&f, LayerSet::only(Layer::Obstacles), &Style::default());
        let n = s.count(Layer::Obstacles);
        // 1022 fill triangles + 1024 outline strokes + the dashes (one per outline
        // segment they cover) + the wall's few; not the 10^5 a wall this long would
        // cost unclipped.
        assert!(n > 2046 && n < 6000, "{n} obstacle shapes");
    }

    #[test]
    fn instance_counts_per_layer() {
        let s = built(LayerSet::ALL);
        assert_eq!(
            s.count(Layer::Trails),
            3 * 3,
            "trails: 3 robots × (4 samples − 1) segments"
        );
        assert_eq!(s.count(Layer::Edges), 2, "one capsule per edge");
        assert_eq!(
            s.count(Layer::Sensors),
            4,
            "an arc per robot, and robot 2's sector, filled: it senses"
        );
        assert_eq!(
            s.count(Layer::Obstacles),
            3,
            "fill, outline and clearance ring"
        );
        assert_eq!(s.count(Layer::Slots), 3, "one slot ring per robot");
        assert_eq!(s.count(Layer::Targets), 6, "two strokes per target cross");
        assert_eq!(
            s.count(Layer::Aims),
            5,
            "robot 2 avoids: a ray and four strokes"
        );
        assert_eq!(
            s.count(Layer::Crossings),
            4,
            "two crossings, a rim and a dot each"
        );
        assert_eq!(
            s.count(Layer::Robots),
            9,
            "outline, body and arrow per robot"
        );
        assert_eq!(s.count(Layer::Grid), 0, "the grid is not among the shapes");
        assert!(s.grid.is_some(), "the grid is a layer of its own");
        assert!(s.count(Layer::Hud) > 5);
        assert_eq!(
            Layer::ALL[..Layer::ALL.len() - 1]
                .iter()
                .map(|&l| s.count(l))
                .sum::<usize>(),
            s.shapes.len()
        );
        assert_eq!(s.count(Layer::Hud), s.hud.panels.shapes.len());
        assert_eq!(s.hud.visible.len(), 2, "the status panel and the legend");
        assert!(!s.glyphs.is_empty());
    }

    #[test]
    fn the_hud_panels_are_static_and_the_status_text_is_not() {
        let atlas = Atlas::new(&font_sizes(360)).unwrap();
        let at = |t: f64, k: usize| {
            let f = Frame { t, ..frame() };
            let hud = HudInfo {
                scenario: "test",
                frame: k,
                last_frame: 10,
            };
            let mut s = Scene::default();
            let inputs = Inputs {
                frame: &f,
                view: &view(),
                trails: &Trails::default(),
                outlines: &Outlines::default(),
                layers: LayerSet::ALL,
                style: &Style::default(),
                atlas: &atlas,
                hud: &hud,
            };
            build(&inputs, &mut s);
            s.hud
        };
        let (a, b) = (at(1.0, 3), at(2.5, 7));
        assert_eq!(a.panels, b.panels);
        assert!(
            !a.panels.glyphs.is_empty(),
            "the legend's labels are static"
        );
        assert_ne!(a.glyphs, b.glyphs, "the status text changes");
        // The status panel shows as wide as its text, within its static panel.
        let status = a.panels.shapes[0].bbox;
        let shown = a.visible[0];
        assert!(shown[0] >= status[0] && shown[2] <= status[2] && shown[2] > shown[0]);
    }

    #[test]
    fn switching_a_layer_off_removes_only_its_instances() {
        let all = built(LayerSet::ALL);
        let no_edges = built(LayerSet::ALL.without(Layer::Edges));
        assert_eq!(no_edges.count(Layer::Edges), 0);
        assert_eq!(no_edges.shapes.len(), all.shapes.len() - 2);
        let no_hud = built(LayerSet::ALL.without(Layer::Hud).without(Layer::Grid));
        assert!(
            no_hud.glyphs.is_empty(),
            "HUD and axis labels are the only text"
        );
    }

    #[test]
    fn sensor_sector_points_along_the_heading_with_y_up() {
        let s = built(LayerSet::only(Layer::Sensors));
        let sectors: Vec<&ShapeInstance> = s
            .shapes
            .iter()
            .filter(|i| i.kind() == Kind::Sector)
            .collect();
        // Robot 1 (idle): its arc only; robot 2 (sensing): the filled sector, then its arc.
        let (arc1, fill2, arc2) = (sectors[0], sectors[1], sectors[2]);
        // Robot 2 heads +y (world), i.e. up the image: direction (0, −1) in pixels.
        for s in [fill2, arc2] {
            assert!(s.q[0].abs() < 1e-6 && (s.q[1] + 1.0).abs() < 1e-6);
        }
        // Half-angle 90°: cos = 0, sin = 1.
        assert!(arc1.q[2].abs() < 1e-6 && (arc1.q[3] - 1.0).abs() < 1e-6);
        // The arcs end at r_s in pixels; the fill runs from the centre to the arc.
        assert_eq!((arc1.p[3], arc2.p[3]), (60.0, 60.0));
        assert!(arc1.p[2] > 55.0, "an idle sensor is drawn as a thin arc");
        assert_eq!((fill2.p[2], fill2.p[3]), (0.0, arc2.p[2]));
        // The sensing robot's arc is brighter.
        assert!(arc2.color[3] > arc1.color[3]);
    }

    #[test]
    fn always_filled_sectors_on_request() {
        let st = Style {
            sensor_fill: SensorFill::Always,
            ..Style::default()
        };
        let s = built_with(LayerSet::only(Layer::Sensors), &st);
        let fills: Vec<&ShapeInstance> = s.shapes.iter().filter(|i| i.p[2] == 0.0).collect();
        assert_eq!(fills.len(), 3, "every robot's sector is filled");
        assert!(
            fills[1].color[3] > fills[0].color[3],
            "brighter while sensing"
        );
    }

    #[test]
    fn avoid_mode_gets_the_avoid_outline() {
        let s = built(LayerSet::only(Layer::Robots));
        let st = Style::default();
        let rings: Vec<&ShapeInstance> = s
            .shapes
            .iter()
            .filter(|i| i.kind() == Kind::Ring || i.kind() == Kind::SmallRing)
            .collect();
        assert_eq!(rings.len(), 1, "only robot 2 is in AVOID");
        assert_eq!(rings[0].color, st.avoid_outline);
        assert_eq!(
            [rings[0].p[0], rings[0].p[1]],
            view().to_px(1.0, 0.5).to_array()
        );
    }

    #[test]
    fn arrow_tip_is_ahead_of_the_body_centre() {
        let s = built(LayerSet::only(Layer::Robots));
        let tris: Vec<&ShapeInstance> = s
            .shapes
            .iter()
            .filter(|i| i.kind() == Kind::Triangle)
            .collect();
        let c0 = view().to_px(0.0, 0.0);
        assert!(tris[0].p[0] > c0.x, "robot 1 heads +x: tip to the right");
        let c1 = view().to_px(1.0, 0.5);
        assert!(
            tris[1].p[1] < c1.y,
            "robot 2 heads +y: tip above (smaller pixel y)"
        );
    }

    #[test]
    fn thousands_of_robots_switch_to_level_of_detail() {
        let mut f = frame();
        let one = f.robots[0];
        f.robots = (0..3000)
            .map(|k| RobotFrame {
                x: (k % 60) as f64 * 0.2,
                y: (k / 60) as f64 * 0.2,
                sensing: k == 7,
                ..one
            })
            .collect();
        f.edges = (0..2999).map(|k| (k, k + 1)).collect();
        let atlas = Atlas::new(&font_sizes(360)).unwrap();
        let mut s = Scene::default();
        let hud = HudInfo {
            scenario: "swarm",
            frame: 0,
            last_frame: 0,
        };
        build(
            &Inputs {
                frame: &f,
                view: &view(),
                trails: &Trails::default(),
                outlines: &Outlines::default(),
                layers: LayerSet::ALL,
                style: &Style::default(),
                atlas: &atlas,
                hud: &hud,
            },
            &mut s,
        );
        assert_eq!(s.count(Layer::Robots), 3000, "one dot per robot");
        assert_eq!(
            s.count(Layer::Sensors),
            1,
            "only the sensing robot's sector"
        );
        assert_eq!(
            s.count(Layer::Slots) + s.count(Layer::Targets),
            0,
            "no slots or targets"
        );
        assert_eq!(
            s.count(Layer::Edges),
            2999,
            "edges within the budget are drawn"
        );
    }
}
