//! One frame of the robot animation: the two-wheeled robot drawn from its state
//! `x = [θw, θb, θ̇w, θ̇b, φ, φ̇]` (rad, rad/s) and its geometry.
//!
//! What is drawn:
//! - **side view** (left, about two thirds of the width): the ground line with a scale of
//!   positions in metres under it; the wheel of radius r, rolled to `x = r·θw` (its centre at
//!   height r), with a spoke turned by θw (clockwise as it rolls to the right); the body as a
//!   rectangle of length 2l from the axle, tilted by θb from upright (positive θb leans towards
//!   +x: the centre of gravity is at `(x + l sin θb, r + l cos θb)`), a dashed upright reference
//!   beside it, and the centre of gravity as a circle with a cross;
//! - **top view** (right): the robot seen from above, turned by the heading φ (counter-clockwise
//!   for positive φ; φ = 0 points to the right, as +x in the side view), its track w between
//!   the wheels, with an arrow for the heading and a dashed ray for φ = 0;
//! - a caption "t = 3.20 s · θb = 4.7° · x = 0.125 m · φ = 12.0°" and an optional note;
//! - once the robot has fallen ([`RobotFrame::fallen`]), the body lying on the ground: its tilt
//!   drawn (and captioned) at most at the ground angle ([`RobotGeometry::ground_angle`], where
//!   the body's edge touches the ground; the simulation has no ground and tilts on past it),
//!   and a label "fell at t = 2.30 s" over the side view.
//!
//! Both views have equal x and y scales (no distortion). When the run's x-range spans at most
//! three robot heights (r + 2l), the side view's window takes it in whole and its camera stays
//! fixed on the range's middle, so the robot is seen to roll; otherwise (it drives off) the
//! window is centred on the robot, and the ground scale moving under it shows the motion. [`Layout`] is the side view: x the position (m), y the
//! height above the ground (m).
//!
//! Cheap by design (redrawn every animation frame): a few dozen elements, no allocation per
//! sample of the run.

use plotters::coord::Shift;
use plotters::prelude::{Circle, Color as _, DrawingArea, DrawingAreaErrorKind, DrawingBackend, ShapeStyle};
use plotters::style::text_anchor::{HPos, VPos};

use super::axes;
use super::marks::{self, fill_polygon, fill_rect, to_backend, Dash, Marker, Pen, Stroke};
use super::palette;
use super::text::{self, Label};
use super::{Axis, FigureError, Layout, PixelRect, Style};

/// The robot's dimensions (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotGeometry {
    /// Wheel radius r (m).
    pub wheel_radius: f64,
    /// Axle to the body's centre of gravity l (m); the body is 2l long.
    pub body_length: f64,
    /// Track: distance between the wheels w (m).
    pub width: f64,
}

impl Default for RobotGeometry {
    /// Table 1 of \[SY17\]: r = 0.025 m, l = 0.1073 m, w = 0.12 m.
    fn default() -> Self {
        RobotGeometry { wheel_radius: 0.025, body_length: 0.1073, width: 0.12 }
    }
}

impl RobotGeometry {
    /// The geometry, each dimension replaced by the default where it is not a positive finite
    /// number below 1 km.
    fn usable(&self) -> RobotGeometry {
        let d = RobotGeometry::default();
        let ok = |v: f64, fallback: f64| if v.is_finite() && v > 0.0 && v < 1e3 { v } else { fallback };
        RobotGeometry { wheel_radius: ok(self.wheel_radius, d.wheel_radius), body_length: ok(self.body_length, d.body_length), width: ok(self.width, d.width) }
    }

    /// Height of the robot standing upright, `r + 2l` (m).
    fn height(&self) -> f64 {
        self.wheel_radius + 2.0 * self.body_length
    }

    /// Thickness of the drawn body (m).
    fn body_thickness(&self) -> f64 {
        (0.35 * self.body_length).clamp(0.6 * self.wheel_radius, 1.6 * self.wheel_radius)
    }

    /// The tilt |θb| (rad) at which the drawn body's lower edge touches the ground: its far
    /// corner, at height `r + 2l cos θ − (d/2) sin θ` for thickness d, is at 0, so
    /// `θ = acos(−r/R) − atan2(d/2, 2l)` with `R = hypot(2l, d/2)`. Above π/2 for any robot.
    pub fn ground_angle(&self) -> f64 {
        let g = self.usable();
        let (long, half) = (2.0 * g.body_length, g.body_thickness() / 2.0);
        (-g.wheel_radius / long.hypot(half)).clamp(-1.0, 1.0).acos() - half.atan2(long)
    }
}

