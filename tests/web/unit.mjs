// unit.mjs: tests of the front end's pure modules in node (no browser, no
// server): the model geometry (web/src/model.js), the browser-side
// statistics (web/src/stats.js), the CSV writer (web/src/export.js) and the
// Upload page's pairing of files by name stem (web/src/views/upload.js) and
// the marker map editor's documents and preview (web/src/markermap.js).
// Tolerances: 1e-12 for exact round trips, 1e-9 m / 1e-6 deg for geometry
// against the spec's numbers. Prints "N passed, N failed".
import { spawnSync } from 'node:child_process';
import * as M from '../../web/src/model.js';
import * as S from '../../web/src/stats.js';
import { csvText, captionOf, setPageFilters } from '../../web/src/export.js';
import { thin } from '../../web/src/charts/grf.js';
import { fileStem, pairFiles, isStatic, countFrames, guessKind } from '../../web/src/views/upload.js';
import * as MM from '../../web/src/markermap.js';
import { variantStyles } from '../../web/src/charts/palette.js';
import { siSourceText, siRangeText, siSourceTitle, upperBodyErrorText } from '../../web/src/views/common.js';
import { strikeColumns, atPath, fitFigures, fitColumn } from '../../web/src/views/reportcols.js';
import { csvColumnsOf } from '../../web/src/table.js';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';

// the model as the server gives it (GET /api/v1/model is `strikelab model`)
const bin = process.argv[process.argv.indexOf('--bin') + 1];
if (!process.argv.includes('--bin') || !bin) {
  console.log('usage: node unit.mjs --bin path/to/strikelab');
  process.exit(2);
}
const out = spawnSync(bin, ['model'], { encoding: 'utf8' });
if (out.status !== 0) {
  console.log(`FAIL  strikelab model: ${out.stderr}`);
  process.exit(1);
}
M.setModel(JSON.parse(out.stdout));


let passed = 0, failed = 0;
function check(name, ok, detail = '') {
  if (ok) passed++; else failed++;
  console.log(`${ok ? 'ok  ' : 'FAIL'}  ${name}${detail ? ' · ' + detail : ''}`);
}
const near = (a, b, tol) => Math.abs(a - b) <= tol;
const maxDiff = (p, q) => Math.max(...M.POINTS.map((k) => Math.hypot(p[k][0] - q[k][0], p[k][1] - q[k][1])));

// the front end keeps no copy of the core's numbers (Table 4, posture angles, SI boundaries)
{
  const { readFileSync } = await import('node:fs');
  const src = readFileSync(new URL('../../web/src/model.js', import.meta.url), 'utf8');
  const copies = ['34.279', '7.933', '0.335', '0.675', '0.865', '-0.725'].filter((x) => src.includes(x));
  check('web/src/model.js holds none of the core\'s numbers', copies.length === 0, copies.join(' '));
}

// the default sole passes through the spec's two points (model.md)
const sole = M.defaultSole(0.132);
const rfs = M.contactFromSI(sole, 0.15), ffs = M.contactFromSI(sole, 0.73);
check('SI 0.15 is l1 = 0.096 m, beta = 78 deg', near(rfs.l1, 0.096, 1e-9) && near(rfs.beta_deg, 78, 1e-6), `${rfs.l1} ${rfs.beta_deg}`);
check('SI 0.73 is P1 (l1 = L_hf, beta = 0)', near(ffs.l1, 0.132, 1e-9) && near(ffs.beta_deg, 0, 1e-6), `${ffs.l1} ${ffs.beta_deg}`);
const footLen = Math.hypot(sole.toe[0] - sole.heel[0], sole.toe[1] - sole.heel[1]);
check('default foot length about 0.25 m', near(footLen, 0.25, 0.01), footLen.toFixed(4));
check('patterns by SI', M.patternOfSI(0.1) === 'RFS' && M.patternOfSI(0.5) === 'MFS' && M.patternOfSI(0.9) === 'FFS' && M.patternOfSI(NaN) === null);
// the boundaries are the core's: below 0.335 RFS, 0.335 itself MFS, below 0.675 MFS, SI 1 FFS
check('pattern boundaries as the core', M.patternOfSI(0.3349999) === 'RFS' && M.patternOfSI(0.335) === 'MFS'
  && M.patternOfSI(0.6749999) === 'MFS' && M.patternOfSI(0.675) === 'FFS' && M.patternOfSI(1) === 'FFS' && M.patternOfSI(0) === 'RFS');
