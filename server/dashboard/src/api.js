// Talking to the daemon from the page: same origin; every request carries the bearer token kept
// in sessionStorage when one is entered (this tab only, gone when it closes; never in a URL), so
// writes pass and so do reads of a daemon run with --read-token-required.
import { notice } from './dom.js';

const TOKEN_KEY = 'adhpack.token';

export function token() {
  return sessionStorage.getItem(TOKEN_KEY) || '';
}
export function setToken(t) {
  if (t) sessionStorage.setItem(TOKEN_KEY, t);
  else sessionStorage.removeItem(TOKEN_KEY);
}

// An answer that is not 2xx: the RFC 9457 problem the daemon sent (title, detail, errors with a
// JSON pointer each), or one made from the status line; `method` says whether a read (GET) or a
// write was refused.
export class ApiError extends Error {
  constructor(status, problem, method = 'GET') {
    super(problem.detail || problem.title || 'HTTP ' + status);
    this.status = status;
    this.problem = problem;
    this.method = method;
  }
}

async function problemOf(res) {
  try {
    return await res.json();
  } catch {
    return { title: res.statusText, detail: 'HTTP ' + res.status, errors: [] };
  }
}

function withToken(headers = {}) {
  const t = token();
  if (t) headers.Authorization = 'Bearer ' + t;
  return headers;
}

export async function getJSON(path) {
  const res = await fetch(path, { headers: withToken({ Accept: 'application/json' }) });
  if (!res.ok) throw new ApiError(res.status, await problemOf(res));
  return res.json();
}

export async function getText(path) {
  const res = await fetch(path, { headers: withToken() });
  if (!res.ok) throw new ApiError(res.status, await problemOf(res));
  return res.text();
}

export async function getBinary(path) {
  const res = await fetch(path, { headers: withToken() });
  if (!res.ok) throw new ApiError(res.status, await problemOf(res));
  return res.arrayBuffer();
}

// POST/DELETE with the token; the daemon's own 401 tells the page a token is needed.
export async function write(method, path, body) {
  const headers = withToken({ Accept: 'application/json' });
  const init = { method, headers };
  if (body !== undefined) {
    headers['Content-Type'] = 'application/json';
    init.body = JSON.stringify(body);
  }
  const res = await fetch(path, init);
  if (!res.ok) throw new ApiError(res.status, await problemOf(res), method);
  return res.status === 204 ? null : res.json();
}

// What to tell the user about a failed request, the token's part said plainly: a refused read (a
// daemon run with --read-token-required) is not a refused write, and after a read the page reads
// again by itself once the token is entered (main.js).
export function explain(err) {
  if (err instanceof ApiError) {
    if (err.status === 401) {
      const read = err.method === 'GET';
      if (token())
        return 'Refused (401): the daemon did not accept this token. Enter the right one under Token' +
          (read ? '; the page reads again with it.' : ', then try again.');
      return read
        ? 'Refused (401): this daemon needs a token to read. Enter it under Token; the page reads again with it.'
        : 'Refused (401): this daemon needs a token for writes. Enter it under Token, then try again.';
    }
    const p = err.problem;
    return (p.title ? p.title + ': ' : '') + (p.detail || '') + ' (HTTP ' + err.status + ')';
  }
  return String(err && err.message ? err.message : err);
}

// A notice of a failed request. One the token would answer (401) is marked data-token-error="read"
// or "write": entering a token reloads a page whose read was refused and clears a refused write's
// notice (main.js).
export function errorNotice(text, err) {
  const el = notice('error', text);
  if (err instanceof ApiError && err.status === 401) el.dataset.tokenError = err.method === 'GET' ? 'read' : 'write';
  return el;
}
