//! A time-series panel: several lines against time, with the data window shaded.
//!
//! Used for Fig. 2 of \[SY17\] (measurement noise on θw, θb and φ, raw and prefiltered), Fig. 3
//! (the exciting signals v1, v2 in V, raw and prefiltered) and Fig. 4 (the closed-loop response of
//! each of the six states, measured and true); [`super::from_run`] builds each from a run.
//!
//! What is drawn:
//! - the x axis "time (s)", fitted tightly to the data; the y axis "⟨quantity⟩ (⟨unit⟩)" on round
//!   ticks, with a power-of-ten factor moved into its title when the values are tiny or huge
//!   ("ε θb (×10⁻⁴ rad)"), or on decades when [`TimeSeries::log_y`] is set (non-positive values
//!   are then skipped and break the line);
//! - the data window `[start·h, (start + length)·h]` (s) as a faint band *and* two dashed edges in
//!   a colour of ≥ 3:1 contrast, since the fill alone cannot be seen by everyone;
//! - each line in its colour, width and dash, breaking at non-finite values (a vertex with no
//!   neighbour is drawn as a dot, so a single sample still shows);
//! - a title and a legend row above the plot area (on the title's line when both fit, else
//!   below it, wrapping as needed), never over the data.

use plotters::coord::Shift;
use plotters::prelude::{DrawingArea, DrawingAreaErrorKind, DrawingBackend};
use plotters::style::text_anchor::{HPos, VPos};

use super::axes;
use super::marks::{fill_rect, Dash, Pen, Stroke};
use super::palette;
use super::text::{self, Label};
use super::{Color, FigureError, Layout, PixelRect, Style};

/// A view of one channel of a flat, sample-major buffer (or of a plain slice): value `k` is
/// `data[k · stride + offset]`. Borrowed, so nothing is copied to draw it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Samples<'a> {
    data: &'a [f64],
    stride: usize,
    offset: usize,
}

impl<'a> Samples<'a> {
    /// Every value of `data`, in order.
    pub fn new(data: &'a [f64]) -> Self {
        Samples { data, stride: 1, offset: 0 }
    }

    /// Channel `index` of `data` holding `width` values per sample (empty when `index ≥ width`).
    pub fn channel(data: &'a [f64], width: usize, index: usize) -> Self {
        if index >= width {
            return Samples { data: &[], stride: 1, offset: 0 };
        }
        Samples { data, stride: width, offset: index }
    }

    /// Number of values.
    pub fn len(&self) -> usize {
        self.data.len().saturating_sub(self.offset).div_ceil(self.stride.max(1))
    }

    /// True when there are no values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Value `k`, if there is one.
    pub fn get(&self, k: usize) -> Option<f64> {
        k.checked_mul(self.stride).and_then(|i| i.checked_add(self.offset)).and_then(|i| self.data.get(i)).copied()
    }

    /// The values in order.
    pub fn iter(&self) -> impl Iterator<Item = f64> + 'a {
        self.data.get(self.offset..).unwrap_or(&[]).iter().step_by(self.stride.max(1)).copied()
    }
}

impl<'a> From<&'a [f64]> for Samples<'a> {
    fn from(data: &'a [f64]) -> Self {
        Samples::new(data)
    }
}

impl<'a> From<&'a Vec<f64>> for Samples<'a> {
    fn from(data: &'a Vec<f64>) -> Self {
        Samples::new(data)
    }
}

/// One line of a panel: `values[k]` at `time[k]` (s); the shorter of the two sets the length.
#[derive(Debug, Clone, PartialEq)]
pub struct Line<'a> {
    /// Legend text (an empty label has no legend entry).
    pub label: String,
    /// Sample times (s).
    pub time: &'a [f64],
    /// Values, in the panel's unit.
    pub values: Samples<'a>,
    /// Colour (see [`palette`]).
    pub color: Color,
    /// Width (CSS px).
    pub width: f64,
    /// Dash pattern, if any.
    pub dash: Option<Dash>,
}