check('the model has the 13 points, 12 segments, 5 variants, 2 postures', M.POINTS.length === 13 && M.SEGMENT_NAMES.length === 12
  && M.VARIANTS.length === 5 && M.EXAMPLE_NAMES.join() === 'RFS,FFS' && M.PATTERN_RANGES.MFS[0] === 0.34);

// Table 4 and scaling
const t4 = M.defaultAnthropometrics();
check('Table 4 sums to 71.439 kg', near(M.sumMass(t4), 71.439, 1e-9), M.sumMass(t4).toFixed(6));
const sc = M.scaledAnthropometrics(90, 1.90);
check('scaling: mass by mass, length by height, inertia by m L^2',
  near(sc.thigh_l.mass, 7.933 * 90 / 72, 1e-12) && near(sc.thigh_l.length, 0.4 * 1.9 / 1.75, 1e-12)
  && near(sc.thigh_l.inertia, 0.083 * (90 / 72) * (1.9 / 1.75) ** 2, 1e-12) && near(sc.head.com[1], 0.038 * 1.9 / 1.75, 1e-12));

// poses: angles and rates survive a round trip, the reference posture stands on the ground
const ex = M.exampleState('RFS');
const { angles, omegas } = M.anglesOf(ex.points, ex.velocities);
const re = M.poseFromAngles(M.lengthsOf(ex.points), ex.points.hip, ex.velocities.hip, angles, omegas);
check('pose from its own angles and rates is the same pose', maxDiff(re.points, ex.points) < 1e-12 && maxDiff(re.velocities, ex.velocities) < 1e-12);
check('example RFS: contact ankle velocity as the core example', near(ex.velocities.ankle_l[0], 0.865, 1e-12) && near(ex.velocities.ankle_l[1], -0.59, 1e-12));
const q = M.contactPoint(ex.points, 'left', rfs.l1, rfs.beta_deg);
check('example RFS: Q at SI 0.15 on the ground', near(q[1], 0, 1e-3), q[1].toExponential(2));
const ref = M.referencePosture(t4);
const minY = Math.min(...M.POINTS.map((k) => ref.points[k][1]));
check('reference posture: no point below the ground, head about 1.6 m up', minY >= -1e-9 && ref.points.head[1] > 1.5 && ref.points.head[1] < 1.8, `head ${ref.points.head[1].toFixed(3)}`);
const coms = M.segmentComs(ref.points, t4);
const trunk = coms.find((c) => c.s === 'trunk');
check('trunk COM 0.264 m above the hip when upright', near(trunk.y - ref.points.hip[1], 0.264, 1e-9));

// what-if joint rotations
const zero = M.applyJointDeltas(ex, {}, rfs);
check('no slider moved: the measured state, unchanged', zero.points === ex.points && zero.velocities === ex.velocities);
const bent = M.applyJointDeltas(ex, { knee_c: 10 }, rfs);
const ja0 = M.jointAngles(ex), ja1 = M.jointAngles({ ...ex, points: bent.points });
check('knee slider +10: knee flexion +10 deg, other joints unchanged', near(ja1.knee_c - ja0.knee_c, 10, 1e-9) && near(ja1.hip_c, ja0.hip_c, 1e-9) && near(ja1.ankle_c, ja0.ankle_c, 1e-9));
check('knee slider keeps the contact ankle velocity', near(bent.velocities.ankle_l[0], ex.velocities.ankle_l[0], 1e-12) && near(bent.velocities.ankle_l[1], ex.velocities.ankle_l[1], 1e-12));
const qb = M.contactPoint(bent.points, 'left', rfs.l1, rfs.beta_deg);
check('knee slider keeps Q in place', near(qb[0], q[0], 1e-12) && near(qb[1], q[1], 1e-12));
const lens0 = M.lengthsOf(ex.points), lens1 = M.lengthsOf(bent.points);
check('joint rotations keep every segment length', M.SEGMENT_NAMES.every((s) => near(lens0[s].length, lens1[s].length, 1e-12)));
// rigid: (v_d - v_p) . (d - p) = 0 for every segment of a rotated state
const rigid = M.SEGMENT_NAMES.every((s) => {
  const [p, d] = M.SEGMENTS[s];
  const r = [bent.points[d][0] - bent.points[p][0], bent.points[d][1] - bent.points[p][1]];
  const v = [bent.velocities[d][0] - bent.velocities[p][0], bent.velocities[d][1] - bent.velocities[p][1]];
  return Math.abs(r[0] * v[0] + r[1] * v[1]) < 1e-12;
});
check('rotated states are rigid-body consistent', rigid);
const back = M.applyJointDeltas({ ...ex, ...bent }, { knee_c: -10 }, rfs);
check('+10 then -10 deg is the original state', maxDiff(back.points, ex.points) < 1e-12 && maxDiff(back.velocities, ex.velocities) < 1e-12);

