//! One drawing backend type for every chart: [`DynBackend`] forwards plotters' primitives to any
//! backend through a trait object ([`Surface`]).
//!
//! Every chart is generic over plotters' `DrawingBackend`, and the WebAssembly module draws on
//! two of them (the canvas for the page, SVG for its exports): called with each backend
//! directly, each chart and every helper it calls would be compiled twice (measured: 75 KB of
//! the module's code was such second copies). Called through `DynBackend`, each is compiled
//! once, and only the few primitives below exist per backend. The cost is one indirect call
//! per primitive (a chart draws a few hundred), and styles are copied into plain values
//! ([`Stroke`], [`TextSpec`]) on the way.
//!
//! Text keeps its family, size, slant, colour, anchor and rotation, which is all that plotters'
//! SVG and canvas backends read. The charts measure text themselves ([`super::text`]), so the
//! text layout [`TextSpec`] reports is a rough estimate, and it has no glyphs for a raster
//! backend (plotters' bitmap backend would draw no text through it; nothing here uses one).

use plotters::prelude::{DrawingBackend, IntoDrawingArea};
use plotters_backend::text_anchor::Pos;
use plotters_backend::{BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind, FontFamily, FontStyle, FontTransform};

/// A backend's failure, as text.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SurfaceError(pub String);

impl std::fmt::Display for SurfaceError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for SurfaceError {}

type Outcome<T = ()> = Result<T, DrawingErrorKind<SurfaceError>>;

/// A stroke or fill: colour and width (what plotters' backends read of a style).
#[derive(Clone, Copy)]
pub struct Stroke {
    /// Colour and opacity.
    pub color: BackendColor,
    /// Line width in pixels.
    pub width: u32,
}

impl Stroke {
    fn of<S: BackendStyle>(s: &S) -> Stroke {
        Stroke { color: s.color(), width: s.stroke_width() }
    }
}

impl BackendStyle for Stroke {
    fn color(&self) -> BackendColor {
        self.color
    }
    fn stroke_width(&self) -> u32 {
        self.width
    }
}

/// A text style, owned.
#[derive(Clone)]
pub struct TextSpec {
    /// CSS font family ("sans-serif", "serif", a name).
    pub family: String,
    /// Size in pixels.
    pub size: f64,
    /// Normal, italic, oblique or bold.
    pub style: FontStyle,
    /// Colour.
    pub color: BackendColor,
    /// Where the anchor point is on the text.
    pub anchor: Pos,
    /// Rotation.
    pub transform: FontTransform,
}

impl TextSpec {
    fn of<T: BackendTextStyle>(t: &T) -> TextSpec {
        TextSpec { family: t.family().as_str().to_string(), size: t.size(), style: t.style(), color: t.color(), anchor: t.anchor(), transform: t.transform() }
    }
}

impl BackendTextStyle for TextSpec {
    type FontError = SurfaceError;
    fn color(&self) -> BackendColor {
        self.color
    }
    fn size(&self) -> f64 {
        self.size
    }
    fn transform(&self) -> FontTransform {
        self.transform.clone()
    }
    fn style(&self) -> FontStyle {
        self.style
    }
    fn anchor(&self) -> Pos {
        self.anchor
    }
    fn family(&self) -> FontFamily<'_> {
        match self.family.as_str() {
            "serif" => FontFamily::Serif,
            "sans-serif" => FontFamily::SansSerif,
            "monospace" => FontFamily::Monospace,
            name => FontFamily::Name(name),
        }
    }
    /// An estimate (0.55 em per character, 1 em high); the charts lay text out themselves.
    fn layout_box(&self, text: &str) -> Result<((i32, i32), (i32, i32)), SurfaceError> {
        let w = (0.55 * self.size * text.chars().count() as f64).round() as i32;
        Ok(((0, 0), (w, self.size.round() as i32)))
    }
    /// No glyphs: a raster backend draws nothing for the text.
    fn draw<E, F: FnMut(i32, i32, BackendColor) -> Result<(), E>>(&self, _text: &str, _pos: BackendCoord, _draw: F) -> Result<Result<(), E>, SurfaceError> {
        Ok(Ok(()))
    }
}

/// The primitives of a drawing backend, object-safe.
pub trait Surface {
    /// Size in pixels.
    fn size(&self) -> (u32, u32);
    /// See `DrawingBackend::ensure_prepared`.
    fn prepare(&mut self) -> Outcome;
    /// See `DrawingBackend::present`.
    fn flush(&mut self) -> Outcome;
    /// One pixel.
    fn pixel(&mut self, at: BackendCoord, color: BackendColor) -> Outcome;
    /// A line.
    fn line(&mut self, from: BackendCoord, to: BackendCoord, stroke: &Stroke) -> Outcome;
    /// A rectangle, outlined or filled.
    fn rect(&mut self, a: BackendCoord, b: BackendCoord, stroke: &Stroke, fill: bool) -> Outcome;
    /// A polyline.
    fn path(&mut self, points: &[BackendCoord], stroke: &Stroke) -> Outcome;
    /// A circle, outlined or filled.
    fn circle(&mut self, center: BackendCoord, radius: u32, stroke: &Stroke, fill: bool) -> Outcome;
    /// A filled polygon.
    fn polygon(&mut self, points: &[BackendCoord], stroke: &Stroke) -> Outcome;
    /// Text at an anchor point.
    fn text(&mut self, text: &str, style: &TextSpec, at: BackendCoord) -> Outcome;
    /// The backend's own estimate of a text's size.
    fn text_size(&self, text: &str, style: &TextSpec) -> Outcome<(u32, u32)>;
}

