//! The pole map of one subsystem in the z-plane (Fig. 5 of \[SY17\]).
//!
//! What is drawn, from the back:
//! - the grid, the real and imaginary axes through the origin, and the unit circle (dashed);
//! - the achieved closed-loop poles eig(A + BF) of each solve that is not the selected one, each
//!   solve with its own marker shape *and* colour ([`palette::solve_style`]: LS square, TLS
//!   diamond, TLS+PF triangle, LS+PF circle);
//! - the poles of the initial gain, eig(A + BF₀), as "×";
//! - the desired poles Λ as "+";
//! - the selected solve's poles as filled dots on top (emphasised);
//! - every achieved closed-loop pole on or outside the unit circle (|z| ≥ 1: the gain does not
//!   stabilise the robot) ringed in dark red, and each such set's outermost pole labelled in
//!   words, `TLS+PF unstable, |z| = 3.42`, at the top of the plot with a leader to its ring (a
//!   ring and a word, not colour alone; a legend entry explains the ring); [`unstable_poles`]
//!   lists them for the page and its tests;
//! - optionally a ring around one desired pole (keyboard selection, dragging);
//! - optionally, behind everything else, the selected solve's poles before the last edit
//!   ([`PoleMap::previous`]) as faint open circles, with the legend entry "before the edit";
//! - behind all the poles, optional clouds ([`PoleMap::clouds`]: e.g. a bootstrap's closed loops),
//!   drawn as the Monte Carlo cloud is ([`super::cloud`]: small marks binned per cell); the view
//!   takes in their robust extent, and the legend says how many of their points lie outside it.
//!
//! The data area is square with equal scales on both axes, so circles stay circles: the unit
//! disc (−1.15 … 1.15, widened up to ±3 to take in unstable poles), or with [`PoleMap::zoom`] the
//! extent of all poles with a 25 % margin. A pole outside the view is pinned to the border of the
//! plot area, so none disappears. Axis titles "Re z" and "Im z"; the legend sits below the plot in
//! two columns (one when two do not fit), never over the data.
//!
//! Poles are complex numbers as `[re, im]` (dimensionless, the z-plane).

use plotters::coord::Shift;
use plotters::prelude::{DrawingArea, DrawingAreaErrorKind, DrawingBackend};
use plotters::style::text_anchor::{HPos, VPos};

use super::axes;
use super::cloud::{draw_clouds, robust_extent_of, CloudSet};
use super::zplane::{draw_reference, DISC_HALF, DISC_HALF_MAX};
use super::marks::{self, Marker, Pen, Stroke};
use super::palette;
use super::text::{self, Label};
use super::{Color, FigureError, Layout, PixelRect, Style};

/// The achieved poles of one solve.
#[derive(Debug, Clone, PartialEq)]
pub struct PoleSet<'a> {
    /// The solve's label (`LS`, `TLS`, `TLS+PF`, `LS+PF`).
    pub label: String,
    /// Its closed-loop poles `[re, im]`.
    pub poles: &'a [[f64; 2]],
    /// The solve the configuration selects: drawn as emphasised filled dots.
    pub selected: bool,
    /// Marker when not selected.
    pub marker: Marker,
    /// Colour when not selected.
    pub color: Color,
    /// The poles are an achieved closed loop (eig(A + BF) on the true model): those on or
    /// outside the unit circle are marked unstable. Open-loop model poles are not.
    pub closed_loop: bool,
}

impl<'a> PoleSet<'a> {
    /// A solve with the standard marker and colour of its label.
    pub fn new(label: impl Into<String>, poles: &'a [[f64; 2]], selected: bool) -> Self {
        let label = label.into();
        let (marker, color) = palette::solve_style(&label);
        PoleSet { label, poles, selected, marker, color, closed_loop: true }
    }
}

/// A pole map of one subsystem.
#[derive(Debug, Clone, PartialEq)]
pub struct PoleMap<'a> {
    /// Title above the plot (empty: none).
    pub title: String,
    /// Desired poles Λ `[re, im]`.
    pub desired: &'a [[f64; 2]],
    /// Closed-loop poles of the initial gain `[re, im]`.
    pub initial: &'a [[f64; 2]],
    /// The solves.
    pub solves: Vec<PoleSet<'a>>,
    /// Clouds of points drawn behind the poles (none: the plain pole map).
    pub clouds: Vec<CloudSet<'a>>,
    /// Zoom to the poles' extent instead of the unit disc.
    pub zoom: bool,
    /// Index into `desired` of a pole to ring (an index out of range rings nothing).
    pub highlight: Option<usize>,
    /// The selected solve's poles `[re, im]` before the last edit, drawn as ghosts (empty: none).
    pub previous: &'a [[f64; 2]],
    /// Factor on the poles' marker sizes (and their rings), beyond the style's scale: 1 plain,
    /// larger in the page's projector mode. Values outside 0.5 … 4 draw at 1.
    pub marker_scale: f64,
}

