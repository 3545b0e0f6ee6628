//! The whole pipeline: simulate, measure (ideally or as a rig, see [`crate::rig`]), solve LS / TLS / TLS+PF for both
//! subsystems, compute the Table 2 metrics; and [`Lab`], which keeps the stages cached —
//! clean simulation → measurement noise → each solve with its metrics — so that changing only the
//! solver, prefilter, target or poles does not re-simulate, and changing only a noise level does
//! not re-integrate (with feedback from the true state).

use nalgebra::DMatrix;

use super::report::{columns_rows, pairs, Analysis, MatrixPair, Prefiltered, RunDetails, RunResult, SolveId, SolveOutcome, SolveReport, SubsystemResult, Verdict};
use super::simulation::{excitation_signal, simulate_with, standard_noise, FeedbackSignal, Trajectory};
use crate::config::{rows_of, Config, ExcitationConfig, Feedback, MeasurementConfig, MeasurementKind, TargetKind, ValidConfig};
use crate::design::place_multi;
use crate::error::{Error, Result, Sig};
use crate::linalg::eigenvalues;
use crate::metrics::{metrics_given_true_poles, Metrics};
use crate::robot::{discrete_models, LinearModel, SUBSYSTEM_STATES};
use crate::estimators::{label, OrderData, Suite};
use crate::informativity::assess_window;
use crate::prefilter::{excitation_ratio, moving_average};
use crate::records::{RecordWindow, RowData, DEFAULT_INSTRUMENT_LAG};
use crate::solver::{least_squares_window, Method, Solution};

/// The models a run compares against.
#[derive(Debug, Clone)]
pub struct Models {
    /// True discrete linear models (eq. (60), unrounded).
    pub truth: [LinearModel; 2],
    /// Nominal models (eq. (61), inertias divided by the divisor).
    pub nominal: [LinearModel; 2],
    /// Target pairs (Ad, Bd).
    pub target: [(DMatrix<f64>, DMatrix<f64>); 2],
}

/// Builds the true, nominal and target models of a validated configuration.
///
/// # Errors
/// When the nominal design for `target.kind = "nominal"` is impossible.
pub fn models(v: &ValidConfig) -> Result<Models> {
    let c = &v.config;
    let truth = discrete_models(&c.robot, 1.0, c.sampling_period)?;
    let nominal = discrete_models(&c.robot, c.nominal_inertia_divisor, c.sampling_period)?;
    let target = match (c.target.kind, &v.explicit) {
        (TargetKind::Explicit, Some([p1, p2])) => [p1.clone(), p2.clone()],
        (TargetKind::Explicit, None) => return Err(Error::Internal("explicit target not validated".into())),
        (TargetKind::Canonical, _) => [crate::design::canonical_pair(&v.poles[0]), crate::design::canonical_pair(&v.poles[1])],
        (TargetKind::Nominal, _) => {
            let mut out = Vec::new();
            for (nm, poles) in nominal.iter().zip(&v.poles) {
                let f = place_multi(&nm.a, &nm.b, poles).map_err(|e| Error::invalid("target.kind", format!("\"nominal\" failed: {e}")))?;
                out.push((&nm.a + &nm.b * f, nm.b.clone()));
            }
            let mut it = out.into_iter();
            match (it.next(), it.next()) {
                (Some(a), Some(b)) => [a, b],
                _ => return Err(Error::Internal("nominal target lost a subsystem".into())),
            }
        }
    };
    Ok(Models { truth, nominal, target })
}

/// Eq. (46) warning threshold on [`excitation_ratio`].
pub const EXCITATION_WARNING_RATIO: f64 = 0.05;

/// The two data matrices of one subsystem over the window: `x0` (n × (N+1)) and `u0` (1 × N).
pub fn window_data(measured: &DMatrix<f64>, inputs: &DMatrix<f64>, sub: usize, start: usize, length: usize) -> (DMatrix<f64>, DMatrix<f64>) {
    let idx = SUBSYSTEM_STATES[sub];
    let x0 = DMatrix::from_fn(idx.len(), length + 1, |i, k| measured[(idx[i], start + k)]);
    let u0 = DMatrix::from_fn(1, length, |_, k| inputs[(sub, start + k)]);
    (x0, u0)
}

