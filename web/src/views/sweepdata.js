// views/sweepdata.js: SI-sweep curves per group for the Strike-index and
// Model pages. Asks the server's analysis (POST /analyses/sweep); for any
// indicator the server's answer lacks (<key>_mean / <key>_sd), falls back
// to sweeping each strike with POST /evaluate/sweep and grouping here.
import * as api from '../api.js';
import { VARIANTS } from '../model.js';
import { groupCurves } from '../stats.js';
import { groupKey, byGroupOrder, listFilter, analysedStrikes } from './common.js';

export const SI_STEP = 0.01;
const MAX_FALLBACK = 300;

/** -> {si: [...], groups: [{key, n, mean: {k: [...]}, sd: {k: [...]}}], source} */
export async function sweepGroups({ filter, group_by = 'pattern', model = VARIANTS[0], keys }) {
  const r = await api.analysisSweep({ filter, group_by, model, si: { from: 0, to: 1, step: SI_STEP } });
  const si = r.si || [];
  r.groups = (r.groups || []).slice().sort((a, b) => byGroupOrder(a.key, b.key));
  const groups = r.groups.map((g) => ({ key: g.key, n: g.n, n_est: g.n_estimated || 0, mean: {}, sd: {} }));
  // an indicator whose mean or SD curve the server does not send is swept here
  const missing = keys.filter((k) => !(r.groups || []).every((g) => Array.isArray(g[k + '_mean']) && Array.isArray(g[k + '_sd'])));
  (r.groups || []).forEach((g, i) => {
    for (const k of keys) {
      if (missing.includes(k)) continue;
      groups[i].mean[k] = g[k + '_mean'];
      groups[i].sd[k] = Array.isArray(g[k + '_sd']) ? g[k + '_sd'].map((v) => (v === null ? NaN : v)) : null;
    }
  });
  const skipped = r.skipped || 0;
  if (!missing.length || !groups.length) return { si, groups, skipped, source: 'server' };
  const local = await clientSweep({ filter, group_by, model, keys: missing, si });
  for (const g of groups) {
    const l = local.find((x) => x.key === g.key);
    for (const k of missing) {
      g.mean[k] = l ? l.mean[k] : si.map(() => NaN);
      g.sd[k] = l ? l.sd[k] : null;
    }
  }
  return { si, groups, skipped, source: `server; ${missing.join(', ')} from per-strike sweeps` };
}

async function clientSweep({ filter, group_by, model, keys, si }) {
  const strikes = analysedStrikes(await api.listStrikes(listFilter(filter)), filter, { groupBy: group_by }).slice(0, MAX_FALLBACK);
  const anthro = new Map();
  const curves = [];
  const from = si.length ? si[0] : 0, to = si.length ? si[si.length - 1] : 1;
  const step = si.length > 1 ? si[1] - si[0] : SI_STEP;
  const finite = (p) => p && Object.values(p).every((v) => Array.isArray(v) && v.every(Number.isFinite));
  async function one(s) {
    const full = await api.getStrike(s.id);
    if (!full.state || !finite(full.state.points) || !finite(full.state.velocities)) return;
    if (!anthro.has(s.subject_id)) anthro.set(s.subject_id, api.getAnthropometrics(s.subject_id).catch(() => null));
    const a = await anthro.get(s.subject_id);
    const body = { model, contact_foot: s.foot, points: full.state.points, velocities: full.state.velocities, si: { from, to, step } };
    if (a) { body.anthropometrics = a.segments; body.body_mass = a.body_mass; }
    const r = await api.evaluateSweep(body);
    const rows = r.rows || [];
    const values = {};
    for (const k of keys) values[k] = rows.map((x) => x[k]);
    curves.push({ id: s.id, group: groupKey(s, group_by), si: rows.map((x) => x.si), values });
  }
  // a few requests at a time; a strike the core refuses is left out
  let next = 0;
  const worker = async () => {
    while (next < strikes.length) {
      const s = strikes[next++];
      try { await one(s); } catch { /* skipped */ }
    }
  };
  await Promise.all(Array.from({ length: 6 }, worker));
  curves.sort((x, y) => x.id - y.id);
  return groupCurves(curves, keys);
}
