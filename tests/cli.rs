//! The `ddpp` command-line tool, run as a process (native only).
#![cfg(not(target_arch = "wasm32"))]

use std::io::Write;
use std::process::{Command, Stdio};

use serde_json::Value;

fn ddpp(args: &[&str], stdin: Option<&str>) -> (i32, String, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_ddpp"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    if let Some(s) = stdin {
        // A command that refuses its flags exits before reading its input: a closed pipe is
        // then the expected outcome, not a failure of the test.
        if let Err(e) = child.stdin.take().unwrap().write_all(s.as_bytes()) {
            assert_eq!(e.kind(), std::io::ErrorKind::BrokenPipe, "writing standard input: {e}");
        }
    }
    drop(child.stdin.take());
    let out = child.wait_with_output().unwrap();
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stdout).into_owned(), String::from_utf8_lossy(&out.stderr).into_owned())
}

#[test]
fn table2_json_has_every_column_and_metric_and_the_exact_initial_column() {
    let (code, out, err) = ddpp(&["table2", "--seeds", "3", "--json"], None);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["seeds"], 3);
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 60);
    for r in rows {
        for key in ["column", "metric", "paper", "median", "p10", "p90"] {
            assert!(r.get(key).is_some(), "{r}");
        }
    }
    let initial_dg1 = rows.iter().find(|r| r["column"] == "initial" && r["metric"] == "dG1").unwrap();
    assert!((initial_dg1["median"].as_f64().unwrap() - 42.333).abs() < 5e-4);
    assert!((initial_dg1["p10"].as_f64().unwrap() - initial_dg1["p90"].as_f64().unwrap()).abs() < 1e-12);
}

#[test]
fn table2_text_layout_lists_paper_and_ours() {
    let (code, out, _) = ddpp(&["table2", "--seeds", "2", "--target", "nominal"], None);
    assert_eq!(code, 0);
    assert!(out.contains("nominal design") && out.contains("dlAd1") && out.contains("paper") && out.contains("ours"));
}

#[test]
fn bad_arguments_exit_non_zero_with_one_line_naming_the_argument() {
    for (args, name) in [
        (vec!["table2", "--seeds", "zero"], "--seeds"),
        (vec!["table2", "--seeds", "0"], "--seeds"),
        (vec!["table2", "--target", "modal"], "--target"),
        (vec!["table2", "--bogus"], "--bogus"),
        (vec!["sweep", "--prefilter-order", "5..2"], "--prefilter-order"),
        (vec!["sweep", "--prefilter-order", "x"], "--prefilter-order"),
        (vec!["frobnicate"], "frobnicate"),
        (vec!["simulate", "/nonexistent/config.json"], "/nonexistent/config.json"),
        (vec!["run", "--preset", "z"], "preset"),
    ] {
        let (code, _, err) = ddpp(&args, None);
        assert_ne!(code, 0, "{args:?}");
        let first = err.lines().next().unwrap_or("");
        assert!(first.starts_with("error: ") && first.contains(name), "{args:?}: {err}");
    }
}

