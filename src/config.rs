//! The one configuration type, its validation into a [`ValidConfig`], and the presets of
//! Table 2 of \[SY17\].
//!
//! Every field has a default (the paper's value, or the reading documented in docs/paper.md's "Known
//! errors in the paper, and the readings used here" where the paper is silent), so a
//! JSON configuration need only name what it changes. Unknown fields are rejected.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use crate::design::{is_controllable, validate_poles, Pole};
use crate::error::{Error, Num, Result, Sig};
use crate::integrator::Integrator;
use crate::linalg::{eigenvalues, C64};
use crate::records::check_prefilter_order;
use crate::robot::RobotParams;
use crate::solver::Method;

/// One value per subsystem: `sub1` (θw, θb, θ̇w, θ̇b; input u1) and `sub2` (φ, φ̇; input u2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PerSubsystem<T> {
    /// Subsystem 1: wheel and pitch, 4 states.
    pub sub1: T,
    /// Subsystem 2: yaw, 2 states.
    pub sub2: T,
}

impl<T> PerSubsystem<T> {
    /// The two values in order.
    pub fn pair(&self) -> [&T; 2] {
        [&self.sub1, &self.sub2]
    }
}

/// Which target pair `(Ad, Bd)` of eq. (7) the solver uses (the paper does not say; see the
/// readings in docs/paper.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum TargetKind {
    /// Controllable canonical form of the desired poles, `Bd = e_n` (reproduces Table 2 best).
    #[default]
    Canonical,
    /// `Ad = Â_nom + B̂_nom F_nom`, `Bd = B̂_nom`, with `F_nom` placing the desired poles on the
    /// nominal model (so T ≈ I).
    Nominal,
    /// User-given `Ad`, `Bd` per subsystem (the desired poles are then `eig(Ad)`).
    Explicit,
}

/// An explicit target pair, matrices as arrays of rows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExplicitPair {
    /// `Ad`, n × n.
    pub ad: Vec<Vec<f64>>,
    /// `Bd`, n × 1.
    pub bd: Vec<Vec<f64>>,
}

/// Target choice.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct TargetConfig {
    /// `canonical` (default), `nominal` or `explicit`.
    pub kind: TargetKind,
    /// The pairs for `explicit`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub explicit: Option<PerSubsystem<ExplicitPair>>,
}

/// Which state the feedback `u = F x + v` uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Feedback {
    /// The true state (eq. (37); the paper's setting).
    #[default]
    True,
    /// The noisy measured state.
    Measured,
}

/// How the experiment measures the robot (see [`crate::rig`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum MeasurementKind {
    /// The true state plus the configured Gaussian noise (the paper's setting).
    #[default]
    Ideal,
    /// As a laboratory rig measures it: every angle (θw, θb, φ) read by an encoder of
    /// `countsPerRevolution` counts, every velocity by the backward difference of the read
    /// angle, then the configured Gaussian noise added.
    Rig,
}

/// The measurement of the robot: `ideal` (the default) or `rig` (see [`crate::rig`]).
///
/// # Parameters
/// | field | default | meaning | range | unit |
/// |---|---|---|---|---|
/// | `kind` | `ideal` | `ideal`: x(k) + ε(k); `rig`: encoder angles, backward-difference velocities, + ε(k) | | |
/// | `countsPerRevolution` | 2048 | encoder resolution c of the rig: angles are read in steps of 2π/c | 16 … 2²⁴ | counts |
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct MeasurementConfig {
    /// `ideal` or `rig`.
    pub kind: MeasurementKind,
    /// Encoder counts per revolution (rig only).
    pub counts_per_revolution: u32,
}

impl Default for MeasurementConfig {
    fn default() -> Self {
        MeasurementConfig { kind: MeasurementKind::Ideal, counts_per_revolution: DEFAULT_COUNTS_PER_REVOLUTION }
    }
}

/// Default encoder resolution of the rig measurement (a common incremental encoder).
pub const DEFAULT_COUNTS_PER_REVOLUTION: u32 = 2048;
/// Range of [`MeasurementConfig::counts_per_revolution`].
pub const COUNTS_PER_REVOLUTION_RANGE: (u32, u32) = (16, 1 << 24);

/// Input saturation: when enabled, each applied input u1, u2 is clipped to `±limit` before it
/// reaches the robot, and the recorded input is the clipped one (what a rig logs).
///
/// # Parameters
/// | field | default | meaning | range | unit |
/// |---|---|---|---|---|
/// | `enabled` | false | clip the inputs | | |
/// | `limit` | 1 | the clipping level, per input (the default experiment peaks at \|u1\| ≈ 1.5 V) | > 0 … 1000 | V |
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct SaturationConfig {
    /// Whether the inputs are clipped.
    pub enabled: bool,
    /// The limit (V).
    pub limit: f64,
}

impl Default for SaturationConfig {
    fn default() -> Self {
        SaturationConfig { enabled: false, limit: 1.0 }
    }
}

impl SaturationConfig {
    /// The limit when saturation is enabled.
    pub fn active_limit(&self) -> Option<f64> {
        self.enabled.then_some(self.limit)
    }
}

