// views/stats.js: Statistics. Box plots per group of the force indices and
// the indicators (paper figs 6, 14-16) from the server's five-number
// summaries; the table of mean and SD per group with Student's and Welch's
// two-sided p (tables 1-2); the scatter of Tc against F_imp with the
// least-squares line and Pearson's r (fig. 7).
import * as api from '../api.js';
import { h, fmt, fmtP } from '../dom.js';
import { chart } from '../charts/chart.js';
import { boxPlot } from '../charts/box.js';
import { scatterPlot } from '../charts/scatter.js';
import { groupStyles } from '../charts/palette.js';
import { dataTable } from '../table.js';
import { filterBar, IND, scaleOf, groupKey, valueOf, byGroupOrder } from './common.js';

export const BOX_INDICATORS = [
  { key: 'F_imp', fig: 'fig. 6' }, { key: 'loading_rate', fig: 'fig. 6' }, { key: 'Tc', fig: 'fig. 14' }, { key: 'xi', fig: 'fig. 14' },
  { key: 'm_eff', fig: 'fig. 15' }, { key: 'chi', fig: 'fig. 15' }, { key: 'mu_c', fig: 'fig. 16' },
];

export async function render(main) {
  main.replaceChildren(h('h1', 'Statistics'));
  const status = h('p.muted#stats-status', { 'aria-live': 'polite' }, ' ');
  const bar = filterBar(load, { groupBy: true, model: true });
  const boxes = BOX_INDICATORS.map((b) => ({ ...b, c: chart({ title: `${IND[b.key].label} per group (${b.fig})`, size: 'short', name: `box-${b.key}` }) }));
  const tableBox = h('div#stats-table');
  const scatter = chart({ title: 'Tc against F_imp (fig. 7)', name: 'scatter-Tc-F_imp' });
  main.append(bar.el, status, tableBox, h('div.grid3#boxes', boxes.map((b) => b.c.el)), h('h2', 'Correlation'), scatter.el);

  async function load({ filter, group_by = 'pattern', model = 'full' }) {
    status.textContent = 'computing…';
    const results = await Promise.all(BOX_INDICATORS.map((b) => api.analysisGroups({ filter, group_by, model, indicator: b.key })
      .then((r) => ({ key: b.key, r })).catch((e) => ({ key: b.key, e }))));
    const keys = [...new Set(results.flatMap((x) => (x.r ? x.r.groups.map((g) => g.key) : [])))].sort(byGroupOrder);
    const styles = groupStyles(keys);
    for (const b of boxes) {
      const res = results.find((x) => x.key === b.key);
      if (res.e) { b.c.message(res.e.status === 422 ? 'too few strikes' : res.e.message); continue; }
      const sc = scaleOf(b.key);
      const groups = res.r.groups.slice().sort((a, b) => byGroupOrder(a.key, b.key)).map((g) => {
        const s = g.summary || {};
        const m = (v) => (v === null || v === undefined ? NaN : v * sc);
        return { key: g.key, n: s.n, min: m(s.min), q1: m(s.q1), median: m(s.median), q3: m(s.q3), max: m(s.max) };
      });
      const p = res.r.ttest && res.r.ttest.student ? res.r.ttest.student.p : null;
      b.c.update((w, ht) => boxPlot({ width: w, height: ht, groups, ylabel: '↑ ' + IND[b.key].axis, styles }),
        `whiskers: min–max; ${p !== null ? `Student p = ${fmtP(p)}` : 'no t-test (needs two groups)'}`);
    }
    // table of mean ± SD and p-values
    const rows = results.filter((x) => x.r).map(({ key, r }) => {
      const row = { indicator: key, label: IND[key].axis };
      for (const g of r.groups) {
        const s = g.summary || {};
        row[g.key + '_mean'] = s.mean != null ? s.mean * scaleOf(key) : null;
        row[g.key + '_sd'] = s.sd != null ? s.sd * scaleOf(key) : null;
        row[g.key + '_n'] = s.n;
      }
      const t = r.ttest;
      row.pair = t ? `${t.a} vs ${t.b}` : '';
      row.student_p = t && t.student ? t.student.p : null;
      row.welch_p = t && t.welch ? t.welch.p : null;
      row.student_t = t && t.student ? t.student.t : null;
      return row;
    });
    const cols = [{ key: 'label', label: 'indicator' }];
    for (const k of keys) cols.push({ key: k + '_mean', label: `${k} mean`, num: true }, { key: k + '_sd', label: `${k} SD`, num: true }, { key: k + '_n', label: 'n', num: true, fmt: (v) => v ?? '' });
    cols.push({ key: 'pair', label: 't-test' }, { key: 'student_t', label: 't (Student)', num: true }, { key: 'student_p', label: 'p (Student)', num: true, fmt: fmtP }, { key: 'welch_p', label: 'p (Welch)', num: true, fmt: fmtP });
    tableBox.replaceChildren(dataTable({ title: `Mean and SD per group, ${model} model (tables 1-2)`, name: `stats-${model}`, columns: cols, rows }).el);

    // scatter: dots from the strikes, line and r from the server
    try {
      const [corr, strikes] = await Promise.all([
        api.analysisCorrelation({ filter, model, x: 'F_imp', y: 'Tc' }),
        api.listStrikes(filter),
      ]);
      const pts = strikes.map((s) => ({ x: valueOf(s, 'F_imp', model), y: valueOf(s, 'Tc', model), group: groupKey(s, group_by), label: `strike ${s.id}` }))
        .filter((p) => Number.isFinite(p.x) && Number.isFinite(p.y));
      const sty = groupStyles([...new Set(pts.map((p) => p.group))]);
      scatter.update((w, ht) => scatterPlot({ width: w, height: ht, points: pts, xlabel: 'F_imp (BW) →', ylabel: '↑ Tc (J)', styles: sty, fit: corr }),
        `n = ${corr.n}; r = ${fmt(corr.r, 4)} (p = ${fmtP(corr.p)}); Tc = ${fmt(corr.intercept, 4)} + ${fmt(corr.slope, 4)} F_imp`);
    } catch (e) {
      scatter.message(e.status === 422 ? 'too few strikes with both F_imp and Tc' : e.message);
    }
    status.textContent = `${keys.length} groups by ${group_by}`;
  }
  load(bar.value());
}