impl PoleMap<'_> {
    /// Size (device px of `style`) of the selected solve's dots as drawn: the marker scale applied.
    pub fn selected_marker_px(&self, style: &Style) -> f64 {
        style.px(SELECTED_SIZE * self.markers())
    }

    /// [`PoleMap::marker_scale`], or 1 when it is out of range.
    fn markers(&self) -> f64 {
        if (0.5..=4.0).contains(&self.marker_scale) { self.marker_scale } else { 1.0 }
    }
}

/// An achieved closed-loop pole on or outside the unit circle (see the module doc).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(rename_all = "camelCase")]
pub struct UnstablePole {
    /// The set it belongs to (`TLS+PF`, `initial gain F₀`).
    pub label: String,
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
    /// |z| (≥ 1).
    pub modulus: f64,
}

/// The label of the initial gain's poles.
const INITIAL_LABEL: &str = "initial gain F₀";

/// Every achieved closed-loop pole of `map` on or outside the unit circle (the initial gain's
/// and those of each set with [`PoleSet::closed_loop`]), set by set.
pub fn unstable_poles(map: &PoleMap<'_>) -> Vec<UnstablePole> {
    let sets = std::iter::once((INITIAL_LABEL, map.initial)).chain(map.solves.iter().filter(|s| s.closed_loop).map(|s| (s.label.as_str(), s.poles)));
    let mut out = Vec::new();
    for (label, poles) in sets {
        for z in poles.iter().filter(|z| finite(z)) {
            let modulus = z[0].hypot(z[1]);
            if modulus >= 1.0 {
                out.push(UnstablePole { label: label.to_string(), re: z[0], im: z[1], modulus });
            }
        }
    }
    out
}

/// Draws the pole map on `area` and returns where the z-plane went.
///
/// # Errors
/// [`FigureError`] when the backend fails to draw (never for any data).
pub fn draw<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, map: &PoleMap<'_>, style: &Style) -> Result<Layout, FigureError> {
    draw_on(area, map, style).map_err(FigureError::from_drawing)
}


fn finite(p: &[f64; 2]) -> bool {
    p[0].is_finite() && p[1].is_finite()
}

/// All finite poles of the map.
fn all_poles<'m>(map: &'m PoleMap<'_>) -> impl Iterator<Item = &'m [f64; 2]> {
    map.desired.iter().chain(map.initial).chain(map.solves.iter().flat_map(|s| s.poles.iter())).filter(|p| finite(p))
}

/// The square data domain: (centre re, centre im, half side).
fn domain(map: &PoleMap<'_>) -> (f64, f64, f64) {
    let mut e: Option<[f64; 4]> = if map.clouds.is_empty() { None } else { robust_extent_of(&map.clouds, &[]) };
    for p in all_poles(map) {
        e = Some(match e {
            None => [p[0], p[0], p[1], p[1]],
            Some([a, b, c, d]) => [a.min(p[0]), b.max(p[0]), c.min(p[1]), d.max(p[1])],
        });
    }
    match (map.zoom, e) {
        (true, Some([a, b, c, d])) => {
            let half = (0.05_f64).max((b - a) / 2.0).max((d - c) / 2.0) * 1.25;
            let half = half.min(1e300);
            (a / 2.0 + b / 2.0, c / 2.0 + d / 2.0, half)
        }
        (_, Some([a, b, c, d])) => {
            let reach = a.abs().max(b.abs()).max(c.abs()).max(d.abs()) * 1.1;
            (0.0, 0.0, reach.clamp(DISC_HALF, DISC_HALF_MAX))
        }
        (_, None) => (0.0, 0.0, DISC_HALF),
    }
}

/// One legend entry: marker, colour, size (CSS px), text.
type Entry = (Marker, Color, f64, String);

