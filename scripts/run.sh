#!/usr/bin/env bash
# The one command that sets up, builds and serves ddpp: installs what is missing, builds pkg/,
# and serves the page on 127.0.0.1 (PORT, default 8000; the next free port if busy).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
exec node scripts/serve.mjs
