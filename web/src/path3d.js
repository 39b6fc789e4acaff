// The 3-D path against the reference: an orthographic projection on a 2-D canvas,
// rotated by dragging or with the arrow keys. Each axis is scaled to the box.
// At the shared cursor's time each controller's quadrotor is drawn (an X-frame with
// four rotors, turned by φ, θ, ψ); Play moves that cursor (1×, 5×, 20×) for every
// chart. Nothing plays by itself (prefers-reduced-motion or not).
import { downloadBlob } from './charts.js';
import { figureShell, fitCanvas, legendAndSummary, onKeys, plotCanvas, tableView, toolButton } from './figparts.js';
import { CTL_COLOURS, CTL_MARKERS } from './figures.js';
import { fixed, num } from './format.js';
import { dataTable, drawMarker, swatch } from './readable.js';

const DEG = Math.PI / 180;

export class PathView {
  /** def: the figures.js entry ('path'); describe(runs) → its summary. */
  constructor(def, parent, { describe, seek } = {}) {
    this.seek = seek ?? ((i) => this.setMarker(i)); // puts the shared cursor at a sample
    this.def = def;
    this.describe = describe;
    const png = toolButton('png', 'PNG', 'PNG: save the 3-D path as an image', () => this.savePng());
    this.tableView = tableView({ id: 'fig-path-table', what: 'the 3-D path', region: '3-D path: table', render: () => this.renderTable() });
    this.tableButton = this.tableView.button;
    this.table = this.tableView.table;
    ({ el: this.el } = figureShell('path', def.title, { tools: [this.tableButton, png] }));
    ({ legend: this.legend, summary: this.summary } = legendAndSummary());
    this.canvas = plotCanvas({ className: 'path3d', label: '3-D path of each controller and the reference. Drag, or focus and use the arrow keys, to rotate; 0 resets the view.' });
    this.canvas.dataset.chart = 'path';
    const hint = document.createElement('p');
    hint.className = 'fig-note';
    hint.textContent = 'Drag to rotate (or focus it and use the arrow keys; 0 resets; Space plays or pauses). Each axis is scaled to fit the box; the quadrotors are drawn to the box’s own scale, at the cursor time, tilted by φ, θ, ψ (front rotors filled).';
    this.playButton = document.createElement('button');
    this.playButton.type = 'button';
    this.playButton.id = 'path-play';
    this.playButton.className = 'small';
    this.playButton.textContent = 'Play';
    this.playButton.setAttribute('aria-pressed', 'false');
    this.playButton.setAttribute('aria-label', 'Play: fly the run (moves the cursor of every chart)');
    this.playButton.addEventListener('click', () => this.togglePlay());
    this.speed = document.createElement('select');
    this.speed.id = 'path-speed';
    for (const v of [1, 5, 20]) {
      const o = document.createElement('option');
      o.value = String(v);
      o.textContent = `${v}×`;
      this.speed.append(o);
    }
    const speedLabel = document.createElement('label');
    speedLabel.htmlFor = 'path-speed';
    speedLabel.textContent = 'Speed';
    this.clock = document.createElement('span');
    this.clock.className = 'desc';
    this.clock.id = 'path-clock';
    this.clock.setAttribute('aria-live', 'off');
    const player = document.createElement('div');
    player.className = 'buttons player';
    player.append(this.playButton, speedLabel, this.speed, this.clock);
    this.el.append(this.legend, this.summary, player, this.canvas, hint, this.table);
    this.quad = 0; // the sample the quadrotors are drawn at (the last cursor position)
    parent.append(this.el);
    this.yaw = -50 * DEG;
    this.pitch = 25 * DEG;
    this.series = [];
    this.marker = null;
    this.height = 380;
    this.bind();
    this.w = null;
    new ResizeObserver((entries) => {
      this.w = Math.max(240, Math.floor(entries[0].contentRect.width));
      this.draw();
    }).observe(this.el);
  }

