// api.js: the only module that talks to the server (fetch, and XMLHttpRequest
// for uploads whose progress is shown: fetch reports none).
// Every route of the strikelab HTTP API (/api/v1, server/openapi.json) the
// front end uses is a function here; views never build URLs. Errors come
// back as ApiError carrying the server's {"error": {code, message, field}}.

const BASE = '/api/v1';

export class ApiError extends Error {
  constructor(status, code, message, field) {
    super(message || code || `HTTP ${status}`);
    this.status = status;
    this.code = code || 'http_' + status;
    this.field = field || null;
  }
}

// Auth (server/openapi.json): a session cookie set by /auth/login, with the
// session's CSRF token sent as X-CSRF-Token on unsafe methods; in open mode
// (no users, loopback) no auth at all. The CSRF token comes from /auth/me
// or /auth/login and lives only in memory.
let csrf = null;
const UNSAFE = new Set(['POST', 'PUT', 'PATCH', 'DELETE']);

function qs(params) {
  if (!params) return '';
  const u = new URLSearchParams();
  for (const [k, v] of Object.entries(params)) {
    if (v === undefined || v === null || v === '') continue;
    u.set(k, String(v));
  }
  const s = u.toString();
  return s ? '?' + s : '';
}

async function request(method, path, { body, raw, contentType, params, signal, idempotencyKey } = {}) {
  const headers = { Accept: 'application/json' };
  // a POST sent again with the same key (a retry, a double click) gets the
  // first answer and changes nothing (server: http_idem.c)
  if (idempotencyKey) headers['Idempotency-Key'] = idempotencyKey;
  if (csrf && UNSAFE.has(method)) headers['X-CSRF-Token'] = csrf;
  let payload;
  if (raw !== undefined) {
    payload = raw; // a File / Blob: the browser streams it as the raw body
    headers['Content-Type'] = contentType || 'application/octet-stream';
  } else if (body !== undefined) {
    payload = JSON.stringify(body);
    headers['Content-Type'] = 'application/json';
  }
  let res;
  try {
    res = await fetch(BASE + path + qs(params), {
      method, headers, body: payload, signal, credentials: 'same-origin',
    });
  } catch (e) {
    if (e.name === 'AbortError') throw e;
    throw new ApiError(0, 'network', 'cannot reach the server: ' + e.message);
  }
  return settle(res.status, res.statusText, res.headers.get('Content-Type') || '', await res.text());
}

// A response as the callers see it: the parsed JSON (or text), or an
// ApiError carrying the server's {"error": {code, message, field}}.
function settle(status, statusText, type, text) {
  const json = type.includes('json');
  if (status < 200 || status > 299) {
    let code, message, field;
    if (json) {
      try {
        const j = JSON.parse(text);
        if (j && j.error) ({ code, message, field } = j.error);
      } catch { /* fall through to the status text */ }
    }
    throw new ApiError(status, code, message || `${status} ${statusText}`, field);
  }
  if (status === 204) return null;
  return json ? JSON.parse(text) : text;
}

// POST a File as the raw body with upload progress: onProgress(sent, total)
// while the bytes go out, then onProgress(total, total, true) when all are
// sent and the server is storing and analysing.
function uploadWithProgress(path, params, file, signal, onProgress, idempotencyKey) {
  return new Promise((resolve, reject) => {
    const xhr = new XMLHttpRequest();
    xhr.open('POST', BASE + path + qs(params));
    xhr.setRequestHeader('Accept', 'application/json');
    if (idempotencyKey) xhr.setRequestHeader('Idempotency-Key', idempotencyKey);
    xhr.setRequestHeader('Content-Type', 'application/octet-stream');
    if (csrf) xhr.setRequestHeader('X-CSRF-Token', csrf);
    xhr.upload.onprogress = (e) => { if (e.lengthComputable) onProgress(e.loaded, e.total, false); };
    xhr.upload.onload = () => onProgress(file.size, file.size, true);
    xhr.onload = () => {
      try {
        resolve(settle(xhr.status, xhr.statusText, xhr.getResponseHeader('Content-Type') || '', xhr.responseText));
      } catch (e) { reject(e); }
    };
    xhr.onerror = () => reject(new ApiError(0, 'network', 'cannot reach the server (connection lost during the upload)'));
    xhr.onabort = () => reject(new DOMException('the upload was cancelled', 'AbortError'));
    if (signal) signal.addEventListener('abort', () => xhr.abort(), { once: true });
    xhr.send(file);
  });
}

