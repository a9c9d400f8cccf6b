//! A sweep's figures, from its folder: for each grid point the distribution of
//! converged_at (the fraction of runs converged by time t) and of the least obstacle
//! clearance (empirical CDFs), and the converged fraction with its 95 % Wilson interval
//! against the grid key — a heatmap when the grid has two keys.

use std::path::{Path, PathBuf};

use plotters::prelude::*;

use super::draw::{draw_mark, register_font};
use crate::error::{Error, Result};
use crate::output::dir::write_atomic;
use crate::render::style::ROBOT_HEX;

/// Most grid points drawn as lines in one figure (legends beyond it are unreadable).
pub(crate) const MAX_LINES: usize = 21;

/// One grid key: its name and its values as labels.
pub struct SweepAxis {
    /// The scenario key path (`obstacles.0.radius`).
    pub key: String,
    /// Its values as labels, in grid order (strings bare, others as TOML).
    pub values: Vec<String>,
}

/// One grid point's results.
pub struct SweepPoint {
    /// The point in words, for legends.
    pub label: String,
    /// The value index of each grid key.
    pub choice: Vec<usize>,
    /// Runs whose values are drawn (all, or every k-th of a large point).
    pub runs_drawn: u64,
    /// Runs converged / runs; None when the point has no runs.
    pub converged_fraction: Option<f64>,
    /// The 95 % Wilson interval of the converged fraction.
    pub ci95: (f64, f64),
    /// converged_at of the converged runs drawn, sorted.
    pub converged_at: Vec<f64>,
    /// Least clearance of the runs drawn that met an obstacle, sorted.
    pub clearance: Vec<f64>,
}

/// What each figure needs (plain data: the plots know nothing of sweeps).
pub struct SweepData<'a> {
    /// The sweep's name, for the titles.
    pub name: &'a str,
    /// The grid keys, in the grid's order.
    pub axes: Vec<SweepAxis>,
    /// Every grid point, in order.
    pub points: Vec<SweepPoint>,
    /// The run's duration (the time axis ends there).
    pub duration: f64,
    /// `criteria.min_clearance`, drawn as the collision line.
    pub min_clearance: f64,
}

fn colour(i: usize) -> RGBColor {
    let h = ROBOT_HEX[i % ROBOT_HEX.len()];
    RGBColor((h >> 16) as u8, (h >> 8) as u8, h as u8)
}

fn err<E: std::fmt::Debug>(what: &str) -> impl Fn(E) -> Error + '_ {
    move |e| Error::Runtime(format!("drawing the {what} plot: {e:?}"))
}

