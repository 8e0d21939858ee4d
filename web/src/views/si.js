// views/si.js: the Strike-index page (paper figs 8-11): Tc, m_eff, mu_c
// and Tc_tilde against SI; per group the mean and a band of 2 SD; the valid
// SI range of each pattern shaded; the combined curve that uses each
// pattern only inside its range (when grouped by pattern). filter.upper_body
// (any by default): the legend and caption count the strikes whose upper
// body is estimated.
import { h, errorBox } from '../dom.js';
import { chart } from '../charts/chart.js';
import { siCurvePlot } from '../charts/sicurve.js';
import { groupStyles } from '../charts/palette.js';
import { combinedCurve } from '../stats.js';
import { PATTERN_RANGES, extremePatterns } from '../model.js';
import { dataTable } from '../table.js';
import * as api from '../api.js';
import { VARIANTS } from '../model.js';
import { filterBar, IND, scaleOf, listFilter, analysedStrikes, upperBodySelect } from './common.js';
import { sweepGroups } from './sweepdata.js';

export const SI_FIGS = [
  { key: 'Tc', fig: 'fig. 8' }, { key: 'm_eff', fig: 'fig. 9' }, { key: 'mu_c', fig: 'fig. 10' }, { key: 'Tc_tilde', fig: 'fig. 11' },
];

/** Each figure's curves: per group the mean and a band of 2 SD; grouped by
 *  pattern, the combined curve that uses each pattern inside its range. */
function drawCurves(charts, data, group_by, model) {
  const styles = groupStyles(data.groups.map((g) => g.key));
  const byPattern = group_by === 'pattern';
  const ends = extremePatterns();
  const rangeGroups = data.groups.filter((g) => PATTERN_RANGES[g.key] && ends.includes(g.key));
  for (const f of charts) {
    const k = f.key, sc = scaleOf(k);
    const series = data.groups.map((g) => ({
      key: g.key, n: g.n, n_est: g.n_est, color: styles[g.key].color, dash: styles[g.key].dash,
      si: data.si, mean: g.mean[k].map((v) => v * sc), sd: g.sd[k] ? g.sd[k].map((v) => v * sc) : null,
    }));
    const comb = byPattern && rangeGroups.length ? combinedCurve(rangeGroups.map((g) => ({ key: g.key, si: data.si, mean: { [k]: g.mean[k].map((v) => v * sc) } })), k, PATTERN_RANGES) : null;
    f.c.update((w, ht) => siCurvePlot({
      width: w, height: ht, series, combined: comb, ylabel: '↑ ' + IND[k].axis, floor: 0,
      rangeColor: Object.fromEntries(ends.map((p) => [p, (styles[p] || groupStyles([p])[p]).color])),
    }), `${model} model; ${data.groups.map((g) => `${g.key} n=${g.n}${g.n_est ? ` (${g.n_est} with the upper body estimated, not measured)` : ''}`).join(', ')}; band = mean ± 2 SD, cut at 0 (none of these can be negative); step ${data.si.length > 1 ? (data.si[1] - data.si[0]).toFixed(2) : '–'}`);
  }
}

/** The curves as a table (CSV export of the figure data), folded. */
function sweepTable(data, model) {
  const rows = [];
  data.si.forEach((x, i) => {
    for (const g of data.groups) {
      const r = { si: x, group: g.key, n: g.n };
      for (const f of SI_FIGS) { r[f.key + '_mean'] = g.mean[f.key][i]; r[f.key + '_sd'] = g.sd[f.key] ? g.sd[f.key][i] : null; }
      rows.push(r);
    }
  });
  const cols = [{ key: 'si', label: 'SI', num: true }, { key: 'group', label: 'group' }, { key: 'n', label: 'n', num: true, fmt: (v) => v }];
  for (const f of SI_FIGS) cols.push({ key: f.key + '_mean', label: `${f.key} mean (${IND[f.key].unit})`, num: true }, { key: f.key + '_sd', label: `${f.key} SD`, num: true });
  const t = dataTable({ title: 'Sweep data (SI units; xi, chi as fractions)', name: `si-sweep-${model}`, columns: cols, rows });
  return h('details', h('summary', 'Sweep data table'), t.el);
}

export async function render(main) {
  main.replaceChildren(h('h1', 'Indicators against the strike index'));
  const status = h('p.muted#si-status', { 'aria-live': 'polite' }, ' ');
  const charts = SI_FIGS.map((f) => ({ ...f, c: chart({ title: `${IND[f.key].label} against SI (${f.fig})`, name: `si-${f.key}` }) }));
  const tableBox = h('div');
  const bar = filterBar(load, { groupBy: true, model: true, extra: [upperBodySelect()] });
  main.append(bar.el, status, h('div.grid2', charts.map((c) => c.c.el)), tableBox);
  async function load({ filter, group_by = 'pattern', model = VARIANTS[0] }) {
    status.textContent = 'computing sweeps…';
    for (const c of charts) c.c.message('computing…');
    let data;
    try {
      data = await sweepGroups({ filter, group_by, model, keys: SI_FIGS.map((f) => f.key) });
    } catch (e) {
      status.replaceChildren(errorBox(e, 'sweep'));
      for (const c of charts) c.c.message(e.status === 422 ? 'too few strikes for this filter' : e.message);
      return;
    }
    if (!data.groups.some((g) => g.n > 0)) { await noIndicators(filter, model, data.skipped); return; }
    drawCurves(charts, data, group_by, model);
    status.textContent = `${data.groups.reduce((a, g) => a + g.n, 0)} strikes in ${data.groups.length} groups · source: ${data.source}`;
    tableBox.replaceChildren(sweepTable(data, model));
  }
  // the filtered strikes have no state this model can use: say so, and offer
  // the variants they do have indicators for
  async function noIndicators(filter, model, skipped) {
    let have = [];
    try {
      const strikes = analysedStrikes(await api.listStrikes(listFilter(filter)), filter, { si: true });
      have = VARIANTS.filter((v) => v !== model && strikes.some((s) => s.indicators && s.indicators[v] && Number.isFinite(s.indicators[v].Tc)));
    } catch { /* offer nothing */ }
    const why = skipped
      ? `None of the ${skipped} filtered strike${skipped === 1 ? '' : 's'} has the points the ${model} model needs, so there are no ${model} curves.`
      : `No strikes match this filter, so there are no ${model} curves.`;
    const modelSel = bar.el.querySelector('select[name=model]');
    const offers = have.map((v) => h('button.secondary', { type: 'button', on: { click: () => { modelSel.value = v; load(bar.value()); } } }, `show the ${v} model`));
    const box = h('div.notice#si-empty', { role: 'status' }, h('p', why), have.length ? h('p', 'The strikes have indicators for: ', ...offers) : h('p', 'No other model variant has indicators for them either.'));
    status.replaceChildren(box);
    for (const c of charts) c.c.message(`no ${model} indicators for these strikes`);
    tableBox.replaceChildren();
  }
  load(bar.value());
}
