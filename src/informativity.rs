//! Informativity of a data set: can these data determine F, T and the model at all?
//!
//! Three checks, each reported in numbers and, where it fails, in words:
//! - the **rank and condition of `[X0P2Φ; U0Φ]`** (`(n + m) × L`, `L = N − M + 1` filtered
//!   samples). Noiseless data of a linear plant satisfy `X0P1Φ = [A B] [X0P2Φ; U0Φ]`, so (A, B) —
//!   and with it T and F of eq. (15) of \[SY17\] — are unique exactly when this matrix has full
//!   row rank `n + m`;
//! - the **order of persistent excitation** of the input: the largest `d` for which the block
//!   Hankel matrix `H_d(u)` (`m d` rows, window `d` samples deep) has full row rank `m d`, tested
//!   up to depth `n + 1`. By the fundamental lemma \[WRMD05\] an input persistently exciting of order
//!   `n + 1` makes the data of a controllable system informative whatever the initial state; in
//!   closed loop (`u = F x + v`) the recorded u is partly a function of x, and the rank above is
//!   what decides;
//! - the **minimum window length**: `n (L) ≥ (n + m) n + 1` equations for the `(n + m) n`
//!   unknowns of eq. (18), i.e. `N ≥ n + m + M` transitions.
//!
//! Numerical ranks use the checked SVD of [`crate::linalg::svd`] (nalgebra's SVD has reports of
//! wrong results) on the triangular factor of a QR factorisation, with the usual tolerance
//! `max(rows, cols) · ε · σ_max` (Golub & Van Loan §2.4, \[GVL13\]).
//!
//! ## Reference
//! J. C. Willems, P. Rapisarda, I. Markovsky, B. L. M. De Moor, "A note on persistency of
//! excitation", Systems & Control Letters 54 (2005) 325–329 \[WRMD05\].

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use crate::error::{Result, Sig};
use crate::linalg::svd;
use crate::prefilter::moving_mean_into;
use crate::records::RecordWindow;

/// `cond([X0P2Φ; U0Φ])` above which the data count as barely informative (a warning).
pub const ILL_CONDITIONED: f64 = 1e8;

/// Largest block Hankel matrix formed for the excitation test, in entries (rows × columns). A
/// longer record is tested on its first `PE_BUDGET / (m d)` columns (and the report says so), so
/// that 200 000 samples of 12 inputs cost a bounded fraction of a second.
pub const PE_BUDGET: usize = 4_000_000;

/// What the data can determine, in numbers and words.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Informativity {
    /// n.
    pub states: usize,
    /// m.
    pub inputs: usize,
    /// N, transitions in the window.
    pub samples: usize,
    /// Prefilter order M (1 = none).
    pub prefilter_order: usize,
    /// Numerical rank of `[X0P2Φ; U0Φ]`.
    pub regressor_rank: usize,
    /// The rank needed, `n + m`.
    pub regressor_rank_needed: usize,
    /// `σ_max / σ_min` of `[X0P2Φ; U0Φ]` (`f64::MAX` when singular).
    pub regressor_condition: f64,
    /// Its singular values, descending.
    pub regressor_singular_values: Vec<f64>,
    /// Order of persistent excitation of the (filtered) input: the largest depth `d ≤
    /// excitation_depth_tested` with `rank H_d(u) = m d` (0 when even `d = 1` fails).
    pub excitation_order: usize,
    /// The depth tested, `n + 1` unless the window is too short for it.
    pub excitation_depth_tested: usize,
    /// Columns of the Hankel matrix the test used (fewer than available only past
    /// [`PE_BUDGET`]).
    pub excitation_columns: usize,
    /// Fewest transitions N that give more equations than unknowns, `n + m + M`.
    pub minimum_length: usize,
    /// Fewest transitions for the excitation test to depth `n + 1`, `(m + 1)(n + 1) − 1 + M − 1`.
    pub minimum_length_excitation: usize,
    /// True when the rank is full and the window long enough: the data determine the answer.
    pub determined: bool,
    /// Plain-language warnings (empty when the data are informative and well conditioned).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
}

