//! The robot presets ("what if the robot is heavier?"): each one is the robot it says it is, runs
//! an experiment whose gain keeps the body up, and its identified gain places the poles. Native
//! and wasm32.

#[cfg(target_arch = "wasm32")]
use wasm_bindgen_test::wasm_bindgen_test as test;

use ddpp::config::{preset, robot_settings, Config, PerSubsystem};
use ddpp::design::{lqr_design, spectral_radius, LqrWeights};
use ddpp::robot::{discrete_models, presets, RobotParams, PARAMETERS, PRESET_IDS};
use nalgebra::DMatrix;

/// Largest |z| of A + B F on `robot`'s models with the inertias divided by `divisor`, per subsystem.
fn radii(robot: &RobotParams, divisor: f64, gain: &PerSubsystem<Vec<f64>>) -> [f64; 2] {
    let m = discrete_models(robot, divisor, 0.1).unwrap();
    let g = [&gain.sub1, &gain.sub2];
    [0, 1].map(|s| spectral_radius(&(&m[s].a + &m[s].b * DMatrix::from_row_slice(1, g[s].len(), g[s]))).unwrap())
}

#[test]
fn each_preset_changes_only_the_parameters_it_names() {
    let paper = RobotParams::default();
    let ps = presets();
    assert_eq!(ps.iter().map(|p| p.id).collect::<Vec<_>>(), PRESET_IDS.to_vec());
    let json = |p: &RobotParams| serde_json::to_value(p).unwrap();
    let changed = |p: &RobotParams| -> Vec<String> {
        let (a, b) = (json(p), json(&paper));
        PARAMETERS.iter().filter(|i| a[i.key] != b[i.key]).map(|i| i.key.to_string()).collect()
    };
    let by = |id: &str| ps.iter().find(|p| p.id == id).unwrap().params.clone();
    assert!(changed(&by("paper")).is_empty());
    assert_eq!(changed(&by("heavier")), ["bodyMass", "bodyPitchInertia", "bodyYawInertia"]);
    assert_eq!(by("heavier").body_mass, 1.0);
    assert_eq!(changed(&by("smaller-wheels")), ["wheelRadius", "wheelInertia"]);
    assert!((by("smaller-wheels").wheel_radius - 0.02).abs() < 1e-15);
    assert_eq!(changed(&by("taller")), ["bodyLength", "bodyPitchInertia"]);
    for p in &ps {
        p.params.validate().unwrap();
    }
    // PARAMETERS names every field of RobotParams, in order.
    let keys: Vec<String> = json(&paper).as_object().unwrap().keys().cloned().collect();
    let mut listed: Vec<String> = PARAMETERS.iter().map(|i| i.key.to_string()).collect();
    listed.sort();
    let mut sorted = keys.clone();
    sorted.sort();
    assert_eq!(listed, sorted);
    let e = ddpp::robot::preset("giant").unwrap_err().to_string();
    assert!(e.starts_with("robotPreset") && e.contains("giant"), "{e}");
    let e = Config::default().with_robot_preset("__proto__").unwrap_err().to_string();
    assert!(e.starts_with("robotPreset"), "{e}");
}

#[test]
fn a_taller_body_falls_slower_and_its_unstable_pole_moves_in() {
    // An inverted pendulum's unstable pole is about sqrt(g/l_eff): a higher centre of gravity
    // (with the pitch inertia of a taller body) gives a slower fall, so a smaller z = e^{sh}.
    let outer = |p: &RobotParams| {
        let m = discrete_models(p, 1.0, 0.1).unwrap();
        ddpp::linalg::eigenvalues(&m[0].a).unwrap().iter().map(|z| z.norm()).fold(0.0, f64::max)
    };
    let taller = ddpp::robot::preset("taller").unwrap().params;
    assert!(outer(&taller) < outer(&RobotParams::default()), "{} vs {}", outer(&taller), outer(&RobotParams::default()));
}

