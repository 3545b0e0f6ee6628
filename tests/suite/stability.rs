//! A wrong answer never looks right: every solve reports the spectral radius of its achieved
//! closed loop eig(A + BF) on the true model and a verdict; an unstable one is warned about in
//! words, drawn ringed and labelled on the pole map, and carried in the run's JSON; the Monte
//! Carlo says in words where a printed value of Table 2 lies outside the seeds' values. Each
//! radius is checked against nalgebra's own Schur decomposition of A + BF, built in the test
//! from the returned F and true model (not the crate's eigenvalue routine). Native and wasm32.

#[cfg(target_arch = "wasm32")]
use wasm_bindgen_test::wasm_bindgen_test as test;

use ddpp::config::{preset, Config};
use ddpp::experiment::{RunResult, SolveReport, Verdict};
use ddpp::solver::Method;
use ddpp::studies::{montecarlo_summary, paper_notes, run_seeds, summarize, Outcomes, PaperPosition, Tally, Vary};
use nalgebra::DMatrix;

fn matrix(rows: &[Vec<f64>]) -> DMatrix<f64> {
    DMatrix::from_fn(rows.len(), rows.first().map(Vec::len).unwrap_or(0), |i, j| rows[i][j])
}

/// max |eig(A + BF)| from nalgebra's real Schur form (bounded iterations), A and B the
/// subsystem's true model and F the solve's gain as the run returned them.
fn independent_radius(run: &RunResult, sub: usize, solve: &SolveReport) -> f64 {
    let s = &run.subsystems[sub];
    let o = solve.outcome.as_ref().unwrap();
    let m = matrix(&s.true_model.a) + matrix(&s.true_model.b) * matrix(&o.f);
    let schur = nalgebra::linalg::Schur::try_new(m, 1e-14, 10_000).expect("Schur converges");
    schur.complex_eigenvalues().iter().map(|z| z.norm()).fold(0.0, f64::max)
}

fn solve<'a>(run: &'a RunResult, sub: usize, label: &str) -> &'a SolveReport {
    run.subsystems[sub].solves.iter().find(|s| s.label == label).unwrap_or_else(|| panic!("no {label}"))
}

#[test]
fn preset_e_gives_tls_pf_an_unstable_closed_loop_with_the_right_radius_and_says_so() {
    let run = ddpp::run(&preset("e").unwrap().config).unwrap();
    let tls_pf = solve(&run, 0, "TLS+PF");
    let o = tls_pf.outcome.as_ref().unwrap();
    let rho = independent_radius(&run, 0, tls_pf);
    assert!(rho > 3.0, "preset (e): TLS+PF's ρ = {rho}");
    assert!((o.spectral_radius - rho).abs() < 1e-9 * rho, "reported {}, independent {rho}", o.spectral_radius);
    assert_eq!(o.verdict, Verdict::Unstable);
    // Every solve's radius and verdict agree with the independent computation.
    for (s, sub) in run.subsystems.iter().enumerate() {
        for v in &sub.solves {
            let r = independent_radius(&run, s, v);
            let out = v.outcome.as_ref().unwrap();
            assert!((out.spectral_radius - r).abs() < 1e-9 * r.max(1.0), "sub{} {}", s + 1, v.label);
            assert_eq!(out.verdict, if r < 1.0 { Verdict::Stable } else { Verdict::Unstable }, "sub{} {}", s + 1, v.label);
        }
    }
    // In words, naming the solve, the pole and its modulus.
    let words = format!("TLS+PF's gain (the selected solve) gives subsystem 1 of the robot an unstable closed loop: a pole at z = {}", ddpp::error::Sig(rho, 4));
    assert!(run.warnings.iter().any(|w| w.starts_with(&words) && w.contains("> 1)")), "{:?}", run.warnings);
    // In the run's JSON (what `ddpp run` prints and the page exports).
    let json: serde_json::Value = serde_json::to_value(&run).unwrap();
    let exported = json["subsystems"][0]["solves"].as_array().unwrap().iter().find(|s| s["label"] == "TLS+PF").unwrap();
    assert_eq!(exported["outcome"]["verdict"], "unstable");
    assert!((exported["outcome"]["spectralRadius"].as_f64().unwrap() - rho).abs() < 1e-9 * rho);
}

