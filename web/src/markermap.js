// markermap.js: the marker map editor's pure part (no DOM, no network):
// a map document (as `strikelab analyze --map` and POST /marker-maps read
// it, docs/pipeline.md "User maps") to the editor's rows and back, and the
// stick-figure preview of one frame from the file's label positions. The
// server's parser (server/map_json.c) stays the judge of a map; this module
// only mirrors its forms.

import { CONSTANTS, LISTS } from './model.js';

// the methods a point can have, with the label slots each takes: the
// server's list (GET /model lists.map_methods, the core's one table
// SL_LIST_MAP_METHOD in strikelab/lists.h) and two of the editor's own,
// "not mapped" and "from the preset". A method's slots are [row key, slot
// name, at most]: row key labels for a method with one list of labels, else
// first and second for its two lists (fields: their JSON keys).
const EDITOR_METHODS = {
  unmapped: { label: 'not mapped', slots: [], key: null },
  preset: { label: 'from the preset', slots: [], key: null },
};
let table = null, tableOf = null;
function methodTable() {
  const list = LISTS.map_methods || [];
  if (table && tableOf === list) return table;
  table = { ...EDITOR_METHODS };
  for (const m of list) {
    const lists = [...new Set(m.slots.map((s) => s.field))];
    const rowKey = (f) => (lists.length === 1 && f === 'labels' ? 'labels' : lists.indexOf(f) === 0 ? 'first' : 'second');
    table[m.name] = {
      label: m.title || m.name, key: m.key, offset: !!m.offset, only: m.only && m.only.length ? m.only : null,
      slots: m.slots.map((s) => [rowKey(s.field), s.slot, s.max]),
      fields: !lists.length || (lists.length === 1 && lists[0] === 'labels') ? null : { first: lists[0], second: lists[1] },
    };
  }
  tableOf = list;
  return table;
}
/** One method ({label, key, offset, only, slots, fields}), or undefined. */
export const methodOf = (name) => methodTable()[name];
/** The bare label list's method (key ""): a point written as "RKNE" or [labels]. */
const plainMethod = () => Object.keys(methodTable()).find((n) => methodTable()[n].key === '');

/** The methods offered for a point (the document's preset adds "from the preset"). */
export function methodsFor(point, hasPreset) {
  const t = methodTable();
  return Object.keys(t).filter((m) => (m !== 'preset' || hasPreset) && (!t[m].only || t[m].only.includes(point)));
}

const arr = (v) => (v === undefined || v === null ? [] : Array.isArray(v) ? v.slice() : [v]);

/** One point's document entry -> {method, labels, first, second, offset_mm}. */
export function rowOf(entry) {
  const r = { method: 'unmapped', labels: [], first: [], second: [], offset_mm: 0 };
  if (entry === undefined) return r;
  if (typeof entry === 'string' || Array.isArray(entry)) {
    r.labels = arr(entry);
    r.method = r.labels.length ? plainMethod() : 'unmapped';
    return r;
  }
  // the method named under its key (regression, method), else the plain labels
  const t = methodTable();
  const name = Object.keys(t).find((n) => t[n].key && entry[t[n].key] === n) || plainMethod();
  const m = t[name];
  r.method = name;
  if (m.fields) { r.first = arr(entry[m.fields.first]); if (m.fields.second) r.second = arr(entry[m.fields.second]); }
  else if (m.slots.length) r.labels = arr(entry.labels);
  if (m.offset) r.offset_mm = +entry.offset_mm || 0;
  return r;
}

/** A row -> its document entry (undefined: leave the point out). */
export function entryOf(row) {
  const clean = (a) => a.filter((x) => x);
  const m = methodOf(row.method);
  if (!m || m.key === null) return undefined;
  if (m.key === '') { const l = clean(row.labels); return l.length ? l : undefined; }
  const e = { [m.key]: row.method };
  if (m.fields) { e[m.fields.first] = clean(row.first); if (m.fields.second) e[m.fields.second] = clean(row.second); }
  else if (m.slots.length) e.labels = clean(row.labels);
  if (m.offset) e.offset_mm = +row.offset_mm;
  return e;
}

/** A document -> {preset, rows: {point: row}} for the model's points. */
export function rowsOf(doc, points) {
  const preset = doc && typeof doc.preset === 'string' ? doc.preset : null;
  const src = preset ? (doc.points || {}) : (doc || {});
  const rows = {};
  for (const p of points) {
    rows[p] = rowOf(src[p]);
    if (preset && src[p] === undefined) rows[p].method = 'preset';
  }
  return { preset, rows };
}

/** Rows -> a document the server's parser reads. */
export function docOf(preset, rows, points) {
  const pts = {};
  for (const p of points) {
    const e = entryOf(rows[p]);
    if (e !== undefined) pts[p] = e;
  }
  return preset ? { preset, points: pts } : pts;
}

/** The file labels a row uses. */
export function labelsOf(row) {
  return [...row.labels, ...row.first, ...row.second].filter((x) => x);
}

// ---- preview ---------------------------------------------------------------

