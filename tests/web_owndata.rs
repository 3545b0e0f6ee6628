//! The own-data module's boundary, in node (`wasm-pack test --node -- --features wasm-own`, which
//! builds both modules' exports into one test crate): a file is parsed into a `Dataset` kept in
//! the module, errors name the line and column or the field (the validation and bootstrap
//! settings too, before any work), unknown fields are refused, hostile numbers are answered
//! without a trap, progress is reported stage by stage, a second record validates, the page's
//! export identifies to the same numbers as natively, and the charts cross as specifications
//! that the lab module's `drawChart`/`chartSvg` code draws.
#![cfg(all(target_arch = "wasm32", feature = "wasm-own", feature = "wasm-lab"))]

use wasm_bindgen::{JsCast, JsValue};
use wasm_bindgen_test::wasm_bindgen_test;

const ROBOT_CSV: &str = include_str!("../www/samples/robot-run.csv");
const TWO_MASS_CSV: &str = include_str!("../www/samples/two-mass.csv");
const RIG_CSV: &str = include_str!("../www/samples/rig.csv");
const NATIVE: &str = include_str!("fixtures/native_default.json");

fn message(e: JsValue) -> String {
    js_sys::Error::from(e).message().into()
}

fn from_js(v: JsValue) -> serde_json::Value {
    serde_json::from_str(&js_sys::JSON::stringify(&v).unwrap().as_string().unwrap()).unwrap()
}

fn to_js(v: &serde_json::Value) -> JsValue {
    js_sys::JSON::parse(&v.to_string()).unwrap()
}

/// A request with no validation and no bootstrap (the fast path the checks below need).
fn quick(mut request: serde_json::Value) -> serde_json::Value {
    request["validation"] = serde_json::json!({"kind": "none"});
    request["bootstrap"] = serde_json::json!({"resamples": 0});
    request
}

#[wasm_bindgen_test]
fn a_malformed_file_is_refused_naming_line_and_column() {
    let e = ddpp::wasm::parse_dataset("t,x,u\n0,1,2\n0.1,abc,3\n", "bad.csv", None).map(|_| ()).unwrap_err();
    assert!(message(e).contains("bad.csv line 3, column 2 (x): \"abc\" is not a number"));
    let e = ddpp::wasm::parse_dataset("a,b\n1,2\n", "x.csv", Some("pipe".into())).map(|_| ()).unwrap_err();
    assert!(message(e).starts_with("delimiter must be comma, semicolon or tab"));
}

#[wasm_bindgen_test]
fn the_robot_export_identifies_to_the_native_numbers_and_its_charts_draw() {
    let mut d = ddpp::wasm::parse_dataset(ROBOT_CSV, "robot-run.csv", None).unwrap();
    let summary = from_js(d.summary().unwrap());
    assert_eq!(summary["rows"], 461);
    assert_eq!(summary["suggestion"]["states"][0], "theta_w_meas");
    assert!(!d.has_result());
    let out = from_js(d.identify(to_js(&quick(summary["suggestion"].clone())), None).unwrap());
    assert_eq!(out["label"], "TLS+PF");
    // The residual series stay in the module (charted there, exported by resultJson).
    assert_eq!(out["residuals"]["values"], serde_json::json!([]));
    let full: serde_json::Value = serde_json::from_str(&d.result_json().unwrap()).unwrap();
    assert_eq!(full["residuals"]["values"].as_array().unwrap().len(), 400 - 6 + 1);
    let native: serde_json::Value = serde_json::from_str(NATIVE).unwrap();
    let solves = native["result"]["subsystems"][0]["solves"].as_array().unwrap();
    let want = &solves.iter().find(|s| s["label"] == "TLS+PF").unwrap()["outcome"]["f"][0];
    for (g, w) in out["f"][0].as_array().unwrap().iter().zip(want.as_array().unwrap()) {
        let (g, w) = (g.as_f64().unwrap(), w.as_f64().unwrap());
        assert!((g - w).abs() <= 1e-9 * w.abs(), "{g} vs {w}");
    }
    // The charts cross as specifications and the lab module draws them.
    let charts = d.charts().unwrap();
    let json = from_js(charts.clone());
    assert_eq!(json["residuals"].as_array().unwrap().len(), 4);
    assert!(json["predictions"].as_array().unwrap().is_empty(), "no validation, no predictions");
    let pole_map = js_sys::Reflect::get(&charts, &"poleMap".into()).unwrap();
    let svg = ddpp::wasm::chart_svg(pole_map, 400, 460).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("desired"));
    let residual = js_sys::Reflect::get(&js_sys::Reflect::get(&charts, &"residuals".into()).unwrap(), &1.into()).unwrap();
    let svg = ddpp::wasm::chart_svg(residual, 500, 220).unwrap();
    assert!(svg.contains("theta_b_meas") && svg.contains("time (s)"));
    let e = ddpp::wasm::chart_svg(to_js(&serde_json::json!({"piechart": {}})), 100, 100).unwrap_err();
    assert!(message(e).starts_with("chart is not valid: unknown variant `piechart`"));
}

