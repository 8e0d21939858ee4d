// views/upload.js: the Upload page. Drop one or more files (C3D, TRC + MOT,
// CSV) with the trial's metadata. Each C3D becomes its own trial; the other
// files of a drop form one trial together (a .trc with its .mot, a
// kinematics CSV with its force CSV). Files go one per request as the raw
// body (api.uploadFile); each file's bar shows the bytes sent, then
// "analysing" while the server stores and analyses it, then its result; the
// overall bar counts bytes sent. Errors name the file and the server's message.
import * as api from '../api.js';
import { h, errorBox } from '../dom.js';
import { conditionInput } from './common.js';

const EXT = /\.(c3d|trc|mot|sto|csv|txt)$/i;
const mb = (n) => (n < 1048576 ? (n / 1024).toFixed(n < 10240 ? 1 : 0) + ' kB' : (n / 1048576).toFixed(1) + ' MB');

export async function render(main) {
  main.replaceChildren(h('h1', 'Upload trials'));
  let subjects = [];
  try { subjects = await api.listSubjects(); } catch (e) { main.append(errorBox(e, 'subjects')); }
  const subj = h('select#up-subject', { required: true }, subjects.map((s) => h('option', { value: s.id }, s.code + (s.name ? ' · ' + s.name : ''))));
  // free text (e.g. "treadmill 5% incline", "fatigued"), suggestions from the stored trials
  const cond = conditionInput({ id: 'up-condition', required: true, value: 'overground', placeholder: 'overground, treadmill, …' });
  const condition = cond.input;
  const isTreadmill = () => /^treadmill/i.test(condition.value.trim());
  const belt = h('input#up-belt', { type: 'number', step: 0.01, min: 0, max: 15, placeholder: 'm/s', disabled: true });
  condition.addEventListener('input', () => { belt.disabled = !isTreadmill(); });
  const footwear = h('input#up-footwear', { placeholder: 'e.g. barefoot, racing flat' });
  const pattern = h('select#up-pattern', [['', 'from the force plate'], ['RFS', 'RFS'], ['MFS', 'MFS'], ['FFS', 'FFS']].map(([v, l]) => h('option', { value: v }, l)));
  const tags = h('input#up-tags', { placeholder: 'comma separated' });
  const notes = h('textarea#up-notes', { rows: 2 });
  const fileInput = h('input#up-files', { type: 'file', multiple: true, accept: '.c3d,.trc,.mot,.sto,.csv,.txt' });
  const drop = h('div.drop#dropzone', { tabindex: 0, role: 'button', 'aria-label': 'Drop files here or press Enter to choose files' },
    h('strong', 'Drop C3D, TRC + MOT or CSV files here'), h('span.muted', 'or press Enter / click to choose'), fileInput);
  fileInput.style.display = 'none';
  const listEl = h('ul.filelist#up-list');
  const overall = h('progress#up-overall', { max: 1, value: 0 });
  const overallText = h('span.muted', ' ');
  const go = h('button.primary#up-go', { type: 'button', disabled: true }, 'Upload and analyse');
  const result = h('div#up-result', { 'aria-live': 'polite' });
  let files = [];

  function addFiles(list) {
    for (const f of list) {
      if (files.some((x) => x.file.name === f.name)) continue;
      const row = { file: f, status: h('span.muted', EXT.test(f.name) ? 'ready' : 'unknown type'), bar: h('progress', { max: 1, value: 0, 'aria-label': `progress of ${f.name}` }), msg: h('div.msg') };
      files.push(row);
    }
    drawList();
  }
  function groups() {
    const c3d = files.filter((f) => /\.c3d$/i.test(f.file.name)).map((f) => [f]);
    const rest = files.filter((f) => !/\.c3d$/i.test(f.file.name));
    return rest.length ? [...c3d, rest] : c3d;
  }
  function drawList() {
    listEl.replaceChildren(...groups().flatMap((g, i) => [
      h('li', h('strong', `trial ${i + 1}: ${g.map((f) => f.file.name).join(' + ')}`)),
      ...g.map((f) => h('li', { dataset: { file: f.file.name } }, h('span', f.file.name + ' · ' + mb(f.file.size)), f.bar, f.status, f.msg)),
    ]));
    go.disabled = !files.length || !subjects.length;
  }
  drop.addEventListener('click', (e) => { if (e.target !== fileInput) fileInput.click(); });
  drop.addEventListener('keydown', (e) => { if (e.key === 'Enter' || e.key === ' ') { e.preventDefault(); fileInput.click(); } });
  fileInput.addEventListener('change', () => addFiles(fileInput.files));
  drop.addEventListener('dragover', (e) => { e.preventDefault(); drop.classList.add('over'); });
  drop.addEventListener('dragleave', () => drop.classList.remove('over'));
  drop.addEventListener('drop', (e) => { e.preventDefault(); drop.classList.remove('over'); addFiles(e.dataTransfer.files); });
  const clear = h('button', { type: 'button', on: { click: () => { files = []; drawList(); result.replaceChildren(); overall.value = 0; overallText.textContent = ' '; } } }, 'Clear');

  go.addEventListener('click', async () => {
    go.disabled = true;
    result.replaceChildren();
    const total = files.reduce((a, f) => a + f.file.size, 0) || 1;
    let done = 0;
    const meta = {
      subject_id: +subj.value, condition: condition.value.trim() || 'overground',
      belt_speed: isTreadmill() && belt.value !== '' ? +belt.value : null,
      footwear: footwear.value, pattern: pattern.value,
      tags: tags.value.split(',').map((t) => t.trim()).filter(Boolean), notes: notes.value,
    };
    const made = [];
    for (const g of groups()) {
      let trial;
      try {
        trial = await api.createTrial(meta);
      } catch (e) {
        for (const f of g) { f.status.textContent = 'not sent'; f.status.className = 'error'; f.msg.replaceChildren(errorBox(e, `${f.file.name}: the trial could not be created`)); }
        continue;
      }
      let last = null, failed = false, stored = 0;
      for (const f of g) {
        f.bar.value = 0;
        f.status.textContent = 'sending…';
        f.status.className = 'muted';
        const before = done;
        const progress = (sent, size, allSent) => {
          if (allSent) {
            f.bar.removeAttribute('value'); // indeterminate: stored and analysed on the server
            f.status.textContent = 'analysing…';
          } else {
            f.bar.value = size ? sent / size : 0;
            f.status.textContent = `sending… ${mb(sent)} of ${mb(size)}`;
          }
          overall.value = (before + sent) / total;
          overallText.textContent = `${mb(before + sent)} of ${mb(total)}`;
        };
        try {
          last = await api.uploadFile(trial.id, f.file, { onProgress: progress });
          stored++;
          f.bar.value = 1;
          f.status.textContent = `stored · ${last.trial ? last.trial.status : 'ok'}`;
          f.status.className = 'okmsg';
          if (last.trial && last.trial.reason) f.msg.replaceChildren(h('span.muted', last.trial.reason));
        } catch (e) {
          failed = true;
          f.bar.value = 0;
          f.status.textContent = 'rejected';
          f.status.className = 'error';
          f.msg.replaceChildren(errorBox(e, e.message && e.message.includes(f.file.name) ? '' : f.file.name));
        }
        done += f.file.size;
        overall.value = done / total;
        overallText.textContent = `${mb(done)} of ${mb(total)}`;
      }
      if (!stored) {
        // nothing of this trial was accepted: do not leave an empty trial behind
        await api.deleteTrial(trial.id).catch(() => {});
        made.push({ trial: null, files: g.map((f) => f.file.name) });
        continue;
      }
      made.push({ trial, last, failed });
    }
    result.replaceChildren(h('h2', 'Result'), h('ul', made.map(({ trial, last, failed, files: names }) => {
      if (!trial) return h('li.error', `${names.join(' + ')}: nothing stored (see the error above)`);
      const t = (last && last.trial) || trial;
      const n = last && last.strikes ? last.strikes.length : t.strikes || 0;
      return h('li', { dataset: { trial: t.id } }, h('a', { href: `#/trial/${t.id}` }, `trial ${t.id}`),
        `: ${t.status || 'pending'}, ${n} strike${n === 1 ? '' : 's'}`, t.reason ? ` (${t.reason})` : '', failed ? ' · some files were rejected' : '');
    })));
    go.disabled = false;
  });

  if (!subjects.length) main.append(h('p.error', 'Create a subject first: ', h('a', { href: '#/subjects/new' }, 'new subject')));
  main.append(
    h('div.grid2',
      h('section.card', h('h2', 'Trial metadata'), h('div.form',
        h('label', { for: 'up-subject' }, 'subject'), subj,
        h('label', { for: 'up-condition' }, 'condition'), cond.el,
        h('label', { for: 'up-belt' }, 'belt speed (m/s)'), belt,
        h('label', { for: 'up-footwear' }, 'footwear'), footwear,
        h('label', { for: 'up-pattern' }, 'pattern label'), pattern,
        h('label', { for: 'up-tags' }, 'tags'), tags,
        h('label', { for: 'up-notes' }, 'notes'), notes)),
      h('section.card', h('h2', 'Files'), drop, listEl,
        h('div', h('label', { for: 'up-overall' }, 'overall (bytes sent)'), overall, overallText),
        h('div.row', go, clear))),
    result);
}
