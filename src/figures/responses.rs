//! Responses on the plant: the body pitch θb(t) of the nonlinear robot under each gain (the
//! identified controllers on the plant), from a tilted start.
//!
//! What is drawn:
//! - per gain, the nonlinear robot's response as a solid line in its colour, with its marker
//!   repeated along the line (staggered between gains) so that gains are told apart by shape as
//!   well as colour; a gain whose robot fell stops at its fall time, with a "×" there;
//! - for the gains asked for, a model's prediction (the caller says which) in the same colour,
//!   dashed, wider than the lines and over them on a pale underlay, so that it shows where it
//!   runs along a solid line;
//! - the fall bound ±bound as two dashed horizontal lines (when the data come within half of it
//!   or a robot fell; otherwise the legend says it is off scale);
//! - x "time (s)", y "θb (°)" (the caller converts to degrees), tightly fitted to the data and
//!   never beyond 1.25 × the bound (a diverging linear response is clipped at the frame);
//! - the legend right of the plot when the panel is wide enough, else above it.

use plotters::coord::Shift;
use plotters::prelude::{DrawingArea, DrawingAreaErrorKind, DrawingBackend};
use plotters::style::text_anchor::{HPos, VPos};

use super::axes;
use super::legend::{self, Entry, Swatch};
use super::marks::{self, Dash, Marker, Pen, Stroke};
use super::palette;
use super::text::{self, Label};
use super::{Color, FigureError, Layout, PixelRect, Style};

/// The response of the plant under one gain.
#[derive(Debug, Clone, PartialEq)]
pub struct Response<'a> {
    /// The gain's label (`model`, `F0`, `TLS+PF`, …).
    pub label: String,
    /// Sample times (s); the shorter of this and `values` sets the line's length.
    pub time: &'a [f64],
    /// The nonlinear robot's values (in the panel's unit).
    pub values: Vec<f64>,
    /// A linear model's values, drawn dashed (`None`: not shown).
    pub linear: Option<Vec<f64>>,
    /// The legend text of the dashed line ("TLS+PF: its identified model predicts").
    pub linear_label: String,
    /// When the robot fell (s): the line ends there, with a marker.
    pub fell_at: Option<f64>,
    /// Marker along the line.
    pub marker: Marker,
    /// Colour.
    pub color: Color,
}

/// A responses panel.
#[derive(Debug, Clone, PartialEq)]
pub struct Responses<'a> {
    /// Title above the plot (empty: none).
    pub title: String,
    /// The quantity ("θb").
    pub quantity: String,
    /// Its unit ("°").
    pub unit: String,
    /// The gains, drawn in order (later ones on top).
    pub lines: Vec<Response<'a>>,
    /// The fall bound (in the panel's unit), drawn at ±bound.
    pub bound: Option<f64>,
    /// Legend text of the bound ("fall bound ±30°").
    pub bound_label: String,
}

/// Draws the panel on `area` and returns where the data went.
///
/// # Errors
/// [`FigureError`] when the backend fails to draw (never for any data).
pub fn draw<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, figure: &Responses<'_>, style: &Style) -> Result<Layout, FigureError> {
    draw_on(area, figure, style).map_err(FigureError::from_drawing)
}

const MARKER_SIZE: f64 = 8.0;
/// Width of a dashed prediction (CSS px): wider than the solid lines (1.6).
const PREDICTED_WIDTH: f64 = 2.6;
const FELL: (Marker, f64) = (Marker::Cross, 13.0);
/// Markers along a line: about this many over the time axis.
const MARKS_PER_LINE: f64 = 8.0;

fn usable_bound(figure: &Responses<'_>) -> Option<f64> {
    figure.bound.filter(|b| b.is_finite() && *b > 0.0).map(|b| b.min(1e300))
}

/// The samples of `line` that are drawn: up to its fall time.
fn drawn_len(line: &Response<'_>) -> usize {
    let n = line.time.len().min(line.values.len());
    match line.fell_at.filter(|t| t.is_finite()) {
        Some(tf) => line.time[..n].partition_point(|&t| t <= tf + 1e-9 * tf.abs().max(1.0)).max(1).min(n),
        None => n,
    }
}

