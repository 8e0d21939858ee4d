// views/upload.js: the Upload page. Drop one or more files (C3D, TRC + MOT,
// CSV) with the trial's metadata. Each C3D becomes its own trial; the other
// files are paired by name stem (pairFiles: Run_3.trc with Run_3_grf.mot,
// suffixes like _grf, _forces, _markers stripped, and the RBDS dataset's
// runT25markers / runT25forces), each pair its own trial. A file named as a
// static trial (RBDS001static.txt, s02_static.c3d) becomes a trial of kind
// static, sent first.
// A file whose SHA-256 is already stored is shown with where (trial,
// subject), to skip (the default) or keep. After a batch the files that were
// stored leave the list, so a new choice or a second press never sends them
// again; every POST carries an Idempotency-Key. Files go one per request as the raw
// body (api.uploadFile); each file's bar shows the bytes sent, then
// "analysing" while the server stores and analyses it, then its result; the
// overall bar counts bytes sent. Errors name the file and the server's message.
import * as api from '../api.js';
import { h, errorBox } from '../dom.js';
import { conditionInput } from './common.js';
import { LIMITS, patternNames } from '../model.js';

const EXT = /\.(c3d|trc|mot|sto|csv|txt)$/i;
const SUFFIX = /[ _.-](grf|grfs|force|forces|forceplate|forceplates|fp|plates?|analog|markers?|marker_data|kin|kinematics|trc|mot|points|traj|trajectories)$/i;

/** The stem a file is paired by: the name without its extension and
 *  without suffixes naming the content (Run_3_grf.mot -> run_3). */
// the RBDS dataset (Fukuchi et al. 2017) writes them without a separator:
// RBDS001runT25markers.txt + RBDS001runT25forces.txt
const RBDS_SUFFIX = /^(rbds\d+.*?)(markers|forces)$/i;
export function fileStem(name) {
  let s = name.replace(/\.[^.]+$/, '');
  for (let i = 0; i < 3 && SUFFIX.test(s); i++) s = s.replace(SUFFIX, '');
  s = s.replace(RBDS_SUFFIX, '$1');
  return s.toLowerCase();
}

/** A static calibration trial by its name (RBDS001static.txt,
 *  subject02_static.c3d, Cal 01.c3d is not): its trial is created with kind
 *  "static" and sent before the running trials, which use it. */
export const isStatic = (name) => /(^|[ _.-]|\d)static$/i.test(name.replace(/\.[^.]+$/, ''));

/** A file of at most this many frames is guessed static (the server's
 *  messages.c says the same of a running trial that short): GET /model
 *  limits.trial.static_frames. */
const staticFrames = () => LIMITS.trial.static_frames.max;

/** The frames a file holds, from its header where it has one: a C3D's
 *  first and last frame (header words 4 and 5), a TRC's NumFrames (its
 *  third line), else its data lines (RBDS text, CSV: one header line).
 *  null where it cannot tell. bytes: the file's first bytes (Uint8Array),
 *  size: the whole file's. */
export function countFrames(name, bytes, size) {
  if (/\.c3d$/i.test(name)) {
    if (bytes.length < 12 || bytes[1] !== 0x50) return null;
    // the processor type (parameter section's 4th byte: 84 Intel, 85 DEC, 86 MIPS big-endian)
    const pstart = (bytes[0] - 1) * 512;
    const be = bytes.length > pstart + 3 && bytes[pstart + 3] === 86;
    const u16 = (o) => (be ? (bytes[o] << 8) | bytes[o + 1] : bytes[o] | (bytes[o + 1] << 8));
    const first = u16(6), last = u16(8);
    return last >= first ? last - first + 1 : null;
  }
  const text = new TextDecoder().decode(bytes);
  if (/\.trc$/i.test(name)) {
    const l = text.split(/\r?\n/);
    const n = l.length > 2 ? parseInt(l[2].split(/[\t,]/)[2], 10) : NaN;
    return Number.isFinite(n) ? n : null;
  }
  if (/\.(txt|csv)$/i.test(name) && bytes.length >= size) { // read whole: count its data lines
    const rows = text.split(/\r?\n/).filter((x) => x.trim() && !x.startsWith('#'));
    return rows.length > 1 ? rows.length - 1 : null;
  }
  return null;
}

