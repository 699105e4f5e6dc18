/* ivpc view: the replay page. Data: blobs written by ivpc/view/encode.py (see its doc).
   One time cursor drives every panel: map, helm scope, objective functions, plots, ranges, events.
   window.ivpcView is the page's small API (setTime, time, firstPaint) used by links and tests. */
(function () {
"use strict";
performance.mark("ivpc:script");

const $ = (sel, root) => (root || document).querySelector(sel);
function h(tag, attrs, ...kids) {
  const e = document.createElement(tag);
  if (attrs) for (const [k, v] of Object.entries(attrs)) {
    if (v == null || v === false) continue;
    if (k === "class") e.className = v;
    else if (k === "text") e.textContent = v;
    else if (k.startsWith("on")) e.addEventListener(k.slice(2), v);
    else if (k === "style") e.style.cssText = v;
    else e.setAttribute(k, v === true ? "" : v);
  }
  for (const kid of kids.flat(Infinity)) if (kid != null) e.append(kid.nodeType ? kid : document.createTextNode(String(kid)));
  return e;
}
function fatal(message) {
  const box = $("#fatal");
  box.hidden = false;
  box.textContent = "This view could not be shown: " + message;
  const loading = $("#loading");
  if (loading) loading.remove();
}
window.addEventListener("error", (ev) => fatal(ev.message || String(ev.error)));
window.addEventListener("unhandledrejection", (ev) => fatal(String(ev.reason && ev.reason.stack || ev.reason)));

const fmt = (v, d = 2) => (v == null || Number.isNaN(v)) ? "–" : Number(v).toFixed(d);
const fmtT = (t) => fmt(t, t >= 1000 ? 1 : 2);

// ------------------------------------------------------------------ data blobs
const cache = new Map();
function base64Bytes(text) {
  text = text.trim();
  if (Uint8Array.fromBase64) return Uint8Array.fromBase64(text);
  const bin = atob(text);
  const out = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
  return out;
}
const parsed = new Promise((resolve) => {
  if (document.readyState !== "loading") resolve(); else document.addEventListener("DOMContentLoaded", resolve);
});
async function inflate(n) {
  let tag = document.getElementById("ivpc-blob-" + n);
  if (!tag) { await parsed; tag = document.getElementById("ivpc-blob-" + n); }  // a blob after the script
  if (!tag) throw new Error("data blob " + n + " is missing from the page (was the file cut short?)");
  const raw = base64Bytes(tag.textContent);
  const stream = new Blob([raw]).stream().pipeThrough(new DecompressionStream("deflate"));
  return new Uint8Array(await new Response(stream).arrayBuffer());
}
function columns(bytes, desc) {
  const out = { n: desc.n };
  let off = 0;
  for (const [name, kind, len, scale] of desc.c) {
    const buf = bytes.slice(off, off + len).buffer;
    off += len;
    if (kind === "d") {
      const ints = new Int32Array(buf);
      const a = new Float64Array(ints.length);
      let acc = 0;
      for (let i = 0; i < ints.length; i++) { acc += ints[i]; a[i] = acc / scale; }
      out[name] = a;
    } else if (kind === "f4") out[name] = new Float32Array(buf);
    else if (kind === "f8") out[name] = new Float64Array(buf);
    else if (kind === "u1") out[name] = new Uint8Array(buf);
    else if (kind === "i4") out[name] = new Int32Array(buf);
  }
  return out;
}
function load(desc) {
  if (!desc) return Promise.resolve(null);
  const key = desc.b;
  if (!cache.has(key)) {
    cache.set(key, inflate(key).then((bytes) =>
      desc.json ? JSON.parse(new TextDecoder().decode(bytes)) : columns(bytes, desc)));
  }
  return cache.get(key);
}

// ------------------------------------------------------------------ helpers
function atOrBefore(times, t) {  // index of the last time <= t, or -1
  let lo = 0, hi = times.length - 1, ans = -1;
  while (lo <= hi) {
    const mid = (lo + hi) >> 1;
    if (times[mid] <= t + 1e-9) { ans = mid; lo = mid + 1; } else hi = mid - 1;
  }
  return ans;
}
function changeAt(changes, t) {  // [[t, v], ...] -> the entry in force at t
  let lo = 0, hi = changes.length - 1, ans = -1;
  while (lo <= hi) {
    const mid = (lo + hi) >> 1;
    if (changes[mid][0] <= t + 1e-9) { ans = mid; lo = mid + 1; } else hi = mid - 1;
  }
  return ans < 0 ? null : changes[ans];
}
const CATEGORY = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
  "#bcbd22", "#17becf", "#393b79", "#637939", "#8c6d31", "#843c39", "#7b4173"];
const rgbCache = new Map();
function cssRgb(colour) {  // "#1f77b4" or "rgb(1,2,3)" -> [r, g, b]
  if (!rgbCache.has(colour)) {
    let v = [128, 128, 128];
    if (colour[0] === "#" && colour.length === 7) v = [1, 3, 5].map((i) => parseInt(colour.slice(i, i + 2), 16));
    else if (colour.startsWith("#") && colour.length === 4) v = [1, 2, 3].map((i) => 17 * parseInt(colour[i], 16));
    else { const m = /rgb\((\d+),(\d+),(\d+)\)/.exec(colour); if (m) v = [+m[1], +m[2], +m[3]]; }
    rgbCache.set(colour, v);
  }
  return rgbCache.get(colour);
}
function ramp(u) {  // 0..1 -> a perceptual-ish blue-green-yellow ramp
  u = Math.max(0, Math.min(1, u));
  const stops = [[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]];
  const x = u * (stops.length - 1), i = Math.min(stops.length - 2, Math.floor(x)), f = x - i;
  const c = stops[i].map((a, k) => Math.round(a + (stops[i + 1][k] - a) * f));
  return `rgb(${c[0]},${c[1]},${c[2]})`;
}

// ------------------------------------------------------------------ state
const S = { t: 0, t0: 0, t1: 1, playing: false, speed: 10, colour: "mode", runs: [], focus: 0, listeners: [],
  index: null, firstPaint: null };
let renderQueued = false;
function setTime(t, from) {
  if (!Number.isFinite(t)) return;
  S.t = Math.max(S.t0, Math.min(S.t1, t));
  S.from = from || "";
  if (!renderQueued) { renderQueued = true; requestAnimationFrame(renderAll); }
}
function renderAll() {
  renderQueued = false;
  for (const fn of S.listeners) fn(S.t);
  updateHash();
}
let hashTimer = null;
function updateHash() {
  if (hashTimer) return;
  hashTimer = setTimeout(() => {
    hashTimer = null;
    try { history.replaceState(null, "", "#t=" + S.t.toFixed(2)); } catch (e) { /* file:// may refuse */ }
  }, 300);
}
function hashTime() {
  const m = /[#&]t=(-?[0-9.]+)/.exec(location.hash);
  return m ? parseFloat(m[1]) : null;
}

// ------------------------------------------------------------------ a community (vehicle or not)
class Comm {
  constructor(run, meta, index) {
    this.run = run; this.meta = meta; this.index = index; this.name = meta.name; this.color = meta.color;
    this.track = null; this.lod = []; this.helm = null; this.shapes = null; this.ipf = null;
    this.modeColours = run.modeColours; this.bhvColours = run.bhvColours;
    this.activeTimeline = this.buildActiveTimeline();
  }
  async loadMap() {
    if (this.meta.track) {
      this.track = await load(this.meta.track);
      this.lod = [];
      for (const level of this.meta.lod || []) this.lod.push({ eps: level.eps, i: (await load(level.data)).i });
    }
  }
  async loadRest() {
    if (this.meta.shapes && !this.shapes) this.prepareShapes(await load(this.meta.shapes));
    if (this.meta.helm) this.helm = await load(this.meta.helm.data);
    if (this.meta.ipf) this.ipf = await load(this.meta.ipf.data);
  }
  prepareShapes(data) {  // per object (kind + label): its posts' times and shapes
    const byKey = new Map();
    const objects = data.objects.map(([k, l, c]) => ({ k, l, c }));
    for (const [t, o, flat, r] of data.posts) {
      const obj = objects[o], key = obj.k + "\u0000" + obj.l;
      if (!byKey.has(key)) byKey.set(key, { times: [], shapes: [] });
      const e = byKey.get(key);
      const p = [];
      if (flat) for (let i = 0; i + 1 < flat.length; i += 2) p.push([flat[i], flat[i + 1]]);
      e.times.push(t); e.shapes.push({ k: obj.k, l: obj.l, c: obj.c, p, r: r || 0, off: !flat });
    }
    this.shapes = [...byKey.values()];
  }
  shapesAt(t) {
    const out = [];
    if (!this.shapes) return out;
    for (const e of this.shapes) {
      const i = atOrBefore(e.times, t);
      if (i >= 0 && !e.shapes[i].off) out.push(e.shapes[i]);
    }
    return out;
  }
  sampleAt(t) {
    if (!this.track) return null;
    const i = atOrBefore(this.track.t, t);
    if (i < 0) return null;
    const tr = this.track;
    return { i, t: tr.t[i], x: tr.x[i], y: tr.y[i], heading: tr.heading[i], speed: tr.speed[i],
      depth: tr.depth ? tr.depth[i] : null };
  }
  iterationAt(t) {
    if (!this.helm) return null;
    const i = atOrBefore(this.helm.t, t);
    return i < 0 ? null : i;
  }
  modeAt(t) { const c = changeAt(this.meta.modes, t); return c ? c[1] : null; }
  behaviorsAt(t) {
    const out = [];
    for (const b of this.meta.behaviors) {
      const c = changeAt(b.changes, t);
      if (c) out.push({ name: b.name, type: b.type, t: c[0], iter: c[1], state: c[2], pwt: c[3], conds: c[4] });
    }
    return out;
  }
  buildActiveTimeline() {  // [[t, "a+b"], ...]: the set of active behaviors over time
    const all = [];
    for (const b of this.meta.behaviors) for (const c of b.changes) all.push([c[0], b.name, c[2]]);
    all.sort((a, b) => a[0] - b[0]);
    const now = new Map(); const out = []; let last = null;
    for (let k = 0; k < all.length; k++) {
      const [t, name, state] = all[k];
      now.set(name, state);
      if (k + 1 < all.length && all[k + 1][0] === t) continue;
      const label = [...now].filter(([, s]) => s === "active").map(([n]) => n).sort().join(" + ") || "(none active)";
      if (label !== last) { out.push([t, label]); last = label; }
    }
    return out;
  }
  categoryColour(map, label) {
    if (!map.has(label)) map.set(label, CATEGORY[map.size % CATEGORY.length]);
    return map.get(label);
  }
}

// ------------------------------------------------------------------ the map
class MapView {
  constructor(run, parent) {
    this.run = run;
    this.wrap = h("div", { class: "mapwrap" });
    this.canvas = h("canvas", { "aria-label": "map of the run" });
    this.info = h("div", { class: "mapinfo" });
    this.follow = h("input", { type: "checkbox", title: "keep the focused vehicle in view" });
    this.tools = h("div", { class: "maptools" },
      h("label", { class: "muted" }, this.follow, "follow"),
      h("button", { title: "fit the whole run (f)", onclick: () => { this.fit(); this.draw(); } }, "fit"));
    this.wrap.append(this.canvas, this.tools, this.info);
    this.legend = h("div", { class: "legend" });
    parent.append(this.wrap, this.legend);
    this.scale = 1; this.cx = 0; this.cy = 0; this.fitted = false;
    this.bindInput();
    new ResizeObserver(() => this.draw()).observe(this.wrap);
  }
  toScreen(x, y) { return [this.w / 2 + (x - this.cx) * this.scale, this.h / 2 - (y - this.cy) * this.scale]; }
  toWorld(px, py) { return [this.cx + (px - this.w / 2) / this.scale, this.cy - (py - this.h / 2) / this.scale]; }
  bounds() {
    let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
    const add = (x, y) => { if (x < x0) x0 = x; if (x > x1) x1 = x; if (y < y0) y0 = y; if (y > y1) y1 = y; };
    for (const c of this.run.comms) {
      if (c.track) { const tr = c.track; for (let i = 0; i < tr.x.length; i += Math.max(1, tr.x.length >> 12)) add(tr.x[i], tr.y[i]);
        add(tr.x[tr.x.length - 1], tr.y[tr.y.length - 1]); }
      if (c.shapes) for (const e of c.shapes) for (const s of e.shapes) if (!s.off) for (const p of s.p) add(p[0], p[1]);
    }
    for (const s of this.run.meta.missionShapes || []) for (const p of s.p) add(p[0], p[1]);
    if (!Number.isFinite(x0)) return [-50, 50, -50, 50];
    return [x0, x1, y0, y1];
  }
  fit() {
    const r = this.wrap.getBoundingClientRect();
    const [x0, x1, y0, y1] = this.bounds();
    const w = Math.max(r.width, 100), hh = Math.max(r.height, 100);
    this.scale = 0.9 * Math.min(w / Math.max(x1 - x0, 10), hh / Math.max(y1 - y0, 10));
    this.cx = (x0 + x1) / 2; this.cy = (y0 + y1) / 2; this.fitted = true;
  }
  bindInput() {
    let drag = null;
    this.canvas.addEventListener("pointerdown", (e) => { drag = [e.clientX, e.clientY, this.cx, this.cy];
      this.canvas.setPointerCapture(e.pointerId); });
    this.canvas.addEventListener("pointermove", (e) => {
      const r = this.canvas.getBoundingClientRect();
      const [wx, wy] = this.toWorld(e.clientX - r.left, e.clientY - r.top);
      this.info.textContent = `x ${wx.toFixed(1)}  y ${wy.toFixed(1)} m · ${this.scaleText}`;
      if (!drag) return;
      this.cx = drag[2] - (e.clientX - drag[0]) / this.scale;
      this.cy = drag[3] + (e.clientY - drag[1]) / this.scale;
      this.follow.checked = false;
      this.draw();
    });
    this.canvas.addEventListener("pointerup", () => { drag = null; });
    this.canvas.addEventListener("wheel", (e) => {
      e.preventDefault();
      const r = this.canvas.getBoundingClientRect();
      const px = e.clientX - r.left, py = e.clientY - r.top;
      const [wx, wy] = this.toWorld(px, py);
      this.scale *= Math.exp(-e.deltaY * 0.0015);
      this.scale = Math.max(1e-4, Math.min(500, this.scale));
      this.cx = wx - (px - this.w / 2) / this.scale;
      this.cy = wy + (py - this.h / 2) / this.scale;
      this.draw();
    }, { passive: false });
    this.canvas.addEventListener("dblclick", () => { this.fit(); this.draw(); });
  }
  level(c, px = 1.0) {  // the coarsest level of detail finer than `px` pixels
    let best = null;
    for (const l of c.lod) if (l.eps * this.scale <= px) best = l;
    return best;
  }
  colourFor(c, i, mode) {
    if (mode === "vehicle") return c.color;
    let codes = c.colourCodes && c.colourCodes[mode];
    if (!codes) codes = this.colourCodes(c, mode);
    return codes.colours[codes.index[i]];
  }
  colourCodes(c, mode) {  // per track sample, the index of its colour (computed once per colouring)
    const tr = c.track, n = tr.t.length, index = new Uint32Array(n), colours = ["#999"];
    if (mode === "speed") {
      for (let k = 0; k <= 16; k++) colours.push(ramp(k / 16));
      for (let i = 0; i < n; i++) { const v = tr.speed[i]; index[i] = Number.isNaN(v) ? 0 : 1 + Math.min(16, Math.round(16 * v / this.run.maxSpeed)); }
    } else {
      const timeline = mode === "behavior" ? c.activeTimeline : c.meta.modes;
      const map = mode === "behavior" ? c.bhvColours : c.modeColours;
      let k = -1;
      for (let i = 0; i < n; i++) {
        while (k + 1 < timeline.length && timeline[k + 1][0] <= tr.t[i] + 1e-9) {
          k++;
          colours.push(c.categoryColour(map, timeline[k][1] || "(none)"));
        }
        index[i] = k < 0 ? 0 : k + 1;
      }
    }
    c.colourCodes = c.colourCodes || {};
    c.colourCodes[mode] = { index, colours };
    return c.colourCodes[mode];
  }
  trackMode(c) {
    let mode = S.colour;
    if (mode === "mode" && !c.meta.modes.length) mode = c.meta.behaviors.length ? "behavior" : "vehicle";
    return mode;
  }
  drawnPoints(c) { if (!c.track) return 0; const l = this.level(c); return l ? l.i.length : c.track.t.length; }
  // style: "split" (solid up to the cursor, faint after, every sample within 60 s of it),
  // "all" (the whole track, one weight: the cached layer of long runs), "trail" (every sample of
  // the last 120 s before the cursor, solid)
  drawTrack(ctx, c, t, style) {
    const tr = c.track; if (!tr || !tr.t.length) return;
    const mode = this.trackMode(c);
    // the cached layer of a long run is faint and drawn over itself: two pixels of tolerance
    const level = style === "trail" ? null : this.level(c, style === "all" ? 2.0 : 1.0);
    const idx = level ? level.i : null;
    let k0 = 0, k1 = (idx ? idx.length : tr.t.length) - 1;
    if (style === "trail") { k0 = Math.max(0, atOrBefore(tr.t, t - 120)); k1 = atOrBefore(tr.t, t); if (k1 < 1) return; }
    const cut = style === "split" ? atOrBefore(tr.t, t) : (style === "all" ? -1 : Infinity);
    const near0 = style === "split" ? atOrBefore(tr.t, t - 60) : Infinity, near1 = style === "split" ? atOrBefore(tr.t, t + 60) : -1;
    // segments grouped by colour and by before/after the cursor: one stroke per group
    const codes = mode === "vehicle" ? null : (c.colourCodes && c.colourCodes[mode]) || this.colourCodes(c, mode);
    const groups = [];
    const seg = (i0, i1, past) => {
      const g = (codes ? codes.index[i0] : 0) * 2 + (past ? 1 : 0);
      (groups[g] || (groups[g] = [])).push(i0, i1);
    };
    let prev = idx ? idx[k0] : k0;
    for (let k = k0 + 1; k <= k1; k++) {
      const i = idx ? idx[k] : k;
      if (idx && i > near0 && prev < near1) { // the coarse stretch near the cursor: every sample instead
        for (let j = prev; j < i; j++) seg(j, j + 1, j + 1 <= cut);
      } else seg(prev, i, i <= cut);
      prev = i;
    }
    const sc = this.scale, ox = this.w / 2 - this.cx * sc, oy = this.h / 2 + this.cy * sc;
    for (let g = 0; g < groups.length; g++) {
      const list = groups[g];
      if (!list) continue;
      const past = g % 2 === 1;
      ctx.strokeStyle = codes ? codes.colours[g >> 1] : c.color;
      ctx.globalAlpha = style === "all" ? 0.5 : past ? 1 : 0.22;
      ctx.lineWidth = past && style !== "all" ? 2 : 1.5;
      ctx.beginPath();
      let lastEnd = -1;
      for (let k = 0; k < list.length; k += 2) {
        const a = list[k], b = list[k + 1];
        if (a !== lastEnd) ctx.moveTo(ox + tr.x[a] * sc, oy - tr.y[a] * sc);
        ctx.lineTo(ox + tr.x[b] * sc, oy - tr.y[b] * sc);
        lastEnd = b;
      }
      ctx.stroke();
    }
    ctx.globalAlpha = 1;
    if (style !== "all" && this.scale > 6) {  // the samples themselves when zoomed in
      const j0 = Math.max(0, atOrBefore(tr.t, t - 60)), j1 = atOrBefore(tr.t, t + 60);
      ctx.fillStyle = c.color;
      for (let j = j0; j <= j1; j++) ctx.fillRect(ox + tr.x[j] * sc - 1, oy - tr.y[j] * sc - 1, 2, 2);
    }
    if (style !== "trail") {
      const [sx, sy] = this.toScreen(tr.x[0], tr.y[0]);
      ctx.fillStyle = c.color; ctx.beginPath(); ctx.moveTo(sx, sy - 6); ctx.lineTo(sx - 5, sy + 4); ctx.lineTo(sx + 5, sy + 4); ctx.closePath(); ctx.fill();
    }
  }
  // The whole track as one-pixel lines written straight into an image (a canvas path of a few
  // hundred thousand segments takes a second to fill without a GPU; this takes milliseconds).
  rasterTrack(image, c, dpr) {
    const tr = c.track; if (!tr || tr.t.length < 2) return;
    const mode = this.trackMode(c);
    const codes = mode === "vehicle" ? null : (c.colourCodes && c.colourCodes[mode]) || this.colourCodes(c, mode);
    const rgb = (codes ? codes.colours : [c.color]).map(cssRgb);
    const level = this.level(c, 2.0), idx = level ? level.i : null, n = idx ? idx.length : tr.t.length;
    const W = image.width, H = image.height, px = image.data;
    const sc = this.scale * dpr, ox = (this.w / 2 - this.cx * this.scale) * dpr, oy = (this.h / 2 + this.cy * this.scale) * dpr;
    let i0 = idx ? idx[0] : 0, x0 = ox + tr.x[i0] * sc, y0 = oy - tr.y[i0] * sc;
    for (let k = 1; k < n; k++) {
      const i1 = idx ? idx[k] : k, x1 = ox + tr.x[i1] * sc, y1 = oy - tr.y[i1] * sc;
      const [r, g, b] = rgb[codes ? codes.index[i0] : 0];
      const steps = Math.min(4096, Math.ceil(Math.max(Math.abs(x1 - x0), Math.abs(y1 - y0))) || 1);
      for (let s = 0; s <= steps; s++) {
        const x = Math.round(x0 + (x1 - x0) * s / steps), y = Math.round(y0 + (y1 - y0) * s / steps);
        if (x < 0 || y < 0 || x >= W || y >= H) continue;
        const o = (y * W + x) * 4;
        px[o] = r; px[o + 1] = g; px[o + 2] = b; px[o + 3] = 150;
      }
      i0 = i1; x0 = x1; y0 = y1;
    }
  }
  // Long runs: the whole tracks are drawn once into an offscreen layer (again only when the view
  // or the colouring changes); each frame copies it and draws the recent trail and the vehicles.
  drawTracks(ctx, t, dpr) {
    const total = this.run.comms.reduce((n, c) => n + this.drawnPoints(c), 0);
    if (total <= 40000) { for (const c of this.run.comms) this.drawTrack(ctx, c, t, "split"); return; }
    const key = [this.w, this.h, dpr, this.scale, this.cx, this.cy, S.colour].join(",");
    if (this.layerKey !== key) {
      this.layer = this.layer || document.createElement("canvas");
      this.layer.width = this.canvas.width; this.layer.height = this.canvas.height;
      const image = new ImageData(this.layer.width, this.layer.height);
      for (const c of this.run.comms) this.rasterTrack(image, c, dpr);
      this.layer.getContext("2d").putImageData(image, 0, 0);
      this.layerKey = key;
    }
    ctx.save(); ctx.setTransform(1, 0, 0, 1, 0, 0); ctx.drawImage(this.layer, 0, 0); ctx.restore();
    for (const c of this.run.comms) this.drawTrack(ctx, c, t, "trail");
  }
  drawVehicle(ctx, c, t) {
    const s = c.sampleAt(t); if (!s) return;
    const [x, y] = this.toScreen(s.x, s.y);
    if (c.meta.contactRanges && c.meta.contactRanges.length) {  // pBasicContactMgr's alert ranges
      ctx.save(); ctx.strokeStyle = c.color; ctx.globalAlpha = 0.45; ctx.setLineDash([2, 4]);
      for (const r of c.meta.contactRanges) { ctx.beginPath(); ctx.arc(x, y, r * this.scale, 0, 2 * Math.PI); ctx.stroke(); }
      ctx.restore();
    }
    const a = (Number.isNaN(s.heading) ? 0 : s.heading) * Math.PI / 180;
    ctx.save(); ctx.translate(x, y); ctx.rotate(a);
    ctx.fillStyle = c.color; ctx.strokeStyle = "#000"; ctx.lineWidth = 1;
    ctx.beginPath(); ctx.moveTo(0, -11); ctx.lineTo(6, 7); ctx.lineTo(0, 4); ctx.lineTo(-6, 7); ctx.closePath(); ctx.fill(); ctx.stroke();
    ctx.restore();
    ctx.fillStyle = "#000"; ctx.font = "12px system-ui, sans-serif"; ctx.fillText(c.name, x + 10, y - 8);
  }
  drawShape(ctx, s, colour) {
    ctx.strokeStyle = s.c && CSS.supports("color", s.c) ? s.c : colour;
    ctx.fillStyle = ctx.strokeStyle;
    ctx.lineWidth = 1.2;
    if (s.k === "circle") {
      const [x, y] = this.toScreen(s.p[0][0], s.p[0][1]);
      ctx.beginPath(); ctx.arc(x, y, s.r * this.scale, 0, 2 * Math.PI); ctx.stroke();
    } else if (s.k === "point") {
      for (const p of s.p) { const [x, y] = this.toScreen(p[0], p[1]); ctx.beginPath(); ctx.arc(x, y, 3.5, 0, 2 * Math.PI); ctx.fill(); }
    } else {
      ctx.beginPath();
      s.p.forEach((p, k) => { const [x, y] = this.toScreen(p[0], p[1]); if (k) ctx.lineTo(x, y); else ctx.moveTo(x, y); });
      if (s.k === "polygon") ctx.closePath();
      ctx.stroke();
      if (s.k === "seglist" && s.p.length > 1) for (const p of s.p) { const [x, y] = this.toScreen(p[0], p[1]); ctx.fillRect(x - 2, y - 2, 4, 4); }
    }
  }
  drawGrid(ctx) {
    const target = 90 / this.scale;  // metres per ~90 px
    const pow = Math.pow(10, Math.floor(Math.log10(target)));
    const step = [1, 2, 5, 10].map((m) => m * pow).find((s) => s >= target) || pow * 10;
    const [x0, y1] = this.toWorld(0, 0), [x1, y0] = this.toWorld(this.w, this.h);
    ctx.strokeStyle = "#eceff1"; ctx.lineWidth = 1; ctx.beginPath();
    for (let x = Math.ceil(x0 / step) * step; x <= x1; x += step) { const [px] = this.toScreen(x, 0); ctx.moveTo(px, 0); ctx.lineTo(px, this.h); }
    for (let y = Math.ceil(y0 / step) * step; y <= y1; y += step) { const [, py] = this.toScreen(0, y); ctx.moveTo(0, py); ctx.lineTo(this.w, py); }
    ctx.stroke();
    const bar = step * this.scale;
    ctx.strokeStyle = "#333"; ctx.lineWidth = 2; ctx.beginPath(); ctx.moveTo(this.w - 20 - bar, this.h - 14); ctx.lineTo(this.w - 20, this.h - 14); ctx.stroke();
    ctx.fillStyle = "#333"; ctx.font = "11px system-ui, sans-serif"; ctx.fillText(`${step} m`, this.w - 20 - bar, this.h - 18);
    this.scaleText = `grid ${step} m`;
  }
  draw() {
    const r = this.wrap.getBoundingClientRect();
    if (r.width < 10 || r.height < 10) return;
    const dpr = window.devicePixelRatio || 1;
    this.w = r.width; this.h = r.height;
    if (this.canvas.width !== Math.round(r.width * dpr) || this.canvas.height !== Math.round(r.height * dpr)) {
      this.canvas.width = Math.round(r.width * dpr); this.canvas.height = Math.round(r.height * dpr);
    }
    if (!this.fitted) this.fit();
    const t = S.t;
    const focus = this.run.comms[this.run.focus];
    if (this.follow.checked && focus) { const s = focus.sampleAt(t); if (s) { this.cx = s.x; this.cy = s.y; } }
    const ctx = this.canvas.getContext("2d");
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.clearRect(0, 0, this.w, this.h);
    this.drawGrid(ctx);
    ctx.setLineDash([4, 3]);
    for (const s of this.run.meta.missionShapes || []) this.drawShape(ctx, s, "#9aa0a6");
    ctx.setLineDash([]);
    for (const c of this.run.comms) for (const s of c.shapesAt(t)) this.drawShape(ctx, s, "#8d8d8d");
    this.drawTracks(ctx, t, dpr);
    for (const p of this.run.meta.pairs) {  // closest points of approach
      const [ax, ay] = this.toScreen(p.cpa.pa[0], p.cpa.pa[1]), [bx, by] = this.toScreen(p.cpa.pb[0], p.cpa.pb[1]);
      ctx.strokeStyle = "#b00020"; ctx.setLineDash([3, 3]); ctx.beginPath(); ctx.moveTo(ax, ay); ctx.lineTo(bx, by); ctx.stroke(); ctx.setLineDash([]);
      ctx.fillStyle = "#b00020"; ctx.font = "11px system-ui, sans-serif";
      ctx.fillText(`CPA ${p.a}–${p.b} ${p.cpa.d.toFixed(1)} m @ ${p.cpa.t.toFixed(0)} s`, (ax + bx) / 2 + 6, (ay + by) / 2 + 12);
    }
    for (const c of this.run.comms) this.drawVehicle(ctx, c, t);
    this.drawLegend();
  }
  drawLegend() {
    const items = [];
    for (const c of this.run.comms) {
      if (!c.track) continue;
      let mode = S.colour;
      if (mode === "mode" && !c.meta.modes.length) mode = c.meta.behaviors.length ? "behavior" : "vehicle";
      if (mode === "speed") { items.push(["speed 0", ramp(0)], [`${fmt(this.run.maxSpeed, 1)} m/s`, ramp(1)]); break; }
      if (mode === "vehicle") { items.push([c.name, c.color]); continue; }
      const map = mode === "behavior" ? c.bhvColours : c.modeColours;
      for (const [label, col] of map) if (!items.some((it) => it[0] === label)) items.push([label, col]);
    }
    const key = JSON.stringify(items);
    if (key === this.legendKey) return;
    this.legendKey = key;
    this.legend.replaceChildren(...items.map(([l, c]) => h("span", null, h("i", { style: `background:${c}` }), l)));
  }
}

// ------------------------------------------------------------------ the helm scope
class ScopeView {
  constructor(run, parent) {
    this.run = run;
    this.box = h("div");
    parent.append(this.box);
    this.cards = run.comms.map((c) => {
      const card = h("div", { class: "scope", "data-vehicle": c.name, style: `--vc:${c.color}` });
      this.box.append(card);
      return card;
    });
  }
  draw(t) {
    this.run.comms.forEach((c, k) => this.drawCard(this.cards[k], c, t));
  }
  drawCard(card, c, t) {
    const s = c.sampleAt(t);
    const head = h("div", { class: "head" }, h("span", { class: "name" }, c.name));
    const mode = c.modeAt(t);
    if (c.meta.modes.length) head.append(h("span", { class: "kv mode" }, "mode ", h("b", { class: "mode-value" }, mode || "(none)")));
    const hs = changeAt(c.meta.helmState, t), as = changeAt(c.meta.allstop, t), en = changeAt(c.meta.engaged, t);
    if (hs) head.append(h("span", { class: "kv" }, "IVPHELM_STATE ", h("b", { class: "helm-state" }, hs[1])));
    if (en) head.append(h("span", { class: "kv" }, h("b", null, en[1])));
    if (as) head.append(h("span", { class: "kv" }, "all-stop ", h("b", { class: "allstop" }, as[1])));
    const it = c.iterationAt(t);
    if (it != null) head.append(h("span", { class: "kv" }, "iteration ", h("b", { class: "iteration" }, String(c.helm.iter[it])),
      ` at ${fmtT(c.helm.t[it])} s`));
    const body = [head];
    if (s) body.push(h("div", { class: "kv pos", "data-x": s.x, "data-y": s.y, "data-t": s.t },
      "x ", h("b", { class: "x" }, fmt(s.x)), "  y ", h("b", { class: "y" }, fmt(s.y)),
      "  heading ", h("b", { class: "heading" }, fmt(s.heading, 1)), "  speed ", h("b", { class: "speed" }, fmt(s.speed)),
      s.depth != null ? ["  depth ", h("b", null, fmt(s.depth))] : null,
      h("span", { class: "why" }, `  (${c.meta.trackSource} at ${fmtT(s.t)} s)`)));
    else if (c.meta.track) body.push(h("div", { class: "why" }, "no position yet at this time"));
    if (it != null && c.meta.helm.decision.length) {
      body.push(h("div", { class: "kv" }, "decision ", c.meta.helm.decision.map((name) =>
        [name + " ", h("b", { class: "dec-" + name }, fmt(c.helm["dec_" + name][it], 1)), "  "])));
    }
    const bhvs = c.behaviorsAt(t);
    if (bhvs.length) {
      const rows = bhvs.filter((b) => b.state !== "gone").map((b) => {
        const conds = b.conds ? h("div", { class: "cond" }, b.conds.map(([text, ok, vals]) => h("div", null,
          h("span", { class: ok ? "ok" : "no" }, ok ? "✓ " : "✗ "), text, h("span", { class: "muted" }, "  (" +
            Object.entries(vals).map(([k, v]) => `${k}=${v == null ? "unset" : v}`).join(", ") + ")")))) : null;
        const pwt = b.state === "active" && b.pwt != null ? ` pwt ${fmt(b.pwt, 0)}` : "";
        return h("tr", { "data-behavior": b.name, "data-state": b.state },
          h("td", null, h("span", { class: "state state-" + b.state }, b.state)),
          h("td", null, h("b", null, b.name), h("span", { class: "muted" }, pwt),
            h("div", { class: "why" }, `since ${fmtT(b.t)} s (iteration ${b.iter})`), conds));
      });
      body.push(h("table", null, h("tbody", null, rows)));
      if (!c.meta.conditions && c.meta.behaviors.length) body.push(h("div", { class: "why" },
        "conditions: not shown (give the mission with --mission, or keep the ._bhv copy beside a real log)"));
    } else if (c.meta.rows) {
      body.push(h("div", { class: "why" }, c.meta.behaviors.length ? "no behavior reported yet at this time"
        : "no helm in this log (no IVPHELM_SUMMARY): no behavior states to show"));
    }
    card.replaceChildren(...body);
  }
}

// ------------------------------------------------------------------ objective functions (BHV_IPF)
function parseIpf(text) {
  const f = text.split(",");
  let k = 0;
  if (f[k++] !== "H") return null;
  k++; // context length
  const context = f[k++];
  const dim = +f[k++], pcs = +f[k++], deg = +f[k++], pwt = +f[k++];
  if (f[k++] !== "D") return null;
  const domain = f[k++].split(":").map((d) => { const p = d.split(";"); return { name: p[0], lo: +p[1], hi: +p[2], n: +p[3] }; });
  if (f[k++] !== "G") return null;
  k += dim;
  if (f[k++] !== "F") return null;
  const wtc = deg * dim + 1;
  const pieces = [];
  for (let p = 0; p < pcs; p++) {
    const box = [];
    for (let d = 0; d < dim; d++) {
      let lo = f[k++], hi = f[k++];
      let l = lo[0] === "X" ? +lo.slice(1) + 1 : +lo, u = hi[0] === "X" ? +hi.slice(1) - 1 : +hi;
      box.push([l, u]);
    }
    const w = [];
    for (let q = 0; q < wtc; q++) w.push(+f[k++]);
    pieces.push([box, w]);
  }
  return { context, dim, deg, pwt, domain, pieces };
}
function evaluateIpf(fn, helmDomain) {  // values over the helm's (course x speed) grid
  const dom = helmDomain.length ? helmDomain : fn.domain;
  const sizes = dom.map((d) => d.n);
  const total = sizes.reduce((a, b) => a * b, 1);
  const grid = new Float32Array(total).fill(NaN);
  const pos = fn.domain.map((d) => dom.findIndex((g) => g.name === d.name));
  const strides = []; let st = 1;
  for (let d = dom.length - 1; d >= 0; d--) { strides[d] = st; st *= sizes[d]; }
  const missing = dom.map((_, d) => !pos.includes(d));
  for (const [box, w] of fn.pieces) {
    const ranges = dom.map((_, d) => { const fd = pos.indexOf(d); return fd < 0 ? [0, sizes[d] - 1] : box[fd]; });
    const rec = (d, base, value) => {
      if (d === dom.length) { grid[base] = value; return; }
      const [a, b] = ranges[d];
      const fd = pos.indexOf(d);
      for (let i = a; i <= b; i++) {
        const v = fn.deg === 0 || fd < 0 ? value : value + w[fd] * i;
        rec(d + 1, base + i * strides[d], v);
      }
    };
    rec(0, 0, fn.deg === 0 ? w[0] : w[w.length - 1]);
  }
  void missing;
  return { grid, dom };
}
class IpfView {
  constructor(run, parent) {
    this.run = run;
    this.head = h("div", { class: "why" });
    this.grid = h("div", { class: "ipfgrid" });
    parent.append(this.head, this.grid);
    this.key = null;
  }
  draw(t) {
    const c = this.run.comms[this.run.focus];
    if (!c) return;
    if (!c.meta.ipf) {
      const key = "none" + c.name;
      if (this.key === key) return;
      this.key = key;
      this.head.textContent = c.meta.ipfPackets ? "BHV_IPF posts were found but no function could be reassembled"
        : `${c.name}: no BHV_IPF in the log (ivpc run --ipf logs the helm's functions; pLogger logs them with WildCardLogging)`;
      this.grid.replaceChildren();
      return;
    }
    if (!c.ipf) return;
    const it = c.iterationAt(t);
    const iterNow = it != null ? c.helm.iter[it] : null;
    let k = -1;
    { let lo = 0, hi = c.ipf.length - 1;
      while (lo <= hi) { const m = (lo + hi) >> 1; if (c.ipf[m][0] <= t + 1e-9) { k = m; lo = m + 1; } else hi = m - 1; } }
    const key = c.name + ":" + k + ":" + iterNow;
    if (key === this.key) return;
    this.key = key;
    if (k < 0) { this.head.textContent = "no objective function logged before this time"; this.grid.replaceChildren(); return; }
    const [ft, fiter, fns] = c.ipf[k];
    const stride = c.meta.ipf.stride;
    this.head.textContent = `${c.name}: functions of helm iteration ${fiter} at ${fmtT(ft)} s` +
      (iterNow != null && iterNow !== fiter ? ` (cursor at iteration ${iterNow}; ` + (stride > 1 ? `every ${stride}th iteration's functions kept)` : "the nearest logged before it)") : "");
    const helmDomain = (c.meta.domain || []).map(([name, lo, hi, n]) => ({ name, lo, hi, n }));
    // the solver drops a function whose priority weight is not positive
    const parsed = fns.map(([b, text]) => [b, parseIpf(text)]).filter(([, f]) => f && f.pwt > 0);
    const figures = [];
    let sum = null, dom = null;
    for (const [b, fn] of parsed) {
      const ev = evaluateIpf(fn, helmDomain);
      dom = ev.dom;
      let lo = Infinity, hi = -Infinity;
      for (const v of ev.grid) if (!Number.isNaN(v)) { if (v < lo) lo = v; if (v > hi) hi = v; }
      const norm = hi - lo > 100 ? 100 / (hi - lo) : 1, shift = hi - lo > 100 ? lo : 0;
      if (!sum) sum = new Float32Array(ev.grid.length);
      for (let i = 0; i < ev.grid.length; i++) sum[i] += Number.isNaN(ev.grid[i]) ? 0 : (ev.grid[i] - shift) * norm * fn.pwt;
      figures.push([`${b} (pwt ${fmt(fn.pwt, 0)})`, ev.grid, 110]);
    }
    if (!sum) { this.grid.replaceChildren(); return; }
    const decision = it != null && iterNow === fiter ? c.meta.helm.decision.map((n) => [n, c.helm["dec_" + n][it]]) : null;
    const recent = atOrBefore(c.helm ? c.helm.iter : [], fiter);
    const dec = decision || (c.helm && recent >= 0 && c.helm.iter[recent] === fiter
      ? c.meta.helm.decision.map((n) => [n, c.helm["dec_" + n][recent]]) : null);
    figures.unshift([`combined (${parsed.length} function${parsed.length > 1 ? "s" : ""})`, sum, 220]);
    this.grid.replaceChildren(...figures.map(([label, grid, size]) => {
      const cv = h("canvas", { width: size, height: size });
      this.polar(cv, grid, dom, dec, size);
      return h("figure", { "data-ipf": label }, cv, h("figcaption", null, label));
    }));
  }
  polar(cv, grid, dom, decision, size) {
    const ctx = cv.getContext("2d");
    const ci = dom.findIndex((d) => d.name === "course"), si = dom.findIndex((d) => d.name === "speed");
    const R = size / 2 - 4, cx = size / 2, cy = size / 2;
    let lo = Infinity, hi = -Infinity;
    for (const v of grid) if (!Number.isNaN(v)) { if (v < lo) lo = v; if (v > hi) hi = v; }
    const span = hi - lo || 1;
    ctx.fillStyle = "#f4f4f4"; ctx.beginPath(); ctx.arc(cx, cy, R, 0, 2 * Math.PI); ctx.fill();
    const stride = (d) => { let s = 1; for (let e = dom.length - 1; e > d; e--) s *= dom[e].n; return s; };
    if (ci >= 0) {
      const nc = dom[ci].n, ns = si >= 0 ? dom[si].n : 1, sc = stride(ci), ss = si >= 0 ? stride(si) : 0;
      const dAng = 2 * Math.PI / nc;
      for (let a = 0; a < nc; a++) {
        for (let s = 0; s < ns; s++) {
          const v = grid[a * sc + s * ss];
          if (Number.isNaN(v)) continue;
          ctx.fillStyle = ramp((v - lo) / span);
          const ang = (dom[ci].lo + a * (dom[ci].hi - dom[ci].lo) / Math.max(nc - 1, 1)) * Math.PI / 180 - Math.PI / 2;
          const r0 = R * s / ns, r1 = R * (s + 1) / ns;
          ctx.beginPath(); ctx.arc(cx, cy, r1, ang - dAng / 2, ang + dAng / 2 + 0.01); ctx.arc(cx, cy, r0, ang + dAng / 2 + 0.01, ang - dAng / 2, true); ctx.fill();
        }
      }
    }
    ctx.strokeStyle = "#999"; ctx.beginPath(); ctx.arc(cx, cy, R, 0, 2 * Math.PI); ctx.moveTo(cx, cy - R); ctx.lineTo(cx, cy + R); ctx.moveTo(cx - R, cy); ctx.lineTo(cx + R, cy); ctx.stroke();
    if (decision && ci >= 0) {
      const d = Object.fromEntries(decision);
      const course = d.course, speed = d.speed;
      if (Number.isFinite(course)) {
        const maxS = si >= 0 ? dom[si].hi : 1;
        const rr = si >= 0 && Number.isFinite(speed) ? R * (speed / maxS) : R * 0.9;
        const ang = course * Math.PI / 180 - Math.PI / 2;
        const x = cx + rr * Math.cos(ang), y = cy + rr * Math.sin(ang);
        ctx.strokeStyle = "#fff"; ctx.lineWidth = 3; ctx.beginPath(); ctx.moveTo(x - 6, y); ctx.lineTo(x + 6, y); ctx.moveTo(x, y - 6); ctx.lineTo(x, y + 6); ctx.stroke();
        ctx.strokeStyle = "#d00"; ctx.lineWidth = 1.5; ctx.stroke(); ctx.lineWidth = 1;
      }
    }
  }
}

// ------------------------------------------------------------------ variable plots
function cursorPlugin(getT) {
  return { hooks: { draw: (u) => {
    const x = u.valToPos(getT(), "x", true);
    if (x < u.bbox.left || x > u.bbox.left + u.bbox.width) return;
    const ctx = u.ctx; ctx.save(); ctx.strokeStyle = "#d00"; ctx.lineWidth = 1.5;
    ctx.beginPath(); ctx.moveTo(x, u.bbox.top); ctx.lineTo(x, u.bbox.top + u.bbox.height); ctx.stroke(); ctx.restore();
  } } };
}
class PlotView {
  constructor(run, parent, preset) {
    this.run = run;
    this.select = h("select", { "aria-label": "variable to plot" });
    this.readout = h("span", { class: "readout" });
    this.note = h("span", { class: "why" });
    this.box = h("div", { class: "plotbox" });
    parent.append(h("div", { class: "plotbar" }, this.select, this.readout, this.note), this.box);
    const groups = run.comms.map((c, ci) => {
      const g = h("optgroup", { label: c.name });
      for (const [vi, v] of c.meta.vars.entries()) g.append(h("option", { value: ci + ":" + vi }, `${v.name} (${v.n})`));
      return g;
    });
    this.select.append(h("option", { value: "" }, "— choose a variable —"), ...groups);
    this.select.addEventListener("change", () => this.show(this.select.value));
    if (preset) { this.select.value = preset; this.show(preset); }
    new ResizeObserver(() => this.resize()).observe(this.box);
  }
  width() { return Math.max(200, this.box.getBoundingClientRect().width || 400); }
  async show(value) {
    this.box.replaceChildren(); this.plot = null; this.bands = null; this.note.textContent = "";
    if (!value) return;
    const [ci, vi] = value.split(":").map(Number);
    const c = this.run.comms[ci], v = c.meta.vars[vi];
    this.comm = c; this.v = v;
    if (v.kind === "track") {
      await c.loadMap();
      this.series = { t: c.track.t, v: c.track[v.col] };
      this.note.textContent = `from the track (${c.meta.trackSource})`;
    } else {
      const data = await load(v.data);
      this.series = { t: data.t, v: data.v };
      if (v.thinned) this.note.textContent = `thinned for the page: ${v.thinned.kept} of ${v.n} posts (first, min and max per ${v.thinned.bucket} s)`;
      if (v.kind === "ticks") this.note.textContent = `${v.distinct} distinct text values: posts shown as marks` + (v.thinned ? "; thinned" : "");
    }
    if (v.kind === "text" || v.kind === "ticks") { this.makeBands(); }
    else this.makePlot();
    this.draw(S.t);
  }
  makePlot() {
    const opts = {
      width: this.width(), height: 160, legend: { show: false }, cursor: { drag: { x: true, y: false } },
      scales: { x: { time: false, range: (u, lo, hi) => this.zoomed ? [lo, hi] : [S.t0, S.t1] } },
      axes: [{ size: 28 }, { size: 52 }],
      hooks: { setSelect: [() => { this.zoomed = true; }] },
      series: [{}, { stroke: this.comm.color, width: 1.2, paths: uPlot.paths.stepped({ align: 1 }), points: { show: false } }],
      plugins: [cursorPlugin(() => S.t)],
    };
    this.plot = new uPlot(opts, [Array.from(this.series.t), Array.from(this.series.v)], this.box);
    this.plot.over.addEventListener("click", (e) => {
      if (this.plot.select.width > 2) return;
      const r = this.plot.over.getBoundingClientRect();
      setTime(this.plot.posToVal(e.clientX - r.left, "x"), "plot");
    });
    this.plot.over.addEventListener("dblclick", () => { this.zoomed = false; this.plot.setScale("x", { min: S.t0, max: S.t1 }); });
  }
  makeBands() {
    this.bands = h("canvas", { class: "bands", height: 70 });
    this.box.append(this.bands);
    this.bands.addEventListener("click", (e) => {
      const r = this.bands.getBoundingClientRect();
      setTime(S.t0 + (e.clientX - r.left) / r.width * (S.t1 - S.t0), "plot");
    });
  }
  resize() { if (this.plot) this.plot.setSize({ width: this.width(), height: 160 }); else if (this.bands) this.draw(S.t); }
  draw(t) {
    if (!this.series) return;
    const i = atOrBefore(this.series.t, t);
    const v = this.v;
    let shown = "–";
    if (i >= 0) shown = v.kind === "text" ? v.values[this.series.v[i]] : v.kind === "ticks" ? `posted at ${fmtT(this.series.t[i])} s` : fmt(this.series.v[i], 4);
    this.readout.textContent = `${this.comm.name} ${v.name} = ${shown}` + (i >= 0 ? ` (since ${fmtT(this.series.t[i])} s)` : "");
    if (this.plot) this.plot.redraw(false, false);
    if (this.bands) this.drawBands(t);
  }
  drawBands(t) {
    const cv = this.bands, dpr = window.devicePixelRatio || 1, w = cv.getBoundingClientRect().width || 400, hh = 70;
    cv.width = Math.round(w * dpr); cv.height = Math.round(hh * dpr);
    const ctx = cv.getContext("2d"); ctx.setTransform(dpr, 0, 0, dpr, 0, 0); ctx.clearRect(0, 0, w, hh);
    const X = (tt) => (tt - S.t0) / (S.t1 - S.t0 || 1) * w;
    const s = this.series, v = this.v;
    ctx.font = "11px system-ui, sans-serif";
    if (v.kind === "ticks") {
      ctx.strokeStyle = this.comm.color; ctx.beginPath();
      for (let k = 0; k < s.t.length; k++) { const x = X(s.t[k]); ctx.moveTo(x, 10); ctx.lineTo(x, 50); }
      ctx.stroke();
    } else {
      for (let k = 0; k < s.t.length; k++) {
        const x0 = X(s.t[k]), x1 = k + 1 < s.t.length ? X(s.t[k + 1]) : w;
        ctx.fillStyle = CATEGORY[s.v[k] % CATEGORY.length]; ctx.globalAlpha = 0.55; ctx.fillRect(x0, 10, Math.max(x1 - x0, 1), 40);
        ctx.globalAlpha = 1;
        const label = v.values[s.v[k]];
        if (x1 - x0 > ctx.measureText(label).width + 6) { ctx.fillStyle = "#000"; ctx.fillText(label, x0 + 3, 34); }
      }
    }
    ctx.fillStyle = "#666";
    ctx.fillText(`${fmtT(S.t0)} s`, 2, 64); const end = `${fmtT(S.t1)} s`; ctx.fillText(end, w - ctx.measureText(end).width - 2, 64);
    ctx.strokeStyle = "#d00"; ctx.lineWidth = 1.5; ctx.beginPath(); ctx.moveTo(X(t), 4); ctx.lineTo(X(t), 56); ctx.stroke();
  }
}

// ------------------------------------------------------------------ ranges between vehicles
class RangeView {
  constructor(run, parent) {
    this.run = run; this.box = h("div"); this.readout = h("div", { class: "readout" });
    parent.append(this.readout, this.box);
    this.init();
  }
  async init() {
    const pairs = this.run.meta.pairs;
    const datas = [];
    for (const p of pairs) datas.push(await load(p.data));
    // one x axis: the union of the pairs' times
    const all = [...new Set(datas.flatMap((d) => Array.from(d.t)))].sort((a, b) => a - b);
    const ys = datas.map((d) => { const out = new Array(all.length).fill(null); let k = 0;
      for (let i = 0; i < all.length; i++) { while (k + 1 < d.t.length && d.t[k + 1] <= all[i]) k++; if (d.t[k] <= all[i]) out[i] = d.v[k]; } return out; });
    const cpa = { hooks: { draw: (u) => {
      const ctx = u.ctx; ctx.save(); ctx.fillStyle = "#b00020"; ctx.font = `${11 * devicePixelRatio}px system-ui`;
      for (const p of pairs) { const x = u.valToPos(p.cpa.t, "x", true), y = u.valToPos(p.cpa.d, "y", true);
        ctx.beginPath(); ctx.arc(x, y, 4 * devicePixelRatio, 0, 7); ctx.fill(); ctx.fillText(` CPA ${p.cpa.d.toFixed(1)} m`, x + 4, y - 4); }
      ctx.restore(); } } };
    const width = () => Math.max(300, this.box.getBoundingClientRect().width || 500);
    this.plot = new uPlot({ width: width(), height: 170, legend: { show: true },
      scales: { x: { time: false, range: (u, lo, hi) => u.zoomed ? [lo, hi] : [S.t0, S.t1] } },
      hooks: { setSelect: [(u) => { u.zoomed = true; }] },
      axes: [{ size: 28 }, { size: 52, label: "m" }],
      series: [{ label: "t" }, ...pairs.map((p, k) => ({ label: `${p.a}–${p.b}`, stroke: CATEGORY[k % CATEGORY.length], width: 1.3, points: { show: false } }))],
      plugins: [cursorPlugin(() => S.t), cpa] }, [all, ...ys], this.box);
    this.plot.over.addEventListener("click", (e) => {
      if (this.plot.select.width > 2) return;
      const r = this.plot.over.getBoundingClientRect(); setTime(this.plot.posToVal(e.clientX - r.left, "x"), "plot"); });
    new ResizeObserver(() => this.plot.setSize({ width: width(), height: 170 })).observe(this.box);
    this.draw(S.t);
  }
  draw(t) {
    const parts = [];
    for (const p of this.run.meta.pairs) {
      const a = this.run.byName.get(p.a).sampleAt(t), b = this.run.byName.get(p.b).sampleAt(t);
      const d = a && b ? Math.hypot(a.x - b.x, a.y - b.y) : null;
      parts.push(h("span", { class: "pair", "data-pair": `${p.a}-${p.b}` }, `${p.a}–${p.b} `, h("b", null, d == null ? "–" : fmt(d, 1) + " m"),
        h("span", { class: "muted" }, ` (closest ${fmt(p.cpa.d, 1)} m at ${fmtT(p.cpa.t)} s)  `)));
    }
    this.readout.replaceChildren(...parts);
    if (this.plot) this.plot.redraw(false, false);
  }
}

// ------------------------------------------------------------------ events
const KINDS = ["mode", "helm", "all-stop", "behavior", "flag", "warning", "poke", "init", "post"];
class EventView {
  constructor(run, parent) {
    this.run = run;
    this.search = h("input", { type: "search", placeholder: "search events (/)", "aria-label": "search events" });
    this.count = h("span", { class: "muted" });
    this.enabled = new Set(KINDS);
    const kinds = h("span", { class: "kinds" }, KINDS.map((k) => {
      const cb = h("input", { type: "checkbox", checked: true, "data-kind": k });
      cb.addEventListener("change", () => { if (cb.checked) this.enabled.add(k); else this.enabled.delete(k); this.filter(); });
      return h("label", null, cb, k);
    }));
    this.list = h("div", { class: "evlist", role: "list" });
    this.inner = h("div", { style: "position:relative" });
    this.list.append(this.inner);
    parent.append(h("div", { class: "bar" }, this.search, this.count, kinds), this.list);
    this.search.addEventListener("input", () => this.filter());
    this.list.addEventListener("scroll", () => this.paint());
    this.all = []; this.rows = []; this.current = -1;
  }
  async init() {
    this.all = (await load(this.run.meta.events)).map((e) => ({ t: e[0], c: this.run.comms[e[1]].name, kind: e[2], text: e[3],
      hay: `${e[2]} ${this.run.comms[e[1]].name} ${e[3]}`.toLowerCase() }));
    this.filter();
  }
  filter() {
    const q = this.search.value.trim().toLowerCase();
    const words = q ? q.split(/\s+/) : [];
    this.rows = this.all.filter((e) => this.enabled.has(e.kind) && words.every((w) => e.hay.includes(w)));
    this.count.textContent = `${this.rows.length} of ${this.all.length} events`;
    this.inner.style.height = this.rows.length * 20 + "px";
    this.current = -2;
    this.draw(S.t, true);
  }
  draw(t, force) {
    let k = -1, lo = 0, hi = this.rows.length - 1;
    while (lo <= hi) { const m = (lo + hi) >> 1; if (this.rows[m].t <= t + 1e-9) { k = m; lo = m + 1; } else hi = m - 1; }
    if (k === this.current && !force) return;
    this.current = k;
    if (S.from !== "event" && k >= 0) {  // keep the current event in view
      const top = k * 20, view = this.list.clientHeight;
      if (top < this.list.scrollTop || top > this.list.scrollTop + view - 20) this.list.scrollTop = Math.max(0, top - view / 2);
    }
    this.paint();
  }
  paint() {
    const first = Math.max(0, Math.floor(this.list.scrollTop / 20) - 5);
    const last = Math.min(this.rows.length, first + Math.ceil((this.list.clientHeight || 300) / 20) + 10);
    const rows = [];
    for (let i = first; i < last; i++) {
      const e = this.rows[i];
      const row = h("div", { class: "evrow" + (i === this.current ? " current" : ""), role: "listitem", style: `top:${i * 20}px`,
        "data-t": e.t, title: e.text },
        h("span", { class: "t" }, fmtT(e.t)), h("span", { class: "c" }, e.c), h("span", { class: "kind kind-" + e.kind }, e.kind), e.text);
      row.addEventListener("click", () => setTime(e.t, "event"));
      rows.push(row);
    }
    this.inner.replaceChildren(...rows);
  }
}

// ------------------------------------------------------------------ a run: its panels
class RunView {
  constructor(meta, main, compare) {
    this.meta = meta; this.compare = compare;
    this.modeColours = new Map(); this.bhvColours = new Map();
    this.comms = meta.communities.map((m, k) => new Comm(this, m, k));
    this.byName = new Map(this.comms.map((c) => [c.name, c]));
    this.focus = Math.max(0, this.comms.findIndex((c) => c.meta.track));
    this.main = main;
  }
  async start() {
    await Promise.all(this.comms.map((c) => c.loadMap()));
    performance.mark("ivpc:tracks");
    let maxSpeed = 0.1;
    for (const c of this.comms) if (c.track) for (const v of c.track.speed) if (v > maxSpeed) maxSpeed = v;
    this.maxSpeed = maxSpeed;
    const col = h("div", { class: "side" });
    const mapPanel = h("section", { class: "panel", id: this.compare ? null : "map-panel" },
      h("h2", null, this.compare ? this.meta.label : "Map", h("span", { class: "sub" }, this.trackSummary())));
    if (this.compare) col.append(mapPanel); else this.main.append(mapPanel);
    this.map = new MapView(this, mapPanel);
    S.listeners.push(() => this.map.draw());
    const scopePanel = h("section", { class: "panel", id: this.compare ? null : "scope-panel" }, h("h2", null, "Helm scope",
      h("span", { class: "sub" }, "mode, helm state and each behavior's state at the cursor")));
    col.append(scopePanel);
    if (!this.compare) this.main.append(col); else this.main.append(col);
    this.map.draw();
    return { col, scopePanel };
  }
  async finish(parts) {
    await Promise.all(this.comms.map((c) => c.loadRest()));
    this.scope = new ScopeView(this, parts.scopePanel);
    S.listeners.push((t) => this.scope.draw(t));
    this.scope.draw(S.t);
    if (this.compare) return;
    const ipfPanel = h("section", { class: "panel", id: "ipf-panel" }, h("h2", null, "Objective functions",
      h("span", { class: "sub" }, "BHV_IPF: course (angle) × speed (radius); + the helm's decision")));
    parts.col.append(ipfPanel);
    this.ipf = new IpfView(this, ipfPanel);
    S.listeners.push((t) => this.ipf.draw(t));
    this.ipf.draw(S.t);
    const plots = h("section", { class: "panel wide", id: "plots-panel" }, h("h2", null, "Variables",
      h("button", { onclick: () => this.addPlot("") }, "+ plot")));
    this.plotsPanel = plots;
    this.main.append(plots);
    this.plots = [];
    for (const preset of this.presets()) this.addPlot(preset);
    if (this.meta.pairs.length) {
      const rp = h("section", { class: "panel wide", id: "range-panel" }, h("h2", null, "Range between vehicles",
        h("span", { class: "sub" }, "closest point of approach marked")));
      this.main.append(rp);
      this.range = new RangeView(this, rp);
      S.listeners.push((t) => this.range.draw(t));
    }
    const ev = h("section", { class: "panel wide events", id: "events-panel" }, h("h2", null, "Events",
      h("span", { class: "sub" }, "click one to move the cursor there")));
    this.main.append(ev);
    this.events = new EventView(this, ev);
    await this.events.init();
    S.listeners.push((t) => this.events.draw(t));
  }
  addPlot(preset) {
    const box = h("div", { style: "margin-bottom:6px" });
    this.plotsPanel.append(box);
    const p = new PlotView(this, box, preset);
    this.plots.push(p);
    S.listeners.push((t) => p.draw(t));
  }
  presets() {
    const c = this.comms[this.focus];
    if (!c) return ["", ""];
    const want = ["NAV_SPEED", "DESIRED_HEADING", "NAV_HEADING", "DESIRED_SPEED"];
    const out = [];
    for (const name of want) {
      const vi = c.meta.vars.findIndex((v) => v.name === name);
      if (vi >= 0 && out.length < 2) out.push(c.index + ":" + vi);
    }
    while (out.length < 2) out.push("");
    return out;
  }
  trackSummary() {
    const v = this.comms.filter((c) => c.meta.track).map((c) => c.name);
    return `${v.length} vehicle${v.length === 1 ? "" : "s"}: ${v.join(", ")}`;
  }
  stepIteration(dir) {
    const c = this.comms[this.focus];
    if (!c || !c.helm) { setTime(S.t + dir * 0.25); return; }
    const i = atOrBefore(c.helm.t, S.t);
    const j = dir > 0 ? i + 1 : (i >= 0 && c.helm.t[i] < S.t - 1e-6 ? i : i - 1);
    if (j >= 0 && j < c.helm.t.length) setTime(c.helm.t[j]);
  }
}

// ------------------------------------------------------------------ controls
function bindControls() {
  const slider = $("#slider"), time = $("#time"), play = $("#play"), speed = $("#speed");
  slider.min = S.t0; slider.max = S.t1; slider.step = Math.max((S.t1 - S.t0) / 20000, 0.001);
  slider.addEventListener("input", () => setTime(parseFloat(slider.value), "slider"));
  time.addEventListener("change", () => setTime(parseFloat(time.value), "time"));
  time.addEventListener("keydown", (e) => { if (e.key === "Enter") { setTime(parseFloat(time.value), "time"); e.stopPropagation(); } });
  speed.addEventListener("change", () => { S.speed = parseFloat(speed.value); });
  S.speed = parseFloat(speed.value);
  play.addEventListener("click", togglePlay);
  $("#prev-iter").addEventListener("click", () => S.runs.forEach((r) => r === S.runs[0] && r.stepIteration(-1)));
  $("#next-iter").addEventListener("click", () => S.runs.forEach((r) => r === S.runs[0] && r.stepIteration(1)));
  $("#help-button").addEventListener("click", () => { $("#help").hidden = !$("#help").hidden; });
  const colour = $("#colour");
  colour.addEventListener("change", () => { S.colour = colour.value; setTime(S.t); });
  const focus = $("#focus"), run = S.runs[0];
  run.comms.forEach((c, k) => focus.append(h("option", { value: k }, c.name + (c.meta.track ? "" : " (no track)"))));
  focus.value = run.focus;
  focus.addEventListener("change", () => { for (const r of S.runs) r.focus = Math.min(parseInt(focus.value, 10), r.comms.length - 1);
    if (run.ipf) run.ipf.key = null; setTime(S.t); });
  S.listeners.unshift((t) => {
    if (S.from !== "slider") slider.value = t;
    // never over the text a user is typing (a redraw queued before they focused the field came late)
    if (document.activeElement !== time) time.value = t.toFixed(2);
    $("#clock").textContent = S.runs[0].meta.utc0 ? new Date((S.runs[0].meta.utc0 + t) * 1000).toISOString().replace("T", " ").slice(0, 22) + " UTC" : `of ${fmtT(S.t1)} s`;
  });
  document.addEventListener("keydown", (e) => {
    if (e.target.tagName === "INPUT" && e.target.type !== "range" && e.target.type !== "checkbox" || e.target.tagName === "SELECT") {
      if (e.key === "Escape") e.target.blur();
      return;
    }
    const r = S.runs[0];
    if (e.key === " ") { togglePlay(); e.preventDefault(); }
    else if (e.key === "ArrowRight") { if (e.shiftKey) setTime(S.t + 10); else r.stepIteration(1); e.preventDefault(); }
    else if (e.key === "ArrowLeft") { if (e.shiftKey) setTime(S.t - 10); else r.stepIteration(-1); e.preventDefault(); }
    else if (e.key === "Home") setTime(S.t0);
    else if (e.key === "End") setTime(S.t1);
    else if (e.key === "+" || e.key === "=") { speed.selectedIndex = Math.min(speed.options.length - 1, speed.selectedIndex + 1); speed.dispatchEvent(new Event("change")); }
    else if (e.key === "-") { speed.selectedIndex = Math.max(0, speed.selectedIndex - 1); speed.dispatchEvent(new Event("change")); }
    else if (e.key === "f") { for (const x of S.runs) { x.map.fit(); x.map.draw(); } }
    else if (e.key === "/") { const s = $(".events input[type=search]"); if (s) { s.focus(); e.preventDefault(); } }
    else if (e.key === "?") $("#help").hidden = !$("#help").hidden;
  });
  window.addEventListener("hashchange", () => { const t = hashTime(); if (t != null && Math.abs(t - S.t) > 0.01) setTime(t); });
}
let lastFrame = null;
function togglePlay() {
  S.playing = !S.playing;
  $("#play").textContent = S.playing ? "⏸" : "▶";
  if (S.playing) { if (S.t >= S.t1) setTime(S.t0); lastFrame = null; requestAnimationFrame(tick); }
}
function tick(now) {
  if (!S.playing) return;
  if (lastFrame != null) setTime(S.t + (now - lastFrame) / 1000 * S.speed, "play");
  lastFrame = now;
  if (S.t >= S.t1) { togglePlay(); return; }
  requestAnimationFrame(tick);
}

// ------------------------------------------------------------------ start
async function start() {
  const index = await load({ b: parseInt(document.body.dataset.indexBlob, 10), json: 1 });
  performance.mark("ivpc:index");
  S.index = index;
  const runs = index.runs;
  if (!runs || !runs.length) throw new Error("the page holds no run");
  S.t0 = Math.min(...runs.map((r) => r.t0)); S.t1 = Math.max(...runs.map((r) => r.t1));
  const main = $("#main");
  if (index.compare) { main.classList.add("compare"); main.style.setProperty("--runs", runs.length); }
  const first = runs[0];
  $("#meta").textContent = index.compare ? `${runs.length} runs side by side, one cursor` :
    `${first.names.length} communit${first.names.length === 1 ? "y" : "ies"} · ${fmtT(first.t1 - first.t0)} s` +
    (first.stopReason ? ` · stopped: ${first.stopReason}` : "") + ` · ${index.generator}`;
  const notes = $("#notes");
  for (const r of runs) for (const n of r.notes) notes.append(h("li", null, (index.compare ? r.label + ": " : "") + n));
  const views = runs.map((r) => new RunView(r, main, index.compare));
  S.runs = views;
  const initial = hashTime();
  S.t = initial != null ? Math.max(S.t0, Math.min(S.t1, initial)) : S.t0;
  const parts = [];
  for (const v of views) parts.push(await v.start());
  performance.mark("ivpc:map");
  $("#loading").remove();
  // first paint: the frame that shows the map with every track, before the other panels load
  await new Promise((resolve) => requestAnimationFrame(() => { S.firstPaint = performance.now(); setTimeout(resolve, 0); }));
  bindControls();
  for (let k = 0; k < views.length; k++) await views[k].finish(parts[k]);
  setTime(S.t);
  S.ready = true;
}
window.ivpcView = {
  setTime: (t) => setTime(t, "api"),
  get time() { return S.t; },
  get firstPaint() { return S.firstPaint; },
  get ready() { return !!S.ready; },
  get range() { return [S.t0, S.t1]; },
};
start().catch((e) => fatal(String(e && e.stack || e)));
})();
