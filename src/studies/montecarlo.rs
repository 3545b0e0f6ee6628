//! Monte Carlo over seeds: the current configuration run for K seeds (varying the noise seed,
//! the excitation seed, or both), every solve's metrics and achieved poles recorded per seed,
//! then summarised as quantiles. The paper reports one realisation of unknown seed; these are
//! the distributions behind it.
//!
//! The per-seed record is flat ([`Outcomes`]) so that the page's Web Workers can send chunks of
//! seeds back as `Float64Array`s and the page summarises them with the same code as the CLI
//! ([`summarize`]): the same seeds give the same medians everywhere.

use std::ops::Range;

use serde::{Deserialize, Serialize};

use super::parallel::{map_chunks, thread_count};
use crate::config::{Config, Seeds};
use crate::error::{Error, Result};
use crate::experiment::{Lab, SolveId};

pub use super::seeds::{check_seeds, MAX_SEEDS};
/// At most this many seeds contribute their poles to a cloud (the quantiles use every seed).
pub const CLOUD_SEEDS: usize = 2_000;
/// Metric keys of one subsystem, in record order.
pub const METRIC_KEYS: [&str; 5] = ["poleError", "aError", "bError", "modelPoleError", "impulseError"];

/// Which seed a Monte Carlo run varies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Vary {
    /// The noise seed (the simulation is reused: feedback from the true state).
    #[default]
    Noise,
    /// The excitation seed (each run re-simulates).
    Excitation,
    /// Both.
    Both,
}

impl Vary {
    /// Parses `noise`, `excitation` or `both`.
    ///
    /// # Errors
    /// [`Error::Invalid`] naming `field`.
    pub fn parse(text: &str, field: &str) -> Result<Vary> {
        match text {
            "noise" => Ok(Vary::Noise),
            "excitation" => Ok(Vary::Excitation),
            "both" => Ok(Vary::Both),
            other => Err(Error::invalid(field, format!("must be noise, excitation or both (got \"{other}\")"))),
        }
    }
}

/// The seeds of run `j` (0-based): the varied seed(s) take the value `j`, the other keeps the
/// configuration's.
pub fn seeds_of(base: Seeds, vary: Vary, j: usize) -> Seeds {
    let j = u32::try_from(j).unwrap_or(u32::MAX);
    match vary {
        Vary::Noise => Seeds { excitation: base.excitation, noise: j },
        Vary::Excitation => Seeds { excitation: j, noise: base.noise },
        Vary::Both => Seeds { excitation: j, noise: j },
    }
}

/// What many seeds of one configuration gave, flat: per seed a record of
/// [`Outcomes::record_width`] numbers: for each solve, each subsystem, the five metrics
/// ([`METRIC_KEYS`]; NaN when that solve failed), then for each solve and subsystem the
/// achieved closed-loop poles as `re, im` pairs (NaN when it failed).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Outcomes {
    /// The solves, in record order.
    pub solves: Vec<SolveId>,
    /// Their labels (`LS`, `TLS+PF`, `2-step`, …).
    pub labels: Vec<String>,
    /// Poles per subsystem (4 and 2).
    pub pole_counts: [usize; 2],
    /// The seed indices, in order.
    pub indices: Vec<usize>,
    /// Indices of seeds whose whole run failed (e.g. the robot fell), with the reason.
    pub failed_runs: Vec<(usize, String)>,
    /// `indices.len() × record_width()` numbers.
    pub data: Vec<f64>,
}

impl Outcomes {
    /// Numbers per seed.
    pub fn record_width(&self) -> usize {
        self.solves.len() * (10 + 2 * (self.pole_counts[0] + self.pole_counts[1]))
    }

    /// Metric `k` of subsystem `sub` of solve `solve`, for the seed at position `row`.
    pub fn metric(&self, row: usize, solve: usize, sub: usize, k: usize) -> f64 {
        self.data.get(row * self.record_width() + solve * 10 + sub * 5 + k).copied().unwrap_or(f64::NAN)
    }

