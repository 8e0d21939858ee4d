// views/common.js: pieces several views share: the strike filter bar (the
// keys of GET /strikes), the indicator catalogue with units, loading a
// strike's pre-impact state for the what-if page, and the group key of a
// strike. Conditions are free text (suggestions in a datalist); analyses
// leave flagged strikes out (leftOutReason) unless the filter's checkbox
// says otherwise.
import * as api from '../api.js';
import { h } from '../dom.js';
import { setPageFilters } from '../export.js';
import { COMPLETE_STRIKE, LIMITS, LISTS, VARIANTS, defaultStrikeIndex, patternNames } from '../model.js';

// how each quantity is shown (the list itself, and what each depends on, is
// the server's: GET /model lists.quantities, isForce)
export const IND = {
  T: { label: 'T', unit: 'J', axis: 'T (J)' },
  Tc: { label: 'Tc', unit: 'J', axis: 'Tc (J)' },
  xi: { label: 'ξ', unit: '%', axis: 'ξ = Tc/T (%)', scale: 100 },
  m_eff: { label: 'm_eff', unit: 'kg', axis: 'm_eff (kg)' },
  chi: { label: 'χ', unit: '%', axis: 'χ = m_eff/m (%)', scale: 100 },
  mu_c: { label: 'μ_c', unit: '–', axis: 'μ_c (–)' },
  Tc_tilde: { label: 'T̃c', unit: 'J', axis: 'T̃c (J)' },
  si: { label: 'SI', unit: '–', axis: 'strike index SI (–)' },
  F_imp: { label: 'F_imp', unit: 'BW', axis: 'F_imp (BW)' },
  loading_rate: { label: 'γ', unit: 'BW/s', axis: 'loading rate γ (BW/s)' },
  avg_loading_rate: { label: 'avg γ', unit: 'BW/s', axis: 'average loading rate (BW/s)' },
  stance_time: { label: 'stance', unit: 's', axis: 'stance time (s)' },
  active_peak: { label: 'active peak', unit: 'BW', axis: 'active peak (BW)' },
};
export const scaleOf = (k) => (IND[k] && IND[k].scale) || 1;
const quantityOf = (k) => (LISTS.quantities || []).find((q) => q.name === k);
/** A force index (needs a plate; the server's lists.quantities). */
export const isForce = (k) => !!(quantityOf(k) && quantityOf(k).force);

/** The value of an indicator for one strike and model variant. */
export function valueOf(strike, key, model = VARIANTS[0]) {
  if (key === 'si') return strike.si;
  if (isForce(key)) return strike.force ? strike.force[key] : null;
  const ind = strike.indicators && strike.indicators[model];
  return ind ? ind[key] : null;
}

export const GROUP_BY = { pattern: 'pattern', subject: 'subject', condition: 'condition', footwear: 'footwear', tag: 'tags', foot: 'foot', trial: 'trial', none: 'none' };

/** Why the server's analyses leave a strike out unless asked
 *  (filter.include_incomplete): the server's rule (GET /model
 *  complete_strike, server/http/http_analyses.c unfit), its checks in its order:
 *  the status when not ok (an implausible strike the lab accepted counts as
 *  ok), velocity_unresolved (usesVelocity), foot_unknown, for statistics
 *  that use the SI (usesSI: the indicators, the SI, a group by a pattern the
 *  lab did not label) an SI not measured ("si_" + its source), then
 *  no_pattern; null when it is used. */
export function leftOutReason(s, usesSI = false, usesVelocity = false) {
  const rule = COMPLETE_STRIKE;
  for (const check of rule.order || []) {
    if (check === 'status') {
      if (s.status !== rule.ok_status && !(s.status === rule.accepted_status && s.accepted)) return s.status || 'unknown';
    } else if (check === 'velocity_unresolved') {
      if (usesVelocity && s.velocity_resolved === false) return check;
    } else if (check === 'foot_unknown') {
      if (s.foot !== 'left' && s.foot !== 'right') return check;
    } else if (check === 'si_unmeasured') {
      const src = s.si_source || 'none';
      if (usesSI && !LISTS.si_measured.includes(src)) return 'si_' + src;
    } else if (check === 'no_pattern') {
      if (!s.pattern) return check;
    }
  }
  return null;
}
export const isComplete = (s, usesSI = false) => !leftOutReason(s, usesSI);