const enc = encodeURIComponent;
// list endpoints may answer a bare array or {items: [...]}
const items = (r) => (Array.isArray(r) ? r : (r && (r.items || r.data)) || []);

/** Every item of a paged listing (pages of 1000, the server's largest): a
 *  list never stops at the first page without a word. */
async function allPages(path, params = {}) {
  const out = [];
  for (let offset = 0; ; offset += 1000) {
    const r = await request('GET', path, { params: { ...params, limit: 1000, offset } });
    const list = items(r);
    out.push(...list);
    if (list.length < 1000 || (r && Number.isFinite(r.total) && out.length >= r.total)) break;
  }
  return out;
}

/* ---- stateless evaluation (fixed contract, api.md) ---------------------- */
export const evaluate = (body, signal) => request('POST', '/evaluate', { body, signal });
export const evaluateSweep = (body, signal) => request('POST', '/evaluate/sweep', { body, signal });

/* ---- health, sessions, users, tokens ----------------------------------- */
export const health = () => request('GET', '/health');
export const model = () => request('GET', '/model');
export async function me() {
  const r = await request('GET', '/auth/me');
  csrf = (r && r.csrf_token) || null;
  return r;
}
export async function login(name, password) {
  const r = await request('POST', '/auth/login', { body: { name, password } });
  csrf = (r && r.csrf_token) || null;
  return r;
}
export async function logout() {
  try { await request('POST', '/auth/logout'); } finally { csrf = null; }
}
export const listUsers = async () => items(await request('GET', '/users'));
export const createUser = (u) => request('POST', '/users', { body: u });
export const updateUser = (id, u) => request('PATCH', `/users/${enc(id)}`, { body: u });
export const deleteUser = (id) => request('DELETE', `/users/${enc(id)}`);
export const listTokens = async () => items(await request('GET', '/tokens'));
export const createToken = (name) => request('POST', '/tokens', { body: { name } });
export const deleteToken = (id) => request('DELETE', `/tokens/${enc(id)}`);
export const listAudit = async (params) => items(await request('GET', '/audit', { params }));

/* ---- subjects ----------------------------------------------------------- */
export const listSubjects = (params) => allPages('/subjects', params);
export const getSubject = (id) => request('GET', `/subjects/${enc(id)}`);
export const createSubject = (s) => request('POST', '/subjects', { body: s });
export const updateSubject = (id, s) => request('PATCH', `/subjects/${enc(id)}`, { body: s });
// cascade: the subject's trials (files, strikes, edits) go too
export const deleteSubject = (id, { cascade } = {}) => request('DELETE', `/subjects/${enc(id)}`, { params: cascade ? { cascade: 'true' } : undefined });
export const getAnthropometrics = (id) => request('GET', `/subjects/${enc(id)}/anthropometrics`);
// body: {source: 'default' | 'scaled' | 'entered', segments?}
export const putAnthropometrics = (id, a) => request('PUT', `/subjects/${enc(id)}/anthropometrics`, { body: a });

/* ---- trials, files, strikes --------------------------------------------- */
export const listTrials = (filter) => allPages('/trials', filter);
export const getTrial = (id) => request('GET', `/trials/${enc(id)}`);
export const createTrial = (t, { idempotencyKey } = {}) => request('POST', '/trials', { body: t, idempotencyKey });
export const updateTrial = (id, t) => request('PATCH', `/trials/${enc(id)}`, { body: t });
export const deleteTrial = (id) => request('DELETE', `/trials/${enc(id)}`);
// one file per request, the raw bytes (a File) as the body, its name in the
// URL; the server stores it and runs the pipeline before answering
// {trial, file, strikes}. With onProgress, the bytes sent are reported.
// markerMapId: a stored map this trial is analysed with (else the subject's or the lab's)
export const uploadFile = (trialId, file, { signal, onProgress, idempotencyKey, markerMapId } = {}) =>
  onProgress
    ? uploadWithProgress(`/trials/${enc(trialId)}/files`, { name: file.name, marker_map_id: markerMapId }, file, signal, onProgress, idempotencyKey)
    : request('POST', `/trials/${enc(trialId)}/files`, {
      raw: file, params: { name: file.name, marker_map_id: markerMapId }, signal, contentType: 'application/octet-stream', idempotencyKey,
    });
