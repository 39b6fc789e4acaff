#!/usr/bin/env bash
# Instructions one 30-s scenario B run takes in Wasm under Node (TurboFan code
# only, one thread), counted by callgrind: (I(12 runs) − I(2 runs)) / 10, so
# start-up and compilation cancel. Repeatable to about ±0.5 %, whatever else
# the machine is doing, which wall-clock medians on a shared VM are not.
#   bench/wasm-instructions.sh [controller …]     (default: proposed pd)
# Needs valgrind and target/pkg-node (scripts/test.sh builds it).
set -euo pipefail
cd "$(dirname "$0")/.."
pkg=${PKG:-$PWD/target/pkg-node/rotorlab.js}
count() { # controller runs
  valgrind --tool=callgrind --smc-check=all-non-file --callgrind-out-file=/dev/null \
    node --single-threaded --no-liftoff -e "
      const rl = require('$pkg');
      const cfg = rl.defaultConfig('B', '$1');
      for (let i = 0; i < $2; i++) rl.simulate(cfg).free();" 2>&1 | awk '/Collected/ {print $4}'
}
for ctl in "${@:-proposed pd}"; do
  for c in $ctl; do
    a=$(count "$c" 2); b=$(count "$c" 12)
    echo "wasm/node scenario_B/$c: $(( (b - a) / 10 )) instructions a run"
  done
done
