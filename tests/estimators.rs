//! The estimators beyond the paper (bias-compensated LS, mixed LS–TLS, σ-weighted TLS) and the
//! noise estimate they can use: exact on noiseless data, the bias term equal to the average of
//! ΔΧᵀΔΧ over noise draws, each better than plain LS under noise, and the noise levels
//! recovered from a record. Native and wasm32.

#[cfg(target_arch = "wasm32")]
use wasm_bindgen_test::wasm_bindgen_test as test;

use ddpp::linalg::C64;
use ddpp::rng::Rng;
use ddpp::solver::{estimate_noise, expected_noise_gram, reference, Factorization, Method};
use nalgebra::DMatrix;

fn random_matrix(rng: &mut Rng, r: usize, c: usize) -> DMatrix<f64> {
    DMatrix::from_fn(r, c, |_, _| 2.0 * rng.uniform() - 1.0)
}

/// An exactly linear record of a random stable plant (n states, one input), with noise `sigma`.
fn record(seed: u64, n: usize, samples: usize, sigma: &[f64]) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let mut rng = Rng::new(seed);
    let a = random_matrix(&mut rng, n, n) * (0.6 / n as f64).sqrt();
    let b = random_matrix(&mut rng, n, 1);
    let u = random_matrix(&mut rng, 1, samples);
    let mut x = DMatrix::zeros(n, samples + 1);
    for k in 0..samples {
        let next = &a * x.column(k) + &b * u.column(k);
        x.set_column(k + 1, &next);
    }
    let x0 = DMatrix::from_fn(n, samples + 1, |i, k| x[(i, k)] + sigma[i] * rng.normal());
    (a, b, x0, u)
}

#[test]
fn on_noiseless_data_every_estimator_returns_the_plant() {
    for (n, seed) in [(2, 1), (3, 2), (4, 3)] {
        let (a, b, x0, u0) = record(seed, n, 80, &vec![0.0; n]);
        let poles: Vec<C64> = (0..n).map(|j| C64::new(0.1 + 0.15 * j as f64, 0.0)).collect();
        let (ad, bd) = ddpp::design::canonical_pair(&poles);
        // Mixed and W-TLS are exact whatever σ says (TLS is exact on exact data); BC-LS is
        // exact when there is no noise to correct for.
        let sigma: Vec<f64> = (0..n).map(|i| if i % 2 == 0 { 0.01 } else { 0.0 }).collect();
        for order in [1, 4] {
            let f = Factorization::new(&x0, &u0, &ad, &bd, order).unwrap();
            for (method, s) in [(Method::Bcls, vec![0.0; n]), (Method::Mixed, sigma.clone()), (Method::Wtls, sigma.clone())] {
                let sol = f.solve_with_noise(method, &s).unwrap();
                let err = (&sol.a - &a).norm() / a.norm();
                assert!(err < 1e-9 && (&sol.b - &b).norm() < 1e-9 * b.norm(), "{method:?} n{n} M{order}: ΔA {err}");
            }
        }
    }
}

#[test]
fn the_bias_term_equals_the_average_of_the_noise_gram_over_draws() {
    // Pure noise in x0 (the signal part does not enter E[ΔΧᵀΔΧ]): the average of ΧᵀΧ is the
    // correction BC-LS subtracts, with the prefilter's lag correlations for M > 1.
    let (n, samples) = (2, 120);
    let sigma = [0.3, 0.7];
    let ad = DMatrix::from_row_slice(2, 2, &[0.1, 0.4, -0.3, 0.5]);
    let bd = DMatrix::from_row_slice(2, 1, &[0.2, 1.0]);
    for order in [1usize, 3, 6] {
        let mut rng = Rng::new(order as u64);
        let k = 3 * n;
        let mut mean = DMatrix::<f64>::zeros(k, k);
        let draws = 2000;
        for _ in 0..draws {
            let x0 = DMatrix::from_fn(n, samples + 1, |i, _| sigma[i] * rng.normal());
            let u0 = DMatrix::from_fn(1, samples, |_, _| rng.normal());
            let (chi, _) = reference::chi_and_u(&x0, &u0, &ad, &bd, order).unwrap();
            mean += chi.transpose() * &chi;
        }
        mean /= draws as f64;
        let want = expected_noise_gram(&ad, &bd, &sigma, samples - order + 1, order);
        let rel = (&mean - &want).norm() / want.norm();
        assert!(rel < 0.02, "M = {order}: the formula is {rel:.3} away from the Monte Carlo mean");
        // And the lag term matters: without it the M = 6 formula is visibly off.
        if order == 6 {
            let no_lag = expected_noise_gram(&ad, &bd, &sigma, samples - order + 1, 1) / 6.0;
            assert!((&mean - &no_lag).norm() / want.norm() > 0.05);
        }
    }
}

fn median_pole_error(method: Method, prefilter: bool, seeds: usize) -> f64 {
    let mut c = ddpp::Config::default();
    c.solver.method = method;
    c.solver.prefilter.enabled = prefilter;
    let mc = ddpp::studies::montecarlo(&c, seeds, ddpp::studies::Vary::Both, None).unwrap();
    let id = mc.solves.iter().find(|s| s.id.method == method && (s.id.prefilter_order > 1) == prefilter).unwrap();
    id.subsystems[0].metrics[0].unwrap().median
}

#[test]
fn under_the_papers_noise_each_estimator_beats_plain_ls() {
    let seeds = 12;
    let ls = median_pole_error(Method::Ls, false, seeds);
    for method in [Method::Bcls, Method::Mixed, Method::Wtls] {
        let got = median_pole_error(method, false, seeds);
        assert!(got < 0.8 * ls, "{method:?}: median δλ(Ad1) {got} vs LS {ls}");
    }
}

#[test]
fn the_noise_levels_are_recovered_from_the_record() {
    for (seed, sigma) in [(1u64, [0.01, 0.003, 0.0]), (2, [0.05, 0.05, 0.05]), (3, [0.0, 0.02, 0.0])] {
        let (_, _, x0, u0) = record(seed, 3, 800, &sigma);
        let e = estimate_noise(&x0, &u0).unwrap();
        assert!(e.converged, "{e:?}");
        for (got, want) in e.std.iter().zip(sigma) {
            let top = sigma.iter().copied().fold(0.0, f64::max);
            // 800 samples: about 10 % statistical error on the larger σ, more on a smaller one.
            assert!((got - want).abs() < 0.25 * want + 0.08 * top, "σ {want} estimated as {got} ({:?})", e.std);
        }
    }
}
