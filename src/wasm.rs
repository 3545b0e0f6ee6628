//! The WebAssembly boundary: the only module that mentions `wasm_bindgen`, `js_sys`, `web_sys`,
//! `serde_wasm_bindgen` or `JsValue`.
//!
//! Every export is a few lines: deserialize → call the core → serialize. Values cross with
//! serde-wasm-bindgen in the CLI's camelCase shapes (see [`crate::config::Config`] and
//! [`crate::experiment::RunResult`]); time series cross as `Float64Array`s. Errors become
//! JavaScript `Error`s whose message names the field.
//!
//! serde-wasm-bindgen's struct deserializer reads only the fields a struct declares, so unknown
//! fields would be skipped silently. Objects from JavaScript are therefore read into a
//! `serde_json::Value` first (its `deserialize_any` sees every own key) and then into the Rust
//! type, where `deny_unknown_fields` applies.

use serde::Serialize;
use wasm_bindgen::prelude::*;

use crate::error::Error;

fn internal(what: impl std::fmt::Display) -> JsError {
    JsError::new(&format!("internal error (please report): {what}"))
}

/// Rust → JavaScript: plain objects and arrays (maps as objects, 64-bit integers as numbers).
fn to_js<T: Serialize>(v: &T) -> Result<JsValue, JsError> {
    v.serialize(&serde_wasm_bindgen::Serializer::json_compatible()).map_err(internal)
}

/// JavaScript → `serde_json::Value` (every own enumerable key, so unknown fields stay visible).
fn value_from_js(v: JsValue, what: &str) -> Result<serde_json::Value, JsError> {
    serde_wasm_bindgen::from_value(v).map_err(|e| JsError::new(&format!("{what} is not valid: {e}")))
}

fn config_from_js(v: JsValue) -> Result<crate::config::Config, JsError> {
    crate::config::Config::from_value(value_from_js(v, "config")?).map_err(js_err)
}

fn js_err(e: Error) -> JsError {
    JsError::new(&e.to_string())
}

/// Installs the panic hook (a panic would otherwise show as "unreachable" with no message).
#[wasm_bindgen(start)]
pub fn start() {
    console_error_panic_hook::set_once();
}

/// The crate version.
#[wasm_bindgen]
pub fn version() -> String {
    crate::VERSION.to_string()
}

/// The default configuration (Table 2 column (d)).
#[wasm_bindgen]
pub fn defaults() -> Result<JsValue, JsError> {
    to_js(&crate::config::Config::default())
}

/// The six Table 2 presets `{id, label, description, config}`.
#[wasm_bindgen]
pub fn presets() -> Result<JsValue, JsError> {
    to_js(&crate::config::presets())
}

/// The paper's Table 2 values as `{columns, metrics, values}`: `values[c][k]` is metric
/// `metrics[k]` (the order of [`crate::studies::METRICS`]) of column `columns[c]`.
#[wasm_bindgen(js_name = paperTable)]
pub fn paper_table() -> Result<JsValue, JsError> {
    #[derive(Serialize)]
    struct Out {
        columns: Vec<&'static str>,
        metrics: Vec<&'static str>,
        values: Vec<Vec<f64>>,
    }
    to_js(&Out {
        columns: crate::config::COLUMNS.to_vec(),
        metrics: crate::studies::METRICS.to_vec(),
        values: crate::studies::PAPER.iter().map(|r| r.to_vec()).collect(),
    })
}

/// Parses a typed pole list (`0.5, 0.3+0.2i, 0.3-0.2i`) into `[[re, im], …]`, checking that it
/// has `count` self-conjugate poles inside the unit circle. Errors name `field`.
#[wasm_bindgen(js_name = parsePoles)]
pub fn parse_poles(text: &str, count: usize, field: &str) -> Result<JsValue, JsError> {
    let p = crate::design::parse_poles(text, field).map_err(js_err)?;
    crate::design::validate_poles(&p, count, field).map_err(js_err)?;
    to_js(&crate::experiment::pairs(&p))
}

/// Validates a configuration; throws an `Error` naming the first bad field.
#[wasm_bindgen(js_name = validateConfig)]
pub fn validate_config(config: JsValue) -> Result<(), JsError> {
    let c = config_from_js(config)?;
    c.validate().map(|_| ()).map_err(js_err)
}

/// Runs the data-driven pole-placement method on a user's own recorded data (the CLI's
/// `identify` input and output shapes).
#[wasm_bindgen]
pub fn identify(input: JsValue) -> Result<JsValue, JsError> {
    let i: crate::identify::IdentifyInput = crate::config::from_value_with_path(value_from_js(input, "input")?, "input").map_err(js_err)?;
    to_js(&crate::identify::identify(&i).map_err(js_err)?)
}

