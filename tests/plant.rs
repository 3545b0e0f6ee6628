//! The identified controllers on the nonlinear plant: verdicts for a stabilising and a
//! destabilising gain, and the linear model's response beside the nonlinear one.
//! Native and wasm32.

#[cfg(target_arch = "wasm32")]
use wasm_bindgen_test::wasm_bindgen_test as test;

use ddpp::studies::{apply_gains, validate_gains, GainKind, ValidationSettings};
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
        assert!(verdict.peak_deg >= 5.0 - 1e-9 && verdict.peak_deg < 30.0);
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
    // h = 1e-3 s: 10 s is 10 000 samples × 40 substeps = 400 000 steps per gain, above the cap.
    let mut c = Config { sampling_period: 1e-3, ..Config::default() };
    c.experiment.samples = 4000;
    c.experiment.window.length = 3000;
    let r = ddpp::run(&c).unwrap();
    let e = validate_gains(&c, &r, &ValidationSettings::default()).unwrap_err().to_string();
    assert!(e.starts_with("validation.horizon") && e.contains("400000 integration steps") && e.contains("at most 200000"), "{e}");
    let f = &c.initial_gain;
    assert!(apply_gains(&c, "F0", [&f.sub1, &f.sub2], &ValidationSettings::default()).is_err());
    // at the cap it runs: 5 s at h = 1e-3 is 200 000 steps
    let ok = ValidationSettings { horizon: 5.0, ..Default::default() };
    assert!(validate_gains(&c, &r, &ok).is_ok());
}