    /// The achieved poles of subsystem `sub` of solve `solve` for the seed at position `row`.
    pub fn poles(&self, row: usize, solve: usize, sub: usize) -> Vec<[f64; 2]> {
        let per_solve = 2 * (self.pole_counts[0] + self.pole_counts[1]);
        let start = row * self.record_width() + self.solves.len() * 10 + solve * per_solve + if sub == 0 { 0 } else { 2 * self.pole_counts[0] };
        let count = self.pole_counts.get(sub).copied().unwrap_or(0);
        (0..count).filter_map(|p| Some([*self.data.get(start + 2 * p)?, *self.data.get(start + 2 * p + 1)?])).collect()
    }

    /// Appends another chunk of the same study.
    ///
    /// # Errors
    /// [`Error::Invalid`] when the chunks come from different solves or shapes.
    pub fn merge(&mut self, other: Outcomes) -> Result<()> {
        if other.solves != self.solves || other.pole_counts != self.pole_counts || other.data.len() != other.indices.len() * other.record_width() {
            return Err(Error::invalid("outcomes", "chunks of different studies cannot be merged"));
        }
        self.indices.extend(other.indices);
        self.failed_runs.extend(other.failed_runs);
        self.data.extend(other.data);
        Ok(())
    }
}

impl Outcomes {
    /// An empty record for the solves of the validated configuration `v`.
    pub fn new(v: &crate::config::ValidConfig) -> Outcomes {
        let (solves, labels): (Vec<SolveId>, Vec<String>) = crate::experiment::solve_ids(v).into_iter().unzip();
        Outcomes { solves, labels, pole_counts: [v.poles[0].len(), v.poles[1].len()], indices: Vec::new(), failed_runs: Vec::new(), data: Vec::new() }
    }

    /// Runs `config` with `seeds` on `lab` and appends its record as seed index `j` (a run that
    /// fails is recorded as NaN with its reason).
    pub fn record(&mut self, lab: &mut Lab, config: &Config, seeds: Seeds, j: usize) {
        let mut c = config.clone();
        c.experiment.seeds = seeds;
        let width = self.record_width();
        let pole_counts = self.pole_counts;
        let mut record = vec![f64::NAN; width];
        match lab.analyse(&c) {
            Ok(a) => {
                for (si, id) in self.solves.iter().enumerate() {
                    for sub in 0..2 {
                        let Some(outcome) = a.subsystems.get(sub).and_then(|s| s.solve(*id)).and_then(|r| r.outcome.as_ref()) else { continue };
                        let m = outcome.metrics;
                        for (k, x) in [m.pole_error, m.a_error, m.b_error, m.model_pole_error, m.impulse_error].into_iter().enumerate() {
                            record[si * 10 + sub * 5 + k] = x;
                        }
                        let per_solve = 2 * (pole_counts[0] + pole_counts[1]);
                        let start = self.solves.len() * 10 + si * per_solve + if sub == 0 { 0 } else { 2 * pole_counts[0] };
                        for (p, z) in outcome.closed_loop_poles.iter().take(pole_counts[sub]).enumerate() {
                            record[start + 2 * p] = z[0];
                            record[start + 2 * p + 1] = z[1];
                        }
                    }
                }
            }
            Err(e) => self.failed_runs.push((j, e.to_string())),
        }
        self.indices.push(j);
        self.data.extend(record);
    }
}

/// Runs the seeds `range` of `config` (varying `vary`) on one [`Lab`], so that what does not
/// change between seeds is reused (the simulation, for noise-only runs).
///
/// # Errors
/// A validation error of `config`. A seed whose run fails is recorded (NaN and a reason), not
/// an error.
pub fn run_seeds(config: &Config, vary: Vary, range: Range<usize>) -> Result<Outcomes> {
    let v = config.validate()?;
    let mut lab = Lab::metrics_only();
    let mut out = Outcomes::new(&v);
    for j in range {
        out.record(&mut lab, config, seeds_of(config.experiment.seeds, vary, j), j);
    }
    Ok(out)
}

