#!/usr/bin/env bash
# Sets up (idempotently) and runs every test: native, Wasm under Node, the
# package from Node, and the page in headless Chromium. .ci/run calls this.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
export PATH="$PWD/web/node_modules/.bin:$HOME/.cargo/bin:$PATH"   # wasm-opt from npm's binaryen first

step() { printf '\n== %s\n' "$*"; }

step "format and lints"
cargo fmt --check
cargo clippy --locked --release --all-targets -- -D warnings

step "native tests (vectors, digests, invariants, validation, properties, CLI)"
cargo test --locked --release

step "Wasm tests under Node: the same vector and digest files"
wasm-pack test --node --release --mode no-install -- --locked --test vectors --test digests

step "the package from Node"
cargo build --locked --release --bin rotorlab
wasm-pack build --target nodejs --out-dir target/pkg-node --mode no-install --release -- --locked --features typescript
node --test tests/node/

step "the page: build, size budget, browser tests"
bash scripts/build-web.sh
node --test --test-concurrency=1 web/tests/
