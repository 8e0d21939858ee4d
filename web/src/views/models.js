// views/models.js: Model comparison (paper figs 12-13, table 3). The SI
// sweep of every variant (full, hat, 4seg, 3seg, 2seg) on the same strikes,
// one chart per group with a curve per variant (full solid, partial models
// dashed), n per model (each model over the strikes it can be computed for);
// the table of mu_c per model at the measured SI (mean and SD per group,
// each model over its own strikes, said so); the models compared on the
// same strikes (paired: only strikes where both have a value, the mean
// difference and the paired t-test, from the server); the server's
// per-model summaries (each over its own strikes, said so).
import * as api from '../api.js';
import { h, fmt, fmtP, errorBox } from '../dom.js';
import { chart } from '../charts/chart.js';
import { siCurvePlot } from '../charts/sicurve.js';
import { variantStyles } from '../charts/palette.js';
import { dataTable } from '../table.js';
import { VARIANTS, VARIANT_LABEL, extremePatterns } from '../model.js';
import { mean, sd } from '../stats.js';
import { filterBar, IND, scaleOf, groupKey, byGroupOrder, listFilter, analysedStrikes } from './common.js';
import { sweepGroups } from './sweepdata.js';

// placeholders of the usual four charts (computing…) keep the page from jumping
function chartPlaceholders(grid, keys) {
  grid.replaceChildren(...keys.flatMap((k) => extremePatterns().map((gk) => {
    const c = chart({ title: `${IND[k].label} against SI per model: ${gk}`, name: `models-placeholder-${k}-${gk}` });
    c.message('computing…');
    return c.el;
  })));
}

// the sweep of every variant on the same strikes: {variant: sweep}
async function sweepPerVariant(filter, keys) {
  const per = {};
  const results = await Promise.all(VARIANTS.map((v) => sweepGroups({ filter, group_by: 'pattern', model: v, keys }).then((r) => [v, r])));
  for (const [v, r] of results) per[v] = r;
  return per;
}

// figs 12-13: one chart per indicator and group, a curve per variant (full solid, partial dashed), n per model
function drawCharts(grid, keys, groupKeys, per) {
  grid.replaceChildren();
  const vstyle = variantStyles(VARIANTS);
  for (const k of keys) {
    const fig = k === 'Tc' ? 'fig. 12' : k === 'm_eff' ? 'fig. 13' : '';
    for (const gk of groupKeys) {
      const c = chart({ title: `${IND[k].label} against SI per model: ${gk}${fig ? ' (' + fig + ')' : ''}`, name: `models-${k}-${gk}` });
      grid.append(c.el);
      const series = VARIANTS.map((v) => {
        const g = per[v].groups.find((x) => x.key === gk);
        return g && {
          key: v, n: null, color: vstyle[v].color, dash: vstyle[v].dash, width: v === VARIANTS[0] ? 2.6 : 1.6,
          si: per[v].si, mean: g.mean[k].map((x) => x * scaleOf(k)), sd: null,
        };
      }).filter(Boolean);
      const ns = VARIANTS.map((v) => (per[v].groups.find((x) => x.key === gk) || {}).n ?? 0);
      const same = ns.every((x) => x === ns[0]);
      const nText = same ? `n=${ns[0]} strikes for every model` : `n per model: ${VARIANTS.map((v, i) => `${v} ${ns[i]}`).join(', ')} strikes (each model over the strikes it can be computed for: not the same strikes)`;
      c.update((w, ht) => siCurvePlot({ width: w, height: ht, series, ylabel: '↑ ' + IND[k].axis, band: false, ranges: [gk].filter((x) => extremePatterns().includes(x)) }),
        `${gk}: ${nText}; mean curves; ${VARIANTS[0]} model solid, partial models dashed`);
    }
  }
}

// table 3: mu_c per model at the measured SI, from the strikes' stored indicators
async function table3Card(filter, groupKeys) {
  const strikes = analysedStrikes(await api.listStrikes(listFilter(filter)), filter, { si: true });
  const rows = VARIANTS.map((v) => {
    const r = { model: v, label: VARIANT_LABEL[v] };
    for (const gk of groupKeys) {
      const vals = strikes.filter((s) => groupKey(s, 'pattern') === gk).map((s) => s.indicators && s.indicators[v] && s.indicators[v].mu_c).filter(Number.isFinite);
      r[gk + '_mean'] = mean(vals); r[gk + '_sd'] = sd(vals); r[gk + '_n'] = vals.length;
    }
    return r;
  });
  const cols = [{ key: 'label', label: 'model' }];
  for (const gk of groupKeys.filter((k) => rows.some((r) => r[k + '_n'] > 0))) cols.push({ key: gk + '_mean', label: `${gk} μ_c mean`, num: true }, { key: gk + '_sd', label: `${gk} SD`, num: true }, { key: gk + '_n', label: 'n', num: true, fmt: (x) => x });
  const nsets = groupKeys.map((gk) => new Set(rows.map((r) => r[gk + '_n'])).size);
  const how = nsets.every((x) => x <= 1) ? 'the same number of strikes for every model' : 'each model over the strikes it has μ_c for (n per model; not paired: see the comparison on the same strikes below)';
  return h('section.card', dataTable({ title: `μ_c per model at the measured SI (table 3): ${how}`, name: 'table3-mu_c', columns: cols, rows }).el);
}

