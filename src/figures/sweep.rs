//! Sweep curves: one metric over seeds as one setting moves (the prefilter order M, or a factor
//! on every noise level), one curve per solve (LS, TLS, TLS+PF, 2-step, 2-step+PF).
//!
//! What is drawn:
//! - x: the swept value, on a linear axis with whole-number ticks ([`SweepScale::Integer`], the
//!   order M) or a logarithmic one fitted to the values ([`SweepScale::Log`], the noise factor);
//! - y: the metric on a logarithmic axis (non-positive values are skipped and break a line);
//! - per curve, the 10–90 % range over the seeds as a translucent band (when
//!   [`SweepChart::bands`]; a 10th percentile of zero takes the band to the bottom edge) and the
//!   median as a line with a marker at every value (every k-th where the values are closer than
//!   a marker's width), curves told apart by colour *and* marker
//!   ([`palette::solve_style`]);
//! - the configuration's own value as a dashed grey vertical line ("current"), and the best
//!   value (given: the smallest median δλ(Ad1) of TLS+PF) as a black ring around that curve's
//!   median there, with a small filled black ▼ hanging from the top edge above it;
//! - a title and the legend above the plot, never over the data.

use plotters::coord::Shift;
use plotters::prelude::{DrawingArea, DrawingAreaErrorKind, DrawingBackend};
use plotters::style::text_anchor::{HPos, VPos};

use super::axes;
use super::legend::{self, Entry, Swatch};
use super::marks::{self, fill_polygon, Dash, Marker, Pen, Stroke};
use super::palette;
use super::text::{self, Label};
use super::{Color, FigureError, Layout, PixelRect, Style};

/// One value of the swept setting on one curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepSample {
    /// The setting's value.
    pub x: f64,
    /// Median over the seeds.
    pub median: f64,
    /// 10th percentile.
    pub p10: f64,
    /// 90th percentile.
    pub p90: f64,
}

/// One solve along the sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepCurve {
    /// The solve's label.
    pub label: String,
    /// Its samples, in order of x (a value where every seed failed is simply absent).
    pub samples: Vec<SweepSample>,
    /// Marker at each sample.
    pub marker: Marker,
    /// Colour of the line, markers and band.
    pub color: Color,
}

impl SweepCurve {
    /// A curve with the standard marker and colour of its label.
    pub fn new(label: impl Into<String>, samples: Vec<SweepSample>) -> Self {
        let label = label.into();
        let (marker, color) = palette::solve_style(&label);
        SweepCurve { label, samples, marker, color }
    }
}

/// How the swept value is laid out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SweepScale {
    /// Linear with whole-number ticks (the prefilter order M).
    Integer,
    /// Logarithmic (the noise factor).
    Log,
}

/// A sweep panel.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepChart {
    /// Title above the plot (empty: none).
    pub title: String,
    /// The swept setting ("prefilter order M").
    pub x_name: String,
    /// Its unit ("–").
    pub x_unit: String,
    /// Its axis.
    pub x_scale: SweepScale,
    /// The metric ("δλ(Ad1)").
    pub quantity: String,
    /// Its unit ("–", "1/s").
    pub unit: String,
    /// The curves, drawn in order (later ones on top).
    pub curves: Vec<SweepCurve>,
    /// Draw the 10–90 % bands.
    pub bands: bool,
    /// Legend text of the bands ("10–90 % of seeds (line: median)").
    pub band_label: String,
    /// The configuration's own value (a dashed vertical line).
    pub current: Option<f64>,
    /// Legend text of the current value ("current M = 6").
    pub current_label: String,
    /// The best value (a ring on [`SweepChart::best_curve`]'s median there).
    pub best: Option<f64>,
    /// Label of the curve the best value is judged on ("TLS+PF").
    pub best_curve: String,
    /// Legend text of the best value ("best M = 7 (smallest median δλ(Ad1), TLS+PF)").
    pub best_label: String,
    /// A note added to the legend (failed runs; empty: none).
    pub note: String,
}

/// Draws the panel on `area` and returns where the data went.
///
/// # Errors
/// [`FigureError`] when the backend fails to draw (never for any data).
pub fn draw<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, figure: &SweepChart, style: &Style) -> Result<Layout, FigureError> {
    draw_on(area, figure, style).map_err(FigureError::from_drawing)
}

