//! What an own-data request asks for: the CLI's JSON input ([`IdentifyInput`]), the request on
//! a [`crate::dataset::Dataset`] ([`DatasetRequest`]), the target construction, the scaling of the
//! TLS variants, and the settings' defaults and ranges ([`OwnSettings`]).

use serde::{Deserialize, Serialize};

use super::validation::{self, BootstrapRequest, ValidationRequest};
use crate::design::Pole;
use crate::solver::Method;

/// How the target pair is built from desired poles.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum IdentifyTarget {
    /// Controllable canonical pair of the poles (one input only).
    Canonical,
    /// `(Â + B̂ F0, B̂)` from the least-squares model of the same data (reachable by construction).
    Data,
    /// `ad` and `bd` as given.
    Explicit,
}

impl IdentifyTarget {
    /// The name as written in JSON.
    pub fn name(self) -> &'static str {
        match self {
            IdentifyTarget::Canonical => "canonical",
            IdentifyTarget::Data => "data",
            IdentifyTarget::Explicit => "explicit",
        }
    }
}

/// Column scaling of the TLS variants (see [`crate::estimators`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ScalingKind {
    /// The paper's TLS on the data as recorded.
    None,
    /// Every state and input scaled to unit RMS first (the default for own data).
    #[default]
    Equilibrate,
}

/// Largest [`DatasetRequest::instrument_lag`].
pub const MAX_INSTRUMENT_LAG: usize = 50;

/// The settings of an own-data request beyond its columns, window, poles and method: their
/// defaults and ranges, for a form to fill itself from (the page's "Own data" tab).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct OwnSettings {
    /// The default validation (used when a request has none).
    pub validation: ValidationRequest,
    /// The default bootstrap (the block length absent: chosen from the rows).
    pub bootstrap: BootstrapRequest,
    /// The default scaling of the TLS variants.
    pub scaling: ScalingKind,
    /// The default instrument lag.
    pub instrument_lag: usize,
    /// `[low, high]` of each whole-number setting, by its field path.
    pub ranges: Vec<(String, [f64; 2])>,
}

impl OwnSettings {
    /// The defaults and the ranges the checks apply.
    pub fn describe() -> OwnSettings {
        use validation::{FOLDS, HORIZON, LAGS};
        let range = |name: &str, (lo, hi): (usize, usize)| (name.to_string(), [lo as f64, hi as f64]);
        OwnSettings {
            validation: ValidationRequest::default(),
            bootstrap: BootstrapRequest::default(),
            scaling: ScalingKind::default(),
            instrument_lag: crate::records::DEFAULT_INSTRUMENT_LAG,
            ranges: vec![
                range("validation.folds", FOLDS),
                range("validation.horizon", HORIZON),
                range("validation.lags", LAGS),
                range("bootstrap.resamples", (0, crate::bootstrap::MAX_RESAMPLES)),
                ("bootstrap.seed".into(), [0.0, f64::from(u32::MAX)]),
                range("instrumentLag", (0, MAX_INSTRUMENT_LAG)),
            ],
        }
    }
}

fn one() -> usize {
    1
}

