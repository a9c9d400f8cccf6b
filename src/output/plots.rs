//! The paper's figures as PNG plots (plotters, bitmap backend, the embedded font):
//! headings θ_i(t) (review Fig. 10), consensus variables against the talk index k
//! (Figs. 11–14), relative positions against their targets (Figs. 17–18), formation
//! error and obstacle clearance against time, and the trajectories (Fig. 16 style).

use std::path::{Path, PathBuf};

use plotters::prelude::*;

use crate::error::{Error, Result};
use crate::frame::Frame;
use crate::output::dir::write_atomic;
use crate::render::style::ROBOT_HEX;
use crate::render::text::FONT_BYTES;
use crate::sim::formation::TravelFrame;
use crate::sim::{SimConfig, TravelMode};
use crate::stream::Observer;

/// Plots draw at most this many robots (legends beyond it are unreadable).
pub const MAX_PLOTTED: usize = 12;

/// Default plot size, px.
pub const DEFAULT_SIZE: (u32, u32) = (1200, 700);

fn colour(i: usize) -> RGBColor {
    let h = ROBOT_HEX[i % ROBOT_HEX.len()];
    RGBColor((h >> 16) as u8, (h >> 8) as u8, h as u8)
}

fn plot_err<E: std::fmt::Debug>(what: &str) -> impl Fn(E) -> Error + '_ {
    move |e| Error::Runtime(format!("drawing the {what} plot: {e:?}"))
}

/// Everything the figures need, recorded from one run as an observer of its frame
/// stream: frame samples for the time plots, talk samples for the consensus plots.
pub struct Series {
    /// Robots recorded (the first [`MAX_PLOTTED`]).
    n: usize,
    /// Clearances beyond this (2 r_s) are left out: only the near field is of interest.
    near: f64,
    /// The step of the last frame sample (frames may repeat a step).
    last_step: Option<u64>,
    /// Frame-rate samples: t and per-robot values.
    t: Vec<f64>,
    theta: Vec<Vec<f64>>,
    x: Vec<Vec<f64>>,
    y: Vec<Vec<f64>>,
    clearance: Vec<Vec<f64>>,
    error: Vec<f64>,
    /// The heading of the formation's frame of travel at the last frame sample.
    travel_heading: f64,
    /// Talk samples k = 0, 1, …: consensus variables.
    k: Vec<f64>,
    theta_c: Vec<Vec<f64>>,
    v_c: Vec<Vec<f64>>,
    ref_x: Vec<Vec<f64>>,
    ref_y: Vec<Vec<f64>>,
}

impl Series {
    pub fn new(cfg: &SimConfig) -> Series {
        let n = cfg.robot_count().min(MAX_PLOTTED);
        let empty = || vec![Vec::new(); n];
        Series {
            n,
            near: 2.0 * cfg.sensor.range,
            last_step: None,
            t: Vec::new(),
            theta: empty(),
            x: empty(),
            y: empty(),
            clearance: empty(),
            error: Vec::new(),
            travel_heading: 0.0,
            k: Vec::new(),
            theta_c: empty(),
            v_c: empty(),
            ref_x: empty(),
            ref_y: empty(),
        }
    }
}

impl Observer for Series {
    fn wants_talks(&self) -> bool {
        true
    }

    fn talk(&mut self, talk: u64, f: &Frame) -> Result<()> {
        self.k.push(talk as f64);
        for (i, r) in f.robots.iter().take(self.n).enumerate() {
            self.theta_c[i].push(r.theta_c);
            self.v_c[i].push(r.v_c);
            self.ref_x[i].push(r.ref_x);
            self.ref_y[i].push(r.ref_y);
        }
        Ok(())
    }

    fn frame(&mut self, _k: usize, f: &Frame) -> Result<()> {
        if self.last_step == Some(f.step) {
            return Ok(());
        }
        self.last_step = Some(f.step);
        self.t.push(f.t);
        self.error.push(f.formation_error);
        self.travel_heading = f.travel_heading;
        for (i, r) in f.robots.iter().take(self.n).enumerate() {
            // A wrap through ±π would draw a vertical line across the plot: leave a
            // one-sample gap instead.
            let wrapped = self.theta[i]
                .last()
                .is_some_and(|p: &f64| (r.theta - p).abs() > std::f64::consts::PI);
            self.theta[i].push(if wrapped { f64::NAN } else { r.theta });
            self.x[i].push(r.x);
            self.y[i].push(r.y);
            let c = if r.clearance <= self.near {
                r.clearance
            } else {
                f64::NAN
            };
            self.clearance[i].push(c);
        }
        Ok(())
    }
}