/// Opacity of a band's fill.
pub const BAND_OPACITY: f64 = 0.12;
const MARKER_SIZE: f64 = 8.0;
/// Radius of the best value's ring (CSS px).
const RING: f64 = 8.0;

fn positive(v: f64) -> bool {
    v > 0.0 && v.is_finite()
}

/// The finite x extent and the positive y extent of what is drawn.
/// A data range (low, high).
type Range = (f64, f64);

fn extent(figure: &SweepChart) -> (Option<Range>, Option<Range>) {
    let grow = |e: Option<(f64, f64)>, v: f64| Some(e.map_or((v, v), |(a, b): (f64, f64)| (a.min(v), b.max(v))));
    let x_ok = |x: f64| x.is_finite() && (figure.x_scale == SweepScale::Integer || x > 0.0);
    let (mut ex, mut ey) = (None, None);
    for s in figure.curves.iter().flat_map(|c| &c.samples).filter(|s| x_ok(s.x)) {
        let ys = if figure.bands { [s.median, s.p10, s.p90] } else { [s.median; 3] };
        let mut any = false;
        for y in ys.into_iter().filter(|y| positive(*y)) {
            ey = grow(ey, y);
            any = true;
        }
        if any {
            ex = grow(ex, s.x);
        }
    }
    for x in [figure.current, figure.best].into_iter().flatten().filter(|x| x_ok(*x)) {
        ex = grow(ex, x);
    }
    (ex, ey)
}

fn entries(figure: &SweepChart) -> Vec<Entry> {
    let mut out: Vec<Entry> = figure
        .curves
        .iter()
        .filter(|c| !c.samples.is_empty())
        .map(|c| Entry::new(Swatch::Line(Stroke::solid(c.color, 1.8), Some((c.marker, MARKER_SIZE))), c.label.clone()))
        .collect();
    if figure.bands && !out.is_empty() {
        out.push(Entry::new(Swatch::Fill(palette::GREY, 0.2), figure.band_label.clone()));
    } else if !out.is_empty() {
        out.push(Entry::new(Swatch::None, "lines: median over seeds"));
    }
    if figure.current.is_some_and(f64::is_finite) {
        out.push(Entry::new(Swatch::Line(Stroke::solid(palette::GREY, 1.5).dashed(Dash::REFERENCE), None), figure.current_label.clone()));
    }
    if figure.best.is_some_and(f64::is_finite) {
        out.push(Entry::new(Swatch::Ring(palette::BLACK, 6.0), figure.best_label.clone()));
    }
    if !figure.note.is_empty() {
        out.push(Entry::new(Swatch::None, figure.note.clone()));
    }
    out
}