/** Running or static, guessed from the name and the frames: {kind, why}. */
export function guessKind(name, frames) {
  if (isStatic(name)) return { kind: 'static', why: 'its name says static' };
  if (Number.isFinite(frames) && frames <= staticFrames()) return { kind: 'static', why: `${frames} frame${frames === 1 ? '' : 's'}: too short to be running` };
  return { kind: 'running', why: Number.isFinite(frames) ? `${frames} frames` : '' };
}

const isKin = (n) => /\.(trc|csv|txt)$/i.test(n) && !/force|grf/i.test(n);
const isForce = (n) => /\.(mot|sto)$/i.test(n) || (/\.(csv|txt)$/i.test(n) && /force|grf/i.test(n));

/** Trials from a list of names (or {file: {name}} rows, via key): each C3D
 *  alone; the others grouped by stem; what is left alone, one kinematics
 *  and one force file, form one trial (the old behaviour for two files of
 *  unrelated names). Returns arrays of the items, in drop order. */
export function pairFiles(list, key = (x) => x) {
  const c3d = list.filter((x) => /\.c3d$/i.test(key(x))).map((x) => [x]);
  const byStem = new Map();
  for (const x of list) {
    if (/\.c3d$/i.test(key(x))) continue;
    const st = fileStem(key(x));
    if (!byStem.has(st)) byStem.set(st, []);
    byStem.get(st).push(x);
  }
  const groups = [...byStem.values()];
  const single = groups.filter((g) => g.length === 1 && !isStatic(key(g[0])));
  const kin = single.filter((g) => isKin(key(g[0]))), force = single.filter((g) => isForce(key(g[0])));
  if (kin.length === 1 && force.length === 1) {
    kin[0].push(force[0][0]);
    groups.splice(groups.indexOf(force[0]), 1);
  }
  // static trials first: the running trials of the batch are analysed with them
  const all = [...c3d, ...groups];
  return [...all.filter((g) => g.every((x) => isStatic(key(x)))), ...all.filter((g) => !g.every((x) => isStatic(key(x))))];
}

/** What the analysis said of a trial: its messages in words (server/http/messages.c), else its reason. */
const saysOf = (t) => ((t.quality && t.quality.messages) || []).map((m) => m.text).join(' ') || t.reason || '';

const newKey = () => (globalThis.crypto && crypto.randomUUID ? crypto.randomUUID() : `${Date.now()}-${Math.random().toString(16).slice(2)}`);

/** SHA-256 of a File as hex, or null where the browser has no WebCrypto
 *  (plain http to another host than localhost). */
async function sha256(file) {
  if (!globalThis.crypto || !crypto.subtle) return null;
  const d = await crypto.subtle.digest('SHA-256', await file.arrayBuffer());
  return [...new Uint8Array(d)].map((b) => b.toString(16).padStart(2, '0')).join('');
}
const mb = (n) => (n < 1048576 ? (n / 1024).toFixed(n < 10240 ? 1 : 0) + ' kB' : (n / 1048576).toFixed(1) + ' MB');

// The page's state (u): the subjects, the form's fields, the files chosen
// (rows: file, key, kind, skip, status, bar, msg, dup) and whether a batch is
// being sent. Each part below takes it.

