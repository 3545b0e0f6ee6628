//! The order-M moving-average prefilter of eqs. (31)–(35) of \[SY17\] and the eq. (46) check
//! that it does not remove the excitation.
//!
//! `Y = X Φ` with `Φ ∈ R^{N × (N−M+1)}` holding `1/M` in rows `j … j+M−1` of column `j`: each
//! output sample is the mean of `M` consecutive input samples.

use nalgebra::DMatrix;

/// Appends the order-`order` moving means of `x` (`x.len() − order + 1` values) to `out`.
///
/// Short windows (the usual M ≤ 32) are summed directly, which is exact to rounding; long ones
/// use a running sum, re-summed from scratch every 256 outputs so rounding cannot accumulate, to
/// keep the cost O(N) rather than O(N·M) for any M a user can type.
pub fn moving_mean_into(x: &[f64], order: usize, out: &mut Vec<f64>) {
    if order == 0 || order > x.len() {
        return;
    }
    let scale = 1.0 / order as f64;
    if order <= 32 {
        // Output j is `(((0 + x_j) + x_{j+1}) + …) · scale`, the additions in the order of
        // `x[j..j + order].iter().sum()` from the same zero, done one shifted slice at a time.
        let len = x.len() - order + 1;
        let base = out.len();
        let zero: f64 = std::iter::empty::<f64>().sum();
        out.resize(base + len, zero);
        let sums = &mut out[base..];
        for i in 0..order {
            for (o, v) in sums.iter_mut().zip(&x[i..i + len]) {
                *o += v;
            }
        }
        for o in sums.iter_mut() {
            *o *= scale;
        }
        return;
    }
    let mut sum = 0.0;
    for j in 0..=(x.len() - order) {
        if j % 256 == 0 {
            sum = x[j..j + order].iter().sum();
        } else {
            sum += x[j + order - 1] - x[j - 1];
        }
        out.push(sum * scale);
    }
}

/// Whether `order` is a prefilter order for a window of `transitions` N: `1 ≤ M ≤ N` (the
/// order-M moving average of eq. (33) needs M samples and leaves `N − M + 1`). Every check of a
/// prefilter order applies this rule.
pub fn order_fits(order: usize, transitions: usize) -> bool {
    (1..=transitions).contains(&order)
}

/// RMS ratio of the prefiltered to the raw exciting signal, `(‖VΦ‖_F/√(N−M+1)) / (‖V‖_F/√N)`:
/// the check of eq. (46) that the prefilter does not remove the excitation. `v` is `m × N`.
/// Returns 1 for `order = 1` and 0 for a zero signal.
pub fn excitation_ratio(v: &DMatrix<f64>, order: usize) -> f64 {
    let samples = v.ncols();
    if order == 1 || !order_fits(order, samples) {
        return if v.norm() > 0.0 { 1.0 } else { 0.0 };
    }
    let raw = v.norm() / (samples as f64).sqrt();
    if raw == 0.0 {
        return 0.0;
    }
    let rows = samples - order + 1;
    let filtered = moving_average(v, order); // eq. (46)
    (filtered.norm() / (rows as f64).sqrt()) / raw
}

/// Moving average of order `order` along the columns of a `channels × samples` signal,
/// `Y = X Φ` (eq. (33)): `samples − order + 1` output columns.
pub fn moving_average(x: &DMatrix<f64>, order: usize) -> DMatrix<f64> {
    let samples = x.ncols();
    if !order_fits(order, samples) {
        return DMatrix::zeros(x.nrows(), 0);
    }
    let rows = samples - order + 1;
    let mut data = Vec::with_capacity(rows * x.nrows());
    let mut channel = vec![0.0; samples];
    for i in 0..x.nrows() {
        for (t, c) in channel.iter_mut().enumerate() {
            *c = x[(i, t)];
        }
        moving_mean_into(&channel, order, &mut data);
    }
    // `data` is channel-major; the result is channels × rows.
    DMatrix::from_row_slice(x.nrows(), rows, &data)
}

