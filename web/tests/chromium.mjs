// Debian's Chromium as the browser tests, the benchmarks and scripts/screenshot.mjs
// start it: headless, no sandbox (root in a container), no GPU, and no network but
// the page's own server (without the background-networking, component-update and
// sync flags Chromium keeps trying hosts this machine cannot reach).
import { chromium } from 'playwright-core';

export const CHROMIUM = '/usr/bin/chromium';
export const CHROMIUM_ARGS = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync'];

/** The flags in place of --disable-gpu for a machine with a GPU, as far as one without can
 * show it: ANGLE over SwiftShader, Chromium's CPU implementation of Vulkan, in the GPU
 * process. Canvas, raster and compositing are then "hardware accelerated" (chrome://gpu),
 * so a page's main thread records its canvas drawing and the GPU process rasters it, as on
 * a machine with a GPU; the raster still takes CPU, on the GPU process's thread. */
export const GPU_ARGS = ['--use-angle=swiftshader', '--enable-unsafe-swiftshader'];

/** Those flags; `gpu`: with GPU_ARGS instead of --disable-gpu. */
export const chromiumArgs = ({ gpu = false } = {}) => (gpu ? [...CHROMIUM_ARGS.filter((a) => a !== '--disable-gpu'), ...GPU_ARGS] : CHROMIUM_ARGS);

/** A browser started with chromiumArgs({ gpu }). */
export const launchChromium = ({ gpu = false } = {}) => chromium.launch({ executablePath: CHROMIUM, args: chromiumArgs({ gpu }) });
