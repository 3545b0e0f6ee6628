//! The fast path's factorisation of `[Χ 𝒰]` (see the module doc of [`super`]) and the paper's
//! two solutions on it: LS (eq. (29)) and TLS (eq. (30)), with the instrumental-variable solve.

use super::*;

/// The reduced `[Χ_r 𝒰_r]` of eqs. (20)–(21) built on the rows of a data factor `rd`
/// (`q × (2n + m)`, columns `X0P1Φ, X0P2Φ, U0Φ`; see the module doc), brought to its square
/// triangular factor `(k + 1) × (k + 1)`, `k = (n + m) n`.
///
/// Implements
/// ```text
/// Χ = S1 ⊗ (X0P1Φ)ᵀ + S2 ⊗ (X0P2Φ)ᵀ,   𝒰 = (Bd ⊗ (U0Φ)ᵀ) vec(I_m)
/// S1 = [I_n 0],  S2 = [−Ad Bd]
/// ```
/// with `rd` in place of the data rows.
pub(super) fn reduced_factor(rd: &DMatrix<f64>, ad: &DMatrix<f64>, bd: &DMatrix<f64>, n: usize, m: usize) -> Result<DMatrix<f64>> {
    let q = rd.nrows();
    let k = (n + m) * n;
    let mut reduced = DMatrix::zeros(n * q, k + 1);
    for j in 0..n {
        for c in 0..(n + m) {
            let (s1, s2) = if c < n { (if c == j { 1.0 } else { 0.0 }, -ad[(j, c)]) } else { (0.0, bd[(j, c - n)]) };
            for r in 0..q {
                for s in 0..n {
                    reduced[(j * q + r, c * n + s)] = s1 * rd[(r, s)] + s2 * rd[(r, n + s)]; // eq. (20)
                }
            }
        }
        for r in 0..q {
            let mut acc = 0.0;
            for s in 0..m {
                acc += rd[(r, 2 * n + s)] * bd[(j, s)]; // eq. (21)
            }
            reduced[(j * q + r, k)] = acc;
        }
    }
    let rf = reduced.qr().r();
    if rf.nrows() < k + 1 {
        return Err(Error::Data(format!("not enough data: the equations have rank below the {} unknowns", k + 1)));
    }
    Ok(rf)
}

/// Minimum-norm solution of `R η = rhs` over the `k − d` directions the data determine (`sv`
/// the SVD of the triangular factor `R`), or the plain triangular solve for `d = 0`.
pub(super) fn triangular_solve(r: &DMatrix<f64>, rhs: &nalgebra::DVector<f64>, freedom: usize, sv: Option<&Svd>) -> Result<Vec<f64>> {
    let k = r.ncols();
    match sv {
        Some(sv) if freedom > 0 => {
            let mut eta = nalgebra::DVector::zeros(k);
            for i in 0..k.saturating_sub(freedom) {
                let coef = sv.u.column(i).dot(rhs) / sv.s[i];
                eta += sv.v.column(i) * coef;
            }
            Ok(eta.iter().copied().collect())
        }
        _ => {
            let eta = r.solve_upper_triangular(rhs).ok_or_else(|| Error::Data("rank-deficient data: the triangular factor of Χ is singular".into()))?;
            Ok(eta.iter().copied().collect())
        }
    }
}

/// Scale factors for the data channels: `x̃ = diag(states) x`, `ũ = diag(inputs) u` (see
/// [`Factorization::scaled`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Scaling {
    /// One factor per state.
    pub states: Vec<f64>,
    /// One factor per input.
    pub inputs: Vec<f64>,
}

/// Options of a factorisation built from a window.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FactorOptions {
    /// Assess the informativity of the window (studies over many seeds leave it out).
    pub assess: bool,
    /// Form the instrumental sums for [`Method::Iv`], with instruments delayed by
    /// `M + lag` samples ([`crate::records::instrument_delay`]); `None`: no IV.
    pub instrument_lag: Option<usize>,
}

