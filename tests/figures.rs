//! The figures module drawn to SVG strings: from `ddpp::run(&Config::default())` and from small
//! hand-made inputs. The SVG is read back with a small scanner of plotters' output (one element
//! per line: `<polyline … points="x,y …"/>`, `<circle …/>`, `<text …>\ncontent\n</text>`), and
//! what was drawn is compared with what the returned `Layout` promises.
//!
//! Set `DDPP_FIGURES_OUT=/some/dir` to also write the four paper figures there.
#![cfg(not(target_arch = "wasm32"))]
#![deny(clippy::float_cmp)]

use ddpp::figures::polemap::{self, PoleMap, PoleSet};
use ddpp::figures::timeseries::{self, Line, Samples, TimeSeries};
use ddpp::figures::{compose, from_run, palette, Dash, Layout, PixelRect, Style};
use ddpp::{Config, RunResult};
use plotters::prelude::{DrawingArea, IntoDrawingArea, SVGBackend};
use plotters::coord::Shift;
use std::sync::OnceLock;

// ---------------------------------------------------------------- reading plotters' SVG back

/// The value of attribute `name` in one tag.
fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    let end = tag[start..].find('"')? + start;
    Some(&tag[start..end])
}

fn num(tag: &str, name: &str) -> f64 {
    attr(tag, name).and_then(|v| v.parse().ok()).unwrap_or(f64::NAN)
}

#[derive(Debug, Clone)]
struct Polyline {
    stroke: String,
    width: f64,
    points: Vec<(f64, f64)>,
}

fn polylines(svg: &str) -> Vec<Polyline> {
    svg.lines()
        .filter(|l| l.starts_with("<polyline "))
        .map(|l| Polyline {
            stroke: attr(l, "stroke").unwrap_or("").to_string(),
            width: num(l, "stroke-width"),
            points: attr(l, "points")
                .unwrap_or("")
                .split_whitespace()
                .filter_map(|p| p.split_once(','))
                .map(|(x, y)| (x.parse().unwrap_or(f64::NAN), y.parse().unwrap_or(f64::NAN)))
                .collect(),
        })
        .collect()
}

#[derive(Debug, Clone)]
struct Circle {
    cx: f64,
    cy: f64,
    fill: String,
}

fn circles(svg: &str) -> Vec<Circle> {
    svg.lines()
        .filter(|l| l.starts_with("<circle "))
        .map(|l| Circle { cx: num(l, "cx"), cy: num(l, "cy"), fill: attr(l, "fill").unwrap_or("").to_string() })
        .collect()
}

#[derive(Debug, Clone)]
struct Text {
    x: f64,
    y: f64,
    size: f64,
    rotated: bool,
    content: String,
}

fn texts(svg: &str) -> Vec<Text> {
    let lines: Vec<&str> = svg.lines().collect();
    lines
        .iter()
        .enumerate()
        .filter(|(_, l)| l.starts_with("<text "))
        .map(|(i, l)| Text {
            x: num(l, "x"),
            y: num(l, "y"),
            size: num(l, "font-size"),
            rotated: l.contains("transform=\"rotate(270"),
            content: lines.get(i + 1).map(|c| unescape(c)).unwrap_or_default(),
        })
        .collect()
}

fn unescape(s: &str) -> String {
    s.replace("&lt;", "<").replace("&gt;", ">").replace("&quot;", "\"").replace("&apos;", "'").replace("&amp;", "&")
}

fn has_text(svg: &str, content: &str) -> bool {
    texts(svg).iter().any(|t| t.content == content)
}

fn hex(c: ddpp::figures::Color) -> String {
    format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
}

fn inside(r: &PixelRect, p: (f64, f64), slack: f64) -> bool {
    p.0 >= r.left - slack && p.0 <= r.right + slack && p.1 >= r.top - slack && p.1 <= r.bottom + slack
}

// ---------------------------------------------------------------- rendering helpers

fn render_with<F>(size: (u32, u32), draw: F) -> (String, Layout)
where
    F: FnOnce(&DrawingArea<SVGBackend<'_>, Shift>) -> Layout,
{
    let mut svg = String::new();
    let layout = {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        let layout = draw(&root);
        root.present().expect("present");
        layout
    };
    (svg, layout)
}

fn render_series(fig: &TimeSeries<'_>, size: (u32, u32), style: &Style) -> (String, Layout) {
    render_with(size, |area| timeseries::draw(area, fig, style).expect("time series draws"))
}

fn render_poles(map: &PoleMap<'_>, size: (u32, u32), style: &Style) -> (String, Layout) {
    render_with(size, |area| polemap::draw(area, map, style).expect("pole map draws"))
}

fn default_run() -> &'static (RunResult, Config) {
    static RUN: OnceLock<(RunResult, Config)> = OnceLock::new();
    RUN.get_or_init(|| {
        let config = Config::default();
        let run = ddpp::run(&config).expect("the default configuration runs");
        (run, config)
    })
}

fn paper() -> &'static Vec<(&'static str, String)> {
    static FIGS: OnceLock<Vec<(&'static str, String)>> = OnceLock::new();
    FIGS.get_or_init(|| {
        let (run, config) = default_run();
        let figs = compose::paper_figures(run, config).expect("paper figures render");
        if let Ok(dir) = std::env::var("DDPP_FIGURES_OUT") {
            std::fs::create_dir_all(&dir).expect("output directory");
            for (name, svg) in &figs {
                std::fs::write(std::path::Path::new(&dir).join(name), svg).expect("write figure");
            }
        }
        figs
    })
}

fn figure(name: &str) -> &'static str {
    paper().iter().find(|(n, _)| *n == name).map(|(_, s)| s.as_str()).unwrap_or_else(|| panic!("no figure {name}"))
}

