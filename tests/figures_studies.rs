//! The study charts (distributions, pole clouds, sweeps, responses on the plant, robot frames)
//! drawn to SVG strings, from real studies of the default configuration and from small
//! hand-made inputs, and read back with a small scanner of plotters' SVG output (one element per
//! line) to compare what was drawn with what the returned `Layout` promises.
//!
//! Set `DDPP_FIGURES_OUT=/some/dir` to also write the study figures and single panels there.
#![cfg(not(target_arch = "wasm32"))]
#![deny(clippy::float_cmp)]

use ddpp::figures::cloud::{self, CloudSet, PoleCloud};
use ddpp::figures::distribution::{self, Distribution, DistributionRow, PaperMark};
use ddpp::stats::Quantiles;
use ddpp::figures::responses::{self, Response, Responses};
use ddpp::figures::robot_frame::{self, RobotFrame, RobotGeometry};
use ddpp::figures::sweep::{self, SweepChart, SweepCurve, SweepSample, SweepScale};
use ddpp::figures::{compose, from_studies, palette, Layout, Marker, PixelRect, Style};
use ddpp::studies::{MonteCarloResult, SweepResult, ValidationResult, Vary};
use ddpp::{Config, RunResult};
use plotters::coord::Shift;
use plotters::prelude::{DrawingArea, IntoDrawingArea, SVGBackend};
use std::sync::OnceLock;

// ---------------------------------------------------------------- reading plotters' SVG back

fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    let end = tag[start..].find('"')? + start;
    Some(&tag[start..end])
}

fn num(tag: &str, name: &str) -> f64 {
    attr(tag, name).and_then(|v| v.parse().ok()).unwrap_or(f64::NAN)
}

fn points(tag: &str) -> Vec<(f64, f64)> {
    attr(tag, "points")
        .unwrap_or("")
        .split_whitespace()
        .filter_map(|p| p.split_once(','))
        .map(|(x, y)| (x.parse().unwrap_or(f64::NAN), y.parse().unwrap_or(f64::NAN)))
        .collect()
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
        .map(|l| Polyline { stroke: attr(l, "stroke").unwrap_or("").to_string(), width: num(l, "stroke-width"), points: points(l) })
        .collect()
}

#[derive(Debug, Clone)]
struct Polygon {
    fill: String,
    opacity: f64,
    points: Vec<(f64, f64)>,
}

fn polygons(svg: &str) -> Vec<Polygon> {
    svg.lines()
        .filter(|l| l.starts_with("<polygon "))
        .map(|l| Polygon { fill: attr(l, "fill").unwrap_or("").to_string(), opacity: num(l, "opacity"), points: points(l) })
        .collect()
}

#[derive(Debug, Clone)]
struct Circle {
    cx: f64,
    cy: f64,
    r: f64,
    fill: String,
    stroke: String,
}

fn circles(svg: &str) -> Vec<Circle> {
    svg.lines()
        .filter(|l| l.starts_with("<circle "))
        .map(|l| Circle { cx: num(l, "cx"), cy: num(l, "cy"), r: num(l, "r"), fill: attr(l, "fill").unwrap_or("").to_string(), stroke: attr(l, "stroke").unwrap_or("").to_string() })
        .collect()
}

#[derive(Debug, Clone)]
struct Text {
    x: f64,
    y: f64,
    rotated: bool,
    content: String,
}

fn texts(svg: &str) -> Vec<Text> {
    let lines: Vec<&str> = svg.lines().collect();
    lines
        .iter()
        .enumerate()
        .filter(|(_, l)| l.starts_with("<text "))
        .map(|(i, l)| Text { x: num(l, "x"), y: num(l, "y"), rotated: l.contains("transform=\"rotate(270"), content: lines.get(i + 1).map(|c| unescape(c)).unwrap_or_default() })
        .collect()
}

fn unescape(s: &str) -> String {
    s.replace("&lt;", "<").replace("&gt;", ">").replace("&quot;", "\"").replace("&apos;", "'").replace("&amp;", "&")
}

fn has_text(svg: &str, content: &str) -> bool {
    texts(svg).iter().any(|t| t.content == content)
}

fn text_containing<'a>(all: &'a [Text], part: &str) -> Option<&'a Text> {
    all.iter().find(|t| t.content.contains(part))
}

fn hex(c: ddpp::figures::Color) -> String {
    format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
}

fn inside(r: &PixelRect, p: (f64, f64), slack: f64) -> bool {
    p.0 >= r.left - slack && p.0 <= r.right + slack && p.1 >= r.top - slack && p.1 <= r.bottom + slack
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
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

fn render_distribution(d: &Distribution, size: (u32, u32)) -> (String, Layout) {
    render_with(size, |a| distribution::draw(a, d, &Style::svg()).expect("distribution draws"))
}

fn render_cloud(c: &PoleCloud<'_>, size: (u32, u32)) -> (String, Layout) {
    render_with(size, |a| cloud::draw(a, c, &Style::svg()).expect("cloud draws"))
}

fn render_sweep(c: &SweepChart, size: (u32, u32)) -> (String, Layout) {
    render_with(size, |a| sweep::draw(a, c, &Style::svg()).expect("sweep draws"))
}

fn render_responses(r: &Responses<'_>, size: (u32, u32)) -> (String, Layout) {
    render_with(size, |a| responses::draw(a, r, &Style::svg()).expect("responses draw"))
}

fn render_frame(f: &RobotFrame, size: (u32, u32)) -> (String, Layout) {
    render_with(size, |a| robot_frame::draw(a, f, &Style::svg()).expect("frame draws"))
}

/// Writes `svg` to `$DDPP_FIGURES_OUT/name` when that is set.
fn keep(name: &str, svg: &str) {
    if let Ok(dir) = std::env::var("DDPP_FIGURES_OUT") {
        std::fs::create_dir_all(&dir).expect("output directory");
        std::fs::write(std::path::Path::new(&dir).join(name), svg).expect("write figure");
    }
}

// ---------------------------------------------------------------- the studies (computed once)

struct Studies {
    config: Config,
    run: RunResult,
    montecarlo: MonteCarloResult,
    prefilter: SweepResult,
    noise: SweepResult,
    validation: ValidationResult,
}

fn studies() -> &'static Studies {
    static S: OnceLock<Studies> = OnceLock::new();
    S.get_or_init(|| {
        let config = Config::default();
        let run = ddpp::run(&config).expect("the default configuration runs");
        let montecarlo = ddpp::studies::montecarlo(&config, 50, Vary::Noise, None).expect("Monte Carlo");
        let prefilter = ddpp::studies::sweep_prefilter(&config, 1, 12, 10, None).expect("prefilter sweep");
        let noise = ddpp::studies::sweep_noise(&config, 0.1, 10.0, 9, 10, None).expect("noise sweep");
        let validation = ddpp::studies::validate_gains(&config, &run, &Default::default()).expect("validation");
        Studies { config, run, montecarlo, prefilter, noise, validation }
    })
}

