//! Pole placement with several inputs when no single input controls the plant (the four-tank
//! process of Berberich et al. 2021), on non-cyclic plants, and on random controllable pairs
//! built so that every input column alone leaves the pair uncontrollable; and the "data" target
//! of `identify`, which places poles on the least-squares model of a record, on noiseless data
//! from all of them. Native and wasm32 (fixtures through `include_str!`).
//!
//! Every placement is checked here independently of the crate's own certificate: the
//! characteristic polynomial of A + BF, by the Faddeev–LeVerrier recursion written below, is
//! compared with the product of (z − p_j) expanded below.

#[cfg(target_arch = "wasm32")]
use wasm_bindgen_test::wasm_bindgen_test as test;

use ddpp::design::{controllability_matrix, place, place_multi, place_robust};
use ddpp::error::Error;
use ddpp::identify::{identify_json, IdentifyOutput, IdentifyTarget};
use ddpp::linalg::{eigenvalues, matlab_sort, svd, C64};
use ddpp::rng::Rng;
use ddpp::solver::{least_squares_model, Factorization, Method, Witness};
use nalgebra::DMatrix;
use serde::Deserialize;

// ---------------------------------------------------------------- fixtures and helpers

/// One plant of `tests/fixtures/benchmarks.json` (a copy of the published benchmark file).
#[derive(Deserialize)]
struct Plant {
    #[serde(rename = "A")]
    a: Vec<Vec<f64>>,
    #[serde(rename = "B")]
    b: Vec<Vec<f64>>,
}

#[derive(Deserialize)]
struct Benchmarks {
    batch_reactor_dt: Plant,
    four_tank_dt: Plant,
}

