//! The core's integration tests, one binary for native `cargo test` and for `wasm-pack test
//! --node` alike: the same modules run in both, so the numbers are checked where the page runs
//! them. One binary, not one per file: under wasm32 each test binary is linked and passed through
//! wasm-bindgen on its own, and sixteen of them cost more than their tests (see
//! docs/performance.md, "Test time").
//!
//! Run one module with `cargo test --test suite paper::`. A new core test file goes here as a
//! module; a test that only makes sense natively (it spawns the CLI, writes SVG, fuzzes for long)
//! stays a file of its own in tests/, and a boundary test of a wasm module is `tests/web*.rs`.

#[path = "../common/mod.rs"]
mod common;

mod baseline;
mod dataset;
mod estimators;
mod integrator;
mod lesson;
mod multi_input;
mod noiseless;
mod owndata;
mod paper;
mod placement;
mod plant;
mod report;
mod rig;
mod robot;
mod robot_presets;
mod robustness;
mod stability;
mod studies;
mod trust;
mod validation;