#[test]
fn simulate_rejects_a_bad_config_naming_the_field() {
    let (code, _, err) = ddpp(&["simulate", "-"], Some(r#"{"experiment": {"window": {"length": 0}}}"#));
    assert_ne!(code, 0);
    assert!(err.lines().next().unwrap().contains("experiment.window.length"), "{err}");
    let (code, _, err) = ddpp(&["simulate", "-"], Some(r#"{"experiment": {"noise": 1}}"#));
    assert_ne!(code, 0);
    assert!(err.contains("noise"), "{err}");
}

/// simulate → identify on subsystem 1's window must give exactly what the pipeline computes.
#[test]
fn simulate_then_identify_reproduces_the_pipeline() {
    let (code, out, err) = ddpp(&["simulate", "-"], Some("{}"));
    assert_eq!(code, 0, "{err}");
    let data: Value = serde_json::from_str(&out).unwrap();
    let x = data["x"].as_array().unwrap();
    let u = data["u"].as_array().unwrap();
    assert_eq!(x.len(), 461);
    assert_eq!(u.len(), 460);
    assert_eq!(data["v"].as_array().unwrap().len(), 460);
    assert_eq!(x[0].as_array().unwrap().len(), 6);
    assert!(data["config"]["experiment"]["samples"] == 460);
    let x0: Vec<Vec<f64>> = x[50..=450].iter().map(|r| r.as_array().unwrap()[..4].iter().map(|v| v.as_f64().unwrap()).collect()).collect();
    let u0: Vec<Vec<f64>> = u[50..450].iter().map(|r| vec![r[0].as_f64().unwrap()]).collect();
    let input = serde_json::json!({
        "x0": x0, "u0": u0, "method": "tls", "prefilterOrder": 6, "scaling": "none",
        "poles": [6.0355e-5, 0.5253, 0.5745, 0.7630]
    });
    let (code, out, err) = ddpp(&["identify", "-", "--json"], Some(&input.to_string()));
    assert_eq!(code, 0, "{err}");
    let id: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(id["singularValues"].as_array().unwrap().len(), 21);
    let r = ddpp::run(&ddpp::Config::default()).unwrap();
    let want = &r.subsystems[0].solves.iter().find(|s| s.label == "TLS+PF").unwrap().outcome.as_ref().unwrap().f;
    let got: Vec<f64> = id["f"][0].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    for (g, w) in got.iter().zip(&want[0]) {
        assert!((g - w).abs() <= 1e-9 * w.abs().max(1.0), "{g} vs {w}");
    }
    // Explicit ad/bd give the same answer as the canonical poles.
    let t = &r.subsystems[0].target;
    let input2 = serde_json::json!({"x0": input["x0"], "u0": input["u0"], "ad": t.a, "bd": t.b, "prefilterOrder": 6, "scaling": "none"});
    let (code, out2, _) = ddpp(&["identify", "-", "--json"], Some(&input2.to_string()));
    assert_eq!(code, 0);
    let id2: Value = serde_json::from_str(&out2).unwrap();
    assert_eq!(id["f"], id2["f"]);
}

/// The four-tank process (Berberich et al. 2021, tests/fixtures/benchmarks.json), which neither
/// input controls alone, from a noiseless open-loop record: `identify --target data --poles …`
/// used to refuse it as "not reachable"; it must give the plant and place the poles on it.
#[test]
fn identify_with_the_data_target_places_the_four_tank_poles() {
    let fixture: Value = serde_json::from_str(include_str!("fixtures/benchmarks.json")).unwrap();
    let plant = &fixture["four_tank_dt"];
    let m = |key: &str| -> Vec<Vec<f64>> { plant[key].as_array().unwrap().iter().map(|r| r.as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect()).collect() };
    let (a, b) = (m("A"), m("B"));
    let mut rng = ddpp::rng::Rng::new(17);
    let mut x = vec![vec![0.0; 4]];
    let mut u = Vec::new();
    for _ in 0..150 {
        let uk: Vec<f64> = (0..2).map(|_| 2.0 * rng.uniform() - 1.0).collect();
        let xk = x.last().unwrap().clone();
        x.push((0..4).map(|i| (0..4).map(|j| a[i][j] * xk[j]).sum::<f64>() + (0..2).map(|j| b[i][j] * uk[j]).sum::<f64>()).collect());
        u.push(uk);
    }
    let input = serde_json::json!({"x0": x, "u0": u, "poles": [0.7, 0.75, 0.8, 0.85], "target": "data"});
    let (code, out, err) = ddpp(&["identify", "-", "--target", "data", "--poles", "0.7,0.75,0.8,0.85", "--json"], Some(&input.to_string()));
    assert_eq!(code, 0, "{err}");
    let id: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(id["target"]["kind"], "data");
    for (i, row) in id["a"].as_array().unwrap().iter().enumerate() {
        for (j, v) in row.as_array().unwrap().iter().enumerate() {
            assert!((v.as_f64().unwrap() - a[i][j]).abs() < 1e-10, "A[{i}][{j}] = {v}");
        }
    }
    // eig(A + BF) with the true A, B: the power sums tr(M^k), k = 1 … 4, of a 4 × 4 matrix fix
    // its characteristic polynomial (Newton's identities), so they must equal Σ p^k.
    let f: Vec<Vec<f64>> = id["f"].as_array().unwrap().iter().map(|r| r.as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect()).collect();
    let cl = nalgebra::DMatrix::from_fn(4, 4, |i, j| a[i][j] + (0..2).map(|k| b[i][k] * f[k][j]).sum::<f64>());
    let mut power = nalgebra::DMatrix::<f64>::identity(4, 4);
    let traces: Vec<f64> = (0..4).map(|_| {
        power = &power * &cl;
        power.trace()
    }).collect();
    let poles = [0.7_f64, 0.75, 0.8, 0.85];
    let want: Vec<f64> = (1..=4).map(|k| poles.iter().map(|p| p.powi(k)).sum()).collect();
    for (g, w) in traces.iter().zip(&want) {
        assert!((g - w).abs() < 1e-11, "power sums of eig(A + BF): {traces:?} vs {want:?}");
    }
}

#[test]
fn sweep_reports_each_order_and_marks_the_best() {
    let (code, out, err) = ddpp(&["sweep", "--prefilter-order", "1..4", "--seeds", "3", "--json"], None);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let points = v["points"].as_array().unwrap();
    assert_eq!(points.len(), 4);
    assert_eq!(points[3]["value"], 4.0);
    assert_eq!(v["axis"], "prefilterOrder");
    let labels: Vec<&str> = points[1]["curves"].as_array().unwrap().iter().map(|c| c["label"].as_str().unwrap()).collect();
    assert_eq!(labels, ["LS", "TLS", "TLS+PF", "2-step", "2-step+PF"]);
    assert!(points.iter().all(|p| p["curves"][2]["subsystems"][0]["metrics"][0]["median"].as_f64().unwrap() > 0.0));
    let (code, out, _) = ddpp(&["sweep", "--prefilter-order", "1..3", "--seeds", "2"], None);
    assert_eq!(code, 0);
    assert!(out.contains("smallest median"));
    let (code, out, err) = ddpp(&["sweep", "--noise-scale", "0.5..2:3", "--seeds", "2", "--preset", "b"], None);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("2.000") && out.contains("(current)"), "{out}");
    for (args, name) in [
        (vec!["sweep"], "--prefilter-order"),
        (vec!["sweep", "--noise-scale", "0..1"], "--noise-scale"),
        (vec!["sweep", "--noise-scale", "1..2:x"], "--noise-scale"),
        (vec!["sweep", "--prefilter-order", "1..500"], "--prefilter-order"),
        (vec!["sweep", "--prefilter-order", "1..3", "--threads", "0"], "--threads"),
    ] {
        let (code, _, err) = ddpp(&args, None);
        assert_eq!(code, 2, "{args:?}");
        assert!(err.starts_with(&format!("error: {name}")), "{args:?}: {err}");
    }
}

#[test]
fn montecarlo_and_validate_print_tables_and_json() {
    let (code, out, err) = ddpp(&["montecarlo", "--seeds", "4", "--vary", "both", "--json"], None);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["seeds"], 4);
    assert_eq!(v["solves"].as_array().unwrap().len(), 5);
    assert_eq!(v["solves"][0]["subsystems"][0]["metrics"][0]["n"], 4);
    let (code, out, _) = ddpp(&["montecarlo", "--seeds", "3"], None);
    assert_eq!(code, 0);
    assert!(out.contains("δλ(Ad)1") && out.contains("2-step+PF"), "{out}");
    let (code, _, err) = ddpp(&["montecarlo", "--vary", "weather"], None);
    assert_eq!(code, 2);
    assert!(err.starts_with("error: --vary"), "{err}");
    let (code, out, err) = ddpp(&["validate", "--tilt", "8"], None);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("F0") && out.contains("stays up") && out.contains("8°"), "{out}");
    // the peak from 1 s on (the overall peak is the tilt) and what each gain's model says
    let head = out.lines().nth(1).unwrap_or_default();
    assert!(head.contains("peak |θb| after 1 s") && head.contains("its model says"), "{out}");
    let f0 = out.lines().find(|l| l.starts_with("F0")).unwrap_or_default();
    assert!(f0.ends_with("the model says it is fine, and the robot stays up") && f0.contains('°'), "{f0}");
    let (code, _, err) = ddpp(&["validate", "--tilt", "0"], None);
    assert_eq!(code, 2);
    assert!(err.starts_with("error: --tilt"), "{err}");
}

#[test]
fn defaults_and_presets_round_trip_through_the_config_type() {
    let (_, out, _) = ddpp(&["defaults"], None);
    let c: ddpp::Config = serde_json::from_str(&out).unwrap();
    assert_eq!(c, ddpp::Config::default());
    let (_, out, _) = ddpp(&["presets"], None);
    let p: Vec<ddpp::Preset> = serde_json::from_str(&out).unwrap();
    assert_eq!(p.iter().map(|p| p.id.as_str()).collect::<Vec<_>>(), ddpp::config::COLUMNS.to_vec());
}

#[test]
fn lqr_reproduces_eq64_and_its_output_is_a_config_patch() {
    let (code, out, err) = ddpp(&["lqr"], None);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let printed = [1.5216, 124.181, 2.3915, 18.3089];
    for (g, p) in v["initialGain"]["sub1"].as_array().unwrap().iter().zip(printed) {
        assert!(((g.as_f64().unwrap() - p) / p).abs() < 2e-3, "{g} vs {p}");
    }
    // The patch runs as it is.
    let (code, out, err) = ddpp(&["run", "-"], Some(&out));
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("\"subsystems\""));
    let (code, _, err) = ddpp(&["lqr", "--q1", "1,2,3"], None);
    assert_ne!(code, 0);
    assert!(err.starts_with("error: --q1"), "{err}");
    let (code, _, err) = ddpp(&["lqr", "--r", "0"], None);
    assert_ne!(code, 0);
    assert!(err.starts_with("error: --r"), "{err}");
}

