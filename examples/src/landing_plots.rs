//! The figure of one landing run (`asmc landing --plots DIR`): one SVG with a caption and
//! four panels,
//!
//! * (a) the path relative to the pad from above (north, east), and the 3-D path of the
//!   vehicle and the pad in the world frame;
//! * (b) the visibility funnel: the centroid errors `e_1` with `+-p_1`;
//! * (c) the flow errors `e_2 = h - h_d` with `+-p_2`;
//! * (d) the commands: thrust (N) and the three torques (N m, scaled by 10).
//!
//! Text is SVG `<text>`, as in the other figures (no font files needed).

use crate::landing::LandingRun;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::io;
use std::path::{Path, PathBuf};

/// The panel titles, in order (a)-(d); each appears verbatim in the SVG.
pub const LANDING_PANEL_TITLES: [&str; 4] = [
    "(a) Path relative to the pad",
    "(b) Visibility errors e1 and funnel p1",
    "(c) Optic-flow errors e2 and funnel p2",
    "(d) Commands: thrust (N), 10 x torque (N m)",
];

const COLOURS: [RGBColor; 4] = [
    RGBColor(0, 90, 200),
    RGBColor(210, 40, 30),
    RGBColor(20, 140, 60),
    RGBColor(120, 60, 160),
];

fn other<E: std::fmt::Display>(e: E) -> io::Error {
    io::Error::other(e.to_string())
}

fn span(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = 0.08 * (hi - lo).max(1e-6);
    (lo - pad, hi + pad)
}

type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// Writes the figure of `run` into `dir` (created if needed) as `landing_plasmc.svg`
/// (atomically) and returns its path.
pub fn write_landing_figure(run: &LandingRun, dir: &Path) -> io::Result<PathBuf> {
    let svg = landing_figure_svg(run)?;
    std::fs::create_dir_all(dir)?;
    let path = dir.join("landing_plasmc.svg");
    crate::atomic::write_text_atomically(&path, &svg)?;
    Ok(path)
}

/// One series of a time panel: its name, colour, dashed or not, and points.
struct Series {
    name: String,
    colour: RGBColor,
    dashed: bool,
    points: Vec<(f64, f64)>,
}

fn time_panel(area: &Area<'_>, title: &str, t_max: f64, series: &[Series]) -> io::Result<()> {
    let (lo, hi) = span(series.iter().flat_map(|s| s.points.iter().map(|p| p.1)));
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(56)
        .build_cartesian_2d(0.0..t_max, lo..hi)
        .map_err(other)?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .draw()
        .map_err(other)?;
    for s in series {
        let style = s.colour.stroke_width(if s.dashed { 1 } else { 2 });
        let pts = s.points.clone();
        let drawn = if s.dashed {
            chart
                .draw_series(DashedLineSeries::new(pts, 6, 4, style))
                .map_err(other)?
        } else {
            chart
                .draw_series(LineSeries::new(pts, style))
                .map_err(other)?
        };
        if !s.name.is_empty() {
            let c = s.colour;
            drawn
                .label(s.name.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c));
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(other)?;
    Ok(())
}

fn funnel_series<const K: usize>(
    run: &LandingRun,
    names: [&str; K],
    e: impl Fn(&crate::landing::LandingRow) -> [f64; K],
    p: impl Fn(&crate::landing::LandingRow) -> [f64; K],
) -> Vec<Series> {
    let mut out = Vec::new();
    for j in 0..K {
        let c = COLOURS[j];
        out.push(Series {
            name: names[j].to_string(),
            colour: c,
            dashed: false,
            points: run.trace.iter().map(|r| (r.t, e(r)[j])).collect(),
        });
        for sign in [1.0, -1.0] {
            out.push(Series {
                name: String::new(),
                colour: c,
                dashed: true,
                points: run.trace.iter().map(|r| (r.t, sign * p(r)[j])).collect(),
            });
        }
    }
    out
}

fn path_panel(area: &Area<'_>, run: &LandingRun) -> io::Result<()> {
    let (left, right) = area.split_horizontally(area.dim_in_pixel().0 / 2);
    let rel: Vec<[f64; 3]> = run
        .trace
        .iter()
        .map(|r| {
            [
                r.state[0] - r.target[0],
                r.state[1] - r.target[1],
                r.target[2] - r.state[2],
            ]
        })
        .collect();
    let (xlo, xhi) = span(rel.iter().map(|p| p[0]).chain([0.0]));
    let (ylo, yhi) = span(rel.iter().map(|p| p[1]).chain([0.0]));
    let mut top = ChartBuilder::on(&left)
        .caption(LANDING_PANEL_TITLES[0], ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(48)
        .build_cartesian_2d(ylo..yhi, xlo..xhi)
        .map_err(other)?;
    top.configure_mesh()
        .x_desc("east - pad (m)")
        .y_desc("north - pad (m)")
        .draw()
        .map_err(other)?;
    top.draw_series(LineSeries::new(
        rel.iter().map(|p| (p[1], p[0])),
        COLOURS[0].stroke_width(2),
    ))
    .map_err(other)?;
    top.draw_series([Cross::new((0.0, 0.0), 6, COLOURS[1].stroke_width(2))])
        .map_err(other)?;
    // The 3-D path in the world frame: north, east, height above the ground (NED z flipped),
    // the vehicle's and the pad's.
    let world = |r: &crate::landing::LandingRow| (r.state[1], -r.state[2], r.state[0]);
    let pad = |r: &crate::landing::LandingRow| (r.target[1], -r.target[2], r.target[0]);
    let pts: Vec<(f64, f64, f64)> = run.trace.iter().flat_map(|r| [world(r), pad(r)]).collect();
    let (elo, ehi) = span(pts.iter().map(|p| p.0));
    let (hlo, hhi) = span(pts.iter().map(|p| p.1));
    let (nlo, nhi) = span(pts.iter().map(|p| p.2));
    let mut cube = ChartBuilder::on(&right)
        .caption(
            "3-D path: vehicle, pad (east, height, north; m)",
            ("sans-serif", 18),
        )
        .margin(12)
        .build_cartesian_3d(elo..ehi, hlo..hhi, nlo..nhi)
        .map_err(other)?;
    cube.with_projection(|mut p| {
        p.yaw = -0.7;
        p.pitch = 0.35;
        p.scale = 0.85;
        p.into_matrix()
    });
    cube.configure_axes().draw().map_err(other)?;
    cube.draw_series(LineSeries::new(
        run.trace.iter().map(world),
        COLOURS[0].stroke_width(2),
    ))
    .map_err(other)?
    .label("vehicle")
    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], COLOURS[0]));
    cube.draw_series(LineSeries::new(
        run.trace.iter().map(pad),
        COLOURS[1].stroke_width(2),
    ))
    .map_err(other)?
    .label("pad")
    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], COLOURS[1]));
    cube.configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(other)?;
    Ok(())
}

