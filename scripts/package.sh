#!/usr/bin/env bash
# Builds the npm package: target/npm/rotorlab-VERSION.tgz (`npm pack` of the
# folder target/npm/rotorlab that scripts/package.mjs assembles; the version
# and licence come from Cargo.toml). One cargo build of the Wasm (release, with
# the typescript feature, so every type the .d.ts files name exists), then
# wasm-bindgen once per target (nodejs for `require`, web for pages and
# bundlers) over that one module. Both targets give the same .wasm, so the
# package ships it once; wasm-opt runs on it with the flags of Cargo.toml's
# wasm-pack metadata. When scripts/test.sh has just built the Wasm packages,
# the cargo build is already fresh and this takes seconds.
#   bash scripts/package.sh      # prints the tarball's path and size
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/wasm-env.sh
target_dir=$(cargo metadata --no-deps --format-version 1 --offline | node -e 'let s="";process.stdin.on("data",(d)=>s+=d).on("end",()=>console.log(JSON.parse(s).target_directory))')
cargo build --locked --release --lib --target wasm32-unknown-unknown --features typescript
wasm="$target_dir/wasm32-unknown-unknown/release/rotorlab.wasm"
gen="$target_dir/npm/bindgen"
rm -rf "$gen"
for t in nodejs web; do
  wasm-bindgen --target "$t" --out-dir "$gen/$t" --out-name rotorlab "$wasm"
done
cmp -s "$gen/nodejs/rotorlab_bg.wasm" "$gen/web/rotorlab_bg.wasm" \
  || { echo "package: wasm-bindgen's nodejs and web targets gave different .wasm files; the package ships one" >&2; exit 1; }
node scripts/package.mjs --bindgen "$gen" --out "$target_dir/npm"