/// One factorisation of the data for a given prefilter order, from which both LS and TLS
/// solutions follow (the LS and TLS of one experiment share it).
#[derive(Debug, Clone)]
pub struct Factorization {
    pub(super) sizes: Sizes,
    pub(super) ad: DMatrix<f64>,
    pub(super) bd: DMatrix<f64>,
    /// SVD of the triangular factor of `[Χ 𝒰]`.
    pub(super) full: Svd,
    /// Singular values of `Χ` (descending), from its triangular factor.
    pub(super) chi_singular_values: Vec<f64>,
    /// The triangular factor of `Χ` (leading block of that of `[Χ 𝒰]`).
    pub(super) chi_factor: DMatrix<f64>,
    /// `Qᵀ𝒰` restricted to the `Χ` columns (LS right-hand side).
    pub(super) rhs: nalgebra::DVector<f64>,
    /// See [`Diagnostics::structural_freedom`].
    pub(super) freedom: usize,
    /// Full SVD of the triangular factor of `Χ`, only when `freedom > 0`.
    pub(super) chi_svd: Option<Svd>,
    /// See [`reachability`].
    pub(super) reachability: Option<Reachability>,
    /// The square triangular factor of `[Χ 𝒰]` (`(k+1)²`), for the noise-aware estimators.
    pub(super) factor: DMatrix<f64>,
    /// See [`Diagnostics::informativity`].
    pub(super) informativity: Option<crate::informativity::Informativity>,
    /// The data factor `R` (`RᵀR = DᵀD`, columns `X0P1Φ, X0P2Φ, U0Φ`), for rescaling.
    pub(super) data_factor: DMatrix<f64>,
    /// The instrumental sums `Σ z dᵀ` and their row count, when formed (see [`Method::Iv`]).
    pub(super) instruments: Option<(DMatrix<f64>, usize)>,
    /// The scaling of the data this factorisation was built on (see [`Factorization::scaled`]);
    /// its solves return the model in the original units.
    pub(super) scaling: Option<Scaling>,
}

/// Unpacks `η = [t_1 … t_n f_1 … f_m]` (rows of T, then rows of F, eq. (19)) and builds
/// `Â = T⁻¹ Ad T − T⁻¹ Bd F`, `B̂ = T⁻¹ Bd` (eq. (22)), refusing a singular T.
#[allow(clippy::neg_cmp_op_on_partial_ord)]
pub(super) fn model_from_eta(eta: &[f64], n: usize, m: usize, ad: &DMatrix<f64>, bd: &DMatrix<f64>) -> Result<(Solution, f64)> {
    if eta.iter().any(|x| !x.is_finite()) {
        return Err(Error::Numerical("the solution has non-finite entries".into()));
    }
    let t = DMatrix::from_row_slice(n, n, &eta[..n * n]);
    let f = DMatrix::from_row_slice(m, n, &eta[n * n..]);
    let ts = svd(&t)?.s;
    let (tmax, tmin) = (ts[0], ts[n - 1]);
    let cond_t = if tmin > 0.0 { tmax / tmin } else { f64::INFINITY };
    if !(tmin > 1e-12 * tmax) {
        return Err(Error::NoSolution(format!(
            "T is singular (condition number {}): the data do not determine a model; try more excitation or another target",
            Sig(cond_t, 3)
        )));
    }
    let a = solve(&t, &(ad * &t - bd * &f), "T")?; // eq. (22)
    let b = solve(&t, bd, "T")?;
    if !(all_finite(&a) && all_finite(&b)) {
        return Err(Error::Numerical("the identified model has non-finite entries".into()));
    }
    let placeholder = Diagnostics {
        singular_values: Vec::new(),
        condition_x: f64::NAN,
        condition_t: cond_t,
        equations: 0,
        unknowns: 0,
        prefilter_order: 0,
        structural_freedom: 0,
        reachability: None,
        warnings: Vec::new(),
        informativity: None,
        scaling: None,
    };
    Ok((Solution { f, t, a, b, diagnostics: placeholder }, cond_t))
}

impl Factorization {
    /// Factorises the data `(x0, u0)` for target `(ad, bd)` and prefilter order `order`
    /// (1 = no prefilter).
    ///
    /// Implements eqs. (20), (21) and (33)–(35) of \[SY17\] in reduced form (see the module doc):
    /// ```text
    /// Χ = S1 ⊗ (X0P1Φ)ᵀ + S2 ⊗ (X0P2Φ)ᵀ,   𝒰 = (Bd ⊗ (U0Φ)ᵀ) vec(I_m)
    /// S1 = [I_n 0],  S2 = [−Ad Bd]
    /// ```
    ///
    /// # Errors
    /// [`Error::Invalid`] for mis-shaped or non-finite inputs and an out-of-range order,
    /// [`Error::Data`] when there are too few samples, [`Error::Numerical`] if a decomposition
    /// fails its checks.
    pub fn new(x0: &DMatrix<f64>, u0: &DMatrix<f64>, ad: &DMatrix<f64>, bd: &DMatrix<f64>, order: usize) -> Result<Self> {
        Self::assessed(x0, u0, ad, bd, order, true)
    }