const DESIRED_SIZE: f64 = 12.0;
const SELECTED_SIZE: f64 = 10.0;
const OTHER_SIZE: f64 = 9.0;
/// A cloud's legend swatch (its marks in the plot are smaller still).
const CLOUD_SIZE: f64 = 6.0;

/// Legend entries in order of importance.
fn entries(map: &PoleMap<'_>) -> Vec<Entry> {
    let mut out = vec![(palette::DESIRED.0, palette::DESIRED.1, DESIRED_SIZE, "desired Λ".to_string())];
    for s in map.solves.iter().filter(|s| s.selected && !s.poles.is_empty()) {
        out.push((palette::SELECTED.0, palette::SELECTED.1, SELECTED_SIZE, format!("{} (selected)", s.label)));
    }
    // No entry for a set that is not drawn (own data have no initial gain).
    if !map.initial.is_empty() {
        out.push((palette::INITIAL.0, palette::INITIAL.1, OTHER_SIZE, "initial gain F₀".to_string()));
    }
    for s in map.solves.iter().filter(|s| !s.selected && !s.poles.is_empty()) {
        out.push((s.marker, s.color, OTHER_SIZE, s.label.clone()));
    }
    for c in map.clouds.iter().filter(|c| !c.points.is_empty()) {
        out.push((c.marker, c.color, CLOUD_SIZE, c.label.clone()));
    }
    if map.previous.iter().any(finite) {
        out.push((Marker::Circle, GHOST, SELECTED_SIZE, "before the edit".to_string()));
    }
    if !unstable_poles(map).is_empty() {
        out.push((Marker::Circle, palette::UNSTABLE, UNSTABLE_RING * 2.0, "ringed: unstable, |z| ≥ 1".to_string()));
    }
    out
}

/// Colour of the poles before the last edit (drawn translucent, at [`GHOST_OPACITY`]).
const GHOST: Color = palette::GREY;
const GHOST_OPACITY: f64 = 0.55;

/// Radius (CSS px) of the ring around an unstable pole.
const UNSTABLE_RING: f64 = 8.0;

const LEGEND_SWATCH: f64 = 14.0;
const LEGEND_GAP: f64 = 5.0;
const COLUMN_GAP: f64 = 18.0;

/// Column count and widths of the legend for `avail` px (two columns when they fit).
fn legend_columns(style: &Style, items: &[Entry], avail: f64) -> (usize, [f64; 2]) {
    let small = style.small_px();
    let item_w = |e: &Entry| style.px(LEGEND_SWATCH + LEGEND_GAP) + text::width(&e.3, small, false);
    let half = items.len().div_ceil(2);
    let w0 = items.iter().take(half).map(item_w).fold(0.0, f64::max);
    let w1 = items.iter().skip(half).map(item_w).fold(0.0, f64::max);
    if w0 + style.px(COLUMN_GAP) + w1 <= avail {
        (2, [w0, w1])
    } else {
        (1, [w0.max(w1), 0.0])
    }
}

