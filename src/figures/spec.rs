//! Chart specifications: the owned, serialisable inputs of the pole map ([`super::polemap`]) and
//! the time-series panel ([`super::timeseries`]), for a chart computed in one place and drawn in
//! another.
//!
//! The page's own-data worker runs the own-data module, which has no canvas: it builds a
//! [`Chart`] from an identification ([`super::from_identify`]) — a few thousand numbers, already
//! decimated, never the record itself — and sends it to the main thread, where the lab module
//! deserialises it and draws it with the same chart code as every other figure ([`draw`]), on a
//! canvas or as SVG.
//!
//! JSON shape (externally tagged): `{"poleMap": {title, desired, solves: [{label, poles,
//! selected, marker, color, closedLoop}], clouds: [{label, points, marker, color}], zoom}}` or
//! `{"timeSeries": {title, quantity, unit, lines: [{label, time, values, color, width, dash}],
//! band, logY, xInSamples}}`; poles and points as `[re, im]`, colours as `[r, g, b]`, markers by
//! name (`plus`, `cross`, `dot`, `circle`, `square`, `diamond`, `triangle`, `triangleDown`,
//! `star`), a dash as `[on, off]` CSS px; `null` for a number is NaN (JSON has none: a gap in a
//! line, a pole that is not drawn). Unknown fields are refused; [`Chart::check`] bounds
//! the sizes, so no specification makes the drawing slow or large.

use plotters::coord::Shift;
use plotters::prelude::{DrawingArea, DrawingBackend, RGBColor};
use serde::{Deserialize, Serialize};

use super::cloud::CloudSet;
use super::polemap::{PoleMap, PoleSet, UnstablePole};
use super::timeseries::{Line, Samples, TimeSeries};
use super::{Dash, FigureError, Layout, Marker, Style};

/// Most numbers a chart may carry (every line's times and values, every pole and point).
pub const MAX_NUMBERS: usize = 400_000;
/// Most lines, pole sets or clouds of one chart.
pub const MAX_SERIES: usize = 64;
/// Most characters of one text (title, label).
pub const MAX_TEXT: usize = 400;

/// An sRGB colour `[r, g, b]`.
pub type Rgb = [u8; 3];

/// The colour of a palette entry.
pub fn rgb(c: super::Color) -> Rgb {
    [c.0, c.1, c.2]
}

/// A chart to draw.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub enum Chart {
    /// A pole map (with bootstrap clouds behind the poles).
    PoleMap(PoleMapSpec),
    /// A time-series panel.
    TimeSeries(TimeSeriesSpec),
}

/// The owned [`PoleMap`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct PoleMapSpec {
    /// Title above the plot.
    pub title: String,
    /// Desired poles `[re, im]`.
    #[serde(deserialize_with = "pairs")]
    pub desired: Vec<[f64; 2]>,
    /// Pole sets.
    pub solves: Vec<PoleSetSpec>,
    /// Clouds drawn behind the poles.
    #[serde(default)]
    pub clouds: Vec<CloudSpec>,
    /// Zoom to the poles' extent.
    #[serde(default)]
    pub zoom: bool,
}

/// The owned [`PoleSet`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct PoleSetSpec {
    /// Legend text.
    pub label: String,
    /// Poles `[re, im]`.
    #[serde(deserialize_with = "pairs")]
    pub poles: Vec<[f64; 2]>,
    /// Emphasised (filled dots).
    #[serde(default)]
    pub selected: bool,
    /// Marker when not selected.
    pub marker: Marker,
    /// Colour when not selected.
    pub color: Rgb,
    /// An achieved closed loop: poles on or outside the unit circle are marked unstable.
    #[serde(default)]
    pub closed_loop: bool,
}

/// The owned [`CloudSet`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct CloudSpec {
    /// Legend text.
    pub label: String,
    /// Points `[re, im]`.
    #[serde(deserialize_with = "pairs")]
    pub points: Vec<[f64; 2]>,
    /// Marker.
    pub marker: Marker,
    /// Colour.
    pub color: Rgb,
}

/// The owned [`TimeSeries`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct TimeSeriesSpec {
    /// Title.
    pub title: String,
    /// The quantity on the y axis.
    pub quantity: String,
    /// Its unit.
    #[serde(default)]
    pub unit: String,
    /// The lines.
    pub lines: Vec<LineSpec>,
    /// A shaded band `[t0, t1]` (s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub band: Option<[f64; 2]>,
    /// Logarithmic y axis.
    #[serde(default)]
    pub log_y: bool,
    /// Times are sample numbers.
    #[serde(default)]
    pub x_in_samples: bool,
}

/// The owned [`Line`]: `values[k]` at `time[k]` (NaN breaks the line).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct LineSpec {
    /// Legend text.
    pub label: String,
    /// Times (s, or samples).
    #[serde(deserialize_with = "numbers")]
    pub time: Vec<f64>,
    /// Values (NaN, `null` in JSON: a gap).
    #[serde(deserialize_with = "numbers")]
    pub values: Vec<f64>,
    /// Colour.
    pub color: Rgb,
    /// Width (CSS px).
    pub width: f64,
    /// Dash `[on, off]` (CSS px).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dash: Option<[f64; 2]>,
}

fn color(c: Rgb) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

