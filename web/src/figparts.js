// What the figures share: the section with its head (a title and a row of tool
// buttons), the legend, the summary announced after each draw, the Table view beside
// a plot, a canvas sized for the screen, and the keyboard of a focusable plot. The
// time charts (charts.js), the 3-D path (path3d.js), the theory views and the Study
// panel's plots (studyplots.js) build theirs from these, so they look and behave alike.

/**
 * A small button for a figure's tools. `label` is what assistive technology reads
 * (and the tooltip); `text` what is shown.
 * @param {string} cls extra classes (`png`, `table-view`, `zoom-in`, …)
 * @param {string} text @param {string} label @param {() => void} onClick
 * @returns {HTMLButtonElement}
 */
export function toolButton(cls, text, label, onClick) {
  const b = document.createElement('button');
  b.type = 'button';
  b.className = cls ? `small ${cls}` : 'small';
  b.textContent = text;
  b.setAttribute('aria-label', label);
  b.title = label;
  b.addEventListener('click', onClick);
  return b;
}

/**
 * A figure's section, `<section id="fig-ID" aria-labelledby="fig-ID-title">`, with
 * its head: the title (h2#fig-ID-title) and the tools (.fig-tools), in that order.
 * @param {string} id @param {string} title
 * @param {{ className?: string, tools?: HTMLElement[] }} [opts]
 * @returns {{ el: HTMLElement, head: HTMLElement, tools: HTMLElement }}
 */
export function figureShell(id, title, { className = 'figure', tools = [] } = {}) {
  const el = document.createElement('section');
  el.className = className;
  el.id = `fig-${id}`;
  el.setAttribute('aria-labelledby', `fig-${id}-title`);
  const head = document.createElement('div');
  head.className = 'fig-head';
  const h = document.createElement('h2');
  h.id = `fig-${id}-title`;
  h.textContent = title;
  const box = document.createElement('div');
  box.className = 'fig-tools';
  box.append(...tools);
  head.append(h, box);
  el.append(head);
  return { el, head, tools: box };
}

/** The legend list (`ul.legend`) and the summary paragraph, announced politely when it changes. */
export function legendAndSummary() {
  const legend = document.createElement('ul');
  legend.className = 'legend';
  legend.setAttribute('aria-label', 'Legend');
  const summary = document.createElement('p');
  summary.className = 'summary';
  summary.setAttribute('aria-live', 'polite');
  return { legend, summary };
}

/**
 * A figure's Table view: a button (for the tools) that shows and hides a scrolling
 * region (reachable from the keyboard); render() fills it when it opens and, through
 * refresh(), after each draw while it is open.
 * @param {{ id: string, what: string, region: string, render: () => void }} opts
 *   id: the region's id; what: the figure in the button's label (“Table: WHAT as
 *   numbers”); region: the region's accessible name.
 */
export function tableView({ id, what, region, render }) {
  const table = document.createElement('div');
  table.className = 'table-wrap fig-table';
  table.id = id;
  table.hidden = true;
  table.tabIndex = 0;
  table.setAttribute('role', 'region');
  table.setAttribute('aria-label', region);
  const name = (open) => `${open ? 'Hide table' : 'Table'}: ${what} as numbers`;
  const button = toolButton('table-view', 'Table', name(false), () => {
    const open = table.hidden;
    table.hidden = !open;
    button.setAttribute('aria-expanded', String(open));
    button.textContent = open ? 'Hide table' : 'Table';
    button.setAttribute('aria-label', name(open));
    button.title = name(open);
    if (open) render();
  });
  button.setAttribute('aria-expanded', 'false');
  button.setAttribute('aria-controls', id);
  return { button, table, refresh: () => { if (!table.hidden) render(); } };
}

/**
 * A plot's canvas: an image to assistive technology, named by `label`; focusable
 * (in the tab order) unless `focusable` is false, for plots that take keys.
 * @param {{ className: string, label: string, focusable?: boolean }} opts
 * @returns {HTMLCanvasElement}
 */
export function plotCanvas({ className, label, focusable = true }) {
  const c = document.createElement('canvas');
  c.className = className;
  c.tabIndex = focusable ? 0 : -1;
  c.setAttribute('role', 'img');
  c.setAttribute('aria-label', label);
  return c;
}

/**
 * Sizes `canvas` to w × h CSS pixels at the screen's devicePixelRatio (only when that
 * changes its size) and returns its 2-D context, scaled so that drawing is in CSS pixels.
 * @param {HTMLCanvasElement} canvas @param {number} w @param {number} h
 * @returns {CanvasRenderingContext2D}
 */
export function fitCanvas(canvas, w, h) {
  const dpr = window.devicePixelRatio || 1;
  if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(h * dpr)) {
    canvas.width = Math.round(w * dpr);
    canvas.height = Math.round(h * dpr);
    canvas.style.width = `${w}px`;
    canvas.style.height = `${h}px`;
  }
  const g = canvas.getContext('2d');
  g.setTransform(dpr, 0, 0, dpr, 0, 0);
  return g;
}

/**
 * The keyboard of a focusable plot: handle(key, event) → true when it used the key,
 * whose default (scrolling) is then prevented. Keys held with Alt, Ctrl or Meta are
 * left to the browser.
 * @param {HTMLElement} target @param {(key: string, e: KeyboardEvent) => boolean | void} handle
 */
export function onKeys(target, handle) {
  target.addEventListener('keydown', (e) => {
    if (e.altKey || e.ctrlKey || e.metaKey) return;
    if (handle(e.key, e)) e.preventDefault();
  });
}
