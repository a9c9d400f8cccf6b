//! Which figures are made from a [`Series`], with their titles, data and references,
//! and [`write_all`], which draws and writes them.

use std::path::{Path, PathBuf};

use super::draw::{line_plot, register_font, trajectory_plot, LinePlot, TrajectoryPlot};
use super::Series;
use crate::error::{Error, Result};
use crate::output::dir::write_atomic;
use crate::sim::formation::TravelFrame;
use crate::sim::{SimConfig, TravelMode};

/// Writes every figure of the run `scn` recorded in `s` into `dir` (created) at
/// `w`×`h` px. Returns the files.
pub fn write_all(scn: &SimConfig, s: &Series, dir: &Path, w: u32, h: u32) -> Result<Vec<PathBuf>> {
    register_font();
    std::fs::create_dir_all(dir)
        .map_err(|e| Error::io(format!("cannot create '{}'", dir.display()), e))?;
    let n = s.robots();
    let shown = if scn.robot_count() > n {
        format!(" (robots 1–{n} of {})", scn.robot_count())
    } else {
        String::new()
    };
    let mut out = Pngs {
        dir,
        w,
        h,
        files: Vec::new(),
    };
    headings(&mut out, scn, s, &shown)?;
    consensus(&mut out, s, &shown)?;
    relative(&mut out, scn, s, &shown)?;
    out.line(&LinePlot {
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
    })?;
    if !scn.obstacles.is_empty() {
        out.line(&LinePlot {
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
        })?;
    }
    let trajectories = TrajectoryPlot {
        // The review's trajectory figures: Figs. 8 and 9 (line, delta) without an
        // obstacle, Fig. 16 with one.
        title: format!(
            "Trajectories (x_i(t), y_i(t)), 0 ≤ t ≤ {} s ({})",
            scn.duration,
            if scn.obstacles.is_empty() {
                "Figs. 8–9"
            } else {
                "Fig. 16"
            }
        ),
        xs: &s.x,
        ys: &s.y,
        obstacles: &scn.obstacles,
        standoff: scn.avoidance.standoff,
    };
    out.save("trajectories.png", trajectory_plot(&trajectories, w, h)?)?;
    Ok(out.files)
}

/// The figures written so far, into `dir` at `w`×`h` px.
struct Pngs<'a> {
    dir: &'a Path,
    w: u32,
    h: u32,
    files: Vec<PathBuf>,
}

impl Pngs<'_> {
    /// Writes the RGB buffer `rgb` as `name`.
    fn save(&mut self, name: &str, rgb: Vec<u8>) -> Result<()> {
        let img = crate::output::png_file::Rgb {
            width: self.w,
            height: self.h,
            data: rgb,
        };
        let path = self.dir.join(name);
        write_atomic(&path, &crate::output::png_file::encode_png(&img)?)?;
        self.files.push(path);
        Ok(())
    }

    /// Draws and writes `p` as `p.file`.
    fn line(&mut self, p: &LinePlot) -> Result<()> {
        self.save(p.file, line_plot(p, self.w, self.h)?)
    }
}

/// Fig. 10: headings against t, dashed at 0 when the formation travels along +x.
fn headings(out: &mut Pngs, scn: &SimConfig, s: &Series, shown: &str) -> Result<()> {
    let refs = if scn.travel == TravelMode::XAxis {
        Some(vec![0.0; s.robots()])
    } else {
        None
    };
    out.line(&LinePlot {
        file: "headings.png",
        title: format!("Headings θ_i(t) (Fig. 10){shown}"),
        x_label: "t (s)",
        y_label: "θ_i (rad)",
        xs: &s.t,
        ys: &s.theta,
        refs,
        mark: None,
        per_robot: true,
        labels: None,
    })
}

