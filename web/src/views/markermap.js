// views/markermap.js: the marker map editor (#/markermap?subject=ID, or
// ?scope=lab[&map=ID] for the lab's maps): the file's labels of a chosen
// trial on one side, the 13 model points with their method and label
// pickers (offsets where the method takes one) on the other, a stick-figure
// preview of one frame built from the map as edited (not yet saved), save,
// then re-analyse the trials the map concerns with what came out (strikes
// per variant, fit RMS) before and after. The server checks the map with the
// parser of `strikelab analyze --map` and says which point and label is wrong.
import * as api from '../api.js';
import { h, fmt, errorBox, toast } from '../dom.js';
import { chart } from '../charts/chart.js';
import { stickPlot } from '../charts/stick.js';
import { dataTable } from '../table.js';
import { COMPLETE_STRIKE, LIMITS, TABLE4, VARIANTS } from '../model.js';
import {
  methodOf, methodsFor, rowsOf, docOf, labelsOf, previewPoints, sagittal, guessProgression,
} from '../markermap.js';

const clone = (x) => JSON.parse(JSON.stringify(x));

// The editor's state (ed): the page's scope (lab, subject), the stored map,
// the trials shown, the labels of the chosen trial and frame (GET
// /trials/{id}/labels) and its subject's static trial, the rows being
// edited, and the page's elements. Each part below takes it.

/** The page's heading and what the map is for. */
function intro(main, lab, subject) {
  main.replaceChildren(h('h1', lab ? 'Lab marker map' : `Marker map · ${subject.code}`));
  main.append(h('p.muted', lab
    ? 'The lab default is used for every subject without a map of its own (an upload may name another map). '
    : `${subject.code}'s map overrides the lab default for this subject's trials (an upload may name another map). `,
  h('a', { href: lab ? '#/subjects' : `#/subjects/${subject.id}` }, lab ? 'Subjects' : `back to ${subject.code}`)));
}

/** The state and the elements of the editor. */
function editorState(lab, subject, maps, stored, trials, allTrials) {
  const ed = {
    lab, subject, maps, stored, trials, allTrials,
    labels: null, // GET /trials/{id}/labels
    // the subject's static trial's labels (landmarks only it carries: L_hip,
    // R_lat_knee) are offered too: the analysis reads them from the static trial
    staticLabels: [], staticTrial: null,
    preset: null, rows: null,
  };
  ed.points = () => (ed.labels ? ed.labels.points : Object.keys((ed.stored && ed.stored.map) || {}));
  ed.trialSel = h('select#mm-trial', trials.map((t) => h('option', { value: t.id }, `trial ${t.id} · ${t.subject_code} · ${t.condition}${t.tags && t.tags.length ? ' · ' + t.tags.join(',') : ''}`)));
  ed.frameIn = h('input#mm-frame', { type: 'number', min: 0, step: 1, style: 'width:6rem' });
  ed.frameInfo = h('span.muted#mm-frame-info');
  ed.sourceMsg = h('p#mm-source');
  ed.labelsBox = h('div#mm-labels');
  ed.pointsBox = h('div#mm-points');
  ed.fig = chart({ title: 'Preview: the map on one frame', size: 'tall', name: 'markermap-preview' });
  ed.nameIn = h('input#mm-name', { required: true, maxlength: 64, value: stored ? stored.name : (lab ? 'lab map' : `${subject.code} map`) });
  ed.defaultIn = h('input#mm-default', { type: 'checkbox', style: 'justify-self:start;width:auto', checked: stored ? stored.default : !maps.some((m) => m.default) });
  ed.saveMsg = h('div#mm-save-msg', { 'aria-live': 'polite' });
  ed.resultBox = h('div#mm-result', { 'aria-live': 'polite' });
  return ed;
}

function startFrom(ed, doc) {
  const r = rowsOf(clone(doc || {}), ed.points());
  ed.preset = r.preset;
  ed.rows = r.rows;
}