/** The trial's metadata fields and the analysis settings stored with it. */
async function metadataFields(u, params) {
  const { subjects } = u;
  // ?subject=ID (the subject page's upload link) preselects that subject
  u.subj = h('select#up-subject', { required: true }, subjects.map((s) => h('option', { value: s.id, selected: String(s.id) === String(params.subject) }, s.code + (s.name ? ' · ' + s.name : ''))));
  // free text (e.g. "treadmill 5% incline", "fatigued"), suggestions from the stored trials
  u.cond = conditionInput({ id: 'up-condition', required: true, value: 'overground', placeholder: 'overground, treadmill, …' });
  const condition = u.cond.input;
  u.isTreadmill = () => /^treadmill/i.test(condition.value.trim());
  u.belt = h('input#up-belt', { type: 'number', step: 0.01, ...LIMITS.trial.belt_speed, placeholder: 'm/s', disabled: true });
  condition.addEventListener('input', () => { u.belt.disabled = !u.isTreadmill(); });
  u.footwear = h('input#up-footwear', { placeholder: 'e.g. barefoot, racing flat', maxlength: LIMITS.trial.footwear.max_length });
  u.pattern = h('select#up-pattern', [['', 'from the force plate'], ...patternNames().map((p) => [p, p])].map(([v, l]) => h('option', { value: v }, l)));
  u.tags = h('input#up-tags', { placeholder: 'comma separated' });
  u.notes = h('textarea#up-notes', { rows: 2, maxlength: LIMITS.trial.notes.max_length });
  // analysis settings stored with the trial (its page can change them later)
  u.walk = h('input#up-walking', { type: 'checkbox', style: 'justify-self:start;width:auto' });
  u.vaxis = h('select#up-vertical', [['', 'auto (from the data)'], ['x', 'X'], ['y', 'Y'], ['z', 'Z']].map(([v, l]) => h('option', { value: v }, l)));
  // the marker map: automatic (the subject's, else the lab default, else the
  // set detected in the file) or one of the lab's stored maps for this upload
  let maps = [];
  try { maps = await api.listMarkerMaps({ scope: 'lab' }); } catch (e) { maps = []; }
  u.mapSel = h('select#up-map', h('option', { value: '' }, 'automatic (subject\'s, lab default, or detected)'),
    maps.map((m) => h('option', { value: m.id }, m.name + (m.default ? ' (lab default)' : ''))));
}

/** The trial record of the form (POST /trials), with its settings. */
function metaOf(u) {
  const meta = {
    subject_id: +u.subj.value, condition: u.cond.input.value.trim() || 'overground',
    belt_speed: u.isTreadmill() && u.belt.value !== '' ? +u.belt.value : null,
    footwear: u.footwear.value, pattern: u.pattern.value,
    tags: u.tags.value.split(',').map((t) => t.trim()).filter(Boolean), notes: u.notes.value,
  };
  const settings = {};
  if (u.walk.checked) settings.analyse_walking = true;
  if (u.vaxis.value) settings.vertical_axis = u.vaxis.value;
  if (Object.keys(settings).length) meta.settings = settings;
  return meta;
}

function addFiles(u, list) {
  for (const f of list) {
    if (u.files.some((x) => x.file.name === f.name)) continue;
    const row = { file: f, key: newKey(), skip: false, status: h('span.muted', EXT.test(f.name) ? 'ready' : 'unknown type'), bar: h('progress', { max: 1, value: 0, 'aria-label': `progress of ${f.name}` }), msg: h('div.msg'), dup: h('div.dup') };
    u.files.push(row);
    row.kind = guessKind(f.name, null).kind;
    if (u.params.kind === 'static') { row.kind = 'static'; row.kindSet = true; } // the "add a static trial" link
    guessRow(u, row);
    checkDuplicate(u, row);
  }
  drawList(u);
}
/** Running or static: guessed from the file's name and frames, the person may change it. */
async function guessRow(u, row) {
  const f = row.file;
  let frames = null;
  try {
    const whole = /\.(txt|csv)$/i.test(f.name) && f.size <= 4 * 1048576;
    const buf = new Uint8Array(await (whole ? f : f.slice(0, 65536)).arrayBuffer());
    frames = countFrames(f.name, buf, whole ? f.size : Infinity);
  } catch { /* unreadable here: the server says */ }
  const g = guessKind(f.name, frames);
  row.frames = frames;
  row.guess = g;
  if (!row.kindSet) row.kind = g.kind;
  if (u.files.includes(row)) drawList(u);
}
/** A file already stored (same SHA-256): where, and skip (default) or keep. */
async function checkDuplicate(u, row) {
  let copies = [];
  try {
    const sha = await sha256(row.file);
    if (!sha) return;
    row.sha256 = sha;
    copies = await api.findFiles(sha);
  } catch { return; /* the upload answer says it too */ }
  if (!copies.length || !u.files.includes(row)) return;
  row.skip = true;
  const where = copies.slice(0, 3).map((c) => h('a', { href: `#/trial/${c.trial_id}` }, `trial ${c.trial_id} (subject ${c.subject_code}, ${c.name})`));
  const choice = h('select', { 'aria-label': `${row.file.name}: skip or keep`, on: { change: (e) => { row.skip = e.target.value === 'skip'; drawList(u); } } },
    h('option', { value: 'skip', selected: true }, 'skip it'), h('option', { value: 'keep' }, 'upload it again'));
  row.dup.replaceChildren(h('span.warn', 'already stored: '), ...where.flatMap((a, i) => (i ? [', ', a] : [a])), copies.length > 3 ? ` and ${copies.length - 3} more` : '', ' · ', choice);
  drawList(u);
}
// static trials first: the running trials of the batch are analysed with them
const groupKind = (g) => (g.every((f) => f.kind === 'static') ? 'static' : 'running');
function groups(u) {
  const gs = pairFiles(u.files, (f) => f.file.name);
  return [...gs.filter((g) => groupKind(g) === 'static'), ...gs.filter((g) => groupKind(g) !== 'static')];
}
function kindSelect(u, g, i) {
  const why = g.map((f) => f.guess && f.guess.why).filter(Boolean).join(', ');
  const sel = h('select.up-kind', { id: `up-kind-${i}`, 'aria-label': `trial ${i + 1}: running or static`, dataset: { files: g.map((f) => f.file.name).join(' ') },
    on: { change: (e) => { for (const f of g) { f.kind = e.target.value; f.kindSet = true; } drawList(u); } } },
  h('option', { value: 'running', selected: groupKind(g) === 'running' }, 'running trial'),
  h('option', { value: 'static', selected: groupKind(g) === 'static' }, 'static trial (standing)'));
  return h('span.up-kind-box', ' ', sel, why ? h('span.muted', ` guessed: ${why}`) : '');
}
/** The trials to be made, each with its files, before anything is sent. */
function drawList(u) {
  u.listEl.replaceChildren(...groups(u).flatMap((g, i) => [
    h('li', h('strong', `trial ${i + 1}${groupKind(g) === 'static' ? ' (static calibration)' : ''}: ${g.map((f) => f.file.name).join(' + ')}`)),
    h('li.up-kind-row', kindSelect(u, g, i)),
    ...g.map((f) => h('li', { dataset: { file: f.file.name }, class: f.skip ? 'skipped' : null }, h('span', f.file.name + ' · ' + mb(f.file.size)), f.bar, f.status, f.dup, f.msg)),
  ]));
  u.go.disabled = u.busy || !u.files.some((f) => !f.skip) || !u.subjects.length;
}

