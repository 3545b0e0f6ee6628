//! Eigenvalues of a real square matrix: Parlett–Reinsch balancing \[PR69\], Hessenberg reduction
//! and the Francis double-shift QR iteration with exceptional shifts \[GVL13\] \[MPW70\], bounded,
//! and every result certified.

use nalgebra::DMatrix;

use super::{all_finite, svd, C64};
use crate::error::{Error, Num, Result};


/// Eigenvalues of a real square matrix.
///
/// The matrix is balanced ([`balance`]: an exact diagonal similarity by powers of two that evens
/// out row and column norms, so that a badly scaled matrix does not lose its small eigenvalues to
/// the rounding of its large entries), reduced to upper Hessenberg form by nalgebra's Householder
/// `Hessenberg`, and brought to real Schur form by the Francis implicit double-shift QR
/// iteration, whose 1×1 and 2×2 diagonal blocks give the eigenvalues. The iteration is bounded
/// by `30·max(n, 10)` QR steps in all; reaching the bound is an error, never a hang.
///
/// Eigenvalues come in the order of the Schur form's diagonal; a complex pair is two adjacent
/// exact conjugates, the one with positive imaginary part first.
///
/// The result is verified, not trusted: every value finite, complex ones in exact conjugate
/// pairs; their sum equal to the trace; and each one, `λ`, an exact eigenvalue of a matrix within
/// `1e-12·‖B‖_F` of the balanced matrix `B`, certified by a vector `v` with
/// `‖(B − λI) v‖ ≤ 1e-12·‖B‖_F·‖v‖` that is multiplied out here (`v` from inverse iteration, or
/// else the right singular vector of the smallest singular value of `B − λI`, or of its real
/// `2n × 2n` embedding for complex `λ`). Repeated eigenvalues pass: their computed values scatter
/// by `ε^(1/k)`, but `B − λI` is singular to rounding at each of them.
///
/// nalgebra's own `Schur` is not used: it has no exceptional shifts, and on matrices whose
/// eigenvalues lie evenly on a circle (a cyclic permutation, or the balanced companion matrix of
/// the poles ±0.5, ±0.5i) its shifts never move, so it stops only at its iteration limit.
///
/// # Errors
/// [`Error::Numerical`] for non-finite input, when the iteration limit is reached, or when a
/// check of the result fails (the message names which).
///
/// ## Reference
/// Golub & Van Loan, *Matrix Computations*, 4th ed., §7.5 (Algorithms 7.5.1 and 7.5.2)
/// \[GVL13\]; balancing after Parlett & Reinsch \[PR69\]; exceptional shifts after Martin, Peters
/// & Wilkinson \[MPW70\].
pub fn eigenvalues(a: &DMatrix<f64>) -> Result<Vec<C64>> {
    eigenvalues_bounded(a, 30 * a.nrows().max(10))
}

/// [`eigenvalues`] with an explicit bound on the total number of QR steps.
fn eigenvalues_bounded(a: &DMatrix<f64>, max_steps: usize) -> Result<Vec<C64>> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(Error::Internal("eigenvalues need a square matrix".into()));
    }
    if !all_finite(a) {
        return Err(Error::Numerical("eigenvalues of a non-finite matrix".into()));
    }
    if n == 0 {
        return Ok(Vec::new());
    }
    // Balance, then scale by a power of two to a largest entry in [1, 2), so that no norm in the
    // reduction, the iteration or the checks can overflow or underflow; both steps are exact
    // (up to entries below 2^-1022 of the largest), and the eigenvalues scale back exactly.
    let mut b = balance(a);
    let largest = b.amax();
    let exponent = if largest > 0.0 { binary_exponent(largest).clamp(-1000, 1000) } else { 0 };
    if exponent != 0 {
        b.scale_mut(pow2(-exponent));
    }
    let h = nalgebra::linalg::Hessenberg::new(b.clone()).unpack_h();
    if !all_finite(&h) {
        return Err(Error::Numerical("Hessenberg reduction overflowed".into()));
    }
    let eig = hessenberg_eigenvalues(h, max_steps)?;
    check_eigenvalues(&b, &eig).map_err(|e| match e {
        Error::Numerical(msg) if exponent != 0 => Error::Numerical(format!("{msg} (values of the balanced matrix scaled by 2^{})", -exponent)),
        other => other,
    })?;
    let factor = pow2(exponent);
    let eig: Vec<C64> = eig.into_iter().map(|z| z * factor).collect();
    if eig.iter().any(|z| !z.re.is_finite() || !z.im.is_finite()) {
        return Err(Error::Numerical("eigenvalues overflow the floating-point range".into()));
    }
    Ok(eig)
}

/// Relative tolerance of the eigenvalue certificate in [`check_eigenvalues`].
///
/// A backward stable QR iteration returns exact eigenvalues of `B + E` with `‖E‖` a modest
/// multiple of `ε‖B‖`, whatever the multiplicity: at a triple root the computed values scatter by
/// `ε^(1/3) ≈ 6e-6`, yet `B − λI` stays singular to `~ε‖B‖` at each of them. Measured on the unit
/// tests (companion matrices up to degree 12 with 12-fold, clustered and evenly spread roots,
/// `T·J·T⁻¹` with Jordan blocks, dense random and badly scaled matrices) the certificate
/// `‖(B − λI)v‖ / ‖B‖_F` stays below 7.1e-15 by inverse iteration (the first iterate, as used)
/// and below 5.8e-16 by the SVD route; 1e-12 leaves a margin of over 100 and still rejects a
/// value that is off by 1e-12·‖B‖ on a well-conditioned matrix (one moved by 1e-9 fails it, see
/// the tests).
const EIGEN_RESIDUAL_TOL: f64 = 1e-12;