/** The reasons of left_out.reasons in plain words. */
export const REASON_WORDS = {
  off_plate: 'off the force plates', implausible: 'failed a plausibility check', walking: 'walking, not running',
  gap: 'points missing around the impact', edge: 'too close to the start of the recording', no_kinematics: 'no kinematics',
  foot_unknown: 'foot unknown', model: 'refused by the model', no_si: 'no strike index', no_pattern: 'no pattern',
  si_stated: 'strike index stated, not measured', si_none: 'no strike index',
  velocity_unresolved: 'pre-impact velocity not resolved by the markers',
};
export const reasonWords = (k) => REASON_WORDS[k] || k.replace(/_/g, ' ');
/** {off_plate: 3, si_stated: 2} -> "off the force plates 3, strike index stated, not measured 2" */
export const reasonsText = (r) => Object.entries(r || {}).sort((a, b) => b[1] - a[1]).map(([k, n]) => `${reasonWords(k)} ${n}`).join(', ');

/** Conditions to suggest: the usual two and every one already stored. */
export const CONDITION_SUGGESTIONS = ['overground', 'treadmill'];
export function conditionInput(attrs = {}) {
  const id = 'conditions-' + Math.random().toString(36).slice(2, 8);
  const list = h('datalist', { id }, CONDITION_SUGGESTIONS.map((c) => h('option', { value: c })));
  const input = h('input', { type: 'text', maxlength: LIMITS.trial.condition.max_length, list: id, autocomplete: 'off', ...attrs });
  api.listTrials().then((ts) => {
    const seen = new Set(CONDITION_SUGGESTIONS);
    for (const t of ts) if (t.condition && !seen.has(t.condition)) { seen.add(t.condition); list.append(h('option', { value: t.condition })); }
  }).catch(() => {});
  return { input, list, el: h('span.condition-input', input, list) };
}

/** trial id -> {footwear, tags}, for grouping listed strikes as the server does */
export async function trialInfo() {
  const m = new Map();
  for (const t of await api.listTrials()) m.set(t.id, { footwear: t.footwear || '', tags: (t.tags || []).slice().sort().join(',') });
  return m;
}

export function groupKey(strike, by, trials = null) {
  const ti = trials && trials.get(strike.trial_id);
  switch (by) {
    case 'footwear': return (ti && ti.footwear) || '(none)';
    case 'tag': return (ti && ti.tags) || '(no tags)';
    case 'pattern': return strike.pattern || 'none'; // as the server's analyses name it
    case 'subject': return strike.subject_code || String(strike.subject_id);
    case 'condition': return strike.condition || '(none)';
    case 'foot': return strike.foot;
    case 'trial': return 'trial ' + strike.trial_id;
    default: return 'all';
  }
}

/** The filter bar: subject, condition, foot, pattern, tag, dates, excluded;
 *  onChange(filter) with the non-empty keys. */
export function filterBar(onChange, { groupBy = true, model = false, incomplete = true, extra = [] } = {}) {
  const subj = h('select', { name: 'subject_id' }, h('option', { value: '' }, 'all'));
  api.listSubjects().then((list) => {
    for (const s of list) subj.append(h('option', { value: s.id }, s.code + (s.name ? ' · ' + s.name : '')));
  }).catch(() => {});
  const sel = (name, opts) => h('select', { name }, opts.map(([v, l]) => h('option', { value: v }, l)));
  const fields = [
    ['subject', subj],
    ['condition', conditionInput({ name: 'condition', size: 10, placeholder: 'any' }).el],
    ['foot', sel('foot', [['', 'both'], ['left', 'left'], ['right', 'right']])],
    ['pattern', sel('pattern', [['', 'all'], ...patternNames().map((p) => [p, p])])],
    ['tag', h('input', { name: 'tag', type: 'text', size: 8, placeholder: 'any' })],
    ['from', h('input', { name: 'from', type: 'date' })],
    ['to', h('input', { name: 'to', type: 'date' })],
  ];
  if (groupBy) fields.push(['group by', sel('group_by', [['pattern', 'pattern'], ['subject', 'subject'], ['condition', 'condition'], ['footwear', 'footwear'], ['tag', 'tags'], ['foot', 'foot'], ['trial', 'trial'], ['none', 'none']])]);
  if (model) fields.push(['model', sel('model', VARIANTS.map((v) => [v, v]))]);
  fields.push(...extra);
  if (incomplete) fields.push(['flagged strikes', h('input', { type: 'checkbox', name: 'include_incomplete', title: 'also strikes that are not ok (off the plates, implausible, ...), of unknown foot, without a pattern, or whose strike index was stated rather than measured (left out of figures and tests by default)' })]);
  const form = h('form.filters', { 'aria-label': 'Filters', on: { submit: (e) => { e.preventDefault(); fire(); } } },
    fields.map(([label, input]) => h('label', label, input)),
    h('button.primary', { type: 'submit' }, 'Apply'));
  function value() {
    const f = {}, opts = {};
    for (const el of form.elements) {
      if (!el.name || el.value === '') continue;
      if (el.type === 'checkbox') { if (el.checked) f[el.name] = true; continue; }
      if (['group_by', 'model', 'indicator', 'x', 'y', 'unit', 'a', 'b', 'reference'].includes(el.name)) opts[el.name] = el.value;
      else f[el.name] = el.name === 'subject_id' ? +el.value : el.value;
    }
    return { filter: f, ...opts };
  }
  // the filters as text, for the exports' captions (export.js)
  function describe() {
    const parts = [];
    for (const [label, input] of fields) {
      const els = input.name ? [input] : [...input.querySelectorAll('[name]')];
      for (const el of els) {
        if (!el.name || el.value === '') continue;
        if (el.type === 'checkbox') { if (el.checked) parts.push(label); continue; }
        const shown = el.tagName === 'SELECT' && el.selectedOptions[0] ? el.selectedOptions[0].textContent : el.value;
        parts.push(`${label} ${shown}`);
      }
    }
    if (!parts.some((p) => p.startsWith('subject '))) parts.unshift('subject all');
    if (!form.querySelector('[name=include_incomplete]')?.checked && incomplete) parts.push('flagged strikes left out');
    return parts.join('; ');
  }
  function fire() { setPageFilters(describe()); onChange(value()); }
  setPageFilters(describe());
  form.addEventListener('change', fire);
  return { el: form, value };
}