pub use crate::stats::Quantiles;

/// One subsystem of one solve over the seeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct SubsystemSummary {
    /// Quantiles of each metric of [`METRIC_KEYS`] (absent when every seed failed).
    pub metrics: Vec<Option<Quantiles>>,
    /// Seeds whose solve failed for this subsystem.
    pub failures: usize,
    /// The achieved poles `eig(A + BF̂)` of the first [`CLOUD_SEEDS`] seeds.
    pub cloud: Vec<[f64; 2]>,
    /// Seeds whose gain gives this subsystem an unstable closed loop (an achieved pole with
    /// |z| ≥ 1), among those whose solve succeeded.
    #[serde(default)]
    pub unstable: usize,
}

/// One solve over the seeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct SolveSummary {
    /// `LS`, `TLS+PF`, `2-step`, …
    pub label: String,
    /// Method and prefilter order.
    pub id: SolveId,
    /// Subsystems 1 and 2.
    pub subsystems: Vec<SubsystemSummary>,
}

/// What the summaries need of many seeds, taken in as the records arrive ([`Tally::add`]), so
/// that a long study does not keep every record: each seed's five metrics per solve and
/// subsystem (the quantiles stay exact: the same as over the whole record), the achieved poles of
/// the first `cloud_seeds` seeds only (the cloud's), and per solve and subsystem the seeds whose
/// closed loop is unstable, counted on arrival. Ten numbers per solve and seed instead of an
/// [`Outcomes`] record's 22.
#[derive(Debug, Clone, PartialEq)]
pub struct Tally {
    /// The solves, in record order.
    solves: Vec<SolveId>,
    /// Their labels.
    labels: Vec<String>,
    /// Poles per subsystem.
    pole_counts: [usize; 2],
    /// Seeds whose whole run failed, with the reason.
    failed_runs: Vec<(usize, String)>,
    /// Seeds whose poles are kept.
    cloud_seeds: usize,
    /// Seeds taken in.
    seeds: usize,
    /// Per seed, per solve and subsystem, the five metrics.
    metrics: Rows,
    /// The poles of the first `cloud_seeds` seeds, as in a record.
    poles: Rows,
    /// Per solve and subsystem, the seeds with an unstable closed loop.
    unstable: Vec<usize>,
}

impl Tally {
    /// An empty tally for records shaped like `like`, keeping the poles of `cloud_seeds` seeds.
    pub fn empty(like: &Outcomes, cloud_seeds: usize) -> Tally {
        let n = like.solves.len();
        let metrics = Rows { width: 10 * n, blocks: Vec::new() };
        let poles = Rows { width: like.record_width() - 10 * n, blocks: Vec::new() };
        Tally { solves: like.solves.clone(), labels: like.labels.clone(), pole_counts: like.pole_counts, failed_runs: Vec::new(), cloud_seeds, seeds: 0, metrics, poles, unstable: vec![0; 2 * n] }
    }

    /// The tally of a whole record, with the poles of the first [`CLOUD_SEEDS`] seeds.
    pub fn of(o: &Outcomes) -> Tally {
        let mut t = Tally::empty(o, CLOUD_SEEDS);
        t.take(o);
        t
    }

    /// Takes in the next seeds of the study.
    ///
    /// # Errors
    /// [`Error::Invalid`] when the record comes from other solves or shapes.
    pub fn add(&mut self, o: &Outcomes) -> Result<()> {
        if o.solves != self.solves || o.pole_counts != self.pole_counts || o.data.len() != o.indices.len() * o.record_width() {
            return Err(Error::invalid("outcomes", "chunks of different studies cannot be merged"));
        }
        self.take(o);
        Ok(())
    }

