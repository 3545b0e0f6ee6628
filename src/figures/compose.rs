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
//!
//! The figures of the studies:
//!
//! | function | file | panels |
//! |---|---|---|
//! | [`montecarlo_figure`] | `montecarlo.svg` | 6: distributions of δλ(Ad), ΔA, ΔG over the seeds × 2 subsystems |
//! | [`montecarlo_poles_figure`] | `montecarlo-poles.svg` | 2: the pole clouds of both subsystems |
//! | [`sweep_figure`] | `sweep-prefilter.svg` / `sweep-noise.svg` ([`sweep_file_name`]) | 6: δλ(Ad), ΔA, ΔG along the sweep × 2 subsystems |
//! | [`validation_figure`] | `validation.svg` | 5: θb(t) of every gain, and four frames of the robot under one |
//!
//! [`montecarlo_figures`] returns the two Monte Carlo figures as `(file name, SVG)`.

use plotters::coord::Shift;
use plotters::prelude::{DrawingArea, DrawingAreaErrorKind, DrawingBackend, SVGBackend};
use plotters::style::text_anchor::{HPos, VPos};

use crate::config::{Config, ExcitationKind};
use crate::experiment::RunResult;
use crate::robot::RobotParams;
use crate::studies::{MonteCarloResult, SweepAxis, SweepResult, ValidationResult};

