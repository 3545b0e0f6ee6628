//! Studies over many seeds: the Monte Carlo statistics equal a serial loop of plain runs, do not
//! depend on the number of threads, and vary the seed they are asked to; the sweeps mark the
//! best prefilter order and the current setting. Native (threads) and wasm32 (serial).

#[cfg(target_arch = "wasm32")]
use wasm_bindgen_test::wasm_bindgen_test as test;

use ddpp::studies::{montecarlo, seeds_of, sweep_noise, sweep_prefilter, Quantiles, Vary};
use ddpp::Config;

fn median(mut v: Vec<f64>) -> f64 {
    Quantiles::of(&mut v).unwrap().median
}

#[test]
fn monte_carlo_medians_equal_a_serial_loop_of_plain_runs() {
    let c = Config::default();
    let k = 12;
    for vary in [Vary::Noise, Vary::Excitation, Vary::Both] {
        let mc = montecarlo(&c, k, vary, Some(2)).unwrap();
        assert_eq!(mc.seeds, k);
        // The same seeds, one plain run each.
        let runs: Vec<_> = (0..k)
            .map(|j| {
                let mut cj = c.clone();
                cj.experiment.seeds = seeds_of(c.experiment.seeds, vary, j);
                ddpp::run(&cj).unwrap()
            })
            .collect();
        for s in &mc.solves {
            for sub in 0..2 {
                let values: Vec<f64> = runs.iter().filter_map(|r| r.subsystems[sub].solve(s.id)?.outcome.as_ref().map(|o| o.metrics.pole_error)).collect();
                let q = s.subsystems[sub].metrics[0].unwrap();
                assert_eq!(q.n, values.len());
                assert!((q.median - median(values)).abs() <= 1e-15 * q.median.abs(), "{vary:?} {} sub{sub}", s.label);
            }
        }
        // The achieved poles of the first run are the first points of each cloud.
        let first = &runs[0].subsystems[0].solves[2].outcome.as_ref().unwrap().closed_loop_poles;
        let cloud = &mc.solves[2].subsystems[0].cloud;
        assert_eq!(&cloud[..first.len()], &first[..]);
    }
}

#[test]
fn the_numbers_do_not_depend_on_the_number_of_threads() {
    let c = ddpp::preset("e").unwrap().config;
    let a = montecarlo(&c, 9, Vary::Both, Some(1)).unwrap();
    let b = montecarlo(&c, 9, Vary::Both, Some(3)).unwrap();
    assert_eq!(a, b);
}

#[test]
fn seeds_vary_as_asked_and_noise_only_runs_reuse_the_simulation() {
    let base = ddpp::config::Seeds { excitation: 7, noise: 9 };
    assert_eq!(seeds_of(base, Vary::Noise, 3), ddpp::config::Seeds { excitation: 7, noise: 3 });
    assert_eq!(seeds_of(base, Vary::Excitation, 3), ddpp::config::Seeds { excitation: 3, noise: 9 });
    assert_eq!(seeds_of(base, Vary::Both, 3), ddpp::config::Seeds { excitation: 3, noise: 3 });
    let c = Config::default();
    let mut lab = ddpp::Lab::new();
    let mut o = ddpp::studies::Outcomes::new(&c.validate().unwrap());
    for j in 0..5 {
        o.record(&mut lab, &c, seeds_of(c.experiment.seeds, Vary::Noise, j), j);
    }
    assert_eq!(lab.simulations, 1, "a noise-only Monte Carlo re-simulated");
}

#[test]
fn the_prefilter_sweep_marks_the_order_with_the_smallest_median_and_the_current_one() {
    let c = Config::default();
    let r = sweep_prefilter(&c, 1, 8, 6, None).unwrap();
    assert_eq!(r.points.len(), 8);
    assert!((r.current - 6.0).abs() < 1e-12);
    let medians: Vec<f64> = r.curve("TLS+PF", 0, 0).iter().map(|q| q.unwrap().median).collect();
    let best = r.best.unwrap();
    let min = medians.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!((medians[best as usize - 1] - min).abs() < 1e-15);
    // At M = 1 the TLS+PF curve is TLS (no prefilter) and LS is the same at every order.
    let tls = r.curve("TLS", 0, 0);
    assert!((tls[0].unwrap().median - medians[0]).abs() < 1e-15);
    let ls: Vec<f64> = r.curve("LS", 0, 0).iter().map(|q| q.unwrap().median).collect();
    assert!(ls.iter().all(|x| (x - ls[0]).abs() < 1e-15));
    // The same seeds as Table 2's: the M = 6 point equals the (d) column's median.
    let t = ddpp::studies::table2(6, ddpp::config::TargetKind::Canonical, None).unwrap();
    let d = t.rows.iter().find(|row| row.column == "d" && row.metric == "dlAd1").unwrap();
    assert!((d.median - medians[5]).abs() < 1e-15, "{} vs {}", d.median, medians[5]);
}