    /// [`Factorization::new`], with the informativity of the window assessed (`assess`) or
    /// left out (studies over many seeds read the metrics only; the solves do not use it).
    ///
    /// # Errors
    /// As [`Factorization::new`].
    pub fn assessed(x0: &DMatrix<f64>, u0: &DMatrix<f64>, ad: &DMatrix<f64>, bd: &DMatrix<f64>, order: usize, assess: bool) -> Result<Self> {
        Self::with_options(x0, u0, ad, bd, order, FactorOptions { assess, instrument_lag: None })
    }

    /// [`Factorization::assessed`] for a target that comes with a known solution of its exact
    /// equations at the least-squares model of the data (see [`Witness`]): the reachability
    /// check, when the target has structural freedom, evaluates it ([`reachability_with`]), so
    /// that a refusal says why in the right words.
    ///
    /// # Errors
    /// As [`Factorization::new`].
    pub fn assessed_with(x0: &DMatrix<f64>, u0: &DMatrix<f64>, ad: &DMatrix<f64>, bd: &DMatrix<f64>, order: usize, assess: bool, witness: Option<&Witness>) -> Result<Self> {
        Self::checked(x0, u0, ad, bd, order, FactorOptions { assess, instrument_lag: None }, witness)
    }

    /// [`Factorization::new`] with [`FactorOptions`].
    ///
    /// # Errors
    /// As [`Factorization::new`].
    pub fn with_options(x0: &DMatrix<f64>, u0: &DMatrix<f64>, ad: &DMatrix<f64>, bd: &DMatrix<f64>, order: usize, options: FactorOptions) -> Result<Self> {
        Self::checked(x0, u0, ad, bd, order, options, None)
    }

    fn checked(x0: &DMatrix<f64>, u0: &DMatrix<f64>, ad: &DMatrix<f64>, bd: &DMatrix<f64>, order: usize, options: FactorOptions, witness: Option<&Witness>) -> Result<Self> {
        Self::from_window(&RecordWindow::new(x0, u0, order)?, ad, bd, options, witness)
    }

    /// [`Factorization::new`] on a checked window at its prefilter order, with [`FactorOptions`]
    /// and the target's known solution, if any (see [`Factorization::assessed_with`]).
    ///
    /// # Errors
    /// As [`Factorization::new`] for the target and the sizes.
    pub fn from_window(window: &RecordWindow, ad: &DMatrix<f64>, bd: &DMatrix<f64>, options: FactorOptions, witness: Option<&Witness>) -> Result<Self> {
        let sizes = check_window(window, ad, bd)?;
        let rows = crate::records::RowData::from_window(window, options.instrument_lag.unwrap_or(0));
        let chunk = rows.chunk(0..rows.rows(), options.instrument_lag.map(|_| 0));
        let informativity = if options.assess { crate::informativity::assess_window(window, &[]).ok() } else { None };
        Self::build(&chunk, sizes, ad, bd, informativity, Some(&|| least_squares_window(&window.unfiltered())), witness)
    }

    /// A factorisation from a data factor (a chunk or a union of chunks of
    /// [`crate::records::RowData`]): the same solves as [`Factorization::new`] on the rows behind
    /// it. `reach_model` gives the least-squares model the multi-input reachability check uses
    /// (see [`reachability`]); `None` leaves the check out.
    ///
    /// # Errors
    /// As [`Factorization::new`] for the target and the number of rows.
    pub fn from_chunk(
        chunk: &crate::records::Chunk,
        sizes: Sizes,
        ad: &DMatrix<f64>,
        bd: &DMatrix<f64>,
        informativity: Option<crate::informativity::Informativity>,
        reach_model: Option<&dyn Fn() -> Result<LeastSquaresModel>>,
        witness: Option<&Witness>,
    ) -> Result<Self> {
        check_target_shape(ad, bd, sizes.n, sizes.m)?;
        check_finite(ad, "ad")?;
        check_finite(bd, "bd")?;
        if chunk.r.ncols() != 2 * sizes.n + sizes.m {
            return Err(Error::Internal(format!("data factor has {} columns for n = {}, m = {}", chunk.r.ncols(), sizes.n, sizes.m)));
        }
        check_finite(&chunk.r, "data")?;
        check_rows(sizes)?;
        check_target(ad, bd, sizes.m)?;
        Self::build(chunk, sizes, ad, bd, informativity, reach_model, witness)
    }