fn draw_on<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, figure: &SweepChart, style: &Style) -> Result<Layout, DrawingAreaErrorKind<DB::ErrorType>> {
    let (bounds, screen) = marks::cleared(area)?;

    let pad = style.px(6.0);
    let small = style.small_px();
    let body = style.body_px();
    let avail = (bounds.width() - 2.0 * pad).max(0.0);
    let title_h = if figure.title.is_empty() { 0.0 } else { text::line_height(body) + style.px(2.0) };
    let items = entries(figure);
    let placed = legend::rows(style, &items, bounds.left + pad, bounds.top + pad + title_h, avail, false);

    let plot_top = (bounds.top + pad + title_h + placed.height + style.px(8.0)).round();
    let below = axes::x_labels_height(style) + style.px(2.0) + text::line_height(body) + pad;
    let plot_bottom = (bounds.bottom - below).round().max(plot_top + 1.0);

    let (ex, ey) = extent(figure);
    let y_count = ((plot_bottom - plot_top) / style.px(30.0)).floor().max(2.0) as usize;
    let (lo, hi) = ey.unwrap_or((1.0, 10.0));
    let (y_axis, y_ticks) = axes::logarithmic(lo, hi, y_count);

    let y_title_x = bounds.left + pad + text::line_height(body) / 2.0;
    let plot_left = (bounds.left + pad + text::line_height(body) + style.px(4.0) + axes::y_labels_width(style, axes::widest_label(&y_ticks, small))).round();
    let plot_right = (bounds.right - style.px(14.0)).round().max(plot_left + 1.0);
    let (xa, xb) = ex.unwrap_or(match figure.x_scale {
        SweepScale::Integer => (1.0, 2.0),
        SweepScale::Log => (1.0, 10.0),
    });
    let mut x_count = ((plot_right - plot_left) / style.px(50.0)).floor().max(2.0) as usize;
    let (x_axis, x_ticks) = loop {
        let (axis, ticks) = match figure.x_scale {
            SweepScale::Integer => axes::integer(xa, xb, x_count),
            SweepScale::Log => axes::logarithmic_tight(xa, xb, 1.15, x_count),
        };
        if (axes::widest_label(&ticks, small) + style.px(8.0)) * ticks.values.len() as f64 <= plot_right - plot_left || x_count <= 2 {
            break (axis, ticks);
        }
        x_count -= 1;
    };
    let plot = PixelRect { left: plot_left, top: plot_top, right: plot_right, bottom: plot_bottom };
    let layout = Layout { plot, x: x_axis, y: y_axis, legend: placed.bounds };

    axes::draw_grid(&screen, style, &layout, &x_ticks, &y_ticks)?;
    if figure.bands {
        for c in &figure.curves {
            draw_band(&screen, &layout, c)?;
        }
    }
    let mut pen = Pen::new();
    if let Some(x) = figure.current.filter(|x| x.is_finite()) {
        let (px, _) = layout.to_pixel(x, y_axis.min);
        let clip = PixelRect { left: plot.left - 1.0, right: plot.right + 1.0, ..plot };
        if px.is_finite() {
            pen.polyline(&screen, style, &clip, &Stroke::solid(palette::GREY, 1.5).dashed(Dash::REFERENCE), [Some((px, plot.top)), Some((px, plot.bottom))])?;
        }
    }
    for c in &figure.curves {
        let stroke = Stroke::solid(c.color, 1.8);
        let points = c.samples.iter().map(|s| if positive(s.median) { Some(layout.to_pixel(s.x, s.median)) } else { None });
        pen.polyline(&screen, style, &plot, &stroke, points)?;
    }
    // A marker at every sample, or every k-th where samples are closer than a marker's width.
    let spacing = figure.curves.iter().filter_map(|c| {
        let xs: Vec<f64> = c.samples.iter().map(|s| layout.to_pixel(s.x, y_axis.min).0).filter(|x| x.is_finite()).collect();
        (xs.len() >= 2).then(|| (xs[xs.len() - 1] - xs[0]).abs() / (xs.len() - 1) as f64)
    });
    let spacing = spacing.fold(f64::INFINITY, f64::min);
    let every = if spacing.is_finite() && spacing > 0.0 { (style.px(MARKER_SIZE + 4.0) / spacing).ceil().clamp(1.0, 1e6) as usize } else { 1 };
    for c in &figure.curves {
        let last = c.samples.len().saturating_sub(1);
        let shown = c.samples.iter().enumerate().filter(|(k, s)| (k % every == 0 || *k == last) && positive(s.median)).map(|(_, s)| s);
        for s in shown {
            let (px, py) = layout.to_pixel(s.x, s.median);
            if plot.contains(px, py) {
                marks::marker_with_halo(&screen, style, c.marker, (px, py), MARKER_SIZE, c.color, 1.5)?;
            }
        }
    }
    if let Some(x) = figure.best.filter(|x| x.is_finite()) {
        let (px, _) = layout.to_pixel(x, y_axis.min);
        if px.is_finite() && px >= plot.left - 0.5 && px <= plot.right + 0.5 {
            let on_curve = figure
                .curves
                .iter()
                .find(|c| c.label == figure.best_curve)
                .and_then(|c| c.samples.iter().find(|s| (s.x - x).abs() <= 1e-9 * x.abs().max(1.0) && positive(s.median)));
            if let Some(s) = on_curve {
                marks::ring(&screen, style, layout.to_pixel(s.x, s.median), RING, palette::BLACK)?;
            }
            // a filled ▼ hanging from the top edge (the 2-step marker is an open one)
            let (w, h) = (style.px(5.0), style.px(8.0));
            fill_polygon(&screen, &[(px - w, plot.top + 1.0), (px + w, plot.top + 1.0), (px, plot.top + 1.0 + h)], palette::BLACK, 1.0)?;
        }
    }
    axes::draw_frame(&screen, style, &layout, &x_ticks, &y_ticks)?;
    let x_title = axes::axis_title(&figure.x_name, &figure.x_unit, 0);
    let y_title = axes::axis_title(&figure.quantity, &figure.unit, 0);
    let centre = (plot.top + plot.bottom) / 2.0;
    let y_room = 2.0 * (centre - bounds.top).min(bounds.bottom - centre) - 2.0 * pad;
    let y_title = text::fit(&y_title, body, false, y_room);
    axes::draw_titles(&screen, style, &plot, &x_title, &y_title, y_title_x)?;
    if ey.is_none() {
        let l = Label { color: palette::GREY, ..Label::new(body, HPos::Center, VPos::Center) };
        text::draw(&screen, style, "no data", ((plot.left + plot.right) / 2.0, centre), &l)?;
    }
    let title = Label::new(body, HPos::Left, VPos::Center).bold();
    let title_text = text::fit(&figure.title, body, true, avail);
    text::draw(&screen, style, &title_text, (bounds.left + pad, bounds.top + pad + text::line_height(body) / 2.0), &title)?;
    legend::draw(&screen, style, &items, &placed)?;
    Ok(layout)
}