fn range(series: &[&[f64]], extra: &[f64]) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in series.iter().flat_map(|s| s.iter()).chain(extra) {
        if v.is_finite() {
            lo = lo.min(*v);
            hi = hi.max(*v);
        }
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.06).max(1e-3);
    (lo - pad, hi + pad)
}

struct LinePlot<'a> {
    file: &'a str,
    title: String,
    x_label: &'a str,
    y_label: &'a str,
    xs: &'a [f64],
    /// One line per robot.
    ys: &'a [Vec<f64>],
    /// Dashed horizontal references per robot (expected values), if any.
    refs: Option<Vec<f64>>,
    /// One labelled horizontal line (a threshold), if any.
    mark: Option<(f64, &'a str)>,
    /// Label lines "robot i" (false: one black line without legend).
    per_robot: bool,
    /// Legend labels override ("x_1 − x_2", ...).
    labels: Option<Vec<String>>,
}

fn line_plot(p: &LinePlot, w: u32, h: u32) -> Result<Vec<u8>> {
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let e = plot_err(p.file);
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(&e)?;
        let ys: Vec<&[f64]> = p.ys.iter().map(|v| v.as_slice()).collect();
        let mut extra: Vec<f64> = p.refs.clone().unwrap_or_default();
        if let Some((m, _)) = p.mark {
            extra.push(m);
        }
        let (y0, y1) = range(&ys, &extra);
        let (x0, x1) = range(&[p.xs], &[]);
        let x0 = x0.max(p.xs.first().copied().unwrap_or(0.0));
        let x1 = x1.min(p.xs.last().copied().unwrap_or(1.0)).max(x0 + 1e-6);
        let mut chart = ChartBuilder::on(&root)
            .caption(&p.title, ("sans-serif", (h as f64 * 0.04).max(14.0) as u32))
            .margin(16)
            .x_label_area_size(48)
            .y_label_area_size(72)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(&e)?;
        draw_mesh(&mut chart, p.x_label, p.y_label).map_err(&e)?;
        for (i, y) in p.ys.iter().enumerate() {
            let c = if p.per_robot { colour(i) } else { BLACK };
            // Non-finite values break the line into separate runs.
            let pts: Vec<(f64, f64)> = p.xs.iter().copied().zip(y.iter().copied()).collect();
            let runs: Vec<Vec<(f64, f64)>> = pts
                .split(|(_, v)| !v.is_finite())
                .filter(|r| !r.is_empty())
                .map(|r| r.to_vec())
                .collect();
            for run in runs.iter().skip(1) {
                chart
                    .draw_series(LineSeries::new(run.iter().copied(), c.stroke_width(2)))
                    .map_err(&e)?;
            }
            let first = runs.first().cloned().unwrap_or_default();
            let s = chart
                .draw_series(LineSeries::new(first, c.stroke_width(2)))
                .map_err(&e)?;
            let label = match &p.labels {
                Some(l) => l[i].clone(),
                None if p.per_robot => format!("robot {}", i + 1),
                None => String::new(),
            };
            if !label.is_empty() {
                s.label(label).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 22, y)], c.stroke_width(3))
                });
            }
            if let Some(refs) = &p.refs {
                let r = refs[i];
                let dashes = DashedLineSeries::new([(x0, r), (x1, r)], 8, 6, c.stroke_width(1));
                chart.draw_series(dashes).map_err(&e)?;
            }
        }
        if let Some((m, label)) = p.mark {
            let red = RGBColor(200, 30, 45);
            chart
                .draw_series(DashedLineSeries::new(
                    [(x0, m), (x1, m)],
                    10,
                    6,
                    red.stroke_width(2),
                ))
                .map_err(&e)?
                .label(label)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 22, y)], red.stroke_width(2))
                });
        }
        if p.per_robot || p.mark.is_some() {
            draw_legend(&mut chart, SeriesLabelPosition::UpperRight).map_err(&e)?;
        }
        root.present().map_err(&e)?;
    }
    Ok(buf)
}

