//! Helpers shared by the integration tests (native and wasm32).
#![allow(dead_code)]

use nalgebra::DMatrix;
use serde::Deserialize;

/// The paper's printed numbers (tests/fixtures/paper.json, loaded at compile time so the same
/// tests run under wasm32 without a file system).
#[derive(Debug, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Paper {
    pub a1: Vec<Vec<f64>>,
    pub a1_corrected: Vec<Vec<f64>>,
    pub b1: Vec<Vec<f64>>,
    pub a2: Vec<Vec<f64>>,
    pub b2: Vec<Vec<f64>>,
    pub a1_nominal: Vec<Vec<f64>>,
    pub b1_nominal: Vec<Vec<f64>>,
    pub a2_nominal: Vec<Vec<f64>>,
    pub b2_nominal: Vec<Vec<f64>>,
    pub unstable_eigenvalue: f64,
    pub lambda1: Vec<f64>,
    pub lambda2: Vec<f64>,
    pub f1: Vec<f64>,
    pub f2: Vec<f64>,
    pub initial_checked: Checked,
    pub spec_medians: SpecMedians,
}

#[derive(Debug, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Checked {
    pub values: Vec<f64>,
    pub half_unit: Vec<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct SpecMedians {
    pub dl_ad1: std::collections::BTreeMap<String, f64>,
    pub dl_ad2: std::collections::BTreeMap<String, f64>,
}

pub fn paper() -> Paper {
    serde_json::from_str(include_str!("../fixtures/paper.json")).expect("fixture parses")
}

pub fn mat(rows: &[Vec<f64>]) -> DMatrix<f64> {
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

/// Largest entrywise difference.
pub fn max_abs_diff(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    assert_eq!(a.shape(), b.shape());
    a.iter().zip(b.iter()).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

/// Relative difference in the Frobenius norm.
pub fn rel_diff(got: &DMatrix<f64>, want: &DMatrix<f64>) -> f64 {
    (got - want).norm() / want.norm().max(1e-300)
}

pub fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    ddpp::studies::percentile(&v, 0.5)
}
