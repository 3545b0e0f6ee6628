//! The identified controllers on the nonlinear plant: verdicts for a stabilising and a
//! destabilising gain, the linear model's response beside the nonlinear one, and the validation
//! in pieces (a plan, one trajectory per gain, the checked adoption of trajectories computed
//! elsewhere) giving exactly the one-call result. Native and wasm32.

#[cfg(target_arch = "wasm32")]
use wasm_bindgen_test::wasm_bindgen_test as test;

use ddpp::studies::{apply_gains, validate_gains, ComputedRun, GainKind, ValidationPlan, ValidationSettings};
use ddpp::config::IntegratorKind;
use ddpp::Config;

#[test]
fn the_initial_and_the_model_based_gains_keep_the_robot_up_and_settle() {
    let c = Config::default();
    let r = ddpp::run(&c).unwrap();
    let v = validate_gains(&c, &r, &ValidationSettings::default()).unwrap();
    let labels: Vec<&str> = v.runs.iter().map(|r| r.label.as_str()).collect();
    assert_eq!(&labels[..2], &["model", "F0"]);
    for run in v.runs.iter().filter(|r| r.kind != GainKind::Identified) {
        let verdict = run.verdict;
        assert!(verdict.stays_up, "{}: {verdict:?}", run.label);
        assert!(verdict.settling_time.is_some_and(|t| t < 10.0), "{}: {verdict:?}", run.label);
        assert!(verdict.late_peak_deg.is_some_and(|p| p < 5.0), "{}: the swing left after 1 s is below the tilt: {verdict:?}", run.label);
    }
    // Every solve of the default run produced a gain for both subsystems.
    assert!(v.skipped.is_empty(), "{:?}", v.skipped);
    assert_eq!(v.runs.len(), 2 + r.subsystems[0].solves.len());
    for run in &v.runs {
        assert_eq!(run.states.len(), run.theta_b_linear.len().min(run.states.len()));
        eprintln!("{:>10} {:?}", run.label, run.verdict);
    }
}

#[test]
fn a_destabilising_gain_falls_and_says_when() {
    let c = Config::default();
    // No feedback: the upright body is unstable (open-loop eigenvalue 1.78 per sample).
    let run = apply_gains(&c, "zero", [&[0.0; 4], &[0.0; 2]], &ValidationSettings::default()).unwrap();
    let t = run.verdict.fall_time.expect("the robot must fall");
    assert_eq!(run.verdict.late_peak_deg, None, "no late peak after a fall");
    // its prediction (the true linear model, for a gain given by hand) diverges too
    assert!(!run.verdict.model_stays_up);
    assert!(!run.verdict.stays_up && t > 0.0 && t < 3.0, "{:?}", run.verdict);
    // The simulation stops once the body is past 90°, the linear model keeps growing.
    assert!(run.states.len() < run.theta_b_linear.len());
    assert!(run.theta_b_linear.last().unwrap().abs() > 1.0);
    // The sign-flipped initial gain falls too.
    let f = &c.initial_gain;
    let flipped: Vec<f64> = f.sub1.iter().map(|x| -x).collect();
    let run = apply_gains(&c, "flipped", [&flipped, &f.sub2], &ValidationSettings::default()).unwrap();
    assert!(!run.verdict.stays_up, "{:?}", run.verdict);
}

