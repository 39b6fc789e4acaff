// The page's loader (loader.js), started as soon as this is evaluated: the page loads
// it with its own script tag, ahead of the main module graph, and main.js imports
// `boot`, the same module instance, already started.
import { startLoader } from './loader.js';

export const boot = startLoader();
