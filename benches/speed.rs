//! Speed benchmarks (`cargo bench`), measured as the median of many timed batches (machines
//! here are shared and noisy, so these are not tests).
//!
//! Targets (2-core machine, release): full experiment ≤ 2 ms and the solve-and-metrics stage
//! ≤ 0.3 ms (set in issue 2 for LS, TLS and TLS+PF; a run now also solves the 2-step baseline
//! and assesses informativity); `ddpp table2 --seeds 100` ≤ 0.25 s on every core (issue 8).

use std::hint::black_box;
use std::time::{Duration, Instant};

use ddpp::config::Config;
use ddpp::experiment::{excitation_signal, simulate, Lab};
use ddpp::integrator::{Integrator, Propagator};
use ddpp::studies::table2;

/// Median and minimum time per call over batches filling about `budget`.
fn bench<F: FnMut()>(name: &str, budget: Duration, mut f: F) -> f64 {
    f(); // warm up
    let start = Instant::now();
    let mut once = 0u32;
    while start.elapsed() < Duration::from_millis(50) {
        f();
        once += 1;
    }
    let per_call = start.elapsed().as_secs_f64() / f64::from(once.max(1));
    let batch = ((0.01 / per_call).ceil() as u32).max(1);
    let mut samples = Vec::new();
    let t0 = Instant::now();
    while t0.elapsed() < budget || samples.len() < 5 {
        let t = Instant::now();
        for _ in 0..batch {
            f();
        }
        samples.push(t.elapsed().as_secs_f64() / f64::from(batch));
    }
    samples.sort_by(f64::total_cmp);
    let median = samples[samples.len() / 2];
    println!("{name:<48} median {:>10.1} µs   min {:>10.1} µs   ({} batches of {batch})", median * 1e6, samples[0] * 1e6, samples.len());
    median
}