/// Input of `ddpp identify FILE.json`: the data as arrays of samples.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct IdentifyInput {
    /// Measured states, one array of n per sample, N + 1 samples.
    pub x0: Vec<Vec<f64>>,
    /// Inputs, one array of m per sample, N samples.
    pub u0: Vec<Vec<f64>>,
    /// Target Ad (n × n), with `bd`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ad: Option<Vec<Vec<f64>>>,
    /// Target Bd (n × m), with `ad`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bd: Option<Vec<Vec<f64>>>,
    /// Desired poles, in place of `ad`/`bd` (complex as `[re, im]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub poles: Option<Vec<Pole>>,
    /// How to build the target from `poles`: `canonical` (default for one input) or `data`
    /// (default for several).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target: Option<IdentifyTarget>,
    /// The main method (default `tls`); every method is reported besides.
    #[serde(default)]
    pub method: Method,
    /// Prefilter order M of the main solve (default 1 = none).
    #[serde(default = "one")]
    pub prefilter_order: usize,
    /// σ of the measurement noise per state (`null`: estimate it); absent: estimate all.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise_std: Option<Vec<Option<f64>>>,
    /// How to validate (absent: 5-fold cross-validation when the window is long enough).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub validation: Option<ValidationRequest>,
    /// The block bootstrap (absent: 200 resamples).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bootstrap: Option<BootstrapRequest>,
    /// Column scaling of the TLS variants: `equilibrate` (the default) or `none` (the paper's
    /// unscaled TLS).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scaling: Option<ScalingKind>,
    /// Samples over which the noise may stay correlated, for the IV instruments (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub instrument_lag: Option<usize>,
    /// First sample of the window (default 0).
    #[serde(default)]
    pub start: usize,
    /// Transitions N in the window (default: to the end).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length: Option<usize>,
    /// Sampling period h (s), for the time axis of the residuals.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sampling_period: Option<f64>,
}

impl Default for IdentifyInput {
    fn default() -> Self {
        IdentifyInput {
            x0: Vec::new(),
            u0: Vec::new(),
            ad: None,
            bd: None,
            poles: None,
            target: None,
            method: Method::Tls,
            prefilter_order: 1,
            noise_std: None,
            validation: None,
            bootstrap: None,
            scaling: None,
            instrument_lag: None,
            start: 0,
            length: None,
            sampling_period: None,
        }
    }
}

/// What to identify from a [`Dataset`]: which columns, which window, which target and method.
///
/// # Parameters
/// | field | default | meaning | range | unit |
/// |---|---|---|---|---|
/// | `states` | (required) | state columns, by header name | 1 … 12 names | |
/// | `inputs` | (required) | input columns | 1 … n names | |
/// | `time` | none | a time column, checked for uniform spacing | a column | s |
/// | `samplingPeriod` | from `time`, a `sampling period … s` comment, or 1 sample | h | > 0 | s |
/// | `start` | 0 | first row i of the window | 0 … rows − 2 | rows |
/// | `length` | to the last row | transitions N | ≥ 1 | rows |
/// | `poles` | | desired poles (n), or `ad` and `bd` | inside the unit circle | |
/// | `target` | `canonical` (m = 1) / `data` | how (Ad, Bd) is built from the poles | | |
/// | `method` | `tls` | the main estimator | `ls tls bcls mixed wtls twostep` | |
/// | `prefilterOrder` | 1 | M of the main solve | 1 … N | samples |
/// | `noiseStd` | estimated | σ per state, `null` to estimate one | ≥ 0 | the state's unit |
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct DatasetRequest {
    /// State columns.
    pub states: Vec<String>,
    /// Input columns.
    pub inputs: Vec<String>,
    /// Time column.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time: Option<String>,
    /// Sampling period (s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sampling_period: Option<f64>,
    /// First row of the window.
    #[serde(default)]
    pub start: usize,
    /// Transitions in the window.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length: Option<usize>,
    /// Desired poles.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub poles: Option<Vec<Pole>>,
    /// Explicit Ad.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ad: Option<Vec<Vec<f64>>>,
    /// Explicit Bd.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bd: Option<Vec<Vec<f64>>>,
    /// Target construction.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target: Option<IdentifyTarget>,
    /// Main method.
    #[serde(default)]
    pub method: Method,
    /// Prefilter order of the main solve.
    #[serde(default = "one")]
    pub prefilter_order: usize,
    /// σ per state (`null`: estimate).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise_std: Option<Vec<Option<f64>>>,
    /// How to validate (absent: 5-fold cross-validation when the window is long enough).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub validation: Option<ValidationRequest>,
    /// The block bootstrap (absent: 200 resamples).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bootstrap: Option<BootstrapRequest>,
    /// Column scaling of the TLS variants: `equilibrate` (the default) or `none` (the paper's
    /// unscaled TLS).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scaling: Option<ScalingKind>,
    /// Samples over which the noise may stay correlated, for the IV instruments (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub instrument_lag: Option<usize>,
}