fn figures() -> &'static Vec<(&'static str, String)> {
    static F: OnceLock<Vec<(&'static str, String)>> = OnceLock::new();
    F.get_or_init(|| {
        let s = studies();
        let mut out = compose::montecarlo_figures(&s.montecarlo, Some(&s.run), true).expect("Monte Carlo figures");
        out.push((compose::sweep_file_name(s.prefilter.axis), compose::sweep_figure(&s.prefilter).expect("prefilter sweep figure")));
        out.push((compose::sweep_file_name(s.noise.axis), compose::sweep_figure(&s.noise).expect("noise sweep figure")));
        out.push(("validation.svg", compose::validation_figure(&s.validation, &["TLS+PF", "LS"], None, &s.config.robot).expect("validation figure")));
        for (name, svg) in &out {
            keep(name, svg);
        }
        out
    })
}

fn figure(name: &str) -> &'static str {
    figures().iter().find(|(n, _)| *n == name).map(|(_, s)| s.as_str()).unwrap_or_else(|| panic!("no figure {name}"))
}

#[test]
fn the_study_figures_are_named_and_complete_svg_documents() {
    let names: Vec<&str> = figures().iter().map(|(n, _)| *n).collect();
    assert_eq!(names, vec!["montecarlo.svg", "montecarlo-poles.svg", "sweep-prefilter.svg", "sweep-noise.svg", "validation.svg"]);
    for (name, svg) in figures() {
        assert!(svg.starts_with("<svg ") && svg.trim_end().ends_with("</svg>"), "{name} is not a closed SVG document");
        assert!(svg.contains("width=\"720\""), "{name} is not 720 px wide");
    }
}

#[test]
fn every_axis_title_of_the_study_figures_carries_its_unit() {
    let mc = figure("montecarlo.svg");
    for title in ["δλ(Ad1) (–)", "ΔA1 (–)", "ΔG1 (1/s)", "δλ(Ad2) (–)", "ΔA2 (–)", "ΔG2 (1/s)"] {
        assert!(has_text(mc, title), "montecarlo.svg lacks the axis title {title:?}");
    }
    for name in ["sweep-prefilter.svg", "sweep-noise.svg"] {
        let svg = figure(name);
        let x = if name == "sweep-prefilter.svg" { "prefilter order M (–)" } else { "noise factor (–)" };
        assert_eq!(texts(svg).iter().filter(|t| t.content == x).count(), 6, "{name}: one x title per panel");
        let y: Vec<String> = texts(svg).into_iter().filter(|t| t.rotated).map(|t| t.content).collect();
        assert_eq!(y.len(), 6, "{name}: {y:?}");
        for title in ["δλ(Ad1) (–)", "ΔA1 (–)", "ΔG1 (1/s)", "δλ(Ad2) (–)", "ΔA2 (–)", "ΔG2 (1/s)"] {
            assert!(y.iter().any(|t| t == title), "{name} lacks {title:?}");
        }
    }
    let poles = figure("montecarlo-poles.svg");
    assert_eq!(texts(poles).iter().filter(|t| t.content == "Re z").count(), 2);
    assert_eq!(texts(poles).iter().filter(|t| t.rotated && t.content == "Im z").count(), 2);
    let v = figure("validation.svg");
    assert!(has_text(v, "θb (°)") && has_text(v, "time (s)"));
    assert_eq!(texts(v).iter().filter(|t| t.content == "position x = r·θw (m)").count(), 4, "four robot frames, each with its ground scale in m");
}

// ---------------------------------------------------------------- distributions

fn spread(median: f64, n: usize) -> Quantiles {
    Quantiles { n, min: median / 8.0, p10: median / 4.0, p25: median / 2.0, median, p75: median * 2.0, p90: median * 4.0, max: median * 8.0 }
}

fn distribution_of(rows: Vec<DistributionRow>) -> Distribution {
    Distribution { title: "δλ(Ad1) over the seeds".into(), quantity: "δλ(Ad1)".into(), unit: "–".into(), rows, paper: Vec::new(), seed_label: "this seed".into(), paper_label: "paper (Table 2)".into() }
}

/// The vertical black median bars (3 px wide, two points) as (x, top, bottom).
fn median_bars(svg: &str) -> Vec<(f64, f64, f64)> {
    polylines(svg)
        .into_iter()
        .filter(|p| p.stroke == hex(palette::BLACK) && close(p.width, 3.0, 1e-9) && p.points.len() == 2 && close(p.points[0].0, p.points[1].0, 0.0))
        .map(|p| (p.points[0].0, p.points[0].1.min(p.points[1].1), p.points[0].1.max(p.points[1].1)))
        .collect()
}

#[test]
fn a_median_is_drawn_where_the_log_axis_puts_it() {
    let mut rows = vec![DistributionRow::new("LS", Some(spread(0.3, 200)), 0), DistributionRow::new("TLS", Some(spread(2e-3, 197)), 3), DistributionRow::new("TLS+PF", Some(spread(4e-4, 200)), 0)];
    rows[2].this_seed = Some(1e-3);
    let mut d = distribution_of(rows);
    d.paper = vec![PaperMark { row: 2, value: 0.0466 }];
    let (svg, layout) = render_distribution(&d, (600, 320));
    keep("panel-distribution.svg", &svg);
    assert!(layout.x.log, "a logarithmic value axis");
    let bars = median_bars(&svg);
    assert_eq!(bars.len(), 3 + 1, "one median bar per row and one in the legend's key: {bars:?}");
    for (i, m) in [0.3, 2e-3, 4e-4].into_iter().enumerate() {
        let (px, py) = layout.to_pixel(m, i as f64);
        assert!(bars.iter().any(|&(x, top, bottom)| close(x, px, 0.5) && top < py && bottom > py), "row {i}: median {m} belongs at ({px:.1}, {py:.1}); bars {bars:?}");
    }
    // on a log axis a factor of ten is a fixed distance: 2e-3 → 2e-2 as far as 4e-4 → 4e-3
    let d1 = layout.to_pixel(2e-2, 0.0).0 - layout.to_pixel(2e-3, 0.0).0;
    let d2 = layout.to_pixel(4e-3, 0.0).0 - layout.to_pixel(4e-4, 0.0).0;
    assert!(close(d1, d2, 1e-9) && d1 > 10.0);
    // one box (5-point outline) per row in the row's colour, from p25 to p75
    for (i, (label, m)) in [("LS", 0.3), ("TLS", 2e-3), ("TLS+PF", 4e-4)].into_iter().enumerate() {
        let color = hex(palette::solve_style(label).1);
        let boxes: Vec<Polyline> = polylines(&svg).into_iter().filter(|p| p.stroke == color && p.points.len() == 5 && inside(&layout.plot, p.points[0], 1.0)).collect();
        assert_eq!(boxes.len(), 1, "{label}: one box");
        let (l, r) = boxes[0].points.iter().fold((f64::MAX, f64::MIN), |(a, b), q| (a.min(q.0), b.max(q.0)));
        assert!(close(l, layout.to_pixel(m / 2.0, i as f64).0, 1.0) && close(r, layout.to_pixel(m * 2.0, i as f64).0, 1.0), "{label}: box {l}…{r}");
    }
    // this seed: a blue dot above row 2 at its value; the paper value: a vermillion × on row 2
    let (sx, sy) = layout.to_pixel(1e-3, 2.0);
    assert!(circles(&svg).iter().any(|c| c.fill == hex(palette::BLUE) && close(c.cx, sx, 0.5) && c.cy < sy && c.cy > sy - 20.0), "this seed's dot near ({sx}, {sy})");
    let (px, py) = layout.to_pixel(0.0466, 2.0);
    let cross: Vec<Polyline> = polylines(&svg).into_iter().filter(|p| p.stroke == hex(palette::VERMILLION) && p.points.len() == 2 && close((p.points[0].0 + p.points[1].0) / 2.0, px, 1.0) && close((p.points[0].1 + p.points[1].1) / 2.0, py, 1.0)).collect();
    assert_eq!(cross.len(), 2, "two strokes of the paper's × at ({px}, {py})");
    for entry in ["this seed", "paper (Table 2)", "n = 200", "n = 197 · 3 failed", "δλ(Ad1) (–)", "LS", "TLS+PF"] {
        assert!(has_text(&svg, entry), "missing {entry:?}");
    }
    assert!(!layout.legend.overlaps(&layout.plot) && !layout.legend.is_empty());
}

