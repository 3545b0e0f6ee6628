//! Sweeps: the metrics of LS, TLS, TLS+PF and the two-step baseline over many seeds as one
//! setting moves — the prefilter order M (Sec. 3 of \[SY17\] chooses M = 6; the sweep shows where
//! the median error is smallest) or a factor on every noise level ("what if the noise doubles").
//! Each point runs the same seeds (excitation and noise seed `j` for run `j`, as Table 2 does).

use serde::{Deserialize, Serialize};

use super::seeds::check_seeds;
use super::montecarlo::{seeds_of, Outcomes, SubsystemSummary, Tally, Vary};
use super::parallel::{map_chunks, thread_count};
use crate::config::Config;
use crate::error::{Error, Num, Result};
use crate::experiment::SolveId;
use crate::prefilter::order_fits;
use crate::solver::Method;

/// What a sweep moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum SweepAxis {
    /// The prefilter order M (`solver.prefilter.order`).
    PrefilterOrder,
    /// The factor on every noise level (`experiment.noiseScale`).
    NoiseScale,
}

/// The curves every sweep point reports, in order; an estimator beyond the paper (BC-LS, Mixed,
/// W-TLS) selected in the configuration adds its own curve after them. For the prefilter
/// sweep, TLS+PF and 2-step+PF at M = 1 are TLS and 2-step (no prefilter).
pub const CURVES: [&str; 5] = ["LS", "TLS", "TLS+PF", "2-step", "2-step+PF"];

/// One curve at one sweep point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct CurvePoint {
    /// One of [`CURVES`], or the selected estimator's label.
    pub label: String,
    /// The solve it is at this point.
    pub id: SolveId,
    /// Quantiles per subsystem (no pole clouds).
    pub subsystems: Vec<SubsystemSummary>,
}

/// One value of the swept setting.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct SweepPoint {
    /// The setting's value (M, or the noise factor).
    pub value: f64,
    /// The curves at this value.
    pub curves: Vec<CurvePoint>,
    /// Seeds whose whole run failed here.
    pub failed_runs: usize,
}

/// A sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct SweepResult {
    /// What moved.
    pub axis: SweepAxis,
    /// Seeds per point.
    pub seeds: usize,
    /// The configuration's own value of the setting (marked in the figure).
    pub current: f64,
    /// The setting the sweep ran at, beside what it moves: the noise factor of a prefilter
    /// sweep, the prefilter order M of a noise sweep's +PF curves (the configured order, also
    /// when the selected solve's prefilter is off).
    #[serde(default)]
    pub at: f64,
    /// The points, in order of value.
    pub points: Vec<SweepPoint>,
    /// The prefilter order with the smallest median δλ(Ad1) of TLS+PF (a prefilter sweep only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub best: Option<f64>,
}

impl SweepResult {
    /// The curves' labels, in order.
    pub fn labels(&self) -> Vec<&str> {
        let mut out: Vec<&str> = Vec::new();
        for c in self.points.iter().flat_map(|p| &p.curves) {
            if !out.contains(&c.label.as_str()) {
                out.push(&c.label);
            }
        }
        out
    }

    /// Quantiles of metric `k` of subsystem `sub` of curve `label` at every point (`None` where
    /// it failed for every seed).
    pub fn curve(&self, label: &str, sub: usize, k: usize) -> Vec<Option<crate::stats::Quantiles>> {
        self.points
            .iter()
            .map(|p| p.curves.iter().find(|c| c.label == label).and_then(|c| c.subsystems.get(sub)).and_then(|s| s.metrics.get(k).copied().flatten()))
            .collect()
    }
}