/// The output of `ddpp lqr` as printed before its design moved into `ddpp::design`
/// (tests/fixtures/lqr-*.json, written by that earlier build): byte for byte the same.
#[test]
fn lqr_prints_byte_for_byte_what_it_printed_before_the_design_moved_into_the_core() {
    for (args, fixture) in [
        (vec!["lqr"], include_str!("fixtures/lqr-default.json")),
        (vec!["lqr", "--q1", "1,20,0.5,0", "--q2", "10,1", "--r", "2"], include_str!("fixtures/lqr-custom.json")),
    ] {
        let (code, out, err) = ddpp(&args, None);
        assert_eq!(code, 0, "{args:?}: {err}");
        assert_eq!(out, fixture, "{args:?}");
    }
}

#[test]
fn lqr_with_a_weight_that_leaves_the_robot_unstable_fails_instead_of_printing_f_0() {
    // Q1 = 0: the Riccati iteration "converges" at P = 0, F = 0, an unstable closed loop.
    let (code, out, err) = ddpp(&["lqr", "--q1", "0,0,0,0"], None);
    assert_eq!(code, 2, "{out}");
    assert!(out.is_empty(), "{out}");
    assert!(err.starts_with("error: --q1") && err.contains("stabilis") && err.contains("spectral radius 1.8"), "{err}");
}

