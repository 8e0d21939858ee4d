// run.mjs: browser tests of the front end in real headless Chromium
// (Debian's /usr/bin/chromium driven by playwright-core; no browser is
// downloaded). Starts the real strikelab server on a free port with a
// temporary database and the built web/dist, uploads a synthetic trial and
// (where ../shared is present) a real C3D through the Upload page, opens
// every page, checks the marks and numbers of the plots against the API,
// exports SVG / PNG / CSV, and saves a screenshot per page.
//
// usage: node tests/web/run.mjs --bin build/server/strikelab --web web/dist
//        [--out build/tests/web-out] [--shared ../shared]
// Prints one line per check and "N passed, N failed, N skipped" at the end;
// exits 1 on any failure.
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { synthTrial } from './synth.mjs';
import { exampleState, setModel } from '../../web/src/model.js';

const here = path.dirname(fileURLToPath(import.meta.url));
const root = path.resolve(here, '../..');
const args = Object.fromEntries(process.argv.slice(2).reduce((a, x, i, all) => (x.startsWith('--') ? [...a, [x.slice(2), all[i + 1]]] : a), []));
const BIN = path.resolve(args.bin || path.join(root, 'build/server/strikelab'));
const WEB = path.resolve(args.web || path.join(root, 'web/dist'));
const OUT = path.resolve(args.out || path.join(root, 'build/tests/web-out'));
const SHARED = path.resolve(args.shared || process.env.SL_SHARED_DIR || path.join(root, '../shared'));
const CHROMIUM = process.env.CHROMIUM || '/usr/bin/chromium';

let passed = 0, failed = 0, skipped = 0;
function check(name, ok, detail = '') {
  if (ok) { passed++; console.log(`ok    ${name}${detail ? ' · ' + detail : ''}`); }
  else { failed++; console.log(`FAIL  ${name}${detail ? ' · ' + detail : ''}`); }
  return ok;
}
function skip(name, why) { skipped++; console.log(`skip  ${name} · ${why}`); }
const close = (a, b, rel = 1e-3, abs = 1e-9) => Number.isFinite(a) && Number.isFinite(b) && Math.abs(a - b) <= abs + rel * Math.max(Math.abs(a), Math.abs(b));

/* ---- server -------------------------------------------------------------- */
if (!fs.existsSync(BIN)) { console.log(`FAIL  no strikelab binary at ${BIN}`); console.log('0 passed, 1 failed'); process.exit(1); }
if (!fs.existsSync(path.join(WEB, 'index.html'))) { console.log(`FAIL  no built front end at ${WEB} (run npm run build in web/)`); console.log('0 passed, 1 failed'); process.exit(1); }
if (!fs.existsSync(CHROMIUM)) { console.log(`skip  browser tests: no Chromium at ${CHROMIUM} (scripts/setup.sh test installs it)`); process.exit(77); }
if (!fs.existsSync(path.join(root, 'web/node_modules/playwright-core'))) { console.log('skip  browser tests: web/node_modules is missing (run npm ci in web/, or scripts/setup.sh)'); process.exit(77); }
{
  const { spawnSync } = await import('node:child_process');
  const help = spawnSync(BIN, ['--help'], { encoding: 'utf8' });
  if (!/strikelab serve/.test(help.stdout || '')) { console.log(`skip  browser tests: ${BIN} has no serve command (built without libmicrohttpd?)`); process.exit(77); }
  // the model the pages take from GET /api/v1/model, for the synthetic trial
  setModel(JSON.parse(spawnSync(BIN, ['model'], { encoding: 'utf8' }).stdout));
}
fs.mkdirSync(OUT, { recursive: true });
const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'sl-web-'));
const server = spawn(BIN, ['serve', '--db', path.join(tmp, 'lab.db'), '--port', '0', '--bind', '127.0.0.1', '--web', WEB], { stdio: ['ignore', 'pipe', 'pipe'] });
let serverLog = '';
server.stderr.on('data', (d) => { serverLog += d; });
const BASE = await new Promise((resolve, reject) => {
  let buf = '';
  const timer = setTimeout(() => reject(new Error('the server did not start in 20 s: ' + serverLog)), 20000);
  server.stdout.on('data', (d) => {
    buf += d;
    const m = /serving (http:\/\/[^/\s]+)\//.exec(buf);
    if (m) { clearTimeout(timer); resolve(m[1]); }
  });
  server.on('exit', (code) => { clearTimeout(timer); reject(new Error(`the server exited (${code}): ${serverLog}`)); });
}).catch((e) => { console.log('FAIL  server start: ' + e.message); console.log('0 passed, 1 failed'); process.exit(1); });
console.log(`# server at ${BASE}, database in ${tmp}, screenshots in ${OUT}`);

async function api(method, p, body, headers = {}) {
  const r = await fetch(BASE + '/api/v1' + p, {
    method, headers: { ...(body !== undefined ? { 'Content-Type': 'application/json' } : {}), ...headers },
    body: body !== undefined ? JSON.stringify(body) : undefined,
  });
  const text = await r.text();
  let json = null;
  try { json = JSON.parse(text); } catch { /* not JSON */ }
  return { status: r.status, json, text };
}

/* ---- browser ------------------------------------------------------------- */
const { chromium } = await import(path.join(root, 'web/node_modules/playwright-core/index.mjs'));
const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'sl-chromium-'));
const ctx = await chromium.launchPersistentContext(profile, {
  executablePath: CHROMIUM, headless: true, acceptDownloads: true,
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
    '--disable-component-update', '--disable-sync'],
  viewport: { width: 1366, height: 900 },
});
const page = ctx.pages()[0] || await ctx.newPage();
const consoleErrors = [];
page.on('pageerror', (e) => consoleErrors.push('pageerror: ' + e.message));
page.on('console', (m) => { if (m.type() === 'error' && !/Failed to load resource/.test(m.text())) consoleErrors.push(m.text()); });
// cumulative layout shift, measured from the first paint of every load
await page.addInitScript(() => {
  window.__cls = 0;
  new PerformanceObserver((l) => { for (const e of l.getEntries()) if (!e.hadRecentInput) window.__cls += e.value; }).observe({ type: 'layout-shift', buffered: true });
});

async function open(hash, ready) {
  await page.goto('about:blank'); // a fresh document per page, also for the same hash
  await page.goto(BASE + '/' + hash);
  await page.waitForSelector(`main[data-ready="${ready}"]`, { timeout: 20000 });
  await page.waitForLoadState('networkidle').catch(() => {});
  await page.waitForTimeout(300);
}
async function shot(name) {
  const file = path.join(OUT, name + '.png');
  await page.screenshot({ path: file, fullPage: true });
  const cls = await page.evaluate(() => window.__cls);
  check(`${name}: layout shift under 0.1 while loading`, cls < 0.1, `CLS ${cls.toFixed(4)}`);
  return file;
}
async function marks(chartName, label) {
  return page.$$eval(`[data-chart="${chartName}"] svg [aria-label="${label}"]`, (els) => els.length);
}
async function titles(chartName, label) {
  return page.$$eval(`[data-chart="${chartName}"] svg [aria-label="${label}"] title`, (els) => els.map((e) => e.textContent));
}
async function step(name, fn) {
  try { await fn(); } catch (e) { check(name, false, e.message.split('\n')[0]); }
}

// the trial page's quality card shows the fit's residuals as the API gives
// them (issue 19's two stages): all points and the legs' always, the upper
// body's only where it is a number (null: no upper-body markers)
async function fitChecks(id, what) {
  const q = (await api('GET', `/trials/${id}`)).json.quality;
  if (!q || !q.points) return skip(`${what}: fit per stage`, 'no quality record');
  await page.waitForSelector('#quality #trial-fit-total', { timeout: 20000 });
  const shown = await page.$$eval('#quality dd[id^="trial-fit-"]', (ds) => Object.fromEntries(ds.map((d) => [d.id.slice('trial-fit-'.length), [d.previousElementSibling.textContent, d.textContent]])));
  const want = { total: q.rms_residual_total_mm, legs: q.rms_residual_legs_mm, upper: q.rms_residual_upper_mm };
  const same = (k) => (Number.isFinite(want[k]) ? !!shown[k] && Math.abs(parseFloat(shown[k][1]) - want[k]) <= 0.005 * Math.abs(want[k]) + 1e-6 : !(k in shown));
  check(`${what}: fit RMS of all points, the legs and the upper body as the API's`, same('total') && same('legs') && same('upper') && 'legs' in shown
    && /legs/.test(shown.legs[0]) && (!shown.upper || /upper body/.test(shown.upper[0])), `${JSON.stringify(shown)} vs ${JSON.stringify(want)}`);
}

async function haveStrikes(name, hash, ready) {
  const n = ((await api('GET', '/strikes?limit=1')).json || {}).total || 0;
  if (check(`${name}: the database has strikes to analyse`, n > 0, `${n} strikes`)) return true;
  await open(hash, ready);
  await shot(ready);
  return false;
}

/* ---- the tests ------------------------------------------------------------ */
let subjectId = null, synthTrialId = null, realTrialId = null;
const synth = synthTrial();

await step('home page', async () => {
  await open('', 'trials');
  check('home page opens on the trial list', await page.isVisible('h1:text("Trials")'));
  check('open mode shown', (await page.textContent('#who')).includes('open mode'));
  await shot('trials');
});

await step('subjects', async () => {
  await open('#/subjects/new', 'subjects');
  await page.fill('#subj-code', 'S01');
  await page.fill('#subj-name', 'Synthetic runner');
  await page.fill('#subj-mass', '72');
  await page.fill('#subj-height', '1.75');
  await page.click('form.card button[type="submit"]');
  await page.waitForSelector('#anthro', { timeout: 10000 });
  const list = (await api('GET', '/subjects')).json.items;
  const s = list.find((x) => x.code === 'S01');
  subjectId = s && s.id;
  check('subject created through the form', !!s, s ? `id ${s.id}` : 'not in GET /subjects');
  await page.click('input[name="anthro-source"][value="scaled"]');
  await page.click('#anthro button.primary');
  await page.waitForSelector('#anthro .okmsg', { timeout: 10000 });
  const a = (await api('GET', `/subjects/${subjectId}/anthropometrics`)).json;
  check('anthropometrics saved as scaled', a.source === 'scaled', `body mass ${a.body_mass}`);
  const shown = await page.$$eval('#anthro table.data tbody tr', (rows) => rows.map((r) => [r.cells[0].textContent, +r.cells[4].textContent]));
  const thigh = shown.find((r) => r[0] === 'thigh_l');
  check('anthropometric table shows the server\'s thigh_l mass', thigh && close(thigh[1], a.segments.thigh_l.mass, 1e-3), thigh ? `${thigh[1]} vs ${a.segments.thigh_l.mass}` : '');
  // an entered table: change one mass by hand and save
  await page.click('input[name="anthro-source"][value="entered"]');
  await page.fill('input[aria-label="thigh_l m (kg)"]', '8.5');
  await page.click('#anthro button.primary');
  await page.waitForFunction(() => /saved: entered/.test(document.querySelector('#anthro').textContent), null, { timeout: 10000 });
  const e = (await api('GET', `/subjects/${subjectId}/anthropometrics`)).json;
  check('an entered anthropometric value is saved', e.source === 'entered' && close(e.segments.thigh_l.mass, 8.5, 1e-12), `${e.source} ${e.segments.thigh_l.mass}`);
  await api('PUT', `/subjects/${subjectId}/anthropometrics`, { source: 'scaled' });
  const name = `model-S01`;
  check('reference posture draws 12 segments', (await marks(name, 'segment')) === 12);
  check('reference posture marks 12 segment COMs', (await marks(name, 'segment-com')) === 12);
  await shot('subjects');
});

