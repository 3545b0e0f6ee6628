//! Data-driven pole placement: the linear equation Χη = 𝒰 of eqs. (18)–(21), its LS and TLS
//! solutions (eqs. (29)–(30)), the order-M moving-average prefilter (eqs. (31)–(35)) and the
//! model of eq. (22).
//!
//! # The fast path
//! `Χ` is `nN × (n+m)n` but built from three thin data blocks. With
//! `D = [ (X0P1Φ)ᵀ  (X0P2Φ)ᵀ  (U0Φ)ᵀ ] = Q_D R_D` (a QR factorisation of an `L × (2n+m)` matrix,
//! `L = N − M + 1`), every block of `[Χ 𝒰]` is `Q_D` times a block of `R_D`, so
//! `[Χ 𝒰] = (I_n ⊗ Q_D) [Χ_r 𝒰_r]` with orthonormal `I_n ⊗ Q_D`. The reduced matrix has the same
//! singular values and right singular vectors and the same LS residual, at `n(2n+m)` rows instead
//! of `nN`. A second QR brings it to a square triangular factor, on which the (checked) Jacobi
//! SVD runs. [`mod@reference`] builds the dense Φ and the Kronecker products literally; the tests
//! require both paths to agree.
//!
//! # Files
//! - this file: the types (methods, solutions, diagnostics, sizes), the input checks, and
//!   [`solve_data`];
//! - `factor.rs`: [`Factorization`], the reduced factor, LS, TLS and the instrumental-variable
//!   solve, and the model of eq. (22) from η;
//! - `beyond.rs`: the estimators that use the noise level (BC-LS, mixed LS–TLS, σ-weighted TLS);
//! - `noise.rs`: the noise level estimated from a record;
//! - `reachability.rs`: whether the target is reachable from the data;
//! - `twostep.rs`: the least-squares model and the conventional 2-step baseline;
//! - `reference.rs`: the literal dense formulation the fast path is tested against.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result, Sig};
use crate::linalg::{all_finite, singular_values, solve, svd, Svd};
use crate::records::{check_finite, RecordWindow};

mod beyond;
mod factor;
mod noise;
mod reachability;
pub mod reference;
mod twostep;

pub use factor::*;
pub use noise::*;
pub use reachability::*;
pub use twostep::*;


/// How to solve Χη = 𝒰.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Least squares: minimise ‖Χη − 𝒰‖.
    Ls,
    /// Total least squares, eqs. (29)–(30): minimise ‖[ΔΧ Δ𝒰]‖_F.
    #[default]
    Tls,
    /// The conventional two-step method the paper contrasts with: identify (A, B) by least
    /// squares, then place the poles on the identified model ([`two_step`]). Not a solve of
    /// Χη = 𝒰.
    #[serde(rename = "twostep")]
    TwoStep,
    /// Bias-compensated least squares: the expected noise term of the normal equations,
    /// `E[ΔΧᵀΔΧ]`, which follows from the per-state noise levels, is subtracted
    /// ([`Factorization::solve_with_noise`]).
    Bcls,
    /// Mixed LS–TLS: the columns of Χ built from noise-free states are exact and are projected
    /// out before the TLS step (Van Huffel & Vandewalle).
    Mixed,
    /// σ-weighted TLS: each state scaled by 1/σ before forming Χ, so that TLS's equal-variance
    /// assumption holds, then scaled back.
    Wtls,
    /// Instrumental variables: the equations of eq. (18) multiplied by instruments built from
    /// the data rows `M + lag` and `M + lag + 1` samples earlier (delayed states and inputs),
    /// which are uncorrelated with the noise of the current row, then solved by least squares
    /// (extended IV, Söderström & Stoica). Consistent when the noise is correlated over at most
    /// `lag` samples, white or coloured, and the input is itself correlated over more than
    /// `M + lag` samples (a PRBS with a clock of several samples, a low-pass signal): delayed
    /// instruments cannot see a white input, and then IV is weakly determined and its answers
    /// scatter (the validation and the bootstrap show it).
    Iv,
}

/// Every method, in the order the comparison lists them.
pub const METHODS: [Method; 7] = [Method::Ls, Method::Tls, Method::Bcls, Method::Mixed, Method::Wtls, Method::Iv, Method::TwoStep];

impl Method {
    /// Whether the paper's method uses this estimator (LS and TLS, eqs. (26)-(30)); the others
    /// are this tool's additions or, for the 2-step, the conventional baseline it contrasts with.
    pub fn in_paper(self) -> bool {
        matches!(self, Method::Ls | Method::Tls)
    }