#[test]
fn a_gain_whose_model_is_unstable_but_stays_in_bound_over_the_horizon_is_not_called_fine() {
    // On the true linear model (the model of a gain given by hand), F places one pole at 1.002,
    // just outside the unit circle, and three fast ones: over a 1 s horizon the prediction from a
    // 5° tilt stays far inside the 30° bound, yet the model's closed loop is unstable.
    let c = Config::default();
    let v = c.validate().unwrap();
    let truth = &ddpp::experiment::models(&v).unwrap().truth[0];
    let poles: Vec<ddpp::linalg::C64> = [1.002, 0.5, 0.6, 0.7].iter().map(|&r| ddpp::linalg::C64::new(r, 0.0)).collect();
    let f = ddpp::design::place(&truth.a, &truth.b, &poles).unwrap();
    let radius = ddpp::design::spectral_radius(&(&truth.a + &truth.b * &f)).unwrap();
    assert!((radius - 1.002).abs() < 1e-6, "{radius}");
    let s = ValidationSettings { tilt_deg: 5.0, horizon: 1.0, bound_deg: 30.0 };
    let f1: Vec<f64> = f.iter().copied().collect();
    let run = apply_gains(&c, "unstable", [&f1, &c.initial_gain.sub2], &s).unwrap();
    let bound = 30f64.to_radians();
    assert!(run.theta_b_predicted.iter().all(|t| t.abs() <= bound), "the prediction leaves the bound: pick a shorter horizon");
    assert!(run.verdict.model_within_bound && !run.verdict.model_stays_up, "{:?}", run.verdict);
    assert!(ddpp::studies::model_reading(&run.verdict).starts_with("the model's prediction stays within the bound over the horizon, but its closed loop is unstable"));
    // the same placement with the slow pole at 0.998 is fine
    let poles: Vec<ddpp::linalg::C64> = [0.998, 0.5, 0.6, 0.7].iter().map(|&r| ddpp::linalg::C64::new(r, 0.0)).collect();
    let f1: Vec<f64> = ddpp::design::place(&truth.a, &truth.b, &poles).unwrap().iter().copied().collect();
    let run = apply_gains(&c, "stable", [&f1, &c.initial_gain.sub2], &s).unwrap();
    assert!(run.verdict.model_within_bound && run.verdict.model_stays_up, "{:?}", run.verdict);
}

#[test]
fn for_a_small_tilt_the_nonlinear_response_follows_the_linear_model() {
    let c = Config::default();
    let s = ValidationSettings { tilt_deg: 0.5, horizon: 5.0, bound_deg: 30.0 };
    let f = &c.initial_gain;
    let run = apply_gains(&c, "F0", [&f.sub1, &f.sub2], &s).unwrap();
    let theta0 = 0.5f64.to_radians();
    let worst = run.states.iter().zip(&run.theta_b_linear).map(|(x, l)| (x[1] - l).abs()).fold(0.0, f64::max);
    assert!(worst < 0.02 * theta0, "nonlinear vs linear θb differ by {worst} rad");
    // At a large tilt the nonlinearity shows.
    let big = ValidationSettings { tilt_deg: 25.0, horizon: 5.0, bound_deg: 60.0 };
    let run = apply_gains(&c, "F0", [&f.sub1, &f.sub2], &big).unwrap();
    let worst_big = run.states.iter().zip(&run.theta_b_linear).map(|(x, l)| (x[1] - l).abs()).fold(0.0, f64::max) / 25f64.to_radians();
    assert!(worst_big > 10.0 * worst / theta0, "{worst_big} vs {}", worst / theta0);
}

#[test]
fn validation_settings_are_checked_with_named_fields() {
    let c = Config::default();
    let r = ddpp::run(&c).unwrap();
    for (s, field) in [
        (ValidationSettings { tilt_deg: 0.0, ..Default::default() }, "validation.tiltDeg"),
        (ValidationSettings { tilt_deg: f64::NAN, ..Default::default() }, "validation.tiltDeg"),
        (ValidationSettings { horizon: 1e9, ..Default::default() }, "validation.horizon"),
        (ValidationSettings { bound_deg: 4.0, ..Default::default() }, "validation.boundDeg"),
    ] {
        let e = validate_gains(&c, &r, &s).unwrap_err().to_string();
        assert!(e.starts_with(field), "{e}");
    }
}

#[test]
fn a_horizon_that_would_take_too_long_is_refused_before_it_runs() {
    // h = 1e-3 s with the RK4 reference: 10 s is 10 000 samples × 40 substeps = 400 000 steps
    // per gain, above the cap.
    let mut c = Config { sampling_period: 1e-3, ..Config::default() };
    c.experiment.samples = 4000;
    c.experiment.window.length = 3000;
    c.experiment.integrator = IntegratorKind::Rk4;
    let r = ddpp::run(&c).unwrap();
    let e = validate_gains(&c, &r, &ValidationSettings::default()).unwrap_err().to_string();
    assert!(e.starts_with("validation.horizon") && e.contains("40 RK4 substeps is 400000 integration steps") && e.contains("at most 200000"), "{e}");
    let f = &c.initial_gain;
    assert!(apply_gains(&c, "F0", [&f.sub1, &f.sub2], &ValidationSettings::default()).is_err());
    // at the cap it runs: 5 s at h = 1e-3 is 200 000 steps
    let ok = ValidationSettings { horizon: 5.0, ..Default::default() };
    assert!(validate_gains(&c, &r, &ok).is_ok());
    // The exponential integrator's 7 steps count 2 each: 10 s is 140 000 and runs, 20 s is
    // 280 000 and is refused.
    c.experiment.integrator = IntegratorKind::Exponential;
    let r = ddpp::run(&c).unwrap();
    assert!(validate_gains(&c, &r, &ValidationSettings::default()).is_ok());
    let long = ValidationSettings { horizon: 20.0, ..Default::default() };
    let e = validate_gains(&c, &r, &long).unwrap_err().to_string();
    assert!(e.starts_with("validation.horizon") && e.contains("7 exponential steps (2 each) is 280000 integration steps"), "{e}");
}

