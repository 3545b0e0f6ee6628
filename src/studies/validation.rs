//! The identified controller on the plant: every gain of a run (each solve's F, the initial gain
//! F0 and the exact model-based gain that places the desired poles on the true linear model) is
//! applied to the *nonlinear* robot of eq. (50) from a tilted start with no excitation, and judged:
//! does the robot stay up, how fast does the body settle, how far does it swing past upright. The
//! true linear model's response is computed beside it, so the effect of the nonlinearity shows,
//! and so is the prediction of the model each gain was designed on (the identified model for an
//! identified gain), so a model that says "fine" while the robot falls shows too.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use crate::config::Config;
use crate::design::{place_multi, spectral_radius};
use crate::error::{Error, Result};
use crate::experiment::{models, RunResult, Series};
use crate::integrator::{Integrator, Propagator};
use crate::robot::SUBSYSTEM_STATES;

/// What to simulate.
///
/// # Parameters
/// | field | default | meaning | range | unit |
/// |---|---|---|---|---|
/// | `tiltDeg` | 5 | initial body tilt θb(0) | −60 … 60, ≠ 0 | ° |
/// | `horizon` | 10 | simulated time | 0.5 … 120 | s |
/// | `boundDeg` | 30 | the robot "falls" when \|θb\| exceeds this | 1 … 89 | ° |
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct ValidationSettings {
    /// Initial tilt of the body θb(0), degrees.
    pub tilt_deg: f64,
    /// Simulated time, seconds.
    pub horizon: f64,
    /// Fall bound on |θb|, degrees.
    pub bound_deg: f64,
}

impl Default for ValidationSettings {
    fn default() -> Self {
        ValidationSettings { tilt_deg: 5.0, horizon: 10.0, bound_deg: 30.0 }
    }
}

/// The range of each setting, `(field, lowest, highest, unit)`, in the order of the table above;
/// [`ValidationSettings::validate`] checks them.
pub const SETTING_RANGES: [(&str, f64, f64, &str); 3] = [("tiltDeg", -60.0, 60.0, "°"), ("horizon", 0.5, 120.0, "s"), ("boundDeg", 1.0, 89.0, "°")];

impl ValidationSettings {
    /// Checks the ranges, naming the field.
    ///
    /// # Errors
    /// [`Error::Invalid`] naming `validation.<field>` and the value.
    pub fn validate(&self) -> Result<()> {
        let check = |(name, lo, hi, _): (&str, f64, f64, &str), v: f64| -> Result<()> {
            if !(v.is_finite() && v >= lo && v <= hi) {
                return Err(Error::invalid(format!("validation.{name}"), format!("must be between {} and {} (got {})", crate::error::Num(lo), crate::error::Num(hi), crate::error::Num(v))));
            }
            Ok(())
        };
        check(SETTING_RANGES[0], self.tilt_deg)?;
        if self.tilt_deg.abs() < 1e-6 {
            return Err(Error::invalid("validation.tiltDeg", "must not be 0: an upright start shows nothing"));
        }
        check(SETTING_RANGES[1], self.horizon)?;
        check(SETTING_RANGES[2], self.bound_deg)?;
        if self.bound_deg <= self.tilt_deg.abs() {
            return Err(Error::invalid("validation.boundDeg", format!("must exceed the initial tilt |{}|°", crate::error::Num(self.tilt_deg))));
        }
        Ok(())
    }
}

/// Which gain a validation run applies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GainKind {
    /// A gain identified from the data (a solve of the run).
    Identified,
    /// The initial gain F0 that recorded the data.
    Initial,
    /// The exact model-based gain: the desired poles placed on the true linear model.
    Model,
}

/// The verdict on one gain.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Verdict {
    /// |θb| stayed below the bound for the whole horizon.
    pub stays_up: bool,
    /// When |θb| first exceeded the bound (s), if it did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fall_time: Option<f64>,
    /// Time after which |θb| stays within 2 % of |θb(0)| (s), if it settles within the horizon.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub settling_time: Option<f64>,
    /// Largest swing past upright, opposite to the initial tilt, in percent of |θb(0)|.
    pub overshoot_percent: f64,
    /// Largest |θb| from [`LATE_PEAK_FROM`] on (degrees): what is left of the swing once the
    /// start is over (the largest |θb| overall is the initial tilt for any gain that holds the
    /// body). Absent when the robot fell or the horizon ends before [`LATE_PEAK_FROM`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub late_peak_deg: Option<f64>,
    /// The θb predicted by the model the gain was designed on ([`ValidationRun::theta_b_predicted`])
    /// stays finite and within the fall bound over the whole horizon, and that model's closed
    /// loop is stable (spectral radius below 1): "the model says it is fine". With `stays_up`
    /// false: the model says it is fine, the robot falls.
    pub model_stays_up: bool,
    /// The predicted θb stays finite and within the fall bound over the horizon, whether or not
    /// the model's closed loop is stable. True with `model_stays_up` false: the prediction
    /// stays in the bound (the dashed line shows no fall) but the model is unstable.
    #[serde(default)]
    pub model_within_bound: bool,
}

