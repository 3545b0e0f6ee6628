//! The own-data block of the WebAssembly boundary, in node (`wasm-pack test --node`): a file is
//! parsed into a `Dataset` kept in the module, errors name the line and column or the field,
//! unknown fields are refused, hostile numbers are answered without a trap, and the page's
//! export identifies to the same numbers as natively.
#![cfg(target_arch = "wasm32")]

use wasm_bindgen::JsValue;
use wasm_bindgen_test::wasm_bindgen_test;

const ROBOT_CSV: &str = include_str!("../www/samples/robot-run.csv");
const TWO_MASS_CSV: &str = include_str!("../www/samples/two-mass.csv");
const NATIVE: &str = include_str!("fixtures/native_default.json");

fn message(e: wasm_bindgen::JsError) -> String {
    js_sys::Error::from(JsValue::from(e)).message().into()
}

fn from_js(v: JsValue) -> serde_json::Value {
    serde_json::from_str(&js_sys::JSON::stringify(&v).unwrap().as_string().unwrap()).unwrap()
}

fn to_js(v: &serde_json::Value) -> JsValue {
    js_sys::JSON::parse(&v.to_string()).unwrap()
}

#[wasm_bindgen_test]
fn a_malformed_file_is_refused_naming_line_and_column() {
    let e = ddpp::wasm::parse_dataset("t,x,u\n0,1,2\n0.1,abc,3\n", "bad.csv", None).map(|_| ()).unwrap_err();
    assert!(message(e).contains("bad.csv line 3, column 2 (x): \"abc\" is not a number"));
    let e = ddpp::wasm::parse_dataset("a,b\n1,2\n", "x.csv", Some("pipe".into())).map(|_| ()).unwrap_err();
    assert!(message(e).starts_with("delimiter must be comma, semicolon or tab"));
}

#[wasm_bindgen_test]
fn the_robot_export_identifies_to_the_native_numbers() {
    let mut d = ddpp::wasm::parse_dataset(ROBOT_CSV, "robot-run.csv", None).unwrap();
    let summary = from_js(d.summary().unwrap());
    assert_eq!(summary["rows"], 461);
    assert_eq!(summary["suggestion"]["states"][0], "theta_w_meas");
    let out = from_js(d.identify(to_js(&summary["suggestion"])).unwrap());
    assert_eq!(out["label"], "TLS+PF");
    // The residual series stay in the module (drawn there, exported by resultJson).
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
    let svg = d.svg("poles", 0, 400, 460, false).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("desired"));
    let svg = d.svg("residuals", 1, 500, 220, false).unwrap();
    assert!(svg.contains("theta_b_meas"));
    assert!(message(d.svg("nothing", 0, 10, 10, false).unwrap_err()).contains("no own-data figure"));
}

#[wasm_bindgen_test]
fn unknown_fields_and_hostile_values_are_refused_not_trapped() {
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
    ];
    for (request, field) in cases {
        let e = d.identify(to_js(&request)).map(|_| ()).unwrap_err();
        let m = message(e);
        assert!(m.contains(field), "{request}: {m}");
    }
    // After all that the module still answers.
    assert!(d.identify(to_js(&base)).is_ok());
    assert!(ddpp::wasm::default_poles(4).is_ok());
    let limits = from_js(ddpp::wasm::dataset_limits().unwrap());
    assert_eq!(limits["maxBytes"], 20 * 1024 * 1024);
}