/// The runs of `plan`, computed as a worker computes them (one trajectory per gain).
fn computed(plan: &ValidationPlan) -> Vec<ComputedRun> {
    (0..plan.len()).map(|i| plan.trajectory(i).unwrap()).collect()
}

/// The message of a refused adoption.
fn refusal(plan: &ValidationPlan, runs: Vec<ComputedRun>) -> String {
    plan.adopt(runs, plan.skipped()).unwrap_err().to_string()
}

#[test]
fn a_plan_run_gain_by_gain_and_adopted_gives_exactly_the_one_call_result() {
    let c = Config::default();
    let r = ddpp::run(&c).unwrap();
    let s = ValidationSettings { tilt_deg: -7.0, horizon: 30.0, bound_deg: 30.0 };
    let whole = validate_gains(&c, &r, &s).unwrap();
    let plan = ValidationPlan::new(&c, &r, &s).unwrap();
    assert_eq!(plan.len(), whole.runs.len());
    assert_eq!(plan.samples() + 1, whole.time.len());
    assert_eq!((0..plan.len()).map(|i| plan.label(i).unwrap()).collect::<Vec<_>>(), whole.runs.iter().map(|r| r.label.as_str()).collect::<Vec<_>>());
    assert!(plan.label(plan.len()).is_none() && plan.trajectory(plan.len()).is_none());
    // Every field equal (PartialEq on the whole result, floats included): the trajectories are
    // the same code's, the linear responses and the verdicts are derived from them the same way.
    assert_eq!(plan.adopt(computed(&plan), plan.skipped()).unwrap(), whole);
    let by_run = plan.finish((0..plan.len()).map(|i| plan.run(i).unwrap()).collect());
    assert_eq!(by_run, whole);
}

#[test]
fn the_same_configuration_run_twice_gives_the_same_gains_to_the_last_bit() {
    // What lets the page's lab adopt a worker's trajectories: the worker runs the configuration
    // on screen again and must find the same gains (bit for bit), here with noise, a prefilter
    // and every solve.
    let c = Config::default();
    let s = ValidationSettings::default();
    let first = ValidationPlan::new(&c, &ddpp::run(&c).unwrap(), &s).unwrap();
    let again = ValidationPlan::new(&c, &ddpp::run(&c).unwrap(), &s).unwrap();
    for (a, b) in computed(&first).iter().zip(computed(&again)) {
        assert_eq!(a.label, b.label);
        for (x, y) in a.gains.iter().flatten().zip(b.gains.iter().flatten()) {
            assert_eq!(x.to_bits(), y.to_bits(), "{}", a.label);
        }
    }
    assert!(first.adopt(computed(&again), again.skipped()).is_ok());
}