    /// Short label: `LS`, `TLS`, `2-step`, `BC-LS`, `Mixed`, `W-TLS` or `IV`.
    pub fn label(self) -> &'static str {
        match self {
            Method::Ls => "LS",
            Method::Tls => "TLS",
            Method::TwoStep => "2-step",
            Method::Bcls => "BC-LS",
            Method::Mixed => "Mixed",
            Method::Wtls => "W-TLS",
            Method::Iv => "IV",
        }
    }

    /// The name in JSON and on the command line (`ls`, `tls`, `twostep`, `bcls`, `mixed`, `wtls`,
    /// `iv`).
    pub fn name(self) -> &'static str {
        match self {
            Method::Ls => "ls",
            Method::Tls => "tls",
            Method::TwoStep => "twostep",
            Method::Bcls => "bcls",
            Method::Mixed => "mixed",
            Method::Wtls => "wtls",
            Method::Iv => "iv",
        }
    }

    /// True for the estimators that need the measurement-noise levels.
    pub fn needs_noise(self) -> bool {
        matches!(self, Method::Bcls | Method::Mixed | Method::Wtls)
    }

    /// True for the total-least-squares variants, whose answer depends on the scaling of the
    /// data channels (equilibration applies to them).
    pub fn is_tls(self) -> bool {
        matches!(self, Method::Tls | Method::Mixed | Method::Wtls)
    }
}

/// What a solve reveals about the data, besides the answer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Diagnostics {
    /// All singular values of `[Χ 𝒰]`, descending; the last two decide TLS.
    pub singular_values: Vec<f64>,
    /// `σ_max(Χ) / σ_min(Χ)` (`f64::MAX` when infinite).
    pub condition_x: f64,
    /// `σ_max(T) / σ_min(T)`.
    pub condition_t: f64,
    /// Number of scalar equations, `n (N − M + 1)`.
    pub equations: usize,
    /// Number of unknowns, `(n + m) n`.
    pub unknowns: usize,
    /// The prefilter order used (1 = none).
    pub prefilter_order: usize,
    /// Dimension of the family of (T, F) that fit noiseless data equally well, fixed by the
    /// target (Ad, Bd) alone (see [`structural_freedom`]); 0 for one input. When it is positive
    /// the minimum-norm member is returned; A, B and eig(A + BF) do not depend on the choice.
    pub structural_freedom: usize,
    /// For a positive structural freedom with several inputs: the check that the target is
    /// reachable from the plant (see [`reachability`]); absent otherwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reachability: Option<Reachability>,
    /// Warnings in words about this solve (a target that may not be reachable, …).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
    /// Whether the data of this solve (after its prefilter) can determine the answer: the rank
    /// and condition of `[X0P2Φ; U0Φ]`, the input's order of persistent excitation, the minimum
    /// window (see [`crate::informativity`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub informativity: Option<crate::informativity::Informativity>,
    /// The channel scaling the solve was computed in (equilibration of the TLS variants; the
    /// answer is reported in the original units), when one was used.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scaling: Option<Scaling>,
}

/// The check that a multi-input target is reachable from the plant behind the data (see
/// [`reachability`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Reachability {
    /// Relative residual `r` of the exact equations `T B̂ = Bd`, `T Â − Ad T + Bd F = 0` at the
    /// least-squares model `(Â, B̂)` of the data: 0 for a reachable target and exact data.
    pub residual: f64,
    /// Estimated relative error `ε` of that model (its standard error from the fit residuals).
    pub model_uncertainty: f64,
    /// The residual that floating point alone could leave for a reachable target in equations of
    /// this conditioning, `ρ = c ε_machine κ` (see [`reachability`]). It words a refusal (a
    /// residual within `5ρ` is called ill-conditioned, not unreachable); it does not enter `z`.
    #[serde(default)]
    pub rounding: f64,
    /// `z = r / max(ε, 1e-10)`: how many model uncertainties the residual is (1e-10: the floor
    /// for exact data, where `ε` is at rounding level).
    pub statistic: f64,
    /// A known solution `(T, F)` given with the target (see [`Witness`]; target "data" has one)
    /// solves its equations at the least-squares model to rounding: the target is reachable by
    /// construction, and a large `z` then means equations too ill-conditioned for the solve to
    /// separate the structural directions, not an unreachable target.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub by_construction: bool,
}