fn main() {
    let filter: Option<String> = std::env::args().skip(1).find(|a| !a.starts_with('-'));
    let want = |name: &str| filter.as_deref().is_none_or(|f| name.contains(f));
    let budget = Duration::from_secs(2);
    let cfg = Config::default();

    if want("experiment") {
        bench("full experiment (simulate + LS/TLS/TLS+PF/2-step/2-step+PF ×2 + metrics)", budget, || {
            let mut lab = Lab::new();
            black_box(lab.run(black_box(&cfg)).ok());
        });
    }
    if want("simulate") {
        let v = cfg.validate().ok();
        let c = cfg.robot.constants(1.0);
        let e = &cfg.experiment;
        bench("simulate only (460 samples, default integrator)", budget, || {
            if let Some(v) = &v {
                let exc = excitation_signal(&e.excitation, e.samples, cfg.sampling_period, e.seeds.excitation);
                black_box(simulate(&c, &v.initial_gain, &exc, cfg.sampling_period, v.integrator, None).ok());
            }
        });
    }
    if want("integrator") || want("simulate") {
        // The same 460-sample experiment integrated by the RK4 reference (40 substeps) and by the
        // default exponential integrator (issue 16: at most 35 % of RK4-40's time). The
        // exponential integrator's weights are prepared once per thread and reused (as in every
        // run after the first), so what is timed is the integration.
        let v = cfg.validate().ok();
        let c = cfg.robot.constants(1.0);
        let e = &cfg.experiment;
        let exc = excitation_signal(&e.excitation, e.samples, cfg.sampling_period, e.seeds.excitation);
        if let Some(v) = &v {
            let run = |integrator: Integrator| {
                black_box(simulate(&c, &v.initial_gain, black_box(&exc), cfg.sampling_period, integrator, None).ok());
            };
            let rk4 = bench("integrator: RK4, 40 substeps (460 samples)", budget, || run(Integrator::Rk4 { substeps: 40 }));
            let exponential = bench("integrator: exponential, default (460 samples)", budget, || run(v.integrator));
            println!("{:<48} {:>10.3}", "integrator: exponential / RK4-40, of the medians", exponential / rk4);
            // Interleaved: one run of each in turn, so that the machine's speed drifting (other
            // jobs) moves both alike; the ratio of the medians and of the minimums (the least
            // disturbed runs, the better figure on a loaded machine).
            let (mut a, mut b) = (Vec::new(), Vec::new());
            let t0 = Instant::now();
            while t0.elapsed() < budget || a.len() < 5 {
                let t = Instant::now();
                run(Integrator::Rk4 { substeps: 40 });
                a.push(t.elapsed().as_secs_f64());
                let t = Instant::now();
                run(v.integrator);
                b.push(t.elapsed().as_secs_f64());
            }
            a.sort_by(f64::total_cmp);
            b.sort_by(f64::total_cmp);
            let (ma, mb) = (a[a.len() / 2], b[b.len() / 2]);
            println!("{:<48} medians {:.3}   minimums {:.3}   ({} pairs)", "integrator: exponential / RK4-40, interleaved", mb / ma, b[0] / a[0], a.len());
        }
        bench("integrator: preparing the exponential weights", budget, || {
            if let Some(v) = &v {
                black_box(Propagator::new(&c, cfg.sampling_period, v.integrator).ok());
            }
        });
    }
    if want("solve") {
        let mut lab = Lab::new();
        let mut a = cfg.clone();
        a.solver.prefilter.order = 5;
        let b = cfg.clone();
        let mut flip = false;
        // Alternating the prefilter order keeps the cached simulation and redoes everything after it.
        bench("solve-and-metrics, M changed (the order-1 solves cached)", budget, || {
            flip = !flip;
            black_box(lab.run(if flip { &a } else { &b }).ok());
        });
    }
    if want("solve") {
        let mut lab = Lab::new();
        let mut a = cfg.clone();
        a.experiment.seeds.noise = 2;
        let b = cfg.clone();
        let mut flip = false;
        // A new noise draw keeps the trajectory (feedback from the true state) but changes the
        // data, so all four factorisations, the ten solves and the metrics are recomputed.
        bench("solve-and-metrics, new noise (nothing cached but the trajectory)", budget, || {
            flip = !flip;
            black_box(lab.run(if flip { &a } else { &b }).ok());
        });
    }
    if want("stage") {
        // The solve-and-metrics stage alone: from the windowed data of both subsystems to LS,
        // TLS and TLS+PF with all metrics (four factorisations, six solves), nothing cached.
        let r = ddpp::experiment::run(&cfg).ok();
        let v = cfg.validate().ok();
        if let (Some(r), Some(v)) = (r, v) {
            let models = ddpp::experiment::models(&v).ok();
            let measured = nalgebra::DMatrix::from_fn(6, r.measured.len(), |i, k| r.measured[k][i]);
            let inputs = nalgebra::DMatrix::from_fn(2, r.inputs.len(), |i, k| r.inputs[k][i]);
            let data: Vec<_> = (0..2).map(|s| ddpp::experiment::window_data(&measured, &inputs, s, 50, 400)).collect();
            if let Some(m) = models {
                bench("solve-and-metrics stage alone (4 factorisations, 6 solves, metrics)", budget, || {
                    for (s, (x0, u0)) in data.iter().enumerate() {
                        let (ad, bd) = &m.target[s];
                        let t = &m.truth[s];
                        for order in [1, 6] {
                            if let Ok(f) = ddpp::Factorization::new(x0, u0, ad, bd, order) {
                                let methods: &[ddpp::Method] = if order == 1 { &[ddpp::Method::Ls, ddpp::Method::Tls] } else { &[ddpp::Method::Tls] };
                                for &method in methods {
                                    if let Ok(sol) = f.solve(method) {
                                        black_box(ddpp::metrics::metrics(&t.a, &t.b, &sol.f, &sol.a, &sol.b, &v.poles[s], 0.1).ok());
                                    }
                                }
                            }
                        }
                    }
                });
            }
        }
    }
    if want("parts") {
        let v = cfg.validate().ok();
        let r = ddpp::experiment::run(&cfg).ok();
        if let (Some(v), Some(r)) = (v, r) {
            let models = ddpp::experiment::models(&v).ok();
            let measured = nalgebra::DMatrix::from_fn(6, r.measured.len(), |i, k| r.measured[k][i]);
            let inputs = nalgebra::DMatrix::from_fn(2, r.inputs.len(), |i, k| r.inputs[k][i]);
            for s in 0..2 {
                let (x0, u0) = ddpp::experiment::window_data(&measured, &inputs, s, 50, 400);
                if let Some(m) = &models {
                    let (ad, bd) = &m.target[s];
                    bench(&format!("factorization sub{} M=6", s + 1), budget, || {
                        black_box(ddpp::Factorization::new(&x0, &u0, ad, bd, 6).ok());
                    });
                    bench(&format!("informativity of the window sub{} M=6 (inside the factorisation)", s + 1), budget, || {
                        black_box(ddpp::informativity::assess(&x0, &u0, 6, &[]).ok());
                    });
                    bench(&format!("2-step baseline sub{} M=6 (LS model, placement, informativity)", s + 1), budget, || {
                        black_box(ddpp::solver::two_step(&x0, &u0, &v.poles[s], 6).ok());
                    });
                    let f = ddpp::Factorization::new(&x0, &u0, ad, bd, 6).ok();
                    bench(&format!("tls solve sub{} (from factorization)", s + 1), budget, || {
                        black_box(f.as_ref().map(|f| f.solve(ddpp::Method::Tls).ok()));
                    });
                    let t = &m.truth[s];
                    let p = &v.poles[s];
                    if let Some(sol) = f.as_ref().and_then(|f| f.solve(ddpp::Method::Tls).ok()) {
                        bench(&format!("metrics sub{}", s + 1), budget, || {
                            black_box(ddpp::metrics::metrics(&t.a, &t.b, &sol.f, &sol.a, &sol.b, p, 0.1).ok());
                        });
                    }
                }
            }
            bench("models()", budget, || {
                black_box(ddpp::experiment::models(&v).ok());
            });
            bench("validate()", budget, || {
                black_box(cfg.validate().ok());
            });
        }
    }
    if want("identify") {
        // Own data (issue 13): validation plus a 200-resample bootstrap of a 2000-row, 4-state
        // record, target ≤ 1 s; and a 200 000-row CSV read and identified (the page's target is
        // ≤ 3 s in its worker).
        let record = |samples: usize| ddpp::samples::TwoMass { samples, ..Default::default() }.record().ok().map(|r| r.csv);
        if let Some(csv) = record(2000) {
            if let Ok(loaded) = ddpp::identify::load(&csv, "two-mass-2000.csv", Default::default()) {
                let mut request = loaded.suggestion.clone();
                request.validation = Some(ddpp::identify::ValidationRequest { kind: ddpp::identify::ValidationKind::Holdout, fraction: 0.3, ..Default::default() });
                bench("identify 2000 rows, 4 states: holdout + 200-resample bootstrap", budget, || {
                    black_box(ddpp::identify::identify_dataset(&loaded.dataset, &request).ok());
                });
                let mut folds = loaded.suggestion.clone();
                folds.validation = None;
                bench("identify 2000 rows, 4 states: defaults (5 folds + bootstrap)", budget, || {
                    black_box(ddpp::identify::identify_dataset(&loaded.dataset, &folds).ok());
                });
                let mut bare = loaded.suggestion.clone();
                bare.validation = Some(ddpp::identify::ValidationRequest { kind: ddpp::identify::ValidationKind::None, ..Default::default() });
                bare.bootstrap = Some(ddpp::identify::BootstrapRequest { resamples: 0, ..Default::default() });
                bench("identify 2000 rows, 4 states: no validation, no bootstrap", budget, || {
                    black_box(ddpp::identify::identify_dataset(&loaded.dataset, &bare).ok());
                });
            }
        }
        // 200 000 rows of 4 states and 1 input with 7 significant digits (~15 MiB, the size a
        // rig's export has), so that the file is under the 20 MiB limit.
        let big = ddpp::samples::TwoMass { samples: 199_999, ..Default::default() }.record().ok().map(|r| {
            let mut csv = String::from("t,p1,p2,v1,v2,u1\n");
            for k in 0..=r.inputs.ncols() {
                let u = if k < r.inputs.ncols() { format!("{:.6e}", r.inputs[(0, k)]) } else { String::new() };
                csv.push_str(&format!("{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{u}\n", k as f64 * 0.05, r.measured[(0, k)], r.measured[(1, k)], r.measured[(2, k)], r.measured[(3, k)]));
            }
            csv
        });
        if let Some(csv) = big {
            let t = Instant::now();
            let runs = 3;
            for _ in 0..runs {
                match ddpp::identify::load(&csv, "two-mass-200k.csv", Default::default()).and_then(|l| ddpp::identify::identify_dataset(&l.dataset, &l.suggestion)) {
                    Ok(out) => {
                        black_box(out);
                    }
                    Err(e) => println!("200 000 rows: {e}"),
                }
            }
            println!("{:<48} mean   {:>10.1} ms ({} MiB)", "read + identify 200 000 rows (defaults)", t.elapsed().as_secs_f64() * 1e3 / f64::from(runs), csv.len() / (1024 * 1024));
            if let Ok(loaded) = ddpp::identify::load(&csv, "two-mass-200k.csv", Default::default()) {
                let t = Instant::now();
                black_box(ddpp::identify::load(&csv, "two-mass-200k.csv", Default::default()).ok());
                println!("{:<48} once   {:>10.1} ms", "  of which reading the CSV", t.elapsed().as_secs_f64() * 1e3);
                for (what, validation, resamples) in [("  no validation, no bootstrap", ddpp::identify::ValidationKind::None, 0), ("  5 folds, no bootstrap", ddpp::identify::ValidationKind::Folds, 0), ("  no validation, 200 resamples", ddpp::identify::ValidationKind::None, 200)] {
                    let mut r = loaded.suggestion.clone();
                    r.validation = Some(ddpp::identify::ValidationRequest { kind: validation, ..Default::default() });
                    r.bootstrap = Some(ddpp::identify::BootstrapRequest { resamples, ..Default::default() });
                    let t = Instant::now();
                    black_box(ddpp::identify::identify_dataset(&loaded.dataset, &r).ok());
                    println!("{what:<48} once   {:>10.1} ms", t.elapsed().as_secs_f64() * 1e3);
                }
            }
        }
    }
    if want("figures") {
        use ddpp::figures::cloud::{self, CloudSet, PoleCloud};
        use ddpp::figures::robot_frame::{self, RobotFrame, RobotGeometry};
        use ddpp::figures::Style;
        use plotters::prelude::{IntoDrawingArea, SVGBackend};
        let mut k = 0u32;
        bench("figure: one robot frame, 600×300 SVG", budget, || {
            k += 1;
            let frame = RobotFrame { state: [3.0 + f64::from(k % 200) * 0.01, 0.2, 0.0, 0.0, 0.5, 0.0], time: 1.5, geometry: RobotGeometry::default(), x_range: [0.0, 0.1], note: String::new(), fallen: None };
            let mut svg = String::new();
            {
                let area = SVGBackend::with_string(&mut svg, (600, 300)).into_drawing_area();
                black_box(robot_frame::draw(&area, &frame, &Style::svg()).ok());
            }
            black_box(svg.len());
        });
        let points: Vec<Vec<[f64; 2]>> = (0..4).map(|s| (0..10_000).map(|k| [0.5 + 0.2 * ((k * (s + 3)) as f64 * 0.013).sin(), 0.2 * ((k * (s + 5)) as f64 * 0.007).cos()]).collect()).collect();
        let desired = [[0.5, 0.1], [0.5, -0.1]];
        bench("figure: cloud of 4 × 10 000 poles, 500×560 SVG", budget, || {
            let c = PoleCloud { title: String::new(), desired: &desired, clouds: ["LS", "TLS", "TLS+PF", "2-step"].iter().zip(&points).map(|(l, p)| CloudSet::new(*l, p)).collect(), zoom: true };
            let mut svg = String::new();
            {
                let area = SVGBackend::with_string(&mut svg, (500, 560)).into_drawing_area();
                black_box(cloud::draw(&area, &c, &Style::svg()).ok());
            }
            black_box(svg.len());
        });
    }
    if want("table2") {
        for threads in [Some(1), None] {
            let t = Instant::now();
            let runs = 3;
            for _ in 0..runs {
                black_box(table2(100, ddpp::config::TargetKind::Canonical, threads).ok());
            }
            let label = format!("table2 --seeds 100 (in process, {} threads)", threads.map(|t| t.to_string()).unwrap_or_else(|| "all".into()));
            println!("{label:<48} mean   {:>10.1} ms", t.elapsed().as_secs_f64() * 1e3 / f64::from(runs));
        }
    }
}

#[allow(dead_code)]
fn parts() {}