/// The time (s) from which [`Verdict::late_peak_deg`] reads the largest |θb|.
pub const LATE_PEAK_FROM: f64 = 1.0;

/// One gain on the plant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct ValidationRun {
    /// `F0`, `model`, or the solve's label (`TLS+PF`, `2-step`, …).
    pub label: String,
    /// Identified, initial or model-based.
    pub kind: GainKind,
    /// Gains F1 (1×4) and F2 (1×2) applied.
    pub gains: [Vec<f64>; 2],
    /// States of the nonlinear robot per sample (6), until the end or the fall.
    pub states: Series,
    /// θb of the linear closed loop `x(k+1) = (A + BF) x(k)` with the true discrete model (rad).
    pub theta_b_linear: Vec<f64>,
    /// θb predicted by the model the gain was designed on, `x(k+1) = (Â + B̂F) x(k)` (rad): the
    /// identified model (Â1, B̂1) for an identified gain, the nominal model for F0, the true
    /// linear model for the model-based gain.
    pub theta_b_predicted: Vec<f64>,
    /// The verdict.
    pub verdict: Verdict,
}

/// The identified controllers on the plant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct ValidationResult {
    /// The settings used.
    pub settings: ValidationSettings,
    /// Sample times 0 … horizon (s).
    pub time: Vec<f64>,
    /// One run per gain: the model-based gain, F0, then each solve that produced a gain for
    /// both subsystems.
    pub runs: Vec<ValidationRun>,
    /// Solves without a gain for both subsystems, with the reason.
    pub skipped: Vec<(String, String)>,
}

/// Most integration work of one gain's run on the plant, in RK4 steps (samples × RK4 substeps,
/// or samples × 2 × exponential steps, see [`Integrator::work_per_sample`]): the page validates
/// on every change while its tab is shown, so the horizon is bounded by the work it costs (the
/// default, 100 samples × 7 exponential steps, counts 1400; the cap takes ~15 ms per gain
/// natively with RK4).
pub const MAX_VALIDATION_STEPS: usize = 200_000;

/// Judges a θb trajectory (rad) sampled at `h` (s) from tilt `theta0` (rad).
pub fn verdict(theta_b: &[f64], h: f64, theta0: f64, bound: f64, horizon_samples: usize) -> Verdict {
    let fall = theta_b.iter().position(|x| !x.is_finite() || x.abs() > bound);
    let stays_up = fall.is_none() && theta_b.len() > horizon_samples;
    let band = 0.02 * theta0.abs();
    let settling = if stays_up {
        match theta_b.iter().rposition(|x| x.abs() > band) {
            None => Some(0.0),
            Some(k) if k + 1 < theta_b.len() => Some((k + 1) as f64 * h),
            Some(_) => None,
        }
    } else {
        None
    };
    let sign = theta0.signum();
    let past = theta_b.iter().filter(|x| x.is_finite()).map(|x| (-x * sign).max(0.0)).fold(0.0, f64::max);
    // the first sample at or after LATE_PEAK_FROM (a hair of tolerance for k·h rounding)
    let from = (LATE_PEAK_FROM / h - 1e-9).ceil().max(0.0) as usize;
    let late_peak = (stays_up && from < theta_b.len()).then(|| theta_b[from..].iter().map(|x| x.abs()).fold(0.0, f64::max).to_degrees());
    Verdict {
        stays_up,
        fall_time: fall.map(|k| k as f64 * h),
        settling_time: settling,
        overshoot_percent: 100.0 * past / theta0.abs(),
        late_peak_deg: late_peak,
        model_stays_up: false,
        model_within_bound: false,
    }
}

