// views/admin.js: users (admin), my API tokens, lab settings (the lab's
// marker maps) and the audit log.
import * as api from '../api.js';
import { h, errorBox, toast } from '../dom.js';
import { dataTable } from '../table.js';
import { batchProgress } from './common.js';

// users: the table (role, password, delete) and the new-user form; administrators only
function usersSection(me, ctx, isAdmin) {
  const usersBox = h('section.card', h('h2', 'Users'));
  if (!isAdmin) { usersBox.append(h('p.muted', 'Only administrators manage users.')); return usersBox; }
  const users = dataTable({
    title: 'Users', name: 'users', showTitle: false, columns: [
      { key: 'id', label: 'id', num: true, fmt: (v) => v },
      { key: 'name', label: 'name' },
      { key: 'role', label: 'role', cell: (u) => h('select', { 'aria-label': `role of ${u.name}`, on: { change: async (e) => {
        try { await api.updateUser(u.id, { role: e.target.value }); toast(`${u.name} is now ${e.target.value}`); } catch (err) { toast(err.message); loadUsers(); }
      } } }, ['admin', 'member', 'viewer'].map((r) => h('option', { value: r, selected: r === u.role }, r))), csv: (u) => u.role },
      { key: 'created', label: 'created' },
      { key: 'actions', label: '', csv: false, cell: (u) => h('span.row',
        h('button.small', { type: 'button', on: { click: async () => {
          const pw = prompt(`New password for ${u.name} (at least 8 characters)`);
          if (!pw) return;
          try { await api.updateUser(u.id, { password: pw }); toast('password changed'); } catch (err) { toast(err.message); }
        } } }, 'Set password'),
        h('button.small.danger', { type: 'button', on: { click: async () => {
          if (!confirm(`Delete user ${u.name}?`)) return;
          try { await api.deleteUser(u.id); loadUsers(); } catch (err) { toast(err.message); }
        } } }, 'Delete')) },
    ], rows: [],
  });
  const nm = h('input', { name: 'name', required: true, 'aria-label': 'new user name' });
  const role = h('select', { name: 'role', 'aria-label': 'new user role' }, ['member', 'viewer', 'admin'].map((r) => h('option', { value: r }, r)));
  const pw = h('input', { name: 'password', type: 'password', minLength: 8, required: true, 'aria-label': 'new user password', autocomplete: 'new-password' });
  const msg = h('div');
  const form = h('form.row', { on: { submit: async (e) => {
    e.preventDefault();
    msg.replaceChildren();
    try {
      await api.createUser({ name: nm.value, role: role.value, password: pw.value });
      form.reset();
      if (me.mode === 'open') {
        // the first account ends open mode: from now on every page needs a login
        await ctx.refreshWho();
        toast('First account created: the server now needs a login.');
        location.hash = '#/login?next=' + encodeURIComponent('#/admin');
        return;
      }
      loadUsers();
    } catch (err) { msg.replaceChildren(errorBox(err)); }
  } } }, h('label', 'name ', nm), h('label', 'role ', role), h('label', 'password ', pw), h('button.primary', { type: 'submit' }, 'Add user'));
  usersBox.append(users.el, h('h3', 'New user'), form, msg);
  async function loadUsers() {
    try { users.update(await api.listUsers()); } catch (err) { usersBox.append(errorBox(err, 'users')); }
  }
  loadUsers();
  return usersBox;
}