// statistics
check('mean and SD (n - 1)', near(S.mean([1, 2, 3, 4]), 2.5, 1e-15) && near(S.sd([1, 2, 3, 4]), Math.sqrt(5 / 3), 1e-15));
const f = S.fiveNumber([1, 2, 3, 4, 5, 6, 7, 8, 100]);
check('five numbers (type 7 quantiles) and a 1.5 IQR outlier', f.q1 === 3 && f.median === 5 && f.q3 === 7 && f.hi === 8 && f.outliers.length === 1 && f.outliers[0] === 100);
const g = S.groupCurves([
  { group: 'RFS', si: [0, 1], values: { Tc: [1, 3] } }, { group: 'RFS', si: [0, 1], values: { Tc: [3, 5] } },
  { group: 'FFS', si: [0, 1], values: { Tc: [7, 9] } }], ['Tc']);
const gr = g.find((x) => x.key === 'RFS');
check('group curves: mean and SD per SI', gr.n === 2 && gr.mean.Tc[0] === 2 && gr.mean.Tc[1] === 4 && near(gr.sd.Tc[0], Math.SQRT2, 1e-15));
const comb = S.combinedCurve([{ key: 'RFS', si: [0, 0.3, 0.5, 0.7, 1], mean: { Tc: [1, 2, 3, 4, 5] } },
  { key: 'FFS', si: [0, 0.3, 0.5, 0.7, 1], mean: { Tc: [10, 20, 30, 40, 50] } }], 'Tc', M.PATTERN_RANGES);
check('combined curve: RFS inside 0-0.33, FFS inside 0.68-1, nothing between', comb.value[0] === 1 && comb.value[1] === 2 && Number.isNaN(comb.value[2]) && comb.value[3] === 40 && comb.value[4] === 50);

// CSV
const csv = csvText([{ key: 'a', label: 'name' }, { key: 'b', label: 'x (m)' }], [{ a: 'x,"y"', b: 1.5 }, { a: 'plain', b: NaN }]);
check('CSV quotes commas and quotes, leaves non-finite numbers empty', csv === 'name,x (m)\r\n"x,""y""",1.5\r\nplain,\r\n', JSON.stringify(csv));
const csvCap = csvText([{ key: 'a', label: 'name' }], [{ a: 1 }], { title: 'F_imp per group', filters: 'foot left;\nmodel full' });
check('CSV with a caption: # title: and # filter: lines (one line each) before the header', csvCap === '# title: F_imp per group\r\n# filter: foot left; model full\r\nname\r\n1\r\n', JSON.stringify(csvCap));
setPageFilters('foot right');
const c1 = captionOf({ title: 'T' }), c2 = captionOf({ title: 'T', filters: () => 'trial 3' });
setPageFilters('');
check('captions: the figure\'s own filters, else the page\'s', c1.filters === 'foot right' && c2.filters === 'trial 3' && c2.title === 'T', JSON.stringify([c1, c2]));
const kept = thin([0, 10, 20, 40, 45, 80], (x) => x, 34);
check('GRF labels thinned to one per 34 px', JSON.stringify(kept) === '[0,40,80]', JSON.stringify(kept));

