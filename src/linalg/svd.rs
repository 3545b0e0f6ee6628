//! The checked singular value decomposition: nalgebra's Golub–Kahan result verified for
//! orthogonality and residual, with a one-sided Jacobi fallback \[DV92\].

use nalgebra::DMatrix;

use super::{all_finite, descending_order};
use crate::error::{Error, Result};

/// A singular value decomposition `a = u · diag(s) · vᵀ`, singular values in descending order.
#[derive(Debug, Clone)]
pub struct Svd {
    /// Left singular vectors, `rows × k` with `k = min(rows, cols)`.
    pub u: DMatrix<f64>,
    /// Singular values, descending, length `k`.
    pub s: Vec<f64>,
    /// Right singular vectors, `cols × k`.
    pub v: DMatrix<f64>,
}

/// Singular value decomposition, checked.
///
/// The fast path is nalgebra's Golub–Kahan SVD with an iteration limit (`try_svd`, 200
/// iterations). Because nalgebra has open reports of wrong SVD results, every result is checked
/// before it is used: singular values finite and non-negative, `‖VᵀV − I‖` and `‖UᵀU − I‖` and the
/// reconstruction residual `‖A − UΣVᵀ‖ / ‖A‖` all below 1e-11. A result that fails any check, or
/// an iteration that does not finish, falls back to [`svd_jacobi`], whose result is checked the
/// same way. Singular values are returned in descending order.
///
/// # Errors
/// [`Error::Numerical`] for non-finite input or when neither method passes the checks.
pub fn svd(a: &DMatrix<f64>) -> Result<Svd> {
    if !all_finite(a) {
        return Err(Error::Numerical("singular value decomposition of non-finite data".into()));
    }
    // Entries near the ends of the floating-point range (1e300 typed into a target matrix)
    // overflow inside the iteration, where nalgebra then panics sorting a NaN singular value. The
    // matrix is brought to unit scale by a power of two first (exact), and the singular values
    // scaled back; matrices of ordinary scale are left as they are, bit for bit.
    // Entries far below the largest (1e-300 beside 1) underflow when squared, and the iteration
    // can then divide zero by zero: they are set to zero first. They change the matrix by less
    // than 2^-500 of its largest entry, far below the rounding of any SVD (ε‖A‖).
    let largest = a.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let negligible = largest * SVD_NEGLIGIBLE;
    let graded = a.iter().any(|&x| x != 0.0 && x.abs() < negligible);
    if largest > SVD_SAFE_MAX || (largest > 0.0 && largest < SVD_SAFE_MIN) || graded {
        let exponent = largest.log2().round() as i32;
        let scaled = a.map(|x| if x.abs() < negligible { 0.0 } else { x * 2f64.powi(-exponent) });
        let mut out = svd_unscaled(&scaled)?;
        for x in &mut out.s {
            *x *= 2f64.powi(exponent);
        }
        if out.s.iter().any(|x| !x.is_finite()) {
            return Err(Error::Numerical("singular values beyond the floating-point range".into()));
        }
        return Ok(out);
    }
    svd_unscaled(a)
}

/// Largest entry [`svd`] decomposes without rescaling (2^400).
const SVD_SAFE_MAX: f64 = 2.582_249_878_086_908_6e120;
/// Smallest non-zero largest entry [`svd`] decomposes without rescaling (2^-400).
const SVD_SAFE_MIN: f64 = 3.872_591_914_849_318_3e-121;

/// Entries below this fraction of the largest are zero to [`svd`] (2^-500).
const SVD_NEGLIGIBLE: f64 = 3.054_936_363_499_605e-151;

/// [`svd`] of a matrix of safe scale.
pub(super) fn svd_unscaled(a: &DMatrix<f64>) -> Result<Svd> {
    if let Some(d) = a.clone().try_svd(true, true, 1e-15, 200) {
        if let (Some(u), Some(vt)) = (d.u, d.v_t) {
            let k = d.singular_values.len();
            let order = descending_order(d.singular_values.as_slice());
            let s: Vec<f64> = order.iter().map(|&i| d.singular_values[i]).collect();
            let u = DMatrix::from_fn(u.nrows(), k, |r, c| u[(r, order[c])]);
            let v = DMatrix::from_fn(vt.ncols(), k, |r, c| vt[(order[c], r)]);
            let out = Svd { u, s, v };
            if svd_is_valid(a, &out) {
                return Ok(out);
            }
        }
    }
    let out = svd_jacobi(a)?;
    if svd_is_valid(a, &out) {
        Ok(out)
    } else {
        Err(Error::Numerical("singular value decomposition failed its checks".into()))
    }
}