// my API tokens: the table (revoke) and the new-token form with the secret shown once
function tokensSection() {
  const tokBox = h('section.card', h('h2', 'My API tokens'), h('p.muted', 'For scripts (Python, R, MATLAB, curl): send as Authorization: Bearer <token>. The secret is shown once.'));
  const tokens = dataTable({
    title: 'API tokens', name: 'tokens', showTitle: false, columns: [
      { key: 'id', label: 'id', num: true, fmt: (v) => v }, { key: 'name', label: 'name' }, { key: 'prefix', label: 'starts with' },
      { key: 'created', label: 'created' }, { key: 'last_used', label: 'last used', fmt: (v) => v || 'never' },
      { key: 'x', label: '', csv: false, cell: (t) => h('button.small.danger', { type: 'button', on: { click: async () => {
        try { await api.deleteToken(t.id); loadTokens(); } catch (err) { toast(err.message); }
      } } }, 'Revoke') },
    ], rows: [],
  });
  const tname = h('input', { 'aria-label': 'token name', placeholder: 'e.g. analysis laptop' });
  const secret = h('div', { 'aria-live': 'polite' });
  tokBox.append(tokens.el, h('form.row', { on: { submit: async (e) => {
    e.preventDefault();
    try {
      const t = await api.createToken(tname.value || 'token');
      secret.replaceChildren(h('p.okmsg', 'New token (copy it now, it is not shown again): ', h('code#new-token', t.token)));
      loadTokens();
    } catch (err) { secret.replaceChildren(errorBox(err)); }
  } } }, h('label', 'name ', tname), h('button.primary', { type: 'submit' }, 'Create token')), secret);
  async function loadTokens() {
    try { tokens.update(await api.listTokens()); } catch (err) { tokBox.append(errorBox(err, 'tokens')); }
  }
  loadTokens();
  return tokBox;
}

// the audit log (the last 100 entries); administrators only
function auditSection(isAdmin) {
  const auditBox = h('section.card', h('h2', 'Audit log'));
  if (!isAdmin) { auditBox.append(h('p.muted', 'Only administrators see the audit log.')); return auditBox; }
  const audit = dataTable({ title: 'Audit log', name: 'audit', showTitle: false, columns: [
    { key: 'at', label: 'at' }, { key: 'user', label: 'user', fmt: (v) => v || '–' }, { key: 'action', label: 'action' },
    { key: 'entity', label: 'entity' }, { key: 'entity_id', label: 'id', fmt: (v) => v ?? '' }, { key: 'detail', label: 'detail' },
  ], rows: [] });
  auditBox.append(audit.el);
  api.listAudit({ limit: 100 }).then(audit.update).catch((err) => auditBox.append(errorBox(err, 'audit')));
  return auditBox;
}

// lab settings: the lab's marker maps (views/markermap.js)
function labSettingsSection() {
  return h('section.card#lab-settings', h('h2', 'Lab settings'),
    h('p', h('a.button#admin-markermap', { href: '#/markermap?scope=lab' }, 'Lab marker maps'),
      ' The marker map used for every subject without one of its own (a subject\'s map is edited from the Subjects page).'));
}

// re-analysis through the job queue (every server's queue threads and any strikelab worker)
function reanalysisSection(isAdmin) {
  const reBox = h('section.card#reanalysis', h('h2', 'Re-analysis'));
  if (!isAdmin) { reBox.append(h('p.muted', 'Only administrators re-analyse the whole database.')); return reBox; }
  const out = h('div');
  const start = (scope) => async () => {
    try {
      const b = await api.reanalyseAll(scope);
      out.replaceChildren(batchProgress(b, { getBatch: api.getBatch, onDone: (d) => toast(`re-analysis finished: ${d.done} done, ${d.failed} failed`) }));
    } catch (err) { out.replaceChildren(errorBox(err, 'not queued')); }
  };
  reBox.append(h('p.muted', 'Runs the current pipeline on stored trials, one job per trial in the database\'s queue. The lab\'s edits (exclusions, labels, event corrections) are replayed on the new strikes.'),
    h('div.row', h('button#reanalyse-outdated', { type: 'button', on: { click: start('outdated') } }, 'Re-analyse outdated trials'),
      h('button#reanalyse-all', { type: 'button', on: { click: start('all') } }, 'Re-analyse every trial')), out);
  return reBox;
}

export async function render(main, params, ctx) {
  main.replaceChildren(h('h1', 'Users, tokens and audit'));
  const me = ctx.me || {};
  const isAdmin = me.mode === 'open' || (me.user && me.user.role === 'admin');
  main.append(h('div.grid2', usersSection(me, ctx, isAdmin), tokensSection()), reanalysisSection(isAdmin), labSettingsSection(), auditSection(isAdmin));
}
