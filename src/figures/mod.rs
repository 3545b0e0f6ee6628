//! The figures of \[SY17\], drawn with plotters: the same code renders SVG natively
//! ([`compose`]) and, through `plotters-canvas`, to a canvas in the page.
//!
//! | chart | module | paper figure / study |
//! |---|---|---|
//! | pole map of one subsystem | [`polemap`] | Fig. 5 |
//! | time series (noise, excitation, response) | [`timeseries`] | Figs. 2, 3, 4 |
//! | distribution of one metric over seeds, a row per solve (log axis) | [`distribution`] | Monte Carlo |
//! | cloud of achieved poles over seeds in the z-plane | [`cloud`] | Monte Carlo |
//! | one metric along a sweep (median and 10–90 % band per solve) | [`sweep`] | sweeps of M and of the noise |
//! | θb(t) of each gain on the nonlinear robot | [`responses`] | validation on the plant |
//! | one frame of the robot animation (side and top view) | [`robot_frame`] | validation, the page's animation |
//! | own data: pole map, residuals over time, measured against predicted on the validation data, each gain's closed loop on the validation model with a bootstrap cloud | [`polemap`], [`timeseries`] via [`from_identify`] and [`spec`] | the "Own data" tab |
//!
//! Layers, dependencies pointing one way:
//! - the charts ([`polemap::draw`], [`timeseries::draw`]) take plain slices and the small structs
//!   of this module; they do no numerics (no eigenvalues, no filtering), only layout and drawing.
//!   Each is generic over plotters' [`DrawingBackend`](plotters::prelude::DrawingBackend), takes a `&DrawingArea<DB, Shift>` and a
//!   [`Style`], and returns a [`Layout`] that maps pointer pixels back to data (dragging poles,
//!   hover readouts);
//! - [`from_run`] builds those inputs from a [`crate::experiment::RunResult`] and a
//!   [`crate::config::Config`] (a channel of a flat `Series`, the data-window band, labels);
//!   [`from_studies`] from the studies' results ([`crate::studies::MonteCarloResult`],
//!   [`crate::studies::SweepResult`], [`crate::studies::ValidationResult`]) and the robot's
//!   parameters;
//! - [`compose`] arranges whole paper figures, and the figures of the studies, as SVG strings;
//!   [`report`] puts them, Table 2 and the diagnostics of a setting into one self-contained HTML
//!   handout (`ddpp report`, the page's "Download report").
//!
//! **Text.** plotters' own text measurement is never called: without its `ttf` feature it
//! estimates a width from the UTF-8 *byte* count (θ counts twice), and in WebAssembly it
//! appends a `<span>` to `document.body` and reads its size with `unwrap` on every call (a forced
//! layout per label, and a panic where there is no document, e.g. in node or a worker). Layout
//! here uses a per-character estimate on the generous side (see `text.rs`) and leaves the exact
//! placement to the backend's text anchors (SVG `text-anchor`, canvas `textAlign`).
//!
//! **Why no `ChartBuilder`.** Its mesh and legend measure text through the path above, its linear
//! and logarithmic charts are different types, and it does not clip series to the plot area. The
//! charts therefore draw plotters elements on the drawing area in backend pixels, through the
//! coordinate transform they return ([`Layout`]), which is then exact by construction.
//!
//! **Errors.** Drawing returns [`FigureError`] (the backend's error as a message, converted once
//! at each chart's boundary). Nothing here panics on any input: empty series, all-NaN values, a
//! constant signal, a zero-width range, a single point or non-positive values on a logarithmic
//! axis all draw something sensible (a panic would kill the WebAssembly module).

pub mod cloud;
pub mod compose;
pub mod distribution;
pub mod from_identify;
pub mod from_run;
pub mod from_studies;
pub mod palette;
pub mod polemap;
pub mod report;
pub mod responses;
pub mod robot_frame;
pub mod spec;
pub mod surface;
pub mod sweep;
pub mod timeseries;

mod axes;
mod legend;
mod marks;
mod text;
mod zplane;

pub use marks::{Dash, Marker};

use plotters::prelude::{DrawingAreaErrorKind, RGBColor};