#[test]
fn the_noise_sweep_is_logarithmic_and_errors_grow_with_the_noise() {
    let c = Config::default();
    let r = sweep_noise(&c, 0.1, 10.0, 5, 8, None).unwrap();
    let values: Vec<f64> = r.points.iter().map(|p| p.value).collect();
    for (v, want) in values.iter().zip([0.1, 0.316227766, 1.0, 3.16227766, 10.0]) {
        assert!((v - want).abs() < 1e-8, "{values:?}");
    }
    let ls: Vec<f64> = r.curve("LS", 0, 0).iter().map(|q| q.unwrap().median).collect();
    assert!(ls.windows(2).all(|w| w[1] > w[0]), "LS δλ(Ad1) does not grow with the noise: {ls:?}");
    assert!(sweep_noise(&c, 0.0, 1.0, 3, 2, None).unwrap_err().to_string().starts_with("sweep.noiseScale"));
}

#[test]
fn the_noise_sweep_states_the_order_its_prefilter_curves_ran_at_even_with_the_prefilter_off() {
    // The +PF curves of a noise sweep use the configured order M; with the selected solve's
    // prefilter off, "at M = 1" would misstate them.
    let mut c = Config::default();
    c.solver.prefilter.enabled = false;
    c.solver.prefilter.order = 4;
    let r = sweep_noise(&c, 0.5, 2.0, 2, 2, None).unwrap();
    assert_eq!(r.at, 4.0);
    // and the +PF curve is TLS after the order-4 prefilter: the same medians as a run at M = 4
    let mut on = c.clone();
    on.solver.prefilter.enabled = true;
    let with = sweep_noise(&on, 0.5, 2.0, 2, 2, None).unwrap();
    assert_eq!(r.curve("TLS+PF", 0, 0), with.curve("TLS+PF", 0, 0));
}

#[test]
fn a_selected_estimator_beyond_the_paper_gets_its_own_sweep_curve() {
    let mut c = Config::default();
    c.solver.method = ddpp::solver::Method::Bcls;
    let r = sweep_prefilter(&c, 5, 7, 4, None).unwrap();
    assert_eq!(r.labels(), vec!["LS", "TLS", "TLS+PF", "2-step", "2-step+PF", "BC-LS+PF"]);
    // At M = 6 the curve is the configuration's own selected solve: a Monte Carlo of the same
    // seeds (the sweeps vary both seeds) gives the same median.
    let mc = montecarlo(&c, 4, Vary::Both, None).unwrap();
    let s = mc.solves.iter().find(|s| s.label == "BC-LS+PF").expect("the selected solve in the Monte Carlo");
    let at6 = r.curve("BC-LS+PF", 0, 0)[1].unwrap().median;
    assert!((at6 - s.subsystems[0].metrics[0].unwrap().median).abs() <= 1e-15 * at6, "{at6}");
    // without the prefilter, the noise sweep's curve is plain BC-LS
    c.solver.prefilter.enabled = false;
    let n = sweep_noise(&c, 0.5, 2.0, 3, 3, None).unwrap();
    assert_eq!(n.labels().last(), Some(&"BC-LS"));
}

#[test]
fn the_paper_marks_only_the_papers_setting() {
    for id in ["b", "c", "d"] {
        assert!(ddpp::studies::is_paper_setting(&ddpp::preset(id).unwrap().config), "preset {id}");
    }
    let mut c = Config::default();
    c.experiment.seeds.noise = 12345;
    c.solver.method = ddpp::solver::Method::Wtls;
    assert!(ddpp::studies::is_paper_setting(&c), "seeds and method are free");
    for id in ["a", "e"] {
        assert!(!ddpp::studies::is_paper_setting(&ddpp::preset(id).unwrap().config), "preset {id} is noiseless or chirp-excited");
    }
    let mut doubled = Config::default();
    doubled.experiment.noise_scale = 2.0;
    assert!(!ddpp::studies::is_paper_setting(&doubled));
    let mut m = Config::default();
    m.solver.prefilter.order = 8;
    assert!(!ddpp::studies::is_paper_setting(&m), "TLS+PF at M = 8 is not column (d)");
}