/// A known solution `(T, F)` of the exact equations `T B̂ = Bd`, `T Â − Ad T + Bd F = 0` at the
/// least-squares model `(Â, B̂)` of the data (no prefilter): a target built from that model,
/// `Ad = Â + B̂ F0`, `Bd = B̂`, has `(T, F) = (I, F0)`. It proves the target reachable; it does
/// not replace the check, which also guards the solve against ill-conditioned equations (see
/// [`reachability_with`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Witness {
    /// `T` (n × n).
    pub t: DMatrix<f64>,
    /// `F` (m × n).
    pub f: DMatrix<f64>,
}

/// [`Reachability::statistic`] above which a target counts as unreachable and the solve is
/// refused. For reachable targets it stayed below 0.9 in 120 noisy trials (n = 3, 5, 8;
/// m = 2, 3; σ/signal = 1e-4 … 1e-1); `tests/suite/multi_input.rs` keeps 36 of them below 1.25.
pub const UNREACHABLE_STATISTIC: f64 = 5.0;
/// Factor `c` of the rounding estimate `ρ = c ε_machine κ` of [`reachability`]. Measured: on
/// exact data from 540 well-conditioned reachable targets (n = 3 … 8, m = 2 … 4, random `T0`,
/// `F0` and targets built by [`crate::design::place_multi`] on the least-squares model) the
/// residual stayed below 53 ε_machine κ (and below 6e-13, far under the floor 1e-10 of `z`).
pub const ROUNDING_ALLOWANCE: f64 = 1e3;
/// [`Reachability::residual`] below which a target is reachable to rounding (exact data).
pub const EXACT_RESIDUAL: f64 = 1e-9;

/// The answer of one solve: the gain, the transformation and the identified model.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// Pole-placement gain `F` (m × n); closed loop `A + B F`.
    pub f: DMatrix<f64>,
    /// Similarity `T` (n × n) with `x_d = T x`, eq. (8).
    pub t: DMatrix<f64>,
    /// Identified `Â = T⁻¹ Ad T − T⁻¹ Bd F`, eq. (22).
    pub a: DMatrix<f64>,
    /// Identified `B̂ = T⁻¹ Bd`, eq. (22).
    pub b: DMatrix<f64>,
    /// Singular values, conditioning and sizes.
    pub diagnostics: Diagnostics,
}

/// Largest state dimension accepted: the factorisation is O(n⁶) in it, and beyond a dozen
/// states a browser tab would appear to hang.
pub const MAX_STATES: usize = 12;

/// Checked problem sizes: n states, m inputs, N transitions (`samples`), prefilter order M and
/// the L data rows behind a factorisation (`N − M + 1` for one window; fewer or more for a
/// union of chunks, see [`crate::records`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Sizes {
    /// States n.
    pub n: usize,
    /// Inputs m.
    pub m: usize,
    /// Transitions N (for messages).
    pub samples: usize,
    /// Prefilter order M.
    pub order: usize,
    /// Data rows L.
    pub rows: usize,
}

fn list(values: &[f64]) -> String {
    values.iter().map(|v| Sig(*v, 3).to_string()).collect::<Vec<_>>().join(", ")
}

/// Validates the shapes, values and sizes of a problem.
///
/// `x0` is `n × (N+1)` (columns are samples `i … i+N`), `u0` is `m × N`, `ad` is `n × n`,
/// `bd` is `n × m`, `1 ≤ order ≤ N` (a [`RecordWindow`]), and there must be more equations than
/// unknowns.
fn check(x0: &DMatrix<f64>, u0: &DMatrix<f64>, ad: &DMatrix<f64>, bd: &DMatrix<f64>, order: usize) -> Result<Sizes> {
    check_window(&RecordWindow::new(x0, u0, order)?, ad, bd)
}

/// [`check`] on a checked window: the solver's size limits, the target and the number of rows.
fn check_window(window: &RecordWindow, ad: &DMatrix<f64>, bd: &DMatrix<f64>) -> Result<Sizes> {
    let (n, m) = (window.states(), window.inputs());
    if n > MAX_STATES {
        return Err(Error::invalid("x0", format!("may have at most {MAX_STATES} states (got {n})")));
    }
    if m > n {
        return Err(Error::invalid("u0", format!("may have at most as many inputs as x0 has states, {n} (got {m}); B must have full column rank")));
    }
    check_target_shape(ad, bd, n, m)?;
    check_finite(ad, "ad")?;
    check_finite(bd, "bd")?;
    let sizes = Sizes { n, m, samples: window.transitions(), order: window.order(), rows: window.rows() };
    check_rows(sizes)?;
    check_target(ad, bd, m)?;
    Ok(sizes)
}

