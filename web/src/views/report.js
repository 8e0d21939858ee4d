// views/report.js: the per-subject report (#/report?subject=ID, or one
// session: &trial=ID), laid out to print to PDF from the browser (Print /
// Save as PDF; the print style sheet hides the navigation and the buttons).
// It holds the subject, its trials with their files (SHA-256), the strikes
// table, the paper's figures for that subject (indicators against SI, box
// plots per pattern, Tc against F_imp; the same chart code as the pages),
// and the parameters and versions of every trial's last analysis.
// Statistics of one subject are over its strikes (stated on each figure).
import * as api from '../api.js';
import { h, fmt, fmtP } from '../dom.js';
import { chart } from '../charts/chart.js';
import { siCurvePlot } from '../charts/sicurve.js';
import { boxPlot } from '../charts/box.js';
import { scatterPlot } from '../charts/scatter.js';
import { groupStyles } from '../charts/palette.js';
import { dataTable } from '../table.js';
import { setPageTime } from '../export.js';
import { IND, scaleOf, valueOf, byGroupOrder, isComplete } from './common.js';
import { VARIANTS } from '../model.js';
import { strikeColumns, fitColumn } from './reportcols.js';

// the processing record's names in words (the closed lists of core/include/strikelab/pipeline.h, runner.h)
const AXES = { x: 'X', y: 'Y', z: 'Z' };
const CODES = {
  vertical_axis: (v) => AXES[v] ?? v,
  progression_axis: (v) => AXES[v] ?? v,
  progression_sign: (v) => (v > 0 ? 'forward along +' : v < 0 ? 'forward along −' : v),
  velocity_method: (v) => ({ prewindow: 'pre-contact window (Butterworth)', polyfit: 'quadratic fit before onset', naive: 'whole-trial filter (comparison only)' })[v] ?? v,
  si_method: (v) => ({ extrapolate: 'centre of pressure extrapolated to onset', median: 'median of the first 5 ms', first: 'first sample', 'theil-sen': 'Theil-Sen line to onset' })[v] ?? v,
  kinematic_si: (v) => ({ never: 'never from the foot angle', auto: 'from the foot angle when nothing is stated', prefer: 'from the foot angle, preferred' })[v] ?? v,
  runner_model: (v) => ({ auto: 'the runner\'s own where measured (auto)', table4: 'the given table (Table 4)', measured: 'the runner\'s own whenever measured' })[v] ?? v,
};
const inWords = (k, v) => (typeof v === 'boolean' ? (v ? 'yes' : 'no') : CODES[k] && v !== null && v !== undefined ? `${CODES[k](v)}` : v);

/** The variant most of the complete strikes have indicators for, the fullest first. */
function bestModel(strikes) {
  const n = (v) => strikes.filter((s) => s.indicators && s.indicators[v] && Number.isFinite(s.indicators[v].Tc)).length;
  return VARIANTS.find((v) => strikes.length && n(v) >= strikes.length / 2) || VARIANTS[0];
}
import { sweepGroups } from './sweepdata.js';
import { SI_FIGS } from './si.js';

const BOXES = ['F_imp', 'loading_rate', 'Tc', 'm_eff', 'mu_c'];

// the report's top: print button, model choice, title and where it was made
function reportHead(main, { subject, health, sid, tid, model }) {
  const title = `${tid ? 'Session report' : 'Subject report'}: ${subject.code}${subject.name ? ' · ' + subject.name : ''}`;
  document.title = `strikelab · report ${subject.code}`;
  const when = new Date().toISOString().replace('T', ' ').slice(0, 16) + ' UTC';
  main.replaceChildren(
    h('div.report-actions', h('button.primary#report-print', { type: 'button', on: { click: () => window.print() } }, 'Print / save as PDF'),
      ' ', h('label', { for: 'report-model' }, 'model '),
      h('select#report-model', { on: { change: (e) => { location.hash = `#/report?subject=${sid}${tid ? `&trial=${tid}` : ''}&model=${e.target.value}`; } } },
        VARIANTS.map((v) => h('option', { value: v, selected: v === model }, v))),
      ' ', h('a', { href: `#/subjects/${sid}` }, 'back to the subject')),
    h('h1#report-title', title),
    h('p.muted', `made ${when} by strikelab ${health && health.version ? health.version : ''} from ${location.origin}`),
  );
}