/// A fresh random seed from the browser's `crypto.getRandomValues` (through getrandom), for the
/// "new" buttons; the page shows it so that the run can be reproduced.
#[wasm_bindgen(js_name = freshSeed)]
pub fn fresh_seed() -> Result<u32, JsError> {
    crate::rng::fresh_seed().map_err(js_err)
}

/// Decodes a location hash into `{config, presetId}` against the configuration's allow-list
/// (see [`crate::urlstate`]); throws an `Error` naming the link or the setting.
#[wasm_bindgen(js_name = decodeHash)]
pub fn decode_hash(hash: &str) -> Result<JsValue, JsError> {
    to_js(&crate::urlstate::decode_hash(hash).map_err(js_err)?)
}

/// The hash (without `#`) for a configuration: `preset=ID`, or its differences from the
/// defaults.
#[wasm_bindgen(js_name = encodeHash)]
pub fn encode_hash(config: JsValue, preset_id: Option<String>) -> Result<String, JsError> {
    let c = config_from_js(config)?;
    crate::urlstate::encode_hash(&c, preset_id.as_deref()).map_err(js_err)
}

/// Panics on purpose, so that the browser tests can check that the page survives a trap of the
/// module (it re-instantiates it and restores the last good setting). Nothing else calls it.
#[wasm_bindgen(js_name = trapForTesting)]
pub fn trap_for_testing() {
    panic!("trapForTesting was called");
}

/// A stateful lab that caches the pipeline's stages between runs.
#[wasm_bindgen]
pub struct Lab {
    inner: crate::experiment::Lab,
}

#[wasm_bindgen]
impl Lab {
    /// A lab with empty caches.
    #[wasm_bindgen(constructor)]
    pub fn new() -> Lab {
        Lab { inner: crate::experiment::Lab::new() }
    }

    /// Runs the pipeline for a configuration object (missing fields take their defaults, unknown
    /// fields are rejected) and returns the result object.
    pub fn run(&mut self, config: JsValue) -> Result<JsValue, JsError> {
        let c = config_from_js(config)?;
        to_js(&self.inner.run(&c).map_err(js_err)?)
    }

    /// Runs the pipeline like [`Lab::run`], but returns the time series as flat `Float64Array`s
    /// (sample-major: `states[k * 6 + i]` is state i at sample k; `inputs`, `excitation`: 2 per
    /// sample) instead of arrays of rows. Copying a typed array is a memcpy, where parsing
    /// ~15 000 numbers as JSON costs milliseconds: this is the call the page makes on every
    /// redraw. Everything else has the same shape as [`Lab::run`].
    #[wasm_bindgen(js_name = runFast)]
    pub fn run_fast(&mut self, config: JsValue) -> Result<JsValue, JsError> {
        let c = config_from_js(config)?;
        let r = self.inner.run(&c).map_err(js_err)?;
        #[derive(Serialize)]
        #[serde(rename_all = "camelCase")]
        struct Analysis<'a> {
            subsystems: &'a [crate::experiment::SubsystemResult],
            selected: &'a str,
            selected_solve: crate::experiment::SolveId,
            warnings: &'a [String],
        }
        let obj = to_js(&Analysis { subsystems: &r.subsystems, selected: &r.selected, selected_solve: r.selected_solve, warnings: &r.warnings })?;
        let set = |target: &JsValue, key: &str, value: &JsValue| -> Result<(), JsError> {
            js_sys::Reflect::set(target, &JsValue::from_str(key), value).map(|_| ()).map_err(|_| internal("cannot build the result"))
        };
        let series = |data: &[f64]| -> JsValue { js_sys::Float64Array::from(data).into() };
        set(&obj, "time", &series(&r.time))?;
        set(&obj, "states", &series(&r.states.data))?;
        set(&obj, "measured", &series(&r.measured.data))?;
        set(&obj, "noise", &series(&r.noise.data))?;
        set(&obj, "inputs", &series(&r.inputs.data))?;
        set(&obj, "excitation", &series(&r.excitation.data))?;
        let pf = js_sys::Object::new();
        set(&pf, "order", &JsValue::from_f64(r.prefiltered.order as f64))?;
        set(&pf, "noiseTime", &series(&r.prefiltered.noise_time))?;
        set(&pf, "noise", &series(&r.prefiltered.noise.data))?;
        set(&pf, "excitationTime", &series(&r.prefiltered.excitation_time))?;
        set(&pf, "excitation", &series(&r.prefiltered.excitation.data))?;
        set(&obj, "prefiltered", &pf)?;
        Ok(obj)
    }

    /// How many times the robot has been integrated (the cache's effect, for tests).
    pub fn simulations(&self) -> u32 {
        self.inner.simulations as u32
    }
}

impl Default for Lab {
    fn default() -> Self {
        Lab::new()
    }
}