fn trajectories(scn: &SimConfig, s: &Series, w: u32, h: u32) -> Result<Vec<u8>> {
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let e = plot_err("trajectories");
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(&e)?;
        let xs: Vec<&[f64]> = s.x.iter().map(|v| v.as_slice()).collect();
        let ys: Vec<&[f64]> = s.y.iter().map(|v| v.as_slice()).collect();
        let ox: Vec<f64> = scn
            .obstacles
            .iter()
            .flat_map(|o| [o.center.x - o.radius, o.center.x + o.radius])
            .collect();
        let oy: Vec<f64> = scn
            .obstacles
            .iter()
            .flat_map(|o| [o.center.y - o.radius, o.center.y + o.radius])
            .collect();
        let (mut x0, mut x1) = range(&xs, &ox);
        let (mut y0, mut y1) = range(&ys, &oy);
        // Equal scale on both axes: grow the shorter span to the plot area's aspect.
        let (pw, ph) = (
            w as f64 - 16.0 * 2.0 - 72.0,
            h as f64 - 16.0 * 2.0 - 48.0 - 30.0,
        );
        let (sx, sy) = ((x1 - x0) / pw, (y1 - y0) / ph);
        if sx > sy {
            let grow = (sx * ph - (y1 - y0)) / 2.0;
            y0 -= grow;
            y1 += grow;
        } else {
            let grow = (sy * pw - (x1 - x0)) / 2.0;
            x0 -= grow;
            x1 += grow;
        }
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!(
                    "Trajectories (x_i(t), y_i(t)), 0 ≤ t ≤ {} s (Fig. 16)",
                    scn.duration
                ),
                ("sans-serif", (h as f64 * 0.04).max(14.0) as u32),
            )
            .margin(16)
            .x_label_area_size(48)
            .y_label_area_size(72)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(&e)?;
        draw_mesh(&mut chart, "x (m)", "y (m)").map_err(&e)?;
        for o in &scn.obstacles {
            let pts: Vec<(f64, f64)> = (0..=96)
                .map(|k| {
                    let a = k as f64 / 96.0 * std::f64::consts::TAU;
                    (
                        o.center.x + o.radius * a.cos(),
                        o.center.y + o.radius * a.sin(),
                    )
                })
                .collect();
            chart
                .draw_series(std::iter::once(Polygon::new(
                    pts.clone(),
                    RGBColor(120, 128, 145).filled(),
                )))
                .map_err(&e)?;
            let d = scn.avoidance.standoff;
            let ring: Vec<(f64, f64)> = (0..=96)
                .map(|k| {
                    let a = k as f64 / 96.0 * std::f64::consts::TAU;
                    (
                        o.center.x + (o.radius + d) * a.cos(),
                        o.center.y + (o.radius + d) * a.sin(),
                    )
                })
                .collect();
            chart
                .draw_series(DashedLineSeries::new(
                    ring,
                    6,
                    5,
                    RGBColor(150, 120, 40).stroke_width(1),
                ))
                .map_err(&e)?;
        }
        for i in 0..s.x.len() {
            let c = colour(i);
            let pts = s.x[i].iter().copied().zip(s.y[i].iter().copied());
            chart
                .draw_series(LineSeries::new(pts, c.stroke_width(2)))
                .map_err(&e)?
                .label(format!("robot {}", i + 1))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 22, y)], c.stroke_width(3))
                });
            if let (Some(&x), Some(&y)) = (s.x[i].first(), s.y[i].first()) {
                chart
                    .draw_series(std::iter::once(Circle::new((x, y), 4, c.filled())))
                    .map_err(&e)?;
            }
            if let (Some(&x), Some(&y)) = (s.x[i].last(), s.y[i].last()) {
                chart
                    .draw_series(std::iter::once(Circle::new((x, y), 5, c.stroke_width(2))))
                    .map_err(&e)?;
            }
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperLeft).map_err(&e)?;
        root.present().map_err(&e)?;
    }
    Ok(buf)
}