/// Which integrator advances the robot over each sample (the experiment's and the plant runs'
/// of [`crate::studies::validation`]); see [`crate::integrator`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum IntegratorKind {
    /// Exponential Runge–Kutta (ETD3RK, \[CM02\]) on the upright linearisation, with graded,
    /// error-controlled steps ([`ExponentialConfig`]).
    #[default]
    Exponential,
    /// Classical RK4 with `substeps` equal steps per sample: the reference.
    Rk4,
}

/// The exponential integrator's steps (see [`crate::integrator`]).
///
/// # Parameters
/// | field | default | meaning | range | unit |
/// |---|---|---|---|---|
/// | `steps` | 7 | base steps per sample, growing by 1.25 from the sample start | 1 … 1000 | |
/// | `tolerance` | 5e-8 | a step whose estimated local error (largest over the six states) exceeds this is halved, at most 4 times | 1e-14 … 1 | rad, rad/s |
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct ExponentialConfig {
    /// Base steps per sample.
    pub steps: usize,
    /// Local error tolerance (rad, rad/s).
    pub tolerance: f64,
}

/// Default base steps of the exponential integrator; with [`DEFAULT_EXPONENTIAL_TOLERANCE`] they
/// keep every sample of every preset (true and measured feedback, with and without saturation)
/// and of the plant runs from 5° to 29° at least as close to a 4000-substep RK4 reference as RK4
/// with 40 substeps is (`tests/suite/integrator.rs`).
pub const DEFAULT_EXPONENTIAL_STEPS: usize = 7;
/// Default local error tolerance of the exponential integrator (rad, rad/s).
pub const DEFAULT_EXPONENTIAL_TOLERANCE: f64 = 5e-8;

impl Default for ExponentialConfig {
    fn default() -> Self {
        ExponentialConfig { steps: DEFAULT_EXPONENTIAL_STEPS, tolerance: DEFAULT_EXPONENTIAL_TOLERANCE }
    }
}

/// Kind of exciting signal v.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum ExcitationKind {
    /// Independent uniform samples on `[−a_i, a_i]`.
    #[default]
    Random,
    /// Linear chirp `a_i cos(2π (f0 t + (f1 − f0) t² / (2 t1)))`, `t1 = K h`.
    Chirp,
}

/// The exciting signal v of eq. (5).
///
/// # Parameters
/// | field | default | meaning | range | unit |
/// |---|---|---|---|---|
/// | `kind` | `random` | `random` or `chirp` | | |
/// | `amplitude` | `[0.5, 0.1]` | `a_1`, `a_2` for v1, v2 | ≥ 0 | V |
/// | `chirpStart` | 0 | chirp start frequency f0 | 0 … 1/(2h) | Hz |
/// | `chirpEnd` | 1 | chirp end frequency f1 | 0 … 1/(2h) | Hz |
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct ExcitationConfig {
    /// `random` or `chirp`.
    pub kind: ExcitationKind,
    /// Amplitudes `[a1, a2]` (V).
    pub amplitude: Vec<f64>,
    /// Chirp start frequency f0 (Hz).
    pub chirp_start: f64,
    /// Chirp end frequency f1 (Hz).
    pub chirp_end: f64,
}

impl Default for ExcitationConfig {
    fn default() -> Self {
        ExcitationConfig { kind: ExcitationKind::Random, amplitude: vec![0.5, 0.1], chirp_start: 0.0, chirp_end: 1.0 }
    }
}

/// Data window: samples `start … start + length` of the record (i and N of eq. (12)).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct Window {
    /// First sample i.
    pub start: usize,
    /// Number of transitions N.
    pub length: usize,
}

impl Default for Window {
    fn default() -> Self {
        Window { start: 50, length: 400 }
    }
}

/// Seeds of the two random streams. The generator for the excitation is seeded with
/// `(1 << 32) | excitation` and the one for the noise with `(2 << 32) | noise` (see
/// [`crate::rng`]), so the streams never coincide and changing the noise never changes the
/// excitation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct Seeds {
    /// Seed of the random exciting signal.
    pub excitation: u32,
    /// Seed of the measurement noise.
    pub noise: u32,
}

impl Default for Seeds {
    fn default() -> Self {
        Seeds { excitation: 1, noise: 1 }
    }
}