#[test]
fn runs_of_another_configuration_setting_or_gain_are_refused_and_say_why() {
    let c = Config::default();
    let r = ddpp::run(&c).unwrap();
    let s = ValidationSettings { horizon: 20.0, ..Default::default() };
    let plan = ValidationPlan::new(&c, &r, &s).unwrap();
    let good = computed(&plan);
    let field = |e: &str| assert!(e.starts_with("validation result "), "{e}");

    // another configuration (ten times the noise): other identified gains
    let mut noisy = c.clone();
    noisy.experiment.noise_scale = 10.0;
    let foreign = ValidationPlan::new(&noisy, &ddpp::run(&noisy).unwrap(), &s).unwrap();
    let e = refusal(&plan, computed(&foreign));
    field(&e);
    assert!(e.contains("run LS: its gain F1 is not the one of the result on screen"), "{e}");
    // another tilt: the same gains, another start
    let tilted = ValidationPlan::new(&c, &r, &ValidationSettings { tilt_deg: 6.0, ..s }).unwrap();
    let e = refusal(&plan, computed(&tilted));
    assert!(e.contains("run model: its trajectory does not start from the tilt of these settings"), "{e}");
    // another horizon: too long a trajectory
    let longer = ValidationPlan::new(&c, &r, &ValidationSettings { horizon: 30.0, ..s }).unwrap();
    assert!(refusal(&plan, computed(&longer)).contains("2 to 201 samples"));
    // one run fewer, or in another order
    let e = refusal(&plan, good[1..].to_vec());
    assert!(e.contains(&format!("has {} runs where the result on screen has {} gains", good.len() - 1, good.len())), "{e}");
    let mut swapped = good.clone();
    swapped.swap(0, 1);
    assert!(refusal(&plan, swapped).contains("run F0: is not the gain model of the result on screen"));
    // a gain one ulp off
    let mut ulp = good.clone();
    ulp[2].gains[1][0] = f64::from_bits(ulp[2].gains[1][0].to_bits() + 1);
    assert!(refusal(&plan, ulp).contains("its gain F2 is not the one"));
    // the trajectory of another gain under this one's label and gains
    let mut other = good.clone();
    other[3].states = good[4].states.clone();
    assert!(refusal(&plan, other).contains("is not the robot's under this gain"));
    // one state changed in the middle of a trajectory
    let mut nudged = good.clone();
    let k = 6 * (plan.samples() / 2) + 1;
    nudged[0].states[k] = f64::from_bits(nudged[0].states[k].to_bits() + 1);
    let e = refusal(&plan, nudged);
    assert!(e.contains("is not the robot's under this gain"), "{e}");
    // cut short, or not whole samples
    let mut cut = good.clone();
    cut[1].states.truncate(6 * 50);
    assert!(refusal(&plan, cut).contains("ends at sample 49 of 200 without a fall"));
    let mut ragged = good.clone();
    ragged[1].states.pop();
    assert!(refusal(&plan, ragged).contains("6 per sample"));
    // other skipped solves
    let e = plan.adopt(good.clone(), &[("TLS".into(), "no gain".into())]).unwrap_err().to_string();
    assert!(e.contains("skips other solves"), "{e}");
    // and the untouched runs are taken
    assert!(plan.adopt(good, plan.skipped()).is_ok());
}

#[test]
fn a_trajectory_that_goes_on_after_the_fall_is_refused() {
    let c = Config::default();
    let r = ddpp::run(&c).unwrap();
    let s = ValidationSettings::default();
    let plan = ValidationPlan::new(&c, &r, &s).unwrap();
    let mut runs = computed(&plan);
    // A sample past the fall angle in the middle: the simulation would have stopped there.
    let k = 6 * 40 + 1;
    runs[0].states[k] = 2.0;
    let e = refusal(&plan, runs);
    assert!(e.contains("goes on after the fall at sample 40"), "{e}");
}

#[test]
fn the_late_peak_is_the_largest_tilt_from_one_second_on() {
    let c = Config::default();
    let r = ddpp::run(&c).unwrap();
    let s = ValidationSettings::default();
    let v = validate_gains(&c, &r, &s).unwrap();
    let mut checked = 0;
    for run in v.runs.iter().filter(|r| r.verdict.stays_up) {
        // derived here from the trajectory and the time axis: every sample at t ≥ 1 s
        let want = run.states.iter().zip(&v.time).filter(|(_, t)| **t >= 1.0 - 1e-9).map(|(x, _)| x[1].abs().to_degrees()).fold(0.0, f64::max);
        let got = run.verdict.late_peak_deg.expect("a run that stays up has a late peak");
        assert!((got - want).abs() < 1e-12, "{}: {got} vs {want}", run.label);
        // it is not the initial tilt (which the overall peak always is for these gains)
        let overall = run.states.iter().map(|x| x[1].abs().to_degrees()).fold(0.0, f64::max);
        assert!((overall - s.tilt_deg).abs() < 1e-9 && got < overall, "{}: {got} vs {overall}", run.label);
        checked += 1;
    }
    assert!(checked >= 2, "{checked}");
    assert_eq!(ddpp::studies::LATE_PEAK_FROM, 1.0);
    // a horizon shorter than 1 s has none
    let short = validate_gains(&c, &r, &ValidationSettings { horizon: 0.5, ..s }).unwrap();
    assert!(short.runs.iter().all(|r| r.verdict.late_peak_deg.is_none()));
}