const sec = (name, ...kids) => h('section.report-section', h('h2', name), ...kids);
const kv = (pairs) => h('dl.kv', pairs.flatMap(([k, v]) => [h('dt', k), h('dd', v === null || v === undefined || v === '' ? '–' : String(v))]));

// the subject
function subjectSection(subject, anthro, details) {
  return sec('Subject', kv([
    ['code', subject.code], ['name', subject.name], ['sex', subject.sex], ['birth year', subject.birth_year],
    ['mass (kg)', subject.mass], ['height (m)', subject.height], ['anthropometrics', anthro ? anthro.source : ''],
    ['body mass the analyses used (kg)', massUsed(details)],
    ['the table\'s segment masses (kg)', anthro && anthro.body_mass ? `${fmt(anthro.body_mass, 4)} (${anthro.source === 'default' ? 'Table 4, not this runner' : anthro.source})` : ''], ['notes', subject.notes],
  ]));
}

// trials and files
function trialsSection(subject, details, tid) {
  const trialRows = details.map((t) => ({ ...t, files_text: (t.files || []).map((f) => `${f.name} (${f.size} B, SHA-256 ${f.sha256.slice(0, 12)}…)`).join('; ') }));
  return sec(tid ? 'Trial' : 'Trials', dataTable({
    title: 'Trials', showTitle: false, name: `report-${subject.code}-trials`, rows: trialRows, empty: 'No running trials.', columns: [
      // exported under the trial's JSON names (GET /trials/{id}), lists joined by |
      { key: 'id', label: 'trial', csvLabel: 'id' }, { key: 'condition', label: 'condition' }, { key: 'belt_speed', label: 'belt (m/s)', csvLabel: 'belt_speed', num: true },
      { key: 'footwear', label: 'footwear' }, { key: 'tags', label: 'tags', fmt: (v) => (v || []).join(', '), csv: (t) => (t.tags || []).join('|') }, { key: 'status', label: 'status' },
      { key: 'strikes', label: 'strikes', num: true, fmt: (v) => v ?? 0 },
      fitColumn,
      { key: 'mass_used', label: 'body mass used (kg)', cell: (t) => massText(t), csvLabel: 'body_mass.value', csv: (t) => (t.body_mass ? t.body_mass.value : '') },
      { key: 'created', label: 'created', fmt: (v) => (v ? String(v).replace('T', ' ').slice(0, 16) : '') },
      { key: 'files_text', label: 'files', wrap: true, csvLabel: 'files', csv: (t) => (t.files || []).map((f) => `${f.name} ${f.sha256}`).join('|') },
    ],
  }).el);
}

