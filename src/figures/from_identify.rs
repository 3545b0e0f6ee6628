//! The adapter from an own-data identification ([`IdentifyOutput`]) to the charts' inputs: the
//! pole map and the residual panel of the page's "Own data" tab. No numerics: every pole and
//! residual was computed by [`crate::identify`].
//!
//! | function | chart | what it shows |
//! |---|---|---|
//! | [`pole_map`] | [`super::polemap`] | desired poles (+), the main solve's `eig(Â + B̂F)` (filled dots, on the + when the placement holds), and `eig(Â)`, the open-loop model, of every estimator at the main solve's prefilter order |
//! | [`residuals`] | [`super::timeseries`] | `e(k) = x(k+1) − Â x(k) − B̂ u(k)` of the main solve for one state over time |
//! | [`charts`] | [`super::spec`] | all of the own-data charts as chart specifications, for the page: the two above (the residuals decimated), measured against predicted on the validation data, and each gain's closed loop on the validation model with the bootstrap clouds |
//!
//! [`charts`] is what the own-data module sends from its worker to the page, where the lab module
//! draws it: a few thousand numbers per chart, whatever the length of the record.

use serde::Serialize;

use crate::identify::IdentifyOutput;
use crate::solver::Method;

use super::palette;
use super::polemap::{PoleMap, PoleSet};
use super::spec::{rgb, Chart, CloudSpec, LineSpec, PoleMapSpec, PoleSetSpec, TimeSeriesSpec};
use super::timeseries::{Line, Samples, TimeSeries};
use super::Marker;

/// Marker and colour of an estimator's open-loop poles: a shape and a colour per method.
pub fn method_style(method: Method) -> (Marker, super::Color) {
    match method {
        Method::Ls => (Marker::Square, palette::ORANGE),
        Method::Tls => (Marker::Diamond, palette::GREEN),
        Method::Bcls => (Marker::Circle, palette::SKY),
        Method::Mixed => (Marker::TriangleDown, palette::GREY),
        Method::Wtls => (Marker::Star, palette::PURPLE),
        Method::Iv => (Marker::Cross, palette::VERMILLION),
        Method::TwoStep => (Marker::Triangle, palette::BLUE),
    }
}

/// The pole map of an identification (see the module doc).
pub fn pole_map(out: &IdentifyOutput) -> PoleMap<'_> {
    // The model's own closed loop (the desired poles by construction) and open loops: none of
    // them is the robot's achieved closed loop, so none is marked unstable.
    let mut solves = vec![PoleSet { closed_loop: false, ..PoleSet::new(format!("{}: eig(Â + B̂F)", out.label), &out.closed_loop_poles, true) }];
    for e in out.estimators.iter().filter(|e| e.prefilter_order == out.prefilter_order) {
        if let Some(o) = &e.outcome {
            let (marker, color) = method_style(e.method);
            solves.push(PoleSet { label: format!("eig(Â), {}", e.label), poles: &o.model_poles, selected: false, marker, color, closed_loop: false });
        }
    }
    PoleMap { title: format!("Poles: desired, placed on the model, and each model's own ({})", out.data.name), desired: &out.target_poles, initial: &[], solves, clouds: Vec::new(), zoom: false, highlight: None, previous: &[], marker_scale: 1.0 }
}

/// The residual panel of state `state` (an index into the chosen states; out of range: no data).
pub fn residuals(out: &IdentifyOutput, state: usize) -> TimeSeries<'_> {
    let r = &out.residuals;
    let name = out.data.states.get(state).cloned().unwrap_or_else(|| format!("x{}", state + 1));
    let in_samples = out.data.sampling_period_source.starts_with("none");
    let unit_note = if in_samples { " (no sampling period: time axis in samples)" } else { "" };
    let prefilter = if r.prefilter_order > 1 { format!(", prefilter M = {}", r.prefilter_order) } else { String::new() };
    TimeSeries {
        title: format!("Residual of {name}: x(k+1) − Âx(k) − B̂u(k), {}{prefilter}{unit_note}", out.label),
        quantity: format!("e {name}"),
        unit: String::new(),
        lines: vec![Line::new(format!("{} (RMS {})", out.label, crate::error::Sig(r.rms.get(state).copied().unwrap_or(f64::NAN), 3)), &r.time, Samples::channel(&r.values.data, r.values.width, state), palette::BLUE).width(1.2)],
        band: None,
        log_y: false,
        x_in_samples: in_samples,
    }
}

/// Most points of a residual line in [`charts`]: longer records are reduced to the smallest and
/// largest residual of each of `MAX_RESIDUAL_POINTS / 2` equal stretches, in time order (the
/// envelope the full line would draw at any width the page uses).
pub const MAX_RESIDUAL_POINTS: usize = 4000;