fn analyse(
    v: &ValidConfig,
    models: &Models,
    measured: &DMatrix<f64>,
    traj: &Trajectory,
    exc: &DMatrix<f64>,
    reports: &mut Vec<CachedReport>,
    lean: Lean,
) -> Result<(Vec<SubsystemResult>, String, SolveId, Vec<String>)> {
    let c = &v.config;
    let h = c.sampling_period;
    let w = &c.experiment.window;
    let m_sel = v.selected_order;
    let pf_order = c.solver.prefilter.order;
    let selected = label(c.solver.method, m_sel);
    let ids: Vec<SolveId> = if lean.selected_only { vec![SolveId { method: c.solver.method, prefilter_order: m_sel }] } else { solve_ids(v).into_iter().map(|(id, _)| id).collect() };
    let mut warnings = Vec::new();
    let mut subs = Vec::new();
    let rig = rig_pairs(v);
    for s in 0..2 {
        let (x0, u0) = window_data(measured, &traj.inputs, s, w.start, w.length);
        let (ad, bd) = &models.target[s];
        let truth = &models.truth[s];
        let true_poles = eigenvalues(&truth.a)?;
        let nominal = &models.nominal[s];
        let poles = pairs(&v.poles[s]);
        let key = |id: SolveId| ReportKey { sub: s, method: id.method, order: id.prefilter_order, start: w.start, length: w.length, ad: ad.clone(), bd: bd.clone(), poles: poles.clone() };
        // A solve whose data, target, poles and order did not change is not solved again
        // (changing M reruns TLS+PF and 2-step+PF only).
        let missing: Vec<SolveId> = ids.iter().copied().filter(|&id| !reports.iter().any(|r| r.key == key(id))).collect();
        if !missing.is_empty() {
            let judge = Judge { truth, true_poles: &true_poles, h, rig: rig.map(|p| p[s]) };
            let fresh = solve_fresh(v, s, &missing, (&x0, &u0), (ad, bd), &judge, !lean.metrics_only);
            reports.extend(missing.iter().zip(fresh).map(|(&id, report)| CachedReport { key: key(id), report, used: false }));
        }
        let mut solves = Vec::with_capacity(ids.len());
        for &id in &ids {
            let k = key(id);
            let Some(hit) = reports.iter_mut().find(|r| r.key == k) else {
                return Err(Error::Internal("a solve report went missing".into()));
            };
            hit.used = true;
            solves.push(hit.report.clone());
        }
        let v_win = DMatrix::from_fn(1, w.length, |_, k| exc[(s, w.start + k)]);
        let ratio = excitation_ratio(&v_win, pf_order);
        if pf_order > 1 && ratio < EXCITATION_WARNING_RATIO {
            warnings.push(format!(
                "eq. (46): the order-{pf_order} prefilter removes most of the exciting signal v{} (RMS ratio {}); choose another order or excitation",
                s + 1,
                Sig(ratio, 3)
            ));
        }
        warnings.extend(stability_warnings(s, &solves, SolveId { method: c.solver.method, prefilter_order: m_sel }));
        let initial_rig_spectral_radius = match rig {
            Some(p) => Some(crate::rig::rig_closed_loop_poles(&truth.a, &truth.b, &v.initial_gain[s], p[s], h)?.1),
            None => None,
        };
        if let Some(r) = initial_rig_spectral_radius.filter(|r| not_inside(*r)) {
            warnings.push(format!(
                "the initial gain F{} gives subsystem {} an unstable closed loop with velocities by backward difference, as the rig reads them (spectral radius {} ≥ 1): on the rig it would not balance the robot",
                s + 1,
                s + 1,
                Sig(r, 3)
            ));
        }
        let (initial, initial_poles) = metrics_given_true_poles(&truth.a, &true_poles, &truth.b, &v.initial_gain[s], &nominal.a, &nominal.b, &v.poles[s], h).map_err(|e| match e {
            Error::Numerical(_) => Error::invalid(
                "robot",
                "parameters give a model so unstable that the Table 2 metrics of the nominal model overflow; check the masses, lengths and samplingPeriod",
            ),
            other => other,
        })?;
        subs.push(SubsystemResult {
            name: format!("sub{}", s + 1),
            states: SUBSYSTEM_STATES[s].to_vec(),
            desired_poles: pairs(&v.poles[s]),
            initial_poles: pairs(&initial_poles.closed_loop),
            initial_rig_spectral_radius,
            true_poles: pairs(&true_poles),
            true_model: MatrixPair { a: rows_of(&truth.a), b: rows_of(&truth.b) },
            nominal_model: MatrixPair { a: rows_of(&nominal.a), b: rows_of(&nominal.b) },
            nominal_poles: pairs(&eigenvalues(&nominal.a)?),
            target: MatrixPair { a: rows_of(ad), b: rows_of(bd) },
            initial,
            excitation_ratio: ratio,
            solves,
        });
    }
    if let Some(limit) = c.experiment.saturation.active_limit() {
        if traj.clipped.iter().any(|&n| n > 0) {
            warnings.push(format!(
                "the input saturation at ±{} V clipped u1 in {} and u2 in {} of {} samples: the data record the clipped input, and while it clips the loop is not the linear one the method assumes",
                crate::error::Num(limit),
                traj.clipped[0],
                traj.clipped[1],
                traj.inputs.ncols()
            ));
        }
    }
    Ok((subs, selected, SolveId { method: c.solver.method, prefilter_order: m_sel }, warnings))
}