impl<'a> Line<'a> {
    /// A solid line 1.5 CSS px wide.
    pub fn new(label: impl Into<String>, time: &'a [f64], values: impl Into<Samples<'a>>, color: Color) -> Self {
        Line { label: label.into(), time, values: values.into(), color, width: 1.5, dash: None }
    }

    /// The same line, `width` CSS px wide.
    pub fn width(mut self, width: f64) -> Self {
        self.width = width;
        self
    }

    /// The same line, dashed.
    pub fn dashed(mut self, dash: Dash) -> Self {
        self.dash = Some(dash);
        self
    }

    /// (t, v) pairs.
    fn points(&self) -> impl Iterator<Item = (f64, f64)> + 'a {
        self.time.iter().copied().zip(self.values.iter())
    }
}

/// A time-series panel (Figs. 2–4).
#[derive(Debug, Clone, PartialEq)]
pub struct TimeSeries<'a> {
    /// Title above the plot ("ε on θb (body pitch)").
    pub title: String,
    /// The quantity on the y axis ("ε θb").
    pub quantity: String,
    /// Its unit ("rad", "rad/s", "V"); always shown in the y-axis title when not empty.
    pub unit: String,
    /// The lines, drawn in order (later ones on top).
    pub lines: Vec<Line<'a>>,
    /// The data window `[t0, t1]` (s), shaded with dashed edges.
    pub band: Option<[f64; 2]>,
    /// Logarithmic y axis (non-positive values are skipped).
    pub log_y: bool,
    /// The x values count samples k, not seconds (a record without a sampling period).
    pub x_in_samples: bool,
}

/// Draws the panel on `area` and returns where the data went.
///
/// # Errors
/// [`FigureError`] when the backend fails to draw (never for any data).
pub fn draw<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, figure: &TimeSeries<'_>, style: &Style) -> Result<Layout, FigureError> {
    draw_on(area, figure, style).map_err(FigureError::from_drawing)
}

/// The finite extent of the lines (values > 0 only on a logarithmic axis): one pass per line.
fn extent(figure: &TimeSeries<'_>) -> Option<[f64; 4]> {
    let mut e: Option<[f64; 4]> = None;
    for line in &figure.lines {
        for (t, v) in line.points() {
            if t.is_finite() && v.is_finite() && (!figure.log_y || v > 0.0) {
                e = Some(match e {
                    None => [t, t, v, v],
                    Some([a, b, c, d]) => [a.min(t), b.max(t), c.min(v), d.max(v)],
                });
            }
        }
    }
    e
}

/// Where each legend entry goes: (x of the swatch, y of the row's centre), and the box of all.
struct LegendPlan {
    items: Vec<(f64, f64)>,
    /// The entries' text, shortened where a label alone is wider than the panel.
    labels: Vec<String>,
    bounds: PixelRect,
    /// Bottom of the title-and-legend block (px).
    bottom: f64,
}

const SWATCH: f64 = 18.0;
const SWATCH_GAP: f64 = 5.0;
const ITEM_GAP: f64 = 14.0;