  bind() {
    let last = null;
    const c = this.canvas;
    c.addEventListener('pointerdown', (e) => {
      last = [e.clientX, e.clientY];
      c.setPointerCapture(e.pointerId);
    });
    c.addEventListener('pointermove', (e) => {
      if (!last) return;
      this.rotate((e.clientX - last[0]) * 0.01, (e.clientY - last[1]) * 0.01);
      last = [e.clientX, e.clientY];
    });
    const end = () => { last = null; };
    c.addEventListener('pointerup', end);
    c.addEventListener('pointercancel', end);
    onKeys(c, (key) => {
      const step = 10 * DEG;
      const moves = { ArrowLeft: [-step, 0], ArrowRight: [step, 0], ArrowUp: [0, -step], ArrowDown: [0, step] };
      if (moves[key]) this.rotate(...moves[key]);
      else if (key === '0') { this.yaw = -50 * DEG; this.pitch = 25 * DEG; this.draw(); }
      else if (key === ' ') this.togglePlay();
      else return false;
      return true;
    });
  }

  rotate(dy, dp) {
    this.yaw += dy;
    this.pitch = Math.max(-89 * DEG, Math.min(89 * DEG, this.pitch + dp));
    this.draw();
  }

  setHeight(h) {
    this.height = h;
    this.draw();
  }

  /** runs: [{ ctl, label, columns }]. Returns the number of points drawn. */
  update(runs) {
    this.runs = runs;
    if (this.describe) this.summary.textContent = runs.length ? this.describe(runs) : '';
    this.tableView.refresh();
    this.series = [];
    if (runs.length) {
      const r = runs[0].columns;
      this.series.push({ label: 'reference', colour: '#111', dash: [7, 5], x: r.x_ref, y: r.y_ref, z: r.z_ref });
    }
    for (const run of runs) {
      const c = run.columns;
      this.series.push({ label: run.label, colour: CTL_COLOURS[run.ctl], marker: CTL_MARKERS[run.ctl], x: c.x, y: c.y, z: c.z, att: [c.phi, c.theta, c.psi] });
    }
    this.t = runs.length ? runs.reduce((a, r) => (r.columns.t.length > a.length ? r.columns.t : a), runs[0].columns.t) : null;
    this.legend.replaceChildren(...this.series.map((s) => {
      const li = document.createElement('li');
      li.append(swatch({ stroke: s.colour, dash: s.dash, marker: s.marker }), document.createTextNode(s.label));
      return li;
    }));
    this.draw();
    this.canvas.dataset.points = this.series.length ? this.series[0].x.length : 0;
    return { path: Number(this.canvas.dataset.points) };
  }

  renderTable() {
    const runs = this.runs;
    if (!runs?.length) return this.table.replaceChildren();
    const cols = ['x', 'y', 'z'].map((k) => ({ head: `${k}d (m): reference`, data: runs[0].columns[`${k}_ref`] }));
    for (const r of runs) for (const k of ['x', 'y', 'z']) cols.push({ head: `${k} (m): ${r.label}`, data: r.columns[k] });
    const t = runs.reduce((a, r) => (r.columns.t.length > a.length ? r.columns.t : a), runs[0].columns.t);
    this.table.replaceChildren(dataTable(this.def.title, t, cols));
  }

  setMarker(idx) {
    if (idx === this.marker) return;
    this.marker = idx;
    if (idx != null) this.quad = idx;
    this.draw();
  }

  togglePlay() {
    if (this.playing) return this.pause();
    const t = this.t;
    if (!t?.length) return;
    if (this.quad >= t.length - 1) this.quad = 0; // from the start again
    this.playing = true;
    this.playButton.textContent = 'Pause';
    this.playButton.setAttribute('aria-pressed', 'true');
    this.playButton.setAttribute('aria-label', 'Pause the flight');
    let at = t[this.quad];
    let last = performance.now();
    const frame = (now) => {
      if (!this.playing) return;
      const sp = Number(this.speed.value);
      at += ((now - last) / 1000) * ([1, 5, 20].includes(sp) ? sp : 1);
      last = now;
      const tt = this.t;
      let i = this.quad;
      while (i < tt.length - 1 && tt[i + 1] <= at) i++;
      if (i !== this.quad) this.seek(i);
      this.quad = i; // even when the seek went nowhere
      if (i >= tt.length - 1) return this.pause();
      this.raf = requestAnimationFrame(frame);
    };
    this.raf = requestAnimationFrame(frame);
  }

