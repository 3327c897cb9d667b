// Talking to the daemon from the page: same origin; every request carries the bearer token kept
// in sessionStorage when one is entered (this tab only, gone when it closes; never in a URL), so
// writes pass and so do reads of a daemon run with --read-token-required.
const TOKEN_KEY = 'adhpack.token';

export function token() {
  return sessionStorage.getItem(TOKEN_KEY) || '';
}
export function setToken(t) {
  if (t) sessionStorage.setItem(TOKEN_KEY, t);
  else sessionStorage.removeItem(TOKEN_KEY);
}

// An answer that is not 2xx: the RFC 9457 problem the daemon sent (title, detail, errors with a
// JSON pointer each), or one made from the status line.
export class ApiError extends Error {
  constructor(status, problem) {
    super(problem.detail || problem.title || 'HTTP ' + status);
    this.status = status;
    this.problem = problem;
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
  if (!res.ok) throw new ApiError(res.status, await problemOf(res));
  return res.status === 204 ? null : res.json();
}

// What to tell the user about a failed request, the token's part said plainly.
export function explain(err) {
  if (err instanceof ApiError) {
    if (err.status === 401)
      return token()
        ? 'Refused (401): the daemon did not accept this token. Enter the right one under Token.'
        : 'Refused (401): this daemon needs a token for writes. Enter it under Token, then try again.';
    const p = err.problem;
    return (p.title ? p.title + ': ' : '') + (p.detail || '') + ' (HTTP ' + err.status + ')';
  }
  return String(err && err.message ? err.message : err);
}