/// What the model a gain was designed on says beside what the robot does, in words:
/// "the model says it is fine, the robot falls" when its prediction stays within the bound, its
/// closed loop is stable and the robot falls ([`Verdict::model_stays_up`], [`Verdict::stays_up`]).
/// A prediction within the bound from an unstable model is said as such
/// ([`Verdict::model_within_bound`]): the dashed line shows no fall, the model is not fine.
pub fn model_reading(v: &Verdict) -> &'static str {
    match (v.model_stays_up, v.model_within_bound, v.stays_up) {
        (true, _, false) => "the model says it is fine, the robot falls",
        (true, _, true) => "the model says it is fine, and the robot stays up",
        (false, true, false) => "the model's prediction stays within the bound over the horizon, but its closed loop is unstable; the robot falls",
        (false, true, true) => "the model's prediction stays within the bound over the horizon, but its closed loop is unstable; the robot stays up",
        (false, false, false) => "the model predicts the fall too",
        (false, false, true) => "the model predicts a fall, the robot stays up",
    }
}

/// Whether the model's closed loop `a + b f` (subsystem 1) is stable, spectral radius below 1:
/// a prediction that stays within the bound over the horizon but grows after it is not "fine".
/// A failed eigenvalue check counts as not stable (the page then does not say "fine").
fn model_settles(a: &DMatrix<f64>, b: &DMatrix<f64>, f: &DMatrix<f64>) -> bool {
    if a.shape() != (4, 4) || b.nrows() != 4 || b.ncols() != f.nrows() || f.ncols() != 4 {
        return false;
    }
    spectral_radius(&(a + b * f)).is_ok_and(|r| r < 1.0)
}

/// Whether a predicted θb (rad) stays finite and within `bound` for `horizon_samples` samples.
fn within(theta_b: &[f64], bound: f64, horizon_samples: usize) -> bool {
    theta_b.len() > horizon_samples && theta_b.iter().all(|x| x.is_finite() && x.abs() <= bound)
}

/// Where the closed loop of [`closed_loop`] stops: a state overflowed or |θb| passed `stop`.
fn stopped(x: &[f64], stop: f64) -> bool {
    x.iter().any(|s| !s.is_finite()) || x.get(1).is_none_or(|t| t.abs() > stop)
}

/// One sampling period of the nonlinear robot from `x` under `u = F x` (held over the period),
/// by the experiment's integrator.
fn sample_step(propagator: &Propagator, gains: &[DMatrix<f64>; 2], x: [f64; 6]) -> [f64; 6] {
    let u1: f64 = gains[0].iter().zip(SUBSYSTEM_STATES[0]).map(|(f, &i)| f * x[i]).sum();
    let u2: f64 = gains[1].iter().zip(SUBSYSTEM_STATES[1]).map(|(f, &i)| f * x[i]).sum();
    propagator.sample(&x, &[u1, u2])
}

/// Simulates the nonlinear robot from `x0` under `u = F x` (no excitation) for `samples`
/// samples with the experiment's integrator, stopping early when |θb| exceeds `stop` or the state
/// overflows. Returns the states per sample (sample-major, 6 each), `samples + 1` of them unless
/// it stopped.
pub fn closed_loop(propagator: &Propagator, gains: &[DMatrix<f64>; 2], x0: [f64; 6], samples: usize, stop: f64) -> Vec<f64> {
    let mut x = x0;
    let mut out = Vec::with_capacity(6 * (samples + 1));
    out.extend_from_slice(&x);
    for _ in 0..samples {
        x = sample_step(propagator, gains, x);
        out.extend_from_slice(&x);
        if stopped(&x, stop) {
            break;
        }
    }
    out
}

/// θb of the linear closed loop `x(k+1) = (a + b F1) x(k)` of subsystem 1, from `x0`.
fn linear_theta_b(a: &DMatrix<f64>, b: &DMatrix<f64>, gains: &[DMatrix<f64>; 2], x0: [f64; 6], samples: usize) -> Vec<f64> {
    if a.shape() != (4, 4) || b.nrows() != 4 || b.ncols() != gains[0].nrows() || gains[0].ncols() != 4 {
        return vec![f64::NAN; samples + 1];
    }
    let acl = a + b * &gains[0];
    let mut x = nalgebra::DVector::from_iterator(4, SUBSYSTEM_STATES[0].iter().map(|&i| x0[i]));
    let mut out = Vec::with_capacity(samples + 1);
    out.push(x[1]);
    for _ in 0..samples {
        x = &acl * x;
        out.push(if x[1].is_finite() { x[1] } else { f64::NAN });
    }
    out
}