/// Writes the figures into `dir` (created); returns the files.
pub fn write_sweep(d: &SweepData, dir: &Path, w: u32, h: u32) -> Result<Vec<PathBuf>> {
    register_font();
    std::fs::create_dir_all(dir)
        .map_err(|e| Error::io(format!("cannot create '{}'", dir.display()), e))?;
    let mut files = Vec::new();
    let mut save = |file: &str, buf: Vec<u8>| -> Result<()> {
        let path = dir.join(file);
        let img = crate::output::png_file::Rgb {
            width: w,
            height: h,
            data: buf,
        };
        write_atomic(&path, &crate::output::png_file::encode_png(&img)?)?;
        files.push(path);
        Ok(())
    };
    let n = d.points.len();
    let shown = n.min(MAX_LINES);
    let more = if n > shown {
        format!(" (first {shown} of {n} points)")
    } else {
        String::new()
    };
    // converged_at: fraction of all runs converged by t (it tops out at the converged
    // fraction).
    let curves: Vec<Vec<(f64, f64)>> = (0..shown)
        .map(|p| {
            let total = d.points[p].runs_drawn.max(1) as f64;
            cdf(&d.points[p].converged_at, total, 0.0, d.duration)
        })
        .collect();
    save(
        "converged_at.png",
        cdf_plot(
            &CdfPlot {
                title: format!("{}: runs converged by time t{more}", d.name),
                x_label: "t (s)",
                y_label: "fraction of runs converged",
                curves: &curves,
                labels: &labels(d, shown),
                x_range: (0.0, d.duration),
                mark: None,
            },
            w,
            h,
        )?,
    )?;
    if d.points.iter().any(|p| !p.clearance.is_empty()) {
        let (lo, hi) = d
            .points
            .iter()
            .flat_map(|p| &p.clearance)
            .fold((d.min_clearance, d.min_clearance), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        let pad = ((hi - lo) * 0.05).max(1e-3);
        let curves: Vec<Vec<(f64, f64)>> = (0..shown)
            .map(|p| {
                let k = d.points[p].clearance.len().max(1) as f64;
                cdf(&d.points[p].clearance, k, lo - pad, hi + pad)
            })
            .collect();
        save(
            "min_clearance.png",
            cdf_plot(
                &CdfPlot {
                    title: format!("{}: least obstacle clearance per run{more}", d.name),
                    x_label: "least clearance over the run (m)",
                    y_label: "fraction of runs at or below",
                    curves: &curves,
                    labels: &labels(d, shown),
                    x_range: (lo - pad, hi + pad),
                    mark: Some((d.min_clearance, "collision below")),
                },
                w,
                h,
            )?,
        )?;
    }
    match d.axes.len() {
        1 => save("converged_fraction.png", fraction_plot(d, w, h)?)?,
        2 => save("converged_fraction.png", heatmap(d, w, h)?)?,
        _ => {}
    }
    Ok(files)
}

fn labels(d: &SweepData, shown: usize) -> Vec<String> {
    (0..shown)
        .map(|p| {
            if d.axes.is_empty() {
                "all runs".into()
            } else {
                d.points[p].label.clone()
            }
        })
        .collect()
}

/// A step curve of the sorted values over `total` runs, from x0 to x1.
fn cdf(sorted: &[f64], total: f64, x0: f64, x1: f64) -> Vec<(f64, f64)> {
    let mut pts = vec![(x0, 0.0)];
    for (i, &x) in sorted.iter().enumerate() {
        let before = i as f64 / total;
        pts.push((x, before));
        pts.push((x, (i + 1) as f64 / total));
    }
    let last = sorted.len() as f64 / total;
    pts.push((x1, last));
    pts
}

struct CdfPlot<'a> {
    title: String,
    x_label: &'a str,
    y_label: &'a str,
    curves: &'a [Vec<(f64, f64)>],
    labels: &'a [String],
    x_range: (f64, f64),
    mark: Option<(f64, &'a str)>,
}

fn cdf_plot(p: &CdfPlot, w: u32, h: u32) -> Result<Vec<u8>> {
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let e = err("sweep");
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(&e)?;
        let (x0, x1) = p.x_range;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                &p.title,
                ("sans-serif", (h as f64 * 0.035).max(14.0) as u32),
            )
            .margin(16)
            .x_label_area_size(48)
            .y_label_area_size(72)
            .build_cartesian_2d(x0..x1.max(x0 + 1e-9), 0.0..1.02)
            .map_err(&e)?;
        chart
            .configure_mesh()
            .x_desc(p.x_label)
            .y_desc(p.y_label)
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 17))
            .light_line_style(RGBColor(235, 238, 243))
            .draw()
            .map_err(&e)?;
        for (i, (c, label)) in p.curves.iter().zip(p.labels).enumerate() {
            let col = colour(i);
            // Past the palette, lines repeat colours dashed.
            let series = if i < ROBOT_HEX.len() {
                chart.draw_series(LineSeries::new(c.iter().copied(), col.stroke_width(2)))
            } else {
                chart.draw_series(DashedLineSeries::new(
                    c.iter().copied(),
                    8,
                    5,
                    col.stroke_width(2),
                ))
            };
            // The legend's sample is dashed where the line is.
            let gap = if i < ROBOT_HEX.len() { 0 } else { 6 };
            series
                .map_err(&e)?
                .label(label.clone())
                .legend(move |(x, y)| {
                    EmptyElement::at((x, y))
                        + PathElement::new(vec![(0, 0), (8, 0)], col.stroke_width(3))
                        + PathElement::new(vec![(8 + gap, 0), (22, 0)], col.stroke_width(3))
                });
        }
        if let Some((m, label)) = p.mark {
            draw_mark(&mut chart, [(m, 0.0), (m, 1.02)], label).map_err(&e)?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(&e)?;
        root.present().map_err(&e)?;
    }
    Ok(buf)
}

