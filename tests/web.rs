//! The WebAssembly boundary, in node (`wasm-pack test --node`): defaults round-trip, unknown
//! fields and bad poles are rejected with messages naming the field, and the same seeds give
//! the same numbers as natively.
#![cfg(all(target_arch = "wasm32", feature = "wasm-lab"))]

use wasm_bindgen::JsValue;
use wasm_bindgen_test::wasm_bindgen_test;

/// Native results of the default configuration (`{config, result}`); tests/fixture_check.rs
/// regenerates it and checks natively that it is current.
const NATIVE: &str = include_str!("fixtures/native_default.json");

fn js_error_message(e: JsValue) -> String {
    js_sys::Error::from(e).message().into()
}

fn from_js(v: JsValue) -> serde_json::Value {
    serde_json::from_str(&js_sys::JSON::stringify(&v).unwrap().as_string().unwrap()).unwrap()
}

fn to_js(v: &serde_json::Value) -> JsValue {
    js_sys::JSON::parse(&v.to_string()).unwrap()
}

#[wasm_bindgen_test]
fn defaults_round_trip_through_javascript() {
    let d = ddpp::wasm::defaults().unwrap();
    let back: ddpp::Config = serde_json::from_value(from_js(d.clone())).unwrap();
    assert_eq!(back, ddpp::Config::default());
    // And back into the lab unchanged: the page fills its form from defaults() and sends it back.
    // The fixture is the native run of Config::default(): the round-tripped defaults must give
    // its numbers, not merely some result.
    let mut lab = ddpp::wasm::PageLab::new();
    let got = from_js(lab.run(d).unwrap());
    let native: serde_json::Value = serde_json::from_str(NATIVE).unwrap();
    assert_eq!(native["config"], serde_json::to_value(ddpp::Config::default()).unwrap());
    for s in 0..2 {
        for (i, solve) in native["result"]["subsystems"][s]["solves"].as_array().unwrap().iter().enumerate() {
            close(&got["subsystems"][s]["solves"][i]["outcome"]["metrics"], &solve["outcome"]["metrics"], "metrics");
        }
    }
    let presets: Vec<ddpp::Preset> = serde_json::from_value(from_js(ddpp::wasm::presets().unwrap())).unwrap();
    assert_eq!(presets, ddpp::presets());
    assert_eq!(ddpp::wasm::version(), ddpp::VERSION);
}

#[wasm_bindgen_test]
fn an_unknown_field_is_rejected_with_its_name() {
    let mut lab = ddpp::wasm::PageLab::new();
    let cfg = serde_json::json!({"experiment": {"sampels": 100}});
    let e = lab.run(to_js(&cfg)).map(|_| ()).unwrap_err();
    let msg = js_error_message(e);
    assert!(msg.contains("sampels"), "{msg}");
}

/// A property of a JavaScript object, as a string (None when absent).
fn prop(v: &JsValue, key: &str) -> Option<String> {
    js_sys::Reflect::get(v, &JsValue::from_str(key)).ok().and_then(|p| p.as_string())
}

