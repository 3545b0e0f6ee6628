//! The closed-loop experiment of Sec. 4.3 of \[SY17\] and the whole pipeline: simulate the
//! nonlinear robot under `u = F x + v`, add measurement noise, solve LS / TLS / TLS+PF for both
//! subsystems, and compute the Table 2 metrics.
//!
//! [`Lab`] keeps the stages cached — clean simulation → measurement noise → solve → metrics — so
//! that changing only the solver, prefilter, target or poles does not re-simulate, and changing
//! only a noise level does not re-integrate (with feedback from the true state).

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use crate::config::{rows_of, Config, ExcitationConfig, ExcitationKind, Feedback, TargetKind, ValidConfig};
use crate::design::place;
use crate::error::{Error, Result, Sig};
use crate::linalg::{eigenvalues, C64};
use crate::metrics::{metrics, metrics_and_poles, Metrics};
use crate::rng::Rng;
use crate::robot::{discrete_models, Constants, LinearModel, SUBSYSTEM_STATES};
use crate::solver::{excitation_ratio, moving_average, Factorization, Method, Solution};

/// Stream tag of the excitation generator (see [`crate::config::Seeds`]).
pub const EXCITATION_STREAM: u64 = 1;
/// Stream tag of the noise generator.
pub const NOISE_STREAM: u64 = 2;

fn stream_rng(stream: u64, seed: u32) -> Rng {
    Rng::new((stream << 32) | u64::from(seed))
}

/// The exciting signal v (2 × K): random `a_i (2U − 1)`, drawn v1 then v2 at each sample, or
/// the linear chirp `a_i cos(2π (f0 t + (f1 − f0) t² / (2 t1)))`, `t = k h`, `t1 = K h`.
pub fn excitation_signal(cfg: &ExcitationConfig, samples: usize, h: f64, seed: u32) -> DMatrix<f64> {
    let a = [cfg.amplitude.first().copied().unwrap_or(0.0), cfg.amplitude.get(1).copied().unwrap_or(0.0)];
    let mut v = DMatrix::zeros(2, samples);
    match cfg.kind {
        ExcitationKind::Random => {
            let mut rng = stream_rng(EXCITATION_STREAM, seed);
            for k in 0..samples {
                for (i, ai) in a.iter().enumerate() {
                    v[(i, k)] = ai * (2.0 * rng.uniform() - 1.0);
                }
            }
        }
        ExcitationKind::Chirp => {
            let t1 = samples as f64 * h;
            for k in 0..samples {
                let t = k as f64 * h;
                let phase = 2.0 * std::f64::consts::PI * (cfg.chirp_start * t + (cfg.chirp_end - cfg.chirp_start) * t * t / (2.0 * t1));
                for (i, ai) in a.iter().enumerate() {
                    v[(i, k)] = ai * phase.cos();
                }
            }
        }
    }
    v
}

/// Standard normal deviates, 6 × (K+1), from the noise seed; the noise is `diag(σ)` times this,
/// so changing a σ never changes which numbers are drawn.
pub fn standard_noise(samples: usize, seed: u32) -> DMatrix<f64> {
    let mut rng = stream_rng(NOISE_STREAM, seed);
    let mut z = DMatrix::zeros(6, samples + 1);
    for k in 0..=samples {
        for i in 0..6 {
            z[(i, k)] = rng.normal();
        }
    }
    z
}