/// Singular values only (descending), from the checked [`svd`].
///
/// The vectors are computed too, because they are what the check needs: a reconstruction
/// residual `‖A − UΣVᵀ‖ ≤ 1e-11 ‖A‖` with orthonormal factors bounds the error of *every*
/// singular value by `1e-11 ‖A‖` (Weyl), including the small ones that decide rank and TLS
/// well-posedness. A check on the values alone (`Σσ² = ‖A‖_F²`) cannot see an error `δ` in a
/// value `σ`: it moves the sum by only `2σδ`.
///
/// # Errors
/// As [`svd`].
pub fn singular_values(a: &DMatrix<f64>) -> Result<Vec<f64>> {
    Ok(svd(a)?.s)
}

/// The checks [`svd`] applies: finite non-negative values, orthonormal factors, small residual.
/// Columns of `u` belonging to zero singular values are not required to be orthonormal.
pub fn svd_is_valid(a: &DMatrix<f64>, d: &Svd) -> bool {
    let k = a.nrows().min(a.ncols());
    if d.s.len() != k || d.u.shape() != (a.nrows(), k) || d.v.shape() != (a.ncols(), k) {
        return false;
    }
    if d.s.iter().any(|s| !(s.is_finite() && *s >= 0.0)) || !all_finite(&d.u) || !all_finite(&d.v) {
        return false;
    }
    let tol = 1e-11;
    let scale = a.norm().max(f64::MIN_POSITIVE);
    // The residual ‖UΣVᵀ − A‖_F: UΣ by scaling the columns of U, then A − (UΣ)Vᵀ in one product.
    let mut us = d.u.clone();
    for (j, s) in d.s.iter().enumerate() {
        us.column_mut(j).scale_mut(*s);
    }
    let vt = d.v.transpose();
    let mut residual = a.clone();
    residual.gemm(-1.0, &us, &vt, 1.0);
    if residual.norm() > tol * scale {
        return false;
    }
    if off_identity(&(&vt * &d.v)) > tol * k as f64 {
        return false;
    }
    let smax = d.s.first().copied().unwrap_or(0.0);
    let live: Vec<usize> = (0..k).filter(|&i| d.s[i] > 1e-13 * smax).collect();
    let gram = if live.len() == k {
        d.u.transpose() * &d.u
    } else {
        let ul = DMatrix::from_fn(a.nrows(), live.len(), |r, c| d.u[(r, live[c])]);
        ul.transpose() * &ul
    };
    off_identity(&gram) <= tol * k as f64
}

/// `‖G − I‖_F` of a square `g`, without forming `I`.
fn off_identity(g: &DMatrix<f64>) -> f64 {
    let mut sum = 0.0;
    for j in 0..g.ncols() {
        for (i, x) in g.column(j).iter().enumerate() {
            let e = x - if i == j { 1.0 } else { 0.0 };
            sum += e * e;
        }
    }
    sum.sqrt()
}

