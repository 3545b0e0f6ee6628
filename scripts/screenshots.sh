#!/usr/bin/env bash
# Updates the README's pictures in docs/ from the current page (the tests never write them).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --browser
node scripts/pkg-stamp.mjs --check 2>/dev/null || bash scripts/build.sh
node tests/e2e/screenshots.mjs