/// The figure of `run` as an SVG document.
pub fn landing_figure_svg(run: &LandingRun) -> io::Result<String> {
    if run.trace.is_empty() {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            "the run has no recorded samples",
        ));
    }
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1400, 1050)).into_drawing_area();
        root.fill(&WHITE).map_err(other)?;
        let (head, body) = root.split_vertically(50);
        let r = &run.report;
        let caption = format!(
            "PLASMC landing \u{2014} stop: {:?} \u{2014} landing {} \u{2014} touchdown speed {:.3} m/s \u{2014} funnel maxima {:.3}, {:.3}",
            r.stop,
            r.landing_time_s.map_or("\u{2014}".to_string(), |t| format!("{t:.2} s")),
            r.touchdown_relative_speed,
            r.visibility_funnel_max,
            r.flow_funnel_max
        );
        head.draw_text(
            &caption,
            &("sans-serif", 20).into_font().color(&BLACK),
            (20, 14),
        )
        .map_err(other)?;
        let panels = body.split_evenly((2, 2));
        path_panel(&panels[0], run)?;
        let t_max = run.trace.last().map_or(1.0, |r| r.t.max(1e-3));
        let vis = funnel_series(run, ["e1 x", "e1 y"], |r| r.e1, |r| r.p1);
        time_panel(&panels[1], LANDING_PANEL_TITLES[1], t_max, &vis)?;
        let flow = funnel_series(run, ["e2 x", "e2 y", "e2 z"], |r| r.e2, |r| r.p2);
        time_panel(&panels[2], LANDING_PANEL_TITLES[2], t_max, &flow)?;
        let names = ["thrust", "10 tau_x", "10 tau_y", "10 tau_z"];
        let cmds: Vec<Series> = (0..4)
            .map(|j| Series {
                name: names[j].to_string(),
                colour: COLOURS[j],
                dashed: false,
                points: run
                    .trace
                    .iter()
                    .map(|r| {
                        let v = if j == 0 {
                            r.command[3]
                        } else {
                            10.0 * r.command[j - 1]
                        };
                        (r.t, v)
                    })
                    .collect(),
            })
            .collect();
        time_panel(&panels[3], LANDING_PANEL_TITLES[3], t_max, &cmds)?;
        root.present().map_err(other)?;
    }
    Ok(svg)
}
