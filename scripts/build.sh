#!/usr/bin/env bash
# Builds the WebAssembly package into pkg/ (size-optimised profile `wasm`, then binaryen's
# wasm-opt -O3 when scripts/node_modules has it), writes pkg/stamp.json (a hash of every input,
# checked by the tests) and prints its size. pkg/ is committed: rebuild and commit it after
# changing Rust code.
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
# wasm-pack writes a .gitignore of "*" and a copy of the README into pkg/ on every build; the
# package is committed and served as it is, so neither belongs there.
rm -f pkg/.gitignore pkg/README.md
node scripts/pkg-stamp.mjs --write
bytes=$(wc -c < pkg/ddpp_bg.wasm)
gz=$(gzip -9 -c pkg/ddpp_bg.wasm | wc -c)
echo "[build] pkg/ddpp_bg.wasm: $((bytes / 1024)) KiB ($((gz / 1024)) KiB gzipped)$([ -x "$opt" ] || echo ', without wasm-opt')"
