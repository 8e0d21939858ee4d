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

export async function render(main, params) {
  main.replaceChildren(h('h1', 'What-if: one strike, live'));
  const state = {
    base: null,        // {points, velocities, contact_foot, strike_index, body_mass, anthropometrics}
    si: defaultStrikeIndex(), model: VARIANTS[0], deltas: {}, sweepKey: 'Tc',
    last: null, sweep: null,
  };
  const sourceSel = h('select#whatif-source', { 'aria-label': 'State to start from' },
    EXAMPLE_NAMES.map((n) => h('option', { value: 'example:' + n }, `built-in example: ${n}`)));
  const modelSel = h('select#whatif-model', { 'aria-label': 'Model variant' }, VARIANTS.map((v) => h('option', { value: v }, VARIANT_LABEL[v])));
  const resetBtn = h('button', { type: 'button' }, 'Reset sliders');
  const status = h('p.muted#whatif-status', { 'aria-live': 'polite' }, ' ');
  const siIn = h('input#slider-si', { type: 'range', min: 0, max: 1, step: 0.01, value: defaultStrikeIndex(), 'aria-label': 'strike index' });
  const siOut = h('output', { for: 'slider-si' }, String(defaultStrikeIndex()));
  const sliderRows = [h('span.muted', ''), h('span.muted', 'change'), h('span.muted', 'Δ'), h('span.muted', 'now'),
    h('label', { for: 'slider-si' }, 'strike index SI'), siIn, siOut, h('output#now-si', '')];
  const nowOut = {};
  const jointInputs = {};
  for (const j of JOINTS) {
    const inp = h('input', { id: 'slider-' + j.id, type: 'range', min: -30, max: 30, step: 1, value: 0, 'aria-label': j.label + ' change (degrees)' });
    const out = h('output', { for: 'slider-' + j.id }, '0°');
    jointInputs[j.id] = { inp, out };
    nowOut[j.id] = h('output', { 'aria-label': j.label + ' now (degrees)' }, '–');
    sliderRows.push(h('label', { for: 'slider-' + j.id }, j.label), inp, out, nowOut[j.id]);
  }
  const kpis = h('div.kpis#whatif-kpis', INDICATORS.map((k) => h('div.kpi', { dataset: { kpi: k.key } },
    h('div.k', `${k.label} (${k.unit})`), h('div.v', '–'))));
  // the plausibility gates' warnings of the state shown (server: the core's
  // gates; a state where no impact can happen is refused and shown as the error)
  const gateBox = h('div#whatif-warnings', { role: 'status', 'aria-live': 'polite' });
  const angleNote = h('p.muted#whatif-angles', 'Δ: the slider\'s change; now: the joint angle of the state shown (degrees; hip and shoulder from the trunk line, knee and elbow flexion, ankle between shank and foot line).');
  const stick = chart({ title: 'Stick figure at the pre-impact instant', size: 'tall', name: 'whatif-stick' });
  const sweepSel = h('select', { 'aria-label': 'Indicator of the sweep' }, Object.entries(SWEEP_KEYS).map(([k, l]) => h('option', { value: k }, l)));
  const sweepChart = chart({ title: 'Indicator along the sole (this state)', name: 'whatif-sweep' });

  main.append(
    h('div.row', h('label', 'Start from ', sourceSel), h('label', 'Model ', modelSel), resetBtn),
    status,
    h('div.side',
      h('div.card', h('h2', 'Sliders'), h('div.sliders', sliderRows), angleNote),
      h('div', kpis, gateBox, stick.el)),
    h('div.row', h('label', 'Sweep of ', sweepSel)),
    sweepChart.el,
  );

  // stored strikes join the source list when the server has them
  api.listStrikes({}).then((list) => {
    // the newest 500 strikes with indicators (the page's own id argument is always offered)
    const usable = list.filter((x) => Object.values(x.indicators || {}).some((r) => Number.isFinite(r.Tc)));
    const shown = usable.slice(-500);
    if (params.strike && !shown.some((x) => String(x.id) === String(params.strike))) shown.push(...usable.filter((x) => String(x.id) === String(params.strike)));
    for (const s of shown) {
      sourceSel.append(h('option', { value: 'strike:' + s.id }, `strike ${s.id}: ${s.subject_code || ''} trial ${s.trial_id} ${s.foot || ''} ${s.pattern || ''} SI ${fmt(s.si, 2)}`));
    }
    if (!params.strike) return;
    if (shown.some((x) => String(x.id) === String(params.strike))) {
      sourceSel.value = 'strike:' + params.strike;
      loadSource();
    } else {
      explainUnusable(params.strike);
    }
  }).catch(() => { if (params.strike) explainUnusable(params.strike); });

  // #/whatif?strike=ID for a strike this page cannot start from: say why,
  // and show the built-in example instead
  async function explainUnusable(id) {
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
    status.before(h('p.error#whatif-why', { role: 'alert' }, `${why} Showing the built-in example instead.`));
    loadSource();
  }

  function currentState() {
    const b = state.base;
    const sole = defaultSole((b.anthropometrics && b.anthropometrics['hindfoot_' + (b.contact_foot === 'right' ? 'r' : 'l')] || defaultAnthropometrics().hindfoot_l).length);
    const c = contactFromSI(sole, state.si);
    const pose = applyJointDeltas(b, state.deltas, c);
    return { pose, sole, contact: c };
  }
  function requestBody(pose, withSI = true) {
    const b = state.base;
    const body = { model: state.model, contact_foot: b.contact_foot, points: pose.points, velocities: pose.velocities };
    if (withSI) body.strike_index = state.si;
    if (b.anthropometrics) body.anthropometrics = b.anthropometrics;
    if (b.body_mass) body.body_mass = b.body_mass;
    return body;
  }

  let inflight = false, again = false;
  const times = [];
  async function evaluateNow() {
    if (!state.base) return;
    if (inflight) { again = true; return; }
    inflight = true;
    const { pose, sole } = currentState();
    const t0 = performance.now();
    try {
      const r = await api.evaluate(requestBody(pose));
      state.last = r;
      const ms = performance.now() - t0;
      times.push(ms);
      if (times.length > 10) times.shift();
      const med = [...times].sort((a, b) => a - b)[Math.floor(times.length / 2)];
      status.textContent = `evaluated in ${ms.toFixed(1)} ms (median of the last ${times.length}: ${med.toFixed(1)} ms, round trip) · ${r.model}, ${r.dof} DOF, body mass ${fmt(r.body_mass, 4)} kg · pattern ${patternOfSI(state.si)} · l1 ${fmt(r.l1, 3)} m, β ${fmt(r.beta_deg, 3)}°`;
      status.className = 'muted';
      showResult(r, pose, sole);
    } catch (e) {
      gateBox.replaceChildren();
      status.replaceChildren(errorBox(e, 'evaluate'));
    } finally {
      inflight = false;
      if (again) { again = false; evaluateNow(); }
    }
  }
  function showResult(r, pose, sole) {
    const warn = r.warnings || [];
    gateBox.replaceChildren(...warn.map((w) => h('p.error.gate-warning', { dataset: { gate: w.gate } },
      `Not a plausible impact: ${w.message}. The numbers below are the model's, not a strike's.`)));
    for (const k of INDICATORS) {
      let v = k.get ? k.get(r) : r[k.key];
      if (Number.isFinite(v) && k.scale) v *= k.scale;
      kpis.querySelector(`[data-kpi="${k.key}"] .v`).textContent = fmt(v, k.digits);
    }
    const b = state.base;
    const foot = b.contact_foot;
    const q = contactPoint(pose.points, foot, r.l1, r.beta_deg);
    const s = foot === 'right' ? '_r' : '_l';
    const p2 = pose.points['ankle' + s], p1 = pose.points['foot' + s];
    const th = Math.atan2(p1[1] - p2[1], p1[0] - p2[0]);
    const w = (c) => [p2[0] + c[0] * Math.cos(th) - c[1] * Math.sin(th), p2[1] + c[0] * Math.sin(th) + c[1] * Math.cos(th)];
    stick.update((wd, ht) => stickPlot({
      width: wd, height: ht, points: pose.points, foot, contact: { q, v: [r.v_Q.t, r.v_Q.n] },
      sole: { heel: w(sole.heel), toe: w(sole.toe) },
    }), `contact foot ${foot}; Q at SI ${state.si.toFixed(2)} (red dot), v_Q arrow ${0.15} m per m/s`);
    const ja = jointAngles({ ...b, points: pose.points });
    for (const j of JOINTS) nowOut[j.id].textContent = Number.isFinite(ja[j.id]) ? ja[j.id].toFixed(0) + '°' : '–';
    document.getElementById('now-si').textContent = patternOfSI(state.si) || '';
  }

  let sweepTimer = 0;
  function sweepSoon() {
    clearTimeout(sweepTimer);
    sweepTimer = setTimeout(sweepNow, 150);
  }
  async function sweepNow() {
    if (!state.base) return;
    const { pose } = currentState();
    try {
      const body = { ...requestBody(pose, false), si: { from: 0, to: 1, step: 0.01 } };
      const r = await api.evaluateSweep(body);
      state.sweep = Array.isArray(r) ? r : r.rows || r.items || [];
      drawSweep();
    } catch (e) {
      sweepChart.message('sweep: ' + e.message, 'error');
    }
  }
  function drawSweep() {
    const rows = state.sweep || [];
    const key = state.sweepKey;
    const si = rows.map((r) => r.strike_index ?? r.si);
    const vals = rows.map((r) => r[key]);
    const cur = state.si;
    sweepChart.update((w, ht) => siCurvePlot({
      width: w, height: ht, ylabel: '↑ ' + SWEEP_KEYS[key], band: false, marker: cur,
      series: [{ key: VARIANT_LABEL[state.model], si, mean: vals, color: '#0072B2' }],
    }), `current SI ${cur.toFixed(2)} (vertical line)`);
  }

  function readSliders() {
    state.si = +siIn.value;
    siOut.textContent = state.si.toFixed(2);
    for (const j of JOINTS) {
      const v = +jointInputs[j.id].inp.value;
      state.deltas[j.id] = v;
      jointInputs[j.id].out.textContent = (v > 0 ? '+' : '') + v + '°';
    }
  }
  siIn.addEventListener('input', () => { readSliders(); evaluateNow(); drawSweep(); });
  for (const j of JOINTS) jointInputs[j.id].inp.addEventListener('input', () => { readSliders(); evaluateNow(); sweepSoon(); });
  modelSel.addEventListener('change', () => { state.model = modelSel.value; evaluateNow(); sweepSoon(); });
  sweepSel.addEventListener('change', () => { state.sweepKey = sweepSel.value; drawSweep(); });
  resetBtn.addEventListener('click', () => {
    for (const j of JOINTS) jointInputs[j.id].inp.value = 0;
    const si = state.base && Number.isFinite(state.base.strike_index) ? state.base.strike_index : defaultStrikeIndex();
    siIn.value = si;
    readSliders();
    state.si = si;
    siOut.textContent = si.toFixed(3);
    evaluateNow(); sweepSoon();
  });
  sourceSel.addEventListener('change', loadSource);

  async function loadSource() {
    const [kind, id] = (sourceSel.value || 'example:RFS').split(':');
    try {
      if (kind === 'example') state.base = exampleState(id);
      else state.base = await strikeState(id);
    } catch (e) {
      status.replaceChildren(errorBox(e, 'cannot load that strike'));
      return;
    }
    const si = Number.isFinite(state.base.strike_index) ? state.base.strike_index : defaultStrikeIndex();
    // a stored strike: the most complete variant its state allows (no arms: no full model)
    if (state.base.variants && state.base.variants.length && !state.base.variants.includes(modelSel.value)) {
      modelSel.value = state.base.variants[0];
      state.model = modelSel.value;
    }
    siIn.value = si;
    for (const j of JOINTS) jointInputs[j.id].inp.value = 0;
    readSliders();
    // the strike's own SI, exactly, until the slider moves (its step is 0.01)
    state.si = si;
    siOut.textContent = si.toFixed(3);
    evaluateNow();
    sweepSoon();
  }
  if (!params.strike) loadSource();
}