/// The closed-loop experiment of Sec. 4.3.
///
/// # Parameters
/// | field | default | meaning | range | unit |
/// |---|---|---|---|---|
/// | `samples` | 460 | record length K | 10 … 100 000 | samples |
/// | `integrator` | `exponential` | `exponential` (ETD3RK on the upright linearisation, graded error-controlled steps) or `rk4` (the reference) | | |
/// | `exponential` | `{steps: 7, tolerance: 5e-8}` | the exponential integrator's base steps per sample and local error tolerance ([`ExponentialConfig`]) | steps 1 … 1000 | rad, rad/s |
/// | `substeps` | 40 | RK4 steps per sample (`integrator` = `rk4`) | 1 … 1000 | |
/// | `feedback` | `true` | feedback from the `true` or `measured` state (in rig mode the rig's reading) | | |
/// | `measurement` | `{kind: ideal, countsPerRevolution: 2048}` | how the robot is measured: the true state, or as a rig does (encoder angles, backward-difference velocities; see [`MeasurementConfig`]) | counts 16 … 2²⁴ | counts |
/// | `saturation` | `{enabled: false, limit: 1}` | clip each applied input to ±limit; the recorded input is the clipped one ([`SaturationConfig`]) | limit > 0 … 1000 | V |
/// | `noiseStd` | `[1e-3, 1e-4, 0, 0, 1e-4, 0]` | σ of the Gaussian noise on θw, θb, θ̇w, θ̇b, φ, φ̇ (in rig mode added to the rig's reading) | ≥ 0 | rad, rad/s |
/// | `noiseScale` | 1 | multiplies every σ | ≥ 0 | |
/// | `window` | `{start: 50, length: 400}` | data window i, N | start + length ≤ K | samples |
/// | `seeds` | `{excitation: 1, noise: 1}` | random seeds | 0 … 2³²−1 | |
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct ExperimentConfig {
    /// Number of samples K.
    pub samples: usize,
    /// The integrator.
    pub integrator: IntegratorKind,
    /// The exponential integrator's steps.
    pub exponential: ExponentialConfig,
    /// RK4 substeps per sampling period (integrator `rk4`).
    pub substeps: usize,
    /// Feedback source.
    pub feedback: Feedback,
    /// How the robot is measured.
    pub measurement: MeasurementConfig,
    /// Input saturation.
    pub saturation: SaturationConfig,
    /// Exciting signal.
    pub excitation: ExcitationConfig,
    /// Standard deviation of the measurement noise per state (6 values).
    pub noise_std: Vec<f64>,
    /// Common factor on all standard deviations.
    pub noise_scale: f64,
    /// Data window.
    pub window: Window,
    /// Random seeds.
    pub seeds: Seeds,
}

/// Default RK4 substeps per sample (integrator `rk4`); chosen by the convergence test in
/// `tests/` (stays within 1e-7 of a 2000-substep reference over the whole default experiment,
/// and reproduces the noiseless column (a) of Table 2, whose δλ(Ad2) is set by the integration
/// error).
pub const DEFAULT_SUBSTEPS: usize = 40;

impl Default for ExperimentConfig {
    fn default() -> Self {
        ExperimentConfig {
            samples: 460,
            integrator: IntegratorKind::Exponential,
            exponential: ExponentialConfig::default(),
            substeps: DEFAULT_SUBSTEPS,
            feedback: Feedback::True,
            measurement: MeasurementConfig::default(),
            saturation: SaturationConfig::default(),
            excitation: ExcitationConfig::default(),
            noise_std: vec![1e-3, 1e-4, 0.0, 0.0, 1e-4, 0.0],
            noise_scale: 1.0,
            window: Window::default(),
            seeds: Seeds::default(),
        }
    }
}

impl ExperimentConfig {
    /// The integrator these settings select, with its parameters.
    pub fn integrator(&self) -> Integrator {
        match self.integrator {
            IntegratorKind::Rk4 => Integrator::Rk4 { substeps: self.substeps },
            IntegratorKind::Exponential => Integrator::Exponential { steps: self.exponential.steps, tolerance: self.exponential.tolerance },
        }
    }
}

/// The prefilter of eqs. (31)–(35).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct PrefilterConfig {
    /// Whether the selected solve uses the prefilter.
    pub enabled: bool,
    /// Order M of the moving average (1 = none).
    pub order: usize,
}

impl Default for PrefilterConfig {
    fn default() -> Self {
        PrefilterConfig { enabled: true, order: 6 }
    }
}

impl PrefilterConfig {
    /// The prefilter order of the selected solve: `order` when the prefilter is enabled, else 1
    /// (none).
    pub fn selected_order(&self) -> usize {
        if self.enabled {
            self.order
        } else {
            1
        }
    }
}

/// Solver choice.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct SolverConfig {
    /// `ls` or `tls`.
    pub method: Method,
    /// Prefilter.
    pub prefilter: PrefilterConfig,
}

/// Everything a run depends on. The default is the paper's main setting, Table 2 column (d).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct Config {
    /// Robot parameters (Table 1).
    pub robot: RobotParams,
    /// Sampling period h (s).
    pub sampling_period: f64,
    /// The nominal model divides the inertias J1, J2 by this (1.1 = the paper's "10 %").
    pub nominal_inertia_divisor: f64,
    /// Initial gains F1 (1×4), F2 (1×2) of eq. (64), used to record the data.
    pub initial_gain: PerSubsystem<Vec<f64>>,
    /// Desired poles Λ1 (4), Λ2 (2), eqs. (62)–(63).
    pub desired_poles: PerSubsystem<Vec<Pole>>,
    /// Target realisation (Ad, Bd).
    pub target: TargetConfig,
    /// The closed-loop experiment.
    pub experiment: ExperimentConfig,
    /// The solver.
    pub solver: SolverConfig,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            robot: RobotParams::default(),
            sampling_period: 0.1,
            nominal_inertia_divisor: 1.1,
            initial_gain: PerSubsystem { sub1: vec![1.5216, 124.181, 2.3915, 18.3089], sub2: vec![-6.2764, -0.0646] },
            desired_poles: PerSubsystem {
                sub1: vec![Pole::Real(6.0355e-5), Pole::Real(0.5253), Pole::Real(0.5745), Pole::Real(0.7630)],
                sub2: vec![Pole::Real(6.0426e-5), Pole::Real(0.7835)],
            },
            target: TargetConfig::default(),
            experiment: ExperimentConfig::default(),
            solver: SolverConfig::default(),
        }
    }
}

/// Largest input saturation limit (V).
pub const MAX_SATURATION_LIMIT: f64 = 1000.0;

