// Types of rotorlab-embed.js (the npm package's `rotorlab/embed`): the <rotorlab-figure>
// element, its events and configure(). The config and metrics types are the Wasm
// package's own (pkg/rotorlab.d.ts, built with the typescript feature).
import type { DivergenceInfo, Metrics, SimConfig } from './pkg/rotorlab.js';

export type { DivergenceInfo, Metrics, SimConfig };

/** One run of a drawn batch: its controller preset, its metrics, how it diverged (or null) and its digest. */
export interface RunResult {
  ctl: string;
  metrics: Metrics;
  diverged: DivergenceInfo | null;
  /** The run's digest: the CLI's `digest` for the same config. */
  digest: string;
}

/** A drawn batch, as set() resolves to it: copies, safe to keep. Its own fields are the primary run's. */
export interface RunDetail extends RunResult {
  /** The group's config. */
  config: SimConfig;
  /** Every run of the batch, one per selected controller. */
  runs: RunResult[];
}

/** The detail of a `rotorlab-run` event. */
export interface RunEventDetail extends RunDetail {
  /** The figure's group (its `group` attribute), or null for a figure without one. */
  group: string | null;
}

/** The element. Attributes: fig, preset, controllers, set, controls, group, height (docs/teaching.md). */
export declare class RotorlabFigure extends HTMLElement {
  /** Starts the page's figures (once) and this one; resolves once its view is built. */
  start(): Promise<unknown>;
  /** The group's config (a copy), or null before the figure has started. */
  readonly config: SimConfig | null;
  /**
   * Sets one field of the group's config, read as the address's `set` is (`path` as
   * `controller.proposed.gains.z.k1`); resolves to the detail of the re-simulation,
   * rejects with an Error naming the field, the value and what is allowed.
   */
  set(path: string, value: unknown): Promise<RunDetail>;
}

export interface ConfigureOptions {
  /**
   * The URL (absolute, or relative to the page) of a folder laid out as the package:
   * pkg/, src/, vendor/, style.css. Needed where a bundler does not follow
   * new URL(…, import.meta.url) (esbuild); null: beside the module's own files.
   */
  base?: string | URL | null;
}

/** Says where the worker, the Wasm and the styles are, before the first figure starts. Throws, naming it, on an unknown option or a base that is no URL, and once the figures have started. */
export declare function configure(options?: ConfigureOptions): void;

declare global {
  interface HTMLElementTagNameMap {
    'rotorlab-figure': RotorlabFigure;
  }
  interface GlobalEventHandlersEventMap {
    /** A figure drew a batch (bubbles, composed). */
    'rotorlab-run': CustomEvent<RunEventDetail>;
    /** A figure could not start (bubbles, composed). */
    'rotorlab-failed': CustomEvent<{ message: string }>;
  }
}
