// The views registry: one factory per `view` of figures.js, for the page and for
// <rotorlab-figure> alike. makeView(def, ctx) builds the view a figure names and makes
// it lazy (drawn when on screen, else when it scrolls into view or the page is idle);
// a figure whose view is not here is an error (a message naming it), never drawn as
// something else.
import * as rl from '../pkg/rotorlab.js';
import { Figure } from './charts.js';
import { PathView } from './path3d.js';
import { el } from './controls.js';
import { renderMetrics } from './metrics.js';
import { summarize } from './readable.js';
import { quote } from './state.js';
import { AntiWindupPanel, StabilityPanel } from './theory.js';
import { RbfMapView } from './rbfmap.js';
import { LawPanel } from './law.js';

/**
 * What draws one figure of figures.js.
 * @typedef {object} View
 * @property {object} def the figures.js entry it draws
 * @property {HTMLElement} el its section (the lazy observer watches it)
 * @property {(runs: object[]) => (object|null)} update draws `runs` now; returns the points per chart, or null
 * @property {(runs: object[]) => (object|null)} setRuns draws now when visible, else keeps them pending (added by makeView)
 * @property {() => (object|null)} flush draws what is pending (added by makeView)
 * @property {object[]|null} pending runs given while off screen, not drawn yet
 * @property {(idx: number|null) => void} [setMarker] follows the shared cursor
 * @property {(col: string|null, ctl?: string) => number} [highlight] highlights the lines that read `col`; returns how many
 * @property {(h: number) => void} [setHeight] the height of each chart
 */

/**
 * What a factory reads: `core` and `group` always, `parent` (where the view puts its
 * section); the rest only where the page has it.
 * @typedef {object} ViewContext
 * @property {import('./core.js').Core} core
 * @property {import('./core.js').Group} group
 * @property {HTMLElement} parent
 * @property {number} [height] per chart (time views) or of the canvas (path)
 * @property {string} [sync] the key of the charts that share cursor and zoom
 * @property {(idx: number|null) => void} [onCursor] a chart's cursor moved
 * @property {(idx: number) => void} [seek] puts every chart's cursor at a sample (the 3-D view's Play)
 * @property {HTMLElement} [panel] metrics: the page's own panel (else a section of its own in `parent`)
 * @property {object} [controls] law: the page's Controls (its switches write the config)
 * @property {(col: string|null) => string[]} [highlight] law: highlights a column's curves
 */

const describe = (def, { core }) => (runs) => summarize(def.id, runs, core.cat);

/** @type {Record<string, (def: object, ctx: ViewContext) => object>} */
const VIEWS = {
  time: (def, c) => new Figure(def, c.parent, { context: c.core.charts, height: c.height, onCursor: c.onCursor, sync: c.sync, describe: describe(def, c) }),
  path: (def, c) => {
    const v = new PathView(def, c.parent, { describe: describe(def, c), seek: c.seek });
    if (c.height) v.height = c.height;
    return v;
  },
  metrics: (def, { core, group, parent, panel }) => {
    let box = panel;
    let body = panel?.querySelector('#metrics');
    if (!panel) {
      body = el('div');
      box = el('section', { class: 'figure', 'aria-labelledby': 'fig-metrics-title' }, el('h2', { id: 'fig-metrics-title', text: def.title }), body);
      parent.append(box);
    }
    return {
      def,
      el: box,
      update: (runs) => {
        const s = group.store.get();
        renderMetrics(body, { runs, table: rl.referenceTable(s.preset), metric: s.metric, preset: s.preset, axes: core.cat.axes });
      },
    };
  },
  stability: (def, { core, parent }) => new StabilityPanel(def, parent, { axes: core.cat.axes }),
  rbfmap: (def, { core, parent }) => new RbfMapView(def, parent, { axes: core.cat.axes, moveCursor: (i) => core.charts.moveCursor(i) }),
  law: (def, { core, parent, controls, highlight }) => new LawPanel(def, parent, { axes: core.cat.axes, controls, highlight }),
  antiwindup: (def, { core, parent }) => new AntiWindupPanel(def, parent, { pool: core.pool }),
};

/** The view ids the registry draws. */
export const VIEW_IDS = Object.freeze(Object.keys(VIEWS));

/**
 * The view of figure `def` (an entry of figures.js), lazy; throws an Error naming the
 * figure, its view and the views there are when the registry has no such view.
 * @param {object} def
 * @param {ViewContext} ctx
 * @returns {View}
 */
export function makeView(def, ctx) {
  if (!Object.hasOwn(VIEWS, def.view)) {
    throw new Error(`fig: ${quote(String(def.id))} is drawn by the view ${quote(String(def.view))}, which is not a view (${VIEW_IDS.join(', ')}); it is not shown`);
  }
  return ctx.core.charts.makeLazy(VIEWS[def.view](def, ctx));
}
