//! SVG figures of one formation run, laid out like the paper's Figs. 3-15: one SVG per run
//! with a two-line caption and four panels in a 2x2 grid,
//!
//! * (a) leader and follower paths in the plane, with oriented robot snapshots;
//! * (b) the normalized image-plane errors `Delta u`, `Delta v` (true as lines, measured as light
//!   points), the visibility box `delta1`, `delta2` as dashed lines, and a vertical dashed line
//!   at the instant the feature was lost when the run stopped early;
//! * (c) the configuration-space formation errors `Delta x`, `Delta y` (m);
//! * (d) the commands `b_cmd` (m/s) and `w_cmd` (rad/s).
//!
//! Text is emitted as SVG `<text>` elements (plotters' SVG backend without its `ttf` feature
//! only estimates text extents), so no font files are needed to write the figures.

use crate::RunResult;
use asmc_plants::formation::Scenario;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor;
use std::io;
use std::path::{Path, PathBuf};

/// Options of [`write_run_figures_with`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FigureOptions {
    /// Seconds between robot snapshots in panel (a); `None` picks [`snapshot_interval`].
    pub snapshot_every: Option<f64>,
    /// Whether panel (b) also shows the measured image-plane error as light points (off by
    /// default: at the panel's scale the camera noise, std 8e-4, hides under the true line,
    /// and the points double the file size).
    pub measured_points: bool,
    /// Size of the whole figure in pixels.
    pub size: (u32, u32),
}

impl Default for FigureOptions {
    fn default() -> Self {
        Self {
            snapshot_every: None,
            measured_points: false,
            size: (1400, 1050),
        }
    }
}

/// The panel titles, in order (a)-(d); each appears verbatim in the SVG.
pub const PANEL_TITLES: [&str; 4] = [
    "(a) Leader and follower trajectories",
    "(b) Normalized image-plane formation errors",
    "(c) Formation errors in configuration space",
    "(d) Control commands",
];

/// The legend label of the feature-loss marker in panel (b).
pub const LOSS_LABEL: &str = "feature lost";

const LEADER: RGBColor = RGBColor(0, 90, 200);
const FOLLOWER: RGBColor = RGBColor(210, 40, 30);
const C1: RGBColor = RGBColor(0, 90, 200);
const C2: RGBColor = RGBColor(210, 40, 30);
const LOSS: RGBColor = RGBColor(40, 40, 40);

const TITLE_H: u32 = 30;
const MARGIN: u32 = 12;
const X_LABEL_AREA: u32 = 48;
const Y_LABEL_AREA: u32 = 72;

/// The paper's snapshot spacing: 40 s for the constant leader velocity (Figs. 3, 5, 8-11),
/// 25 s for the varying one (Figs. 4, 6, 12, 15), shortened to the longest of 20, 10, 5, 2 or
/// 1 s that still gives three snapshots when the recorded run lasts under three base intervals
/// (as Fig. 7's 20 s for a run that lost the feature early).
pub fn snapshot_interval(scenario: Scenario, duration: f64) -> f64 {
    let base = match scenario {
        Scenario::Constant => 40.0,
        Scenario::Varying => 25.0,
    };
    if duration >= 3.0 * base {
        return base;
    }
    [20.0, 10.0, 5.0, 2.0]
        .into_iter()
        .find(|&dt| duration >= 3.0 * dt)
        .unwrap_or(1.0)
}

fn other<E: std::fmt::Display>(e: E) -> io::Error {
    io::Error::other(e.to_string())
}

/// Writes the figure of `r` as `dir/stem.svg` (one SVG per run, four panels, see the module
/// docs) and returns its path. `box_lower`, `box_upper` are the visibility bounds `delta1`,
/// `delta2` on `x = pi - pi_d` drawn in panel (b). Creates `dir` if needed.
pub fn write_run_figures(
    r: &RunResult,
    box_lower: [f64; 2],
    box_upper: [f64; 2],
    dir: &Path,
    stem: &str,
) -> io::Result<Vec<PathBuf>> {
    write_run_figures_with(
        r,
        box_lower,
        box_upper,
        dir,
        stem,
        &FigureOptions::default(),
    )
}