/** The chosen trial's labels in the chosen frame, and where the map comes from. */
async function loadLabels(ed) {
  const tid = +ed.trialSel.value;
  if (!tid) return;
  const f = ed.frameIn.value === '' ? undefined : +ed.frameIn.value;
  try {
    ed.labels = await api.trialLabels(tid, f);
  } catch (e) {
    ed.labelsBox.replaceChildren(errorBox(e, 'labels'));
    return;
  }
  const { labels, stored, lab, subject } = ed;
  await loadStaticLabels(ed, tid);
  ed.frameIn.max = labels.nframes - 1;
  ed.frameIn.value = labels.frame;
  ed.frameInfo.textContent = `of ${labels.nframes} (t = ${fmt(labels.time, 4)} s)`;
  if (!ed.rows) startFrom(ed, stored ? stored.map : labels.detected.map);
  const used = labels.map_used;
  ed.sourceMsg.replaceChildren(
    stored ? `Editing the stored map "${stored.name}" (updated ${stored.updated}${stored.updated_by ? ' by ' + stored.updated_by : ''}). ` : `No map stored ${lab ? 'for the lab' : 'for ' + subject.code}: starting from the marker set detected in this file, ${labels.detected.marker_set} (${labels.detected.labels_used} of its ${labels.detected.set_size} labels). `,
    `This trial's next analysis uses: ${used.source === 'detected' ? 'the detected set ' + used.name : `${used.source} map "${used.name}"`}.`);
  drawAll(ed);
}

/** The static trial of the shown trial's subject (the newest with files). */
async function loadStaticLabels(ed, tid) {
  ed.staticLabels = [];
  ed.staticTrial = null;
  const t = ed.trials.find((x) => x.id === tid);
  let pool = ed.allTrials;
  if (ed.lab && t) pool = await api.listTrials({ subject_id: t.subject_id }).catch(() => []);
  const st = pool.filter((x) => x.kind === 'static' && x.nfiles > 0).sort((a, b) => b.id - a.id)[0];
  if (!st) return;
  try {
    const sl = await api.trialLabels(st.id);
    const run = new Set(ed.labels.labels.map((l) => l.name));
    ed.staticTrial = st;
    ed.staticLabels = sl.labels.filter((l) => !run.has(l.name)).map((l) => ({ name: l.name, static_only: true }));
  } catch { /* the static trial's file is unreadable: its analysis says so */ }
}

function labelOptions(ed, current) {
  const { labels, staticLabels, staticTrial } = ed;
  const names = labels ? [...labels.labels, ...staticLabels].map((l) => l.name) : [];
  const opts = [h('option', { value: '' }, '–')];
  for (const l of labels ? labels.labels : []) opts.push(h('option', { value: l.name, selected: l.name === current }, l.name + (l.position ? '' : ' (not seen in this frame)')));
  if (staticLabels.length) opts.push(h('optgroup', { label: `static trial ${staticTrial.id} only` }, staticLabels.map((l) => h('option', { value: l.name, selected: l.name === current, dataset: { static: '1' } }, l.name + ' (static trial)'))));
  if (current && !names.includes(current)) opts.push(h('option', { value: current, selected: true }, current + ' (not in this file)'));
  return opts;
}

/** The file's labels: seen in this frame or not, and which points use each. */
function drawLabels(ed) {
  const { labels, staticLabels, staticTrial, rows } = ed;
  const use = new Map();
  for (const p of ed.points()) for (const l of labelsOf(rows[p])) use.set(l, [...(use.get(l) || []), p]);
  const t = dataTable({
    title: 'File labels', name: 'markermap-labels', showTitle: false,
    columns: [
      { key: 'name', label: 'label' },
      { key: 'seen', label: 'in this frame', cell: (l) => h('span', { class: l.position ? '' : 'muted' }, l.static_only ? `static trial ${staticTrial.id} only` : l.position ? 'seen' : 'not seen'), csv: (l) => (l.static_only ? 'static trial only' : l.position ? 'seen' : 'not seen') },
      { key: 'used', label: 'used by', cell: (l) => h('span', (use.get(l.name) || []).join(', ') || h('span.muted', 'unused')), csv: (l) => (use.get(l.name) || []).join(' ') },
    ],
    rows: labels ? [...labels.labels, ...staticLabels.map((l) => ({ ...l, position: null }))] : [],
    rowAttrs: (l) => (l.static_only ? { class: 'static-only', dataset: { static: '1' } } : {}),
  });
  const missing = [...use.keys()].filter((l) => !labels.labels.some((x) => x.name === l) && !staticLabels.some((x) => x.name === l));
  ed.labelsBox.replaceChildren(t.el);
  if (missing.length) ed.labelsBox.append(h('p.error#mm-missing', `Labels the map names that this file lacks: ${missing.join(', ')}`));
}