/** The drop zone: a keyboard-operable file chooser too. */
function dropZone(u) {
  const fileInput = h('input#up-files', { type: 'file', multiple: true, accept: '.c3d,.trc,.mot,.sto,.csv,.txt' });
  const drop = h('div.drop#dropzone', { tabindex: 0, role: 'button', 'aria-label': 'Drop files here or press Enter to choose files' },
    h('strong', 'Drop C3D, TRC + MOT, CSV or RBDS text files here'), h('span.muted', 'or press Enter / click to choose'), fileInput);
  fileInput.style.display = 'none';
  drop.addEventListener('click', (e) => { if (e.target !== fileInput) fileInput.click(); });
  drop.addEventListener('keydown', (e) => { if (e.key === 'Enter' || e.key === ' ') { e.preventDefault(); fileInput.click(); } });
  // the input is emptied after each choice: choosing the same file again is a new choice
  fileInput.addEventListener('change', () => { addFiles(u, [...fileInput.files]); fileInput.value = ''; });
  drop.addEventListener('dragover', (e) => { e.preventDefault(); drop.classList.add('over'); });
  drop.addEventListener('dragleave', () => drop.classList.remove('over'));
  drop.addEventListener('drop', (e) => { e.preventDefault(); drop.classList.remove('over'); addFiles(u, e.dataTransfer.files); });
  return drop;
}

/** One file sent alone as the raw body, its bar following the bytes sent,
 *  then "analysing…", then the result; returns the upload's answer or null. */