#[test]
fn the_monte_carlo_panels_from_the_adapter_have_a_row_per_solve_and_a_legend_outside() {
    let s = studies();
    for sub in 0..2 {
        for k in 0..5 {
            let d = from_studies::distribution(&s.montecarlo, sub, k, Some(&s.run), true);
            assert_eq!(d.rows.len(), s.montecarlo.solves.len());
            assert_eq!(d.rows.iter().map(|r| r.label.as_str()).collect::<Vec<_>>(), vec!["LS", "TLS", "TLS+PF", "2-step", "2-step+PF"]);
            assert!(d.rows.iter().all(|r| r.this_seed.is_some()), "the default run has every solve");
            let marked: Vec<&str> = d.paper.iter().map(|p| d.rows[p.row].label.as_str()).collect();
            assert_eq!(marked, vec!["LS", "TLS", "TLS+PF"], "the paper prints LS (b), TLS (c) and TLS+PF (d)");
            for p in &d.paper {
                assert_eq!(Some(p.value), from_studies::paper_value(&d.rows[p.row].label, sub, k));
            }
            let (svg, layout) = render_distribution(&d, (520, 300));
            if sub == 0 && k == 0 {
                keep("panel-montecarlo-dlAd1.svg", &svg);
            }
            assert!(!layout.legend.overlaps(&layout.plot), "sub {sub} metric {k}");
            assert!(has_text(&svg, &format!("{} ({})", from_studies::metric_name(k, sub), from_studies::metric_unit(k))));
            assert_eq!(median_bars(&svg).len(), d.rows.iter().filter(|r| r.spread.is_some_and(|q| q.median > 0.0)).count() + 1);
            for t in texts(&svg) {
                assert!(!inside(&layout.plot, (t.x, t.y), -1.0) || t.content.contains("no "), "{:?} written inside the plot", t.content);
            }
        }
    }
}

#[test]
fn zeros_failures_and_empty_studies_draw_a_distribution_without_panicking() {
    let zero = Quantiles { n: 5, min: 0.0, p10: 0.0, p25: 0.0, median: 0.0, p75: 1e-3, p90: 2e-3, max: 5e-3 };
    let all_zero = Quantiles { n: 5, min: 0.0, p10: 0.0, p25: 0.0, median: 0.0, p75: 0.0, p90: 0.0, max: 0.0 };
    let one = Quantiles { n: 1, min: 0.2, p10: 0.2, p25: 0.2, median: 0.2, p75: 0.2, p90: 0.2, max: 0.2 };
    let wild = Quantiles { n: 3, min: f64::NAN, p10: -1.0, p25: 1e-300, median: 1.0, p75: 1e300, p90: f64::INFINITY, max: f64::INFINITY };
    let cases: Vec<(&str, Vec<DistributionRow>)> = vec![
        ("no rows", vec![]),
        ("every seed failed", vec![DistributionRow::new("LS", None, 50), DistributionRow::new("TLS", None, 50)]),
        ("no seeds", vec![DistributionRow::new("LS", None, 0)]),
        ("zeros on a log axis", vec![DistributionRow::new("2-step", Some(zero), 0), DistributionRow::new("LS", Some(all_zero), 0)]),
        ("one seed", vec![DistributionRow::new("LS", Some(one), 0)]),
        ("wild values", vec![DistributionRow::new("LS", Some(wild), 2)]),
    ];
    for (what, rows) in cases {
        let mut d = distribution_of(rows);
        d.paper = vec![PaperMark { row: 7, value: f64::NAN }];
        for size in [(400, 250), (60, 40), (1, 1)] {
            let (svg, layout) = render_distribution(&d, size);
            assert!(!svg.contains("NaN") && !svg.contains("inf"), "{what}: a non-finite coordinate in the SVG");
            assert!(layout.x.min > 0.0 && layout.x.max > layout.x.min, "{what}: {:?}", layout.x);
            if size == (400, 250) {
                keep(&format!("panel-distribution-{}.svg", what.replace(' ', "-")), &svg);
                match what {
                    "every seed failed" => assert!(has_text(&svg, "failed for every seed") && has_text(&svg, "50 failed")),
                    "no rows" => assert!(has_text(&svg, "no solves")),
                    "zeros on a log axis" => {
                        assert!(has_text(&svg, "no positive value (all 0)"));
                        // the 2-step box opens at the left edge, towards zero
                        let color = hex(palette::solve_style("2-step").1);
                        let b = polylines(&svg).into_iter().find(|p| p.stroke == color && p.points.len() == 5).expect("the 2-step box");
                        assert!(b.points.iter().any(|q| close(q.0, layout.plot.left, 0.5)));
                    }
                    _ => {}
                }
            }
        }
    }
}

// ---------------------------------------------------------------- pole clouds

#[test]
fn a_cloud_draws_at_most_one_mark_per_cell_and_the_desired_poles_on_top() {
    let desired = [[0.5, 0.2], [0.5, -0.2], [0.8, 0.0]];
    let same = vec![[0.5, 0.2]; 10_000];
    let spread_out: Vec<[f64; 2]> = (0..2000).map(|k| [0.5 + 0.3 * ((k as f64) * 0.37).sin(), 0.3 * ((k as f64) * 0.11).cos()]).collect();
    let c = PoleCloud { title: "cloud".into(), desired: &desired, clouds: vec![CloudSet::new("LS", &same), CloudSet::new("TLS+PF", &spread_out)], zoom: false };
    let (svg, layout) = render_cloud(&c, (500, 560));
    keep("panel-cloud.svg", &svg);
    let orange = hex(palette::solve_style("LS").1);
    let ls_marks = polylines(&svg).into_iter().filter(|p| p.stroke == orange).count();
    assert!(ls_marks <= 2, "10 000 identical poles are one mark (and one legend swatch), got {ls_marks}");
    let purple = hex(palette::solve_style("TLS+PF").1);
    let tls_marks = polylines(&svg).into_iter().filter(|p| p.stroke == purple).count();
    assert!(tls_marks > 100 && tls_marks < 2000, "a spread cloud: one mark per occupied cell ({tls_marks})");
    // translucent where a cell holds few points, opaque where it holds many
    let opacities: Vec<f64> = svg.lines().filter(|l| l.starts_with("<polyline ") && l.contains(&format!("stroke=\"{purple}\""))).map(|l| num(l, "opacity")).collect();
    assert!(opacities.iter().any(|o| *o < 0.5) && opacities.iter().any(|o| *o > 0.9), "{:?}", &opacities[..10.min(opacities.len())]);
    let ls_opacity = svg.lines().find(|l| l.starts_with("<polyline ") && l.contains(&format!("stroke=\"{orange}\""))).map(|l| num(l, "opacity")).unwrap_or(f64::NAN);
    assert!(ls_opacity > 0.999, "10 000 points in one cell: opaque ({ls_opacity})");
    // the desired poles: black "+" strokes centred where the layout says, drawn after the clouds
    let black = hex(palette::BLACK);
    for z in desired {
        let (px, py) = layout.to_pixel(z[0], z[1]);
        let n = polylines(&svg).into_iter().filter(|p| p.stroke == black && p.points.len() == 2 && close((p.points[0].0 + p.points[1].0) / 2.0, px, 1.0) && close((p.points[0].1 + p.points[1].1) / 2.0, py, 1.0)).count();
        assert_eq!(n, 2, "a + at ({px}, {py})");
    }
    // drawn over the clouds: every mark of the clouds comes before the first "+" in the document
    let lines: Vec<&str> = svg.lines().filter(|l| l.starts_with("<polyline ")).collect();
    let (px, py) = layout.to_pixel(desired[0][0], desired[0][1]);
    let first_plus = lines.iter().position(|l| {
        let p = points(l);
        l.contains(&format!("stroke=\"{black}\"")) && p.len() == 2 && close((p[0].0 + p[1].0) / 2.0, px, 1.0) && close((p[0].1 + p[1].1) / 2.0, py, 1.0)
    });
    let last_mark = lines.iter().rposition(|l| l.contains(&format!("stroke=\"{purple}\"")) && inside(&layout.plot, points(l)[0], 0.0));
    assert!(first_plus > last_mark, "the desired poles on top: first + at line {first_plus:?}, last cloud mark at {last_mark:?}");
    assert!(has_text(&svg, "LS (10000 poles)") && has_text(&svg, "TLS+PF (2000 poles)") && has_text(&svg, "desired Λ"));
    assert!(!layout.legend.overlaps(&layout.plot) && layout.legend.top > layout.plot.bottom);
    let (sx, sy) = (layout.plot.width() / (layout.x.max - layout.x.min), layout.plot.height() / (layout.y.max - layout.y.min));
    assert!(close(sx, sy, 1e-9 * sx), "equal scales");
}

