//! The distribution of one metric over seeds (a Monte Carlo study): one row per solve.
//!
//! What is drawn, per row (solve), on a **logarithmic** value axis (the metrics span decades):
//! - whiskers from the 10th to the 90th percentile (with caps), a box from the 25th to the 75th
//!   (light fill in the solve's colour, outlined in it) and the median as a black bar;
//! - the smallest and largest value as short grey ticks;
//! - optionally this seed's value (the current run) as a filled blue dot just above the box (so
//!   that it hides neither the box nor the median), and on the rows the paper prints (LS, TLS, TLS+PF) its value as
//!   a vermillion "×" on the row's centre line;
//! - the solve's marker and label left of the plot, the number of seeds that contributed and
//!   those that failed right of it ("n = 197 · 3 failed").
//!
//! Values that are not positive and finite have no place on the axis and are skipped: the axis
//! range is taken from the positive values only (a decade lower when something reaches down to
//! zero), a box or whisker reaching down to zero is drawn from the plot's left edge (open towards
//! zero), a median, tick or marker at zero is left out,
//! and a row with no positive value at all says so. The x-axis title names the metric and its
//! unit ("δλ(Ad1) (–)"); the legend sits below it, never over the data.
//!
//! [`Layout::y`] counts rows: row `i` is centred at y = i, row 0 at the top (the axis runs from
//! n − ½ at the bottom to −½ at the top), so `layout.to_pixel(value, i as f64)` is where row i
//! draws `value`.

use plotters::coord::Shift;
use plotters::prelude::{DrawingArea, DrawingAreaErrorKind, DrawingBackend};
use plotters::style::text_anchor::{HPos, VPos};

use super::axes::{self, Ticks};
use super::legend::{self, Entry, Swatch};
use super::marks::{self, fill_rect, Marker, Pen, Stroke};
use super::palette;
use super::text::{self, Label};
use super::{Axis, Color, FigureError, Layout, PixelRect, Style};
use crate::stats::Quantiles;

/// One row: a solve over the seeds.
#[derive(Debug, Clone, PartialEq)]
pub struct DistributionRow {
    /// The solve's label (`LS`, `TLS+PF`, `2-step`, …).
    pub label: String,
    /// Its spread over the seeds whose solve succeeded (`None`: none did).
    pub spread: Option<Quantiles>,
    /// Seeds whose solve failed.
    pub failures: usize,
    /// This seed's value (the current run), if shown.
    pub this_seed: Option<f64>,
    /// Marker beside the label.
    pub marker: Marker,
    /// Colour of the box and whiskers.
    pub color: Color,
}

impl DistributionRow {
    /// A row with the standard marker and colour of its label.
    pub fn new(label: impl Into<String>, spread: Option<Quantiles>, failures: usize) -> Self {
        let label = label.into();
        let (marker, color) = palette::solve_style(&label);
        DistributionRow { label, spread, failures, this_seed: None, marker, color }
    }
}

/// The paper's printed value for one row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperMark {
    /// Index into [`Distribution::rows`] (out of range: not drawn).
    pub row: usize,
    /// The value.
    pub value: f64,
}

/// A distribution panel.
#[derive(Debug, Clone, PartialEq)]
pub struct Distribution {
    /// Title above the plot (empty: none).
    pub title: String,
    /// The metric ("δλ(Ad1)").
    pub quantity: String,
    /// Its unit ("–" for a dimensionless one, "1/s"); always in the axis title.
    pub unit: String,
    /// The rows, top to bottom.
    pub rows: Vec<DistributionRow>,
    /// The paper's printed values, one per row that has one (none: not shown).
    pub paper: Vec<PaperMark>,
    /// Legend text of the this-seed marker ("this seed").
    pub seed_label: String,
    /// Legend text of the paper marker ("paper (Table 2)").
    pub paper_label: String,
}

/// Draws the panel on `area` and returns where the data went.
///
/// # Errors
/// [`FigureError`] when the backend fails to draw (never for any data).
pub fn draw<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, figure: &Distribution, style: &Style) -> Result<Layout, FigureError> {
    draw_on(area, figure, style).map_err(FigureError::from_drawing)
}

const SEED: (Marker, Color, f64) = (Marker::Dot, palette::BLUE, 9.0);
const PAPER: (Marker, Color, f64) = (Marker::Cross, palette::VERMILLION, 11.0);

fn positive(v: f64) -> bool {
    v > 0.0 && v.is_finite()
}