/// In rig mode, the (angle, velocity) pairs of each subsystem whose velocity the rig reads by
/// backward difference ([`crate::rig::SUBSYSTEM_ANGLE_RATES`]); `None` for the ideal measurement.
fn rig_pairs(v: &ValidConfig) -> Option<[&'static [(usize, usize)]; 2]> {
    (v.config.experiment.measurement.kind == MeasurementKind::Rig).then_some(crate::rig::SUBSYSTEM_ANGLE_RATES)
}

/// The pole of largest modulus, in words: `z = 3.42` or `z = 1.12 ± 0.35i`.
fn outermost_words(poles: &[[f64; 2]]) -> String {
    let Some(p) = poles.iter().copied().max_by(|a, b| a[0].hypot(a[1]).total_cmp(&b[0].hypot(b[1]))) else {
        return "no pole".into();
    };
    if p[1].abs() > 0.0 {
        format!("a pair of poles at z = {} ± {}i", Sig(p[0], 4), Sig(p[1].abs(), 4))
    } else {
        format!("a pole at z = {}", Sig(p[0], 4))
    }
}

/// A spectral radius of 1 or more, or NaN: the loop is not asymptotically stable.
fn not_inside(radius: f64) -> bool {
    radius.is_nan() || radius >= 1.0
}

/// `> 1` or `= 1` for a spectral radius at or beyond the unit circle.
fn beyond(radius: f64) -> &'static str {
    if radius > 1.0 {
        "> 1"
    } else {
        "= 1"
    }
}

/// Run-level warnings, in words, for every solve of subsystem `s` whose gain does not stabilise
/// the robot (its achieved closed loop, or in rig mode the rig's, has spectral radius ≥ 1).
fn stability_warnings(s: usize, solves: &[SolveReport], selected: SolveId) -> Vec<String> {
    let mut out = Vec::new();
    for r in solves {
        let Some(o) = r.outcome.as_ref().filter(|o| o.verdict == Verdict::Unstable) else { continue };
        let mark = if r.id() == selected { " (the selected solve)" } else { "" };
        let ideal_unstable = not_inside(o.spectral_radius);
        let rig = o.rig_spectral_radius.filter(|x| not_inside(*x));
        let text = match (ideal_unstable, rig) {
            (true, None) => format!(
                "{}'s gain{mark} gives subsystem {} of the robot an unstable closed loop: {} (|z| = {} {})",
                r.label,
                s + 1,
                outermost_words(&o.closed_loop_poles),
                Sig(o.spectral_radius, 4),
                beyond(o.spectral_radius)
            ),
            (true, Some(x)) => format!(
                "{}'s gain{mark} gives subsystem {} of the robot an unstable closed loop: {} (|z| = {} {}); with velocities by backward difference, as the rig reads them, its spectral radius is {}",
                r.label,
                s + 1,
                outermost_words(&o.closed_loop_poles),
                Sig(o.spectral_radius, 4),
                beyond(o.spectral_radius),
                Sig(x, 4)
            ),
            (false, Some(x)) => format!(
                "{}'s gain{mark} stabilises subsystem {} on the true state (spectral radius {}), but with velocities by backward difference, as the rig reads them, the closed loop is unstable: spectral radius {} {}",
                r.label,
                s + 1,
                Sig(o.spectral_radius, 4),
                Sig(x, 4),
                beyond(x)
            ),
            (false, None) => continue,
        };
        out.push(text);
    }
    out
}

