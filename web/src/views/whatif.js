// views/whatif.js: the What-if page. Take one pre-impact state (a stored
// strike or a built-in RFS / FFS example), move the strike index and joint
// angles with sliders, and watch the indicators and the stick figure follow
// (POST /api/v1/evaluate per change, at most one request in flight, the
// newest state always sent last). A sweep along the sole shows where the
// current SI sits on the curve.
import * as api from '../api.js';
import { h, fmt, errorBox } from '../dom.js';
import { chart } from '../charts/chart.js';
import { stickPlot } from '../charts/stick.js';
import { siCurvePlot } from '../charts/sicurve.js';
import {
  VARIANTS, VARIANT_LABEL, JOINTS, EXAMPLE_NAMES, defaultStrikeIndex, exampleState, applyJointDeltas, jointAngles,
  contactPoint, defaultSole, patternOfSI, contactFromSI, defaultAnthropometrics,
} from '../model.js';
import { strikeState } from './common.js';

export const INDICATORS = [
  { key: 'T', label: 'T', unit: 'J', digits: 4 },
  { key: 'Tc', label: 'Tc', unit: 'J', digits: 4 },
  { key: 'xi', label: 'ξ = Tc/T', unit: '%', scale: 100, digits: 3 },
  { key: 'm_eff', label: 'm_eff', unit: 'kg', digits: 4 },
  { key: 'chi', label: 'χ = m_eff/m', unit: '%', scale: 100, digits: 3 },
  { key: 'mu_c', label: 'μ_c', unit: '–', digits: 4 },
  { key: 'Tc_tilde', label: 'T̃c', unit: 'J', digits: 4 },
  { key: 'v_t', label: 'v_Q,t', unit: 'm/s', digits: 3, get: (r) => r.v_Q && r.v_Q.t },
  { key: 'v_n', label: 'v_Q,n', unit: 'm/s', digits: 3, get: (r) => r.v_Q && r.v_Q.n },
  { key: 'p_t', label: 'impulse t', unit: 'N s', digits: 3, get: (r) => r.impulse && r.impulse.t },
  { key: 'p_n', label: 'impulse n', unit: 'N s', digits: 3, get: (r) => r.impulse && r.impulse.n },
];
const SWEEP_KEYS = { Tc: 'Tc (J)', m_eff: 'm_eff (kg)', mu_c: 'μ_c (–)', Tc_tilde: 'T̃c (J)', xi: 'ξ (–)' };

// The page's state (w): the state evaluated (base, SI, model, the joint
// changes, the last answers), the in-flight evaluation, and the elements.
// Each part below takes it.

/** The controls: source, model, reset, the sliders, the indicators, the
 *  figures. */
function controls() {
  const w = {
    base: null, // {points, velocities, contact_foot, strike_index, body_mass, anthropometrics}
    si: defaultStrikeIndex(), model: VARIANTS[0], deltas: {}, sweepKey: 'Tc',
    last: null, sweep: null, inflight: false, again: false, times: [], sweepTimer: 0,
  };
  w.sourceSel = h('select#whatif-source', { 'aria-label': 'State to start from' },
    EXAMPLE_NAMES.map((n) => h('option', { value: 'example:' + n }, `built-in example: ${n}`)));
  w.modelSel = h('select#whatif-model', { 'aria-label': 'Model variant' }, VARIANTS.map((v) => h('option', { value: v }, VARIANT_LABEL[v])));
  w.resetBtn = h('button', { type: 'button' }, 'Reset sliders');
  w.status = h('p.muted#whatif-status', { 'aria-live': 'polite' }, ' ');
  w.siIn = h('input#slider-si', { type: 'range', min: 0, max: 1, step: 0.01, value: defaultStrikeIndex(), 'aria-label': 'strike index' });
  w.siOut = h('output', { for: 'slider-si' }, String(defaultStrikeIndex()));
  w.sliderRows = [h('span.muted', ''), h('span.muted', 'change'), h('span.muted', 'Δ'), h('span.muted', 'now'),
    h('label', { for: 'slider-si' }, 'strike index SI'), w.siIn, w.siOut, h('output#now-si', '')];
  w.nowOut = {};
  w.jointInputs = {};
  for (const j of JOINTS) {
    const inp = h('input', { id: 'slider-' + j.id, type: 'range', min: -30, max: 30, step: 1, value: 0, 'aria-label': j.label + ' change (degrees)' });
    const out = h('output', { for: 'slider-' + j.id }, '0°');
    w.jointInputs[j.id] = { inp, out };
    w.nowOut[j.id] = h('output', { 'aria-label': j.label + ' now (degrees)' }, '–');
    w.sliderRows.push(h('label', { for: 'slider-' + j.id }, j.label), inp, out, w.nowOut[j.id]);
  }
  w.kpis = h('div.kpis#whatif-kpis', INDICATORS.map((k) => h('div.kpi', { dataset: { kpi: k.key } },
    h('div.k', `${k.label} (${k.unit})`), h('div.v', '–'))));
  // the plausibility gates' warnings of the state shown (server: the core's
  // gates; a state where no impact can happen is refused and shown as the error)
  w.gateBox = h('div#whatif-warnings', { role: 'status', 'aria-live': 'polite' });
  w.stick = chart({ title: 'Stick figure at the pre-impact instant', size: 'tall', name: 'whatif-stick' });
  w.sweepSel = h('select', { 'aria-label': 'Indicator of the sweep' }, Object.entries(SWEEP_KEYS).map(([k, l]) => h('option', { value: k }, l)));
  w.sweepChart = chart({ title: 'Indicator along the sole (this state)', name: 'whatif-sweep' });
  return w;
}