// where a file with this SHA-256 (hex) is already stored: [{file_id, trial_id, subject_code, name, ...}]
export const findFiles = async (sha256) => items(await request('GET', '/files', { params: { sha256 } }));
export const reanalyseTrial = (id) => request('POST', `/trials/${enc(id)}/reanalyse`);
// a trial's marker labels with one frame's positions and the detected set (the map editor)
export const trialLabels = (id, frame) => request('GET', `/trials/${enc(id)}/labels`, { params: { frame } });

// marker maps stored by the lab (server/http/http_maps.c)
export const listMarkerMaps = async (params) => items(await request('GET', '/marker-maps', { params }));
export const getMarkerMap = (id) => request('GET', `/marker-maps/${enc(id)}`);
export const createMarkerMap = (m) => request('POST', '/marker-maps', { body: m });
export const replaceMarkerMap = (id, m) => request('PUT', `/marker-maps/${enc(id)}`, { body: m });
export const deleteMarkerMap = (id) => request('DELETE', `/marker-maps/${enc(id)}`);
// re-analysis batches through the job queue: 202 with the batch, then its progress
export const reanalyseAll = (scope = 'outdated') => request('POST', '/reanalyse', { params: { scope } });
export const reanalyseSubject = (id) => request('POST', `/subjects/${enc(id)}/reanalyse`);
export const getBatch = (id) => request('GET', `/batches/${enc(id)}`);
export const fileUrl = (trialId, fileId) => `${BASE}/trials/${enc(trialId)}/files/${enc(fileId)}`;
export const getFileText = (trialId, fileId) => request('GET', `/trials/${enc(trialId)}/files/${enc(fileId)}`);
// the force series of a trial, where the server offers it (not in every
// server version: callers fall back to parsing the project's CSV file)
export const getForces = (id) => request('GET', `/trials/${enc(id)}/forces`);
// the same series as CSV (t_s, fy_N, fx_N, fy_BW)
export const forcesCsvUrl = (id) => `${BASE}/trials/${enc(id)}/forces?format=csv`;

/** Every strike matching the filter (pages of 1000). */
export const listStrikes = (filter = {}) => allPages('/strikes', filter);
export const getStrike = (id) => request('GET', `/strikes/${enc(id)}`);
// {excluded: bool} or {label: a pattern of GET /model patterns | null}
export const updateStrike = (id, s) => request('PATCH', `/strikes/${enc(id)}`, { body: s });
// event edits, replayed on every re-analysis: {action: 'move', strike_id, onset?, toe_off?, plate?},
// {action: 'delete', strike_id}, {action: 'add', foot, onset, toe_off, plate}; the answer is
// the re-analysed trial {trial, strikes, edits, unmatched_edits}
export const listEdits = async (trialId) => items(await request('GET', `/trials/${enc(trialId)}/edits`));
export const createEdit = (trialId, e) => request('POST', `/trials/${enc(trialId)}/edits`, { body: e });
export const deleteEdit = (trialId, editId) => request('DELETE', `/trials/${enc(trialId)}/edits/${enc(editId)}`);
export const strikesCsvUrl = (filter) => `${BASE}/export/strikes.csv${qs(filter)}`;

/* ---- analyses (filter: same keys as GET /strikes) ------------------------ */
export const analysisSweep = (q) => request('POST', '/analyses/sweep', { body: q });
export const analysisModels = (q) => request('POST', '/analyses/models', { body: q });
export const analysisGroups = (q) => request('POST', '/analyses/groups', { body: q });
export const analysisCorrelation = (q) => request('POST', '/analyses/correlation', { body: q });
