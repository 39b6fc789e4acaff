// The native command line for the tests that compare against it (Node package
// tests and the browser tests): ROTORLAB_BIN when set (scripts/test.sh sets it to
// the build its native tests ran), else target/release/rotorlab. Run on their own,
// the tests build that here (cargo build --release --bin rotorlab) and fail with the
// reason when that fails: a test that needs the CLI never passes without it.
import { execFileSync } from 'node:child_process';
import { existsSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

export const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');

/** ROTORLAB_BIN, or the path of target/release/rotorlab (under CARGO_TARGET_DIR when set), built if missing. */
export function cliBinary() {
  if (process.env.ROTORLAB_BIN) {
    if (!existsSync(process.env.ROTORLAB_BIN)) throw new Error(`ROTORLAB_BIN names ${process.env.ROTORLAB_BIN}, which does not exist`);
    return process.env.ROTORLAB_BIN;
  }
  const bin = path.join(process.env.CARGO_TARGET_DIR || path.join(root, 'target'), 'release', 'rotorlab');
  if (existsSync(bin)) return bin;
  try {
    execFileSync('cargo', ['build', '--release', '--bin', 'rotorlab'], { cwd: root, stdio: ['ignore', 'inherit', 'inherit'] });
  } catch (e) {
    throw new Error(`the native CLI ${bin} is missing and \`cargo build --release --bin rotorlab\` failed (${e.message}); build it, then run the tests again`);
  }
  if (!existsSync(bin)) throw new Error(`\`cargo build --release --bin rotorlab\` left no ${bin}`);
  return bin;
}

/** Runs the CLI with `args`; its standard output as text. */
export function cli(args) {
  return execFileSync(cliBinary(), args, { encoding: 'utf8', maxBuffer: 64 << 20 });
}
