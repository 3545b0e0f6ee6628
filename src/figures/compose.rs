//! Whole paper figures as SVG documents, for course notes and papers: each a grid of panels
//! under a figure title and a caption, 720 px wide (7.5 in at 96 px/in, so 12 px text prints
//! at about 9 pt on a 7 in column), drawn with plotters' SVG backend into a string.
//!
//! | function | file | panels |
//! |---|---|---|
//! | [`fig2_noise`] | `fig2-noise.svg` | 3: noise on θw, θb, φ, raw and prefiltered |
//! | [`fig3_excitation`] | `fig3-excitation.svg` | 2: v1, v2 (V), raw and prefiltered |
//! | [`fig4_response`] | `fig4-response.svg` | 6: every state, measured and true |
//! | [`fig5_poles`] | `fig5-poles.svg` | 2: the pole maps of both subsystems |
//!
//! [`paper_figures`] returns all four as `(file name, SVG)`; writing them is the caller's
//! business (no file system here, so this compiles for wasm32 too).

use plotters::coord::Shift;
use plotters::prelude::{DrawingArea, DrawingAreaErrorKind, DrawingBackend, IntoDrawingArea, SVGBackend};
use plotters::style::text_anchor::{HPos, VPos};

use crate::config::{Config, ExcitationKind};
use crate::experiment::RunResult;

use super::marks::fill_rect;
use super::text::{self, Label};
use super::{from_run, palette, polemap, timeseries, FigureError, PixelRect, Style};

/// Width of every figure (SVG user units = CSS px).
pub const WIDTH: u32 = 720;
/// Figure title size (px).
const TITLE_PX: f64 = 15.0;
/// Caption size (px).
const CAPTION_PX: f64 = 12.0;
/// Margin around the figure (px).
const MARGIN: f64 = 8.0;

/// A figure: title, caption, and a grid of `rows × cols` panels each `panel_height` px high.
struct Sheet {
    title: String,
    caption: String,
    rows: usize,
    cols: usize,
    panel_height: u32,
}

impl Sheet {
    fn caption_lines(&self) -> Vec<String> {
        text::wrap(&self.caption, CAPTION_PX, f64::from(WIDTH) - 2.0 * MARGIN)
    }

    fn header_height(&self) -> f64 {
        MARGIN + text::line_height(TITLE_PX) + self.caption_lines().len() as f64 * text::line_height(CAPTION_PX) + 4.0
    }
}

/// Draws the title and the caption.
fn draw_header<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, sheet: &Sheet, style: &Style, height: u32) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let screen = root.use_screen_coord();
    fill_rect(&screen, &PixelRect { left: 0.0, top: 0.0, right: f64::from(WIDTH), bottom: f64::from(height) }, palette::BACKGROUND, 1.0)?;
    let title = Label::new(TITLE_PX, HPos::Left, VPos::Top).bold();
    text::draw(&screen, style, &sheet.title, (MARGIN, MARGIN), &title)?;
    let caption = Label::new(CAPTION_PX, HPos::Left, VPos::Top);
    for (i, line) in sheet.caption_lines().iter().enumerate() {
        text::draw(&screen, style, line, (MARGIN, MARGIN + text::line_height(TITLE_PX) + i as f64 * text::line_height(CAPTION_PX)), &caption)?;
    }
    Ok(())
}

/// Renders `sheet`, calling `panel(i, area, style)` for panel i (row-major).
fn render<F>(sheet: &Sheet, mut panel: F) -> Result<String, FigureError>
where
    F: FnMut(usize, &DrawingArea<SVGBackend<'_>, Shift>, &Style) -> Result<(), FigureError>,
{
    let style = Style::svg();
    let header = sheet.header_height().ceil() as u32;
    let height = header + sheet.rows as u32 * sheet.panel_height + MARGIN as u32;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (WIDTH, height)).into_drawing_area();
        draw_header(&root, sheet, &style, height).map_err(FigureError::from_drawing)?;
        let body = root.margin(header, MARGIN as u32, 0, 0);
        for (i, area) in body.split_evenly((sheet.rows, sheet.cols)).iter().enumerate() {
            panel(i, area, &style)?;
        }
        root.present().map_err(FigureError::from_drawing)?;
    }
    Ok(svg)
}

/// Seconds for a caption ("5", "0.25").
fn seconds(t: f64) -> String {
    format!("{}", (t * 1e6).round() / 1e6)
}

/// "samples 50 to 450 (5 s to 45 s)".
fn window_words(config: &Config) -> String {
    let w = &config.experiment.window;
    match from_run::window_band(config) {
        Some([a, b]) => format!("samples {} to {} ({} s to {} s)", w.start, w.start.saturating_add(w.length), seconds(a), seconds(b)),
        None => format!("samples {} to {}", w.start, w.start.saturating_add(w.length)),
    }
}

