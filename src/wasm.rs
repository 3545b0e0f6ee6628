//! The WebAssembly boundary: the only module that mentions `wasm_bindgen`, `js_sys` or `JsValue`.
//!
//! Every export is a few lines: deserialize → call the core → serialize. Data cross as the same
//! camelCase JSON shapes as the CLI (see [`crate::config::Config`] and
//! [`crate::experiment::RunResult`]). Errors become JavaScript `Error`s whose message names the
//! field.

use serde::Serialize;
use wasm_bindgen::prelude::*;

use crate::error::Error;

/// Rust → JavaScript through JSON text: `serde_json` writes it and the engine's `JSON.parse`
/// reads it. This keeps one serialisation path (the CLI's), is exact for doubles (shortest
/// round-trip digits), and is smaller and faster than building objects field by field.
fn to_js<T: Serialize>(v: &T) -> Result<JsValue, JsError> {
    let text = serde_json::to_string(v).map_err(|e| JsError::new(&format!("internal error (please report): {e}")))?;
    js_sys::JSON::parse(&text).map_err(|_| JsError::new("internal error (please report): result is not JSON"))
}

/// JavaScript → Rust through `JSON.stringify`, so that `deny_unknown_fields` applies.
fn json_text(v: &JsValue, what: &str) -> Result<String, JsError> {
    js_sys::JSON::stringify(v)
        .ok()
        .and_then(|s| s.as_string())
        .ok_or_else(|| JsError::new(&format!("{what} must be a JSON-compatible object")))
}

fn from_js<T: serde::de::DeserializeOwned>(v: JsValue, what: &str) -> Result<T, JsError> {
    serde_json::from_str(&json_text(&v, what)?).map_err(|e| JsError::new(&format!("{what} is not valid: {e}")))
}

fn config_from_js(v: JsValue) -> Result<crate::config::Config, JsError> {
    crate::config::Config::from_json(&json_text(&v, "config")?).map_err(js_err)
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
    let i: crate::identify::IdentifyInput = from_js(input, "input")?;
    to_js(&crate::identify::identify(&i).map_err(js_err)?)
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
            warnings: &'a [String],
        }
        let obj = to_js(&Analysis { subsystems: &r.subsystems, selected: &r.selected, warnings: &r.warnings })?;
        let set = |target: &JsValue, key: &str, data: &[f64]| -> Result<(), JsError> {
            js_sys::Reflect::set(target, &JsValue::from_str(key), &js_sys::Float64Array::from(data))
                .map(|_| ())
                .map_err(|_| JsError::new("internal error (please report): cannot build the result"))
        };
        set(&obj, "time", &r.time)?;
        set(&obj, "states", &r.states.data)?;
        set(&obj, "measured", &r.measured.data)?;
        set(&obj, "noise", &r.noise.data)?;
        set(&obj, "inputs", &r.inputs.data)?;
        set(&obj, "excitation", &r.excitation.data)?;
        let pf = js_sys::Object::new();
        js_sys::Reflect::set(&pf, &JsValue::from_str("order"), &JsValue::from_f64(r.prefiltered.order as f64))
            .map_err(|_| JsError::new("internal error (please report): cannot build the result"))?;
        set(&pf, "noiseTime", &r.prefiltered.noise_time)?;
        set(&pf, "noise", &r.prefiltered.noise.data)?;
        set(&pf, "excitationTime", &r.prefiltered.excitation_time)?;
        set(&pf, "excitation", &r.prefiltered.excitation.data)?;
        js_sys::Reflect::set(&obj, &JsValue::from_str("prefiltered"), &pf)
            .map_err(|_| JsError::new("internal error (please report): cannot build the result"))?;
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
