// screenshot_demo.mjs: screenshots of the demo's pages as a user sees them, in
// Debian's headless Chromium (playwright-core): a fresh server with the demo
// data (RBDS001: lower-body markers, hat and 4seg with the upper body
// estimated), its trial page and its report. Not a test; for the docs.
//
// usage: node scripts/screenshot_demo.mjs [--bin build-release/server/strikelab] [--out docs/screenshots]
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { launchBrowser } from '../tests/web/harness.mjs';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const arg = (k, d) => { const i = process.argv.indexOf('--' + k); return i > 0 ? process.argv[i + 1] : d; };
const bin = path.resolve(arg('bin', path.join(root, 'build-release/server/strikelab')));
const out = path.resolve(arg('out', path.join(root, 'docs/screenshots')));
const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'sl-shots-'));
const server = spawn(bin, ['serve', '--db', path.join(tmp, 'lab.db'), '--port', '0', '--bind', '127.0.0.1', '--web', path.join(root, 'web/dist')], { stdio: ['ignore', 'pipe', 'pipe'] });
const base = await new Promise((resolve, reject) => {
  let buf = '';
  setTimeout(() => reject(new Error('the server did not start')), 30000);
  server.stdout.on('data', (d) => { buf += d; const m = /serving (http:\/\/[^/\s]+)\//.exec(buf); if (m) resolve(m[1]); });
});
const get = async (p) => (await fetch(base + '/api/v1' + p)).json();
const { page, close } = await launchBrowser({ width: 1280, height: 900 });
try {
  const trials = (await get('/trials?limit=100')).items || [];
  const rbds = trials.find((t) => (t.file_names || []).some((n) => /RBDS001run/.test(n)));
  if (!rbds) throw new Error('the demo has no RBDS001 trial');
  await page.goto(`${base}/#/trial/${rbds.id}`);
  await page.waitForSelector('main[data-ready="trial"]', { timeout: 60000 });
  await page.screenshot({ path: path.join(out, 'demo-rbds001-trial.png'), fullPage: false });
  // the indicators with the upper body estimated: its note and the table's first rows
  await page.locator('#upper-body-note').scrollIntoViewIfNeeded();
  await page.evaluate(() => { document.querySelector('#upper-body-note').scrollIntoView({ block: 'start' }); window.scrollBy(0, -10); });
  await page.screenshot({ path: path.join(out, 'demo-rbds001-trial-estimated.png'), fullPage: false });
  await page.goto(`${base}/#/report?subject=${rbds.subject_id}&trial=${rbds.id}`);
  await page.waitForSelector('main[data-ready="report"]', { timeout: 60000 });
  // the figures at screen size: the model used and how its upper body is got
  await page.locator('h2', { hasText: 'Figures' }).first().scrollIntoViewIfNeeded();
  await page.evaluate(() => window.scrollBy(0, -10));
  await page.screenshot({ path: path.join(out, 'demo-rbds001-report-figures.png'), fullPage: false });
  console.log(`trial ${rbds.id}: ${path.join(out, 'demo-rbds001-trial.png')}, ${path.join(out, 'demo-rbds001-trial-estimated.png')}, ${path.join(out, 'demo-rbds001-report-figures.png')}`);
} finally {
  await close();
  server.kill();
  fs.rmSync(tmp, { recursive: true, force: true });
}