fn erase<E: std::error::Error + Send + Sync>(e: DrawingErrorKind<E>) -> DrawingErrorKind<SurfaceError> {
    match e {
        DrawingErrorKind::DrawingError(e) => DrawingErrorKind::DrawingError(SurfaceError(e.to_string())),
        DrawingErrorKind::FontError(e) => DrawingErrorKind::FontError(e),
    }
}

impl<B: DrawingBackend> Surface for B {
    fn size(&self) -> (u32, u32) {
        self.get_size()
    }
    fn prepare(&mut self) -> Outcome {
        self.ensure_prepared().map_err(erase)
    }
    fn flush(&mut self) -> Outcome {
        self.present().map_err(erase)
    }
    fn pixel(&mut self, at: BackendCoord, color: BackendColor) -> Outcome {
        self.draw_pixel(at, color).map_err(erase)
    }
    fn line(&mut self, from: BackendCoord, to: BackendCoord, stroke: &Stroke) -> Outcome {
        self.draw_line(from, to, stroke).map_err(erase)
    }
    fn rect(&mut self, a: BackendCoord, b: BackendCoord, stroke: &Stroke, fill: bool) -> Outcome {
        self.draw_rect(a, b, stroke, fill).map_err(erase)
    }
    fn path(&mut self, points: &[BackendCoord], stroke: &Stroke) -> Outcome {
        self.draw_path(points.iter().copied(), stroke).map_err(erase)
    }
    fn circle(&mut self, center: BackendCoord, radius: u32, stroke: &Stroke, fill: bool) -> Outcome {
        self.draw_circle(center, radius, stroke, fill).map_err(erase)
    }
    fn polygon(&mut self, points: &[BackendCoord], stroke: &Stroke) -> Outcome {
        self.fill_polygon(points.iter().copied(), stroke).map_err(erase)
    }
    fn text(&mut self, text: &str, style: &TextSpec, at: BackendCoord) -> Outcome {
        self.draw_text(text, style, at).map_err(erase)
    }
    fn text_size(&self, text: &str, style: &TextSpec) -> Outcome<(u32, u32)> {
        self.estimate_text_size(text, style).map_err(erase)
    }
}

/// Any backend behind one type: see the module documentation.
pub struct DynBackend<'a> {
    inner: &'a mut dyn Surface,
}

impl<'a> DynBackend<'a> {
    /// Wraps `backend`.
    pub fn new(backend: &'a mut dyn Surface) -> Self {
        DynBackend { inner: backend }
    }
}

impl DrawingBackend for DynBackend<'_> {
    type ErrorType = SurfaceError;

    fn get_size(&self) -> (u32, u32) {
        self.inner.size()
    }
    fn ensure_prepared(&mut self) -> Outcome {
        self.inner.prepare()
    }
    fn present(&mut self) -> Outcome {
        self.inner.flush()
    }
    fn draw_pixel(&mut self, point: BackendCoord, color: BackendColor) -> Outcome {
        self.inner.pixel(point, color)
    }
    fn draw_line<S: BackendStyle>(&mut self, from: BackendCoord, to: BackendCoord, style: &S) -> Outcome {
        self.inner.line(from, to, &Stroke::of(style))
    }
    fn draw_rect<S: BackendStyle>(&mut self, upper_left: BackendCoord, bottom_right: BackendCoord, style: &S, fill: bool) -> Outcome {
        self.inner.rect(upper_left, bottom_right, &Stroke::of(style), fill)
    }
    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(&mut self, path: I, style: &S) -> Outcome {
        let points: Vec<BackendCoord> = path.into_iter().collect();
        self.inner.path(&points, &Stroke::of(style))
    }
    fn draw_circle<S: BackendStyle>(&mut self, center: BackendCoord, radius: u32, style: &S, fill: bool) -> Outcome {
        self.inner.circle(center, radius, &Stroke::of(style), fill)
    }
    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(&mut self, vert: I, style: &S) -> Outcome {
        let points: Vec<BackendCoord> = vert.into_iter().collect();
        self.inner.polygon(&points, &Stroke::of(style))
    }
    fn draw_text<T: BackendTextStyle>(&mut self, text: &str, style: &T, pos: BackendCoord) -> Outcome {
        self.inner.text(text, &TextSpec::of(style), pos)
    }
    fn estimate_text_size<T: BackendTextStyle>(&self, text: &str, style: &T) -> Outcome<(u32, u32)> {
        self.inner.text_size(text, &TextSpec::of(style))
    }
}

/// The drawing area of a whole `DynBackend` over `backend`.
pub fn area_over(backend: &mut dyn Surface) -> plotters::drawing::DrawingArea<DynBackend<'_>, plotters::coord::Shift> {
    DynBackend::new(backend).into_drawing_area()
}