/// One frame.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotFrame {
    /// The state `[θw, θb, θ̇w, θ̇b, φ, φ̇]` (rad, rad/s); non-finite entries are drawn as 0 and
    /// noted.
    pub state: [f64; 6],
    /// Time of the frame (s).
    pub time: f64,
    /// Dimensions.
    pub geometry: RobotGeometry,
    /// The wheel centre's positions `r·θw` over the whole run, `[min, max]` (m): the camera stays
    /// fixed when they fit the window.
    pub x_range: [f64; 2],
    /// Added to the caption (e.g. "under TLS+PF"; empty: nothing).
    pub note: String,
    /// When the robot fell (s), once it has by this frame's time: the body is drawn lying on
    /// the ground and labelled "fell at t = … s". `None`: upright (or not yet fallen).
    pub fallen: Option<f64>,
}

/// Draws the frame on `area` and returns the side view's layout.
///
/// # Errors
/// [`FigureError`] when the backend fails to draw (never for any data).
pub fn draw<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, frame: &RobotFrame, style: &Style) -> Result<Layout, FigureError> {
    draw_on(area, frame, style).map_err(FigureError::from_drawing)
}

/// The camera stays fixed for runs whose wheel positions span at most this many robot heights.
const FIXED_SPAN: f64 = 3.0;

/// The world window of the side view for a plot `plot` (px): (x axis, y axis).
fn side_window(plot: &PixelRect, g: &RobotGeometry, x: f64, x_range: [f64; 2]) -> (Axis, Axis) {
    let h = g.height();
    let reach = 2.0 * g.body_length + g.wheel_radius;
    // px per m: the upright robot fits the height, a fallen one the half width, and a run within
    // a few robot heights the whole width (the camera then stays put).
    let [a, b] = x_range;
    let short = a.is_finite() && b.is_finite() && a <= b && b - a <= FIXED_SPAN * reach;
    let mut s = (plot.height() / (1.24 * h)).min(plot.width() / (2.2 * reach));
    if short {
        s = s.min(plot.width() / ((b - a) + 2.2 * reach));
    }
    let s = s.max(1e-9);
    let half = plot.width() / (2.0 * s);
    let fixed = short && (b - a) + 2.1 * reach <= 2.0 * half;
    let mut centre = if fixed { a / 2.0 + b / 2.0 } else { x };
    if (x - centre).abs() + 1.05 * reach > half {
        centre = x;
    }
    let y_min = -0.12 * h;
    (Axis::linear(centre - half, centre + half), Axis::linear(y_min, y_min + plot.height() / s))
}

/// "4.7", "−12.0": degrees with one decimal.
fn degrees(rad: f64) -> String {
    signed(rad.to_degrees(), 1)
}

/// `v` with `decimals` decimals, a typographic minus, and no "−0.0".
fn signed(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    if s.bytes().all(|b| matches!(b, b'-' | b'0' | b'.')) {
        s.trim_start_matches('-').to_string()
    } else {
        s.replace('-', "−")
    }
}