use super::marks::fill_rect;
use super::text::{self, Label};
use super::surface::{area_over, DynBackend};
use super::{cloud, distribution, from_run, from_studies, palette, polemap, responses, robot_frame, sweep, timeseries, FigureError, PixelRect, Style};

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
    F: FnMut(usize, &DrawingArea<DynBackend<'_>, Shift>, &Style) -> Result<(), FigureError>,
{
    let style = Style::svg();
    let header = sheet.header_height().ceil() as u32;
    let height = header + sheet.rows as u32 * sheet.panel_height + MARGIN as u32;
    let mut svg = String::new();
    {
        let mut backend = SVGBackend::with_string(&mut svg, (WIDTH, height));
        let root = area_over(&mut backend);
        draw_header(&root, sheet, &style, height).map_err(FigureError::from_drawing)?;
        let body = root.margin(header, MARGIN as u32, 0, 0);
        for (i, area) in body.split_evenly((sheet.rows, sheet.cols)).iter().enumerate() {
            panel(i, area, &style)?;
        }
        root.present().map_err(FigureError::from_drawing)?;
    }
    Ok(svg)
}

/// Renders `sheet` with rows of their own heights: `rows[r] = (height, columns)`, calling
/// `panel(i, area, style)` for panel i (row-major over all rows).
fn render_rows<F>(sheet: &Sheet, rows: &[(u32, usize)], mut panel: F) -> Result<String, FigureError>
where
    F: FnMut(usize, &DrawingArea<DynBackend<'_>, Shift>, &Style) -> Result<(), FigureError>,
{
    let style = Style::svg();
    let header = sheet.header_height().ceil() as u32;
    let height = header + rows.iter().map(|r| r.0).sum::<u32>() + MARGIN as u32;
    let mut svg = String::new();
    {
        let mut backend = SVGBackend::with_string(&mut svg, (WIDTH, height));
        let root = area_over(&mut backend);
        draw_header(&root, sheet, &style, height).map_err(FigureError::from_drawing)?;
        let mut rest = root.margin(header, MARGIN as u32, 0, 0);
        let mut i = 0;
        for &(h, cols) in rows {
            let (row, below) = rest.split_vertically(h);
            for area in row.split_evenly((1, cols.max(1))) {
                panel(i, &area, &style)?;
                i += 1;
            }
            rest = below;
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

/// The metrics of the study figures: δλ(Ad), ΔA and ΔG (indices into
/// [`crate::studies::METRIC_KEYS`]).
pub const STUDY_METRICS: [usize; 3] = [0, 1, 4];

/// The Monte Carlo figure (`montecarlo.svg`): the distributions over the seeds of δλ(Ad), ΔA and
/// ΔG (rows) for both subsystems (columns), a row per solve. `this_seed`: the current run, whose
/// values are marked; `paper_solve`: the solve whose Table 2 value is marked (LS, TLS or TLS+PF;
/// see [`from_studies::paper_value`] for when that comparison is fair).
///
/// # Errors
/// [`FigureError`] if the SVG backend fails.
pub fn montecarlo_figure(mc: &MonteCarloResult, this_seed: Option<&RunResult>, paper: bool) -> Result<String, FigureError> {
    let failed = if mc.failed_runs.is_empty() { String::new() } else { format!(" {} of the runs failed as a whole (counted as failures of every solve).", mc.failed_runs.len()) };
    let sheet = Sheet {
        title: "Monte Carlo — error metrics over the seeds".into(),
        caption: format!(
            "{} seeds ({}). Per solve: the median (bar), 25–75 % (box), 10–90 % (whiskers) and the extremes (ticks) on a logarithmic axis; values of zero have no place on it and are left out.{}{}{}",
            mc.seeds,
            vary_words(mc.vary),
            if this_seed.is_some() { " Blue dot: the current run." } else { "" },
            if paper { " ×: the value Table 2 of the paper prints (LS: column b, TLS: c, TLS+PF: d)." } else { "" },
            failed
        ),
        rows: STUDY_METRICS.len(),
        cols: 2,
        panel_height: (110 + 26 * mc.solves.len().max(1)).min(400) as u32,
    };
    render(&sheet, |i, area, style| {
        let (k, sub) = (STUDY_METRICS.get(i / 2).copied().unwrap_or(usize::MAX), i % 2);
        let mut d = from_studies::distribution(mc, sub, k, this_seed, paper);
        d.title = format!("Subsystem {}: {}, {}", sub + 1, from_studies::metric_name(k, sub), from_studies::METRIC_DESCRIPTIONS.get(k).copied().unwrap_or(""));
        distribution::draw(area, &d, style).map(|_| ())
    })
}

fn vary_words(v: crate::studies::Vary) -> &'static str {
    match v {
        crate::studies::Vary::Noise => "the noise seed varied, the excitation fixed",
        crate::studies::Vary::Excitation => "the excitation seed varied, the noise fixed",
        crate::studies::Vary::Both => "noise and excitation seeds varied",
    }
}

/// The pole clouds of a Monte Carlo study (`montecarlo-poles.svg`): the achieved poles of every
/// seed, both subsystems, zoomed to the clouds.
///
/// # Errors
/// [`FigureError`] if the SVG backend fails.
pub fn montecarlo_poles_figure(mc: &MonteCarloResult) -> Result<String, FigureError> {
    let sheet = Sheet {
        title: "Monte Carlo — achieved closed-loop poles over the seeds".into(),
        caption: format!(
            "The poles eig(A + BF̂) each solve's gain achieves on the true robot, for the first {} of {} seeds ({}), against the desired poles Λ (+). Zoomed to the clouds' 1–99 % extent; dashed: the unit circle.",
            mc.seeds.min(crate::studies::CLOUD_SEEDS),
            mc.seeds,
            vary_words(mc.vary)
        ),
        rows: 1,
        cols: 2,
        panel_height: 440,
    };
    render(&sheet, |i, area, style| {
        let mut c = from_studies::pole_cloud(mc, i, true);
        c.title = format!("Subsystem {}", i + 1);
        cloud::draw(area, &c, style).map(|_| ())
    })
}

/// The Monte Carlo figures as `(file name, SVG)`: `montecarlo.svg` and `montecarlo-poles.svg`.
///
/// # Errors
/// The first [`FigureError`].
pub fn montecarlo_figures(mc: &MonteCarloResult, this_seed: Option<&RunResult>, paper: bool) -> Result<Vec<(&'static str, String)>, FigureError> {
    Ok(vec![("montecarlo.svg", montecarlo_figure(mc, this_seed, paper)?), ("montecarlo-poles.svg", montecarlo_poles_figure(mc)?)])
}

/// `sweep-prefilter.svg` or `sweep-noise.svg`.
pub fn sweep_file_name(axis: SweepAxis) -> &'static str {
    match axis {
        SweepAxis::PrefilterOrder => "sweep-prefilter.svg",
        SweepAxis::NoiseScale => "sweep-noise.svg",
    }
}

/// The sweep figure ([`sweep_file_name`]): δλ(Ad), ΔA and ΔG (rows) for both subsystems
/// (columns) along the sweep, a curve per solve.
///
/// # Errors
/// [`FigureError`] if the SVG backend fails.
pub fn sweep_figure(sw: &SweepResult) -> Result<String, FigureError> {
    let (what, title) = match sw.axis {
        SweepAxis::PrefilterOrder => ("the prefilter order M", format!("Sweep — the prefilter order M, at noise × {}", (sw.at * 1000.0).round() / 1000.0)),
        SweepAxis::NoiseScale => ("a factor on every noise level", format!("Sweep — the noise level, at M = {}", sw.at.round())),
    };
    let best = match (sw.axis, sw.best) {
        (SweepAxis::PrefilterOrder, Some(b)) => format!(" Ring and ▼ (best): the order with the smallest median δλ(Ad1) of TLS+PF (subsystem 1), M = {}.", b.round()),
        (SweepAxis::NoiseScale, Some(b)) => format!(" Ring and ▼ (best): the factor with the smallest median δλ(Ad1) of TLS+PF (subsystem 1), {}.", (b * 1000.0).round() / 1000.0),
        _ => String::new(),
    };
    let current = match sw.axis {
        SweepAxis::PrefilterOrder => format!("M = {}", sw.current.round()),
        SweepAxis::NoiseScale => format!("factor {}", (sw.current * 1000.0).round() / 1000.0),
    };
    let sheet = Sheet {
        title,
        caption: format!(
            "The median over {} seeds per point (lines) and the 10–90 % range (bands) as {what} moves; the same seeds at every point. Dashed (current): the configuration's own value, {current}.{best}",
            sw.seeds
        ),
        rows: STUDY_METRICS.len(),
        cols: 2,
        panel_height: 290,
    };
    render(&sheet, |i, area, style| {
        let (k, sub) = (STUDY_METRICS.get(i / 2).copied().unwrap_or(usize::MAX), i % 2);
        let mut c = from_studies::sweep_chart(sw, sub, k);
        c.title = format!("Subsystem {}: {}", sub + 1, from_studies::metric_name(k, sub));
        // the caption gives the values: short legend texts keep the legend to two rows
        c.band_label = "10–90 %".into();
        c.current_label = "current".into();
        c.best_label = "best".into();
        sweep::draw(area, &c, style).map(|_| ())
    })
}

/// "settles in 1.2 s", "fell at 2.3 s", "stays up, does not settle".
fn verdict_words(v: &crate::studies::Verdict) -> String {
    match (v.fall_time, v.settling_time) {
        (Some(t), _) => format!("fell at {} s", seconds((t * 100.0).round() / 100.0)),
        (None, Some(t)) if v.stays_up => format!("settles in {} s, overshoot {:.0} %", seconds((t * 100.0).round() / 100.0), v.overshoot_percent),
        _ if v.stays_up => "stays up, does not settle".to_string(),
        _ => "stopped early".to_string(),
    }
}

/// The validation figure (`validation.svg`): θb(t) of every gain on the nonlinear robot, the
/// linear model's response dashed for the gains named in `dashed`; under it, four frames of the
/// robot under the gain `focus` (or the first that fell, or the first identified one) at 0, 5 %,
/// 20 % and 100 % of the horizon.
///
/// # Errors
/// [`FigureError`] if the SVG backend fails.
pub fn validation_figure(v: &ValidationResult, dashed: &[&str], focus: Option<&str>, params: &RobotParams) -> Result<String, FigureError> {
    let s = v.settings;
    let verdicts: Vec<String> = v.runs.iter().map(|r| format!("{}: {}", r.label, verdict_words(&r.verdict))).collect();
    let skipped: Vec<String> = v.skipped.iter().map(|(l, why)| format!("{l} ({why})")).collect();
    let focus_run = focus
        .and_then(|f| v.runs.iter().position(|r| r.label == f))
        .or_else(|| v.runs.iter().position(|r| r.verdict.fall_time.is_some()))
        .or_else(|| v.runs.iter().position(|r| r.kind == crate::studies::GainKind::Identified))
        .unwrap_or(0);
    let focus_label = v.runs.get(focus_run).map_or("", |r| r.label.as_str());
    let sheet = Sheet {
        title: "The identified controllers on the plant".into(),
        caption: format!(
            "Every gain applied to the nonlinear robot from a {}° tilt, no excitation, for {} s; the robot falls when |θb| exceeds {}°. {}.{} Below: the robot under {focus_label}.",
            s.tilt_deg,
            s.horizon,
            s.bound_deg,
            verdicts.join("; "),
            if skipped.is_empty() { String::new() } else { format!(" Without a gain: {}.", skipped.join("; ")) }
        ),
        rows: 2,
        cols: 1,
        panel_height: 0,
    };
    let n = v.time.len();
    let rows_at = [0.0, 0.05, 0.2, 1.0].map(|f: f64| ((n.saturating_sub(1)) as f64 * f).round() as usize);
    render_rows(&sheet, &[(380, 1), (210, 2), (210, 2)], |i, area, style| {
        if i == 0 {
            return responses::draw(area, &from_studies::responses(v, dashed), style).map(|_| ());
        }
        let row = rows_at.get(i - 1).copied().unwrap_or(0);
        match from_studies::validation_frame(v, focus_run, row, params) {
            Some(f) => robot_frame::draw(area, &f, style).map(|_| ()),
            None => Ok(()),
        }
    })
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