/// [`write_run_figures`] with options.
pub fn write_run_figures_with(
    r: &RunResult,
    box_lower: [f64; 2],
    box_upper: [f64; 2],
    dir: &Path,
    stem: &str,
    opts: &FigureOptions,
) -> io::Result<Vec<PathBuf>> {
    let svg = run_figure_svg(r, box_lower, box_upper, opts)?;
    std::fs::create_dir_all(dir)?;
    let path = dir.join(format!("{stem}.svg"));
    crate::atomic::write_text_atomically(&path, &svg)?;
    Ok(vec![path])
}

/// The figure of `r` as an SVG document.
pub fn run_figure_svg(
    r: &RunResult,
    box_lower: [f64; 2],
    box_upper: [f64; 2],
    opts: &FigureOptions,
) -> io::Result<String> {
    if r.trace.is_empty() {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            "the run has no recorded samples",
        ));
    }
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, opts.size).into_drawing_area();
        root.fill(&WHITE).map_err(other)?;
        let (head, body) = root.split_vertically(64);
        draw_caption(&head, r)?;
        let panels = body.split_evenly((2, 2));
        let t_max = time_span(r);
        let every = opts
            .snapshot_every
            .filter(|dt| *dt > 0.0)
            .unwrap_or_else(|| snapshot_interval(r.spec.scenario, t_max));
        draw_paths(&panels[0], r, every)?;
        draw_image_errors(&panels[1], r, box_lower, box_upper, t_max, opts)?;
        let rows: Vec<(f64, [f64; 2])> = r.trace.iter().map(|s| (s.t, s.r_err)).collect();
        draw_pair(
            &panels[2],
            PANEL_TITLES[2],
            r,
            t_max,
            &rows,
            ["\u{394}x (m)", "\u{394}y (m)"],
            "formation error (m)",
        )?;
        let rows: Vec<(f64, [f64; 2])> = r.trace.iter().map(|s| (s.t, s.u)).collect();
        draw_pair(
            &panels[3],
            PANEL_TITLES[3],
            r,
            t_max,
            &rows,
            ["b_cmd (m/s)", "\u{3C9}_cmd (rad/s)"],
            "command",
        )?;
        root.present().map_err(other)?;
    }
    Ok(svg)
}

/// The two caption lines: design, scenario, actuator, noise; stop reason and metrics.
fn draw_caption(area: &DrawingArea<SVGBackend<'_>, Shift>, r: &RunResult) -> io::Result<()> {
    let s = &r.spec;
    let line1 = format!(
        "Controller {} \u{2014} {} leader velocity \u{2014} actuator {} \u{2014} noise {}{}",
        r.design,
        s.scenario.name(),
        s.actuator.name(),
        if s.noise { "on" } else { "off" },
        if s.noise {
            format!(" (seed {})", s.seed)
        } else {
            String::new()
        },
    );
    let metrics = match r.metrics {
        Some(m) => format!(
            " | last {} s: RMSE {:.2} mm, MAPE {:.2} %",
            s.window, m.rmse_mm, m.mape_pct
        ),
        None => String::new(),
    };
    let line2 = if r.stop_detail == r.stop_reason {
        format!("stop: {}{}", r.stop_reason, metrics)
    } else {
        format!(
            "stop: {} \u{2014} {}{}",
            r.stop_reason, r.stop_detail, metrics
        )
    };
    let (w, _) = area.dim_in_pixel();
    let cx = (w / 2) as i32;
    let centred = |size: f64| {
        TextStyle::from(("sans-serif", size).into_font())
            .color(&BLACK)
            .pos(text_anchor::Pos::new(
                text_anchor::HPos::Center,
                text_anchor::VPos::Top,
            ))
    };
    area.draw_text(&line1, &centred(22.0), (cx, 8))
        .map_err(other)?;
    area.draw_text(&line2, &centred(15.0), (cx, 38))
        .map_err(other)?;
    Ok(())
}

/// Splits off the panel title strip, draws the title, returns the chart area.
/// The time axis spans the recorded samples, a little past the loss instant for a lost run
/// so that its marker stands clear of the frame.
fn time_span(r: &RunResult) -> f64 {
    let last = r.trace.last().map_or(0.0, |s| s.t);
    let t = match r.feature_lost_at {
        Some(tl) => 1.04 * tl.max(last),
        None => last,
    };
    if t > 0.0 {
        t
    } else {
        1.0
    }
}

