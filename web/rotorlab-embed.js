// <rotorlab-figure>: one figure of the rotorlab playground as an HTML element, for
// course pages (see docs/teaching.md). Load this one module, from any origin:
//   <script type="module" src="https://YOUR.HOST/rotorlab/rotorlab-embed.js"></script>
//   <rotorlab-figure fig="thrust" preset="C" controllers="proposed" group="lesson"
//                    controls="u1max,antisat" set="controller.proposed.gains.z.k1:2"></rotorlab-figure>
// or, from the npm package, `import 'rotorlab/embed'` in a bundled page (see
// docs/package.md). Nothing else loads until the first figure scrolls into view; then
// one module instance (src/elements.js), one Wasm module and one worker pool serve
// every figure of the page, all fetched relative to this file (or under the folder
// given to configure()). The attributes are read then.
let app = null; // the one instance: a Promise of src/elements.js's App
const settings = { base: null, read: false }; // configure()'s, and whether the app has read it

/**
 * Says where the worker, the Wasm and the styles are when they are not beside this
 * module's files, as in a bundle made by esbuild (which does not follow
 * new URL(…, import.meta.url)): `base` is the URL, absolute or relative to the page, of
 * a folder laid out as the hosted one or the npm package (pkg/, src/, vendor/,
 * style.css); null: beside this module. Call it before the first figure starts.
 * @param {{ base?: string | URL | null }} options
 */
export function configure(options = {}) {
  const unknown = Object.keys(options ?? {}).filter((k) => k !== 'base');
  if (unknown.length) throw new Error(`rotorlab configure: ${JSON.stringify(unknown[0])} is not an option (the one option is base)`);
  if (settings.read) throw new Error('rotorlab configure: the figures have started; call configure() before the first one starts');
  const { base = null } = options ?? {};
  if (base === null) {
    settings.base = null;
    return;
  }
  let url;
  try {
    if (typeof base !== 'string' && !(base instanceof URL)) throw new Error();
    url = new URL(base, document.baseURI);
  } catch {
    throw new Error(`rotorlab configure: base = ${JSON.stringify(String(base))}: must be the URL of a folder (absolute, or relative to the page), or null`);
  }
  if (!url.pathname.endsWith('/')) url.pathname += '/';
  settings.base = url.href;
}

// The literal specifier is what a bundler follows; in a page it is this file's sibling.
const start = () => (app ??= import('./src/elements.js').then((m) => {
  settings.read = true;
  return m.start({ base: settings.base });
}));

// Figures start when they come near the viewport.
const near = typeof IntersectionObserver === 'undefined' ? null : new IntersectionObserver((entries) => {
  for (const e of entries) {
    if (!e.isIntersecting) continue;
    near.unobserve(e.target);
    e.target.start();
  }
}, { rootMargin: '200px' });

/** The element; registered as rotorlab-figure when this module is evaluated. */
export class RotorlabFigure extends HTMLElement {
  connectedCallback() {
    if (!this.shadowRoot) {
      const root = this.attachShadow({ mode: 'open' });
      const p = document.createElement('p');
      p.textContent = 'rotorlab figure: it loads when it scrolls into view.';
      p.style.cssText = 'margin:0;padding:1em;color:#3d3d3d;font:15px system-ui,sans-serif;border:1px solid #c8cbd0;border-radius:6px';
      root.append(p);
    }
    if (this.view) return;
    if (near) near.observe(this);
    else this.start();
  }

  disconnectedCallback() {
    near?.unobserve(this);
  }

  /** Starts the app (once per page) and this figure (once). */
  start() {
    this.ready ??= start().then((a) => { this.view = a.attach(this); return this.view; });
    this.ready.catch((e) => {
      const p = document.createElement('p');
      p.setAttribute('role', 'alert');
      p.textContent = `rotorlab could not start: ${e.message}`;
      this.shadowRoot.replaceChildren(p);
      this.dispatchEvent(new CustomEvent('rotorlab-failed', { detail: { message: e.message }, bubbles: true, composed: true }));
    });
    return this.ready;
  }

  /** The group's config (a copy), or null before the figure has started. */
  get config() {
    return this.view ? this.view.group.config() : null;
  }

  /**
   * Sets one field of the group's config, read as the address's `set` is. Resolves to
   * the `rotorlab-run` detail of the re-simulation; rejects with an Error naming the
   * field, the value and what is allowed (and changes nothing).
   */
  async set(path, value) {
    const view = await this.start();
    return view.group.set({ [path]: value });
  }
}

if (!customElements.get('rotorlab-figure')) customElements.define('rotorlab-figure', RotorlabFigure);