/// The prefilter matrix Φ ∈ R^{N × (N−M+1)} of eq. (33): column j holds 1/M in rows
/// j … j+M−1.
pub fn prefilter_matrix(samples: usize, order: usize) -> DMatrix<f64> {
    let cols = samples + 1 - order;
    DMatrix::from_fn(samples, cols, |i, j| if i >= j && i < j + order { 1.0 / order as f64 } else { 0.0 })
}

#[cfg(test)]
mod tests {
    use super::*;
    #[cfg(target_arch = "wasm32")]
    use wasm_bindgen_test::wasm_bindgen_test as test;

    #[test]
    fn moving_average_has_unit_dc_gain_and_matches_the_dense_phi() {
        let x = DMatrix::from_fn(2, 30, |i, j| 3.0 + (i as f64) + (0.7 * j as f64).sin());
        let y = moving_average(&x, 5);
        let dense = &x * prefilter_matrix(30, 5);
        assert!((&y - &dense).norm() < 1e-13);
        let c = DMatrix::from_element(1, 12, 2.5);
        assert!(moving_average(&c, 4).iter().all(|v| (v - 2.5).abs() < 1e-15));
        // Long windows take the running-sum path; it must agree with the dense Φ too.
        let long = DMatrix::from_fn(2, 1500, |i, j| (i as f64) - 0.5 + (0.37 * j as f64).sin());
        let dense = &long * prefilter_matrix(1500, 100);
        assert!((moving_average(&long, 100) - dense).amax() < 1e-13);
        // Columns of Φ sum to one (DC gain 1).
        let phi = prefilter_matrix(12, 4);
        for j in 0..phi.ncols() {
            assert!((phi.column(j).sum() - 1.0).abs() < 1e-15);
        }
    }

    #[test]
    fn short_moving_means_equal_the_window_sums_bit_for_bit() {
        // Each window summed by `iter().sum()` and scaled, as the definition reads, on random
        // data of mixed magnitudes (seed 16): the values must agree to 0 ulp.
        let mut rng = crate::rng::Rng::new(16);
        for len in [1, 2, 7, 33, 250] {
            let x: Vec<f64> = (0..len).map(|i| rng.normal() * 10f64.powi((i % 7) as i32 - 3)).collect();
            for order in 1..=32.min(len) {
                let scale = 1.0 / order as f64;
                let expected: Vec<f64> = x.windows(order).map(|w| w.iter().sum::<f64>() * scale).collect();
                // The means are appended after what `out` already holds.
                let mut out = vec![5.0];
                moving_mean_into(&x, order, &mut out);
                assert_eq!(out[0].to_bits(), 5.0f64.to_bits());
                assert_eq!(out.len(), 1 + len - order + 1);
                for (j, (a, b)) in out[1..].iter().zip(&expected).enumerate() {
                    assert_eq!(a.to_bits(), b.to_bits(), "N = {len}, M = {order}, j = {j}: {a} vs {b}");
                }
            }
        }
        // Signed zeros as `sum` gives them (its starting zero decides the sign).
        let zeros = [-0.0, -0.0, -0.0];
        let mut out = Vec::new();
        moving_mean_into(&zeros, 2, &mut out);
        let expected = zeros.iter().take(2).sum::<f64>() * 0.5;
        assert!(out.iter().all(|v| v.to_bits() == expected.to_bits()));
    }

    #[test]
    fn excitation_ratio_flags_a_signal_the_prefilter_removes() {
        // Alternating ±1 has period 2: an order-2 moving average removes it exactly (eq. (46)).
        let v = DMatrix::from_fn(1, 100, |_, j| if j % 2 == 0 { 1.0 } else { -1.0 });
        assert!(excitation_ratio(&v, 2) < 1e-12);
        let dc = DMatrix::from_element(1, 100, 1.0);
        assert!((excitation_ratio(&dc, 7) - 1.0).abs() < 1e-12);
    }
}
