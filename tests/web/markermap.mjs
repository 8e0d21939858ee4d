// markermap.mjs: the marker map editor (web/src/views/markermap.js) in real
// headless Chromium (Debian's /usr/bin/chromium driven by playwright-core)
// against the real strikelab server: a subject with the real treadmill
// trial Run_3.trc + Run_3_grf.mot (../shared/data/real/zmp-opensim-hamner2013;
// skipped, exit 77, without them), the editor opened from the Subjects page,
// one point's labels changed (the preview follows before anything is
// saved), a map the server refuses (the point is named and highlighted),
// save, re-analyse, and the result changed (fit RMS, the map used); the lab
// scope from the Admin page's lab settings. Saves a screenshot.
//
// usage: node tests/web/markermap.mjs --bin build/server/strikelab --web web/dist
//        [--out build/tests/web-out] [--shared ../shared] [--screenshot docs/screenshots/markermap.png]
import { spawnSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { startServer } from './harness.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const root = path.resolve(here, '../..');
const args = Object.fromEntries(process.argv.slice(2).reduce((a, x, i, all) => (x.startsWith('--') ? [...a, [x.slice(2), all[i + 1]]] : a), []));
const BIN = path.resolve(args.bin || path.join(root, 'build/server/strikelab'));
const WEB = path.resolve(args.web || path.join(root, 'web/dist'));
const OUT = path.resolve(args.out || path.join(root, 'build/tests/web-out'));
const SHARED = path.resolve(args.shared || process.env.SL_SHARED_DIR || path.join(root, '../shared'));
const SHOT = args.screenshot ? path.resolve(args.screenshot) : path.join(OUT, 'markermap.png');
const CHROMIUM = process.env.CHROMIUM || '/usr/bin/chromium';
const REAL = path.join(SHARED, 'data/real/zmp-opensim-hamner2013');
const TRC = path.join(REAL, 'Run_3.trc'), MOT = path.join(REAL, 'Run_3_grf.mot');

let passed = 0, failed = 0;
function check(name, ok, detail = '') {
  if (ok) { passed++; console.log(`ok    ${name}${detail ? ' · ' + detail : ''}`); }
  else { failed++; console.log(`FAIL  ${name}${detail ? ' · ' + detail : ''}`); }
  return ok;
}
const skipAll = (why) => { console.log(`skip  marker map editor: ${why}`); process.exit(77); };

if (!fs.existsSync(BIN)) { console.log(`FAIL  no strikelab binary at ${BIN}`); process.exit(1); }
if (!fs.existsSync(path.join(WEB, 'index.html'))) { console.log(`FAIL  no built front end at ${WEB} (npx vite build in web/)`); process.exit(1); }
if (!fs.existsSync(CHROMIUM)) skipAll(`no Chromium at ${CHROMIUM} (scripts/setup.sh test installs it)`);
if (!fs.existsSync(path.join(root, 'web/node_modules/playwright-core'))) skipAll('web/node_modules is missing (npm ci in web/)');
if (!fs.existsSync(TRC) || !fs.existsSync(MOT)) skipAll(`the shared real files are absent (${REAL})`);
if (!/strikelab serve/.test(spawnSync(BIN, ['--help'], { encoding: 'utf8' }).stdout || '')) skipAll(`${BIN} has no serve command`);

fs.mkdirSync(OUT, { recursive: true });
const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'sl-webmap-'));
const srv = await startServer({ bin: BIN, web: WEB }, tmp); // tests/web/harness.mjs
const BASE = srv.base, api = srv.api;

const { chromium } = await import(path.join(root, 'web/node_modules/playwright-core/index.mjs'));
const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'sl-chromium-'));
const ctx = await chromium.launchPersistentContext(profile, {
  executablePath: CHROMIUM, headless: true,
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  viewport: { width: 1366, height: 900 },
});
const page = ctx.pages()[0] || await ctx.newPage();
const pageErrors = [];
page.on('pageerror', (e) => pageErrors.push(e.message));
page.on('console', (m) => { if (m.type() === 'error' && !/Failed to load resource/.test(m.text())) pageErrors.push(m.text()); });

// the preview's dot of a model point: its centre in the SVG
const dotOf = (name) => page.evaluate((n) => {
  for (const c of document.querySelectorAll('[data-chart="markermap-preview"] svg [aria-label="joint"]')) {
    const t = c.querySelector('title');
    if (t && t.textContent === n) return [+c.getAttribute('cx'), +c.getAttribute('cy')];
  }
  return null;
}, name);
const waitReady = (p) => page.waitForSelector(`main[data-ready="${p}"]`, { timeout: 30000 });