/// How a chart is drawn on its backend: the device-pixel ratio, the text size and family.
///
/// # Parameters
/// | field | default | meaning | range | unit |
/// |---|---|---|---|---|
/// | `scale` | 1 | device pixels per CSS pixel (`devicePixelRatio`); multiplies font sizes, line widths, marker sizes and margins | 0.25 … 8 (else 1) | – |
/// | `font_size` | 12 | body text (titles, axis titles); tick labels and legends are 11/12 of it | 4 … 72 (else 12) | CSS px |
/// | `font_family` | system sans-serif stack | CSS font-family list | | |
/// | `backend_font_factor` | 1 (canvas) | plotters' font size per rendered pixel: `plotters-canvas` draws `size` px, plotters' SVG backend writes `font-size = size / 1.24` | 0.5 … 2 (else 1) | – |
///
/// The caller sizes the backing store (a canvas `width = clientWidth × devicePixelRatio`);
/// all [`Layout`] values are then in device pixels.
#[derive(Debug, Clone, PartialEq)]
pub struct Style {
    /// Device pixels per CSS pixel.
    pub scale: f64,
    /// Body text size at `scale = 1` (CSS px).
    pub font_size: f64,
    /// CSS font-family list.
    pub font_family: String,
    /// plotters font size that renders as one pixel on the target backend.
    pub backend_font_factor: f64,
}

/// The font stack of the figures, the same as the page's text (`www/style.css`, `:root`).
pub const FONT_FAMILY: &str = "system-ui, -apple-system, Segoe UI, Roboto, Helvetica, Arial, sans-serif";

/// plotters' SVG backend writes `font-size = size / 1.24`: this undoes it.
pub const SVG_FONT_FACTOR: f64 = 1.24;

impl Default for Style {
    fn default() -> Self {
        Style::canvas(1.0)
    }
}

impl Style {
    /// For `plotters-canvas` at the given `devicePixelRatio`.
    pub fn canvas(device_pixel_ratio: f64) -> Self {
        Style { scale: device_pixel_ratio, font_size: 12.0, font_family: FONT_FAMILY.to_string(), backend_font_factor: 1.0 }
    }

    /// For plotters' SVG backend (one SVG user unit per CSS pixel).
    pub fn svg() -> Self {
        Style { backend_font_factor: SVG_FONT_FACTOR, ..Style::canvas(1.0) }
    }

    /// `scale`, or 1 when it is not a usable number.
    pub(crate) fn ratio(&self) -> f64 {
        if self.scale.is_finite() && (0.25..=8.0).contains(&self.scale) {
            self.scale
        } else {
            1.0
        }
    }

    /// A length of `css` CSS pixels in device pixels.
    pub(crate) fn px(&self, css: f64) -> f64 {
        css * self.ratio()
    }

    /// Body text size in device pixels.
    pub(crate) fn body_px(&self) -> f64 {
        let f = if self.font_size.is_finite() && (4.0..=72.0).contains(&self.font_size) { self.font_size } else { 12.0 };
        f * self.ratio()
    }

    /// Tick-label and legend text size in device pixels.
    pub(crate) fn small_px(&self) -> f64 {
        self.body_px() * 11.0 / 12.0
    }

    /// The font factor, or 1 when it is not a usable number.
    pub(crate) fn font_factor(&self) -> f64 {
        if self.backend_font_factor.is_finite() && (0.5..=2.0).contains(&self.backend_font_factor) {
            self.backend_font_factor
        } else {
            1.0
        }
    }

    /// A stroke width of `css` CSS pixels as plotters' integer width (at least 1).
    pub(crate) fn stroke(&self, css: f64) -> u32 {
        let w = (css * self.ratio()).round();
        if w >= 1.0 {
            w.min(64.0) as u32
        } else {
            1
        }
    }
}

/// A drawing failed in the backend (the canvas or SVG writer); the message is the backend's.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("drawing failed: {message}")]
pub struct FigureError {
    /// The backend's description of the failure.
    pub message: String,
}

impl FigureError {
    /// Wraps a plotters drawing-area error (the one conversion at each chart's boundary).
    pub fn from_drawing<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> Self {
        FigureError { message: e.to_string() }
    }
}

/// A rectangle in backend pixels (x grows to the right, y downwards).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct PixelRect {
    /// Left edge (px).
    pub left: f64,
    /// Top edge (px).
    pub top: f64,
    /// Right edge (px).
    pub right: f64,
    /// Bottom edge (px).
    pub bottom: f64,
}

impl PixelRect {
    /// Width (px), never negative.
    pub fn width(&self) -> f64 {
        (self.right - self.left).max(0.0)
    }

    /// Height (px), never negative.
    pub fn height(&self) -> f64 {
        (self.bottom - self.top).max(0.0)
    }

