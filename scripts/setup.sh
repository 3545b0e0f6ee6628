#!/usr/bin/env bash
# Installs what building and testing ddpp need, skipping what is already there:
#   the wasm32 Rust target, wasm-pack 0.15.1, wasm-bindgen-cli 0.2.130 (the version pinned in
#   Cargo.toml), the npm packages of scripts/ (binaryen's wasm-opt) and, with --browser, Debian's
#   chromium + chromium-driver and the npm packages of tests/e2e (playwright-core).
# Versions and the reasons for each flag are in the toolchain notes of docs/architecture.md.
set -euo pipefail
cd "$(dirname "$0")/.."

browser=no
[ "${1:-}" = "--browser" ] && browser=yes

say() { printf '\033[1m[setup]\033[0m %s\n' "$*"; }

export PATH="${CARGO_HOME:-$HOME/.cargo}/bin:$PATH"
command -v cargo >/dev/null || { echo "cargo is missing: install Rust with rustup first (https://rustup.rs)"; exit 1; }
command -v node >/dev/null && command -v npm >/dev/null || { echo "node and npm are missing: install Node.js 20 or newer"; exit 1; }

if ! rustup target list --installed 2>/dev/null | grep -qx wasm32-unknown-unknown; then
  say "adding the wasm32-unknown-unknown target"
  rustup target add wasm32-unknown-unknown
fi

if ! wasm-pack --version 2>/dev/null | grep -q '0\.15\.1'; then
  say "installing wasm-pack 0.15.1 (about 2 minutes)"
  cargo install --force wasm-pack --locked --version 0.15.1
fi

# wasm-pack uses the wasm-bindgen on PATH only when it equals the version in Cargo.lock.
want_bindgen=$(grep -A1 '^name = "wasm-bindgen"$' Cargo.lock | sed -n 's/^version = "\(.*\)"/\1/p' | head -n1)
want_bindgen=${want_bindgen:-0.2.130}
if ! wasm-bindgen --version 2>/dev/null | grep -q " $want_bindgen\$"; then
  say "installing wasm-bindgen-cli $want_bindgen (about 5 minutes; not --locked, see docs/architecture.md)"
  cargo install --force wasm-bindgen-cli --version "$want_bindgen"
fi

if [ ! -x scripts/node_modules/.bin/wasm-opt ]; then
  say "installing binaryen (wasm-opt) from npm"
  (cd scripts && npm ci --no-audit --no-fund --loglevel=error) || say "binaryen could not be installed: pkg/ will be built without wasm-opt (larger, still correct)"
fi

if [ "$browser" = yes ]; then
  if [ ! -x /usr/bin/chromium ] || [ ! -x /usr/bin/chromedriver ]; then
    say "installing Debian chromium and chromium-driver"
    if [ "$(id -u)" = 0 ]; then
      apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium chromium-driver >/dev/null
    else
      sudo apt-get update -qq && sudo DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium chromium-driver >/dev/null
    fi
  fi
  if [ ! -d tests/e2e/node_modules/playwright-core ] || [ ! -d tests/e2e/node_modules/axe-core ]; then
    say "installing playwright-core (uses /usr/bin/chromium; downloads no browser) and axe-core"
    (cd tests/e2e && npm ci --no-audit --no-fund --loglevel=error)
  fi
fi
say "tools ready"