fn sine(n: usize) -> (Vec<f64>, Vec<f64>) {
    let t: Vec<f64> = (0..n).map(|k| k as f64 * 0.1).collect();
    let v = t.iter().map(|x| (0.7 * x).sin()).collect();
    (t, v)
}

fn series<'a>(lines: Vec<Line<'a>>, band: Option<[f64; 2]>, log_y: bool) -> TimeSeries<'a> {
    TimeSeries { title: "test panel".into(), quantity: "v1".into(), unit: "V".into(), lines, band, log_y, x_in_samples: false }
}

// ---------------------------------------------------------------- the paper figures

#[test]
fn paper_figures_are_named_and_complete_svg_documents() {
    let names: Vec<&str> = paper().iter().map(|(n, _)| *n).collect();
    assert_eq!(names, vec!["fig2-noise.svg", "fig3-excitation.svg", "fig4-response.svg", "fig5-poles.svg"]);
    for (name, svg) in paper() {
        assert!(svg.starts_with("<svg ") && svg.trim_end().ends_with("</svg>"), "{name} is not a closed SVG document");
        assert!(svg.contains("width=\"720\""), "{name} is not 720 px wide");
    }
}

#[test]
fn every_axis_title_carries_its_unit() {
    for name in ["fig2-noise.svg", "fig3-excitation.svg", "fig4-response.svg"] {
        let svg = figure(name);
        let t = texts(svg);
        let x_titles = t.iter().filter(|t| t.content.starts_with("time (")).count();
        let y_titles: Vec<&Text> = t.iter().filter(|t| t.rotated).collect();
        let panels = match name {
            "fig2-noise.svg" => 3,
            "fig3-excitation.svg" => 2,
            _ => 6,
        };
        assert_eq!(x_titles, panels, "{name}: one x-axis title per panel");
        assert!(t.iter().filter(|t| t.content.starts_with("time (")).all(|t| t.content == "time (s)" || t.content.ends_with(" s)")), "{name}: x titles in seconds");
        assert_eq!(y_titles.len(), panels, "{name}: one y-axis title per panel");
        for y in y_titles {
            assert!(y.content.ends_with(" rad)") || y.content.ends_with(" rad/s)") || y.content.ends_with(" V)") || y.content.ends_with("(rad)") || y.content.ends_with("(rad/s)") || y.content.ends_with("(V)"), "{name}: y title {:?} has no unit", y.content);
        }
    }
    assert!(has_text(figure("fig3-excitation.svg"), "v1 (V)") && has_text(figure("fig3-excitation.svg"), "v2 (V)"));
    let fig4 = figure("fig4-response.svg");
    assert!(texts(fig4).iter().any(|t| t.rotated && t.content.contains("rad/s)")), "fig. 4 shows a rate in rad/s");
    assert!(texts(fig4).iter().any(|t| t.rotated && t.content.starts_with("θb (") && t.content.ends_with("rad)")));
    let fig5 = figure("fig5-poles.svg");
    assert_eq!(texts(fig5).iter().filter(|t| t.content == "Re z").count(), 2);
    assert_eq!(texts(fig5).iter().filter(|t| t.rotated && t.content == "Im z").count(), 2);
}

#[test]
fn tiny_noise_moves_a_power_of_ten_into_the_axis_title() {
    // σ = 1e-3 on θw, 1e-4 on θb and φ (the defaults).
    let fig2 = figure("fig2-noise.svg");
    for title in ["ε θw (×10⁻³ rad)", "ε θb (×10⁻⁴ rad)", "ε φ (×10⁻⁴ rad)"] {
        assert!(has_text(fig2, title), "missing {title:?}; rotated texts: {:?}", texts(fig2).iter().filter(|t| t.rotated).map(|t| &t.content).collect::<Vec<_>>());
    }
    // and the tick labels are then small numbers, not 0.0001
    assert!(!texts(fig2).iter().any(|t| t.content.starts_with("0.000")));
}

#[test]
fn every_legend_entry_of_the_paper_figures_is_written() {
    let (run, _) = default_run();
    let m = format!("prefiltered, M = {}", run.prefiltered.order);
    for (name, entries) in [
        ("fig2-noise.svg", vec!["raw", m.as_str()]),
        ("fig3-excitation.svg", vec!["raw", m.as_str()]),
        ("fig4-response.svg", vec!["measured", "true"]),
        ("fig5-poles.svg", vec!["desired Λ", "TLS+PF (selected)", "initial gain F₀", "LS", "TLS"]),
    ] {
        for e in entries {
            assert!(has_text(figure(name), e), "{name} lacks the legend entry {e:?}");
        }
    }
}

#[test]
fn the_selected_solve_is_drawn_as_filled_dots_one_per_pole() {
    let (run, _) = default_run();
    let selected_poles: usize = run
        .subsystems
        .iter()
        .flat_map(|s| s.solves.iter())
        .filter(|s| s.label == run.selected)
        .filter_map(|s| s.outcome.as_ref())
        .map(|o| o.closed_loop_poles.len())
        .sum();
    assert_eq!(selected_poles, 6);
    let dots = circles(figure("fig5-poles.svg")).into_iter().filter(|c| c.fill == hex(palette::VERMILLION)).count();
    // one per pole, plus one legend swatch per map
    assert_eq!(dots, selected_poles + 2);
}