fn check_target_shape(ad: &DMatrix<f64>, bd: &DMatrix<f64>, n: usize, m: usize) -> Result<()> {
    if ad.shape() != (n, n) {
        return Err(Error::invalid("ad", format!("must be {n}×{n} (got {}×{})", ad.nrows(), ad.ncols())));
    }
    if bd.shape() != (n, m) {
        return Err(Error::invalid("bd", format!("must be {n}×{m} (got {}×{})", bd.nrows(), bd.ncols())));
    }
    Ok(())
}

/// More equations than unknowns: `n L ≥ (n + m) n + 1`.
fn check_rows(sizes: Sizes) -> Result<()> {
    let Sizes { n, m, samples, order, rows } = sizes;
    let unknowns = (n + m) * n;
    if n * rows < unknowns + 1 {
        let need = (unknowns + 1).div_ceil(n);
        return Err(Error::Data(format!(
            "not enough data: N = {samples} samples with prefilter order M = {order} leave N − M + 1 = {rows} filtered samples, \
             {} equations for {unknowns} unknowns; N − M + 1 must be at least {need}",
            n * rows
        )));
    }
    Ok(())
}

/// The target must be controllable (eq. (7)): otherwise no nonsingular T maps the plant onto
/// it, and the structural analysis degenerates (Bd = 0 makes every (T, F) direction free).
#[allow(clippy::neg_cmp_op_on_partial_ord)]
fn check_target(ad: &DMatrix<f64>, bd: &DMatrix<f64>, m: usize) -> Result<()> {
    let bd_s = svd(bd)?.s;
    if !(bd_s.last().copied().unwrap_or(0.0) > 1e-12 * bd_s[0].max(f64::MIN_POSITIVE) && bd_s[0] > 0.0) {
        return Err(Error::invalid("bd", format!("must have full column rank {m} (its singular values are {})", list(&bd_s))));
    }
    if !crate::design::is_controllable(ad, bd)? {
        return Err(Error::invalid("ad", "and bd must form a controllable pair (the target closed loop of eq. (7)); (ad, bd) is not controllable"));
    }
    Ok(())
}

/// Solves one data-driven pole-placement problem (see [`Factorization::new`] and
/// [`Factorization::solve`]).
pub fn solve_data(x0: &DMatrix<f64>, u0: &DMatrix<f64>, ad: &DMatrix<f64>, bd: &DMatrix<f64>, method: Method, order: usize) -> Result<Solution> {
    Factorization::new(x0, u0, ad, bd, order)?.solve(method)
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn sizes_are_checked_with_named_fields() {
        let x0 = DMatrix::zeros(2, 11);
        let u0 = DMatrix::zeros(1, 10);
        let ad = DMatrix::zeros(2, 2);
        let bd = DMatrix::zeros(2, 1);
        let e = |r: Result<Factorization>| r.unwrap_err().to_string();
        assert!(e(Factorization::new(&x0, &u0, &ad, &bd, 0)).contains("prefilterOrder"));
        assert!(e(Factorization::new(&x0, &u0, &ad, &bd, 11)).contains("prefilterOrder"));
        assert!(e(Factorization::new(&x0, &DMatrix::zeros(1, 9), &ad, &bd, 1)).contains("u0"));
        assert!(e(Factorization::new(&x0, &u0, &DMatrix::zeros(3, 3), &bd, 1)).contains("ad"));
        assert!(e(Factorization::new(&x0, &u0, &ad, &DMatrix::zeros(2, 2), 1)).contains("bd"));
        let mut bad = x0.clone();
        bad[(1, 3)] = f64::NAN;
        let msg = e(Factorization::new(&bad, &u0, &ad, &bd, 1));
        assert!(msg.contains("x0") && msg.contains("row 1, column 3"), "{msg}");
        // 2 states, 1 input: 6 unknowns need 2(N − M + 1) ≥ 7, i.e. N − M + 1 ≥ 4.
        let msg = e(Factorization::new(&x0, &u0, &ad, &bd, 8));
        assert!(msg.contains("not enough data") && msg.contains("at least 4"), "{msg}");
    }
}