// Upload pairing by name stem (issue 11)
check('stems drop the extension and content suffixes', fileStem('Run_3_grf.mot') === 'run_3' && fileStem('Run_3.trc') === 'run_3' && fileStem('s1-forces.sto') === 's1' && fileStem('walk_markers.trc') === 'walk' && fileStem('Run_3_grf_forces.mot') === 'run_3');
const names = (gs) => gs.map((g) => g.join('+')).sort().join(' | ');
const two = pairFiles(['Run_3.trc', 'Run_4.trc', 'Run_4_forces.mot', 'Run_3_grf.mot']);
check('two TRC+MOT pairs dropped at once are two trials', names(two) === 'Run_3.trc+Run_3_grf.mot | Run_4.trc+Run_4_forces.mot', names(two));
check('each C3D is its own trial', names(pairFiles(['a.c3d', 'b.c3d'])) === 'a.c3d | b.c3d');
check('one kinematics and one force file of unrelated names still pair', names(pairFiles(['kin.trc', 'plate.mot'])) === 'kin.trc+plate.mot');
check('the project\'s CSV pair pairs by stem', names(pairFiles(['synthetic_kinematics.csv', 'synthetic_forces.csv'])) === 'synthetic_kinematics.csv+synthetic_forces.csv');
// the RBDS dataset's text files (issue 17): markers + forces by stem, the static alone, first
check('RBDS stems drop markers / forces without a separator', fileStem('RBDS001runT25markers.txt') === 'rbds001runt25' && fileStem('RBDS001runT25forces.txt') === 'rbds001runt25' && fileStem('RBDS001static.txt') === 'rbds001static');
{
  const g = pairFiles(['RBDS001runT25markers.txt', 'RBDS001runT35markers.txt', 'RBDS001static.txt', 'RBDS001runT35forces.txt', 'RBDS001runT25forces.txt']);
  check('RBDS: two running pairs and the static, the static first', g.length === 3 && g[0].join('+') === 'RBDS001static.txt' && names(g) === 'RBDS001runT25markers.txt+RBDS001runT25forces.txt | RBDS001runT35markers.txt+RBDS001runT35forces.txt | RBDS001static.txt', names(g));
  const h1 = pairFiles(['RBDS001runT25markers.txt', 'RBDS001static.txt', 'plate_forces.txt']);
  check('a static file does not stop the lone kinematics + force pair, nor joins it', names(h1) === 'RBDS001runT25markers.txt+plate_forces.txt | RBDS001static.txt', names(h1));
}
check('static trials by name', isStatic('RBDS001static.txt') && isStatic('s02_static.c3d') && isStatic('Static.c3d') && !isStatic('ecstatic.trc') && !isStatic('RBDS001runT25markers.txt'));
// running or static from the frames (issue 20 item 2): a C3D's header, a TRC's NumFrames, a text file's lines
{
  const c3d = (first, last, be = false) => {
    const b = new Uint8Array(1024);
    b[0] = 2; b[1] = 0x50; b[512 + 3] = be ? 86 : 84;
    const put = (o, v) => { if (be) { b[o] = v >> 8; b[o + 1] = v & 255; } else { b[o] = v & 255; b[o + 1] = v >> 8; } };
    put(6, first); put(8, last);
    return b;
  };
  check('C3D frames from the header', countFrames('a.c3d', c3d(1, 4500), 1e6) === 4500 && countFrames('a.c3d', c3d(705, 1044), 1e6) === 340 && countFrames('a.c3d', c3d(300, 300, true), 1e6) === 1);
  check('not a C3D: unknown', countFrames('a.c3d', new Uint8Array(16), 16) === null);
  // the TRC's third line (0-based 2) holds the values under DataRate, CameraRate, NumFrames
  const trc2 = new TextEncoder().encode('PathFileType\t4\t(X/Y/Z)\tx.trc\nDataRate\tCameraRate\tNumFrames\n200\t200\t3\t2\tmm\n');
  check('TRC frames from NumFrames', countFrames('x.trc', trc2, trc2.length) === 3);
  const txt = new TextEncoder().encode('Time\tR.ASISX\n0\t1\n0.01\t2\n');
  check('text frames from its lines', countFrames('s.txt', txt, txt.length) === 2 && countFrames('s.txt', txt, txt.length + 1) === null);
  check('a file of a few frames is guessed static', guessKind('stand.c3d', 1).kind === 'static' && guessKind('stand.c3d', 10).kind === 'static' && guessKind('run.c3d', 11).kind === 'running' && guessKind('run.c3d', null).kind === 'running');
  check('a static name is static whatever its frames', guessKind('RBDS001static.c3d', 150).kind === 'static' && /name/.test(guessKind('RBDS001static.c3d', 150).why));
}

