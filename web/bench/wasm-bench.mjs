// The Node benchmark's loop in headless Chromium: the web build of the package
// (web/dist/pkg, as the page loads it) on the page's main thread. Not a test:
//   node web/bench/wasm-bench.mjs [runs=60]
// after `bash scripts/build-web.sh`.
import { launchChromium } from '../tests/chromium.mjs';
import { fileURLToPath } from 'node:url';
import { startServer } from '../serve.mjs';
import { measure, CONTROLLERS, line } from '../../bench/timing.mjs';

const n = Number(process.argv[2] ?? 60);
const root = fileURLToPath(new URL('../dist/', import.meta.url));
const server = await startServer({ root, port: 0 });
const browser = await launchChromium();
try {
  const page = await browser.newPage();
  await page.goto(server.url);
  const results = await page.evaluate(
    `(async () => {
      const rl = await import('/pkg/rotorlab.js');
      await rl.default();
      return (${measure.toString()})(rl, ${JSON.stringify(CONTROLLERS)}, ${n});
    })()`,
  );
  const version = browser.version();
  for (const r of results) console.log(`${line('chromium', r)} (Chromium ${version})`);
} finally {
  await browser.close();
  await server.close();
}