function layout(w, main) {
  const angleNote = h('p.muted#whatif-angles', 'Δ: the slider\'s change; now: the joint angle of the state shown (degrees; hip and shoulder from the trunk line, knee and elbow flexion, ankle between shank and foot line).');
  main.append(
    h('div.row', h('label', 'Start from ', w.sourceSel), h('label', 'Model ', w.modelSel), w.resetBtn),
    w.status,
    h('div.side',
      h('div.card', h('h2', 'Sliders'), h('div.sliders', w.sliderRows), angleNote),
      h('div', w.kpis, w.gateBox, w.stick.el)),
    h('div.row', h('label', 'Sweep of ', w.sweepSel)),
    w.sweepChart.el,
  );
}

/** Stored strikes join the source list when the server has them (the newest
 *  500 with indicators; the page's own ?strike= is always offered). */
function addStoredStrikes(w, params) {
  api.listStrikes({}).then((list) => {
    const usable = list.filter((x) => Object.values(x.indicators || {}).some((r) => Number.isFinite(r.Tc)));
    const shown = usable.slice(-500);
    if (params.strike && !shown.some((x) => String(x.id) === String(params.strike))) shown.push(...usable.filter((x) => String(x.id) === String(params.strike)));
    for (const s of shown) {
      w.sourceSel.append(h('option', { value: 'strike:' + s.id }, `strike ${s.id}: ${s.subject_code || ''} trial ${s.trial_id} ${s.foot || ''} ${s.pattern || ''} SI ${fmt(s.si, 2)}`));
    }
    if (!params.strike) return;
    if (shown.some((x) => String(x.id) === String(params.strike))) {
      w.sourceSel.value = 'strike:' + params.strike;
      loadSource(w);
    } else {
      explainUnusable(w, params.strike);
    }
  }).catch(() => { if (params.strike) explainUnusable(w, params.strike); });
}

/** #/whatif?strike=ID for a strike this page cannot start from: say why,
 *  and show the built-in example instead. */
async function explainUnusable(w, id) {
  let why;
  try {
    const s = await api.getStrike(id);
    const pts = s.state && s.state.points ? Object.values(s.state.points) : [];
    const hasState = pts.some((p) => Array.isArray(p) && p.some(Number.isFinite));
    const what = hasState ? 'no model indicators' : 'no pre-impact state (points and velocities before the impact)';
    why = `Strike ${s.id} (trial ${s.trial_id}, ${s.foot}, ${fmt(s.onset, 4)} s) has ${what}: ${(s.status || '').replace(/_/g, ' ')}${s.reason ? ' · ' + s.reason : ''}.`;
  } catch (e) {
    why = e.status === 404 ? `There is no strike ${id}.` : `Strike ${id} could not be read: ${e.message}.`;
  }
  w.status.before(h('p.error#whatif-why', { role: 'alert' }, `${why} Showing the built-in example instead.`));
  loadSource(w);
}