    /// True when the rectangle has no area.
    pub fn is_empty(&self) -> bool {
        !(self.right > self.left && self.bottom > self.top)
    }

    /// True when (px, py) lies inside or on the edge.
    pub fn contains(&self, px: f64, py: f64) -> bool {
        px >= self.left && px <= self.right && py >= self.top && py <= self.bottom
    }

    /// True when the two rectangles share interior area (touching edges do not count).
    pub fn overlaps(&self, other: &PixelRect) -> bool {
        !self.is_empty() && !other.is_empty() && self.left < other.right && other.left < self.right && self.top < other.bottom && other.top < self.bottom
    }

    /// The smallest rectangle holding both (an empty one adds nothing).
    pub(crate) fn union(&self, other: &PixelRect) -> PixelRect {
        if self.is_empty() {
            return *other;
        }
        if other.is_empty() {
            return *self;
        }
        PixelRect {
            left: self.left.min(other.left),
            top: self.top.min(other.top),
            right: self.right.max(other.right),
            bottom: self.bottom.max(other.bottom),
        }
    }
}

/// One axis of a chart: the data range it shows and whether it is logarithmic.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Axis {
    /// Value at the left (x) or bottom (y) edge of the plot area.
    pub min: f64,
    /// Value at the right (x) or top (y) edge.
    pub max: f64,
    /// Logarithmic (base 10) rather than linear; then `0 < min < max`.
    pub log: bool,
}

impl Axis {
    /// A linear axis.
    pub fn linear(min: f64, max: f64) -> Self {
        Axis { min, max, log: false }
    }

    /// A logarithmic axis.
    pub fn log(min: f64, max: f64) -> Self {
        Axis { min, max, log: true }
    }

    /// Position of `v` along the axis, 0 at `min` and 1 at `max` (NaN for `v ≤ 0` on a
    /// logarithmic axis, which has no position).
    pub fn fraction(&self, v: f64) -> f64 {
        let (a, b, v) = if self.log { (self.min.log10(), self.max.log10(), if v > 0.0 { v.log10() } else { f64::NAN }) } else { (self.min, self.max, v) };
        let span = b - a;
        if span.is_finite() && span.abs() > 0.0 {
            (v - a) / span
        } else {
            0.5
        }
    }

    /// The value at position `t` (inverse of [`Axis::fraction`]).
    pub fn value(&self, t: f64) -> f64 {
        if self.log {
            let (a, b) = (self.min.log10(), self.max.log10());
            10f64.powf(a + t * (b - a))
        } else {
            self.min + t * (self.max - self.min)
        }
    }
}

/// Where a chart drew its data: the plot area in backend pixels, the two axes, and the legend's
/// bounding box (empty when there is none). The page uses [`Layout::to_pixel`] and
/// [`Layout::to_data`] for dragging poles and hover readouts.
///
/// Backend pixels are device pixels on a canvas whose backing store is sized for
/// `devicePixelRatio`: multiply a pointer's CSS offset by `devicePixelRatio` before
/// [`Layout::to_data`]. In a figure of several panels on one backend they are the backend's,
/// not the panel's.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Layout {
    /// The plot area (px, backend coordinates).
    pub plot: PixelRect,
    /// Horizontal axis.
    pub x: Axis,
    /// Vertical axis.
    pub y: Axis,
    /// Bounding box of the legend (px); it never overlaps `plot`.
    pub legend: PixelRect,
}

impl Layout {
    /// Backend pixel of the data point (x, y) (NaN for a non-positive value on a logarithmic axis).
    pub fn to_pixel(&self, x: f64, y: f64) -> (f64, f64) {
        let p = &self.plot;
        (p.left + self.x.fraction(x) * (p.right - p.left), p.bottom - self.y.fraction(y) * (p.bottom - p.top))
    }

    /// Data point at the backend pixel (px, py) (inverse of [`Layout::to_pixel`]).
    pub fn to_data(&self, px: f64, py: f64) -> (f64, f64) {
        let p = &self.plot;
        let w = p.right - p.left;
        let h = p.bottom - p.top;
        let tx = if w.abs() > 0.0 { (px - p.left) / w } else { 0.5 };
        let ty = if h.abs() > 0.0 { (p.bottom - py) / h } else { 0.5 };
        (self.x.value(tx), self.y.value(ty))
    }
}

/// An opaque colour of the palette (re-exported from plotters).
pub type Color = RGBColor;