#[test]
fn the_response_of_each_state_has_one_line_per_series_in_its_plot_area() {
    // Fig. 4 from the run, panel by panel through the same adapter: the true state is one green
    // polyline in the plot area; the measured one (grey) exists only where noise is added.
    let (run, config) = default_run();
    for state in 0..6 {
        let fig = from_run::response(run, config, state);
        let (svg, layout) = render_series(&fig, (480, 260), &Style::svg());
        let count = |color: &str| polylines(&svg).iter().filter(|p| p.stroke == color && p.points.len() > 2 && p.points.iter().all(|&q| inside(&layout.plot, q, 0.5))).count();
        assert_eq!(count(&hex(palette::GREEN)), 1, "state {state}: true");
        let noisy = config.experiment.noise_std[state] > 0.0;
        assert_eq!(count(&hex(palette::LIGHT_GREY)), usize::from(noisy), "state {state}: measured");
    }
}

// ---------------------------------------------------------------- time series, hand-made

#[test]
fn one_polyline_per_line_series_and_a_break_at_each_gap() {
    let (t, a) = sine(80);
    let b: Vec<f64> = a.iter().map(|v| 0.5 * v).collect();
    let mut c: Vec<f64> = a.iter().map(|v| -v).collect();
    let fig = series(vec![Line::new("a", &t, &a, palette::ORANGE), Line::new("b", &t, &b, palette::PURPLE).width(2.0), Line::new("c", &t, &c, palette::SKY)], None, false);
    let (svg, layout) = render_series(&fig, (640, 300), &Style::svg());
    let in_plot = |svg: &str, color: ddpp::figures::Color| -> Vec<Polyline> {
        polylines(svg).into_iter().filter(|p| p.stroke == hex(color) && p.points.iter().all(|&q| inside(&layout.plot, q, 0.5))).collect()
    };
    for color in [palette::ORANGE, palette::PURPLE, palette::SKY] {
        let lines = in_plot(&svg, color);
        assert_eq!(lines.len(), 1, "{color:?}: one polyline in the plot area");
        assert!(lines[0].points.len() >= 40 && lines[0].points.len() <= 80, "{} vertices", lines[0].points.len());
    }
    assert!((in_plot(&svg, palette::PURPLE)[0].width - 2.0).abs() < 1e-9);
    // Two gaps (a NaN and an infinity) break the line into three.
    c[20] = f64::NAN;
    c[50] = f64::INFINITY;
    let fig = series(vec![Line::new("c", &t, &c, palette::SKY)], None, false);
    let (svg, _) = render_series(&fig, (640, 300), &Style::svg());
    let pieces = polylines(&svg).into_iter().filter(|p| p.stroke == hex(palette::SKY) && p.points.len() > 2).count();
    assert_eq!(pieces, 3);
}

#[test]
fn a_line_vertex_lands_on_the_pixel_the_layout_predicts() {
    let t = [0.0, 1.0, 2.0, 3.0, 4.0];
    let v = [0.0, 2.0, -1.0, 3.0, 1.0];
    let fig = series(vec![Line::new("v", &t, &v[..], palette::ORANGE)], None, false);
    let (svg, layout) = render_series(&fig, (500, 300), &Style::svg());
    let line = polylines(&svg).into_iter().find(|p| p.stroke == hex(palette::ORANGE) && p.points.len() == 5).expect("the line");
    for ((tk, vk), &(px, py)) in t.iter().zip(&v).zip(&line.points) {
        let (ex, ey) = layout.to_pixel(*tk, *vk);
        assert!((ex - px).abs() <= 0.5 && (ey - py).abs() <= 0.5, "({tk}, {vk}) drawn at ({px}, {py}), layout says ({ex}, {ey})");
    }
}

#[test]
fn the_data_window_edges_are_drawn_dashed_at_the_band_ends() {
    let (t, v) = sine(100);
    let fig = series(vec![Line::new("v", &t, &v, palette::ORANGE)], Some([2.0, 7.5]), false);
    let (svg, layout) = render_series(&fig, (600, 300), &Style::svg());
    for edge in [2.0, 7.5] {
        let (x, _) = layout.to_pixel(edge, 0.0);
        let dashes: Vec<Polyline> = polylines(&svg)
            .into_iter()
            .filter(|p| p.stroke == hex(palette::BAND_EDGE) && p.points.iter().all(|q| (q.0 - x).abs() <= 0.5))
            .collect();
        assert!(dashes.len() >= 5, "edge at t = {edge}: {} dashes", dashes.len());
        let top = dashes.iter().flat_map(|d| d.points.iter().map(|q| q.1)).fold(f64::INFINITY, f64::min);
        let bottom = dashes.iter().flat_map(|d| d.points.iter().map(|q| q.1)).fold(f64::NEG_INFINITY, f64::max);
        assert!((top - layout.plot.top).abs() <= 1.0 && bottom > layout.plot.bottom - 10.0, "the edge spans the plot: {top} … {bottom}");
    }
    // the band fill between them
    let (x0, _) = layout.to_pixel(2.0, 0.0);
    let (x1, _) = layout.to_pixel(7.5, 0.0);
    let fill = svg.lines().find(|l| l.starts_with("<rect ") && l.contains("opacity=\"0.08\"")).expect("a band fill");
    assert!((num(fill, "x") - x0).abs() <= 1.0 && (num(fill, "x") + num(fill, "width") - x1).abs() <= 1.0);
}