/// Lays out the title and the legend rows above the plot area, inside `bounds`.
fn plan_header(figure: &TimeSeries<'_>, style: &Style, bounds: &PixelRect) -> LegendPlan {
    let pad = style.px(6.0);
    let small = style.small_px();
    let body = style.body_px();
    let avail = (bounds.width() - 2.0 * pad).max(0.0);
    let title_w = text::width(&figure.title, body, true);
    let title_h = if figure.title.is_empty() { 0.0 } else { text::line_height(body) };
    let swatch = style.px(SWATCH + SWATCH_GAP);
    let labels: Vec<String> = figure.lines.iter().filter(|l| !l.label.is_empty()).map(|l| text::fit(&l.label, small, false, avail - swatch).into_owned()).collect();
    let widths: Vec<f64> = labels.iter().map(|l| swatch + text::width(l, small, false)).collect();
    let gap = style.px(ITEM_GAP);
    let total: f64 = widths.iter().sum::<f64>() + gap * (widths.len().saturating_sub(1)) as f64;
    let row_h = text::line_height(small).max(title_h);
    let top = bounds.top + pad;
    let right = bounds.right - pad;
    let mut items = Vec::with_capacity(widths.len());
    let mut legend = PixelRect::default();
    if widths.is_empty() {
        return LegendPlan { items, labels, bounds: legend, bottom: top + title_h };
    }
    let same_line = figure.title.is_empty() || title_w + style.px(16.0) + total <= avail;
    // Rows of entries, right-aligned; the first row shares the title's line when it fits.
    let mut rows: Vec<(usize, usize, f64)> = Vec::new();
    let mut start = 0;
    let mut width = 0.0;
    for (i, w) in widths.iter().enumerate() {
        let next = if i == start { *w } else { width + gap + w };
        if i > start && next > avail {
            rows.push((start, i, width));
            start = i;
            width = *w;
        } else {
            width = next;
        }
    }
    rows.push((start, widths.len(), width));
    let first_y = if same_line { top } else { top + title_h + style.px(2.0) };
    for (r, &(a, b, w)) in rows.iter().enumerate() {
        let y = first_y + r as f64 * text::line_height(small) + row_h / 2.0;
        let mut x = (right - w).max(bounds.left + pad);
        for (wi, label) in widths.iter().zip(&labels).take(b).skip(a) {
            items.push((x, y));
            let h = text::line_height(small);
            let mark = PixelRect { left: x, top: y - h / 2.0, right: x + style.px(SWATCH), bottom: y + h / 2.0 };
            let words = Label::new(small, HPos::Left, VPos::Center).bounds(label, x + swatch, y);
            legend = legend.union(&mark).union(&words);
            x += wi + gap;
        }
    }
    let legend_bottom = first_y + rows.len() as f64 * text::line_height(small) + (row_h - text::line_height(small));
    LegendPlan { items, labels, bounds: legend, bottom: legend_bottom.max(top + title_h) }
}

