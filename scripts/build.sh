#!/usr/bin/env bash
# Builds the WebAssembly package into pkg/ (size-optimised profile `wasm`, then binaryen's
# wasm-opt -O3 when scripts/node_modules has it) and prints its size.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="${CARGO_HOME:-$HOME/.cargo}/bin:$PATH"
wasm-pack build --target web --profile wasm --mode no-install --out-dir pkg >/dev/null 2>&1 || wasm-pack build --target web --profile wasm --mode no-install --out-dir pkg
opt=scripts/node_modules/.bin/wasm-opt
if [ -x "$opt" ]; then
  "$opt" -O3 --enable-bulk-memory --enable-nontrapping-float-to-int --enable-sign-ext --enable-mutable-globals \
    --strip-debug --strip-producers pkg/ddpp_bg.wasm -o pkg/ddpp_bg.opt.wasm
  mv pkg/ddpp_bg.opt.wasm pkg/ddpp_bg.wasm
fi
bytes=$(wc -c < pkg/ddpp_bg.wasm)
gz=$(gzip -9 -c pkg/ddpp_bg.wasm | wc -c)
echo "[build] pkg/ddpp_bg.wasm: $((bytes / 1024)) KiB ($((gz / 1024)) KiB gzipped)$([ -x "$opt" ] || echo ', without wasm-opt')"
