#!/usr/bin/env bash
# Sets up (idempotently), builds the Wasm and the page, and serves the
# playground on 127.0.0.1 (PORT, default 8000); prints its URL.
set -euo pipefail
cd "$(dirname "$0")/.."
ROTORLAB_SKIP_BROWSER=1 bash scripts/setup.sh
bash scripts/build-web.sh
exec node web/serve.mjs --port "${PORT:-8000}"