/// Converged fraction against the one grid key's values, with Wilson intervals.
fn fraction_plot(d: &SweepData, w: u32, h: u32) -> Result<Vec<u8>> {
    let mut buf = vec![255u8; (w * h * 3) as usize];
    let key = &d.axes[0];
    let n = key.values.len();
    let names = &key.values;
    {
        let e = err("converged_fraction");
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(&e)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!("{}: converged fraction (95 % Wilson interval)", d.name),
                ("sans-serif", (h as f64 * 0.035).max(14.0) as u32),
            )
            .margin(16)
            .x_label_area_size(48)
            .y_label_area_size(72)
            .build_cartesian_2d(-0.5..(n as f64 - 0.5), 0.0..1.02)
            .map_err(&e)?;
        let fmt = |x: &f64| {
            let i = x.round();
            if (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < n {
                names[i as usize].clone()
            } else {
                String::new()
            }
        };
        chart
            .configure_mesh()
            .x_desc(key.key.as_str())
            .y_desc("fraction of runs converged")
            .x_labels(n.min(40) * 2 + 1)
            .x_label_formatter(&fmt)
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 17))
            .light_line_style(RGBColor(235, 238, 243))
            .draw()
            .map_err(&e)?;
        let blue = RGBColor(0, 114, 178);
        for (i, st) in d.points.iter().enumerate().take(n) {
            let x = i as f64;
            let (lo, hi) = st.ci95;
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(x, lo), (x, hi)],
                    blue.stroke_width(2),
                )))
                .map_err(&e)?;
            for y in [lo, hi] {
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        vec![(x - 0.12, y), (x + 0.12, y)],
                        blue.stroke_width(2),
                    )))
                    .map_err(&e)?;
            }
            if let Some(f) = st.converged_fraction {
                chart
                    .draw_series(std::iter::once(Circle::new((x, f), 5, blue.filled())))
                    .map_err(&e)?;
            }
        }
        root.present().map_err(&e)?;
    }
    Ok(buf)
}

/// 0 → a dark red, 1 → a dark green, through a pale yellow (readable in grey too).
fn ramp(f: f64) -> RGBColor {
    let stops = [
        (165.0, 0.0, 38.0),
        (255.0, 255.0, 191.0),
        (0.0, 104.0, 55.0),
    ];
    let t = f.clamp(0.0, 1.0) * 2.0;
    let (a, b, s) = if t <= 1.0 {
        (stops[0], stops[1], t)
    } else {
        (stops[1], stops[2], t - 1.0)
    };
    let mix = |x: f64, y: f64| (x + (y - x) * s).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Converged fraction over a two-key grid: the first key across, the second up.
fn heatmap(d: &SweepData, w: u32, h: u32) -> Result<Vec<u8>> {
    let mut buf = vec![255u8; (w * h * 3) as usize];
    let (kx, ky) = (&d.axes[0], &d.axes[1]);
    let (nx, ny) = (kx.values.len(), ky.values.len());
    let cell = |k: usize, i: usize| -> String { d.axes[k].values[i].clone() };
    {
        let e = err("converged_fraction");
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(&e)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!("{}: converged fraction", d.name),
                ("sans-serif", (h as f64 * 0.035).max(14.0) as u32),
            )
            .margin(16)
            .x_label_area_size(48)
            .y_label_area_size(96)
            .build_cartesian_2d(-0.5..(nx as f64 - 0.5), -0.5..(ny as f64 - 0.5))
            .map_err(&e)?;
        let fx = |x: &f64| {
            let i = x.round();
            if (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < nx {
                cell(0, i as usize)
            } else {
                String::new()
            }
        };
        let fy = |y: &f64| {
            let i = y.round();
            if (y - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < ny {
                cell(1, i as usize)
            } else {
                String::new()
            }
        };
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(kx.key.as_str())
            .y_desc(ky.key.as_str())
            .x_labels(nx.min(40) * 2 + 1)
            .y_labels(ny.min(40) * 2 + 1)
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 17))
            .draw()
            .map_err(&e)?;
        let font = ("sans-serif", 16).into_font();
        for st in &d.points {
            let c = &st.choice;
            let (x, y) = (c[0] as f64, c[1] as f64);
            let f = st.converged_fraction;
            let fill = f.map_or(RGBColor(220, 220, 220), ramp);
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(x - 0.5, y - 0.5), (x + 0.5, y + 0.5)],
                    fill.filled(),
                )))
                .map_err(&e)?;
            let text = match f {
                Some(f) => format!(
                    "{:.1} % ({:.1}–{:.1})",
                    100.0 * f,
                    100.0 * st.ci95.0,
                    100.0 * st.ci95.1
                ),
                None => "no runs".into(),
            };
            let ink = if f.is_some_and(|f| !(0.2..=0.8).contains(&f)) {
                WHITE
            } else {
                BLACK
            };
            let style = font
                .clone()
                .color(&ink)
                .pos(plotters::style::text_anchor::Pos::new(
                    plotters::style::text_anchor::HPos::Center,
                    plotters::style::text_anchor::VPos::Center,
                ));
            chart
                .draw_series(std::iter::once(Text::new(text, (x, y), style)))
                .map_err(&e)?;
        }
        root.present().map_err(&e)?;
    }
    Ok(buf)
}