/// The solves every run of `v` reports, in order, with their labels: LS, TLS and TLS+PF (the
/// paper's columns), the two-step baseline without and with the prefilter, and the selected
/// solve if it is none of those (LS+PF, or an estimator beyond the paper: BC-LS, Mixed, W-TLS).
pub fn solve_ids(v: &ValidConfig) -> Vec<(SolveId, String)> {
    let c = &v.config;
    let pf_order = c.solver.prefilter.order;
    let m_sel = v.selected_order;
    let mut variants = vec![(Method::Ls, 1), (Method::Tls, 1), (Method::Tls, pf_order), (Method::TwoStep, 1), (Method::TwoStep, pf_order)];
    let selected = (c.solver.method, m_sel);
    if !variants.contains(&selected) {
        // LS+PF goes beside LS; an estimator beyond the paper goes last.
        if c.solver.method == Method::Ls {
            variants.insert(3, selected);
        } else {
            variants.push(selected);
        }
    }
    variants.dedup();
    variants.into_iter().map(|(method, order)| (SolveId { method, prefilter_order: order }, label(method, order))).collect()
}

/// The solves `ids` of subsystem `s` on its window `(x0, u0)` for the target `(ad, bd)` (the
/// rows of each prefilter order built and factorised once, see [`Suite::solve_ids`]), each with
/// its metrics and its verdict on the true plant. `assess`: with the informativity diagnostics.
fn solve_fresh(
    v: &ValidConfig,
    s: usize,
    ids: &[SolveId],
    (x0, u0): (&DMatrix<f64>, &DMatrix<f64>),
    (ad, bd): (&DMatrix<f64>, &DMatrix<f64>),
    judge: &Judge<'_>,
    assess: bool,
) -> Vec<SolveReport> {
    let failed = |e: &Error| ids.iter().map(|id| solve_report(id.method, id.prefilter_order, Err(e.clone()), judge)).collect();
    let window = match RecordWindow::new(x0, u0, 1) {
        Ok(w) => w,
        Err(e) => return failed(&e),
    };
    let mut orders: Vec<usize> = Vec::new();
    for id in ids {
        if !orders.contains(&id.prefilter_order) {
            orders.push(id.prefilter_order);
        }
    }
    let mut rows = Vec::with_capacity(orders.len());
    let mut informativity = Vec::with_capacity(orders.len());
    for &order in &orders {
        match window.with_order(order) {
            Ok(w) => {
                rows.push(RowData::from_window(&w, DEFAULT_INSTRUMENT_LAG));
                informativity.push(if assess { assess_window(&w, &[]).ok() } else { None });
            }
            Err(e) => return failed(&e),
        }
    }
    let data: Vec<OrderData> = rows.iter().zip(&informativity).map(|(rows, info)| OrderData { rows, informativity: info.as_ref() }).collect();
    let sigma: Vec<f64> = SUBSYSTEM_STATES[s].iter().map(|&i| v.noise_std[i]).collect();
    // The paper's TLS, unscaled.
    let suite = Suite { ad, bd, poles: &v.poles[s], noise_std: Ok(&sigma), mixed_std: Ok(&sigma), scaling: None, methods: Suite::ALL, witness: None };
    let reach = || least_squares_window(&window);
    let truth = judge.truth;
    suite
        .solve_ids(&data, window.transitions(), ids, Some(&reach))
        .into_iter()
        .map(|solved| {
            let result = solved.result.and_then(|sol| {
                let met = metrics_given_true_poles(&truth.a, judge.true_poles, &truth.b, &sol.f, &sol.a, &sol.b, &v.poles[s], judge.h)?;
                Ok((sol, met))
            });
            solve_report(solved.method, solved.order, result, judge)
        })
        .collect()
}