/// Applies every gain of `result` (computed for `config`) to the nonlinear robot.
///
/// The same as [`ValidationPlan::new`], then [`ValidationPlan::run`] for every gain and
/// [`ValidationPlan::finish`].
///
/// # Errors
/// A validation error of `config` or `settings`; when the true model cannot be built.
pub fn validate_gains(config: &Config, result: &RunResult, settings: &ValidationSettings) -> Result<ValidationResult> {
    let plan = ValidationPlan::new(config, result, settings)?;
    let runs = (0..plan.len()).filter_map(|i| plan.run(i)).collect();
    Ok(plan.finish(runs))
}

/// |θb| past which a run on the plant stops integrating (the body is lying down), rad.
const STOP_ANGLE: f64 = std::f64::consts::FRAC_PI_2;

/// One gain to apply.
struct PlannedGain {
    label: String,
    kind: GainKind,
    gains: [DMatrix<f64>; 2],
    /// Subsystem 1's model the gain was designed on, (Â, B̂); `None`: the true linear model.
    design: Option<(DMatrix<f64>, DMatrix<f64>)>,
}

/// Every gain of a run, ready to be applied to the nonlinear robot one at a time: what
/// [`validate_gains`] does in one call, in pieces, so that the page can run the gains in a Web
/// Worker (reporting each one done) and hand the trajectories to its own lab, which
/// [`ValidationPlan::adopt`]s them only if they belong to the result on screen.
pub struct ValidationPlan {
    settings: ValidationSettings,
    h: f64,
    samples: usize,
    /// The experiment's integrator, prepared for the robot.
    propagator: std::rc::Rc<Propagator>,
    models: crate::experiment::Models,
    gains: Vec<PlannedGain>,
    skipped: Vec<(String, String)>,
}

/// A run on the plant as it arrives from elsewhere (a worker), before it is checked: the gain
/// it says it applied and the nonlinear trajectory (6 states per sample, sample-major).
#[derive(Debug, Clone, PartialEq)]
pub struct ComputedRun {
    /// The gain's label (`model`, `F0`, `TLS+PF`, …).
    pub label: String,
    /// Identified, initial or model-based.
    pub kind: GainKind,
    /// Gains F1 (1×4) and F2 (1×2).
    pub gains: [Vec<f64>; 2],
    /// States of the nonlinear robot per sample, until the end of the horizon or the fall.
    pub states: Vec<f64>,
}

impl ValidationPlan {
    /// The gains of `result` (computed for `config`) to apply: the exact model-based gain, F0,
    /// then each solve with a gain for both subsystems (the others are skipped, with the reason).
    ///
    /// # Errors
    /// A validation error of `config` or `settings` (naming `validation.<field>`); a horizon
    /// over [`MAX_VALIDATION_STEPS`]; when the true model cannot be built.
    pub fn new(config: &Config, result: &RunResult, settings: &ValidationSettings) -> Result<ValidationPlan> {
        settings.validate()?;
        let v = config.validate()?;
        check_work(config, v.integrator, settings)?;
        let models = models(&v)?;
        let h = config.sampling_period;
        let mut gains = Vec::new();
        let mut skipped = Vec::new();
        let model_gains: Result<Vec<DMatrix<f64>>> = (0..2).map(|s| place_multi(&models.truth[s].a, &models.truth[s].b, &v.poles[s])).collect();
        match model_gains {
            Ok(g) => {
                let mut it = g.into_iter();
                if let (Some(a), Some(b)) = (it.next(), it.next()) {
                    gains.push(PlannedGain { label: "model".into(), kind: GainKind::Model, gains: [a, b], design: None });
                }
            }
            Err(e) => skipped.push(("model".into(), e.to_string())),
        }
        let nominal = &models.nominal[0];
        gains.push(PlannedGain { label: "F0".into(), kind: GainKind::Initial, gains: v.initial_gain.clone(), design: Some((nominal.a.clone(), nominal.b.clone())) });
        if let (Some(s1), Some(s2)) = (result.subsystems.first(), result.subsystems.get(1)) {
            for solve in &s1.solves {
                let other = s2.solve(solve.id());
                match (&solve.outcome, other.and_then(|o| o.outcome.as_ref())) {
                    (Some(a), Some(b)) => {
                        let f1 = crate::config::matrix_from_ragged(&a.f, "f")?;
                        let f2 = crate::config::matrix_from_ragged(&b.f, "f")?;
                        let design = (crate::config::matrix_from_ragged(&a.a, "a")?, crate::config::matrix_from_ragged(&a.b, "b")?);
                        gains.push(PlannedGain { label: solve.label.clone(), kind: GainKind::Identified, gains: [f1, f2], design: Some(design) });
                    }
                    _ => {
                        let why = solve.error.clone().or_else(|| other.and_then(|o| o.error.clone())).unwrap_or_else(|| "no gain".into());
                        skipped.push((solve.label.clone(), why));
                    }
                }
            }
        }
        Ok(ValidationPlan {
            settings: *settings,
            h,
            samples: ((settings.horizon / h).round() as usize).max(1),
            propagator: Propagator::shared(&config.robot.constants(1.0), h, v.integrator)?,
            models,
            gains,
            skipped,
        })
    }