/// Largest work one experiment may take, in RK4 steps (`samples × substeps`; an exponential
/// step counts as 2, see [`Integrator::work_per_sample`]).
pub const MAX_INTEGRATION_STEPS: usize = 2_000_000;

/// Range of [`ExponentialConfig::tolerance`].
pub const EXPONENTIAL_TOLERANCE_RANGE: (f64, f64) = (1e-14, 1.0);

/// A configuration that passed [`Config::validate`]: typed, checked, ready to run.
#[derive(Debug, Clone)]
pub struct ValidConfig {
    /// The configuration as given.
    pub config: Config,
    /// Initial gains as 1 × n matrices.
    pub initial_gain: [DMatrix<f64>; 2],
    /// Desired poles per subsystem (for `explicit`, the eigenvalues of `Ad`).
    pub poles: [Vec<C64>; 2],
    /// Explicit target pairs, when `target.kind` is `explicit`.
    pub explicit: Option<[(DMatrix<f64>, DMatrix<f64>); 2]>,
    /// Effective noise standard deviations (`noiseStd × noiseScale`).
    pub noise_std: [f64; 6],
    /// Prefilter order of the selected solve (1 when the prefilter is off).
    pub selected_order: usize,
    /// The integrator of the experiment and of the plant runs.
    pub integrator: Integrator,
}

const SUB_STATES: [usize; 2] = [4, 2];
const SUB_NAMES: [&str; 2] = ["sub1", "sub2"];

fn check_number(field: &str, v: f64, lo: f64, hi: f64, unit: &str) -> Result<()> {
    if !(v.is_finite() && v >= lo && v <= hi) {
        return Err(Error::invalid(field, format!("must be between {} and {}{unit} (got {})", Num(lo), Num(hi), Num(v))));
    }
    Ok(())
}

fn check_count(field: &str, v: usize, lo: usize, hi: usize) -> Result<()> {
    if v < lo || v > hi {
        return Err(Error::invalid(field, format!("must be between {lo} and {hi} (got {v})")));
    }
    Ok(())
}

/// Converts an array of rows into a matrix of the stated shape, naming `field` on mismatch.
pub fn matrix_from_rows(rows: &[Vec<f64>], n_rows: usize, n_cols: usize, field: &str) -> Result<DMatrix<f64>> {
    if rows.len() != n_rows {
        return Err(Error::invalid(field, format!("must have {n_rows} rows (got {})", rows.len())));
    }
    for (i, r) in rows.iter().enumerate() {
        if r.len() != n_cols {
            return Err(Error::invalid(field, format!("row {i} must have {n_cols} entries (got {})", r.len())));
        }
        if let Some(j) = r.iter().position(|x| !x.is_finite()) {
            return Err(Error::invalid(field, format!("has a non-finite value at row {i}, column {j}")));
        }
    }
    Ok(DMatrix::from_fn(n_rows, n_cols, |i, j| rows[i][j]))
}

/// Any-shape array of rows to a matrix (all rows equally long, values finite).
pub fn matrix_from_ragged(rows: &[Vec<f64>], field: &str) -> Result<DMatrix<f64>> {
    let cols = rows.first().map(|r| r.len()).unwrap_or(0);
    if rows.is_empty() || cols == 0 {
        return Err(Error::invalid(field, "must be a non-empty array of rows"));
    }
    matrix_from_rows(rows, rows.len(), cols, field)
}

/// A matrix as an array of rows.
pub fn rows_of(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows()).map(|i| m.row(i).iter().copied().collect()).collect()
}

