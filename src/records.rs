//! A record as the estimators see it: contiguous segments of states and inputs, the data rows
//! of eq. (15) of \[SY17\] after the prefilter, and their triangular factors by chunks.
//!
//! Row `j` of the data matrix of eq. (15) after the order-`M` moving average Φ of eq. (33) is
//! ```text
//! d(j) = [ mean x0(j+1 … j+M) ; mean x0(j … j+M−1) ; mean u0(j … j+M−1) ]ᵀ     (2n + m values)
//! ```
//! (the `X0P1Φ`, `X0P2Φ`, `U0Φ` columns). Every estimator of [`crate::solver`] needs only a
//! triangular factor `R` with `RᵀR = DᵀD`, so the rows can be cut into **chunks**, each reduced to
//! its own `R` once; any union of chunks — the training part of a cross-validation fold, a block
//! bootstrap resample — is then factorised from the stacked small factors (an orthogonal
//! reduction, as accurate as factorising the rows themselves) without touching the rows again.
//!
//! The instrumental-variable estimator needs `Σ z(j) d(j)ᵀ` instead, with instruments built from
//! the rows `j − δ` and `j − δ − 1` (`δ = M + lag`, see [`instrument_delay`]); each chunk keeps
//! that sum too (sums add over chunks).

use nalgebra::DMatrix;

use crate::error::{Error, Num, Result};
use crate::prefilter::{moving_mean_into, order_fits};

/// A record window checked once: states `x0` (n × (N+1), columns the samples `i … i+N`), inputs
/// `u0` (m × N), every value finite, and a prefilter order `1 ≤ M ≤ N` (eqs. (31)–(35); 1 = no
/// prefilter). The estimators, the informativity checks and the data rows take a window of this
/// type and do not check it again.
#[derive(Debug, Clone, Copy)]
pub struct RecordWindow<'a> {
    x0: &'a DMatrix<f64>,
    u0: &'a DMatrix<f64>,
    order: usize,
}

impl<'a> RecordWindow<'a> {
    /// Checks `x0`, `u0` and `order` as the type requires.
    ///
    /// # Errors
    /// [`Error::Invalid`] naming `x0` or `u0` for a mis-shaped or non-finite matrix, and
    /// `prefilterOrder` for an order outside `1 … N` (see [`check_prefilter_order`]).
    pub fn new(x0: &'a DMatrix<f64>, u0: &'a DMatrix<f64>, order: usize) -> Result<RecordWindow<'a>> {
        let (n, m) = (x0.nrows(), u0.nrows());
        if n == 0 || x0.ncols() < 2 {
            return Err(Error::invalid("x0", format!("must have at least one state and two samples (got {}×{})", n, x0.ncols())));
        }
        let samples = x0.ncols() - 1;
        if m == 0 || u0.ncols() != samples {
            return Err(Error::invalid("u0", format!("must be m×N with N = {samples} one fewer than the samples in x0 (got {}×{})", m, u0.ncols())));
        }
        check_finite(x0, "x0")?;
        check_finite(u0, "u0")?;
        check_prefilter_order("prefilterOrder", order, samples)?;
        Ok(RecordWindow { x0, u0, order })
    }

    /// The same data with prefilter order `order`.
    ///
    /// # Errors
    /// As [`check_prefilter_order`].
    pub fn with_order(&self, order: usize) -> Result<RecordWindow<'a>> {
        check_prefilter_order("prefilterOrder", order, self.transitions())?;
        Ok(RecordWindow { order, ..*self })
    }

    /// The same data without the prefilter (M = 1, which every window admits).
    pub fn unfiltered(&self) -> RecordWindow<'a> {
        RecordWindow { order: 1, ..*self }
    }

    /// States, n × (N+1).
    pub fn x0(&self) -> &'a DMatrix<f64> {
        self.x0
    }

    /// Inputs, m × N.
    pub fn u0(&self) -> &'a DMatrix<f64> {
        self.u0
    }

    /// Prefilter order M.
    pub fn order(&self) -> usize {
        self.order
    }

    /// States n.
    pub fn states(&self) -> usize {
        self.x0.nrows()
    }

    /// Inputs m.
    pub fn inputs(&self) -> usize {
        self.u0.nrows()
    }

    /// Transitions N.
    pub fn transitions(&self) -> usize {
        self.u0.ncols()
    }

    /// Data rows after the prefilter, `L = N − M + 1` (at least 1).
    pub fn rows(&self) -> usize {
        self.transitions() - self.order + 1
    }
}