/** One model point's row: its method and the label pickers of the method's slots. */
function pointRow(ed, p) {
  const r = ed.rows[p];
  const id = `mm-${p}`;
  const sel = h('select', { id: id + '-method', 'aria-label': `${p}: method`, on: { change: (e) => { r.method = e.target.value; drawAll(ed); } } },
    methodsFor(p, !!ed.preset).map((m) => h('option', { value: m, selected: m === r.method }, methodOf(m).label)));
  const pickers = [];
  const method = methodOf(r.method) || { slots: [] };
  const slots = method.slots;
  const total = {}, lastOf = {}, counts = { labels: 0, first: 0, second: 0 };
  slots.forEach(([key, , n], i) => { total[key] = (total[key] || 0) + n; lastOf[key] = i; });
  slots.forEach(([key, name, n], si) => {
    // the last slots of a kind take any labels the map has beyond them
    const cap = n + (si === lastOf[key] ? Math.max(0, r[key].length - total[key]) : 0);
    // groups of many slots show the filled ones and one more (3 for a cluster)
    const filled = r[key].slice(counts[key], counts[key] + cap).filter((x) => x).length;
    const m = cap <= 2 ? cap : Math.min(cap, Math.max(key === 'labels' ? 1 : 3, filled + 1));
    for (let i = 0; i < m; i++) {
      const k = counts[key] + i;
      const label = m > 1 ? `${name} ${i + 1}` : name;
      pickers.push(h('label.mm-slot', h('span.muted', label),
        h('select', { 'aria-label': `${p}: ${label}`, dataset: { point: p, slot: `${key}:${k}` }, on: { change: (e) => { r[key][k] = e.target.value; drawAll(ed); } } }, labelOptions(ed, r[key][k]))));
    }
    counts[key] += cap;
  });
  if (method.offset) {
    pickers.push(h('label.mm-slot', h('span.muted', 'offset (mm)'),
      h('input', { type: 'number', step: 0.5, min: 0.5 - LIMITS.map.offset_mm.max_abs_below, max: LIMITS.map.offset_mm.max_abs_below - 0.5, value: r.offset_mm, style: 'width:5rem', 'aria-label': `${p}: medial offset (mm)`, on: { change: (e) => { r.offset_mm = +e.target.value; drawAll(ed); } } })));
  }
  return h('tr', { dataset: { point: p } }, h('th', { scope: 'row' }, h('label', { for: id + '-method' }, p)), h('td', sel), h('td', h('div.mm-slots', pickers)));
}

function drawPoints(ed) {
  ed.pointsBox.replaceChildren();
  ed.pointsBox.append(h('table.mm-points', h('thead', h('tr', h('th', { scope: 'col' }, 'model point'), h('th', { scope: 'col' }, 'method'), h('th', { scope: 'col' }, 'labels'))),
    h('tbody', ed.points().map((p) => pointRow(ed, p)))));
  if (ed.preset) ed.pointsBox.append(h('p.muted', `This map starts from the preset ${ed.preset}: points "from the preset" keep the preset's labels.`));
}