/// Numerical rank of a matrix from its singular values (tolerance `max(rows, cols) ε σ_max`).
fn rank_of(s: &[f64], rows: usize, cols: usize) -> usize {
    let smax = s.first().copied().unwrap_or(0.0);
    let tol = rows.max(cols) as f64 * f64::EPSILON * smax;
    s.iter().filter(|&&x| x > tol && x > 0.0).count()
}

/// The channels of `rows` (each a slice of `length` samples) after the order-`order` moving
/// mean, as the columns of an `L × channels` matrix.
fn filtered_columns(channels: &[Vec<f64>], order: usize) -> DMatrix<f64> {
    let rows = channels.first().map(|c| c.len() + 1 - order.min(c.len() + 1)).unwrap_or(0);
    let mut buf = Vec::with_capacity(rows * channels.len());
    for c in channels {
        moving_mean_into(c, order, &mut buf);
    }
    DMatrix::from_vec(rows, channels.len(), buf)
}

/// Assesses the window `x0` (`n × (N+1)`), `u0` (`m × N`) for prefilter order `order`.
/// `input_names` name the inputs in warnings (`u1`, `u2`, … when empty).
///
/// Implements the checks of the module doc: the rank of `[X0P2Φ; U0Φ]` (the regressors of the
/// noiseless equation `X0P1Φ = [A B] [X0P2Φ; U0Φ]`, from eq. (15) of \[SY17\] with `T = I`), the
/// block Hankel rank of `U0Φ` \[WRMD05\] and the size condition of eq. (18).
///
/// # Errors
/// [`crate::error::Error::Invalid`] for mis-shaped or non-finite data or an order outside `1 … N` (see
/// [`RecordWindow::new`]); [`crate::error::Error::Numerical`] when a decomposition fails its checks.
pub fn assess(x0: &DMatrix<f64>, u0: &DMatrix<f64>, order: usize, input_names: &[String]) -> Result<Informativity> {
    assess_window(&RecordWindow::new(x0, u0, order)?, input_names)
}