/// Singular value decomposition by one-sided Jacobi rotations (the verified fallback of
/// [`svd`], and an independent check of it in the tests).
///
/// Columns of `a` are orthogonalised pairwise by plane rotations accumulated in `v`; the column
/// norms are the singular values. Sweeps stop when every pair is orthogonal to `m ε` relative;
/// more than 80 sweeps is reported as an error rather than returning an unconverged result.
/// A wide matrix is decomposed through its transpose.
///
/// # Errors
/// [`Error::Numerical`] for non-finite input or when the sweeps do not converge.
///
/// ## Reference
/// Demmel & Veselić, "Jacobi's method is more accurate than QR" \[DV92\].
pub fn svd_jacobi(a: &DMatrix<f64>) -> Result<Svd> {
    if !all_finite(a) {
        return Err(Error::Numerical("singular value decomposition of non-finite data".into()));
    }
    let (m, n) = a.shape();
    if m < n {
        let t = svd_jacobi(&a.transpose())?;
        return Ok(Svd { u: t.v, s: t.s, v: t.u });
    }
    // Column-major working copies; columns are contiguous slices, so the inner loops vectorise.
    let mut w: Vec<f64> = a.as_slice().to_vec();
    let mut v: Vec<f64> = DMatrix::<f64>::identity(n, n).as_slice().to_vec();
    // Rotation threshold: a pair counts as orthogonal when |γ| ≤ m·ε·sqrt(αβ), the level of
    // rounding in the inner products themselves (a stricter threshold only adds sweeps).
    let tol = m as f64 * f64::EPSILON;
    let mut converged = n < 2;
    for _sweep in 0..80 {
        let mut rotated = false;
        for p in 0..n.saturating_sub(1) {
            for q in (p + 1)..n {
                let (head, tail) = w.split_at_mut(q * m);
                let wp = &mut head[p * m..(p + 1) * m];
                let wq = &mut tail[..m];
                let (mut alpha, mut beta, mut gamma) = (0.0, 0.0, 0.0);
                for (x, y) in wp.iter().zip(wq.iter()) {
                    alpha += x * x;
                    beta += y * y;
                    gamma += x * y;
                }
                if gamma == 0.0 || gamma.abs() <= tol * (alpha * beta).sqrt() {
                    continue;
                }
                rotated = true;
                let zeta = (beta - alpha) / (2.0 * gamma);
                let t = if zeta == 0.0 { 1.0 } else { zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt()) };
                let cs = 1.0 / (1.0 + t * t).sqrt();
                let sn = cs * t;
                for (x, y) in wp.iter_mut().zip(wq.iter_mut()) {
                    let (a0, b0) = (*x, *y);
                    *x = cs * a0 - sn * b0;
                    *y = sn * a0 + cs * b0;
                }
                let (vh, vt) = v.split_at_mut(q * n);
                let vp = &mut vh[p * n..(p + 1) * n];
                let vq = &mut vt[..n];
                for (x, y) in vp.iter_mut().zip(vq.iter_mut()) {
                    let (a0, b0) = (*x, *y);
                    *x = cs * a0 - sn * b0;
                    *y = sn * a0 + cs * b0;
                }
            }
        }
        if !rotated {
            converged = true;
            break;
        }
    }
    if !converged {
        return Err(Error::Numerical("Jacobi SVD did not converge in 80 sweeps".into()));
    }
    let w = DMatrix::from_vec(m, n, w);
    let v = DMatrix::from_vec(n, n, v);
    let norms: Vec<f64> = (0..n).map(|j| w.column(j).norm()).collect();
    let order = descending_order(&norms);
    let mut u = DMatrix::zeros(m, n);
    let mut vs = DMatrix::zeros(n, n);
    let mut s = Vec::with_capacity(n);
    for (k, &j) in order.iter().enumerate() {
        s.push(norms[j]);
        if norms[j] > 0.0 {
            u.set_column(k, &(w.column(j) / norms[j]));
        }
        vs.set_column(k, &v.column(j));
    }
    Ok(Svd { u, s, v: vs })
}

#[cfg(test)]
mod tests {
    use super::*;
    use super::super::pseudo_random_matrix;
    use nalgebra::DVector;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn svd_reconstructs_and_is_orthogonal_on_tall_wide_and_rank_deficient() {
        for (r, c, seed) in [(36, 21, 1), (7, 3, 2), (3, 7, 3), (1, 1, 4)] {
            let a = pseudo_random_matrix(r, c, seed);
            let d = svd(&a).unwrap();
            let k = r.min(c);
            let sig = DMatrix::from_diagonal(&DVector::from_vec(d.s.clone()));
            assert!((&d.u * sig * d.v.transpose() - &a).norm() < 1e-12 * a.norm());
            assert!((d.v.transpose() * &d.v - DMatrix::<f64>::identity(k, k)).norm() < 1e-12);
            assert!(d.s.windows(2).all(|w| w[0] >= w[1]));
        }
        // Rank 2 matrix of size 6x4: two zero singular values, right null space exact.
        let x = pseudo_random_matrix(6, 2, 9);
        let y = pseudo_random_matrix(2, 4, 10);
        let a = &x * &y;
        let d = svd(&a).unwrap();
        assert!(d.s[2] < 1e-14 * d.s[0] && d.s[3] < 1e-14 * d.s[0]);
        assert!((&a * d.v.column(3)).norm() < 1e-13 * d.s[0]);
    }