// strikes, their times in the trial page's time base: the file's own time
// (each trial's first frame, quality.file_time0), or from 0 with ?t0=1
function strikesSection(subject, details, all, strikes, model, params) {
  const zero = params.t0 === '1';
  const t0Of = new Map(details.map((t) => [t.id, Number.isFinite(t.quality && t.quality.file_time0) ? t.quality.file_time0 : 0]));
  for (const s of all) s.onset_shown = s.onset + (zero ? 0 : t0Of.get(s.trial_id) || 0);
  const firsts = details.filter((t) => t0Of.get(t.id)).map((t) => `trial ${t.id} at ${fmt(t0Of.get(t.id), 4)} s`);
  const timeText = zero ? `seconds from 0 at each trial's first frame${firsts.length ? ` (the file's own time is more: ${firsts.join(', ')})` : ''}`
    : firsts.length ? `seconds in the file's own time (first frame: ${firsts.join(', ')}${firsts.length < details.length ? '; the others at 0 s' : ''})` : 'seconds from each trial\'s first frame (the files\' own time starts at 0 too)';
  // the CSV's onset is the API's (from each trial's first frame), whatever the page shows
  setPageTime(`the table: ${timeText}; the CSV's onset column: seconds from each trial's first frame, as the API gives it`);
  const left = all.length - strikes.length;
  const nimp = all.filter((s) => s.status === 'implausible' && !s.accepted).length;
  return sec('Strikes', h('p#report-time-base', `Times are ${timeText}.`), h('p.muted', `${all.length} strikes; ${strikes.length} complete (status ok, known foot, a pattern) enter the figures${left ? `, ${left} do not` : ''}${nimp ? ` (${nimp} implausible: failed a plausibility gate and not accepted)` : ''}.`),
    dataTable({
      title: 'Strikes', showTitle: false, name: `report-${subject.code}-strikes`, rows: all, empty: 'No strikes.', rowAttrs: (s) => ({ dataset: { strike: s.id } }),
      // shown in the page's time base, exported under the API's names and its time (views/reportcols.js)
      columns: strikeColumns(model, zero || !firsts.length ? 'onset (s)' : 'onset (s, file time)'),
    }).el);
}

// figures: indicators against SI, box plots per pattern, Tc against F_imp; returns the section and the charts' jobs
function figuresSection(subject, strikes, filter, model, estimated) {
  const figs = h('div.grid2#report-figures');
  const el = sec('Figures', h('p.muted#report-model-note', `Model ${model}${estimated ? ' (its upper body estimated from a running posture prior: no trunk, head or arm markers)' : ''}; ${subject.code}'s complete strikes grouped by pattern. One subject: every summary and test is over strikes, which are not independent.`), figs);
  const styles = groupStyles([...new Set(strikes.map((s) => s.pattern))].sort(byGroupOrder));
  const siCharts = SI_FIGS.map((f) => ({ ...f, c: chart({ title: `${IND[f.key].label} against SI (${f.fig})`, name: `report-${subject.code}-si-${f.key}` }) }));
  const boxCharts = BOXES.map((k) => ({ key: k, c: chart({ title: `${IND[k].label} per pattern`, size: 'short', name: `report-${subject.code}-box-${k}` }) }));
  const scatter = chart({ title: 'Tc against F_imp (fig. 7)', name: `report-${subject.code}-scatter` });
  figs.append(...siCharts.map((c) => c.c.el), ...boxCharts.map((c) => c.c.el), scatter.el);
  const jobs = [];
  jobs.push(sweepGroups({ filter, group_by: 'pattern', model, keys: SI_FIGS.map((f) => f.key) }).then((data) => {
    for (const f of siCharts) {
      if (!data.groups.some((g) => g.n > 0)) { f.c.message('no strikes with a pre-impact state'); continue; }
      const k = f.key, sc = scaleOf(k);
      const series = data.groups.map((g) => ({ key: g.key, n: g.n, color: (styles[g.key] || {}).color, dash: (styles[g.key] || {}).dash, si: data.si, mean: g.mean[k].map((v) => v * sc), sd: g.sd[k] ? g.sd[k].map((v) => v * sc) : null }));
      f.c.update((w, ht) => siCurvePlot({ width: w, height: ht, series, ylabel: '↑ ' + IND[k].axis, floor: 0 }),
        `${data.groups.map((g) => `${g.key} n=${g.n} strikes`).join(', ')}; band = mean ± 2 SD`);
    }
  }).catch((e) => { for (const f of siCharts) f.c.message(e.message); }));
  for (const b of boxCharts) {
    jobs.push(api.analysisGroups({ filter, group_by: 'pattern', model, indicator: b.key, unit: 'strikes' }).then((r) => {
      const sc = scaleOf(b.key);
      const m = (v) => (v === null || v === undefined ? NaN : v * sc);
      const groups = r.groups.slice().sort((x, y) => byGroupOrder(x.key, y.key)).map((g) => ({ key: g.key, n: g.summary.n, min: m(g.summary.min), q1: m(g.summary.q1), median: m(g.summary.median), q3: m(g.summary.q3), max: m(g.summary.max) }));
      const t = r.ttest;
      b.c.update((w, ht) => boxPlot({ width: w, height: ht, groups, ylabel: '↑ ' + IND[b.key].axis, styles }),
        t && t.welch ? `strikes; Welch t-test ${t.a} vs ${t.b} on strikes (n = ${t.n_a} vs ${t.n_b}): p = ${fmtP(t.welch.p)}` : 'strikes; no test (needs two patterns)');
    }).catch((e) => b.c.message(e.status === 422 ? 'too few strikes' : e.message)));
  }
  const pts = strikes.map((s) => ({ x: valueOf(s, 'F_imp'), y: valueOf(s, 'Tc', model), group: s.pattern, label: `strike ${s.id}` })).filter((p) => Number.isFinite(p.x) && Number.isFinite(p.y));
  jobs.push(api.analysisCorrelation({ filter, model, x: 'F_imp', y: 'Tc' }).then((corr) => {
    scatter.update((w, ht) => scatterPlot({ width: w, height: ht, points: pts, xlabel: 'F_imp (BW) →', ylabel: '↑ Tc (J)', styles, fit: corr }),
      `n = ${corr.n} strikes; Pearson r = ${fmt(corr.r, 4)} (p = ${fmtP(corr.p)})`);
  }).catch((e) => scatter.message(e.status === 422 ? 'too few strikes with both F_imp and Tc' : e.message)));
  return { el, jobs };
}

// parameters and versions: one row per parameter, one column per trial
function paramsSection(subject, details, health) {
  const byKey = new Map();
  const put = (k, t, v) => { if (!byKey.has(k)) byKey.set(k, { key: k }); byKey.get(k)['t' + t] = v; };
  for (const t of details) {
    const p = t.processing;
    if (!p) { put('(not analysed)', t.id, 'yes'); continue; }
    put('core_version', t.id, p.core_version);
    put('pipeline_version', t.id, p.pipeline_version);
    put('analysed', t.id, p.analysed || p.created || '');
    for (const [k, v] of Object.entries(p.params || {})) {
      if (k === 'core_version' || k === 'pipeline_version') continue;
      put(k, t.id, v !== null && typeof v === 'object' ? JSON.stringify(v) : String(inWords(k, v)));
    }
  }
  const pcols = [{ key: 'key', label: 'parameter' }, ...details.map((t) => ({ key: 't' + t.id, label: `trial ${t.id}`, wrap: true }))];
  return sec('Parameters and versions', kv([
    ['strikelab', health ? health.version : ''], ['pipeline', health && health.pipeline_version], ['database schema', health && health.schema_version],
  ]), h('p.muted', 'Each trial\'s processing record: the versions and every parameter of its last analysis, and its inputs with their SHA-256.'),
    dataTable({ title: 'Processing records', name: `report-${subject.code}-params`, rows: [...byKey.values()], columns: pcols, showTitle: false }).el);
}

export async function render(main, params) {
  const sid = +(params.subject || params.id);
  const tid = params.trial ? +params.trial : null;
  main.replaceChildren(h('h1', 'Report'));
  if (!sid) {
    const subjects = await api.listSubjects();
    main.append(h('p', 'Choose a subject:'), h('ul', subjects.map((s) => h('li', h('a', { href: `#/report?subject=${s.id}` }, s.code + (s.name ? ' · ' + s.name : ''))))));
    return;
  }
  const [subject, anthro, health, trials] = await Promise.all([
    api.getSubject(sid), api.getAnthropometrics(sid).catch(() => null), api.health().catch(() => null),
    api.listTrials({ subject_id: sid, sort: 'id', order: 'asc' }),
  ]);
  const chosen = trials.filter((t) => t.kind !== 'static' && (!tid || t.id === tid));
  const details = await Promise.all(chosen.map((t) => api.getTrial(t.id)));
  const filter = tid ? { subject_id: sid, trial_id: tid } : { subject_id: sid };
  const all = await api.listStrikes(filter);
  const strikes = all.filter(isComplete);
  // the model of the figures: the one asked for, else the fullest the data support
  const model = VARIANTS.includes(params.model) ? params.model : bestModel(strikes);
  const estimated = strikes.some((s) => s.indicators && s.indicators[model] && s.indicators[model].upper_body === 'estimated');

  reportHead(main, { subject, health, sid, tid, model });
  main.append(subjectSection(subject, anthro, details), trialsSection(subject, details, tid), strikesSection(subject, details, all, strikes, model, params));
  const figures = figuresSection(subject, strikes, filter, model, estimated);
  main.append(figures.el, paramsSection(subject, details, health));
  await Promise.all(figures.jobs);
  main.querySelector('#report-title').dataset.ready = '1';
}

// the body mass an analysis used, with where it came from
const MASS_SOURCE = { subject: 'the subject record', file: 'the file', grf: 'the force plates', default: 'Table 4 (no mass known)' };
function massText(t) {
  const q = t.quality;
  if (!q || !Number.isFinite(q.body_mass)) return '–';
  return `${fmt(q.body_mass, 4)} (${MASS_SOURCE[q.body_mass_source] || q.body_mass_source || '?'})`;
}
function massUsed(details) {
  const seen = [...new Set(details.map(massText).filter((x) => x !== '–'))];
  return seen.length ? seen.join('; ') : '';
}
