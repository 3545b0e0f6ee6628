#!/usr/bin/env bash
# The one command that sets up and runs every test: lints, native tests (cargo test, with the
# property tests), the same core tests and the boundary tests under wasm32 in node (wasm-pack test
# --node), the page's study modules in node (node --test), the check that the committed pkg/
# was built from these sources, and the browser
# end-to-end test of that pkg/ in Debian's Chromium (Playwright). Installs whatever is missing
# first. After changing Rust code, run `bash scripts/build.sh` and commit pkg/.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="${CARGO_HOME:-$HOME/.cargo}/bin:$PATH"
start=$(date +%s)
# Each step's heading says when it began (seconds since the start), so a run shows where its time goes.
step() { printf '\n\033[1m== %s\033[0m  (at %d s)\n' "$*" "$(( $(date +%s) - start ))"; }

step "setup"
bash scripts/setup.sh --browser

step "lint (clippy -D warnings, native and wasm32: both modules, and the own-data module alone)"
cargo clippy --quiet --all-targets -- -D warnings
cargo clippy --quiet --all-targets --target wasm32-unknown-unknown --features wasm-own -- -D warnings
cargo clippy --quiet --lib --target wasm32-unknown-unknown --no-default-features --features wasm-own -- -D warnings

step "native tests (cargo test)"
cargo test

step "wasm32 tests in node (wasm-pack test --node: the library's unit tests, the core suite, the boundary tests of both modules)"
# The dev profile (opt-level 1 for the crate, 3 for its dependencies; Cargo.toml) without debug
# info, and only the test binaries that hold wasm32 tests: the native-only ones (the CLI, SVG
# files, long fuzzing) would be linked and passed through wasm-bindgen to run nothing.
CARGO_PROFILE_DEV_DEBUG=0 wasm-pack test --node --mode no-install -- --lib --test suite --test web --test web_owndata --features wasm-own

step "page modules in node (node --test: the studies' and the robot tab's worker protocols and runners, on the committed pkg/)"
node --test tests/node/

step "the committed pkg/ matches its sources (pkg/stamp.json), and the lab module is within its size budget"
node scripts/pkg-stamp.mjs --check
node tests/pkg/stamp.mjs
bash scripts/wasm-size.sh --check

step "browser end-to-end test (Chromium)"
node tests/e2e/e2e.mjs

echo
echo "all test layers passed in $(( $(date +%s) - start )) s"