/** The pose of the base state with the sliders' changes, its sole and contact point. */
function currentState(w) {
  const b = w.base;
  const sole = defaultSole((b.anthropometrics && b.anthropometrics['hindfoot_' + (b.contact_foot === 'right' ? 'r' : 'l')] || defaultAnthropometrics().hindfoot_l).length);
  const c = contactFromSI(sole, w.si);
  const pose = applyJointDeltas(b, w.deltas, c);
  return { pose, sole, contact: c };
}
function requestBody(w, pose, withSI = true) {
  const b = w.base;
  const body = { model: w.model, contact_foot: b.contact_foot, points: pose.points, velocities: pose.velocities };
  if (withSI) body.strike_index = w.si;
  if (b.anthropometrics) body.anthropometrics = b.anthropometrics;
  if (b.body_mass) body.body_mass = b.body_mass;
  return body;
}

/** POST /evaluate, one at a time (a change during one evaluates once more after). */
async function evaluateNow(w) {
  if (!w.base) return;
  if (w.inflight) { w.again = true; return; }
  w.inflight = true;
  const { pose, sole } = currentState(w);
  const t0 = performance.now();
  try {
    const r = await api.evaluate(requestBody(w, pose));
    w.last = r;
    const ms = performance.now() - t0;
    w.times.push(ms);
    if (w.times.length > 10) w.times.shift();
    const med = [...w.times].sort((a, b) => a - b)[Math.floor(w.times.length / 2)];
    w.status.textContent = `evaluated in ${ms.toFixed(1)} ms (median of the last ${w.times.length}: ${med.toFixed(1)} ms, round trip) · ${r.model}, ${r.dof} DOF, body mass ${fmt(r.body_mass, 4)} kg · pattern ${patternOfSI(w.si)} · l1 ${fmt(r.l1, 3)} m, β ${fmt(r.beta_deg, 3)}°`;
    w.status.className = 'muted';
    showResult(w, r, pose, sole);
  } catch (e) {
    w.gateBox.replaceChildren();
    w.status.replaceChildren(errorBox(e, 'evaluate'));
  } finally {
    w.inflight = false;
    if (w.again) { w.again = false; evaluateNow(w); }
  }
}
/** The indicators, the gates' warnings, the stick figure and the joint angles now. */
function showResult(w, r, pose, sole) {
  const warn = r.warnings || [];
  w.gateBox.replaceChildren(...warn.map((g) => h('p.error.gate-warning', { dataset: { gate: g.gate } },
    `Not a plausible impact: ${g.message}. The numbers below are the model's, not a strike's.`)));
  for (const k of INDICATORS) {
    let v = k.get ? k.get(r) : r[k.key];
    if (Number.isFinite(v) && k.scale) v *= k.scale;
    w.kpis.querySelector(`[data-kpi="${k.key}"] .v`).textContent = fmt(v, k.digits);
  }
  const b = w.base;
  const foot = b.contact_foot;
  const q = contactPoint(pose.points, foot, r.l1, r.beta_deg);
  const s = foot === 'right' ? '_r' : '_l';
  const p2 = pose.points['ankle' + s], p1 = pose.points['foot' + s];
  const th = Math.atan2(p1[1] - p2[1], p1[0] - p2[0]);
  const world = (c) => [p2[0] + c[0] * Math.cos(th) - c[1] * Math.sin(th), p2[1] + c[0] * Math.sin(th) + c[1] * Math.cos(th)];
  w.stick.update((wd, ht) => stickPlot({
    width: wd, height: ht, points: pose.points, foot, contact: { q, v: [r.v_Q.t, r.v_Q.n] },
    sole: { heel: world(sole.heel), toe: world(sole.toe) },
  }), `contact foot ${foot}; Q at SI ${w.si.toFixed(2)} (red dot), v_Q arrow ${0.15} m per m/s`);
  const ja = jointAngles({ ...b, points: pose.points });
  for (const j of JOINTS) w.nowOut[j.id].textContent = Number.isFinite(ja[j.id]) ? ja[j.id].toFixed(0) + '°' : '–';
  document.getElementById('now-si').textContent = patternOfSI(w.si) || '';
}