  pause() {
    this.playing = false;
    cancelAnimationFrame(this.raf);
    this.playButton.textContent = 'Play';
    this.playButton.setAttribute('aria-pressed', 'false');
    this.playButton.setAttribute('aria-label', 'Play: fly the run (moves the cursor of every chart)');
  }

  draw() {
    const w = this.w ?? Math.max(240, Math.floor(this.el.getBoundingClientRect().width - 18));
    const h = this.height;
    const g = fitCanvas(this.canvas, w, h);
    g.fillStyle = '#fff';
    g.fillRect(0, 0, w, h);
    if (!this.series.length) return;
    // Bounds per axis over every series.
    const lo = [Infinity, Infinity, Infinity];
    const hi = [-Infinity, -Infinity, -Infinity];
    for (const s of this.series) {
      [s.x, s.y, s.z].forEach((a, k) => {
        for (let i = 0; i < a.length; i++) {
          const v = a[i];
          if (v < lo[k]) lo[k] = v;
          if (v > hi[k]) hi[k] = v;
        }
      });
    }
    for (let k = 0; k < 3; k++) {
      if (!(hi[k] - lo[k] > 1e-9)) { lo[k] -= 0.5; hi[k] += 0.5; }
    }
    const cy = Math.cos(this.yaw), sy = Math.sin(this.yaw), cp = Math.cos(this.pitch), sp = Math.sin(this.pitch);
    const ox = w / 2, oy = h / 2;
    const norm = (v, k) => (2 * (v - lo[k])) / (hi[k] - lo[k]) - 1;
    const rot = (X, Y, Z) => {
      const x1 = X * cy - Y * sy;
      const y1 = X * sy + Y * cy;
      return [x1, Z * cp + y1 * sp];
    };
    // Fit the rotated box, leaving room for the labels.
    let mx = 0, my = 0;
    for (const X of [-1, 1]) for (const Y of [-1, 1]) for (const Z of [-1, 1]) {
      const [a, b] = rot(X, Y, Z);
      mx = Math.max(mx, Math.abs(a));
      my = Math.max(my, Math.abs(b));
    }
    const scale = Math.min((w / 2 - 90) / mx, (h / 2 - 28) / my);
    const project = (X, Y, Z) => {
      const [a, b] = rot(X, Y, Z);
      return [ox + scale * a, oy - scale * b];
    };
    // Box.
    g.lineWidth = 1;
    g.strokeStyle = '#bbb';
    g.setLineDash([]);
    const corners = [];
    for (const X of [-1, 1]) for (const Y of [-1, 1]) for (const Z of [-1, 1]) corners.push([X, Y, Z]);
    g.beginPath();
    for (let a = 0; a < 8; a++) for (let b = a + 1; b < 8; b++) {
      const d = corners[a].reduce((n, v, k) => n + (v !== corners[b][k]), 0);
      if (d !== 1) continue;
      const p = project(...corners[a]), q = project(...corners[b]);
      g.moveTo(p[0], p[1]);
      g.lineTo(q[0], q[1]);
    }
    g.stroke();
    // Axis labels with their ranges, beside the middle of one box edge per axis,
    // pushed away from the centre of the box on screen.
    g.fillStyle = '#111';
    g.font = '14px system-ui, sans-serif';
    g.textAlign = 'center';
    g.textBaseline = 'middle';
    const centre = project(0, 0, 0);
    const edges = [['x', [0, -1, -1], 0], ['y', [-1, 0, -1], 1], ['z', [-1, -1, 0], 2]];
    for (const [name, at, k] of edges) {
      const p = project(...at);
      let dx = p[0] - centre[0], dy = p[1] - centre[1];
      const len = Math.hypot(dx, dy) || 1;
      dx /= len; dy /= len;
      const text = `${name}: ${num(lo[k])} … ${num(hi[k])} m`;
      const half = g.measureText(text).width / 2 + 4;
      const x = Math.max(half, Math.min(w - half, p[0] + dx * (half * Math.abs(dx) + 14)));
      const y = Math.max(10, Math.min(h - 10, p[1] + dy * 22));
      g.fillText(text, x, y);
    }
    g.textAlign = 'start';
    g.textBaseline = 'alphabetic';
    // Paths.
    for (const s of this.series) {
      g.strokeStyle = s.colour;
      g.lineWidth = s.dash ? 1.5 : 2;
      g.setLineDash(s.dash ?? []);
      g.beginPath();
      const n = s.x.length;
      const stride = Math.max(1, Math.floor(n / 1500));
      for (let i = 0; i < n; i += stride) {
        const p = project(norm(s.x[i], 0), norm(s.y[i], 1), norm(s.z[i], 2));
        if (i === 0) g.moveTo(p[0], p[1]);
        else g.lineTo(p[0], p[1]);
      }
      g.stroke();
      if (s.marker) {
        for (let m = 1; m <= 8; m++) {
          const i = Math.floor((n - 1) * (m - 0.5) / 8);
          const p = project(norm(s.x[i], 0), norm(s.y[i], 1), norm(s.z[i], 2));
          drawMarker(g, s.marker, p[0], p[1], 4, s.colour, 1.6);
        }
      }
    }
    g.setLineDash([]);
    this.drawQuads(g, project, norm, scale);
    if (this.marker != null) {
      for (const s of this.series) {
        const i = this.marker;
        if (i < 0 || i >= s.x.length) continue;
        const p = project(norm(s.x[i], 0), norm(s.y[i], 1), norm(s.z[i], 2));
        g.fillStyle = s.colour;
        g.beginPath();
        g.arc(p[0], p[1], 5, 0, 2 * Math.PI);
        g.fill();
      }
    }
  }