fn draw_on<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, map: &PoleMap<'_>, style: &Style) -> Result<Layout, DrawingAreaErrorKind<DB::ErrorType>> {
    let (bounds, screen) = marks::cleared(area)?;

    let pad = style.px(6.0);
    let small = style.small_px();
    let body = style.body_px();
    let row_h = text::line_height(small) + style.px(3.0);

    let avail = bounds.width() - 2.0 * pad;
    let mut items = entries(map);
    for e in &mut items {
        e.3 = text::fit(&e.3, small, false, avail - style.px(LEGEND_SWATCH + LEGEND_GAP)).into_owned();
    }
    let (columns, col_w) = legend_columns(style, &items, avail);
    let rows = items.len().div_ceil(columns);
    let legend_h = rows as f64 * row_h;

    let (cx, cy, half) = domain(map);
    let (x_axis, mut x_ticks) = axes::linear(cx - half, cx + half, 4, true);
    let (y_axis, mut y_ticks) = axes::linear(cy - half, cy + half, 4, true);

    let title_h = if map.title.is_empty() { 0.0 } else { text::line_height(body) + style.px(6.0) };
    let top = (bounds.top + pad + title_h + style.px(4.0)).round();
    let below = axes::x_labels_height(style) + style.px(2.0) + text::line_height(body) + style.px(8.0) + legend_h + pad;
    let left_margin = pad + text::line_height(body) + style.px(4.0) + axes::y_labels_width(style, axes::widest_label(&y_ticks, small));
    let right_margin = style.px(14.0);
    let side = (bounds.width() - left_margin - right_margin).min(bounds.bottom - below - top).floor().max(1.0);
    // Centre the plot with its labels in the area.
    let slack = (bounds.width() - left_margin - right_margin - side).max(0.0);
    let left = (bounds.left + left_margin + slack / 2.0).round();
    let plot = PixelRect { left, top, right: left + side, bottom: top + side };
    // A small map gets fewer ticks, so that the x labels keep apart (the y labels follow).
    let mut count = 4;
    while count > 2 && (axes::widest_label(&x_ticks, small) + style.px(10.0)) * x_ticks.values.len() as f64 > side {
        count -= 1;
        x_ticks = axes::linear(cx - half, cx + half, count, true).1;
        y_ticks = axes::linear(cy - half, cy + half, count, true).1;
    }

    // The legend block, centred under the plot's axis title.
    let legend_w = col_w[0] + if columns == 2 { style.px(COLUMN_GAP) + col_w[1] } else { 0.0 };
    let legend_top = plot.bottom + axes::x_labels_height(style) + style.px(2.0) + text::line_height(body) + style.px(8.0);
    let legend_left = (bounds.left + (bounds.width() - legend_w) / 2.0).max(bounds.left + pad);
    let label = Label::new(small, HPos::Left, VPos::Center);
    let mut legend = PixelRect::default();
    let mut placed = Vec::with_capacity(items.len());
    for (i, entry) in items.iter().enumerate() {
        let (col, row) = if columns == 2 { (i / rows, i % rows) } else { (0, i) };
        let x = legend_left + if col == 1 { col_w[0] + style.px(COLUMN_GAP) } else { 0.0 };
        let y = legend_top + row as f64 * row_h + row_h / 2.0;
        let swatch = PixelRect { left: x, top: y - row_h / 2.0, right: x + style.px(LEGEND_SWATCH), bottom: y + row_h / 2.0 };
        legend = legend.union(&swatch).union(&label.bounds(&entry.3, x + style.px(LEGEND_SWATCH + LEGEND_GAP), y));
        placed.push((x, y));
    }

    let layout = Layout { plot, x: x_axis, y: y_axis, legend };

    axes::draw_grid(&screen, style, &layout, &x_ticks, &y_ticks)?;
    draw_reference(&screen, style, &layout)?;
    if !map.clouds.is_empty() {
        let (outside, total) = draw_clouds(&screen, style, &layout, &map.clouds)?;
        // The clouds' entry says what the view leaves out (the legend's rows are already placed).
        if outside > 0 {
            let first = items.len() - map.clouds.iter().filter(|c| !c.points.is_empty()).count() - usize::from(!unstable_poles(map).is_empty()) - usize::from(map.previous.iter().any(finite));
            if let Some(e) = items.get_mut(first) {
                e.3 = text::fit(&format!("{} ({outside} of {total} points outside the view)", e.3), small, false, avail - style.px(LEGEND_SWATCH + LEGEND_GAP)).into_owned();
            }
        }
    }
    draw_poles(&screen, style, &layout, map)?;
    axes::draw_frame(&screen, style, &layout, &x_ticks, &y_ticks)?;
    // The y title beside its tick labels (the plot is centred, so not at the area's edge).
    let y_title_x = plot.left - axes::y_labels_width(style, axes::widest_label(&y_ticks, small)) - style.px(4.0) - text::line_height(body) / 2.0;
    axes::draw_titles(&screen, style, &plot, "Re z", "Im z", y_title_x.max(bounds.left + text::line_height(body) / 2.0))?;
    let title = Label::new(body, HPos::Left, VPos::Center).bold();
    let title_text = text::fit(&map.title, body, true, bounds.width() - 2.0 * pad);
    text::draw(&screen, style, &title_text, (bounds.left + pad, bounds.top + pad + text::line_height(body) / 2.0), &title)?;

    for ((marker, color, size, name), &(x, y)) in items.iter().zip(&placed) {
        marks::marker(&screen, style, *marker, (x + style.px(LEGEND_SWATCH) / 2.0, y), size.min(11.0), *color)?;
        text::draw(&screen, style, name, (x + style.px(LEGEND_SWATCH + LEGEND_GAP), y), &label)?;
    }
    Ok(layout)
}