/// Splits off the panel title strip, draws the title, returns the chart area.
fn titled<'a>(
    area: &DrawingArea<SVGBackend<'a>, Shift>,
    title: &str,
) -> io::Result<DrawingArea<SVGBackend<'a>, Shift>> {
    let (top, rest) = area.split_vertically(TITLE_H);
    let (w, _) = top.dim_in_pixel();
    let style = TextStyle::from(("sans-serif", 19.0).into_font())
        .color(&BLACK)
        .pos(text_anchor::Pos::new(
            text_anchor::HPos::Center,
            text_anchor::VPos::Center,
        ));
    top.draw_text(title, &style, ((w / 2) as i32, (TITLE_H / 2) as i32 + 2))
        .map_err(other)?;
    Ok(rest)
}

/// `[lo, hi]` of the finite values, padded by 6 % below and `top` (a fraction of the span)
/// above, to leave room for the legend; never empty.
fn padded(values: impl Iterator<Item = f64>, top: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let span = (hi - lo).max(1e-6 * (1.0 + lo.abs().max(hi.abs())));
    (lo - 0.06 * span, hi + top.max(0.06) * span)
}

fn label_font() -> TextStyle<'static> {
    ("sans-serif", 16.0).into_font().into()
}

fn tick_font() -> TextStyle<'static> {
    ("sans-serif", 14.0).into_font().into()
}

const LEGEND_FONT: f64 = 15.0;

fn legend_font() -> TextStyle<'static> {
    ("sans-serif", LEGEND_FONT).into_font().into()
}

/// A tick label with as many decimals as the axis span needs, without trailing zeros or `-0`.
fn tick_label(v: f64, span: f64) -> String {
    let decimals = (2.0 - span.abs().max(1e-12).log10().floor()).clamp(0.0, 8.0) as usize;
    let s = format!("{v:.decimals$}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        &s
    };
    match s {
        "-0" => "0".to_string(),
        s => s.to_string(),
    }
}

/// A bound value for a legend label.
fn trim(v: f64) -> String {
    tick_label(v, 0.1)
}

/// An isosceles triangle (pixel offsets) pointing along heading `theta` (y up in the plane).
fn triangle(theta: f64, len: f64) -> Vec<(i32, i32)> {
    let p = |a: f64, l: f64| ((l * a.cos()).round() as i32, (-l * a.sin()).round() as i32);
    vec![
        p(theta, len),
        p(theta + 2.5, 0.7 * len),
        p(theta - 2.5, 0.7 * len),
    ]
}

type Chart<'a, 'b> = ChartContext<
    'a,
    SVGBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

fn mesh(chart: &mut Chart<'_, '_>, x_desc: &str, y_desc: &str) -> io::Result<()> {
    let xs = chart.x_range();
    let ys = chart.y_range();
    let (xspan, yspan) = (xs.end - xs.start, ys.end - ys.start);
    let fx = move |v: &f64| tick_label(*v, xspan);
    let fy = move |v: &f64| tick_label(*v, yspan);
    chart
        .configure_mesh()
        .light_line_style(WHITE.mix(0.0))
        .bold_line_style(BLACK.mix(0.08))
        .x_desc(x_desc)
        .y_desc(y_desc)
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .axis_desc_style(label_font())
        .label_style(tick_font())
        .draw()
        .map_err(other)
}

/// Where the legend with `labels` covers the fewest `obstacles` (data points): tried along
/// the right, left and middle of the plotting area from top to bottom, upper right first.
fn legend_spot(chart: &Chart<'_, '_>, obstacles: &[(f64, f64)], labels: &[String]) -> (i32, i32) {
    let (xr, yr) = chart.plotting_area().get_pixel_range();
    let (aw, ah) = (xr.end - xr.start, yr.end - yr.start);
    // plotters' own estimate of the text (0.7 em per character, em = size / 1.24^2).
    let em = LEGEND_FONT / 1.24 / 1.24;
    let chars = labels.iter().map(|l| l.chars().count()).max().unwrap_or(0) as f64;
    let w = (50.0 + 0.7 * em * chars).ceil() as i32;
    let h = (20.0 + 1.25 * LEGEND_FONT * labels.len() as f64).ceil() as i32;
    let pts: Vec<(i32, i32)> = obstacles
        .iter()
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .map(|p| {
            let (x, y) = chart.backend_coord(p);
            (x - xr.start, y - yr.start)
        })
        .collect();
    let cost = |x0: i32, y0: i32| {
        pts.iter()
            .filter(|(x, y)| *x >= x0 - 4 && *x <= x0 + w + 4 && *y >= y0 - 4 && *y <= y0 + h + 4)
            .count()
    };
    let mut best = ((aw - w - 5).max(0), 5);
    let mut best_cost = usize::MAX;
    for x0 in [aw - w - 5, 5, (aw - w) / 2] {
        let mut y0 = 5;
        loop {
            let c = cost(x0.max(0), y0);
            if c < best_cost {
                best_cost = c;
                best = (x0.max(0), y0);
            }
            if best_cost == 0 || y0 + h + 5 >= ah {
                break;
            }
            y0 = (y0 + 8).min((ah - h - 5).max(5));
        }
        if best_cost == 0 {
            break;
        }
    }
    best
}