await step('upload synthetic', async () => {
  const dir = fs.mkdtempSync(path.join(tmp, 'up-'));
  const kin = path.join(dir, 'synthetic_kinematics.csv'), frc = path.join(dir, 'synthetic_forces.csv');
  fs.writeFileSync(kin, synth.kinematics);
  fs.writeFileSync(frc, synth.forces);
  await open('#/upload', 'upload');
  const mapOpts = await page.$$eval('#up-map option', (o) => o.map((x) => x.value));
  check('the upload offers the automatic marker map and the lab\'s maps', mapOpts[0] === '' && mapOpts.length >= 1, JSON.stringify(mapOpts));
  await page.selectOption('#up-subject', String(subjectId));
  await page.fill('#up-footwear', 'racing flat');
  await page.fill('#up-tags', 'synthetic, web-test');
  // drag and drop: a drop event carrying a file adds it to the list
  await page.evaluate(() => {
    const dt = new DataTransfer();
    dt.items.add(new File(['time,fx,fy,cop_x\n'], 'dropped.csv', { type: 'text/csv' }));
    document.querySelector('#dropzone').dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
  });
  check('a dropped file is listed', await page.isVisible('#up-list li[data-file="dropped.csv"]'));
  await page.click('text=Clear');
  await page.setInputFiles('#up-files', [kin, frc]);
  check('two files listed for one trial', (await page.$$eval('#up-list li[data-file]', (l) => l.length)) === 2);
  // every status each file's row shows on the way: bytes sent, then analysing
  await page.evaluate(() => {
    window.__upStatuses = [];
    new MutationObserver(() => {
      for (const li of document.querySelectorAll('#up-list li[data-file]')) {
        const t = li.querySelector('span.muted, span.okmsg, span.error');
        if (t && window.__upStatuses[window.__upStatuses.length - 1] !== t.textContent) window.__upStatuses.push(t.textContent);
      }
    }).observe(document.querySelector('#up-list'), { subtree: true, childList: true, characterData: true });
  });
  await page.click('#up-go');
  await page.waitForSelector('#up-result li[data-trial]', { timeout: 60000 });
  const seen = await page.evaluate(() => window.__upStatuses);
  check('upload shows bytes sent, then analysing, then stored',
    seen.some((t) => t.startsWith('sending')) && seen.some((t) => t === 'analysing…') && seen.some((t) => t.startsWith('stored')),
    seen.join(' | '));
  check('file bars full after the upload', (await page.$$eval('#up-list progress', (b) => b.every((x) => x.value === 1))), '');
  synthTrialId = await page.getAttribute('#up-result li[data-trial]', 'data-trial');
  const strikes = (await api('GET', `/strikes?trial_id=${synthTrialId}&excluded=all`)).json.items;
  const txt = await page.textContent('#up-result');
  check('upload result names the strikes', txt.includes(`${strikes.length} strike`), txt.trim());
  check('synthetic strikes found', strikes.length === synth.strikes.length, `${strikes.length} of ${synth.strikes.length}`);
  const onsetErr = Math.max(...synth.strikes.map((t) => Math.min(...strikes.map((s) => Math.abs(s.onset - t.onset)))));
  check('synthetic onsets within 5 ms', onsetErr <= 0.005, `max error ${(onsetErr * 1000).toFixed(1)} ms`);
  await shot('upload');
});

await step('upload error', async () => {
  const bad = path.join(tmp, 'broken.c3d');
  fs.writeFileSync(bad, Buffer.from('this is not a C3D file at all'));
  const before = (await api('GET', '/trials')).json.items.length;
  await open('#/upload', 'upload');
  await page.selectOption('#up-subject', String(subjectId));
  await page.setInputFiles('#up-files', [bad]);
  await page.click('#up-go');
  await page.waitForSelector('#up-list .error[role="alert"]', { timeout: 30000 });
  await page.waitForSelector('#up-result li', { timeout: 30000 });
  const msg = await page.textContent('#up-list .error[role="alert"]');
  check('a broken file is rejected with its name and the problem', msg.includes('broken.c3d') && msg.length > 'broken.c3d: '.length + 5, msg.trim());
  const after = (await api('GET', '/trials')).json.items.length;
  check('a rejected upload leaves no empty trial', after === before, `${before} trials before, ${after} after`);
  await shot('upload-error');
});

await step('demo: the real public trial with its credit', async () => {
  // the demo's real runner (server/demo/, embedded in the binary): its trial
  // page and subject page show the source and licence from the trial's notes
  const real = (await api('GET', '/trials?tag=real&limit=100')).json.items;
  const run = real.find((t) => t.kind === 'running' && t.subject_code === 'RBDS001');
  if (!check('the demo has the real trial RBDS001, analysed with strikes', !!run && run.status === 'analysed' && run.strikes > 0, run ? `${run.status}, ${run.strikes} strikes` : JSON.stringify(real.map((t) => t.subject_code)))) return;
  await open(`#/trial/${run.id}`, 'trial');
  const credit = page.locator('#trial-credit');
  check('trial page: the credit is visible', await credit.isVisible());
  const text = (await credit.textContent()) || '';
  check('trial page: the credit names the authors, the paper and the licence', /Fukuchi RK, Fukuchi CA, Duarte M \(2017\)/.test(text) && text.includes('PeerJ 5:e3298') && text.includes('CC BY 4.0'), text.slice(0, 160));
  const links = await page.$$eval('#trial-credit a', (a) => a.map((x) => x.getAttribute('href')));
  check('trial page: the DOI and the licence are links', links.includes('https://doi.org/10.7717/peerj.3298') && links.includes('https://creativecommons.org/licenses/by/4.0/'), links.join(' '));
  const rows = await page.$$eval(`[data-table="trial-${run.id}-strikes"] tbody tr[data-strike]`, (r) => r.length);
  check('trial page: every strike of the real trial listed', rows === run.strikes, `${rows} rows, ${run.strikes} strikes`);
  await page.waitForTimeout(500);
  await shot('trial-demo-real');
  await open(`#/subjects/${run.subject_id}`, 'subjects');
  const sc = (await page.textContent('#subject-credit').catch(() => '')) || '';
  check('subject page: the credit is visible', await page.isVisible('#subject-credit') && sc.includes('CC BY 4.0') && sc.includes('doi.org/10.7717/peerj.3298'), sc.slice(0, 120));
  const synthSubject = (await api('GET', '/subjects?limit=100')).json.items.find((x) => x.code === 'DEMO-01');
  if (synthSubject) {
    await open(`#/subjects/${synthSubject.id}`, 'subjects');
    check('a synthetic runner shows no real-data credit', !(await page.isVisible('#subject-credit')));
  }
});

await step('upload real C3D', async () => {
  const c3d = path.join(SHARED, 'data/real/nimblephysics/JA1Gait35.c3d');
  if (!fs.existsSync(c3d)) return skip('upload real C3D', `${c3d} is absent (no ../shared)`);
  await open('#/upload', 'upload');
  await page.selectOption('#up-subject', String(subjectId));
  await page.fill('#up-tags', 'real');
  await page.setInputFiles('#up-files', [c3d]);
  await page.click('#up-go');
  await page.waitForSelector('#up-result li[data-trial]', { timeout: 120000 });
  realTrialId = await page.getAttribute('#up-result li[data-trial]', 'data-trial');
  const t = (await api('GET', `/trials/${realTrialId}`)).json;
  check('real C3D stored and analysed', !!t && ['analysed', 'no_strikes'].includes(t.status), t ? `${t.status} ${t.reason || ''}, ${t.strikes} strikes` : '');
  check('real C3D gives strikes (4 stances on plates)', t && t.strikes >= 1, `${t && t.strikes}`);
  await open(`#/trial/${realTrialId}`, 'trial');
  const api_n = (await api('GET', `/strikes?trial_id=${realTrialId}&excluded=all`)).json.items.length;
  const rows = await page.$$eval(`[data-table="trial-${realTrialId}-strikes"] tbody tr[data-strike]`, (r) => r.length);
  if (api_n > 0) check('real trial page lists every strike', rows === api_n, `${rows} rows, API ${api_n}`);
  if (api_n > 0) {
    // where each SI comes from, in the table (issue 17): a measured source says so, none never does
    const cells = await page.$$eval(`[data-table="trial-${realTrialId}-strikes"] tbody tr[data-strike]`, (trs) => trs.map((tr) => tr.textContent));
    const items = (await api('GET', `/strikes?trial_id=${realTrialId}&excluded=all&sort=onset`)).json.items;
    const measured = items.filter((s) => s.si_measured).length;
    const shown = cells.filter((c) => /measured: (centre of pressure|foot angle)/.test(c)).length;
    check('real trial: the SI source of every measured strike is shown as measured', shown === measured, `${shown} rows say measured, API ${measured}`);
  }
  const realInd = (await api('GET', `/strikes?trial_id=${realTrialId}`)).json.items.filter((s) => Object.values(s.indicators || {}).some((r) => Number.isFinite(r.Tc)));
  if (realInd.length) {
    await page.waitForFunction((n) => document.querySelectorAll('#sticks svg').length >= n, Math.min(realInd.length, 12), { timeout: 20000 });
    check('real trial: a stick figure per strike with indicators', (await page.$$eval('#sticks svg', (x) => x.length)) === Math.min(realInd.length, 12));
  }
  await fitChecks(realTrialId, 'real trial');
  await page.waitForTimeout(500);
  await shot('trial-real');
});