/// Refuses a prefilter order that does not fit a window of `transitions` N ([`order_fits`]),
/// naming `field` and the bad value.
///
/// # Errors
/// [`Error::Invalid`] on `field`: `must be between 1 and N = … (got …)`.
pub fn check_prefilter_order(field: &str, order: usize, transitions: usize) -> Result<()> {
    if !order_fits(order, transitions) {
        return Err(Error::invalid(field, format!("must be between 1 and N = {transitions} (got {order})")));
    }
    Ok(())
}

/// Refuses a matrix with a non-finite entry, naming `field`, the value and its place.
///
/// # Errors
/// [`Error::Invalid`] on `field`.
pub fn check_finite(a: &DMatrix<f64>, field: &str) -> Result<()> {
    if let Some(pos) = a.as_slice().iter().position(|x| !x.is_finite()) {
        let (r, c) = (pos % a.nrows(), pos / a.nrows());
        return Err(Error::invalid(field, format!("has a non-finite value ({}) at row {r}, column {c}", Num(a[(r, c)]))));
    }
    Ok(())
}

/// One contiguous stretch of a record: states `x0` (n × (N+1)) and inputs `u0` (m × N).
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// States, one column per sample.
    pub x0: DMatrix<f64>,
    /// Inputs, one column per transition.
    pub u0: DMatrix<f64>,
    /// Index of `x0`'s first sample in the window the segment was cut from.
    pub first: usize,
}

impl Segment {
    /// A segment of the whole of `x0` (n × (N+1)), `u0` (m × N), starting at sample `first`.
    pub fn new(x0: DMatrix<f64>, u0: DMatrix<f64>, first: usize) -> Segment {
        Segment { x0, u0, first }
    }

    /// Transitions N.
    pub fn transitions(&self) -> usize {
        self.u0.ncols()
    }

    /// The transitions `a … b − 1` (samples `a … b`), `a < b ≤ N`; clamped to the segment.
    pub fn slice(&self, a: usize, b: usize) -> Segment {
        let b = b.min(self.transitions());
        let a = a.min(b);
        Segment { x0: self.x0.columns(a, b - a + 1).into_owned(), u0: self.u0.columns(a, b - a).into_owned(), first: self.first + a }
    }
}

/// Delay `δ = M + lag` of the instruments of row `j` (rows `j − δ` and `j − δ − 1`).
///
/// With white measurement noise the noise in row `j` spans samples `j … j + M` and that in the
/// instruments' rows ends at sample `j − δ + M − 1`, so `δ ≥ M` makes them uncorrelated; `lag`
/// more samples cover noise that stays correlated over `lag` samples (velocities by backward
/// difference: 1).
pub fn instrument_delay(order: usize, lag: usize) -> usize {
    order + lag
}

/// Default `lag` of [`instrument_delay`]: noise correlated over one sample (backward differences).
pub const DEFAULT_INSTRUMENT_LAG: usize = 1;

/// The prefiltered data rows of one segment (see the module doc), `L × (2n + m)` with
/// `L = N − M + 1`.
#[derive(Debug, Clone)]
pub struct RowData {
    d: DMatrix<f64>,
    n: usize,
    m: usize,
    order: usize,
    delay: usize,
}

/// The triangular factor of some rows and their instrumental sums.
#[derive(Debug, Clone, PartialEq)]
pub struct Chunk {
    /// `R` with `RᵀR = DᵀD` over the chunk's rows (at most 2n + m rows).
    pub r: DMatrix<f64>,
    /// Data rows behind it.
    pub rows: usize,
    /// `Σ z(j) d(j)ᵀ` over the rows that have instruments, `2(n + m) × (2n + m)`; `None` when
    /// not computed.
    pub iv: Option<DMatrix<f64>>,
    /// Rows behind `iv`.
    pub iv_rows: usize,
}