#[test]
fn noise_times_20_with_m_28_gives_unstable_loops_and_a_pole_beyond_minus_one() {
    // The second setting: the defaults (column (d)) with the noise ×20 and M = 28.
    let mut c = Config::default();
    c.experiment.noise_scale = 20.0;
    c.solver.prefilter.order = 28;
    let run = ddpp::run(&c).unwrap();
    let tls_pf = solve(&run, 0, "TLS+PF");
    let rho = independent_radius(&run, 0, tls_pf);
    assert!(rho > 1.0, "TLS+PF's ρ = {rho}");
    assert!((tls_pf.outcome.as_ref().unwrap().spectral_radius - rho).abs() < 1e-9 * rho);
    assert_eq!(tls_pf.outcome.as_ref().unwrap().verdict, Verdict::Unstable);
    // The baseline with the same prefilter puts a real pole beyond −1 (the issue saw one at
    // −1.4 in an earlier build; here it sits at about −1.02): unstable too, and said so.
    let baseline = solve(&run, 0, "2-step+PF");
    let o = baseline.outcome.as_ref().unwrap();
    let negative = o.closed_loop_poles.iter().filter(|p| p[1].abs() < 1e-12 && p[0] < -1.0).count();
    assert_eq!(negative, 1, "{:?}", o.closed_loop_poles);
    assert_eq!(o.verdict, Verdict::Unstable);
    assert!((o.spectral_radius - independent_radius(&run, 0, baseline)).abs() < 1e-9);
    assert!(run.warnings.iter().any(|w| w.starts_with("2-step+PF's gain gives subsystem 1") && w.contains("a pole at z = -1.0")), "{:?}", run.warnings);
}

#[test]
fn a_stable_run_has_no_unstable_verdict_and_no_warning_about_one() {
    let run = ddpp::run(&Config::default()).unwrap();
    for (s, sub) in run.subsystems.iter().enumerate() {
        for v in &sub.solves {
            let o = v.outcome.as_ref().unwrap();
            assert_eq!(o.verdict, Verdict::Stable, "sub{} {}", s + 1, v.label);
            assert!((o.spectral_radius - independent_radius(&run, s, v)).abs() < 1e-9);
            assert!(o.spectral_radius < 0.8);
        }
    }
    assert!(run.warnings.iter().all(|w| !w.contains("unstable")), "{:?}", run.warnings);
}

#[test]
fn a_verdict_is_unstable_when_any_radius_reaches_one() {
    assert_eq!(Verdict::of(&[0.5, 0.99]), Verdict::Stable);
    assert_eq!(Verdict::of(&[0.5, 1.0]), Verdict::Unstable);
    assert_eq!(Verdict::of(&[1.2]), Verdict::Unstable);
    assert_eq!(Verdict::of(&[f64::NAN]), Verdict::Unstable);
}

#[test]
fn the_pole_map_rings_and_labels_the_unstable_pole_and_only_then() {
    for (id, want) in [("e", true), ("d", false)] {
        let c = preset(id).unwrap().config;
        let run = ddpp::run(&c).unwrap();
        let map = ddpp::figures::from_run::pole_map(&run, 0);
        let marked = ddpp::figures::polemap::unstable_poles(&map);
        let svg = ddpp::figures::compose::fig5_poles(&run, &c).unwrap();
        let ring = format!("{:02X}{:02X}{:02X}", 0xB0, 0x00, 0x20);
        if want {
            let tls_pf = marked.iter().find(|p| p.label == "TLS+PF").expect("TLS+PF's pole is marked");
            let rho = independent_radius(&run, 0, solve(&run, 0, "TLS+PF"));
            assert!((tls_pf.modulus - rho).abs() < 1e-9 * rho);
            assert!(svg.contains(&format!("TLS+PF unstable, |z| = {}", ddpp::error::Sig(rho, 3))), "no label in the SVG");
            assert!(svg.contains("ringed: unstable, |z| ≥ 1"), "no legend entry");
            assert!(svg.to_uppercase().contains(&ring), "no ring of the unstable colour");
        } else {
            assert!(marked.is_empty(), "{marked:?}");
            assert!(!svg.contains("unstable") && !svg.to_uppercase().contains(&ring));
        }
    }
}

