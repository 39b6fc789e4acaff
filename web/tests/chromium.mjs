// Debian's Chromium as the browser tests, the benchmarks and scripts/screenshot.mjs
// start it: headless, no sandbox (root in a container), no GPU, and no network but
// the page's own server (without the background-networking, component-update and
// sync flags Chromium keeps trying hosts this machine cannot reach).
import { chromium } from 'playwright-core';

export const CHROMIUM = '/usr/bin/chromium';
export const CHROMIUM_ARGS = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync'];

/** A browser started with those flags. */
export const launchChromium = () => chromium.launch({ executablePath: CHROMIUM, args: CHROMIUM_ARGS });
