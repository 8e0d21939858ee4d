// grf.js: the ground reaction force of a trial (paper fig 4): vertical and
// horizontal force in body weights against time, with each strike's onset,
// impact peak F_imp at t_imp, and the loading-rate window marked.
// forces: {t: [...] s, fx: [...] N, fy: [...] N}; strikes: [{onset, t_imp,
// F_imp (BW), lr_t0, lr_t1, label}]; domain: [t0, t1] s or null.
import * as Plot from '@observablehq/plot';
import { addLegend } from './chart.js';

// keep at most ~2 points per pixel: min/max per bucket, so peaks survive
function decimate(t, y, t0, t1, buckets) {
  const out = [];
  let i = 0;
  const n = t.length;
  while (i < n && t[i] < t0) i++;
  const dt = (t1 - t0) / buckets;
  for (let b = 0; b < buckets && i < n; b++) {
    const end = t0 + (b + 1) * dt;
    let lo = null, hi = null;
    for (; i < n && t[i] <= end; i++) {
      if (!Number.isFinite(y[i])) continue;
      if (!lo || y[i] < lo[1]) lo = [t[i], y[i]];
      if (!hi || y[i] > hi[1]) hi = [t[i], y[i]];
    }
    if (lo && hi) {
      if (lo === hi || lo[0] === hi[0]) out.push(lo);
      else if (lo[0] < hi[0]) out.push(lo, hi);
      else out.push(hi, lo);
    }
  }
  return out;
}

export function grfPlot({ width, height, forces, bodyWeight, strikes = [], domain, pending }) {
  const t = forces.t;
  const t0 = domain ? domain[0] : t[0], t1 = domain ? domain[1] : t[t.length - 1];
  const bw = bodyWeight > 0 ? bodyWeight : 1;
  const buckets = Math.max(50, Math.floor(width));
  const fy = decimate(t, forces.fy.map((v) => v / bw), t0, t1, buckets);
  const fx = forces.fx ? decimate(t, forces.fx.map((v) => v / bw), t0, t1, buckets) : [];
  const inView = strikes.filter((s) => s.onset >= t0 - 0.5 && s.onset <= t1);
  const marks = [
    Plot.rect(inView.filter((s) => Number.isFinite(s.lr_t0) && Number.isFinite(s.lr_t1)),
      { x1: 'lr_t0', x2: 'lr_t1', fill: '#E69F00', fillOpacity: 0.25, ariaLabel: () => 'loading-window', title: (s) => `loading-rate window ${s.lr_t0.toFixed(4)}–${s.lr_t1.toFixed(4)} s` }),
    Plot.ruleY([0], { stroke: '#888' }),
    Plot.line(fy, { stroke: '#0072B2', strokeWidth: 1.5, ariaLabel: () => 'Fy' }),
    Plot.line(fx, { stroke: '#D55E00', strokeWidth: 1.2, strokeDasharray: '5,3', ariaLabel: () => 'Fx' }),
    Plot.ruleX(inView, { x: 'onset', stroke: '#000', strokeDasharray: '2,2', ariaLabel: () => 'onset', title: (s) => `onset ${s.onset.toFixed(4)} s` }),
    Plot.dot(inView.filter((s) => Number.isFinite(s.t_imp) && Number.isFinite(s.F_imp)),
      { x: 't_imp', y: 'F_imp', r: 4.5, fill: '#000', symbol: 'diamond', ariaLabel: () => 'F_imp', title: (s) => `F_imp ${s.F_imp} BW at ${s.t_imp} s` }),
    Plot.text(inView.length > 3 ? [] : inView.filter((s) => Number.isFinite(s.t_imp) && Number.isFinite(s.F_imp)),
      { x: 't_imp', y: 'F_imp', text: (s) => `F_imp ${s.F_imp.toFixed(2)}`, dy: -12, fontSize: 10, ariaLabel: () => 'F_imp-label' }),
    Plot.text(inView, { x: 'onset', frameAnchor: 'top', dy: 3, text: (s) => s.label || '', fontSize: 10, textAnchor: 'start', dx: 3, ariaLabel: () => 'strike-label' }),
  ];
  // events being edited (trial page): the new onset and toe-off
  if (pending) {
    const ev = [['onset', pending.onset, '#CC0000'], ['toe-off', pending.toe_off, '#7A3DB8']].filter(([, v]) => Number.isFinite(v));
    marks.push(Plot.ruleX(ev, { x: (d) => d[1], stroke: (d) => d[2], strokeWidth: 2, ariaLabel: (d) => 'edit-' + d[0], title: (d) => `new ${d[0]} ${d[1].toFixed(4)} s` }));
  }
  const svg = Plot.plot({
    width, height, marginTop: 30, marginLeft: 52, marginBottom: 40,
    style: { fontSize: '12px' },
    x: { domain: [t0, t1], label: 'time (s) →', labelAnchor: 'right', grid: true },
    y: { label: '↑ force (BW)', grid: true, nice: true },
    marks,
  });
  return addLegend(svg, [
    { label: 'vertical Fy', color: '#0072B2' },
    { label: 'horizontal Fx', color: '#D55E00', dash: '5,3' },
    { label: 'onset', color: '#000', dash: '2,2', width: 1 },
    { label: 'loading-rate window', color: '#E69F00', band: true, width: 0 },
  ], 52);
}