fn mat(rows: &[Vec<f64>]) -> DMatrix<f64> {
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

fn benchmark(name: &str) -> (DMatrix<f64>, DMatrix<f64>) {
    let b: Benchmarks = serde_json::from_str(include_str!("../fixtures/benchmarks.json")).unwrap();
    let p = match name {
        "four_tank" => b.four_tank_dt,
        _ => b.batch_reactor_dt,
    };
    (mat(&p.a), mat(&p.b))
}

fn random_matrix(rng: &mut Rng, r: usize, c: usize) -> DMatrix<f64> {
    DMatrix::from_fn(r, c, |_, _| 2.0 * rng.uniform() - 1.0)
}

fn real(poles: &[f64]) -> Vec<C64> {
    poles.iter().map(|&p| C64::new(p, 0.0)).collect()
}

/// Coefficients `[1, c_1, …, c_n]` of `det(zI − M)` by the Faddeev–LeVerrier recursion
/// `N_1 = I`, `c_k = −tr(M N_k) / k`, `N_{k+1} = M N_k + c_k I`, and the norms `‖N_k‖_F`.
///
/// The `N_k` are the coefficients of the adjugate, `adj(zI − M) = Σ_k N_k z^{n−k}`, so by
/// Jacobi's formula a perturbation E of M moves `c_k` by `−tr(N_k E)` to first order: `‖N_k‖_F`
/// is the condition number of `c_k` with respect to M.
fn characteristic_polynomial(m: &DMatrix<f64>) -> (Vec<f64>, Vec<f64>) {
    let n = m.nrows();
    let mut coeffs = vec![1.0];
    let mut sensitivity = vec![0.0];
    let mut nk = DMatrix::<f64>::identity(n, n);
    for k in 1..=n {
        sensitivity.push(nk.norm());
        let mn = m * &nk;
        let c = -mn.trace() / k as f64;
        coeffs.push(c);
        nk = mn + DMatrix::<f64>::identity(n, n) * c;
    }
    (coeffs, sensitivity)
}

/// Coefficients of `Π (z − p_j)`.
fn polynomial_of_roots(poles: &[C64]) -> Vec<f64> {
    let mut c = vec![C64::new(1.0, 0.0)];
    for &p in poles {
        let mut next = vec![C64::new(0.0, 0.0); c.len() + 1];
        for (k, &ck) in c.iter().enumerate() {
            next[k] += ck;
            next[k + 1] -= ck * p;
        }
        c = next;
    }
    c.iter().map(|z| z.re).collect()
}

/// Backward error allowed for a gain placed on a known model: rounding (~1e-16 relative),
/// amplified by the eigenvector condition of the closed loop (≤ 1e3 here) and by the recursion
/// for n ≤ 8, stays far below it.
const PLACED: f64 = 1e-12;
/// Backward error allowed for a gain identified from noiseless data: it carries the error of the
/// data solve, which the model tolerance of these tests (1e-9 relative) also bounds.
const IDENTIFIED: f64 = 1e-9;

/// Largest coefficient error of `det(zI − (a + b f))` against `Π (z − p_j)`, in units of its
/// tolerance (≤ 1 passes), and the largest absolute error.
///
/// Tolerance of coefficient k: `backward (1 + ‖M‖_F) ‖N_k‖_F` (see [`characteristic_polynomial`]),
/// i.e. what a perturbation of M = A + BF of `backward` relative can do to first order. A gain
/// off by 1e-8 relative exceeds the tolerance for [`PLACED`] by orders of magnitude (checked in
/// `the_independent_check_refuses_a_slightly_wrong_gain`).
fn coefficient_error(a: &DMatrix<f64>, b: &DMatrix<f64>, f: &DMatrix<f64>, poles: &[C64], backward: f64) -> (f64, f64) {
    let m = a + b * f;
    let (got, sensitivity) = characteristic_polynomial(&m);
    let want = polynomial_of_roots(poles);
    let scale = backward * (1.0 + m.norm());
    let mut ratio: f64 = 0.0;
    let mut error: f64 = 0.0;
    for k in 1..got.len() {
        let e = (got[k] - want[k]).abs();
        error = error.max(e);
        ratio = ratio.max(e / (scale * sensitivity[k]));
    }
    (ratio, error)
}

fn assert_places(a: &DMatrix<f64>, b: &DMatrix<f64>, f: &DMatrix<f64>, poles: &[C64], backward: f64, what: &str) -> f64 {
    assert_eq!(f.shape(), (b.ncols(), a.nrows()), "{what}");
    let (ratio, error) = coefficient_error(a, b, f, poles, backward);
    assert!(ratio <= 1.0, "{what}: characteristic polynomial off by {error:e}, {ratio:.3} times its tolerance");
    ratio
}

/// Rank of the controllability matrix of (a, b) from the checked SVD, relative tolerance 1e-10.
fn controllable_rank(a: &DMatrix<f64>, b: &DMatrix<f64>) -> usize {
    let s = svd(&controllability_matrix(a, b)).unwrap().s;
    s.iter().filter(|&&x| x > 1e-10 * s[0]).count()
}

/// n states in m decoupled blocks; input j drives block j only, so alone it cannot reach the
/// other blocks; a random similarity S hides the structure (A = S diag(A_j) S⁻¹, B = S diag(b_j)).
fn no_single_input_controls(seed: u64, n: usize, m: usize) -> (DMatrix<f64>, DMatrix<f64>) {
    let mut rng = Rng::new(seed);
    let mut a = DMatrix::zeros(n, n);
    let mut b = DMatrix::zeros(n, m);
    let mut start = 0;
    for j in 0..m {
        let size = n / m + usize::from(j < n % m);
        let block = random_matrix(&mut rng, size, size);
        let rho = eigenvalues(&block).unwrap().iter().map(|z| z.norm()).fold(0.0, f64::max);
        a.view_mut((start, start), (size, size)).copy_from(&(block * (0.9 / rho.max(1e-3))));
        b.view_mut((start, j), (size, 1)).copy_from(&random_matrix(&mut rng, size, 1));
        start += size;
    }
    let s = random_matrix(&mut rng, n, n) + DMatrix::<f64>::identity(n, n) * 2.0;
    let s_inv = s.clone().try_inverse().unwrap();
    (&s * a * s_inv, s * b)
}

/// Noiseless open-loop record: `samples` steps from a random state under a white input.
fn record(a: &DMatrix<f64>, b: &DMatrix<f64>, samples: usize, seed: u64) -> (DMatrix<f64>, DMatrix<f64>) {
    let mut rng = Rng::new(seed);
    let (n, m) = (a.nrows(), b.ncols());
    let u = random_matrix(&mut rng, m, samples);
    let mut x = DMatrix::zeros(n, samples + 1);
    x.set_column(0, &random_matrix(&mut rng, n, 1).column(0));
    for k in 0..samples {
        let next = a * x.column(k) + b * u.column(k);
        x.set_column(k + 1, &next);
    }
    (x, u)
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    ddpp::config::rows_of(m)
}

fn pole_json(poles: &[C64]) -> serde_json::Value {
    serde_json::Value::Array(poles.iter().map(|p| if p.im == 0.0 { serde_json::json!(p.re) } else { serde_json::json!([p.re, p.im]) }).collect())
}

fn identify_data_target(x0: &DMatrix<f64>, u0: &DMatrix<f64>, poles: &[C64], order: usize) -> IdentifyOutput {
    let input = serde_json::json!({"x0": rows(&x0.transpose()), "u0": rows(&u0.transpose()), "poles": pole_json(poles), "target": "data", "prefilterOrder": order});
    identify_json(&input.to_string()).unwrap()
}

fn rel(got: &DMatrix<f64>, want: &DMatrix<f64>) -> f64 {
    (got - want).norm() / want.norm()
}

/// Every estimator of an `identify` output that answers must give the true (A, B) within
/// `model_tol` and a gain F that places `poles` on the *true* plant; those that refuse may do
/// so only for the stated reasons (W-TLS on noiseless data; the noise-aware estimators for a
/// target with structural freedom). Returns the largest model error seen and the methods that
/// answered.
fn check_estimators(out: &IdentifyOutput, a: &DMatrix<f64>, b: &DMatrix<f64>, poles: &[C64], model_tol: f64, what: &str) -> (f64, Vec<String>) {
    assert_eq!(out.target.kind, IdentifyTarget::Data, "{what}");
    let mut worst: f64 = 0.0;
    let mut answered = Vec::new();
    for e in &out.estimators {
        match (&e.error, &e.outcome) {
            (None, Some(o)) => {
                let got_a = mat(&o.a);
                let got_b = mat(&o.b);
                let f = mat(&o.f);
                let (da, db) = (rel(&got_a, a), rel(&got_b, b));
                assert!(da < model_tol && db < model_tol, "{what} {}: ΔA {da:e}, ΔB {db:e}", e.label);
                worst = worst.max(da).max(db);
                assert_places(a, b, &f, poles, IDENTIFIED, &format!("{what} {} on the true plant", e.label));
                answered.push(e.label.clone());
            }
            (Some(err), _) => {
                let allowed = (e.method == Method::Wtls && err.contains("every σ is 0"))
                    || (e.method.needs_noise() && err.contains("structural freedom"));
                assert!(allowed, "{what} {}: refused: {err}", e.label);
            }
            _ => panic!("{what} {}: neither an answer nor an error", e.label),
        }
    }
    for must in ["LS", "TLS", "2-step"] {
        assert!(answered.iter().any(|l| l == must), "{what}: {must} did not answer ({answered:?})");
    }
    (worst, answered)
}

// ---------------------------------------------------------------- the four-tank process

const FOUR_TANK_POLES: [f64; 4] = [0.7, 0.75, 0.8, 0.85];

#[test]
fn no_single_input_controls_the_four_tank_process_but_both_do() {
    let (a, b) = benchmark("four_tank");
    // Structurally: input 1 never reaches tank 3 (row 3 of A is a33 e3ᵀ and b31 = 0), input 2
    // never reaches tank 4; so each controllability matrix has an exactly zero row.
    for (column, row) in [(0, 2), (1, 3)] {
        let c = controllability_matrix(&a, &b.columns(column, 1).into_owned());
        assert!(c.row(row).iter().all(|&x| x == 0.0), "input {}: {c}", column + 1);
        assert_eq!(controllable_rank(&a, &b.columns(column, 1).into_owned()), 3);
    }
    assert_eq!(controllable_rank(&a, &b), 4);
}

#[test]
fn the_four_tank_poles_are_placed_with_a_small_gain_and_well_conditioned_eigenvectors() {
    let (a, b) = benchmark("four_tank");
    let poles = real(&FOUR_TANK_POLES);
    let robust = place_robust(&a, &b, &poles).unwrap();
    assert_places(&a, &b, &robust.f, &poles, PLACED, "four-tank, robust");
    // Heymann's reduction with a random direction needed ‖F‖ ≈ 2.8e4 here; the robust method
    // keeps the eigenvectors well conditioned and so the gain small (measured 14, κ 17.6).
    assert!(robust.f.norm() < 100.0 && robust.eigenvector_condition < 100.0, "‖F‖ {} κ {}", robust.f.norm(), robust.eigenvector_condition);
    let f = place_multi(&a, &b, &poles).unwrap();
    assert_places(&a, &b, &f, &poles, PLACED, "four-tank, place_multi");
    // The poles are distinct and well separated: the eigenvalues themselves are accurate too.
    let mut got = eigenvalues(&(&a + &b * &f)).unwrap();
    matlab_sort(&mut got);
    for (g, w) in got.iter().zip(FOUR_TANK_POLES) {
        assert!((g - C64::new(w, 0.0)).norm() < 1e-12, "{got:?}");
    }
}

#[test]
fn the_four_tank_data_target_identifies_the_plant_and_places_its_poles() {
    // The reported failure: noiseless open-loop data, `--target data --poles 0.7,0.75,0.8,0.85`.
    let (a, b) = benchmark("four_tank");
    let poles = real(&FOUR_TANK_POLES);
    let (x0, u0) = record(&a, &b, 200, 13);
    for order in [1, 4] {
        let out = identify_data_target(&x0, &u0, &poles, order);
        let (worst, answered) = check_estimators(&out, &a, &b, &poles, 1e-9, &format!("four-tank M={order}"));
        // Measured: BC-LS within 1.4e-14, the others within 4e-15 (W-TLS refuses noiseless data).
        assert!(worst < 1e-12, "{worst:e}");
        if order > 1 {
            assert!(answered.iter().any(|l| l == "TLS+PF"), "{answered:?}");
        }
        assert!(out.diagnostics.warnings.is_empty(), "{:?}", out.diagnostics.warnings);
    }
}

#[test]
fn a_reachable_target_with_ill_conditioned_equations_is_refused_as_such_not_answered() {
    // The target Heymann's reduction built for the four-tank process (a random input direction,
    // ‖F0‖ ≈ 2.5e4): reachable by construction, but its equations are so ill-conditioned that
    // the rank decision takes two of their directions for structural freedom, and a solve that
    // drops them gives closed-loop poles up to 5.4 (measured). It must be refused, in words
    // that say why, and not called unreachable.
    let (a, b) = benchmark("four_tank");
    let poles = real(&FOUR_TANK_POLES);
    let (x0, u0) = record(&a, &b, 100, 3);
    let model = least_squares_model(&x0, &u0, 1).unwrap();
    let g = DMatrix::from_row_slice(2, 1, &[0.3, -0.8]);
    let f0 = &g * place(&model.a, &(&model.b * &g), &poles).unwrap();
    assert!(f0.norm() > 1e4, "{}", f0.norm());
    let ad = &model.a + &model.b * &f0;
    let witness = Witness { t: DMatrix::identity(4, 4), f: f0 };
    let fact = Factorization::assessed_with(&x0, &u0, &ad, &model.b, 1, false, Some(&witness)).unwrap();
    assert!(fact.reachability().is_some_and(|r| r.by_construction));
    for method in [Method::Ls, Method::Tls] {
        match fact.solve(method) {
            Err(Error::NoSolution(msg)) => assert!(msg.contains("reachable by construction") && msg.contains("ill-conditioned") && !msg.contains("not reachable"), "{msg}"),
            Err(other) => panic!("{method:?}: {other}"),
            Ok(sol) => panic!("{method:?}: answered with ΔA {:e}", rel(&sol.a, &a)),
        }
    }
}

// ---------------------------------------------------------------- the batch reactor

#[test]
fn the_batch_reactor_is_identified_exactly_from_noiseless_closed_loop_data() {
    let (a, b) = benchmark("batch_reactor");
    // Unstable open loop (eigenvalue 1.18…): record under a stabilising state feedback
    // u = K x + v with a white excitation v, as the paper's experiment does.
    let k = place_multi(&a, &b, &real(&[0.6, 0.65, 0.7, 0.75])).unwrap();
    let mut rng = Rng::new(21);
    let samples = 120;
    let mut x = DMatrix::zeros(4, samples + 1);
    let mut u = DMatrix::zeros(2, samples);
    x.set_column(0, &random_matrix(&mut rng, 4, 1).column(0));
    for t in 0..samples {
        let v = random_matrix(&mut rng, 2, 1);
        let ut = &k * x.column(t) + v;
        u.set_column(t, &ut.column(0));
        let next = &a * x.column(t) + &b * ut;
        x.set_column(t + 1, &next.column(0));
    }
    let poles = real(&[0.3, 0.4, 0.5, 0.55]);
    for order in [1, 3] {
        let out = identify_data_target(&x, &u, &poles, order);
        let (worst, _) = check_estimators(&out, &a, &b, &poles, 1e-11, &format!("batch reactor M={order}"));
        // Measured: ≤ 7e-15 for every estimator that answers (W-TLS refuses noiseless data).
        assert!(worst < 1e-12, "{worst:e}");
    }
}

// ---------------------------------------------------------------- random pairs

/// Pole sets for n states and m inputs: distinct real; complex pairs; repeated up to m times
/// (a real pole m times and, where there is room, a complex pair twice); repeated m + 1 times
/// (beyond what a diagonalisable closed loop allows: Heymann's reduction).
fn pole_sets(n: usize, m: usize) -> Vec<(&'static str, Vec<C64>)> {
    let fill = |mut p: Vec<C64>| {
        let mut k = 0;
        while p.len() < n {
            p.push(C64::new(-0.45 + 0.11 * k as f64, 0.0));
            k += 1;
        }
        p
    };
    let distinct: Vec<C64> = (0..n).map(|i| C64::new(-0.5 + 1.3 * i as f64 / (n - 1) as f64, 0.0)).collect();
    let mut complex = vec![C64::new(0.4, 0.3), C64::new(0.4, -0.3)];
    if n >= 5 {
        complex.extend([C64::new(-0.3, 0.5), C64::new(-0.3, -0.5)]);
    }
    let mut repeated = vec![C64::new(0.5, 0.0); m.min(n - 1)];
    if n - repeated.len() >= 4 {
        repeated.extend([C64::new(0.2, 0.4), C64::new(0.2, -0.4), C64::new(0.2, 0.4), C64::new(0.2, -0.4)]);
    }
    let mut sets = vec![("distinct real", distinct), ("complex", fill(complex)), ("repeated ≤ m", fill(repeated))];
    if m < n {
        sets.push(("repeated m + 1", fill(vec![C64::new(0.3, 0.0); m + 1])));
    }
    sets
}

#[test]
fn random_pairs_that_no_single_input_controls_get_their_poles_placed() {
    let mut worst: std::collections::BTreeMap<&str, f64> = std::collections::BTreeMap::new();
    let mut count = 0;
    for n in 3..=8 {
        for m in [2, 3] {
            if m > n {
                continue;
            }
            for seed in 0..3u64 {
                let (a, b) = no_single_input_controls(100 * n as u64 + 10 * m as u64 + seed, n, m);
                assert_eq!(controllable_rank(&a, &b), n, "n{n} m{m} s{seed}: not controllable");
                for j in 0..m {
                    assert!(controllable_rank(&a, &b.columns(j, 1).into_owned()) < n, "n{n} m{m} s{seed}: input {j} alone controls");
                }
                for (kind, poles) in pole_sets(n, m) {
                    let f = place_multi(&a, &b, &poles).unwrap_or_else(|e| panic!("n{n} m{m} s{seed} {kind}: {e}"));
                    let ratio = assert_places(&a, &b, &f, &poles, PLACED, &format!("n{n} m{m} s{seed} {kind}"));
                    let w = worst.entry(kind).or_insert(0.0);
                    *w = w.max(ratio);
                    count += 1;
                }
            }
        }
    }
    // n = 3 … 8 with m = 2, 3 (m ≤ n): 11 sizes with four pole sets, n = m = 3 with three.
    assert_eq!(count, 3 * (11 * 4 + 3));
    println!("largest coefficient error in units of its tolerance, by pole set: {worst:?}");
}

#[test]
fn the_data_target_works_on_noiseless_records_of_pairs_no_single_input_controls() {
    for (n, m, seed) in [(3, 2, 1), (4, 2, 2), (5, 2, 3), (6, 3, 4), (7, 2, 5), (8, 3, 6)] {
        let (a, b) = no_single_input_controls(7000 + seed, n, m);
        let (x0, u0) = record(&a, &b, 12 * (n + m) + 40, seed);
        for (kind, poles) in pole_sets(n, m).into_iter().take(3) {
            let out = identify_data_target(&x0, &u0, &poles, 1);
            check_estimators(&out, &a, &b, &poles, 1e-9, &format!("n{n} m{m} {kind}"));
        }
    }
}

// ---------------------------------------------------------------- non-cyclic and uncontrollable

#[test]
fn a_non_cyclic_plant_gets_real_complex_and_repeated_poles() {
    // A = diag(0.5, 0.5, 0.9): the double eigenvalue has two eigenvectors, so no single input
    // controls it (each controllability matrix below has an exactly zero row), but both do.
    let a = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![0.5, 0.5, 0.9]));
    let b = DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 0.0, 1.0, 1.0, 1.0]);
    for (column, row) in [(0, 1), (1, 0)] {
        assert!(controllability_matrix(&a, &b.columns(column, 1).into_owned()).row(row).iter().all(|&x| x == 0.0));
    }
    assert_eq!(controllable_rank(&a, &b), 3);
    let sets = [
        real(&[0.1, 0.2, 0.3]),
        vec![C64::new(0.3, 0.2), C64::new(0.3, -0.2), C64::new(-0.1, 0.0)],
        real(&[0.2, 0.2, 0.6]),
        // Three times: no diagonalisable closed loop; Heymann's reduction after a pre-feedback
        // that makes the plant cyclic.
        real(&[0.1, 0.1, 0.1]),
        // The plant's own double eigenvalue, kept.
        real(&[0.5, 0.5, 0.2]),
    ];
    for poles in &sets {
        let f = place_multi(&a, &b, poles).unwrap_or_else(|e| panic!("{poles:?}: {e}"));
        assert_places(&a, &b, &f, poles, PLACED, &format!("{poles:?}"));
    }
    // And from a noiseless record of it.
    let (x0, u0) = record(&a, &b, 60, 31);
    for poles in &sets[..3] {
        let out = identify_data_target(&x0, &u0, poles, 1);
        check_estimators(&out, &a, &b, poles, 1e-9, &format!("non-cyclic {poles:?}"));
    }
}