fn legend<'a, 'b: 'a>(chart: &mut Chart<'a, 'b>, spot: (i32, i32)) -> io::Result<()> {
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::Coordinate(spot.0, spot.1))
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK.mix(0.4))
        .label_font(legend_font())
        .draw()
        .map_err(other)
}

/// A line sample for a legend entry.
fn solid(c: RGBColor) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(2))
}

fn draw_paths(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    r: &RunResult,
    every: f64,
) -> io::Result<()> {
    let area = titled(area, PANEL_TITLES[0])?;
    let (xr, yr) = {
        let xs = r.trace.iter().flat_map(|s| [s.leader[0], s.follower[0]]);
        let ys = r.trace.iter().flat_map(|s| [s.leader[1], s.follower[1]]);
        (padded(xs, 0.06), padded(ys, 0.06))
    };
    // Equal scale on both axes so the paths and the headings are not distorted.
    let (w, h) = area.dim_in_pixel();
    let pw = (w as f64 - 2.0 * MARGIN as f64 - Y_LABEL_AREA as f64).max(10.0);
    let ph = (h as f64 - 2.0 * MARGIN as f64 - X_LABEL_AREA as f64).max(10.0);
    let scale = ((xr.1 - xr.0) / pw).max((yr.1 - yr.0) / ph);
    let (cx, cy) = (0.5 * (xr.0 + xr.1), 0.5 * (yr.0 + yr.1));
    let (hx, hy) = (0.5 * scale * pw, 0.5 * scale * ph);
    let mut chart = ChartBuilder::on(&area)
        .margin(MARGIN)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA)
        .build_cartesian_2d((cx - hx)..(cx + hx), (cy - hy)..(cy + hy))
        .map_err(other)?;
    mesh(&mut chart, "x (m)", "y (m)")?;
    let leader: Vec<(f64, f64)> = r.trace.iter().map(|s| (s.leader[0], s.leader[1])).collect();
    let follower: Vec<(f64, f64)> = r
        .trace
        .iter()
        .map(|s| (s.follower[0], s.follower[1]))
        .collect();
    for (pts, c, name) in [
        (&leader, LEADER, "leader"),
        (&follower, FOLLOWER, "follower"),
    ] {
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))
            .map_err(other)?
            .label(name)
            .legend(solid(c));
    }
    // Snapshots at t = 0, every, 2 every, ... and at the last sample.
    let mut snaps = Vec::new();
    let mut next = 0.0;
    for (i, s) in r.trace.iter().enumerate() {
        if s.t + 1e-9 >= next {
            snaps.push(i);
            next += every;
        }
    }
    let last = r.trace.len() - 1;
    if snaps.last() != Some(&last) {
        snaps.push(last);
    }
    let mut marks = Vec::new();
    for &i in &snaps {
        let s = &r.trace[i];
        marks.push((s.leader[0], s.leader[1]));
        marks.push((s.follower[0], s.follower[1]));
        let (l, f) = ((s.leader[0], s.leader[1]), (s.follower[0], s.follower[1]));
        // The leader-follower link, then both robots as triangles along their headings.
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![l, f],
                BLACK.mix(0.35).stroke_width(1),
            )))
            .map_err(other)?;
        chart
            .draw_series([
                EmptyElement::at(l) + Polygon::new(triangle(s.leader[2], 13.0), LEADER.filled()),
                EmptyElement::at(f)
                    + Polygon::new(triangle(s.follower[2], 13.0), FOLLOWER.filled()),
            ])
            .map_err(other)?;
        // The time, beside the leader on the side away from the follower.
        let (dx, dy) = (l.0 - f.0, l.1 - f.1);
        let n = dx.hypot(dy).max(1e-12);
        let (ox, oy) = ((18.0 * dx / n) as i32, (-18.0 * dy / n) as i32);
        let anchor = text_anchor::Pos::new(
            if ox >= 0 {
                text_anchor::HPos::Left
            } else {
                text_anchor::HPos::Right
            },
            text_anchor::VPos::Center,
        );
        chart
            .draw_series(std::iter::once(
                EmptyElement::at(l)
                    + Text::new(
                        if i == last && r.feature_lost_at.is_some() {
                            format!("{:.1} s, lost", s.t)
                        } else {
                            format!("{:.0} s", s.t)
                        },
                        (ox, oy),
                        TextStyle::from(("sans-serif", 13.0).into_font())
                            .color(&BLACK.mix(0.8))
                            .pos(anchor),
                    ),
            ))
            .map_err(other)?;
    }
    let snap_label = format!("snapshots every {every} s");
    chart
        .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())
        .map_err(other)?
        .label(snap_label.as_str())
        .legend(|(x, y)| {
            EmptyElement::at((x + 12, y))
                + Polygon::new(triangle(0.0, 11.0), BLACK.mix(0.6).filled())
        });
    // The snapshots (robots and their time labels) weigh as much as a stretch of path.
    let mut obstacles: Vec<(f64, f64)> = leader.iter().chain(&follower).copied().collect();
    for m in &marks {
        for _ in 0..100 {
            obstacles.push(*m);
        }
    }
    let labels = ["leader".to_string(), "follower".into(), snap_label];
    let spot = legend_spot(&chart, &obstacles, &labels);
    legend(&mut chart, spot)
}

