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

step "the crate: its docs build warning-free (docs.rs's settings), cargo package ships only the crate"
RUSTDOCFLAGS="-D warnings" cargo doc --locked --no-deps
# The library and CLI, the named benches, the study examples, the README with
# the pages it links and both licences; nothing of the tests, page or scripts.
listed=$(cargo package --list --locked --offline --allow-dirty)   # the files, not a check of git state
for f in src/lib.rs src/bin/rotorlab/main.rs benches/study.rs examples/studies/gain-map-z.json \
  docs/model.md README.md LICENSE-MIT LICENSE-APACHE; do
  grep -qx "$f" <<<"$listed" || { echo "cargo package leaves out $f" >&2; exit 1; }
done
if grep -E '^(tests|web|scripts|bench|\.cargo|\.ci)/' <<<"$listed"; then
  echo "cargo package ships the files above, which are not part of the crate" >&2
  exit 1
fi

step "native tests (vectors, digests, invariants, validation, properties, CLI, docs; the crate docs' example)"
cargo test --locked --profile ci
export ROTORLAB_BIN="$PWD/target/ci/rotorlab"

step "a study as 4 shards under GNU parallel, merged: the unsharded output, byte for byte"
# The recipe of docs/studies.md §6.5 as written there, with this build's
# `rotorlab` on PATH; 150 runs (3 controllers × 50 draws), a few seconds.
shards=$(mktemp -d)
cp examples/studies/heavier-plant-pd-vs-proposed.json "$shards/spec.json"
(
  cd "$shards"
  export PATH="$(dirname "$ROTORLAB_BIN"):$PATH"
  parallel rotorlab study spec.json --shard {}/4 --threads 1 --out part-{}.json ::: 0 1 2 3
  rotorlab study merge part-*.json --out study.json
  rotorlab study spec.json --out whole.json
  cmp whole.json study.json
)
rm -rf "$shards"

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