/// One classical Runge–Kutta step of eq. (50) with the input held.
#[inline]
pub fn rk4_step(c: &Constants, x: &[f64; 6], u: &[f64; 2], dt: f64) -> [f64; 6] {
    let add = |x: &[f64; 6], k: &[f64; 6], s: f64| -> [f64; 6] {
        let mut y = *x;
        for i in 0..6 {
            y[i] += s * k[i];
        }
        y
    };
    let k1 = c.derivative(x, u);
    let k2 = c.derivative(&add(x, &k1, dt / 2.0), u);
    let k3 = c.derivative(&add(x, &k2, dt / 2.0), u);
    let k4 = c.derivative(&add(x, &k3, dt), u);
    let mut y = *x;
    for i in 0..6 {
        y[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    y
}

/// States (6 × (K+1)) and applied inputs (2 × K) of one closed-loop run.
#[derive(Debug, Clone)]
pub struct Trajectory {
    /// True states x(0) … x(K).
    pub states: DMatrix<f64>,
    /// Applied inputs u(0) … u(K−1) = F x(k) + v(k).
    pub inputs: DMatrix<f64>,
}

/// Largest |θb| (rad) before the simulation is declared to have fallen over.
pub const FALL_ANGLE: f64 = std::f64::consts::FRAC_PI_2;

/// Simulates the nonlinear robot from x = 0 for K samples under `u(k) = F x_fb(k) + v(k)`, the
/// input held over each sample and integrated by `substeps` RK4 steps. `x_fb` is the true state,
/// or the measured one when `measurement_noise` (6 × (K+1)) is given.
///
/// # Errors
/// [`Error::Invalid`] on `initialGain` when the closed loop is unstable (the body falls past 90°
/// or the state overflows).
pub fn simulate(c: &Constants, gains: &[DMatrix<f64>; 2], v: &DMatrix<f64>, h: f64, substeps: usize, measurement_noise: Option<&DMatrix<f64>>) -> Result<Trajectory> {
    let samples = v.ncols();
    let mut states = DMatrix::zeros(6, samples + 1);
    let mut inputs = DMatrix::zeros(2, samples);
    let mut x = [0.0_f64; 6];
    let dt = h / substeps.max(1) as f64;
    let f1: Vec<f64> = gains[0].iter().copied().collect();
    let f2: Vec<f64> = gains[1].iter().copied().collect();
    for k in 0..samples {
        let mut fb = x;
        if let Some(noise) = measurement_noise {
            for (i, xi) in fb.iter_mut().enumerate() {
                *xi += noise[(i, k)];
            }
        }
        let u1: f64 = f1.iter().zip(SUBSYSTEM_STATES[0]).map(|(f, &i)| f * fb[i]).sum::<f64>() + v[(0, k)];
        let u2: f64 = f2.iter().zip(SUBSYSTEM_STATES[1]).map(|(f, &i)| f * fb[i]).sum::<f64>() + v[(1, k)];
        let u = [u1, u2];
        inputs[(0, k)] = u1;
        inputs[(1, k)] = u2;
        for _ in 0..substeps.max(1) {
            x = rk4_step(c, &x, &u, dt);
        }
        if x.iter().any(|s| !s.is_finite()) || x[1].abs() > FALL_ANGLE {
            return Err(Error::invalid(
                "initialGain",
                format!("does not stabilise the robot: the body falls past 90° at t = {} s; use a stabilising gain", Sig((k + 1) as f64 * h, 3)),
            ));
        }
        for i in 0..6 {
            states[(i, k + 1)] = x[i];
        }
    }
    Ok(Trajectory { states, inputs })
}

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
                let f = place(&nm.a, &nm.b, poles).map_err(|e| Error::invalid("target.kind", format!("\"nominal\" failed: {e}")))?;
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

/// Complex numbers as `[re, im]` pairs for JSON.
pub fn pairs(z: &[C64]) -> Vec<[f64; 2]> {
    z.iter().map(|z| [z.re, z.im]).collect()
}

/// A matrix pair as arrays of rows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct MatrixPair {
    /// n × n.
    pub a: Vec<Vec<f64>>,
    /// n × m.
    pub b: Vec<Vec<f64>>,
}

/// The successful outcome of one solve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct SolveOutcome {
    /// Gain F (m × n).
    pub f: Vec<Vec<f64>>,
    /// Transformation T (n × n).
    pub t: Vec<Vec<f64>>,
    /// Identified Â.
    pub a: Vec<Vec<f64>>,
    /// Identified B̂.
    pub b: Vec<Vec<f64>>,
    /// Achieved closed-loop poles `eig(A + B F)` with the true (A, B).
    pub closed_loop_poles: Vec<[f64; 2]>,
    /// Identified open-loop poles `eig(Â)`.
    pub model_poles: Vec<[f64; 2]>,
    /// Singular values and conditioning.
    pub diagnostics: crate::solver::Diagnostics,
    /// Table 2 metrics.
    pub metrics: Metrics,
}

/// One solve (LS, TLS, TLS+PF, …) of one subsystem: an outcome or the reason there is none.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct SolveReport {
    /// `LS`, `TLS`, `TLS+PF`, `LS+PF`.
    pub label: String,
    /// Method.
    pub method: Method,
    /// Prefilter order (1 = none).
    pub prefilter_order: usize,
    /// Why the solve failed, if it did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// The result, if it succeeded.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub outcome: Option<SolveOutcome>,
}