#[test]
fn each_gain_is_predicted_by_the_model_it_was_designed_on() {
    let c = Config::default();
    let r = ddpp::run(&c).unwrap();
    let v = validate_gains(&c, &r, &ValidationSettings::default()).unwrap();
    let sub1 = &r.subsystems[0];
    // the model-based gain: the true linear model
    assert_eq!(v.runs[0].theta_b_predicted, v.runs[0].theta_b_linear);
    for run in v.runs.iter().filter(|r| r.kind == GainKind::Identified) {
        let solve = sub1.solves.iter().find(|s| s.label == run.label).and_then(|s| s.outcome.as_ref()).expect("the solve");
        // x(k+1) = (Â + B̂ F1) x(k) from the tilt, written out here
        let mut x = [0.0, ddpp::studies::ValidationSettings::default().tilt_deg.to_radians(), 0.0, 0.0];
        let mut want = vec![x[1]];
        for _ in 1..v.time.len() {
            let u: f64 = (0..4).map(|j| solve.f[0][j] * x[j]).sum();
            let next: Vec<f64> = (0..4).map(|i| (0..4).map(|j| solve.a[i][j] * x[j]).sum::<f64>() + solve.b[i][0] * u).collect();
            x.copy_from_slice(&next);
            want.push(x[1]);
        }
        assert_eq!(run.theta_b_predicted.len(), want.len());
        let worst = run.theta_b_predicted.iter().zip(&want).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(worst < 1e-12, "{}: {worst}", run.label);
        let bounded = want.iter().all(|t| t.abs() <= 30f64.to_radians());
        assert_eq!(run.verdict.model_stays_up, bounded, "{}", run.label);
        // the identified model with its own gain has the desired poles: it says "fine"
        assert!(run.verdict.model_stays_up, "{}", run.label);
    }
}

#[test]
fn at_ten_times_the_noise_the_model_says_it_is_fine_and_the_robot_falls() {
    let mut c = Config::default();
    c.experiment.noise_scale = 10.0;
    let r = ddpp::run(&c).unwrap();
    let v = validate_gains(&c, &r, &ValidationSettings::default()).unwrap();
    let misled: Vec<&str> = v.runs.iter().filter(|r| r.verdict.model_stays_up && !r.verdict.stays_up).map(|r| r.label.as_str()).collect();
    assert!(!misled.is_empty(), "some identified gain falls while its model says it is fine");
    let bound = ValidationSettings::default().bound_deg.to_radians();
    let horizon = v.time.len();
    let sub1 = &r.subsystems[0];
    for run in &v.runs {
        // What the robot did, from its trajectory: every sample of the horizon there (no stop at
        // a fall) with |θb| within the bound.
        let theta_b: Vec<f64> = run.states.data.chunks(6).map(|x| x[1]).collect();
        let robot_up = theta_b.len() == horizon && theta_b.iter().all(|t| t.abs() <= bound);
        assert_eq!(run.verdict.stays_up, robot_up, "{}", run.label);
        // What an identified gain's model says, recomputed from (Â1, B̂1, F1) here: its closed
        // loop has the desired poles (inside the unit circle, checked), so "fine" is a bounded
        // prediction.
        if run.kind == GainKind::Identified {
            let solve = sub1.solves.iter().find(|s| s.label == run.label).and_then(|s| s.outcome.as_ref()).expect("the solve");
            let m = |rows: &Vec<Vec<f64>>| nalgebra::DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j]);
            let radius = ddpp::design::spectral_radius(&(m(&solve.a) + m(&solve.b) * m(&solve.f))).unwrap();
            assert!(radius < 1.0, "{}: ρ(Â1 + B̂1 F1) = {radius}", run.label);
            let mut x = [0.0, ValidationSettings::default().tilt_deg.to_radians(), 0.0, 0.0];
            let mut fine = x[1].abs() <= bound;
            for _ in 1..horizon {
                let u: f64 = (0..4).map(|j| solve.f[0][j] * x[j]).sum();
                let next: Vec<f64> = (0..4).map(|i| (0..4).map(|j| solve.a[i][j] * x[j]).sum::<f64>() + solve.b[i][0] * u).collect();
                x.copy_from_slice(&next);
                fine &= x[1].is_finite() && x[1].abs() <= bound;
            }
            assert_eq!(run.verdict.model_stays_up, fine, "{}", run.label);
        }
        let want = match (run.verdict.model_stays_up, run.verdict.stays_up) {
            (true, false) => "the model says it is fine, the robot falls",
            (true, true) => "the model says it is fine, and the robot stays up",
            (false, false) => "the model predicts the fall too",
            (false, true) => "the model predicts a fall, the robot stays up",
        };
        assert_eq!(ddpp::studies::model_reading(&run.verdict), want);
    }
}
