// The native command line the Node tests compare the package with:
// ROTORLAB_BIN (scripts/test.sh sets it to the build it tested), else the
// release build. A missing binary fails the test that needs it, never skips it.
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');

/** Path of the native `rotorlab` binary; throws with what to do when it is missing. */
export function nativeBin() {
  const bin = process.env.ROTORLAB_BIN || path.join(root, 'target/release/rotorlab');
  if (!fs.existsSync(bin)) {
    throw new Error(`the native rotorlab binary is missing at ${bin}: build it (cargo build --release --bin rotorlab) or set ROTORLAB_BIN`);
  }
  return bin;
}