#[test]
fn a_zoomed_cloud_ignores_outliers_and_says_how_many_are_outside() {
    let desired = [[0.9, 0.0]];
    let mut pts: Vec<[f64; 2]> = (0..5000).map(|k| [0.9 + 0.01 * ((k as f64) * 0.7).sin(), 0.01 * ((k as f64) * 1.3).cos()]).collect();
    for k in 0..20 {
        pts[k * 7] = [5.0 + k as f64, -3.0];
    }
    let c = PoleCloud { title: String::new(), desired: &desired, clouds: vec![CloudSet::new("TLS", &pts)], zoom: true };
    let (svg, layout) = render_cloud(&c, (420, 500));
    keep("panel-cloud-zoomed.svg", &svg);
    assert!(layout.x.max - layout.x.min < 0.1, "zoomed to the bulk, not to the outliers: {:?}", layout.x);
    assert!(has_text(&svg, "20 of 5000 points outside the view"), "{:?}", texts(&svg).iter().map(|t| t.content.clone()).collect::<Vec<_>>());
    let green = hex(palette::solve_style("TLS").1);
    for p in polylines(&svg).into_iter().filter(|p| p.stroke == green) {
        assert!(p.points.iter().all(|&q| inside(&layout.plot, q, 4.0) || inside(&layout.legend, q, 8.0)), "a mark outside the plot: {:?}", p.points);
    }
}

#[test]
fn the_monte_carlo_clouds_have_one_cloud_per_solve() {
    let s = studies();
    for sub in 0..2 {
        let c = from_studies::pole_cloud(&s.montecarlo, sub, sub == 0);
        assert_eq!(c.clouds.len(), 5);
        assert_eq!(c.desired.len(), [4, 2][sub]);
        let (svg, layout) = render_cloud(&c, (480, 540));
        keep(&format!("panel-montecarlo-cloud{}.svg", sub + 1), &svg);
        for cloud in &c.clouds {
            assert!(cloud.points.len() == 50 * c.desired.len(), "{}: every seed's poles", cloud.label);
            let color = hex(cloud.color);
            assert!(polylines(&svg).iter().any(|p| p.stroke == color) || circles(&svg).iter().any(|q| q.stroke == color), "{} has marks", cloud.label);
        }
        assert!(!layout.legend.overlaps(&layout.plot));
    }
}

#[test]
fn degenerate_clouds_render_without_panicking() {
    let nan = [[f64::NAN, 0.0], [f64::INFINITY, 1.0]];
    let far = [[1e300, -1e300], [0.5, 0.5]];
    let one = [[0.3, 0.0]];
    let cases: Vec<PoleCloud<'_>> = vec![
        PoleCloud { title: String::new(), desired: &[], clouds: vec![], zoom: false },
        PoleCloud { title: String::new(), desired: &[], clouds: vec![], zoom: true },
        PoleCloud { title: "nan".into(), desired: &nan, clouds: vec![CloudSet::new("LS", &nan)], zoom: true },
        PoleCloud { title: "far".into(), desired: &one, clouds: vec![CloudSet::new("LS", &far)], zoom: true },
        PoleCloud { title: "one".into(), desired: &one, clouds: vec![CloudSet::new("TLS", &one), CloudSet::new("TLS+PF", &[])], zoom: true },
    ];
    for c in &cases {
        for size in [(400, 450), (30, 30), (1, 1)] {
            let (svg, layout) = render_cloud(c, size);
            assert!(!svg.contains("NaN") && !svg.contains("inf"), "{}: a non-finite coordinate", c.title);
            assert!(layout.x.max > layout.x.min && layout.y.max > layout.y.min);
        }
    }
    let (svg, _) = render_cloud(&cases[0], (400, 450));
    assert!(has_text(&svg, "no poles"));
}

// ---------------------------------------------------------------- sweeps

fn hand_sweep() -> SweepChart {
    let curve = |label: &str, base: f64| SweepCurve::new(label, (1..=12).map(|m| SweepSample { x: m as f64, median: base * (1.0 + 0.1 * (m as f64 - 5.0).powi(2)), p10: base * 0.5, p90: base * 3.0 }).collect());
    SweepChart {
        title: "δλ(Ad1) along M".into(),
        x_name: "prefilter order M".into(),
        x_unit: "–".into(),
        x_scale: SweepScale::Integer,
        quantity: "δλ(Ad1)".into(),
        unit: "–".into(),
        curves: vec![curve("LS", 0.5), curve("TLS", 0.2), curve("TLS+PF", 0.05), curve("2-step", 0.1), curve("2-step+PF", 0.02)],
        bands: true,
        band_label: "10–90 %".into(),
        current: Some(6.0),
        current_label: "current M = 6".into(),
        best: Some(5.0),
        best_curve: "TLS+PF".into(),
        best_label: "best M = 5".into(),
        note: String::new(),
    }
}