#[wasm_bindgen_test]
fn unknown_fields_hostile_values_and_bad_validation_settings_are_refused_not_trapped() {
    let mut d = ddpp::wasm::parse_dataset(TWO_MASS_CSV, "two-mass.csv", None).unwrap();
    let base = from_js(d.summary().unwrap())["suggestion"].clone();
    let with = |key: &str, value: serde_json::Value| {
        let mut r = base.clone();
        r[key] = value;
        r
    };
    let cases = [
        (with("statess", serde_json::json!(["p1_m"])), "statess"),
        (with("start", serde_json::json!(4294967295u64)), "start"),
        (with("length", serde_json::json!(4294967295u64)), "length"),
        (with("prefilterOrder", serde_json::json!(4294967295u64)), "prefilterOrder"),
        (with("states", serde_json::json!((0..13).map(|i| format!("c{i}")).collect::<Vec<_>>())), "states"),
        (with("states", serde_json::json!("p1_m")), "request"),
        (with("noiseStd", serde_json::json!([1e308, -1, 0, 0])), "noiseStd"),
        (with("poles", serde_json::json!([[0.5, 0.1], 0.2, 0.3, 0.4])), "poles"),
        (with("samplingPeriod", serde_json::json!(0)), "samplingPeriod"),
        (with("validation", serde_json::json!({"kind": "folds", "folds": 1})), "validation.folds must be between 2 and 20 (got 1)"),
        (with("validation", serde_json::json!({"kind": "holdout", "fraction": 1.5})), "validation.fraction must be a fraction between 0 and 1"),
        (with("validation", serde_json::json!({"kind": "holdout", "horizon": 0})), "validation.horizon must be between 1 and 1000"),
        (with("validation", serde_json::json!({"kind": "file"})), "validation.kind is \"file\" but no validation file was given"),
        (with("validation", serde_json::json!({"kinds": "none"})), "kinds"),
        (with("bootstrap", serde_json::json!({"resamples": 1_000_000})), "bootstrap.resamples must be between 0 and 5000 (got 1000000)"),
        (with("bootstrap", serde_json::json!({"blockLength": 100_000})), "bootstrap.blockLength"),
        // Types are checked by the page before it sends (in the module the message names the request).
        (with("bootstrap", serde_json::json!({"seed": -1})), "integer `-1`, expected u32"),
        (with("instrumentLag", serde_json::json!(51)), "instrumentLag must be between 0 and 50"),
        (with("scaling", serde_json::json!("wobbly")), "unknown variant `wobbly`"),
    ];
    for (request, field) in cases {
        let e = d.identify(to_js(&request), None).map(|_| ()).unwrap_err();
        let m = message(e);
        assert!(m.contains(field), "{request}: {m}");
    }
    // After all that the module still answers, and nothing replaced the (absent) result.
    assert!(!d.has_result());
    assert!(d.identify(to_js(&quick(base)), None).is_ok());
    assert!(ddpp::wasm::default_poles(4).is_ok());
    let limits = from_js(ddpp::wasm::schema().unwrap())["dataset"].clone();
    assert_eq!(limits["maxBytes"], 20 * 1024 * 1024);
    assert_eq!(limits["maxStates"], ddpp::solver::MAX_STATES);
    let settings = from_js(ddpp::wasm::own_settings().unwrap());
    assert_eq!(settings["validation"]["folds"], 5);
    assert_eq!(settings["bootstrap"]["resamples"], 200);
}

/// The progress calls `[[stage, fraction], …]` a JavaScript callback recorded.
fn recorder() -> (js_sys::Function, js_sys::Array) {
    let calls = js_sys::Array::new();
    let f = js_sys::Function::new_with_args("calls, stage, fraction", "calls.push([stage, fraction])");
    // bind1's typed result has one parameter fewer; the callee only needs a plain Function.
    let bound: js_sys::Function = JsValue::from(f.bind1(&JsValue::NULL, &calls)).unchecked_into();
    (bound, calls)
}