impl Config {
    /// Checks every field and converts to typed values.
    ///
    /// # Errors
    /// [`Error::Invalid`] naming the first offending field (its JSON path) and value.
    pub fn validate(&self) -> Result<ValidConfig> {
        self.robot.validate().map_err(|e| e.in_field("robot"))?;
        check_number("samplingPeriod", self.sampling_period, 1e-4, 10.0, " s")?;
        check_number("nominalInertiaDivisor", self.nominal_inertia_divisor, 0.1, 10.0, "")?;
        let mut gains = Vec::new();
        for (s, g) in self.initial_gain.pair().into_iter().enumerate() {
            let field = format!("initialGain.{}", SUB_NAMES[s]);
            if g.len() != SUB_STATES[s] {
                return Err(Error::invalid(field, format!("must have {} entries (got {})", SUB_STATES[s], g.len())));
            }
            if let Some(x) = g.iter().find(|x| !x.is_finite()) {
                return Err(Error::invalid(field, format!("has a non-finite entry ({})", Num(*x))));
            }
            gains.push(DMatrix::from_row_slice(1, g.len(), g));
        }
        let mut explicit = None;
        let mut poles: Vec<Vec<C64>> = Vec::new();
        if self.target.kind == TargetKind::Explicit {
            let pairs = self
                .target
                .explicit
                .as_ref()
                .ok_or_else(|| Error::invalid("target.explicit", "is required when target.kind is \"explicit\""))?;
            let mut out = Vec::new();
            for (s, pair) in pairs.pair().into_iter().enumerate() {
                let n = SUB_STATES[s];
                let base = format!("target.explicit.{}", SUB_NAMES[s]);
                let ad = matrix_from_rows(&pair.ad, n, n, &format!("{base}.ad"))?;
                let bd = matrix_from_rows(&pair.bd, n, 1, &format!("{base}.bd"))?;
                let eig = eigenvalues(&ad).map_err(|e| Error::invalid(format!("{base}.ad"), e.to_string()))?;
                if let Some(p) = eig.iter().find(|p| p.norm() >= 1.0) {
                    return Err(Error::invalid(
                        format!("{base}.ad"),
                        format!("has eigenvalue {} outside the unit circle; the target closed loop must be stable", crate::design::format_complex(*p)),
                    ));
                }
                let controllable = is_controllable(&ad, &bd)
                    .map_err(|e| Error::invalid(base.clone(), format!("(ad, bd) cannot be checked for controllability ({e}); are the entries of a sensible size?")))?;
                if !controllable {
                    return Err(Error::invalid(base, "(ad, bd) must be controllable"));
                }
                poles.push(eig);
                out.push((ad, bd));
            }
            let mut it = out.into_iter();
            if let (Some(a), Some(b)) = (it.next(), it.next()) {
                explicit = Some([a, b]);
            }
        } else {
            for (s, p) in self.desired_poles.pair().into_iter().enumerate() {
                let p: Vec<C64> = p.iter().map(|q| q.to_complex()).collect();
                validate_poles(&p, SUB_STATES[s], &format!("desiredPoles.{}", SUB_NAMES[s]))?;
                poles.push(p);
            }
        }
        let e = &self.experiment;
        check_count("experiment.samples", e.samples, 10, 100_000)?;
        check_count("experiment.substeps", e.substeps, 1, 1000)?;
        check_count("experiment.exponential.steps", e.exponential.steps, 1, 1000)?;
        let (lo, hi) = EXPONENTIAL_TOLERANCE_RANGE;
        check_number("experiment.exponential.tolerance", e.exponential.tolerance, lo, hi, " (rad, rad/s)")?;
        let integrator = e.integrator();
        if e.samples * integrator.work_per_sample() > MAX_INTEGRATION_STEPS {
            let (field, limit, what, per_sample) = match e.integrator {
                IntegratorKind::Rk4 => ("experiment.substeps", MAX_INTEGRATION_STEPS, "RK4 steps", e.substeps),
                IntegratorKind::Exponential => ("experiment.exponential.steps", MAX_INTEGRATION_STEPS / 2, "exponential steps", e.exponential.steps),
            };
            return Err(Error::invalid(
                field,
                format!("times experiment.samples must be at most {limit} {what}, about a second of computing (got {per_sample} × {})", e.samples),
            ));
        }
        if e.noise_std.len() != 6 {
            return Err(Error::invalid("experiment.noiseStd", format!("must have 6 entries, one per state (got {})", e.noise_std.len())));
        }
        for (i, &s) in e.noise_std.iter().enumerate() {
            check_number(&format!("experiment.noiseStd[{i}]"), s, 0.0, 1e3, "")?;
        }
        check_number("experiment.noiseScale", e.noise_scale, 0.0, 1e6, "")?;
        let (lo, hi) = COUNTS_PER_REVOLUTION_RANGE;
        let counts = e.measurement.counts_per_revolution;
        if !(lo..=hi).contains(&counts) {
            return Err(Error::invalid("experiment.measurement.countsPerRevolution", format!("must be between {lo} and {hi} counts (got {counts})")));
        }
        let limit = e.saturation.limit;
        if !(limit.is_finite() && limit > 0.0 && limit <= MAX_SATURATION_LIMIT) {
            return Err(Error::invalid("experiment.saturation.limit", format!("must be above 0 and at most {} V (got {})", Num(MAX_SATURATION_LIMIT), Num(limit))));
        }
        let ex = &e.excitation;
        if ex.amplitude.len() != 2 {
            return Err(Error::invalid("experiment.excitation.amplitude", format!("must have 2 entries (got {})", ex.amplitude.len())));
        }
        for (i, &a) in ex.amplitude.iter().enumerate() {
            check_number(&format!("experiment.excitation.amplitude[{i}]"), a, 0.0, 1e3, " V")?;
        }
        let nyquist = 0.5 / self.sampling_period;
        // The chirp band matters (and is checked) only when the chirp is selected.
        if ex.kind == ExcitationKind::Chirp {
            check_number("experiment.excitation.chirpStart", ex.chirp_start, 0.0, nyquist, " Hz (the Nyquist frequency)")?;
            check_number("experiment.excitation.chirpEnd", ex.chirp_end, 0.0, nyquist, " Hz (the Nyquist frequency)")?;
        }
        let w = &e.window;
        check_count("experiment.window.length", w.length, 1, e.samples)?;
        // Checked: `start + length` wraps for starts near usize::MAX (4294967295 in the
        // 32-bit WebAssembly module), which once let an out-of-range window through.
        if w.start.checked_add(w.length).is_none_or(|end| end > e.samples) {
            return Err(Error::invalid(
                "experiment.window.start",
                format!("plus window.length must not exceed experiment.samples = {} (got {} + {})", e.samples, w.start, w.length),
            ));
        }
        check_prefilter_order("solver.prefilter.order", self.solver.prefilter.order, w.length)?;
        let mut noise_std = [0.0; 6];
        for (i, s) in e.noise_std.iter().enumerate() {
            noise_std[i] = s * e.noise_scale;
        }
        let mut gi = gains.into_iter();
        let mut pi = poles.into_iter();
        let (Some(g1), Some(g2), Some(p1), Some(p2)) = (gi.next(), gi.next(), pi.next(), pi.next()) else {
            return Err(Error::Internal("validation lost a subsystem".into()));
        };
        Ok(ValidConfig {
            config: self.clone(),
            initial_gain: [g1, g2],
            poles: [p1, p2],
            explicit,
            noise_std,
            selected_order: self.solver.prefilter.selected_order(),
            integrator,
        })
    }