/// The 10–90 % band of one curve: one polygon per run of samples with a positive 90th
/// percentile, its lower edge at the bottom of the plot where the 10th is not positive.
fn draw_band<DB: DrawingBackend>(screen: &DrawingArea<DB, Shift>, layout: &Layout, c: &SweepCurve) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let p = layout.plot;
    let clamp = |(x, y): (f64, f64)| (x.clamp(p.left, p.right), y.clamp(p.top, p.bottom));
    let mut run: Vec<&SweepSample> = Vec::new();
    let flush = |run: &mut Vec<&SweepSample>| -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        if run.len() >= 2 {
            let upper = run.iter().map(|s| clamp(layout.to_pixel(s.x, s.p90)));
            let lower = run.iter().rev().map(|s| if positive(s.p10) { clamp(layout.to_pixel(s.x, s.p10)) } else { clamp((layout.to_pixel(s.x, s.p90).0, p.bottom)) });
            let polygon: Vec<(f64, f64)> = upper.chain(lower).collect();
            fill_polygon(screen, &polygon, c.color, BAND_OPACITY)?;
        }
        run.clear();
        Ok(())
    };
    for s in &c.samples {
        let (px, _) = layout.to_pixel(s.x, layout.y.min);
        if positive(s.p90) && px.is_finite() {
            run.push(s);
        } else {
            flush(&mut run)?;
        }
    }
    flush(&mut run)
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    fn chart(curves: Vec<SweepCurve>, scale: SweepScale) -> SweepChart {
        SweepChart {
            title: String::new(),
            x_name: "M".into(),
            x_unit: "–".into(),
            x_scale: scale,
            quantity: "δλ(Ad1)".into(),
            unit: "–".into(),
            curves,
            bands: true,
            band_label: "10–90 %".into(),
            current: Some(6.0),
            current_label: "current".into(),
            best: None,
            best_curve: "TLS+PF".into(),
            best_label: "best".into(),
            note: String::new(),
        }
    }

    #[test]
    fn the_extent_takes_positive_values_and_the_marked_settings() {
        let s = |x: f64, m: f64| SweepSample { x, median: m, p10: m / 2.0, p90: m * 2.0 };
        let c = chart(vec![SweepCurve::new("LS", vec![s(1.0, 0.1), s(2.0, 0.0), s(12.0, 0.01)])], SweepScale::Integer);
        let (ex, ey) = extent(&c);
        let same = |e: Option<(f64, f64)>, a: f64, b: f64| e.is_some_and(|(x, y)| (x - a).abs() < 1e-12 && (y - b).abs() < 1e-12);
        assert!(same(ex, 1.0, 12.0), "{ex:?}");
        let (lo, hi) = ey.unwrap_or((f64::NAN, f64::NAN));
        assert!((lo - 0.005).abs() < 1e-12 && (hi - 0.2).abs() < 1e-12);
        // a log axis has no place for x ≤ 0
        let c = chart(vec![SweepCurve::new("LS", vec![s(0.0, 0.1), s(2.0, 0.1)])], SweepScale::Log);
        assert!(same(extent(&c).0, 2.0, 6.0));
    }
}
