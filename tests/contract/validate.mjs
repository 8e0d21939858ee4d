// validate.mjs: the contract test's judge. Reads openapi.json and a record
// of real exchanges with the server (tests/http/test_contract.py writes it)
// and checks, with a real JSON Schema 2020-12 validator (ajv), that every
// response is documented: the operation, its status, its media type, and
// its body against the response schema (additionalProperties false: an
// undocumented field fails). Requests to a path with a method it does not
// have must get 405 with an Allow header naming exactly the path's methods.
// Every JSON body the server accepted (2xx) must validate against the
// operation's request schema.
// Every operation must have been seen answering 2xx. Then the document is
// linted with @redocly/cli (zero errors, zero warnings).
// Usage: node validate.mjs OPENAPI.json RECORDS.json [--no-lint]
import { readFileSync } from 'node:fs';
import { spawnSync } from 'node:child_process';
import { createRequire } from 'node:module';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const web = join(here, '..', '..', 'web');
const require = createRequire(join(web, 'package.json'));
let Ajv2020, addFormats;
try {
  Ajv2020 = require('ajv/dist/2020').default;
  addFormats = require('ajv-formats').default;
} catch (e) {
  console.log('skip: web/node_modules has no ajv (scripts/setup.sh test installs it): ' + e.message);
  process.exit(77);
}

const [docPath, recPath, ...flags] = process.argv.slice(2);
const doc = JSON.parse(readFileSync(docPath, 'utf8'));
const records = JSON.parse(readFileSync(recPath, 'utf8'));
const ajv = new Ajv2020({ strict: false, allErrors: true, validateFormats: true });
addFormats(ajv);
const ID = 'https://strikelab.invalid/openapi.json';
ajv.addSchema({ ...doc, $id: ID });

const METHODS = ['get', 'put', 'post', 'delete', 'patch'];
const esc = (s) => s.replace(/~/g, '~0').replace(/\//g, '~1');
const failures = [];
const seen = new Set();
const fail = (r, msg) => failures.push(`${r.method} ${r.url} -> ${r.status}: ${msg}`);
const validators = new Map();
function validator(pointer) {
  if (!validators.has(pointer)) {
    let v;
    try {
      v = ajv.compile({ $ref: ID + '#' + pointer });
    } catch (e) {
      v = () => false;
      v.errors = [{ instancePath: '', message: `no schema at ${pointer}: ${e.message}` }];
    }
    validators.set(pointer, v);
  }
  return validators.get(pointer);
}

for (const r of records) {
  const item = doc.paths[r.path];
  if (!item) { fail(r, `path ${r.path} is not in the document`); continue; }
  const m = r.method.toLowerCase() === 'head' ? 'get' : r.method.toLowerCase();
  const op = item[m];
  if (!op) {
    if (r.status !== 405) { fail(r, `no such operation, and the answer is not 405`); continue; }
    const want = METHODS.filter((x) => item[x]).map((x) => x.toUpperCase());
    if (want.includes('GET')) want.push('HEAD');
    const got = (r.headers.allow || '').split(',').map((s) => s.trim()).filter(Boolean);
    if (want.sort().join(',') !== got.sort().join(','))
      fail(r, `Allow: ${r.headers.allow || '(none)'}, the path has ${want.join(', ')}`);
    const v = validator('/components/schemas/Error');
    if (!v(r.body)) fail(r, 'the 405 body: ' + ajv.errorsText(v.errors));
    else if (r.body.error.code !== 'method_not_allowed') fail(r, 'the 405 code: ' + r.body.error.code);
    continue;
  }
  const key = `${m.toUpperCase()} ${r.path}`;
  let resp = op.responses[String(r.status)], rp = `/paths/${esc(r.path)}/${m}/responses/${r.status}`;
  if (!resp) { fail(r, `status ${r.status} is not documented for ${key}`); continue; }
  if (resp.$ref) { rp = resp.$ref.slice(1); resp = rp.split('/').slice(1).reduce((o, k) => o[k.replace(/~1/g, '/').replace(/~0/g, '~')], doc); }
  if (r.status >= 200 && r.status < 300) {
    seen.add(key);
    // a body the server took is one the document allows (a PATCH of one field, say)
    if (r.request && op.requestBody && op.requestBody.content && op.requestBody.content['application/json']) {
      const v = validator(`/paths/${esc(r.path)}/${m}/requestBody/content/application~1json/schema`);
      if (!v(r.request)) fail(r, 'the request the server took: ' + ajv.errorsText(v.errors, { separator: '; ' }).slice(0, 800));
    }
  }
  let ctype = (r.headers['content-type'] || '').split(';')[0].trim();
  // the one answer not strikelab's: libmicrohttpd's 431 page comes without
  // Content-Type (documented as its HTML page)
  if (!ctype && r.status === 431) ctype = 'text/html';
  if (!resp.content) {
    if (r.raw_len) fail(r, `a body of ${r.raw_len} bytes where none is documented`);
    continue;
  }
  if (!resp.content[ctype]) { fail(r, `Content-Type ${ctype} is not documented (${Object.keys(resp.content).join(', ')})`); continue; }
  if (r.method === 'HEAD') continue;
  if (ctype === 'application/json') {
    const v = validator(`${rp}/content/application~1json/schema`);
    if (!v(r.body)) fail(r, ajv.errorsText(v.errors, { separator: '; ' }).slice(0, 1500));
  }
  for (const [h, spec] of Object.entries(resp.headers || {}))
    if (spec.required && !(h.toLowerCase() in r.headers)) fail(r, `header ${h} missing`);
}

for (const [path, item] of Object.entries(doc.paths))
  for (const m of METHODS)
    if (item[m] && !seen.has(`${m.toUpperCase()} ${path}`))
      failures.push(`${m.toUpperCase()} ${path}: never seen answering 2xx (the test must exercise every operation)`);

if (!flags.includes('--no-lint')) {
  const bin = join(web, 'node_modules', '.bin', 'redocly');
  const r = spawnSync(bin, ['lint', docPath, '--config', join(here, 'redocly.yaml'), '--format', 'json'],
    { encoding: 'utf8', env: { ...process.env, REDOCLY_TELEMETRY: 'off', REDOCLY_SUPPRESS_UPDATE_NOTICE: 'true', NO_COLOR: '1' } });
  if (r.error) failures.push('redocly lint did not run: ' + r.error.message);
  else {
    let out;
    try { out = JSON.parse(r.stdout.slice(r.stdout.indexOf('{'))); } catch (e) { out = null; }
    if (!out) failures.push('redocly lint: no report: ' + (r.stderr || r.stdout).slice(0, 500));
    else {
      const { errors = 0, warnings = 0 } = out.totals || {};
      if (errors || warnings) {
        failures.push(`redocly lint: ${errors} errors, ${warnings} warnings`);
        for (const p of out.problems.slice(0, 30))
          failures.push(`  ${p.severity} ${p.ruleId}: ${p.message} at ${(p.location[0] || {}).pointer}`);
      }
    }
  }
}

console.log(`contract: ${records.length} exchanges, ${seen.size} operations seen answering 2xx`);
if (failures.length) {
  console.log(`${failures.length} failures:\n` + failures.join('\n'));
  process.exit(1);
}
console.log('contract: every response as documented; lint clean');
