//! What `ddpp identify` reports ([`IdentifyOutput`]): every estimator's answer, the residuals of
//! the main solve, the noise levels used, the data read; and the residuals and poles it is
//! assembled from.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use super::advice::{Advice, Recommendation};
use super::request::IdentifyTarget;
use super::validation::{EstimatorValidation, ModelLoop, ValidationReport};

use crate::estimators::SolveOutcome;
use crate::experiment::pairs;
use crate::informativity::Informativity;
use crate::linalg::{eigenvalues, matlab_sort};
use crate::prefilter::moving_average;
use crate::solver::{Diagnostics, Method, NoiseEstimate};

/// The target pair a solve used.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct TargetPair {
    /// `canonical`, `data` or `explicit`.
    pub kind: IdentifyTarget,
    /// Ad, n × n.
    pub ad: Vec<Vec<f64>>,
    /// Bd, n × m.
    pub bd: Vec<Vec<f64>>,
}

/// The noise levels the noise-aware estimators used.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct NoiseReport {
    /// σ per state used by BC-LS and W-TLS (given or estimated); empty when unavailable.
    pub std: Vec<f64>,
    /// Which of them were estimated.
    pub estimated: Vec<bool>,
    /// σ used by mixed LS–TLS: estimated values below [`super::NOISE_FREE_FRACTION`] of the largest set
    /// to 0 (noise-free, exact columns).
    pub mixed_std: Vec<f64>,
    /// The estimate, when any σ was estimated.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub estimate: Option<NoiseEstimate>,
    /// Why σ is unavailable (the estimate failed), if it is.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

/// One estimator's answer (or why there is none).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct EstimatorResult {
    /// `LS`, `TLS+PF`, `BC-LS`, …
    pub label: String,
    /// Method.
    pub method: Method,
    /// Prefilter order (1 = none).
    pub prefilter_order: usize,
    /// The request's main solve.
    pub selected: bool,
    /// Why it failed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// Its answer.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub outcome: Option<SolveOutcome<FitDetails>>,
    /// Its checks on the validation data (absent without validation data).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub validation: Option<EstimatorValidation>,
    /// Its gain's closed loop on every credible model of the fitted data (see
    /// [`validation`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub cross_check: Vec<ModelLoop>,
    /// Stable on every model it was checked on, or where not.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub verdict: Option<Verdict>,
}

/// Whether an estimator's gain keeps every model it was checked on stable.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Verdict {
    /// Stable on every validation and credible model.
    pub stable: bool,
    /// The largest spectral radius among them.
    pub worst_radius: f64,
    /// The models on which it is unstable.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub unstable_on: Vec<String>,
    /// In words.
    pub text: String,
}

/// What own data report of a successful solve beside F, T, the model and the poles (see
/// [`SolveOutcome`]; its closed-loop poles are `eig(Â + B̂F)`, sorted as MATLAB does): how well
/// the model fits the record and how far it is from the main solve's.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct FitDetails {
    /// RMS over the window of each state's residual (see [`Residuals`]).
    pub residual_rms: Vec<f64>,
    /// `cond(Χ)` (of the regressors for 2-step).
    pub condition_x: f64,
    /// `cond(T)`.
    pub condition_t: f64,
    /// `‖[Â B̂] − [Â B̂]_main‖_F / ‖[Â B̂]_main‖_F`: how far this model is from the main one.
    pub model_difference: f64,
    /// The channel scaling the solve used (TLS variants with equilibration), if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scaling: Option<crate::solver::Scaling>,
}

impl crate::estimators::OutcomeDetails for FitDetails {
    const FIELDS: usize = 5;
    fn serialize_fields<S: serde::ser::SerializeStruct>(&self, s: &mut S) -> std::result::Result<(), S::Error> {
        s.serialize_field("residualRms", &self.residual_rms)?;
        s.serialize_field("conditionX", &self.condition_x)?;
        s.serialize_field("conditionT", &self.condition_t)?;
        s.serialize_field("modelDifference", &self.model_difference)?;
        match &self.scaling {
            Some(v) => s.serialize_field("scaling", v),
            None => s.skip_field("scaling"),
        }
    }
}

/// The residuals of the main solve's data equations over time.
///
/// Row k of eq. (15) of \[SY17\], `T x(k+1) − Ad T x(k) + Bd F x(k) − Bd u(k)`, equals
/// `T e(k)` with `e(k) = x(k+1) − Â x(k) − B̂ u(k)` (by eq. (22)); `e(k)` is reported, in each
/// state's unit, on the data the solve used (after its prefilter), so the residuals of
/// different solves are comparable.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Residuals {
    /// Time of x(k) of each residual, in s (sample numbers when there is no sampling period);
    /// with the prefilter, the last sample of its averaging window.
    pub time: Vec<f64>,
    /// `e(k)`, n values per residual (serialised as one array of n per residual).
    pub values: crate::experiment::Series,
    /// RMS per state.
    pub rms: Vec<f64>,
    /// The prefilter order they were computed with.
    pub prefilter_order: usize,
}