/// Checks computed eigenvalues `eig` of `b`, the balanced matrix (exactly similar to the input,
/// up to a power-of-two scale).
///
/// 1. every value finite, and complex values in adjacent exact conjugate pairs;
/// 2. `Σ λ = tr b` to `1e-9·(1 + n·max|b_ij|)`;
/// 3. for each `λ` (one of each pair), a vector `x` with
///    `‖(b − λI) x‖ ≤ EIGEN_RESIDUAL_TOL·‖b‖_F·‖x‖` ([`eigen_residual`]: by inverse iteration, or
///    failing that the right singular vector of the smallest singular value of `b − λI`, or of
///    its real `2n × 2n` embedding `[[b − Re λ I, Im λ I], [−Im λ I, b − Re λ I]]` for complex
///    `λ`, whose singular values are those of `b − λI`, each twice). The product is formed here,
///    so the bound does not rest on how `x` was found: any `x` with a small residual proves that
///    `λ` is an exact eigenvalue of a matrix that close to `b`.
fn check_eigenvalues(b: &DMatrix<f64>, eig: &[C64]) -> Result<()> {
    let n = b.nrows();
    if eig.len() != n {
        return Err(Error::Numerical(format!("eigenvalue check failed: {} values for a {n} × {n} matrix", eig.len())));
    }
    if let Some(z) = eig.iter().find(|z| !z.re.is_finite() || !z.im.is_finite()) {
        return Err(Error::Numerical(format!("eigenvalue check failed: non-finite value {} + {}i", Num(z.re), Num(z.im))));
    }
    let mut k = 0;
    while k < n {
        if eig[k].im == 0.0 {
            k += 1;
        } else if k + 1 < n && eig[k + 1] == eig[k].conj() {
            k += 2;
        } else {
            return Err(Error::Numerical("eigenvalue check failed: a complex value without its conjugate".into()));
        }
    }
    let trace: f64 = b.diagonal().sum();
    let sum: f64 = eig.iter().map(|z| z.re).sum();
    let scale = 1.0 + b.iter().map(|x| x.abs()).fold(0.0, f64::max) * n as f64;
    if (sum - trace).abs() > 1e-9 * scale {
        return Err(Error::Numerical(format!(
            "eigenvalue check failed: sum {} differs from trace {}",
            Num(sum),
            Num(trace)
        )));
    }
    let limit = EIGEN_RESIDUAL_TOL * b.norm();
    for z in eig.iter().filter(|z| z.im >= 0.0) {
        let residual = eigen_residual(b, *z, limit)?;
        if residual.is_nan() || residual > limit {
            return Err(Error::Numerical(format!(
                "eigenvalue check failed: {} + {}i is not an eigenvalue (‖(B − λI)v‖ = {} > {} for the balanced B)",
                Num(z.re),
                Num(z.im),
                Num(residual),
                Num(limit)
            )));
        }
    }
    Ok(())
}

/// The certificate of [`check_eigenvalues`] for one value `λ`: the smallest `‖(b − λI) x‖ / ‖x‖`
/// found for a vector `x`, multiplied out here. `x` comes first from inverse iteration
/// ([`inverse_iteration_residual`], in complex arithmetic for complex `λ`), which from a computed
/// eigenvalue gives a residual at the level of rounding; only when that does not reach `limit`
/// is the right singular vector of the smallest singular value of `b − λI` (of its real
/// embedding for complex `λ`, from the checked [`svd`]) tried as well.
fn eigen_residual(b: &DMatrix<f64>, z: C64, limit: f64) -> Result<f64> {
    let quick = if z.im == 0.0 {
        inverse_iteration_residual(b, z.re, limit)
    } else {
        inverse_iteration_residual(b, z, limit)
    };
    match quick {
        Some(r) if r <= limit => Ok(r),
        _ => {
            let r = svd_residual(b, z)?;
            Ok(quick.map_or(r, |q| q.min(r)))
        }
    }
}

/// Inverse iteration on `m = b − shift·I` (nearly singular): the smallest `‖m x‖ / ‖x‖` over up
/// to three iterates, stopping once it is at most `limit`; `None` when the iterates are not
/// finite.
///
/// `m` is factorised once, `P m = L U` by Gaussian elimination with partial pivoting; pivots
/// smaller than `ε‖m‖_F` are replaced by `ε‖m‖_F` in the solves (the residual is still that of
/// `m` itself). The first iterate solves `U x = (1, …, 1)ᵀ` (Wilkinson's choice of start, which
/// needs no forward substitution); later ones solve `m x_new = x` with the full factorisation.
fn inverse_iteration_residual<T>(b: &DMatrix<f64>, shift: T, limit: f64) -> Option<f64>
where
    T: nalgebra::ComplexField<RealField = f64> + Copy,
{
    let n = b.nrows();
    // Column-major working copy of m; element (i, j) at i + j·n.
    let mut lu: Vec<T> = b.iter().map(|&x| T::from_real(x)).collect();
    for i in 0..n {
        lu[i + i * n] -= shift;
    }
    let norm = lu.iter().map(|x| x.modulus_squared()).sum::<f64>().sqrt();
    if norm == 0.0 {
        return Some(0.0);
    }
    let tiny = f64::EPSILON * norm;
    let residual = |x: &[T]| -> f64 {
        let mut sum = 0.0;
        for i in 0..n {
            let mut r = -shift * x[i];
            for j in 0..n {
                r += T::from_real(b[(i, j)]) * x[j];
            }
            sum += r.modulus_squared();
        }
        sum.sqrt()
    };
    let mut perm: Vec<usize> = (0..n).collect();
    for k in 0..n {
        let mut p = k;
        for i in k + 1..n {
            if lu[i + k * n].modulus() > lu[p + k * n].modulus() {
                p = i;
            }
        }
        if p != k {
            perm.swap(k, p);
            for j in 0..n {
                lu.swap(k + j * n, p + j * n);
            }
        }
        let pivot = lu[k + k * n];
        if pivot.modulus() == 0.0 {
            continue;
        }
        for i in k + 1..n {
            let f = lu[i + k * n] / pivot;
            lu[i + k * n] = f;
            for j in k + 1..n {
                let ukj = lu[k + j * n];
                lu[i + j * n] -= f * ukj;
            }
        }
    }
    let back_substitute = |x: &mut [T]| {
        for i in (0..n).rev() {
            let mut s = x[i];
            for j in i + 1..n {
                s -= lu[i + j * n] * x[j];
            }
            let d = lu[i + i * n];
            x[i] = if d.modulus() < tiny { s / T::from_real(tiny) } else { s / d };
        }
    };
    let mut x = vec![T::one(); n];
    let mut best = f64::INFINITY;
    for step in 0..3 {
        if step > 0 {
            // x ← L⁻¹ P x, then U⁻¹ below.
            let mut y: Vec<T> = perm.iter().map(|&p| x[p]).collect();
            for i in 0..n {
                for j in 0..i {
                    let yj = y[j];
                    y[i] -= lu[i + j * n] * yj;
                }
            }
            x = y;
        }
        back_substitute(&mut x);
        let size = x.iter().map(|v| v.modulus_squared()).sum::<f64>().sqrt();
        if !(size.is_finite() && size > 0.0) {
            break;
        }
        for v in &mut x {
            *v = v.unscale(size);
        }
        best = best.min(residual(&x));
        if best <= limit {
            break;
        }
    }
    best.is_finite().then_some(best)
}

/// `‖(b − λI) v‖` for the right singular vector `v` of the smallest singular value of `b − λI`
/// (of its real `2n × 2n` embedding for complex `λ`), from the checked [`svd`].
fn svd_residual(b: &DMatrix<f64>, z: C64) -> Result<f64> {
    let n = b.nrows();
    let shifted = b - DMatrix::<f64>::identity(n, n) * z.re;
    let m = if z.im == 0.0 {
        shifted
    } else {
        let mut m = DMatrix::zeros(2 * n, 2 * n);
        m.view_mut((0, 0), (n, n)).copy_from(&shifted);
        m.view_mut((n, n), (n, n)).copy_from(&shifted);
        for i in 0..n {
            m[(i, n + i)] = z.im;
            m[(n + i, i)] = -z.im;
        }
        m
    };
    let d = svd(&m)?;
    let k = d.v.ncols();
    if k == 0 {
        return Err(Error::Internal("empty singular vector set".into()));
    }
    let v = d.v.column(k - 1);
    let vnorm = v.norm();
    if vnorm.is_nan() || vnorm <= 0.5 {
        return Err(Error::Numerical("eigenvalue check failed: no unit singular vector".into()));
    }
    Ok((&m * v).norm() / vnorm)
}

