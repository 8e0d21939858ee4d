// views/trial.js: one trial. The ground reaction force (vertical and
// horizontal, body weights) with each strike's onset, F_imp at t_imp and
// the loading-rate window; the stick figure at each strike's pre-impact
// instant with the contact point Q and v_Q; the quality figures; the
// indicators per model variant; exclude or relabel a strike; correct a
// strike's events on the GRF (click to set onset / toe-off, move its plate,
// delete a false strike, add a missed one: stored as edits, replayed on
// every re-analysis); edit or delete the trial.
import * as api from '../api.js';
import { h, fmt, toast, changedFields, errorBox } from '../dom.js';
import { setPageFilters, setPageTime } from '../export.js';
import { dataTable } from '../table.js';
import { chart } from '../charts/chart.js';
import { grfPlot, grfOverview, brushable } from '../charts/grf.js';
import { stickPlot } from '../charts/stick.js';
import { CONSTANTS, LIMITS, VARIANTS, contactPoint, patternNames } from '../model.js';
import { creditCard, isReal, linkified, siRangeText, siSourceText, siSourceTitle, upperBodyErrorText } from './common.js';
import { fitFigures } from './reportcols.js';

const MAX_STICKS = 12;

/** A settings change's before/after (the trial's strikes before the save
 *  and after its re-analysis), shown once on the page that follows. */
let lastCompare = null;

/** Strike count, status counts and median indicators of a trial's strikes. */
export function strikeSummary(list) {
  const med = (xs) => {
    const v = xs.filter(Number.isFinite).sort((a, b) => a - b);
    return v.length ? (v.length % 2 ? v[(v.length - 1) / 2] : (v[v.length / 2 - 1] + v[v.length / 2]) / 2) : NaN;
  };
  const status = {};
  const gates = {};
  for (const s of list) { const k = s.status || 'ok'; status[k] = (status[k] || 0) + 1; }
  for (const s of list) for (const g of s.gates || []) gates[g] = (gates[g] || 0) + 1;
  const ind = (k) => med(list.map((s) => { const r = s.indicators && (VARIANTS.map((v) => s.indicators[v]).find(Boolean) || Object.values(s.indicators)[0]); return r ? r[k] : NaN; }));
  return { n: list.length, status, gates, si: med(list.map((s) => s.si)), F_imp: med(list.map((s) => s.force && s.force.F_imp)), loading_rate: med(list.map((s) => s.force && s.force.loading_rate)),
    Tc: ind('Tc'), m_eff: ind('m_eff') };
}

function compareCard(c) {
  const rows = [['strikes', (x) => String(x.n)], ['status', (x) => Object.entries(x.status).map(([k, v]) => `${v} ${k.replace(/_/g, ' ')}`).join(', ') || '–'],
    ['plausibility checks failed', (x) => Object.entries(x.gates).map(([k, v]) => `${k.replace(/_/g, ' ')} ${v}`).join(', ') || 'none'],
    ['median SI', (x) => fmt(x.si, 3)], ['median F_imp (BW)', (x) => fmt(x.F_imp, 3)], ['median loading rate (BW/s)', (x) => fmt(x.loading_rate, 3)],
    ['median Tc (J)', (x) => fmt(x.Tc, 3)], ['median m_eff (kg)', (x) => fmt(x.m_eff, 3)]];
  const words = { analyse_walking: 'analyse as running', vertical_axis: 'vertical axis', kin_cutoff_hz: 'markers\' filter cut-off (Hz)', force_cutoff_hz: 'forces\' filter cut-off (Hz)', force_threshold_n: 'contact threshold (N)' };
  const changed = Object.entries(c.changed).map(([k, v]) => `${words[k] || k} ${v === null ? 'back to the default' : v === true ? 'on' : v === false ? 'off' : `set to ${v}`}`).join(', ');
  return h('section.card#settings-compare', h('h2', 'Before and after the new settings'), h('p.muted', `Re-analysed with: ${changed}.`),
    h('table.compare', h('thead', h('tr', h('th', { scope: 'col' }, ''), h('th', { scope: 'col' }, 'before'), h('th', { scope: 'col' }, 'after'))),
      h('tbody', rows.map(([label, f]) => { const a = f(c.before), b = f(c.after); return h('tr', { class: a === b ? null : 'changed' }, h('th', { scope: 'row' }, label), h('td', a), h('td', b)); }))));
}

/** The controls a message's fix names (server/http/messages.c): what the button does. */
const FIXES = {
  analyse_walking: { label: 'Analyse as running…', control: '#te-walking', set: (el) => { el.checked = true; } },
  vertical_axis: { label: 'Choose the vertical axis…', control: '#te-vertical' },
  force_threshold_n: { label: 'Change the contact threshold…', control: '#te-threshold' },
  force_cutoff_hz: { label: 'Change the force filter…', control: '#te-force-cutoff' },
  kin_cutoff_hz: { label: 'Change the marker filter…', control: '#te-kin-cutoff' },
  belt_speed: { label: 'Check the belt speed…', control: '#te-belt' },
  kind_static: { label: 'Make it the static trial…', control: '#te-kind', set: (el) => { el.value = 'static'; } },
  accept: { label: 'Show the strikes…', target: '.accept-strike' },
  static_trial: { label: 'Upload a static trial', href: (t) => `#/upload?subject=${t.subject_id}&kind=static` },
  marker_map: { label: 'Open the marker map', href: (t) => `#/markermap?subject=${t.subject_id}` },
  subject: { label: 'Open the subject', href: (t) => `#/subjects/${t.subject_id}` },
};

function messagesCard(trial, main) {
  const msgs = (trial.quality && trial.quality.messages) || [];
  if (!msgs.length) return null;
  const fixEl = (m) => {
    const f = FIXES[m.fix];
    if (!f) return null;
    if (f.href) return h('a.button.small.fix', { href: f.href(trial), dataset: { fix: m.fix } }, f.label);
    return h('button.small.fix', { type: 'button', dataset: { fix: m.fix }, on: { click: () => {
      if (f.target) { const el = main.querySelector(f.target) || main.querySelector('#strikes, .table-wrap'); if (el) { el.scrollIntoView({ block: 'center' }); el.focus && el.focus(); } return; }
      const box = main.querySelector('#trial-edit-box');
      if (box) box.open = true;
      const el = main.querySelector(f.control);
      if (!el) return;
      if (f.set) f.set(el);
      el.classList.add('fix-target');
      el.scrollIntoView({ block: 'center' });
      el.focus();
      const note = main.querySelector('#te-fix-note');
      if (note) note.textContent = `${f.label.replace(/…$/, '')}: changed below, press Save trial (it is re-analysed and the page shows before and after).`;
    } } }, f.label);
  };
  return h('section.card#trial-messages', h('h2', 'What the analysis says'),
    h('ul.messages', msgs.map((m) => h('li', { dataset: { code: m.code } }, h('span', m.text), ' ', fixEl(m)))),
    h('details', h('summary.muted', 'the analysis\'s own words'), h('p.muted', trial.quality.warnings || '–')));
}

/** Parse the project's force CSV (trials.md): '# key: value' lines, then a
 *  header with time,fx,fy,cop_x. Returns {t, fx, fy} or null. */
export function parseForceCsv(text) {
  const lines = text.split(/\r?\n/).filter((l) => l.trim() && !l.startsWith('#'));
  if (!lines.length) return null;
  const head = lines[0].split(',').map((s) => s.trim().toLowerCase());
  const it = head.indexOf('time'), ix = head.indexOf('fx'), iy = head.indexOf('fy');
  if (it < 0 || iy < 0) return null;
  const t = [], fx = [], fy = [];
  for (let i = 1; i < lines.length; i++) {
    const c = lines[i].split(',');
    t.push(+c[it]); fy.push(+c[iy]); fx.push(ix >= 0 ? +c[ix] : NaN);
  }
  return { t, fx, fy };
}