async function sendFile(u, trial, f, sent) {
  f.bar.value = 0;
  f.status.textContent = 'sending…';
  f.status.className = 'muted';
  const before = sent.done, total = sent.total;
  const progress = (n, size, allSent) => {
    if (allSent) {
      f.bar.removeAttribute('value'); // indeterminate: stored and analysed on the server
      f.status.textContent = 'analysing…';
    } else {
      f.bar.value = size ? n / size : 0;
      f.status.textContent = `sending… ${mb(n)} of ${mb(size)}`;
    }
    u.overall.value = (before + n) / total;
    u.overallText.textContent = `${mb(before + n)} of ${mb(total)}`;
  };
  let last = null;
  try {
    last = await api.uploadFile(trial.id, f.file, { onProgress: progress, idempotencyKey: `file-${trial.id}-${f.key}`, markerMapId: u.mapSel.value || undefined });
    f.stored = true;
    f.bar.value = 1;
    f.status.textContent = `stored · ${last.trial ? last.trial.status : 'ok'}`;
    f.status.className = 'okmsg';
    if (last.trial && saysOf(last.trial)) f.msg.replaceChildren(h('span.muted', saysOf(last.trial)));
  } catch (e) {
    f.bar.value = 0;
    f.status.textContent = 'rejected';
    f.status.className = 'error';
    f.msg.replaceChildren(errorBox(e, e.message && e.message.includes(f.file.name) ? '' : f.file.name));
  }
  sent.done += f.file.size;
  u.overall.value = sent.done / total;
  u.overallText.textContent = `${mb(sent.done)} of ${mb(total)}`;
  return last;
}

/** One trial of the batch: created, then its files; a trial none of whose
 *  files was accepted is deleted again. Returns what the result lists. */
async function sendTrial(u, g, meta, sent) {
  let trial;
  try {
    // one key per group and subject: a retry of this batch makes no second trial
    const kind = groupKind(g);
    trial = await api.createTrial({ ...meta, kind, pattern: kind === 'static' ? '' : meta.pattern }, { idempotencyKey: `trial-${meta.subject_id}-${g.map((f) => f.key).join('-')}`.slice(0, 200) });
  } catch (e) {
    for (const f of g) { f.status.textContent = 'not sent'; f.status.className = 'error'; f.msg.replaceChildren(errorBox(e, `${f.file.name}: the trial could not be created`)); }
    return null;
  }
  let last = null, failed = false;
  const dups = [];
  for (const f of g) {
    const r = await sendFile(u, trial, f, sent);
    if (!r) { failed = true; continue; }
    last = r;
    if (Array.isArray(r.duplicates)) dups.push(...r.duplicates);
  }
  if (!g.some((f) => f.stored)) {
    // nothing of this trial was accepted: do not leave an empty trial behind
    await api.deleteTrial(trial.id).catch(() => {});
    return { trial: null, files: g.map((f) => f.file.name) };
  }
  return { trial, last, failed, names: g.filter((f) => f.stored).map((f) => f.file.name), dups, kind: groupKind(g) };
}

/** A static trial stored: the subject's running trials stored before this
 *  batch are re-analysed with it (those of the batch already were). */
async function reanalyseWithStatic(u, made, subjectId) {
  if (!made.some((m) => m.trial && m.kind === 'static')) return null;
  const mine = new Set(made.filter((m) => m.trial).map((m) => m.trial.id));
  const restatic = { n: 0, failed: [], subject: u.subjects.find((s) => s.id === subjectId) };
  try {
    const old = (await api.listTrials({ subject_id: subjectId })).filter((t) => t.kind !== 'static' && t.nfiles > 0 && !mine.has(t.id));
    u.result.replaceChildren(h('p.loading', `re-analysing ${old.length} running trial${old.length === 1 ? '' : 's'} with the static trial…`));
    for (const t of old) {
      try { await api.reanalyseTrial(t.id); restatic.n++; } catch (e) { restatic.failed.push(`trial ${t.id}: ${e.message}`); }
    }
  } catch (e) { restatic.failed.push(e.message); }
  return restatic;
}

/** The batch's result: each trial made, its strikes, what the server said. */
function resultList(u, made, restatic) {
  const statLine = restatic ? h('p.okmsg#up-restatic', { dataset: { n: restatic.n } },
    `The static trial is attached to ${restatic.subject ? restatic.subject.code : 'the subject'}: ${restatic.n} earlier running trial${restatic.n === 1 ? ' was' : 's were'} re-analysed with it`,
    made.some((m) => m.trial && m.kind === 'running') ? ' (the running trials of this upload used it already)' : '', '.',
    restatic.failed.length ? h('span.error', ` Not re-analysed: ${restatic.failed.join('; ')}`) : '') : null;
  u.result.replaceChildren(h('h2', 'Result'), statLine, h('ul', made.map(({ trial, last, failed, files: notStored, names, dups }) => {
    if (!trial) return h('li.error', `${notStored.join(' + ')}: nothing stored (see the error above)`);
    const t = (last && last.trial) || trial;
    const n = last && last.strikes ? last.strikes.length : t.strikes || 0;
    return h('li', { dataset: { trial: t.id } }, h('a', { href: `#/trial/${t.id}` }, `trial ${t.id}`),
      ` (${names.join(' + ')})`,
      `: ${t.status || 'pending'}, ${n} strike${n === 1 ? '' : 's'}`, saysOf(t) ? ` (${saysOf(t)})` : '', failed ? ' · some files were rejected (still listed above)' : '',
      // the server's word on copies (also where the browser could not hash the file first)
      dups && dups.length ? h('span.warn', ` · the same bytes were already stored: ${dups.slice(0, 3).map((d) => `trial ${d.trial_id} (subject ${d.subject_code}, ${d.name})`).join(', ')}`) : '');
  })));
}

