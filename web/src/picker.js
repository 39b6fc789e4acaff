// The one controller picker, for the page's sidebar, its embed bar and a
// <rotorlab-figure controls="controllers">: a checkbox per controller of the
// catalogue (with its colour and marker), at least one kept checked. It changes the
// state only through the store's `controllers` action.
import { el } from './controls.js';
import { CTL_COLOURS, CTL_MARKERS } from './figures.js';
import { swatch } from './readable.js';

/**
 * The fieldset; ids `${prefix}-ctl-${id}`, each box with data-ctl. sync(ctl) checks the
 * boxes of the controllers in `ctl` (the page's follow() does it for every box).
 * @returns {{ el: HTMLFieldSetElement, sync: (ctl: string[]) => void }}
 */
export function controllerPicker({ cat, store }, { prefix, legend = 'Controllers (overlaid)' }) {
  const fs = el('fieldset', { class: 'controllers' }, el('legend', { text: legend }));
  const err = el('p', { class: 'err', hidden: true, role: 'alert', id: `${prefix}-ctl-err` });
  const boxes = cat.controllers.map((c) => {
    const id = `${prefix}-ctl-${c.id}`;
    const box = el('input', { type: 'checkbox', id, checked: store.get().ctl.includes(c.id) });
    box.dataset.ctl = c.id;
    const sw = swatch({ stroke: CTL_COLOURS[c.id], marker: CTL_MARKERS[c.id] });
    box.addEventListener('change', () => {
      const { ctl } = store.get();
      const next = box.checked ? [...ctl, c.id] : ctl.filter((x) => x !== c.id);
      err.hidden = next.length > 0;
      err.textContent = next.length ? '' : 'Keep at least one controller.';
      if (next.length) store.dispatch({ type: 'controllers', ctl: next });
      else box.checked = true;
    });
    fs.append(el('div', { class: 'ctl-row check' }, box, el('label', { for: id }, sw, document.createTextNode(c.label))));
    return box;
  });
  fs.append(err);
  return { el: fs, sync: (ctl) => { for (const b of boxes) b.checked = ctl.includes(b.dataset.ctl); } };
}