/// The pixel of pole `z`, pinned to the plot area's border when it lies outside.
fn pole_pixel(layout: &Layout, z: &[f64; 2]) -> Option<(f64, f64)> {
    if !finite(z) {
        return None;
    }
    let (px, py) = layout.to_pixel(z[0], z[1]);
    let p = &layout.plot;
    Some((px.clamp(p.left, p.right), py.clamp(p.top, p.bottom)))
}

fn draw_set<DB: DrawingBackend>(screen: &DrawingArea<DB, Shift>, style: &Style, layout: &Layout, poles: &[[f64; 2]], marker: Marker, size: f64, color: Color) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    for c in poles.iter().filter_map(|z| pole_pixel(layout, z)) {
        marks::marker(screen, style, marker, c, size, color)?;
    }
    Ok(())
}

/// The ghosts of the last edit, other solves, the initial gain, the desired poles, the selected
/// solve, the highlight ring.
fn draw_poles<DB: DrawingBackend>(screen: &DrawingArea<DB, Shift>, style: &Style, layout: &Layout, map: &PoleMap<'_>) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let k = map.markers();
    for c in map.previous.iter().filter_map(|z| pole_pixel(layout, z)) {
        marks::marker_stroked(screen, style, Marker::Circle, c, SELECTED_SIZE * k, GHOST, 1.4, GHOST_OPACITY)?;
    }
    for s in map.solves.iter().filter(|s| !s.selected) {
        draw_set(screen, style, layout, s.poles, s.marker, OTHER_SIZE * k, s.color)?;
    }
    draw_set(screen, style, layout, map.initial, palette::INITIAL.0, OTHER_SIZE * k, palette::INITIAL.1)?;
    draw_set(screen, style, layout, map.desired, palette::DESIRED.0, DESIRED_SIZE * k, palette::DESIRED.1)?;
    for s in map.solves.iter().filter(|s| s.selected) {
        draw_set(screen, style, layout, s.poles, palette::SELECTED.0, SELECTED_SIZE * k, palette::SELECTED.1)?;
    }
    draw_unstable(screen, style, layout, map)?;
    if let Some(c) = map.highlight.and_then(|i| map.desired.get(i)).and_then(|z| pole_pixel(layout, z)) {
        marks::ring(screen, style, c, DESIRED_SIZE * 0.85 * k, palette::BLACK)?;
    }
    Ok(())
}