    fn take(&mut self, o: &Outcomes) {
        let n = self.solves.len();
        let width = o.record_width();
        for row in 0..o.indices.len() {
            let at = |i: usize| o.data.get(row * width + i).copied().unwrap_or(f64::NAN);
            self.metrics.push((0..10 * n).map(at));
            if self.seeds < self.cloud_seeds {
                self.poles.push((10 * n..width).map(at));
            }
            for (i, count) in self.unstable.iter_mut().enumerate() {
                let p = o.poles(row, i / 2, i % 2);
                if !p.is_empty() && p.iter().all(|z| z[0].is_finite() && z[1].is_finite()) && p.iter().any(|z| z[0].hypot(z[1]) >= 1.0) {
                    *count += 1;
                }
            }
            self.seeds += 1;
        }
        self.failed_runs.extend(o.failed_runs.iter().cloned());
    }

    /// Seeds taken in.
    pub fn seeds(&self) -> usize {
        self.seeds
    }

    /// The solves, in record order.
    pub fn solves(&self) -> &[SolveId] {
        &self.solves
    }

    /// The solves' labels (`LS`, `TLS+PF`, `2-step`, …).
    pub fn labels(&self) -> &[String] {
        &self.labels
    }

    /// Seeds whose whole run failed, with the reason.
    pub fn failed_runs(&self) -> &[(usize, String)] {
        &self.failed_runs
    }

    /// Metric `k` of subsystem `sub` of solve `solve` for the seed at position `row`.
    pub fn metric(&self, row: usize, solve: usize, sub: usize, k: usize) -> f64 {
        self.metrics.get(row, solve * 10 + sub * 5 + k)
    }

    /// The kept poles of subsystem `sub` of solve `solve` for the seed at position `row` (none
    /// beyond the first `cloud_seeds`).
    fn poles(&self, row: usize, solve: usize, sub: usize) -> Vec<[f64; 2]> {
        let per_solve = 2 * (self.pole_counts[0] + self.pole_counts[1]);
        let start = solve * per_solve + if sub == 0 { 0 } else { 2 * self.pole_counts[0] };
        let count = self.pole_counts.get(sub).copied().unwrap_or(0);
        (0..count).map(|p| [self.poles.get(row, start + 2 * p), self.poles.get(row, start + 2 * p + 1)]).collect()
    }

    /// Per solve and subsystem, the quantiles of every metric and the pole cloud.
    pub fn summaries(&self) -> Vec<SolveSummary> {
        let rows = self.seeds;
        let kept = rows.min(self.cloud_seeds);
        (0..self.solves.len())
            .map(|si| {
                let subsystems = (0..2)
                    .map(|sub| {
                        let mut failures = 0;
                        let metrics = (0..5)
                            .map(|k| {
                                let mut v: Vec<f64> = (0..rows).map(|r| self.metric(r, si, sub, k)).collect();
                                if k == 0 {
                                    failures = v.iter().filter(|x| !x.is_finite()).count();
                                }
                                Quantiles::of(&mut v)
                            })
                            .collect();
                        let cloud = (0..kept).flat_map(|r| self.poles(r, si, sub)).filter(|z| z[0].is_finite() && z[1].is_finite()).collect();
                        let unstable = self.unstable.get(2 * si + sub).copied().unwrap_or(0);
                        SubsystemSummary { metrics, failures, cloud, unstable }
                    })
                    .collect();
                SolveSummary { label: self.labels.get(si).cloned().unwrap_or_default(), id: self.solves[si], subsystems }
            })
            .collect()
    }
}

/// Rows of a tally's numbers in blocks of [`Rows::BLOCK`] rows: the blocks grow without moving
/// what is kept (a doubling vector would hold up to twice the numbers, and both copies while it
/// moves, in a memory that never shrinks).
#[derive(Debug, Clone, PartialEq)]
struct Rows {
    /// Numbers per row.
    width: usize,
    blocks: Vec<Vec<f64>>,
}