#[test]
fn a_sweep_has_one_curve_and_one_band_per_solve_and_marks_current_and_best() {
    let c = hand_sweep();
    let (svg, layout) = render_sweep(&c, (640, 380));
    keep("panel-sweep.svg", &svg);
    assert!(layout.y.log && !layout.x.log);
    for curve in &c.curves {
        let color = hex(curve.color);
        let lines: Vec<Polyline> = polylines(&svg).into_iter().filter(|p| p.stroke == color && close(p.width, 2.0, 1e-9) && p.points.len() >= 12).collect();
        assert_eq!(lines.len(), 1, "{}: one median line", curve.label);
        let first = curve.samples[0];
        let (px, py) = layout.to_pixel(first.x, first.median);
        assert!(close(lines[0].points[0].0, px, 0.5) && close(lines[0].points[0].1, py, 0.5), "{}: starts at its first median", curve.label);
        let bands = polygons(&svg).into_iter().filter(|p| p.fill == color && close(p.opacity, sweep::BAND_OPACITY, 1e-6)).count();
        assert_eq!(bands, 1, "{}: one band", curve.label);
    }
    // current: dashed grey vertical dashes at x(6)
    let (cx, _) = layout.to_pixel(6.0, 1.0);
    let grey = hex(palette::GREY);
    let dashes = polylines(&svg).into_iter().filter(|p| p.stroke == grey && p.points.iter().all(|q| close(q.0, cx, 0.5)) && inside(&layout.plot, p.points[0], 0.5)).count();
    assert!(dashes > 5, "the current value is a dashed line at x = {cx} ({dashes} dashes)");
    // best: a black ring around TLS+PF's median at M = 5, and a filled ▼ at the top above it
    let best = c.curves[2].samples[4];
    let (bx, by) = layout.to_pixel(best.x, best.median);
    let black = hex(palette::BLACK);
    assert!(circles(&svg).iter().any(|q| q.stroke == black && q.fill == "none" && close(q.cx, bx, 0.5) && close(q.cy, by, 0.5) && q.r >= 6.0), "ring at ({bx}, {by})");
    assert!(polygons(&svg).iter().any(|p| p.fill == black && p.points.len() == 3 && close(p.points.iter().map(|q| q.0).sum::<f64>() / 3.0, bx, 1.0) && p.points.iter().all(|q| q.1 >= layout.plot.top && q.1 < layout.plot.top + 12.0)), "▼ above x = {bx}");
    for entry in ["current M = 6", "best M = 5", "10–90 %", "LS", "2-step+PF", "prefilter order M (–)", "δλ(Ad1) (–)"] {
        assert!(has_text(&svg, entry), "missing {entry:?}");
    }
    assert!(!layout.legend.overlaps(&layout.plot) && layout.legend.bottom <= layout.plot.top);
    // whole numbers on the x axis
    let labels: Vec<String> = texts(&svg).into_iter().filter(|t| t.y > layout.plot.bottom && t.y < layout.plot.bottom + 20.0).map(|t| t.content).collect();
    assert!(labels.len() >= 3 && labels.iter().all(|l| l.parse::<u32>().is_ok()), "{labels:?}");
}

#[test]
fn the_real_sweeps_mark_the_best_order_and_the_current_setting_at_their_x() {
    let s = studies();
    let best = s.prefilter.best.expect("a best order");
    for (sw, name) in [(&s.prefilter, "prefilter"), (&s.noise, "noise")] {
        for (sub, k) in [(0, 0), (1, 1), (0, 4)] {
            let c = from_studies::sweep_chart(sw, sub, k);
            assert_eq!(c.curves.iter().map(|c| c.label.as_str()).collect::<Vec<_>>(), vec!["LS", "TLS", "TLS+PF", "2-step", "2-step+PF"]);
            let (svg, layout) = render_sweep(&c, (600, 360));
            keep(&format!("panel-sweep-{name}-{sub}-{k}.svg"), &svg);
            assert!(!layout.legend.overlaps(&layout.plot));
            let (cx, _) = layout.to_pixel(sw.current, 1.0);
            assert!(polylines(&svg).iter().any(|p| p.stroke == hex(palette::GREY) && p.points.iter().all(|q| close(q.0, cx, 0.5))), "{name}: current at {cx}");
            let triangles = polygons(&svg).into_iter().filter(|p| p.fill == hex(palette::BLACK) && p.points.len() == 3).collect::<Vec<_>>();
            match sw.best {
                Some(b) => {
                    let (bx, _) = layout.to_pixel(b, 1.0);
                    assert!(triangles.iter().any(|p| close(p.points.iter().map(|q| q.0).sum::<f64>() / 3.0, bx, 1.0)), "{name}: best at {bx}");
                }
                // along the noise level the smallest is trivially best: nothing is marked
                None => assert!(name == "noise" && triangles.is_empty(), "{name}: no best, or a best marked on the noise sweep"),
            }
        }
    }
    let caption: String = texts(figure("sweep-prefilter.svg")).into_iter().map(|t| t.content).collect::<Vec<_>>().join(" ");
    assert!(caption.contains(&format!("of TLS+PF (subsystem 1), M = {best}.")) && caption.contains(&format!("own value, M = {}.", s.prefilter.current)), "{caption}");
    // The title states the setting the sweep ran at: the noise factor beside the swept M.
    assert!(caption.starts_with(&format!("Sweep — the prefilter order M, at noise × {} ", s.prefilter.at)), "{caption}");
    let noise: String = texts(figure("sweep-noise.svg")).into_iter().map(|t| t.content).collect::<Vec<_>>().join(" ");
    assert!(noise.starts_with(&format!("Sweep — the noise level, at M = {} ", s.noise.at)), "{noise}");
    let c = from_studies::sweep_chart(&s.noise, 0, 0);
    let (svg, layout) = render_sweep(&c, (600, 360));
    assert!(layout.x.log && has_text(&svg, "0.1") && has_text(&svg, "1") && has_text(&svg, "10"));
}

#[test]
fn degenerate_sweeps_render_without_panicking() {
    let mut cases: Vec<SweepChart> = Vec::new();
    let base = hand_sweep();
    cases.push(SweepChart { curves: vec![], best: None, current: None, ..base.clone() });
    cases.push(SweepChart { curves: vec![SweepCurve::new("LS", vec![SweepSample { x: 3.0, median: 0.1, p10: 0.05, p90: 0.2 }])], ..base.clone() });
    cases.push(SweepChart { curves: vec![SweepCurve::new("LS", vec![SweepSample { x: 1.0, median: 0.0, p10: 0.0, p90: 0.0 }, SweepSample { x: 2.0, median: f64::NAN, p10: -1.0, p90: f64::INFINITY }])], ..base.clone() });
    cases.push(SweepChart { x_scale: SweepScale::Log, curves: vec![SweepCurve::new("TLS", vec![SweepSample { x: 0.0, median: 1.0, p10: 0.5, p90: 2.0 }, SweepSample { x: -1.0, median: 1.0, p10: 0.5, p90: 2.0 }])], current: Some(0.0), best: Some(f64::NAN), ..base.clone() });
    cases.push(SweepChart { curves: vec![SweepCurve::new("TLS+PF", vec![SweepSample { x: 1e300, median: 1e-300, p10: 0.0, p90: 1e300 }, SweepSample { x: -1e300, median: 1.0, p10: 1.0, p90: 1.0 }])], ..base });
    for (i, c) in cases.iter().enumerate() {
        for size in [(500, 320), (50, 40), (1, 1)] {
            let (svg, layout) = render_sweep(c, size);
            assert!(!svg.contains("NaN") && !svg.contains("inf"), "case {i}: a non-finite coordinate");
            assert!(layout.y.min > 0.0 && layout.y.max > layout.y.min && layout.x.max > layout.x.min, "case {i}: {layout:?}");
        }
    }
    let (svg, _) = render_sweep(&cases[0], (500, 320));
    assert!(has_text(&svg, "no data"));
}

// ---------------------------------------------------------------- responses on the plant