impl RowData {
    /// The rows of `segment` for prefilter order `order` (≥ 1), with instruments delayed by
    /// [`instrument_delay`]`(order, lag)`.
    ///
    /// # Errors
    /// As [`RecordWindow::new`].
    pub fn new(segment: &Segment, order: usize, lag: usize) -> Result<RowData> {
        Self::from_data(&segment.x0, &segment.u0, order, lag)
    }

    /// [`RowData::new`] for the states `x0` (n × (N+1)) and inputs `u0` (m × N) of one segment.
    ///
    /// # Errors
    /// As [`RecordWindow::new`].
    pub fn from_data(x0: &DMatrix<f64>, u0: &DMatrix<f64>, order: usize, lag: usize) -> Result<RowData> {
        Ok(Self::from_window(&RecordWindow::new(x0, u0, order)?, lag))
    }

    /// The rows of a checked window at its prefilter order, with instruments delayed by
    /// [`instrument_delay`]`(order, lag)`.
    pub fn from_window(window: &RecordWindow, lag: usize) -> RowData {
        let (x0, u0, order) = (window.x0(), window.u0(), window.order());
        let n = window.states();
        let m = window.inputs();
        let samples = window.transitions();
        let rows = samples - order + 1;
        let p = 2 * n + m;
        // Column-major: column c of D is the moving mean of one data channel (eq. (33)).
        let mut buf = Vec::with_capacity(rows * p);
        let mut raw = vec![0.0; samples];
        for c in 0..p {
            for (t, r) in raw.iter_mut().enumerate() {
                *r = if c < n {
                    x0[(c, t + 1)] // X0P1
                } else if c < 2 * n {
                    x0[(c - n, t)] // X0P2
                } else {
                    u0[(c - 2 * n, t)] // U0
                };
            }
            moving_mean_into(&raw, order, &mut buf);
        }
        RowData { d: DMatrix::from_vec(rows, p, buf), n, m, order, delay: instrument_delay(order, lag) }
    }

    /// Number of rows L.
    pub fn rows(&self) -> usize {
        self.d.nrows()
    }

    /// The rows themselves, `L × (2n + m)`.
    pub fn matrix(&self) -> &DMatrix<f64> {
        &self.d
    }

    /// Prefilter order M.
    pub fn order(&self) -> usize {
        self.order
    }

    /// Rows `start..end` (`start < end ≤ L`) as a matrix of their own, copied a column slice at
    /// a time (all of them: the matrix itself).
    fn copy_rows(&self, start: usize, end: usize) -> DMatrix<f64> {
        let l = self.d.nrows();
        if start == 0 && end == l {
            return self.d.clone();
        }
        let mut out = Vec::with_capacity((end - start) * self.d.ncols());
        for column in self.d.as_slice().chunks_exact(l.max(1)) {
            out.extend_from_slice(&column[start..end]);
        }
        DMatrix::from_vec(end - start, self.d.ncols(), out)
    }

    /// The factor of rows `range` (clamped to the data); `iv_floor`: the first row an
    /// instrument may come from (`None`: no instrumental sums).
    pub fn chunk(&self, range: std::ops::Range<usize>, iv_floor: Option<usize>) -> Chunk {
        let end = range.end.min(self.rows());
        let start = range.start.min(end);
        let p = self.d.ncols();
        let r = if end > start { self.copy_rows(start, end).qr().r() } else { DMatrix::zeros(0, p) };
        let (iv, iv_rows) = match iv_floor {
            None => (None, 0),
            Some(floor) => {
                let (n, m) = (self.n, self.m);
                let q = 2 * (n + m);
                let mut acc = DMatrix::zeros(q, p);
                let mut used = 0;
                let first = start.max(floor + self.delay + 1);
                let mut z = vec![0.0; q];
                for j in first..end {
                    // z(j): the X0P2Φ and U0Φ parts of rows j − δ and j − δ − 1.
                    for (i, zi) in z.iter_mut().enumerate() {
                        let (row, col) = if i < n + m { (j - self.delay, n + i) } else { (j - self.delay - 1, n + i - (n + m)) };
                        *zi = self.d[(row, col)];
                    }
                    for c in 0..p {
                        let dc = self.d[(j, c)];
                        for (i, zi) in z.iter().enumerate() {
                            acc[(i, c)] += zi * dc;
                        }
                    }
                    used += 1;
                }
                (Some(acc), used)
            }
        };
        Chunk { r, rows: end - start, iv, iv_rows }
    }
}