impl Rows {
    const BLOCK: usize = 256;

    fn push(&mut self, row: impl Iterator<Item = f64>) {
        let size = Rows::BLOCK * self.width;
        match self.blocks.last_mut() {
            Some(b) if b.len() < size || size == 0 => b.extend(row),
            _ => {
                let mut b = Vec::with_capacity(size);
                b.extend(row);
                self.blocks.push(b);
            }
        }
    }

    /// Number `i` of row `row` (NaN beyond the rows or past the row's width: never a number of
    /// the next row).
    fn get(&self, row: usize, i: usize) -> f64 {
        if i >= self.width {
            return f64::NAN;
        }
        self.blocks.get(row / Rows::BLOCK).and_then(|b| b.get((row % Rows::BLOCK) * self.width + i)).copied().unwrap_or(f64::NAN)
    }
}

/// The summary of [`Outcomes`]: per solve and subsystem, the quantiles of every metric and the
/// pole cloud (of the first [`CLOUD_SEEDS`] seeds); see [`Tally::summaries`].
pub fn summarize(o: &Outcomes) -> Vec<SolveSummary> {
    Tally::of(o).summaries()
}

/// A Monte Carlo study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct MonteCarloResult {
    /// Number of seeds.
    pub seeds: usize,
    /// Which seed varied.
    pub vary: Vary,
    /// The desired poles per subsystem (`[re, im]`).
    pub desired_poles: Vec<Vec<[f64; 2]>>,
    /// Per solve: quantiles and pole clouds.
    pub solves: Vec<SolveSummary>,
    /// Seeds whose whole run failed, with the reason.
    pub failed_runs: Vec<(usize, String)>,
    /// Where a value Table 2 prints lies outside the seeds' range or their 10–90 % band (only
    /// for the paper's setting, [`super::table2::is_paper_setting`]), in words.
    #[serde(default)]
    pub paper_notes: Vec<PaperNote>,
    /// Per solve and subsystem with any: how many seeds give an unstable closed loop, in words.
    #[serde(default)]
    pub stability_notes: Vec<String>,
}

/// Where a printed value of Table 2 lies against the values of the seeds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum PaperPosition {
    /// Below the smallest value of every seed.
    BelowAll,
    /// Above the largest.
    AboveAll,
    /// Within the range, but below the 10th percentile.
    BelowBand,
    /// Within the range, but above the 90th percentile.
    AboveBand,
}

/// A printed value of Table 2 that the seeds do not bear out (see [`paper_notes`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct PaperNote {
    /// The solve (`LS`, `TLS`, `TLS+PF`).
    pub solve: String,
    /// Subsystem, 1 or 2.
    pub subsystem: usize,
    /// Metric key ([`METRIC_KEYS`]).
    pub metric: String,
    /// Table 2's column (`b`, `c`, `d`).
    pub column: String,
    /// The printed value.
    pub paper: f64,
    /// Where it lies.
    pub position: PaperPosition,
    /// Seeds whose solve succeeded.
    pub seeds: usize,
    /// How many of them lie beyond the printed value on its side (fewer for `below…`, more for
    /// `above…`); 0 for `belowAll` and `aboveAll`.
    pub beyond: usize,
    /// The note in words.
    pub text: String,
}

/// Half a unit in the last printed digit of a Table 2 value: the table prints four decimals
/// below 1 and five significant digits above (0.0466, 1.8763, 36.295, 629.67), so a printed
/// value stands for the interval `value ± half_unit`.
pub fn printed_half_unit(value: f64) -> f64 {
    0.5 * 10f64.powi(-(printed_decimals(value) as i32))
}

/// The decimals Table 2 prints a value with: 4 below 10, then one fewer per decade (36.295,
/// 629.67), never fewer than 0.
fn printed_decimals(value: f64) -> usize {
    let magnitude = if value.is_finite() && value.abs() > 0.0 { value.abs().log10().floor().clamp(0.0, 4.0) } else { 0.0 };
    4 - magnitude as usize
}