fn draw_image_errors(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    r: &RunResult,
    lo: [f64; 2],
    hi: [f64; 2],
    t_max: f64,
    opts: &FigureOptions,
) -> io::Result<()> {
    let area = titled(area, PANEL_TITLES[1])?;
    let values = r
        .trace
        .iter()
        .flat_map(|s| [s.x[0], s.x[1]])
        .chain(lo)
        .chain(hi);
    let yr = padded(values, 0.06);
    let mut chart = ChartBuilder::on(&area)
        .margin(MARGIN)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA)
        .build_cartesian_2d(0.0..t_max, yr.0..yr.1)
        .map_err(other)?;
    mesh(&mut chart, "time (s)", "normalized image-plane error")?;
    let names = ["\u{394}u", "\u{394}v"];
    let colors = [C1, C2];
    let mut obstacles = Vec::new();
    let mut labels = Vec::new();
    if opts.measured_points {
        for (k, c) in colors.into_iter().enumerate() {
            chart
                .draw_series(
                    r.trace
                        .iter()
                        .filter(|s| s.measured[k].is_finite())
                        .map(|s| Circle::new((s.t, s.measured[k]), 1, c.mix(0.3).filled())),
                )
                .map_err(other)?;
        }
    }
    for k in 0..2 {
        let pts: Vec<(f64, f64)> = r
            .trace
            .iter()
            .filter(|s| s.x[k].is_finite())
            .map(|s| (s.t, s.x[k]))
            .collect();
        chart
            .draw_series(LineSeries::new(
                pts.iter().copied(),
                colors[k].stroke_width(2),
            ))
            .map_err(other)?
            .label(names[k])
            .legend(solid(colors[k]));
        labels.push(names[k].to_string());
        obstacles.extend(pts);
    }
    for k in 0..2 {
        let label = format!(
            "{} bounds \u{3B4}1, \u{3B4}2 = {}, {}",
            names[k],
            trim(lo[k]),
            trim(hi[k])
        );
        for (i, b) in [lo[k], hi[k]].into_iter().enumerate() {
            let s = chart
                .draw_series(DashedLineSeries::new(
                    [(0.0, b), (t_max, b)],
                    10,
                    6,
                    colors[k].stroke_width(2),
                ))
                .map_err(other)?;
            if i == 0 {
                let c = colors[k];
                s.label(label.as_str()).legend(move |(x, y)| {
                    EmptyElement::at((x, y))
                        + PathElement::new(vec![(0, 0), (8, 0)], c.stroke_width(2))
                        + PathElement::new(vec![(14, 0), (24, 0)], c.stroke_width(2))
                });
            }
            obstacles.extend((0..=200).map(|j| (t_max * j as f64 / 200.0, b)));
        }
        labels.push(label);
    }
    // A controller whose bound moves (a prescribed-performance funnel) gets it drawn too.
    let first = r.trace.iter().find_map(|s| s.bounds);
    let moving = r
        .trace
        .iter()
        .filter_map(|s| s.bounds)
        .any(|b| Some(b) != first);
    if moving {
        for k in 0..2 {
            let label = format!("{} funnel of the controller", names[k]);
            for (i, side) in [0usize, 1].into_iter().enumerate() {
                let pts: Vec<(f64, f64)> = r
                    .trace
                    .iter()
                    .filter_map(|s| s.bounds.map(|b| (s.t, b[side][k])))
                    .filter(|p| p.1.is_finite())
                    .collect();
                let series = chart
                    .draw_series(DashedLineSeries::new(
                        pts.iter().copied(),
                        4,
                        4,
                        colors[k].mix(0.6).stroke_width(1),
                    ))
                    .map_err(other)?;
                if i == 0 {
                    let c = colors[k];
                    series.label(label.as_str()).legend(move |(x, y)| {
                        EmptyElement::at((x, y))
                            + PathElement::new(vec![(0, 0), (4, 0)], c.mix(0.6).stroke_width(1))
                            + PathElement::new(vec![(8, 0), (12, 0)], c.mix(0.6).stroke_width(1))
                            + PathElement::new(vec![(16, 0), (20, 0)], c.mix(0.6).stroke_width(1))
                    });
                }
                obstacles.extend(pts);
            }
            labels.push(label);
        }
    }
    if let Some(l) = loss_marker(&mut chart, r, yr, true)? {
        labels.push(l);
    }
    let spot = legend_spot(&chart, &obstacles, &labels);
    legend(&mut chart, spot)
}