    /// Parses a JSON configuration. Missing fields at any depth take their defaults (the text is
    /// merged onto the default configuration; arrays are replaced whole); unknown fields are
    /// rejected.
    ///
    /// # Errors
    /// [`Error::Invalid`]: malformed JSON with its line and column, or serde's message naming
    /// the unknown or mistyped field.
    pub fn from_json(text: &str) -> Result<Config> {
        Config::from_value(parse_json(text, "config")?)
    }

    /// As [`Config::from_json`], from an already parsed JSON value.
    ///
    /// # Errors
    /// As [`Config::from_json`].
    pub fn from_value(value: serde_json::Value) -> Result<Config> {
        if !value.is_object() {
            return Err(Error::invalid("config", "must be a JSON object"));
        }
        let reference = serde_json::to_value(Config::default()).map_err(|e| Error::Internal(e.to_string()))?;
        let mut base = reference.clone();
        merge_json(&mut base, value);
        #[cfg(not(target_arch = "wasm32"))]
        {
            from_value_with_path(base, "config")
        }
        #[cfg(target_arch = "wasm32")]
        {
            // serde_path_to_error is left out of the module (size); the field is found instead by
            // putting back one leaf at a time: the leaf whose default value changes the error is the
            // one deserialisation stopped at.
            serde_json::from_value::<Config>(base.clone()).map_err(|e| {
                let message = e.to_string();
                let field = culprit(&base, &reference, &message).unwrap_or_else(|| "config".to_string());
                Error::invalid(field, format!("is not valid: {message}"))
            })
        }
    }
}

/// Parses JSON text a user supplied; a syntax error names `root`, the line and the column
/// (`input is not valid JSON: key must be a string at line 1 column 2`).
///
/// # Errors
/// [`Error::Invalid`] naming `root`.
pub fn parse_json(text: &str, root: &str) -> Result<serde_json::Value> {
    serde_json::from_str(text).map_err(|e| Error::invalid(root, format!("is not valid JSON: {e}")))
}

/// Deserialises JSON text, naming the path of a mistyped or unknown field in the error; a
/// syntax error gives its line and column (see [`parse_json`]).
///
/// # Errors
/// [`Error::Invalid`] naming the path.
pub fn parse_with_path<T: serde::de::DeserializeOwned>(text: &str, root: &str) -> Result<T> {
    from_value_with_path(parse_json(text, root)?, root)
}

/// Deserialises a parsed JSON value into `T`, naming the path of a mistyped or unknown field
/// (`experiment.window.length is not valid: invalid type: floating point 12.5, expected usize`);
/// an error at the top level is named `root` (`config`, `input`).
///
/// In the WebAssembly module the path is not tracked (see Cargo.toml) and such errors are named
/// `root`; the page checks types before it sends a configuration.
///
/// # Errors
/// [`Error::Invalid`] naming the path.
pub fn from_value_with_path<T: serde::de::DeserializeOwned>(value: serde_json::Value, root: &str) -> Result<T> {
    #[cfg(not(target_arch = "wasm32"))]
    {
        serde_path_to_error::deserialize(value).map_err(|e| {
            let path = e.path().to_string();
            let field = if path.is_empty() || path == "." { root.to_string() } else { path };
            Error::invalid(field, format!("is not valid: {}", e.into_inner()))
        })
    }
    #[cfg(target_arch = "wasm32")]
    {
        serde_json::from_value(value).map_err(|e| Error::invalid(root, format!("is not valid: {e}")))
    }
}