    /// The factorisation proper, on checked inputs.
    fn build(
        chunk: &crate::records::Chunk,
        sizes: Sizes,
        ad: &DMatrix<f64>,
        bd: &DMatrix<f64>,
        informativity: Option<crate::informativity::Informativity>,
        reach_model: Option<&dyn Fn() -> Result<LeastSquaresModel>>,
        witness: Option<&Witness>,
    ) -> Result<Self> {
        let Sizes { n, m, .. } = sizes;
        let k = (n + m) * n;
        let rf = reduced_factor(&chunk.r, ad, bd, n, m)?;
        let full = svd(&rf)?;
        let chi_factor = rf.view((0, 0), (k, k)).into_owned();
        let freedom = if m > 1 { structural_freedom(ad, bd)? } else { 0 };
        if freedom >= k {
            return Err(Error::invalid("bd", format!("leaves every unknown free (structural freedom {freedom} of {k}): the target does not constrain T and F")));
        }
        let reachability = match (freedom, reach_model) {
            (0, _) | (_, None) => None,
            (_, Some(model)) => Some(reachability_of(&model()?, ad, bd, freedom, witness)?),
        };
        let chi_svd = if freedom > 0 { Some(svd(&chi_factor)?) } else { None };
        let chi_singular_values = match &chi_svd {
            Some(d) => d.s.clone(),
            None => singular_values(&chi_factor)?,
        };
        let rhs = rf.view((0, k), (k, 1)).column(0).into_owned();
        let factor = rf.rows(0, k + 1).into_owned();
        let instruments = chunk.iv.as_ref().map(|z| (z.clone(), chunk.iv_rows));
        Ok(Factorization {
            sizes,
            ad: ad.clone(),
            bd: bd.clone(),
            full,
            chi_singular_values,
            chi_factor,
            rhs,
            freedom,
            chi_svd,
            reachability,
            factor,
            informativity,
            data_factor: chunk.r.clone(),
            instruments,
            scaling: None,
        })
    }

    /// The sizes behind this factorisation.
    pub fn sizes(&self) -> Sizes {
        self.sizes
    }

    /// Equilibration (column scaling) of the data channels: each state and input scaled to unit
    /// RMS over the factorised rows (read from the column norms of the data factor, which equal
    /// those of the rows). A channel that is zero keeps the factor 1.
    pub fn equilibration(&self) -> Scaling {
        let Sizes { n, m, rows, .. } = self.sizes;
        let r = &self.data_factor;
        let rows = rows.max(1) as f64;
        let factor = |ms: f64| {
            let rms = ms.sqrt();
            if rms.is_finite() && rms > 0.0 {
                1.0 / rms
            } else {
                1.0
            }
        };
        let states = (0..n).map(|s| factor((r.column(s).norm_squared() + r.column(n + s).norm_squared()) / (2.0 * rows))).collect();
        let inputs = (0..m).map(|j| factor(r.column(2 * n + j).norm_squared() / rows)).collect();
        Scaling { states, inputs }
    }