/// Figs. 11–14: the consensus variables against the talk index k, up to
/// [`talks_shown`].
fn consensus(out: &mut Pngs, s: &Series, shown: &str) -> Result<()> {
    let k_show = talks_shown(s);
    let figures = [
        (
            "consensus_ref_x.png",
            format!("Consensus reference X~_i(k) (Fig. 11){shown}"),
            "talk k (T_c = comm_period)",
            "X~_i (m)",
            &s.ref_x,
        ),
        (
            "consensus_ref_y.png",
            format!("Consensus reference Y~_i(k) (Fig. 12){shown}"),
            "talk k",
            "Y~_i (m)",
            &s.ref_y,
        ),
        (
            "consensus_heading.png",
            format!("Consensus heading θ~_i(k) (Fig. 13){shown}"),
            "talk k",
            "θ~_i (rad)",
            &s.theta_c,
        ),
        (
            "consensus_speed.png",
            format!("Consensus speed v~_i(k) (Fig. 14){shown}"),
            "talk k",
            "v~_i (m/s)",
            &s.v_c,
        ),
    ];
    for (file, title, x_label, y_label, vars) in figures {
        let cut: Vec<Vec<f64>> = vars
            .iter()
            .map(|v| v[..k_show.min(v.len())].to_vec())
            .collect();
        out.line(&LinePlot {
            file,
            title,
            x_label,
            y_label,
            xs: &s.k[..k_show],
            ys: &cut,
            refs: None,
            mark: None,
            per_robot: true,
            labels: None,
        })?;
    }
    Ok(())
}

/// The talks the consensus figures show. Consensus settles within tens of talks: show
/// until four times the talk at which every variable's spread fell under 0.1 % of its
/// initial spread (at least 40).
fn talks_shown(s: &Series) -> usize {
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
    (4 * k_end).max(40).min(s.k.len())
}

/// Figs. 17–18: consecutive pairs' x_i − x_j and y_i − y_j against t, dashed at their
/// targets: the expected offsets R C_i in the frame of travel at the last sample.
fn relative(out: &mut Pngs, scn: &SimConfig, s: &Series, shown: &str) -> Result<()> {
    let pairs: Vec<(usize, usize)> = (1..s.robots()).map(|j| (j - 1, j)).collect();
    let diff = |a: &[Vec<f64>], (i, j): (usize, usize)| -> Vec<f64> {
        a[i].iter().zip(&a[j]).map(|(p, q)| p - q).collect()
    };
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
        out.line(&LinePlot {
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
        })?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stream::FrameStream;

    fn recorded(toml: &str) -> (SimConfig, Series) {
        let scn = crate::scenario::from_toml_str(toml, Path::new("t.toml")).unwrap();
        let mut s = Series::new(&scn.sim);
        FrameStream::new(&scn.sim, scn.schedule())
            .run(&mut [&mut s])
            .unwrap();
        (scn.sim, s)
    }

    #[test]
    fn every_figure_is_written_in_order_at_the_size_asked() {
        let (cfg, s) = recorded(
            "[sim]\nduration = 2.0\n[formation]\nshape = \"delta\"\ncount = 3\n\
             [[obstacles]]\ncenter = [10.0, 1.0]\nradius = 1.0\n",
        );
        let dir = std::env::temp_dir().join(format!("formation-sim-plots-{}", std::process::id()));
        let files = write_all(&cfg, &s, &dir, 320, 200).unwrap();
        let names: Vec<_> = files
            .iter()
            .map(|f| f.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        assert_eq!(
            names,
            [
                "headings.png",
                "consensus_ref_x.png",
                "consensus_ref_y.png",
                "consensus_heading.png",
                "consensus_speed.png",
                "relative_x.png",
                "relative_y.png",
                "formation_error.png",
                "clearance.png",
                "trajectories.png",
            ]
        );
        for f in &files {
            let img = crate::output::png_file::read_png(f).unwrap();
            assert_eq!((img.width, img.height), (320, 200));
            // Something besides the white background was drawn.
            assert!(img.data.iter().any(|&b| b != 255));
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn the_consensus_figures_show_at_least_forty_talks_or_all() {
        let (_, s) = recorded("[sim]\nduration = 2.0\n[formation]\nshape = \"line\"\n");
        assert_eq!(s.k.len(), 21); // k = 0..=20
        assert_eq!(talks_shown(&s), 21);
        let (_, s) = recorded("[sim]\nduration = 30.0\n[formation]\nshape = \"line\"\n");
        let k = talks_shown(&s);
        assert!((40..=s.k.len()).contains(&k), "{k} of {}", s.k.len());
    }
}
