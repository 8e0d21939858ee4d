// views/stats.js: Statistics. Box plots per group of the force indices and
// the indicators (paper figs 6, 14-16) from the server's five-number
// summaries over strikes; the table of mean and SD per group (tables 1-2);
// the tests, one row per test and indicator, each naming the unit it was
// computed on (per-subject means: one value per runner and group; or
// strikes, with the warning that strikes of one runner are not
// independent) and its n per group: Student's and Welch's t-test of the
// pair the user chooses (RFS vs FFS by default), and for more than two
// groups one-way ANOVA and Kruskal-Wallis; the strikes left out, per
// reason; the scatter of Tc against F_imp with the least-squares line and
// Pearson's r (fig. 7, on strikes). filter.upper_body (any by default):
// strikes whose variant has its upper body estimated are counted in the box
// plots ("est.") and drawn hollow in the scatter, whose legend says so.
import * as api from '../api.js';
import { h, fmt, fmtP } from '../dom.js';
import { chart } from '../charts/chart.js';
import { boxPlot } from '../charts/box.js';
import { scatterPlot } from '../charts/scatter.js';
import { groupStyles } from '../charts/palette.js';
import { VARIANTS, extremePatterns } from '../model.js';
import { dataTable } from '../table.js';
import { filterBar, IND, scaleOf, groupKey, valueOf, byGroupOrder, listFilter, analysedStrikes, trialInfo, reasonsText, upperBodyPass, upperBodySelect } from './common.js';

export const UNIT_WORD = { subjects: 'per-subject means', strikes: 'strikes' };
/** The unit as a test row states it. */
export const unitCell = (u) => (u === 'strikes' ? 'strikes (not independent)' : UNIT_WORD[u] || '');

/** "Welch t-test RFS vs FFS on per-subject means (n = 4 vs 4): p = 0.0046;
 *  one-way ANOVA on strikes (n = RFS 96, FFS 31, MFS 3): ..." */
export function testLine(r) {
  const t = r && r.ttest;
  const parts = [];
  if (t && t.welch) parts.push(`Welch t-test ${t.a} vs ${t.b} on ${UNIT_WORD[t.unit]} (n = ${t.n_a} vs ${t.n_b}): p = ${fmtP(t.welch.p)}`);
  else if (t) parts.push(`no t-test ${t.a} vs ${t.b} on ${UNIT_WORD[t.unit]} (n = ${t.n_a} vs ${t.n_b})${t.note ? ': ' + t.note : ''}`);
  const o = r && r.omnibus;
  if (o) {
    const n = o.groups.map((g, i) => `${g} ${o.n[i]}`).join(', ');
    if (o.anova) parts.push(`one-way ANOVA on ${UNIT_WORD[o.unit]} (n = ${n}): F(${o.anova.df1}, ${o.anova.df2}) = ${fmt(o.anova.F, 3)}, p = ${fmtP(o.anova.p)}`);
    if (o.kruskal) parts.push(`Kruskal-Wallis on ${UNIT_WORD[o.unit]}: H = ${fmt(o.kruskal.H, 3)}, p = ${fmtP(o.kruskal.p)}`);
  }
  if (!parts.length) return 'no test (needs two groups)';
  const note = (t && t.note && t.welch) ? ` (${t.note})` : '';
  return parts.join('; ') + note;
}

/** One row per test of a groups analysis: its name, groups, unit, n per
 *  group, statistic, df, p and note. */
export function testRows(key, label, r) {
  const rows = [];
  const t = r && r.ttest, o = r && r.omnibus;
  if (t) {
    for (const [name, x] of [['Welch t-test', t.welch], ['Student t-test', t.student]]) {
      rows.push({
        indicator: key, label, test: name, groups: `${t.a} vs ${t.b}`, unit: unitCell(t.unit), unit_key: t.unit,
        n: `${t.n_a} vs ${t.n_b}`, stat: x ? `t = ${fmt(x.t, 4)}` : '–', df: x ? fmt(x.df, 4) : '–', p: x ? x.p : null, note: t.note || '',
      });
    }
  }
  if (o) {
    const n = o.groups.map((g, i) => `${g} ${o.n[i]}`).join(', ');
    rows.push({
      indicator: key, label, test: 'one-way ANOVA', groups: o.groups.join(', '), unit: unitCell(o.unit), unit_key: o.unit, n,
      stat: o.anova ? `F = ${fmt(o.anova.F, 4)}` : '–', df: o.anova ? `${o.anova.df1}, ${o.anova.df2}` : '–', p: o.anova ? o.anova.p : null, note: o.note || '',
    });
    rows.push({
      indicator: key, label, test: 'Kruskal-Wallis', groups: o.groups.join(', '), unit: unitCell(o.unit), unit_key: o.unit, n,
      stat: o.kruskal ? `H = ${fmt(o.kruskal.H, 4)}` : '–', df: o.kruskal ? fmt(o.kruskal.df, 4) : '–', p: o.kruskal ? o.kruskal.p : null, note: o.note || '',
    });
  }
  return rows;
}