/// Every own-data chart of an identification, as chart specifications ([`super::spec`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct OwnCharts {
    /// The pole map ([`pole_map`]).
    pub pole_map: Chart,
    /// The residuals of each state ([`residuals`]), decimated to [`MAX_RESIDUAL_POINTS`].
    pub residuals: Vec<Chart>,
    /// Measured against predicted on the validation data, per state (empty without validation).
    pub predictions: Vec<Chart>,
    /// Each gain's closed loop on the validation model(s) — on the least-squares model of the
    /// fitted data without validation — with no cloud (the page adds one of [`Self::clouds`]).
    pub closed_loops: Chart,
    /// The bootstrap's closed-loop poles of each estimator that has them, by label.
    pub clouds: Vec<CloudSpec>,
}

/// The own-data charts of `out` (see [`OwnCharts`]).
pub fn charts(out: &IdentifyOutput) -> OwnCharts {
    let n = out.data.states.len();
    OwnCharts {
        pole_map: pole_map_spec(out),
        residuals: (0..n).map(|i| residual_spec(out, i)).collect(),
        predictions: if out.validation.as_ref().is_some_and(|v| !v.predictions.is_empty()) { (0..n).map(|i| prediction_spec(out, i)).collect() } else { Vec::new() },
        closed_loops: closed_loop_spec(out),
        clouds: cloud_specs(out),
    }
}

fn set_spec(s: &PoleSet<'_>) -> PoleSetSpec {
    PoleSetSpec { label: s.label.clone(), poles: s.poles.to_vec(), selected: s.selected, marker: s.marker, color: rgb(s.color), closed_loop: s.closed_loop }
}

/// [`pole_map`] as a specification.
fn pole_map_spec(out: &IdentifyOutput) -> Chart {
    let m = pole_map(out);
    Chart::PoleMap(PoleMapSpec { title: m.title.clone(), desired: m.desired.to_vec(), solves: m.solves.iter().map(set_spec).collect(), clouds: Vec::new(), zoom: false })
}

/// The indices of `len` samples to draw: all of them up to [`MAX_RESIDUAL_POINTS`], else the
/// smallest and the largest of `values` in each of `MAX_RESIDUAL_POINTS / 2` stretches, in order.
fn envelope(values: &Samples<'_>, len: usize) -> Vec<usize> {
    if len <= MAX_RESIDUAL_POINTS {
        return (0..len).collect();
    }
    let buckets = MAX_RESIDUAL_POINTS / 2;
    let mut out = Vec::with_capacity(MAX_RESIDUAL_POINTS);
    for b in 0..buckets {
        let (from, to) = (b * len / buckets, (b + 1) * len / buckets);
        let (mut lo, mut hi) = (from, from);
        for k in from..to {
            let v = values.get(k).unwrap_or(f64::NAN);
            if v < values.get(lo).unwrap_or(f64::NAN) || values.get(lo).is_none_or(f64::is_nan) {
                lo = k;
            }
            if v > values.get(hi).unwrap_or(f64::NAN) || values.get(hi).is_none_or(f64::is_nan) {
                hi = k;
            }
        }
        out.push(lo.min(hi));
        if hi != lo {
            out.push(lo.max(hi));
        }
    }
    out
}

/// [`residuals`] of state `state` as a specification, decimated (see [`MAX_RESIDUAL_POINTS`]).
fn residual_spec(out: &IdentifyOutput, state: usize) -> Chart {
    let t = residuals(out, state);
    let lines = t
        .lines
        .iter()
        .map(|l| {
            let len = l.time.len().min(l.values.len());
            let keep = envelope(&l.values, len);
            let decimated = if len > keep.len() { format!(" (the envelope of {len} residuals)") } else { String::new() };
            LineSpec {
                label: format!("{}{decimated}", l.label),
                time: keep.iter().map(|&k| l.time.get(k).copied().unwrap_or(f64::NAN)).collect(),
                values: keep.iter().map(|&k| l.values.get(k).unwrap_or(f64::NAN)).collect(),
                color: rgb(l.color),
                width: l.width,
                dash: l.dash.map(|d| [d.on, d.off]),
            }
        })
        .collect();
    Chart::TimeSeries(TimeSeriesSpec { title: t.title.clone(), quantity: t.quantity.clone(), unit: t.unit.clone(), lines, band: t.band, log_y: t.log_y, x_in_samples: t.x_in_samples })
}

/// Whether times are sample numbers (no sampling period).
fn in_samples(out: &IdentifyOutput) -> bool {
    out.data.sampling_period_source.starts_with("none")
}

