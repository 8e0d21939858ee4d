// views/models.js: Model comparison (paper figs 12-13, table 3). The SI
// sweep of every variant (full, hat, 4seg, 3seg, 2seg) on the same strikes,
// one chart per group with a curve per variant (full solid, partial models
// dashed); the table of mu_c per model at the measured SI (mean and SD per
// group); the server's per-model summaries.
import * as api from '../api.js';
import { h, fmt, errorBox } from '../dom.js';
import { chart } from '../charts/chart.js';
import { siCurvePlot } from '../charts/sicurve.js';
import { VARIANT_COLORS, VARIANT_DASH } from '../charts/palette.js';
import { dataTable } from '../table.js';
import { VARIANTS, VARIANT_LABEL } from '../model.js';
import { mean, sd } from '../stats.js';
import { filterBar, IND, scaleOf, groupKey, byGroupOrder, listFilter, analysedStrikes } from './common.js';
import { sweepGroups } from './sweepdata.js';

export async function render(main) {
  main.replaceChildren(h('h1', 'Model comparison'));
  const status = h('p.muted#models-status', { 'aria-live': 'polite' }, ' ');
  const indSel = h('select', { name: 'indicator' }, ['Tc', 'm_eff', 'mu_c', 'Tc_tilde', 'xi'].map((k) => h('option', { value: k }, IND[k].axis)));
  const bar = filterBar(load, { groupBy: false, extra: [['second indicator', indSel]] });
  indSel.value = 'm_eff';
  const grid = h('div.grid2#models-charts');
  const table3 = h('div'), summary = h('div');
  main.append(bar.el, status, grid, table3, summary);

  async function load({ filter, indicator = 'm_eff' }) {
    const keys = ['Tc', indicator].filter((k, i, a) => a.indexOf(k) === i);
    status.textContent = 'computing the sweep of each variant…';
    // placeholders of the usual four charts keep the page from jumping
    grid.replaceChildren(...keys.flatMap((k) => ['RFS', 'FFS'].map((gk) => {
      const c = chart({ title: `${IND[k].label} against SI per model: ${gk}`, name: `models-placeholder-${k}-${gk}` });
      c.message('computing…');
      return c.el;
    })));
    const per = {};
    try {
      const results = await Promise.all(VARIANTS.map((v) => sweepGroups({ filter, group_by: 'pattern', model: v, keys }).then((r) => [v, r])));
      for (const [v, r] of results) per[v] = r;
    } catch (e) {
      status.replaceChildren(errorBox(e, 'sweep'));
      return;
    }
    const groupKeys = [...new Set(Object.values(per).flatMap((r) => r.groups.map((g) => g.key)))].sort(byGroupOrder);
    grid.replaceChildren();
    for (const k of keys) {
      const fig = k === 'Tc' ? 'fig. 12' : k === 'm_eff' ? 'fig. 13' : '';
      for (const gk of groupKeys) {
        const c = chart({ title: `${IND[k].label} against SI per model: ${gk}${fig ? ' (' + fig + ')' : ''}`, name: `models-${k}-${gk}` });
        grid.append(c.el);
        const series = VARIANTS.map((v) => {
          const g = per[v].groups.find((x) => x.key === gk);
          return g && {
            key: v, n: null, color: VARIANT_COLORS[v], dash: VARIANT_DASH[v], width: v === 'full' ? 2.6 : 1.6,
            si: per[v].si, mean: g.mean[k].map((x) => x * scaleOf(k)), sd: null,
          };
        }).filter(Boolean);
        const n = (per.full.groups.find((x) => x.key === gk) || {}).n;
        c.update((w, ht) => siCurvePlot({ width: w, height: ht, series, ylabel: '↑ ' + IND[k].axis, band: false, ranges: [gk].filter((x) => x !== 'MFS') }),
          `${gk}: n=${n ?? 0} strikes; mean curves; full model solid, partial models dashed`);
      }
    }
    status.textContent = `${groupKeys.length} groups · ${VARIANTS.length} models · source: ${per.full.source}`;

    // table 3: mu_c per model at the measured SI, from the strikes' stored indicators
    try {
      const strikes = analysedStrikes(await api.listStrikes(listFilter(filter)), filter);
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
      table3.replaceChildren(h('section.card', dataTable({ title: 'μ_c per model at the measured SI (table 3)', name: 'table3-mu_c', columns: cols, rows }).el));
    } catch (e) { table3.replaceChildren(errorBox(e, 'table 3')); }

    try {
      const m = await api.analysisModels({ filter });
      const rows = (m.models || []).map((x) => {
        const r = { model: x.model };
        for (const k of ['Tc', 'xi', 'chi', 'm_eff']) { r[k] = x[k] ? x[k].mean : null; r[k + '_sd'] = x[k] ? x[k].sd : null; }
        r.n = x.Tc ? x.Tc.n : 0;
        return r;
      });
      // no strikes with this model's indicators: "–", never "0 ± 0"
      const num = (v) => v !== null && v !== undefined && Number.isFinite(+v);
      const cell = (k, sc = 1) => (r) => h('span', !num(r[k]) ? '–' : num(r[k + '_sd']) ? `${fmt(r[k] * sc, 4)} ± ${fmt(r[k + '_sd'] * sc, 3)}` : fmt(r[k] * sc, 4));
      summary.replaceChildren(h('section.card', dataTable({
        title: `All strikes per model (n=${m.n})`, name: 'models-summary', rows, columns: [
          { key: 'model', label: 'model' }, { key: 'n', label: 'n', num: true, fmt: (v) => v ?? 0 },
          { key: 'Tc', label: 'Tc (J)', num: true, cell: cell('Tc') }, { key: 'Tc_sd', label: 'Tc SD', csvLabel: 'Tc_sd', num: true, cell: () => h('span') },
          { key: 'xi', label: 'ξ (%)', num: true, cell: cell('xi', 100) }, { key: 'm_eff', label: 'm_eff (kg)', num: true, cell: cell('m_eff') },
          { key: 'chi', label: 'χ (%)', num: true, cell: cell('chi', 100) },
        ].filter((c) => c.key !== 'Tc_sd'),
      }).el));
    } catch (e) { summary.replaceChildren(errorBox(e, 'models analysis')); }
  }
  load(bar.value());
}