/// Balances a square matrix: returns `B = D⁻¹ A D` with `D` diagonal, its entries powers of two,
/// chosen so that for each index the off-diagonal absolute row and column sums of `B` are within
/// a factor of 4 of each other (when both are non-zero).
///
/// Index by index, the scaling `f = 2^k` that brings the column sum `c·f` and the row sum `r / f`
/// closest to each other is `k = round(log₂(r / c) / 2)`; it is applied only when it shrinks
/// `c + r` by at least 5%, and sweeps over all indices repeat until one changes nothing (at most
/// 100 sweeps: the scaling only conditions the matrix, its eigenvalues are the same either way).
///
/// Because `D` holds powers of two, `b_ij = a_ij · d_j / d_i` is exact unless it leaves the
/// normal range of `f64`; `B` is formed from `A` in one multiplication per entry, and if any
/// non-zero entry would become subnormal or overflow, `A` is returned unscaled, so the result is
/// always exactly similar to `A` (which the checks of [`eigenvalues`] rely on).
///
/// ## Reference
/// Parlett & Reinsch, "Balancing a matrix for calculation of eigenvalues and eigenvectors"
/// \[PR69\] (the 1-norm variant with radix 2, without the permutation step).
pub fn balance(a: &DMatrix<f64>) -> DMatrix<f64> {
    let n = a.nrows();
    if a.ncols() != n || n < 2 || !all_finite(a) {
        return a.clone();
    }
    // log2 of D's entries, kept within ±511 so that every ratio d_j / d_i = 2^(e_j − e_i) is a
    // normal number.
    let mut exponent = vec![0_i32; n];
    let mut w = a.clone();
    let mut scaled = false;
    for _sweep in 0..100 {
        let mut changed = false;
        for i in 0..n {
            let mut c = 0.0;
            let mut r = 0.0;
            for j in (0..n).filter(|&j| j != i) {
                c += w[(j, i)].abs();
                r += w[(i, j)].abs();
            }
            if !(c > 0.0 && r > 0.0 && c.is_finite() && r.is_finite()) {
                continue;
            }
            // k = round(log2(r / c) / 2) from the binary exponent e of r / c (log2 ∈ [e, e+1)).
            let k = (binary_exponent(r / c) + 1).div_euclid(2);
            let k = k.clamp(-511 - exponent[i], 511 - exponent[i]);
            if k == 0 {
                continue;
            }
            let (f, inv) = (pow2(k), pow2(-k));
            if c * f + r * inv < 0.95 * (c + r) {
                exponent[i] += k;
                w.column_mut(i).scale_mut(f);
                w.row_mut(i).scale_mut(inv);
                changed = true;
                scaled = true;
            }
        }
        if !changed {
            break;
        }
    }
    if !scaled {
        return w;
    }
    let b = DMatrix::from_fn(n, n, |i, j| a[(i, j)] * pow2(exponent[j] - exponent[i]));
    let exact = a.iter().zip(b.iter()).all(|(x, y)| *x == 0.0 || y.is_normal());
    if exact {
        b
    } else {
        a.clone()
    }
}

/// `⌊log₂ |x|⌋` (the binary exponent), read from the bits for normal `x`; −1075 for zero and 1024
/// for non-finite `x`.
fn binary_exponent(x: f64) -> i32 {
    let x = x.abs();
    if x.is_normal() {
        ((x.to_bits() >> 52) & 0x7ff) as i32 - 1023
    } else if x == 0.0 {
        -1075
    } else if x.is_finite() {
        x.log2().floor() as i32
    } else {
        1024
    }
}

/// `2^k` exactly, for `k` clamped to the normal range −1022…1023.
fn pow2(k: i32) -> f64 {
    f64::from_bits(((k.clamp(-1022, 1023) + 1023) as u64) << 52)
}

/// Eigenvalues of an upper Hessenberg matrix by the Francis implicit double-shift QR iteration,
/// at most `max_steps` QR steps in all.
///
/// The active window `lo..hi` is the trailing unreduced block: a subdiagonal entry is set to
/// zero once `|h_{k,k−1}| ≤ ε (|h_{k−1,k−1}| + |h_kk|)` (with `‖H‖_max` in place of a zero
/// diagonal sum). A window of size 1 or 2 is read off and removed; a larger one takes a Francis
/// step ([`francis_step`]) whose shifts are the eigenvalues of its trailing 2×2 block, except on
/// every 10th step without a deflation, which uses an exceptional shift pair to break the cycles
/// that the standard shifts can fall into (for example on a cyclic permutation, where they never
/// move). Only the window is transformed, as the eigenvalues of the rest do not depend on it.
///
/// ## Reference
/// Golub & Van Loan \[GVL13\] Algorithm 7.5.2 (deflation and windowing), 7.5.1 (the step);
/// the exceptional shift `h_nn + s·(3/4 ± i·√(7/16))`, `s = |h_{n,n−1}| + |h_{n−1,n−2}|`, is the
/// one of Martin, Peters & Wilkinson \[MPW70\].
fn hessenberg_eigenvalues(mut h: DMatrix<f64>, max_steps: usize) -> Result<Vec<C64>> {
    let n = h.nrows();
    let norm = h.iter().map(|x| x.abs()).fold(0.0, f64::max);
    let mut eig = vec![C64::new(0.0, 0.0); n];
    let mut hi = n;
    let mut steps = 0;
    let mut since_deflation = 0;
    while hi > 0 {
        let mut lo = hi - 1;
        while lo > 0 {
            let mut diag = h[(lo - 1, lo - 1)].abs() + h[(lo, lo)].abs();
            if diag == 0.0 {
                diag = norm;
            }
            if h[(lo, lo - 1)].abs() <= f64::EPSILON * diag {
                h[(lo, lo - 1)] = 0.0;
                break;
            }
            lo -= 1;
        }
        match hi - lo {
            1 => {
                eig[lo] = C64::new(h[(lo, lo)], 0.0);
                hi = lo;
                since_deflation = 0;
            }
            2 => {
                let (z1, z2) = eigenvalues_2x2(h[(lo, lo)], h[(lo, lo + 1)], h[(lo + 1, lo)], h[(lo + 1, lo + 1)]);
                eig[lo] = z1;
                eig[lo + 1] = z2;
                hi = lo;
                since_deflation = 0;
            }
            _ => {
                if steps >= max_steps {
                    return Err(Error::Numerical(format!(
                        "eigenvalue iteration did not converge in {max_steps} QR steps"
                    )));
                }
                steps += 1;
                since_deflation += 1;
                let (p, q) = (hi - 2, hi - 1);
                let (sum, product) = if since_deflation % 10 == 0 {
                    let s = h[(q, p)].abs() + h[(p, p - 1)].abs();
                    let centre = h[(q, q)] + 0.75 * s;
                    (2.0 * centre, centre * centre + 0.4375 * s * s)
                } else {
                    (h[(p, p)] + h[(q, q)], h[(p, p)] * h[(q, q)] - h[(p, q)] * h[(q, p)])
                };
                francis_step(&mut h, lo, hi, sum, product);
                if !all_finite(&h) {
                    return Err(Error::Numerical("eigenvalue iteration overflowed".into()));
                }
            }
        }
    }
    Ok(eig)
}