fn draw_on<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, frame: &RobotFrame, style: &Style) -> Result<Layout, DrawingAreaErrorKind<DB::ErrorType>> {
    let (bounds, screen) = marks::cleared(area)?;

    let g = frame.geometry.usable();
    let finite = frame.state.iter().all(|v| v.is_finite());
    let [theta_w, mut theta_b, _, _, phi, _] = frame.state.map(|v| if v.is_finite() { v.clamp(-1e12, 1e12) } else { 0.0 });
    let fallen = frame.fallen.filter(|t| t.is_finite());
    if fallen.is_some() {
        let ground = g.ground_angle();
        theta_b = theta_b.clamp(-ground, ground);
    }
    let r = g.wheel_radius;
    let x = r * theta_w;

    let pad = style.px(6.0);
    let small = style.small_px();
    let body = style.body_px();
    let caption = caption_lines(frame, finite, theta_b, x, phi, body, bounds.width() - 2.0 * pad);
    let caption_h = caption.len() as f64 * text::line_height(body) + style.px(4.0);
    let inner_bottom = bounds.bottom - pad - caption_h;
    let inner_h = (inner_bottom - bounds.top - pad).max(1.0);
    // Top view: a square of at most 30 % of the width, beside the side view.
    let top_side = (0.3 * bounds.width()).min(inner_h - text::line_height(small) - style.px(4.0)).max(1.0).floor();
    let side_right = (bounds.right - pad - top_side - style.px(12.0)).max(bounds.left + pad + 1.0);
    let scale_h = axes::x_labels_height(style) + text::line_height(small) + style.px(2.0);
    let plot = PixelRect { left: (bounds.left + pad).round(), top: (bounds.top + pad).round(), right: side_right.round(), bottom: (inner_bottom - scale_h).round().max(bounds.top + pad + 1.0) };
    let (x_axis, y_axis) = side_window(&plot, &g, x, frame.x_range);
    let layout = Layout { plot, x: x_axis, y: y_axis, legend: PixelRect::default() };
    let at = |wx: f64, wy: f64| layout.to_pixel(wx, wy);
    let s = plot.width() / (x_axis.max - x_axis.min);

    // Ground and its scale.
    let mut pen = Pen::new();
    let (_, ground) = at(x_axis.min, 0.0);
    let everywhere = PixelRect { left: f64::MIN, top: f64::MIN, right: f64::MAX, bottom: f64::MAX };
    fill_rect(&screen, &PixelRect { top: ground, ..plot }, palette::GRID, 1.0)?;
    pen.polyline(&screen, style, &everywhere, &Stroke::solid(palette::FRAME, 1.5), [Some((plot.left, ground)), Some((plot.right, ground))])?;
    let count = (plot.width() / style.px(70.0)).floor().max(2.0) as usize;
    let (_, ticks) = axes::linear(x_axis.min, x_axis.max, count, true);
    let tick_label = Label::new(small, HPos::Center, VPos::Top);
    for (v, l) in ticks.values.iter().zip(&ticks.labels) {
        let (px, _) = at(*v, 0.0);
        pen.polyline(&screen, style, &everywhere, &Stroke::solid(palette::FRAME, 1.0), [Some((px, ground)), Some((px, ground + style.px(4.0)))])?;
        text::draw(&screen, style, l, (px, ground + style.px(5.0)), &tick_label)?;
    }
    let scale_title = axes::axis_title("position x = r·θw", "m", ticks.exponent);
    let title_label = Label::new(small, HPos::Center, VPos::Top);
    text::draw(&screen, style, &scale_title, ((plot.left + plot.right) / 2.0, ground + style.px(5.0) + text::line_height(small)), &title_label)?;

    // Upright reference, body, wheel, spoke, centre of gravity.
    let axle = (x, r);
    let (sb, cb) = theta_b.sin_cos();
    let tip = (x + 2.0 * g.body_length * sb, r + 2.0 * g.body_length * cb);
    let cog = (x + g.body_length * sb, r + g.body_length * cb);
    let ref_top = at(x, r + 2.0 * g.body_length);
    let clip = plot;
    pen.polyline(&screen, style, &clip, &Stroke::solid(palette::GREY, 1.0).dashed(Dash { on: 3.0, off: 3.0 }), [Some(at(axle.0, axle.1)), Some(ref_top)])?;
    let half_t = g.body_thickness() / 2.0;
    let n = (cb * half_t, -sb * half_t);
    let corners = [(axle.0 + n.0, axle.1 + n.1), (tip.0 + n.0, tip.1 + n.1), (tip.0 - n.0, tip.1 - n.1), (axle.0 - n.0, axle.1 - n.1)].map(|(a, b)| at(a, b));
    fill_polygon(&screen, &corners, palette::BLUE, 0.25)?;
    let outline = [corners[0], corners[1], corners[2], corners[3], corners[0]].map(Some);
    pen.polyline(&screen, style, &everywhere, &Stroke::solid(palette::BLUE, 1.5), outline)?;
    let centre = at(axle.0, axle.1);
    let radius = (r * s).round().clamp(1.0, 1e6) as i32;
    screen.draw(&Circle::new(to_backend(centre), radius, palette::BACKGROUND.filled()))?;
    screen.draw(&Circle::new(to_backend(centre), radius, ShapeStyle { color: palette::BLACK.to_rgba(), filled: false, stroke_width: style.stroke(1.5) }))?;
    let spoke = at(x + r * theta_w.sin(), r + r * theta_w.cos());
    pen.polyline(&screen, style, &everywhere, &Stroke::solid(palette::VERMILLION, 2.0), [Some(centre), Some(spoke)])?;
    screen.draw(&Circle::new(to_backend(centre), style.px(2.0).round().max(1.0) as i32, palette::BLACK.filled()))?;
    let cog_px = at(cog.0, cog.1);
    let cog_r = style.px(4.0).round().max(2.0) as i32;
    screen.draw(&Circle::new(to_backend(cog_px), cog_r, palette::BACKGROUND.filled()))?;
    screen.draw(&Circle::new(to_backend(cog_px), cog_r, ShapeStyle { color: palette::BLACK.to_rgba(), filled: false, stroke_width: style.stroke(1.0) }))?;
    marks::marker_stroked(&screen, style, Marker::Plus, cog_px, 8.0, palette::BLACK, 1.0, 1.0)?;

    // Top view.
    let tv = PixelRect { left: (bounds.right - pad - top_side).round(), top: (bounds.top + pad + text::line_height(small) + style.px(4.0)).round(), right: (bounds.right - pad).round(), bottom: 0.0 };
    let tv = PixelRect { bottom: tv.top + top_side, ..tv };
    draw_top_view(&screen, style, &tv, &g, phi)?;
    text::draw(&screen, style, "top view", ((tv.left + tv.right) / 2.0, bounds.top + pad), &Label::new(small, HPos::Center, VPos::Top))?;

    if let Some(t) = fallen {
        let l = Label { color: palette::VERMILLION, ..Label::new(body, HPos::Left, VPos::Top) }.bold();
        let said = format!("fell at t = {t:.2} s");
        let words = text::fit(&said, body, true, plot.width() - style.px(8.0));
        text::draw(&screen, style, &words, (plot.left + style.px(4.0), plot.top + style.px(2.0)), &l)?;
    }

    // Caption.
    let label = Label::new(body, HPos::Left, VPos::Top);
    for (i, line) in caption.iter().enumerate() {
        text::draw(&screen, style, line, (bounds.left + pad, bounds.bottom - pad - caption_h + style.px(2.0) + i as f64 * text::line_height(body)), &label)?;
    }
    Ok(layout)
}