try {
  // a subject with the real trial, uploaded through the API
  const subj = (await api('POST', '/subjects', { code: 'RUN3', mass: 73 })).json;
  const trial = (await api('POST', '/trials', { subject_id: subj.id, condition: 'treadmill', tags: ['hamner'] })).json;
  for (const f of [TRC, MOT]) {
    const r = await api('POST', `/trials/${trial.id}/files?name=${path.basename(f)}`, undefined, fs.readFileSync(f));
    check(`upload ${path.basename(f)}`, r.status === 201, `${r.status}`);
  }
  const before = (await api('GET', `/trials/${trial.id}`)).json;
  check('analysed with the detected set', before.processing.params.marker_map_used.source === 'detected', JSON.stringify(before.processing.params.marker_map_used));

  // from the Subjects page to the editor
  await page.goto(`${BASE}/#/subjects/${subj.id}`);
  await waitReady('subjects');
  await page.click('#subject-markermap');
  await waitReady('markermap');
  await page.waitForSelector('[data-chart="markermap-preview"] svg');
  check('the editor opens from the Subjects page', page.url().includes(`#/markermap?subject=${subj.id}`), page.url());
  const nlabels = await page.$$eval('#mm-labels tbody tr', (r) => r.length);
  check('the file\'s 42 labels are listed', nlabels === 42, `${nlabels}`);
  const npoints = await page.$$eval('#mm-points tbody tr', (r) => r.length);
  check('the 13 model points are listed', npoints === 13, `${npoints}`);
  const src = await page.textContent('#mm-source');
  check('it starts from the detected set', /hamner-rajagopal/.test(src) && /No map stored/.test(src), src.slice(0, 120));
  const method = await page.$eval('#mm-knee_r-method', (s) => s.value);
  check('knee_r is functional in the detected set', method === 'functional', method);
  const markers = await page.$$eval('[data-chart="markermap-preview"] svg [aria-label="marker"]', (c) => c.length);
  check('the preview draws the file\'s markers of the frame', markers === 42, `${markers}`);
  const unlabelled = await page.$$eval('#mm-points select, #mm-points input', (els) => els.filter((e) => !e.getAttribute('aria-label') && !(e.id && document.querySelector(`label[for="${e.id}"]`))).length);
  check('every picker has an accessible name', unlabelled === 0, `${unlabelled} without`);

  // one point's labels changed: the preview follows before saving
  const foot0 = await dotOf('foot_r');
  await page.selectOption('select[data-point="foot_r"][data-slot="labels:0"]', 'RMT5');
  await page.waitForTimeout(200);
  const foot1 = await dotOf('foot_r');
  check('the preview moves foot_r to RMT5 before saving', foot0 && foot1 && Math.hypot(foot0[0] - foot1[0], foot0[1] - foot1[1]) > 1, `${foot0} -> ${foot1}`);
  const usedBy = await page.$$eval('#mm-labels tbody tr', (rows) => rows.filter((r) => r.cells[0].textContent === 'RMT5').map((r) => r.cells[2].textContent)[0]);
  check('the labels column says who uses RMT5', /foot_r/.test(usedBy || ''), usedBy);
  // keyboard: the method select of a point is reachable and changes with the arrow keys
  await page.focus('#mm-hand_l-method');
  await page.keyboard.press('ArrowDown');
  await page.waitForTimeout(150);
  const hm = await page.$eval('#mm-hand_l-method', (s) => s.value);
  check('a method select changes from the keyboard', hm !== 'landmarks', hm);
  await page.selectOption('#mm-hand_l-method', 'landmarks');

  // a map the server refuses: knee_r with two proximal markers
  await page.selectOption('select[data-point="knee_r"][data-slot="first:2"]', '');
  await page.click('#mm-save');
  await page.waitForSelector('#mm-save-msg .error', { timeout: 10000 });
  const err = await page.textContent('#mm-save-msg');
  check('a refused map names the point', /knee_r/.test(err) && /3 or more markers/.test(err), err);
  check('and its row is marked', (await page.$$('#mm-points tr.mm-bad[data-point="knee_r"]')).length === 1);
  const none = await api('GET', `/marker-maps?subject_id=${subj.id}`);
  check('nothing was stored', none.json.items.length === 0, JSON.stringify(none.json));
  await page.selectOption('select[data-point="knee_r"][data-slot="first:2"]', 'RTH3');

  // save
  await page.fill('#mm-name', 'RUN3 toe at RMT5');
  await page.click('#mm-save');
  await page.waitForSelector('#mm-saved', { timeout: 10000 });
  const stored = (await api('GET', `/marker-maps?subject_id=${subj.id}`)).json.items;
  check('the map is stored for the subject', stored.length === 1 && stored[0].name === 'RUN3 toe at RMT5', JSON.stringify(stored.map((m) => m.name)));
  check('with foot_r on RMT5 and the rest as detected', stored[0] && JSON.stringify(stored[0].map.foot_r) === '["RMT5"]' && stored[0].map.knee_r.method === 'functional' && stored[0].map.knee_r.proximal.length === 3, JSON.stringify(stored[0] && stored[0].map.foot_r));
  const src2 = await page.textContent('#mm-source');
  check('the trial\'s next analysis uses the subject\'s map', /subject map "RUN3 toe at RMT5"/.test(src2), src2.slice(0, 160));

  // re-analyse and the result
  await page.click('#mm-reanalyse');
  await page.waitForSelector('#mm-result table', { timeout: 60000 });
  const rms = await page.$eval('#mm-result [data-before]', (e) => [+e.dataset.before, +e.dataset.after]);
  check('the fit RMS changed with the map', Number.isFinite(rms[0]) && Number.isFinite(rms[1]) && Math.abs(rms[0] - rms[1]) > 0.01, `${rms[0]} -> ${rms[1]} mm`);
  const mapCell = await page.$eval('#mm-result tbody tr', (r) => r.textContent);
  check('the result names the map used', /subject: RUN3 toe at RMT5/.test(mapCell), mapCell.slice(0, 160));
  const after = (await api('GET', `/trials/${trial.id}`)).json;
  check('the server recorded the map', after.processing.params.marker_map_used.source === 'subject' && after.processing.params.marker_map_used.id === stored[0].id, JSON.stringify(after.processing.params.marker_map_used));
  check('and the fit the page shows', Math.abs(after.quality.rms_residual_total_mm - rms[1]) < 1e-6, `${after.quality.rms_residual_total_mm}`);
  fs.mkdirSync(path.dirname(SHOT), { recursive: true });
  await page.screenshot({ path: SHOT, fullPage: true });
  console.log(`# screenshot ${SHOT}`);

  // the lab's maps from the Admin page's lab settings
  await page.goto(`${BASE}/#/admin`);
  await waitReady('admin');
  await page.click('#admin-markermap');
  await waitReady('markermap');
  await page.waitForSelector('#mm-lab-maps');
  check('the lab scope lists no map yet', /No lab map stored/.test(await page.textContent('#mm-lab-maps')));
  await page.waitForSelector('[data-chart="markermap-preview"] svg');
  await page.fill('#mm-name', 'lab default');
  await page.click('#mm-save');
  await page.waitForSelector('#mm-saved', { timeout: 10000 });
  const labMaps = (await api('GET', '/marker-maps?scope=lab')).json.items;
  check('a lab default is stored', labMaps.length === 1 && labMaps[0].default === true, JSON.stringify(labMaps.map((m) => [m.name, m.default])));
  check('no page error', pageErrors.length === 0, pageErrors.join(' | '));

  // the methods the editor offers are the server's one list (GET /model
  // lists.map_methods, strikelab/lists.h): each, written from its slots as
  // the editor writes it, is accepted by the server's parser and read back
  // as the same method and labels
  const methods = (await api('GET', '/model')).json.lists.map_methods;
  const bad = [];
  for (const m of methods) {
    const point = m.only[0] || 'knee_r';
    const lists = {};
    let n = 0;
    for (const sl of m.slots) for (let i = 0; i < sl.min; i++) (lists[sl.field] = lists[sl.field] || []).push(`M${++n}`);
    const entry = m.key === '' ? lists.labels : { [m.key]: m.name, ...lists, ...(m.offset ? { offset_mm: 12 } : {}) };
    const s = (await api('POST', '/subjects', { code: `MM-${m.name}`, mass: 70 })).json;
    const r = await api('POST', '/marker-maps', { name: `method ${m.name}`, subject_id: s.id, map: { [point]: entry } });
    const back = r.status === 201 ? r.json.map[point] : null;
    if (r.status !== 201) bad.push(`${m.name}: ${r.status} ${r.json && r.json.message}`);
    else if (JSON.stringify(back) !== JSON.stringify(entry)) bad.push(`${m.name}: ${JSON.stringify(entry)} read back as ${JSON.stringify(back)}`);
  }
  check(`every map method of GET /model is the parser's and round-trips (${methods.map((m) => m.name).join(', ')})`, methods.length >= 9 && !bad.length, bad.join('; '));
} catch (e) {
  check('marker map editor', false, e.message.split('\n')[0]);
} finally {
  await ctx.close();
  srv.stop();
  fs.rmSync(tmp, { recursive: true, force: true });
  fs.rmSync(profile, { recursive: true, force: true });
}
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