    /// How many gains are applied.
    pub fn len(&self) -> usize {
        self.gains.len()
    }

    /// True when there is no gain to apply (never: F0 is always there).
    pub fn is_empty(&self) -> bool {
        self.gains.is_empty()
    }

    /// The settings it was made for.
    pub fn settings(&self) -> &ValidationSettings {
        &self.settings
    }

    /// Samples of the horizon (the time axis has one more).
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// The label of gain `index`, if there is one.
    pub fn label(&self, index: usize) -> Option<&str> {
        self.gains.get(index).map(|g| g.label.as_str())
    }

    /// The solves without a gain for both subsystems, with the reason.
    pub fn skipped(&self) -> &[(String, String)] {
        &self.skipped
    }

    /// The initial state: upright but for the body tilt.
    fn x0(&self) -> [f64; 6] {
        [0.0, self.settings.tilt_deg.to_radians(), 0.0, 0.0, 0.0, 0.0]
    }

    /// Gain `index` (label, kind, F1 1×4, F2 1×2) with its nonlinear trajectory, 6 states per
    /// sample until the end of the horizon or the fall: the expensive part of a run, the part a
    /// worker computes.
    pub fn trajectory(&self, index: usize) -> Option<ComputedRun> {
        let g = self.gains.get(index)?;
        let states = closed_loop(&self.propagator, &g.gains, self.x0(), self.samples, STOP_ANGLE);
        Some(ComputedRun { label: g.label.clone(), kind: g.kind, gains: [g.gains[0].iter().copied().collect(), g.gains[1].iter().copied().collect()], states })
    }

    /// Gain `index` on the plant: its trajectory, the linear model's response and the verdict.
    pub fn run(&self, index: usize) -> Option<ValidationRun> {
        let g = self.gains.get(index)?;
        Some(self.complete(g, self.trajectory(index)?))
    }

    /// A run from a computed trajectory: the linear response and the verdict are derived here.
    fn complete(&self, g: &PlannedGain, computed: ComputedRun) -> ValidationRun {
        let theta0 = self.settings.tilt_deg.to_radians();
        let theta_b: Vec<f64> = computed.states.chunks(6).filter_map(|x| x.get(1).copied()).collect();
        let bound = self.settings.bound_deg.to_radians();
        let mut verdict = verdict(&theta_b, self.h, theta0, bound, self.samples);
        let truth = &self.models.truth[0];
        let theta_b_linear = linear_theta_b(&truth.a, &truth.b, &g.gains, self.x0(), self.samples);
        let (theta_b_predicted, model_stable) = match &g.design {
            Some((a, b)) => (linear_theta_b(a, b, &g.gains, self.x0(), self.samples), model_settles(a, b, &g.gains[0])),
            None => (theta_b_linear.clone(), model_settles(&truth.a, &truth.b, &g.gains[0])),
        };
        verdict.model_within_bound = within(&theta_b_predicted, bound, self.samples);
        verdict.model_stays_up = model_stable && verdict.model_within_bound;
        ValidationRun { label: computed.label, kind: computed.kind, gains: computed.gains, states: Series { width: 6, data: computed.states }, theta_b_linear, theta_b_predicted, verdict }
    }

    /// The result of `runs` (one per gain, in order).
    pub fn finish(&self, runs: Vec<ValidationRun>) -> ValidationResult {
        ValidationResult { settings: self.settings, time: (0..=self.samples).map(|k| k as f64 * self.h).collect(), runs, skipped: self.skipped.clone() }
    }

