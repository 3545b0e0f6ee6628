//! `ddpp compare` (src/studies/compare.rs): its quantiles are those of a plain serial loop over
//! the same seeds through the pipeline, whatever the number of threads. Native only (threads).
#![cfg(not(target_arch = "wasm32"))]

use ddpp::solver::Method;
use ddpp::studies::{compare, Quantiles, Vary};

#[test]
fn compare_medians_equal_a_serial_loop_through_the_pipeline() {
    let config = ddpp::preset("d").unwrap().config;
    let seeds = 5;
    let result = compare(&config, seeds, Vary::Both, Some(2)).unwrap();
    for (method, pf) in [(Method::Bcls, false), (Method::Wtls, true), (Method::Mixed, false), (Method::Tls, true), (Method::TwoStep, false)] {
        // The pipeline's selected solve with this method and prefilter, seed by seed.
        let mut c = config.clone();
        c.solver.method = method;
        c.solver.prefilter.enabled = pf;
        let label = if pf { format!("{}+PF", method.label()) } else { method.label().to_string() };
        let summary = result.solves.iter().find(|s| s.label == label).unwrap();
        for sub in 0..2 {
            for k in 0..5 {
                let mut values: Vec<f64> = (0..seeds)
                    .map(|j| {
                        let mut cj = c.clone();
                        cj.experiment.seeds = ddpp::studies::seeds_of(config.experiment.seeds, Vary::Both, j);
                        let m = ddpp::run(&cj).unwrap().selected_metrics(sub).unwrap();
                        [m.pole_error, m.a_error, m.b_error, m.model_pole_error, m.impulse_error][k]
                    })
                    .collect();
                let want = Quantiles::of(&mut values).unwrap();
                let got = summary.subsystems[sub].metrics[k].unwrap();
                for (g, w) in [(got.median, want.median), (got.p10, want.p10), (got.p90, want.p90)] {
                    assert!((g - w).abs() <= 1e-12 * w.abs(), "{label} sub{} metric {k}: {g} vs {w}", sub + 1);
                }
            }
        }
    }
    // One thread gives the same numbers.
    assert_eq!(compare(&config, seeds, Vary::Both, Some(1)).unwrap(), result);
}
