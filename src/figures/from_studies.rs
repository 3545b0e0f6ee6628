//! The adapter from the studies (Monte Carlo, sweeps, validation on the plant) to the charts'
//! inputs: names, units and styles of the metrics and gains, quantiles as box rows and curves,
//! θb in degrees. No numerics beyond unit conversion: everything drawn was computed by the
//! study.
//!
//! | function | chart | from |
//! |---|---|---|
//! | [`distribution`] | [`super::distribution`]: one metric over the seeds, a row per solve | [`MonteCarloResult`] |
//! | [`pole_cloud`] | [`super::cloud`]: the achieved poles of every seed | [`MonteCarloResult`] |
//! | [`sweep_chart`] | [`super::sweep`]: one metric along a sweep, a curve per solve | [`SweepResult`] |
//! | [`responses`] | [`super::responses`]: θb(t) of each gain on the nonlinear robot | [`ValidationResult`] |
//! | [`robot_frame`], [`validation_frame`] | [`super::robot_frame`]: one frame of the animation | a [`Series`] row and [`RobotParams`] |
//!
//! The metrics are indexed as in [`crate::studies::METRIC_KEYS`]: 0 δλ(Ad), 1 ΔA, 2 ΔB, 3 δλ(A),
//! 4 ΔG; subsystems 0 and 1. An index out of range gives a panel without data, never a panic.

use crate::experiment::{RunResult, Series, SolveId};
use crate::robot::RobotParams;
use crate::studies::{GainKind, MonteCarloResult, SweepAxis, SweepResult, ValidationResult, Vary};

use super::cloud::{CloudSet, PoleCloud};
use super::distribution::{Distribution, DistributionRow, PaperMark};
use super::palette;
use super::responses::{Response, Responses};
use super::robot_frame::{RobotFrame, RobotGeometry};
use super::sweep::{SweepChart, SweepCurve, SweepSample, SweepScale};
use super::Marker;
use super::Color;

/// Symbols of the five metrics, without the subsystem index.
pub const METRIC_SYMBOLS: [&str; 5] = ["δλ(Ad)", "ΔA", "ΔB", "δλ(A)", "ΔG"];

/// Units of the five metrics: the pole errors and the Frobenius norms ΔA, ΔB are dimensionless
/// ("–"); ΔG is the impulse-response error with pulse height 1/h, in 1/s (see
/// [`crate::metrics::Metrics::impulse_error`]).
pub const METRIC_UNITS: [&str; 5] = ["–", "–", "–", "–", "1/s"];

/// What each metric measures, for titles.
pub const METRIC_DESCRIPTIONS: [&str; 5] = ["achieved-pole error", "model error in A", "model error in B", "model-pole error", "impulse-response error"];

/// "δλ(Ad1)", "ΔA2", "δλ(A1)", "ΔG2": metric `k` of subsystem `sub` (0 or 1) as Table 2 names it.
pub fn metric_name(k: usize, sub: usize) -> String {
    let n = sub + 1;
    match k {
        0 => format!("δλ(Ad{n})"),
        1 => format!("ΔA{n}"),
        2 => format!("ΔB{n}"),
        3 => format!("δλ(A{n})"),
        4 => format!("ΔG{n}"),
        _ => format!("metric {}", k + 1),
    }
}

/// The unit of metric `k` ("" when there is no such metric).
pub fn metric_unit(k: usize) -> &'static str {
    METRIC_UNITS.get(k).copied().unwrap_or("")
}

/// Metric `k` of subsystem `sub` of the solve `id` in one run (the current seed).
pub fn run_metric(run: &RunResult, id: SolveId, sub: usize, k: usize) -> Option<f64> {
    let m = run.subsystems.get(sub)?.solve(id)?.outcome.as_ref()?.metrics;
    [m.pole_error, m.a_error, m.b_error, m.model_pole_error, m.impulse_error].get(k).copied()
}

/// The value Table 2 of \[SY17\] prints for metric `k` of subsystem `sub` of the solve `label`
/// on noisy data with random excitation: column (b) for `LS`, (c) for `TLS`, (d) for `TLS+PF`
/// (M = 6); `None` for other solves. Whether the caller's configuration is the paper's (noise
/// levels, excitation, M) is the caller's to judge.
pub fn paper_value(label: &str, sub: usize, k: usize) -> Option<f64> {
    crate::studies::paper_value(label, sub, k)
}

fn vary_words(v: Vary) -> &'static str {
    match v {
        Vary::Noise => "noise seed varied",
        Vary::Excitation => "excitation seed varied",
        Vary::Both => "noise and excitation seeds varied",
    }
}

