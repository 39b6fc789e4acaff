#!/usr/bin/env bash
# Builds the static playground into web/dist/ (serve it from any web server)
# and checks the Wasm size budget (gzip -9 at most 150 KB).
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$PWD/web/node_modules/.bin:$HOME/.cargo/bin:$PATH"
case "$(command -v wasm-opt || true)" in
  "$PWD"/web/node_modules/.bin/*) ;;
  *) echo "wasm-opt must come from web/node_modules (npm binaryen); run scripts/setup.sh" >&2; exit 1 ;;
esac
wasm-pack build --target web --out-dir web/pkg --mode no-install --release -- --locked --features typescript
node web/build.mjs
raw=$(wc -c < web/pkg/rotorlab_bg.wasm)
gz=$(gzip -9 -c web/pkg/rotorlab_bg.wasm | wc -c)
echo "rotorlab_bg.wasm: $raw bytes raw, $gz bytes gzip -9 (budget 153600)"
[ "$gz" -le 153600 ] || { echo "the Wasm module is over its 150 KB gzip budget" >&2; exit 1; }
