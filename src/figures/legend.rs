//! Legends of the study charts: entries of a swatch and a text, laid out in rows that wrap
//! within a width (under or above a plot) or in one column (beside it), and drawn where they
//! were laid out. The box they cover is what a chart reports as [`super::Layout::legend`]; the
//! charts place it outside their plot area.

use plotters::coord::Shift;
use plotters::prelude::{DrawingArea, DrawingAreaErrorKind, DrawingBackend};
use plotters::style::text_anchor::{HPos, VPos};

use super::marks::{self, fill_rect, Marker, Pen, Stroke};
use super::text::{self, Label};
use super::{Color, PixelRect, Style};

/// What an entry shows left of its text.
#[derive(Clone, Copy)]
pub(crate) enum Swatch {
    /// A short line in this stroke, with a marker (shape, size in CSS px) in its middle.
    Line(Stroke, Option<(Marker, f64)>),
    /// A marker alone (shape, colour, size in CSS px).
    Mark(Marker, Color, f64),
    /// A filled rectangle (colour, opacity) with an outline in the same colour.
    Fill(Color, f64),
    /// A small box plot: whiskers, a box and a median bar, in this colour.
    BoxPlot(Color),
    /// A ring (colour, radius in CSS px).
    Ring(Color, f64),
    /// No swatch: a note.
    None,
}

/// One legend entry.
#[derive(Clone)]
pub(crate) struct Entry {
    /// What is drawn left of the text.
    pub swatch: Swatch,
    /// The text.
    pub text: String,
}

impl Entry {
    pub fn new(swatch: Swatch, text: impl Into<String>) -> Self {
        Entry { swatch, text: text.into() }
    }
}

/// Where the entries go.
pub(crate) struct Placed {
    /// Per entry: the left edge of its swatch and the centre of its row (px).
    pub at: Vec<(f64, f64)>,
    /// The texts, shortened where one alone is wider than the room.
    pub texts: Vec<String>,
    /// The box of all entries (empty when there are none).
    pub bounds: PixelRect,
    /// Height of the rows (px; 0 when there are no entries).
    pub height: f64,
}

const SWATCH: f64 = 18.0;
const BOX_SWATCH: f64 = 34.0;
const GAP: f64 = 5.0;
const ITEM_GAP: f64 = 14.0;

fn swatch_width(style: &Style, s: &Swatch) -> f64 {
    match s {
        Swatch::None => 0.0,
        Swatch::BoxPlot(_) => style.px(BOX_SWATCH + GAP),
        _ => style.px(SWATCH + GAP),
    }
}

/// Height of one row (px).
pub(crate) fn row_height(style: &Style) -> f64 {
    text::line_height(style.small_px()) + style.px(3.0)
}

fn fitted(style: &Style, entries: &[Entry], width: f64) -> (Vec<String>, Vec<f64>) {
    let small = style.small_px();
    entries
        .iter()
        .map(|e| {
            let sw = swatch_width(style, &e.swatch);
            let t = text::fit(&e.text, small, false, (width - sw).max(0.0)).into_owned();
            let w = sw + text::width(&t, small, false);
            (t, w)
        })
        .unzip()
}