/** The analyses' filter as a GET /strikes query (include_incomplete and
 *  upper_body are the analyses' only), and the listed strikes the analyses would use. */
export function listFilter(filter) {
  const { include_incomplete: _, upper_body: _u, ...rest } = filter || {};
  return rest;
}
/** filter.upper_body on a listed strike's variant (the server's rule:
 *  any keeps both, measured or estimated only those). */
export const upperBodyPass = (s, model, filter) => {
  const ub = (filter && filter.upper_body) || 'any';
  const est = !!(s.indicators && s.indicators[model] && s.indicators[model].upper_body === 'estimated');
  return ub === 'any' || (ub === 'estimated') === est;
};
/** The filter bar's control for filter.upper_body (Statistics, Strike index). */
export const upperBodySelect = () => ['upper body', h('select', { name: 'upper_body', title: 'hat and 4seg of a lower-body marker set have their upper body estimated from a running posture prior (docs/model.md): included and drawn hollow by default' },
  [['any', 'any (estimated hollow)'], ['measured', 'measured only'], ['estimated', 'estimated only']].map(([v, l]) => h('option', { value: v }, l)))];
// si: the statistic uses the SI; groupBy 'pattern': so does the grouping,
// for the strikes the lab did not label
export const analysedStrikes = (list, filter, { si = false, groupBy = '' } = {}) => ((filter && filter.include_incomplete)
  ? list : list.filter((s) => isComplete(s, si || (groupBy === 'pattern' && !s.label))));

/** A stored strike as a what-if starting state. */
export async function strikeState(id) {
  const s = await api.getStrike(id);
  if (!s.state || !s.state.points) throw new Error(`strike ${id} has no pre-impact state (no kinematics)`);
  let anthro = null, body_mass = null;
  try {
    // the model the strike was computed with (the runner's own, or the
    // subject's table as the analysis used it), else the subject's table
    const t = await api.getTrial(s.trial_id);
    const m = t && t.quality && t.quality.model;
    if (m && m.segments) {
      anthro = m.segments;
      body_mass = m.body_mass || null;
    }
  } catch { /* the subject's table below */ }
  if (!anthro) {
    try {
      const a = await api.getAnthropometrics(s.subject_id);
      anthro = a.segments || null;
      body_mass = a.body_mass || null;
    } catch { /* the default table */ }
  }
  return {
    points: s.state.points, velocities: s.state.velocities, contact_foot: s.foot,
    strike_index: Number.isFinite(s.si) ? s.si : defaultStrikeIndex(), anthropometrics: anthro, body_mass, label: 'strike ' + id,
    variants: VARIANTS.filter((v) => s.indicators && s.indicators[v] && Number.isFinite(s.indicators[v].Tc)),
  };
}

/** Message for a page that needs data the filter did not find. */
export const emptyNote = (what) => h('p.muted', what);

/** Group keys in reading order: the patterns in SI order (RFS, MFS, FFS,
 *  the server's) first, then the rest. */
const orderOf = (k) => { const i = patternNames().indexOf(k); return i < 0 ? Infinity : i; };
export const byGroupOrder = (a, b) => (orderOf(a) - orderOf(b)) || String(a).localeCompare(String(b));

/** Text with its http(s) addresses as links (a note's DOIs and licence). */
export function linkified(text) {
  const out = [];
  let last = 0;
  for (const m of String(text || '').matchAll(/https?:\/\/[^\s)<>"]*[^\s)<>".,;:]/g)) {
    out.push(text.slice(last, m.index), h('a', { href: m[0], target: '_blank', rel: 'noopener' }, m[0]));
    last = m.index + m[0].length;
  }
  out.push(String(text || '').slice(last));
  return out;
}