/// Everything a run reports about one subsystem.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct SubsystemResult {
    /// `sub1` or `sub2`.
    pub name: String,
    /// Indices of its states in the robot state.
    pub states: Vec<usize>,
    /// Desired poles Λ.
    pub desired_poles: Vec<[f64; 2]>,
    /// Closed-loop poles of the initial gain on the true model, `eig(A + B F_init)`.
    pub initial_poles: Vec<[f64; 2]>,
    /// Open-loop poles of the true model.
    pub true_poles: Vec<[f64; 2]>,
    /// True discrete model (A, B).
    pub true_model: MatrixPair,
    /// Nominal model.
    pub nominal_model: MatrixPair,
    /// Target pair (Ad, Bd).
    pub target: MatrixPair,
    /// Table 2 column (initial): nominal model and initial gain against the truth.
    pub initial: Metrics,
    /// Eq. (46) check: RMS of the prefiltered over the raw exciting signal in the window.
    pub excitation_ratio: f64,
    /// The solves, `LS`, `TLS`, `TLS+PF` (and `LS+PF` when selected).
    pub solves: Vec<SolveReport>,
}

/// Signals for Fig. 2 (b) and Fig. 3 (c, d): the prefiltered noise and excitation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Prefiltered {
    /// Order M.
    pub order: usize,
    /// Time of each prefiltered noise sample (the last input sample of its window), s.
    pub noise_time: Vec<f64>,
    /// Prefiltered noise, per sample, 6 values.
    pub noise: Series,
    /// Time of each prefiltered excitation sample, s.
    pub excitation_time: Vec<f64>,
    /// Prefiltered excitation, per sample, 2 values.
    pub excitation: Series,
}

/// The result of one run, as it crosses to JSON and JavaScript.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct RunResult {
    /// Sample times 0 … K h (s).
    pub time: Vec<f64>,
    /// True states per sample (6).
    pub states: Series,
    /// Measured states per sample (6).
    pub measured: Series,
    /// Measurement noise per sample (6).
    pub noise: Series,
    /// Applied inputs per sample (2), K samples.
    pub inputs: Series,
    /// Exciting signal per sample (2), K samples.
    pub excitation: Series,
    /// Prefiltered noise and excitation at the selected prefilter order.
    pub prefiltered: Prefiltered,
    /// Both subsystems.
    pub subsystems: Vec<SubsystemResult>,
    /// Label of the solve the configuration selects.
    pub selected: String,
    /// Warnings (eq. (46) and the like).
    pub warnings: Vec<String>,
}

fn columns_rows(m: &DMatrix<f64>) -> Series {
    // A column-major channels × samples matrix is already samples-major: one copy.
    Series { width: m.nrows(), data: m.as_slice().to_vec() }
}

/// A multichannel time series stored flat, sample after sample (`width` values each).
///
/// Serialises as an array of rows (one array of `width` numbers per sample), the shape the CLI
/// prints; the WebAssembly boundary hands the flat buffer to JavaScript as a `Float64Array`.
/// `series[k]` is sample k.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Values per sample.
    pub width: usize,
    /// `samples × width` values, sample-major.
    pub data: Vec<f64>,
}

impl Series {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.data.len().checked_div(self.width).unwrap_or(0)
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The samples, each a slice of `width` values.
    pub fn iter(&self) -> impl Iterator<Item = &[f64]> {
        self.data.chunks(self.width.max(1))
    }
}

impl std::ops::Index<usize> for Series {
    type Output = [f64];
    fn index(&self, k: usize) -> &[f64] {
        &self.data[k * self.width..(k + 1) * self.width]
    }
}

impl Serialize for Series {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::SerializeSeq;
        let mut seq = s.serialize_seq(Some(self.len()))?;
        for row in self.iter() {
            seq.serialize_element(row)?;
        }
        seq.end()
    }
}

impl<'de> Deserialize<'de> for Series {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let rows: Vec<Vec<f64>> = Vec::deserialize(d)?;
        let width = rows.first().map(|r| r.len()).unwrap_or(0);
        if rows.iter().any(|r| r.len() != width) {
            return Err(serde::de::Error::custom("every sample must have the same number of values"));
        }
        Ok(Series { width, data: rows.concat() })
    }
}