/// Lays the entries out in rows from (`left`, `top`) within `width` px, wrapping as needed;
/// `right_aligned` pushes each row to the right edge.
pub(crate) fn rows(style: &Style, entries: &[Entry], left: f64, top: f64, width: f64, right_aligned: bool) -> Placed {
    let (texts, widths) = fitted(style, entries, width);
    let gap = style.px(ITEM_GAP);
    let row_h = row_height(style);
    let mut lines: Vec<(usize, usize, f64)> = Vec::new();
    let mut start = 0;
    let mut used = 0.0;
    for (i, w) in widths.iter().enumerate() {
        let next = if i == start { *w } else { used + gap + w };
        if i > start && next > width {
            lines.push((start, i, used));
            start = i;
            used = *w;
        } else {
            used = next;
        }
    }
    if !widths.is_empty() {
        lines.push((start, widths.len(), used));
    }
    let mut at = Vec::with_capacity(entries.len());
    let mut bounds = PixelRect::default();
    let small = style.small_px();
    for (r, &(a, b, w)) in lines.iter().enumerate() {
        let y = top + r as f64 * row_h + row_h / 2.0;
        let mut x = if right_aligned { (left + width - w).max(left) } else { left };
        for i in a..b {
            at.push((x, y));
            let sw = swatch_width(style, &entries[i].swatch);
            let mark = PixelRect { left: x, top: y - row_h / 2.0, right: x + sw, bottom: y + row_h / 2.0 };
            bounds = bounds.union(&mark).union(&Label::new(small, HPos::Left, VPos::Center).bounds(&texts[i], x + sw, y));
            x += widths[i] + gap;
        }
    }
    Placed { at, texts, bounds, height: lines.len() as f64 * row_h }
}

/// Lays the entries out one per row from (`left`, `top`), each at most `width` px wide.
pub(crate) fn column(style: &Style, entries: &[Entry], left: f64, top: f64, width: f64) -> Placed {
    let (texts, _) = fitted(style, entries, width);
    let row_h = row_height(style);
    let small = style.small_px();
    let mut at = Vec::with_capacity(entries.len());
    let mut bounds = PixelRect::default();
    for (i, e) in entries.iter().enumerate() {
        let y = top + i as f64 * row_h + row_h / 2.0;
        at.push((left, y));
        let sw = swatch_width(style, &e.swatch);
        let mark = PixelRect { left, top: y - row_h / 2.0, right: left + sw, bottom: y + row_h / 2.0 };
        bounds = bounds.union(&mark).union(&Label::new(small, HPos::Left, VPos::Center).bounds(&texts[i], left + sw, y));
    }
    Placed { at, texts, bounds, height: entries.len() as f64 * row_h }
}

/// Widest entry (swatch and text) at full length (px).
pub(crate) fn widest(style: &Style, entries: &[Entry]) -> f64 {
    entries.iter().map(|e| swatch_width(style, &e.swatch) + text::width(&e.text, style.small_px(), false)).fold(0.0, f64::max)
}

/// Draws the entries where `placed` put them.
pub(crate) fn draw<DB: DrawingBackend>(screen: &DrawingArea<DB, Shift>, style: &Style, entries: &[Entry], placed: &Placed) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let mut pen = Pen::new();
    let everywhere = PixelRect { left: f64::MIN, top: f64::MIN, right: f64::MAX, bottom: f64::MAX };
    let label = Label::new(style.small_px(), HPos::Left, VPos::Center);
    let w = style.px(SWATCH);
    for ((e, &(x, y)), t) in entries.iter().zip(&placed.at).zip(&placed.texts) {
        match e.swatch {
            Swatch::Line(stroke, m) => {
                let s = Stroke { width: stroke.width.max(1.5), ..stroke };
                pen.polyline(screen, style, &everywhere, &s, [Some((x, y)), Some((x + w, y))])?;
                if let Some((shape, size)) = m {
                    marks::marker_with_halo(screen, style, shape, (x + w / 2.0, y), size.min(10.0), stroke.color, 1.5)?;
                }
            }
            Swatch::Mark(shape, color, size) => marks::marker(screen, style, shape, (x + w / 2.0, y), size.min(11.0), color)?,
            Swatch::Fill(color, opacity) => {
                let h = style.px(8.0);
                let r = PixelRect { left: x + style.px(1.0), top: y - h / 2.0, right: x + w - style.px(1.0), bottom: y + h / 2.0 };
                fill_rect(screen, &r, color, opacity)?;
                let edge = Stroke::solid(color, 1.0);
                pen.polyline(screen, style, &everywhere, &edge, [(r.left, r.top), (r.right, r.top), (r.right, r.bottom), (r.left, r.bottom), (r.left, r.top)].map(Some))?;
            }
            Swatch::BoxPlot(color) => box_glyph(screen, style, &mut pen, (x, y), color)?,
            Swatch::Ring(color, radius) => marks::ring(screen, style, (x + w / 2.0, y), radius, color)?,
            Swatch::None => {}
        }
        text::draw(screen, style, t, (x + swatch_width(style, &e.swatch), y), &label)?;
    }
    Ok(())
}

