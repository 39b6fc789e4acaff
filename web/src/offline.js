// The single-file page, rotorlab-standalone.html (the build writes it beside index.html):
// the export panel downloads it with the current state built in, and it reads that
// state back when it opens. In the file itself the same URL names its own text.
const template = new URL('../rotorlab-standalone.html', import.meta.url);
const META = /<meta name="rotorlab-state" content="[^"]*">/;

/** The state built into this page (a query string), or '' (the address's query goes first). */
export const builtInState = () => document.querySelector('meta[name="rotorlab-state"]')?.content ?? '';

/** The single-file page opening on `query` (a query string), as a Blob. */
export async function offlinePage(query) {
  const r = await fetch(template);
  if (!r.ok) throw new Error(`could not load rotorlab-standalone.html (HTTP ${r.status})`);
  const html = await r.text();
  if (!META.test(html)) throw new Error('rotorlab-standalone.html has no state to set');
  const attr = query.replace(/&/g, '&amp;').replace(/"/g, '&quot;').replace(/</g, '&lt;');
  return new Blob([html.replace(META, `<meta name="rotorlab-state" content="${attr}">`)], { type: 'text/html' });
}
