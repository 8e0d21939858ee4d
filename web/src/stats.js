// stats.js: the few statistics the front end computes itself: mean and SD
// of sweep rows grouped by label (when the server sends per-strike curves),
// five-number summaries for box plots of raw values, and the combined SI
// curve. The reported tables (t-tests, r) come from the server.
export function mean(a) {
  const v = a.filter(Number.isFinite);
  return v.length ? v.reduce((s, x) => s + x, 0) / v.length : NaN;
}
export function sd(a) {
  const v = a.filter(Number.isFinite);
  if (v.length < 2) return NaN;
  const m = mean(v);
  return Math.sqrt(v.reduce((s, x) => s + (x - m) * (x - m), 0) / (v.length - 1));
}
// quantile by linear interpolation between order statistics (type 7)
export function quantile(sorted, p) {
  if (!sorted.length) return NaN;
  const i = (sorted.length - 1) * p, lo = Math.floor(i), hi = Math.ceil(i);
  return sorted[lo] + (sorted[hi] - sorted[lo]) * (i - lo);
}
export function fiveNumber(values) {
  const v = values.filter(Number.isFinite).sort((a, b) => a - b);
  if (!v.length) return { n: 0, min: NaN, q1: NaN, median: NaN, q3: NaN, max: NaN, lo: NaN, hi: NaN, outliers: [] };
  const q1 = quantile(v, 0.25), q3 = quantile(v, 0.75), iqr = q3 - q1;
  const inside = v.filter((x) => x >= q1 - 1.5 * iqr && x <= q3 + 1.5 * iqr);
  return {
    n: v.length, min: v[0], q1, median: quantile(v, 0.5), q3, max: v[v.length - 1],
    lo: inside[0], hi: inside[inside.length - 1], outliers: v.filter((x) => x < q1 - 1.5 * iqr || x > q3 + 1.5 * iqr),
  };
}

/** Per-strike curves [{group, si: [...], values: {name: [...]}}] -> per
 *  group {key, n, si, mean: {name: [...]}, sd: {name: [...]}}. Curves must
 *  share one SI grid. */
export function groupCurves(curves, names) {
  const by = new Map();
  for (const c of curves) {
    if (!by.has(c.group)) by.set(c.group, []);
    by.get(c.group).push(c);
  }
  const out = [];
  for (const [key, list] of by) {
    const si = list[0].si;
    const g = { key, n: list.length, si, mean: {}, sd: {} };
    for (const name of names) {
      g.mean[name] = si.map((_, i) => mean(list.map((c) => c.values[name][i])));
      g.sd[name] = si.map((_, i) => sd(list.map((c) => c.values[name][i])));
    }
    out.push(g);
  }
  return out;
}

/** The combined curve (paper figs 8-11): each pattern's mean only inside
 *  its valid SI range. groups: [{key, si, mean: {name: [...]}}]. */
export function combinedCurve(groups, name, ranges) {
  const si = groups.length ? groups[0].si : [];
  const value = si.map((x, i) => {
    for (const g of groups) {
      const r = ranges[g.key];
      if (r && x >= r[0] - 1e-9 && x <= r[1] + 1e-9) return g.mean[name][i];
    }
    return NaN;
  });
  return { si, value };
}