// each model against the reference on the same strikes (paired, from the server's GET /analysis/models)
function pairedCard(m) {
  const QL = { Tc: ['Tc (J)', 1], xi: ['ξ (%)', 100], chi: ['χ (%)', 100], m_eff: ['m_eff (kg)', 1] };
  const prow = (m.comparisons || []).map((x) => ({
    model: x.model, reference: x.reference, quantity: QL[x.quantity][0], n: x.n,
    model_mean: x.model_summary.mean == null ? null : x.model_summary.mean * QL[x.quantity][1],
    reference_mean: x.reference_summary.mean == null ? null : x.reference_summary.mean * QL[x.quantity][1],
    diff_mean: x.difference.mean == null ? null : x.difference.mean * QL[x.quantity][1],
    diff_sd: x.difference.sd == null ? null : x.difference.sd * QL[x.quantity][1],
    p: x.paired ? x.paired.p : null, t: x.paired ? x.paired.t : null, note: x.note,
  }));
  return h('section.card', dataTable({
    title: `Each model against ${m.reference} on the same strikes (paired: only strikes where both have the value; model − ${m.reference}, paired t-test)`,
    name: 'models-paired', rows: prow, empty: 'No other model to compare.', columns: [
      { key: 'model', label: 'model' }, { key: 'quantity', label: 'quantity' }, { key: 'n', label: 'strikes (pairs)', num: true, fmt: (v) => v ?? 0 },
      { key: 'model_mean', label: 'model mean', num: true }, { key: 'reference_mean', label: `${m.reference} mean`, num: true },
      { key: 'diff_mean', label: 'mean difference', num: true }, { key: 'diff_sd', label: 'SD of differences', num: true },
      { key: 't', label: 't (paired)', num: true }, { key: 'p', label: 'p (paired)', num: true, fmt: fmtP }, { key: 'note', label: 'note', wrap: true },
    ],
  }).el);
}

// the server's per-model summaries, each model over its own strikes (not paired)
function summaryCard(m) {
  const rows = (m.models || []).map((x) => {
    const r = { model: x.model };
    for (const k of ['Tc', 'xi', 'chi', 'm_eff']) { r[k] = x[k] ? x[k].mean : null; r[k + '_sd'] = x[k] ? x[k].sd : null; }
    r.n = x.Tc ? x.Tc.n : 0;
    return r;
  });
  // no strikes with this model's indicators: "–", never "0 ± 0"
  const num = (v) => v !== null && v !== undefined && Number.isFinite(+v);
  const cell = (k, sc = 1) => (r) => h('span', !num(r[k]) ? '–' : num(r[k + '_sd']) ? `${fmt(r[k] * sc, 4)} ± ${fmt(r[k + '_sd'] * sc, 3)}` : fmt(r[k] * sc, 4));
  return h('section.card', dataTable({
    title: `All strikes per model, each model over the strikes it has values for (not paired; n per model, at most ${m.n})`, name: 'models-summary', rows, columns: [
      { key: 'model', label: 'model' }, { key: 'n', label: 'n', num: true, fmt: (v) => v ?? 0 },
      { key: 'Tc', label: 'Tc (J)', num: true, cell: cell('Tc') }, { key: 'Tc_sd', label: 'Tc SD', csvLabel: 'Tc_sd', num: true, cell: () => h('span') },
      { key: 'xi', label: 'ξ (%)', num: true, cell: cell('xi', 100) }, { key: 'm_eff', label: 'm_eff (kg)', num: true, cell: cell('m_eff') },
      { key: 'chi', label: 'χ (%)', num: true, cell: cell('chi', 100) },
    ].filter((c) => c.key !== 'Tc_sd'),
  }).el);
}
export async function render(main) {
  main.replaceChildren(h('h1', 'Model comparison'));
  const status = h('p.muted#models-status', { 'aria-live': 'polite' }, ' ');
  const indSel = h('select', { name: 'indicator' }, ['Tc', 'm_eff', 'mu_c', 'Tc_tilde', 'xi'].map((k) => h('option', { value: k }, IND[k].axis)));
  const refSel = h('select', { name: 'reference', title: 'the model the others are compared with, strike by strike' }, VARIANTS.map((v) => h('option', { value: v }, v)));
  const bar = filterBar(load, { groupBy: false, extra: [['second indicator', indSel], ['compared with', refSel]] });
  indSel.value = 'm_eff';
  const grid = h('div.grid2#models-charts');
  const table3 = h('div'), paired = h('div#models-paired'), summary = h('div');
  main.append(bar.el, status, grid, table3, paired, summary);

  async function load({ filter, indicator = 'm_eff', reference = VARIANTS[0] }) {
    const keys = ['Tc', indicator].filter((k, i, a) => a.indexOf(k) === i);
    status.textContent = 'computing the sweep of each variant…';
    chartPlaceholders(grid, keys);
    let per;
    try { per = await sweepPerVariant(filter, keys); } catch (e) { status.replaceChildren(errorBox(e, 'sweep')); return; }
    const groupKeys = [...new Set(Object.values(per).flatMap((r) => r.groups.map((g) => g.key)))].sort(byGroupOrder);
    drawCharts(grid, keys, groupKeys, per);
    status.textContent = `${groupKeys.length} groups · ${VARIANTS.length} models · source: ${per[VARIANTS[0]].source}`;
    try { table3.replaceChildren(await table3Card(filter, groupKeys)); } catch (e) { table3.replaceChildren(errorBox(e, 'table 3')); }
    let m = null;
    try {
      m = await api.analysisModels({ filter, reference });
      paired.replaceChildren(pairedCard(m));
    } catch (e) { paired.replaceChildren(errorBox(e, 'paired comparison')); }
    try {
      if (!m) m = await api.analysisModels({ filter });
      summary.replaceChildren(summaryCard(m));
    } catch (e) { summary.replaceChildren(errorBox(e, 'models analysis')); }
  }
  load(bar.value());
}