/** The line on the strikes left out (or kept though flagged). */
export function leftOutLine(lo) {
  lo = lo || {};
  const out = lo.reasons || {}, kept = lo.included || {};
  const nOut = Object.values(out).reduce((a, b) => a + b, 0), nKept = Object.values(kept).reduce((a, b) => a + b, 0);
  if (nKept) return `Included although flagged (“flagged strikes” ticked): ${nKept} strike${nKept === 1 ? '' : 's'} (${reasonsText(kept)}).`;
  if (nOut) return `Left out: ${nOut} strike${nOut === 1 ? '' : 's'} (${reasonsText(out)}); tick “flagged strikes” to include them.`;
  return 'No strikes left out.';
}

export const BOX_INDICATORS = [
  { key: 'F_imp', fig: 'fig. 6' }, { key: 'loading_rate', fig: 'fig. 6' }, { key: 'Tc', fig: 'fig. 14' }, { key: 'xi', fig: 'fig. 14' },
  { key: 'm_eff', fig: 'fig. 15' }, { key: 'chi', fig: 'fig. 15' }, { key: 'mu_c', fig: 'fig. 16' },
];

// ---- the parts of the page, each from the answers of one load ----------

/** The box plot of each indicator, from its groups' five-number summaries. */
function drawBoxes(boxes, results, styles) {
  for (const bx of boxes) {
    const res = results.find((x) => x.key === bx.key);
    if (res.e) { bx.c.message(res.e.status === 422 ? 'too few strikes' : res.e.message); continue; }
    const sc = scaleOf(bx.key);
    const groups = res.r.groups.slice().sort((p, q) => byGroupOrder(p.key, q.key)).map((g) => {
      const s = g.summary || {};
      const m = (v) => (v === null || v === undefined ? NaN : v * sc);
      return { key: g.key, n: s.n, n_est: g.n_estimated || 0, min: m(s.min), q1: m(s.q1), median: m(s.median), q3: m(s.q3), max: m(s.max) };
    });
    const nEst = groups.reduce((a, g) => a + g.n_est, 0);
    bx.c.update((w, ht) => boxPlot({ width: w, height: ht, groups, ylabel: '↑ ' + IND[bx.key].axis, styles }),
      `boxes over strikes; whiskers: min–max; ${nEst ? `est.: ${nEst} with the upper body estimated, not measured; ` : ''}${testLine(res.r)}`);
  }
}

/** Mean ± SD per group, over strikes (tables 1-2). */
function meanTable(results, keys, model) {
  const rows = results.filter((x) => x.r).map(({ key, r }) => {
    const row = { indicator: key, label: IND[key].axis };
    for (const g of r.groups) {
      const s = g.summary || {};
      row[g.key + '_mean'] = s.mean != null ? s.mean * scaleOf(key) : null;
      row[g.key + '_sd'] = s.sd != null ? s.sd * scaleOf(key) : null;
      row[g.key + '_n'] = g.n_strikes ?? s.n;
      row[g.key + '_subjects'] = g.n_subjects;
    }
    const lo = r.left_out || {};
    row.left_out = lo.incomplete ?? 0;
    row.left_out_why = reasonsText(lo.reasons);
    return row;
  });
  const cols = [{ key: 'label', label: 'indicator' }];
  for (const k of keys) cols.push({ key: k + '_mean', label: `${k} mean`, num: true }, { key: k + '_sd', label: `${k} SD`, num: true }, { key: k + '_n', label: 'strikes', num: true, fmt: (v) => v ?? '' }, { key: k + '_subjects', label: 'subjects', num: true, fmt: (v) => v ?? '' });
  // the reasons are in the line above the table (and in each count's title)
  cols.push({ key: 'left_out', label: 'left out', num: true, cell: (r) => h('span', { title: r.left_out_why || 'none left out' }, String(r.left_out)) });
  return dataTable({
    title: `Mean and SD per group over strikes, ${model} model (tables 1-2)`, name: `stats-${model}`, columns: cols, rows,
  }).el;
}