/// The path (`experiment.window.length`, `experiment.noiseStd[2]`) of the leaf of `value` that a
/// configuration's deserialisation error `message` is about: the first leaf (depth first) whose
/// replacement by `reference`'s value at the same path, or whose removal when `reference` has none
/// (an unknown field), changes or removes the error.
#[cfg(target_arch = "wasm32")]
fn culprit(value: &serde_json::Value, reference: &serde_json::Value, message: &str) -> Option<String> {
    use serde_json::Value;
    fn leaves(v: &Value, path: &mut Vec<Step>, out: &mut Vec<Vec<Step>>) {
        match v {
            Value::Object(m) if !m.is_empty() => {
                for (k, x) in m {
                    path.push(Step::Key(k.clone()));
                    leaves(x, path, out);
                    path.pop();
                }
            }
            Value::Array(a) if !a.is_empty() => {
                out.push(path.clone()); // the whole array (a wrong length)
                for (i, x) in a.iter().enumerate() {
                    path.push(Step::Index(i));
                    leaves(x, path, out);
                    path.pop();
                }
            }
            _ => out.push(path.clone()),
        }
    }
    #[derive(Clone)]
    enum Step {
        Key(String),
        Index(usize),
    }
    fn get<'a>(v: &'a Value, path: &[Step]) -> Option<&'a Value> {
        path.iter().try_fold(v, |v, s| match s {
            Step::Key(k) => v.get(k),
            Step::Index(i) => v.get(i),
        })
    }
    fn parent_mut<'a>(v: &'a mut Value, path: &[Step]) -> Option<&'a mut Value> {
        path.iter().try_fold(v, |v, s| match s {
            Step::Key(k) => v.get_mut(k),
            Step::Index(i) => v.get_mut(i),
        })
    }
    let mut all = Vec::new();
    leaves(value, &mut Vec::new(), &mut all);
    // Deepest first within each branch, so that a bad number is named rather than its array.
    all.sort_by_key(|p| std::cmp::Reverse(p.len()));
    for path in all {
        let (last, parents) = path.split_last()?;
        let mut candidate = value.clone();
        let parent = parent_mut(&mut candidate, parents)?;
        match (get(reference, &path), last, parent) {
            (Some(r), Step::Key(k), Value::Object(m)) => {
                m.insert(k.clone(), r.clone());
            }
            (None, Step::Key(k), Value::Object(m)) => {
                m.remove(k);
            }
            (Some(r), Step::Index(i), Value::Array(a)) => {
                if let Some(slot) = a.get_mut(*i) {
                    *slot = r.clone();
                }
            }
            _ => continue,
        }
        let changed = match serde_json::from_value::<Config>(candidate) {
            Ok(_) => true,
            Err(e) => e.to_string() != message,
        };
        if changed {
            let mut name = String::new();
            for s in &path {
                match s {
                    Step::Key(k) => {
                        if !name.is_empty() {
                            name.push('.');
                        }
                        name.push_str(k);
                    }
                    Step::Index(i) => name.push_str(&format!("[{i}]")),
                }
            }
            return Some(name);
        }
    }
    None
}