/// One factor of the union of `chunks`: the stacked factors reduced by one more QR, the
/// instrumental sums added.
pub fn combine<'a>(chunks: impl IntoIterator<Item = &'a Chunk>, p: usize) -> Chunk {
    let chunks: Vec<&Chunk> = chunks.into_iter().collect();
    let total: usize = chunks.iter().map(|c| c.r.nrows()).sum();
    let mut stacked = DMatrix::zeros(total, p);
    let mut at = 0;
    let mut rows = 0;
    let mut iv: Option<DMatrix<f64>> = None;
    let mut iv_rows = 0;
    for c in &chunks {
        stacked.view_mut((at, 0), (c.r.nrows(), p)).copy_from(&c.r);
        at += c.r.nrows();
        rows += c.rows;
        if let Some(z) = &c.iv {
            match &mut iv {
                Some(acc) => *acc += z,
                None => iv = Some(z.clone()),
            }
            iv_rows += c.iv_rows;
        }
    }
    let r = if total > 0 { stacked.qr().r() } else { DMatrix::zeros(0, p) };
    Chunk { r, rows, iv, iv_rows }
}

/// How a validation part is cut from a window.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Part {
    /// The first part of the window.
    First,
    /// The last part (the default).
    #[default]
    Last,
}

/// Splits `segment` into a training and a validation segment: the validation part holds
/// `fraction` of the transitions at the `part` end; one sample between them belongs to
/// neither, so no measurement is shared.
///
/// # Errors
/// [`Error::Invalid`] on `field` for a fraction outside (0, 1) or parts too short to hold
/// `min_train` and `min_valid` transitions.
pub fn holdout(segment: &Segment, fraction: f64, part: Part, min_train: usize, min_valid: usize, field: &str) -> Result<(Segment, Segment)> {
    if !(fraction.is_finite() && fraction > 0.0 && fraction < 1.0) {
        return Err(Error::invalid(field, format!("must be a fraction between 0 and 1, e.g. 0.3 (got {})", crate::error::Num(fraction))));
    }
    let total = segment.transitions();
    let valid = ((total as f64) * fraction).round() as usize;
    let train = total.saturating_sub(valid + 1);
    if valid < min_valid || train < min_train {
        return Err(Error::invalid(
            field,
            format!(
                "{} leaves {train} transitions to fit and {valid} to validate (of N = {total}); at least {min_train} and {min_valid} are needed: choose another fraction or a longer window",
                crate::error::Num(fraction)
            ),
        ));
    }
    Ok(match part {
        Part::Last => (segment.slice(0, train), segment.slice(train + 1, total)),
        Part::First => (segment.slice(valid + 1, total), segment.slice(0, valid)),
    })
}

/// The transitions `[a_f, b_f)` of `folds` contiguous folds of `transitions` (sizes differ by at
/// most one).
pub fn fold_bounds(transitions: usize, folds: usize) -> Vec<(usize, usize)> {
    let folds = folds.max(1);
    (0..folds).map(|f| (f * transitions / folds, (f + 1) * transitions / folds)).collect()
}