#[wasm_bindgen_test]
fn progress_is_reported_stage_by_stage_and_a_holdout_validates_every_estimator() {
    let mut d = ddpp::wasm::parse_dataset(RIG_CSV, "rig.csv", None).unwrap();
    let mut request = from_js(d.summary().unwrap())["suggestion"].clone();
    request["validation"] = serde_json::json!({"kind": "holdout", "fraction": 0.3});
    request["bootstrap"] = serde_json::json!({"resamples": 40, "seed": 3});
    let (callback, calls) = recorder();
    let out = from_js(d.identify(to_js(&request), Some(callback)).unwrap());
    let calls: Vec<(String, f64)> = calls.iter().map(from_js).map(|c| (c[0].as_str().unwrap().to_string(), c[1].as_f64().unwrap())).collect();
    let stages: Vec<&str> = calls.iter().map(|c| c.0.as_str()).collect();
    for s in ["identify", "validate", "bootstrap", "done"] {
        assert!(stages.contains(&s), "{stages:?}");
    }
    assert!(calls.windows(2).all(|w| w[1].1 >= w[0].1), "the fractions grow: {calls:?}");
    assert_eq!(calls.last().map(|c| (c.0.as_str(), c.1)), Some(("done", 1.0)));
    assert_eq!(out["validation"]["kind"], "holdout");
    let n = out["estimators"].as_array().unwrap().len();
    assert_eq!(out["validation"]["estimators"].as_array().unwrap().len(), n);
    assert_eq!(out["bootstrap"]["resamples"], 40);
    // The bootstrap's clouds and the predictions reach the page as charts, not in the result.
    assert!(out["bootstrap"]["estimators"].as_array().unwrap().iter().all(|s| s["poles"] == serde_json::json!([])));
    let charts = from_js(d.charts().unwrap());
    assert!(!charts["clouds"].as_array().unwrap().is_empty());
    assert_eq!(charts["predictions"].as_array().unwrap().len(), 4);
    let closed = &charts["closedLoops"]["poleMap"];
    assert!(closed["title"].as_str().unwrap().contains("on the validation model"), "{}", closed["title"]);
    assert!(closed["solves"].as_array().unwrap().iter().any(|s| s["selected"] == true));
}

#[wasm_bindgen_test]
fn a_second_record_validates_the_first() {
    let mut d = ddpp::wasm::parse_dataset(TWO_MASS_CSV, "two-mass.csv", None).unwrap();
    // The same columns, the second half of the record as a file of its own.
    let lines: Vec<&str> = TWO_MASS_CSV.lines().collect();
    let header = lines.iter().position(|l| !l.starts_with('#')).unwrap();
    let rows = &lines[header + 1..];
    let second = std::iter::once(lines[header]).chain(rows[rows.len() / 2..].iter().copied()).collect::<Vec<_>>().join("\n");
    let v = ddpp::wasm::parse_dataset(&second, "second.csv", None).unwrap();
    let mut request = from_js(d.summary().unwrap())["suggestion"].clone();
    request["validation"] = serde_json::json!({"kind": "file"});
    request["bootstrap"] = serde_json::json!({"resamples": 0});
    let out = from_js(d.identify_with(to_js(&request), &v, None).unwrap());
    assert_eq!(out["validation"]["kind"], "file");
    assert!(out["validation"]["description"].as_str().unwrap().starts_with("a second record"), "{}", out["validation"]["description"]);
    // A second record without the columns is refused naming it.
    let other = ddpp::wasm::parse_dataset("a,b\n1,2\n2,3\n3,4\n", "other.csv", None).unwrap();
    let e = d.identify_with(to_js(&request), &other, None).map(|_| ()).unwrap_err();
    assert!(message(e).starts_with("validation file"), "refused naming the validation file");
}

#[wasm_bindgen_test]
fn the_json_input_is_identified_too() {
    // x(k+1) = 0.5 x(k) + u(k) exactly.
    let mut x = vec![vec![1.0]];
    let mut u = Vec::new();
    for k in 0..30 {
        let uk = ((k * 7) as f64 * 0.3).sin();
        u.push(vec![uk]);
        let next = 0.5 * x[k][0] + uk;
        x.push(vec![next]);
    }
    let out = from_js(ddpp::wasm::identify(to_js(&serde_json::json!({"x0": x, "u0": u, "poles": [0.2], "validation": {"kind": "none"}}))).unwrap());
    let a = out["a"][0][0].as_f64().unwrap();
    let f = out["f"][0][0].as_f64().unwrap();
    assert!((a - 0.5).abs() < 1e-10 && (f + 0.3).abs() < 1e-10, "{out}");
}

#[wasm_bindgen_test]
fn a_chart_with_gaps_crosses_as_nulls_and_an_oversized_one_is_refused() {
    let spec = serde_json::json!({"timeSeries": {
        "title": "gaps", "quantity": "x", "unit": "m",
        "lines": [{"label": "a", "time": [0, 1, null, 3, 4], "values": [1, 2, null, 4, 5], "color": [0, 114, 178], "width": 1.5}],
    }});
    let svg = ddpp::wasm::chart_svg(to_js(&spec), 300, 200).unwrap();
    assert!(svg.contains("x (m)"));
    let big = serde_json::json!({"timeSeries": {
        "title": "big", "quantity": "x",
        "lines": [{"label": "a", "time": vec![0.0; 300_000], "values": vec![0.0; 300_000], "color": [0, 0, 0], "width": 1.0}],
    }});
    let e = ddpp::wasm::chart_svg(to_js(&big), 300, 200).unwrap_err();
    assert!(message(e).contains("at most 400000"));
}