/// The solve each curve is at a point of the sweep, with the curve's label.
fn curve_ids(axis: SweepAxis, value: f64, config: &Config) -> Vec<(String, SolveId)> {
    let (m, m_selected) = match axis {
        SweepAxis::PrefilterOrder => (value as usize, value as usize),
        SweepAxis::NoiseScale => (config.solver.prefilter.order, config.solver.prefilter.selected_order()),
    };
    let id = |method, prefilter_order| SolveId { method, prefilter_order };
    let ids = [id(Method::Ls, 1), id(Method::Tls, 1), id(Method::Tls, m), id(Method::TwoStep, 1), id(Method::TwoStep, m)];
    let mut out: Vec<(String, SolveId)> = CURVES.iter().map(|l| (*l).to_string()).zip(ids).collect();
    let method = config.solver.method;
    if !matches!(method, Method::Ls | Method::Tls | Method::TwoStep) {
        // the prefilter sweep turns the prefilter on at every M (M = 1: none), like TLS+PF
        let pf = matches!(axis, SweepAxis::PrefilterOrder) || m_selected > 1;
        out.push((if pf { format!("{}+PF", method.label()) } else { method.label().to_string() }, id(method, m_selected)));
    }
    out
}

fn with_value(config: &Config, axis: SweepAxis, value: f64) -> Config {
    let mut c = config.clone();
    match axis {
        SweepAxis::PrefilterOrder => {
            c.solver.prefilter.order = value as usize;
            c.solver.prefilter.enabled = true;
        }
        SweepAxis::NoiseScale => c.experiment.noise_scale = value,
    }
    c
}

/// The records of seeds `range` of a sweep of `config` along `axis` over `values`: one
/// [`Outcomes`] per value. One Lab serves the chunk, and the values vary inside each seed, so
/// the seed's simulation stays cached across them (and, for the prefilter sweep, its order-1
/// factorisation). The page's workers call this on their share of the seeds.
///
/// # Errors
/// A validation error of `config` at one of the values.
pub fn sweep_chunk(config: &Config, axis: SweepAxis, values: &[f64], range: std::ops::Range<usize>) -> Result<Vec<Outcomes>> {
    let configs: Vec<Config> = values.iter().map(|&x| with_value(config, axis, x)).collect();
    let mut per_value: Vec<Outcomes> = configs.iter().map(|c| c.validate().map(|v| Outcomes::new(&v))).collect::<Result<_>>()?;
    let mut lab = crate::experiment::Lab::metrics_only();
    for j in range {
        let s = seeds_of(config.experiment.seeds, Vary::Both, j);
        for (o, c) in per_value.iter_mut().zip(&configs) {
            o.record(&mut lab, c, s, j);
        }
    }
    Ok(per_value)
}

/// The [`SweepResult`] of the tallies `outcomes` (one per value, [`Tally`]: all seeds or those
/// that have arrived; a sweep draws no pole cloud, so they need keep no poles).
///
/// # Errors
/// [`Error::Invalid`] when the tallies do not match the values.
pub fn sweep_summary<O: std::borrow::Borrow<Tally>>(config: &Config, axis: SweepAxis, values: &[f64], outcomes: &[O]) -> Result<SweepResult> {
    if outcomes.len() != values.len() {
        return Err(Error::invalid("outcomes", format!("one record per value is needed ({} values, {} records)", values.len(), outcomes.len())));
    }
    let mut points = Vec::new();
    for (o, &x) in outcomes.iter().zip(values) {
        let o = o.borrow();
        let summaries = o.summaries();
        let curves = curve_ids(axis, x, config)
            .into_iter()
            .filter_map(|(label, id)| {
                let s = summaries.iter().find(|s| s.id == id)?;
                let subsystems = s.subsystems.iter().map(|sub| SubsystemSummary { cloud: Vec::new(), ..sub.clone() }).collect();
                Some(CurvePoint { label, id, subsystems })
            })
            .collect();
        points.push(SweepPoint { value: x, curves, failed_runs: o.failed_runs().len() });
    }
    let current = match axis {
        SweepAxis::PrefilterOrder => config.solver.prefilter.order as f64,
        SweepAxis::NoiseScale => config.experiment.noise_scale,
    };
    let seeds = outcomes.first().map(|o| o.borrow().seeds()).unwrap_or(0);
    let at = match axis {
        SweepAxis::PrefilterOrder => config.experiment.noise_scale,
        // The +PF curves run at the configured order whether or not the selected solve uses it.
        SweepAxis::NoiseScale => config.solver.prefilter.order as f64,
    };
    let mut result = SweepResult { axis, seeds, current, at, points, best: None };
    // The best prefilter order; along the noise level the smallest is trivially best, not marked.
    if axis == SweepAxis::PrefilterOrder {
        let medians: Vec<(f64, f64)> = result.curve("TLS+PF", 0, 0).iter().zip(values).filter_map(|(q, x)| q.map(|q| (*x, q.median))).collect();
        result.best = medians.iter().min_by(|a, b| a.1.total_cmp(&b.1)).map(|p| p.0);
    }
    Ok(result)
}

