//! The matrix exponential by scaling and squaring with a diagonal Padé approximant \[MVL03\],
//! and the φ-functions of the exponential integrators read off one exponential of an augmented
//! matrix \[AMH11\], with their doubling relation \[SW09\].

use nalgebra::DMatrix;

use super::all_finite;
use crate::error::{Error, Result};

/// Matrix exponential `e^a` by scaling and squaring with the diagonal Padé approximant of
/// degree 8.
///
/// The argument is scaled by `2^-s` so that its 1-norm is at most 1/2, where the [8/8] Padé
/// approximant has a relative truncation error below 1e-20; the result is then squared `s` times.
///
/// # Errors
/// [`Error::Numerical`] when `a` has non-finite entries or the Padé denominator is singular.
///
/// ## Reference
/// Moler & Van Loan, "Nineteen dubious ways to compute the exponential of a matrix" \[MVL03\].
pub fn expm(a: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(Error::Internal("expm needs a square matrix".into()));
    }
    if !all_finite(a) {
        return Err(Error::Numerical("matrix exponential of a non-finite matrix".into()));
    }
    let norm1 = (0..n)
        .map(|j| a.column(j).iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0_f64, f64::max);
    let mut s = 0_i32;
    if norm1 > 0.5 {
        s = (norm1 / 0.5).log2().ceil() as i32;
    }
    let scaled = a / 2f64.powi(s);
    const Q: usize = 8;
    // c_k = (2q-k)! q! / ((2q)! k! (q-k)!), built by the recurrence c_k = c_{k-1} (q-k+1)/(k(2q-k+1)).
    let mut c = [0.0_f64; Q + 1];
    c[0] = 1.0;
    for k in 1..=Q {
        c[k] = c[k - 1] * (Q - k + 1) as f64 / (k as f64 * (2 * Q - k + 1) as f64);
    }
    let id = DMatrix::<f64>::identity(n, n);
    let mut num = id.clone() * c[0];
    let mut den = id.clone() * c[0];
    let mut power = id;
    for (k, ck) in c.iter().enumerate().skip(1) {
        power = &power * &scaled;
        let term = &power * *ck;
        num += &term;
        if k % 2 == 0 {
            den += &term;
        } else {
            den -= &term;
        }
    }
    let mut e = den
        .lu()
        .solve(&num)
        .ok_or_else(|| Error::Numerical("singular Padé denominator in expm".into()))?;
    for _ in 0..s {
        e = &e * &e;
    }
    if !all_finite(&e) {
        return Err(Error::Numerical("matrix exponential overflowed".into()));
    }
    Ok(e)
}

/// The exponential and the first φ-functions of a square matrix: `[e^a, φ1(a), …, φ_order(a)]`,
/// where `φ_k(z) = Σ_{j≥0} z^j / (j + k)!`, i.e.
/// ```text
/// φ0(z) = e^z,   φ1(z) = (e^z − 1)/z,   φ2(z) = (e^z − 1 − z)/z²,   φ_{k+1}(z) = (φ_k(z) − 1/k!)/z
/// ```
/// (the weights of exponential integrators), all read off one exponential of the augmented
/// block matrix
/// ```text
///     [a  I  0 … 0]            [e^a  φ1(a)  φ2(a) … φ_p(a)]
/// W = [0  0  I … 0]     e^W =  [ 0     I     I   … 1/(p−1)! I]
///     [      ⋱   I]            [            ⋱              ]
///     [0  0  0 … 0]            [ 0     0     0   …  I     ]
/// ```
/// so no power series or divided difference is formed: near a zero eigenvalue of `a` (an
/// integrator state) there is no cancellation, unlike `(e^z − 1)/z` evaluated as written.
///
/// # Errors
/// As [`expm`].
///
/// ## Reference
/// Al-Mohy & Higham, "Computing the action of the matrix exponential, with an application to
/// exponential integrators" \[AMH11\] §2 (the augmented matrix); the exponential itself by
/// [`expm`] \[MVL03\].
pub fn phi_functions(a: &DMatrix<f64>, order: usize) -> Result<Vec<DMatrix<f64>>> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(Error::Internal("phi_functions needs a square matrix".into()));
    }
    let size = n * (order + 1);
    let mut w = DMatrix::zeros(size, size);
    w.view_mut((0, 0), (n, n)).copy_from(a);
    for block in 0..order {
        for i in 0..n {
            w[(block * n + i, (block + 1) * n + i)] = 1.0;
        }
    }
    let e = expm(&w)?;
    Ok((0..=order).map(|k| e.view((0, k * n), (n, n)).into_owned()).collect())
}

