//! Dense linear algebra the solver relies on, written so that every result is checked.
//!
//! nalgebra is used for storage and for LU solves; the two routines with open upstream reports of
//! silent failures (SVD and non-symmetric eigenvalues) are implemented here instead, with hard
//! iteration limits and result checks:
//!
//! - [`svd`]: one-sided Jacobi (Hestenes), which is accurate for the small singular values that
//!   TLS depends on, and whose convergence is monitored sweep by sweep.
//! - [`eigenvalues`]: balancing, Householder reduction to Hessenberg form and the Francis
//!   double-shift QR iteration, with an iteration limit and a trace check of the result.
//! - [`expm`]: scaling and squaring with a diagonal Padé approximant.

use nalgebra::{Complex, DMatrix, DVector};

use crate::error::{Error, Num, Result};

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
    a.iter().all(|x| x.is_finite())
}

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
    let sig = DMatrix::from_diagonal(&DVector::from_vec(d.s.clone()));
    if (&d.u * &sig * d.v.transpose() - a).norm() > tol * scale {
        return false;
    }
    if (d.v.transpose() * &d.v - DMatrix::<f64>::identity(k, k)).norm() > tol * k as f64 {
        return false;
    }
    let smax = d.s.first().copied().unwrap_or(0.0);
    let live: Vec<usize> = (0..k).filter(|&i| d.s[i] > 1e-13 * smax).collect();
    let ul = DMatrix::from_fn(a.nrows(), live.len(), |r, c| d.u[(r, live[c])]);
    (ul.transpose() * &ul - DMatrix::<f64>::identity(live.len(), live.len())).norm() <= tol * k as f64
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

/// Eigenvalues of a real square matrix.
///
/// Balancing, Householder reduction to upper Hessenberg form, then the Francis double-shift QR
/// iteration with exceptional shifts at iterations 10 and 20 of each eigenvalue. The iteration is
/// bounded (30 per eigenvalue), and the result is checked: the eigenvalues must sum to the trace.
/// Companion matrices, on which nalgebra's `complex_eigenvalues` has been reported to loop, are
/// among the unit tests.
///
/// # Errors
/// [`Error::Numerical`] for non-finite input, when the iteration limit is reached, or when the
/// trace check fails.
///
/// ## Reference
/// Press et al., Numerical Recipes, §11.5–11.6 (`balanc`, `hqr`) \[NR07\].
pub fn eigenvalues(a: &DMatrix<f64>) -> Result<Vec<C64>> {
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
    let mut h = a.clone();
    balance(&mut h);
    hessenberg(&mut h);
    let eig = hqr(h)?;
    let trace: f64 = (0..n).map(|i| a[(i, i)]).sum();
    let sum: f64 = eig.iter().map(|z| z.re).sum();
    let scale = 1.0 + a.iter().map(|x| x.abs()).fold(0.0, f64::max) * n as f64;
    if (sum - trace).abs() > 1e-9 * scale || eig.iter().any(|z| !z.re.is_finite() || !z.im.is_finite()) {
        return Err(Error::Numerical(format!(
            "eigenvalue check failed: sum {} differs from trace {}",
            Num(sum),
            Num(trace)
        )));
    }
    Ok(eig)
}

/// Diagonal similarity scaling by powers of two (NR `balanc`), bounded to 100 passes.
fn balance(a: &mut DMatrix<f64>) {
    let n = a.nrows();
    let radix = 2.0_f64;
    let sqrdx = radix * radix;
    for _pass in 0..100 {
        let mut done = true;
        for i in 0..n {
            let mut r = 0.0;
            let mut c = 0.0;
            for j in 0..n {
                if j != i {
                    c += a[(j, i)].abs();
                    r += a[(i, j)].abs();
                }
            }
            if c != 0.0 && r != 0.0 {
                let mut g = r / radix;
                let mut f = 1.0;
                let s = c + r;
                while c < g {
                    f *= radix;
                    c *= sqrdx;
                }
                g = r * radix;
                while c > g {
                    f /= radix;
                    c /= sqrdx;
                }
                if (c + r) / f < 0.95 * s {
                    done = false;
                    let g = 1.0 / f;
                    for j in 0..n {
                        a[(i, j)] *= g;
                    }
                    for j in 0..n {
                        a[(j, i)] *= f;
                    }
                }
            }
        }
        if done {
            break;
        }
    }
}