/// Fig. 2: the measurement noise on θw, θb and φ, raw and prefiltered, one panel each.
///
/// # Errors
/// [`FigureError`] if the SVG backend fails.
pub fn fig2_noise(run: &RunResult, config: &Config) -> Result<String, FigureError> {
    let sheet = Sheet {
        title: "Fig. 2 — Measurement noise on θw, θb and φ".into(),
        caption: format!(
            "Raw measurement noise ε and the same noise after the prefilter (moving average of order M = {}). Shaded with dashed edges: the data window the solver uses, {}.",
            run.prefiltered.order,
            window_words(config)
        ),
        rows: from_run::NOISE_STATES.len(),
        cols: 1,
        panel_height: 200,
    };
    render(&sheet, |i, area, style| {
        let state = from_run::NOISE_STATES.get(i).copied().unwrap_or(usize::MAX);
        timeseries::draw(area, &from_run::noise(run, config, state), style).map(|_| ())
    })
}

/// Fig. 3: the exciting signals v1 and v2 (V), raw and prefiltered.
///
/// # Errors
/// [`FigureError`] if the SVG backend fails.
pub fn fig3_excitation(run: &RunResult, config: &Config) -> Result<String, FigureError> {
    let kind = match config.experiment.excitation.kind {
        ExcitationKind::Random => "uniformly random",
        ExcitationKind::Chirp => "linear chirp",
    };
    let sheet = Sheet {
        title: "Fig. 3 — Exciting signals v1 and v2".into(),
        caption: format!(
            "The {kind} exciting signal added to the state feedback, raw and after the prefilter (moving average of order M = {}). Shaded: the data window, {}.",
            run.prefiltered.order,
            window_words(config)
        ),
        rows: 2,
        cols: 1,
        panel_height: 200,
    };
    render(&sheet, |i, area, style| timeseries::draw(area, &from_run::excitation(run, config, i), style).map(|_| ()))
}

/// Fig. 4: the closed-loop response of the six states, measured and true, in three rows of two.
///
/// # Errors
/// [`FigureError`] if the SVG backend fails.
pub fn fig4_response(run: &RunResult, config: &Config) -> Result<String, FigureError> {
    let sheet = Sheet {
        title: "Fig. 4 — Closed-loop response of the six states".into(),
        caption: format!(
            "True states under the initial gain F₀ while the exciting signal drives the robot, and their noisy measurements where noise is added. Shaded: the data window, {}.",
            window_words(config)
        ),
        rows: 3,
        cols: 2,
        panel_height: 210,
    };
    render(&sheet, |i, area, style| timeseries::draw(area, &from_run::response(run, config, i), style).map(|_| ()))
}

/// Fig. 5: the pole maps of both subsystems side by side, on the unit disc.
///
/// # Errors
/// [`FigureError`] if the SVG backend fails.
pub fn fig5_poles(run: &RunResult, _config: &Config) -> Result<String, FigureError> {
    let sheet = Sheet {
        title: "Fig. 5 — Closed-loop poles in the z-plane".into(),
        caption: format!(
            "Desired poles Λ (+), the poles of the initial gain (×), and the poles each data-driven gain achieves on the true robot, eig(A + BF); the selected solve ({}) as filled dots. Dashed: the unit circle.",
            run.selected
        ),
        rows: 1,
        cols: 2,
        panel_height: 420,
    };
    render(&sheet, |i, area, style| polemap::draw(area, &from_run::pole_map(run, i), style).map(|_| ()))
}

/// All four figures as `(file name, SVG)`: `fig2-noise.svg`, `fig3-excitation.svg`,
/// `fig4-response.svg`, `fig5-poles.svg`.
///
/// # Errors
/// The first [`FigureError`].
pub fn paper_figures(run: &RunResult, config: &Config) -> Result<Vec<(&'static str, String)>, FigureError> {
    Ok(vec![
        ("fig2-noise.svg", fig2_noise(run, config)?),
        ("fig3-excitation.svg", fig3_excitation(run, config)?),
        ("fig4-response.svg", fig4_response(run, config)?),
        ("fig5-poles.svg", fig5_poles(run, config)?),
    ])
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn the_four_paper_figures_render_in_this_target() {
        // Natively and under wasm32 (node, no DOM): the whole drawing path, text included,
        // never reaches plotters' DOM-based text measurement.
        let config = Config::default();
        let run = crate::experiment::run(&config).expect("the default configuration runs");
        let figures = paper_figures(&run, &config).expect("figures render");
        let names: Vec<&str> = figures.iter().map(|(n, _)| *n).collect();
        assert_eq!(names, ["fig2-noise.svg", "fig3-excitation.svg", "fig4-response.svg", "fig5-poles.svg"]);
        for (name, svg) in &figures {
            assert!(svg.starts_with("<svg ") && svg.trim_end().ends_with("</svg>"), "{name}");
            assert!(svg.len() > 10_000, "{name} has only {} bytes", svg.len());
        }
    }

    #[test]
    fn captions_name_the_window_in_samples_and_seconds() {
        assert_eq!(window_words(&Config::default()), "samples 50 to 450 (5 s to 45 s)");
        assert_eq!(seconds(0.25), "0.25");
    }
}
