//! What a run reports, as it crosses to JSON and JavaScript: the per-solve outcomes, the
//! per-subsystem results and the time series of the whole run.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

pub use crate::estimators::{SolveId, SolveOutcome};
use crate::linalg::C64;
use crate::metrics::Metrics;
use crate::solver::Method;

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

/// What the lab reports of a successful solve beside F, T, the model and the poles (see
/// [`SolveOutcome`]): its closed loop on the true plant, the verdict, the diagnostics and the
/// Table 2 metrics.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct RunDetails {
    /// Spectral radius of the achieved closed loop, `max |eig(A + BF)|` with the true (A, B).
    pub spectral_radius: f64,
    /// In rig mode: the poles of the closed loop the rig would have under F, with velocities by
    /// backward difference ([`crate::rig::rig_closed_loop`], on `[x(k); p(k−1)]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rig_closed_loop_poles: Option<Vec<[f64; 2]>>,
    /// In rig mode: their spectral radius.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rig_spectral_radius: Option<f64>,
    /// `unstable` when [`RunDetails::spectral_radius`] (or, in rig mode,
    /// [`RunDetails::rig_spectral_radius`]) is 1 or more.
    pub verdict: Verdict,
    /// Singular values and conditioning.
    pub diagnostics: crate::solver::Diagnostics,
    /// Table 2 metrics.
    pub metrics: Metrics,
}

impl crate::estimators::OutcomeDetails for RunDetails {
    const FIELDS: usize = 6;
    fn serialize_fields<S: serde::ser::SerializeStruct>(&self, s: &mut S) -> std::result::Result<(), S::Error> {
        s.serialize_field("spectralRadius", &self.spectral_radius)?;
        match &self.rig_closed_loop_poles {
            Some(p) => s.serialize_field("rigClosedLoopPoles", p)?,
            None => s.skip_field("rigClosedLoopPoles")?,
        }
        match &self.rig_spectral_radius {
            Some(r) => s.serialize_field("rigSpectralRadius", r)?,
            None => s.skip_field("rigSpectralRadius")?,
        }
        s.serialize_field("verdict", &self.verdict)?;
        s.serialize_field("diagnostics", &self.diagnostics)?;
        s.serialize_field("metrics", &self.metrics)
    }
}

/// Whether an identified gain gives the robot a stable closed loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    /// Every achieved closed-loop pole lies strictly inside the unit circle.
    Stable,
    /// A pole lies on or outside the unit circle: the gain does not stabilise the robot.
    Unstable,
}

impl Verdict {
    /// `stable` when every spectral radius given is below 1 (a NaN one is not).
    pub fn of(radii: &[f64]) -> Verdict {
        if radii.iter().all(|r| *r < 1.0) {
            Verdict::Stable
        } else {
            Verdict::Unstable
        }
    }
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
    pub outcome: Option<SolveOutcome<RunDetails>>,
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
    /// In rig mode: the spectral radius of the initial gain's closed loop with velocities by
    /// backward difference ([`crate::rig::rig_closed_loop`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial_rig_spectral_radius: Option<f64>,
    /// Open-loop poles of the true model.
    pub true_poles: Vec<[f64; 2]>,
    /// True discrete model (A, B).
    pub true_model: MatrixPair,
    /// Nominal model.
    pub nominal_model: MatrixPair,
    /// Open-loop poles of the nominal model (the inertias divided by `nominalInertiaDivisor`).
    pub nominal_poles: Vec<[f64; 2]>,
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
    /// Label of the solve the configuration selects (for display).
    pub selected: String,
    /// The solve the configuration selects, by method and prefilter order.
    pub selected_solve: SolveId,
    /// Warnings (eq. (46) and the like).
    pub warnings: Vec<String>,
    /// Samples of u1 and of u2 the input saturation clipped (`[0, 0]` when it is off).
    #[serde(default)]
    pub clipped: [usize; 2],
}

pub(crate) fn columns_rows(m: &DMatrix<f64>) -> Series {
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

impl SolveReport {
    /// This solve's method and order.
    pub fn id(&self) -> SolveId {
        SolveId { method: self.method, prefilter_order: self.prefilter_order }
    }
}

impl SubsystemResult {
    /// The solve `id`, if this run has it.
    pub fn solve(&self, id: SolveId) -> Option<&SolveReport> {
        self.solves.iter().find(|s| s.id() == id)
    }
}

/// The solves and metrics of a run without its time series (see
/// [`crate::experiment::Lab::analyse`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Analysis {
    /// Both subsystems.
    pub subsystems: Vec<SubsystemResult>,
    /// Label of the selected solve.
    pub selected: String,
    /// The selected solve.
    pub selected_solve: SolveId,
    /// Warnings.
    pub warnings: Vec<String>,
}