/// The positive finite extent of everything drawn; a decade lower when a box or whisker reaches
/// down to zero, so that the part towards zero shows.
fn extent(figure: &Distribution) -> Option<(f64, f64)> {
    let rows = figure.rows.iter().flat_map(|r| r.spread.iter().flat_map(|s| s.values()).chain(r.this_seed));
    let paper = figure.paper.iter().filter(|p| p.row < figure.rows.len()).map(|p| p.value);
    let e = rows.chain(paper).filter(|v| positive(*v)).fold(None, |e, v| Some(match e {
        None => (v, v),
        Some((a, b)) => (v.min(a), v.max(b)),
    }));
    let to_zero = figure.rows.iter().filter_map(|r| r.spread).any(|s| s.values().iter().any(|v| *v <= 0.0) && s.values().iter().any(|v| positive(*v)));
    e.map(|(a, b)| if to_zero { (a / 10.0, b) } else { (a, b) })
}

/// "n = 197 · 3 failed", "n = 200", "no seeds".
fn note(row: &DistributionRow) -> String {
    let n = row.spread.map_or(0, |s| s.n);
    match (n, row.failures) {
        (0, 0) => "no seeds".to_string(),
        (n, 0) => format!("n = {n}"),
        (0, f) => format!("{f} failed"),
        (n, f) => format!("n = {n} · {f} failed"),
    }
}

fn entries(figure: &Distribution) -> Vec<Entry> {
    let mut out = vec![Entry::new(Swatch::BoxPlot(palette::GREY), "median, 25–75 %, 10–90 %, min and max")];
    if figure.rows.iter().any(|r| r.this_seed.is_some_and(positive)) {
        out.push(Entry::new(Swatch::Mark(SEED.0, SEED.1, SEED.2), figure.seed_label.clone()));
    }
    if figure.paper.iter().any(|p| p.row < figure.rows.len() && positive(p.value)) {
        out.push(Entry::new(Swatch::Mark(PAPER.0, PAPER.1, PAPER.2), figure.paper_label.clone()));
    }
    out
}

const LABEL_SWATCH: f64 = 14.0;
const LABEL_GAP: f64 = 5.0;

fn draw_on<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, figure: &Distribution, style: &Style) -> Result<Layout, DrawingAreaErrorKind<DB::ErrorType>> {
    let (bounds, screen) = marks::cleared(area)?;

    let pad = style.px(6.0);
    let small = style.small_px();
    let body = style.body_px();
    let n = figure.rows.len();

    // Left: marker and label per row; right: the seed counts.
    let label_room = (0.4 * bounds.width()).max(0.0);
    let swatch = style.px(LABEL_SWATCH + LABEL_GAP);
    let labels: Vec<String> = figure.rows.iter().map(|r| text::fit(&r.label, small, false, (label_room - swatch).max(0.0)).into_owned()).collect();
    let label_w = labels.iter().map(|l| swatch + text::width(l, small, false)).fold(0.0, f64::max);
    let notes: Vec<String> = figure.rows.iter().map(note).collect();
    let note_room = (0.3 * bounds.width()).max(0.0);
    let notes: Vec<String> = notes.iter().map(|t| text::fit(t, small, false, note_room).into_owned()).collect();
    let note_w = notes.iter().map(|t| text::width(t, small, false)).fold(0.0, f64::max);

    let left = (bounds.left + pad + label_w + style.px(8.0)).round();
    let right = (bounds.right - pad - note_w - style.px(8.0)).round().max(left + 1.0);

    let items = entries(figure);
    let legend_width = (bounds.width() - 2.0 * pad).max(0.0);
    let legend_h = legend::rows(style, &items, 0.0, 0.0, legend_width, false).height;
    let title_h = if figure.title.is_empty() { 0.0 } else { text::line_height(body) + style.px(4.0) };
    let top = (bounds.top + pad + title_h + style.px(4.0)).round();
    let below = axes::x_labels_height(style) + style.px(2.0) + text::line_height(body) + style.px(6.0) + legend_h + pad;
    let bottom = (bounds.bottom - below).round().max(top + 1.0);
    let plot = PixelRect { left, top, right, bottom };

    let data = extent(figure);
    let mut count = (plot.width() / style.px(55.0)).floor().max(2.0) as usize;
    let (x_axis, x_ticks) = loop {
        let (lo, hi) = data.unwrap_or((1.0, 10.0));
        let (axis, ticks) = axes::logarithmic(lo, hi, count);
        if (axes::widest_label(&ticks, small) + style.px(8.0)) * ticks.values.len() as f64 <= plot.width() || count <= 2 {
            break (axis, ticks);
        }
        count -= 1;
    };
    let rows_f = n.max(1) as f64;
    let y_axis = Axis::linear(rows_f - 0.5, -0.5);
    let legend_top = plot.bottom + axes::x_labels_height(style) + style.px(2.0) + text::line_height(body) + style.px(6.0);
    let placed = legend::rows(style, &items, bounds.left + pad, legend_top, legend_width, false);
    let layout = Layout { plot, x: x_axis, y: y_axis, legend: placed.bounds };
    let no_ticks = Ticks { values: Vec::new(), labels: Vec::new(), exponent: 0, minor: Vec::new() };

    axes::draw_grid(&screen, style, &layout, &x_ticks, &no_ticks)?;
    let row_h = plot.height() / rows_f;
    let box_h = (0.5 * row_h).clamp(style.px(3.0), style.px(16.0)).min(row_h);
    let mut pen = Pen::new();
    for (i, row) in figure.rows.iter().enumerate() {
        draw_row(&screen, style, &layout, &mut pen, row, i, box_h)?;
    }
    for p in figure.paper.iter().filter(|p| p.row < n && positive(p.value)) {
        let c = layout.to_pixel(p.value, p.row as f64);
        marks::marker_with_halo(&screen, style, PAPER.0, c, PAPER.2, PAPER.1, 1.5)?;
    }
    axes::draw_frame(&screen, style, &layout, &x_ticks, &no_ticks)?;

    // Row labels and notes.
    let label = Label::new(small, HPos::Left, VPos::Center);
    let note_label = Label { color: palette::GREY, ..Label::new(small, HPos::Left, VPos::Center) };
    for (i, row) in figure.rows.iter().enumerate() {
        let (_, y) = layout.to_pixel(x_axis.min, i as f64);
        let x = bounds.left + pad;
        marks::marker(&screen, style, row.marker, (x + style.px(LABEL_SWATCH) / 2.0, y), 9.0, row.color)?;
        text::draw(&screen, style, &labels[i], (x + swatch, y), &label)?;
        text::draw(&screen, style, &notes[i], (plot.right + style.px(8.0), y), &note_label)?;
    }
    if n == 0 || data.is_none() {
        let l = Label { color: palette::GREY, ..Label::new(body, HPos::Center, VPos::Center) };
        let what = if n == 0 { "no solves" } else { "no positive values" };
        text::draw(&screen, style, what, ((plot.left + plot.right) / 2.0, (plot.top + plot.bottom) / 2.0), &l)?;
    }
    let x_title = axes::axis_title(&figure.quantity, &figure.unit, 0);
    let x_title = text::fit(&x_title, body, false, bounds.width() - 2.0 * pad);
    axes::draw_titles(&screen, style, &plot, &x_title, "", bounds.left)?;
    let title = Label::new(body, HPos::Left, VPos::Center).bold();
    let title_text = text::fit(&figure.title, body, true, bounds.width() - 2.0 * pad);
    text::draw(&screen, style, &title_text, (bounds.left + pad, bounds.top + pad + text::line_height(body) / 2.0), &title)?;
    legend::draw(&screen, style, &items, &placed)?;
    Ok(layout)
}