/** The stick figure of the frame from the map as edited. */
function drawPreview(ed) {
  const { labels } = ed;
  if (!labels) return;
  const pos = Object.fromEntries(labels.labels.map((l) => [l.name, l.position]));
  const v = labels.vertical_axis;
  const g = labels.progression_axis ?? guessProgression(pos, v);
  const sign = labels.progression_sign ?? 1;
  const lengths = { head: TABLE4.head && TABLE4.head.length, forearm: TABLE4.forearm_r && TABLE4.forearm_r.length };
  const pv = previewPoints(ed.rows, ed.points(), pos, { vertical: v, lengths });
  const pts = {};
  for (const [p, x] of Object.entries(pv.points)) pts[p] = sagittal(x, v, g, sign);
  const markers = labels.labels.filter((l) => l.position).map((l) => { const s = sagittal(l.position, v, g, sign); return { name: l.name, x: s[0], y: s[1] }; });
  const missing = ed.points().filter((p) => !pts[p]);
  ed.fig.update((w, ht) => stickPlot({ width: w, height: ht, points: pts, foot: null, labels: true, markers }),
    `frame ${labels.frame} of trial ${labels.trial_id}; grey dots: the file's markers. ` +
    (pv.approx.size ? `Approximate in the preview: ${[...pv.approx].join(', ')} (static and functional centres, estimated points and lateral offsets are computed by the analysis). ` : '') +
    (missing.length ? `Not drawn (no position in this frame): ${missing.join(', ')}.` : ''));
}

function drawAll(ed) {
  if (!ed.rows) return;
  drawLabels(ed);
  drawPoints(ed);
  drawPreview(ed);
}

/** Save (POST, then PUT); a refused point's row is marked and focused. */
async function save(ed) {
  const { lab, subject } = ed;
  ed.saveMsg.replaceChildren();
  const body = { name: ed.nameIn.value.trim(), map: docOf(ed.preset, ed.rows, ed.points()) };
  if (lab) body.default = ed.defaultIn.checked;
  try {
    if (ed.stored) ed.stored = await api.replaceMarkerMap(ed.stored.id, body);
    else ed.stored = await api.createMarkerMap(lab ? body : { ...body, subject_id: subject.id });
    const stored = ed.stored;
    ed.delBtn.disabled = false;
    ed.saveBtn.textContent = 'Save changes';
    await loadLabels(ed); // what the trial's next analysis uses, said before "saved"
    ed.saveMsg.replaceChildren(h('p.okmsg#mm-saved', `saved: "${stored.name}" (map ${stored.id}, ${stored.scope}${stored.default ? ', lab default' : ''}). Re-analyse to use it.`));
    toast('marker map saved');
  } catch (e) {
    ed.saveMsg.replaceChildren(errorBox(e, 'not saved'));
    if (e.field && e.field.startsWith('map.')) {
      const tr = ed.pointsBox.querySelector(`tr[data-point="${e.field.slice(4)}"]`);
      if (tr) { tr.classList.add('mm-bad'); tr.querySelector('select')?.focus(); }
    }
  }
}

function deleteButton(ed, main) {
  const { lab, subject } = ed;
  return h('button.danger#mm-delete', { type: 'button', disabled: !ed.stored, on: { click: async () => {
    const stored = ed.stored;
    if (!stored || !confirm(`Delete the marker map "${stored.name}"? Trials fall back to ${lab ? 'the detected set' : 'the lab default'} at their next analysis.`)) return;
    try {
      await api.deleteMarkerMap(stored.id);
      toast('marker map deleted');
      const next = lab ? '#/markermap?scope=lab' : `#/markermap?subject=${subject.id}`;
      if (location.hash !== next) location.hash = next;
      else await render(main, lab ? { scope: 'lab' } : { subject: String(subject.id) });
    } catch (e) { ed.saveMsg.replaceChildren(errorBox(e, 'not deleted')); }
  } } }, 'Delete map');
}

/** A trial's strikes (ok), strikes with indicators per variant, fit RMS and map used. */
async function summary(tid) {
  const t = await api.getTrial(tid);
  const strikes = await api.listStrikes({ trial_id: tid, excluded: 'all' });
  const per = {};
  for (const v of VARIANTS) per[v] = strikes.filter((s) => s.indicators && s.indicators[v] && s.indicators[v].Tc != null).length;
  const used = t.processing && t.processing.params && t.processing.params.marker_map_used;
  return {
    n: strikes.length, ok: strikes.filter((s) => s.status === COMPLETE_STRIKE.ok_status).length, per,
    rms: t.quality ? t.quality.rms_residual_total_mm : null,
    map: used ? (used.source === 'detected' ? `detected ${used.name}` : `${used.source}: ${used.name}`) : '–',
  };
}