/// What a solve's stability is judged on: the true model, h, and in rig mode the (angle,
/// velocity) pairs the rig differences.
struct Judge<'a> {
    truth: &'a LinearModel,
    /// `eig(A)` of the true model.
    true_poles: &'a [crate::linalg::C64],
    h: f64,
    rig: Option<&'a [(usize, usize)]>,
}

/// What a cached solve report depends on, besides the data (the cache is cleared when they change).
#[derive(Debug, Clone, PartialEq)]
struct ReportKey {
    sub: usize,
    method: Method,
    order: usize,
    start: usize,
    length: usize,
    ad: DMatrix<f64>,
    bd: DMatrix<f64>,
    poles: Vec<[f64; 2]>,
}

/// A solve's report kept between runs of a [`Lab`].
#[derive(Debug, Clone)]
struct CachedReport {
    key: ReportKey,
    report: SolveReport,
    used: bool,
}

/// The report of one solve from its outcome.
fn solve_report(method: Method, order: usize, result: Result<(Solution, (Metrics, crate::metrics::Poles))>, judge: &Judge<'_>) -> SolveReport {
    let label = label(method, order);
    match result {
        Ok((sol, (met, poles))) => {
            let spectral_radius = crate::rig::spectral_radius(&poles.closed_loop);
            // In rig mode: the closed loop with backward-difference velocities (a failed
            // eigenvalue check leaves it out rather than inventing a number).
            let rig = judge.rig.and_then(|p| crate::rig::rig_closed_loop_poles(&judge.truth.a, &judge.truth.b, &sol.f, p, judge.h).ok());
            let verdict = Verdict::of(&[spectral_radius, rig.as_ref().map_or(0.0, |r| r.1)]);
            let details = RunDetails {
                spectral_radius,
                rig_closed_loop_poles: rig.as_ref().map(|r| pairs(&r.0)),
                rig_spectral_radius: rig.map(|r| r.1),
                verdict,
                diagnostics: sol.diagnostics.clone(),
                metrics: met,
            };
            SolveReport { label, method, prefilter_order: order, error: None, outcome: Some(SolveOutcome::new(&sol, pairs(&poles.closed_loop), pairs(&poles.model), details)) }
        }
        Err(e) => SolveReport { label, method, prefilter_order: order, error: Some(e.to_string()), outcome: None },
    }
}

/// Everything the clean simulation depends on (its cache key).
#[derive(Debug, Clone, PartialEq)]
struct SimulationInputs {
    robot: crate::robot::RobotParams,
    sampling_period: f64,
    initial_gain: crate::config::PerSubsystem<Vec<f64>>,
    samples: usize,
    integrator: crate::integrator::Integrator,
    excitation: ExcitationConfig,
    excitation_seed: u32,
    /// With measured feedback the noise enters the trajectory: its σ and seed.
    measured_noise: Option<([f64; 6], u32)>,
    /// With measured feedback the measurement enters it too: the rig's counts, or `None` for
    /// the ideal one (whose unused counts must not force a new simulation).
    measured_by: Option<Option<u32>>,
    /// The input saturation limit, when on.
    saturation: Option<f64>,
}

fn simulation_inputs(v: &ValidConfig) -> SimulationInputs {
    let c = &v.config;
    let e = &c.experiment;
    SimulationInputs {
        robot: c.robot.clone(),
        sampling_period: c.sampling_period,
        initial_gain: c.initial_gain.clone(),
        samples: e.samples,
        integrator: v.integrator,
        excitation: e.excitation.clone(),
        // A chirp draws nothing: its trajectory does not depend on the excitation seed.
        excitation_seed: match e.excitation.kind {
            crate::config::ExcitationKind::Random => e.seeds.excitation,
            crate::config::ExcitationKind::Chirp => 0,
        },
        measured_noise: (e.feedback == Feedback::Measured).then_some((v.noise_std, e.seeds.noise)),
        measured_by: (e.feedback == Feedback::Measured).then_some(rig_counts(&e.measurement)),
        saturation: e.saturation.active_limit(),
    }
}

/// The encoder counts of a rig measurement (`None` for the ideal one).
fn rig_counts(m: &MeasurementConfig) -> Option<u32> {
    (m.kind == MeasurementKind::Rig).then_some(m.counts_per_revolution)
}

