//! The conventional two-step baseline: a least-squares model (A, B), then pole placement on it.

use super::*;

/// The conventional first step of two-step identification: `(Â, B̂)` by least squares from the
/// same window, `[Â B̂] = X0P1Φ · [X0P2Φ; U0Φ]⁺` (with the order-`order` prefilter Φ of eq. (33);
/// 1 = none).
///
/// `x0` is `n × (N+1)`, `u0` is `m × N`. Solved through a QR factorisation of
/// `[X0P2Φ; U0Φ]ᵀ` and the checked SVD of its triangular factor.
///
/// The relative uncertainty is the standard error of the fit,
/// `sqrt(Σ_i s_i² · trace((ZZᵀ)⁻¹)) / ‖[Â B̂]‖_F` with `Z = [X0P2Φ; U0Φ]` and `s_i²` the residual
/// variance of state `i` (`‖residual_i‖² / (L − n − m)`, `L = N − M + 1`). It ignores the bias
/// that noise in the regressors causes, so it is an order of magnitude, not a bound.
///
/// # Errors
/// [`Error::Invalid`] for mis-shaped or non-finite data or an out-of-range order;
/// [`Error::Data`] when `[X0P2Φ; U0Φ]` does not have full row rank `n + m` (the data do not
/// determine `(A, B)`: too few samples, or an input that does not excite).
pub fn least_squares_model(x0: &DMatrix<f64>, u0: &DMatrix<f64>, order: usize) -> Result<LeastSquaresModel> {
    least_squares_window(&RecordWindow::new(x0, u0, order)?)
}

/// [`least_squares_model`] of a checked window at its prefilter order.
///
/// # Errors
/// As [`least_squares_model`], for the data alone.
pub fn least_squares_window(window: &RecordWindow) -> Result<LeastSquaresModel> {
    let rows = crate::records::RowData::from_window(window, 0);
    least_squares_from_factor(&rows.chunk(0..rows.rows(), None), window.states(), window.inputs())
}

/// [`least_squares_model`] from a data factor (a chunk or union of chunks of
/// [`crate::records::RowData`], columns `X0P1Φ, X0P2Φ, U0Φ`): the regressors `[X0P2Φ; U0Φ]`
/// are moved first and the factor reduced once more, which gives the triangular factor of
/// `[X0P2Φ U0Φ X0P1Φ]` and so the fit and its residual.
///
/// # Errors
/// As [`least_squares_model`].
pub fn least_squares_from_factor(chunk: &crate::records::Chunk, n: usize, m: usize) -> Result<LeastSquaresModel> {
    let p = n + m;
    let rows = chunk.rows;
    if chunk.r.ncols() != 2 * n + m {
        return Err(Error::Internal("least squares: the data factor has the wrong width".into()));
    }
    check_finite(&chunk.r, "data")?;
    if rows < p {
        return Err(Error::Data(format!(
            "not enough data for a least-squares model: N − M + 1 = {rows} filtered samples for {} regressors (n + m)",
            p
        )));
    }
    // Columns: the regressors [X0P2Φ; U0Φ]ᵀ, then the targets (X0P1Φ)ᵀ.
    let mut permuted = DMatrix::zeros(chunk.r.nrows(), 2 * n + m);
    for c in 0..p {
        permuted.set_column(c, &chunk.r.column(n + c));
    }
    for c in 0..n {
        permuted.set_column(p + c, &chunk.r.column(c));
    }
    let r = permuted.qr().r();
    if r.nrows() < p {
        return Err(Error::Data(format!("the data do not determine (A, B): fewer than n + m = {p} independent rows")));
    }
    let rz = r.view((0, 0), (p, p)).into_owned();
    let ry = r.view((0, p), (p, n)).into_owned();
    // The residual of target column i is the part of its QR column below the regressors.
    let residual_squares: f64 = if r.nrows() > p { r.view((p, p), (r.nrows() - p, n)).norm_squared() } else { 0.0 };
    let dz = svd(&rz)?;
    let smax = dz.s.first().copied().unwrap_or(0.0);
    let rank = dz.s.iter().filter(|&&x| x > 1e-12 * smax).count();
    if rank < p {
        return Err(Error::Data(format!(
            "the data do not determine (A, B): [X0P2; U0] has rank {rank}, fewer than n + m = {p} (is the input exciting?)"
        )));
    }
    // Θᵀ = R_Z⁻¹ R_Y with R_Z = U Σ Vᵀ: Θᵀ = V Σ⁻¹ Uᵀ R_Y.
    let mut theta_t = DMatrix::zeros(p, n);
    for i in 0..p {
        let coef = dz.u.column(i).transpose() * &ry / dz.s[i];
        theta_t += dz.v.column(i) * coef;
    }
    let theta = theta_t.transpose();
    let a = theta.columns(0, n).into_owned();
    let b = theta.columns(n, m).into_owned();
    if !(all_finite(&a) && all_finite(&b)) {
        return Err(Error::Numerical("the least-squares model has non-finite entries".into()));
    }
    let dof = rows.saturating_sub(p).max(1) as f64;
    let trace_inverse: f64 = dz.s.iter().map(|x| 1.0 / (x * x)).sum();
    let relative_uncertainty = (residual_squares / dof * trace_inverse).sqrt() / theta.norm().max(f64::MIN_POSITIVE);
    Ok(LeastSquaresModel { a, b, relative_uncertainty, regressor_singular_values: dz.s.clone() })
}