/// The vertical dashed line at the feature-loss instant, labelled in the legend if `label`
/// (the label is returned).
fn loss_marker<'a, 'b: 'a>(
    chart: &mut Chart<'a, 'b>,
    r: &RunResult,
    yr: (f64, f64),
    label: bool,
) -> io::Result<Option<String>> {
    let Some(tl) = r.feature_lost_at else {
        return Ok(None);
    };
    let s = chart
        .draw_series(DashedLineSeries::new(
            [(tl, yr.0), (tl, yr.1)],
            8,
            6,
            LOSS.stroke_width(2),
        ))
        .map_err(other)?;
    if !label {
        return Ok(None);
    }
    let text = format!("{LOSS_LABEL} (t = {tl:.2} s)");
    s.label(text.as_str()).legend(|(x, y)| {
        EmptyElement::at((x, y))
            + PathElement::new(vec![(0, 0), (8, 0)], LOSS.stroke_width(2))
            + PathElement::new(vec![(14, 0), (24, 0)], LOSS.stroke_width(2))
    });
    Ok(Some(text))
}

fn draw_pair(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    title: &str,
    r: &RunResult,
    t_max: f64,
    rows: &[(f64, [f64; 2])],
    names: [&str; 2],
    y_desc: &str,
) -> io::Result<()> {
    let area = titled(area, title)?;
    let yr = padded(rows.iter().flat_map(|(_, v)| *v).chain([0.0]), 0.06);
    let mut chart = ChartBuilder::on(&area)
        .margin(MARGIN)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA)
        .build_cartesian_2d(0.0..t_max, yr.0..yr.1)
        .map_err(other)?;
    mesh(&mut chart, "time (s)", y_desc)?;
    let mut obstacles = Vec::new();
    for (k, c) in [C1, C2].into_iter().enumerate() {
        let pts: Vec<(f64, f64)> = rows
            .iter()
            .filter(|(_, v)| v[k].is_finite())
            .map(|(t, v)| (*t, v[k]))
            .collect();
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))
            .map_err(other)?
            .label(names[k])
            .legend(solid(c));
        obstacles.extend(pts);
    }
    loss_marker(&mut chart, r, yr, false)?;
    let labels = names.map(String::from);
    let spot = legend_spot(&chart, &obstacles, &labels);
    legend(&mut chart, spot)
}