#[test]
fn table2_equals_a_plain_loop_of_full_runs_over_its_columns() {
    // table2 runs lean labs in its own column order, with the chirp's trajectory cached across
    // seeds; every cell must be what plain runs of the presets give.
    let seeds = 4;
    let t = ddpp::studies::table2(seeds, ddpp::config::TargetKind::Canonical, None).unwrap();
    let presets = ddpp::config::presets();
    for (col, p) in presets.iter().enumerate() {
        let mut per_metric: Vec<Vec<f64>> = vec![Vec::new(); 10];
        for j in 0..seeds {
            let mut c = p.config.clone();
            c.experiment.seeds = ddpp::studies::seeds_for(j);
            let r = ddpp::run(&c).unwrap();
            let (s1, s2) = (&r.subsystems[0], &r.subsystems[1]);
            let row = if col == 0 {
                ddpp::studies::metric_values(&s1.initial, &s2.initial)
            } else {
                let (a, b) = (r.selected_metrics(0).unwrap(), r.selected_metrics(1).unwrap());
                let (x, y) = (ddpp::studies::metric_values(&a, &a), ddpp::studies::metric_values(&b, &b));
                std::array::from_fn(|k| if k < 5 { x[k] } else { y[k] })
            };
            for (k, v) in row.iter().enumerate() {
                per_metric[k].push(*v);
            }
        }
        for (k, metric) in ddpp::studies::METRICS.iter().enumerate() {
            let v = &mut per_metric[k];
            v.sort_by(f64::total_cmp);
            let cell = t.rows.iter().find(|r| r.column == ddpp::config::COLUMNS[col] && r.metric == *metric).unwrap();
            assert_eq!(cell.median, ddpp::studies::percentile(v, 0.5), "{} {metric}", p.id);
            assert_eq!(cell.p10, ddpp::studies::percentile(v, 0.1), "{} {metric}", p.id);
            assert_eq!(cell.p90, ddpp::studies::percentile(v, 0.9), "{} {metric}", p.id);
        }
    }
}

#[test]
fn a_tally_taken_in_chunks_equals_the_whole_record_and_keeps_only_the_clouds_poles() {
    use ddpp::studies::{run_seeds, summarize, Tally};
    // Preset (e) has seeds whose gain is unstable: the counts must survive dropping the poles.
    let c = ddpp::config::preset("e").unwrap().config;
    let whole = run_seeds(&c, Vary::Both, 0..6).unwrap();
    let want = summarize(&whole);
    assert!(want.iter().flat_map(|s| &s.subsystems).any(|x| x.unstable > 0), "no unstable seed to count");
    // In chunks of 1, 2 and 3 seeds, keeping every seed's poles: the same summary to the bit.
    let mut all = Tally::empty(&whole, ddpp::studies::CLOUD_SEEDS);
    for r in [0..1, 1..3, 3..6] {
        all.add(&run_seeds(&c, Vary::Both, r).unwrap()).unwrap();
    }
    assert_eq!(all.seeds(), 6);
    assert_eq!(all.summaries(), want);
    // Keeping the poles of 2 seeds only: the same quantiles and unstable counts, the cloud of
    // the first 2 seeds.
    let mut lean = Tally::empty(&whole, 2);
    lean.add(&whole).unwrap();
    let first_two = summarize(&run_seeds(&c, Vary::Both, 0..2).unwrap());
    for ((l, w), f) in lean.summaries().iter().zip(&want).zip(&first_two) {
        for ((ls, ws), fs) in l.subsystems.iter().zip(&w.subsystems).zip(&f.subsystems) {
            assert_eq!((&ls.metrics, ls.failures, ls.unstable), (&ws.metrics, ws.failures, ws.unstable));
            assert_eq!(ls.cloud, fs.cloud);
        }
    }
    // A record of other solves is refused.
    let mut other = run_seeds(&Config::default(), Vary::Noise, 0..1).unwrap();
    other.solves.reverse();
    assert!(lean.add(&other).is_err());
}