#[test]
fn an_uncontrollable_pair_is_refused_in_words() {
    // The third state is reached by neither input.
    let a = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![0.5, 0.7, 0.9]));
    let b = DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 0.0, 1.0, 0.0, 0.0]);
    let poles = real(&[0.1, 0.2, 0.3]);
    let e = place_multi(&a, &b, &poles).unwrap_err();
    assert!(matches!(e, Error::NoSolution(_)) && e.to_string().contains("not controllable"), "{e}");
    // From data (the initial state excites the third state, so the record determines (A, B)).
    let (x0, u0) = record(&a, &b, 60, 41);
    let input = serde_json::json!({"x0": rows(&x0.transpose()), "u0": rows(&u0.transpose()), "poles": [0.1, 0.2, 0.3], "target": "data"});
    let e = identify_json(&input.to_string()).unwrap_err().to_string();
    assert!(e.starts_with("target") && e.contains("\"data\" failed") && e.contains("not controllable"), "{e}");
}

#[test]
fn the_independent_check_refuses_a_slightly_wrong_gain() {
    // The check of these tests must be able to fail: perturb a correct gain by 1e-8 relative.
    let (a, b) = no_single_input_controls(5, 6, 2);
    let poles = pole_sets(6, 2)[1].1.clone();
    let f = place_multi(&a, &b, &poles).unwrap();
    let (ok, _) = coefficient_error(&a, &b, &f, &poles, PLACED);
    assert!(ok <= 1.0, "{ok}");
    let mut wrong = f.clone();
    wrong[(1, 3)] += 1e-8 * f.norm();
    let (ratio, error) = coefficient_error(&a, &b, &wrong, &poles, PLACED);
    assert!(ratio > 10.0, "a wrong gain passed: error {error:e}, {ratio} times the tolerance");
}