#[test]
fn the_legend_row_is_above_the_plot_area_and_never_over_it() {
    let (t, v) = sine(60);
    for (width, labels) in [
        (640u32, vec!["raw", "prefiltered, M = 6"]),
        // too narrow for title and legend on one line: the legend moves below the title and wraps
        (260, vec!["raw measurement", "prefiltered, M = 6", "true state"]),
    ] {
        let lines: Vec<Line<'_>> = labels.iter().zip([palette::LIGHT_GREY, palette::BLUE, palette::GREEN]).map(|(l, c)| Line::new(*l, &t, &v, c)).collect();
        let fig = TimeSeries { title: "Noise on θb (body pitch)".into(), ..series(lines, Some([1.0, 4.0]), false) };
        let (svg, layout) = render_series(&fig, (width, 260), &Style::svg());
        assert!(!layout.legend.is_empty());
        assert!(!layout.legend.overlaps(&layout.plot), "width {width}: legend {:?} overlaps plot {:?}", layout.legend, layout.plot);
        assert!(layout.legend.bottom <= layout.plot.top, "width {width}: the legend is above the plot");
        assert!(layout.legend.right <= f64::from(width) && layout.legend.left >= 0.0, "width {width}: legend {:?} is cut off", layout.legend);
        for l in &labels {
            let t = texts(&svg).into_iter().find(|t| t.content == *l).unwrap_or_else(|| panic!("legend entry {l:?} missing"));
            assert!(inside(&layout.legend, (t.x, t.y), 0.5), "{l:?} at ({}, {}) is outside the legend box {:?}", t.x, t.y, layout.legend);
            assert!(!inside(&layout.plot, (t.x, t.y), 0.0), "{l:?} is written over the data");
        }
    }
}

#[test]
fn a_logarithmic_axis_labels_decades_and_skips_non_positive_values() {
    let t: Vec<f64> = (0..50).map(f64::from).collect();
    let v: Vec<f64> = t.iter().map(|x| 10f64.powf(x / 10.0 - 3.0) * if (x % 10.0) < 1.0 { -1.0 } else { 1.0 }).collect();
    let fig = series(vec![Line::new("v", &t, &v, palette::ORANGE)], None, true);
    let (svg, layout) = render_series(&fig, (600, 320), &Style::svg());
    assert!(layout.y.log && layout.y.min > 0.0);
    assert!(has_text(&svg, "10⁻²") && has_text(&svg, "1"), "{:?}", texts(&svg).iter().map(|t| &t.content).collect::<Vec<_>>());
    // samples 0, 10, 20, 30, 40 are negative: five gaps split the line into five pieces
    let pieces = polylines(&svg).into_iter().filter(|p| p.stroke == hex(palette::ORANGE) && p.points.len() > 2).count();
    assert_eq!(pieces, 5);
    // a value on the line lands where the layout says
    let (px, py) = layout.to_pixel(t[5], v[5]);
    assert!(polylines(&svg).iter().any(|p| p.points.iter().any(|q| (q.0 - px).abs() <= 0.5 && (q.1 - py).abs() <= 0.5)));
}

#[test]
fn to_data_inverts_to_pixel() {
    let (t, v) = sine(40);
    let tiny: Vec<f64> = v.iter().map(|x| (x + 1.5) * 1e-4).collect();
    let layouts = [
        render_series(&series(vec![Line::new("v", &t, &v, palette::ORANGE)], Some([1.0, 2.0]), false), (500, 300), &Style::svg()).1,
        render_series(&series(vec![Line::new("v", &t, &tiny, palette::ORANGE)], None, true), (500, 300), &Style::canvas(2.0)).1,
        render_poles(&PoleMap { title: "z".into(), desired: &[[0.3, 0.4], [0.3, -0.4]], initial: &[], solves: vec![], clouds: vec![], zoom: true, highlight: None, previous: &[], marker_scale: 1.0 }, (400, 500), &Style::svg()).1,
    ];
    for layout in layouts {
        for i in 0..=10 {
            for j in 0..=10 {
                let x = layout.x.value(f64::from(i) / 10.0);
                let y = layout.y.value(f64::from(j) / 10.0);
                let (px, py) = layout.to_pixel(x, y);
                let (bx, by) = layout.to_data(px, py);
                let scale_x = x.abs().max(if layout.x.log { 0.0 } else { layout.x.max.abs().max(layout.x.min.abs()) });
                let scale_y = y.abs().max(if layout.y.log { 0.0 } else { layout.y.max.abs().max(layout.y.min.abs()) });
                assert!((bx - x).abs() <= 1e-9 * scale_x.max(1e-300), "x {x} came back as {bx}");
                assert!((by - y).abs() <= 1e-9 * scale_y.max(1e-300), "y {y} came back as {by}");
            }
        }
        // and the plot corners map to the axis ends
        let (x0, y0) = layout.to_data(layout.plot.left, layout.plot.bottom);
        assert!((x0 - layout.x.min).abs() <= 1e-9 * layout.x.min.abs().max(1.0) && (y0 - layout.y.min).abs() <= 1e-9 * layout.y.min.abs().max(layout.y.max.abs()));
    }
}

#[test]
fn scale_multiplies_fonts_and_line_widths() {
    let (t, v) = sine(50);
    let fig = series(vec![Line::new("v", &t, &v, palette::ORANGE).width(1.5)], Some([1.0, 2.0]), false);
    let (one, l1) = render_series(&fig, (500, 260), &Style::svg());
    let (two, l2) = render_series(&fig, (1000, 520), &Style { scale: 2.0, ..Style::svg() });
    let size = |svg: &str, s: &str| texts(svg).into_iter().find(|t| t.content == s).map(|t| t.size).unwrap_or(f64::NAN);
    assert!((size(&two, "time (s)") - 2.0 * size(&one, "time (s)")).abs() < 1e-6, "{} vs {}", size(&two, "time (s)"), size(&one, "time (s)"));
    let width = |svg: &str| polylines(svg).into_iter().find(|p| p.stroke == hex(palette::ORANGE) && p.points.len() > 2).map(|p| p.width).unwrap_or(f64::NAN);
    assert!((width(&one) - 2.0).abs() < 1e-9 && (width(&two) - 3.0).abs() < 1e-9, "1.5 px rounds to 2, and to 3 at scale 2");
    assert!((l2.plot.width() / l1.plot.width() - 2.0).abs() < 0.05 && (l2.plot.height() / l1.plot.height() - 2.0).abs() < 0.05);
}