/// The height (px) of this seed's dot on a row centred at `y` with boxes `box_h` px high.
pub(crate) fn seed_y(style: &Style, y: f64, box_h: f64) -> f64 {
    y - box_h / 2.0 - style.px(SEED.2 * 0.35 + 1.5)
}

/// One row's whiskers, box, median, min/max ticks and this seed's marker.
fn draw_row<DB: DrawingBackend>(
    screen: &DrawingArea<DB, Shift>,
    style: &Style,
    layout: &Layout,
    pen: &mut Pen,
    row: &DistributionRow,
    i: usize,
    box_h: f64,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let p = layout.plot;
    let (_, y) = layout.to_pixel(layout.x.min, i as f64);
    // x pixel of a value; a value that is not positive lies at the left edge (towards zero).
    let at = |v: f64| -> Option<f64> {
        if v.is_nan() {
            None
        } else if v <= 0.0 {
            Some(p.left)
        } else if v.is_infinite() {
            Some(p.right)
        } else {
            Some(layout.to_pixel(v, 0.0).0.clamp(p.left, p.right))
        }
    };
    // Slightly wider than the plot, so that an end on the frame still shows.
    let clip = PixelRect { left: p.left - 1.0, right: p.right + 1.0, ..p };
    if let Some(s) = row.spread {
        if !s.values().into_iter().any(positive) {
            let l = Label { color: palette::GREY, ..Label::new(style.small_px(), HPos::Left, VPos::Center) };
            text::draw(screen, style, "no positive value (all 0)", (p.left + style.px(6.0), y), &l)?;
        }
        let line = Stroke::solid(row.color, 1.5);
        let hw = box_h / 2.0;
        // whiskers with caps
        for (from, to) in [(s.p10, s.p25), (s.p75, s.p90)] {
            if let (Some(a), Some(b)) = (at(from), at(to)) {
                if positive(from) || positive(to) {
                    pen.polyline(screen, style, &clip, &line, [Some((a, y)), Some((b, y))])?;
                }
            }
        }
        for v in [s.p10, s.p90] {
            if positive(v) {
                if let Some(x) = at(v) {
                    pen.polyline(screen, style, &clip, &line, [Some((x, y - 0.6 * hw)), Some((x, y + 0.6 * hw))])?;
                }
            }
        }
        // the box
        if let (Some(a), Some(b)) = (at(s.p25), at(s.p75)) {
            if positive(s.p75) {
                let r = PixelRect { left: a.min(b), top: y - hw, right: a.max(b), bottom: y + hw };
                fill_rect(screen, &r, row.color, 0.15)?;
                pen.polyline(screen, style, &clip, &line, [(r.left, r.top), (r.right, r.top), (r.right, r.bottom), (r.left, r.bottom), (r.left, r.top)].map(Some))?;
            }
        }
        // min and max
        let tick = Stroke::solid(palette::GREY, 1.0);
        for v in [s.min, s.max] {
            if positive(v) {
                if let Some(x) = at(v) {
                    pen.polyline(screen, style, &clip, &tick, [Some((x, y - 0.5 * hw)), Some((x, y + 0.5 * hw))])?;
                }
            }
        }
        // the median
        if positive(s.median) {
            if let Some(x) = at(s.median) {
                let bar = Stroke::solid(palette::BLACK, 2.5);
                pen.polyline(screen, style, &clip, &bar, [Some((x, y - hw - style.px(1.5))), Some((x, y + hw + style.px(1.5)))])?;
            }
        }
    } else {
        let l = Label { color: palette::GREY, ..Label::new(style.small_px(), HPos::Left, VPos::Center) };
        let what = if row.failures > 0 { "failed for every seed" } else { "no seeds" };
        text::draw(screen, style, what, (p.left + style.px(6.0), y), &l)?;
    }
    if let Some(v) = row.this_seed.filter(|v| positive(*v)) {
        // just above the box, so that it hides neither the box nor the median
        let (x, _) = layout.to_pixel(v, i as f64);
        marks::marker(screen, style, SEED.0, (x, seed_y(style, y, box_h)), SEED.2, SEED.1)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;
    use plotters::prelude::{IntoDrawingArea, SVGBackend};

    fn spread(median: f64) -> Quantiles {
        Quantiles { n: 10, min: median / 10.0, p10: median / 5.0, p25: median / 2.0, median, p75: median * 2.0, p90: median * 5.0, max: median * 10.0 }
    }

    fn figure(rows: Vec<DistributionRow>) -> Distribution {
        Distribution { title: "t".into(), quantity: "δλ(Ad1)".into(), unit: "–".into(), rows, paper: Vec::new(), seed_label: "this seed".into(), paper_label: "paper".into() }
    }

    fn render(f: &Distribution) -> (String, Layout) {
        let mut svg = String::new();
        let layout = {
            let root = SVGBackend::with_string(&mut svg, (500, 300)).into_drawing_area();
            let l = draw(&root, f, &Style::svg());
            root.present().ok();
            l
        };
        (svg, layout.expect("draws"))
    }

    #[test]
    fn the_notes_count_seeds_and_failures() {
        assert_eq!(note(&DistributionRow::new("LS", Some(spread(1.0)), 0)), "n = 10");
        assert_eq!(note(&DistributionRow::new("LS", Some(spread(1.0)), 3)), "n = 10 · 3 failed");
        assert_eq!(note(&DistributionRow::new("LS", None, 4)), "4 failed");
        assert_eq!(note(&DistributionRow::new("LS", None, 0)), "no seeds");
    }

    #[test]
    fn the_axis_comes_from_positive_values_only() {
        let mut r = DistributionRow::new("LS", Some(Quantiles { min: 0.0, p10: 0.0, ..spread(1e-3) }), 0);
        r.this_seed = Some(f64::NAN);
        let f = figure(vec![r]);
        let (lo, hi) = extent(&f).unwrap_or((f64::NAN, f64::NAN));
        assert!((lo - 5e-5).abs() < 1e-16 && (hi - 1e-2).abs() < 1e-12, "{lo} {hi}: a decade below 5e-4, as the box reaches zero");
        assert!(extent(&figure(vec![DistributionRow::new("LS", None, 3)])).is_none());
    }

    #[test]
    fn row_i_is_centred_at_y_equals_i_with_row_0_on_top() {
        let (_, layout) = render(&figure(vec![DistributionRow::new("LS", Some(spread(0.1)), 0), DistributionRow::new("TLS", Some(spread(0.01)), 0)]));
        let (_, y0) = layout.to_pixel(1.0, 0.0);
        let (_, y1) = layout.to_pixel(1.0, 1.0);
        let p = layout.plot;
        assert!(y0 < y1, "row 0 above row 1");
        assert!((y0 - (p.top + p.height() / 4.0)).abs() < 1e-9 && (y1 - (p.top + 3.0 * p.height() / 4.0)).abs() < 1e-9);
        assert!(!layout.legend.overlaps(&p));
    }
}