/// The measured record (6 × (K+1)): the true states, or the rig's reading of them
/// ([`crate::rig::read_record`]), plus the Gaussian noise.
fn measured_record(v: &ValidConfig, states: &DMatrix<f64>, noise: &DMatrix<f64>) -> DMatrix<f64> {
    match rig_counts(&v.config.experiment.measurement) {
        None => states + noise,
        Some(counts) => crate::rig::read_record(states, counts, v.config.sampling_period) + noise,
    }
}

/// What a study's lab leaves out of its analyses.
#[derive(Debug, Default, Clone, Copy)]
struct Lean {
    /// No informativity diagnostics in the solves.
    metrics_only: bool,
    /// The selected solve only.
    selected_only: bool,
}

/// A stateful handle that caches the pipeline's stages between runs.
#[derive(Debug, Default)]
pub struct Lab {
    simulation: Option<(SimulationInputs, DMatrix<f64>, Trajectory)>,
    noise: Option<((usize, u32), DMatrix<f64>)>,
    /// What the measured data were computed from, for the report cache.
    /// (The last element: the rig's counts, `None` for the ideal measurement.)
    data_key: Option<(SimulationInputs, [f64; 6], u32, Option<u32>)>,
    /// Solve reports of the current data used by the last run.
    reports: Vec<CachedReport>,
    /// What the studies leave out.
    lean: Lean,
    /// How many times the robot has been integrated (for tests of the cache).
    pub simulations: usize,
}

impl Lab {
    /// A lab with empty caches.
    pub fn new() -> Self {
        Lab::default()
    }

    /// A lab for studies over many seeds: its solves leave out the informativity diagnostics
    /// (`diagnostics.informativity` is `None`); everything else is as [`Lab::new`]'s.
    pub fn metrics_only() -> Self {
        Lab { lean: Lean { metrics_only: true, selected_only: false }, ..Lab::default() }
    }

    /// A [`Lab::metrics_only`] whose analyses carry the selected solve only (with its metrics,
    /// the initial column and the warnings); the other solves are not computed (Table 2).
    pub fn selected_only() -> Self {
        Lab { lean: Lean { metrics_only: true, selected_only: true }, ..Lab::default() }
    }

    fn standard_noise(&mut self, samples: usize, seed: u32) -> DMatrix<f64> {
        match &self.noise {
            Some((key, z)) if *key == (samples, seed) => z.clone(),
            _ => {
                let z = standard_noise(samples, seed);
                self.noise = Some(((samples, seed), z.clone()));
                z
            }
        }
    }

    /// The recording stage: simulates (unless the cached trajectory still applies) and returns
    /// the measurement noise (6 × (K+1)) of this configuration.
    fn record_stage(&mut self, v: &ValidConfig) -> Result<DMatrix<f64>> {
        let c = &v.config;
        let e = &c.experiment;
        let h = c.sampling_period;
        let z = self.standard_noise(e.samples, e.seeds.noise);
        let noise = DMatrix::from_fn(6, e.samples + 1, |i, k| v.noise_std[i] * z[(i, k)]);
        let key = simulation_inputs(v);
        let cached = matches!(&self.simulation, Some((k, _, _)) if *k == key);
        if !cached {
            let exc = excitation_signal(&e.excitation, e.samples, h, e.seeds.excitation);
            let constants = c.robot.constants(1.0);
            let feedback = match e.feedback {
                Feedback::True => FeedbackSignal::True,
                Feedback::Measured => FeedbackSignal::Measured { noise: &noise, rig_counts: rig_counts(&e.measurement) },
            };
            let traj = simulate_with(&constants, &v.initial_gain, &exc, h, v.integrator, feedback, e.saturation.active_limit())?;
            self.simulations += 1;
            self.simulation = Some((key, exc, traj));
        }
        Ok(noise)
    }

    /// The recorded data of `config` (the recording stage alone, cached like [`Lab::run`]):
    /// what `ddpp simulate` prints.
    ///
    /// # Errors
    /// The first validation error, or an unstable initial gain.
    pub fn record(&mut self, config: &Config) -> Result<Record> {
        let v = config.validate()?;
        let noise = self.record_stage(&v)?;
        let Some((_, exc, traj)) = &self.simulation else {
            return Err(Error::Internal("simulation cache is empty".into()));
        };
        let measured = measured_record(&v, &traj.states, &noise);
        Ok(Record { excitation: exc.clone(), states: traj.states.clone(), inputs: traj.inputs.clone(), measured, noise })
    }