fn sweep(config: &Config, axis: SweepAxis, values: Vec<f64>, seeds: usize, threads: Option<usize>) -> Result<SweepResult> {
    check_seeds(seeds)?;
    let threads = thread_count(threads)?;
    for &x in &values {
        with_value(config, axis, x).validate()?;
    }
    let parts = map_chunks(seeds, threads, |range| sweep_chunk(config, axis, &values, range))?;
    let mut merged: Vec<Option<Tally>> = vec![None; values.len()];
    for part in parts {
        for (slot, o) in merged.iter_mut().zip(&part) {
            slot.get_or_insert_with(|| Tally::empty(o, 0)).add(o)?;
        }
    }
    let merged: Vec<Tally> = merged.into_iter().map(|o| o.ok_or_else(|| Error::Internal("a sweep point has no seeds".into()))).collect::<Result<_>>()?;
    sweep_summary(config, axis, &values, &merged)
}

/// Most factors of one noise sweep ([`noise_values`]).
pub const MAX_NOISE_STEPS: usize = 100;

/// The values of a noise sweep: `steps` factors spaced logarithmically from `low` to `high`.
///
/// # Errors
/// [`Error::Invalid`] naming `sweep.noiseScale` for a bad range or step count.
pub fn noise_values(low: f64, high: f64, steps: usize) -> Result<Vec<f64>> {
    if !(low.is_finite() && high.is_finite() && low > 0.0 && high >= low && high <= 1e6) {
        return Err(Error::invalid("sweep.noiseScale", format!("must be LOW..HIGH with 0 < LOW ≤ HIGH ≤ 1e6 (got {}..{})", Num(low), Num(high))));
    }
    if !(1..=MAX_NOISE_STEPS).contains(&steps) || (steps == 1 && high > low) {
        return Err(Error::invalid("sweep.noiseScale", format!("needs between 2 and {MAX_NOISE_STEPS} steps for a range (got {steps})")));
    }
    Ok(if steps == 1 { vec![low] } else { (0..steps).map(|i| low * (high / low).powf(i as f64 / (steps - 1) as f64)).collect() })
}

/// The prefilter-order sweep `from ..= to` over `seeds` seeds of `config`.
///
/// # Errors
/// [`Error::Invalid`] naming `sweep.prefilterOrder` for an empty or out-of-range range; as
/// [`super::montecarlo`] for the seeds and threads.
pub fn sweep_prefilter(config: &Config, from: usize, to: usize, seeds: usize, threads: Option<usize>) -> Result<SweepResult> {
    let length = config.experiment.window.length;
    if !(order_fits(from, length) && order_fits(to, length) && from <= to) {
        return Err(Error::invalid("sweep.prefilterOrder", format!("must be FROM..TO with 1 ≤ FROM ≤ TO ≤ {length} (got {from}..{to})")));
    }
    sweep(config, SweepAxis::PrefilterOrder, (from..=to).map(|m| m as f64).collect(), seeds, threads)
}

/// The noise-factor sweep: `steps` factors spaced logarithmically from `low` to `high`, over
/// `seeds` seeds of `config`.
///
/// # Errors
/// [`Error::Invalid`] naming `sweep.noiseScale` for a bad range or step count.
pub fn sweep_noise(config: &Config, low: f64, high: f64, steps: usize, seeds: usize, threads: Option<usize>) -> Result<SweepResult> {
    sweep(config, SweepAxis::NoiseScale, noise_values(low, high, steps)?, seeds, threads)
}
