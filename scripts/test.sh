#!/usr/bin/env bash
# Sets up (idempotently) and runs every test: native, Wasm under Node, the
# package from Node, the npm tarball installed as a user does, and the page in
# headless Chromium. .ci/run calls this.
#
# The native and Wasm tests build without LTO (the `ci` profile, and the same
# settings for `wasm-pack test`), which changes no number; the Wasm package and
# the page are built as users get them, with LTO. ROTORLAB_BIN names the native
# command line the Node tests compare with.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
export PATH="$PWD/web/node_modules/.bin:$HOME/.cargo/bin:$PATH"   # wasm-opt from npm's binaryen first

started=$SECONDS
step() { printf '\n== %s (at %d s)\n' "$*" $((SECONDS - started)); }

step "format and lints"
cargo fmt --check
cargo clippy --locked --all-targets -- -D warnings

step "native tests (vectors, digests, invariants, validation, properties, CLI, docs)"
cargo test --locked --profile ci
export ROTORLAB_BIN="$PWD/target/ci/rotorlab"

step "Wasm tests under Node: the same vector and digest files"
CARGO_PROFILE_RELEASE_LTO=false CARGO_PROFILE_RELEASE_CODEGEN_UNITS=16 CARGO_PROFILE_RELEASE_INCREMENTAL=true \
  wasm-pack test --node --release --mode no-install -- --locked --test vectors --test digests

step "the package from Node"
wasm-pack build --target nodejs --out-dir target/pkg-node --mode no-install --release -- --locked --features typescript
node --test tests/node/

step "the npm package as a user installs it: pack, install offline, require, import, tsc, examples"
bash scripts/package.sh
node --test tests/npm/

step "the page: build, size budget, browser tests"
bash scripts/build-web.sh
node --test --test-concurrency=1 web/tests/
step "done"