const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
const mul = (a, k) => [a[0] * k, a[1] * k, a[2] * k];
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const norm = (a) => Math.hypot(a[0], a[1], a[2]);
const unit = (a) => { const n = norm(a); return n > 1e-9 ? mul(a, 1 / n) : null; };
function mean(ps) {
  if (!ps.length || ps.some((p) => !p)) return null;
  const s = ps.reduce((acc, p) => add(acc, p), [0, 0, 0]);
  return mul(s, 1 / ps.length);
}

/** Mid-hip from LASI, RASI and the posterior point: Harrington 2007 or Bell 1990
 *  (docs/pipeline.md; the core's coefficients, GET /model constants.joint_centres). */
export function hipRegression(kind, lasi, rasi, post, vertical) {
  if (!lasi || !rasi || !post) return null;
  const mid = mul(add(lasi, rasi), 0.5);
  const lat = unit(sub(lasi, rasi));
  if (!lat) return null;
  let ant = sub(mid, post);
  ant = unit(sub(ant, mul(lat, dot(ant, lat))));
  if (!ant) return null;
  let up = cross(ant, lat);
  if (up[vertical] < 0) up = mul(up, -1); // labels swapped: keep the pelvis frame up
  const pw = norm(sub(lasi, rasi)), pd = norm(sub(mid, post));
  const k = CONSTANTS.joint_centres;
  if (kind === 'bell1990') return add(mid, add(mul(ant, k.bell1990.x_pw * pw), mul(up, k.bell1990.y_pw * pw)));
  const hr = k.harrington2007;
  return add(mid, add(mul(ant, hr.x_pd * pd + 1e-3 * hr.x_mm), mul(up, hr.y_pw * pw + 1e-3 * hr.y_mm)));
}

/** The 13 points of one frame from the rows (lab frame, m), and which are
 *  approximations in the preview (static, functional: the clusters' centroid
 *  or the landmarks seen; lateral_offset: the marker, the offset being
 *  lateral, which the sagittal view drops). pos: {label: [x, y, z] | null};
 *  lengths: {head, forearm} (m) for the estimated points. */
export function previewPoints(rows, points, pos, { vertical = 1, lengths = {} } = {}) {
  const at = (l) => (l && pos[l] ? pos[l] : null);
  const list = (ls) => ls.filter((x) => x).map(at);
  const out = {}, approx = new Set();
  const order = points.slice().sort((a, b) => ((rows[a].method === 'estimated') - (rows[b].method === 'estimated')) || ((a === 'shoulder') - (b === 'shoulder')));
  const down = () => [0, 0, 0].map((_, i) => (i === vertical ? -1 : 0));
  // first every point that needs no other, then the shoulder (toward the hip), then the estimated ones
  for (const p of order) {
    const r = rows[p];
    let x = null;
    switch (r.method) {
      case 'marker': case 'landmarks': x = mean(list(r.labels)); break;
      case 'lateral_offset': x = at(r.labels[0]); approx.add(p); break;
      case 'harrington2007': case 'bell1990': {
        const posts = list(r.labels.slice(2));
        x = hipRegression(r.method, at(r.labels[0]), at(r.labels[1]), mean(posts), vertical);
        break;
      }
      case 'rab2002': {
        const l = at(r.labels[0]), rr = at(r.labels[1]);
        if (l && rr) {
          const mid = mul(add(l, rr), 0.5);
          const d = (out.hip && unit(sub(out.hip, mid))) || down();
          x = add(mid, mul(d, CONSTANTS.joint_centres.rab2002.fraction * norm(sub(l, rr))));
        }
        break;
      }
      case 'static': {
        const seen = list(r.first).filter((v) => v);
        x = seen.length ? mean(seen) : mean(list(r.second));
        approx.add(p);
        break;
      }
      case 'functional': {
        const a = mean(list(r.first)), b = mean(list(r.second));
        x = a && b ? mul(add(a, b), 0.5) : null;
        approx.add(p);
        break;
      }
      case 'estimated': {
        const [base, from, len] = p === 'head' ? [out.hip, out.shoulder, lengths.head]
          : p === 'hand_r' ? [out.shoulder, out.elbow_r, lengths.forearm] : [out.shoulder, out.elbow_l, lengths.forearm];
        const u = base && from && unit(sub(from, base));
        x = u && len ? add(from, mul(u, len)) : null;
        approx.add(p);
        break;
      }
      default: x = null;
    }
    out[p] = x;
  }
  return { points: out, approx };
}

/** Lab point -> the sagittal plane [sign * progression, vertical]. */
export function sagittal(x, vertical, progression, sign = 1) {
  return x ? [sign * x[progression], x[vertical]] : null;
}

/** The horizontal axis to draw along when the trial was never analysed: the
 *  one the labels spread over most. */
export function guessProgression(pos, vertical) {
  const axes = [0, 1, 2].filter((a) => a !== vertical);
  const spread = (a) => {
    const v = Object.values(pos).filter((p) => p).map((p) => p[a]);
    return v.length ? Math.max(...v) - Math.min(...v) : 0;
  };
  return spread(axes[0]) >= spread(axes[1]) ? axes[0] : axes[1];
}
