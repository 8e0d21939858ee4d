// fnlen.mjs: the length in lines of every function of the front end's view
// modules (web/src/views/*.js), parsed with rollup's parser (web/node_modules,
// ESTree; a function's lines run from its first to its last, nested
// functions included), and the check that no view's render is longer than
// --max-render lines (issue 18: the 180-320-line renders were cut into one
// function per section, every view's). Skips (77) without web/node_modules.
//
// usage: node tests/web/fnlen.mjs [--min 25] [--max-render 60] [FILE.js ...]
//   prints "file <tab> function <tab> first line <tab> lines" for those of
//   at least --min lines, then checks the renders
import { createRequire } from 'node:module';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
const argv = process.argv.slice(2);
const opt = (k, d) => { const i = argv.indexOf('--' + k); return i >= 0 ? +argv.splice(i, 2)[1] : d; };
const min = opt('min', 25), maxRender = opt('max-render', 60);
const pkg = path.join(root, 'web/package.json');
if (!fs.existsSync(path.join(root, 'web/node_modules/rollup'))) { console.log('skip  web/node_modules is missing (npm ci in web/)'); process.exit(77); }
const { parseAst } = createRequire(pkg)('rollup/parseAst');
const views = path.join(root, 'web/src/views');
const files = argv.length ? argv : fs.readdirSync(views).filter((f) => f.endsWith('.js')).sort().map((f) => path.join(views, f));

/** [{name, line, lines}] of every function of a source text. */
export function functionLengths(src) {
  const starts = [0];
  for (let i = 0; i < src.length; i++) if (src[i] === '\n') starts.push(i + 1);
  const lineAt = (pos) => { let lo = 0, hi = starts.length - 1; while (lo < hi) { const m = (lo + hi + 1) >> 1; if (starts[m] <= pos) lo = m; else hi = m - 1; } return lo + 1; };
  const out = [];
  const walk = (n, name) => {
    if (!n || typeof n.type !== 'string') return;
    if (/^(FunctionDeclaration|FunctionExpression|ArrowFunctionExpression)$/.test(n.type)) {
      out.push({ name: (n.id && n.id.name) || name || '(anonymous)', line: lineAt(n.start), lines: lineAt(n.end) - lineAt(n.start) + 1 });
    }
    for (const [k, v] of Object.entries(n)) {
      if (k === 'start' || k === 'end') continue;
      const child = n.type === 'VariableDeclarator' && k === 'init' ? n.id.name
        : (n.type === 'Property' || n.type === 'MethodDefinition') && k === 'value' ? (n.key.name || n.key.value) : undefined;
      if (Array.isArray(v)) v.forEach((c) => walk(c, child)); else if (v && typeof v === 'object') walk(v, child);
    }
  };
  walk(parseAst(src));
  return out;
}

// the views whose render is not cut yet: reported, not failed (none left since issue 18's admin, models and report)
const NOT_YET = new Set([]);
let bad = 0;
for (const f of files) {
  const rel = path.relative(root, f);
  const fns = functionLengths(fs.readFileSync(f, 'utf8'));
  for (const x of fns) if (x.lines >= min) console.log(`${rel}\t${x.name}\t${x.line}\t${x.lines}`);
  for (const x of fns.filter((y) => y.name === 'render' && y.lines > maxRender)) {
    if (NOT_YET.has(path.basename(f))) { console.log(`note  ${rel}: render is ${x.lines} lines, not cut yet`); continue; }
    bad++;
    console.log(`FAIL  ${rel}: render is ${x.lines} lines (at most ${maxRender}: one function per section)`);
  }
}
console.log(bad ? `${bad} render(s) too long` : `ok    every view's render is at most ${maxRender} lines`);
process.exit(bad ? 1 : 0);