/** The loading-rate window of a strike on a force series (trials.md): from
 *  200 N to 90 % of F_imp with a transient, else to 6.3 % of stance (the
 *  server's thresholds: GET /model, constants.force_indices). */
export function loadingWindow(forces, s, bw) {
  const f = s.force || {};
  const k = CONSTANTS.force_indices;
  if (!forces || !Number.isFinite(f.F_imp)) return [NaN, NaN];
  const { t, fy } = forces;
  let i = 0;
  while (i < t.length && t[i] < s.onset) i++;
  while (i < t.length && fy[i] < k.lr_from_n) i++;
  if (i >= t.length) return [NaN, NaN];
  const t0 = t[i];
  const stance = f.stance_time;
  const noTransient = typeof f.has_transient === 'boolean' ? !f.has_transient
    : Number.isFinite(stance) && Number.isFinite(f.t_imp) && Math.abs(f.t_imp - k.timp_stance * stance) < 2e-3;
  if (noTransient) return [t0, s.onset + k.lr_to_stance * stance];
  const target = k.lr_to_fimp * f.F_imp * bw;
  while (i < t.length && fy[i] < target) i++;
  return [t0, i < t.length ? t[i] : NaN];
}

async function loadForces(trial) {
  let said = null;
  try {
    const r = await api.getForces(trial.id);
    if (r && r.no_force_data) return { forces: null, source: null, said: r.no_force_data, none: true };
    if (r && r.t && r.t.length && r.fy) return { forces: r, source: 'server' };
  } catch (e) {
    // the route answered: the trial has no plate data (else: an older server, try the files)
    if (e.status === 404 && e.field === 'forces') said = e.message;
  }
  if (said) return { forces: null, source: null, said };
  for (const f of trial.files || []) {
    if (!/\.csv$/i.test(f.name)) continue;
    try {
      const text = await api.getFileText(trial.id, f.id);
      const forces = parseForceCsv(typeof text === 'string' ? text : '');
      if (forces) return { forces, source: f.name };
    } catch { /* not readable */ }
  }
  return { forces: null, source: null };
}

/** The trial's strikes in onset order, the body weight the page draws in
 *  (the body mass the analysis used, the quality record's body_mass, times
 *  g; else a strike's body_weight_n; else the subject's) and the time base:
 *  the file's own time (its first frame's), or from 0 with ?t0=1. */
async function trialContext(trial, params) {
  const strikes = await api.listStrikes({ trial_id: trial.id, excluded: 'all', sort: 'onset', order: 'asc' });
  strikes.forEach((s, i) => { s.n = i + 1; });
  const qm = trial.quality && trial.quality.body_mass;
  let bw = Number.isFinite(qm) && qm > 0 ? qm * CONSTANTS.gravity : 0;
  if (!bw) bw = (strikes.find((s) => s.force && s.force.body_weight_n > 0) || { force: {} }).force.body_weight_n || 0;
  if (!bw) {
    try { bw = (await api.getAnthropometrics(trial.subject_id)).body_mass * CONSTANTS.gravity; } catch { /* unknown */ }
  }
  const fileT0 = Number.isFinite(trial.quality && trial.quality.file_time0) ? trial.quality.file_time0 : 0;
  const T0 = params.t0 === '1' ? 0 : fileT0;
  strikes.forEach((s) => { s.onset_shown = s.onset + T0; });
  const fileEvents = ((trial.quality && trial.quality.file_events) || []).map((e) => ({ ...e, time: e.time + T0 }));
  matchFileEvents(strikes, fileEvents);
  const hasInd = (s, v = VARIANTS[0]) => !!(s.indicators && s.indicators[v] && Number.isFinite(s.indicators[v].Tc));
  return { trial, strikes, bw, fileT0, T0, fileEvents, hasInd, params };
}

/** The file's own events (C3D EVENT), shifted like every other time: each
 *  strike's match is the file's Foot Strike of its foot nearest its onset
 *  within the pipeline's window (GET /model constants.file_event_match_s). */
function matchFileEvents(strikes, fileEvents) {
  const within = CONSTANTS.file_event_match_s;
  for (const s of strikes) {
    let best = null;
    for (const e of fileEvents) {
      if (e.kind !== 'foot_strike' || (e.foot !== 'unknown' && s.foot !== 'unknown' && e.foot !== s.foot)) continue;
      const d = Math.abs(e.time - s.onset_shown);
      if (d <= within + 1e-9 && (!best || d < Math.abs(best.time - s.onset_shown))) best = e;
    }
    s.file_event_shown = best ? best.time : NaN;
    s.file_event_ms = best ? (best.time - s.onset_shown) * 1000 : NaN;
  }
}

/** The trial card: metadata, status, files, time base, the file's events,
 *  and the buttons (re-analyse, CSVs, delete), with the edit form. */