impl Chart {
    /// Refuses a chart too large to draw quickly, naming what is too large.
    ///
    /// # Errors
    /// A message naming the part and the limit.
    pub fn check(&self) -> Result<(), String> {
        let too_long = |t: &str| t.chars().count() > MAX_TEXT;
        let (numbers, series, texts) = match self {
            Chart::PoleMap(m) => (
                2 * (m.desired.len() + m.solves.iter().map(|s| s.poles.len()).sum::<usize>() + m.clouds.iter().map(|c| c.points.len()).sum::<usize>()),
                m.solves.len() + m.clouds.len(),
                std::iter::once(&m.title).chain(m.solves.iter().map(|s| &s.label)).chain(m.clouds.iter().map(|c| &c.label)).any(|t| too_long(t)),
            ),
            Chart::TimeSeries(t) => (
                t.lines.iter().map(|l| l.time.len() + l.values.len()).sum(),
                t.lines.len(),
                [&t.title, &t.quantity, &t.unit].into_iter().chain(t.lines.iter().map(|l| &l.label)).any(|x| too_long(x)),
            ),
        };
        if numbers > MAX_NUMBERS {
            return Err(format!("chart holds {numbers} numbers; at most {MAX_NUMBERS}"));
        }
        if series > MAX_SERIES {
            return Err(format!("chart holds {series} series; at most {MAX_SERIES}"));
        }
        if texts {
            return Err(format!("chart has a text longer than {MAX_TEXT} characters"));
        }
        Ok(())
    }

    /// The achieved closed-loop poles a pole map marks unstable (none for a time series).
    pub fn unstable_poles(&self) -> Vec<UnstablePole> {
        match self {
            Chart::PoleMap(m) => super::polemap::unstable_poles(&pole_map(m)),
            Chart::TimeSeries(_) => Vec::new(),
        }
    }
}

fn pole_map(m: &PoleMapSpec) -> PoleMap<'_> {
    PoleMap {
        title: m.title.clone(),
        desired: &m.desired,
        initial: &[],
        solves: m.solves.iter().map(|s| PoleSet { label: s.label.clone(), poles: &s.poles, selected: s.selected, marker: s.marker, color: color(s.color), closed_loop: s.closed_loop }).collect(),
        clouds: m.clouds.iter().map(|c| CloudSet { label: c.label.clone(), points: &c.points, marker: c.marker, color: color(c.color) }).collect(),
        zoom: m.zoom,
        highlight: None,
        previous: &[],
        marker_scale: 1.0,
    }
}

fn time_series(t: &TimeSeriesSpec) -> TimeSeries<'_> {
    TimeSeries {
        title: t.title.clone(),
        quantity: t.quantity.clone(),
        unit: t.unit.clone(),
        lines: t
            .lines
            .iter()
            .map(|l| {
                let line = Line::new(l.label.clone(), &l.time, Samples::new(&l.values), color(l.color)).width(if l.width.is_finite() { l.width.clamp(0.25, 8.0) } else { 1.5 });
                match l.dash {
                    Some([on, off]) if on.is_finite() && off.is_finite() && on > 0.0 && off > 0.0 => line.dashed(Dash { on: on.min(100.0), off: off.min(100.0) }),
                    _ => line,
                }
            })
            .collect(),
        band: t.band,
        log_y: t.log_y,
        x_in_samples: t.x_in_samples,
    }
}

/// `chart` as SVG of `width` × `height` px (each clamped to 100 … 4000), drawn by [`draw`]: the
/// page's "SVG" export (through the lab module) and `ddpp identify --svg DIR`.
///
/// # Errors
/// [`FigureError`] when the chart is too large ([`Chart::check`]) or the backend fails.
pub fn svg(chart: &Chart, width: u32, height: u32) -> Result<String, FigureError> {
    let (w, h) = (width.clamp(100, 4000), height.clamp(100, 4000));
    let mut out = String::new();
    {
        let mut backend = plotters::prelude::SVGBackend::with_string(&mut out, (w, h));
        let area = super::surface::area_over(&mut backend);
        area.fill(&super::palette::BACKGROUND).map_err(|e| FigureError { message: e.to_string() })?;
        draw(&area, chart, &Style::svg())?;
        area.present().map_err(|e| FigureError { message: e.to_string() })?;
    }
    Ok(out)
}

/// Draws `chart` on `area` with the chart code of its kind.
///
/// # Errors
/// [`FigureError`] when the backend fails, or the chart is too large ([`Chart::check`]).
pub fn draw<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, chart: &Chart, style: &Style) -> Result<Layout, FigureError> {
    chart.check().map_err(|message| FigureError { message })?;
    match chart {
        Chart::PoleMap(m) => super::polemap::draw(area, &pole_map(m), style),
        Chart::TimeSeries(t) => super::timeseries::draw(area, &time_series(t), style),
    }
}

/// `Vec<f64>` with `null` read as NaN: JSON has no NaN (serde_json writes a non-finite number
/// as `null`), and a NaN value is a gap in a line.
fn numbers<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    let v: Vec<Option<f64>> = Deserialize::deserialize(d)?;
    Ok(v.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect())
}

/// `Vec<[f64; 2]>` with `null` read as NaN (see [`numbers`]).
fn pairs<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<[f64; 2]>, D::Error> {
    let v: Vec<[Option<f64>; 2]> = Deserialize::deserialize(d)?;
    Ok(v.into_iter().map(|[a, b]| [a.unwrap_or(f64::NAN), b.unwrap_or(f64::NAN)]).collect())
}
