//! Error metrics of Table 2 of \[SY17\], eqs. (65)–(68); ΔG in the convention that reproduces the
//! printed table (see docs/paper.md, known errors).

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result, Sig};
use crate::linalg::{eigenvalues, matlab_sort, C64};

/// The five metrics of one subsystem, plus the literal eq. (68).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Metrics {
    /// `δλ(Ad) = max_j |λ_j(A + B F) − p_j|`, eq. (65), with the true (A, B).
    pub pole_error: f64,
    /// `ΔA = ‖A − Â‖_F`, eq. (66).
    pub a_error: f64,
    /// `ΔB = ‖B − B̂‖_F`, eq. (66).
    pub b_error: f64,
    /// `δλ(A) = max_j |λ_j(A) − λ_j(Â)|`, eq. (67).
    pub model_pole_error: f64,
    /// `ΔG = sqrt(Σ_{k=0}^{10} ‖g(k) − ĝ(k)‖_F²)` with `g(0) = 0`, `g(k) = A^{k−1}B / h`:
    /// the convention that reproduces the printed Table 2 (MATLAB's `impulse`, pulse height 1/h).
    pub impulse_error: f64,
    /// Eq. (68) as printed: `Σ_{k=0}^{10} ‖x(k) − x̂(k)‖²` with the unit-pulse response
    /// `x(0) = 0`, `x(k) = A^{k−1}B` (no 1/h, no square root). Does not match Table 2.
    pub impulse_error_eq68: f64,
}

/// Largest distance between two eigenvalue lists after sorting each as MATLAB does.
pub fn max_sorted_distance(a: &[C64], b: &[C64]) -> f64 {
    let mut a = a.to_vec();
    let mut b = b.to_vec();
    matlab_sort(&mut a);
    matlab_sort(&mut b);
    a.iter().zip(&b).map(|(x, y)| (x - y).norm()).fold(0.0, f64::max)
}

/// `Σ_{k=1}^{10} ‖A^{k−1}B − Â^{k−1}B̂‖_F²` (the k = 0 term is zero for both).
fn impulse_sum_of_squares(a: &DMatrix<f64>, b: &DMatrix<f64>, a_hat: &DMatrix<f64>, b_hat: &DMatrix<f64>) -> f64 {
    let mut g = b.clone();
    let mut g_hat = b_hat.clone();
    let mut sum = 0.0;
    for _k in 1..=10 {
        sum += (&g - &g_hat).norm_squared();
        g = a * g;
        g_hat = a_hat * g_hat;
    }
    sum
}

/// Computes all metrics of one subsystem.
///
/// `a`, `b`: the true discrete model; `f`: the gain applied; `a_hat`, `b_hat`: the model to
/// judge; `poles`: the desired poles Λ; `h`: the sampling period (s), for ΔG's pulse height.
///
/// Implements eqs. (65)–(68) of \[SY17\]:
/// ```text
/// δλ(Ad) = max |λ_j(A + BF) − p_j|      ΔA = ‖A − Â‖_F    ΔB = ‖B − B̂‖_F
/// δλ(A)  = max |λ_j(A) − λ_j(Â)|        ΔG = sqrt(Σ_k ‖(A^{k−1}B − Â^{k−1}B̂)/h‖²)
/// ```
///
/// # Errors
/// When an eigenvalue computation fails its checks, or a metric overflows (a wildly unstable
/// identified model: its ten-step impulse response exceeds the range of `f64`).
pub fn metrics(a: &DMatrix<f64>, b: &DMatrix<f64>, f: &DMatrix<f64>, a_hat: &DMatrix<f64>, b_hat: &DMatrix<f64>, poles: &[C64], h: f64) -> Result<Metrics> {
    metrics_and_poles(a, b, f, a_hat, b_hat, poles, h).map(|(m, _)| m)
}

/// The poles the metrics are computed from: the achieved closed loop `eig(A + BF)` and the
/// identified open loop `eig(Â)`.
#[derive(Debug, Clone)]
pub struct Poles {
    /// `eig(A + BF)` with the true (A, B).
    pub closed_loop: Vec<C64>,
    /// `eig(Â)`.
    pub model: Vec<C64>,
}