impl Analysis {
    /// Metrics of the selected solve of subsystem `sub`, if it succeeded.
    pub fn selected_metrics(&self, sub: usize) -> Option<Metrics> {
        self.subsystems.get(sub)?.solve(self.selected_solve)?.outcome.as_ref().map(|o| o.metrics)
    }
}

impl RunResult {
    /// The selected solve of subsystem `sub` (0 or 1).
    pub fn selected_report(&self, sub: usize) -> Option<&SolveReport> {
        self.subsystems.get(sub)?.solve(self.selected_solve)
    }

    /// Metrics of the selected solve of subsystem `sub` (0 or 1), if it succeeded.
    pub fn selected_metrics(&self, sub: usize) -> Option<Metrics> {
        self.selected_report(sub)?.outcome.as_ref().map(|o| o.metrics)
    }
}


/// Column names of [`RunResult::to_csv`], after `t_s`: the true states, the measured states,
/// the applied inputs, the exciting signal and the measurement noise.
pub const CSV_STATE_NAMES: [&str; 6] = ["theta_w", "theta_b", "theta_w_dot", "theta_b_dot", "phi", "phi_dot"];

impl RunResult {
    /// [`RunResult::to_csv`] of a run of `config`, its comment line also saying, in rig mode,
    /// how the `_meas` columns were measured and, with saturation on, that the inputs are clipped
    /// (for the ideal measurement without saturation the two are the same text).
    pub fn to_csv_for(&self, config: &crate::config::Config) -> String {
        let csv = self.to_csv(config.sampling_period);
        let e = &config.experiment;
        let mut note = String::new();
        if e.measurement.kind == crate::config::MeasurementKind::Rig {
            note.push_str(&format!(
                "; the _meas columns are measured as a rig does: encoders of {} counts per revolution on the angles, velocities by backward difference (0 at k = 0), then the noise_ columns added",
                e.measurement.counts_per_revolution
            ));
        }
        if let Some(limit) = e.saturation.active_limit() {
            note.push_str(&format!("; u1, u2 are the applied inputs, clipped to +-{} V", crate::error::Num(limit)));
        }
        match csv.split_once('\n') {
            Some((first, rest)) if !note.is_empty() => format!("{first}{note}\n{rest}"),
            _ => csv,
        }
    }

    /// The record as CSV: a `#` comment line with the units, a header row, then one row per
    /// sample k = 0 … K: time (s), the true states, the measured states (suffix `_meas`), the
    /// inputs u1, u2 and the exciting signal v1, v2 (V; empty in the last row, which has no
    /// input), and the noise (prefix `noise_`). Angles in rad, rates in rad/s. Numbers are
    /// written with the shortest digits that read back to the same `f64`.
    pub fn to_csv(&self, sampling_period: f64) -> String {
        let mut header = vec!["t_s".to_string()];
        header.extend(CSV_STATE_NAMES.iter().map(|n| (*n).to_string()));
        header.extend(CSV_STATE_NAMES.iter().map(|n| format!("{n}_meas")));
        header.extend(["u1", "u2", "v1", "v2"].iter().map(|n| (*n).to_string()));
        header.extend(CSV_STATE_NAMES.iter().map(|n| format!("noise_{n}")));
        let mut out = format!(
            "# ddpp {} experiment record: sampling period {} s; angles in rad, rates in rad/s, u and v in V; the last row has no input\n{}\n",
            crate::version::VERSION,
            crate::error::Num(sampling_period),
            header.join(",")
        );
        let num = |x: f64| crate::error::Num(x).to_string();
        for k in 0..self.time.len() {
            let mut row: Vec<String> = Vec::with_capacity(header.len());
            row.push(num(self.time[k]));
            for series in [&self.states, &self.measured] {
                row.extend((0..6).map(|i| series.data.get(k * 6 + i).map(|x| num(*x)).unwrap_or_default()));
            }
            for series in [&self.inputs, &self.excitation] {
                row.extend((0..2).map(|i| if k < series.len() { series.data.get(k * 2 + i).map(|x| num(*x)).unwrap_or_default() } else { String::new() }));
            }
            row.extend((0..6).map(|i| self.noise.data.get(k * 6 + i).map(|x| num(*x)).unwrap_or_default()));
            out.push_str(&row.join(","));
            out.push('\n');
        }
        out
    }
}