async function infoCard(main, ctx) {
  const { trial, strikes, fileT0, T0, fileEvents, params } = ctx;
  const nFs = fileEvents.filter((e) => e.kind === 'foot_strike').length, nFo = fileEvents.filter((e) => e.kind === 'foot_off').length;
  const nFromFile = strikes.filter((s) => s.event_source === 'file').length;
  const timeBox = h('label.time-base', h('input#trial-t0', { type: 'checkbox', checked: T0 === 0 && fileT0 !== 0, disabled: fileT0 === 0, on: { change: (e) => {
    const q = new URLSearchParams(location.hash.split('?')[1] || '');
    if (e.target.checked) q.set('t0', '1'); else q.delete('t0');
    location.hash = `#/trial/${trial.id}${q.toString() ? '?' + q : ''}`;
  } } }), ' show times from 0');
  return h('section.card', h('h2', 'Trial'), h('dl.kv',
    h('dt', 'condition'), h('dd', trial.condition + (trial.belt_speed ? ` at ${trial.belt_speed} m/s` : '')),
    h('dt', 'footwear'), h('dd', trial.footwear || '–'),
    h('dt', 'labelled pattern'), h('dd', trial.pattern || '–'),
    h('dt', 'tags'), h('dd', (trial.tags || []).join(', ') || '–'),
    h('dt', 'status'), h('dd#trial-status', trial.status + (trial.quality && trial.quality.messages && trial.quality.messages.length ? ' (see "What the analysis says" below)' : trial.reason ? ` (${trial.reason})` : '')),
    h('dt', 'pipeline'), h('dd', trial.pipeline_version || '–'),
    h('dt', 'strikes'), h('dd#trial-strike-count', `${strikes.length} (${strikes.filter((s) => s.excluded).length} excluded, ${strikes.filter((s) => s.status === 'implausible' && !s.accepted).length} implausible: left out)`),
    h('dt', 'files'), h('dd', (trial.files || []).map((f) => h('span', h('a', { href: api.fileUrl(trial.id, f.id), download: f.name }, f.name), ` ${(f.size / 1024).toFixed(0)} kB `))),
    h('dt', 'notes'), h('dd', trial.notes ? linkified(trial.notes) : '–'),
    h('dt', 'time'), h('dd#trial-time-base', T0 ? `the file's own time: its first frame is at ${fmt(T0, 4)} s` : fileT0 ? `from 0 at the first frame (the file's own time is ${fmt(fileT0, 4)} s more)` : 'from 0: the file\'s own time starts at its first frame', ' · ', timeBox),
    h('dt', 'file\'s events'), h('dd#trial-file-events', fileEvents.length
      ? `${nFs} Foot Strike, ${nFo} Foot Off${fileEvents.length > nFs + nFo ? `, ${fileEvents.length - nFs - nFo} other` : ''} marked in the file (green and pink lines on the force plot; the strike table's "file's event" column)${nFromFile ? `; ${nFromFile} strike${nFromFile === 1 ? '' : 's'} off the plates timed by them` : ''}`
      : 'none in the file'),
    h('dt', 'report'), h('dd', h('a#trial-report', { href: `#/report?subject=${trial.subject_id}&trial=${trial.id}${params.t0 === '1' ? '&t0=1' : ''}` }, 'session report (prints to PDF)'))),
  h('div.row', h('button#trial-reanalyse', { type: 'button', on: { click: async () => {
    try {
      const r = await api.reanalyseTrial(trial.id);
      toast(r && r.unmatched_edits ? `re-analysed: ${r.unmatched_edits} edit(s) found no strike (kept, listed below)` : 're-analysed; edits kept');
      render(main, params);
    } catch (e) { toast(e.message); }
  } } }, 'Re-analyse'), h('a.button#trial-strikes-csv', { href: api.strikesCsvUrl({ trial_id: trial.id, excluded: 'all' }), title: `onsets in seconds from the first frame, the API's time base${fileT0 ? ` (add ${fmt(fileT0, 4)} s for the file's own time)` : ''}` }, 'Strikes CSV (server)'),
  h('a.button#trial-forces-csv', { href: api.forcesCsvUrl(trial.id), download: `trial-${trial.id}-forces.csv`, title: `t_s (seconds from the first frame${fileT0 ? `; add ${fmt(fileT0, 4)} s for the file's own time` : ''}), fy_N, fx_N and fy_BW (when the body mass is known), one row per force sample` }, 'Forces CSV'),
  h('button.danger#trial-delete', { type: 'button', on: { click: async () => {
    const nf = (trial.files || []).length;
    if (!confirm(`Delete trial ${trial.id} with its ${nf} file${nf === 1 ? '' : 's'} and ${strikes.length} strike${strikes.length === 1 ? '' : 's'} (and the edits made to them)? This cannot be undone.`)) return;
    try { await api.deleteTrial(trial.id); toast(`trial ${trial.id} deleted`); location.hash = '#/trials'; } catch (e) { toast(e.message); }
  } } }, 'Delete trial')),
  await trialForm(trial, main, params));

}

/** The GRF charts (whole trial with its controls and overview strip, one
 *  strike) and their state: g holds the window, unit and the draw steps. */
function grfCharts(ctx) {
  const { trial, strikes, bw, T0 } = ctx;
  const g = { ...ctx, unit: bw > 0 ? 'BW' : 'N', win: null, redrawAll: () => {}, setWin: () => {}, pendingOf: null };
  const what = `trial ${trial.id} · ${trial.subject_code || 'subject ' + trial.subject_id} · ${trial.condition}${trial.belt_speed ? ` ${trial.belt_speed} m/s` : ''}`;
  // the default caption of this page's exports (tables, stick figures)
  setPageFilters(what);
  // every export of the page says its time base (a `# time:` line, a caption line)
  setPageTime(T0 ? `seconds in the file's own time (its first frame is at ${fmt(T0, 4)} s)` : ctx.fileT0 ? `seconds from 0 at the first frame (the file's own time is ${fmt(ctx.fileT0, 4)} s more)` : 'seconds from the first frame (the file\'s own time starts at 0 too)');
  const unitText = () => `force in ${g.unit}${g.unit === 'BW' ? ` (BW ${fmt(bw, 4)} N)` : ''}`;
  g.grf = chart({ title: 'Ground reaction force', name: `trial-${trial.id}-grf`,
    filters: () => `${what}; window ${g.win ? `${fmtT(g.win[0])}–${fmtT(g.win[1])} s` : 'whole trial'}; ${unitText()}; strikes not excluded` });
  g.grfZoom = chart({ title: 'Ground reaction force: one strike', name: `trial-${trial.id}-grf-strike`,
    filters: () => { const o = g.zoomSel.selectedOptions[0]; return `${what}; ${o ? o.textContent : 'no strike'}; ${unitText()}`; } });
  g.zoomSel = h('select#grf-strike', { 'aria-label': 'Strike to zoom into' }, strikes.map((s) => h('option', { value: s.id }, `strike ${s.n} (${s.foot}, ${fmt(s.onset + T0, 4)} s)`)));
  g.overview = h('div.grf-overview#grf-overview');
  g.winText = h('span.muted#grf-window', 'whole trial');
  const btn = (id, label, title, fn) => h('button.small#' + id, { type: 'button', title, 'aria-label': title, on: { click: fn } }, label);
  const unitBox = h('span.unit-toggle', { role: 'group', 'aria-label': 'force unit' },
    ['BW', 'N'].map((u) => h('label', h('input#grf-unit-' + u.toLowerCase(), { type: 'radio', name: 'grf-unit', value: u, checked: g.unit === u, disabled: u === 'BW' && !(bw > 0),
      on: { change: (e) => { if (e.target.checked) { g.unit = u; g.redrawAll(); } } } }), ' ' + u)));
  g.controls = h('div.row.grf-controls',
    btn('grf-zoom-in', '+', 'zoom in (or the wheel on the plot)', () => zoomBy(g, 0.5)),
    btn('grf-zoom-out', '−', 'zoom out', () => zoomBy(g, 2)),
    btn('grf-left', '←', 'earlier', () => panBy(g, -0.5)),
    btn('grf-right', '→', 'later', () => panBy(g, 0.5)),
    btn('grf-reset', 'Reset', 'the whole trial', () => g.setWin(null)),
    g.winText, h('span.muted', 'drag on the plot or the strip below to choose a window'), h('span.unit-wrap', { style: 'margin-left:auto' }, 'force in ', unitBox));
  g.grf.el.querySelector('.plot').before(g.controls);
  g.grf.el.querySelector('.plot').after(g.overview);
  return g;
}

const fmtT = (v) => (Number.isFinite(v) ? v.toFixed(2) : '–');

/** The marks of the strikes not excluded: onset, F_imp at t_imp, the loading-rate window. */
function strikeMarks(strikes, forces0, bw, T0) {
  return strikes.filter((s) => !s.excluded).map((s) => {
    const f = s.force || {};
    const [lr_t0, lr_t1] = bw > 0 ? loadingWindow(forces0, s, bw).map((x) => x + T0) : [NaN, NaN];
    return { id: s.id, onset: s.onset + T0, t_imp: Number.isFinite(f.t_imp) ? s.onset + T0 + f.t_imp : NaN, F_imp: f.F_imp ?? NaN, lr_t0, lr_t1, label: `${s.n} ${s.foot[0].toUpperCase()}`, stance: f.stance_time };
  });
}

function zoomBy(g, k) {
  if (!g.full) return;
  const [a, b] = g.win || g.full, c = (a + b) / 2;
  g.setWin([c - ((b - a) * k) / 2, c + ((b - a) * k) / 2]);
}
function panBy(g, k) {
  if (!g.full || !g.win) return;
  const d = (g.win[1] - g.win[0]) * k;
  g.setWin([g.win[0] + d, g.win[1] + d]);
}
/** The visible window, at least 50 ms, inside the trial (null: the whole trial). */
function setWindow(g, w) {
  const { full } = g;
  const minSpan = Math.min(0.05, full[1] - full[0]);
  if (w) {
    let [a, b] = w;
    if (b - a < minSpan) { const c = (a + b) / 2; a = c - minSpan / 2; b = c + minSpan / 2; }
    const span = Math.min(b - a, full[1] - full[0]);
    a = Math.max(full[0], Math.min(a, full[1] - span));
    b = a + span;
    w = b - a >= (full[1] - full[0]) * 0.999 ? null : [a, b];
  }
  g.win = w;
  drawWhole(g);
}
/** A click near an onset or an F_imp shows that strike below. */
function pickStrike(g, t, px) {
  const sv = g.grf.svg(), x = sv && sv.scale ? sv.scale('x') : null;
  if (!x) return;
  let best = null, bd = 7;
  for (const m of g.marks) for (const v of [m.onset, m.t_imp]) {
    if (!Number.isFinite(v)) continue;
    const d = Math.abs(x.apply(v) - px);
    if (d < bd) { bd = d; best = m; }
  }
  if (!best) return;
  g.zoomSel.value = String(best.id);
  g.zoomSel.dispatchEvent(new Event('change'));
  g.grfZoom.el.scrollIntoView({ block: 'nearest' });
}
/** The whole trial's GRF in the window, and the overview strip. */
function drawWhole(g) {
  const { full, forces, bw, marks, fileEvents, win } = g;
  const w = win || full;
  g.winText.textContent = win ? `${fmtT(w[0])}–${fmtT(w[1])} s of ${fmtT(full[1])} s` : `whole trial, ${fmtT(full[1] - full[0])} s`;
  g.grf.el.dataset.t0 = String(w[0]);
  g.grf.el.dataset.t1 = String(w[1]);
  g.grf.update((wd, ht) => {
    const svg = grfPlot({ width: wd, height: ht, forces, bodyWeight: bw, unit: g.unit, strikes: marks, domain: w, fileEvents });
    brushable(svg, { onBrush: (a, b) => g.setWin([a, b]), onClick: (t, px) => pickStrike(g, t, px),
      onWheel: (t, k) => { const [a, b] = g.win || full; g.setWin([t - (t - a) * k, t + (b - t) * k]); } });
    svg.style.cursor = 'crosshair';
    return svg;
  }, `${marks.length} strikes; forces from ${g.source}; ${bw > 0 ? `BW = ${fmt(bw, 4)} N` : 'body mass unknown: newtons only'}; F_imp and t_imp from the server's strike records, loading-rate window recomputed on the series. Click an onset or an F_imp to show that strike below; the wheel zooms.`);
  const ow = Math.floor(g.overview.clientWidth) || Math.floor(g.grf.el.clientWidth) || 600;
  const osvg = grfOverview({ width: ow, forces, window: win });
  brushable(osvg, { onBrush: (a, b) => g.setWin([a, b]), onClick: (t) => { const s = (g.win || full)[1] - (g.win || full)[0]; g.setWin(g.win ? [t - s / 2, t + s / 2] : null); } });
  g.overview.replaceChildren(osvg);
}
/** One strike's GRF, with the pending event edit. */
function drawZoom(g) {
  const s = g.marks.find((m) => String(m.id) === g.zoomSel.value) || g.marks[0];
  if (!s) return g.grfZoom.message('no strike');
  const span = Number.isFinite(s.stance) ? s.stance : 0.3;
  const p = g.pendingOf ? g.pendingOf() : null;
  const end = Math.max(s.onset + span * 1.1, p && Number.isFinite(p.toe_off) ? p.toe_off + 0.02 : -Infinity);
  g.grfZoom.update((w, ht) => grfPlot({ width: w, height: ht, forces: g.forces, bodyWeight: g.bw, unit: g.unit, strikes: [s], domain: [Math.min(s.onset, p && Number.isFinite(p.onset) ? p.onset : Infinity) - 0.03, end], pending: p, fileEvents: g.fileEvents }),
    'Click the plot to set the new onset or toe-off of this strike, or drag their red and purple lines (see "Correct the events" below).');
}

/** The forces loaded: both plots and the event editor; else why not, and
 *  the editor alone (the events can still be corrected by typing them). */
async function drawForces(main, g) {
  const { trial, strikes, T0, params } = g;
  g.grf.message('loading forces…');
  g.grfZoom.message(' ');
  const { forces: forces0, source, said, none } = await loadForces(trial);
  // shown in the chosen time base (the server's times are from the first sample)
  g.forces = forces0 && T0 ? { ...forces0, t: forces0.t.map((x) => x + T0) } : forces0;
  g.source = source;
  if (none) { // no plates: the Forces CSV would be empty, so it says why instead of downloading
    const b = main.querySelector('#trial-forces-csv');
    if (b) b.replaceWith(h('span.muted#trial-forces-csv', { title: said }, 'Forces CSV: no force data'));
  }
  g.marks = strikeMarks(strikes, forces0, g.bw, T0);
  const forces = g.forces;
  g.full = forces && forces.t.length > 1 ? [forces.t[0], forces.t[forces.t.length - 1]] : null;
  if (forces && g.full) {
    g.setWin = (w) => setWindow(g, w);
    drawWhole(g);
    g.redrawAll = () => { drawWhole(g); drawZoom(g); };
    const editor = eventEditor({ trial, strikes, forces, main, params, redraw: () => drawZoom(g), zoomSel: g.zoomSel, zoomEl: g.grfZoom.el, T0 });
    g.zoomSel.addEventListener('change', () => { editor.select(); drawZoom(g); });
    g.pendingOf = editor.pending;
    g.grfZoom.el.after(editor.el);
    editor.select();
    drawZoom(g);
  } else {
    const why = said ? (/^no force data/.test(said) ? said : `${said}: no force series to draw`) : 'no force series: this server version does not serve GET /trials/{id}/forces, and the trial has no force CSV';
    g.grf.message(why);
    g.grfZoom.message(why);
    g.controls.hidden = true;
    if (strikes.length || trial.files?.length) {
      const editor = eventEditor({ trial, strikes, forces: null, main, params, redraw: () => {}, zoomSel: g.zoomSel, zoomEl: null, T0 });
      g.zoomSel.addEventListener('change', () => editor.select());
      g.grfZoom.el.after(editor.el);
      editor.select();
    }
  }
}

/** The strikes table: quality, exclude, relabel, accept an implausible strike. */
function strikesTable(main, ctx) {
  const { trial, strikes, T0, hasInd, params } = ctx;
  const strikeTable = dataTable({
    title: 'Strikes', name: `trial-${trial.id}-strikes`, rows: strikes,
    // an implausible strike (failed a plausibility gate, issue 17) is greyed
    // with its reasons, left out of the statistics until it is accepted
    rowAttrs: (s) => ({ class: [s.excluded ? 'excluded' : '', s.status === 'implausible' && !s.accepted ? 'implausible' : ''].filter(Boolean).join(' ') || null, dataset: { strike: s.id } }),
    columns: [
      { key: 'n', label: '#', num: true, fmt: (v) => v },
      { key: 'id', label: 'id', num: true, fmt: (v) => v },
      { key: 'foot', label: 'foot' },
      { key: 'onset_shown', label: T0 ? 'onset (s, file time)' : 'onset (s)', num: true },
      { key: 'file_event_shown', label: 'file\'s event (s, Δ ms)', num: true, csv: (s) => s.file_event_shown,
        cell: (s) => (Number.isFinite(s.file_event_shown)
          ? h('span.file-event', { title: s.event_source === 'file' ? 'off the plates: the onset is the file\'s own Foot Strike' : `the file's Foot Strike of this foot, ${fmt(s.file_event_ms, 2)} ms from the onset found (${s.event_source === 'force' ? 'the plate' : 'kinematics'})`, dataset: { ms: String(s.file_event_ms) } },
            `${s.file_event_shown.toFixed(4)} `, h('small', s.event_source === 'file' ? '(onset)' : `(${s.file_event_ms >= 0 ? '+' : '−'}${Math.abs(s.file_event_ms).toFixed(1)})`))
          : h('span.muted', '–')) },
      { key: 'status', label: 'status', cell: (s) => h('span', { title: s.reason || '' }, (s.status || (hasInd(s) ? 'ok' : 'no indicators')).replace(/_/g, ' ')), csv: (s) => s.status },
      { key: 'reason', label: 'reason', wrap: true, cell: (s) => (s.status === 'implausible'
        ? h('span.gate-reason', { dataset: { gates: (s.gates || []).join(' ') } },
          h('span', s.accepted ? 'Accepted by the lab, although: ' : 'Left out of the statistics: '), s.gate_text || s.reason || '',
          s.accepted ? null : h('button.accept-strike', { type: 'button', title: 'take this strike as it is: it then enters the statistics (an edit, kept through re-analysis; undo it below)', on: { click: async (e) => {
            e.target.disabled = true;
            try { const r = await api.createEdit(trial.id, { action: 'accept', strike_id: s.id }); toast(`strike ${s.n} accepted: ${r.strikes.length} strikes`); render(main, params); } catch (err) { toast(err.message); e.target.disabled = false; }
          } } }, 'Accept'))
        : h('span.muted', [s.reason || '', s.velocity_resolved === false ? ` ${s.gate_text}` : ''].join(''))), csv: (s) => s.gate_text || s.reason },
      { key: 'excluded', label: 'excluded', cell: (s) => h('input', { type: 'checkbox', checked: !!s.excluded, 'aria-label': `exclude strike ${s.n}`, on: { change: async (e) => {
        try { await api.updateStrike(s.id, { excluded: e.target.checked }); s.excluded = e.target.checked; e.target.closest('tr').classList.toggle('excluded', s.excluded); } catch (err) { toast(err.message); e.target.checked = !e.target.checked; }
      } } }), csv: (s) => (s.excluded ? 1 : 0) },
      { key: 'si', label: 'SI (–)', num: true, fmt: (v) => fmt(v, 3) },
      { key: 'si_source', label: 'SI source', cell: (s) => h('span', { title: siSourceTitle(s) }, siSourceText(s)), csv: (s) => s.si_source },
      { key: 'si_range', label: 'SI range (95%)', cell: (s) => h('span', siRangeText(s)), csv: (s) => (Array.isArray(s.si_range) ? s.si_range.map((x) => fmt(x, 3)).join(' to ') : '') },
      { key: 'measured_pattern', label: 'measured' },
      { key: 'pattern', label: 'pattern', cell: (s) => h('select', { 'aria-label': `label of strike ${s.n}`, on: { change: async (e) => {
        try { await api.updateStrike(s.id, { label: e.target.value || null }); toast(`strike ${s.n} relabelled`); } catch (err) { toast(err.message); }
      } } }, [['', `(measured ${s.measured_pattern || '–'})`], ...patternNames().map((p) => [p, p])].map(([v, l]) => h('option', { value: v, selected: (s.label || '') === v }, l))), csv: (s) => s.pattern },
      { key: 'F_imp', label: 'F_imp (BW)', num: true, cell: (s) => h('span', fmt(s.force && s.force.F_imp, 4)), csv: (s) => s.force && s.force.F_imp },
      { key: 't_imp', label: 't_imp (s)', num: true, cell: (s) => h('span', fmt(s.force && s.force.t_imp, 4)), csv: (s) => s.force && s.force.t_imp },
      { key: 'loading_rate', label: 'γ (BW/s)', num: true, cell: (s) => h('span', fmt(s.force && s.force.loading_rate, 4)), csv: (s) => s.force && s.force.loading_rate },
      { key: 'stance_time', label: 'stance (s)', num: true, cell: (s) => h('span', fmt(s.force && s.force.stance_time, 4)), csv: (s) => s.force && s.force.stance_time },
      { key: 'fit_rms_mm', label: 'fit RMS (mm)', num: true },
      { key: 'edited', label: 'events', cell: (s) => h('span', { title: s.edited ? 'onset / toe-off / plate set by an edit' : { force: 'found on the plate', kinematic: 'found from the markers (no plate under it)', file: 'the file\'s own Foot Strike / Foot Off (no plate under it)' }[s.event_source] || '' }, s.edited ? 'edited' : s.event_source === 'file' ? 'file' : 'found'), csv: (s) => (s.edited ? 'edited' : s.event_source === 'file' ? 'file' : 'found') },
    ],
  });
  return strikeTable;
}

/** The trial's quality figures (kinematic fit residual per point, gaps),
 *  where the server reports them (trial.quality, the pipeline's record). */
function qualityCard(trial) {
  const q = trial.quality;
  if (!q || !q.points) return null;
  {
    const jc = q.joint_centres || {};
    const rows = Object.entries(q.points).map(([point, x]) => ({
      point, ...x, method: jc.points?.[point]?.method ?? '', jc_residual_mm: jc.points?.[point]?.residual_mm }));
    return h('section.card#quality', h('h3', 'Quality of the kinematics'),
      h('dl.kv', h('dt', 'duration'), h('dd', `${fmt(q.duration, 4)} s`), h('dt', 'rates'), h('dd', `points ${fmt(q.point_rate, 4)} Hz, forces ${fmt(q.force_rate, 4)} Hz, ${q.nplates ?? 0} plates`),
        // the fit in total and per stage: the legs', the upper body's where it has markers
        fitFigures(q).flatMap((f) => [h('dt', f.label), h(`dd#trial-fit-${f.key}`, f.text)]),
        h('dt', 'missing labels'), h('dd', q.missing_labels || '–'), h('dt', 'warnings'), h('dd', (q.messages && q.messages.length ? q.messages.map((m) => m.text).join(' ') : q.warnings) || '–'),
        h('dt', 'marker set'), h('dd#trial-marker-set', jc.marker_set === 'joint-centres' && !jc.labels_used ? 'none recognised: the labels are read as the joint centres themselves (a marker map names them)' : jc.marker_set ? `${jc.marker_set} (${jc.labels_used} labels)${jc.static_trial ? `, static trial ${jc.static_trial}` : ''}` : '–'),
        h('dt', 'estimated points'), h('dd', jc.estimated_points?.length ? `${jc.estimated_points.join(', ')} (used by ${(jc.variants_with_estimated_points || []).join(', ')})` : '–'),
        h('dt', 'joint-centre notes'), h('dd', jc.warnings || '–')),
      dataTable({ title: 'Per point', name: `trial-${trial.id}-quality`, rows, columns: [
        { key: 'point', label: 'point' }, { key: 'status', label: 'status' }, { key: 'method', label: 'joint centre' },
        { key: 'jc_residual_mm', label: 'SCoRE residual (mm)', num: true },
        { key: 'gap_frames', label: 'gap-filled frames', num: true, fmt: (v) => v ?? '' }, { key: 'rms_mm', label: 'fit RMS (mm)', num: true },
      ] }).el);
  }

}

/** The indicators of every strike and model variant, and a note where the
 *  upper body is estimated. */
function indicatorsSection(main, ctx) {
  const { trial, strikes, hasInd } = ctx;
  const indRows = [];
  for (const s of strikes) for (const v of VARIANTS) {
    const r = hasInd(s, v) && s.indicators[v];
    if (r) indRows.push({ n: s.n, strike: s.id, model: v, ...r, v_t: r.v_Q && r.v_Q.t, v_n: r.v_Q && r.v_Q.n, xi_pct: r.xi * 100, chi_pct: r.chi * 100 });
  }
  // an upper body estimated from the posture prior (no trunk or arm markers): said, with its 5-95 % range
  const rangeOf = (r, k, d) => (r.range && r.range[k] ? `${fmt(r.range[k][0], d)}–${fmt(r.range[k][1], d)}` : '');
  const nEst = indRows.filter((r) => r.upper_body === 'estimated').length;
  const indTable = dataTable({
    title: 'Indicators per model variant', name: `trial-${trial.id}-indicators`, rows: indRows, empty: 'No indicators (no SI or no kinematics).',
    columns: [
      { key: 'n', label: '#', num: true, fmt: (v) => v }, { key: 'model', label: 'model' },
      { key: 'upper_body', label: 'upper body', fmt: (v) => v || '', cell: (r) => (r.upper_body === 'estimated' ? h('span.warn', { title: 'no trunk, head or arm markers: placed by a running posture prior (docs/model.md); the range is the 5–95 % spread over the prior and the estimate\'s own error' }, 'estimated') : r.upper_body || '') },
      { key: 'T', label: 'T (J)', num: true }, { key: 'Tc', label: 'Tc (J)', num: true },
      { key: 'Tc_range', label: 'Tc 5–95 %', csv: (r) => rangeOf(r, 'Tc', 4), cell: (r) => rangeOf(r, 'Tc', 3) }, { key: 'xi_pct', label: 'ξ (%)', num: true },
      { key: 'm_eff', label: 'm_eff (kg)', num: true }, { key: 'm_eff_range', label: 'm_eff 5–95 %', csv: (r) => rangeOf(r, 'm_eff', 4), cell: (r) => rangeOf(r, 'm_eff', 3) },
      { key: 'chi_pct', label: 'χ (%)', num: true }, { key: 'mu_c', label: 'μ_c (–)', num: true },
      { key: 'mu_c_range', label: 'μ_c 5–95 %', csv: (r) => rangeOf(r, 'mu_c', 4), cell: (r) => rangeOf(r, 'mu_c', 3) },
      { key: 'Tc_tilde', label: 'T̃c (J)', num: true }, { key: 'v_t', label: 'v_Q,t (m/s)', num: true }, { key: 'v_n', label: 'v_Q,n (m/s)', num: true },
      { key: 'l1', label: 'l1 (m)', num: true }, { key: 'beta_deg', label: 'β (°)', num: true },
    ],
  });
  if (nEst) main.append(h('p.notice#upper-body-note', `${nEst} row${nEst === 1 ? '' : 's'}: the upper body is estimated, not measured (this trial has no trunk, head or arm markers). `,
    'The trunk is placed on the measured hip with a running posture from the literature; the values are at its central posture and the 5–95 % columns give their spread over it, widened by the estimate\'s own error. ',
    upperBodyErrorText(CONSTANTS.upper_body_model_error)));
  main.append(indTable.el);

}

/** A stick figure per strike at its pre-impact instant, with Q and v_Q. */
function sticksSection(main, ctx) {
  const { trial, strikes, hasInd } = ctx;
  const sticks = h('div.grid3#sticks');
  main.append(h('h2', 'Pre-impact posture of each strike'), sticks);
  // the first variant with indicators (full where the state has every point)
  const firstVariant = (s) => VARIANTS.find((v) => hasInd(s, v));
  const withState = strikes.filter((s) => firstVariant(s)).slice(0, MAX_STICKS);
  if (!withState.length) sticks.append(h('p.muted', 'No strike has a pre-impact state with indicators.'));
  for (const s of withState) {
    const c = chart({ title: `Strike ${s.n} · ${s.foot} · ${s.pattern || ''} · SI ${fmt(s.si, 2)}`, size: 'tall', name: `trial-${trial.id}-strike-${s.n}-stick` });
    c.message('loading…');
    sticks.append(c.el);
    api.getStrike(s.id).then((full) => {
      if (!full.state || !full.state.points) return c.message('no pre-impact state');
      const v = firstVariant(s), ind = s.indicators[v];
      const q = contactPoint(full.state.points, s.foot, ind.l1, ind.beta_deg);
      c.update((w, ht) => stickPlot({ width: w, height: ht, points: full.state.points, foot: s.foot, contact: { q, v: [ind.v_Q.t, ind.v_Q.n] } }),
        `v_Q = (${fmt(ind.v_Q.t, 3)}, ${fmt(ind.v_Q.n, 3)}) m/s; Tc ${fmt(ind.Tc, 3)} J (${v}); `);
      c.el.querySelector('.note').append(h('a', { href: `#/whatif?strike=${s.id}` }, 'what if…'));
    }).catch((e) => c.message(e.message, 'error'));
  }
}

export async function render(main, params) {
  const trial = await api.getTrial(params.id);
  const ctx = await trialContext(trial, params);
  main.replaceChildren(h('h1', `Trial ${trial.id} · ${trial.subject_code || 'subject ' + trial.subject_id}`));
  const info = await infoCard(main, ctx);
  // GRF: the whole trial (zoom / brush on it or its overview strip) and one strike
  const g = grfCharts(ctx);
  main.append(...(isReal(trial) ? [creditCard(trial)] : []), info, g.grf.el, h('div.row', h('label', 'Zoom to ', g.zoomSel)), g.grfZoom.el);
  const mcard = messagesCard(trial, main);
  if (mcard) info.after(mcard);
  if (lastCompare && lastCompare.trialId === trial.id) { info.after(compareCard(lastCompare)); lastCompare = null; }
  await drawForces(main, g);
  main.append(h('h2', 'Strikes and quality'), strikesTable(main, ctx).el);
  main.append(await editsPanel(trial, main, params));
  const qc = qualityCard(trial);
  if (qc) main.append(qc);
  indicatorsSection(main, ctx);
  sticksSection(main, ctx);
}

/** The trial's metadata form (PATCH /trials/{id}), saved after a confirmation. */
async function trialForm(trial, main, params) {
  let subjects = [];
  try { subjects = await api.listSubjects(); } catch { /* the current one only */ }
  if (!subjects.some((x) => x.id === trial.subject_id)) subjects.push({ id: trial.subject_id, code: trial.subject_code || `subject ${trial.subject_id}` });
  const subj = h('select#te-subject', subjects.map((x) => h('option', { value: x.id, selected: x.id === trial.subject_id }, x.code)));
  // free text (e.g. "overground barefoot, wet track"), with the two usual values offered
  const condition = h('input#te-condition', { value: trial.condition || '', list: 'te-conditions', maxlength: LIMITS.trial.condition.max_length, required: true });
  const conditions = h('datalist#te-conditions', ['overground', 'treadmill'].map((c) => h('option', { value: c })));
  const belt = h('input#te-belt', { type: 'number', step: 0.01, ...LIMITS.trial.belt_speed, value: trial.belt_speed ?? '' });
  const footwear = h('input#te-footwear', { value: trial.footwear || '' });
  const pattern = h('select#te-pattern', [['', 'from the force plate'], ...patternNames().map((p) => [p, p])].map(([v, l]) => h('option', { value: v, selected: (trial.pattern || '') === v }, l)));
  const tags = h('input#te-tags', { value: (trial.tags || []).join(', ') });
  const notes = h('textarea#te-notes', { rows: 2 }, trial.notes || '');
  // the trial's analysis settings (stored with it, used by its next analysis)
  const ts = trial.settings || {};
  const walk = h('input#te-walking', { type: 'checkbox', checked: !!ts.analyse_walking, style: 'justify-self:start;width:auto' });
  const vaxis = h('select#te-vertical', [['', 'auto (from the data)'], ['x', 'X'], ['y', 'Y'], ['z', 'Z']].map(([v, l]) => h('option', { value: v, selected: (ts.vertical_axis || '') === v }, l)));
  const numIn = (id, v, attrs) => h('input#' + id, { type: 'number', step: 'any', value: v ?? '', placeholder: 'default', ...attrs });
  const kcut = numIn('te-kin-cutoff', ts.kin_cutoff_hz, LIMITS.settings.kin_cutoff_hz);
  const fcut = numIn('te-force-cutoff', ts.force_cutoff_hz, LIMITS.settings.force_cutoff_hz);
  const thr = numIn('te-threshold', ts.force_threshold_n, LIMITS.settings.force_threshold_n);
  const settingsNow = () => {
    const o = {};
    if (walk.checked) o.analyse_walking = true;
    if (vaxis.value) o.vertical_axis = vaxis.value;
    if (kcut.value !== '') o.kin_cutoff_hz = +kcut.value;
    if (fcut.value !== '') o.force_cutoff_hz = +fcut.value;
    if (thr.value !== '') o.force_threshold_n = +thr.value;
    return o;
  };
  const kind = h('select#te-kind', [['running', 'running'], ['static', 'static calibration']].map(([v, l]) => h('option', { value: v, selected: (trial.kind || 'running') === v }, l)));
  const msg = h('div.msg');
  const form = h('form.form#trial-edit', { on: { submit: async (e) => {
    e.preventDefault();
    const edited = {
      subject_id: +subj.value, condition: condition.value.trim(), belt_speed: belt.value !== '' ? +belt.value : null,
      footwear: footwear.value, pattern: pattern.value, tags: tags.value.split(',').map((t) => t.trim()).filter(Boolean), notes: notes.value, kind: kind.value,
    };
    // only what changed is sent: a field left alone keeps its stored value exactly
    const stored = { ...trial, footwear: trial.footwear || '', pattern: trial.pattern || '', tags: trial.tags || [], notes: trial.notes || '', kind: trial.kind || 'running' };
    const body = changedFields(stored, edited);
    // settings: only the keys changed (null: back to the default)
    const now = settingsNow(), was = { ...ts };
    if (was.analyse_walking === false) delete was.analyse_walking; // the default, as unchecked
    const sch = {};
    for (const k of new Set([...Object.keys(was), ...Object.keys(now)])) if ((was[k] ?? null) !== (now[k] ?? null)) sch[k] = now[k] ?? null;
    if (Object.keys(sch).length) body.settings = sch;
    if (!Object.keys(body).length) { msg.replaceChildren(h('p.muted', 'nothing changed')); return; }
    const moved = 'subject_id' in body, kinded = 'kind' in body;
    const reanalyse = moved || kinded || !!body.settings;
    if (!confirm(`Save the changes to trial ${trial.id}?${moved ? ' It moves to another subject.' : ''}${kinded ? ` It becomes a ${body.kind} trial.` : ''}${body.settings ? ' Its analysis settings change.' : ''}${reanalyse ? ' It is re-analysed with them.' : ''}`)) return;
    try {
      // the strikes before, to show what the new settings changed
      const before = body.settings ? strikeSummary(await api.listStrikes({ trial_id: trial.id, excluded: 'all' })) : null;
      await api.updateTrial(trial.id, body);
      if (reanalyse && (trial.files || []).length) {
        msg.replaceChildren(h('span.muted', 'saved; re-analysing…'));
        await api.reanalyseTrial(trial.id);
      }
      let restatic = '';
      if (kinded && body.kind === 'static') { // the subject's running trials use it from now on
        const run = (await api.listTrials({ subject_id: body.subject_id ?? trial.subject_id })).filter((t) => t.kind !== 'static' && t.nfiles > 0);
        let n = 0;
        for (const t of run) { try { await api.reanalyseTrial(t.id); n++; } catch { /* its page says why */ } }
        restatic = `; ${n} running trial${n === 1 ? '' : 's'} of the subject re-analysed with it`;
      }
      if (before) lastCompare = { trialId: trial.id, changed: body.settings, before, after: strikeSummary(await api.listStrikes({ trial_id: trial.id, excluded: 'all' })) };
      toast(`trial ${trial.id} saved${reanalyse && (trial.files || []).length ? ' and re-analysed' : ''}${restatic}`);
      render(main, params);
    } catch (err) { msg.replaceChildren(errorBox(err, 'not saved')); }
  } } },
  h('label', { for: 'te-subject' }, 'subject'), subj, h('label', { for: 'te-condition' }, 'condition'), h('div', condition, conditions),
  h('label', { for: 'te-belt' }, 'belt speed (m/s)'), belt, h('label', { for: 'te-footwear' }, 'footwear'), footwear,
  h('label', { for: 'te-pattern' }, 'pattern label'), pattern, h('label', { for: 'te-tags' }, 'tags'), tags,
  h('label', { for: 'te-notes' }, 'notes'), notes, h('label', { for: 'te-kind' }, 'kind'), kind,
  h('span.form-head', 'Analysis settings'), h('span.muted#te-fix-note', 'empty: the default; saving re-analyses the trial and shows before and after'),
  h('label', { for: 'te-walking', title: 'a trial that does not look like running (long stances, double support) gets no running strikes unless this is set' }, 'analyse as running, although it does not look like running'), walk,
  h('label', { for: 'te-vertical' }, 'vertical axis'), vaxis,
  h('label', { for: 'te-kin-cutoff' }, 'markers\' filter cut-off (Hz, default 10)'), kcut,
  h('label', { for: 'te-force-cutoff' }, 'forces\' filter cut-off (Hz, default 50; 0 none)'), fcut,
  h('label', { for: 'te-threshold' }, 'contact threshold (N, default 20)'), thr,
  h('span'), h('div.row', h('button.primary#te-save', { type: 'submit' }, 'Save trial')), msg);
  return h('details.card#trial-edit-box', { open: !!params.edit }, h('summary', 'Edit trial'), form);
}

/** Correct the events of the strike chosen in the zoom: click the plot to
 *  set the onset or toe-off (or type them), move it to another plate, delete
 *  it, or add a missed strike. Each is an edit (POST /trials/{id}/edits): the
 *  server stores and audits it and re-analyses the trial with every edit. */
function eventEditor({ trial, strikes, forces, main, params, redraw, zoomSel, zoomEl, T0 = 0 }) {
  const plotOf = () => (zoomEl ? zoomEl.querySelector('svg') : null);
  const nplates = (trial.quality && trial.quality.nplates) || 0;
  const num = (id, label) => h('input#' + id, { type: 'number', step: 0.001, min: 0, 'aria-label': label });
  const onset = num('ev-onset', 'new onset (s)'), toe = num('ev-toe', 'new toe-off (s)');
  const plate = h('select#ev-plate', { 'aria-label': 'plate' }, h('option', { value: '' }, 'no plate'), Array.from({ length: nplates }, (_, i) => h('option', { value: String(i + 1) }, `plate ${i + 1}`)));
  const plateOf = () => (plate.value === '' ? null : +plate.value); // 1-based, null: no plate (API 2)
  const foot = h('select#ev-foot', { 'aria-label': 'foot of an added strike' }, h('option', { value: 'left' }, 'left'), h('option', { value: 'right' }, 'right'));
  const mode = h('select#ev-mode', { 'aria-label': 'a click on the plot sets' }, h('option', { value: 'onset' }, 'onset'), h('option', { value: 'toe_off' }, 'toe-off'));
  const msg = h('div.msg#ev-msg', { 'aria-live': 'polite' });
  const cur = () => strikes.find((x) => String(x.id) === zoomSel.value);
  const toeOf = (s) => (s && s.force && Number.isFinite(s.force.stance_time) ? s.onset + s.force.stance_time : NaN);
  const val = (el) => (el.value === '' ? NaN : +el.value);
  function select() {
    const s = cur();
    if (!s) return;
    onset.value = (s.onset + T0).toFixed(4); // the inputs are in the page's time base
    const t = toeOf(s);
    toe.value = Number.isFinite(t) ? (t + T0).toFixed(4) : '';
    plate.value = s.plate == null ? '' : String(s.plate);
    if (s.foot === 'left' || s.foot === 'right') foot.value = s.foot;
    msg.replaceChildren();
  }
  for (const el of [onset, toe]) el.addEventListener('input', () => redraw());
  async function send(body, what) {
    msg.replaceChildren(h('span.muted', `${what}… (the trial is re-analysed)`));
    try {
      const r = await api.createEdit(trial.id, body);
      toast(`${what}: done, ${r.strikes.length} strikes`);
      render(main, params);
    } catch (e) { msg.replaceChildren(errorBox(e, `${what}: not done`)); }
  }
  // on the zoomed GRF a click sets the chosen event at the time under the
  // pointer; the new onset and toe-off lines can be dragged
  const hook = () => {
    const svg = plotOf();
    if (!svg || svg.dataset.editable) return;
    svg.dataset.editable = '1';
    svg.style.cursor = 'crosshair';
    svg.style.touchAction = 'none';
    const xs = () => (svg.scale ? svg.scale('x') : null);
    const toPx = (e) => {
      const r = svg.getBoundingClientRect();
      return (e.clientX - r.left) * ((+svg.getAttribute('width') || r.width) / r.width);
    };
    let drag = null, dragged = false;
    svg.addEventListener('pointerdown', (e) => {
      const x = xs();
      if (!x || !x.apply) return;
      const px = toPx(e);
      for (const [el, label] of [[onset, 'edit-onset'], [toe, 'edit-toe-off']]) {
        const v = val(el);
        if (Number.isFinite(v) && Math.abs(x.apply(v) - px) <= 6) {
          drag = { el, lines: svg.querySelectorAll(`[aria-label="${label}"]`) };
          dragged = false;
          svg.setPointerCapture(e.pointerId);
          e.preventDefault();
          return;
        }
      }
    });
    svg.addEventListener('pointermove', (e) => {
      const x = xs();
      if (!drag || !x || !x.invert) return;
      const px = toPx(e), t = x.invert(px);
      if (!Number.isFinite(t) || t < 0) return;
      dragged = true;
      drag.el.value = t.toFixed(4);
      for (const l of drag.lines) { l.setAttribute('x1', px); l.setAttribute('x2', px); }
    });
    svg.addEventListener('pointerup', () => {
      if (!drag) return;
      drag = null;
      if (dragged) redraw();
    });
    svg.addEventListener('click', (e) => {
      if (dragged) { dragged = false; return; } // the end of a drag, not a click
      const x = xs();
      if (!x || !x.invert) return;
      const t = x.invert(toPx(e));
      if (!Number.isFinite(t) || t < 0) return;
      (mode.value === 'onset' ? onset : toe).value = t.toFixed(4);
      if (mode.value === 'onset') mode.value = 'toe_off';
      redraw();
    });
  };
  if (zoomEl) new MutationObserver(hook).observe(zoomEl, { childList: true, subtree: true });
  const el = h('section.card#event-editor', h('h3', 'Correct the events'),
    h('p.muted', 'Choose the strike above, click the plot to set its onset, then its toe-off (or type them), and save; or delete a false strike, or add a missed one with these events. Every change is kept as an edit and applied again whenever the trial is re-analysed.'),
    forces ? null : h('p.muted', 'No force series: type the times.'),
    h('div.row', h('label', 'a click sets ', mode), h('label', 'onset (s) ', onset), h('label', 'toe-off (s) ', toe), h('label', 'plate ', plate)),
    h('div.row',
      h('button.primary#ev-save', { type: 'button', on: { click: () => {
        const s = cur();
        if (!s) return;
        const body = { action: 'move', strike_id: s.id };
        if (Math.abs(val(onset) - T0 - s.onset) > 1e-6) body.onset = val(onset) - T0;
        const t = val(toe) - T0;
        if (Number.isFinite(t) && !(Math.abs(t - toeOf(s)) < 1e-6)) body.toe_off = t;
        if (plateOf() !== (s.plate ?? null)) body.plate = plateOf();
        if (Object.keys(body).length === 2) { msg.replaceChildren(h('span.muted', 'nothing changed')); return; }
        send(body, `strike ${s.n}: new events`);
      } } }, 'Save events'),
      h('button.danger#ev-delete', { type: 'button', on: { click: () => {
        const s = cur();
        if (!s || !confirm(`Delete strike ${s.n} (${s.foot}, ${fmt(s.onset + T0, 4)} s) as a false strike? It can be brought back by undoing the edit.`)) return;
        send({ action: 'delete', strike_id: s.id }, `strike ${s.n} deleted`);
      } } }, 'Delete strike'),
      h('label', 'foot ', foot),
      h('button#ev-add', { type: 'button', on: { click: () => {
        const body = { action: 'add', foot: foot.value, onset: val(onset) - T0, toe_off: Number.isFinite(val(toe)) ? val(toe) - T0 : null, plate: plateOf() };
        send(body, 'strike added');
      } } }, 'Add strike with these events')),
    msg);
  return { el, select, pending: () => ({ onset: val(onset), toe_off: val(toe) }) };
}

/** The trial's edits, what the last analysis made of each, and undo. */
async function editsPanel(trial, main, params) {
  let edits = [];
  try { edits = await api.listEdits(trial.id); } catch { /* an older server */ }
  const unmatched = edits.filter((e) => !e.matched).length;
  const describe = (e) => {
    if (e.action === 'exclude') return e.excluded ? 'excluded' : 'included';
    if (e.action === 'label') return `label ${e.label || 'removed'}`;
    if (e.action === 'delete') return 'deleted (false strike)';
    if (e.action === 'accept') return 'accepted although implausible';
    const parts = [];
    if (Number.isFinite(e.new_onset)) parts.push(`onset ${fmt(e.new_onset, 4)} s`);
    if (Number.isFinite(e.new_toe_off)) parts.push(`toe-off ${fmt(e.new_toe_off, 4)} s`);
    if (e.plate_changed) parts.push(e.new_plate == null ? 'no plate' : `plate ${e.new_plate}`);
    return `${e.action === 'add' ? 'added' : 'moved'}: ${parts.join(', ')}`;
  };
  const table = dataTable({
    title: 'Edits', name: `trial-${trial.id}-edits`, rows: edits, empty: 'No edits: the strikes are as the analysis found them.',
    rowAttrs: (e) => ({ class: e.matched ? null : 'unmatched', dataset: { edit: e.id } }),
    columns: [
      { key: 'id', label: 'edit', num: true, fmt: (v) => v },
      { key: 'foot', label: 'foot' }, { key: 'onset', label: 'strike onset (s)', num: true },
      { key: 'action', label: 'change', cell: (e) => h('span', describe(e)), csv: (e) => describe(e) },
      { key: 'matched', label: 'applied', cell: (e) => h('span', { class: e.matched ? 'okmsg' : 'error' }, e.matched ? 'yes' : 'no'), csv: (e) => (e.matched ? 1 : 0) },
      { key: 'note', label: 'note', wrap: true, cell: (e) => h('span.muted', e.note || '') },
      { key: 'user', label: 'by', fmt: (v) => v || '–' }, { key: 'created', label: 'when', fmt: (v) => (v ? String(v).replace('T', ' ').slice(0, 16) : '') },
      { key: 'undo', label: '', cell: (e) => h('button.small', { type: 'button', 'aria-label': `undo edit ${e.id}`, on: { click: async () => {
        if (!confirm(`Undo edit ${e.id} (${describe(e)})? The trial is re-analysed without it.`)) return;
        try { await api.deleteEdit(trial.id, e.id); toast(`edit ${e.id} undone`); render(main, params); } catch (err) { toast(err.message); }
      } } }, 'undo'), csv: () => '' },
    ],
  });
  return h('section#edits', h('h2', 'Edits of the lab'),
    unmatched ? h('p.error#edits-unmatched', `${unmatched} edit${unmatched === 1 ? '' : 's'} found no strike in the last analysis: kept, not applied (undo them, or edit the strike again).`) : null,
    table.el);
}