/// As [`metrics`], also returning the eigenvalues it computed, so callers that show them do not
/// compute them again.
///
/// # Errors
/// As [`metrics`].
pub fn metrics_and_poles(a: &DMatrix<f64>, b: &DMatrix<f64>, f: &DMatrix<f64>, a_hat: &DMatrix<f64>, b_hat: &DMatrix<f64>, poles: &[C64], h: f64) -> Result<(Metrics, Poles)> {
    metrics_given_true_poles(a, &eigenvalues(a)?, b, f, a_hat, b_hat, poles, h)
}

/// As [`metrics_and_poles`], with `true_poles = eig(A)` given (the caller computes them once for
/// every solve on the same plant).
///
/// # Errors
/// As [`metrics`].
#[allow(clippy::too_many_arguments)]
pub fn metrics_given_true_poles(a: &DMatrix<f64>, true_poles: &[C64], b: &DMatrix<f64>, f: &DMatrix<f64>, a_hat: &DMatrix<f64>, b_hat: &DMatrix<f64>, poles: &[C64], h: f64) -> Result<(Metrics, Poles)> {
    let closed = eigenvalues(&(a + b * f))?;
    let model_poles = eigenvalues(a_hat)?;
    let sum = impulse_sum_of_squares(a, b, a_hat, b_hat);
    let m = Metrics {
        pole_error: max_sorted_distance(&closed, poles), // eq. (65)
        a_error: (a - a_hat).norm(),                     // eq. (66)
        b_error: (b - b_hat).norm(),
        model_pole_error: max_sorted_distance(true_poles, &model_poles), // eq. (67)
        impulse_error: sum.sqrt() / h,
        impulse_error_eq68: sum, // eq. (68) literally
    };
    let values = [m.pole_error, m.a_error, m.b_error, m.model_pole_error, m.impulse_error, m.impulse_error_eq68];
    if values.iter().any(|x| !x.is_finite()) {
        let radius = model_poles.iter().map(|z| z.norm()).fold(0.0, f64::max);
        return Err(Error::Numerical(format!(
            "the identified model is so far off that its errors overflow (spectral radius of Â = {}); the data do not determine it",
            Sig(radius, 3)
        )));
    }
    Ok((m, Poles { closed_loop: closed, model: model_poles }))
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn metrics_vanish_for_a_perfect_model_and_scale_with_h() {
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 0.1, 0.0, 0.9]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 0.1]);
        let f = DMatrix::from_row_slice(1, 2, &[-1.0, -2.0]);
        let poles = eigenvalues(&(&a + &b * &f)).unwrap();
        let m = metrics(&a, &b, &f, &a, &b, &poles, 0.1).unwrap();
        assert!(m.pole_error < 1e-14 && m.a_error == 0.0 && m.impulse_error == 0.0);
        // A B̂ offset by δ in one entry: only g(1) = B differs among impulse terms when Â = A? No:
        // every term A^{k-1}(B − B̂) differs; with A = I the ten terms are equal.
        let eye = DMatrix::<f64>::identity(2, 2);
        let b_hat = &b + DMatrix::from_row_slice(2, 1, &[0.01, 0.0]);
        let m = metrics(&eye, &b, &f, &eye, &b_hat, &poles, 0.1).unwrap();
        assert!((m.impulse_error_eq68 - 10.0 * 1e-4).abs() < 1e-15);
        assert!((m.impulse_error - (10.0_f64 * 1e-4).sqrt() / 0.1).abs() < 1e-13);
        assert!((m.b_error - 0.01).abs() < 1e-15);
    }

    #[test]
    fn an_overflowing_impulse_response_is_an_error_not_infinity() {
        let a = DMatrix::from_element(1, 1, 0.5);
        let b = DMatrix::from_element(1, 1, 1.0);
        let f = DMatrix::from_element(1, 1, 0.0);
        let a_hat = DMatrix::from_element(1, 1, 1e40);
        let e = metrics(&a, &b, &f, &a_hat, &b, &[C64::new(0.5, 0.0)], 0.1).unwrap_err().to_string();
        assert!(e.contains("overflow") && e.contains("1e40"), "{e}");
    }
}