/// [`assess`] on a checked window at its prefilter order.
///
/// # Errors
/// [`crate::error::Error::Numerical`] when a decomposition fails its checks.
pub fn assess_window(window: &RecordWindow, input_names: &[String]) -> Result<Informativity> {
    let (x0, u0, order) = (window.x0(), window.u0(), window.order());
    let n = window.states();
    let m = window.inputs();
    let samples = window.transitions();
    let length = window.rows();
    let mut warnings = Vec::new();
    let minimum_length = n + m + order;
    let minimum_length_excitation = (m + 1) * (n + 1) - 1 + order - 1;
    let name = |j: usize| input_names.get(j).cloned().unwrap_or_else(|| format!("u{}", j + 1));

    // [X0P2Φ; U0Φ]ᵀ, L × (n + m).
    let mut channels: Vec<Vec<f64>> = (0..n).map(|i| (0..samples).map(|k| x0[(i, k)]).collect()).collect();
    let inputs: Vec<Vec<f64>> = (0..m).map(|j| (0..samples).map(|k| u0[(j, k)]).collect()).collect();
    channels.extend(inputs.iter().cloned());
    let z = filtered_columns(&channels, order);
    let p = n + m;
    let (regressor_rank, regressor_condition, regressor_singular_values) = if z.nrows() == 0 {
        (0, f64::MAX, Vec::new())
    } else {
        let r = z.clone().qr().r();
        let s = svd(&r)?.s;
        let rank = rank_of(&s, z.nrows(), z.ncols());
        let smin = if s.len() == p { s[p - 1] } else { 0.0 };
        let smax = s.first().copied().unwrap_or(0.0);
        let cond = if smin > 0.0 { (smax / smin).min(f64::MAX) } else { f64::MAX };
        (rank, cond, s)
    };
    if samples < minimum_length {
        warnings.push(format!(
            "the window is too short: N = {samples} transitions with prefilter order M = {order} give {} equations for the {} unknowns of T and F; \
             at least N = n + m + M = {minimum_length} transitions are needed",
            n * length,
            p * n
        ));
    }
    if regressor_rank < p {
        warnings.push(format!(
            "the data cannot determine the answer: [X0P2; U0] has rank {regressor_rank} but n + m = {p} is needed, so (A, B), T and F are not unique. \
             A state or input is constant, zero or a combination of the others, or the input does not excite the system"
        ));
    } else if regressor_condition > ILL_CONDITIONED {
        warnings.push(format!(
            "the data barely determine the answer: cond([X0P2; U0]) = {} (above {}), so the result is very sensitive to noise; a longer window or a stronger, richer exciting input helps",
            Sig(regressor_condition, 3),
            Sig(ILL_CONDITIONED, 1)
        ));
    }
    for (j, u) in inputs.iter().enumerate() {
        let first = u.first().copied().unwrap_or(0.0);
        if u.iter().all(|v| (v - first).abs() <= f64::EPSILON * first.abs()) {
            warnings.push(format!("input {} is constant over the window ({}): it excites nothing", name(j), Sig(first, 4)));
        }
    }

    // Block Hankel test of U0Φ to depth n + 1 (or as deep as the window allows).
    let uf = z.columns(n, m); // U0Φ, L × m: the last m columns of [X0P2Φ; U0Φ]ᵀ
    let wanted = n + 1;
    let feasible = (length + 1) / (m + 1); // L − d + 1 ≥ m d
    let depth = wanted.min(feasible);
    let mut excitation_order = 0;
    let mut excitation_columns = 0;
    if depth >= 1 {
        let rows = m * depth;
        let available = length - depth + 1;
        let columns = available.min((PE_BUDGET / rows).max(rows));
        excitation_columns = columns;
        // Hᵀ: column (block d, input j) holds u_j(k + d) for k = 0 … columns − 1.
        let ht = DMatrix::from_fn(columns, rows, |k, c| uf[(k + c / m, c % m)]);
        let r = ht.qr().r();
        // One tolerance for every depth, from the whole Hankel matrix.
        let whole = svd(&r)?.s;
        let top = whole.first().copied().unwrap_or(0.0);
        let tol = rows.max(columns) as f64 * f64::EPSILON * top;
        // H_d over the same columns is the first m d rows of H, whose triangular factor is the
        // leading m d × m d block of R. Its smallest singular value is at least that of the
        // whole (a subset of the columns of Hᵀ), so when the whole has full rank every depth
        // does and only a rank-deficient whole is searched depth by depth.
        if top > 0.0 && whole.len() == rows && whole.iter().all(|&x| x > tol) {
            excitation_order = depth;
        } else {
            for d in 1..=depth {
                let lead = r.view((0, 0), (m * d, m * d)).into_owned();
                let s = svd(&lead)?.s;
                if top > 0.0 && s.iter().all(|&x| x > tol) {
                    excitation_order = d;
                } else {
                    break;
                }
            }
        }
        if columns < available {
            warnings.push(format!(
                "the excitation test used the first {columns} of {available} Hankel columns (a budget of {PE_BUDGET} entries)"
            ));
        }
    }
    if depth < wanted {
        warnings.push(format!(
            "the window is too short to test persistent excitation of order n + 1 = {wanted}: that needs N ≥ (m + 1)(n + 1) − 1 + M − 1 = {minimum_length_excitation} transitions"
        ));
    }
    if depth >= 1 && excitation_order < depth {
        warnings.push(format!(
            "the input is persistently exciting of order only {excitation_order} (tested to depth {depth}; an open-loop input needs order n + 1 = {wanted} to excite every mode \
             [Willems et al. 2005]). With feedback the data can still determine the answer: the rank of [X0P2; U0] above decides"
        ));
    }
    let determined = regressor_rank == p && samples >= minimum_length;
    Ok(Informativity {
        states: n,
        inputs: m,
        samples,
        prefilter_order: order,
        regressor_rank,
        regressor_rank_needed: p,
        regressor_condition,
        regressor_singular_values,
        excitation_order,
        excitation_depth_tested: depth,
        excitation_columns,
        minimum_length,
        minimum_length_excitation,
        determined,
        warnings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    /// x(k+1) = A x(k) + B u(k) from x(0) = 0 with the given input.
    fn record(a: &DMatrix<f64>, b: &DMatrix<f64>, u: &DMatrix<f64>) -> DMatrix<f64> {
        let mut x = DMatrix::zeros(a.nrows(), u.ncols() + 1);
        for k in 0..u.ncols() {
            let next = a * x.column(k) + b * u.column(k);
            x.set_column(k + 1, &next);
        }
        x
    }

    fn plant() -> (DMatrix<f64>, DMatrix<f64>) {
        (DMatrix::from_row_slice(2, 2, &[0.9, 0.2, -0.1, 0.7]), DMatrix::from_row_slice(2, 1, &[0.0, 1.0]))
    }

    #[test]
    fn a_random_input_is_informative_and_exciting_to_depth_n_plus_one() {
        let (a, b) = plant();
        let mut rng = crate::rng::Rng::new(7);
        let u = DMatrix::from_fn(1, 200, |_, _| rng.uniform() - 0.5);
        let info = assess(&record(&a, &b, &u), &u, 1, &[]).unwrap();
        assert_eq!((info.regressor_rank, info.regressor_rank_needed), (3, 3));
        assert_eq!((info.excitation_order, info.excitation_depth_tested), (3, 3));
        assert!(info.determined && info.warnings.is_empty(), "{:?}", info.warnings);
        assert_eq!(info.minimum_length, 2 + 1 + 1);
    }

    #[test]
    fn a_sine_is_exciting_of_order_two_only() {
        // A sinusoid satisfies u(k+2) = 2cos(ω) u(k+1) − u(k): H_3 has rank 2 (order 2).
        let (a, b) = plant();
        let u = DMatrix::from_fn(1, 200, |_, k| (0.7 * k as f64).sin());
        let info = assess(&record(&a, &b, &u), &u, 1, &[]).unwrap();
        assert_eq!(info.excitation_order, 2);
        assert!(info.warnings.iter().any(|w| w.contains("order only 2")), "{:?}", info.warnings);
    }

    #[test]
    fn a_zero_input_cannot_determine_the_answer_and_says_so() {
        let (a, b) = plant();
        let u = DMatrix::zeros(1, 50);
        let mut x = record(&a, &b, &u);
        x[(0, 0)] = 1.0; // an initial state, decaying
        for k in 0..50 {
            let next = &a * x.column(k);
            x.set_column(k + 1, &next);
        }
        let info = assess(&x, &u, 1, &["force".into()]).unwrap();
        assert!(info.regressor_rank < 3 && !info.determined);
        assert_eq!(info.excitation_order, 0);
        let text = info.warnings.join(" | ");
        assert!(text.contains("cannot determine") && text.contains("input force is constant"), "{text}");
    }

    #[test]
    fn a_short_window_is_reported_with_the_length_needed() {
        let (a, b) = plant();
        let u = DMatrix::from_fn(1, 3, |_, k| [1.0, -0.5, 0.25][k]);
        let info = assess(&record(&a, &b, &u), &u, 1, &[]).unwrap();
        assert!(!info.determined);
        let text = info.warnings.join(" | ");
        assert!(text.contains("too short") && text.contains("N = n + m + M = 4"), "{text}");
        assert!(text.contains("order n + 1 = 3"), "{text}");
    }
}