    /// The same data in the coordinates `x̃ = diag(s.states) x`, `ũ = diag(s.inputs) u`, with the
    /// target `(Ad, Bd diag(s.inputs)⁻¹)`; its solves return `(T, F, Â, B̂)` in the original
    /// units (`T = T̃ D_x`, `F = D_u⁻¹ F̃ D_x`, `Â = D_x⁻¹ Ã D_x`, `B̂ = D_x⁻¹ B̃ D_u`) and take σ
    /// in the original units. LS and BC-LS do not change under this scaling (a change of
    /// variables of η); TLS and its variants do, which is why equilibrating mixed units (rad
    /// and rad/s) matters for them.
    ///
    /// # Errors
    /// [`Error::Invalid`] for factors that are not positive and finite or of the wrong count;
    /// as [`Factorization::from_chunk`].
    pub fn scaled(&self, s: &Scaling) -> Result<Factorization> {
        let Sizes { n, m, .. } = self.sizes;
        if s.states.len() != n || s.inputs.len() != m || s.states.iter().chain(&s.inputs).any(|v| !(v.is_finite() && *v > 0.0)) {
            return Err(Error::invalid("scaling", format!("must hold {n} state and {m} input factors, each positive and finite")));
        }
        let mut r = self.data_factor.clone();
        for st in 0..n {
            r.column_mut(st).scale_mut(s.states[st]);
            r.column_mut(n + st).scale_mut(s.states[st]);
        }
        for j in 0..m {
            r.column_mut(2 * n + j).scale_mut(s.inputs[j]);
        }
        let mut bd = self.bd.clone();
        for j in 0..m {
            bd.column_mut(j).scale_mut(1.0 / s.inputs[j]);
        }
        let chunk = crate::records::Chunk { r, rows: self.sizes.rows, iv: None, iv_rows: 0 };
        let mut f = Self::build(&chunk, self.sizes, &self.ad, &bd, self.informativity.clone(), None, None)?;
        f.reachability = self.reachability;
        f.scaling = Some(s.clone());
        Ok(f)
    }

    /// A solution of the scaled problem back in the original units (see
    /// [`Factorization::scaled`]); the identity for an unscaled factorisation.
    pub(super) fn unscale(&self, mut sol: Solution) -> Result<Solution> {
        let Some(s) = &self.scaling else { return Ok(sol) };
        let (n, m) = (self.sizes.n, self.sizes.m);
        for st in 0..n {
            sol.t.column_mut(st).scale_mut(s.states[st]);
            sol.f.column_mut(st).scale_mut(s.states[st]);
            sol.a.column_mut(st).scale_mut(s.states[st]);
            sol.a.row_mut(st).scale_mut(1.0 / s.states[st]);
            sol.b.row_mut(st).scale_mut(1.0 / s.states[st]);
        }
        for j in 0..m {
            sol.f.row_mut(j).scale_mut(1.0 / s.inputs[j]);
            sol.b.column_mut(j).scale_mut(s.inputs[j]);
        }
        if !(all_finite(&sol.t) && all_finite(&sol.f) && all_finite(&sol.a) && all_finite(&sol.b)) {
            return Err(Error::Numerical("the rescaled solution has non-finite entries".into()));
        }
        let ts = svd(&sol.t)?.s;
        let cond = match (ts.first(), ts.last()) {
            (Some(&hi), Some(&lo)) if lo > 0.0 => hi / lo,
            _ => f64::INFINITY,
        };
        // The same test as on the scaled T (model_from_eta): a channel that the scaling had to
        // shrink by many orders (a huge or near-zero column) can leave T singular in the
        // original units.
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        if !(cond < 1e12) {
            return Err(Error::NoSolution(format!(
                "T is singular in the original units (condition number {}): a channel's scale differs from the others by too many orders for the data to determine a model",
                Sig(cond, 3)
            )));
        }
        sol.diagnostics.condition_t = cond.min(f64::MAX);
        sol.diagnostics.scaling = Some(s.clone());
        Ok(sol)
    }

    /// Singular values of `[Χ 𝒰]`, descending.
    pub fn singular_values(&self) -> &[f64] {
        &self.full.s
    }

    /// The informativity of the factorised window (see [`crate::informativity::assess`]), if
    /// it could be assessed.
    pub fn informativity(&self) -> Option<&crate::informativity::Informativity> {
        self.informativity.as_ref()
    }

    /// The reachability check of the target, for several inputs with a positive structural
    /// freedom (see [`reachability`]).
    pub fn reachability(&self) -> Option<Reachability> {
        self.reachability
    }

