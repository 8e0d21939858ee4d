// views/reportcols.js: the report's strikes table (views/report.js) and the
// names of its CSV export. Each CSV column is the API's JSON strike field by
// its path (GET /strikes: `force.F_imp`, `indicators.full.Tc`, a pair's two
// numbers `si_range.0` and `.1`), the names of the server's CSV export
// (docs/server.md "The strikes' CSV"), with the JSON's value: numbers as
// the API gave them, true / false, a list joined by |, empty for null.
import { h, fmt } from '../dom.js';
import { siSourceText, siRangeText } from './common.js';

/** The JSON value at a dotted path (keys, array indexes); undefined when absent. */
export function atPath(obj, path) {
  let node = obj;
  for (const p of path.split('.')) {
    if (node === null || node === undefined || typeof node !== 'object' || !(p in node)) return undefined;
    node = node[p];
  }
  return node;
}

/** A JSON value as a CSV cell of the server's export. */
export function csvValue(v) {
  if (v === null || v === undefined) return '';
  if (typeof v === 'boolean') return v ? 'true' : 'false';
  if (Array.isArray(v)) return v.join('|');
  return v;
}

// one CSV column: the field at path
const field = (path) => ({ csvLabel: path, csv: (s) => csvValue(atPath(s, path)) });

/** The strikes table's columns for the figures' model: shown with labels and
 *  units, exported under the JSON paths (the onset: the API's, from the first
 *  frame; onsetLabel names the time base the page shows it in). */
export function strikeColumns(model, onsetLabel = 'onset (s)') {
  const ind = (k) => `indicators.${model}.${k}`;
  return [
    { key: 'id', label: 'strike', ...field('id') }, { key: 'trial_id', label: 'trial', ...field('trial_id') },
    { key: 'foot', label: 'foot', ...field('foot') },
    // shown in the page's time base (onset_shown: the report's file time or from 0), exported as the API's onset
    { key: 'onset', label: onsetLabel, num: true, cell: (s) => h('span', fmt(s.onset_shown ?? s.onset, 4)), ...field('onset') }, { key: 'si', label: 'SI', num: true, digits: 3, ...field('si') },
    { key: 'si_source', label: 'SI source', cell: (s) => h('span.si-source', siSourceText(s)), ...field('si_source') },
    { key: 'si_range', label: 'SI range', cell: (s) => h('span', siRangeText(s)), csvColumns: [field('si_range.0'), field('si_range.1')] },
    { key: 'pattern', label: 'pattern', ...field('pattern') },
    { key: 'F_imp', label: 'F_imp (BW)', num: true, cell: (s) => h('span', fmt(atPath(s, 'force.F_imp'), 3)), ...field('force.F_imp') },
    { key: 'loading_rate', label: 'γ (BW/s)', num: true, cell: (s) => h('span', fmt(atPath(s, 'force.loading_rate'), 3)), ...field('force.loading_rate') },
    { key: 'Tc', label: `Tc (J, ${model})`, num: true, cell: (s) => h('span', fmt(atPath(s, ind('Tc')), 3)), ...field(ind('Tc')) },
    { key: 'm_eff', label: `m_eff (kg, ${model})`, num: true, cell: (s) => h('span', fmt(atPath(s, ind('m_eff')), 3)), ...field(ind('m_eff')) },
    { key: 'mu_c', label: `μ_c (${model})`, num: true, cell: (s) => h('span', fmt(atPath(s, ind('mu_c')), 3)), ...field(ind('mu_c')) },
    { key: 'status', label: 'status', ...field('status') }, { key: 'excluded', label: 'excluded', fmt: (v) => (v ? 'yes' : ''), ...field('excluded') },
  ];
}

/** The kinematic fit's RMS residuals of a trial's quality record (mm; the
 *  two-stage fit, docs/pipeline.md section 4) as {key, label, short, text}:
 *  all points, then the legs' stage where the record has it (analyses before
 *  the two-stage fit do not), then the upper body's where it is a number
 *  (null without upper-body markers: not shown). */
export function fitFigures(q) {
  if (!q) return [];
  const mm = (v) => `${fmt(v, 3)} mm`;
  const out = [{ key: 'total', label: 'fit RMS (all points)', short: 'all points', text: mm(q.rms_residual_total_mm) }];
  if (Number.isFinite(q.rms_residual_legs_mm)) out.push({ key: 'legs', label: 'fit RMS, legs (hip, knees, ankles, feet)', short: 'legs', text: mm(q.rms_residual_legs_mm) });
  if (Number.isFinite(q.rms_residual_upper_mm)) out.push({ key: 'upper', label: 'fit RMS, upper body (trunk, head, arms on the legs\' hip)', short: 'upper body', text: mm(q.rms_residual_upper_mm) });
  return out;
}

/** The report's trials table column of the fit: a figure a line on screen,
 *  on one line in print (style.css), exported as the trial's three JSON quality fields. */
export const fitColumn = {
  key: 'fit', label: 'kinematic fit RMS',
  cell: (t) => h('span.fit', fitFigures(t.quality).map((f, i) => [i ? h('span.sep', '; ') : '', h('span', { dataset: { fit: f.key } }, `${f.short} ${f.text}`)])),
  csvColumns: ['total', 'legs', 'upper'].map((k) => field(`quality.rms_residual_${k}_mm`)),
};