/// The distribution of metric `k` of subsystem `sub` over the seeds of `mc`: a row per solve,
/// this seed's values from `this_seed` (the current run, matched by solve), and with `paper`
/// the value Table 2 prints on every row that has one (LS, TLS, TLS+PF: see [`paper_value`];
/// whether the configuration is the paper's is the caller's to judge).
pub fn distribution(mc: &MonteCarloResult, sub: usize, k: usize, this_seed: Option<&RunResult>, paper: bool) -> Distribution {
    let rows: Vec<DistributionRow> = mc
        .solves
        .iter()
        .map(|s| {
            let summary = s.subsystems.get(sub);
            let q = summary.and_then(|x| x.metrics.get(k).copied().flatten());
            let mut row = DistributionRow::new(s.label.clone(), q, summary.map_or(0, |x| x.failures));
            row.this_seed = this_seed.and_then(|r| run_metric(r, s.id, sub, k));
            row
        })
        .collect();
    let paper = if paper { rows.iter().enumerate().filter_map(|(row, r)| paper_value(&r.label, sub, k).map(|value| PaperMark { row, value })).collect() } else { Vec::new() };
    let what = METRIC_DESCRIPTIONS.get(k).copied().unwrap_or("no such metric");
    Distribution {
        title: format!("{} ({what}), {} seeds, {}", metric_name(k, sub), mc.seeds, vary_words(mc.vary)),
        quantity: metric_name(k, sub),
        unit: metric_unit(k).to_string(),
        rows,
        paper,
        seed_label: "this seed (the current run)".into(),
        paper_label: "paper (Table 2)".into(),
    }
}

/// The cloud of achieved poles of subsystem `sub` over the seeds of `mc` (the first
/// [`crate::studies::CLOUD_SEEDS`] of them), one cloud per solve, with the desired poles.
pub fn pole_cloud(mc: &MonteCarloResult, sub: usize, zoom: bool) -> PoleCloud<'_> {
    let desired = mc.desired_poles.get(sub).map_or(&[][..], |d| d.as_slice());
    let clouds = mc.solves.iter().filter_map(|s| s.subsystems.get(sub).map(|x| CloudSet::new(s.label.clone(), &x.cloud))).collect();
    let seeds = mc.seeds.min(crate::studies::CLOUD_SEEDS);
    PoleCloud { title: format!("Subsystem {}: achieved poles eig(A+BF̂), {seeds} seeds", sub + 1), desired, clouds, zoom }
}

/// "M = 6", "factor 0.5".
fn setting_words(axis: SweepAxis, v: f64) -> String {
    match axis {
        SweepAxis::PrefilterOrder => format!("M = {}", v.round()),
        SweepAxis::NoiseScale => format!("factor {}", (v * 1000.0).round() / 1000.0),
    }
}

/// Metric `k` of subsystem `sub` along the sweep `sw`: a curve per solve (LS, TLS, TLS+PF,
/// 2-step, 2-step+PF, and the selected estimator beyond the paper) of the median with its 10–90 % band, the current setting and the best one
/// marked.
pub fn sweep_chart(sw: &SweepResult, sub: usize, k: usize) -> SweepChart {
    let curves: Vec<SweepCurve> = sw
        .labels()
        .into_iter()
        .map(|label| {
            let samples: Vec<SweepSample> = sw.curve(label, sub, k).iter().zip(&sw.points).filter_map(|(q, p)| q.map(|q| SweepSample { x: p.value, median: q.median, p10: q.p10, p90: q.p90 })).collect();
            SweepCurve::new(label, samples)
        })
        .collect();
    let (x_name, x_scale) = match sw.axis {
        SweepAxis::PrefilterOrder => ("prefilter order M", SweepScale::Integer),
        SweepAxis::NoiseScale => ("noise factor", SweepScale::Log),
    };
    let failed: Vec<String> = sw.points.iter().filter(|p| p.failed_runs > 0).map(|p| format!("{} ({} of {})", setting_words(sw.axis, p.value), p.failed_runs, sw.seeds)).collect();
    let note = match failed.len() {
        0 => String::new(),
        1..=3 => format!("runs failed at {}", failed.join(", ")),
        n => format!("runs failed at {}, … ({n} settings)", failed[..3].join(", ")),
    };
    let what = METRIC_DESCRIPTIONS.get(k).copied().unwrap_or("no such metric");
    SweepChart {
        title: format!("{} ({what}), {} seeds per point", metric_name(k, sub), sw.seeds),
        x_name: x_name.into(),
        x_unit: "–".into(),
        x_scale,
        quantity: metric_name(k, sub),
        unit: metric_unit(k).to_string(),
        curves,
        bands: true,
        band_label: "10–90 % of seeds (line: median)".into(),
        current: Some(sw.current).filter(|v| v.is_finite()),
        current_label: format!("current {}", setting_words(sw.axis, sw.current)),
        best: sw.best,
        best_curve: "TLS+PF".into(),
        best_label: sw.best.map_or_else(String::new, |b| format!("best {} (smallest median δλ(Ad1) of TLS+PF)", setting_words(sw.axis, b))),
        note,
    }
}

