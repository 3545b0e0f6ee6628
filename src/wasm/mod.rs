//! The WebAssembly boundary: the only module that mentions `wasm_bindgen`, `js_sys`, `web_sys`,
//! `serde_wasm_bindgen` or `JsValue`.
//!
//! Two packages are built from this crate (`scripts/build.sh`), each from one feature:
//! - [`lab`] (feature `wasm-lab`, the default) → `pkg/ddpp.js`: the page's main thread and the
//!   study workers — the simulation, the studies, and every chart;
//! - [`own`] (feature `wasm-own`) → `pkg/ddpp_own.js`: the own-data worker — reading records,
//!   identification with every estimator, validation, the bootstrap, and the data of the own-data
//!   charts (which cross back to the main thread and are drawn by the lab module).
//!
//! They never import each other (nor the CLI): what they share is here — the conversions, the
//! panic hook, `version`, and the defaults of own data, which the main thread needs before the
//! worker has loaded its module (to fill the form). The limits of an own-data file are in the
//! lab module's `schema()`.
//!
//! Every refusal is a JavaScript `Error` carrying the error as data ([`js_err`]): `code`, and
//! for a bad input the `field` it names and the `value` it quotes, whether the core refused it
//! or the boundary did ([`refuse`]: a request the core never sees, such as an unknown axis).
//!
//! serde-wasm-bindgen's struct deserializer reads only the fields a struct declares, so unknown
//! fields would be skipped silently. Objects from JavaScript are therefore read into a
//! `serde_json::Value` first (its `deserialize_any` sees every own key) and then into the Rust
//! type, where `deny_unknown_fields` applies.

use serde::Serialize;
use wasm_bindgen::prelude::*;

use crate::error::Error;

#[cfg(feature = "wasm-lab")]
pub mod lab;
#[cfg(feature = "wasm-own")]
pub mod own;

#[cfg(feature = "wasm-lab")]
pub use lab::*;
#[cfg(feature = "wasm-own")]
pub use own::*;

fn internal(what: impl std::fmt::Display) -> JsValue {
    plain(&format!("internal error (please report): {what}"))
}

/// Rust → JavaScript: plain objects and arrays (maps as objects, 64-bit integers as numbers).
///
/// Through a `serde_json::Value`: every result type's `Serialize` is then instantiated for one
/// serializer (serde_json's value serializer, which `resultJson`'s text needs anyway) instead of
/// two, which keeps the module smaller; `Value` itself crosses with serde-wasm-bindgen.
fn to_js<T: Serialize>(v: &T) -> Result<JsValue, JsValue> {
    value_to_js(&serde_json::to_value(v).map_err(internal)?)
}

/// A `serde_json::Value` → JavaScript.
fn value_to_js(value: &serde_json::Value) -> Result<JsValue, JsValue> {
    value.serialize(&serde_wasm_bindgen::Serializer::json_compatible()).map_err(internal)
}

/// Rust → JSON text, through the same `serde_json::Value` as [`to_js`].
fn to_json_text<T: Serialize>(v: &T) -> Result<String, JsValue> {
    serde_json::to_value(v).map(|value| value.to_string()).map_err(internal)
}

/// JavaScript → `serde_json::Value` (every own enumerable key, so unknown fields stay visible).
fn value_from_js(v: JsValue, what: &str) -> Result<serde_json::Value, JsValue> {
    serde_wasm_bindgen::from_value(v).map_err(|e| refuse(what, format!("is not valid: {e}")))
}

/// A JavaScript `Error` whose `message` is the core's, carrying the error as data for the page to
/// act on without reading the words: `code` (see [`Error::code`]), `field` (the path of the
/// offending field, for an input error) and `value` (the bad value as the message quotes it, when
/// it does).
fn js_err(e: Error) -> JsValue {
    let v: JsValue = js_sys::Error::new(&e.to_string()).into();
    let _ = js_sys::Reflect::set(&v, &JsValue::from_str("code"), &JsValue::from_str(e.code()));
    if let Error::Invalid { field, .. } = &e {
        let _ = js_sys::Reflect::set(&v, &JsValue::from_str("field"), &JsValue::from_str(field));
    }
    if let Some(value) = e.bad_value() {
        let _ = js_sys::Reflect::set(&v, &JsValue::from_str("value"), &JsValue::from_str(value));
    }
    v
}

/// A refusal of the boundary itself (a request the core never sees): an input error naming
/// `field`, as [`js_err`] makes it (`message` reads "`field` `what`").
fn refuse(field: &str, what: impl Into<String>) -> JsValue {
    js_err(Error::invalid(field, what))
}

/// A JavaScript `Error` with `message` only: a call out of order ("no result yet"), not a bad
/// value.
fn plain(message: &str) -> JsValue {
    js_sys::Error::new(message).into()
}

/// Sets `key` of a JavaScript object.
#[cfg_attr(not(feature = "wasm-lab"), allow(dead_code))]
fn set(target: &JsValue, key: &str, value: &JsValue) -> Result<(), JsValue> {
    js_sys::Reflect::set(target, &JsValue::from_str(key), value).map(|_| ()).map_err(|_| internal("cannot build the result"))
}

#[cfg_attr(not(feature = "wasm-lab"), allow(dead_code))]
fn float_array(data: &[f64]) -> JsValue {
    js_sys::Float64Array::from(data).into()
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

/// `n` default desired poles as `[[re, im], …]` (distinct, real, inside the unit circle).
#[wasm_bindgen(js_name = defaultPoles)]
pub fn default_poles(n: u32) -> Result<JsValue, JsValue> {
    let n = (n as usize).min(crate::solver::MAX_STATES);
    let poles: Vec<crate::linalg::C64> = crate::identify::default_poles(n).iter().map(|p| p.to_complex()).collect();
    to_js(&crate::experiment::pairs(&poles))
}

/// The own-data settings beyond the columns, window, poles and method, with their defaults and
/// ranges, for the page's form (see [`crate::identify::OwnSettings`]).
#[wasm_bindgen(js_name = ownSettings)]
pub fn own_settings() -> Result<JsValue, JsValue> {
    to_js(&crate::identify::OwnSettings::describe())
}