#[test]
fn the_line_of_a_gain_that_fell_ends_at_its_fall_time_with_a_marker() {
    let t: Vec<f64> = (0..=100).map(|k| k as f64 * 0.05).collect();
    let settles: Vec<f64> = t.iter().map(|x| 5.0 * (-2.0 * x).exp() * (3.0 * x).cos()).collect();
    let falls: Vec<f64> = t.iter().map(|x| 5.0 * (1.2 * x).exp()).collect();
    let fall_time = t.iter().zip(&falls).find(|(_, v)| **v > 30.0).map(|(t, _)| *t).unwrap_or(f64::NAN);
    let r = Responses {
        title: "θb".into(),
        quantity: "θb".into(),
        unit: "°".into(),
        lines: vec![
            Response { label: "model".into(), time: &t, values: settles.clone(), linear: Some(settles.iter().map(|v| v * 1.1).collect()), linear_label: "model, linear model".into(), fell_at: None, marker: palette::MODEL_GAIN.0, color: palette::MODEL_GAIN.1 },
            Response { label: "LS".into(), time: &t, values: falls.clone(), linear: None, linear_label: String::new(), fell_at: Some(fall_time), marker: Marker::Square, color: palette::ORANGE },
        ],
        bound: Some(30.0),
        bound_label: "fall bound ±30°".into(),
    };
    let (svg, layout) = render_responses(&r, (700, 360));
    keep("panel-responses.svg", &svg);
    let orange = hex(palette::ORANGE);
    let line = polylines(&svg).into_iter().filter(|p| p.stroke == orange && p.points.len() > 5).max_by_key(|p| p.points.len()).expect("the LS line");
    let end = *line.points.last().unwrap_or(&(f64::NAN, f64::NAN));
    let (fx, fy) = layout.to_pixel(fall_time, falls[t.iter().position(|x| (x - fall_time).abs() < 1e-12).unwrap_or(0)]);
    assert!(close(end.0, fx, 0.5), "the line ends at its fall time: x {} vs {fx}", end.0);
    assert!(close(end.1, fy.clamp(layout.plot.top, layout.plot.bottom), 0.5));
    assert!(polylines(&svg).iter().filter(|p| p.stroke == orange && p.points.len() > 5).all(|p| p.points.iter().all(|q| q.0 <= fx + 0.5)), "no line after the fall");
    // the × where it fell: two orange strokes crossing at the end
    let crosses = polylines(&svg).into_iter().filter(|p| p.stroke == orange && p.points.len() == 2 && close((p.points[0].0 + p.points[1].0) / 2.0, end.0, 1.0) && close((p.points[0].1 + p.points[1].1) / 2.0, end.1, 1.0)).count();
    assert!(crosses >= 2, "a × at the fall ({crosses})");
    // ± the bound, dashed
    let dark = hex(palette::UNIT_CIRCLE);
    for b in [30.0, -30.0] {
        let (_, by) = layout.to_pixel(0.0, b);
        assert!(polylines(&svg).iter().filter(|p| p.stroke == dark && p.points.iter().all(|q| close(q.1, by, 0.5))).count() > 10, "dashed bound at {b}°");
    }
    // the prediction dashed in the model's colour, wider than the solid lines and drawn over
    // them (after every solid line in the SVG), on a pale underlay
    let model = hex(palette::MODEL_GAIN.1);
    let all = polylines(&svg);
    let dashes: Vec<usize> = all.iter().enumerate().filter(|(_, p)| p.stroke == model && p.width >= 3.0 && p.points.len() <= 4 && inside(&layout.plot, p.points[0], 0.0)).map(|(i, _)| i).collect();
    assert!(dashes.len() > 20, "{} dashes", dashes.len());
    let solid = |c: &str| all.iter().rposition(|p| p.stroke == c && p.points.len() > 5).unwrap_or(usize::MAX);
    assert!(dashes[0] > solid(&model) && dashes[0] > solid(&orange), "the dashes come after the solid lines");
    let underlay = all.iter().position(|p| p.stroke == hex(palette::BACKGROUND) && p.points.len() > 5 && p.width > all[dashes[0]].width);
    assert!(underlay.is_some_and(|u| u < dashes[0] && u > solid(&orange)), "a wider pale underlay between the lines and the dashes");
    assert!(has_text(&svg, "θb (°)") && has_text(&svg, "time (s)") && has_text(&svg, "model, linear model") && has_text(&svg, "fall bound ±30°") && has_text(&svg, "fell (line ends)"));
    assert!(!layout.legend.overlaps(&layout.plot) && layout.legend.left >= layout.plot.right, "legend beside the plot");
    // narrow: the legend goes above
    let (_, narrow) = render_responses(&r, (360, 360));
    assert!(!narrow.legend.overlaps(&narrow.plot) && narrow.legend.bottom <= narrow.plot.top);
}

#[test]
fn the_validation_of_the_default_run_draws_every_gain_in_degrees() {
    let s = studies();
    let r = from_studies::responses(&s.validation, &["TLS+PF"]);
    assert_eq!(r.lines.len(), s.validation.runs.len());
    assert_eq!(r.lines[0].label, "model");
    let peak = r.lines.iter().flat_map(|l| l.values.iter()).fold(0.0_f64, |m, v| m.max(v.abs()));
    assert!(close(peak, s.validation.settings.tilt_deg, 1e-9), "θb in degrees, starting at the tilt: {peak}");
    let (svg, layout) = render_responses(&r, (720, 380));
    keep("panel-validation.svg", &svg);
    assert!(!layout.legend.overlaps(&layout.plot));
    assert!(has_text(&svg, "TLS+PF: its identified model predicts") && has_text(&svg, "fall bound ±30° (off scale)"));
    for l in &r.lines {
        assert!(has_text(&svg, &l.label));
    }
}

#[test]
fn degenerate_responses_render_without_panicking() {
    let t = [0.0, 0.1, 0.2];
    let empty: [f64; 0] = [];
    let cases: Vec<Responses<'_>> = vec![
        Responses { title: String::new(), quantity: "θb".into(), unit: "°".into(), lines: vec![], bound: None, bound_label: String::new() },
        Responses {
            title: "odd".into(),
            quantity: "θb".into(),
            unit: "°".into(),
            lines: vec![
                Response { label: "a".into(), time: &t, values: vec![f64::NAN, 1e308, -1e308], linear: Some(vec![f64::INFINITY]), linear_label: "a predicts".into(), fell_at: Some(0.0), marker: Marker::Dot, color: palette::BLUE },
                Response { label: "b".into(), time: &empty, values: vec![1.0, 2.0], linear: None, linear_label: String::new(), fell_at: Some(f64::NAN), marker: Marker::Star, color: palette::BLACK },
                Response { label: "c".into(), time: &t, values: vec![], linear: None, linear_label: String::new(), fell_at: Some(5.0), marker: Marker::Circle, color: palette::SKY },
            ],
            bound: Some(f64::NAN),
            bound_label: "b".into(),
        },
        Responses { title: "one".into(), quantity: "θb".into(), unit: "°".into(), lines: vec![Response { label: "a".into(), time: &t[..1], values: vec![3.0], linear: None, linear_label: String::new(), fell_at: None, marker: Marker::Dot, color: palette::BLUE }], bound: Some(30.0), bound_label: "b".into() },
    ];
    for (i, r) in cases.iter().enumerate() {
        for size in [(600, 300), (40, 30), (1, 1)] {
            let (svg, layout) = render_responses(r, size);
            assert!(!svg.contains("NaN") && !svg.contains("inf"), "case {i}");
            assert!(layout.x.max > layout.x.min && layout.y.max > layout.y.min);
        }
    }
}

// ---------------------------------------------------------------- the robot