/// Marker and colour of a gain on the plant: the model-based gain "+", F0 the initial gain's
/// "×", an identified gain its solve's style.
pub fn gain_style(label: &str, kind: GainKind) -> (Marker, Color) {
    match kind {
        GainKind::Model => palette::MODEL_GAIN,
        GainKind::Initial => palette::INITIAL,
        GainKind::Identified => palette::solve_style(label),
    }
}

/// θb(t) in degrees of every gain of `v` on the nonlinear robot, each ending where its robot
/// fell; dashed for the runs whose label is in `dashed`, the θb the model its gain was designed
/// on predicts ([`crate::studies::ValidationRun::theta_b_predicted`]); the fall bound.
pub fn responses<'a>(v: &'a ValidationResult, dashed: &[&str]) -> Responses<'a> {
    let lines = v
        .runs
        .iter()
        .map(|r| {
            let (marker, color) = gain_style(&r.label, r.kind);
            let width = r.states.width;
            let values = if width > 1 { r.states.data.chunks_exact(width).map(|x| x[1].to_degrees()).collect() } else { Vec::new() };
            let linear = dashed.contains(&r.label.as_str()).then(|| r.theta_b_predicted.iter().map(|x| x.to_degrees()).collect());
            let linear_label = match r.kind {
                GainKind::Identified => format!("{}: its identified model predicts", r.label),
                GainKind::Initial => "F0: the nominal model predicts".into(),
                GainKind::Model => "model: the linear model predicts".into(),
            };
            Response { label: r.label.clone(), time: &v.time, values, linear, linear_label, fell_at: r.verdict.fall_time, marker, color }
        })
        .collect();
    let s = v.settings;
    Responses {
        title: format!("Body pitch θb on the nonlinear robot from a {}° tilt", (s.tilt_deg * 100.0).round() / 100.0),
        quantity: "θb".into(),
        unit: "°".into(),
        lines,
        bound: Some(s.bound_deg),
        bound_label: format!("fall bound ±{}°", (s.bound_deg * 100.0).round() / 100.0),
    }
}

/// The robot's dimensions from its parameters.
pub fn geometry(params: &RobotParams) -> RobotGeometry {
    RobotGeometry { wheel_radius: params.wheel_radius, body_length: params.body_length, width: params.width }
}

