//! `ddpp compare`: every estimator on the robot experiment over many seeds.
//!
//! For each seed the experiment is recorded once ([`Lab::record`]; varying only the noise reuses
//! the simulation) and both subsystems are solved by every method of [`METHODS`] — LS, TLS,
//! BC-LS, mixed LS–TLS, W-TLS, IV and the two-step baseline ([`crate::estimators::Suite`]) — without the prefilter and with the
//! configuration's order M (when M > 1), with the configuration's noise levels for the
//! noise-aware estimators. The Table 2 metrics of each solve go into a flat [`Outcomes`] record,
//! summarised by the same code as the Monte Carlo study ([`summarize`]), so the quantiles do not
//! depend on the number of threads.

use std::ops::Range;

use serde::{Deserialize, Serialize};

use super::seeds::check_seeds;
use super::montecarlo::{seeds_of, summarize, Outcomes, SolveSummary, Vary};
use super::parallel::{map_chunks, thread_count};
use crate::config::{Config, ValidConfig};
use crate::error::{Error, Result};
use crate::estimators::{every_solve, OrderData, Suite};
use crate::experiment::{models, window_data, Lab, SolveId};
use crate::metrics::metrics_and_poles;
use crate::records::{RecordWindow, RowData, DEFAULT_INSTRUMENT_LAG};
use crate::robot::SUBSYSTEM_STATES;
use crate::solver::METHODS;

/// The solves compared, in order: every method without the prefilter, then (M > 1) every method
/// with it.
pub fn compared_solves(v: &ValidConfig) -> Vec<(SolveId, String)> {
    every_solve(&METHODS, &compared_orders(v)).into_iter().map(|id| (id, id.label())).collect()
}

/// The prefilter orders compared: 1, and the configuration's M when it is above 1.
fn compared_orders(v: &ValidConfig) -> Vec<usize> {
    let order = v.config.solver.prefilter.order;
    if order > 1 {
        vec![1, order]
    } else {
        vec![1]
    }
}

/// Runs the seeds `range` of `config` (varying `vary`) through every compared solve.
///
/// # Errors
/// A validation error of `config` or of its target. A seed whose run fails is recorded (NaN and
/// a reason).
pub fn compare_seeds(config: &Config, vary: Vary, range: Range<usize>) -> Result<Outcomes> {
    let v = config.validate()?;
    let m = models(&v)?;
    let (solves, labels): (Vec<SolveId>, Vec<String>) = compared_solves(&v).into_iter().unzip();
    let pole_counts = [v.poles[0].len(), v.poles[1].len()];
    let mut out = Outcomes { solves, labels, pole_counts, indices: Vec::new(), failed_runs: Vec::new(), data: Vec::new() };
    let width = out.record_width();
    let per_solve = 2 * (pole_counts[0] + pole_counts[1]);
    let window = config.experiment.window.clone();
    let orders = compared_orders(&v);
    let mut lab = Lab::new();
    for j in range {
        let mut c = config.clone();
        c.experiment.seeds = seeds_of(config.experiment.seeds, vary, j);
        let mut record = vec![f64::NAN; width];
        match lab.record(&c) {
            Ok(rec) => {
                for sub in 0..2 {
                    let (x0, u0) = window_data(&rec.measured, &rec.inputs, sub, window.start, window.length);
                    let (ad, bd) = &m.target[sub];
                    let truth = &m.truth[sub];
                    let sigma: Vec<f64> = SUBSYSTEM_STATES[sub].iter().map(|&i| v.noise_std[i]).collect();
                    // The paper's TLS, unscaled, as in the lab.
                    let suite = Suite { ad, bd, poles: &v.poles[sub], noise_std: Ok(&sigma), mixed_std: Ok(&sigma), scaling: None, methods: &METHODS, witness: None };
                    // An order whose window is refused has no rows: its solves fail (and stay NaN).
                    let rows: Vec<RowData> = orders.iter().filter_map(|&o| RecordWindow::new(&x0, &u0, o).ok()).map(|w| RowData::from_window(&w, DEFAULT_INSTRUMENT_LAG)).collect();
                    let data: Vec<OrderData> = rows.iter().map(|rows| OrderData { rows, informativity: None }).collect();
                    let solved = suite.solve_ids(&data, window.length, &out.solves, None);
                    for (si, s) in solved.iter().enumerate() {
                        let Ok(sol) = &s.result else { continue };
                        let Ok((met, poles)) = metrics_and_poles(&truth.a, &truth.b, &sol.f, &sol.a, &sol.b, &v.poles[sub], v.config.sampling_period) else { continue };
                        for (k, x) in [met.pole_error, met.a_error, met.b_error, met.model_pole_error, met.impulse_error].into_iter().enumerate() {
                            record[si * 10 + sub * 5 + k] = x;
                        }
                        let start = out.solves.len() * 10 + si * per_solve + if sub == 0 { 0 } else { 2 * pole_counts[0] };
                        for (p, z) in poles.closed_loop.iter().take(pole_counts[sub]).enumerate() {
                            record[start + 2 * p] = z.re;
                            record[start + 2 * p + 1] = z.im;
                        }
                    }
                }
            }
            Err(e) => out.failed_runs.push((j, e.to_string())),
        }
        out.indices.push(j);
        out.data.extend(record);
    }
    Ok(out)
}

/// The comparison of every estimator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct CompareResult {
    /// Number of seeds.
    pub seeds: usize,
    /// Which seed varied.
    pub vary: Vary,
    /// The prefilter order of the `+PF` solves.
    pub prefilter_order: usize,
    /// Per solve and subsystem: quantiles of each metric (no pole clouds).
    pub solves: Vec<SolveSummary>,
    /// Seeds whose run failed entirely.
    pub failed_runs: Vec<(usize, String)>,
}

/// Compares every estimator over `seeds` seeds of `config` (varying `vary`), on `threads`
/// threads (every core when `None`; the numbers do not depend on it).
///
/// # Errors
/// [`Error::Invalid`] for a bad seed or thread count; a validation error of `config`.
pub fn compare(config: &Config, seeds: usize, vary: Vary, threads: Option<usize>) -> Result<CompareResult> {
    check_seeds(seeds)?;
    let v = config.validate()?;
    let threads = thread_count(threads)?;
    let parts = map_chunks(seeds, threads, |r| compare_seeds(config, vary, r))?;
    let mut it = parts.into_iter();
    let mut all = it.next().ok_or_else(|| Error::Internal("no chunk".into()))?;
    for p in it {
        all.merge(p)?;
    }
    let mut solves = summarize(&all);
    for s in &mut solves {
        for sub in &mut s.subsystems {
            sub.cloud.clear();
        }
    }
    Ok(CompareResult { seeds: all.indices.len(), vary, prefilter_order: v.config.solver.prefilter.order, solves, failed_runs: all.failed_runs })
}