#[test]
fn a_tally_of_600_hand_built_seeds_across_its_block_edges_has_the_quantiles_the_values_give() {
    use ddpp::studies::{run_seeds, Tally, Vary};
    // The shape (solves, labels, pole counts) of a real record; the numbers are built here so
    // that every quantile is known in closed form. For each column c, row r holds
    // (37 r + 11 c) mod 600 + 1000 c: over 600 rows a permutation of 0 … 599 (37 and 600 are
    // coprime) shifted by 1000 c, so min 1000 c, max 1000 c + 599 and the percentile q at
    // 1000 c + q·599 exactly; a column mixed up with another shows as a shift of 1000.
    let shape = run_seeds(&Config::default(), Vary::Noise, 0..1).unwrap();
    let (n, pc) = (shape.solves.len(), shape.pole_counts);
    let width = shape.record_width();
    let rows = 600usize;
    let metric_col = |solve: usize, sub: usize, k: usize| solve * 10 + sub * 5 + k;
    let pole_col = |solve: usize, sub: usize, p: usize| 10 * n + solve * 2 * (pc[0] + pc[1]) + if sub == 0 { 0 } else { 2 * pc[0] } + 2 * p;
    let value = |r: usize, c: usize| ((37 * r + 11 * c) % rows + 1000 * c) as f64;
    let record = |r: usize| -> Vec<f64> {
        let mut x: Vec<f64> = (0..width).map(|c| if c < 10 * n { value(r, c) } else { 0.0 }).collect();
        // solve 0's subsystem 1 fails on every 100th seed: its metric 0 and its poles are NaN
        let failed = r.is_multiple_of(100);
        if failed {
            x[metric_col(0, 0, 0)] = f64::NAN;
        }
        // poles: [r/1000, p/10] everywhere (|z| < 1), but solve 0's subsystem-1 first pole at 1.1
        // on every third seed (unstable)
        for solve in 0..n {
            for (sub, &count) in pc.iter().enumerate() {
                for p in 0..count {
                    let c = pole_col(solve, sub, p);
                    x[c] = if solve == 0 && sub == 0 && p == 0 && r.is_multiple_of(3) { 1.1 } else { r as f64 / 1000.0 };
                    x[c + 1] = p as f64 / 10.0;
                    if failed && solve == 0 && sub == 0 {
                        x[c] = f64::NAN;
                        x[c + 1] = f64::NAN;
                    }
                }
            }
        }
        x
    };
    let chunk = |range: std::ops::Range<usize>| ddpp::studies::Outcomes {
        solves: shape.solves.clone(),
        labels: shape.labels.clone(),
        pole_counts: pc,
        indices: range.clone().collect(),
        failed_runs: Vec::new(),
        data: range.flat_map(record).collect(),
    };
    // chunks whose edges are not the tally's 256-row block edges
    let mut t = Tally::empty(&chunk(0..0), 300);
    for r in [0..100, 100..250, 250..300, 300..513, 513..600] {
        t.add(&chunk(r)).unwrap();
    }
    assert_eq!(t.seeds(), rows);
    let summaries = t.summaries();
    assert_eq!(summaries.len(), n);
    let q = |c: usize, p: f64| 1000.0 * c as f64 + p * 599.0;
    for (si, s) in summaries.iter().enumerate() {
        for (sub, (x, &count)) in s.subsystems.iter().zip(&pc).enumerate() {
            for k in 0..5 {
                let got = x.metrics[k].as_ref().unwrap();
                let c = metric_col(si, sub, k);
                if c == 0 {
                    // 6 seeds failed, counted as failures; the 594 values left are 0 … 599 but
                    // for the six rows r = 0, 100, …, 500, whose values are 37 r mod 600 =
                    // 0, 100, …, 500: the smallest is 1, the largest 599
                    assert_eq!((got.n, x.failures, got.min, got.max), (594, 6, 1.0, 599.0));
                    continue;
                }
                // failures are the subsystem's (its metric 0's), the other metrics are whole
                assert_eq!((got.n, x.failures), (rows, if si == 0 && sub == 0 { 6 } else { 0 }));
                for (name, have, want) in [("min", got.min, q(c, 0.0)), ("p10", got.p10, q(c, 0.1)), ("p25", got.p25, q(c, 0.25)), ("median", got.median, q(c, 0.5)), ("p75", got.p75, q(c, 0.75)), ("p90", got.p90, q(c, 0.9)), ("max", got.max, q(c, 1.0))] {
                    assert!((have - want).abs() < 1e-9, "solve {si} sub {sub} metric {k} {name}: {have} vs {want}");
                }
            }
            // the cloud: the first 300 seeds' finite poles in seed order, nothing after (solve
            // 0's subsystem 1 has none of the failed seeds 0 … 299: seed 0)
            let want: Vec<[f64; 2]> = (0..300)
                .filter(|&r: &usize| !(si == 0 && sub == 0 && r.is_multiple_of(100)))
                .flat_map(|r: usize| (0..count).map(move |p| if si == 0 && sub == 0 && p == 0 && r.is_multiple_of(3) { [1.1, 0.0] } else { [r as f64 / 1000.0, p as f64 / 10.0] }))
                .collect();
            assert_eq!(x.cloud, want, "solve {si} sub {sub}");
            // the unstable seeds are counted over all 600, not the cloud's 300, among the
            // seeds whose solve succeeded: the 200 multiples of 3 but 0 and 300
            assert_eq!(x.unstable, if si == 0 && sub == 0 { 198 } else { 0 }, "solve {si} sub {sub}");
        }
    }
}