/// One Francis double-shift step on the unreduced Hessenberg window `lo..hi` (size ≥ 3) of `h`,
/// with shifts `σ₁, σ₂` given by `sum = σ₁ + σ₂` and `product = σ₁σ₂` (real for a conjugate
/// pair): a Householder reflector maps the first column of `(H − σ₁I)(H − σ₂I)` onto `e₁`, and
/// the bulge it creates below the subdiagonal is chased down and out by reflectors of size 3 and
/// finally 2 (Golub & Van Loan \[GVL13\] Algorithm 7.5.1).
fn francis_step(h: &mut DMatrix<f64>, lo: usize, hi: usize, sum: f64, product: f64) {
    let (h00, h01, h10, h11, h21) = (h[(lo, lo)], h[(lo, lo + 1)], h[(lo + 1, lo)], h[(lo + 1, lo + 1)], h[(lo + 2, lo + 1)]);
    let mut x = [h00 * h00 + h01 * h10 - sum * h00 + product, h10 * (h00 + h11 - sum), h10 * h21];
    for k in lo..hi - 2 {
        let refl = Reflector::new(&x);
        let first_col = if k > lo { k - 1 } else { lo };
        refl.apply_left(h, k, first_col, hi);
        refl.apply_right(h, k, lo, (k + 4).min(hi));
        if k > lo {
            // The reflector was built to annihilate these two bulge entries.
            h[(k + 1, k - 1)] = 0.0;
            h[(k + 2, k - 1)] = 0.0;
        }
        x[0] = h[(k + 1, k)];
        x[1] = h[(k + 2, k)];
        x[2] = if k + 3 < hi { h[(k + 3, k)] } else { 0.0 };
    }
    // The last reflector acts on rows hi−2, hi−1 only (its third component is zero).
    let refl = Reflector::new(&[x[0], x[1], 0.0]);
    let k = hi - 2;
    refl.apply_left(h, k, k - 1, hi);
    refl.apply_right(h, k, lo, hi);
    h[(k + 1, k - 1)] = 0.0;
}

/// A Householder reflector `P = I − β u uᵀ` of size 3 (or 2 when the third component is zero)
/// with `P x = ∓‖x‖ e₁`, acting on rows or columns `k, k+1, k+2`.
struct Reflector {
    u: [f64; 3],
    beta: f64,
    len: usize,
}

impl Reflector {
    fn new(x: &[f64; 3]) -> Self {
        let len = if x[2] == 0.0 { 2 } else { 3 };
        // Scaling by the 1-norm first keeps the 2-norm from overflowing or underflowing.
        let scale = x[0].abs() + x[1].abs() + x[2].abs();
        if scale == 0.0 || !scale.is_finite() {
            return Reflector { u: [0.0; 3], beta: 0.0, len };
        }
        let y = [x[0] / scale, x[1] / scale, x[2] / scale];
        let norm = (y[0] * y[0] + y[1] * y[1] + y[2] * y[2]).sqrt();
        let alpha = if y[0] >= 0.0 { -norm } else { norm };
        let u = [y[0] - alpha, y[1], y[2]];
        let uu = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
        let beta = if uu > 0.0 { 2.0 / uu } else { 0.0 };
        Reflector { u, beta, len }
    }

    /// Rows `k..k+len`, columns `cols_from..cols_to`: `H ← P H`.
    fn apply_left(&self, h: &mut DMatrix<f64>, k: usize, cols_from: usize, cols_to: usize) {
        if self.beta == 0.0 {
            return;
        }
        for j in cols_from..cols_to {
            let dot: f64 = (0..self.len).map(|t| self.u[t] * h[(k + t, j)]).sum();
            let f = self.beta * dot;
            for t in 0..self.len {
                h[(k + t, j)] -= f * self.u[t];
            }
        }
    }

    /// Columns `k..k+len`, rows `rows_from..rows_to`: `H ← H P`.
    fn apply_right(&self, h: &mut DMatrix<f64>, k: usize, rows_from: usize, rows_to: usize) {
        if self.beta == 0.0 {
            return;
        }
        for i in rows_from..rows_to {
            let dot: f64 = (0..self.len).map(|t| h[(i, k + t)] * self.u[t]).sum();
            let f = self.beta * dot;
            for t in 0..self.len {
                h[(i, k + t)] -= f * self.u[t];
            }
        }
    }
}