// the marker map editor (issue 11): documents round-trip, the preview's points
{
  const P = M.POINTS;
  const canon = (x) => JSON.stringify(x, (k, v) => (v && typeof v === 'object' && !Array.isArray(v) ? Object.fromEntries(Object.entries(v).sort()) : v));
  const det = { // the map GET /trials/{id}/labels detects in Run_3.trc (hamner-rajagopal)
    hip: { regression: 'harrington2007', labels: ['LASI', 'RASI', 'LPSI', 'RPSI'] }, shoulder: { regression: 'rab2002', labels: ['LACR', 'RACR'] },
    head: { method: 'estimated' }, elbow_r: { method: 'landmarks', labels: ['RLEL', 'RMEL'] },
    knee_r: { method: 'functional', proximal: ['RTH1', 'RTH2', 'RTH3'], distal: ['RTB1', 'RTB2', 'RTB3'] },
    ankle_r: { method: 'static', landmarks: ['RLMAL', 'RMMAL'], cluster: ['RTB1', 'RTB2', 'RTB3'] },
    knee_l: { method: 'lateral_offset', labels: ['LKNE', 'LTHI'], offset_mm: 55 }, foot_r: ['RTOE'], foot_l: ['LTOE', 'LMT5'],
  };
  const { preset, rows } = MM.rowsOf(det, P);
  check('a map document round-trips through the editor rows', preset === null && canon(MM.docOf(preset, rows, P)) === canon(det), canon(MM.docOf(preset, rows, P)));
  check('unmapped points stay out of the document', !('hand_l' in MM.docOf(preset, rows, P)) && rows.hand_l.method === 'unmapped');
  const pre = MM.rowsOf({ preset: 'plug-in-gait', points: { foot_r: 'RTOE' } }, P);
  check('a preset map keeps its preset and overrides', pre.preset === 'plug-in-gait' && pre.rows.knee_r.method === 'preset' && canon(MM.docOf(pre.preset, pre.rows, P)) === canon({ preset: 'plug-in-gait', points: { foot_r: ['RTOE'] } }));
  check('the methods offered fit the point', MM.methodsFor('hip', false).includes('harrington2007') && !MM.methodsFor('knee_r', false).includes('harrington2007') && MM.methodsFor('head', false).includes('estimated') && !MM.methodsFor('knee_r', false).includes('estimated') && !MM.methodsFor('knee_r', false).includes('preset'));
  // a pelvis 0.24 m wide, 0.15 m deep, Y up, facing +X: HJC by the documented coefficients
  const lasi = [0, 1, -0.12], rasi = [0, 1, 0.12], post = [-0.15, 1, 0];
  const hh = MM.hipRegression('harrington2007', lasi, rasi, post, 1), hb = MM.hipRegression('bell1990', lasi, rasi, post, 1);
  check('Harrington 2007 mid-hip: (-0.24 PD - 9.9 mm, -0.30 PW - 10.9 mm)', near(hh[0], -0.0459, 1e-12) && near(hh[1], 0.9171, 1e-12) && near(hh[2], 0, 1e-12), JSON.stringify(hh));
  check('Bell 1990 mid-hip: (-0.19 PW, -0.30 PW)', near(hb[0], -0.0456, 1e-12) && near(hb[1], 0.928, 1e-12), JSON.stringify(hb));
  const swapped = MM.hipRegression('harrington2007', rasi, lasi, post, 1);
  check('swapped ASIS labels keep the pelvis frame up', near(swapped[1], 0.9171, 1e-12), JSON.stringify(swapped));
  const pos = { LASI: lasi, RASI: rasi, LPSI: [-0.15, 1, -0.05], RPSI: [-0.15, 1, 0.05], LACR: [0, 1.5, -0.2], RACR: [0, 1.5, 0.2], RTOE: [0.3, 0.02, 0.1], RMT5: [0.28, 0.02, 0.14], LTOE: null };
  const rr = MM.rowsOf({ hip: det.hip, shoulder: det.shoulder, head: { method: 'estimated' }, foot_r: ['RTOE', 'RMT5'], foot_l: ['LTOE'] }, P).rows;
  const pv = MM.previewPoints(rr, P, pos, { vertical: 1, lengths: { head: 0.3 } });
  check('a marker point is the mean of its labels', near(pv.points.foot_r[0], 0.29, 1e-12) && near(pv.points.foot_r[2], 0.12, 1e-12));
  check('a point whose label is not seen is not drawn', pv.points.foot_l === null && pv.points.knee_r === null);
  // shoulder: 17% of the 0.4 m bi-acromial width from the acromion midpoint toward the hip
  const sh = pv.points.shoulder, hp = pv.points.hip;
  const toHip = Math.hypot(hp[0] - 0, hp[1] - 1.5, hp[2]);
  check('Rab 2002 shoulder 0.068 m toward the hip', near(Math.hypot(sh[0], sh[1] - 1.5, sh[2]), 0.068, 1e-12) && near((1.5 - sh[1]) / 0.068, (1.5 - hp[1]) / toHip, 1e-9), JSON.stringify(sh));
  const hd = pv.points.head;
  check('the estimated head continues hip -> shoulder by its length', near(Math.hypot(hd[0] - sh[0], hd[1] - sh[1], hd[2] - sh[2]), 0.3, 1e-12) && hd[1] > sh[1] && pv.approx.has('head'));
  check('the sagittal view: sign * progression, vertical', canon(MM.sagittal([1, 2, 3], 1, 0, -1)) === '[-1,2]' && MM.sagittal(null, 1, 0) === null);
  check('without an analysis the view goes along the wider horizontal axis', MM.guessProgression({ a: [0, 0, 0], b: [1.2, 1, 0.2] }, 1) === 0 && MM.guessProgression({ a: [0, 0, 0], b: [0.2, 1, 1.2] }, 1) === 2);
}