/// The caption in one line, or in two ("t · θb" and "x · φ" with the notes) when the widest
/// caption of its kind does not fit `width` px: decided from a template, so that the layout does
/// not jump between frames of an animation.
fn caption_lines(frame: &RobotFrame, finite: bool, theta_b: f64, x: f64, phi: f64, size: f64, width: f64) -> Vec<String> {
    let t = if frame.time.is_finite() { frame.time.clamp(-1e9, 1e9) } else { 0.0 };
    let first = format!("t = {t:.2} s · θb = {}°", degrees(theta_b));
    let mut second = format!("x = {} m · φ = {}°", signed(x, 3), degrees(phi));
    if !finite {
        second.push_str(" · state not finite");
    }
    if !frame.note.is_empty() {
        second.push_str(" · ");
        second.push_str(&frame.note);
    }
    let template = format!("t = 000.00 s · θb = −000.0° · x = −0.000 m · φ = −0000.0°{}", if frame.note.is_empty() { "" } else { " · " });
    if text::width(&template, size, false) + text::width(&frame.note, size, false) <= width {
        vec![format!("{first} · {second}")]
    } else {
        vec![text::fit(&first, size, false, width).into_owned(), text::fit(&second, size, false, width).into_owned()]
    }
}

/// The robot from above in the square `r` (px), turned by `phi`.
fn draw_top_view<DB: DrawingBackend>(screen: &DrawingArea<DB, Shift>, style: &Style, r: &PixelRect, g: &RobotGeometry, phi: f64) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let mut pen = Pen::new();
    let edge = [(r.left, r.top), (r.right, r.top), (r.right, r.bottom), (r.left, r.bottom), (r.left, r.top)].map(Some);
    pen.polyline(screen, style, &PixelRect { left: f64::MIN, top: f64::MIN, right: f64::MAX, bottom: f64::MAX }, &Stroke::solid(palette::GRID, 1.0), edge)?;
    let wheel_w = 0.18 * g.width;
    let extent = (g.width / 2.0 + wheel_w).hypot(g.wheel_radius.max(g.body_thickness())).max(0.6 * g.width);
    let s = r.width() / (2.0 * 1.3 * extent);
    let c = ((r.left + r.right) / 2.0, (r.top + r.bottom) / 2.0);
    let (sp, cp) = phi.sin_cos();
    // body frame: f forward, n to the left; pixel y grows downwards
    let px = |fwd: f64, left: f64| (c.0 + s * (fwd * cp - left * sp), c.1 - s * (fwd * sp + left * cp));
    let rect = |f0: f64, f1: f64, l0: f64, l1: f64| [px(f0, l0), px(f1, l0), px(f1, l1), px(f0, l1)];
    let clip = *r;
    let reference = Stroke::solid(palette::GREY, 1.0).dashed(Dash { on: 3.0, off: 3.0 });
    pen.polyline(screen, style, &clip, &reference, [Some(c), Some((r.right, c.1))])?;
    let t = g.body_thickness();
    let chassis = rect(-t / 2.0, t / 2.0, -0.42 * g.width, 0.42 * g.width);
    fill_polygon(screen, &chassis, palette::BLUE, 0.25)?;
    pen.polyline(screen, style, &clip, &Stroke::solid(palette::BLUE, 1.5), [chassis[0], chassis[1], chassis[2], chassis[3], chassis[0]].map(Some))?;
    for side in [1.0, -1.0] {
        let l0 = side * g.width / 2.0 - wheel_w / 2.0;
        let w = rect(-g.wheel_radius, g.wheel_radius, l0, l0 + wheel_w);
        fill_polygon(screen, &w, palette::BLACK, 0.85)?;
    }
    // heading arrow
    let len = 1.15 * extent;
    let head = 0.22 * extent;
    let tip = px(len, 0.0);
    pen.polyline(screen, style, &clip, &Stroke::solid(palette::VERMILLION, 2.0), [Some(c), Some(px(len - 0.6 * head, 0.0))])?;
    fill_polygon(screen, &[tip, px(len - head, 0.45 * head), px(len - head, -0.45 * head)], palette::VERMILLION, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    const PLOT: PixelRect = PixelRect { left: 0.0, top: 0.0, right: 400.0, bottom: 200.0 };

    #[test]
    fn the_window_has_equal_scales_and_holds_the_upright_robot() {
        let g = RobotGeometry::default();
        let (x, y) = side_window(&PLOT, &g, 0.0, [0.0, 0.0]);
        let sx = PLOT.width() / (x.max - x.min);
        let sy = PLOT.height() / (y.max - y.min);
        assert!((sx - sy).abs() < 1e-9 * sx, "{sx} px/m across, {sy} px/m up");
        assert!(y.min < 0.0 && y.max > g.height(), "ground and the body's tip inside");
        assert!(x.min < -2.0 * g.body_length && x.max > 2.0 * g.body_length, "a fallen body fits");
    }

    #[test]
    fn the_camera_stays_put_for_a_short_run_and_follows_a_long_one() {
        let g = RobotGeometry::default();
        let (a, _) = side_window(&PLOT, &g, 0.01, [-0.02, 0.03]);
        let (b, _) = side_window(&PLOT, &g, 0.03, [-0.02, 0.03]);
        assert!((a.min - b.min).abs() < 1e-12, "fixed on the run's middle");
        assert!(((a.min + a.max) / 2.0 - 0.005).abs() < 1e-12);
        let (c, _) = side_window(&PLOT, &g, 4.0, [0.0, 5.0]);
        assert!(((c.min + c.max) / 2.0 - 4.0).abs() < 1e-12, "centred on the robot");
        let (d, _) = side_window(&PLOT, &g, 9.0, [0.0, 0.01]);
        assert!(((d.min + d.max) / 2.0 - 9.0).abs() < 1e-12, "a robot outside the given range is still followed");
        let (e, _) = side_window(&PLOT, &g, 0.5, [f64::NAN, 1.0]);
        assert!(((e.min + e.max) / 2.0 - 0.5).abs() < 1e-12);
    }

    #[test]
    fn degrees_have_one_decimal_and_a_real_minus() {
        assert_eq!(degrees(0.1), "5.7");
        assert_eq!(degrees(-0.1), "−5.7");
        assert_eq!(degrees(-1e-9), "0.0");
        assert_eq!(signed(-1e-6, 3), "0.000");
        assert_eq!(signed(-0.0125, 3), "−0.013");
    }

    #[test]
    fn unusable_dimensions_fall_back_to_table_1() {
        let g = RobotGeometry { wheel_radius: f64::NAN, body_length: -1.0, width: 0.2 }.usable();
        assert!((g.wheel_radius - 0.025).abs() < 1e-15 && (g.body_length - 0.1073).abs() < 1e-15 && (g.width - 0.2).abs() < 1e-15);
    }
}