/// (time extent, value extent, whether the bound is shown).
/// A data range (low, high).
type Range = (f64, f64);

fn extent(figure: &Responses<'_>) -> (Option<Range>, Option<Range>, bool) {
    let grow = |e: Option<(f64, f64)>, v: f64| Some(e.map_or((v, v), |(a, b): (f64, f64)| (a.min(v), b.max(v))));
    let bound = usable_bound(figure);
    let cap = bound.map_or(f64::INFINITY, |b| 1.25 * b);
    let (mut et, mut ev) = (None, None);
    for line in &figure.lines {
        let n = drawn_len(line);
        for (t, v) in line.time.iter().zip(&line.values).take(n) {
            if t.is_finite() && v.is_finite() {
                et = grow(et, *t);
                ev = grow(ev, v.clamp(-cap, cap));
            }
        }
        if let Some(lin) = &line.linear {
            for (t, v) in line.time.iter().zip(lin) {
                if t.is_finite() && v.is_finite() {
                    et = grow(et, *t);
                    ev = grow(ev, v.clamp(-cap, cap));
                }
            }
        }
    }
    let fell = figure.lines.iter().any(|l| l.fell_at.is_some());
    let show_bound = match (bound, ev) {
        (Some(b), Some((lo, hi))) => fell || lo.abs().max(hi.abs()) >= 0.5 * b,
        (Some(_), None) => false,
        (None, _) => false,
    };
    if let (true, Some(b)) = (show_bound, bound) {
        ev = grow(grow(ev, -b), b);
    }
    if ev.is_some() {
        ev = grow(ev, 0.0);
    }
    (et, ev, show_bound)
}

fn entries(figure: &Responses<'_>, show_bound: bool) -> Vec<Entry> {
    let mut out = Vec::new();
    for l in &figure.lines {
        out.push(Entry::new(Swatch::Line(Stroke::solid(l.color, 1.6), Some((l.marker, MARKER_SIZE))), l.label.clone()));
        if l.linear.is_some() {
            out.push(Entry::new(Swatch::Line(Stroke::solid(l.color, PREDICTED_WIDTH).dashed(Dash::REFERENCE), None), l.linear_label.clone()));
        }
    }
    if figure.lines.iter().any(|l| l.fell_at.is_some()) {
        out.push(Entry::new(Swatch::Mark(FELL.0, palette::BLACK, 11.0), "fell (line ends)"));
    }
    if usable_bound(figure).is_some() {
        if show_bound {
            out.push(Entry::new(Swatch::Line(Stroke::solid(palette::UNIT_CIRCLE, 1.0).dashed(Dash::REFERENCE), None), figure.bound_label.clone()));
        } else {
            out.push(Entry::new(Swatch::None, format!("{} (off scale)", figure.bound_label)));
        }
    }
    out
}