/// Deep merge of `patch` onto `base`: objects merge key by key, anything else replaces.
fn merge_json(base: &mut serde_json::Value, patch: serde_json::Value) {
    match (base, patch) {
        (serde_json::Value::Object(b), serde_json::Value::Object(p)) => {
            for (k, v) in p {
                match b.get_mut(&k) {
                    Some(slot) => merge_json(slot, v),
                    None => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (b, p) => *b = p,
    }
}

/// Identifier of a Table 2 column.
pub const COLUMNS: [&str; 6] = ["initial", "a", "b", "c", "d", "e"];

/// A named configuration reproducing one column of Table 2.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Preset {
    /// `initial`, `a` … `e`.
    pub id: String,
    /// Short label as in Table 2's header.
    pub label: String,
    /// What the column shows.
    pub description: String,
    /// The configuration.
    pub config: Config,
}

/// The six columns of Table 2 as presets. `initial` is the paper's experiment setting; its
/// Table 2 values are those of the nominal model and initial gain, which every run reports.
pub fn presets() -> Vec<Preset> {
    let base = Config::default();
    let make = |id: &str, label: &str, description: &str, noisy: bool, method: Method, pf: bool, kind: ExcitationKind| {
        let mut c = base.clone();
        if !noisy {
            c.experiment.noise_std = vec![0.0; 6];
        }
        c.solver.method = method;
        c.solver.prefilter.enabled = pf;
        c.experiment.excitation.kind = kind;
        Preset { id: id.into(), label: label.into(), description: description.into(), config: c }
    };
    vec![
        make("initial", "(initial)", "nominal model (J/1.1) and initial gain (64), before any data", true, Method::Tls, true, ExcitationKind::Random),
        make("a", "(a) noiseless, LS, random", "LS on noiseless data, random excitation", false, Method::Ls, false, ExcitationKind::Random),
        make("b", "(b) noisy, LS, random", "LS on noisy data, random excitation", true, Method::Ls, false, ExcitationKind::Random),
        make("c", "(c) noisy, TLS, random", "TLS on noisy data, random excitation", true, Method::Tls, false, ExcitationKind::Random),
        make("d", "(d) noisy, TLS+PF, random", "TLS with the M = 6 prefilter, random excitation", true, Method::Tls, true, ExcitationKind::Random),
        make("e", "(e) noisy, TLS+PF, chirp", "TLS with the M = 6 prefilter, chirp excitation", true, Method::Tls, true, ExcitationKind::Chirp),
    ]
}

/// The preset with identifier `id`.
///
/// # Errors
/// [`Error::Invalid`] for an unknown identifier.
pub fn preset(id: &str) -> Result<Preset> {
    presets()
        .into_iter()
        .find(|p| p.id == id)
        .ok_or_else(|| Error::invalid("preset", format!("must be one of initial, a, b, c, d, e (got \"{id}\")")))
}

/// A robot preset as a configuration runs it: the preset's parameters and the initial gain the
/// experiment records with.
///
/// The gain is the configuration's own (for the defaults, the paper's eq. (64)) when it
/// stabilises both the preset's true model (eq. (60)) and its nominal model (eq. (61)) at the
/// configuration's sampling period; otherwise it is the preset's gain of [`PRESET_GAINS`], the
/// LQR design of the paper's Sec. 4.2 on the preset's nominal model, and `gainSource` says so. A
/// preset thus never yields an experiment in which the body falls for want of a gain.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct RobotSetting {
    /// The preset's identifier (see [`crate::robot::PRESET_IDS`]).
    pub id: String,
    /// Short label.
    pub label: String,
    /// Which parameters differ from Table 1.
    pub description: String,
    /// The parameters.
    pub robot: RobotParams,
    /// The initial gains F1, F2.
    pub initial_gain: PerSubsystem<Vec<f64>>,
    /// `config` (the configuration's gain stabilises the preset) or `lqr` (designed for it).
    pub gain_source: String,
    /// Spectral radii of the true closed loops A + B F with that gain, per subsystem.
    pub true_spectral_radius: [f64; 2],
}

/// The initial gains (F1, F2) of the robot presets that the paper's gain (eq. (64)) does not
/// stabilise: [`crate::design::lqr_design`] with [`crate::design::LqrWeights::default`] (the
/// weights that give eq. (64)) on the preset's nominal model at h = 0.1 s and J ÷ 1.1, as `ddpp
/// lqr` prints it for `{"robot": …}` of the preset (a test recomputes each). They are stored, not
/// designed at run time, so that the LQR iteration stays out of the page's module.
pub const PRESET_GAINS: [(&str, [f64; 4], [f64; 2]); 1] =
    [("taller", [1.6658099924819019, 175.14410578326957, 2.5994588537236827, 31.670632844738208], [-6.27613212136065, -0.06458741171240549])];

/// Spectral radii of `A + B F` on the true and the nominal models of `robot` at the sampling
/// period and nominal divisor of `base`, with the gains `gain`.
fn closed_loop_radii(base: &Config, robot: &RobotParams, gain: &PerSubsystem<Vec<f64>>) -> Result<([f64; 2], [f64; 2])> {
    let truth = crate::robot::discrete_models(robot, 1.0, base.sampling_period)?;
    let nominal = crate::robot::discrete_models(robot, base.nominal_inertia_divisor, base.sampling_period)?;
    let mut radii = ([0.0; 2], [0.0; 2]);
    for (s, g) in gain.pair().into_iter().enumerate() {
        if g.len() != SUB_STATES[s] {
            return Err(Error::invalid(format!("initialGain.{}", SUB_NAMES[s]), format!("must have {} entries (got {})", SUB_STATES[s], g.len())));
        }
        let f = DMatrix::from_row_slice(1, g.len(), g);
        radii.0[s] = crate::design::spectral_radius(&(&truth[s].a + &truth[s].b * &f))?;
        radii.1[s] = crate::design::spectral_radius(&(&nominal[s].a + &nominal[s].b * &f))?;
    }
    Ok(radii)
}

/// Every robot preset of [`crate::robot::presets`] as `base` would run it (see [`RobotSetting`]).
///
/// # Errors
/// When `base`'s sampling period, divisor or gain cannot be used, naming the field.
pub fn robot_settings(base: &Config) -> Result<Vec<RobotSetting>> {
    check_number("samplingPeriod", base.sampling_period, 1e-4, 10.0, " s")?;
    check_number("nominalInertiaDivisor", base.nominal_inertia_divisor, 0.1, 10.0, "")?;
    crate::robot::presets().into_iter().map(|p| robot_setting(base, p)).collect()
}

/// One robot preset as `base` would run it (see [`RobotSetting`]).
fn robot_setting(base: &Config, p: crate::robot::RobotPreset) -> Result<RobotSetting> {
    let stable = |r: [f64; 2]| r.iter().all(|x| *x < 1.0);
    let (truth, nominal) = closed_loop_radii(base, &p.params, &base.initial_gain)?;
    let (initial_gain, gain_source, truth) = if stable(truth) && stable(nominal) {
        (base.initial_gain.clone(), "config", truth)
    } else {
        let stored = PRESET_GAINS.iter().find(|(id, _, _)| *id == p.id).map(|(_, g1, g2)| PerSubsystem { sub1: g1.to_vec(), sub2: g2.to_vec() });
        let designed_for = (base.sampling_period - 0.1).abs() < 1e-12 && (base.nominal_inertia_divisor - 1.1).abs() < 1e-12;
        let gain = stored.filter(|_| designed_for).ok_or_else(|| {
            Error::invalid(
                "initialGain",
                format!(
                    "does not stabilise the robot preset \"{}\" (true closed-loop spectral radii {}, {}); design one for it with `ddpp lqr`",
                    p.id,
                    Sig(truth[0], 3),
                    Sig(truth[1], 3)
                ),
            )
        })?;
        let (truth, _) = closed_loop_radii(base, &p.params, &gain)?;
        (gain, "lqr", truth)
    };
    Ok(RobotSetting {
        id: p.id.into(),
        label: p.label.into(),
        description: p.description.into(),
        robot: p.params,
        initial_gain,
        gain_source: gain_source.into(),
        true_spectral_radius: truth,
    })
}

impl Config {
    /// This configuration with robot preset `id` (its parameters, and its gain when the
    /// configuration's does not stabilise it; see [`RobotSetting`]).
    ///
    /// # Errors
    /// [`Error::Invalid`] naming `robotPreset` for an unknown identifier, or the field of `self`
    /// that cannot be used.
    pub fn with_robot_preset(&self, id: &str) -> Result<Config> {
        let preset = crate::robot::preset(id)?;
        check_number("samplingPeriod", self.sampling_period, 1e-4, 10.0, " s")?;
        check_number("nominalInertiaDivisor", self.nominal_inertia_divisor, 0.1, 10.0, "")?;
        let setting = robot_setting(self, preset)?;
        Ok(Config { robot: setting.robot, initial_gain: setting.initial_gain, ..self.clone() })
    }
}
