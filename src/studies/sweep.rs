//! The prefilter-order sweep: δλ(Ad) statistics of TLS with prefilter order M over many seeds
//! (Sec. 3 of \[SY17\] chooses M = 6; the sweep shows where the median is smallest).

use serde::Serialize;

use super::table2::{percentile, seeds_for};
use crate::config::Config;
use crate::error::{Error, Result};
use crate::solver::Method;

/// One line of `ddpp sweep`.
#[derive(Debug, Clone, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct SweepRow {
    /// Prefilter order M.
    pub prefilter_order: usize,
    /// Median, 10 % and 90 % of δλ(Ad1).
    pub dl_ad1: [f64; 3],
    /// Median, 10 % and 90 % of δλ(Ad2).
    pub dl_ad2: [f64; 3],
    /// Seeds whose solve failed.
    pub failures: usize,
}

/// δλ(Ad1), δλ(Ad2) statistics of TLS with prefilter order `from ..= to` on the default
/// (column (d)) configuration.
///
/// # Errors
/// Invalid range or configuration.
pub fn sweep(from: usize, to: usize, seeds: usize) -> Result<Vec<SweepRow>> {
    let base = Config::default();
    if from < 1 || to < from || to > base.experiment.window.length {
        return Err(Error::invalid(
            "--prefilter-order",
            format!("must be FROM..TO with 1 ≤ FROM ≤ TO ≤ {} (got {from}..{to})", base.experiment.window.length),
        ));
    }
    let mut lab = crate::experiment::Lab::new();
    let mut out = Vec::new();
    let mut per_m: Vec<(Vec<f64>, Vec<f64>, usize)> = vec![(Vec::new(), Vec::new(), 0); to - from + 1];
    for j in 0..seeds {
        for (idx, order) in (from..=to).enumerate() {
            let mut c = base.clone();
            c.experiment.seeds = seeds_for(j);
            c.solver.method = Method::Tls;
            c.solver.prefilter = crate::config::PrefilterConfig { enabled: true, order };
            let r = lab.run(&c)?;
            match (r.selected_metrics(0), r.selected_metrics(1)) {
                (Some(a), Some(b)) => {
                    per_m[idx].0.push(a.pole_error);
                    per_m[idx].1.push(b.pole_error);
                }
                _ => per_m[idx].2 += 1,
            }
        }
    }
    for (idx, (mut a, mut b, failures)) in per_m.into_iter().enumerate() {
        a.sort_by(f64::total_cmp);
        b.sort_by(f64::total_cmp);
        let stat = |v: &[f64]| [percentile(v, 0.5), percentile(v, 0.1), percentile(v, 0.9)];
        out.push(SweepRow { prefilter_order: from + idx, dl_ad1: stat(&a), dl_ad2: stat(&b), failures });
    }
    Ok(out)
}