{
  // where a strike's SI comes from (issue 17): a stated SI is labelled stated, never measured
  const stated = { si_source: 'stated', si_measured: false, si: 0.15, si_raw: 0.15, si_sd: null, si_range: null };
  check('a stated SI is labelled stated', siSourceText(stated) === 'stated' && !/measured/.test(siSourceText(stated)) && siRangeText(stated) === 'stated' && /not a measurement/.test(siSourceTitle(stated)));
  const cop = { si_source: 'cop', si_measured: true, si: 0, si_raw: -0.12, si_sd: 0.03, si_range: [-0.18, -0.06] };
  check('a COP SI is measured, its range not limited to the sole', /^measured/.test(siSourceText(cop)) && siRangeText(cop) === '-0.18 to -0.06' && /-0\.120/.test(siSourceTitle(cop)));
  check('a calibrated foot angle and a static one are measured', /calibrated/.test(siSourceText({ si_source: 'fsa_trial' })) && /standing/.test(siSourceText({ si_source: 'fsa_static' })) && / \(band\)$/.test(siRangeText({ si_source: 'fsa_static', si_range: [0.335, 0.675] })));
  check('a source the server adds shows its name, measured where the server says so', siSourceText({ si_source: 'plate_cop_2' }) === 'plate cop 2' && (() => { M.LISTS.si_measured.push('plate_cop_2'); const t = siSourceText({ si_source: 'plate_cop_2' }); M.LISTS.si_measured.pop(); return t === 'measured: plate cop 2'; })());
  check('no SI', siSourceText({ si_source: 'none' }) === 'none' && siSourceText({}) === 'none' && siRangeText({ si_source: 'none', si_range: null }) === '–');
}

{
  // the report's strikes CSV (views/reportcols.js): each column the JSON
  // field at its path, with the value the server's CSV export has in the
  // column of the same path (`strikelab analyze --csv`: the same codec)
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'sl-report-'));
  const c3d = path.join(dir, 'run.c3d');
  const syn = spawnSync(bin, ['synth', '--pattern', 'MFS', '--plates', '2', '--strikes', '6', '-o', c3d], { encoding: 'utf8' });
  const js = spawnSync(bin, ['analyze', '--compact', c3d], { encoding: 'utf8', maxBuffer: 1 << 28 });
  const cs = spawnSync(bin, ['analyze', '--csv', c3d], { encoding: 'utf8', maxBuffer: 1 << 28 });
  fs.rmSync(dir, { recursive: true, force: true });
  check('report CSV: strikelab analyze ran', syn.status === 0 && js.status === 0 && cs.status === 0, (syn.stderr || '') + (js.stderr || '') + (cs.stderr || ''));
  if (js.status === 0 && cs.status === 0) {
    const strikes = JSON.parse(js.stdout).strikes;
    // CSV lines into cells (quoted cells: "" a quote; no line breaks in these)
    const cellsOf = (l) => {
      const out = [];
      for (let i = 0; i <= l.length;) {
        let v = '';
        if (l[i] === '"') {
          for (i++; i < l.length && !(l[i] === '"' && l[i + 1] !== '"'); i++) v += l[i] === '"' ? (i++, '"') : l[i];
          i++;
        }
        const end = l.indexOf(',', i) < 0 ? l.length : l.indexOf(',', i);
        out.push(v + l.slice(i, end));
        i = end + 1;
      }
      return out;
    };
    const parse = (text) => text.trim().split(/\r?\n/).filter((l) => !l.startsWith('#')).map(cellsOf);
    const [shead, ...srows] = parse(cs.stdout); // the server's: one row per strike and variant
    for (const model of ['full', '2seg']) {
      const cols = csvColumnsOf(strikeColumns(model));
      const [head, ...rows] = parse(csvText(cols, strikes));
      const serverName = (p) => p.replace(`indicators.${model}.`, 'indicators.');
      let bad = [], cells = 0;
      rows.forEach((r, i) => {
        const srow = srows.find((x) => x[shead.indexOf('model')] === model && +x[shead.indexOf('onset')] === strikes[i].onset);
        head.forEach((name, j) => {
          const v = atPath(strikes[i], name), k = shead.indexOf(serverName(name));
          const want = v === null || v === undefined ? '' : typeof v === 'boolean' ? String(v) : v;
          const same = (a, b) => a === String(b) || (typeof b === 'number' && a !== '' && +a === b);
          if (!srow) bad.push(`strike ${i}: no row of the server's CSV`);
          else if (k < 0) bad.push(`${name}: not a column of the server's CSV`);
          else if (!same(r[j], want)) bad.push(`${name}: ${r[j]} for JSON ${JSON.stringify(v)}`);
          else if (!(srow[k] === r[j] || (srow[k] !== '' && +srow[k] === +r[j]))) bad.push(`${name}: ${r[j]}, the server's CSV ${srow[k]}`);
          cells++;
        });
      });
      check(`report CSV (${model}): every column a JSON path with the JSON's and the server CSV's value`, strikes.length > 0 && !bad.length && head.includes(`indicators.${model}.Tc`) && head.includes('si_range.1'), `${cells} cells; ${bad.slice(0, 3).join('; ')}`);
    }
  }
}

