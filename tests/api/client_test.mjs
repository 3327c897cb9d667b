// The API contract as a lab's own scripts read it: a client generated from schemas/openapi.json by
// openapi-typescript (the types of every path, parameter, body and answer) with openapi-fetch (the
// typed fetch client over them), both pinned by tests/api/package-lock.json, makes real calls
// against a real adhpackd.
//   1. The types are generated from the spec, offline, into OUT (never committed: they are made
//      anew from the spec every run).
//   2. This file is type-checked against them (tsc --checkJs, strict): a call to a path, with a
//      parameter or a body the spec does not describe, or a use of an answer or of an operationId
//      the spec does not have, fails here.
//   3. The same calls run against `adhpackd serve --token-file` (mode 600): the bearer scheme
//      (a write without the token is 401 with WWW-Authenticate; the probes are open), a dry run, a
//      spec the engine refuses (422 problem+json pointing at the field), a collision job submitted
//      (202, Location), polled until it succeeded and read back through /v1/results and
//      /v1/results/{id}, GET /v1/points (and its 400), and an unknown result (404); then a second
//      daemon with --read-token-required, where reads need the token and the probes still do not.
// Usage: node client_test.mjs --adhpackd BIN [--spec schemas/openapi.json] [--out DIR]
// Exit 0: passed; 1: failed.
import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import { mkdirSync, mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import test from 'node:test';
import { fileURLToPath, pathToFileURL } from 'node:url';
import createClient from 'openapi-fetch';
import openapiTS, { astToString } from 'openapi-typescript';
import { startDaemon } from './daemon.mjs';

/** @typedef {import('adhpack-api').paths} paths */
/** @typedef {import('adhpack-api').operations} operations */
/** @typedef {import('adhpack-api').components['schemas']['Job']} Job */
/** @typedef {import('openapi-fetch').Client<paths>} AdhpackClient */

const here = dirname(fileURLToPath(import.meta.url));
/** @param {string} name @param {string} [fallback] */
const arg = (name, fallback) => {
  const i = process.argv.indexOf('--' + name);
  return i > 0 ? process.argv[i + 1] : fallback;
};
const adhpackd = arg('adhpackd', process.env.ADHPACKD);
const spec = resolve(arg('spec', join(here, '../../schemas/openapi.json')) ?? '');
const givenOut = arg('out');
const out = givenOut ? resolve(givenOut) : mkdtempSync(join(tmpdir(), 'adhpack-api-client-'));
const TOKEN = 'api-client-test-token';
const JOB_TIMEOUT_MS = 120000;

if (!adhpackd) {
  console.error('usage: node client_test.mjs --adhpackd BIN [--spec FILE] [--out DIR] (or ADHPACKD=BIN)');
  process.exit(1);
}

await test('the client generated from the spec type-checks', async () => {
  mkdirSync(out, { recursive: true });
  // `type: object` with no properties is any object in JSON Schema; openapi-typescript's default
  // would make it an object with no keys (Record<string, never>). And a field with a default is
  // one a request may leave out (its default would make it required: `collision.target`).
  const ast = await openapiTS(pathToFileURL(spec), { emptyObjectsUnknown: true, defaultNonNullable: false });
  const types = join(out, 'adhpack-api.d.ts');
  writeFileSync(types, astToString(ast));
  const tsconfig = join(out, 'tsconfig.json');
  writeFileSync(tsconfig, JSON.stringify({
    compilerOptions: {
      allowJs: true, checkJs: true, noEmit: true, strict: true, skipLibCheck: true,
      target: 'es2022', module: 'nodenext', moduleResolution: 'nodenext',
      typeRoots: [join(here, 'node_modules/@types')], types: ['node'],
      paths: { 'adhpack-api': [types] },
    },
    files: [fileURLToPath(import.meta.url)],
  }, null, 1));
  const tsc = spawnSync(process.execPath, [join(here, 'node_modules/typescript/bin/tsc'), '-p', tsconfig], { encoding: 'utf8' });
  assert.equal(tsc.status, 0, 'tsc found calls the generated types do not allow:\n' + tsc.stdout + tsc.stderr);
});

/** @param {string} base @param {string} [token] @returns {AdhpackClient} */
function client(base, token) {
  return createClient({
    baseUrl: base,
    headers: token ? { Authorization: 'Bearer ' + token } : {},
    fetch: (request) => fetch(request, { signal: AbortSignal.timeout(30000) }),  // a hung daemon fails the test
  });
}

/** @param {Response} response */
function problemType(response) {
  return (response.headers.get('content-type') ?? '').split(';')[0].trim();
}

await test('the generated client against adhpackd --token-file', async (t) => {
  const daemon = await startDaemon({ adhpackd, token: TOKEN });
  let stopped = '';
  try {
    const api = client(daemon.base, TOKEN);
    const anonymous = client(daemon.base);
    /** @type {operations['submitJob']['requestBody']['content']['application/json']} */
    const collision = { scene: 'collision', seed: 1, collision: { velocity_m_s: 0.5 } };

    await t.test('the probes are open (security: [])', async () => {
      const health = await anonymous.GET('/healthz');
      assert.equal(health.response.status, 200);
      const ready = await anonymous.GET('/readyz');
      assert.equal(ready.response.status, 200);
    });

    await t.test('whoami: the token is the shared one', async () => {
      const { data, response } = await api.GET('/v1/whoami');
      assert.equal(response.status, 200);
      assert.ok(data);
      assert.deepEqual(data, { name: 'shared-token', authenticated: true });
    });

    await t.test('a write without the token is 401 problem+json with WWW-Authenticate', async () => {
      const { data, error, response } = await anonymous.POST('/v1/jobs', { body: collision });
      assert.equal(data, undefined);
      assert.equal(response.status, 401);
      assert.equal(problemType(response), 'application/problem+json');
      assert.equal(response.headers.get('www-authenticate'), 'Bearer realm="adhpackd"');
      assert.ok(error);
      assert.equal(error.status, 401);
      assert.match(error.type, /unauthorized$/);
    });

    await t.test('a wrong token is 401 on a read too', async () => {
      const { error, response } = await client(daemon.base, 'not-the-token').GET('/v1/jobs');
      assert.equal(response.status, 401);
      assert.ok(error);
      assert.equal(error.status, 401);
    });

    await t.test('a spec the engine refuses is 422 problem+json pointing at the field', async () => {
      const { error, response } = await api.POST('/v1/jobs', {
        body: { scene: 'collision', seed: 1, collision: { velocity_m_s: 500 } },
      });
      assert.equal(response.status, 422);
      assert.equal(problemType(response), 'application/problem+json');
      assert.ok(error);
      assert.equal(error.status, 422);
      assert.match(error.type, /invalid-spec$/);
      assert.ok(error.errors.some((e) => e.pointer === '/collision/velocity_m_s'), JSON.stringify(error.errors));
    });

    await t.test('a dry run answers 200 with an estimate and queues nothing', async () => {
      const { data, response } = await api.POST('/v1/jobs', { params: { query: { dry_run: true } }, body: collision });
      assert.equal(response.status, 200);
      assert.ok(data && 'dry_run' in data, JSON.stringify(data));
      assert.equal(data.dry_run, true);
      assert.equal(typeof data.estimate, 'object');
      const jobs = await api.GET('/v1/jobs');
      assert.ok(jobs.data);
      assert.equal(jobs.data.items?.length, 0);
    });

    /** @type {number} */
    let id = 0;
    await t.test('submit: 202 with the job and its Location', async () => {
      const { data, response } = await api.POST('/v1/jobs', { body: collision });
      assert.equal(response.status, 202, JSON.stringify(data));
      assert.ok(data && !('dry_run' in data));
      /** @type {Job} */
      const job = data;
      assert.ok(Number.isInteger(job.id) && job.id > 0);
      assert.ok(['queued', 'running'].includes(job.state), job.state);
      assert.equal(job.scene, 'collision');
      assert.equal(job.submitter, 'shared-token');
      assert.equal(response.headers.get('location'), '/v1/jobs/' + job.id);
      id = job.id;
    });

    await t.test('poll GET /v1/jobs/{id} until it succeeded', async () => {
      assert.ok(id > 0, 'no job was submitted');
      const deadline = Date.now() + JOB_TIMEOUT_MS;
      /** @type {Job | undefined} */
      let job;
      for (;;) {
        const { data, response } = await api.GET('/v1/jobs/{id}', { params: { path: { id } } });
        assert.equal(response.status, 200);
        job = data;
        assert.ok(job);
        if (job.state !== 'queued' && job.state !== 'running') break;
        assert.ok(Date.now() < deadline, 'job ' + id + ' still ' + job.state + ' after ' + JOB_TIMEOUT_MS / 1000 + ' s');
        await new Promise((r) => setTimeout(r, 250));
      }
      assert.equal(job.state, 'succeeded', JSON.stringify(job.error));
      assert.equal(typeof job.result, 'object');
    });

    await t.test('GET /v1/results lists it; GET /v1/results/{id} is its full result', async () => {
      const list = await api.GET('/v1/results', { params: { query: { scene: 'collision', limit: 10 } } });
      assert.equal(list.response.status, 200);
      // The route answers JSON, or CSV with format=csv: the generated type is either.
      assert.ok(typeof list.data === 'object' && list.data.items, JSON.stringify(list.data));
      const row = list.data.items.find((r) => r.job_id === id);
      assert.ok(row, 'job ' + id + ' is not in ' + JSON.stringify(list.data.items));
      assert.equal(row.scene, 'collision');
      assert.equal(row.submitter, 'shared-token');
      assert.equal(list.data.next_cursor, null);

      const one = await api.GET('/v1/results/{id}', { params: { path: { id } } });
      assert.equal(one.response.status, 200);
      assert.ok(one.data);
      assert.equal(one.data.job_id, id);
      assert.ok(one.data.result && typeof one.data.result === 'object', JSON.stringify(one.data));
      // The whole document is typed by v1/result.schema.json, one shape per scene: narrowed by
      // `scene`, a collision's members type-check (tsc fails on a member the schema lacks).
      const doc = one.data.result;
      assert.equal(doc.scene, 'collision');
      if (doc.scene === 'collision') {
        assert.equal(typeof doc.restitution, 'number');
        assert.equal(typeof doc.time_step.time_step_s, 'number');
        assert.match(doc.provenance.spec_hash, /^[0-9a-f]{64}$/);
      }
    });

    await t.test('GET /v1/points: the depositions in columns (none: the run is a collision); a bad range is 400 naming it', async () => {
      const points = await api.GET('/v1/points', { params: { query: { fidelity: 'draft' } } });
      assert.equal(points.response.status, 200);
      assert.ok(points.data);
      assert.equal(points.data.count, 0);
      assert.equal(points.data.truncated, false);
      assert.deepEqual(points.data.points.job_ids, []);
      const bad = await api.GET('/v1/points', { params: { query: { radius_um: 0 } } });
      assert.equal(bad.response.status, 400);
      assert.equal(problemType(bad.response), 'application/problem+json');
      assert.ok(bad.error);
      assert.ok(bad.error.errors.some((e) => e.pointer === '/query/radius_um' && e.message.includes('(0, 1000]')), JSON.stringify(bad.error.errors));
    });

    await t.test('an unknown result is 404 problem+json', async () => {
      const { error, response } = await api.GET('/v1/results/{id}', { params: { path: { id: 999999 } } });
      assert.equal(response.status, 404);
      assert.equal(problemType(response), 'application/problem+json');
      assert.ok(error);
      assert.equal(error.status, 404);
    });
  } catch (e) {
    console.error('daemon log (' + daemon.log + '):\n' + daemon.tail());
    throw e;
  } finally {
    stopped = await daemon.stop();
  }
  // On SIGTERM the daemon drains and exits 0 (a sanitizer report, under ASan, would not).
  assert.equal(stopped, 'exit 0');
});

await test('the generated client against adhpackd --read-token-required', async () => {
  const daemon = await startDaemon({ adhpackd, token: TOKEN, readTokenRequired: true });
  let stopped = '';
  try {
    const anonymous = client(daemon.base);
    const reads = await anonymous.GET('/v1/results');
    assert.equal(reads.response.status, 401);
    assert.equal(reads.response.headers.get('www-authenticate'), 'Bearer realm="adhpackd"');
    assert.ok(reads.error);
    assert.equal(reads.error.status, 401);
    const whoami = await anonymous.GET('/v1/whoami');
    assert.equal(whoami.response.status, 401);
    assert.equal((await anonymous.GET('/healthz')).response.status, 200);
    const withToken = await client(daemon.base, TOKEN).GET('/v1/results');
    assert.equal(withToken.response.status, 200);
    assert.ok(typeof withToken.data === 'object');
    assert.deepEqual(withToken.data.items, []);
  } finally {
    stopped = await daemon.stop();
  }
  assert.equal(stopped, 'exit 0');
});

if (!givenOut) rmSync(out, { recursive: true, force: true });