/** The re-analysis's before → after table. */
function reanalysisTable(out) {
  const cols = [
    { key: 'trial', label: 'trial', cell: (r) => h('a', { href: `#/trial/${r.trial}` }, String(r.trial)), csv: (r) => r.trial },
    { key: 'map', label: 'map used', cell: (r) => h('span', r.error ? h('span.error', r.error) : r.after.map), csv: (r) => (r.error ? r.error : r.after.map) },
    { key: 'strikes', label: 'strikes (ok)', num: true, cell: (r) => h('span', r.error ? '' : `${r.before.n} (${r.before.ok}) → ${r.after.n} (${r.after.ok})`), csv: (r) => (r.error ? '' : `${r.after.n} (${r.after.ok})`) },
    ...VARIANTS.map((v) => ({ key: v, label: v, num: true, cell: (r) => h('span', r.error ? '' : `${r.before.per[v]} → ${r.after.per[v]}`), csv: (r) => (r.error ? '' : r.after.per[v]) })),
    { key: 'rms', label: 'fit RMS (mm)', num: true, cell: (r) => h('span', { dataset: { before: r.error ? '' : r.before.rms, after: r.error ? '' : r.after.rms } }, r.error ? '' : `${fmt(r.before.rms, 4)} → ${fmt(r.after.rms, 4)}`), csv: (r) => (r.error ? '' : r.after.rms) },
    { key: 'unmatched', label: 'edits not matched', num: true, fmt: (v) => v ?? '' },
  ];
  return dataTable({ title: 'Re-analysis: before → after', name: 'markermap-reanalysis', columns: cols, rows: out });
}

/** Re-analyse the trials the map concerns, one at a time, before → after. */
function reanalyseButton(ed) {
  const { lab, subject, trials } = ed;
  const reBtn = h('button.primary#mm-reanalyse', { type: 'button', on: { click: async () => {
    const todo = trials.map((t) => t.id);
    if (lab && !confirm(`Re-analyse all ${todo.length} trials with files? Subjects with their own map keep it.`)) return;
    reBtn.disabled = true;
    ed.resultBox.replaceChildren(h('p.loading', `Re-analysing ${todo.length} trial${todo.length === 1 ? '' : 's'}…`));
    const out = [];
    for (const tid of todo) {
      const row = { trial: tid };
      try {
        row.before = await summary(tid);
        const r = await api.reanalyseTrial(tid);
        row.after = await summary(tid);
        row.unmatched = r.unmatched_edits || 0;
      } catch (e) { row.error = e.message; }
      out.push(row);
    }
    reBtn.disabled = false;
    ed.resultBox.replaceChildren(h('p.muted', 'Strikes with indicators per model variant, and the kinematic fit residual, before → after. Edits of the strikes are replayed as always.'), reanalysisTable(out).el);
    toast('re-analysed');
  } } }, lab ? 'Re-analyse every trial' : `Re-analyse ${subject.code}'s trials`);
  return reBtn;
}