#[test]
fn degenerate_time_series_render_without_panicking() {
    let nan = [f64::NAN; 5];
    let t5 = [0.0, 1.0, 2.0, 3.0, 4.0];
    let same_t = [2.0; 5];
    let constant = [0.25; 5];
    let zeros = [0.0; 5];
    let huge = [1e308, -1e308, f64::MAX, f64::MIN, 0.0];
    let negative = [-1.0, -2.0, 0.0, -3.0, -4.0];
    let one = [1.5];
    let short_t = [0.0, 1.0];
    let empty: [f64; 0] = [];
    let cases: Vec<(&str, TimeSeries<'_>)> = vec![
        ("no lines", series(vec![], None, false)),
        ("empty line", series(vec![Line::new("e", &empty, &empty[..], palette::ORANGE)], Some([0.0, 1.0]), false)),
        ("all NaN", series(vec![Line::new("n", &t5, &nan[..], palette::ORANGE)], Some([1.0, 2.0]), false)),
        ("constant", series(vec![Line::new("c", &t5, &constant[..], palette::ORANGE)], None, false)),
        ("all zero", series(vec![Line::new("z", &t5, &zeros[..], palette::ORANGE)], None, false)),
        ("zero time range", series(vec![Line::new("t", &same_t, &constant[..], palette::ORANGE)], None, false)),
        ("single point", series(vec![Line::new("p", &one, &one[..], palette::ORANGE)], None, false)),
        ("huge values", series(vec![Line::new("h", &t5, &huge[..], palette::ORANGE)], None, false)),
        ("log of negative values", series(vec![Line::new("l", &t5, &negative[..], palette::ORANGE)], None, true)),
        ("log of huge values", series(vec![Line::new("l", &t5, &huge[..], palette::ORANGE)], None, true)),
        ("log of constant", series(vec![Line::new("l", &t5, &constant[..], palette::ORANGE)], None, true)),
        ("mismatched lengths", series(vec![Line::new("m", &short_t, &t5[..], palette::ORANGE)], None, false)),
        ("NaN band", series(vec![Line::new("b", &t5, &constant[..], palette::ORANGE)], Some([f64::NAN, f64::INFINITY]), false)),
        ("reversed zero-width band", series(vec![Line::new("b", &t5, &t5[..], palette::ORANGE)], Some([3.0, 3.0]), false)),
        ("band far outside", series(vec![Line::new("b", &t5, &t5[..], palette::ORANGE)], Some([1e300, -1e300]), false)),
        ("channel out of range", series(vec![Line::new("o", &t5, Samples::channel(&t5, 2, 7), palette::ORANGE)], None, false)),
        ("dashed single point", series(vec![Line::new("d", &one, &one[..], palette::ORANGE).dashed(Dash { on: 0.0, off: -1.0 })], None, false)),
        ("absurd width", series(vec![Line::new("w", &t5, &t5[..], palette::ORANGE).width(f64::NAN)], None, false)),
    ];
    let weird_styles = [Style::svg(), Style { scale: f64::NAN, font_size: -3.0, backend_font_factor: 0.0, ..Style::svg() }, Style::canvas(8.0)];
    for (what, fig) in &cases {
        for style in &weird_styles {
            for size in [(0u32, 0u32), (12, 9), (480, 260)] {
                let mut svg = String::new();
                let result = {
                    let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
                    timeseries::draw(&root, fig, style)
                };
                let layout = result.unwrap_or_else(|e| panic!("{what}: {e}"));
                for v in [layout.plot.left, layout.plot.top, layout.plot.right, layout.plot.bottom, layout.x.min, layout.x.max, layout.y.min, layout.y.max] {
                    assert!(v.is_finite(), "{what} at {size:?}: layout {layout:?}");
                }
                assert!(layout.x.min < layout.x.max && layout.y.min < layout.y.max, "{what}: an empty axis range");
            }
        }
    }
    // Without any finite value the panel says so; a single sample shows as a dot.
    let (svg, _) = render_series(&cases[2].1, (480, 260), &Style::svg());
    assert!(has_text(&svg, "no data"));
    let (svg, layout) = render_series(&cases[6].1, (480, 260), &Style::svg());
    let (px, py) = layout.to_pixel(1.5, 1.5);
    assert!(circles(&svg).iter().any(|c| c.fill == hex(palette::ORANGE) && (c.cx - px).abs() <= 0.5 && (c.cy - py).abs() <= 0.5), "the single point is a dot");
    // A constant signal is a flat line in the middle of a widened axis.
    let (svg, layout) = render_series(&cases[3].1, (480, 260), &Style::svg());
    assert!(layout.y.min < 0.25 && layout.y.max > 0.25);
    assert_eq!(polylines(&svg).into_iter().filter(|p| p.stroke == hex(palette::ORANGE) && p.points.len() >= 2 && inside(&layout.plot, p.points[0], 0.5)).count(), 1);
}

// ---------------------------------------------------------------- pole map, hand-made

/// The centre of a "+" drawn in `color`: a horizontal and a vertical two-point polyline crossing
/// at their midpoints.
fn plus_centres(svg: &str, color: &str) -> Vec<(f64, f64)> {
    let strokes: Vec<Polyline> = polylines(svg).into_iter().filter(|p| p.stroke == color && p.points.len() == 2).collect();
    let mut out = Vec::new();
    for h in strokes.iter().filter(|p| (p.points[0].1 - p.points[1].1).abs() < 0.5) {
        for v in strokes.iter().filter(|p| (p.points[0].0 - p.points[1].0).abs() < 0.5) {
            let c = ((h.points[0].0 + h.points[1].0) / 2.0, h.points[0].1);
            let d = (v.points[0].0, (v.points[0].1 + v.points[1].1) / 2.0);
            if (c.0 - d.0).abs() <= 0.5 && (c.1 - d.1).abs() <= 0.5 {
                out.push(c);
            }
        }
    }
    out
}

