//! Own data: data-driven pole placement of a recorded experiment (any n ≤ 12 states, m ≤ n
//! inputs), as the CLI's `ddpp identify` and the page's import use it.
//!
//! The target `(Ad, Bd)` of eq. (7) is given explicitly, or built from desired poles:
//! - `canonical` (one input): the controllable canonical pair of the poles;
//! - `data` (any number of inputs; the default for several): a *reachable* target built from the
//!   same data, `Ad = Â + B̂ F0`, `Bd = B̂`, where `(Â, B̂)` is the least-squares model of the
//!   window without prefilter ([`least_squares_model`]) and `F0` places the poles on it
//!   ([`place_multi`]).
//!
//! With several inputs an arbitrary explicit target is generically not reachable from the
//! plant (see [`crate::solver::reachability`]); such a solve is refused rather than
//! returning a wrong model.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use crate::config::{from_value_with_path, matrix_from_ragged, matrix_from_rows, parse_json, rows_of};
use crate::design::{canonical_pair, place_multi, validate_poles, Pole};
use crate::error::{Error, Result};
use crate::solver::{least_squares_model, Diagnostics, Factorization, Method};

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

/// Input of `ddpp identify`.
#[derive(Debug, Clone, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct IdentifyInput {
    /// Measured states, one array of n per sample, N + 1 samples.
    pub x0: Vec<Vec<f64>>,
    /// Inputs, one array of m per sample, N samples.
    pub u0: Vec<Vec<f64>>,
    /// Target Ad (n × n), with `bd`.
    #[serde(default)]
    pub ad: Option<Vec<Vec<f64>>>,
    /// Target Bd (n × m), with `ad`.
    #[serde(default)]
    pub bd: Option<Vec<Vec<f64>>>,
    /// Desired poles, in place of `ad`/`bd` (complex as `[re, im]`).
    #[serde(default)]
    pub poles: Option<Vec<Pole>>,
    /// How to build the target from `poles`: `canonical` (default for one input) or `data`
    /// (default for several).
    #[serde(default)]
    pub target: Option<IdentifyTarget>,
    /// `ls` or `tls` (default `tls`).
    #[serde(default)]
    pub method: Method,
    /// Prefilter order M (default 1 = none).
    #[serde(default = "one")]
    pub prefilter_order: usize,
}

fn one() -> usize {
    1
}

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

/// Output of `ddpp identify`.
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
}

/// `ddpp identify` on a JSON text.
///
/// # Errors
/// Field-named errors for malformed input (syntax errors with line and column); solver errors
/// for data that do not determine F.
pub fn identify_json(text: &str) -> Result<IdentifyOutput> {
    let input: IdentifyInput = from_value_with_path(parse_json(text, "input")?, "input")?;
    identify(&input)
}

/// Builds the target pair of an [`IdentifyInput`] for data `x0` (n × (N+1)), `u0` (m × N).
///
/// # Errors
/// Field-named errors for a missing, mis-shaped or contradictory target.
pub fn target_pair(input: &IdentifyInput, x0: &DMatrix<f64>, u0: &DMatrix<f64>) -> Result<(IdentifyTarget, DMatrix<f64>, DMatrix<f64>)> {
    let n = x0.nrows();
    let m = u0.nrows();
    match (&input.ad, &input.bd, &input.poles) {
        (Some(ad), Some(bd), None) => {
            if let Some(kind) = input.target.filter(|k| *k != IdentifyTarget::Explicit) {
                return Err(Error::invalid("target", format!("is \"{}\" but ad and bd are given: give poles for a built target", kind.name())));
            }
            Ok((IdentifyTarget::Explicit, matrix_from_rows(ad, n, n, "ad")?, matrix_from_rows(bd, n, m, "bd")?))
        }
        (None, None, Some(p)) => {
            let p: Vec<_> = p.iter().map(|q| q.to_complex()).collect();
            validate_poles(&p, n, "poles")?;
            let kind = input.target.unwrap_or(if m == 1 { IdentifyTarget::Canonical } else { IdentifyTarget::Data });
            match kind {
                IdentifyTarget::Canonical if m == 1 => {
                    let (ad, bd) = canonical_pair(&p);
                    Ok((kind, ad, bd))
                }
                IdentifyTarget::Canonical => Err(Error::invalid(
                    "target",
                    format!("\"canonical\" needs one input (u0 has {m}): use \"data\", or give ad and bd"),
                )),
                IdentifyTarget::Data => {
                    // Unfiltered, like the reachability check the solve runs on it.
                    let model = least_squares_model(x0, u0, 1)?;
                    let (a, b) = (model.a, model.b);
                    let f0 = place_multi(&a, &b, &p).map_err(|e| Error::invalid("target", format!("\"data\" failed: the least-squares model of the data: {e}")))?;
                    Ok((kind, &a + &b * f0, b))
                }
                IdentifyTarget::Explicit => Err(Error::invalid("target", "\"explicit\" needs ad and bd instead of poles")),
            }
        }
        _ => Err(Error::invalid("ad", "and bd together, or poles alone, must be given")),
    }
}

/// Solves an [`IdentifyInput`].
///
/// # Errors
/// As [`identify_json`].
pub fn identify(input: &IdentifyInput) -> Result<IdentifyOutput> {
    let x0 = matrix_from_ragged(&input.x0, "x0")?.transpose();
    let u0 = matrix_from_ragged(&input.u0, "u0")?.transpose();
    let (kind, ad, bd) = target_pair(input, &x0, &u0)?;
    let fact = Factorization::new(&x0, &u0, &ad, &bd, input.prefilter_order)?;
    let sol = fact.solve(input.method)?;
    Ok(IdentifyOutput {
        f: rows_of(&sol.f),
        t: rows_of(&sol.t),
        a: rows_of(&sol.a),
        b: rows_of(&sol.b),
        target: TargetPair { kind, ad: rows_of(&ad), bd: rows_of(&bd) },
        singular_values: sol.diagnostics.singular_values.clone(),
        diagnostics: sol.diagnostics,
    })
}