  /** Each controller's quadrotor at sample this.quad: arms along body ±x ± y, rotors, and body z. */
  drawQuads(g, project, norm, scale) {
    const i = this.quad;
    const L = 0.17; // arm length, in box units (the box is 2 wide)
    let drawn = 0;
    for (const s of this.series) {
      if (!s.att || i < 0 || i >= s.x.length) continue;
      const [phi, th, psi] = s.att.map((a) => a?.[i] ?? 0);
      const [cf, sf, ct, st, cs, ss] = [Math.cos(phi), Math.sin(phi), Math.cos(th), Math.sin(th), Math.cos(psi), Math.sin(psi)];
      // R = Rz(ψ) Ry(θ) Rx(φ), body → world.
      const R = [
        [cs * ct, cs * st * sf - ss * cf, cs * st * cf + ss * sf],
        [ss * ct, ss * st * sf + cs * cf, ss * st * cf - cs * sf],
        [-st, ct * sf, ct * cf],
      ];
      const c = [norm(s.x[i], 0), norm(s.y[i], 1), norm(s.z[i], 2)];
      const at = (b) => project(...[0, 1, 2].map((k) => c[k] + L * (R[k][0] * b[0] + R[k][1] * b[1] + R[k][2] * b[2])));
      const hub = project(...c);
      const arms = [[1, 1], [1, -1], [-1, -1], [-1, 1]].map(([a, b]) => [a / Math.SQRT2, b / Math.SQRT2, 0]);
      g.lineWidth = 3;
      g.strokeStyle = s.colour;
      g.fillStyle = s.colour;
      for (const b of arms) {
        const p = at(b);
        g.beginPath(); g.moveTo(hub[0], hub[1]); g.lineTo(p[0], p[1]); g.stroke();
        g.beginPath(); g.arc(p[0], p[1], Math.max(3, scale * L * 0.35), 0, 2 * Math.PI);
        g.lineWidth = 1.5;
        if (b[0] > 0) g.fill(); else g.stroke(); // front rotors filled: the heading
        g.lineWidth = 3;
      }
      const up = at([0, 0, 0.6]);
      g.lineWidth = 1.5;
      g.beginPath(); g.moveTo(hub[0], hub[1]); g.lineTo(up[0], up[1]); g.stroke();
      drawn++;
    }
    if (this.t) {
      const t = this.t[Math.min(i, this.t.length - 1)];
      this.clock.textContent = `t = ${fixed(t, 2)} s`;
      this.canvas.dataset.quadT = String(t);
    }
    this.canvas.dataset.quads = String(drawn);
  }

  async savePng(download = true) {
    this.flush();
    const blob = await new Promise((ok) => this.canvas.toBlob(ok, 'image/png'));
    if (download) downloadBlob(blob, 'rotorlab-path.png');
    return blob;
  }
}