#[test]
fn a_desired_pole_is_drawn_where_the_layout_says() {
    for zoom in [false, true] {
        let desired = [[0.3, 0.4], [-0.55, -0.2]];
        let map = PoleMap { title: "test".into(), desired: &desired, initial: &[], solves: vec![], clouds: vec![], zoom, highlight: None, previous: &[], marker_scale: 1.0 };
        // in a sub-area of a larger backend, so that the layout must be in backend pixels
        let (svg, layout) = render_with((700, 600), |root| {
            let area = root.margin(40, 10, 250, 20);
            polemap::draw(&area, &map, &Style::svg()).expect("draws")
        });
        let found = plus_centres(&svg, &hex(palette::BLACK));
        for z in desired {
            let (px, py) = layout.to_pixel(z[0], z[1]);
            assert!(found.iter().any(|c| (c.0 - px).abs() <= 1.0 && (c.1 - py).abs() <= 1.0), "zoom {zoom}: + for {z:?} expected at ({px:.1}, {py:.1}); found {found:?}");
        }
        assert!(layout.plot.left >= 250.0 && layout.plot.top >= 40.0, "backend pixels, not area pixels: {:?}", layout.plot);
    }
}

#[test]
fn the_pole_map_is_square_with_equal_scales() {
    let poles = [[0.1, 0.0], [0.9, 0.05]];
    for zoom in [false, true] {
        for size in [(400u32, 560u32), (700, 360)] {
            let map = PoleMap { title: String::new(), desired: &poles, initial: &[], solves: vec![], clouds: vec![], zoom, highlight: None, previous: &[], marker_scale: 1.0 };
            let (_, l) = render_poles(&map, size, &Style::svg());
            assert!((l.plot.width() - l.plot.height()).abs() < 1e-9, "{:?}", l.plot);
            let sx = l.plot.width() / (l.x.max - l.x.min);
            let sy = l.plot.height() / (l.y.max - l.y.min);
            assert!((sx / sy - 1.0).abs() < 1e-9);
            if zoom {
                assert!(l.x.max - l.x.min < 1.5, "zoomed to the poles: {:?}", l.x);
            } else {
                assert!(l.x.min <= -1.0 && l.x.max >= 1.0 && l.y.min <= -1.0 && l.y.max >= 1.0, "the unit disc: {:?} {:?}", l.x, l.y);
            }
        }
    }
}

#[test]
fn the_pole_legend_is_below_the_plot_and_lists_every_set() {
    let d = [[0.5, 0.2], [0.5, -0.2]];
    let a = [[0.52, 0.21], [0.52, -0.21]];
    let b = [[0.45, 0.1], [0.45, -0.1]];
    let c = [[0.6, 0.0], [0.3, 0.0]];
    let i = [[0.8, 0.0], [0.7, 0.0]];
    for width in [420u32, 230] {
        let map = PoleMap {
            title: "Subsystem 2 (φ, φ̇)".into(),
            desired: &d,
            initial: &i,
            solves: vec![PoleSet::new("LS", &b, false), PoleSet::new("TLS", &c, false), PoleSet::new("TLS+PF", &a, true), PoleSet::new("LS+PF", &c, false)],
            clouds: vec![],
            zoom: false,
            highlight: None,
            previous: &[],
            marker_scale: 1.0,
        };
        let (svg, layout) = render_poles(&map, (width, 520), &Style::svg());
        assert!(!layout.legend.overlaps(&layout.plot) && layout.legend.top >= layout.plot.bottom, "width {width}: legend {:?}, plot {:?}", layout.legend, layout.plot);
        assert!(layout.legend.right <= f64::from(width) + 0.5 && layout.legend.bottom <= 520.0, "width {width}: the legend fits: {:?}", layout.legend);
        for label in ["desired Λ", "TLS+PF (selected)", "initial gain F₀", "LS", "TLS", "LS+PF"] {
            let t = texts(&svg).into_iter().find(|t| t.content == label).unwrap_or_else(|| panic!("{label:?} missing"));
            assert!(inside(&layout.legend, (t.x, t.y), 0.5) && !inside(&layout.plot, (t.x, t.y), 0.0), "{label:?} at ({}, {})", t.x, t.y);
        }
        // the "Re z" axis title sits between the plot and the legend
        let re = texts(&svg).into_iter().find(|t| t.content == "Re z").expect("Re z");
        assert!(re.y > layout.plot.bottom && re.y < layout.legend.top);
    }
}

