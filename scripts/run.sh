#!/usr/bin/env bash
# The one command that sets up, builds and serves ddpp: installs what is missing, rebuilds pkg/
# if it does not match the sources, and serves the page on 127.0.0.1 (PORT, default 8000; the
# next free port if busy).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
# pkg/ is committed; rebuild it only when it does not match the sources and tools here.
node scripts/pkg-stamp.mjs --check 2>/dev/null || bash scripts/build.sh
exec node scripts/serve.mjs