/** A trial tagged `real` is a third-party recording: its notes carry its
 *  source, authors, licence and citation (the demo's RBDS001, docs/web.md). */
export const isReal = (trial) => (trial.tags || []).includes('real');

/** The "Source and licence" card of a real trial (trial and subject pages). */
export function creditCard(trial, id = 'trial-credit') {
  return h('section.card.credit#' + id, h('h2', 'Source and licence'),
    h('p', 'A real recording by others, shipped unmodified; keep this credit when you share it or what you derive from it.'),
    h('p.credit-text', linkified(trial.notes || 'no source recorded in the notes')));
}

/** A re-analysis batch's progress: a <progress> with done/total that
 * follows GET /batches/{id} every pollMs until the batch is finished, then
 * calls onDone(batch). Returns the element. */
export function batchProgress(batch, { onDone, pollMs = 500, getBatch } = {}) {
  const bar = h('progress.batch', { max: Math.max(1, batch.total), value: 0, 'aria-label': `re-analysis batch ${batch.id}` });
  const text = h('span.batch-text', { 'aria-live': 'polite' });
  const fails = h('ul.batch-failures');
  const el = h('div.batch', { 'data-batch': batch.id }, bar, ' ', text, fails);
  const show = (b) => {
    const finished = b.done + b.failed;
    bar.max = Math.max(1, b.total);
    bar.value = finished;
    text.textContent = `${finished}/${b.total} trial${b.total === 1 ? '' : 's'} re-analysed`
      + (b.failed ? `, ${b.failed} failed` : '') + (b.running ? `, ${b.running} running` : '')
      + (b.state === 'finished' ? ' — finished' : '')
      + (b.unmatched_edits ? ` (${b.unmatched_edits} edit${b.unmatched_edits === 1 ? '' : 's'} matched no new strike: kept)` : '');
    fails.replaceChildren(...(b.failures || []).map((f) => h('li', h('a', { href: `#/trials/${f.trial_id}` }, `trial ${f.trial_id}`), `: ${f.error}`)));
  };
  show(batch);
  const tick = async () => {
    if (!el.isConnected && el.dataset.started) return; // the page moved on
    el.dataset.started = '1';
    let b;
    try { b = await getBatch(batch.id); } catch (err) { text.textContent = `progress unavailable: ${err.message}`; return; }
    show(b);
    if (b.state === 'finished') { if (onDone) onDone(b); return; }
    setTimeout(tick, pollMs);
  };
  setTimeout(tick, batch.state === 'finished' ? 0 : pollMs);
  return el;
}

/** Where a strike's SI comes from, in words: a stated SI is labelled stated,
 *  never measured (issue 17). */
const SI_SOURCE_TEXT = {
  cop: 'measured: centre of pressure',
  fsa_static: 'measured: foot angle to standing',
  fsa_trial: 'measured: foot angle calibrated on the plates',
  stated: 'stated',
  none: 'none',
};
// a source the server adds (GET /model lists.si_sources) shows its name,
// said measured where lists.si_measured has it
export const siSourceText = (s) => SI_SOURCE_TEXT[s.si_source]
  || (s.si_source ? `${(LISTS.si_measured || []).includes(s.si_source) ? 'measured: ' : ''}${s.si_source.replace(/_/g, ' ')}` : 'none');
export const siSourceTitle = (s) => (s.si_source === 'stated' ? 'the SI or pattern given for the trial, not a measurement' : s.si_measured ? `SI ${Number.isFinite(s.si_raw) ? s.si_raw.toFixed(3) : '–'} before it is limited to the sole${Number.isFinite(s.si_sd) ? `, SD ${s.si_sd.toFixed(3)}` : ''}` : 'no SI');
/** The measured SI's range (cop, fsa_trial: 95% interval; fsa_static: the pattern's band). */
export const siRangeText = (s) => (Array.isArray(s.si_range) && s.si_range.length === 2 ? `${s.si_range[0].toFixed(2)} to ${s.si_range[1].toFixed(2)}${s.si_source === 'fsa_static' ? ' (band)' : ''}` : (s.si_source === 'stated' ? 'stated' : '–'));

/** What the estimate's own error was on full-body recordings (GET /model
 *  constants.upper_body_model_error: relative, 90th percentile). */
export function upperBodyErrorText(e) {
  const pct = (x) => `${Math.round(100 * x)} %`;
  return `On full-body recordings with the upper-body markers hidden, that error was at most ${pct(e.Tc)} (Tc), ${pct(e.m_eff)} (m_eff) and ${pct(e.mu_c)} (μ_c) for 9 strikes in 10 (docs/model.md). The full model (free arms) is not estimated.`;
}