/// The rows of order-`order` data that use only samples strictly inside fold `(a, b)` (one
/// sample of margin at each end, so a fold's training rows never share a measurement with its
/// validation samples `a … b`).
pub fn fold_rows(a: usize, b: usize, order: usize, total_rows: usize) -> std::ops::Range<usize> {
    // Row j uses samples j … j + M.
    let first = if a == 0 { 0 } else { a + 1 };
    let last_sample = b.saturating_sub(1);
    let end = (last_sample + 1).saturating_sub(order).min(total_rows);
    first.min(end)..end
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    fn data(n: usize, m: usize, samples: usize, seed: u64) -> Segment {
        let mut rng = crate::rng::Rng::new(seed);
        let x0 = DMatrix::from_fn(n, samples + 1, |_, _| rng.normal());
        let u0 = DMatrix::from_fn(m, samples, |_, _| rng.normal());
        Segment::new(x0, u0, 0)
    }

    #[test]
    fn a_record_window_refuses_each_bad_part_naming_its_field_and_value() {
        let seg = data(2, 1, 10, 5);
        let err = |x0: &DMatrix<f64>, u0: &DMatrix<f64>, order: usize| RecordWindow::new(x0, u0, order).unwrap_err();
        let invalid = |e: Error| match e {
            Error::Invalid { field, message } => (field, message),
            other => panic!("not an input error: {other}"),
        };
        // The order: 1 ≤ M ≤ N = 10, the bad value named.
        assert_eq!(invalid(err(&seg.x0, &seg.u0, 0)), ("prefilterOrder".into(), "must be between 1 and N = 10 (got 0)".into()));
        assert_eq!(invalid(err(&seg.x0, &seg.u0, 11)), ("prefilterOrder".into(), "must be between 1 and N = 10 (got 11)".into()));
        // Shapes: no state or a single sample; inputs not one sample shorter, or none.
        assert_eq!(invalid(err(&DMatrix::zeros(0, 11), &seg.u0, 1)).0, "x0");
        assert_eq!(invalid(err(&DMatrix::zeros(2, 1), &DMatrix::zeros(1, 0), 1)).0, "x0");
        let (field, message) = invalid(err(&seg.x0, &DMatrix::zeros(1, 9), 1));
        assert!(field == "u0" && message.contains("N = 10") && message.contains("1×9"), "{message}");
        assert_eq!(invalid(err(&seg.x0, &DMatrix::zeros(0, 10), 1)).0, "u0");
        // Values: a non-finite entry, with its place.
        let mut bad = seg.u0.clone();
        bad[(0, 4)] = f64::INFINITY;
        let (field, message) = invalid(err(&seg.x0, &bad, 1));
        assert!(field == "u0" && message.contains("inf") && message.contains("row 0, column 4"), "{message}");
        // An accepted window knows its sizes; another order is checked against the same N.
        let w = RecordWindow::new(&seg.x0, &seg.u0, 4).unwrap();
        assert_eq!((w.states(), w.inputs(), w.transitions(), w.order(), w.rows()), (2, 1, 10, 4, 7));
        assert_eq!(w.unfiltered().rows(), 10);
        assert_eq!(w.with_order(10).unwrap().rows(), 1);
        assert_eq!(invalid(w.with_order(11).unwrap_err()).0, "prefilterOrder");
        // The same rule names another field where the order is a configuration's.
        assert!(check_prefilter_order("solver.prefilter.order", 0, 400).unwrap_err().to_string().starts_with("solver.prefilter.order must be between 1 and N = 400 (got 0)"));
        assert!(check_prefilter_order("solver.prefilter.order", 400, 400).is_ok());
    }

    #[test]
    fn the_union_of_chunks_has_the_gram_matrix_of_all_the_rows() {
        let seg = data(3, 2, 120, 4);
        let rows = RowData::new(&seg, 4, 1).unwrap();
        let whole = rows.matrix();
        let parts = [rows.chunk(0..40, None), rows.chunk(40..41, None), rows.chunk(41..rows.rows(), None)];
        let r = combine(parts.iter(), whole.ncols()).r;
        let gram = whole.transpose() * whole;
        let err = (r.transpose() * &r - &gram).norm() / gram.norm();
        assert!(err < 1e-13, "{err}");
    }

    #[test]
    fn a_chunk_factors_exactly_the_rows_of_its_range() {
        let seg = data(3, 2, 60, 5);
        let rows = RowData::new(&seg, 3, 1).unwrap();
        let whole = rows.matrix();
        let l = rows.rows();
        for (start, end) in [(0, l), (0, 20), (17, 18), (20, l), (5, 41)] {
            // The factor of the rows copied out of the matrix, bit for bit.
            let expected = whole.rows(start, end - start).into_owned().qr().r();
            assert_eq!(rows.chunk(start..end, None).r, expected, "rows {start}..{end}");
        }
        // A range past the end is clamped; an empty one has no rows.
        assert_eq!(rows.chunk(30..l + 9, None).r, whole.rows(30, l - 30).into_owned().qr().r());
        assert_eq!(rows.chunk(l..l + 3, None).r.nrows(), 0);
    }

    #[test]
    fn row_j_holds_the_moving_means_of_eq_33() {
        let seg = data(2, 1, 30, 9);
        let m = 3;
        let rows = RowData::new(&seg, m, 1).unwrap();
        assert_eq!(rows.rows(), 30 - m + 1);
        let j = 7;
        let mean = |f: &dyn Fn(usize) -> f64| (0..m).map(f).sum::<f64>() / m as f64;
        let d = rows.matrix();
        assert!((d[(j, 0)] - mean(&|i| seg.x0[(0, j + 1 + i)])).abs() < 1e-15);
        assert!((d[(j, 3)] - mean(&|i| seg.x0[(1, j + i)])).abs() < 1e-15);
        assert!((d[(j, 4)] - mean(&|i| seg.u0[(0, j + i)])).abs() < 1e-15);
    }

    #[test]
    fn instrumental_sums_pair_each_row_with_rows_delta_and_delta_plus_one_earlier() {
        let seg = data(2, 1, 50, 2);
        let (order, lag) = (2, 1);
        let rows = RowData::new(&seg, order, lag).unwrap();
        let d = rows.matrix();
        let delta = instrument_delay(order, lag);
        let chunk = rows.chunk(10..30, Some(0));
        let mut expect = DMatrix::zeros(6, 5);
        for j in 10..30 {
            let z: Vec<f64> = [d[(j - delta, 2)], d[(j - delta, 3)], d[(j - delta, 4)], d[(j - delta - 1, 2)], d[(j - delta - 1, 3)], d[(j - delta - 1, 4)]].to_vec();
            for (i, zi) in z.iter().enumerate() {
                for c in 0..5 {
                    expect[(i, c)] += zi * d[(j, c)];
                }
            }
        }
        assert_eq!(chunk.iv_rows, 20);
        assert!((chunk.iv.unwrap() - expect).norm() < 1e-12);
        // A floor keeps the instruments inside the chunk: the first row with instruments is floor + δ + 1.
        let floored = rows.chunk(8..30, Some(8));
        assert_eq!(floored.iv_rows, 30 - (8 + delta + 1));
    }

    #[test]
    fn a_holdout_shares_no_sample_between_its_parts() {
        let seg = data(2, 1, 100, 3);
        let (train, valid) = holdout(&seg, 0.3, Part::Last, 10, 10, "holdout").unwrap();
        assert_eq!(valid.transitions(), 30);
        assert_eq!(train.transitions(), 69);
        assert_eq!(train.first, 0);
        assert_eq!(valid.first, 70);
        assert_eq!(train.x0.column(69), seg.x0.column(69));
        assert_eq!(valid.x0.column(0), seg.x0.column(70));
        let (train, valid) = holdout(&seg, 0.3, Part::First, 10, 10, "holdout").unwrap();
        assert_eq!((valid.first, valid.transitions(), train.first, train.transitions()), (0, 30, 31, 69));
        assert!(holdout(&seg, 1.0, Part::Last, 10, 10, "holdout").unwrap_err().to_string().starts_with("holdout must be a fraction"));
        assert!(holdout(&seg, 0.05, Part::Last, 10, 10, "holdout").unwrap_err().to_string().contains("5 to validate"));
    }

    #[test]
    fn fold_rows_keep_a_margin_and_use_only_the_folds_samples() {
        let bounds = fold_bounds(100, 4);
        assert_eq!(bounds, vec![(0, 25), (25, 50), (50, 75), (75, 100)]);
        let order = 3;
        let total = 100 - order + 1;
        for (a, b) in bounds {
            let r = fold_rows(a, b, order, total);
            // Row j uses samples j … j + M: all strictly inside (a, b) but for the record's ends.
            assert!(r.start == 0 || r.start > a);
            assert!(r.end == 0 || r.end - 1 + order < b, "{a} {b} {r:?}");
        }
    }
}