    /// Takes runs computed elsewhere (a worker, from what it was told is this configuration and
    /// result) and checks them field by field against this plan before they are used: one run
    /// per gain, in order, with the same label, kind and gains to the last bit (a run of the
    /// pipeline is deterministic: the same configuration gives the same gains); the same solves
    /// skipped; each trajectory 6 states per sample, starting from this plan's tilt, as long as
    /// the horizon or ending at the first sample past the fall angle; and three of its samples
    /// (the first, a middle one and the last but one) integrated again here for one sample,
    /// which must give the next sample received to the last bit. The linear responses and the
    /// verdicts are derived here, not received.
    ///
    /// # Errors
    /// [`Error::Invalid`] on the field `validation result` saying what does not match: a result
    /// of another configuration, setting or run, or a damaged one, is refused.
    pub fn adopt(&self, runs: Vec<ComputedRun>, skipped: &[(String, String)]) -> Result<ValidationResult> {
        let refuse = |what: String| Error::invalid("validation result", what);
        if runs.len() != self.gains.len() {
            return Err(refuse(format!("has {} runs where the result on screen has {} gains", runs.len(), self.gains.len())));
        }
        if skipped != self.skipped.as_slice() {
            return Err(refuse("skips other solves than the result on screen".into()));
        }
        let mut out = Vec::with_capacity(runs.len());
        for (g, run) in self.gains.iter().zip(runs) {
            self.check_run(g, &run).map_err(|e| refuse(format!("run {}: {e}", crate::dataset::shorten(&run.label))))?;
            out.push(self.complete(g, run));
        }
        Ok(self.finish(out))
    }

    /// Checks one received run against its planned gain (see [`ValidationPlan::adopt`]).
    fn check_run(&self, g: &PlannedGain, run: &ComputedRun) -> std::result::Result<(), String> {
        if run.label != g.label || run.kind != g.kind {
            return Err(format!("is not the gain {} of the result on screen", g.label));
        }
        for (s, (got, want)) in run.gains.iter().zip(&g.gains).enumerate() {
            if got.len() != want.len() || got.iter().zip(want.iter()).any(|(a, b)| a.to_bits() != b.to_bits()) {
                return Err(format!("its gain F{} is not the one of the result on screen", s + 1));
            }
        }
        let rows = run.states.len() / 6;
        if !run.states.len().is_multiple_of(6) || rows < 2 || rows > self.samples + 1 {
            return Err(format!("its trajectory has {} values where 6 per sample, 2 to {} samples, were expected", run.states.len(), self.samples + 1));
        }
        let row = |k: usize| -> [f64; 6] {
            let mut x = [f64::NAN; 6];
            if let Some(r) = run.states.get(6 * k..6 * k + 6) {
                x.copy_from_slice(r);
            }
            x
        };
        // To the last bit; two NaNs count as the same (WebAssembly does not fix a NaN's bits).
        let same = |a: &[f64; 6], b: &[f64; 6]| a.iter().zip(b).all(|(p, q)| p.to_bits() == q.to_bits() || (p.is_nan() && q.is_nan()));
        if !same(&row(0), &self.x0()) {
            return Err("its trajectory does not start from the tilt of these settings".into());
        }
        if let Some(k) = (1..rows - 1).find(|&k| stopped(&row(k), STOP_ANGLE)) {
            return Err(format!("its trajectory goes on after the fall at sample {k}"));
        }
        if rows < self.samples + 1 && !stopped(&row(rows - 1), STOP_ANGLE) {
            return Err(format!("its trajectory ends at sample {} of {} without a fall", rows - 1, self.samples));
        }
        let mut probes = vec![0, (rows - 2) / 2, rows - 2];
        probes.dedup();
        for k in probes {
            if !same(&sample_step(&self.propagator, &g.gains, row(k)), &row(k + 1)) {
                return Err(format!("its trajectory at sample {} is not the robot's under this gain", k + 1));
            }
        }
        Ok(())
    }
}