// the web keeps no copy of the server's closed lists (issue 18): the
// variants' labels and styles, the marker map's methods and the file-event
// window come from GET /model; a variant or a method the server adds is
// offered and drawn without a change to the web
{
  const model = JSON.parse(out.stdout);
  const srcFiles = (dir) => fs.readdirSync(dir, { withFileTypes: true }).flatMap((e) => (e.isDirectory() ? srcFiles(path.join(dir, e.name)) : e.name.endsWith('.js') ? [path.join(dir, e.name)] : []));
  const webSrc = new URL('../../web/src/', import.meta.url).pathname;
  const variantLits = srcFiles(webSrc).flatMap((f) => [...fs.readFileSync(f, 'utf8').matchAll(/['"](full|hat|4seg|3seg|2seg)['"]/g)].map((m) => `${path.basename(f)}: ${m[0]}`));
  check('web/src names no model variant (the list is GET /model variants)', variantLits.length === 0, variantLits.slice(0, 5).join(', '));
  const patternLits = srcFiles(webSrc).flatMap((f) => [...fs.readFileSync(f, 'utf8').matchAll(/['"](RFS|MFS|FFS)['"]|\b(RFS|MFS|FFS):/g)].map((m) => `${path.basename(f)}: ${m[0]}`));
  check('web/src names no pattern (the list is GET /model patterns)', patternLits.length === 0, patternLits.slice(0, 5).join(', '));
  check('variant labels from the core\'s structure', M.VARIANT_LABEL.hat === `hat (${model.variant_structure.hat.segments} segments, ${model.variant_structure.hat.dof} DOF)` && M.VARIANTS.every((v) => M.VARIANT_LABEL[v].startsWith(v + ' (')), JSON.stringify(M.VARIANT_LABEL));
  const listNames = model.lists.map_methods.map((m) => m.name);
  check('the map methods offered are the server\'s list (plus not mapped)', JSON.stringify(MM.methodsFor('knee_r', false)) === JSON.stringify(['unmapped', ...model.lists.map_methods.filter((m) => !m.only.length).map((m) => m.name)]) && listNames.every((n) => MM.methodOf(n).label === model.lists.map_methods.find((m) => m.name === n).title), MM.methodsFor('knee_r', false).join(' '));
  const grown = JSON.parse(out.stdout);
  grown.variants.push('5seg');
  grown.variant_structure['5seg'] = { segments: 5, dof: 7 };
  grown.lists.map_methods.push({ name: 'cluster_fit', key: 'method', only: ['knee_r'], slots: [{ field: 'cluster', slot: 'cluster', min: 3, max: 6 }, { field: 'reference', slot: 'reference', min: 1, max: 1 }], offset: false, title: 'cluster fit' });
  M.setModel(grown);
  const st = variantStyles(M.VARIANTS);
  check('a variant the server adds is labelled and gets a style of its own', M.VARIANT_LABEL['5seg'] === '5seg (5 segments, 7 DOF)' && new Set(M.VARIANTS.map((v) => st[v].color + st[v].dash)).size === M.VARIANTS.length, JSON.stringify(st));
  const doc = { knee_r: { method: 'cluster_fit', cluster: ['A', 'B', 'C'], reference: ['D'] } };
  const g = MM.rowsOf(doc, M.POINTS);
  check('a map method the server adds is offered where it applies and round-trips', MM.methodsFor('knee_r', false).includes('cluster_fit') && !MM.methodsFor('knee_l', false).includes('cluster_fit') && g.rows.knee_r.method === 'cluster_fit' && JSON.stringify(MM.docOf(null, g.rows, M.POINTS)) === JSON.stringify(doc), JSON.stringify(MM.docOf(null, g.rows, M.POINTS)));
  // a pattern list of four: the pages compare and shade the first and the last, and order groups by it
  const four = JSON.parse(out.stdout);
  four.patterns = [...four.patterns.slice(0, 2), { pattern: 'XFS', si_from: four.patterns[1].si_below, si_below: 0.8, range: [0.7, 0.8] }, { ...four.patterns[2], si_from: 0.8 }];
  M.setModel(four);
  const { byGroupOrder } = await import('../../web/src/views/common.js');
  check('patterns the server gives: the extremes are its first and last, groups in its order', JSON.stringify(M.extremePatterns()) === JSON.stringify(['RFS', 'FFS']) && JSON.stringify(['FFS', 'other', 'XFS', 'RFS', 'MFS'].sort(byGroupOrder)) === JSON.stringify(['RFS', 'MFS', 'XFS', 'FFS', 'other']), ['FFS', 'other', 'XFS', 'RFS', 'MFS'].sort(byGroupOrder).join(' '));
  M.setModel(model);
  // the estimated upper body's error on the trial page: the server's numbers, none of the web's own
  const ube = M.CONSTANTS.upper_body_model_error;
  const ubt = upperBodyErrorText(ube);
  check('the upper body\'s model error is GET /model\'s (constants.upper_body_model_error)', ube && ubt.includes(`${Math.round(100 * ube.Tc)} % (Tc)`) && ubt.includes(`${Math.round(100 * ube.m_eff)} % (m_eff)`) && ubt.includes(`${Math.round(100 * ube.mu_c)} % (μ_c)`) && upperBodyErrorText({ Tc: 0.5, m_eff: 0.25, mu_c: 0.125 }).includes('50 % (Tc), 25 % (m_eff) and 13 % (μ_c)'), ubt);
  check('the file-event window is the pipeline\'s (GET /model constants.file_event_match_s)', M.CONSTANTS.file_event_match_s > 0 && !fs.readFileSync(path.join(webSrc, 'views/trial.js'), 'utf8').includes('0.1 + 1e-9'));
}

// the two-stage fit (issue 19): the trial page and the report show the legs'
// and the upper body's residual beside the total, the upper body's only where
// it is a number (null: no upper-body markers), the legs' only where the
// record has it (an analysis before the two-stage fit); the report's CSV
// carries the three JSON fields
{
  const full = { rms_residual_total_mm: 12.345, rms_residual_legs_mm: 6.789, rms_residual_upper_mm: 17.5 };
  const f = fitFigures(full);
  check('fit figures: all points, legs and upper body, labelled and in mm', JSON.stringify(f.map((x) => x.key)) === '["total","legs","upper"]' && f[0].text === '12.3 mm' && f[1].text === '6.79 mm' && f[2].text === '17.5 mm'
    && /all points/.test(f[0].label) && /legs/.test(f[1].label) && /upper body/.test(f[2].label), JSON.stringify(f));
  const lower = fitFigures({ rms_residual_total_mm: 8.1, rms_residual_legs_mm: 8.1, rms_residual_upper_mm: null });
  check('fit figures: no upper body\'s figure without upper-body markers (null)', JSON.stringify(lower.map((x) => x.key)) === '["total","legs"]', JSON.stringify(lower));
  const old = fitFigures({ rms_residual_total_mm: 8.1 });
  check('fit figures: a record from before the two-stage fit shows its total only', old.length === 1 && old[0].key === 'total' && fitFigures(null).length === 0, JSON.stringify(old));
  const cols = csvColumnsOf([fitColumn]);
  const row = { quality: { ...full, rms_residual_upper_mm: null } };
  check('report CSV: the fit as the trial\'s three JSON quality fields', JSON.stringify(cols.map((c) => c.label)) === '["quality.rms_residual_total_mm","quality.rms_residual_legs_mm","quality.rms_residual_upper_mm"]'
    && JSON.stringify(cols.map((c) => c.csv(row))) === '[12.345,6.789,""]', JSON.stringify(cols.map((c) => [c.label, c.csv(row)])));
}

console.log(`${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