#[test]
fn other_solves_differ_in_shape_and_the_highlight_rings_one_pole() {
    let d = [[0.5, 0.2], [0.5, -0.2]];
    let s = [[0.1, 0.1]];
    let map = PoleMap {
        title: String::new(),
        desired: &d,
        initial: &[],
        solves: vec![PoleSet::new("LS", &s, false), PoleSet::new("TLS", &s, false), PoleSet::new("TLS+PF", &s, false), PoleSet::new("LS+PF", &s, false)],
        clouds: vec![],
        zoom: false,
        highlight: Some(1),
        previous: &[],
        marker_scale: 1.0,
    };
    let (svg, layout) = render_poles(&map, (420, 520), &Style::svg());
    let (sx, sy) = layout.to_pixel(0.1, 0.1);
    let at_pole = |p: &Polyline| p.points.iter().all(|q| (q.0 - sx).abs() < 8.0 && (q.1 - sy).abs() < 8.0);
    let shape_of = |color: ddpp::figures::Color| polylines(&svg).into_iter().filter(|p| p.stroke == hex(color) && at_pole(p)).map(|p| p.points.len()).collect::<Vec<_>>();
    assert_eq!(shape_of(palette::ORANGE), vec![5], "LS: a square (closed, 5 vertices)");
    assert_eq!(shape_of(palette::GREEN), vec![5], "TLS: a diamond");
    assert_eq!(shape_of(palette::PURPLE), vec![4], "TLS+PF: a triangle");
    assert!(svg.lines().any(|l| l.starts_with("<circle ") && l.contains(&format!("stroke=\"{}\"", hex(palette::SKY))) && (num(l, "cx") - sx).abs() <= 1.0), "LS+PF: an open circle");
    let (hx, hy) = layout.to_pixel(0.5, -0.2);
    let ring = svg.lines().find(|l| l.starts_with("<circle ") && l.contains("fill=\"none\"") && l.contains(&format!("stroke=\"{}\"", hex(palette::BLACK))));
    let ring = ring.expect("a ring");
    assert!((num(ring, "cx") - hx).abs() <= 1.0 && (num(ring, "cy") - hy).abs() <= 1.0, "the ring is on desired pole 1");
}

#[test]
fn degenerate_pole_maps_render_without_panicking() {
    let nan = [[f64::NAN, 0.0], [0.0, f64::INFINITY]];
    let far = [[1e300, -1e300], [5.0, 0.0]];
    let one = [[0.5, 0.0]];
    let same = [[0.5, 0.5]; 4];
    let cases = [
        PoleMap { title: String::new(), desired: &[], initial: &[], solves: vec![], clouds: vec![], zoom: false, highlight: None, previous: &[], marker_scale: 1.0 },
        PoleMap { title: String::new(), desired: &[], initial: &[], solves: vec![], clouds: vec![], zoom: true, highlight: Some(3), previous: &[], marker_scale: 1.0 },
        PoleMap { title: "nan".into(), desired: &nan, initial: &nan, solves: vec![PoleSet::new("LS", &nan, true)], clouds: vec![], zoom: true, highlight: Some(0), previous: &[], marker_scale: 1.0 },
        PoleMap { title: "far".into(), desired: &far, initial: &one, solves: vec![PoleSet::new("?", &far, false)], clouds: vec![], zoom: true, highlight: Some(0), previous: &[], marker_scale: 1.0 },
        PoleMap { title: "far".into(), desired: &far, initial: &one, solves: vec![], clouds: vec![], zoom: false, highlight: Some(usize::MAX), previous: &[], marker_scale: 1.0 },
        PoleMap { title: "one".into(), desired: &one, initial: &[], solves: vec![], clouds: vec![], zoom: true, highlight: None, previous: &[], marker_scale: 1.0 },
        PoleMap { title: "same".into(), desired: &same, initial: &same, solves: vec![PoleSet::new("TLS", &same, true)], clouds: vec![], zoom: true, highlight: None, previous: &[], marker_scale: 1.0 },
    ];
    for map in &cases {
        for size in [(0u32, 0u32), (15, 40), (400, 500)] {
            let mut svg = String::new();
            let result = {
                let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
                polemap::draw(&root, map, &Style::svg())
            };
            let l = result.unwrap_or_else(|e| panic!("{:?}: {e}", map.title));
            assert!(l.x.min < l.x.max && l.y.min < l.y.max && l.x.min.is_finite() && l.y.max.is_finite(), "{:?}: {l:?}", map.title);
        }
    }
    // A pole outside the view is pinned to the border, not lost.
    let (svg, layout) = render_poles(&cases[4], (400, 500), &Style::svg());
    let found = plus_centres(&svg, &hex(palette::BLACK));
    assert!(found.iter().any(|c| (c.0 - layout.plot.right).abs() <= 1.0), "the pole at 5 + 0i sits on the right border: {found:?}");
}

// ---------------------------------------------------------------- palette

#[test]
fn every_data_colour_has_3_to_1_contrast_against_the_background() {
    for (name, c) in palette::DATA_COLORS {
        let r = palette::contrast_ratio(c, palette::BACKGROUND);
        assert!(r >= 3.0, "{name} has {r:.2}:1");
    }
    // and the background is what the charts fill
    let (svg, _) = render_series(&series(vec![], None, false), (100, 100), &Style::svg());
    assert!(svg.lines().any(|l| l.starts_with("<rect ") && l.contains("fill=\"#FFFFFF\"")));
}