fn draw_on<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, figure: &TimeSeries<'_>, style: &Style) -> Result<Layout, DrawingAreaErrorKind<DB::ErrorType>> {
    let (bounds, screen) = super::marks::cleared(area)?;

    let pad = style.px(6.0);
    let small = style.small_px();
    let body = style.body_px();
    let header = plan_header(figure, style, &bounds);

    // Vertical layout: header, plot, tick labels, x-axis title.
    let plot_top = (header.bottom + style.px(8.0)).round();
    let below = axes::x_labels_height(style) + style.px(2.0) + text::line_height(body) + pad;
    let plot_bottom = (bounds.bottom - below).round().max(plot_top + 1.0);

    let data = extent(figure);
    let (x_lo, x_hi) = match (data, figure.band) {
        (Some([a, b, _, _]), _) => (a, b),
        (None, Some([a, b])) if a.is_finite() && b.is_finite() && a < b => (a, b),
        _ => (0.0, 1.0),
    };
    let y_count = ((plot_bottom - plot_top) / style.px(35.0)).floor().max(2.0) as usize;
    let (y_axis, y_ticks) = match (figure.log_y, data) {
        (true, Some([_, _, lo, hi])) => axes::logarithmic(lo, hi, y_count),
        (true, None) => axes::logarithmic(1.0, 10.0, y_count),
        (false, Some([_, _, lo, hi])) => axes::linear(lo, hi, y_count, false),
        (false, None) => axes::linear(-1.0, 1.0, y_count, false),
    };

    // Horizontal layout: y-axis title, tick labels, plot; the last x label may overhang.
    let y_title_x = bounds.left + pad + text::line_height(body) / 2.0;
    let plot_left = (bounds.left + pad + text::line_height(body) + style.px(4.0) + axes::y_labels_width(style, axes::widest_label(&y_ticks, small))).round();
    let mut plot_right = (bounds.right - style.px(14.0)).round().max(plot_left + 1.0);
    let mut x_count = ((plot_right - plot_left) / style.px(60.0)).floor().max(2.0) as usize;
    let (x_axis, x_ticks) = loop {
        let (axis, ticks) = axes::linear(x_lo, x_hi, x_count, true);
        let widest = axes::widest_label(&ticks, small) + style.px(8.0);
        if widest * ticks.values.len() as f64 <= plot_right - plot_left || x_count <= 2 {
            break (axis, ticks);
        }
        x_count -= 1;
    };
    if let Some(last) = x_ticks.labels.last() {
        let overhang = text::width(last, small, false) / 2.0 + style.px(2.0);
        plot_right = (bounds.right - overhang.max(style.px(10.0))).round().max(plot_left + 1.0);
    }

    let plot = PixelRect { left: plot_left, top: plot_top, right: plot_right, bottom: plot_bottom };
    let layout = Layout { plot, x: x_axis, y: y_axis, legend: header.bounds };

    draw_band(&screen, style, &layout, figure.band)?;
    axes::draw_grid(&screen, style, &layout, &x_ticks, &y_ticks)?;
    draw_band_edges(&screen, style, &layout, figure.band)?;
    draw_lines(&screen, style, &layout, figure)?;
    axes::draw_frame(&screen, style, &layout, &x_ticks, &y_ticks)?;
    let x_title = if figure.x_in_samples { axes::axis_title("sample k", "", x_ticks.exponent) } else { axes::axis_title("time", "s", x_ticks.exponent) };
    let y_title = axes::axis_title(&figure.quantity, &figure.unit, y_ticks.exponent);
    // The y title is centred on the plot area and may use the panel's height around it.
    let centre = (plot.top + plot.bottom) / 2.0;
    let y_room = 2.0 * (centre - bounds.top).min(bounds.bottom - centre) - 2.0 * pad;
    let y_title = text::fit(&y_title, body, false, y_room);
    axes::draw_titles(&screen, style, &plot, &x_title, &y_title, y_title_x)?;
    if data.is_none() {
        let l = Label::new(body, HPos::Center, VPos::Center);
        text::draw(&screen, style, "no data", ((plot.left + plot.right) / 2.0, (plot.top + plot.bottom) / 2.0), &l)?;
    }
    let title = Label::new(body, HPos::Left, VPos::Center).bold();
    let title_y = bounds.top + pad + text::line_height(body) / 2.0;
    let title_text = text::fit(&figure.title, body, true, bounds.width() - 2.0 * pad);
    text::draw(&screen, style, &title_text, (bounds.left + pad, title_y), &title)?;
    draw_legend(&screen, style, figure, &header)?;
    Ok(layout)
}

/// The faint fill of the data window, inside the plot area.
fn draw_band<DB: DrawingBackend>(screen: &DrawingArea<DB, Shift>, _style: &Style, layout: &Layout, band: Option<[f64; 2]>) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let Some([a, b]) = band else { return Ok(()) };
    let p = &layout.plot;
    let (pa, _) = layout.to_pixel(a.min(b), layout.y.min);
    let (pb, _) = layout.to_pixel(a.max(b), layout.y.min);
    if !(pa.is_finite() && pb.is_finite()) {
        return Ok(());
    }
    let r = PixelRect { left: pa.max(p.left), top: p.top, right: pb.min(p.right), bottom: p.bottom };
    fill_rect(screen, &r, palette::BAND, palette::BAND_OPACITY)
}

/// The two dashed edges of the data window (where they fall inside the plot area).
fn draw_band_edges<DB: DrawingBackend>(screen: &DrawingArea<DB, Shift>, style: &Style, layout: &Layout, band: Option<[f64; 2]>) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let Some(edges) = band else { return Ok(()) };
    let p = &layout.plot;
    let stroke = Stroke::solid(palette::BAND_EDGE, 1.0).dashed(Dash::REFERENCE);
    let mut pen = Pen::new();
    // Widened by a pixel so that an edge on the frame (a window reaching the record's end) shows.
    let clip = PixelRect { left: p.left - 1.0, right: p.right + 1.0, ..*p };
    for t in edges {
        let (px, _) = layout.to_pixel(t, layout.y.min);
        if px.is_finite() && px >= clip.left && px <= clip.right {
            pen.polyline(screen, style, &clip, &stroke, [Some((px, p.top)), Some((px, p.bottom))])?;
        }
    }
    Ok(())
}

