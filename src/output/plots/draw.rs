//! The plotters helpers of every figure: the line plot, the trajectory plot, and the
//! pieces they share (robot colours, axis ranges, mesh, legend, the embedded font).

use plotters::prelude::*;

use crate::error::{Error, Result};
use crate::obstacle::Shape;
use crate::render::style::ROBOT_HEX;
use crate::render::text::FONT_BYTES;

/// Robot `i`'s colour (0-based), as in the rendered frames.
fn colour(i: usize) -> RGBColor {
    let h = ROBOT_HEX[i % ROBOT_HEX.len()];
    RGBColor((h >> 16) as u8, (h >> 8) as u8, h as u8)
}

fn plot_err<E: std::fmt::Debug>(what: &str) -> impl Fn(E) -> Error + '_ {
    move |e| Error::Runtime(format!("drawing the {what} plot: {e:?}"))
}

/// The finite values of `series` and `extra`, padded by 6 % ((0, 1) when none).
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

/// Lines against a common x axis.
pub(super) struct LinePlot<'a> {
    pub file: &'a str,
    pub title: String,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub xs: &'a [f64],
    /// One line per robot.
    pub ys: &'a [Vec<f64>],
    /// Dashed horizontal references per robot (expected values), if any.
    pub refs: Option<Vec<f64>>,
    /// One labelled horizontal line (a threshold), if any.
    pub mark: Option<(f64, &'a str)>,
    /// Label lines "robot i" (false: one black line without legend).
    pub per_robot: bool,
    /// Legend labels override ("x_1 − x_2", ...).
    pub labels: Option<Vec<String>>,
}

/// Draws `p` at `w`×`h` px into an RGB buffer.
pub(super) fn line_plot(p: &LinePlot, w: u32, h: u32) -> Result<Vec<u8>> {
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
        let mut chart = chart_on(&root, &p.title, h, [x0, x1], [y0, y1]).map_err(&e)?;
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
            draw_mark(&mut chart, [(x0, m), (x1, m)], label).map_err(&e)?;
        }
        if p.per_robot || p.mark.is_some() {
            draw_legend(&mut chart, SeriesLabelPosition::UpperRight).map_err(&e)?;
        }
        root.present().map_err(&e)?;
    }
    Ok(buf)
}

/// Robots' paths in the plane, at equal scale on both axes, over the obstacles.
pub(super) struct TrajectoryPlot<'a> {
    pub title: String,
    /// One path per robot: its x and y samples.
    pub xs: &'a [Vec<f64>],
    pub ys: &'a [Vec<f64>],
    pub obstacles: &'a [Shape],
    /// d_o: each obstacle gets a dashed ring this far outside it.
    pub standoff: f64,
}

/// Draws `p` at `w`×`h` px into an RGB buffer.
pub(super) fn trajectory_plot(p: &TrajectoryPlot, w: u32, h: u32) -> Result<Vec<u8>> {
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let e = plot_err("trajectories");
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(&e)?;
        let ([x0, x1], [y0, y1]) = equal_scale(p, w, h);
        let mut chart = chart_on(&root, &p.title, h, [x0, x1], [y0, y1]).map_err(&e)?;
        draw_mesh(&mut chart, "x (m)", "y (m)").map_err(&e)?;
        for o in p.obstacles {
            draw_obstacle(&mut chart, o, p.standoff).map_err(&e)?;
        }
        for (i, (x, y)) in p.xs.iter().zip(p.ys).enumerate() {
            draw_path(&mut chart, i, x, y).map_err(&e)?;
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperLeft).map_err(&e)?;
        root.present().map_err(&e)?;
    }
    Ok(buf)
}

/// The x and y ranges of a trajectory plot: the paths and obstacles, the shorter span
/// grown to the plot area's aspect so that both axes have the same scale.
fn equal_scale(p: &TrajectoryPlot, w: u32, h: u32) -> ([f64; 2], [f64; 2]) {
    let xs: Vec<&[f64]> = p.xs.iter().map(|v| v.as_slice()).collect();
    let ys: Vec<&[f64]> = p.ys.iter().map(|v| v.as_slice()).collect();
    let boxes: Vec<_> = p.obstacles.iter().map(|o| o.bbox()).collect();
    let ox: Vec<f64> = boxes.iter().flat_map(|b| [b.0.x, b.1.x]).collect();
    let oy: Vec<f64> = boxes.iter().flat_map(|b| [b.0.y, b.1.y]).collect();
    let (mut x0, mut x1) = range(&xs, &ox);
    let (mut y0, mut y1) = range(&ys, &oy);
    // The plot area: the size less the margins (16), the label areas (72 left, 48
    // below) and the caption (30).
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
    ([x0, x1], [y0, y1])
}

/// The coordinate system of every figure.
pub(super) type Xy =
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>;

/// What drawing on a chart may fail with.
type DrawResult<DB> =
    std::result::Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// An obstacle, filled, with its clearance outline at d_o dashed around it.