#[test]
fn the_monte_carlo_says_when_the_papers_value_is_below_every_seed() {
    // Eight noise seeds of the paper's setting (column (d)).
    let config = Config::default();
    let outcomes = run_seeds(&config, Vary::Noise, 0..8).unwrap();
    let mc = montecarlo_summary(&config, Vary::Noise, &outcomes).unwrap();
    // The seeds' TLS+PF δλ(Ad1), from plain runs: each above the printed 0.0466 (± half a unit).
    let mut smallest = f64::INFINITY;
    for j in 0..8u32 {
        let mut c = config.clone();
        c.experiment.seeds.noise = j;
        let m = ddpp::run(&c).unwrap().subsystems[0].solve(ddpp::experiment::SolveId { method: Method::Tls, prefilter_order: 6 }).unwrap().outcome.as_ref().unwrap().metrics;
        smallest = smallest.min(m.pole_error);
    }
    assert!(smallest > 0.04665, "a seed reproduces the paper: {smallest}");
    let note = mc.paper_notes.iter().find(|n| n.solve == "TLS+PF" && n.metric == "poleError" && n.subsystem == 1).expect("a note on TLS+PF's δλ(Ad1)");
    assert_eq!(note.position, PaperPosition::BelowAll);
    assert_eq!((note.column.as_str(), note.seeds), ("d", 8));
    let want = format!(
        "The paper prints 0.0466 for TLS+PF's δλ(Ad1) in column (d); every one of the 8 seeds gives more (smallest {}): the paper's single run is not reproduced by any seed here.",
        ddpp::error::Sig(smallest, 3)
    );
    assert_eq!(note.text, want);
    // Not the paper's setting: no comparison at all.
    let mut doubled = config.clone();
    doubled.experiment.noise_scale = 2.0;
    let other = montecarlo_summary(&doubled, Vary::Noise, &run_seeds(&doubled, Vary::Noise, 0..2).unwrap()).unwrap();
    assert!(other.paper_notes.is_empty());
}

#[test]
fn a_printed_value_inside_the_range_but_outside_the_band_gets_the_softer_note() {
    // Ten seeds of a hand-made record: TLS+PF's δλ(Ad1) = 0.04, 0.10, 0.11, …, 0.18; every other
    // number NaN. p10 = 0.04 + 0.9 (0.10 − 0.04) = 0.094, so the printed 0.0466 is inside the
    // range [0.04, 0.18] but below the band, with one seed (0.04) below it.
    let id = ddpp::experiment::SolveId { method: Method::Tls, prefilter_order: 6 };
    let mut o = Outcomes { solves: vec![id], labels: vec!["TLS+PF".into()], pole_counts: [4, 2], indices: (0..10).collect(), failed_runs: vec![], data: vec![] };
    let width = o.record_width();
    for j in 0..10 {
        let mut row = vec![f64::NAN; width];
        row[0] = if j == 0 { 0.04 } else { 0.09 + 0.01 * j as f64 };
        o.data.extend(row);
    }
    let summaries = summarize(&o);
    let notes = paper_notes(&Tally::of(&o), &summaries, true);
    assert_eq!(notes.len(), 1, "{notes:?}");
    assert_eq!((notes[0].position, notes[0].beyond), (PaperPosition::BelowBand, 1));
    assert!(notes[0].text.contains("below the 10–90 % band of the 10 seeds (0.094 … ") && notes[0].text.ends_with("1 of them give less."), "{}", notes[0].text);
    assert!(paper_notes(&Tally::of(&o), &summaries, false).is_empty());
    // A printed value within half a unit of the band's edge is not flagged (0.0466 stands for
    // 0.04655 … 0.04665).
    o.data[0] = 0.0466;
    assert!(paper_notes(&Tally::of(&o), &summarize(&o), true).iter().all(|n| n.position != PaperPosition::BelowAll));
}

#[test]
fn the_monte_carlo_counts_the_seeds_whose_gain_is_unstable() {
    let config = preset("e").unwrap().config;
    let outcomes = run_seeds(&config, Vary::Both, 0..6).unwrap();
    let mc = montecarlo_summary(&config, Vary::Both, &outcomes).unwrap();
    let tls_pf = mc.solves.iter().find(|s| s.label == "TLS+PF").unwrap();
    let mut unstable = 0;
    for j in 0..6u32 {
        let mut c = config.clone();
        c.experiment.seeds = ddpp::config::Seeds { excitation: j, noise: j };
        let r = ddpp::run(&c).unwrap();
        let v = solve(&r, 0, "TLS+PF");
        if independent_radius(&r, 0, v) >= 1.0 {
            unstable += 1;
        }
    }
    assert_eq!(tls_pf.subsystems[0].unstable, unstable);
    assert!(unstable > 0, "no seed of preset (e) gave TLS+PF an unstable loop");
    let words = format!("TLS+PF's gain gives subsystem 1 of the robot an unstable closed loop (a pole with |z| ≥ 1) for {unstable} of 6 seeds.");
    assert!(mc.stability_notes.contains(&words), "{:?}", mc.stability_notes);
    // Subsystem 2 is stable for every seed: no note about it.
    assert!(mc.stability_notes.iter().all(|n| !n.contains("subsystem 2")), "{:?}", mc.stability_notes);
}