/// A Table 2 value as the paper prints it (`0.3400`, `36.295`).
pub fn printed(value: f64) -> String {
    format!("{value:.*}", printed_decimals(value))
}

/// The notes of [`MonteCarloResult::paper_notes`]: for each solve Table 2 has a column for
/// ([`super::table2::paper_value`]) and each of its ten metrics, the printed value (as the
/// interval its digits stand for, [`printed_half_unit`]) against the seeds' values: below the
/// smallest or above the largest (the paper's single run is then not reproduced by any seed),
/// or outside the 10–90 % band (a softer note). Empty unless `paper` (the setting is the
/// paper's, [`super::table2::is_paper_setting`]).
pub fn paper_notes(o: &Tally, summaries: &[SolveSummary], paper: bool) -> Vec<PaperNote> {
    let mut out = Vec::new();
    if !paper {
        return out;
    }
    for (si, summary) in summaries.iter().enumerate() {
        let Some(column) = super::table2::paper_column(&summary.label) else { continue };
        for (sub, s) in summary.subsystems.iter().enumerate() {
            for (k, q) in s.metrics.iter().enumerate() {
                let (Some(q), Some(value)) = (q, super::table2::paper_value(&summary.label, sub, k)) else { continue };
                let half = printed_half_unit(value);
                let values: Vec<f64> = (0..o.seeds()).map(|r| o.metric(r, si, sub, k)).filter(|x| x.is_finite()).collect();
                let (position, beyond) = if value + half < q.min {
                    (PaperPosition::BelowAll, 0)
                } else if value - half > q.max {
                    (PaperPosition::AboveAll, 0)
                } else if value + half < q.p10 {
                    (PaperPosition::BelowBand, values.iter().filter(|x| **x < value).count())
                } else if value - half > q.p90 {
                    (PaperPosition::AboveBand, values.iter().filter(|x| **x > value).count())
                } else {
                    continue;
                };
                let metric = metric_name(k, sub);
                let letter = super::table2::COLUMN_LETTERS.get(column).copied().unwrap_or("?");
                let head = format!("The paper prints {} for {}'s {metric} in column ({letter})", printed(value), summary.label);
                let n = q.n;
                let seeds = if n == 1 { "the one seed".to_string() } else { format!("every one of the {n} seeds") };
                let text = match position {
                    PaperPosition::BelowAll => format!(
                        "{head}; {seeds} gives more (smallest {}): the paper's single run is not reproduced by any seed here.",
                        crate::error::Sig(q.min, 3)
                    ),
                    PaperPosition::AboveAll => format!(
                        "{head}; {seeds} gives less (largest {}): the paper's single run is not reproduced by any seed here.",
                        crate::error::Sig(q.max, 3)
                    ),
                    PaperPosition::BelowBand => format!(
                        "{head}; it lies below the 10–90 % band of the {n} seeds ({} … {}): {beyond} of them give less.",
                        crate::error::Sig(q.p10, 3),
                        crate::error::Sig(q.p90, 3)
                    ),
                    PaperPosition::AboveBand => format!(
                        "{head}; it lies above the 10–90 % band of the {n} seeds ({} … {}): {beyond} of them give more.",
                        crate::error::Sig(q.p10, 3),
                        crate::error::Sig(q.p90, 3)
                    ),
                };
                out.push(PaperNote {
                    solve: summary.label.clone(),
                    subsystem: sub + 1,
                    metric: METRIC_KEYS.get(k).copied().unwrap_or("").to_string(),
                    column: letter.to_string(),
                    paper: value,
                    position,
                    seeds: n,
                    beyond,
                    text,
                });
            }
        }
    }
    out
}