/** The tests, one row per test, each with its unit and n; and the note on
 *  the units they use. */
function testsTable(results, model, unit) {
  const trows = results.filter((x) => x.r).flatMap(({ key, r }) => testRows(key, IND[key].axis, r));
  const tcols = [
    { key: 'label', label: 'indicator' }, { key: 'test', label: 'test' }, { key: 'groups', label: 'groups' },
    { key: 'unit', label: 'unit' }, { key: 'n', label: 'n' }, { key: 'stat', label: 'statistic' }, { key: 'df', label: 'df' },
    { key: 'p', label: 'p', num: true, fmt: fmtP }, { key: 'note', label: 'note', wrap: true },
  ];
  const table = dataTable({ title: `Tests, ${model} model: each on the unit it states`, name: `tests-${model}`, columns: tcols, rows: trows, empty: 'No test: fewer than two groups.' }).el;
  const units = new Set(trows.map((r) => r.unit_key));
  const said = [];
  if (units.has('subjects')) said.push('per-subject means: one value per runner and group, so n is the number of runners');
  if (units.has('strikes')) said.push('strikes: strikes of one runner are not independent, so their p is optimistic');
  const note = trows.length
    ? `Each test states its unit and n per group. Tests on ${said.join('; on ')}. ${unit === 'auto' ? '“auto” uses per-subject means for a test when each of its groups has 2 or more runners, else strikes.' : ''}`
    : ' ';
  return { table, note };
}

/** The strikes left out: the indicators use the SI; the force indices do not. */
function leftOutText(results, first) {
  const tc = results.find((x) => x.key === 'Tc' && x.r), fi = results.find((x) => x.key === 'F_imp' && x.r);
  const base = tc || first;
  let line = base ? leftOutLine(base.r.left_out) : ' ';
  if (tc && fi && (fi.r.left_out.incomplete !== tc.r.left_out.incomplete)) {
    line += ` The force indices (F_imp, loading rate) do not use the strike index: ${fi.r.left_out.incomplete} left out there${fi.r.left_out.incomplete ? ` (${reasonsText(fi.r.left_out.reasons)})` : ''}.`;
  }
  return line;
}

/** Tc against F_imp: dots from the strikes, line and r from the server. */
async function drawScatter(scatter, { filter, group_by, model }) {
  try {
    const [corr, listed, trials] = await Promise.all([
      api.analysisCorrelation({ filter, model, x: 'F_imp', y: 'Tc' }),
      api.listStrikes(listFilter(filter)),
      group_by === 'footwear' || group_by === 'tag' ? trialInfo() : null,
    ]);
    const strikes = analysedStrikes(listed, filter, { si: true }).filter((s) => upperBodyPass(s, model, filter));
    const pts = strikes.map((s) => ({ x: valueOf(s, 'F_imp', model), y: valueOf(s, 'Tc', model), group: groupKey(s, group_by, trials), label: `strike ${s.id}`, estimated: s.indicators?.[model]?.upper_body === 'estimated' }))
      .filter((p) => Number.isFinite(p.x) && Number.isFinite(p.y));
    const sty = groupStyles([...new Set(pts.map((p) => p.group))]);
    scatter.update((w, ht) => scatterPlot({ width: w, height: ht, points: pts, xlabel: 'F_imp (BW) →', ylabel: '↑ Tc (J)', styles: sty, fit: corr }),
      `n = ${corr.n} strikes${corr.n_estimated ? ` (${corr.n_estimated} hollow: upper body estimated)` : ''}; Pearson r = ${fmt(corr.r, 4)} (p = ${fmtP(corr.p)}, strikes taken as independent); Tc = ${fmt(corr.intercept, 4)} + ${fmt(corr.slope, 4)} F_imp`);
  } catch (e) {
    scatter.message(e.status === 422 ? 'too few strikes with both F_imp and Tc' : e.message);
  }
}

