//! Dense linear algebra the solver relies on, written so that every result is checked.
//!
//! nalgebra is used for storage, LU solves, Householder Hessenberg reduction and the Kronecker
//! product; the two routines with open upstream reports of silent failures or non-termination
//! (SVD, and non-symmetric eigenvalues) are implemented here instead, with hard iteration limits
//! and result checks:
//!
//! - [`svd`]: one-sided Jacobi (Hestenes), which is accurate for the small singular values that
//!   TLS depends on, and whose convergence is monitored sweep by sweep.
//! - [`eigenvalues`]: balancing by powers of two ([`balance`], after Parlett & Reinsch),
//!   Hessenberg reduction and the Francis double-shift QR iteration with exceptional shifts
//!   (after Golub & Van Loan), with a bound on the number of steps; the result is checked by the
//!   trace and by a residual certificate for every eigenvalue.
//! - [`expm`]: scaling and squaring with a diagonal Padé approximant.
//!
//! # Files
//! - this file: the complex type, the Kronecker product and `vec` of eqs. (1)–(2), sorting,
//!   condition numbers and checked linear solves;
//! - `expm.rs`: [`expm`] and the φ-functions of the exponential integrators;
//! - `svd.rs`: the checked [`svd`] and its one-sided Jacobi fallback;
//! - `eigen.rs`: [`eigenvalues`] (balancing, Hessenberg QR, the checks) and [`balance`].

use nalgebra::{Complex, DMatrix, DVector};

use crate::error::{Error, Result};

mod eigen;
mod expm;
mod svd;

pub use eigen::*;
pub use expm::*;
pub use svd::*;

/// Complex number type used for poles and eigenvalues.
pub type C64 = Complex<f64>;

/// Kronecker product `a ⊗ b` (notation of eq. (1) of \[SY17\]): a thin wrapper over nalgebra's
/// `kronecker`, kept so the solver's formulas read as in the paper.
pub fn kron(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    a.kronecker(b)
}

/// Column-stacking vectorisation `vec(a)` (eq. (2) of \[SY17\]).
pub fn vec(a: &DMatrix<f64>) -> DVector<f64> {
    DVector::from_column_slice(a.as_slice())
}

/// True when every entry is finite.
pub fn all_finite(a: &DMatrix<f64>) -> bool {
    a.as_slice().iter().all(|x| x.is_finite())
}

/// Coefficients `[1, a_1, …, a_n]` of the monic polynomial `Π (z − p_j)`.
///
/// The roots must form a self-conjugate set; the imaginary parts that rounding leaves in the
/// product are discarded.
pub fn poly_from_roots(roots: &[C64]) -> Vec<f64> {
    let mut c = vec![C64::new(1.0, 0.0)];
    for &r in roots {
        let mut next = vec![C64::new(0.0, 0.0); c.len() + 1];
        for (k, &ck) in c.iter().enumerate() {
            next[k] += ck;
            next[k + 1] -= ck * r;
        }
        c = next;
    }
    c.into_iter().map(|z| z.re).collect()
}

/// Sorts a list of eigenvalues as MATLAB's `sort` does.
///
/// A list with any non-real entry is sorted by modulus, ties broken by the phase angle in
/// `(−π, π]`; an all-real list is sorted by value.
pub fn matlab_sort(values: &mut [C64]) {
    let complex = values.iter().any(|z| z.im != 0.0);
    if complex {
        insertion_sort_by(values, |a, b| a.norm().total_cmp(&b.norm()).then_with(|| a.arg().total_cmp(&b.arg())));
    } else {
        insertion_sort_by(values, |a, b| a.re.total_cmp(&b.re));
    }
}

/// Stable insertion sort: the lists sorted here have at most a few dozen entries, and one small
/// routine keeps the WebAssembly module smaller than a quicksort per comparison closure.
pub fn insertion_sort_by<T: Copy>(v: &mut [T], mut cmp: impl FnMut(&T, &T) -> std::cmp::Ordering) {
    for i in 1..v.len() {
        let x = v[i];
        let mut j = i;
        while j > 0 && cmp(&v[j - 1], &x) == std::cmp::Ordering::Greater {
            v[j] = v[j - 1];
            j -= 1;
        }
        v[j] = x;
    }
}

/// Indices that order `values` from largest to smallest (stable).
pub fn descending_order(values: &[f64]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..values.len()).collect();
    insertion_sort_by(&mut order, |&i, &j| values[j].total_cmp(&values[i]));
    order
}

/// Smallest and largest singular values ratio of a matrix (`σ_max / σ_min`, infinite when
/// singular).
pub fn condition_number(a: &DMatrix<f64>) -> Result<f64> {
    let d = svd(a)?;
    let max = d.s.first().copied().unwrap_or(0.0);
    let min = d.s.last().copied().unwrap_or(0.0);
    Ok(if min > 0.0 { max / min } else { f64::INFINITY })
}

/// Solves `a x = b` by LU with partial pivoting, refusing a numerically singular `a`.
pub fn solve(a: &DMatrix<f64>, b: &DMatrix<f64>, what: &str) -> Result<DMatrix<f64>> {
    let x = a
        .clone()
        .lu()
        .solve(b)
        .ok_or_else(|| Error::Numerical(format!("{what} is singular")))?;
    if !all_finite(&x) {
        return Err(Error::Numerical(format!("{what} is singular")));
    }
    Ok(x)
}

#[cfg(test)]
fn pseudo_random_matrix(rows: usize, cols: usize, seed: u64) -> DMatrix<f64> {
    let mut rng = crate::rng::Rng::new(seed);
    DMatrix::from_fn(rows, cols, |_, _| rng.uniform() * 2.0 - 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn matlab_sort_orders_complex_by_modulus_then_angle_and_real_by_value() {
        let mut v = vec![C64::new(-0.5, 0.0), C64::new(0.0, -0.5), C64::new(0.0, 0.5), C64::new(0.1, 0.0)];
        matlab_sort(&mut v);
        let want = [C64::new(0.1, 0.0), C64::new(0.0, -0.5), C64::new(0.0, 0.5), C64::new(-0.5, 0.0)];
        assert_eq!(v, want);
        let mut r = vec![C64::new(0.7, 0.0), C64::new(-0.9, 0.0), C64::new(0.1, 0.0)];
        matlab_sort(&mut r);
        assert_eq!(r.iter().map(|z| z.re).collect::<Vec<_>>(), vec![-0.9, 0.1, 0.7]);
    }

    #[test]
    fn kron_and_vec_satisfy_the_vec_identity() {
        // vec(M N D) = (Dᵀ ⊗ M) vec(N)
        let m = pseudo_random_matrix(3, 2, 21);
        let n = pseudo_random_matrix(2, 4, 22);
        let d = pseudo_random_matrix(4, 3, 23);
        let lhs = vec(&(&m * &n * &d));
        let rhs = kron(&d.transpose(), &m) * vec(&n);
        assert!((lhs - rhs).norm() < 1e-13);
    }
}