#[test]
fn a_huge_window_start_is_an_error_not_a_panic() {
    let (code, _, err) = ddpp(&["run", "-"], Some(r#"{"experiment":{"window":{"start":18446744073709551615}}}"#));
    assert_eq!(code, 2, "{err}");
    assert!(err.starts_with("error: experiment.window.start") && !err.contains("panicked"), "{err}");
}

#[test]
fn malformed_identify_json_names_line_and_column() {
    let (code, _, err) = ddpp(&["identify", "-"], Some("{\n  \"x0\": [[1]],\n  ?\n}"));
    assert_eq!(code, 2);
    assert!(err.starts_with("error: input is not valid JSON") && err.contains("line 3 column 3"), "{err}");
}

#[test]
fn seed_random_draws_fresh_seeds_and_says_which_so_the_run_can_be_reproduced() {
    let (code, out, err) = ddpp(&["simulate", "--preset", "b", "--seed", "random"], None);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let (e, n) = (v["config"]["experiment"]["seeds"]["excitation"].as_u64().unwrap(), v["config"]["experiment"]["seeds"]["noise"].as_u64().unwrap());
    assert!(err.contains(&format!("--seed-excitation {e} --seed-noise {n}")), "{err}");
    // The printed seeds reproduce the data exactly.
    let (_, again, _) = ddpp(&["simulate", "--preset", "b", "--seed-excitation", &e.to_string(), "--seed-noise", &n.to_string()], None);
    assert_eq!(again, out);
    let (_, other, _) = ddpp(&["simulate", "--preset", "b", "--seed", "random"], None);
    assert_ne!(other, out, "two random seeds gave the same data");
    let (code, _, err) = ddpp(&["run", "--seed", "-3"], None);
    assert_eq!(code, 2);
    assert!(err.starts_with("error: --seed must be a whole number"), "{err}");
}

#[test]
fn a_reader_that_closes_the_pipe_early_is_not_a_panic() {
    // `ddpp run | head -c 100`: writing the rest fails with a broken pipe.
    let mut child = Command::new(env!("CARGO_BIN_EXE_ddpp")).args(["run"]).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
    let mut first = [0u8; 100];
    use std::io::Read;
    child.stdout.as_mut().unwrap().read_exact(&mut first).unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(out.status.code(), Some(0), "{err}");
}

const TWO_MASS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/www/samples/two-mass.csv");

#[test]
fn identify_reads_a_csv_by_column_names_and_reports_every_estimator() {
    let (code, out, err) = ddpp(
        &[
            "identify", TWO_MASS, "--states", "p1_m,p2_m,v1_m_s,v2_m_s", "--inputs", "u1_N,u2_N", "--poles", "0.3,0.4+0.1i,0.4-0.1i,0.6", "--method", "bcls",
            "--prefilter-order", "3", "--start", "10", "--length", "500", "--noise-std", "5e-4,?,2e-3,?", "--json",
        ],
        None,
    );
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["label"], "BC-LS+PF");
    assert_eq!((v["data"]["start"].as_u64(), v["data"]["length"].as_u64()), (Some(10), Some(500)));
    assert_eq!(v["estimators"].as_array().unwrap().len(), 14);
    assert_eq!(v["noise"]["estimated"], serde_json::json!([false, true, false, true]));
    assert_eq!(v["residuals"]["values"].as_array().unwrap().len(), 500 - 3 + 1);
    assert_eq!(v["informativity"]["regressorRank"], 6);
    let truth: Value = serde_json::from_str(&std::fs::read_to_string(TWO_MASS.replace(".csv", ".json")).unwrap()).unwrap();
    let err_a: f64 = (0..4).flat_map(|i| (0..4).map(move |j| (i, j))).map(|(i, j)| (v["a"][i][j].as_f64().unwrap() - truth["a"][i][j].as_f64().unwrap()).powi(2)).sum::<f64>().sqrt();
    assert!(err_a < 0.02, "ΔA = {err_a}");
    // The text report by default.
    let (code, out, err) = ddpp(&["identify", TWO_MASS], None);
    assert_eq!(code, 0, "{err}");
    for part in ["states p1_m, p2_m, v1_m_s, v2_m_s; inputs u1_N, u2_N", "main solve TLS", "informativity: rank [X0P2; U0] = 6 of the n + m = 6", "every estimator", "2-step", "(estimated)"] {
        assert!(out.contains(part), "missing {part:?} in\n{out}");
    }
}

#[test]
fn identify_errors_name_the_flag_the_column_or_the_line() {
    let (code, _, err) = ddpp(&["identify", TWO_MASS, "--states", "p1_m,nope", "--poles", "0.5,0.6"], None);
    assert_eq!(code, 2);
    assert!(err.starts_with("error: states names \"nope\", which is not a column"), "{err}");
    let (code, _, err) = ddpp(&["identify", TWO_MASS, "--states", "p1_m,p2_m"], None);
    assert_eq!(code, 2);
    assert!(err.starts_with("error: --poles is needed: 2 states are chosen"), "{err}");
    // A JSON record whose own poles do not fit its states is told so, not asked for a flag.
    let (code, _, err) = ddpp(&["identify", "-"], Some(r#"{"x0": [[1, 1], [1, 2], [2, 1]], "u0": [[1], [2]], "poles": [0.5]}"#));
    assert_eq!(code, 2);
    assert!(err.starts_with("error: poles lists 1 desired poles but the data have 2 states: give 2"), "{err}");
    let (code, _, err) = ddpp(&["identify", TWO_MASS, "--method", "magic"], None);
    assert_eq!(code, 2);
    assert!(err.starts_with("error: --method must be one of ls, tls, bcls, mixed, wtls, iv, twostep"), "{err}");
    let (code, _, err) = ddpp(&["identify", "-"], Some("t,x,u\n0,1,2\n1,abc,3\n"));
    assert_eq!(code, 2);
    assert!(err.starts_with("error: standard input line 3, column 2 (x): \"abc\" is not a number"), "{err}");
    let (code, _, err) = ddpp(&["identify", "-", "--delimiter", "pipe"], Some("a|b\n"));
    assert_eq!(code, 2);
    assert!(err.starts_with("error: --delimiter must be comma, semicolon or tab"), "{err}");
    let (code, _, err) = ddpp(&["identify", TWO_MASS, "--bogus"], None);
    assert_eq!(code, 2);
    assert!(err.contains("--bogus"), "{err}");
}

#[test]
fn compare_lists_every_estimator_with_and_without_the_prefilter() {
    let (code, out, err) = ddpp(&["compare", "--seeds", "3", "--threads", "2", "--json"], None);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let labels: Vec<&str> = v["solves"].as_array().unwrap().iter().map(|s| s["label"].as_str().unwrap()).collect();
    assert_eq!(labels, ["LS", "TLS", "BC-LS", "Mixed", "W-TLS", "IV", "2-step", "LS+PF", "TLS+PF", "BC-LS+PF", "Mixed+PF", "W-TLS+PF", "IV+PF", "2-step+PF"]);
    assert_eq!(v["seeds"], 3);
    assert_eq!(v["vary"], "both");
    let (code, out, err) = ddpp(&["compare", "--preset", "d", "--seeds", "2"], None);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("subsystem 1") && out.contains("BC-LS+PF") && out.contains("smallest median"), "{out}");
    let (code, _, err) = ddpp(&["compare", "--seeds", "0"], None);
    assert_eq!(code, 2);
    assert!(err.starts_with("error: --seeds"), "{err}");
}

#[test]
fn sample_writes_the_shipped_records() {
    let (code, out, err) = ddpp(&["sample", "two-mass"], None);
    assert_eq!(code, 0, "{err}");
    assert_eq!(out.trim_end(), std::fs::read_to_string(TWO_MASS).unwrap().trim_end());
    let (code, out, _) = ddpp(&["simulate", "--csv"], None);
    assert_eq!(code, 0);
    assert!(out.starts_with("# ddpp") && out.lines().count() == 2 + 461, "{}", &out[..200]);
}

#[test]
fn the_studies_write_their_figures_with_svg_and_keep_json_on_stdout() {
    let dir = std::env::temp_dir().join(format!("ddpp-cli-svg-{}", std::process::id()));
    let d = dir.to_str().unwrap();
    let (code, out, err) = ddpp(&["montecarlo", "--seeds", "3", "--json", "--svg", d], None);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).expect("stdout stays pure JSON");
    assert_eq!(v["seeds"], 3);
    assert!(err.contains("montecarlo.svg") && err.contains("montecarlo-poles.svg"), "{err}");
    let (code, _, err) = ddpp(&["sweep", "--prefilter-order", "4..6", "--seeds", "2", "--svg", d], None);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = ddpp(&["validate", "--svg", d], None);
    assert_eq!(code, 0, "{err}");
    for name in ["montecarlo.svg", "montecarlo-poles.svg", "sweep-prefilter.svg", "validation.svg"] {
        let svg = std::fs::read_to_string(dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"), "{name} is not an SVG document");
    }
    // the default setting is the paper's: the Monte Carlo marks Table 2's values
    assert!(std::fs::read_to_string(dir.join("montecarlo.svg")).unwrap().contains("paper (Table 2)"));
    let (code, _, err) = ddpp(&["montecarlo", "--seeds", "2", "--svg"], None);
    assert_eq!(code, 2);
    assert!(err.starts_with("error: --svg"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_oversized_or_binary_file_is_refused_by_name_without_being_read_whole() {
    let dir = std::env::temp_dir().join(format!("ddpp-cli-limits-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // One byte over the CSV reader's limit: refused naming the file and the limit.
    let big = dir.join("big.csv");
    let f = std::fs::File::create(&big).unwrap();
    f.set_len(ddpp::dataset::MAX_BYTES as u64 + 1).unwrap();
    let (code, out, err) = ddpp(&["identify", big.to_str().unwrap()], None);
    assert_eq!(code, 2, "{out}");
    assert!(err.contains("big.csv cannot be read") && err.contains("20 MiB") && err.contains("MAX_BYTES"), "{err}");
    // The same limit on standard input (exactly one byte over, so the child reads all of it
    // and the writer never meets a closed pipe).
    let (code, _, err) = ddpp(&["identify", "-"], Some(&"1".repeat(ddpp::dataset::MAX_BYTES + 1)));
    assert_eq!(code, 2);
    assert!(err.contains("- cannot be read") && err.contains("20 MiB"), "{err}");
    // Not text: the byte offset where it stops being UTF-8.
    let bin = dir.join("bin.csv");
    std::fs::write(&bin, b"a,b\n1,\xff\n").unwrap();
    let (code, _, err) = ddpp(&["identify", bin.to_str().unwrap()], None);
    assert_eq!(code, 2);
    assert!(err.contains("bin.csv cannot be read: it is not UTF-8 text (at byte offset 6)"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

const RIG: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/www/samples/rig.csv");

#[test]
fn identify_validates_warns_and_recommends_in_words_and_json() {
    let (code, out, err) = ddpp(&["identify", RIG, "--holdout", "0.3"], None);
    assert_eq!(code, 0, "{err}");
    for part in ["validation on the last 30 % of the window", "fit 1-step %", "bootstrap: 200 resamples", "recommended:", "advice:", "try:"] {
        assert!(out.contains(part), "missing {part:?} in\n{out}");
    }
    // The paper's method on the rig sample destabilises: said, with what to try.
    assert!(out.contains("the selected solve TLS+PF's gain makes the closed loop unstable"), "{out}");
    let (code, out, err) = ddpp(&["identify", RIG, "--folds", "4", "--bootstrap", "20", "--json"], None);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["validation"]["kind"], "folds");
    assert_eq!(v["validation"]["folds"], 4);
    assert_eq!(v["bootstrap"]["resamples"], 20);
    assert!(v["recommendation"]["reason"].as_str().unwrap().len() > 20);
    assert!(v["advice"].as_array().unwrap().iter().any(|a| a["kind"] == "destabilises"));
    let tls_pf = v["estimators"].as_array().unwrap().iter().find(|e| e["label"] == "TLS+PF").unwrap();
    assert_eq!(tls_pf["verdict"]["stable"], false);
    // A second record validates the first.
    let (code, out, err) = ddpp(&["identify", RIG, "--validate", TWO_MASS.replace("two-mass.csv", "robot-run.csv").as_str(), "--states", "theta_w_meas,theta_b_meas,theta_w_dot_meas,theta_b_dot_meas", "--inputs", "u1", "--bootstrap", "0"], None);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("validation on a second record"), "{out}");
}

#[test]
fn identify_refuses_bad_validation_flags_naming_them() {
    for (args, want) in [
        (vec!["--folds", "1"], "error: --folds must be between 2 and 20 (got 1)"),
        (vec!["--holdout", "1.5"], "error: --holdout must be a fraction between 0 and 1"),
        (vec!["--holdout", "x"], "error: --holdout must be a fraction between 0 and 1, e.g. 0.3 (got \"x\")"),
        (vec!["--holdout", "0.3", "--folds", "5"], "error: --folds cannot be combined with --holdout"),
        (vec!["--horizon", "0"], "error: --horizon must be between 1 and 1000 samples (got 0)"),
        (vec!["--bootstrap", "9000"], "error: --bootstrap must be between 0 and 5000 (got 9000)"),
        (vec!["--scaling", "rms"], "error: --scaling must be none or equilibrate (got \"rms\")"),
        (vec!["--instrument-lag", "99"], "error: --instrument-lag must be between 0 and 50 samples (got 99)"),
        (vec!["--folds", "40"], "error: --folds must be between 2 and 20 (got 40)"),
    ] {
        let mut full = vec!["identify", RIG];
        full.extend(args.iter().copied());
        let (code, _, err) = ddpp(&full, None);
        assert_eq!(code, 2, "{args:?}");
        assert!(err.starts_with(want), "{args:?}: {err}");
    }
    // Too many folds for the window is the folds' fault, not a crash.
    let (code, _, err) = ddpp(&["identify", RIG, "--folds", "20"], None);
    assert_eq!(code, 2);
    assert!(err.starts_with("error: --folds is too many for this window"), "{err}");
}

/// docs/cli.md is `ddpp help-markdown`, which is every command's `--help` from the one clap
/// definition (src/cli/args.rs): a flag added, renamed or re-documented there fails this test
/// until docs/cli.md is regenerated.
#[test]
fn docs_cli_md_is_the_help_the_definition_prints() {
    let (code, generated, err) = ddpp(&["help-markdown"], None);
    assert_eq!(code, 0, "{err}");
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/cli.md");
    let stored = std::fs::read_to_string(path).unwrap_or_default();
    assert!(
        stored == generated,
        "docs/cli.md is out of date with src/cli/args.rs: regenerate it with `cargo run -q -- help-markdown > docs/cli.md`"
    );
    // It holds each command's own help, as printed.
    for command in ["table2", "simulate", "identify", "compare", "sample", "sweep", "montecarlo", "validate", "figures", "run", "lqr", "defaults", "presets", "completions"] {
        let (code, help, err) = ddpp(&[command, "--help"], None);
        assert_eq!(code, 0, "{command}: {err}");
        assert!(generated.contains(&format!("## ddpp {command}\n")) && generated.contains(help.trim_end()), "{command}'s help is not in docs/cli.md");
    }
    assert!(!generated.contains("help-markdown --help"), "the generator is hidden, not documented");
}

/// Every flag the hand-written usage text of the earlier CLI listed is still understood by its
/// command (each is passed and must not be refused as unknown) and shown in its help.
#[test]
fn every_flag_of_the_earlier_usage_is_defined_and_documented() {
    let experiment = ["--preset", "--link", "--seed", "--seed-excitation", "--seed-noise"];
    let commands: [(&str, &[&str]); 11] = [
        ("table2", &["--seeds", "--target", "--threads", "--json"]),
        ("simulate", &["--csv"]),
        (
            "identify",
            &[
                "--states", "--inputs", "--poles", "--method", "--prefilter-order", "--start", "--length", "--noise-std", "--target", "--time", "--h", "--delimiter", "--json", "--validate",
                "--holdout", "--holdout-part", "--folds", "--no-validation", "--horizon", "--lags", "--all-models", "--bootstrap", "--block-length", "--bootstrap-seed", "--scaling",
                "--instrument-lag",
            ],
        ),
        ("compare", &["--seeds", "--vary", "--threads", "--json"]),
        ("sample", &["--truth"]),
        ("sweep", &["--prefilter-order", "--noise-scale", "--seeds", "--threads", "--json", "--svg"]),
        ("montecarlo", &["--seeds", "--vary", "--threads", "--json", "--svg"]),
        ("validate", &["--tilt", "--horizon", "--bound", "--json", "--svg"]),
        ("figures", &["--out"]),
        ("run", &[]),
        ("lqr", &["--q1", "--q2", "--r"]),
    ];
    for (command, flags) in commands {
        let (_, help, _) = ddpp(&[command, "--help"], None);
        let own = if matches!(command, "table2" | "identify" | "sample" | "lqr") { &[][..] } else { &experiment[..] };
        for flag in flags.iter().chain(own) {
            assert!(help.contains(&format!("  {flag} ")) || help.contains(&format!("  {flag}\n")), "{command} --help does not show {flag}:\n{help}");
            // Given with a value where it takes one (or an unknown one): never "not understood".
            let (_, _, err) = ddpp(&[command, flag, "--help"], None);
            assert!(!err.contains("is not understood"), "{command} {flag}: {err}");
        }
    }
}

#[test]
fn help_and_version_go_to_standard_output_with_status_0() {
    for args in [vec!["--help"], vec!["help"], vec!["-h"], vec!["help", "identify"], vec!["identify", "--help"], vec!["sweep", "-h"]] {
        let (code, out, err) = ddpp(&args, None);
        assert_eq!(code, 0, "{args:?}: {err}");
        assert!(err.is_empty() && out.contains("Usage: ddpp"), "{args:?}: {out}");
    }
    let (code, out, _) = ddpp(&["--version"], None);
    assert_eq!((code, out.as_str()), (0, format!("ddpp {}\n", ddpp::VERSION).as_str()));
    // The help lists every command with its one-line summary, and wraps its text at 100 columns
    // whatever the terminal (clap does not wrap the usage line).
    let (_, out, _) = ddpp(&["--help"], None);
    let summary = |command: &str, text: &str| out.lines().any(|l| l.trim_start().strip_prefix(command).is_some_and(|rest| rest.starts_with(' ') && rest.trim_start().starts_with(text)));
    assert!(summary("identify", "F, T, A, B of a recorded experiment") && summary("completions", "Print a shell completion script"), "{out}");
    for command in ["", "identify", "sweep", "lqr"] {
        let args: Vec<&str> = [command, "--help"].into_iter().filter(|a| !a.is_empty()).collect();
        let (_, out, _) = ddpp(&args, None);
        assert!(out.lines().filter(|l| !l.starts_with("Usage: ")).all(|l| l.chars().count() <= 100), "{args:?}: a line is longer than 100 columns:\n{out}");
    }
}

#[test]
fn completions_are_generated_from_the_definition_for_each_shell() {
    for shell in ["bash", "zsh", "fish", "elvish", "powershell"] {
        let (code, out, err) = ddpp(&["completions", shell], None);
        assert_eq!(code, 0, "{shell}: {err}");
        for word in ["identify", "montecarlo", "--prefilter-order", "--noise-scale", "--holdout-part", "--seed-excitation"] {
            // fish names long flags without their dashes: `-l prefilter-order`
            let spelled = if shell == "fish" { word.replacen("--", "-l ", 1) } else { word.to_string() };
            assert!(out.contains(&spelled), "{shell}: {word} is not completed");
        }
    }
    // The allowed values complete too, e.g. the estimators of --method and the presets.
    let (_, fish, _) = ddpp(&["completions", "fish"], None);
    assert!(fish.contains(r#"-l method -d 'The main solve\'s estimator' -r -f -a "ls\t''"#), "--method's values are not completed by fish");
    let (_, bash, _) = ddpp(&["completions", "bash"], None);
    assert!(bash.contains("ls tls bcls mixed wtls iv twostep") && bash.contains("initial a b c d e"), "--method and --preset values are not completed");
    let (code, out, err) = ddpp(&["completions", "tcsh"], None);
    assert_eq!((code, out.as_str()), (2, ""));
    assert!(err.starts_with("error: shell must be bash, zsh, fish, elvish or powershell (got \"tcsh\")"), "{err}");
}

/// What clap finds wrong is said as before: `error: <flag> …` on the first line naming the flag
/// and the value, clap's usage line after it, status 2, nothing on standard output.
#[test]
fn refusals_found_by_the_definition_name_the_flag_and_the_value() {
    for (args, first) in [
        (vec![], "error: command is missing"),
        (vec!["table2", "--seeds"], "error: --seeds needs a value"),
        (vec!["table2", "--seeds", "0"], "error: --seeds must be a whole number from 1 to 10000 (got \"0\")"),
        (vec!["table2", "--target", "modal"], "error: --target must be canonical or nominal (got \"modal\")"),
        (vec!["table2", "--threads", "0"], "error: --threads must be a whole number from 1 to 256 (got \"0\")"),
        (vec!["table2", "--bogus"], "error: argument \"--bogus\" is not understood"),
        (vec!["table2", "--sed", "3"], "error: argument \"--sed\" is not understood (did you mean --seeds?)"),
        (vec!["frobnicate"], "error: command \"frobnicate\" is unknown"),
        (vec!["montcarlo"], "error: command \"montcarlo\" is unknown (did you mean montecarlo?)"),
        (vec!["run", "--seed", "-3"], "error: --seed must be a whole number from 0 to 4294967295, or random (got \"-3\")"),
        (vec!["run", "--preset", "z"], "error: --preset must be one of initial, a, b, c, d, e (got \"z\")"),
        (vec!["compare", "--vary", "weather"], "error: --vary must be"),
        (vec!["sweep"], "error: --prefilter-order or --noise-scale is required (e.g. --prefilter-order 1..20, --noise-scale 0.1..10:13)"),
        (vec!["sweep", "--prefilter-order", "1..3", "--noise-scale", "1..2"], "error: --noise-scale cannot be combined with --prefilter-order: sweep one setting at a time"),
        (vec!["sweep", "--prefilter-order", "x"], "error: --prefilter-order must look like FROM..TO"),
        (vec!["sweep", "--noise-scale", "1..2:x"], "error: --noise-scale must be numbers LOW..HIGH[:STEPS], e.g. 0.1..10:13 (got \"1..2:x\")"),
        (vec!["figures"], "error: --out is required: the directory to write fig2-noise.svg … fig5-poles.svg into"),
        (vec!["identify"], "error: FILE is missing: ddpp identify FILE.csv|FILE.json|- [flags]"),
        (vec!["identify", "-", "--no-validation", "--folds", "3"], "error: --no-validation cannot be combined with --folds: choose one source of validation data"),
        (vec!["identify", "-", "--holdout-part", "middle"], "error: --holdout-part must be first or last (got \"middle\")"),
        (vec!["identify", "-", "--start", "x"], "error: --start must be a whole number (got \"x\")"),
        (vec!["identify", "-", "--noise-std", "1,abc"], "error: --noise-std must be numbers or ? (estimate), one per state (got \"abc\")"),
        (vec!["sample"], "error: sample needs a name: robot, two-mass or rig"),
        (vec!["sample", "moon"], "error: sample must be robot, two-mass or rig (got \"moon\")"),
        (vec!["sample", "robot", "--truth"], "error: --truth is for two-mass and rig only"),
        (vec!["lqr", "--q1", "1,x,3,4"], "error: --q1 must be comma-separated numbers (got \"1,x,3,4\")"),
        (vec!["lqr", "--q1", "1,2,3"], "error: --q1 must be 4 non-negative numbers (got [1, 2, 3])"),
        (vec!["lqr", "--q2", "1,-2"], "error: --q2 must be 2 non-negative numbers (got [1, -2])"),
        (vec!["lqr", "--r", "0"], "error: --r must be positive (got 0)"),
        (vec!["defaults", "extra"], "error: argument \"extra\" is not understood"),
    ] {
        let (code, out, err) = ddpp(&args, None);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(out.is_empty(), "{args:?}: {out}");
        assert!(err.lines().next().unwrap_or("").starts_with(first), "{args:?}: {err}");
    }
    // The usage follows on later lines where clap has one.
    let (_, _, err) = ddpp(&["table2", "--bogus"], None);
    assert!(err.contains("\n\nUsage: ddpp table2 [OPTIONS]\n\nFor more information, try 'ddpp table2 --help'."), "{err}");
}

#[test]
fn identify_svg_writes_the_validation_figures_with_the_pages_chart_code() {
    let dir = std::env::temp_dir().join(format!("ddpp-cli-identify-svg-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let d = dir.to_str().unwrap();
    let (code, out, err) = ddpp(&["identify", RIG, "--bootstrap", "20", "--json", "--svg", d], None);
    assert_eq!(code, 0, "{err}");
    let json: Value = serde_json::from_str(&out).expect("the JSON stays on standard output");
    let states = json["data"]["states"].as_array().unwrap().len();
    assert!(err.contains("identify-closed-loops.svg") && err.contains(&format!("identify-predictions-{states}.svg")), "{err}");
    let loops = std::fs::read_to_string(dir.join("identify-closed-loops.svg")).unwrap();
    assert!(loops.starts_with("<svg") && loops.trim_end().ends_with("</svg>"));
    // The title names the validation models; the main solve's bootstrap cloud is in the legend.
    assert!(loops.contains("on the validation models of the 5 folds"), "no title");
    assert!(loops.contains(&format!("bootstrap of {}", json["label"].as_str().unwrap())), "no cloud");
    // One prediction figure per state, titled with the state and the validation, with the measured line.
    for (i, name) in json["data"]["states"].as_array().unwrap().iter().enumerate() {
        let svg = std::fs::read_to_string(dir.join(format!("identify-predictions-{}.svg", i + 1))).unwrap();
        assert!(svg.contains(&format!("{} on the validation data (5 folds)", name.as_str().unwrap())) && svg.contains("measured"), "state {i}");
    }
    // Without validation there are no predictions to draw: only the closed loops (on the 2-step model).
    let none = dir.join("none");
    std::fs::create_dir_all(&none).unwrap();
    let (code, _, err) = ddpp(&["identify", RIG, "--no-validation", "--bootstrap", "0", "--svg", none.to_str().unwrap()], None);
    assert_eq!(code, 0, "{err}");
    let files: Vec<String> = std::fs::read_dir(&none).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert_eq!(files, vec!["identify-closed-loops.svg".to_string()]);
    assert!(std::fs::read_to_string(none.join("identify-closed-loops.svg")).unwrap().contains("on the least-squares model of the fitted"));
    let (code, _, err) = ddpp(&["identify", RIG, "--svg"], None);
    assert_eq!(code, 2);
    assert!(err.starts_with("error: --svg"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The exact value of the report's Table 2 cell of `col` and `metric` (`data-value`).
fn report_cell(html: &str, table: &str, col: &str, metric: &str) -> f64 {
    let start = html.find(&format!("<table id=\"{table}\"")).unwrap_or_else(|| panic!("no table {table}"));
    let body = &html[start..start + html[start..].find("</table>").unwrap()];
    let at = body.find(&format!("data-col=\"{col}\" data-metric=\"{metric}\"")).unwrap_or_else(|| panic!("no cell {col} {metric}"));
    let cell = &body[body[..at].rfind("<td").unwrap()..at];
    let v = cell.split("data-value=\"").nth(1).unwrap();
    v[..v.find('"').unwrap()].parse().unwrap()
}

#[test]
fn report_writes_the_handout_of_the_setting_from_a_preset_stdin_or_a_link() {
    let dir = std::env::temp_dir().join(format!("ddpp-report-{}", std::process::id()));
    let file = dir.join("b.html");
    let path = file.to_str().unwrap();
    let (code, out, err) = ddpp(&["report", "--preset", "b", "--out", path], None);
    assert_eq!(code, 0, "{err}");
    assert!(out.starts_with("wrote "), "{out}");
    let html = std::fs::read_to_string(&file).unwrap();
    // Column (b) of the paper beside the run, whose numbers are `ddpp run`'s.
    let (_, json, _) = ddpp(&["run", "--preset", "b"], None);
    let run: Value = serde_json::from_str(&json).unwrap();
    let want = run["subsystems"][0]["solves"][0]["outcome"]["metrics"]["aError"].as_f64().unwrap();
    assert_eq!(run["subsystems"][0]["solves"][0]["label"], "LS");
    assert!((report_cell(&html, "table2-run", "LS", "dA1") - want).abs() <= 1e-12 * want);
    assert!((report_cell(&html, "table2-run", "paper", "dA1") - 36.295).abs() < 1e-9, "the paper's (b) ΔA1");
    assert!(html.contains("<code class=\"link\" id=\"setting-link\">#preset=b</code>"));
    // The page's address from --link, then a configuration on standard input, which replaces the
    // link's setting (the sources apply in the order given); the link shown is of the file's.
    let file = dir.join("m7.html");
    let (code, _, err) = ddpp(&["report", "--link", "https://example.org/ddpp/#preset=c", "-", "--out", file.to_str().unwrap()], Some(r#"{"solver": {"prefilter": {"order": 7}}}"#));
    assert_eq!(code, 0, "{err}");
    let html = std::fs::read_to_string(&file).unwrap();
    assert!(html.contains("TLS+PF (M = 7)"), "the prefilter order of the file");
    let href = html.split("id=\"setting-link\" href=\"").nth(1).map(|h| &h[..h.find('"').unwrap()]).unwrap();
    assert!(href.starts_with("https://example.org/ddpp/#") && href.contains("order=7") && !href.contains("preset"), "{href}");
    // A robot preset: the report's numbers are `ddpp run --robot heavier`'s (another robot than
    // the paper's), and its link carries the body's parameters.
    let file = dir.join("heavier.html");
    let (code, _, err) = ddpp(&["report", "--preset", "b", "--robot", "heavier", "--out", file.to_str().unwrap()], None);
    assert_eq!(code, 0, "{err}");
    let html = std::fs::read_to_string(&file).unwrap();
    let (_, json, _) = ddpp(&["run", "--preset", "b", "--robot", "heavier"], None);
    let run: Value = serde_json::from_str(&json).unwrap();
    let heavier = run["subsystems"][0]["solves"][0]["outcome"]["metrics"]["aError"].as_f64().unwrap();
    assert!((heavier - want).abs() > 1e-6 * want, "the heavier robot gives other data ({heavier} vs {want})");
    assert!((report_cell(&html, "table2-run", "LS", "dA1") - heavier).abs() <= 1e-12 * heavier);
    let link = html.split("id=\"setting-link\">").nth(1).map(|h| &h[..h.find('<').unwrap()]).unwrap();
    assert!(link.contains("robot.bodyMass=1"), "{link}");
    // Refusals name the flag.
    let (code, _, err) = ddpp(&["report", "--link", "javascript:alert(1)#preset=d", "--out", path], None);
    assert_eq!(code, 2);
    assert!(err.starts_with("error: --link"), "{err}");
    let (code, _, err) = ddpp(&["report", "--preset", "z", "--out", path], None);
    assert_eq!(code, 2);
    assert!(err.starts_with("error: --preset"), "{err}");
    let (code, _, err) = ddpp(&["report"], None);
    assert_eq!(code, 2);
    assert!(err.starts_with("error: --out is required: the HTML file to write"), "{err}");
    let (code, _, err) = ddpp(&["figures"], None);
    assert_eq!(code, 2);
    assert!(err.starts_with("error: --out is required: the directory"), "{err}");
    let (code, _, err) = ddpp(&["report", "--out", path, "--validate", "--tilt", "0"], None);
    assert_eq!(code, 2);
    assert!(err.starts_with("error: --tilt"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `ddpp lesson check` accepts the example lesson of docs/lessons.md (and with `--claims` finds
/// every claim true), and refuses a bad one with status 2, naming the step and the field.
#[test]
fn lesson_check_validates_a_lesson_and_names_the_step_of_an_error() {
    let example = concat!(env!("CARGO_MANIFEST_DIR"), "/www/lessons/example.json");
    let (code, out, err) = ddpp(&["lesson", "check", example, "--claims"], None);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("a valid lesson of 3 steps") && out.contains("every claim holds (4)"), "{out}");
    let text = std::fs::read_to_string(example).unwrap();
    let bad = text.replacen("\"setting\": \"preset=d\"", "\"setting\": \"preset=d&solver.method=magic\"", 1);
    assert_ne!(bad, text);
    let (code, _, err) = ddpp(&["lesson", "check", "-"], Some(&bad));
    assert_eq!(code, 2);
    assert!(err.contains("step 2: setting.solver.method") && err.contains("magic"), "{err}");
    // A claim that does not hold fails the check under --claims only.
    let wrong = text.replacen("\"is\": \"greater\"", "\"is\": \"less\"", 1);
    assert_ne!(wrong, text);
    let (code, _, _) = ddpp(&["lesson", "check", "-"], Some(&wrong));
    assert_eq!(code, 0);
    let (code, _, err) = ddpp(&["lesson", "check", "-", "--claims"], Some(&wrong));
    assert_eq!(code, 2);
    assert!(err.contains("step 1: claims[0] does not hold"), "{err}");
}

#[test]
fn the_robot_flag_runs_a_robot_preset_and_robot_presets_lists_them() {
    let (code, out, err) = ddpp(&["robot-presets"], None);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let ids: Vec<&str> = v.as_array().unwrap().iter().map(|p| p["id"].as_str().unwrap()).collect();
    assert_eq!(ids, ["paper", "heavier", "smaller-wheels", "taller"]);
    // --robot applies the preset's parameters (and its gain) after the preset: the result is the
    // core's run of Config::with_robot_preset, model for model.
    let (code, out, err) = ddpp(&["run", "--preset", "a", "--robot", "heavier"], None);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let want = ddpp::config::preset("a").unwrap().config.with_robot_preset("heavier").unwrap();
    let r = ddpp::run(&want).unwrap();
    assert_eq!(v["subsystems"][0]["trueModel"], serde_json::to_value(&r.subsystems[0].true_model).unwrap());
    assert_ne!(v["subsystems"][0]["trueModel"], serde_json::to_value(&ddpp::run(&ddpp::config::preset("a").unwrap().config).unwrap().subsystems[0].true_model).unwrap());
    let (code, _, err) = ddpp(&["run", "--robot", "giant"], None);
    assert_eq!(code, 2);
    assert!(err.contains("--robot") && err.contains("giant"), "{err}");
}
