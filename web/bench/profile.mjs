// CPU profiles of the page (CDP Profiler) read by what their time went to, for the
// benchmarks' --profile: self time by area of the page and by function, the bundle's
// lines named back to their modules through its source map.
import { readFileSync } from 'node:fs';
import { PAGE } from '../build.mjs';

// The profile's self time per change, by what it is: the modules of the page (by file), uPlot, the GC, native work.
const AREAS = [
  [/uPlot/, 'uPlot (its script: paths, canvas calls)'], [/charts\.js/, 'charts.js (time figures)'], [/path3d\.js/, '3-D view (path3d.js)'],
  [/rbfmap\.js/, 'RBF map (rbfmap.js)'], [/law\.js/, 'the law in MathML (law.js)'], [/theory\.js|theorypage\.js/, 'theory panels (theory.js)'],
  [/metrics\.js/, 'metrics tables (metrics.js)'], [/readable\.js|figures\.js|format\.js/, 'summaries, series (readable.js, figures.js)'],
  [/core\.js|scheduler\.js|store\.js|state\.js|main\.js|sim\.js|views\.js|sidebar\.js|controls\.js/, 'core, scheduler, store, controls'],
];
// The page's bundle (src/page.js) named back to its modules: the module of each of its
// lines, from the source map's first segment on the line.
const B64 = 'ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/';
export function lineSources(mapFile) {
  let map;
  try { map = JSON.parse(readFileSync(mapFile, 'utf8')); } catch { return null; }
  const out = [];
  let source = 0;
  for (const line of map.mappings.split(';')) {
    const seg = line.split(',')[0];
    if (seg) {
      // Base64 VLQ: the segment's fields are column, source, …; only the source delta is needed.
      const fields = [];
      let value = 0, shift = 0;
      for (const ch of seg) {
        const d = B64.indexOf(ch);
        value += (d & 31) << shift;
        if (d & 32) { shift += 5; continue; }
        fields.push(value & 1 ? -(value >>> 1) : value >>> 1);
        value = 0; shift = 0;
      }
      if (fields.length > 1) source += fields[1];
    }
    out.push(seg ? map.sources[source] : null);
  }
  return out;
}
export function byArea(profile, bundleLines, fns = new Map()) {
  const self = new Map();
  const dt = profile.timeDeltas;
  const nodes = new Map(profile.nodes.map((nd) => [nd.id, nd]));
  profile.samples.forEach((id, k) => {
    const nd = nodes.get(id);
    const { functionName } = nd.callFrame;
    let { url } = nd.callFrame;
    if (url.endsWith(`/src/${PAGE}`) && bundleLines?.[nd.callFrame.lineNumber]) url = url.replace(PAGE, bundleLines[nd.callFrame.lineNumber]);
    const area = url ? (AREAS.find(([re]) => re.test(url))?.[1] ?? `other script (${url.split('/').pop()})`) : `(${functionName || 'native'})`.replace('((', '(').replace('))', ')');
    self.set(area, (self.get(area) ?? 0) + (dt[k + 1] ?? 0) / 1000);
    const where = url === nd.callFrame.url ? `${url.split('/').pop()}:${nd.callFrame.lineNumber + 1}` : `${url.split('/').pop()} (${PAGE}:${nd.callFrame.lineNumber + 1})`;
    const fn = `${functionName || '(anonymous)'} ${where}`;
    if (url) fns.set(fn, (fns.get(fn) ?? 0) + (dt[k + 1] ?? 0) / 1000);
  });
  return self;
}
/** The `n` largest entries of `m`, per `per` (changes, loads), one line each. */
export const top = (m, n, per) => [...m].filter(([, v]) => v / per >= 0.05).sort((a, b) => b[1] - a[1]).slice(0, n).map(([k, v]) => `    ${(v / per).toFixed(2).padStart(7)} ms  ${k}`).join('\n');