fn frame(state: [f64; 6], x_range: [f64; 2]) -> RobotFrame {
    RobotFrame { state, time: 1.5, geometry: RobotGeometry::default(), x_range, note: String::new(), fallen: None }
}

/// The wheel: the black-stroked circle with the largest radius, as (cx, cy, r).
fn wheel(svg: &str) -> (f64, f64, f64) {
    circles(svg).into_iter().filter(|c| c.stroke == hex(palette::BLACK) && c.fill == "none").max_by(|a, b| a.r.total_cmp(&b.r)).map(|c| (c.cx, c.cy, c.r)).unwrap_or((f64::NAN, f64::NAN, f64::NAN))
}

/// The body's outline: the first blue 5-point polyline.
fn body_outline(svg: &str) -> Vec<(f64, f64)> {
    polylines(svg).into_iter().find(|p| p.stroke == hex(palette::BLUE) && p.points.len() == 5).map(|p| p.points).unwrap_or_default()
}

#[test]
fn the_wheel_rolls_by_r_theta_w_and_the_body_tip_is_where_theta_b_puts_it() {
    let g = RobotGeometry::default();
    let range = [0.0, 0.1];
    let (svg0, l0) = render_frame(&frame([0.0, 0.0, 0.0, 0.0, 0.0, 0.0], range), (600, 300));
    let (svg1, l1) = render_frame(&frame([4.0, 0.0, 0.0, 0.0, 0.0, 0.0], range), (600, 300));
    keep("panel-robot-upright.svg", &svg0);
    assert!(close(l0.x.min, l1.x.min, 1e-12), "the camera stays put for a short run");
    let s = l0.plot.width() / (l0.x.max - l0.x.min);
    assert!(close(s, l0.plot.height() / (l0.y.max - l0.y.min), 1e-9 * s), "equal scales");
    let (w0, w1) = (wheel(&svg0), wheel(&svg1));
    assert!(close(w1.0 - w0.0, g.wheel_radius * 4.0 * s, 1.0), "the wheel centre moves by r·Δθw: {} px vs {}", w1.0 - w0.0, g.wheel_radius * 4.0 * s);
    assert!(close(w0.1, w1.1, 0.0) && close(w0.2, (g.wheel_radius * s).round(), 0.0));
    let (ax, ay) = l0.to_pixel(0.0, g.wheel_radius);
    assert!(close(w0.0, ax, 0.5) && close(w0.1, ay, 0.5), "the wheel centre at (0, r)");
    // the body tilted by 20°: its tip, the middle of the outline's far edge, at (x + 2l sin θb, r + 2l cos θb)
    for theta_b in [20f64.to_radians(), -35f64.to_radians(), std::f64::consts::FRAC_PI_2] {
        let (svg, l) = render_frame(&frame([4.0, theta_b, 0.0, 0.0, 0.3, 0.0], range), (600, 300));
        if theta_b > 1.0 {
            keep("panel-robot-fallen.svg", &svg);
        }
        let body = body_outline(&svg);
        assert_eq!(body.len(), 5, "the body's outline");
        let tip = ((body[1].0 + body[2].0) / 2.0, (body[1].1 + body[2].1) / 2.0);
        let x = g.wheel_radius * 4.0;
        let want = l.to_pixel(x + 2.0 * g.body_length * theta_b.sin(), g.wheel_radius + 2.0 * g.body_length * theta_b.cos());
        assert!(close(tip.0, want.0, 1.0) && close(tip.1, want.1, 1.0), "θb = {theta_b}: tip {tip:?}, predicted {want:?}");
        let t = texts(&svg);
        assert!(text_containing(&t, &format!("θb = {}°", format!("{:.1}", theta_b.to_degrees()).replace('-', "−"))).is_some(), "caption: {:?}", t.iter().map(|t| &t.content).collect::<Vec<_>>());
        assert!(text_containing(&t, "t = 1.50 s").is_some() && text_containing(&t, "φ = 17.2°").is_some());
        assert!(inside(&l.plot, tip, 1.0), "the body stays in view");
    }
}

#[test]
fn the_camera_follows_a_robot_that_drives_off() {
    let g = RobotGeometry::default();
    let range = [0.0, 20.0];
    let mut centres = Vec::new();
    for theta_w in [100.0, 300.0, 700.0] {
        let (svg, l) = render_frame(&frame([theta_w, 0.1, 0.0, 0.0, 0.0, 0.0], range), (500, 260));
        let (cx, _, _) = wheel(&svg);
        assert!(close(cx, (l.plot.left + l.plot.right) / 2.0, 1.0), "centred on the robot");
        assert!(close((l.x.min + l.x.max) / 2.0, g.wheel_radius * theta_w, 1e-9));
        centres.push(l.x.min);
        assert!(has_text(&svg, "position x = r·θw (m)"));
    }
    assert!(centres[0] < centres[1] && centres[1] < centres[2]);
}

#[test]
fn the_heading_turns_the_top_view() {
    let (a, _) = render_frame(&frame([0.0; 6], [0.0, 0.0]), (600, 300));
    let (b, _) = render_frame(&frame([0.0, 0.0, 0.0, 0.0, std::f64::consts::FRAC_PI_2, 0.0], [0.0, 0.0]), (600, 300));
    keep("panel-robot-turned.svg", &b);
    // the heading arrow's head: a filled vermillion triangle; φ = 0 points right, φ = 90° up
    let head = |svg: &str| polygons(svg).into_iter().find(|p| p.fill == hex(palette::VERMILLION) && p.points.len() == 3).map(|p| p.points).unwrap_or_default();
    let (ha, hb) = (head(&a), head(&b));
    assert_eq!((ha.len(), hb.len()), (3, 3));
    let ca = (ha.iter().map(|p| p.0).sum::<f64>() / 3.0, ha.iter().map(|p| p.1).sum::<f64>() / 3.0);
    let cb = (hb.iter().map(|p| p.0).sum::<f64>() / 3.0, hb.iter().map(|p| p.1).sum::<f64>() / 3.0);
    assert!(cb.1 < ca.1 - 10.0 && cb.0 < ca.0 - 10.0, "turning by 90° moves the arrow's head from the right to the top: {ca:?} → {cb:?}");
}

#[test]
fn degenerate_frames_render_without_panicking() {
    let bad = RobotGeometry { wheel_radius: f64::NAN, body_length: 0.0, width: -1.0 };
    let cases = [
        frame([f64::NAN; 6], [f64::NAN, f64::NAN]),
        frame([1e300, -1e300, 0.0, 0.0, f64::INFINITY, 0.0], [-1e300, 1e300]),
        RobotFrame { geometry: bad, note: "a very long note that will not fit in the caption at all, not even close".into(), ..frame([0.0, 3.0, 0.0, 0.0, 0.0, 0.0], [0.0, 0.0]) },
        RobotFrame { time: f64::NAN, ..frame([0.0, std::f64::consts::FRAC_PI_2, 0.0, 0.0, 0.0, 0.0], [1.0, -1.0]) },
    ];
    for (i, f) in cases.iter().enumerate() {
        for size in [(600, 300), (60, 40), (1, 1)] {
            let (svg, l) = render_frame(f, size);
            assert!(!svg.contains("NaN") && !svg.contains("inf"), "case {i}");
            assert!(l.x.max > l.x.min && l.y.max > l.y.min, "case {i}: {l:?}");
        }
    }
    let (svg, _) = render_frame(&cases[0], (600, 300));
    assert!(texts(&svg).iter().any(|t| t.content.contains("state not finite")));
    // a robot that fell: the validation frame past its end
    let s = studies();
    let mut v = s.validation.clone();
    let run = &mut v.runs[2];
    run.states.data.truncate(6 * 20);
    run.verdict.fall_time = Some(1.9);
    let f = from_studies::validation_frame(&v, 2, 500, &s.config.robot).expect("a frame");
    assert!(f.note.contains("stopped at 1.90 s") && f.fallen == Some(1.9), "{} {:?}", f.note, f.fallen);
    let (svg, _) = render_frame(&f, (600, 300));
    keep("panel-robot-after-the-fall.svg", &svg);
    assert!(texts(&svg).iter().any(|t| t.content == "fell at t = 1.90 s"));
    // before the fall: no label
    let early = from_studies::validation_frame(&v, 2, 5, &s.config.robot).expect("a frame");
    assert_eq!(early.fallen, None);
    let (svg, _) = render_frame(&early, (600, 300));
    assert!(!texts(&svg).iter().any(|t| t.content.contains("fell at")));
}