/// The wheel centre's positions `r·θw` over the whole of `states`, `[min, max]` (m; `[0, 0]`
/// when there are none). Callers that redraw many frames compute it once.
pub fn x_range(states: &Series, wheel_radius: f64) -> [f64; 2] {
    if states.width == 0 {
        return [0.0, 0.0];
    }
    let (lo, hi) = states.data.chunks_exact(states.width).map(|x| x[0] * wheel_radius).filter(|v| v.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if lo <= hi {
        [lo, hi]
    } else {
        [0.0, 0.0]
    }
}

/// Frame `row` of `states` (6 per sample) at `time[row]`: a row past the end shows the last
/// sample (the run stopped there, e.g. the robot fell), noted in the caption.
pub fn robot_frame(states: &Series, time: &[f64], row: usize, params: &RobotParams) -> RobotFrame {
    let g = geometry(params);
    let range = x_range(states, g.wheel_radius);
    frame_at(states, time, row, g, range)
}

fn frame_at(states: &Series, time: &[f64], row: usize, geometry: RobotGeometry, x_range: [f64; 2]) -> RobotFrame {
    let n = if states.width >= 6 { states.len() } else { 0 };
    let mut note = String::new();
    let shown = if n == 0 {
        note.push_str("no states");
        None
    } else if row >= n {
        let last = time.get(n - 1).copied().unwrap_or(f64::NAN);
        note = if last.is_finite() { format!("the run stopped at {last:.2} s") } else { "the run stopped".into() };
        Some(n - 1)
    } else {
        Some(row)
    };
    let mut state = [0.0; 6];
    if let Some(k) = shown {
        if let Some(x) = states.data.get(k * states.width..k * states.width + 6) {
            state.copy_from_slice(x);
        }
    }
    let t = time.get(row).or_else(|| shown.and_then(|k| time.get(k))).copied().unwrap_or(0.0);
    RobotFrame { state, time: t, geometry, x_range, note, fallen: None }
}

/// The frame a fraction `f` (0 … 1) of the way from `a` to `b` (consecutive samples): states and
/// time interpolated linearly, so that an animation between samples moves smoothly (the samples
/// are h = 0.1 s apart); `a`'s note. A fraction outside 0 … 1 or a non-finite one gives `a`.
pub fn between(a: &RobotFrame, b: &RobotFrame, f: f64) -> RobotFrame {
    let mut out = a.clone();
    if f.is_finite() && f > 0.0 && f <= 1.0 {
        for (x, y) in out.state.iter_mut().zip(b.state) {
            *x += f * (y - *x);
        }
        out.time += f * (b.time - a.time);
    }
    out
}

/// Frame `row` of run `run` of a validation (the robot under one gain), lying on the ground and
/// labelled with its fall time once the fall (|θb| past the bound) has happened; `None` when
/// there is no such run.
pub fn validation_frame(v: &ValidationResult, run: usize, row: usize, params: &RobotParams) -> Option<RobotFrame> {
    let r = v.runs.get(run)?;
    let g = geometry(params);
    let mut frame = frame_at(&r.states, &v.time, row, g, x_range(&r.states, g.wheel_radius));
    let gain = match r.kind {
        GainKind::Model => "the model-based gain".to_string(),
        GainKind::Initial => "F0".to_string(),
        GainKind::Identified => r.label.clone(),
    };
    frame.fallen = r.verdict.fall_time.filter(|tf| *tf <= frame.time + 1e-9);
    let under = format!("under {gain}");
    frame.note = if frame.note.is_empty() { under } else { format!("{under} ({})", frame.note) };
    Some(frame)
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn metrics_are_named_as_table_2_names_them_with_their_units() {
        assert_eq!(metric_name(0, 0), "δλ(Ad1)");
        assert_eq!(metric_name(1, 1), "ΔA2");
        assert_eq!(metric_name(3, 0), "δλ(A1)");
        assert_eq!(metric_name(4, 1), "ΔG2");
        assert_eq!(metric_name(7, 0), "metric 8");
        assert_eq!(metric_unit(0), "–");
        assert_eq!(metric_unit(4), "1/s");
        assert_eq!(metric_unit(9), "");
    }

    #[test]
    fn the_paper_values_are_those_of_columns_b_c_and_d() {
        let is = |v: Option<f64>, want: f64| v.is_some_and(|x| (x - want).abs() < 1e-12);
        assert!(is(paper_value("TLS+PF", 0, 0), 0.0466));
        assert!(is(paper_value("LS", 0, 1), 36.295));
        assert!(is(paper_value("TLS", 1, 4), 0.0073));
        assert_eq!(paper_value("2-step", 0, 0), None);
        assert_eq!(paper_value("LS", 2, 0), None);
        assert_eq!(paper_value("LS", 0, 5), None);
    }

    #[test]
    fn a_frame_past_the_end_shows_the_last_sample_and_says_so() {
        let states = Series { width: 6, data: vec![0.0, 0.1, 0.0, 0.0, 0.0, 0.0, 2.0, 0.2, 0.0, 0.0, 0.3, 0.0] };
        let time = [0.0, 0.1, 0.2, 0.3];
        let p = RobotParams::default();
        let f = robot_frame(&states, &time, 3, &p);
        assert!((f.state[1] - 0.2).abs() < 1e-15 && (f.time - 0.3).abs() < 1e-15, "{f:?}");
        assert!(f.note.contains("stopped at 0.10 s"), "{}", f.note);
        let [lo, hi] = f.x_range;
        assert!(lo.abs() < 1e-15 && (hi - 2.0 * p.wheel_radius).abs() < 1e-15);
        let f0 = robot_frame(&states, &time, 0, &p);
        assert!(f0.note.is_empty() && (f0.state[1] - 0.1).abs() < 1e-15);
        let empty = robot_frame(&Series::default(), &[], 5, &p);
        assert!(empty.state.iter().all(|v| v.abs() < 1e-300));
        assert_eq!(empty.note, "no states");
    }
}