/// The φ-functions of `2a` from those of `a` (`phi[k] = φ_k(a)`, `k = 0 …`), by the doubling
/// relation
/// ```text
/// φ_k(2a) = 2^−k [ φ0(a) φ_k(a) + Σ_{j=1}^{k} φ_j(a) / (k − j)! ]
/// ```
/// (for `k = 0` the squaring `e^{2a} = (e^a)²`). Every term is a product or sum of matrices that
/// commute, with positive coefficients, so the relation adds no cancellation.
///
/// ## Reference
/// Skaflestad & Wright, "The scaling and modified squaring method for matrix functions related
/// to the exponential" \[SW09\] (the relation their method uses to undo the scaling).
pub fn phi_functions_doubled(phi: &[DMatrix<f64>]) -> Vec<DMatrix<f64>> {
    let mut out = Vec::with_capacity(phi.len());
    for k in 0..phi.len() {
        let mut sum = &phi[0] * &phi[k];
        let mut factorial = 1.0;
        for j in (1..=k).rev() {
            // 1/(k − j)!, built as j runs down from k.
            sum += &phi[j] / factorial;
            factorial *= (k - j + 1) as f64;
        }
        out.push(sum / 2f64.powi(k as i32));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use super::super::pseudo_random_matrix;
    use nalgebra::DVector;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn phi_functions_match_closed_forms_on_a_diagonal_matrix_and_the_recurrence() {
        // On a diagonal matrix the φ-functions act entry by entry; the closed forms are evaluated
        // where they do not cancel (|z| ≥ 0.5), the series where they would (|z| small, and z = 0).
        let z = [-88.0 * 0.0143, -0.7, 0.5, 5.8 * 0.0143, 1e-9, 0.0];
        let a = DMatrix::from_diagonal(&DVector::from_column_slice(&z));
        let phi = phi_functions(&a, 3).unwrap();
        for (i, &zi) in z.iter().enumerate() {
            let want: [f64; 4] = if zi.abs() >= 0.5 {
                let e = zi.exp();
                [e, (e - 1.0) / zi, (e - 1.0 - zi) / (zi * zi), (e - 1.0 - zi - zi * zi / 2.0) / (zi * zi * zi)]
            } else {
                // Σ z^j/(j+k)! to convergence.
                std::array::from_fn(|k| {
                    let mut term = 1.0 / (1..=k).map(|m| m as f64).product::<f64>();
                    let mut sum = term;
                    for j in 1..40 {
                        term *= zi / (j + k) as f64;
                        sum += term;
                    }
                    sum
                })
            };
            for k in 0..4 {
                let got = phi[k][(i, i)];
                assert!((got - want[k]).abs() <= 1e-14 * want[k].abs().max(1.0), "φ{k}({zi}) = {got}, want {}", want[k]);
            }
        }
        // A full matrix: the recurrence z φ_{k+1}(z) = φ_k(z) − I/k! holds as a matrix identity.
        let b = pseudo_random_matrix(4, 4, 11) * 1.7;
        let phi = phi_functions(&b, 3).unwrap();
        let id = DMatrix::<f64>::identity(4, 4);
        for k in 0..3 {
            let inv_factorial = 1.0 / (1..=k).map(|m| m as f64).product::<f64>();
            let residual = &b * &phi[k + 1] - (&phi[k] - &id * inv_factorial);
            assert!(residual.amax() < 1e-13 * phi[k].amax().max(1.0), "recurrence k = {k}: {}", residual.amax());
        }
        assert!((&phi[0] - expm(&b).unwrap()).amax() < 1e-13 * phi[0].amax());
    }

    #[test]
    fn doubling_the_phi_functions_equals_computing_them_at_twice_the_argument() {
        for (seed, scale) in [(3, 0.4), (5, 2.5), (9, 0.01)] {
            let a = pseudo_random_matrix(4, 4, seed) * scale;
            let direct = phi_functions(&(&a * 2.0), 3).unwrap();
            let doubled = phi_functions_doubled(&phi_functions(&a, 3).unwrap());
            for k in 0..4 {
                let d = (&direct[k] - &doubled[k]).amax();
                assert!(d < 1e-13 * direct[k].amax().max(1.0), "φ{k}, scale {scale}: {d:e}");
            }
        }
    }

    #[test]
    fn expm_matches_closed_form_rotation_and_series() {
        let w = 3.0;
        let a = DMatrix::from_row_slice(2, 2, &[0.0, w, -w, 0.0]);
        let e = expm(&a).unwrap();
        let want = DMatrix::from_row_slice(2, 2, &[w.cos(), w.sin(), -w.sin(), w.cos()]);
        assert!((e - want).norm() < 1e-13);
        // Against a long Taylor series on a small-norm random matrix.
        let b = pseudo_random_matrix(5, 5, 3) * 0.3;
        let mut series = DMatrix::<f64>::identity(5, 5);
        let mut term = DMatrix::<f64>::identity(5, 5);
        for k in 1..40 {
            term = &term * &b / k as f64;
            series += &term;
        }
        assert!((expm(&b).unwrap() - series).norm() < 1e-13);
    }
}