#[test]
fn a_panel_in_a_sub_area_keeps_all_its_drawing_inside_that_area() {
    // The page draws one panel per canvas, the SVG figures several per backend: everything a
    // panel draws must land in its own area, text included.
    let (t, v) = sine(60);
    let fig = TimeSeries { title: "Noise on θb (body pitch)".into(), ..series(vec![Line::new("raw", &t, &v, palette::LIGHT_GREY), Line::new("prefiltered, M = 6", &t, &v, palette::BLUE)], Some([1.0, 3.0]), false) };
    let d = [[0.5, 0.2], [0.5, -0.2]];
    let map = PoleMap { title: "Subsystem 2 (φ, φ̇)".into(), desired: &d, initial: &d, solves: vec![PoleSet::new("TLS+PF", &d, true)], clouds: vec![], zoom: false, highlight: Some(0), previous: &[], marker_scale: 1.0 };
    let area = PixelRect { left: 300.0, top: 200.0, right: 760.0, bottom: 700.0 };
    for which in ["time series", "pole map"] {
        let (svg, layout) = render_with((900, 800), |root| {
            let sub = root.margin(200, 100, 300, 140);
            if which == "time series" {
                timeseries::draw(&sub, &fig, &Style::svg()).expect("draws")
            } else {
                polemap::draw(&sub, &map, &Style::svg()).expect("draws")
            }
        });
        assert!(inside(&area, (layout.plot.left, layout.plot.top), 0.0) && inside(&area, (layout.plot.right, layout.plot.bottom), 0.0), "{which}: plot {:?}", layout.plot);
        let all_text = texts(&svg);
        assert!(all_text.len() > 10);
        for t in &all_text {
            assert!(inside(&area, (t.x, t.y), 0.0), "{which}: {:?} written at ({}, {}), outside its area {area:?}", t.content, t.x, t.y);
        }
        for p in polylines(&svg) {
            assert!(p.points.iter().all(|&q| inside(&area, q, 0.0)), "{which}: a {} polyline leaves the area: {:?}", p.stroke, p.points.first());
        }
    }
}

#[test]
fn tick_labels_and_the_frame_sit_where_to_pixel_puts_their_values() {
    // Ties the layout's transform to what a reader sees: the frame is the plot area, the axis
    // ends are its edges, and each tick label is written at its value's pixel.
    let d = [[0.3, 0.4]];
    let map = PoleMap { title: String::new(), desired: &d, initial: &[], solves: vec![], clouds: vec![], zoom: false, highlight: None, previous: &[], marker_scale: 1.0 };
    let (svg, layout) = render_poles(&map, (400, 500), &Style::svg());
    let frame = polylines(&svg).into_iter().find(|p| p.stroke == hex(palette::FRAME) && p.points.len() == 5).expect("the frame");
    let p = layout.plot;
    for (q, e) in frame.points.iter().zip([(p.left, p.top), (p.right, p.top), (p.right, p.bottom), (p.left, p.bottom)]) {
        assert!((q.0 - e.0).abs() <= 0.5 && (q.1 - e.1).abs() <= 0.5, "frame corner {q:?}, plot corner {e:?}");
    }
    let (l, b) = layout.to_pixel(layout.x.min, layout.y.min);
    let (r, t) = layout.to_pixel(layout.x.max, layout.y.max);
    assert!((l - p.left).abs() < 1e-9 && (b - p.bottom).abs() < 1e-9 && (r - p.right).abs() < 1e-9 && (t - p.top).abs() < 1e-9);
    let labels = texts(&svg);
    for (text, value) in [("0.5", 0.5), ("−0.5", -0.5), ("1.0", 1.0), ("0.0", 0.0)] {
        let (px, _) = layout.to_pixel(value, 0.0);
        let (_, py) = layout.to_pixel(0.0, value);
        let below = labels.iter().find(|t| t.content == text && t.y > p.bottom).unwrap_or_else(|| panic!("x label {text}"));
        let left = labels.iter().find(|t| t.content == text && t.x < p.left).unwrap_or_else(|| panic!("y label {text}"));
        assert!((below.x - px).abs() <= 0.5, "x label {text} at {}, its value at {px}", below.x);
        assert!((left.y - py).abs() <= 0.5, "y label {text} at {}, its value at {py}", left.y);
    }
    // and the data the labels promise: 0.5 on the x axis is halfway between 0 and 1.0
    let (p0, _) = layout.to_pixel(0.0, 0.0);
    let (p1, _) = layout.to_pixel(1.0, 0.0);
    let (ph, _) = layout.to_pixel(0.5, 0.0);
    assert!((ph - (p0 + p1) / 2.0).abs() < 1e-9);
}

#[test]
fn the_type_erased_backend_draws_exactly_what_the_backend_itself_draws() {
    // The module draws every chart through figures::surface::DynBackend (one compiled copy per
    // chart); the SVG must be byte for byte what drawing on SVGBackend directly gives.
    let (run, config) = default_run();
    let style = Style::svg();
    let via_dyn = |draw: &dyn Fn(&DrawingArea<ddpp::figures::surface::DynBackend<'_>, Shift>) -> Layout| {
        let mut svg = String::new();
        let layout = {
            let mut backend = SVGBackend::with_string(&mut svg, (640, 480));
            let root = ddpp::figures::surface::area_over(&mut backend);
            let layout = draw(&root);
            root.present().expect("present");
            layout
        };
        (svg, layout)
    };
    let map = from_run::pole_map(run, 0);
    let direct = render_poles(&map, (640, 480), &style);
    let erased = via_dyn(&|a| polemap::draw(a, &map, &style).expect("pole map draws"));
    assert!(direct.0.len() > 1000 && direct.0.contains("<text"), "the pole map draws text and shapes");
    assert_eq!(direct.0, erased.0, "pole map");
    assert_eq!(direct.1, erased.1);
    let fig = from_run::response(run, config, 1);
    let direct = render_series(&fig, (640, 480), &style);
    let erased = via_dyn(&|a| timeseries::draw(a, &fig, &style).expect("time series draws"));
    assert_eq!(direct.0, erased.0, "time series");
    let frame = ddpp::figures::from_studies::robot_frame(&run.states, &run.time, 100, &config.robot);
    let direct = render_with((640, 480), |a| ddpp::figures::robot_frame::draw(a, &frame, &style).expect("robot frame draws"));
    let erased = via_dyn(&|a| ddpp::figures::robot_frame::draw(a, &frame, &style).expect("robot frame draws"));
    assert!(direct.0.contains("<circle") && direct.0.contains("<polygon"), "the robot frame fills shapes");
    assert_eq!(direct.0, erased.0, "robot frame");
}