/** Every box indicator's groups analysis, with the pair a, b when given;
 *  a pair the filter no longer has: the default pair. */
async function askGroups({ filter, group_by, model, unit }, a, b) {
  const ask = (ab) => Promise.all(BOX_INDICATORS.map((x) => api.analysisGroups({ filter, group_by, model, indicator: x.key, unit, ...ab })
    .then((r) => ({ key: x.key, r })).catch((e) => ({ key: x.key, e }))));
  const results = await ask(a && b ? { a, b } : {});
  if (a && b && results.some((x) => x.e && x.e.status === 422 && (x.e.field === 'a' || x.e.field === 'b'))) return ask({});
  return results;
}

export async function render(main) {
  main.replaceChildren(h('h1', 'Statistics'));
  const status = h('p.muted#stats-status', { 'aria-live': 'polite' }, ' ');
  const unitSel = h('select', { name: 'unit', title: 'the unit of the tests' }, [['auto', 'auto (means if 2+ runners)'], ['subjects', 'per-subject means'], ['strikes', 'strikes']].map(([v, l]) => h('option', { value: v }, l)));
  // the t-test's two groups, filled from the groups of the last answer
  // (RFS and FFS until the first answer, and a fixed width: the bar keeps its size)
  const [first, last] = extremePatterns();
  const selA = h('select#stats-a', { name: 'a', 'aria-label': 't-test: first group', style: 'width: 7em' }, h('option', { value: first }, first));
  const selB = h('select#stats-b', { name: 'b', 'aria-label': 't-test: second group', style: 'width: 7em' }, h('option', { value: last }, last));
  const pair = h('span.pair', selA, ' vs ', selB);
  const bar = filterBar(load, { groupBy: true, model: true, extra: [['tests on', unitSel], ['t-test', pair], upperBodySelect()] });
  // two lines reserved, so that the text arriving does not move the page
  const testsNote = h('p.muted#stats-tests', { style: 'min-height: 2.8em' }, ' ');
  const leftOut = h('p#stats-leftout', ' ');
  const boxes = BOX_INDICATORS.map((b) => ({ ...b, c: chart({ title: `${IND[b.key].label} per group (${b.fig})`, size: 'short', name: `box-${b.key}` }) }));
  const tableBox = h('div#stats-table'), testsBox = h('div#stats-tests-table');
  const scatter = chart({ title: 'Tc against F_imp (fig. 7)', name: 'scatter-Tc-F_imp' });
  // the tests table (one row per test) below the box plots, whose captions
  // give each p with its unit too
  main.append(bar.el, status, leftOut, testsNote, tableBox, h('div.grid3#boxes', boxes.map((b) => b.c.el)), h('h2', 'Tests'), testsBox, h('h2', 'Correlation'), scatter.el);

  function fillPair(keys, t) {
    for (const [sel, want] of [[selA, t ? t.a : keys[0]], [selB, t ? t.b : keys[1]]]) {
      sel.replaceChildren(...keys.map((k) => h('option', { value: k }, k)));
      sel.value = keys.includes(want) ? want : '';
    }
    selA.disabled = selB.disabled = keys.length < 2;
  }

  let lastGroupBy = null;
  async function load(opts) {
    const { filter, group_by = 'pattern', model = VARIANTS[0], unit = 'auto' } = opts;
    let { a, b } = opts;
    if (group_by !== lastGroupBy || a === b) a = b = undefined; // new groups: the default pair
    lastGroupBy = group_by;
    status.textContent = 'computing…';
    const results = await askGroups({ filter, group_by, model, unit }, a, b);
    const keys = [...new Set(results.flatMap((x) => (x.r ? x.r.groups.map((g) => g.key) : [])))].sort(byGroupOrder);
    const first = results.find((x) => x.r && x.r.ttest) || results.find((x) => x.r);
    fillPair(keys, first && first.r.ttest);
    drawBoxes(boxes, results, groupStyles(keys));
    tableBox.replaceChildren(meanTable(results, keys, model));
    const tests = testsTable(results, model, unit);
    testsBox.replaceChildren(tests.table);
    testsNote.textContent = tests.note;
    leftOut.textContent = leftOutText(results, first);
    await drawScatter(scatter, { filter, group_by, model });
    status.textContent = `${keys.length} groups by ${group_by}`;
  }
  load(bar.value());
}