fn draw_obstacle<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Xy>,
    o: &Shape,
    standoff: f64,
) -> DrawResult<DB> {
    let fill = RGBColor(120, 128, 145).filled();
    let xy = |v: &glam::DVec2| (v.x, v.y);
    let (lo, hi) = o.bbox();
    // Outline points about 1/200 of the obstacle's size apart.
    let step = ((hi.x - lo.x).max(hi.y - lo.y) + standoff) / 200.0;
    match o {
        Shape::Polygon(p) => {
            chart.draw_series(std::iter::once(Polygon::new(
                p.vertices().iter().map(xy).collect::<Vec<_>>(),
                fill,
            )))?;
        }
        Shape::Wall(w) => {
            // The union of the capsules: a filled rectangle per segment and a disc per
            // vertex (all one colour, so overlaps do not show).
            let h = 0.5 * w.thickness();
            for s in w.vertices().windows(2) {
                let n = (s[1] - s[0]).perp() * (h / (s[1] - s[0]).length());
                let quad = [s[0] + n, s[1] + n, s[1] - n, s[0] - n];
                chart.draw_series(std::iter::once(Polygon::new(
                    quad.iter().map(xy).collect::<Vec<_>>(),
                    fill,
                )))?;
            }
            for &v in w.vertices() {
                let disc = Shape::Disc(crate::obstacle::Disc {
                    center: v,
                    radius: h,
                });
                for ring in disc.outline(0.0, step).iter() {
                    chart.draw_series(std::iter::once(Polygon::new(
                        ring.iter().map(xy).collect::<Vec<_>>(),
                        fill,
                    )))?;
                }
            }
        }
        Shape::Disc(_) => {
            for ring in o.outline(0.0, step).iter() {
                chart.draw_series(std::iter::once(Polygon::new(
                    ring.iter().map(xy).collect::<Vec<_>>(),
                    fill,
                )))?;
            }
        }
    }
    for piece in o.outline(standoff, step).iter() {
        chart.draw_series(DashedLineSeries::new(
            piece.iter().map(xy).collect::<Vec<_>>(),
            6,
            5,
            RGBColor(150, 120, 40).stroke_width(1),
        ))?;
    }
    Ok(())
}

/// Robot `i`'s path, labelled, with a dot at its start and a ring at its end.
fn draw_path<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Xy>,
    i: usize,
    x: &[f64],
    y: &[f64],
) -> DrawResult<DB> {
    let c = colour(i);
    let pts = x.iter().copied().zip(y.iter().copied());
    chart
        .draw_series(LineSeries::new(pts, c.stroke_width(2)))?
        .label(format!("robot {}", i + 1))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], c.stroke_width(3)));
    if let (Some(&x), Some(&y)) = (x.first(), y.first()) {
        chart.draw_series(std::iter::once(Circle::new((x, y), 4, c.filled())))?;
    }
    if let (Some(&x), Some(&y)) = (x.last(), y.last()) {
        chart.draw_series(std::iter::once(Circle::new((x, y), 5, c.stroke_width(2))))?;
    }
    Ok(())
}

/// A figure's chart: its title, margins and label areas, over x0..x1 × y0..y1.
pub(super) fn chart_on<'a, DB: DrawingBackend + 'a>(
    root: &'a DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    h: u32,
    [x0, x1]: [f64; 2],
    [y0, y1]: [f64; 2],
) -> std::result::Result<ChartContext<'a, DB, Xy>, DrawingAreaErrorKind<DB::ErrorType>> {
    ChartBuilder::on(root)
        .caption(title, ("sans-serif", (h as f64 * 0.04).max(14.0) as u32))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(72)
        .build_cartesian_2d(x0..x1, y0..y1)
}

/// The red dashed line that marks a threshold (0.05 m, d_o, a criterion), with its
/// legend entry.
pub(super) fn draw_mark<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Xy>,
    line: [(f64, f64); 2],
    label: &str,
) -> DrawResult<DB> {
    let red = RGBColor(200, 30, 45);
    chart
        .draw_series(DashedLineSeries::new(line, 10, 6, red.stroke_width(2)))?
        .label(label)
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], red.stroke_width(2)));
    Ok(())
}

/// The mesh (grid, axis labels) shared by every figure.
fn draw_mesh<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Xy>,
    x_label: &str,
    y_label: &str,
) -> DrawResult<DB> {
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
) -> DrawResult<DB> {
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .label_font(("sans-serif", 15))
        .draw()
}

/// Registers the embedded font as plotters' "sans-serif" (once per process).
pub(super) fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The embedded font is valid (the HUD uses it). Were registration to fail, the
        // error is dropped here and "sans-serif" stays unknown to plotters: the first
        // caption then fails with FontUnavailable, so `write_all` returns an error
        // ("drawing the headings.png plot: ...") before writing any figure.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT_BYTES);
    });
}