#[test]
fn the_paper_gain_is_kept_where_it_stabilises_and_an_lqr_gain_designed_where_it_does_not() {
    let base = Config::default();
    let settings = robot_settings(&base).unwrap();
    assert_eq!(settings.len(), PRESET_IDS.len());
    for s in &settings {
        let paper_radii = [radii(&s.robot, 1.0, &base.initial_gain), radii(&s.robot, 1.1, &base.initial_gain)];
        let paper_stabilises = paper_radii.iter().flatten().all(|r| *r < 1.0);
        if paper_stabilises {
            assert_eq!(s.gain_source, "config", "{}", s.id);
            assert_eq!(s.initial_gain, base.initial_gain, "{}", s.id);
        } else {
            assert_eq!(s.gain_source, "lqr", "{}: {paper_radii:?}", s.id);
            let d = lqr_design(&s.robot, 1.1, 0.1, &LqrWeights::default()).unwrap();
            assert_eq!(s.initial_gain.sub1, d.initial_gain.sub1, "{}", s.id);
            assert_eq!(s.initial_gain.sub2, d.initial_gain.sub2, "{}", s.id);
        }
        let r = radii(&s.robot, 1.0, &s.initial_gain);
        assert!(r.iter().all(|x| *x < 1.0), "{}: the gain does not stabilise the true model: {r:?}", s.id);
        assert_eq!(s.true_spectral_radius, r, "{}", s.id);
    }
    // The paper's gain is the paper's robot's.
    assert_eq!(settings[0].gain_source, "config");
    // The stored gains are the LQR design on each preset's nominal model, recomputed here.
    for (id, g1, g2) in ddpp::config::PRESET_GAINS {
        let d = lqr_design(&ddpp::robot::preset(id).unwrap().params, 1.1, 0.1, &LqrWeights::default()).unwrap();
        for (a, b) in d.initial_gain.sub1.iter().chain(&d.initial_gain.sub2).zip(g1.iter().chain(&g2)) {
            assert!((a - b).abs() <= 1e-9 * b.abs(), "{id}: stored {b}, designed {a}");
        }
    }
    // A gain that stabilises nothing (zero feedback leaves the pitch unstable): the preset with a
    // stored gain takes it, the others are refused naming initialGain, never run to a fall.
    let zero = Config { initial_gain: PerSubsystem { sub1: vec![0.0; 4], sub2: vec![0.0; 2] }, ..Config::default() };
    let e = robot_settings(&zero).unwrap_err().to_string();
    assert!(e.starts_with("initialGain") && e.contains("does not stabilise the robot preset \"paper\""), "{e}");
    let c = zero.with_robot_preset("paper").unwrap_err().to_string();
    assert!(c.starts_with("initialGain"), "{c}");
    let taller = zero.with_robot_preset("taller").unwrap();
    assert_eq!(taller.initial_gain.sub1, ddpp::config::PRESET_GAINS[0].1.to_vec());
}

#[test]
fn every_preset_runs_and_its_identified_gain_places_the_poles_at_zero_noise() {
    // Column (a): LS on noiseless data, where δλ(Ad) is small for the paper's robot.
    let base = preset("a").unwrap().config;
    for id in PRESET_IDS {
        let c = base.clone().with_robot_preset(id).unwrap();
        let v = c.validate().unwrap();
        let r = ddpp::run(&c).unwrap_or_else(|e| panic!("{id}: {e}"));
        for s in 0..2 {
            let m = r.selected_metrics(s).unwrap();
            assert!(m.pole_error < 2e-3, "{id}: δλ(Ad{}) = {}", s + 1, m.pole_error);
            // The models the page shows: the nominal one is the robot's with J ÷ 1.1.
            let nominal = discrete_models(&c.robot, c.nominal_inertia_divisor, c.sampling_period).unwrap();
            let sub = &r.subsystems[s];
            for (i, row) in sub.nominal_model.a.iter().enumerate() {
                for (j, x) in row.iter().enumerate() {
                    assert_eq!(*x, nominal[s].a[(i, j)], "{id}");
                }
            }
            let trace: f64 = sub.nominal_poles.iter().map(|p| p[0]).sum();
            assert!((trace - nominal[s].a.trace()).abs() < 1e-9, "{id}: Σ nominal poles {trace} vs tr A {}", nominal[s].a.trace());
            assert!(v.initial_gain[s].ncols() == sub.states.len());
        }
    }
}