/// The coordinate system of every figure.
type Xy =
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>;

/// The mesh (grid, axis labels) shared by every figure.
fn draw_mesh<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Xy>,
    x_label: &str,
    y_label: &str,
) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .light_line_style(RGBColor(235, 238, 243))
        .draw()
}

/// The legend box shared by every figure.
fn draw_legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Xy>,
    position: SeriesLabelPosition,
) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .label_font(("sans-serif", 15))
        .draw()
}

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The embedded font is valid (the HUD uses it); a failure here would only mean
        // plotters draws no text, which the plot tests would catch.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT_BYTES);
    });
}

/// Writes every figure of the run `scn` recorded in `s` into `dir` (created) at
/// `w`×`h` px. Returns the files.
pub fn write_all(scn: &SimConfig, s: &Series, dir: &Path, w: u32, h: u32) -> Result<Vec<PathBuf>> {
    register_font();
    std::fs::create_dir_all(dir)
        .map_err(|e| Error::io(format!("cannot create '{}'", dir.display()), e))?;
    let n = s.x.len();
    let shown = if scn.robot_count() > n {
        format!(" (robots 1–{n} of {})", scn.robot_count())
    } else {
        String::new()
    };
    let mut out = Vec::new();
    let mut save = |name: &str, rgb: Vec<u8>| -> Result<()> {
        let img = crate::compare::Rgb {
            width: w,
            height: h,
            data: rgb,
        };
        let path = dir.join(name);
        write_atomic(&path, &crate::compare::encode_png(&img)?)?;
        out.push(path);
        Ok(())
    };
    let heading_ref = if scn.travel == TravelMode::XAxis {
        Some(vec![0.0; n])
    } else {
        None
    };
    let plots = [
        LinePlot {
            file: "headings.png",
            title: format!("Headings θ_i(t) (Fig. 10){shown}"),
            x_label: "t (s)",
            y_label: "θ_i (rad)",
            xs: &s.t,
            ys: &s.theta,
            refs: heading_ref,
            mark: None,
            per_robot: true,
            labels: None,
        },
        LinePlot {
            file: "consensus_ref_x.png",
            title: format!("Consensus reference X~_i(k) (Fig. 11){shown}"),
            x_label: "talk k (T_c = comm_period)",
            y_label: "X~_i (m)",
            xs: &s.k,
            ys: &s.ref_x,
            refs: None,
            mark: None,
            per_robot: true,
            labels: None,
        },
        LinePlot {
            file: "consensus_ref_y.png",
            title: format!("Consensus reference Y~_i(k) (Fig. 12){shown}"),
            x_label: "talk k",
            y_label: "Y~_i (m)",
            xs: &s.k,
            ys: &s.ref_y,
            refs: None,
            mark: None,
            per_robot: true,
            labels: None,
        },
        LinePlot {
            file: "consensus_heading.png",
            title: format!("Consensus heading θ~_i(k) (Fig. 13){shown}"),
            x_label: "talk k",
            y_label: "θ~_i (rad)",
            xs: &s.k,
            ys: &s.theta_c,
            refs: None,
            mark: None,
            per_robot: true,
            labels: None,
        },
        LinePlot {
            file: "consensus_speed.png",
            title: format!("Consensus speed v~_i(k) (Fig. 14){shown}"),
            x_label: "talk k",
            y_label: "v~_i (m/s)",
            xs: &s.k,
            ys: &s.v_c,
            refs: None,
            mark: None,
            per_robot: true,
            labels: None,
        },
    ];
    // Consensus settles within tens of talks: show until four times the talk at which
    // every variable's spread fell under 0.1 % of its initial spread (at least 40).
    let settled = |vars: &[Vec<f64>]| -> usize {
        let spread = |k: usize| {
            let vals = vars.iter().filter_map(|v| v.get(k));
            let (lo, hi) = vals.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| {
                (l.min(x), h.max(x))
            });
            hi - lo
        };
        let first = spread(0).max(1e-12);
        (0..s.k.len())
            .find(|&k| spread(k) < 1e-3 * first)
            .unwrap_or(s.k.len())
    };
    let k_end = [&s.theta_c, &s.v_c, &s.ref_x, &s.ref_y]
        .iter()
        .map(|v| settled(v))
        .max()
        .unwrap_or(0);
    let k_show = (4 * k_end).max(40).min(s.k.len());
    for (idx, p) in plots.iter().enumerate() {
        if idx == 0 {
            save(p.file, line_plot(p, w, h)?)?;
            continue;
        }
        let cut: Vec<Vec<f64>> =
            p.ys.iter()
                .map(|v| v[..k_show.min(v.len())].to_vec())
                .collect();
        let q = LinePlot {
            xs: &p.xs[..k_show],
            ys: &cut,
            refs: p.refs.clone(),
            labels: p.labels.clone(),
            title: p.title.clone(),
            ..*p
        };
        save(p.file, line_plot(&q, w, h)?)?;
    }
    // Figs. 17–18: consecutive pairs against their targets.
    let pairs: Vec<(usize, usize)> = (1..n).map(|j| (j - 1, j)).collect();
    let diff = |a: &[Vec<f64>], (i, j): (usize, usize)| -> Vec<f64> {
        a[i].iter().zip(&a[j]).map(|(p, q)| p - q).collect()
    };
    // The expected offsets R C_i in the frame of travel at the last sample.
    let frame = TravelFrame::of_formation(scn.travel, s.travel_heading);
    let rot = |i: usize| {
        let o = frame.expected_offset(scn.offsets[i]);
        (o.x, o.y)
    };
    for (axis, file, fig) in [(0, "relative_x.png", 17), (1, "relative_y.png", 18)] {
        let ys: Vec<Vec<f64>> = pairs
            .iter()
            .map(|&p| diff(if axis == 0 { &s.x } else { &s.y }, p))
            .collect();
        let refs: Vec<f64> = pairs
            .iter()
            .map(|&(i, j)| {
                if axis == 0 {
                    rot(i).0 - rot(j).0
                } else {
                    rot(i).1 - rot(j).1
                }
            })
            .collect();
        let sym = if axis == 0 { ('x', 'X') } else { ('y', 'Y') };
        let labels = pairs
            .iter()
            .map(|(i, j)| format!("{}_{} − {}_{}", sym.0, i + 1, sym.0, j + 1))
            .collect();
        let title = format!(
            "Relative positions {a}_i − {a}_j → {b}_i − {b}_j (dashed) (Fig. {fig}){shown}",
            a = sym.0,
            b = sym.1
        );
        let y_label = format!("{}_i − {}_j (m)", sym.0, sym.0);
        save(
            file,
            line_plot(
                &LinePlot {
                    file,
                    title,
                    x_label: "t (s)",
                    y_label: &y_label,
                    xs: &s.t,
                    ys: &ys,
                    refs: Some(refs),
                    mark: None,
                    per_robot: true,
                    labels: Some(labels),
                },
                w,
                h,
            )?,
        )?;
    }
    save(
        "formation_error.png",
        line_plot(
            &LinePlot {
                file: "formation_error.png",
                title: "Formation error max_i |e_i(t)|".into(),
                x_label: "t (s)",
                y_label: "error (m)",
                xs: &s.t,
                ys: std::slice::from_ref(&s.error),
                refs: None,
                mark: Some((crate::sim::CONVERGED_ERROR, "0.05 m (converged)")),
                per_robot: false,
                labels: None,
            },
            w,
            h,
        )?,
    )?;
    if !scn.obstacles.is_empty() {
        save(
            "clearance.png",
            line_plot(
                &LinePlot {
                    file: "clearance.png",
                    title: format!("Obstacle clearance d_i(t){shown}"),
                    x_label: "t (s)",
                    y_label: "distance to boundary (m)",
                    xs: &s.t,
                    ys: &s.clearance,
                    refs: None,
                    mark: Some((scn.avoidance.standoff, "d_o")),
                    per_robot: true,
                    labels: None,
                },
                w,
                h,
            )?,
        )?;
    }
    save("trajectories.png", trajectories(scn, &s, w, h)?)?;
    Ok(out)
}
