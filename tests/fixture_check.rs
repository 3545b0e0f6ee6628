//! Keeps `tests/fixtures/native_default.json` (the native numbers that the wasm tests compare
//! against) current: it must equal a native run of its own configuration. Regenerate with
//! `DDPP_WRITE_FIXTURE=1 cargo test --test fixture_check`.
#![cfg(not(target_arch = "wasm32"))]

#[test]
fn native_fixture_matches_a_native_run() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/native_default.json");
    let config = ddpp::Config::default();
    let result = ddpp::run(&config).unwrap();
    let fresh = serde_json::json!({"config": config, "result": result});
    if std::env::var_os("DDPP_WRITE_FIXTURE").is_some() {
        std::fs::write(path, serde_json::to_string(&fresh).unwrap()).unwrap();
    }
    let stored: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    assert_eq!(stored, fresh, "tests/fixtures/native_default.json is stale: regenerate it (see the module doc)");
}