#[test]
fn a_fallen_body_lies_on_the_ground_and_not_through_it() {
    let g = RobotGeometry::default();
    // the ground angle from the drawing's own geometry: the far lower corner of the body, at
    // height r + 2l cos θ − (d/2) sin θ, found by bisection on [π/2, π]
    let d = (0.35 * g.body_length).clamp(0.6 * g.wheel_radius, 1.6 * g.wheel_radius);
    let height = |t: f64| g.wheel_radius + 2.0 * g.body_length * t.cos() - d / 2.0 * t.sin();
    let (mut lo, mut hi) = (std::f64::consts::FRAC_PI_2, std::f64::consts::PI);
    for _ in 0..60 {
        let mid = (lo + hi) / 2.0;
        if height(mid) > 0.0 { lo = mid } else { hi = mid }
    }
    assert!(close(g.ground_angle(), lo, 1e-9), "{} vs {lo}", g.ground_angle());
    for theta in [131f64.to_radians(), -131f64.to_radians(), 3.0] {
        let fell = RobotFrame { fallen: Some(1.2), ..frame([4.0, theta, 0.0, 0.0, 0.0, 0.0], [0.0, 0.1]) };
        let (svg, l) = render_frame(&fell, (600, 300));
        let body = body_outline(&svg);
        assert_eq!(body.len(), 5);
        let (_, ground) = l.to_pixel(0.0, 0.0);
        let lowest = body.iter().map(|p| p.1).fold(f64::MIN, f64::max);
        assert!(close(lowest, ground, 1.0), "θb = {theta}: the body's lowest corner at {lowest} px, the ground at {ground} px");
        assert!(texts(&svg).iter().any(|t| t.content == "fell at t = 1.20 s"));
        let caption = format!("θb = {}°", format!("{:.1}", (theta.signum() * lo).to_degrees()).replace('-', "−"));
        assert!(text_containing(&texts(&svg), &caption).is_some(), "the caption gives the drawn tilt {caption}");
        // the same state not yet fallen is drawn as the simulation has it: through the ground
        let (svg, _) = render_frame(&frame([4.0, theta, 0.0, 0.0, 0.0, 0.0], [0.0, 0.1]), (600, 300));
        let lowest = body_outline(&svg).iter().map(|p| p.1).fold(f64::MIN, f64::max);
        assert!(lowest > ground + 5.0, "θb = {theta}: unclamped the body goes under the ground");
    }
}

// ---------------------------------------------------------------- large inputs
// (their cost is measured by `cargo bench --bench speed figures`, not here)

#[test]
fn a_run_of_robot_frames_and_a_cloud_of_40000_poles_draw_every_frame_and_every_cloud() {
    let f = frame([3.0, 0.2, 0.0, 0.0, 0.5, 0.0], [0.0, 0.1]);
    for k in 0..200 {
        let g = RobotFrame { state: [3.0 + k as f64 * 0.01, 0.2, 0.0, 0.0, 0.5, 0.0], ..f.clone() };
        let (svg, _) = render_frame(&g, (600, 300));
        // Every frame draws the wheel inside the picture and the body's outline.
        let (cx, cy, r) = wheel(&svg);
        assert!((0.0..=600.0).contains(&cx) && (0.0..=300.0).contains(&cy) && r > 0.0, "frame {k}: wheel at ({cx}, {cy}), r {r}");
        assert_eq!(body_outline(&svg).len(), 5, "frame {k}: the body");
    }
    let points: Vec<Vec<[f64; 2]>> = (0..4).map(|s| (0..10_000).map(|k| [0.5 + 0.2 * ((k * (s + 3)) as f64 * 0.013).sin(), 0.2 * ((k * (s + 5)) as f64 * 0.007).cos()]).collect()).collect();
    let desired = [[0.5, 0.1], [0.5, -0.1]];
    let labels = ["LS", "TLS", "TLS+PF", "2-step"];
    let c = PoleCloud { title: String::new(), desired: &desired, clouds: labels.iter().zip(&points).map(|(l, p)| CloudSet::new(*l, p)).collect(), zoom: true };
    let (svg, _) = render_cloud(&c, (500, 560));
    keep("panel-cloud-40000.svg", &svg);
    for label in labels {
        assert!(has_text(&svg, &format!("{label} (10000 poles)")), "the legend counts every pole of {label}");
    }
}

#[test]
fn a_long_sweep_thins_its_markers_but_not_its_line() {
    let samples: Vec<SweepSample> = (1..=300).map(|m| SweepSample { x: m as f64, median: 0.1 + 1e-3 * m as f64, p10: 0.05, p90: 0.5 }).collect();
    let c = SweepChart { curves: vec![SweepCurve::new("TLS+PF", samples)], best: Some(40.0), ..hand_sweep() };
    let (svg, layout) = render_sweep(&c, (600, 360));
    let purple = hex(palette::solve_style("TLS+PF").1);
    let triangles = polylines(&svg).into_iter().filter(|p| p.stroke == purple && p.points.len() == 4).count();
    assert!(triangles > 10 && triangles < 100, "{triangles} markers for 300 values on {} px", layout.plot.width());
    let line = polylines(&svg).into_iter().filter(|p| p.stroke == purple).map(|p| p.points.len()).max().unwrap_or(0);
    assert!(line > 100, "the line keeps its vertices ({line})");
}

#[test]
fn animation_frames_between_samples_interpolate_state_and_time() {
    let s = studies();
    let a = from_studies::robot_frame(&s.run.states, &s.run.time, 10, &s.config.robot);
    let b = from_studies::robot_frame(&s.run.states, &s.run.time, 11, &s.config.robot);
    let m = from_studies::between(&a, &b, 0.25);
    for i in 0..6 {
        let want = 0.75 * a.state[i] + 0.25 * b.state[i];
        assert!((m.state[i] - want).abs() <= 1e-15 * want.abs().max(1.0), "state {i}: {} vs {want}", m.state[i]);
    }
    assert!((m.time - (a.time + 0.25 * (b.time - a.time))).abs() < 1e-12);
    let end = from_studies::between(&a, &b, 1.0);
    assert!(end.state.iter().zip(b.state).all(|(x, y)| (x - y).abs() <= 1e-15 * y.abs().max(1.0)), "a whole step lands on the next sample");
    for f in [0.0, -0.5, 1.5, f64::NAN] {
        assert_eq!(from_studies::between(&a, &b, f), a, "fraction {f}");
    }
}