/// The key of a box plot: whiskers from 0 to 1/6 and 5/6 to 1 of the glyph, a box between, a
/// median bar at 0.45, min and max ticks beyond.
fn box_glyph<DB: DrawingBackend>(screen: &DrawingArea<DB, Shift>, style: &Style, pen: &mut Pen, (x, y): (f64, f64), color: Color) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let everywhere = PixelRect { left: f64::MIN, top: f64::MIN, right: f64::MAX, bottom: f64::MAX };
    let w = style.px(BOX_SWATCH);
    let h = style.px(8.0);
    let at = |f: f64| x + f * w;
    let line = Stroke::solid(color, 1.2);
    pen.polyline(screen, style, &everywhere, &Stroke::solid(super::palette::GREY, 1.0), [Some((at(0.02), y - h * 0.3)), Some((at(0.02), y + h * 0.3))])?;
    pen.polyline(screen, style, &everywhere, &Stroke::solid(super::palette::GREY, 1.0), [Some((at(0.98), y - h * 0.3)), Some((at(0.98), y + h * 0.3))])?;
    pen.polyline(screen, style, &everywhere, &line, [Some((at(0.12), y)), Some((at(0.3), y))])?;
    pen.polyline(screen, style, &everywhere, &line, [Some((at(0.7), y)), Some((at(0.88), y))])?;
    let r = PixelRect { left: at(0.3), top: y - h / 2.0, right: at(0.7), bottom: y + h / 2.0 };
    fill_rect(screen, &r, color, 0.15)?;
    pen.polyline(screen, style, &everywhere, &line, [(r.left, r.top), (r.right, r.top), (r.right, r.bottom), (r.left, r.bottom), (r.left, r.top)].map(Some))?;
    pen.polyline(screen, style, &everywhere, &Stroke::solid(super::palette::BLACK, 2.5), [Some((at(0.47), y - h / 2.0 - 1.0)), Some((at(0.47), y + h / 2.0 + 1.0))])
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    fn entries(n: usize) -> Vec<Entry> {
        (0..n).map(|i| Entry::new(Swatch::Mark(Marker::Square, super::super::palette::BLUE, 9.0), format!("entry number {i}"))).collect()
    }

    #[test]
    fn rows_wrap_within_the_width_and_stay_inside_it() {
        let style = Style::svg();
        let e = entries(7);
        let p = rows(&style, &e, 10.0, 20.0, 300.0, false);
        assert_eq!(p.at.len(), 7);
        assert!(p.height > row_height(&style) * 1.5, "seven entries need more than one row of 300 px");
        assert!(p.bounds.left >= 10.0 - 1e-9 && p.bounds.right <= 310.0 + 1e-9 && p.bounds.top >= 20.0 - 1e-9, "{:?}", p.bounds);
        assert!((p.bounds.bottom - (20.0 + p.height)).abs() < 1e-9);
        let right = rows(&style, &e[..1], 10.0, 20.0, 300.0, true);
        assert!((right.bounds.right - 310.0).abs() < 1.0, "{:?}", right.bounds);
        let none = rows(&style, &[], 0.0, 0.0, 100.0, false);
        assert!(none.bounds.is_empty() && none.height.abs() < 1e-12);
    }

    #[test]
    fn a_column_has_one_row_per_entry_and_shortens_long_texts() {
        let style = Style::svg();
        let mut e = entries(3);
        e[1].text = "a very long legend entry that cannot possibly fit in eighty pixels".into();
        let p = column(&style, &e, 0.0, 0.0, 80.0);
        assert!((p.height - 3.0 * row_height(&style)).abs() < 1e-9);
        assert!(p.texts[1].ends_with('…') && p.bounds.right <= 80.0 + 1e-9);
    }
}
