// The theory figures on the playground page, wired in with a few hooks from
// main.js: what their views read besides the core (views.js: the law's highlights,
// the shared cursor for the 3-D view's Play), the extra run that records the theory
// (theory.js's theoryFeed: the primary proposed run only, when idle and a theory
// figure is on screen) and their place on the page.
import { el } from './controls.js';
import { theoryFeed } from './theory.js';
import { percent } from './format.js';

/** page: main.js's ({ cat, pool, controls, store }); charts: the core's ChartContext; views() → every view of the page;
 * drawn() after the theory views take a run (what they leave off screen is drawn when idle). */
export function theoryViews({ page, charts, onCursor, views, busy, drawn }) {
  const { cat, pool, controls } = page;
  const owned = new Set();
  let law = null;
  let feed = null;
  const highlight = (col) => {
    const where = [];
    for (const v of views()) if (v.highlight && v.highlight(col, 'proposed') > 0) where.push(v.def.title);
    return where;
  };
  return {
    /** What the views registry gives the page's views besides the core (views.js ViewContext). */
    context: {
      controls,
      highlight,
      /** Puts every chart's cursor at sample i (the views follow through onCursor). */
      seek: (i) => charts.moveCursor(i) || onCursor(i),
    },
    /** After the views are built: the theory ones get their runs from the feed. */
    start(defs, list) {
      defs.forEach((f, i) => { if (f.theory) owned.add(list[i]); });
      law = list.find((v, i) => defs[i].view === 'law') ?? null;
      // On the full page they follow the metrics, under a heading of their own.
      const metrics = document.getElementById('metrics-panel');
      const mine = list.filter((v, i) => defs[i].page);
      if (mine.length && metrics && !page.store.get().embed) {
        const box = el('section', { class: 'figures theory-figures', id: 'theory', 'aria-labelledby': 'theory-title' },
          el('h2', { id: 'theory-title', class: 'section-title', text: 'The theory beside the flight' }),
          el('p', { class: 'desc', text: 'What the paper’s proof (section 3.2, Eqs. 29–44) guarantees for the gains on the screen, beside what the simulated quadrotor does; the law term by term; saturation that lasts. These figures read a second run of the primary Proposed controller with the theory recorded, made when the page is idle.' }),
          ...mine.map((v) => v.el));
        metrics.after(box);
      }
      if (!owned.size) return;
      // The outside-reach share per loop, in the metrics panel.
      const panel = document.getElementById('metrics-panel');
      if (panel && !panel.hidden) {
        const p = el('p', { class: 'fig-note', id: 'outside-reach' });
        panel.append(p);
        owned.add({
          el: p,
          setRuns: (runs) => {
            const r = runs.find((x) => x.theory?.stability);
            p.textContent = !r ? '' : `Share of the run outside the RBF network’s reach, max_j ξj(e) < 0.01 (${r.label}): `
              + cat.axes.map((a) => `${a.symbol} ${percent(r.theory.stability.loops[a.id].outside_reach)}`).join(', ');
            for (const a of cat.axes) p.dataset[a.id] = r ? String(r.theory.stability.loops[a.id].outside_reach) : '';
            return null;
          },
        });
      }
      feed = theoryFeed({ pool, busy, views: [...owned], drawn });
    },
    owns: (v) => owned.has(v),
    shown: (runs) => feed?.shown(runs),
    sync: (config) => law?.sync(config),
  };
}