/// What was read and which part was used.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct DataReport {
    /// The file.
    pub name: String,
    /// Data rows in it.
    pub rows: usize,
    /// State columns used.
    pub states: Vec<String>,
    /// Input columns used.
    pub inputs: Vec<String>,
    /// The time column, if one was used.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time: Option<String>,
    /// First row i of the window.
    pub start: usize,
    /// Transitions N.
    pub length: usize,
    /// Sampling period h (s), or 1 when unknown (then times are sample numbers).
    pub sampling_period: f64,
    /// Where h came from, in words.
    pub sampling_period_source: String,
}

/// Output of `ddpp identify`: the main solve (its F, T, Â, B̂ at the top level, as before) and
/// every estimator beside it.
#[derive(Debug, Clone, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct IdentifyOutput {
    /// F, m × n.
    pub f: Vec<Vec<f64>>,
    /// T, n × n.
    pub t: Vec<Vec<f64>>,
    /// Â, n × n.
    pub a: Vec<Vec<f64>>,
    /// B̂, n × m.
    pub b: Vec<Vec<f64>>,
    /// The target used.
    pub target: TargetPair,
    /// Singular values of [Χ 𝒰], descending.
    pub singular_values: Vec<f64>,
    /// Condition numbers, sizes, structural freedom, reachability and warnings.
    pub diagnostics: Diagnostics,
    /// The main solve's label (`TLS+PF`).
    pub label: String,
    /// Its method.
    pub method: Method,
    /// Its prefilter order.
    pub prefilter_order: usize,
    /// `eig(Ad)`: the desired poles.
    pub target_poles: Vec<[f64; 2]>,
    /// `eig(Â + B̂F)` of the main solve.
    pub closed_loop_poles: Vec<[f64; 2]>,
    /// `eig(Â)` of the main solve.
    pub model_poles: Vec<[f64; 2]>,
    /// Residuals of the main solve over time.
    pub residuals: Residuals,
    /// Every estimator, the main one included.
    pub estimators: Vec<EstimatorResult>,
    /// The noise levels used and how they were obtained.
    pub noise: NoiseReport,
    /// Informativity of the window without prefilter.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub informativity: Option<Informativity>,
    /// Informativity after the main solve's prefilter (M > 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub informativity_prefiltered: Option<Informativity>,
    /// The data used.
    pub data: DataReport,
    /// Warnings about the file, the time column and the data, in words.
    pub warnings: Vec<String>,
    /// The validation on data the fit did not see (absent without validation data).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub validation: Option<ValidationReport>,
    /// Why the default validation was not done, when it was not.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub validation_note: Option<String>,
    /// The block bootstrap (absent when off).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bootstrap: Option<crate::bootstrap::BootstrapReport>,
    /// The recommended solve, chosen by validation, and why.
    pub recommendation: Recommendation,
    /// Warnings about the answers, each with what to try (see [`advice`]).
    pub advice: Vec<Advice>,
    /// The equilibration of the TLS variants (factors per state and input), when on.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub equilibration: Option<crate::solver::Scaling>,
    /// Samples over which the IV instruments allow the noise to stay correlated.
    pub instrument_lag: usize,
}

/// Sorted eigenvalues as `[re, im]` (empty when they cannot be computed).
pub(super) fn poles_of(m: &DMatrix<f64>) -> Vec<[f64; 2]> {
    match eigenvalues(m) {
        Ok(mut e) => {
            matlab_sort(&mut e);
            pairs(&e)
        }
        Err(_) => Vec::new(),
    }
}

/// The order-`order` moving means of a window's `x(k+1)`, `x(k)` and `u(k)`, for the residuals
/// of every estimator of that order (filtered once, not once per estimator).
pub(super) struct Filtered {
    next: DMatrix<f64>,
    now: DMatrix<f64>,
    input: DMatrix<f64>,
}

impl Filtered {
    pub(super) fn new(x0: &DMatrix<f64>, u0: &DMatrix<f64>, order: usize) -> Filtered {
        let samples = u0.ncols();
        Filtered {
            next: moving_average(&x0.columns(1, samples).into_owned(), order),
            now: moving_average(&x0.columns(0, samples).into_owned(), order),
            input: moving_average(u0, order),
        }
    }

    /// `e(k) = y(k) − Â x(k) − B̂ u(k)` on the moving means (n × L).
    pub(super) fn residuals(&self, a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
        let mut e = self.next.clone();
        e.gemm(-1.0, a, &self.now, 1.0);
        e.gemm(-1.0, b, &self.input, 1.0);
        e
    }
}

pub(super) fn rms_rows(e: &DMatrix<f64>) -> Vec<f64> {
    let count = e.ncols().max(1) as f64;
    (0..e.nrows()).map(|i| (e.row(i).norm_squared() / count).sqrt()).collect()
}
