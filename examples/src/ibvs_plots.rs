//! The figure of one visual-servoing run (`asmc ibvs --plots DIR`): one SVG with a caption and
//! four panels,
//!
//! * (a) the three feature trajectories in the image plane, with the field-of-view box
//!   (dashed), the start (circle) and the desired point (cross) of each;
//! * (b) the camera path, top view (`X_w`, `Z_w`) and side view (`Y_w`, `Z_w`);
//! * (c) the feature errors `s_k - s*_k` against time;
//! * (d) the commanded twist `v` (m/s) and `omega` (rad/s) against time.
//!
//! Text is SVG `<text>`, as in the formation figures (no font files needed).

use crate::ibvs::{DepthChoice, IbvsRun};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::io;
use std::path::{Path, PathBuf};

/// The panel titles, in order (a)-(d); each appears verbatim in the SVG.
pub const IBVS_PANEL_TITLES: [&str; 4] = [
    "(a) Features in the image plane",
    "(b) Camera path",
    "(c) Feature errors s - s*",
    "(d) Commanded twist",
];

const POINT_COLOURS: [RGBColor; 3] = [
    RGBColor(0, 90, 200),
    RGBColor(210, 40, 30),
    RGBColor(20, 140, 60),
];
const SIX: [RGBColor; 6] = [
    RGBColor(0, 90, 200),
    RGBColor(110, 160, 230),
    RGBColor(210, 40, 30),
    RGBColor(240, 130, 110),
    RGBColor(20, 140, 60),
    RGBColor(120, 200, 130),
];

fn other<E: std::fmt::Display>(e: E) -> io::Error {
    io::Error::other(e.to_string())
}

/// `[lo, hi]` of the finite values padded by 8 %; never empty.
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

/// Writes the figure of `run` into `dir` (created if needed) as
/// `ibvs_law<L>_<depth>_seed<S>.svg` and returns its path.
pub fn write_ibvs_figure(run: &IbvsRun, dir: &Path) -> io::Result<PathBuf> {
    let svg = ibvs_figure_svg(run)?;
    std::fs::create_dir_all(dir)?;
    let s = &run.report.spec;
    let depth = match s.depth {
        DepthChoice::Known => "known",
        DepthChoice::Desired => "desired",
    };
    let path = dir.join(format!(
        "ibvs_law{}_{depth}_seed{}.svg",
        s.law.name(),
        s.seed
    ));
    crate::atomic::write_text_atomically(&path, &svg)?;
    Ok(path)
}

/// The figure of `run` as an SVG document.
pub fn ibvs_figure_svg(run: &IbvsRun) -> io::Result<String> {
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
            "IBVS, law ({}), {} depth \u{2014} stop: {} \u{2014} min box margin {:.3}, final error {:.1e}",
            r.spec.law.name(),
            match r.spec.depth {
                DepthChoice::Known => "known",
                DepthChoice::Desired => "desired",
            },
            r.stop_reason,
            r.min_box_margin,
            r.final_feature_error
        );
        head.draw_text(
            &caption,
            &("sans-serif", 20).into_font().color(&BLACK),
            (20, 14),
        )
        .map_err(other)?;
        let panels = body.split_evenly((2, 2));
        image_panel(&panels[0], run)?;
        path_panel(&panels[1], run)?;
        let t_max = run.trace.last().map_or(1.0, |r| r.t.max(1e-3));
        let errors: Vec<(f64, [f64; 6])> = run.trace.iter().map(|r| (r.t, r.x)).collect();
        let names = ["x1", "y1", "x2", "y2", "x3", "y3"];
        time_panel(
            &panels[2],
            IBVS_PANEL_TITLES[2],
            t_max,
            &errors,
            &names,
            "error",
        )?;
        let cmds: Vec<(f64, [f64; 6])> = run.trace.iter().map(|r| (r.t, r.u)).collect();
        let names = ["vx", "vy", "vz", "wx", "wy", "wz"];
        time_panel(
            &panels[3],
            IBVS_PANEL_TITLES[3],
            t_max,
            &cmds,
            &names,
            "m/s, rad/s",
        )?;
        root.present().map_err(other)?;
    }
    Ok(svg)
}

