//! Order statistics shared by the studies over seeds and the bootstrap.

use serde::{Deserialize, Serialize};

/// Linear-interpolation percentile (`q` in 0 … 1) of sorted values; NaN when empty.
pub fn percentile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let pos = q * (sorted.len() - 1) as f64;
    let lo = pos.floor() as usize;
    let hi = pos.ceil().min((sorted.len() - 1) as f64) as usize;
    let frac = pos - lo as f64;
    sorted[lo] * (1.0 - frac) + sorted[hi] * frac
}

/// Order statistics of one quantity over the runs that gave it (seeds of a study, bootstrap
/// resamples).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Quantiles {
    /// Values that contributed.
    pub n: usize,
    /// Smallest value.
    pub min: f64,
    /// 10th percentile.
    pub p10: f64,
    /// 25th percentile.
    pub p25: f64,
    /// Median.
    pub median: f64,
    /// 75th percentile.
    pub p75: f64,
    /// 90th percentile.
    pub p90: f64,
    /// Largest value.
    pub max: f64,
}

impl Quantiles {
    /// The seven values, smallest first: min, p10, p25, median, p75, p90, max.
    pub fn values(&self) -> [f64; 7] {
        [self.min, self.p10, self.p25, self.median, self.p75, self.p90, self.max]
    }

    /// The quantiles of the finite values of `values` (linear interpolation between order
    /// statistics); `None` when there are none.
    pub fn of(values: &mut Vec<f64>) -> Option<Quantiles> {
        values.retain(|x| x.is_finite());
        if values.is_empty() {
            return None;
        }
        values.sort_by(f64::total_cmp);
        let q = |p: f64| percentile(values, p);
        Some(Quantiles { n: values.len(), min: values[0], p10: q(0.1), p25: q(0.25), median: q(0.5), p75: q(0.75), p90: q(0.9), max: values[values.len() - 1] })
    }
}
