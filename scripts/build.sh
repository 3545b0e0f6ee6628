#!/usr/bin/env bash
# Builds the two WebAssembly packages of the crate into pkg/ (size-optimised profile `wasm`, then
# binaryen's wasm-opt -O3 when scripts/node_modules has it):
#   pkg/ddpp.js,     pkg/ddpp_bg.wasm      the lab module (feature wasm-lab, the default): the
#                                          page's main thread and its study workers
#   pkg/ddpp_own.js, pkg/ddpp_own_bg.wasm  the own-data module (feature wasm-own): the page's
#                                          own-data worker
# then writes pkg/stamp.json (a hash of every input, checked by the tests) and prints both sizes
# (scripts/wasm-size.sh; CI fails when the lab module exceeds its budget). pkg/ is committed:
# rebuild and commit it after changing Rust code.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="${CARGO_HOME:-$HOME/.cargo}/bin:$PATH"

# build OUT_DIR OUT_NAME [cargo args…]: one package (quiet unless it fails, then again loudly).
build() {
  local dir=$1 name=$2
  shift 2
  wasm-pack build --target web --profile wasm --mode no-install --out-dir "$dir" --out-name "$name" -- "$@" >/dev/null 2>&1 \
    || wasm-pack build --target web --profile wasm --mode no-install --out-dir "$dir" --out-name "$name" -- "$@"
}
build pkg ddpp
# The own-data module goes through a directory of its own (wasm-pack rewrites the package.json
# and .gitignore of its output directory), then joins the lab module in pkg/.
rm -rf target/pkg-own
build target/pkg-own ddpp_own --no-default-features --features wasm-own
for f in ddpp_own.js ddpp_own_bg.wasm ddpp_own.d.ts ddpp_own_bg.wasm.d.ts; do cp "target/pkg-own/$f" "pkg/$f"; done

opt=scripts/node_modules/.bin/wasm-opt
if [ -x "$opt" ]; then
  for m in ddpp_bg ddpp_own_bg; do
    # --low-memory-unused: rustc links wasm32 stack-first (the stack grows down from 1 MiB to 0,
    # the data lies above it), so the low 1 KiB is touched only by a stack within 1 KiB of
    # overflowing; the assumption lets binaryen fold constant offsets into loads and stores
    # (-3.7 KiB gzipped of the lab module, no slower).
    "$opt" -O3 --low-memory-unused --enable-bulk-memory --enable-nontrapping-float-to-int --enable-sign-ext --enable-mutable-globals \
      --strip-debug --strip-producers "pkg/$m.wasm" -o "pkg/$m.opt.wasm"
    mv "pkg/$m.opt.wasm" "pkg/$m.wasm"
  done
fi
# wasm-pack writes a .gitignore of "*" and a copy of the README into pkg/ on every build; the
# package is committed and served as it is, so neither belongs there. Its package.json lists the
# lab module's files only: the own-data module's are added.
rm -f pkg/.gitignore pkg/README.md
node -e '
  const fs = require("fs");
  const p = JSON.parse(fs.readFileSync("pkg/package.json", "utf8"));
  p.files = ["ddpp_bg.wasm", "ddpp.js", "ddpp.d.ts", "ddpp_own_bg.wasm", "ddpp_own.js", "ddpp_own.d.ts"];
  fs.writeFileSync("pkg/package.json", JSON.stringify(p, null, 2) + "\n");
'
node scripts/pkg-stamp.mjs --write
# The service worker's manifest names the new stamp (docs/deploy.md, "Offline use").
node scripts/precache.mjs --write
bash scripts/wasm-size.sh "$([ -x "$opt" ] || echo 'without wasm-opt')"