/// Rings every unstable pole and labels each set's outermost one (`TLS+PF unstable, |z| =
/// 3.42`): the labels stack from the top of the plot area, each on the side of its pole and
/// joined to its ring by a thin leader, so that none covers the poles near the unit circle.
fn draw_unstable<DB: DrawingBackend>(screen: &DrawingArea<DB, Shift>, style: &Style, layout: &Layout, map: &PoleMap<'_>) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let marked = unstable_poles(map);
    for z in &marked {
        if let Some(c) = pole_pixel(layout, &[z.re, z.im]) {
            marks::ring(screen, style, c, UNSTABLE_RING * map.markers(), palette::UNSTABLE)?;
        }
    }
    let small = style.small_px();
    let plot = layout.plot;
    let mut labels: Vec<&UnstablePole> = Vec::new();
    for z in &marked {
        match labels.iter_mut().find(|l| l.label == z.label) {
            Some(l) if l.modulus < z.modulus => *l = z,
            Some(_) => {}
            None => labels.push(z),
        }
    }
    let pad = style.px(4.0);
    let step = text::line_height(small);
    // One stack for both sides, so that a long label on the left never runs into one on the right.
    let mut rows = 0usize;
    let mut pen = Pen::new();
    let leader = Stroke::solid(palette::UNSTABLE, 1.0);
    for z in labels {
        let Some((px, py)) = pole_pixel(layout, &[z.re, z.im]) else { continue };
        let right = px > (plot.left + plot.right) / 2.0;
        let y = plot.top + pad + step / 2.0 + rows as f64 * step;
        if y + step / 2.0 > plot.bottom {
            continue;
        }
        rows += 1;
        let (x, anchor) = if right { (plot.right - pad, HPos::Right) } else { (plot.left + pad, HPos::Left) };
        let text = format!("{} unstable, |z| = {}", z.label, crate::error::Sig(z.modulus, 3));
        let label = Label::new(small, anchor, VPos::Center).colored(palette::UNSTABLE);
        let bounds = label.bounds(&text, x, y);
        let ring = style.px(UNSTABLE_RING * map.markers());
        if py - ring > bounds.bottom + pad {
            let start = (px.max(bounds.left).min(bounds.right), bounds.bottom + style.px(1.0));
            pen.polyline(screen, style, &plot, &leader, [Some(start), Some((px, py - ring))])?;
        }
        text::draw(screen, style, &text, (x, y), &label)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    fn map<'a>(desired: &'a [[f64; 2]], zoom: bool) -> PoleMap<'a> {
        PoleMap { title: String::new(), desired, initial: &[], solves: Vec::new(), clouds: Vec::new(), zoom, highlight: None, previous: &[], marker_scale: 1.0 }
    }

    #[test]
    fn the_unit_disc_view_is_centred_and_takes_in_unstable_poles() {
        let (cx, cy, h) = domain(&map(&[[0.5, 0.1]], false));
        assert!(cx.abs() < 1e-12 && cy.abs() < 1e-12 && (h - DISC_HALF).abs() < 1e-12);
        let (_, _, h) = domain(&map(&[[1.8, 0.0]], false));
        assert!((h - 1.98).abs() < 1e-9);
        let (_, _, h) = domain(&map(&[[1e9, 0.0]], false));
        assert!((h - DISC_HALF_MAX).abs() < 1e-12);
    }

    #[test]
    fn zoom_fits_the_poles_with_a_margin() {
        let (cx, cy, h) = domain(&map(&[[0.5, 0.0], [0.7, 0.0], [0.6, 0.05]], true));
        assert!((cx - 0.6).abs() < 1e-12 && (cy - 0.025).abs() < 1e-12 && (h - 0.125).abs() < 1e-12);
        // A single pole: the smallest view, not a zero-width one.
        let (_, _, h) = domain(&map(&[[0.5, 0.0]], true));
        assert!((h - 0.0625).abs() < 1e-12);
        // No finite pole at all: the unit disc.
        let (_, _, h) = domain(&map(&[[f64::NAN, 0.0]], true));
        assert!((h - DISC_HALF).abs() < 1e-12);
    }

    #[test]
    fn the_legend_lists_the_selected_solve_second_and_skips_empty_sets() {
        let poles = [[0.5, 0.0]];
        let m = PoleMap {
            solves: vec![PoleSet::new("LS", &poles, false), PoleSet::new("TLS", &[], false), PoleSet::new("TLS+PF", &poles, true)],
            initial: &poles,
            ..map(&poles, false)
        };
        let names: Vec<String> = entries(&m).into_iter().map(|e| e.3).collect();
        assert_eq!(names, vec!["desired Λ", "TLS+PF (selected)", "initial gain F₀", "LS"]);
        // Without initial poles (own data) there is no entry for them.
        let names: Vec<String> = entries(&PoleMap { initial: &[], ..m }).into_iter().map(|e| e.3).collect();
        assert_eq!(names, vec!["desired Λ", "TLS+PF (selected)", "LS"]);
    }

    #[test]
    fn poles_before_the_edit_get_a_legend_entry_only_when_there_are_some() {
        let poles = [[0.5, 0.0]];
        let plain = PoleMap { solves: vec![PoleSet::new("TLS", &poles, true)], ..map(&poles, false) };
        assert!(!entries(&plain).iter().any(|e| e.3 == "before the edit"));
        let nan = [[f64::NAN, 0.0]];
        assert!(!entries(&PoleMap { previous: &nan, ..plain.clone() }).iter().any(|e| e.3 == "before the edit"), "no finite ghost, no entry");
        let names: Vec<String> = entries(&PoleMap { previous: &poles, ..plain }).into_iter().map(|e| e.3).collect();
        assert_eq!(names, vec!["desired Λ", "TLS (selected)", "before the edit"]);
    }

    #[test]
    fn the_marker_scale_grows_the_selected_dots_and_falls_back_to_1_out_of_range() {
        let style = Style::canvas(2.0);
        let m = |k: f64| PoleMap { marker_scale: k, ..map(&[], false) }.selected_marker_px(&style);
        assert!((m(1.0) - 2.0 * SELECTED_SIZE).abs() < 1e-12);
        assert!((m(1.5) - 3.0 * SELECTED_SIZE).abs() < 1e-12);
        for bad in [0.0, f64::NAN, f64::INFINITY, 9.0] {
            assert!((m(bad) - m(1.0)).abs() < 1e-12, "scale {bad}");
        }
    }
}