/** The cards: trial shown, labels and points, preview and save, re-analyse. */
function layout(ed, main) {
  const { lab, subject, trials, stored } = ed;
  main.append(
    h('section.card#mm-source-card', h('h2', 'Trial shown'),
      h('div.row', h('label', { for: 'mm-trial' }, 'trial'), ed.trialSel, h('label', { for: 'mm-frame' }, 'frame'), ed.frameIn, ed.frameInfo,
        h('button.small', { type: 'button', on: { click: () => { startFrom(ed, ed.labels.detected.map); drawAll(ed); } } }, 'Start from the detected set'),
        stored ? h('button.small', { type: 'button', on: { click: () => { startFrom(ed, ed.stored.map); drawAll(ed); } } }, 'Back to the stored map') : null),
      ed.sourceMsg),
    h('div.grid2.mm-cols',
      h('section.card', h('h2', 'File labels'), ed.labelsBox),
      h('section.card', h('h2', 'Model points'), ed.pointsBox)),
    h('div.grid2',
      ed.fig.el,
      h('section.card', h('h2', 'Save'),
        h('div.form', h('label', { for: 'mm-name' }, 'name'), ed.nameIn,
          lab ? [h('label', { for: 'mm-default' }, 'lab default'), ed.defaultIn] : null),
        h('div.row', ed.saveBtn, ed.delBtn),
        ed.saveMsg)),
    h('section.card#mm-reanalyse-card', h('h2', 'Re-analyse'),
      h('p.muted', lab ? 'Runs the analysis again on every trial with files (one at a time).' : `Runs the analysis again on ${subject.code}'s ${trials.length} trial${trials.length === 1 ? '' : 's'} with files.`),
      h('div.row', ed.reBtn), ed.resultBox));
}

export async function render(main, params) {
  const lab = params.scope === 'lab' || !params.subject;
  const subject = lab ? null : await api.getSubject(params.subject);
  intro(main, lab, subject);
  // the stored map being edited: the subject's, or the chosen / default lab map
  const maps = await api.listMarkerMaps(lab ? { scope: 'lab' } : { subject_id: subject.id });
  const stored = lab ? (maps.find((m) => String(m.id) === String(params.map)) || (params.map === 'new' ? null : maps.find((m) => m.default)) || null) : (maps[0] || null);
  const trials = (await api.listTrials(lab ? {} : { subject_id: subject.id })).filter((t) => t.kind !== 'static' && t.nfiles > 0);
  if (lab) main.append(labMapsCard(maps, stored));
  if (!trials.length) {
    main.append(h('section.card', h('h2', 'No trial to show'),
      h('p', lab ? 'Upload a trial first: the editor shows a file\'s labels.' : `${subject.code} has no trial with files yet: `,
        lab ? null : h('a', { href: '#/upload' }, 'upload one'), '.')));
    if (!stored) return;
  }
  const allTrials = lab ? [] : await api.listTrials({ subject_id: subject.id }).catch(() => []);
  const ed = editorState(lab, subject, maps, stored, trials, allTrials);
  ed.delBtn = deleteButton(ed, main);
  ed.reBtn = reanalyseButton(ed);
  ed.saveBtn = h('button.primary#mm-save', { type: 'button', on: { click: () => save(ed) } }, stored ? 'Save changes' : 'Save map');
  layout(ed, main);
  ed.trialSel.addEventListener('change', () => { ed.frameIn.value = ''; loadLabels(ed); });
  ed.frameIn.addEventListener('change', () => loadLabels(ed));
  if (trials.length) await loadLabels(ed);
  else if (stored) { startFrom(ed, stored.map); drawPoints(ed); }
}

function labMapsCard(maps, current) {
  const t = dataTable({
    title: 'Lab marker maps', name: 'lab-marker-maps', showTitle: false,
    columns: [
      { key: 'name', label: 'name', cell: (m) => h('a', { href: `#/markermap?scope=lab&map=${m.id}`, 'aria-current': current && current.id === m.id ? 'true' : null }, m.name), csv: (m) => m.name },
      { key: 'default', label: 'default', cell: (m) => h('span', m.default ? 'yes' : ''), csv: (m) => (m.default ? 'yes' : '') },
      { key: 'updated', label: 'updated' }, { key: 'updated_by', label: 'by', fmt: (v) => v || '–' },
      { key: 'trials', label: 'uploads naming it', num: true, fmt: (v) => v },
    ],
    rows: maps, empty: 'No lab map stored: trials use the marker set detected in their labels.',
  });
  return h('section.card#mm-lab-maps', h('h2', 'Lab maps'), t.el, h('div.row', h('a.button', { href: '#/markermap?scope=lab&map=new' }, 'New lab map')));
}