/// Householder reduction to upper Hessenberg form (an orthogonal similarity).
fn hessenberg(a: &mut DMatrix<f64>) {
    let n = a.nrows();
    for k in 0..n.saturating_sub(2) {
        let x: Vec<f64> = (k + 1..n).map(|i| a[(i, k)]).collect();
        let alpha = x.iter().map(|v| v * v).sum::<f64>().sqrt();
        if alpha == 0.0 {
            continue;
        }
        let mut v = x.clone();
        let sign = if x[0] >= 0.0 { 1.0 } else { -1.0 };
        v[0] += sign * alpha;
        let vnorm2: f64 = v.iter().map(|t| t * t).sum();
        if vnorm2 == 0.0 {
            continue;
        }
        // Left: rows k+1.., all columns.
        for j in 0..n {
            let dot: f64 = (0..v.len()).map(|t| v[t] * a[(k + 1 + t, j)]).sum();
            let f = 2.0 * dot / vnorm2;
            for t in 0..v.len() {
                a[(k + 1 + t, j)] -= f * v[t];
            }
        }
        // Right: all rows, columns k+1..
        for i in 0..n {
            let dot: f64 = (0..v.len()).map(|t| a[(i, k + 1 + t)] * v[t]).sum();
            let f = 2.0 * dot / vnorm2;
            for t in 0..v.len() {
                a[(i, k + 1 + t)] -= f * v[t];
            }
        }
        for i in (k + 2)..n {
            a[(i, k)] = 0.0;
        }
    }
}

fn sign(a: f64, b: f64) -> f64 {
    if b >= 0.0 {
        a.abs()
    } else {
        -a.abs()
    }
}