#[wasm_bindgen_test]
fn errors_cross_as_data_with_field_code_message_and_value() {
    let mut lab = ddpp::wasm::PageLab::new();
    let e = lab.run(to_js(&serde_json::json!({"experiment": {"samples": 3}}))).map(|_| ()).unwrap_err();
    assert_eq!(prop(&e, "field").as_deref(), Some("experiment.samples"));
    assert_eq!(prop(&e, "code").as_deref(), Some("invalid"));
    assert_eq!(prop(&e, "value").as_deref(), Some("3"));
    // The message is the core's, unchanged, and the object is a JavaScript Error.
    assert!(wasm_bindgen::JsCast::is_instance_of::<js_sys::Error>(&e));
    let native = ddpp::Config::from_json(r#"{"experiment": {"samples": 3}}"#).and_then(|c| c.validate().map(|_| ())).unwrap_err();
    assert_eq!(js_error_message(e), native.to_string());
    // A pole outside the unit circle quotes no "(got …)": field and code, no value.
    let e = lab.run(to_js(&serde_json::json!({"desiredPoles": {"sub1": [0.1, 0.2, 0.3, 1.5]}}))).map(|_| ()).unwrap_err();
    assert_eq!(prop(&e, "field").as_deref(), Some("desiredPoles.sub1"));
    assert_eq!(prop(&e, "value"), None);
}

#[wasm_bindgen_test]
fn the_boundarys_own_refusals_name_their_field_and_value_too() {
    let config = ddpp::wasm::defaults().unwrap();
    let e = ddpp::wasm::sweep_chunk(config.clone(), "method", vec![1.0], 0, 1).map(|_| ()).unwrap_err();
    assert_eq!((prop(&e, "code").as_deref(), prop(&e, "field").as_deref(), prop(&e, "value").as_deref()), (Some("invalid"), Some("axis"), Some("method")));
    assert_eq!(js_error_message(e), "axis must be prefilterOrder or noiseScale (got \"method\")");
    let max = ddpp::studies::MAX_SEEDS as u32;
    let e = ddpp::wasm::run_seeds(config.clone(), "noise", 5, 6 + max).map(|_| ()).unwrap_err();
    assert_eq!((prop(&e, "field").as_deref(), prop(&e, "value")), (Some("seeds"), Some(format!("5..{}", 6 + max))));
    let too_many = vec![1.0; ddpp::schema::MAX_SWEEP_VALUES + 1];
    let e = ddpp::wasm::Sweep::new(config.clone(), "noiseScale", too_many.clone()).map(|_| ()).unwrap_err();
    assert_eq!((prop(&e, "field").as_deref(), prop(&e, "value")), (Some("values"), Some(too_many.len().to_string())));
    assert!(ddpp::wasm::Sweep::new(config.clone(), "noiseScale", vec![1.0; ddpp::schema::MAX_SWEEP_VALUES]).is_ok());
    let e = ddpp::wasm::sweep_chunk(config, "noiseScale", too_many, 0, 1).map(|_| ()).unwrap_err();
    assert_eq!(prop(&e, "field").as_deref(), Some("values"));
}

#[wasm_bindgen_test]
fn the_schema_crosses_with_the_rows_and_limits_the_page_reads() {
    let s = from_js(ddpp::wasm::schema().unwrap());
    let native: serde_json::Value = serde_json::from_str(&ddpp::schema::schema_json()).unwrap();
    assert_eq!(s["table2"], native["table2"]);
    assert_eq!(s["table2"].as_array().map(Vec::len), Some(10));
    assert_eq!(s["studies"]["maxSeeds"], 10_000);
    assert_eq!(s["studies"]["maxValues"], 200);
    assert_eq!(s["studies"]["maxNoiseSteps"], 100);
    let horizon = &s["validation"][1];
    assert_eq!((horizon["key"].as_str(), horizon["lo"].as_f64(), horizon["hi"].as_f64(), horizon["unit"].as_str()), (Some("horizon"), Some(0.5), Some(120.0), Some("s")));
}

#[wasm_bindgen_test]
fn invalid_poles_give_an_error_naming_the_field() {
    let e = ddpp::wasm::parse_poles("0.5, abc", 2, "desiredPoles.sub2").unwrap_err();
    let msg = js_error_message(e);
    assert!(msg.contains("desiredPoles.sub2") && msg.contains("abc"), "{msg}");
    let e = ddpp::wasm::parse_poles("0.5, 1.5", 2, "desiredPoles.sub2").unwrap_err();
    assert!(js_error_message(e).contains("unit circle"));
    let ok = from_js(ddpp::wasm::parse_poles("0.3+0.2i, 0.3-0.2i", 2, "p").unwrap());
    assert_eq!(ok, serde_json::json!([[0.3, 0.2], [0.3, -0.2]]));
    let mut lab = ddpp::wasm::PageLab::new();
    let cfg = serde_json::json!({"desiredPoles": {"sub1": [0.1, 0.2, 0.3, 1.0]}});
    let e = lab.run(to_js(&cfg)).map(|_| ()).unwrap_err();
    assert!(js_error_message(e).contains("desiredPoles.sub1"));
}

fn close(a: &serde_json::Value, b: &serde_json::Value, path: &str) {
    use serde_json::Value::*;
    match (a, b) {
        (Number(x), Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            // Relative 1e-10, and 1e-12 absolute where a signal crosses zero: the exponential
            // integrator's weights (matrix exponentials and products, computed once per robot)
            // differ between the targets in the last bits, and over 460 samples the states then
            // differ by ~1e-14 of their scale (1e-2 … 1), which relative to a value passing near
            // zero is more (θw at sample 106: 4.5e-6, 4.4e-15 apart).
            assert!((x - y).abs() <= 1e-10 * x.abs().max(y.abs()) + 1e-12, "{path}: wasm {x} vs native {y}");
        }
        (Array(x), Array(y)) => {
            assert_eq!(x.len(), y.len(), "{path}");
            for (i, (p, q)) in x.iter().zip(y).enumerate() {
                close(p, q, &format!("{path}[{i}]"));
            }
        }
        (Object(x), Object(y)) => {
            for (k, v) in y {
                close(&x[k], v, &format!("{path}.{k}"));
            }
        }
        (p, q) => assert_eq!(p, q, "{path}"),
    }
}

#[wasm_bindgen_test]
fn the_same_seeds_give_the_same_numbers_as_natively() {
    let native: serde_json::Value = serde_json::from_str(NATIVE).unwrap();
    let mut lab = ddpp::wasm::PageLab::new();
    let got = from_js(lab.run(to_js(&native["config"])).unwrap());
    for key in ["measured", "inputs", "excitation", "noise"] {
        close(&got[key], &native["result"][key], key);
    }
    for s in 0..2 {
        for (i, solve) in native["result"]["subsystems"][s]["solves"].as_array().unwrap().iter().enumerate() {
            close(&got["subsystems"][s]["solves"][i]["outcome"]["f"], &solve["outcome"]["f"], "f");
            close(&got["subsystems"][s]["solves"][i]["outcome"]["metrics"], &solve["outcome"]["metrics"], "metrics");
        }
    }
}

#[wasm_bindgen_test]
fn run_fast_carries_the_same_numbers_as_flat_typed_arrays() {
    let mut lab = ddpp::wasm::PageLab::new();
    let slow = from_js(lab.run(to_js(&serde_json::json!({}))).unwrap());
    let fast = lab.run_fast(to_js(&serde_json::json!({}))).unwrap();
    let get = |o: &JsValue, k: &str| js_sys::Reflect::get(o, &JsValue::from_str(k)).unwrap();
    let states = js_sys::Float64Array::from(get(&fast, "states")).to_vec();
    assert_eq!(states.len(), 461 * 6);
    for k in [0, 17, 460] {
        for i in 0..6 {
            // Within an ulp or two: the test reads `slow` back with serde_json's default
            // (not exactly rounding) float parser, as the module does.
            let want = slow["states"][k][i].as_f64().unwrap();
            assert!((states[k * 6 + i] - want).abs() <= 4.0 * f64::EPSILON * want.abs(), "{} vs {want}", states[k * 6 + i]);
        }
    }
    let pf = get(&fast, "prefiltered");
    let exc = js_sys::Float64Array::from(get(&pf, "excitation")).to_vec();
    assert_eq!(exc.len(), slow["prefiltered"]["excitation"].as_array().unwrap().len() * 2);
    let subs = from_js(get(&fast, "subsystems"));
    assert_eq!(subs, slow["subsystems"]);
}

#[wasm_bindgen_test]
fn the_lab_caches_the_simulation_across_solver_changes() {
    let mut lab = ddpp::wasm::PageLab::new();
    lab.run(to_js(&serde_json::json!({}))).unwrap();
    lab.run(to_js(&serde_json::json!({"solver": {"prefilter": {"order": 3}}}))).unwrap();
    assert_eq!(lab.simulations(), 1);
}

#[wasm_bindgen_test]
fn the_link_codec_round_trips_and_refuses_prototype_paths_through_javascript() {
    let mut patch = ddpp::Config::default();
    patch.solver.prefilter.order = 9;
    let hash = ddpp::wasm::encode_hash(to_js(&serde_json::to_value(&patch).unwrap()), None).unwrap();
    assert_eq!(hash, "solver.prefilter.order=9");
    let back = from_js(ddpp::wasm::decode_hash(&format!("#{hash}")).unwrap());
    assert_eq!(back["config"]["solver"]["prefilter"]["order"], 9);
    assert_eq!(back["presetId"], serde_json::Value::Null);
    let e = ddpp::wasm::decode_hash("target.explicit.__proto__.attrs=1").unwrap_err();
    assert!(js_error_message(e).contains("not a setting"));
    let e = ddpp::wasm::decode_hash(&"x".repeat(1 << 20)).unwrap_err();
    assert!(js_error_message(e).contains("too long"));
}

#[wasm_bindgen_test]
fn serde_wasm_bindgen_keeps_unknown_fields_visible_and_reads_own_properties_only() {
    // Unknown fields deep inside are rejected by name (the object goes through serde_json::Value).
    let mut lab = ddpp::wasm::PageLab::new();
    let e = lab.run(to_js(&serde_json::json!({"solver": {"prefilter": {"ordr": 3}}}))).map(|_| ()).unwrap_err();
    assert!(js_error_message(e).contains("ordr"));
    // An inherited property (a polluted prototype) is not read: only own keys cross.
    let proto = js_sys::Object::new();
    js_sys::Reflect::set(&proto, &JsValue::from_str("sampels"), &JsValue::from_f64(1.0)).unwrap();
    let config = js_sys::Object::create(&proto);
    assert!(lab.run(config.into()).is_ok());
}

#[wasm_bindgen_test]
fn worker_chunks_summarised_in_the_module_equal_the_native_study() {
    let config = serde_json::json!({});
    // Two "workers": seeds 0..5 and 5..9, added out of order.
    let mut mc = ddpp::wasm::MonteCarlo::new(to_js(&config), "noise").unwrap();
    for (a, b) in [(5, 9), (0, 5)] {
        let chunk = ddpp::wasm::run_seeds(to_js(&config), "noise", a, b).unwrap();
        let data = js_sys::Float64Array::from(js_sys::Reflect::get(&chunk, &JsValue::from_str("data")).unwrap()).to_vec();
        mc.add(chunk, &data).unwrap();
    }
    let got = from_js(mc.summary().unwrap());
    let want = serde_json::to_value(ddpp::studies::montecarlo(&ddpp::Config::default(), 9, ddpp::studies::Vary::Noise, None).unwrap()).unwrap();
    assert_eq!(got["seeds"], 9);
    for s in 0..want["solves"].as_array().unwrap().len() {
        for sub in 0..2 {
            close(&got["solves"][s]["subsystems"][sub]["metrics"], &want["solves"][s]["subsystems"][sub]["metrics"], "metrics");
        }
    }
    // A sweep split the same way.
    let values = vec![2.0, 6.0];
    let mut sw = ddpp::wasm::Sweep::new(to_js(&config), "prefilterOrder", values.clone()).unwrap();
    for (a, b) in [(0, 2), (2, 4)] {
        let parts = ddpp::wasm::sweep_chunk(to_js(&config), "prefilterOrder", values.clone(), a, b).unwrap();
        for (i, p) in parts.iter().enumerate() {
            let data = js_sys::Float64Array::from(js_sys::Reflect::get(&p, &JsValue::from_str("data")).unwrap()).to_vec();
            sw.add(i as u32, p, &data).unwrap();
        }
    }
    let got = from_js(sw.summary().unwrap());
    let native = serde_json::to_value(ddpp::studies::sweep_prefilter(&ddpp::Config::default(), 2, 6, 4, None).unwrap()).unwrap();
    close(&got["points"][1]["curves"][2]["subsystems"][0]["metrics"][0], &native["points"][4]["curves"][2]["subsystems"][0]["metrics"][0], "sweep M=6");
    // A record that does not match its description is refused.
    let chunk = ddpp::wasm::run_seeds(to_js(&config), "noise", 0, 1).unwrap();
    assert!(mc.add(chunk, &[1.0, 2.0]).is_err());
    // The accumulators draw their SVG figures: Table 2's values marked for the paper's setting,
    // the current run's values only when the lab's last run is of the study's configuration.
    let mut lab = ddpp::wasm::PageLab::new();
    let before = mc.svg("montecarlo.svg", &lab).unwrap();
    assert!(before.starts_with("<svg") && before.contains("paper (Table 2)") && !before.contains("this seed"));
    lab.run_fast(to_js(&config)).unwrap();
    assert!(mc.svg("montecarlo.svg", &lab).unwrap().contains("this seed"));
    assert!(mc.svg("montecarlo-poles.svg", &lab).unwrap().contains("achieved"));
    assert!(mc.svg("nothing.svg", &lab).is_err());
    let sweep_svg = sw.svg().unwrap();
    assert!(sweep_svg.contains("prefilter order M"), "the sweep's x axis is named");
}

#[wasm_bindgen_test]
fn the_lab_keeps_its_last_result_for_validation_and_the_exports() {
    let mut lab = ddpp::wasm::PageLab::new();
    assert!(lab.csv().is_err());
    lab.run_fast(to_js(&serde_json::json!({}))).unwrap();
    let csv = lab.csv().unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert!(lines[0].starts_with('#') && lines[1].starts_with("t_s,theta_w,"));
    assert_eq!(lines.len(), 2 + 461);
    let json: serde_json::Value = serde_json::from_str(&lab.result_json().unwrap()).unwrap();
    assert_eq!(json["states"].as_array().unwrap().len(), 461);
    assert!(lab.frame_count("validation", None).is_err(), "no validation yet");
    let v = from_js(lab.validate(to_js(&serde_json::json!({"tiltDeg": 5}))).unwrap());
    assert_eq!(v["runs"][1]["label"], "F0");
    assert_eq!(v["runs"][1]["verdict"]["staysUp"], true);
    // the verdicts cross, the trajectories stay in the lab for the drawings
    let native = ddpp::studies::validate_gains(&ddpp::Config::default(), &ddpp::run(&ddpp::Config::default()).unwrap(), &Default::default()).unwrap();
    assert_eq!(v["samples"], native.time.len());
    assert!(v["runs"][1].get("states").is_none());
    assert_eq!(v["runs"].as_array().unwrap().len(), native.runs.len());
    assert_eq!(lab.frame_count("validation", None).unwrap() as usize, native.time.len());
    // per run: its own samples (all of the horizon for a gain that holds the robot)
    assert_eq!(lab.frame_count("validation", Some(1)).unwrap() as usize, native.runs[1].states.len());
    assert!(lab.frame_count("validation", Some(99)).is_err());
    assert_eq!(lab.frame_count("experiment", None).unwrap(), 461);
    assert!(lab.frame_count("elsewhere", None).is_err());
    let svg = lab.validation_svg("TLS+PF", "").unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("nonlinear robot"));
    let e = lab.validate(to_js(&serde_json::json!({"tilt": 5}))).map(|_| ()).unwrap_err();
    assert!(js_error_message(e).contains("tilt"));
}