fn solve_label(method: Method, order: usize) -> String {
    if order > 1 {
        format!("{}+PF", method.label())
    } else {
        method.label().to_string()
    }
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

/// Per-subsystem solves and metrics (the part of a run after the data exist).
/// A factorisation kept between runs of a [`Lab`], valid while the data do not change.
#[derive(Debug, Clone)]
struct CachedFactorization {
    sub: usize,
    order: usize,
    start: usize,
    length: usize,
    ad: DMatrix<f64>,
    bd: DMatrix<f64>,
    factorization: Result<Factorization>,
    used: bool,
}

fn analyse(
    v: &ValidConfig,
    models: &Models,
    measured: &DMatrix<f64>,
    traj: &Trajectory,
    exc: &DMatrix<f64>,
    cache: &mut Vec<CachedFactorization>,
) -> Result<(Vec<SubsystemResult>, String, Vec<String>)> {
    let c = &v.config;
    let h = c.sampling_period;
    let w = &c.experiment.window;
    let m_sel = v.selected_order;
    let pf_order = c.solver.prefilter.order;
    let selected = solve_label(c.solver.method, m_sel);
    let mut variants = vec![(Method::Ls, 1), (Method::Tls, 1), (Method::Tls, pf_order)];
    if c.solver.method == Method::Ls && m_sel > 1 {
        variants.push((Method::Ls, m_sel));
    }
    variants.dedup();
    let mut warnings = Vec::new();
    let mut subs = Vec::new();
    for s in 0..2 {
        let (x0, u0) = window_data(measured, &traj.inputs, s, w.start, w.length);
        let (ad, bd) = &models.target[s];
        let truth = &models.truth[s];
        let nominal = &models.nominal[s];
        let mut solves = Vec::new();
        for &(method, order) in &variants {
            let hit = |e: &CachedFactorization| e.sub == s && e.order == order && e.start == w.start && e.length == w.length && e.ad == *ad && e.bd == *bd;
            if !cache.iter().any(hit) {
                cache.push(CachedFactorization {
                    sub: s,
                    order,
                    start: w.start,
                    length: w.length,
                    ad: ad.clone(),
                    bd: bd.clone(),
                    factorization: Factorization::new(&x0, &u0, ad, bd, order),
                    used: false,
                });
            }
            let entry = cache.iter_mut().find(|e| hit(e));
            let fact = entry.map(|e| {
                e.used = true;
                &e.factorization
            });
            let result: Result<(Solution, (Metrics, crate::metrics::Poles))> = match fact {
                Some(Ok(f)) => f.solve(method).and_then(|sol| {
                    let met = metrics_and_poles(&truth.a, &truth.b, &sol.f, &sol.a, &sol.b, &v.poles[s], h)?;
                    Ok((sol, met))
                }),
                Some(Err(e)) => Err(e.clone()),
                None => Err(Error::Internal("missing factorisation".into())),
            };
            let label = solve_label(method, order);
            let report = match result {
                Ok((sol, (met, poles))) => SolveReport {
                    label,
                    method,
                    prefilter_order: order,
                    error: None,
                    outcome: Some(SolveOutcome {
                        closed_loop_poles: pairs(&poles.closed_loop),
                        model_poles: pairs(&poles.model),
                        f: rows_of(&sol.f),
                        t: rows_of(&sol.t),
                        a: rows_of(&sol.a),
                        b: rows_of(&sol.b),
                        diagnostics: sol.diagnostics,
                        metrics: met,
                    }),
                },
                Err(e) => SolveReport { label, method, prefilter_order: order, error: Some(e.to_string()), outcome: None },
            };
            solves.push(report);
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
        let initial = metrics(&truth.a, &truth.b, &v.initial_gain[s], &nominal.a, &nominal.b, &v.poles[s], h).map_err(|e| match e {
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
            initial_poles: pairs(&eigenvalues(&(&truth.a + &truth.b * &v.initial_gain[s]))?),
            true_poles: pairs(&eigenvalues(&truth.a)?),
            true_model: MatrixPair { a: rows_of(&truth.a), b: rows_of(&truth.b) },
            nominal_model: MatrixPair { a: rows_of(&nominal.a), b: rows_of(&nominal.b) },
            target: MatrixPair { a: rows_of(ad), b: rows_of(bd) },
            initial,
            excitation_ratio: ratio,
            solves,
        });
    }
    Ok((subs, selected, warnings))
}

/// Everything the clean simulation depends on (its cache key).
#[derive(Debug, Clone, PartialEq)]
struct SimulationInputs {
    robot: crate::robot::RobotParams,
    sampling_period: f64,
    initial_gain: crate::config::PerSubsystem<Vec<f64>>,
    samples: usize,
    substeps: usize,
    excitation: ExcitationConfig,
    excitation_seed: u32,
    /// With measured feedback the noise enters the trajectory: its σ and seed.
    measured_noise: Option<([f64; 6], u32)>,
}

fn simulation_inputs(v: &ValidConfig) -> SimulationInputs {
    let c = &v.config;
    let e = &c.experiment;
    SimulationInputs {
        robot: c.robot.clone(),
        sampling_period: c.sampling_period,
        initial_gain: c.initial_gain.clone(),
        samples: e.samples,
        substeps: e.substeps,
        excitation: e.excitation.clone(),
        excitation_seed: e.seeds.excitation,
        measured_noise: (e.feedback == Feedback::Measured).then_some((v.noise_std, e.seeds.noise)),
    }
}

/// A stateful handle that caches the pipeline's stages between runs.
#[derive(Debug, Default)]
pub struct Lab {
    simulation: Option<(SimulationInputs, DMatrix<f64>, Trajectory)>,
    noise: Option<((usize, u32), DMatrix<f64>)>,
    /// What the measured data were computed from, for the factorisation cache.
    data_key: Option<(SimulationInputs, [f64; 6], u32)>,
    /// Factorisations of the current data used by the last run (order 1 serves LS and TLS;
    /// the prefilter order is recomputed when it changes).
    factorizations: Vec<CachedFactorization>,
    /// How many times the robot has been integrated (for tests of the cache).
    pub simulations: usize,
}

impl Lab {
    /// A lab with empty caches.
    pub fn new() -> Self {
        Lab::default()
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

    /// Runs the pipeline for `config`, reusing what has not changed.
    ///
    /// # Errors
    /// The first validation error, or an unstable initial gain. Failures of individual solves
    /// are reported inside the result, not as an error.
    pub fn run(&mut self, config: &Config) -> Result<RunResult> {
        let v = config.validate()?;
        let models = models(&v)?;
        let c = &v.config;
        let e = &c.experiment;
        let h = c.sampling_period;
        let z = self.standard_noise(e.samples, e.seeds.noise);
        let noise = DMatrix::from_fn(6, e.samples + 1, |i, k| v.noise_std[i] * z[(i, k)]);
        let key = simulation_inputs(&v);
        let data_key = (key.clone(), v.noise_std, e.seeds.noise);
        let cached = matches!(&self.simulation, Some((k, _, _)) if *k == key);
        if !cached {
            let exc = excitation_signal(&e.excitation, e.samples, h, e.seeds.excitation);
            let constants = c.robot.constants(1.0);
            let fb_noise = (e.feedback == Feedback::Measured).then_some(&noise);
            let traj = simulate(&constants, &v.initial_gain, &exc, h, e.substeps, fb_noise)?;
            self.simulations += 1;
            self.simulation = Some((key, exc, traj));
        }
        let Some((_, exc, traj)) = &self.simulation else {
            return Err(Error::Internal("simulation cache is empty".into()));
        };
        let measured = &traj.states + &noise;
        if self.data_key.as_ref() != Some(&data_key) {
            self.factorizations.clear();
            self.data_key = Some(data_key);
        }
        let (subsystems, selected, warnings) = analyse(&v, &models, &measured, traj, exc, &mut self.factorizations)?;
        // Keep only what this run used, so the cache stays small.
        self.factorizations.retain(|f| f.used);
        for f in &mut self.factorizations {
            f.used = false;
        }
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
            warnings,
        })
    }
}

/// Runs one configuration without caching.
///
/// # Errors
/// As [`Lab::run`].
pub fn run(config: &Config) -> Result<RunResult> {
    Lab::new().run(config)
}

impl RunResult {
    /// Metrics of the selected solve of subsystem `sub` (0 or 1), if it succeeded.
    pub fn selected_metrics(&self, sub: usize) -> Option<Metrics> {
        self.subsystems
            .get(sub)?
            .solves
            .iter()
            .find(|s| s.label == self.selected)?
            .outcome
            .as_ref()
            .map(|o| o.metrics)
    }
}