/// A least-squares model `(Â, B̂)` and the estimated relative error of `[Â B̂]`.
#[derive(Debug, Clone)]
pub struct LeastSquaresModel {
    /// `Â`, n × n.
    pub a: DMatrix<f64>,
    /// `B̂`, n × m.
    pub b: DMatrix<f64>,
    /// Standard error of `[Â B̂]` relative to its Frobenius norm (see [`least_squares_model`]).
    pub relative_uncertainty: f64,
    /// Singular values of the regressors `[X0P2Φ; U0Φ]`, descending (their rank and spread say
    /// whether the data determine (A, B)).
    pub regressor_singular_values: Vec<f64>,
}

/// The conventional two-step method \[SY17, Sec. 1\]: `(Â, B̂)` by least squares from the window
/// ([`least_squares_model`], with the order-`order` prefilter), then the gain that places
/// `poles` on that model ([`crate::design::place_multi`]). The closed loop the *plant* gets,
/// `eig(A + B F)`, is then as good as the model.
///
/// `T` is not part of this method and is returned as the identity. The diagnostics hold the
/// singular values of the regressors in place of those of `[Χ 𝒰]`.
///
/// # Errors
/// As [`least_squares_model`]; [`Error::NoSolution`] when the identified model is not
/// controllable or the placement fails its check.
pub fn two_step(x0: &DMatrix<f64>, u0: &DMatrix<f64>, poles: &[crate::linalg::C64], order: usize) -> Result<Solution> {
    two_step_informed(x0, u0, poles, order, Informed::Assess)
}

/// Where a solve's informativity diagnostics come from.
#[derive(Debug, Clone, Copy)]
pub enum Informed<'a> {
    /// Assess the window here.
    Assess,
    /// Already assessed (the pipeline's factorisation of the same window and order holds it).
    Known(&'a crate::informativity::Informativity),
    /// Left out (studies over many seeds read the metrics only).
    Skip,
}

/// [`two_step`] with the informativity of `(x0, u0, order)` taken from `informativity`.
///
/// # Errors
/// As [`two_step`].
pub fn two_step_informed(x0: &DMatrix<f64>, u0: &DMatrix<f64>, poles: &[crate::linalg::C64], order: usize, informativity: Informed) -> Result<Solution> {
    two_step_window(&RecordWindow::new(x0, u0, order)?, poles, informativity)
}

/// [`two_step_informed`] on a checked window at its prefilter order.
///
/// # Errors
/// As [`two_step`].
pub fn two_step_window(window: &RecordWindow, poles: &[crate::linalg::C64], informativity: Informed) -> Result<Solution> {
    let model = least_squares_window(window)?;
    let informativity = match informativity {
        Informed::Known(known) => Some(known.clone()),
        Informed::Assess => crate::informativity::assess_window(window, &[]).ok(),
        Informed::Skip => None,
    };
    two_step_on(model, poles, window.order(), window.rows(), informativity)
}

/// The second step of [`two_step`]: the gain placing `poles` on a least-squares `model` fitted
/// to `rows` data rows with prefilter order `order`.
///
/// # Errors
/// As [`two_step`].
pub fn two_step_on(model: LeastSquaresModel, poles: &[crate::linalg::C64], order: usize, rows: usize, informativity: Option<crate::informativity::Informativity>) -> Result<Solution> {
    let n = model.a.nrows();
    let m = model.b.ncols();
    if poles.len() != n {
        return Err(Error::invalid("poles", format!("must list exactly {n} poles (got {})", poles.len())));
    }
    let f = crate::design::place_multi(&model.a, &model.b, poles)
        .map_err(|e| Error::NoSolution(format!("the least-squares model cannot be given these poles: {e}")))?;
    let s = &model.regressor_singular_values;
    let (smax, smin) = (s.first().copied().unwrap_or(0.0), s.last().copied().unwrap_or(0.0));
    let diagnostics = Diagnostics {
        singular_values: s.clone(),
        condition_x: if smin > 0.0 { (smax / smin).min(f64::MAX) } else { f64::MAX },
        condition_t: 1.0,
        equations: n * rows,
        unknowns: n * (n + m),
        prefilter_order: order,
        structural_freedom: 0,
        reachability: None,
        warnings: Vec::new(),
        informativity,
        scaling: None,
    };
    Ok(Solution { f, t: DMatrix::identity(n, n), a: model.a, b: model.b, diagnostics })
}