/** Upload: every trial of the list, static ones first; then the list keeps
 *  only the files neither stored nor skipped (a second press re-sends nothing). */
async function sendBatch(u) {
  if (u.busy) return;
  u.busy = true;
  u.go.disabled = true;
  u.result.replaceChildren();
  const batch = groups(u).map((g) => g.filter((f) => !f.skip)).filter((g) => g.length);
  const sent = { done: 0, total: batch.flat().reduce((a, f) => a + f.file.size, 0) || 1 };
  const meta = metaOf(u);
  const made = [];
  for (const g of batch) {
    const m = await sendTrial(u, g, meta, sent);
    if (m) made.push(m);
  }
  const restatic = await reanalyseWithStatic(u, made, meta.subject_id);
  u.files = u.files.filter((f) => !f.stored && !f.skip);
  u.busy = false;
  drawList(u);
  resultList(u, made, restatic);
}

export async function render(main, params = {}) {
  main.replaceChildren(h('h1', 'Upload trials'));
  const u = { params, subjects: [], files: [], busy: false };
  try { u.subjects = await api.listSubjects(); } catch (e) { main.append(errorBox(e, 'subjects')); }
  await metadataFields(u, params);
  const drop = dropZone(u);
  u.listEl = h('ul.filelist#up-list');
  u.overall = h('progress#up-overall', { max: 1, value: 0 });
  u.overallText = h('span.muted', ' ');
  u.go = h('button.primary#up-go', { type: 'button', disabled: true, on: { click: () => sendBatch(u) } }, 'Upload and analyse');
  u.result = h('div#up-result', { 'aria-live': 'polite' });
  const clear = h('button', { type: 'button', on: { click: () => { u.files = []; drawList(u); u.result.replaceChildren(); u.overall.value = 0; u.overallText.textContent = ' '; } } }, 'Clear');
  if (params.kind === 'static') main.append(h('p.notice#up-static-hint', 'Add the subject\'s static trial: the subject standing still with every marker on (a second or a few frames is enough). Its anatomical landmarks place the joint centres of the subject\'s running trials, which are re-analysed with it.'));
  if (!u.subjects.length) main.append(h('p.error', 'Create a subject first: ', h('a', { href: '#/subjects/new' }, 'new subject')));
  main.append(
    h('div.grid2',
      h('section.card', h('h2', 'Trial metadata'), h('div.form',
        h('label', { for: 'up-subject' }, 'subject'), u.subj,
        h('label', { for: 'up-condition' }, 'condition'), u.cond.el,
        h('label', { for: 'up-belt' }, 'belt speed (m/s)'), u.belt,
        h('label', { for: 'up-footwear' }, 'footwear'), u.footwear,
        h('label', { for: 'up-pattern' }, 'pattern label'), u.pattern,
        h('label', { for: 'up-tags' }, 'tags'), u.tags,
        h('label', { for: 'up-notes' }, 'notes'), u.notes,
        h('label', { for: 'up-map' }, 'marker map'), u.mapSel,
        h('label', { for: 'up-walking', title: 'a trial that does not look like running (long stances, double support) gets no running strikes unless this is set' }, 'analyse as running, although it does not look like running'), u.walk,
        h('label', { for: 'up-vertical' }, 'vertical axis'), u.vaxis)),
      h('section.card', h('h2', 'Files'), drop, u.listEl,
        h('div', h('label', { for: 'up-overall' }, 'overall (bytes sent)'), u.overall, u.overallText),
        h('div.row', u.go, clear))),
    u.result);
}