/// Refuses a horizon that would cost more than [`MAX_VALIDATION_STEPS`] integration steps per gain.
fn check_work(config: &Config, integrator: Integrator, settings: &ValidationSettings) -> Result<()> {
    let samples = (settings.horizon / config.sampling_period).round();
    let steps = samples * integrator.work_per_sample() as f64;
    if !(steps.is_finite() && steps <= MAX_VALIDATION_STEPS as f64) {
        let per_sample = match integrator {
            Integrator::Rk4 { substeps } => format!("{substeps} RK4 substeps"),
            Integrator::Exponential { steps, .. } => format!("{steps} exponential steps (2 each)"),
        };
        return Err(Error::invalid(
            "validation.horizon",
            format!(
                "of {} s at a sampling period of {} s with {per_sample} is {} integration steps per gain (at most {MAX_VALIDATION_STEPS}): shorten the horizon",
                crate::error::Num(settings.horizon),
                crate::error::Num(config.sampling_period),
                crate::error::Num(steps)
            ),
        ));
    }
    Ok(())
}

/// Applies one pair of gains (F1 1×4, F2 1×2) to the nonlinear robot of `config`.
///
/// # Errors
/// A validation error of `config`, `settings` or the gains' shapes.
pub fn apply_gains(config: &Config, label: &str, gains: [&[f64]; 2], settings: &ValidationSettings) -> Result<ValidationRun> {
    settings.validate()?;
    let v = config.validate()?;
    check_work(config, v.integrator, settings)?;
    let models = models(&v)?;
    for (s, g) in gains.iter().enumerate() {
        if g.len() != SUBSYSTEM_STATES[s].len() || g.iter().any(|x| !x.is_finite()) {
            return Err(Error::invalid(format!("gains.sub{}", s + 1), format!("must be {} finite numbers", SUBSYSTEM_STATES[s].len())));
        }
    }
    let g = [DMatrix::from_row_slice(1, 4, gains[0]), DMatrix::from_row_slice(1, 2, gains[1])];
    let h = config.sampling_period;
    let plan = ValidationPlan {
        settings: *settings,
        h,
        samples: ((settings.horizon / h).round() as usize).max(1),
        propagator: Propagator::shared(&config.robot.constants(1.0), h, v.integrator)?,
        models,
        gains: vec![PlannedGain { label: label.to_string(), kind: GainKind::Identified, gains: g, design: None }],
        skipped: Vec::new(),
    };
    plan.run(0).ok_or_else(|| Error::Internal("the gain to apply was lost".into()))
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn the_verdict_reads_settling_overshoot_and_falls_from_a_trajectory() {
        let h = 0.1;
        let t0 = 0.1;
        // Decays with one swing past upright to −9.26 % of the start, then settles.
        let settled: Vec<f64> = (0..100).map(|k| t0 * (0.6f64).powi(k) * if k == 3 { -0.00926 / 0.0216 } else { 1.0 }).collect();
        let v = verdict(&settled, h, t0, 0.5, 99);
        assert!(v.stays_up && v.fall_time.is_none());
        assert!((v.overshoot_percent - 9.26).abs() < 0.01, "{v:?}");
        let s = v.settling_time.unwrap();
        assert!(s > 0.3 && s < 1.0, "{s}");
        let falls = [0.1, 0.2, 0.4, 0.8];
        let v = verdict(&falls, h, t0, 0.5, 99);
        assert!(!v.stays_up && (v.fall_time.unwrap() - 0.3).abs() < 1e-12 && v.settling_time.is_none());
    }

    #[test]
    fn a_model_whose_prediction_stays_in_bound_but_grows_is_not_fine() {
        // θb's mode at 1.0005 per sample: 500 samples from 5° reach 5°·1.0005^500 = 6.4°, inside
        // a 30° bound, yet the model's closed loop is unstable.
        let f = DMatrix::zeros(1, 4);
        let b = DMatrix::zeros(4, 1);
        let slow = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![0.5, 1.0005, 0.5, 0.5]));
        let x0 = [0.0, 5f64.to_radians(), 0.0, 0.0, 0.0, 0.0];
        let predicted = linear_theta_b(&slow, &b, &[f.clone(), DMatrix::zeros(1, 2)], x0, 500);
        let last = predicted.last().copied().unwrap_or(f64::NAN);
        assert!((last - 5f64.to_radians() * 1.0005f64.powi(500)).abs() < 1e-12, "{last}");
        assert!(within(&predicted, 30f64.to_radians(), 500));
        assert!(!model_settles(&slow, &b, &f));
        // the same mode at 0.9995 is stable, and a mis-sized model is never "fine"
        let stable = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![0.5, 0.9995, 0.5, 0.5]));
        assert!(model_settles(&stable, &b, &f));
        assert!(!model_settles(&DMatrix::zeros(3, 3), &b, &f));
    }
}