    #[test]
    fn svd_agrees_with_a_matrix_of_known_singular_values() {
        // a = Q1 diag(s) Q2ᵀ with orthogonal Q from a rotation product; singular values spanning
        // 12 orders of magnitude.
        let want = [1e3, 1.0, 1e-3, 1e-6, 1e-9];
        let g = pseudo_random_matrix(8, 5, 11);
        let q1 = g.qr().q();
        let h = pseudo_random_matrix(5, 5, 12);
        let q2 = h.qr().q();
        let a = &q1 * DMatrix::from_diagonal(&DVector::from_row_slice(&want)) * q2.transpose();
        let d = svd(&a).unwrap();
        for (got, want) in d.s.iter().zip(want) {
            assert!((got - want).abs() < 1e-12 * 1e3, "{got} vs {want}");
        }
    }

    #[test]
    fn the_check_refuses_factors_off_orthonormal_but_ignores_u_of_zero_values() {
        // Rank 2, 5 × 4: two singular values are zero.
        let want = [3.0, 0.5, 0.0, 0.0];
        let q1 = pseudo_random_matrix(5, 4, 61).qr().q();
        let q2 = pseudo_random_matrix(4, 4, 62).qr().q();
        let a = &q1 * DMatrix::from_diagonal(&DVector::from_row_slice(&want)) * q2.transpose();
        let good = Svd { u: q1.clone(), s: want.to_vec(), v: q2.clone() };
        assert!(svd_is_valid(&a, &good));
        // Columns of U belonging to zero values are free.
        let mut free = good.clone();
        free.u.column_mut(3).fill(0.0);
        assert!(svd_is_valid(&a, &free));
        // A live column of U (or of V) stretched by 1 + 1e-9, its value shrunk to keep UΣVᵀ:
        // the residual stays ~1e-16, the Gram matrix is 2e-9 off the identity.
        let stretch = 1.0 + 1e-9;
        let mut u_off = good.clone();
        u_off.u.column_mut(1).scale_mut(stretch);
        u_off.s[1] /= stretch;
        assert!((&u_off.u * DMatrix::from_diagonal(&DVector::from_row_slice(&u_off.s)) * u_off.v.transpose() - &a).norm() < 1e-14);
        assert!(!svd_is_valid(&a, &u_off));
        let mut v_off = good.clone();
        v_off.v.column_mut(0).scale_mut(stretch);
        v_off.s[0] /= stretch;
        assert!(!svd_is_valid(&a, &v_off));
        // Orthonormal factors with a wrong value: the residual refuses it.
        let mut s_off = good.clone();
        s_off.s[1] = 0.5 + 1e-9;
        assert!(!svd_is_valid(&a, &s_off));
    }

    #[test]
    fn a_wrong_small_singular_value_fails_the_check_that_a_sum_of_squares_would_pass() {
        let want = [2.0, 1.0, 1e-3, 1e-6];
        let q1 = pseudo_random_matrix(6, 4, 51).qr().q();
        let q2 = pseudo_random_matrix(4, 4, 52).qr().q();
        let a = &q1 * DMatrix::from_diagonal(&DVector::from_row_slice(&want)) * q2.transpose();
        let good = svd(&a).unwrap();
        assert!(svd_is_valid(&a, &good));
        // The smallest value off by a factor of 11 (1e-6 → 1.1e-5): Σσ² moves by ~1e-10 of ‖A‖²,
        // inside a 1e-10 energy tolerance, yet rank and TLS decisions read exactly this value.
        let mut bad = good.clone();
        bad.s[3] = 1.1e-5;
        let energy: f64 = bad.s.iter().map(|x| x * x).sum();
        assert!((energy - a.norm_squared()).abs() <= 1e-10 * a.norm_squared());
        assert!(!svd_is_valid(&a, &bad));
        let got = singular_values(&a).unwrap();
        assert!((got[3] - 1e-6).abs() < 1e-12, "{got:?}");
    }
}