function sweepSoon(w) {
  clearTimeout(w.sweepTimer);
  w.sweepTimer = setTimeout(() => sweepNow(w), 150);
}
/** POST /evaluate/sweep over the sole for this state. */
async function sweepNow(w) {
  if (!w.base) return;
  const { pose } = currentState(w);
  try {
    const body = { ...requestBody(w, pose, false), si: { from: 0, to: 1, step: 0.01 } };
    const r = await api.evaluateSweep(body);
    w.sweep = Array.isArray(r) ? r : r.rows || r.items || [];
    drawSweep(w);
  } catch (e) {
    w.sweepChart.message('sweep: ' + e.message, 'error');
  }
}
function drawSweep(w) {
  const rows = w.sweep || [];
  const key = w.sweepKey;
  const si = rows.map((r) => r.strike_index ?? r.si);
  const vals = rows.map((r) => r[key]);
  const cur = w.si;
  w.sweepChart.update((wd, ht) => siCurvePlot({
    width: wd, height: ht, ylabel: '↑ ' + SWEEP_KEYS[key], band: false, marker: cur,
    series: [{ key: VARIANT_LABEL[w.model], si, mean: vals, color: '#0072B2' }],
  }), `current SI ${cur.toFixed(2)} (vertical line)`);
}

function readSliders(w) {
  w.si = +w.siIn.value;
  w.siOut.textContent = w.si.toFixed(2);
  for (const j of JOINTS) {
    const v = +w.jointInputs[j.id].inp.value;
    w.deltas[j.id] = v;
    w.jointInputs[j.id].out.textContent = (v > 0 ? '+' : '') + v + '°';
  }
}
/** Sliders to 0 and the SI to the state's own (exactly, until the slider moves: its step is 0.01). */
function resetSliders(w, si) {
  w.siIn.value = si;
  for (const j of JOINTS) w.jointInputs[j.id].inp.value = 0;
  readSliders(w);
  w.si = si;
  w.siOut.textContent = si.toFixed(3);
}
function wire(w) {
  const { siIn, modelSel, sweepSel } = w;
  siIn.addEventListener('input', () => { readSliders(w); evaluateNow(w); drawSweep(w); });
  for (const j of JOINTS) w.jointInputs[j.id].inp.addEventListener('input', () => { readSliders(w); evaluateNow(w); sweepSoon(w); });
  modelSel.addEventListener('change', () => { w.model = modelSel.value; evaluateNow(w); sweepSoon(w); });
  sweepSel.addEventListener('change', () => { w.sweepKey = sweepSel.value; drawSweep(w); });
  w.resetBtn.addEventListener('click', () => {
    resetSliders(w, w.base && Number.isFinite(w.base.strike_index) ? w.base.strike_index : defaultStrikeIndex());
    evaluateNow(w); sweepSoon(w);
  });
  w.sourceSel.addEventListener('change', () => loadSource(w));
}

/** The chosen source (a built-in example or a stored strike) as the base state. */
async function loadSource(w) {
  const [kind, id] = (w.sourceSel.value || 'example:' + EXAMPLE_NAMES[0]).split(':');
  try {
    if (kind === 'example') w.base = exampleState(id);
    else w.base = await strikeState(id);
  } catch (e) {
    w.status.replaceChildren(errorBox(e, 'cannot load that strike'));
    return;
  }
  const si = Number.isFinite(w.base.strike_index) ? w.base.strike_index : defaultStrikeIndex();
  // a stored strike: the most complete variant its state allows (no arms: no full model)
  if (w.base.variants && w.base.variants.length && !w.base.variants.includes(w.modelSel.value)) {
    w.modelSel.value = w.base.variants[0];
    w.model = w.modelSel.value;
  }
  resetSliders(w, si);
  evaluateNow(w);
  sweepSoon(w);
}

export async function render(main, params) {
  main.replaceChildren(h('h1', 'What-if: one strike, live'));
  const w = controls();
  layout(w, main);
  addStoredStrikes(w, params);
  wire(w);
  if (!params.strike) loadSource(w);
}
