#!/usr/bin/env bash
# Builds the static playground into web/dist/ (serve it from any web server)
# and checks the Wasm size budget (gzip -9 at most 400 KiB).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/wasm-env.sh
wasm-pack build --target web --out-dir web/pkg --mode no-install --release -- --locked --features typescript
node web/build.mjs
raw=$(wc -c < web/pkg/rotorlab_bg.wasm)
gz=$(gzip -9 -c web/pkg/rotorlab_bg.wasm | wc -c)
# 150 KiB held the paper's runs alone; the world models, the theory report
# and the studies (serde_json's text parser, a second step loop per
# controller for metrics-only runs) brought the module to 319 KB gzip; the
# study plan's cell and run descriptions to 320 241, and PID, the sixth
# controller (its own step loops, each controller's law being inlined into
# them), to 328 154; the tuner (CMA-ES, the Tuner and FairRun handles, and
# above all serde_path_to_error's tracked deserializers of the tune spec and
# the outcomes) to 406 662; parsing every spec from a borrowed JSON value, so
# that the types a config, a study and a tune share go through one tracked
# deserializer, brought it to 397 239; each step loop a function of its own
# (binaryen's -ocimfs 3000, Cargo.toml) to 395 576; one non-generic formatter
# of a parse error's path (error.rs) for every spec to 394 948. 400 KiB keeps a ceiling on that.
# (serde_path_to_error costs 16 KB gzip in all: parsing with no path at all
# gives 381 028 bytes, and the field's path in every message is worth it.)
budget=409600
echo "rotorlab_bg.wasm: $raw bytes raw, $gz bytes gzip -9 (budget $budget)"
[ "$gz" -le "$budget" ] || { echo "the Wasm module is over its $((budget / 1024)) KiB gzip budget" >&2; exit 1; }