fn image_panel(area: &Area<'_>, run: &IbvsRun) -> io::Result<()> {
    let [lo, hi] = run.image_box;
    let pad = |a: f64, b: f64| (a - 0.05 * (b - a), b + 0.05 * (b - a));
    let (x0, x1) = pad(lo[0], hi[0]);
    let (y0, y1) = pad(lo[1], hi[1]);
    let mut chart = ChartBuilder::on(area)
        .caption(IBVS_PANEL_TITLES[0], ("sans-serif", 19))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(other)?;
    chart
        .configure_mesh()
        .x_desc("x (normalised)")
        .y_desc("y (normalised)")
        .draw()
        .map_err(other)?;
    let corners = [
        (lo[0], lo[1]),
        (hi[0], lo[1]),
        (hi[0], hi[1]),
        (lo[0], hi[1]),
        (lo[0], lo[1]),
    ];
    chart
        .draw_series(DashedLineSeries::new(corners, 8, 5, BLACK.stroke_width(1)))
        .map_err(other)?
        .label("image box")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 18, y)], BLACK));
    for (i, colour) in POINT_COLOURS.iter().enumerate() {
        let pts: Vec<(f64, f64)> = run
            .trace
            .iter()
            .map(|r| (r.s[2 * i], r.s[2 * i + 1]))
            .collect();
        let c = *colour;
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))
            .map_err(other)?
            .label(format!("point {}", i + 1))
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], c.stroke_width(2)));
        chart
            .draw_series([Circle::new(pts[0], 5, c.stroke_width(2))])
            .map_err(other)?;
        let d = (run.s_star[2 * i], run.s_star[2 * i + 1]);
        chart
            .draw_series([Cross::new(d, 6, c.stroke_width(2))])
            .map_err(other)?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(other)?;
    Ok(())
}

fn path_panel(area: &Area<'_>, run: &IbvsRun) -> io::Result<()> {
    let top: Vec<(f64, f64)> = run
        .trace
        .iter()
        .map(|r| (r.position[0], r.position[2]))
        .collect();
    let side: Vec<(f64, f64)> = run
        .trace
        .iter()
        .map(|r| (r.position[1], r.position[2]))
        .collect();
    let (h0, h1) = span(top.iter().chain(&side).map(|p| p.0));
    let (v0, v1) = span(top.iter().chain(&side).map(|p| p.1));
    let mut chart = ChartBuilder::on(area)
        .caption(IBVS_PANEL_TITLES[1], ("sans-serif", 19))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(h0..h1, v0..v1)
        .map_err(other)?;
    chart
        .configure_mesh()
        .x_desc("X_w or Y_w (m)")
        .y_desc("Z_w (m)")
        .draw()
        .map_err(other)?;
    for (pts, name, c) in [
        (&top, "top view (X_w, Z_w)", POINT_COLOURS[0]),
        (&side, "side view (Y_w, Z_w)", POINT_COLOURS[1]),
    ] {
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))
            .map_err(other)?
            .label(name)
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], c.stroke_width(2)));
        chart
            .draw_series([Circle::new(pts[0], 5, c.stroke_width(2))])
            .map_err(other)?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(other)?;
    Ok(())
}

fn time_panel(
    area: &Area<'_>,
    title: &str,
    t_max: f64,
    rows: &[(f64, [f64; 6])],
    names: &[&str; 6],
    y_desc: &str,
) -> io::Result<()> {
    let (y0, y1) = span(rows.iter().flat_map(|r| r.1));
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 19))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..t_max, y0..y1)
        .map_err(other)?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc(y_desc)
        .draw()
        .map_err(other)?;
    for (k, c) in SIX.iter().enumerate() {
        let c = *c;
        chart
            .draw_series(LineSeries::new(
                rows.iter().map(|r| (r.0, r.1[k])),
                c.stroke_width(2),
            ))
            .map_err(other)?
            .label(names[k])
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], c.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(other)?;
    Ok(())
}