/// Metric `k` of subsystem `sub` (0-based) as Table 2 names it: `δλ(Ad1)`, `ΔA1`, … `ΔG2`.
pub fn metric_name(k: usize, sub: usize) -> String {
    let n = sub + 1;
    match k {
        0 => format!("δλ(Ad{n})"),
        1 => format!("ΔA{n}"),
        2 => format!("ΔB{n}"),
        3 => format!("δλ(A{n})"),
        _ => format!("ΔG{n}"),
    }
}

/// The notes of [`MonteCarloResult::stability_notes`]: per solve and subsystem whose gain is
/// unstable for some seeds, how many.
pub fn stability_notes(summaries: &[SolveSummary]) -> Vec<String> {
    let mut out = Vec::new();
    for s in summaries {
        for (sub, x) in s.subsystems.iter().enumerate() {
            let solved = x.metrics.first().copied().flatten().map_or(0, |q| q.n);
            if x.unstable > 0 {
                out.push(format!(
                    "{}'s gain gives subsystem {} of the robot an unstable closed loop (a pole with |z| ≥ 1) for {} of {} seeds.",
                    s.label,
                    sub + 1,
                    x.unstable,
                    solved
                ));
            }
        }
    }
    out
}

/// Runs `seeds` seeds of `config`, varying `vary`, on `threads` threads (every core when
/// `None`; the numbers do not depend on it).
///
/// # Errors
/// [`Error::Invalid`] for 0 or more than [`MAX_SEEDS`] seeds or a bad thread count; a
/// validation error of `config`.
pub fn montecarlo(config: &Config, seeds: usize, vary: Vary, threads: Option<usize>) -> Result<MonteCarloResult> {
    check_seeds(seeds)?;
    config.validate()?;
    let threads = thread_count(threads)?;
    let parts = map_chunks(seeds, threads, |r| run_seeds(config, vary, r))?;
    let first = parts.first().ok_or_else(|| Error::Internal("no chunk".into()))?;
    let mut tally = Tally::empty(first, CLOUD_SEEDS);
    for p in &parts {
        tally.add(p)?;
    }
    montecarlo_result(config, vary, &tally)
}

/// The [`MonteCarloResult`] of the seeds recorded in `outcomes` (a whole record; see
/// [`montecarlo_result`]).
///
/// # Errors
/// A validation error of `config`.
pub fn montecarlo_summary(config: &Config, vary: Vary, outcomes: &Outcomes) -> Result<MonteCarloResult> {
    montecarlo_result(config, vary, &Tally::of(outcomes))
}

/// The [`MonteCarloResult`] of the seeds taken in by `tally` (the page's accumulator takes the
/// workers' records in as they arrive and summarises what has).
///
/// # Errors
/// A validation error of `config`.
pub fn montecarlo_result(config: &Config, vary: Vary, tally: &Tally) -> Result<MonteCarloResult> {
    let v = config.validate()?;
    let solves = tally.summaries();
    Ok(MonteCarloResult {
        seeds: tally.seeds(),
        vary,
        desired_poles: v.poles.iter().map(|p| crate::experiment::pairs(p)).collect(),
        paper_notes: paper_notes(tally, &solves, super::table2::is_paper_setting(config)),
        stability_notes: stability_notes(&solves),
        solves,
        failed_runs: tally.failed_runs.clone(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn rows_read_across_their_blocks_and_never_into_the_next_row() {
        let mut rows = Rows { width: 2, blocks: Vec::new() };
        let n = Rows::BLOCK + 3;
        for r in 0..n {
            rows.push([r as f64, -(r as f64)].into_iter());
        }
        assert_eq!(rows.blocks.len(), 2);
        for r in [0, 1, Rows::BLOCK - 1, Rows::BLOCK, n - 1] {
            assert_eq!((rows.get(r, 0), rows.get(r, 1)), (r as f64, -(r as f64)));
        }
        // past the width is NaN, not the next row's first number; past the rows too
        assert!(rows.get(0, 2).is_nan() && rows.get(Rows::BLOCK - 1, 2).is_nan());
        assert!(rows.get(n, 0).is_nan());
    }
}