    /// Solves by `method` and builds the model of eq. (22).
    ///
    /// # Errors
    /// [`Error::Data`] for rank-deficient data (LS), [`Error::NoSolution`] when TLS has no
    /// (unique) solution or `T` is singular.
    // `!(a > b)` on purpose: a NaN must fail the check.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    pub fn solve(&self, method: Method) -> Result<Solution> {
        let Sizes { n, m, .. } = self.sizes;
        let k = (n + m) * n;
        let d = self.freedom;
        if d >= k {
            return Err(Error::Internal("structural freedom covers every unknown".into()));
        }
        let mut warnings = Vec::new();
        if let Some(check) = self.reachability {
            let plural = if d == 1 { "" } else { "s" };
            let explained_by_rounding = check.residual <= UNREACHABLE_STATISTIC * check.rounding;
            if !(check.statistic <= UNREACHABLE_STATISTIC) && (check.by_construction || explained_by_rounding) {
                let known = if check.by_construction { "is reachable by construction, but its equations" } else { "may be reachable, but its equations" };
                return Err(Error::NoSolution(format!(
                    "the target (Ad, Bd) {known} are too ill-conditioned to be solved reliably: \
                     with {m} inputs the solve drops the {d} direction{plural} of (T, F) that the data cannot fix, and here those directions \
                     are not separated from the rest (at the least-squares model the equations T B = Bd, T A − Ad T + Bd F = 0 then leave \
                     a relative residual of {}, {} times the model's uncertainty {}; rounding in equations of this conditioning can leave {}), \
                     so the model would be wrong. This happens when the target is far from the plant (a very large gain F, or a badly \
                     conditioned T): for own data use target \"data\" with poles nearer the plant's",
                    Sig(check.residual, 3),
                    Sig(check.statistic, 3),
                    Sig(check.model_uncertainty.max(1e-10), 3),
                    Sig(check.rounding, 3)
                )));
            }
            if !(check.statistic <= UNREACHABLE_STATISTIC) {
                return Err(Error::NoSolution(format!(
                    "the target (Ad, Bd) is not reachable from these data, so any model computed with it would be wrong: \
                     with {m} inputs a target must equal (T(A + BF)T⁻¹, TB) for the plant (A, B), and {d} invariant{plural} of (Ad, Bd) \
                     under (T, F) must equal the plant's. At the least-squares model of the data the equations T B = Bd, \
                     T A − Ad T + Bd F = 0 leave a relative residual of {}, {} times that model's uncertainty {}. \
                     Use a target built from a model of the plant (for own data: target \"data\", from a least-squares model of the same data)",
                    Sig(check.residual, 3),
                    Sig(check.statistic, 3),
                    Sig(check.model_uncertainty, 3)
                )));
            }
            if check.residual > EXACT_RESIDUAL {
                warnings.push(format!(
                    "with {m} inputs the target must be reachable from the plant ({d} invariant{plural} of (Ad, Bd) must match), and noisy data cannot \
                     confirm that: the residual at the least-squares model, {}, is {} times its uncertainty {}, which a reachable target explains, \
                     but a mismatch up to about {} would go unseen and could make the model wrong by many times that; target \"data\" is reachable by construction",
                    Sig(check.residual, 3),
                    Sig(check.statistic, 2),
                    Sig(check.model_uncertainty, 3),
                    Sig(UNREACHABLE_STATISTIC * check.model_uncertainty.max(1e-10), 2)
                ));
            }
        }
        let smax = self.chi_singular_values.first().copied().unwrap_or(0.0);
        // The smallest singular value the data must determine (the last d are structural).
        let smin = self.chi_singular_values.get(k - 1 - d).copied().unwrap_or(0.0);
        let condition_x = if smin > 0.0 { smax / smin } else { f64::INFINITY };
        let eta: Vec<f64> = match method {
            Method::TwoStep => {
                return Err(Error::Internal("the two-step method is not a solve of Χη = 𝒰; use solver::two_step".into()));
            }
            Method::Bcls | Method::Mixed | Method::Wtls => {
                return Err(Error::Internal(format!("{} needs the noise levels: use Factorization::solve_with_noise", method.label())));
            }
            Method::Ls => {
                if !(smin > 1e-13 * smax) {
                    return Err(Error::Data(format!(
                        "rank-deficient data: Χ has condition number {}, so the equations do not determine T and F \
                         (is the exciting signal zero, or the prefilter removing it?)",
                        Sig(condition_x, 3)
                    )));
                }
                // η = R_Χ⁻¹ (Qᵀ𝒰): the QR least-squares solution (minimum-norm over the k − d
                // directions the data determine when d > 0).
                triangular_solve(&self.chi_factor, &self.rhs, d, self.chi_svd.as_ref())?
            }
            Method::Iv => self.instrumental()?,
            Method::Tls => {
                let s = &self.full.s;
                // The d + 1 smallest singular values belong to the solution subspace (eq. (30)).
                let first = k - d;
                let (group, next) = (s[first], s[first - 1]);
                if next - group <= 1e-12 * s[0] {
                    return Err(Error::NoSolution(format!(
                        "the TLS solution is not unique: singular values {} and {} of [Χ 𝒰] coincide ({}, {})",
                        first,
                        first + 1,
                        Sig(next, 7),
                        Sig(group, 7)
                    )));
                }
                // η = −V12 V22ᵀ / ‖V22‖² with V2 = [V12; V22] the last d + 1 right singular
                // vectors (eq. (29); for d = 0 this is −v[0..k] / v[k]).
                let v2 = self.full.v.columns(first, d + 1);
                let v22 = v2.row(k).into_owned();
                let norm2 = v22.norm_squared();
                if norm2.sqrt() <= 1e-12 {
                    return Err(Error::NoSolution(format!(
                        "the TLS solution does not exist: the smallest right singular vector of [Χ 𝒰] has last component {} \
                         (the data are rank-deficient or the excitation is too weak)",
                        Sig(norm2.sqrt(), 3)
                    )));
                }
                (0..k).map(|i| -(v2.row(i).dot(&v22)) / norm2).collect() // eq. (29)
            }
        };
        let mut diagnostics = Diagnostics {
            singular_values: self.full.s.clone(),
            // An infinite condition number is reported as f64::MAX (JSON has no infinity).
            condition_x: condition_x.min(f64::MAX),
            condition_t: f64::NAN,
            equations: n * self.sizes.rows,
            unknowns: k,
            prefilter_order: self.sizes.order,
            structural_freedom: d,
            reachability: self.reachability,
            warnings,
            informativity: self.informativity.clone(),
            scaling: None,
        };
        let (sol, cond_t) = model_from_eta(&eta, n, m, &self.ad, &self.bd)?;
        diagnostics.condition_t = cond_t.min(f64::MAX);
        self.unscale(Solution { diagnostics, ..sol })
    }

    /// [`Method::Iv`]: least squares on the instrumented equations `(I_n ⊗ Zᵀ) Χ η = (I_n ⊗ Zᵀ) 𝒰`,
    /// built by [`reduced_factor`] on the instrumental sums `Σ z dᵀ` in place of the data factor.
    ///
    /// With instruments `z(j)` uncorrelated with the noise of row `j` (delayed past its
    /// correlation, see [`crate::records::instrument_delay`]) and correlated with the
    /// regressors, `(1/L) Σ z(j) e(j)ᵀ → 0` for the equation errors `e(j) = T(ε1(j) − Â ε2(j))`,
    /// so the estimate is consistent whatever the colour of the noise within that lag.
    ///
    /// ## Reference
    /// T. Söderström, P. Stoica, "Instrumental Variable Methods for System Identification",
    /// Lecture Notes in Control and Information Sciences 57, Springer (1983) \[SS83\];
    /// T. Söderström, P. Stoica, "System Identification", Prentice Hall (1989), ch. 8.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    fn instrumental(&self) -> Result<Vec<f64>> {
        let Sizes { n, m, .. } = self.sizes;
        let k = (n + m) * n;
        let Some((zd, rows)) = &self.instruments else {
            return Err(Error::NotSupported("IV needs the instrumental sums of the data: build the factorisation with instruments".into()));
        };
        if *rows < n + m + 1 {
            return Err(Error::Data(format!(
                "not enough data for instrumental variables: {rows} rows have instruments (each needs the rows M + lag and M + lag + 1 samples earlier); at least {} are needed",
                n + m + 1
            )));
        }
        let rf = reduced_factor(zd, &self.ad, &self.bd, n, m)?;
        let chi = rf.view((0, 0), (k, k)).into_owned();
        let rhs = rf.view((0, k), (k, 1)).column(0).into_owned();
        let sv = svd(&chi)?;
        let smax = sv.s.first().copied().unwrap_or(0.0);
        let smin = sv.s.get(k - 1 - self.freedom).copied().unwrap_or(0.0);
        if !(smin > 1e-13 * smax) {
            return Err(Error::Data(
                "the instruments do not determine T and F (the instrumented equations are rank-deficient): the delayed states and inputs are not correlated with the current ones — is the excitation too weak, or the delay too long?".into(),
            ));
        }
        triangular_solve(&chi, &rhs, self.freedom, Some(&sv))
    }
}