#[test]
fn a_pole_pair_typed_as_damping_and_natural_frequency_maps_by_z_equals_exp_st() {
    use ddpp::design::damped_pair;
    let t = 0.1;
    // ζ = 0.5, ωn = 2 rad/s: s = −1 ± j√3, z = e^{−0.1}(cos 0.1√3 ± j sin 0.1√3), written out
    let p = damped_pair(0.5, Some(2.0), None, t).unwrap();
    let (r, a) = ((-0.1f64).exp(), 0.1 * 3f64.sqrt());
    assert!((p.s[0].re + 1.0).abs() < 1e-12 && (p.s[0].im - 3f64.sqrt()).abs() < 1e-12, "{:?}", p.s);
    assert!((p.z[0].re - r * a.cos()).abs() < 1e-12 && (p.z[0].im - r * a.sin()).abs() < 1e-12, "{:?}", p.z);
    assert_eq!(p.z[1], p.z[0].conj(), "an exact conjugate");
    // the settling time gives ωn = 4/(ζ ts): ts = 4 s at ζ = 0.5 is ωn = 2, the same pair
    let q = damped_pair(0.5, None, Some(4.0), t).unwrap();
    assert!((q.wn - 2.0).abs() < 1e-12 && (q.z[0] - p.z[0]).norm() < 1e-12);
    // ζ ≥ 1: two real poles e^{(−ζωn ± ωn√(ζ²−1))T}
    let o = damped_pair(2.0, Some(1.0), None, t).unwrap();
    let d = 3f64.sqrt();
    assert!(o.z.iter().all(|z| z.im == 0.0) && (o.z[0].re - ((-2.0 + d) * t).exp()).abs() < 1e-12 && (o.z[1].re - ((-2.0 - d) * t).exp()).abs() < 1e-12, "{:?}", o.z);
    // the pair is accepted as desired poles
    let poles = [p.z[0], p.z[1], ddpp::linalg::C64::new(0.5, 0.0), ddpp::linalg::C64::new(0.6, 0.0)];
    assert!(ddpp::design::validate_poles(&poles, 4, "desiredPoles.sub1").is_ok());
    // refusals name the field and the bad value
    let refused = |zeta: f64, wn: Option<f64>, ts: Option<f64>| damped_pair(zeta, wn, ts, t).unwrap_err().to_string();
    for (e, field, value) in [
        (refused(0.0, Some(2.0), None), "damping.zeta", "(got 0)"),
        (refused(f64::NAN, Some(2.0), None), "damping.zeta", "(got NaN)"),
        (refused(11.0, Some(2.0), None), "damping.zeta", "(got 11)"),
        (refused(0.5, Some(-3.0), None), "damping.wn", "(got ωn = -3)"),
        (refused(0.5, None, Some(0.0)), "damping.settling", "(got 0)"),
        // π/T = 31.4 rad/s: ωd = 40·√0.75 = 34.6 aliases
        (refused(0.5, Some(40.0), None), "damping.wn", "Nyquist"),
        (refused(0.5, None, None), "damping.wn", "missing"),
        // a settling time that aliases is quoted as typed, with the ωn it gives: 4/(0.5·0.2) = 40
        (refused(0.5, None, Some(0.2)), "damping.settling", "(got ts = 0.2 s, so ωn = 4/(ζ·ts) = 40 rad/s)"),
        // every digit typed is quoted; the derived ωn = 4/(0.5·0.123456) = 64.80 to 4 digits
        (refused(0.5, None, Some(0.123456)), "damping.settling", "(got ts = 0.123456 s, so ωn = 4/(ζ·ts) = 64.8 rad/s)"),
        (refused(0.5, Some(40.123456), None), "damping.wn", "(got ωn = 40.123456)"),
    ] {
        assert!(e.starts_with(field) && e.contains(value), "{e}");
    }
    assert!(damped_pair(0.5, Some(2.0), None, 0.0).unwrap_err().to_string().starts_with("samplingPeriod"));
}