/// Eigenvalues of the real 2×2 matrix `[[a, b], [c, d]]`: a complex pair as exact conjugates
/// (positive imaginary part first), or two real values computed without cancellation.
fn eigenvalues_2x2(a: f64, b: f64, c: f64, d: f64) -> (C64, C64) {
    let half_diff = 0.5 * (a - d);
    let mid = 0.5 * (a + d);
    let disc = half_diff * half_diff + b * c;
    if disc >= 0.0 {
        // λ = d + z and d − bc/z with z = half_diff ± √disc, the sign that avoids cancellation.
        let z = half_diff + disc.sqrt().copysign(half_diff);
        if z == 0.0 {
            (C64::new(mid, 0.0), C64::new(mid, 0.0))
        } else {
            (C64::new(d + z, 0.0), C64::new(d - b * c / z, 0.0))
        }
    } else {
        let w = (-disc).sqrt();
        (C64::new(mid, w), C64::new(mid, -w))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use super::super::{matlab_sort, poly_from_roots, pseudo_random_matrix};
    use nalgebra::DVector;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    fn companion(roots: &[C64]) -> DMatrix<f64> {
        let c = poly_from_roots(roots);
        let n = roots.len();
        DMatrix::from_fn(n, n, |i, j| {
            if i + 1 < n {
                if j == i + 1 {
                    1.0
                } else {
                    0.0
                }
            } else {
                -c[n - j]
            }
        })
    }

    fn assert_same_set(mut got: Vec<C64>, mut want: Vec<C64>, tol: f64) {
        matlab_sort(&mut got);
        matlab_sort(&mut want);
        assert_eq!(got.len(), want.len());
        for (g, w) in got.iter().zip(&want) {
            assert!((g - w).norm() < tol, "got {got:?} want {want:?}");
        }
    }

    #[test]
    fn eigenvalues_of_companion_matrices_are_their_roots() {
        let sets: Vec<Vec<C64>> = vec![
            vec![C64::new(0.5253, 0.0), C64::new(0.5745, 0.0), C64::new(0.763, 0.0), C64::new(6.0355e-5, 0.0)],
            vec![C64::new(0.3, 0.2), C64::new(0.3, -0.2), C64::new(-0.5, 0.0)],
            vec![C64::new(0.0, 0.9), C64::new(0.0, -0.9), C64::new(0.1, 0.0), C64::new(0.2, 0.0), C64::new(-0.7, 0.1), C64::new(-0.7, -0.1)],
            vec![C64::new(1e-9, 0.0), C64::new(0.99, 0.0)],
            // Repeated roots: the classic hard case (error ~ eps^(1/k)).
            vec![C64::new(0.5, 0.0); 3],
            // Zero matrix companion (all roots zero) and a pure rotation.
            vec![C64::new(0.0, 0.0); 4],
            vec![C64::new(0.0, 1.0), C64::new(0.0, -1.0)],
        ];
        for roots in sets {
            let tol = if roots.windows(2).all(|w| w[0] == w[1]) { 1e-4 } else { 1e-9 };
            let got = eigenvalues(&companion(&roots)).unwrap();
            assert_same_set(got, roots, tol);
        }
    }

    #[test]
    fn eigenvalues_of_random_similar_matrices_match_the_diagonal() {
        for seed in 0..20 {
            let n = 2 + (seed as usize % 5);
            let t = pseudo_random_matrix(n, n, 100 + seed) + DMatrix::<f64>::identity(n, n) * 2.0;
            let want: Vec<C64> = (0..n).map(|i| C64::new(-0.9 + 1.8 * i as f64 / n as f64, 0.0)).collect();
            let d = DMatrix::from_fn(n, n, |i, j| if i == j { want[i].re } else { 0.0 });
            let a = &t * d * t.clone().try_inverse().unwrap();
            assert_same_set(eigenvalues(&a).unwrap(), want, 1e-8);
        }
    }

    #[test]
    fn eigenvalues_reject_non_finite_input() {
        let a = DMatrix::from_row_slice(2, 2, &[1.0, f64::NAN, 0.0, 1.0]);
        assert!(matches!(eigenvalues(&a), Err(Error::Numerical(_))));
        let mut c = companion(&[real(0.5); 12]);
        c[(5, 7)] = f64::INFINITY;
        assert!(matches!(eigenvalues(&c), Err(Error::Numerical(_))));
        c[(5, 7)] = f64::NAN;
        assert!(matches!(eigenvalues(&c), Err(Error::Numerical(_))));
    }

    /// Largest distance from a computed value to its partner in `want`, pairing each computed
    /// value with the nearest unused wanted one (the sets tested are separated clusters).
    fn matching_error(got: &[C64], want: &[C64]) -> f64 {
        assert_eq!(got.len(), want.len(), "got {got:?} want {want:?}");
        let mut used = vec![false; want.len()];
        let mut worst = 0.0_f64;
        for g in got {
            let (k, d) = want
                .iter()
                .enumerate()
                .filter(|(k, _)| !used[*k])
                .map(|(k, w)| (k, (g - w).norm()))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .unwrap();
            used[k] = true;
            worst = worst.max(d);
        }
        worst
    }

    /// Mean of the computed values within `radius` of `centre` (a cluster's mean is well
    /// conditioned even when its members are not), and how many there are.
    fn cluster_mean(got: &[C64], centre: C64, radius: f64) -> (C64, usize) {
        let members: Vec<C64> = got.iter().copied().filter(|z| (z - centre).norm() < radius).collect();
        let sum: C64 = members.iter().sum();
        (sum / members.len().max(1) as f64, members.len())
    }

    fn real(x: f64) -> C64 {
        C64::new(x, 0.0)
    }

    /// Roots spread evenly on the circle of radius `r`: the stall case of the standard shifts.
    fn circle(n: usize, r: f64) -> Vec<C64> {
        (0..n).map(|k| C64::from_polar(r, 2.0 * std::f64::consts::PI * k as f64 / n as f64)).collect()
    }

    fn cyclic_permutation(n: usize) -> DMatrix<f64> {
        DMatrix::from_fn(n, n, |i, j| if (i + 1) % n == j { 1.0 } else { 0.0 })
    }

    /// The certificate of [`check_eigenvalues`] relative to `‖B‖_F`, for each computed value.
    fn certificates(a: &DMatrix<f64>, eig: &[C64]) -> Vec<f64> {
        let b = balance(a);
        eig.iter().map(|z| eigen_residual(&b, *z, 0.0).unwrap() / b.norm()).collect()
    }

    /// The hard cases of the certificate: repeated, clustered and evenly spread roots, Jordan
    /// blocks, badly scaled and dense matrices, as `(name, matrix)`.
    fn hard_cases() -> Vec<(String, DMatrix<f64>)> {
        let pair = [C64::new(0.3, 0.4), C64::new(0.3, -0.4)];
        let mut out: Vec<(String, DMatrix<f64>)> = vec![
            ("triple root".into(), companion(&[real(0.5); 3])),
            ("12-fold root".into(), companion(&[real(0.5); 12])),
            ("4-fold root 0.9".into(), companion(&[real(0.9); 4])),
            ("cluster".into(), companion(&[real(0.5), real(0.5 + 1e-6), real(0.5 - 1e-6), real(0.5 + 2e-6), real(-0.3)])),
            ("double pair".into(), companion(&[pair[0], pair[1], pair[0], pair[1]])),
            ("circle 12".into(), companion(&circle(12, 0.5))),
            ("cyclic 12".into(), cyclic_permutation(12)),
            ("zero roots".into(), companion(&[real(0.0); 4])),
        ];
        for seed in 0..5 {
            let n = 5;
            let j = DMatrix::from_fn(n, n, |r, c| match c as isize - r as isize {
                0 => [0.3, 0.3, 0.3, -0.6, 0.8][r],
                1 => 1.0,
                _ => 0.0,
            });
            let t = pseudo_random_matrix(n, n, 1100 + seed) + DMatrix::<f64>::identity(n, n) * 1.5;
            out.push((format!("jordan {seed}"), &t * j * t.clone().try_inverse().unwrap()));
            let d: Vec<f64> = (0..n).map(|i| 10f64.powf(-6.0 + 3.0 * i as f64)).collect();
            let a0 = pseudo_random_matrix(n, n, 1200 + seed);
            out.push((format!("scaled {seed}"), DMatrix::from_fn(n, n, |r, c| d[r] * a0[(r, c)] / d[c])));
            out.push((format!("dense {seed}"), pseudo_random_matrix(12, 12, 1300 + seed)));
        }
        out
    }

    #[test]
    fn both_certificate_routes_certify_every_computed_eigenvalue_of_the_hard_cases() {
        // Measured (relative to ‖B‖_F): inverse iteration as used, stopping at the first iterate
        // within the limit, ≤ 7.1e-15 (its first, Wilkinson, iterate is a little weaker on
        // normal matrices such as the cyclic permutation); the SVD route ≤ 5.8e-16. Asserted with
        // margins of about 14 and 17, both far inside the tolerance of 1e-12.
        let (mut worst_inverse, mut worst_svd) = (0.0_f64, 0.0_f64);
        for (name, a) in hard_cases() {
            let eig = eigenvalues(&a).unwrap();
            let b = balance(&a);
            for z in eig.iter().filter(|z| z.im >= 0.0) {
                // With the production limit: the first iterate that reaches it is what counts.
                let limit = EIGEN_RESIDUAL_TOL * b.norm();
                let inverse = if z.im == 0.0 { inverse_iteration_residual(&b, z.re, limit) } else { inverse_iteration_residual(&b, *z, limit) };
                let inverse = inverse.unwrap() / b.norm();
                let by_svd = svd_residual(&b, *z).unwrap() / b.norm();
                assert!(inverse < 1e-13 && by_svd < 1e-14, "{name}: {z}: inverse iteration {inverse:e}, SVD {by_svd:e}");
                worst_inverse = worst_inverse.max(inverse);
                worst_svd = worst_svd.max(by_svd);
            }
        }
        println!("largest certificates: inverse iteration {worst_inverse:e}, SVD {worst_svd:e}");
    }

    #[test]
    fn eigenvalues_of_clustered_and_repeated_roots_have_accurate_cluster_means() {
        // (roots, cluster centre (the members' exact mean), radius, scatter bound for members).
        let mut spread = vec![real(0.5), real(0.5 + 1e-6), real(0.5 - 1e-6), real(0.5 + 2e-6), real(-0.3)];
        spread.push(real(0.8));
        let pair = [C64::new(0.3, 0.4), C64::new(0.3, -0.4)];
        let cases: Vec<(Vec<C64>, C64, f64, f64)> = vec![
            // Four roots within 3e-6: they behave like a 4-fold root, scatter ~ ε^(1/4).
            (spread, real(0.5 + 5e-7), 1e-2, 1e-3),
            // A double complex pair (ε^(1/2) ≈ 1.5e-8 scatter).
            (vec![pair[0], pair[1], pair[0], pair[1], real(-0.5)], pair[0], 1e-3, 1e-6),
            (vec![real(0.9); 4], real(0.9), 1e-2, 1e-3),
            // A 12-fold root, the crate's largest state dimension: scatter ε^(1/12) ≈ 0.05.
            (vec![real(0.5); 12], real(0.5), 0.2, 0.15),
        ];
        for (roots, centre, radius, scatter) in cases {
            let a = companion(&roots);
            let got = eigenvalues(&a).unwrap();
            assert!(matching_error(&got, &roots) < scatter, "{got:?}");
            let want = roots.iter().filter(|z| (*z - centre).norm() < radius).count();
            let (mean, count) = cluster_mean(&got, centre, radius);
            assert_eq!(count, want, "{got:?}");
            assert!((mean - centre).norm() < 1e-10, "cluster mean {mean} vs {centre}: {got:?}");
            // B − λI is singular to rounding at every scattered value (see EIGEN_RESIDUAL_TOL).
            assert!(certificates(&a, &got).iter().all(|c| *c < 1e-14), "{:?}", certificates(&a, &got));
        }
    }

    #[test]
    fn eigenvalues_of_non_normal_matrices_with_jordan_blocks_match_their_construction() {
        // A = T J T⁻¹, J upper triangular: a Jordan block of size 3 at 0.3, simple values −0.6
        // and 0.8 coupled to it by random superdiagonal entries.
        let want = [0.3, 0.3, 0.3, -0.6, 0.8];
        for seed in 0..10 {
            let n = want.len();
            let noise = pseudo_random_matrix(n, n, 300 + seed);
            let j = DMatrix::from_fn(n, n, |r, c| match c as isize - r as isize {
                0 => want[r],
                1 if r < 2 => 1.0,
                d if d > 0 => noise[(r, c)],
                _ => 0.0,
            });
            let t = pseudo_random_matrix(n, n, 400 + seed) + DMatrix::<f64>::identity(n, n) * 1.5;
            let a = &t * j * t.clone().try_inverse().unwrap();
            let got = eigenvalues(&a).unwrap();
            let want_c: Vec<C64> = want.iter().map(|&x| real(x)).collect();
            assert!(matching_error(&got, &want_c) < 1e-4, "seed {seed}: {got:?}");
            let (mean, count) = cluster_mean(&got, real(0.3), 0.1);
            assert_eq!(count, 3, "seed {seed}: {got:?}");
            assert!((mean - real(0.3)).norm() < 1e-9, "seed {seed}: mean {mean}");
            for simple in [-0.6, 0.8] {
                assert!(got.iter().any(|z| (z - real(simple)).norm() < 1e-9), "seed {seed}: {got:?}");
            }
        }
    }

    #[test]
    fn eigenvalues_of_random_dense_matrices_agree_with_traces_of_powers_and_the_determinant() {
        // Independent of any eigenvalue routine: Σ λᵢᵏ = tr(Aᵏ) for k = 1…n (these power sums
        // determine the characteristic polynomial, hence the whole spectrum), and Π λᵢ = det A
        // from an LU factorisation.
        for seed in 0..30 {
            let n = 2 + (seed as usize % 7);
            let a = pseudo_random_matrix(n, n, 500 + seed);
            let got = eigenvalues(&a).unwrap();
            let mut power = DMatrix::<f64>::identity(n, n);
            for k in 1..=n as i32 {
                power = &power * &a;
                let sum: C64 = got.iter().map(|z| z.powi(k)).sum();
                let scale: f64 = got.iter().map(|z| z.norm().powi(k)).sum::<f64>() + a.norm().powi(k);
                assert!((sum - real(power.trace())).norm() < 1e-12 * scale, "seed {seed}, k {k}: {sum} vs {}", power.trace());
            }
            let product: C64 = got.iter().product();
            let det = a.clone().lu().determinant();
            assert!((product - real(det)).norm() < 1e-12 * (1.0 + a.norm().powi(n as i32)), "seed {seed}: {product} vs {det}");
        }
    }

    #[test]
    fn eigenvalues_of_random_symmetric_matrices_agree_with_symmetric_eigen() {
        for seed in 0..20 {
            let n = 2 + (seed as usize % 11);
            let g = pseudo_random_matrix(n, n, 600 + seed);
            let s = &g + g.transpose();
            let got = eigenvalues(&s).unwrap();
            assert!(got.iter().all(|z| z.im.abs() < 1e-12), "seed {seed}: {got:?}");
            let want: Vec<C64> = s.clone().symmetric_eigen().eigenvalues.iter().map(|&x| real(x)).collect();
            assert_same_set(got, want, 1e-12 * s.norm());
        }
    }

    #[test]
    fn eigenvalues_come_as_adjacent_exact_conjugate_pairs_positive_imaginary_part_first() {
        for seed in 0..20 {
            let a = pseudo_random_matrix(6, 6, 700 + seed);
            let got = eigenvalues(&a).unwrap();
            let mut k = 0;
            while k < got.len() {
                if got[k].im == 0.0 {
                    k += 1;
                    continue;
                }
                assert!(got[k].im > 0.0 && k + 1 < got.len(), "seed {seed}: {got:?}");
                let (z, w) = (got[k], got[k + 1]);
                assert!(z.re.to_bits() == w.re.to_bits() && z.im.to_bits() == (-w.im).to_bits(), "seed {seed}: {got:?}");
                k += 2;
            }
        }
    }

    #[test]
    fn balancing_makes_badly_scaled_matrices_accurate() {
        // A = D A₀ D⁻¹ with D spanning 1e-6…1e6 and A₀ = T diag(want) T⁻¹: entries of A range
        // over 24 orders of magnitude, its eigenvalues are those of A₀.
        for seed in 0..10 {
            let n = 6;
            let want: Vec<C64> = (0..n).map(|i| real(-0.9 + 0.35 * i as f64)).collect();
            let t = pseudo_random_matrix(n, n, 800 + seed) + DMatrix::<f64>::identity(n, n) * 2.0;
            let diag = DMatrix::from_fn(n, n, |i, j| if i == j { want[i].re } else { 0.0 });
            let a0 = &t * diag * t.clone().try_inverse().unwrap();
            let d: Vec<f64> = (0..n).map(|i| 10f64.powf(-6.0 + 12.0 * i as f64 / (n - 1) as f64)).collect();
            let a = DMatrix::from_fn(n, n, |i, j| d[i] * a0[(i, j)] / d[j]);
            let got = eigenvalues(&a).unwrap();
            assert!(matching_error(&got, &want) < 1e-12, "seed {seed}: {got:?}");
            // The balanced matrix is exactly similar (same diagonal, same products b_ij b_ji) and
            // twelve orders of magnitude smaller.
            let b = balance(&a);
            for i in 0..n {
                assert!((b[(i, i)] - a[(i, i)]).abs() <= 1e-300);
                for j in 0..n {
                    let (pa, pb) = (a[(i, j)] * a[(j, i)], b[(i, j)] * b[(j, i)]);
                    assert!((pa - pb).abs() <= 1e-15 * pa.abs(), "{pa} vs {pb}");
                }
            }
            assert!(b.norm() < 1e-9 * a.norm(), "{} vs {}", b.norm(), a.norm());
            // Without balancing the same QR iteration loses the eigenvalues to the rounding of
            // the large entries (errors of order 1 are typical): balancing is what makes this work.
            let h = nalgebra::linalg::Hessenberg::new(a.clone()).unpack_h();
            let raw = hessenberg_eigenvalues(h, 300).unwrap();
            assert!(matching_error(&raw, &want) > 1e-6, "seed {seed}: unbalanced {raw:?}");
        }
    }

    #[test]
    fn binary_exponent_and_pow2_are_exact() {
        for k in -1022..=1023 {
            let x = pow2(k);
            assert!(x.is_normal() && (x.log2() - f64::from(k)).abs() < 1e-12, "{k}");
            assert_eq!(binary_exponent(x), k);
            assert_eq!(binary_exponent(x * 1.999), k);
            assert_eq!(binary_exponent(-x * 1.5), k);
        }
        assert_eq!(binary_exponent(3e-320), -1062);
        assert_eq!(binary_exponent(0.0), -1075);
        assert_eq!(binary_exponent(f64::INFINITY), 1024);
        assert!((pow2(5000) - pow2(1023)).abs() <= 0.0 && (pow2(-5000) - pow2(-1022)).abs() <= 0.0);
        // round(log2(q) / 2) as balance computes it.
        for (q, k) in [(1.0, 0), (1.9, 0), (2.0, 1), (3.9, 1), (4.0, 1), (7.9, 1), (8.0, 2), (0.5, 0), (0.3, -1), (0.25, -1), (0.1, -2), (0.0625, -2)] {
            assert_eq!((binary_exponent(q) + 1).div_euclid(2), k, "{q}");
        }
    }

    #[test]
    fn balance_leaves_balanced_and_degenerate_matrices_alone() {
        let a = pseudo_random_matrix(4, 4, 900);
        let sym = &a + a.transpose();
        assert!((balance(&sym) - &sym).norm() <= 1e-300);
        let upper = DMatrix::from_row_slice(3, 3, &[1.0, 1e8, 2.0, 0.0, 3.0, 1e-8, 0.0, 0.0, 4.0]);
        let b = balance(&upper);
        assert!(b.iter().zip(upper.iter()).all(|(x, y)| (*x == 0.0) == (*y == 0.0)));
        for m in [DMatrix::<f64>::zeros(0, 0), DMatrix::from_element(1, 1, 5.0), DMatrix::zeros(3, 3)] {
            assert!((balance(&m) - &m).norm() <= 1e-300);
        }
        // Entries 600 orders of magnitude apart: the scaling 2^±498 makes them comparable, and the
        // eigenvalues ±1 (which an unbalanced iteration deflates to 0, a backward-stable answer
        // relative to ‖A‖ = 1e300) come out right.
        let extreme = DMatrix::from_row_slice(2, 2, &[0.0, 1e300, 1e-300, 0.0]);
        let b = balance(&extreme);
        assert!(b.iter().all(|x| *x == 0.0 || x.is_normal()) && b.norm() < 4.0, "{b}");
        assert_same_set(eigenvalues(&extreme).unwrap(), vec![real(1.0), real(-1.0)], 1e-14);
        // Here balancing would scale 1e-300 below the normal range (no longer an exact
        // similarity), so the matrix is left unscaled; its eigenvalues are 0 and ±1e100.
        let underflow = DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 1.0, 1e200, 0.0, 0.0, 1e-300, 0.0, 0.0]);
        assert!((balance(&underflow) - &underflow).norm() <= 1e-300);
        let got = eigenvalues(&underflow).unwrap();
        assert!(matching_error(&got, &[real(0.0), real(1e100), real(-1e100)]) < 1e88, "{got:?}");
    }

    #[test]
    fn eigenvalues_of_evenly_spread_roots_need_the_exceptional_shift() {
        // On a cyclic permutation the standard shifts never move: without the exceptional shift
        // of every 10th step the iteration would not converge at all.
        for n in [3, 4, 7, 12] {
            let p = cyclic_permutation(n);
            let got = eigenvalues(&p).unwrap();
            assert!(matching_error(&got, &circle(n, 1.0)) < 1e-13, "n {n}: {got:?}");
            if n > 3 {
                assert!(eigenvalues_bounded(&p, 9).is_err(), "n {n}");
            }
        }
        // Companion matrices of evenly spread poles (balancing turns them into scaled cyclic
        // permutations), e.g. the poles ±0.5, ±0.5i.
        for n in [3, 4, 6, 8, 12] {
            let roots = circle(n, 0.5);
            let got = eigenvalues(&companion(&roots)).unwrap();
            assert!(matching_error(&got, &roots) < 1e-13, "n {n}: {got:?}");
        }
    }

    #[test]
    fn matrices_at_the_ends_of_the_floating_point_range_decompose_or_refuse_without_panicking() {
        // The entries the fuzz test found (an explicit target typed with 1e300 and 1e154): nalgebra
        // alone overflows inside its iteration and panics sorting a NaN singular value.
        let a = DMatrix::from_row_slice(4, 4, &[1e300, 0.0, 1e154, 0.0, 0.0, 0.0, -0.884, 0.0, 0.0, 1e300, 0.702, 0.712, 0.432, 0.0, 1e154, 1e-300]);
        let d = svd(&a).unwrap();
        // Independent: the two largest singular values of a matrix dominated by two 1e300 entries in
        // different rows and columns are 1e300 each, to rounding.
        assert!((d.s[0] / 1e300 - 1.0).abs() < 1e-12 && (d.s[1] / 1e300 - 1.0).abs() < 1e-12, "{:?}", d.s);
        assert!(d.s.windows(2).all(|w| w[0] >= w[1]));
        let _ = eigenvalues(&a); // an answer or an error, not a panic
        // What the eigenvalue check of that matrix decomposes: unit scale with entries of 1e-150 …
        // 1e-301 beside it (nalgebra alone gives a NaN singular value and panics).
        let mut graded = DMatrix::zeros(8, 8);
        for (r, c, x) in [(0, 0, 1.49), (0, 2, 3.8e-262), (0, 4, 1.4e-150), (1, 1, -5.2e-301), (1, 2, -1.08e-150), (1, 5, 1.4e-150), (2, 1, 1.8e-150), (2, 2, 5.2e-301), (2, 3, 1.2e-223), (2, 6, 1.4e-150), (3, 0, 2.2e-262), (3, 2, 1.3e-223), (3, 3, -5.2e-301), (3, 7, 1.4e-150), (4, 0, -1.4e-150), (4, 4, 1.49), (5, 1, -1.4e-150), (6, 2, -1.4e-150), (7, 3, -1.4e-150)] {
            graded[(r, c)] = x;
        }
        let d = svd(&graded).unwrap();
        assert!((d.s[0] / 1.49 - 1.0).abs() < 1e-12 && d.s.iter().all(|x| x.is_finite() && *x >= 0.0), "{:?}", d.s);
        // Tiny scale: the same matrix times 1e-600 (entries near the subnormal range).
        let t = DMatrix::from_row_slice(2, 2, &[3e-305, 0.0, 0.0, 4e-306]);
        let d = svd(&t).unwrap();
        assert!((d.s[0] / 3e-305 - 1.0).abs() < 1e-12 && (d.s[1] / 4e-306 - 1.0).abs() < 1e-12, "{:?}", d.s);
        // Ordinary matrices are untouched by the rescaling, bit for bit.
        let m = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(svd(&m).unwrap().s, super::super::svd::svd_unscaled(&m).unwrap().s);
    }

    #[test]
    fn eigenvalues_of_degree_12_companions_converge_and_an_iteration_limit_is_an_error() {
        let mut rng = crate::rng::Rng::new(12);
        for _ in 0..10 {
            let mut roots = Vec::new();
            while roots.len() < 12 {
                if roots.len() < 11 && rng.uniform() < 0.5 {
                    let z = C64::from_polar(0.95 * rng.uniform(), 3.0 * rng.uniform());
                    roots.extend([z, z.conj()]);
                } else {
                    roots.push(real(1.8 * rng.uniform() - 0.9));
                }
            }
            let a = companion(&roots);
            let got = eigenvalues(&a).unwrap();
            assert!(matching_error(&got, &roots) < 1e-9, "{got:?} vs {roots:?}");
            // A bound too small to finish is reported, not looped on or returned half-done.
            match eigenvalues_bounded(&a, 3) {
                Err(Error::Numerical(msg)) => assert!(msg.contains("did not converge in 3 QR steps"), "{msg}"),
                other => panic!("expected an iteration-limit error, got {other:?}"),
            }
        }
    }

    #[test]
    fn eigenvalues_of_small_and_degenerate_matrices() {
        assert!(eigenvalues(&DMatrix::zeros(0, 0)).unwrap().is_empty());
        assert_same_set(eigenvalues(&DMatrix::from_element(1, 1, -2.5)).unwrap(), vec![real(-2.5)], 1e-15);
        assert_same_set(eigenvalues(&DMatrix::zeros(3, 3)).unwrap(), vec![real(0.0); 3], 1e-15);
        let rotation = DMatrix::from_row_slice(2, 2, &[0.6, -0.8, 0.8, 0.6]);
        assert_same_set(eigenvalues(&rotation).unwrap(), vec![C64::new(0.6, 0.8), C64::new(0.6, -0.8)], 1e-15);
        let triangular = DMatrix::from_row_slice(3, 3, &[1.0, 5.0, -2.0, 0.0, -3.0, 7.0, 0.0, 0.0, 0.25]);
        assert_same_set(eigenvalues(&triangular).unwrap(), vec![real(1.0), real(-3.0), real(0.25)], 1e-14);
        assert!(matches!(eigenvalues(&DMatrix::zeros(2, 3)), Err(Error::Internal(_))));
    }

    #[test]
    fn the_eigenvalue_check_rejects_values_that_are_not_eigenvalues() {
        let t = pseudo_random_matrix(4, 4, 1000) + DMatrix::<f64>::identity(4, 4) * 2.0;
        let d = DMatrix::from_diagonal(&DVector::from_row_slice(&[0.9, 0.5, -0.2, -0.7]));
        let a = &t * d * t.clone().try_inverse().unwrap();
        let b = balance(&a);
        let good = eigenvalues(&a).unwrap();
        assert!(check_eigenvalues(&b, &good).is_ok());
        let fails = |eig: &[C64], what: &str| match check_eigenvalues(&b, eig) {
            Err(Error::Numerical(msg)) => assert!(msg.contains(what), "{msg}"),
            other => panic!("expected a failed check ({what}), got {other:?}"),
        };
        // Two values moved by ±1e-9: the trace is unchanged, only the certificate sees it.
        let mut moved = good.clone();
        moved[0].re += 1e-9;
        moved[1].re -= 1e-9;
        fails(&moved, "is not an eigenvalue");
        let mut nan = good.clone();
        nan[2].re = f64::NAN;
        fails(&nan, "non-finite");
        fails(&good[..3], "3 values");
        let mut shifted = good.clone();
        for z in &mut shifted {
            z.re += 1e-3;
        }
        fails(&shifted, "differs from trace");
        let mut lonely = good.clone();
        lonely[3] = C64::new(lonely[3].re, 1e-3);
        fails(&lonely, "without its conjugate");
        // A complex pair that is not one (the rotation's pair moved off by 1e-9).
        let rotation = DMatrix::from_row_slice(2, 2, &[0.6, -0.8, 0.8, 0.6]);
        let off = [C64::new(0.6, 0.8 + 1e-9), C64::new(0.6, -0.8 - 1e-9)];
        assert!(check_eigenvalues(&rotation, &off).is_err());
    }
}