/// Francis double-shift QR on an upper Hessenberg matrix (NR `hqr`, 1-based internally).
#[allow(clippy::float_cmp, clippy::many_single_char_names, unused_assignments)]
fn hqr(h: DMatrix<f64>) -> Result<Vec<C64>> {
    let n = h.nrows();
    let mut a = vec![0.0_f64; (n + 1) * (n + 1)];
    let idx = |i: usize, j: usize| i * (n + 1) + j;
    for i in 1..=n {
        for j in 1..=n {
            a[idx(i, j)] = h[(i - 1, j - 1)];
        }
    }
    let mut wr = vec![0.0_f64; n + 1];
    let mut wi = vec![0.0_f64; n + 1];
    let mut anorm = 0.0;
    for i in 1..=n {
        for j in i.saturating_sub(1).max(1)..=n {
            anorm += a[idx(i, j)].abs();
        }
    }
    let mut nn = n;
    let mut t = 0.0;
    let (mut p, mut q, mut r, mut s, mut w, mut x, mut y, mut z) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    while nn >= 1 {
        let mut its = 0;
        loop {
            let mut l = nn;
            while l >= 2 {
                s = a[idx(l - 1, l - 1)].abs() + a[idx(l, l)].abs();
                if s == 0.0 {
                    s = anorm;
                }
                if a[idx(l, l - 1)].abs() + s == s {
                    a[idx(l, l - 1)] = 0.0;
                    break;
                }
                l -= 1;
            }
            x = a[idx(nn, nn)];
            if l == nn {
                wr[nn] = x + t;
                wi[nn] = 0.0;
                nn -= 1;
            } else {
                y = a[idx(nn - 1, nn - 1)];
                w = a[idx(nn, nn - 1)] * a[idx(nn - 1, nn)];
                if l == nn - 1 {
                    p = 0.5 * (y - x);
                    q = p * p + w;
                    z = q.abs().sqrt();
                    x += t;
                    if q >= 0.0 {
                        z = p + sign(z, p);
                        wr[nn - 1] = x + z;
                        wr[nn] = x + z;
                        if z != 0.0 {
                            wr[nn] = x - w / z;
                        }
                        wi[nn - 1] = 0.0;
                        wi[nn] = 0.0;
                    } else {
                        wr[nn - 1] = x + p;
                        wr[nn] = x + p;
                        wi[nn - 1] = -z;
                        wi[nn] = z;
                    }
                    nn -= 2;
                } else {
                    if its == 30 {
                        return Err(Error::Numerical(
                            "eigenvalue iteration did not converge in 30 steps".into(),
                        ));
                    }
                    if its == 10 || its == 20 {
                        t += x;
                        for i in 1..=nn {
                            a[idx(i, i)] -= x;
                        }
                        s = a[idx(nn, nn - 1)].abs() + a[idx(nn - 1, nn - 2)].abs();
                        x = 0.75 * s;
                        y = x;
                        w = -0.4375 * s * s;
                    }
                    its += 1;
                    let mut m = nn - 2;
                    loop {
                        z = a[idx(m, m)];
                        r = x - z;
                        s = y - z;
                        p = (r * s - w) / a[idx(m + 1, m)] + a[idx(m, m + 1)];
                        q = a[idx(m + 1, m + 1)] - z - r - s;
                        r = a[idx(m + 2, m + 1)];
                        s = p.abs() + q.abs() + r.abs();
                        p /= s;
                        q /= s;
                        r /= s;
                        if m == l {
                            break;
                        }
                        let u = a[idx(m, m - 1)].abs() * (q.abs() + r.abs());
                        let v = p.abs() * (a[idx(m - 1, m - 1)].abs() + z.abs() + a[idx(m + 1, m + 1)].abs());
                        if u + v == v {
                            break;
                        }
                        m -= 1;
                    }
                    for i in (m + 2)..=nn {
                        a[idx(i, i - 2)] = 0.0;
                        if i != m + 2 {
                            a[idx(i, i - 3)] = 0.0;
                        }
                    }
                    let mut k = m;
                    while k < nn {
                        if k != m {
                            p = a[idx(k, k - 1)];
                            q = a[idx(k + 1, k - 1)];
                            r = 0.0;
                            if k != nn - 1 {
                                r = a[idx(k + 2, k - 1)];
                            }
                            x = p.abs() + q.abs() + r.abs();
                            if x != 0.0 {
                                p /= x;
                                q /= x;
                                r /= x;
                            }
                        }
                        s = sign((p * p + q * q + r * r).sqrt(), p);
                        if s != 0.0 {
                            if k == m {
                                if l != m {
                                    a[idx(k, k - 1)] = -a[idx(k, k - 1)];
                                }
                            } else {
                                a[idx(k, k - 1)] = -s * x;
                            }
                            p += s;
                            x = p / s;
                            y = q / s;
                            z = r / s;
                            q /= p;
                            r /= p;
                            for j in k..=nn {
                                p = a[idx(k, j)] + q * a[idx(k + 1, j)];
                                if k != nn - 1 {
                                    p += r * a[idx(k + 2, j)];
                                    a[idx(k + 2, j)] -= p * z;
                                }
                                a[idx(k + 1, j)] -= p * y;
                                a[idx(k, j)] -= p * x;
                            }
                            let mmin = if nn < k + 3 { nn } else { k + 3 };
                            for i in l..=mmin {
                                p = x * a[idx(i, k)] + y * a[idx(i, k + 1)];
                                if k != nn - 1 {
                                    p += z * a[idx(i, k + 2)];
                                    a[idx(i, k + 2)] -= p * r;
                                }
                                a[idx(i, k + 1)] -= p * q;
                                a[idx(i, k)] -= p;
                            }
                        }
                        k += 1;
                    }
                }
            }
            if nn < 1 || l + 1 >= nn {
                break;
            }
        }
    }
    Ok((1..=n).map(|i| C64::new(wr[i], wi[i])).collect())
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
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    fn pseudo_random_matrix(rows: usize, cols: usize, seed: u64) -> DMatrix<f64> {
        let mut rng = crate::rng::Rng::new(seed);
        DMatrix::from_fn(rows, cols, |_, _| rng.uniform() * 2.0 - 1.0)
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
        assert!(eigenvalues(&a).is_err());
    }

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