fn draw_on<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, figure: &Responses<'_>, style: &Style) -> Result<Layout, DrawingAreaErrorKind<DB::ErrorType>> {
    let (bounds, screen) = marks::cleared(area)?;

    let pad = style.px(6.0);
    let small = style.small_px();
    let body = style.body_px();
    let (et, ev, show_bound) = extent(figure);
    let items = entries(figure, show_bound);
    let title_h = if figure.title.is_empty() { 0.0 } else { text::line_height(body) + style.px(4.0) };

    // Legend beside the plot when it takes at most a third of a wide panel, else above it.
    let column_w = (legend::widest(style, &items) + style.px(1.0)).min(0.34 * bounds.width());
    let beside = bounds.width() >= style.px(480.0) && !items.is_empty();
    let (placed, plot_top, right_edge) = if beside {
        let left = bounds.right - pad - column_w;
        let p = legend::column(style, &items, left, bounds.top + pad + title_h + style.px(4.0), column_w);
        (p, (bounds.top + pad + title_h + style.px(8.0)).round(), left - style.px(16.0))
    } else {
        let p = legend::rows(style, &items, bounds.left + pad, bounds.top + pad + title_h, (bounds.width() - 2.0 * pad).max(0.0), false);
        let top = (bounds.top + pad + title_h + p.height + style.px(8.0)).round();
        (p, top, bounds.right - style.px(14.0))
    };
    let below = axes::x_labels_height(style) + style.px(2.0) + text::line_height(body) + pad;
    let plot_bottom = (bounds.bottom - below).round().max(plot_top + 1.0);
    let y_count = ((plot_bottom - plot_top) / style.px(35.0)).floor().max(2.0) as usize;
    let (y_axis, y_ticks) = match ev {
        Some((lo, hi)) => axes::linear(lo, hi, y_count, false),
        None => axes::linear(-1.0, 1.0, y_count, false),
    };
    let y_title_x = bounds.left + pad + text::line_height(body) / 2.0;
    let plot_left = (bounds.left + pad + text::line_height(body) + style.px(4.0) + axes::y_labels_width(style, axes::widest_label(&y_ticks, small))).round();
    let mut plot_right = right_edge.round().max(plot_left + 1.0);
    let (t0, t1) = et.unwrap_or((0.0, 1.0));
    let mut x_count = ((plot_right - plot_left) / style.px(60.0)).floor().max(2.0) as usize;
    let (x_axis, x_ticks) = loop {
        let (axis, ticks) = axes::linear(t0, t1, x_count, true);
        if (axes::widest_label(&ticks, small) + style.px(8.0)) * ticks.values.len() as f64 <= plot_right - plot_left || x_count <= 2 {
            break (axis, ticks);
        }
        x_count -= 1;
    };
    if !beside {
        if let Some(last) = x_ticks.labels.last() {
            let overhang = text::width(last, small, false) / 2.0 + style.px(2.0);
            plot_right = (bounds.right - overhang.max(style.px(10.0))).round().max(plot_left + 1.0);
        }
    }
    let plot = PixelRect { left: plot_left, top: plot_top, right: plot_right, bottom: plot_bottom };
    let layout = Layout { plot, x: x_axis, y: y_axis, legend: placed.bounds };

    axes::draw_grid(&screen, style, &layout, &x_ticks, &y_ticks)?;
    let mut pen = Pen::new();
    if let (true, Some(b)) = (show_bound, usable_bound(figure)) {
        let stroke = Stroke::solid(palette::UNIT_CIRCLE, 1.0).dashed(Dash::REFERENCE);
        let clip = PixelRect { top: plot.top - 1.0, bottom: plot.bottom + 1.0, ..plot };
        for v in [b, -b] {
            let (_, py) = layout.to_pixel(x_axis.min, v);
            pen.polyline(&screen, style, &clip, &stroke, [Some((plot.left, py)), Some((plot.right, py))])?;
        }
    }
    let n_lines = figure.lines.len().max(1) as f64;
    for line in &figure.lines {
        let n = drawn_len(line);
        let stroke = Stroke::solid(line.color, 1.6);
        pen.polyline(&screen, style, &plot, &stroke, line.time.iter().zip(&line.values).take(n).map(|(t, v)| Some(layout.to_pixel(*t, *v))))?;
    }
    // The predictions over the lines, each on a pale underlay: where one runs along a solid line
    // (the model and the robot agree) its dashes still show.
    for line in &figure.lines {
        if let Some(lin) = &line.linear {
            let points = || line.time.iter().zip(lin).map(|(t, v)| Some(layout.to_pixel(*t, *v)));
            pen.polyline(&screen, style, &plot, &Stroke::solid(palette::BACKGROUND, PREDICTED_WIDTH + 2.0), points())?;
            pen.polyline(&screen, style, &plot, &Stroke::solid(line.color, PREDICTED_WIDTH).dashed(Dash::REFERENCE), points())?;
        }
    }
    for (i, line) in figure.lines.iter().enumerate() {
        let n = drawn_len(line);
        // markers every (t1 − t0)/8, shifted by i/n of a step so that gains do not share them
        let step = (t1 - t0) / MARKS_PER_LINE;
        if step > 0.0 && step.is_finite() && n > 0 {
            let times = &line.time[..n];
            let last = times[n - 1];
            for j in 0..=MARKS_PER_LINE as usize {
                let t = t0 + step * (j as f64 + (i as f64 + 0.5) / n_lines);
                if t > t1 || t > last {
                    break;
                }
                let k = times.partition_point(|&s| s < t).min(n - 1);
                if let (Some(&tk), Some(&v)) = (times.get(k), line.values.get(k)) {
                    let c = layout.to_pixel(tk, v);
                    if plot.contains(c.0, c.1) && (line.fell_at.is_none() || k + 1 < n) {
                        marks::marker_with_halo(&screen, style, line.marker, c, MARKER_SIZE, line.color, 1.2)?;
                    }
                }
            }
        }
        if line.fell_at.is_some() && n > 0 {
            if let (Some(&t), Some(&v)) = (line.time.get(n - 1), line.values.get(n - 1)) {
                let (px, py) = layout.to_pixel(t, v);
                if px.is_finite() && py.is_finite() {
                    let c = (px.clamp(plot.left, plot.right), py.clamp(plot.top, plot.bottom));
                    marks::marker_with_halo(&screen, style, FELL.0, c, FELL.1, line.color, 1.5)?;
                }
            }
        }
    }
    axes::draw_frame(&screen, style, &layout, &x_ticks, &y_ticks)?;
    let x_title = axes::axis_title("time", "s", x_ticks.exponent);
    let y_title = axes::axis_title(&figure.quantity, &figure.unit, y_ticks.exponent);
    axes::draw_titles(&screen, style, &plot, &x_title, &y_title, y_title_x)?;
    if ev.is_none() {
        let l = Label { color: palette::GREY, ..Label::new(body, HPos::Center, VPos::Center) };
        text::draw(&screen, style, "no data", ((plot.left + plot.right) / 2.0, (plot.top + plot.bottom) / 2.0), &l)?;
    }
    let title = Label::new(body, HPos::Left, VPos::Center).bold();
    let title_text = text::fit(&figure.title, body, true, bounds.width() - 2.0 * pad);
    text::draw(&screen, style, &title_text, (bounds.left + pad, bounds.top + pad + text::line_height(body) / 2.0), &title)?;
    legend::draw(&screen, style, &items, &placed)?;
    Ok(layout)
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    fn response(time: &[f64], values: Vec<f64>, fell_at: Option<f64>) -> Response<'_> {
        Response { label: "LS".into(), time, values, linear: None, linear_label: String::new(), fell_at, marker: Marker::Square, color: palette::ORANGE }
    }

    #[test]
    fn a_line_that_fell_is_drawn_up_to_its_fall_time() {
        let t: Vec<f64> = (0..11).map(|k| k as f64 * 0.1).collect();
        let r = response(&t, vec![5.0; 11], Some(0.3));
        assert_eq!(drawn_len(&r), 4, "samples at 0, 0.1, 0.2 and 0.3 s");
        assert_eq!(drawn_len(&response(&t, vec![5.0; 6], None)), 6, "the shorter of time and values");
        assert_eq!(drawn_len(&response(&t, vec![], Some(0.3))), 0);
        assert_eq!(drawn_len(&response(&t, vec![5.0; 11], Some(-1.0))), 1, "a fall before the start keeps the first sample");
    }

    #[test]
    fn the_bound_is_shown_when_the_data_come_near_it_or_a_robot_fell() {
        let t = [0.0, 1.0];
        let fig = |values: Vec<f64>, fell: Option<f64>| Responses { title: String::new(), quantity: "θb".into(), unit: "°".into(), lines: vec![response(&t, values, fell)], bound: Some(30.0), bound_label: "bound".into() };
        assert!(!extent(&fig(vec![5.0, 1.0], None)).2);
        assert!(extent(&fig(vec![5.0, 20.0], None)).2);
        let (_, ev, shown) = extent(&fig(vec![5.0, 1e9], Some(1.0)));
        assert!(shown);
        let (lo, hi) = ev.unwrap_or((f64::NAN, f64::NAN));
        assert!(lo <= -30.0 && (hi - 37.5).abs() < 1e-9, "{lo} {hi}: capped at 1.25 × the bound");
    }
}