await step('trial page', async () => {
  if (!synthTrialId) return skip('trial page', 'no synthetic trial');
  // in onset order, as the page shows them (ids are kept across re-analyses, so
  // the strikes of a trial analysed again after its second file are not in id order)
  const strikes = (await api('GET', `/strikes?trial_id=${synthTrialId}&sort=onset`)).json.items;
  await open(`#/trial/${synthTrialId}`, 'trial');
  await shot('trial');
  await fitChecks(synthTrialId, 'synthetic trial');
  if (!check('the synthetic trial has strikes to show', strikes.length > 0, (await api('GET', `/trials/${synthTrialId}`)).json.reason)) return;
  await page.waitForSelector(`[data-chart="trial-${synthTrialId}-grf"] svg`, { timeout: 20000 });
  const grf = `trial-${synthTrialId}-grf`;
  check('GRF marks one onset per strike', (await marks(grf, 'onset')) === strikes.length, `${await marks(grf, 'onset')} vs ${strikes.length}`);
  const fimp = (await titles(grf, 'F_imp')).map((t) => +/F_imp ([-\d.e]+) BW/.exec(t)[1]);
  const want = strikes.map((s) => s.force && s.force.F_imp).filter(Number.isFinite);
  check('GRF marks F_imp of every strike at the API\'s values', fimp.length === want.length && fimp.every((v, i) => close(v, want[i], 1e-9)), `${fimp.map((v) => v.toFixed(3)).join(' ')}`);
  check('GRF F_imp near the synthetic truth', want.every((v, i) => close(v, synth.strikes[i].F_imp, 0.05)), `${want.map((v) => v.toFixed(3))} vs ${synth.strikes[0].F_imp.toFixed(3)}`);
  check('GRF marks a loading-rate window per strike with F_imp', (await marks(grf, 'loading-window')) === want.length, `${await marks(grf, 'loading-window')} vs ${want.length}`);
  check('GRF has vertical and horizontal force lines', (await marks(grf, 'Fy')) === 1 && (await marks(grf, 'Fx')) === 1);
  const VAR = ['full', 'hat', '4seg', '3seg', '2seg'];
  const firstV = (s) => VAR.find((v) => s.indicators && s.indicators[v] && Number.isFinite(s.indicators[v].Tc));
  const withInd = strikes.filter((s) => firstV(s));
  await page.waitForFunction((n) => document.querySelectorAll('#sticks svg').length >= n, Math.min(withInd.length, 12), { timeout: 20000 });
  const nStick = await page.$$eval('#sticks svg', (s) => s.length);
  check('a stick figure per strike with indicators', nStick === Math.min(withInd.length, 12), `${nStick}`);
  const vq = await page.$$eval('#sticks [aria-label="v_Q"] title', (t) => t.map((x) => x.textContent));
  const wantVq = withInd.slice(0, 12).map((s) => s.indicators[firstV(s)].v_Q.t);
  check('stick figures draw v_Q with the API\'s values', vq.length === wantVq.length && vq.every((t, i) => t.includes(wantVq[i].toFixed(3))), vq[0] || '');
  const indRows = await page.$$eval(`[data-table="trial-${synthTrialId}-indicators"] tbody tr:not(.empty)`, (r) => r.length);
  const nInd = strikes.reduce((a, s) => a + Object.values(s.indicators || {}).filter((r) => Number.isFinite(r.Tc)).length, 0);
  check('indicator table: one row per strike and variant', indRows === nInd, `${indRows} vs ${nInd}`);
  await shot('trial');
  // exclude and relabel the last strike through the table
  const last = strikes[strikes.length - 1];
  await page.check(`tr[data-strike="${last.id}"] input[type="checkbox"]`);
  await page.waitForTimeout(500);
  const ex = (await api('GET', `/strikes/${last.id}`)).json;
  check('exclude a strike from the trial page', ex.excluded === true);
  await page.selectOption(`tr[data-strike="${last.id}"] select`, 'MFS');
  await page.waitForTimeout(500);
  const rl = (await api('GET', `/strikes/${last.id}`)).json;
  check('relabel a strike from the trial page', rl.label === 'MFS' && rl.pattern === 'MFS', `label ${rl.label}, pattern ${rl.pattern}`);
  await api('PATCH', `/strikes/${last.id}`, { excluded: false, label: null });
  // SVG / PNG / CSV exports
  const [svgDl] = await Promise.all([page.waitForEvent('download'), page.click(`[data-chart="${grf}"] button[data-export="svg"]`)]);
  const svgText = fs.readFileSync(await svgDl.path(), 'utf8');
  fs.writeFileSync(path.join(OUT, 'export-grf.svg'), svgText);
  check('SVG export is a standalone SVG with the marks', svgText.startsWith('<?xml') && svgText.includes('<svg') && svgText.includes('xmlns="http://www.w3.org/2000/svg"') && (svgText.match(/aria-label="onset"/g) || []).length === strikes.length, svgDl.suggestedFilename());
  const [pngDl] = await Promise.all([page.waitForEvent('download'), page.click(`[data-chart="${grf}"] button[data-export="png"]`)]);
  const png = fs.readFileSync(await pngDl.path());
  fs.writeFileSync(path.join(OUT, 'export-grf.png'), png);
  check('PNG export is a PNG', png.subarray(1, 4).toString() === 'PNG' && png.length > 5000, `${png.length} bytes`);
  const [csvDl] = await Promise.all([page.waitForEvent('download'), page.click(`[data-table="trial-${synthTrialId}-strikes"]`).then(() => page.click(`.tablewrap:has([data-table="trial-${synthTrialId}-strikes"]) button[data-export="csv"]`))]);
  const csvAll = fs.readFileSync(await csvDl.path(), 'utf8').trim().split(/\r?\n/);
  const lead = csvAll.filter((l) => /^# (title|filter|time): /.test(l));
  const csv = csvAll.slice(lead.length);
  check('CSV export has a header and a row per strike', csv.length === strikes.length + 1 && csv[0].startsWith('#,id,foot'), csv[0]);
  check('CSV export starts with its title, filter and time base', lead.length === 3 && lead[0] === '# title: Strikes' && lead[1].startsWith(`# filter: trial ${synthTrialId} `) && /^# time: seconds from the first frame/.test(lead[2]), lead.join(' | '));
});

// the whole-trial GRF of a long trial: zoom / brush, labels thinned, N or BW,
// strike markers clickable, exports with their caption
async function grfView(id) {
  return page.evaluate((name) => {
    const fig = document.querySelector(`[data-chart="${name}"]`);
    const svg = fig.querySelector('.plot svg');
    const boxes = (sel) => [...svg.querySelectorAll(sel)].map((e) => e.getBoundingClientRect()).filter((r) => r.width > 0).sort((a, b) => a.left - b.left);
    const overlaps = (bs) => bs.filter((b, i) => i > 0 && b.left < bs[i - 1].right + 1).length;
    const ticks = boxes('[aria-label="x-axis tick label"] text'), labels = boxes('[aria-label="strike-label"]');
    const ylab = svg.querySelector('[aria-label="y-axis label"]');
    return { t0: +fig.dataset.t0, t1: +fig.dataset.t1, width: svg.getBoundingClientRect().width, ticks: ticks.length, tickOverlaps: overlaps(ticks),
      labels: labels.length, labelOverlaps: overlaps(labels), onsets: svg.querySelectorAll('[aria-label="onset"]').length,
      unit: svg.dataset.unit, ylabel: ylab ? ylab.textContent : '', window: document.querySelector('#grf-window').textContent };
  }, `trial-${id}-grf`);
}
async function grfChecks(id, what) {
  await open(`#/trial/${id}`, 'trial');
  const name = `trial-${id}-grf`;
  await page.waitForSelector(`[data-chart="${name}"] .plot svg`, { timeout: 20000 });
  const readable = (v) => v.tickOverlaps === 0 && v.labelOverlaps === 0 && v.ticks >= 2 && v.ticks <= v.width / 45;
  const full = await grfView(id);
  check(`${what}: the whole trial is shown, time labels and strike labels do not overlap`, readable(full) && full.t1 - full.t0 > 5, `${full.t0}–${full.t1} s, ${full.ticks} time labels, ${full.labels} strike labels of ${full.onsets} onsets`);
  // drag on the plot: 30 % to 45 % of its width
  await page.locator(`[data-chart="${name}"]`).scrollIntoViewIfNeeded();
  const box = await page.locator(`[data-chart="${name}"] .plot svg`).boundingBox();
  const y = box.y + box.height / 2;
  await page.mouse.move(box.x + box.width * 0.3, y);
  await page.mouse.down();
  await page.mouse.move(box.x + box.width * 0.45, y, { steps: 6 });
  await page.mouse.up();
  await page.waitForTimeout(200);
  const z = await grfView(id);
  const span = full.t1 - full.t0;
  check(`${what}: a drag on the plot zooms to the chosen window`, z.t1 - z.t0 < 0.25 * span && z.t0 > full.t0 + 0.2 * span && z.t1 < full.t1 - 0.4 * span && /s of /.test(z.window), `${z.t0.toFixed(2)}–${z.t1.toFixed(2)} s (${z.window})`);
  check(`${what}: zoomed, the labels are readable and every onset in view is labelled (one at the right edge may not be)`, readable(z) && z.labels >= z.onsets - 1 && z.labels >= 1, `${z.ticks} time labels, ${z.labels} strike labels, ${z.onsets} onsets`);
  await page.click('#grf-zoom-in');
  const zi = await grfView(id);
  check(`${what}: + halves the window`, close(zi.t1 - zi.t0, (z.t1 - z.t0) / 2, 0.02), `${(zi.t1 - zi.t0).toFixed(3)} s`);
  await page.mouse.move(box.x + box.width / 2, y);
  await page.mouse.wheel(0, 200);
  await page.waitForTimeout(200);
  const zw = await grfView(id);
  check(`${what}: the wheel zooms out`, zw.t1 - zw.t0 > (zi.t1 - zi.t0) * 1.1, `${(zw.t1 - zw.t0).toFixed(3)} s`);
  // a strike marker still selects its strike
  await page.selectOption('#grf-strike', { index: 0 });
  const dot = page.locator(`[data-chart="${name}"] .plot svg [aria-label="F_imp"]`).last();
  const db = await dot.boundingBox();
  await page.mouse.click(db.x + db.width / 2, db.y + db.height / 2);
  await page.waitForTimeout(200);
  const chosen = await page.$eval('#grf-strike', (s) => s.selectedOptions[0].textContent);
  const ct = +/, ([\d.]+) s\)/.exec(chosen)[1];
  check(`${what}: a click on an F_imp marker shows that strike below`, ct >= zw.t0 - 0.3 && ct <= zw.t1 && ct > full.t0 + 0.5, chosen);
  // the overview strip
  const ob = await page.locator('#grf-overview svg').boundingBox();
  await page.mouse.move(ob.x + ob.width * 0.6, ob.y + ob.height / 2);
  await page.mouse.down();
  await page.mouse.move(ob.x + ob.width * 0.8, ob.y + ob.height / 2, { steps: 6 });
  await page.mouse.up();
  await page.waitForTimeout(200);
  const zo = await grfView(id);
  check(`${what}: a drag on the overview strip chooses the window`, zo.t0 > full.t0 + 0.5 * span && zo.t1 < full.t1 - 0.1 * span && readable(zo), `${zo.t0.toFixed(2)}–${zo.t1.toFixed(2)} s`);
  // units
  check(`${what}: the force axis is in BW by default`, zo.unit === 'BW' && zo.ylabel.includes('(BW)'), zo.ylabel);
  await page.check('#grf-unit-n');
  await page.waitForTimeout(200);
  const zn = await grfView(id);
  const maxTick = await page.$$eval(`[data-chart="${name}"] .plot svg [aria-label="y-axis tick label"] text`, (t) => Math.max(...t.map((x) => +x.textContent.replace(/[^\d.-]/g, ''))));
  check(`${what}: the N/BW toggle puts the force axis in newtons`, zn.unit === 'N' && zn.ylabel.includes('(N)') && maxTick > 200 && close(zn.t0, zo.t0, 1e-9), `${zn.ylabel}, top tick ${maxTick}`);
  await page.waitForTimeout(200);
  await page.locator(`[data-chart="${name}"]`).screenshot({ path: path.join(OUT, `grf-zoomed-${id}.png`) });
  const [dl] = await Promise.all([page.waitForEvent('download'), page.click(`[data-chart="${name}"] button[data-export="svg"]`)]);
  const text = fs.readFileSync(await dl.path(), 'utf8');
  fs.writeFileSync(path.join(OUT, `export-grf-zoomed-${id}.svg`), text);
  const cap = [...text.matchAll(/<text class="export-caption"[^>]*>([^<]*)<\/text>/g)].map((m) => m[1]);
  check(`${what}: the exported SVG carries the title, the filters and the time base`, cap.length === 3 && /^time: seconds /.test(cap[2]) && cap[0] === 'Ground reaction force' && cap[1].startsWith(`filter: trial ${id} `) && cap[1].includes(`window ${zn.t0.toFixed(2)}–${zn.t1.toFixed(2)} s`) && cap[1].includes('force in N'), cap.join(' | '));
  await page.click('#grf-reset');
  const r = await grfView(id);
  check(`${what}: Reset shows the whole trial again`, close(r.t0, full.t0, 1e-9) && close(r.t1, full.t1, 1e-9) && readable(r), r.window);
  const csv = await fetch(`${BASE}/api/v1/trials/${id}/forces?format=csv`);
  const href = await page.getAttribute('#trial-forces-csv', 'href');
  check(`${what}: the Forces CSV link serves the series as CSV`, csv.ok && (await csv.text()).startsWith('t_s,fy_N,fx_N') && href.endsWith(`/trials/${id}/forces?format=csv`), href);
}

await step('GRF zoom, units and captions', async () => {
  const trials = (await api('GET', '/trials?limit=1000')).json.items;
  const demo = trials.find((t) => t.condition === 'treadmill' && t.subject_code && t.subject_code.startsWith('DEMO'));
  if (check('the demo treadmill trial is there', !!demo)) await grfChecks(demo.id, 'GRF of the 10 s demo treadmill trial');
  // the demo's real 30 s treadmill trial (server/demo/, the same bytes as ../shared's)
  const real = trials.find((t) => t.subject_code === 'RBDS001' && t.kind === 'running');
  if (check('the demo\'s real 30 s treadmill trial is there', !!real)) await grfChecks(real.id, 'GRF of the 30 s real demo treadmill trial');
  const c3d = path.join(SHARED, 'data/real/fukuchi-bmc-ric/RBDS001runT35.c3d');
  if (!fs.existsSync(c3d)) return skip('GRF of a 30 s real treadmill trial uploaded again', `${c3d} is absent (no ../shared)`);
  await open('#/upload', 'upload');
  await page.selectOption('#up-subject', String(subjectId));
  await page.setInputFiles('#up-files', [c3d]);
  // the demo holds the same bytes: the page says where and skips it unless told to keep it
  const dup = page.locator('select[aria-label="RBDS001runT35.c3d: skip or keep"]');
  await dup.waitFor({ timeout: 20000 });
  check('upload: the demo\'s copy of the file is found by its SHA-256', /already stored: trial \d+ \(subject RBDS001/.test(await page.textContent('#up-list')));
  await dup.selectOption('keep');
  await page.click('#up-go');
  await page.waitForSelector('#up-result li[data-trial]', { timeout: 180000 });
  const id = await page.getAttribute('#up-result li[data-trial]', 'data-trial');
  await grfChecks(id, 'GRF of the 30 s real treadmill trial');
});

// a second synthetic trial with front-foot strikes so the analyses have two groups
await step('second group', async () => {
  const ffs = synthTrial({ si: 0.73 });
  const t = (await api('POST', '/trials', { subject_id: subjectId, condition: 'overground', tags: ['synthetic'] })).json;
  for (const [name, body] of [['ffs_kinematics.csv', ffs.kinematics], ['ffs_forces.csv', ffs.forces]]) {
    await fetch(`${BASE}/api/v1/trials/${t.id}/files?name=${name}`, { method: 'POST', headers: { 'Content-Type': 'application/octet-stream' }, body });
  }
  const s = (await api('GET', `/strikes?trial_id=${t.id}`)).json.items;
  check('second (FFS-contact) synthetic trial analysed', s.length > 0, `${s.length} strikes, patterns ${[...new Set(s.map((x) => x.pattern))]}`);
});

await step('a trial without arm markers', async () => {
  // the synthetic trial again, its elbow and hand cells empty: the full
  // model has no indicators for its strikes, the partial ones do
  const lines = synth.kinematics.split('\n');
  const hi = lines.findIndex((l) => l.startsWith('time,'));
  const cols = lines[hi].split(',');
  const arm = cols.map((c) => /^(elbow|hand)_/.test(c));
  // empty cells: the points are absent (a gap over the whole recording)
  const kin = lines.map((l, j) => (j <= hi || !l ? l : l.split(',').map((v, i) => (arm[i] ? '' : v)).join(','))).join('\n');
  const t = (await api('POST', '/trials', { subject_id: subjectId, condition: 'overground', tags: ['noarms'] })).json;
  const up = async (name, body) => (await fetch(`${BASE}/api/v1/trials/${t.id}/files?name=${name}`, { method: 'POST', body })).status;
  const s1 = await up('noarms_kinematics.csv', kin), s2 = await up('noarms_forces.csv', synth.forces);
  const n = (await api('GET', `/strikes?trial_id=${t.id}`)).json.items.length;
  check('a trial without arm markers is stored with strikes', s1 === 201 && s2 === 201 && n > 0, `${s1} ${s2}, ${n} strikes`);
});

await step('strike-index page', async () => {
  if (!(await haveStrikes('strike-index page', '#/si', 'si'))) return;
  await open('#/si', 'si');
  await page.waitForSelector('[data-chart="si-Tc"] svg', { timeout: 30000 });
  const ref = (await api('POST', '/analyses/sweep', { filter: {}, group_by: 'pattern', model: 'full', si: { from: 0, to: 1, step: 0.01 } })).json;
  for (const k of ['Tc', 'm_eff', 'mu_c', 'Tc_tilde']) {
    const n = await marks('si-' + k, 'mean ' + ref.groups[0].key);
    check(`SI plot ${k}: a mean curve per group`, n === 1 && (await page.$$eval(`[data-chart="si-${k}"] svg [aria-label^="mean "]`, (e) => e.length)) === ref.groups.length);
  }
  check('SI plot shades the valid ranges', (await marks('si-Tc', 'valid-range')) === 2);
  const hasBoth = ref.groups.some((g) => g.key === 'RFS') && ref.groups.some((g) => g.key === 'FFS');
  if (hasBoth) check('SI plot draws the combined curve', (await marks('si-Tc', 'combined')) >= 1);
  else skip('SI combined curve', `groups ${ref.groups.map((g) => g.key)}`);
  await shot('si');
  // the figure's data table against the API
  await page.click('details summary');
  const row = await page.$$eval('[data-table^="si-sweep"] tbody tr', (rows) => rows.map((r) => [...r.cells].map((c) => c.textContent)));
  const g0 = ref.groups[0];
  const i15 = ref.si.findIndex((x) => Math.abs(x - 0.15) < 1e-9);
  const tr = row.find((r) => Math.abs(+r[0] - 0.15) < 1e-9 && r[1] === g0.key);
  check('SI table matches the API sweep (Tc mean at SI 0.15)', tr && close(+tr[3], g0.Tc_mean[i15], 1e-3), tr ? `${tr[3]} vs ${g0.Tc_mean[i15]}` : 'row missing');
  await shot('si');
  // an export says what made it: the title and the filter bar's state
  await page.selectOption('form.filters select[name="foot"]', 'left');
  await page.waitForSelector('[data-chart="si-Tc"] svg', { timeout: 30000 });
  await page.waitForTimeout(500);
  const [siDl] = await Promise.all([page.waitForEvent('download'), page.click('[data-chart="si-Tc"] button[data-export="svg"]')]);
  const siSvg = fs.readFileSync(await siDl.path(), 'utf8');
  const siCap = [...siSvg.matchAll(/<text class="export-caption"[^>]*>([^<]*)<\/text>/g)].map((m) => m[1]);
  const siTitle = await page.textContent('[data-chart="si-Tc"] figcaption .title');
  check('SI export carries its title and the filters', siCap[0] === siTitle && /^filter: .*foot left.*model full/.test(siCap[1] || ''), siCap.join(' | '));
  await page.evaluate(() => document.querySelectorAll('main details').forEach((d) => { d.open = true; }));
  const [tDl] = await Promise.all([page.waitForEvent('download'), page.click('.tablewrap:has([data-table^="si-sweep"]) button[data-export="csv"]')]);
  const tLines = fs.readFileSync(await tDl.path(), 'utf8').split(/\r?\n/);
  check('SI table CSV starts with # title: and # filter:', tLines[0].startsWith('# title: Sweep data') && /^# filter: .*foot left/.test(tLines[1]), tLines.slice(0, 2).join(' | '));
  await page.selectOption('form.filters select[name="foot"]', '');
  await page.waitForTimeout(500);
  // strikes without the full model's indicators (the real trial's marker set
  // has no arms): no four empty charts, but a notice offering their variants
  const real = (await api('GET', '/strikes?tag=noarms&limit=1000')).json.items
    .filter((s) => s.status === 'ok' && (s.foot === 'left' || s.foot === 'right') && s.pattern);
  const hasFull = real.some((s) => Number.isFinite(s.indicators.full && s.indicators.full.Tc));
  const other = ['hat', '4seg', '3seg', '2seg'].filter((v) => real.some((s) => Number.isFinite(s.indicators[v] && s.indicators[v].Tc)));
  if (real.length && !hasFull && other.length) {
    await page.fill('form.filters input[name="tag"]', 'noarms');
    await page.press('form.filters input[name="tag"]', 'Enter');
    await page.waitForSelector('#si-empty', { timeout: 30000 });
    const offers = await page.$$eval('#si-empty button', (b) => b.map((x) => x.textContent));
    check('SI page: says the model has no indicators and offers the strikes\' variants', offers.length === other.length && offers.every((t, i) => t.includes(other[i])), offers.join(', '));
    await page.click('#si-empty button');
    await page.waitForSelector('[data-chart="si-Tc"] svg', { timeout: 30000 });
    check('SI page: the offered variant draws its curves', (await page.$$eval('[data-chart="si-Tc"] svg [aria-label^="mean "]', (e) => e.length)) >= 1
      && (await page.$eval('form.filters select[name="model"]', (e) => e.value)) === other[0]);
    await shot('si-no-full');
  } else skip('SI page without full-model indicators', `real strikes ${real.length}, full ${hasFull}, others ${other}`);
});

await step('models page', async () => {
  if (!(await haveStrikes('models page', '#/models', 'models'))) return;
  await open('#/models', 'models');
  await page.waitForSelector('#models-charts svg', { timeout: 60000 });
  await page.waitForSelector('[data-table="table3-mu_c"]', { timeout: 30000 });
  const strikes = (await api('GET', '/strikes?limit=1000')).json.items;
  const groups = [...new Set(strikes.map((s) => s.pattern || 'none'))];
  const nCharts = await page.$$eval('#models-charts figure', (f) => f.length);
  // the groups of every variant's sweep (a strike the full model cannot take, e.g. without arms, may be in the partial models)
  const sweepGroups = [...new Set((await Promise.all(['full', 'hat', '4seg', '3seg', '2seg'].map((v) => api('POST', '/analyses/sweep', { filter: {}, group_by: 'pattern', model: v, si: { from: 0, to: 1, step: 0.01 } }))))
    .flatMap((r) => r.json.groups.map((x) => x.key)))];
  const chartTitles = await page.$$eval('#models-charts figure .title', (t) => t.map((x) => x.textContent));
  check('model comparison: a chart per group and indicator', nCharts === sweepGroups.length * 2, `${nCharts} for groups ${sweepGroups}: ${chartTitles.join(' | ')}`);
  const curves = await page.$$eval('#models-charts figure:first-child svg [aria-label^="mean "]', (e) => e.length);
  check('model comparison: five variant curves', curves === 5);
  const t3 = await page.$$eval('[data-table="table3-mu_c"] tbody tr', (rows) => rows.map((r) => [...r.cells].map((c) => c.textContent)));
  const g = 'RFS', gi = groups.indexOf(g);
  // the complete strikes (status ok, known foot, a pattern): what the analyses use
  const complete = (s) => s.status === 'ok' && (s.foot === 'left' || s.foot === 'right') && !!s.pattern;
  const vals = strikes.filter(complete).filter((s) => s.pattern === g).map((s) => s.indicators && s.indicators['2seg'] && s.indicators['2seg'].mu_c).filter(Number.isFinite);
  const m = vals.reduce((a, b) => a + b, 0) / vals.length;
  const head = await page.$$eval('[data-table="table3-mu_c"] thead th', (c) => c.map((x) => x.textContent));
  const col = head.indexOf('RFS μ_c mean');
  check('table 3: mu_c of 2seg (RFS) matches the strikes', t3.length === 5 && gi >= 0 && col > 0 && close(+t3[4][col], m, 1e-3), `${t3[4] && t3[4][col]} vs ${m}`);
  // the models on the same strikes: the paired table is the API's comparisons
  await page.waitForSelector('[data-table="models-paired"] tbody tr', { timeout: 30000 });
  const cmp = (await api('POST', '/analyses/models', { filter: {}, reference: 'full' })).json;
  const prow = await page.$$eval('[data-table="models-paired"] tbody tr', (rows) => rows.map((r) => [...r.cells].map((c) => c.textContent)));
  const c0 = cmp.comparisons.find((c) => c.model === 'hat' && c.quantity === 'Tc');
  const r0 = prow.find((r) => r[0] === 'hat' && r[1] === 'Tc (J)');
  check('models: hat against full on the same strikes, n pairs and paired p the API\'s', c0 && r0 && +r0[2] === c0.n
    && (c0.paired ? close(+r0[8], c0.paired.p, 5e-3, 1e-12) : r0[8] === '–'), `${r0 && r0.join(' | ')}`);
  check('models: the summaries say they are not paired', /not paired/.test(await page.textContent('[data-table="models-summary"]').catch(() => '') + (await page.textContent('main'))));
  await shot('models');
  // a model without indicators for the filtered strikes: "–" and n = 0, not "0 ± 0"
  const noarms = (await api('POST', '/analyses/models', { filter: { tag: 'noarms' } })).json;
  const noFull = noarms && noarms.models && noarms.models[0].Tc.n === 0;
  if (noFull) {
    await page.fill('form.filters input[name="tag"]', 'noarms');
    await page.press('form.filters input[name="tag"]', 'Enter');
    await page.waitForFunction(() => { const r = document.querySelector('[data-table="models-summary"] tbody tr'); return r && r.cells[1].textContent === '0'; }, null, { timeout: 30000 });
    const row = await page.$eval('[data-table="models-summary"] tbody tr', (r) => [...r.cells].map((c) => c.textContent));
    check('models summary: a model without indicators shows – and n = 0', row[0] === 'full' && row[1] === '0' && row.slice(2).every((c) => c === '–'), row.join(' | '));
  } else skip('models summary without indicators', 'the armless strikes have full-model indicators');
});

await step('statistics page', async () => {
  if (!(await haveStrikes('statistics page', '#/stats', 'stats'))) return;
  await open('#/stats', 'stats');
  await page.waitForSelector('[data-chart="scatter-Tc-F_imp"] svg', { timeout: 60000 });
  const corr = (await api('POST', '/analyses/correlation', { filter: {}, model: 'full', x: 'F_imp', y: 'Tc' })).json;
  check('scatter: one dot per strike of the correlation', (await marks('scatter-Tc-F_imp', 'strike')) === corr.n, `${await marks('scatter-Tc-F_imp', 'strike')} vs n ${corr.n}`);
  check('scatter: least-squares line drawn, r shown', (await marks('scatter-Tc-F_imp', 'fit')) === 1 && (await page.textContent('[data-chart="scatter-Tc-F_imp"] .note')).includes(`r = ${Number(corr.r.toPrecision(4))}`.replace(/(\.\d*?)0+$/, '$1')));
  const grp = (await api('POST', '/analyses/groups', { filter: {}, group_by: 'pattern', model: 'full', indicator: 'Tc' })).json;
  check('box plot: a box per group', (await marks('box-Tc', 'box')) === grp.groups.filter((x) => x.summary && x.summary.n > 0).length);
  const medians = (await titles('box-Tc', 'median')).map((t) => t.split(': '));
  const byKey = Object.fromEntries(grp.groups.map((g) => [g.key, g.summary.median]));
  check('box plot medians are the API\'s', medians.length > 0 && medians.every(([k, v]) => close(+v, byKey[k], 1e-9)), medians.map((m) => m.join(' ')).join(', '));
  // the tests table: one row per test, each with its unit and n
  const trow = await page.$$eval('[data-table="tests-full"] tbody tr', (rows) => rows.map((r) => [...r.cells].map((c) => c.textContent)));
  const heads = await page.$$eval('[data-table="tests-full"] thead th', (th) => th.map((c) => c.textContent));
  const ip = heads.indexOf('p'), iu = heads.indexOf('unit'), inn = heads.indexOf('n'), it = heads.indexOf('test');
  const tc = trow.find((r) => r[0].startsWith('Tc') && r[it] === 'Student t-test');
  if (grp.ttest && grp.ttest.student) {
    check('tests table: Student p of Tc matches the API', tc && close(+tc[ip], grp.ttest.student.p, 5e-3, 1e-12) /* shown to 3 significant digits */, `${tc && tc[ip]} vs ${grp.ttest.student.p}`);
    const unitWord = { subjects: 'per-subject means', strikes: 'strikes' }[grp.ttest.unit];
    check('tests table: the test\'s unit and n per group are shown', tc && tc[iu].startsWith(unitWord) && tc[inn] === `${grp.ttest.n_a} vs ${grp.ttest.n_b}`, `${tc && tc[iu]} / ${tc && tc[inn]}`);
    check('box plot caption names the test and its unit', (await page.textContent('[data-chart="box-Tc"] .note')).includes(`on ${unitWord} (n = ${grp.ttest.n_a} vs ${grp.ttest.n_b})`));
  } else skip('t-test p', 'one group only');
  check('no group of incomplete strikes ("none")', !grp.groups.some((g) => g.key === 'none'), grp.groups.map((g) => g.key).join(', '));
  await shot('stats');
  // a filter: only RFS strikes leaves one box per plot
  await page.selectOption('form.filters select[name="pattern"]', 'RFS');
  await page.waitForFunction(() => document.querySelectorAll('[data-chart="box-Tc"] svg [aria-label="box"]').length === 1, null, { timeout: 30000 });
  const rfsOnly = (await api('POST', '/analyses/groups', { filter: { pattern: 'RFS' }, group_by: 'pattern', model: 'full', indicator: 'Tc' })).json;
  const med = (await titles('box-Tc', 'median'))[0].split(': ');
  check('statistics filter by pattern: one box, the API\'s RFS median', med[0] === 'RFS' && close(+med[1], rfsOnly.groups[0].summary.median, 1e-9), med.join(' '));
});

await step('report', async () => {
  if (!subjectId) { skip('report', 'no subject'); return; }
  await page.goto('about:blank');
  await page.goto(BASE + `/#/report?subject=${subjectId}`);
  await page.waitForSelector('#report-title[data-ready]', { timeout: 60000 });
  const listed = (await api('GET', `/strikes?subject_id=${subjectId}&limit=1000`)).json.items;
  const rows = await page.$$eval('[data-table$="-strikes"] tbody tr[data-strike]', (tr) => tr.map((r) => +r.dataset.strike));
  check('report: the subject\'s strikes, every one', listed.length > 0 && rows.length === listed.length && listed.every((s) => rows.includes(s.id)), `${rows.length} rows, ${listed.length} strikes`);
  const subj = (await api('GET', `/subjects/${subjectId}`)).json;
  check('report: names the subject', (await page.textContent('#report-title')).includes(subj.code));
  check('report: SI figures drawn', (await page.$$('#report-figures figure.chart svg')).length >= 4);
  // the fit per trial, per stage (the upper body's only where the trial has it)
  const fitCells = await page.$$eval('[data-table$="-trials"] tbody tr', (trs) => trs.map((tr) => Object.fromEntries([...tr.querySelectorAll('[data-fit]')].map((e) => [e.dataset.fit, e.textContent]))));
  const tq = [];
  for (const t of (await api('GET', `/trials?subject_id=${subjectId}&sort=id&order=asc`)).json.items.filter((x) => x.kind !== 'static')) tq.push((await api('GET', `/trials/${t.id}`)).json.quality || {});
  const fitOk = fitCells.length === tq.length && tq.every((q, i) => ['total', 'legs', 'upper'].every((k) => (Number.isFinite(q[`rms_residual_${k}_mm`]) ? Math.abs(parseFloat(fitCells[i][k].replace(/^\D+/, '')) - q[`rms_residual_${k}_mm`]) <= 0.005 * Math.abs(q[`rms_residual_${k}_mm`]) + 1e-6 : !(k in fitCells[i]))));
  check('report: each trial\'s fit RMS, all points, legs and upper body, as the API\'s', fitOk && fitCells.some((c) => 'legs' in c), JSON.stringify(fitCells));
  check('report: parameters and versions', (await page.textContent('main')).includes('pipeline_version') && (await page.textContent('main')).includes('kin_cutoff_hz'));
  await shot('report');
  const pdf = await page.pdf({ format: 'A4', printBackground: true });
  fs.writeFileSync(path.join(OUT, 'report.pdf'), pdf);
  check('report: page.pdf() gives a PDF', pdf.length > 20000 && pdf.subarray(0, 5).toString() === '%PDF-', `${pdf.length} bytes`);
  // A4 (issue 20): pages, nothing clipped, the body mass used, parameters in words
  const npages = (pdf.toString('latin1').match(/\/Type\s*\/Page[^s]/g) || []).length;
  check('report: the PDF has its pages', npages >= 2 && npages <= 40, `${npages} pages`);
  const text = await page.textContent('main');
  check('report: the body mass the analyses used, with its source', /body mass the analyses used/.test(text) && /\((the subject record|the force plates|the file|Table 4)/.test(text));
  const vrow = await page.$$eval('[data-table$="-params"] tbody tr', (rows) => rows.filter((r) => r.cells[0].textContent === 'vertical_axis').map((r) => r.cells[1].textContent)[0]);
  check('report: parameters in words (vertical_axis)', /^[XYZ]$/.test(vrow || ''), vrow);
  await page.setViewportSize({ width: 794, height: 1123 }); // A4 at 96 dpi
  await page.emulateMedia({ media: 'print' });
  check('report: navigation and buttons hidden in print', !(await page.isVisible('header.top')) && !(await page.isVisible('#report-print')));
  const clipped = await page.evaluate(() => [...document.querySelectorAll('main table.data')].filter((t) => t.getBoundingClientRect().right > document.documentElement.clientWidth + 1).map((t) => t.closest('[data-table]')?.dataset.table || 'table'));
  check('report: no table wider than the A4 page in print', clipped.length === 0, clipped.join(', '));
  const legends = await page.evaluate(() => [...document.querySelectorAll('#report-figures svg g.legend')].filter((g) => { const s = g.ownerSVGElement.getBoundingClientRect(), r = g.getBoundingClientRect(); return r.right > s.right + 1 || r.left < s.left - 1; }).length);
  check('report: legends inside their figures in print', legends === 0, `${legends} cut`);
  await page.emulateMedia({ media: 'screen' });
  await page.setViewportSize({ width: 1366, height: 900 });
  // a lower-body runner (the demo's RBDS001): the fullest model its data support, estimated
  const rbds = (await api('GET', '/subjects?q=RBDS001')).json.items[0];
  if (rbds) {
    await page.goto('about:blank');
    await page.goto(BASE + `/#/report?subject=${rbds.id}`);
    await page.waitForSelector('#report-title[data-ready]', { timeout: 60000 });
    const m = await page.$eval('#report-model', (e) => e.value);
    const note = await page.textContent('#report-model-note');
    check('report: a lower-body runner\'s figures use hat, its upper body estimated', m === 'hat' && /estimated/.test(note), `${m}: ${note.slice(0, 90)}`);
    const empty = await page.$$eval('#report-figures figure.chart', (fs) => fs.filter((f) => !f.querySelector('svg')).length);
    check('report: its figures are drawn', empty === 0, `${empty} empty`);
    // on screen at 1280 px (issue: the strikes table ran past the window): the report's tables fit their box
    await page.setViewportSize({ width: 1280, height: 900 });
    await page.waitForTimeout(300);
    const wide = await page.$$eval('main .report-section table.data', (ts) => ts.filter((t) => t.getBoundingClientRect().width > t.closest('.tablebox').clientWidth + 1).map((t) => `${t.dataset.table} ${Math.round(t.getBoundingClientRect().width)} px in ${t.closest('.tablebox').clientWidth}`));
    check('report: on a 1280 px screen every table fits its box (strikes, trials, parameters)', wide.length === 0 && (await page.evaluate(() => document.documentElement.scrollWidth <= document.documentElement.clientWidth)), wide.join(', '));
    await page.setViewportSize({ width: 1366, height: 900 });
    const fits = await page.$$eval('[data-table$="-trials"] [data-fit]', (es) => es.map((e) => e.dataset.fit));
    check('report: a lower-body runner\'s fit shows the legs\' residual, no upper body\'s', fits.includes('legs') && !fits.includes('upper'), fits.join(' '));
    // its trial page: every estimated row states the range of all three indicators, the API's
    const rt = (await api('GET', `/trials?subject_id=${rbds.id}&limit=10`)).json.items.find((t) => (t.file_names || []).some((n) => /RBDS001run/.test(n)));
    if (rt) {
      const st = (await api('GET', `/strikes?trial_id=${rt.id}&limit=1`)).json.items[0];
      const hatRange = st.indicators.hat.range;
      await page.goto(BASE + `/#/trial/${rt.id}`);
      await page.waitForSelector('main[data-ready="trial"]', { timeout: 60000 });
      const sel = `[data-table="trial-${rt.id}-indicators"]`;
      const heads = await page.$$eval(`${sel} thead th`, (ths) => ths.map((t) => t.textContent));
      const col = (label) => heads.indexOf(label);
      const first = await page.$$eval(`${sel} tbody tr`, (rows) => rows.map((r) => [...r.cells].map((c) => c.textContent)).find((c) => c[1] === 'hat'));
      const lo = (x) => Number(String(x).split('–')[0]);
      const ok = ['Tc', 'm_eff', 'μ_c'].every((k) => col(`${k} 5–95 %`) > 0) && first &&
        Math.abs(lo(first[col('μ_c 5–95 %')]) - hatRange.mu_c[0]) <= 1e-3 * Math.abs(hatRange.mu_c[0]) + 1e-3 &&
        Math.abs(lo(first[col('Tc 5–95 %')]) - hatRange.Tc[0]) <= 1e-3 * Math.abs(hatRange.Tc[0]) + 1e-3;
      check('trial page: an estimated hat row states the Tc, m_eff and μ_c ranges, the API\'s', ok, `${heads.join('|')} / ${first && first.join('|')} / ${JSON.stringify(hatRange)}`);
    } else check('trial page: the demo has RBDS001\'s running trial', false, 'no RBDS001run trial');
  }
});

await step('what-if page', async () => {
  await open('#/whatif', 'whatif');
  await page.waitForFunction(() => /evaluated/.test(document.querySelector('#whatif-status').textContent), null, { timeout: 20000 });
  const s = exampleState('RFS');
  const body = (si) => ({ model: 'full', contact_foot: s.contact_foot, strike_index: si, points: s.points, velocities: s.velocities });
  const kpi = async (k) => +(await page.textContent(`[data-kpi="${k}"] .v`));
  const r0 = (await api('POST', '/evaluate', body(0.15))).json;
  check('what-if shows the evaluate result of the RFS example', close(await kpi('Tc'), r0.Tc, 1e-3) && close(await kpi('m_eff'), r0.m_eff, 1e-3), `Tc ${await kpi('Tc')} vs ${r0.Tc}`);
  check('what-if stick figure: 12 segments, Q and v_Q', (await marks('whatif-stick', 'segment')) === 12 && (await marks('whatif-stick', 'Q')) === 1 && (await marks('whatif-stick', 'v_Q')) === 1);
  // keyboard: focus the SI slider and step it up ten times
  await page.focus('#slider-si');
  for (let i = 0; i < 10; i++) await page.keyboard.press('ArrowRight');
  await page.waitForFunction(() => document.querySelector('output[for="slider-si"]').textContent === '0.25');
  await page.waitForTimeout(600);
  const r1 = (await api('POST', '/evaluate', body(0.25))).json;
  check('what-if follows the SI slider (keyboard)', close(await kpi('Tc'), r1.Tc, 1e-3), `Tc ${await kpi('Tc')} vs ${r1.Tc}`);
  const t0 = Date.now();
  for (let i = 0; i < 20; i++) await page.fill('#slider-knee_c', String(i - 10));
  await page.waitForTimeout(400);
  check('what-if stays live while dragging a joint slider', (await kpi('Tc')) > 0 && Date.now() - t0 < 10000, `${Date.now() - t0} ms for 20 moves`);
  await shot('whatif');
  // a stored strike as the starting state: the page's numbers are the stored ones
  const st = (await api('GET', `/strikes?trial_id=${synthTrialId}`)).json.items.find((x) => x.indicators && x.indicators.full && Number.isFinite(x.indicators.full.Tc));
  if (!st) return skip('what-if from a stored strike', 'no strike with indicators');
  await open(`#/whatif?strike=${st.id}`, 'whatif');
  await page.waitForFunction((id) => document.querySelector('#whatif-source').value === 'strike:' + id && /evaluated/.test(document.querySelector('#whatif-status').textContent), st.id, { timeout: 20000 });
  await page.waitForTimeout(500);
  check('what-if from a stored strike reproduces its stored Tc and m_eff', close(await kpi('Tc'), st.indicators.full.Tc, 1e-3) && close(await kpi('m_eff'), st.indicators.full.m_eff, 1e-3),
    `Tc ${await kpi('Tc')} vs ${st.indicators.full.Tc}, m_eff ${await kpi('m_eff')} vs ${st.indicators.full.m_eff}`);
  // a real strike without arms or head: the page picks the most complete variant it allows
  if (!realTrialId) return skip('what-if from a real strike', 'no real trial');
  const rs = (await api('GET', `/strikes?trial_id=${realTrialId}`)).json.items.find((x) => Object.values(x.indicators || {}).some((r) => Number.isFinite(r.Tc)));
  if (!rs) return skip('what-if from a real strike', 'the real trial has no strike with indicators');
  const v = ['full', 'hat', '4seg', '3seg', '2seg'].find((m) => rs.indicators[m] && Number.isFinite(rs.indicators[m].Tc));
  await open(`#/whatif?strike=${rs.id}`, 'whatif');
  await page.waitForFunction((id) => document.querySelector('#whatif-source').value === 'strike:' + id && /evaluated/.test(document.querySelector('#whatif-status').textContent), rs.id, { timeout: 20000 });
  await page.waitForTimeout(500);
  check(`what-if from a real strike: model ${v}, its stored Tc`, (await page.inputValue('#whatif-model')) === v && close(await kpi('Tc'), rs.indicators[v].Tc, 1e-3), `Tc ${await kpi('Tc')} vs ${rs.indicators[v].Tc}`);
  await page.fill('#slider-knee_c', '8');
  await page.waitForTimeout(600);
  check('what-if: a joint slider on a state with missing points still evaluates', /evaluated/.test(await page.textContent('#whatif-status')) && (await kpi('Tc')) > 0);
  await shot('whatif-real');
});

// issue 11: the lab's work in the browser (open mode)
await step('curation', async () => {
  const dialogs = [];
  const onDialog = (d) => { dialogs.push(d.message()); d.accept(); };
  page.on('dialog', onDialog);
  try {
    // the skip link focuses <main> and keeps the page
    await open('#/trials', 'trials');
    await page.focus('a.skip');
    await page.keyboard.press('Enter');
    await page.waitForTimeout(300);
    check('skip link focuses the main element', await page.evaluate(() => document.activeElement && document.activeElement.id === 'main'));
    check('skip link keeps the page (no "Not found")', page.url().endsWith('#/trials') && !(await page.isVisible('h1:text("Not found")')), page.url());
    await page.goto(BASE + '/#main');
    await page.waitForTimeout(500);
    check('#main typed in the address bar is not a page', !(await page.isVisible('h1:text("Not found")')));

    // what-if for a strike with no pre-impact state: says why
    const fo = (await api('POST', '/trials', { subject_id: subjectId, condition: 'overground' })).json;
    await fetch(`${BASE}/api/v1/trials/${fo.id}/files?name=only_forces.csv`, { method: 'POST', headers: { 'Content-Type': 'application/octet-stream' }, body: synth.forces });
    const noState = ((await api('GET', `/strikes?trial_id=${fo.id}`)).json.items || [])[0];
    if (noState) {
      await open(`#/whatif?strike=${noState.id}`, 'whatif');
      await page.waitForSelector('#whatif-why', { timeout: 10000 });
      const why = await page.textContent('#whatif-why');
      check('what-if says why a strike without pre-impact state cannot be opened', /has no pre-impact state/.test(why) && !/undefined/.test(why + (await page.textContent('main'))), why);
    } else skip('what-if without state', 'the force-only trial has no strike');

    // Upload: two TRC+MOT pairs dropped at once make two trials, paired by stem
    const dir = fs.mkdtempSync(path.join(tmp, 'pairs-'));
    const names = ['Run_3.trc', 'Run_4.trc', 'Run_3_grf.mot', 'Run_4_forces.mot'];
    for (const n of names) fs.writeFileSync(path.join(dir, n), 'x');
    await open('#/upload', 'upload');
    await page.setInputFiles('#up-files', names.map((n) => path.join(dir, n)));
    const groups = await page.$$eval('#up-list li strong', (l) => l.map((x) => x.textContent));
    check('two TRC+MOT pairs are two trials paired by name stem', groups.length === 2 && groups.some((g) => g.includes('Run_3.trc + Run_3_grf.mot')) && groups.some((g) => g.includes('Run_4.trc + Run_4_forces.mot')), groups.join(' | '));
    await page.click('text=Clear');

    // Upload a pair; the list is empty afterwards; the same files again are
    // recognised as stored (where) and skipped unless kept
    const kin = path.join(dir, 'cur_kinematics.csv'), frc = path.join(dir, 'cur_forces.csv');
    const fresh = synthTrial({ si: 0.3 }); // bytes not stored yet
    fs.writeFileSync(kin, fresh.kinematics);
    fs.writeFileSync(frc, fresh.forces);
    const before = (await api('GET', '/trials?limit=1000')).json.total;
    await page.selectOption('#up-subject', String(subjectId));
    await page.setInputFiles('#up-files', [kin, frc]);
    await page.waitForTimeout(500);
    await page.click('#up-go');
    await page.waitForSelector('#up-result li[data-trial]', { timeout: 60000 });
    const curTrial = +(await page.getAttribute('#up-result li[data-trial]', 'data-trial'));
    check('the list is cleared after a successful batch', (await page.$$eval('#up-list li[data-file]', (l) => l.length)) === 0 && await page.isDisabled('#up-go'));
    await page.setInputFiles('#up-files', [kin, frc]);
    await page.waitForSelector('#up-list .dup a', { timeout: 10000 });
    const dupText = await page.textContent('#up-list');
    check('a file already stored is shown with where it is', dupText.includes(`trial ${curTrial}`) && dupText.includes('S01'), dupText.slice(0, 160));
    check('files already stored are skipped unless kept', await page.isDisabled('#up-go'));
    await page.selectOption('#up-list li[data-file="cur_forces.csv"] select', 'keep');
    check('"upload it again" makes a stored file sendable', !(await page.isDisabled('#up-go')));
    await page.click('text=Clear');
    const after = (await api('GET', '/trials?limit=1000')).json.total;
    check('one batch made one trial (nothing re-sent)', after === before + 1, `${before} -> ${after}`);

    // the trial page: edit the metadata
    await open(`#/trial/${curTrial}`, 'trial');
    await page.click('#trial-edit-box summary');
    await page.fill('#te-footwear', 'minimal shoe');
    await page.fill('#te-tags', 'curated, web-test');
    await page.click('#te-save');
    await page.waitForFunction(() => document.querySelector('main').dataset.ready === 'trial' && /minimal shoe/.test(document.querySelector('main').textContent), null, { timeout: 10000 });
    const te = (await api('GET', `/trials/${curTrial}`)).json;
    check('trial edited in the browser (after a confirmation)', te.footwear === 'minimal shoe' && te.tags.includes('curated') && dialogs.some((m) => /Save the changes/.test(m)), `${te.footwear} ${te.tags}`);

    // events on the GRF: click sets the onset, then save; delete; add
    const list0 = (await api('GET', `/strikes?trial_id=${curTrial}&sort=onset&excluded=all`)).json.items;
    const s0 = list0.find((x) => x.plate != null) || list0[0];
    await page.waitForSelector(`[data-chart="trial-${curTrial}-grf-strike"] svg`, { timeout: 20000 });
    await page.selectOption('#grf-strike', String(s0.id));
    await page.waitForTimeout(300);
    await page.selectOption('#ev-mode', 'onset');
    await page.locator(`[data-chart="trial-${curTrial}-grf-strike"] svg`).first().scrollIntoViewIfNeeded();
    const box = await page.locator(`[data-chart="trial-${curTrial}-grf-strike"] svg`).first().boundingBox();
    await page.mouse.click(box.x + box.width * 0.3, box.y + box.height * 0.5);
    await page.waitForTimeout(300);
    const clicked = +(await page.inputValue('#ev-onset'));
    check('a click on the GRF sets the new onset', Number.isFinite(clicked) && Math.abs(clicked - s0.onset) < 0.5 && Math.abs(clicked - s0.onset) > 1e-4, `${clicked} vs ${s0.onset}`);
    check('the new onset is drawn on the GRF', (await marks(`trial-${curTrial}-grf-strike`, 'edit-onset')) === 1);
    // drag the new onset's line 40 px to the right
    const line = await page.locator(`[data-chart="trial-${curTrial}-grf-strike"] svg [aria-label="edit-onset"]`).first().boundingBox();
    const lx = line.x + line.width / 2, ly = line.y + line.height / 2;
    await page.mouse.move(lx, ly);
    await page.mouse.down();
    await page.mouse.move(lx + 20, ly);
    await page.mouse.move(lx + 40, ly);
    await page.mouse.up();
    await page.waitForTimeout(300);
    const dragged = +(await page.inputValue('#ev-onset'));
    check('dragging the onset line moves the new onset later', dragged > clicked + 1e-4, `${clicked} -> ${dragged}`);
    const newOnset = +(s0.onset + 0.004).toFixed(4);
    await page.fill('#ev-onset', String(newOnset));
    await page.click('#ev-save');
    await page.waitForFunction((id) => document.querySelector(`tr[data-strike="${id}"]`) && /edited/.test(document.querySelector(`tr[data-strike="${id}"]`).textContent), s0.id, { timeout: 20000 });
    const m = (await api('GET', `/strikes/${s0.id}`)).json;
    check('saved events: the strike keeps its id, moves, is marked edited', m.edited === true && Math.abs(m.onset - newOnset) < 0.0015, `onset ${m.onset} (wanted ${newOnset}), edited ${m.edited}`);
    const n1 = (await api('GET', `/strikes?trial_id=${curTrial}&excluded=all`)).json.total;
    const victim = (await api('GET', `/strikes?trial_id=${curTrial}&sort=onset&excluded=all`)).json.items.find((x) => x.id !== s0.id);
    await page.selectOption('#grf-strike', String(victim.id));
    await page.click('#ev-delete');
    await page.waitForFunction((id) => document.querySelector('main').dataset.ready === 'trial' && !document.querySelector(`tr[data-strike="${id}"]`), victim.id, { timeout: 20000 });
    const n2 = (await api('GET', `/strikes?trial_id=${curTrial}&excluded=all`)).json.total;
    check('a false strike deleted from the trial page', n2 === n1 - 1, `${n1} -> ${n2}`);
    await page.fill('#ev-onset', String(victim.onset));
    await page.fill('#ev-toe', String(+(victim.onset + (victim.force.stance_time || 0.2)).toFixed(4)));
    await page.selectOption('#ev-plate', victim.plate == null ? '' : String(victim.plate));
    await page.selectOption('#ev-foot', victim.foot === 'right' ? 'right' : 'left');
    await page.click('#ev-add');
    await page.waitForFunction((n) => document.querySelectorAll('[data-table$="-strikes"] tbody tr[data-strike]').length === n, n1, { timeout: 20000 });
    const n3 = (await api('GET', `/strikes?trial_id=${curTrial}&excluded=all`)).json.total;
    check('a missed strike added from the trial page', n3 === n1, `${n2} -> ${n3}`);
    await page.waitForFunction(() => document.querySelectorAll('#edits tbody tr[data-edit]').length >= 3, null, { timeout: 20000 }).catch(() => {});
    const edits = await page.$$eval('#edits tbody tr[data-edit]', (r) => r.length);
    check('the edits panel lists the three edits', edits === 3, `${edits}`);
    // all of it survives the page's Re-analyse
    const ids = JSON.stringify((await api('GET', `/strikes?trial_id=${curTrial}&sort=onset&excluded=all`)).json.items.map((x) => [x.id, x.edited]));
    await Promise.all([page.waitForResponse((r) => r.url().includes(`/trials/${curTrial}/reanalyse`), { timeout: 30000 }), page.click('#trial-reanalyse')]);
    await page.waitForTimeout(1000);
    const ids2 = JSON.stringify((await api('GET', `/strikes?trial_id=${curTrial}&sort=onset&excluded=all`)).json.items.map((x) => [x.id, x.edited]));
    check('edits and ids survive the page\'s Re-analyse', ids === ids2, `${ids} -> ${ids2}`);
    await page.click(`[data-chart="trial-${curTrial}-grf-strike"]`);
    await shot('trial-curation');

    // delete a trial from the list, after a confirmation
    await open('#/trials', 'trials');
    await page.click(`button[aria-label="delete trial ${fo.id}"]`);
    await page.waitForTimeout(800);
    check('a trial deleted from the trial list (after a confirmation)', (await api('GET', `/trials/${fo.id}`)).status === 404 && dialogs.some((x) => /Delete trial/.test(x)));

    // a subject with trials goes with them after a confirmation that says so
    const sx = (await api('POST', '/subjects', { code: 'GONE-1' })).json;
    const tx = (await api('POST', '/trials', { subject_id: sx.id, condition: 'overground' })).json;
    await open(`#/subjects/${sx.id}`, 'subjects');
    await page.click('button.danger:text("Delete")');
    await page.waitForTimeout(800);
    check('a subject with trials deleted with them (cascade confirmed)', (await api('GET', `/subjects/${sx.id}`)).status === 404 && (await api('GET', `/trials/${tx.id}`)).status === 404 && dialogs.some((x) => /AND its 1 trial/.test(x)), dialogs[dialogs.length - 1]);
  } finally {
    page.off('dialog', onDialog);
  }
});

await step('re-analysis with a progress bar', async () => {
  await open('#/admin', 'admin');
  await page.click('#reanalyse-all');
  await page.waitForSelector('#reanalysis progress.batch', { timeout: 10000 });
  await page.waitForFunction(() => (document.querySelector('#reanalysis .batch-text') || {}).textContent?.includes('finished'), null, { timeout: 120000 });
  const text = await page.textContent('#reanalysis .batch-text');
  const m = text.match(/(\d+)\/(\d+) trial/);
  check('re-analyse every trial: the bar reaches done/total', m && m[1] === m[2] && +m[2] > 0, text);
  const bar = await page.$eval('#reanalysis progress.batch', (e) => [e.value, e.max]);
  check('the progress element says the same', bar[0] === bar[1] && bar[1] === +(m || [])[2], JSON.stringify(bar));
  await shot('reanalysis');
});

// issue 17: a strike that fails a plausibility gate is greyed on the trial
// page with its reasons and an Accept button (Qualisys.c3d: a walk)
await step('implausible strikes on the trial page', async () => {
  const file = path.join(SHARED, 'data/real/ezc3d-testFiles/Qualisys.c3d');
  if (!fs.existsSync(file)) return skip('implausible strikes on the trial page', `${file} is absent (no ../shared)`);
  const s = (await api('POST', '/subjects', { code: 'GATE-W', mass: 70 })).json;
  const t = (await api('POST', '/trials', { subject_id: s.id, condition: 'overground' })).json;
  await fetch(`${BASE}/api/v1/trials/${t.id}/files?name=Qualisys.c3d`, { method: 'POST', headers: { 'Content-Type': 'application/octet-stream' }, body: fs.readFileSync(file) });
  await open(`#/trial/${t.id}`, 'trial');
  const rows = await page.$$('table.data tr.implausible');
  check('trial page: the implausible strikes are greyed', rows.length >= 2, `${rows.length} rows`);
  const why = await page.textContent('table.data tr.implausible .gate-reason');
  check('trial page: their reason in words', /Left out of the statistics/.test(why) && /not clearly running/.test(why) && !/_/.test(why.replace(/Accept$/, '')), why);
  check('trial page: the summary counts them', /2 implausible: left out/.test(await page.textContent('#trial-strike-count')));
  // the strike number, its reason, Accept and the exclude box are in view at 1280 px (issue 20)
  await page.setViewportSize({ width: 1280, height: 900 });
  const inView = await page.evaluate(() => {
    const tr = document.querySelector('table.data tr.implausible');
    const wrap = tr.closest('table').parentElement.getBoundingClientRect();
    const right = Math.min(window.innerWidth, wrap.right);
    return ['td:first-child', 'button.accept-strike', 'input[type=checkbox]'].map((q) => { const r = tr.querySelector(q).getBoundingClientRect(); return r.left >= 0 && r.right <= right; });
  });
  check('trial page: number, reason, Accept and exclude in view at 1280 px', inView.every(Boolean), JSON.stringify(inView));
  await page.setViewportSize({ width: 1366, height: 900 });
  await shot('trial-implausible');
  await page.click('table.data tr.implausible button.accept-strike');
  await page.waitForFunction(() => document.querySelectorAll('table.data tr.implausible').length === 1 && /Accepted by the lab/.test(document.querySelector('main').textContent), null, { timeout: 30000 });
  check('trial page: an accepted strike is shown so, the edit listed', /accepted although implausible/.test(await page.textContent('#edits')));
});

await step('admin and login', async () => {
  await open('#/admin', 'admin');
  await page.fill('input[aria-label="new user name"]', 'admin1');
  await page.fill('input[aria-label="new user password"]', 'correct horse battery');
  await page.selectOption('select[aria-label="new user role"]', 'admin');
  await page.click('text=Add user');
  await page.waitForSelector('main[data-ready="login"]', { timeout: 10000 });
  check('the first user ends open mode and the page asks for a login', (await api('GET', '/auth/me')).json.mode === 'accounts');
  // with a user the server leaves open mode: the pages ask for a login
  const anon = await api('GET', '/subjects');
  check('after the first user the API needs a login', anon.status === 401, `status ${anon.status}`);
  await open('#/subjects', 'subjects');
  check('a page without login says so', await page.isVisible('text=Please log in'));
  await open('#/login', 'login');
  await shot('login');
  await page.fill('#login-name', 'admin1');
  await page.fill('#login-password', 'correct horse battery');
  await page.click('form.card button[type="submit"]');
  await page.waitForFunction(() => document.querySelector('#who').textContent.includes('admin1'), null, { timeout: 10000 });
  check('log in through the login page', true);
  await open('#/admin', 'admin');
  await page.fill('input[aria-label="token name"]', 'web-test');
  await page.click('text=Create token');
  await page.waitForSelector('#new-token', { timeout: 10000 });
  const tok = (await page.textContent('#new-token')).trim();
  const me = await fetch(BASE + '/api/v1/auth/me', { headers: { Authorization: 'Bearer ' + tok } });
  const mej = await me.json();
  check('a token created on the admin page works', me.status === 200 && mej.user && mej.user.name === 'admin1', `auth ${mej.auth}`);
  await shot('admin');
  await open('#/subjects', 'subjects');
  check('logged-in pages load', await page.isVisible('text=S01'));
  await shot('subjects-logged-in');
});

await step('tablet width and layout shift', async () => {
  await page.setViewportSize({ width: 820, height: 1180 });
  for (const [hash, ready, name] of [['#/si', 'si', 'si-tablet'], [`#/trial/${synthTrialId}`, 'trial', 'trial-tablet'], ['#/whatif', 'whatif', 'whatif-tablet']]) {
    await open(hash, ready);
    await page.waitForTimeout(1200);
    const overflow = await page.evaluate(() => document.documentElement.scrollWidth - document.documentElement.clientWidth);
    const cls = await page.evaluate(() => window.__cls);
    check(`${name}: no horizontal overflow`, overflow <= 0, `${overflow}px`);
    check(`${name}: layout shift under 0.1`, cls < 0.1, `CLS ${cls.toFixed(4)}`);
    await shot(name);
  }
  await page.setViewportSize({ width: 1366, height: 900 });
});

await step('keyboard navigation', async () => {
  await open('#/trials', 'trials');
  await page.reload(); // focus starts at the top of a fresh document
  await page.waitForSelector('main[data-ready="trials"]', { timeout: 20000 });
  await page.keyboard.press('Tab'); // skip link
  check('the first Tab reaches the skip link', await page.evaluate(() => document.activeElement.classList.contains('skip')));
  await page.keyboard.press('Tab'); // brand
  await page.keyboard.press('Tab'); // Subjects
  await page.keyboard.press('Enter');
  await page.waitForSelector('main[data-ready="subjects"]', { timeout: 10000 });
  check('nav reachable by keyboard: Tab, Tab, Tab, Enter opens Subjects', page.url().endsWith('#/subjects'), page.url());
});

check('no script errors in the pages', consoleErrors.length === 0, consoleErrors.slice(0, 3).join(' | '));

await ctx.close();
server.kill('SIGTERM');
const [code, signal] = await new Promise((r) => (server.exitCode !== null ? r([server.exitCode, null]) : server.on('exit', (c, sg) => r([c, sg]))));
check('the server stops cleanly on SIGTERM', code === 0, `exit ${code}${signal ? ' signal ' + signal : ''}${code ? ': ' + serverLog.split('\n').slice(-8).join(' | ') : ''}`);
fs.rmSync(profile, { recursive: true, force: true });
fs.rmSync(tmp, { recursive: true, force: true });
console.log(`# screenshots: ${OUT}`);
console.log(`${passed} passed, ${failed} failed, ${skipped} skipped`);
process.exit(failed ? 1 : 0);