    /// The analysis stage on the recorded data: the solves and metrics of both subsystems.
    fn analysis_stage(&mut self, v: &ValidConfig) -> Result<(Analysis, DMatrix<f64>, DMatrix<f64>)> {
        let models = models(v)?;
        let noise = self.record_stage(v)?;
        let e = &v.config.experiment;
        let data_key = (simulation_inputs(v), v.noise_std, e.seeds.noise, rig_counts(&e.measurement));
        let Some((_, exc, traj)) = &self.simulation else {
            return Err(Error::Internal("simulation cache is empty".into()));
        };
        let measured = measured_record(v, &traj.states, &noise);
        if self.data_key.as_ref() != Some(&data_key) {
            self.reports.clear();
            self.data_key = Some(data_key);
        }
        let (subsystems, selected, selected_solve, warnings) = analyse(v, &models, &measured, traj, exc, &mut self.reports, self.lean)?;
        // Keep only what this run used, so the cache stays small.
        self.reports.retain(|r| r.used);
        for r in &mut self.reports {
            r.used = false;
        }
        Ok((Analysis { subsystems, selected, selected_solve, warnings }, noise, measured))
    }

    /// The solves and metrics of `config` without the time series (what studies over many
    /// seeds need; cached like [`Lab::run`]).
    ///
    /// # Errors
    /// As [`Lab::run`].
    pub fn analyse(&mut self, config: &Config) -> Result<Analysis> {
        let v = config.validate()?;
        Ok(self.analysis_stage(&v)?.0)
    }

    /// Runs the pipeline for `config`, reusing what has not changed.
    ///
    /// # Errors
    /// The first validation error, or an unstable initial gain. Failures of individual solves
    /// are reported inside the result, not as an error.
    pub fn run(&mut self, config: &Config) -> Result<RunResult> {
        let v = config.validate()?;
        let (Analysis { subsystems, selected, selected_solve, warnings }, noise, measured) = self.analysis_stage(&v)?;
        let c = &v.config;
        let e = &c.experiment;
        let h = c.sampling_period;
        let Some((_, exc, traj)) = &self.simulation else {
            return Err(Error::Internal("simulation cache is empty".into()));
        };
        let m_pf = c.solver.prefilter.order;
        let pf_noise = moving_average(&noise, m_pf);
        let pf_exc = moving_average(exc, m_pf);
        Ok(RunResult {
            time: (0..=e.samples).map(|k| k as f64 * h).collect(),
            states: columns_rows(&traj.states),
            measured: columns_rows(&measured),
            noise: columns_rows(&noise),
            inputs: columns_rows(&traj.inputs),
            excitation: columns_rows(exc),
            prefiltered: Prefiltered {
                order: m_pf,
                noise_time: (0..pf_noise.ncols()).map(|j| (j + m_pf - 1) as f64 * h).collect(),
                noise: columns_rows(&pf_noise),
                excitation_time: (0..pf_exc.ncols()).map(|j| (j + m_pf - 1) as f64 * h).collect(),
                excitation: columns_rows(&pf_exc),
            },
            subsystems,
            selected,
            selected_solve,
            warnings,
            clipped: traj.clipped,
        })
    }
}

/// The recorded data of one experiment, channels × samples.
#[derive(Debug, Clone)]
pub struct Record {
    /// Exciting signal v, 2 × K.
    pub excitation: DMatrix<f64>,
    /// True states x(0) … x(K), 6 × (K+1).
    pub states: DMatrix<f64>,
    /// Applied inputs u(0) … u(K−1), 2 × K.
    pub inputs: DMatrix<f64>,
    /// Measurement noise, 6 × (K+1).
    pub noise: DMatrix<f64>,
    /// Measured states x + noise, 6 × (K+1).
    pub measured: DMatrix<f64>,
}

/// Runs one configuration without caching.
///
/// # Errors
/// As [`Lab::run`].
pub fn run(config: &Config) -> Result<RunResult> {
    Lab::new().run(config)
}

