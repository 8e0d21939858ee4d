// views/login.js: password login (POST /auth/login sets the session cookie).
import * as api from '../api.js';
import { h, errorBox } from '../dom.js';

export async function render(main, params, ctx) {
  const name = h('input#login-name', { name: 'name', autocomplete: 'username', required: true });
  const pass = h('input#login-password', { name: 'password', type: 'password', autocomplete: 'current-password', required: true });
  const msg = h('div', { 'aria-live': 'polite' });
  const form = h('form.card', { style: 'max-width: 26rem', on: { submit: async (e) => {
    e.preventDefault();
    msg.replaceChildren();
    try {
      await api.login(name.value, pass.value);
      await ctx.refreshWho();
      location.hash = params.next || '#/trials';
    } catch (err) {
      msg.replaceChildren(errorBox(err, 'login failed'));
    }
  } } },
  h('div.form', h('label', { for: 'login-name' }, 'Name'), name, h('label', { for: 'login-password' }, 'Password'), pass),
  h('div.row', h('button.primary', { type: 'submit' }, 'Log in')), msg);
  main.replaceChildren(h('h1', 'Log in'), ...(ctx.me && ctx.me.mode === 'open'
    ? [h('p.muted', 'The server runs in open mode (no accounts, loopback only): no login is needed.')] : []), form);
  name.focus();
}