/// Measured against the one-step and k-step predictions on the validation data, for state
/// `state`: the main solve (blue) and the recommended one (orange) when it is another; each
/// validation segment (fold) a stretch of its own, the line broken between them.
fn prediction_spec(out: &IdentifyOutput, state: usize) -> Chart {
    let name = out.data.states.get(state).cloned().unwrap_or_else(|| format!("x{}", state + 1));
    let mut lines = Vec::new();
    let mut title = String::new();
    if let Some(v) = &out.validation {
        title = format!("{name} on the validation data ({}): measured and predicted", match v.kind {
            crate::identify::ValidationKind::Folds => format!("{} folds", v.folds),
            crate::identify::ValidationKind::File => "the second record".into(),
            _ => "the held-out part".into(),
        });
        // Every segment of one series joined, NaN between them.
        let joined = |pick: &dyn Fn(&crate::identify::PredictionSegment) -> &crate::identify::Timed, series: &crate::identify::PredictionSeries| {
            let (mut time, mut values) = (Vec::new(), Vec::new());
            for (i, seg) in series.segments.iter().enumerate() {
                let timed = pick(seg);
                if i > 0 {
                    time.push(f64::NAN);
                    values.push(f64::NAN);
                }
                time.extend_from_slice(&timed.time);
                values.extend(Samples::channel(&timed.values.data, timed.values.width, state).iter());
            }
            (time, values)
        };
        if let Some(first) = v.predictions.first() {
            let (time, values) = joined(&|s| &s.measured, first);
            lines.push(LineSpec { label: "measured".into(), time, values, color: rgb(palette::LIGHT_GREY), width: 2.0, dash: None });
        }
        let colours = [palette::BLUE, palette::ORANGE];
        for (series, colour) in v.predictions.iter().zip(colours) {
            let role = if Some(&series.label) == out.recommendation.label.as_ref() {
                if series.label == out.label { " (main, recommended)" } else { " (recommended)" }
            } else {
                " (main)"
            };
            let (time, values) = joined(&|s| &s.one_step, series);
            lines.push(LineSpec { label: format!("{}{role}: 1-step", series.label), time, values, color: rgb(colour), width: 1.2, dash: None });
            let (time, values) = joined(&|s| &s.k_step, series);
            lines.push(LineSpec { label: format!("{}{role}: {}-step", series.label, series.horizon), time, values, color: rgb(colour), width: 1.2, dash: Some([5.0, 3.0]) });
        }
    }
    Chart::TimeSeries(TimeSeriesSpec { title, quantity: name, unit: "as recorded".into(), lines, band: None, log_y: false, x_in_samples: in_samples(out) })
}

/// Marker and colour of an estimator in the closed-loop chart: its method's, the recommended one
/// at another prefilter order as a black star.
fn loop_style(out: &IdentifyOutput, e: &crate::identify::EstimatorResult) -> (Marker, super::Color) {
    if e.prefilter_order == out.prefilter_order {
        method_style(e.method)
    } else {
        (Marker::Star, palette::BLACK)
    }
}

/// Each gain's closed-loop poles on the validation model(s) (the least-squares model of each
/// validation part; without validation, the 2-step model: least squares on the fitted data, the
/// bootstrap's reference then), for the estimators at the main solve's prefilter order and the
/// recommended one; the main solve's as filled dots; those on or outside the unit circle ringed
/// and labelled.
fn closed_loop_spec(out: &IdentifyOutput) -> Chart {
    let recommended = out.recommendation.label.as_deref();
    let validated = out.validation.is_some();
    let mut solves = Vec::new();
    let mut models = 0;
    for e in out.estimators.iter().filter(|e| e.prefilter_order == out.prefilter_order || Some(e.label.as_str()) == recommended) {
        let loops: Vec<&crate::identify::ModelLoop> = if validated {
            e.validation.iter().flat_map(|v| v.closed_loops.iter()).filter(|l| l.model.starts_with("the validation model")).collect()
        } else {
            e.cross_check.iter().filter(|l| l.model.starts_with("the 2-step model")).collect()
        };
        if loops.is_empty() {
            continue;
        }
        models = models.max(loops.len());
        let (marker, color) = loop_style(out, e);
        let mut label = e.label.clone();
        if e.selected {
            label.push_str(" (main)");
        }
        if Some(e.label.as_str()) == recommended {
            label.push_str(" (recommended)");
        }
        solves.push(PoleSetSpec { label, poles: loops.iter().flat_map(|l| l.closed_loop.poles.iter().copied()).collect(), selected: e.selected, marker, color: rgb(color), closed_loop: true });
    }
    let on = match (&out.validation, models) {
        (Some(v), k) if k > 1 => format!("the validation models of the {} folds", v.folds.max(k)),
        (Some(_), _) => "the validation model".to_string(),
        (None, _) => "the least-squares model of the fitted data (no validation data)".to_string(),
    };
    Chart::PoleMap(PoleMapSpec { title: format!("Each gain's closed loop eig(A + BF) on {on}"), desired: out.target_poles.clone(), solves, clouds: Vec::new(), zoom: false })
}

/// The bootstrap's closed-loop poles of every estimator that has them.
fn cloud_specs(out: &IdentifyOutput) -> Vec<CloudSpec> {
    let Some(b) = &out.bootstrap else { return Vec::new() };
    b.estimators
        .iter()
        .filter(|s| !s.poles.is_empty())
        .filter_map(|s| {
            let e = out.estimators.iter().find(|e| e.label == s.label)?;
            let (marker, color) = loop_style(out, e);
            Some(CloudSpec {
                label: format!("bootstrap of {}: {} resamples on {}", s.label, s.solved.min(crate::bootstrap::CLOUD_RESAMPLES), b.reference),
                points: s.poles.clone(),
                marker,
                color: rgb(color),
            })
        })
        .collect()
}
