// sicurve.js: an indicator against the strike index (paper figs 8-13):
// per group the mean curve and a band of mean +- 2 SD, the valid SI range of
// each pattern shaded, and optionally the combined curve that uses each
// pattern only inside its range. Series are columnar:
//   {key, si: [...], mean: [...], sd: [...] (optional), n, dash, color}
// floor: the band's lowest value (0 for a quantity that cannot be negative:
// mean - 2 SD of a skewed distribution would draw an impossible m_eff < 0)
import * as Plot from '@observablehq/plot';
import { addLegend } from './chart.js';
import { PATTERN_RANGES, extremePatterns } from '../model.js';

export function siCurvePlot({ width, height, series, combined, ylabel, ranges = extremePatterns(), band = true, floor = null, rangeColor = {}, marker = null }) {
  const marks = [];
  const rangeRows = ranges.filter((r) => PATTERN_RANGES[r]).map((r) => ({ key: r, x1: PATTERN_RANGES[r][0], x2: PATTERN_RANGES[r][1] }));
  marks.push(Plot.rect(rangeRows, {
    x1: 'x1', x2: 'x2', fill: (d) => rangeColor[d.key] || '#999', fillOpacity: 0.07,
    stroke: (d) => rangeColor[d.key] || '#999', strokeOpacity: 0.5, strokeDasharray: '4,3', ariaLabel: () => 'valid-range',
  }));
  marks.push(Plot.text(rangeRows, {
    x: (d) => (d.x1 + d.x2) / 2, frameAnchor: 'top', dy: 4, text: (d) => `${d.key} range`, fill: '#555', fontSize: 10, ariaLabel: () => 'range-label',
  }));
  for (const s of series) {
    const rows = s.si.map((x, i) => ({ x, m: s.mean[i], sd: s.sd ? s.sd[i] : null })).filter((r) => Number.isFinite(r.m));
    if (band && s.sd) {
      marks.push(Plot.areaY(rows.filter((r) => Number.isFinite(r.sd)), {
        x: 'x', y1: (r) => (floor === null ? r.m - 2 * r.sd : Math.max(floor, r.m - 2 * r.sd)), y2: (r) => r.m + 2 * r.sd, fill: s.color, fillOpacity: 0.16, ariaLabel: () => `band ${s.key}`,
      }));
    }
    marks.push(Plot.lineY(rows, {
      x: 'x', y: 'm', stroke: s.color, strokeWidth: s.width || 1.8, strokeDasharray: s.dash || null, ariaLabel: () => `mean ${s.key}`,
    }));
  }
  if (combined) {
    const rows = combined.si.map((x, i) => ({ x, m: combined.value[i] })).filter((r) => Number.isFinite(r.m));
    // break the line between the ranges: one segment per contiguous piece
    marks.push(Plot.lineY(rows, { x: 'x', y: 'm', z: (r) => (r.x <= 0.5 ? 'a' : 'b'), stroke: '#000', strokeWidth: 3.2, ariaLabel: () => 'combined' }));
  }
  marks.push(Plot.ruleY([0], { stroke: '#888', ariaLabel: () => 'zero' }));
  if (marker !== null) marks.push(Plot.ruleX([marker], { stroke: '#D55E00', strokeWidth: 1.5, strokeDasharray: '4,2', ariaLabel: () => 'current-si' }));
  const svg = Plot.plot({
    width, height, marginTop: 30, marginLeft: 56, marginBottom: 40,
    style: { fontSize: '12px', overflow: 'visible' },
    x: { domain: [0, 1], label: 'strike index SI (–) →', labelAnchor: 'right', grid: true, ticks: 10, tickFormat: (d) => d.toFixed(1) },
    y: { label: ylabel, grid: true, nice: true },
    marks,
  });
  const legend = series.map((s) => ({ label: s.n != null ? `${s.key} (n=${s.n}${s.n_est ? `, ${s.n_est} upper body estimated` : ''})` : s.key, color: s.color, dash: s.dash, band: band && !!s.sd }));
  if (combined) legend.push({ label: 'combined', color: '#000', width: 3.2 });
  return addLegend(svg, legend, 56);
}