/// Every line, clipped to the plot area, breaking at non-finite (and, on a logarithmic axis,
/// non-positive) values.
fn draw_lines<DB: DrawingBackend>(screen: &DrawingArea<DB, Shift>, style: &Style, layout: &Layout, figure: &TimeSeries<'_>) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let mut pen = Pen::new();
    let log = figure.log_y;
    for line in &figure.lines {
        let stroke = Stroke { color: line.color, width: line.width, dash: line.dash, opacity: 1.0 };
        let points = line.points().map(|(t, v)| if log && v <= 0.0 { None } else { Some(layout.to_pixel(t, v)) });
        pen.polyline(screen, style, &layout.plot, &stroke, points)?;
    }
    Ok(())
}

/// The legend entries planned by [`plan_header`]: a swatch of each line's stroke and its label.
fn draw_legend<DB: DrawingBackend>(screen: &DrawingArea<DB, Shift>, style: &Style, figure: &TimeSeries<'_>, plan: &LegendPlan) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let mut pen = Pen::new();
    let label = Label::new(style.small_px(), HPos::Left, VPos::Center);
    let everywhere = PixelRect { left: f64::MIN, top: f64::MIN, right: f64::MAX, bottom: f64::MAX };
    for ((line, &(x, y)), text) in figure.lines.iter().filter(|l| !l.label.is_empty()).zip(&plan.items).zip(&plan.labels) {
        let stroke = Stroke { color: line.color, width: line.width.max(2.0), dash: line.dash, opacity: 1.0 };
        pen.polyline(screen, style, &everywhere, &stroke, [Some((x, y)), Some((x + style.px(SWATCH), y))])?;
        text::draw(screen, style, text, (x + style.px(SWATCH + SWATCH_GAP), y), &label)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;
    use crate::figures::Axis;
    use plotters::prelude::{IntoDrawingArea, SVGBackend};

    fn render(figure: &TimeSeries<'_>, size: (u32, u32)) -> (String, Layout) {
        let mut svg = String::new();
        let layout = {
            let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
            let l = draw(&root, figure, &Style::svg());
            root.present().ok();
            l
        };
        (svg, layout.unwrap_or(Layout { plot: PixelRect::default(), x: Axis::linear(0.0, 1.0), y: Axis::linear(0.0, 1.0), legend: PixelRect::default() }))
    }

    #[test]
    fn samples_view_a_channel_without_copying() {
        let flat = [0.0, 10.0, 1.0, 11.0, 2.0, 12.0];
        let c = Samples::channel(&flat, 2, 1);
        assert_eq!(c.len(), 3);
        assert_eq!(c.iter().collect::<Vec<_>>(), vec![10.0, 11.0, 12.0]);
        assert_eq!(c.get(2), Some(12.0));
        assert_eq!(c.get(3), None);
        assert!(Samples::channel(&flat, 2, 2).is_empty());
        assert!(Samples::channel(&flat, 0, 0).is_empty());
        assert_eq!(Samples::new(&flat).len(), 6);
        assert_eq!(Samples::channel(&flat[..5], 2, 1).len(), 2);
    }

    #[test]
    fn a_panel_reports_a_plot_area_inside_its_drawing_area() {
        let t: Vec<f64> = (0..100).map(|k| k as f64 * 0.1).collect();
        let v: Vec<f64> = t.iter().map(|x| x.sin()).collect();
        let fig = TimeSeries {
            title: "sine".into(),
            quantity: "v1".into(),
            unit: "V".into(),
            lines: vec![Line::new("sin", &t, &v, palette::BLUE)],
            band: Some([2.0, 8.0]),
            log_y: false,
            x_in_samples: false,
        };
        let (svg, layout) = render(&fig, (600, 300));
        let p = layout.plot;
        assert!(p.left > 20.0 && p.right < 600.0 && p.top > 10.0 && p.bottom < 300.0 && p.width() > 300.0, "{p:?}");
        assert!(svg.contains("\nv1 (V)\n</text>") && svg.contains("\ntime (s)\n</text>"));
    }
}
