// The Own data tab off the main thread, in node against the real own-data module
// (pkg/ddpp_own.js): the worker's handler (www/ownprotocol.js) posts the identification first and
// the validated result after, each equal to what the module gives when called directly; bad
// settings are refused naming the field before anything is shown; malformed requests and traps
// are replies; and the page's runner (www/ownrunner.js) with in-process fake workers that run the
// real handler: supersession, cancel (the records parsed again in the fresh worker), a trap
// replaced once and failing twice.   node --test tests/node/

import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';
import { createOwnHandler, readReply, loadMessage, identifyMessage, exportMessage, cancelMessage, identificationOnly } from '../../www/ownprotocol.js';
import { OwnRunner } from '../../www/ownrunner.js';
import { trapInstance } from '../../www/testhooks.js';

const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');
const WASM = fs.readFileSync(path.join(ROOT, 'pkg', 'ddpp_own_bg.wasm'));
const GLUE = pathToFileURL(path.join(ROOT, 'pkg', 'ddpp_own.js')).href;
const RIG = fs.readFileSync(path.join(ROOT, 'www', 'samples', 'rig.csv'), 'utf8');
const TWO_MASS = fs.readFileSync(path.join(ROOT, 'www', 'samples', 'two-mass.csv'), 'utf8');
let instances = 0;

/** The raw WebAssembly exports of each instance, for its deliberate trap. */
const raws = new Map();

/** A fresh instance of the own-data module (its own memory: a trap in it leaves the others alive). */
async function instance() {
  instances += 1;
  const mod = await import(`${GLUE}?instance=${instances}`);
  raws.set(mod, mod.initSync({ module: WASM }));
  return mod;
}

/** What the own-data worker's handler gets once `mod` has loaded: its exports and its deliberate trap. */
const loadedOf = (mod) => ({ api: mod, trap: () => trapInstance(raws.get(mod)) });

const api = await instance();

/** Resolves after the callbacks already queued (setImmediate) have run. */
const flush = () => new Promise((resolve) => setImmediate(resolve));

/** A handler on module `mod` whose posts are collected (cloned as postMessage would). */
function handlerOn(mod = api) {
  const posted = [];
  const handler = createOwnHandler({ ready: Promise.resolve(loadedOf(mod)), post: (reply) => posted.push(structuredClone(reply)), pause: flush });
  return { handler, posted };
}

/** The suggestion of `text` with a quick validation (holdout) and a small bootstrap. */
function requestOf(text, name) {
  const d = api.parseDataset(text, name);
  const r = d.summary().suggestion;
  d.free();
  return { ...r, validation: { kind: 'folds', folds: 4 }, bootstrap: { resamples: 30, seed: 7 } };
}

test('the handler posts the identification, then the validated result, each what the module gives directly', async () => {
  const { handler, posted } = handlerOn();
  const request = requestOf(RIG, 'rig.csv');
  handler.onMessage(loadMessage(1, 10, RIG, 'rig.csv'));
  handler.onMessage(identifyMessage(2, 10, null, request));
  await handler.idle();
  const loaded = posted.find((p) => p.type === 'loaded');
  assert.equal(loaded.key, 10);
  assert.equal(loaded.summary.rows, 461);
  const results = posted.filter((p) => p.type === 'result');
  assert.deepEqual(results.map((r) => r.final), [false, true]);
  assert.ok(posted.indexOf(results[0]) < posted.indexOf(results[1]));
  const progress = posted.filter((p) => p.type === 'progress');
  assert.ok(progress.some((p) => p.phase === 1) && progress.some((p) => p.phase === 2 && p.stage === 'bootstrap'), 'progress of both phases');
  for (const p of posted) assert.notEqual(readReply(p), null, `${p.type} reads back`);

  const direct = api.parseDataset(RIG, 'rig.csv');
  const first = direct.identify(identificationOnly(request));
  assert.deepEqual(results[0].result, first);
  assert.equal(results[0].result.validation, undefined, 'the identification alone has no validation');
  const full = direct.identify(request);
  assert.deepEqual(results[1].result, full);
  assert.deepEqual(results[1].charts, direct.charts());
  assert.equal(results[1].result.validation.kind, 'folds');
  assert.equal(results[1].result.bootstrap.resamples, 30);
  // The same F in both: the identification does not depend on the validation.
  assert.deepEqual(results[0].result.f, results[1].result.f);

  // A holdout fits the estimators to a part of the window: one run, the validated result only.
  const holdout = { ...request, validation: { kind: 'holdout', fraction: 0.3 } };
  const before = posted.length;
  handler.onMessage(identifyMessage(4, 10, null, holdout));
  await handler.idle();
  const held = posted.slice(before).filter((p) => p.type === 'result');
  assert.deepEqual(held.map((r) => r.final), [true]);
  assert.deepEqual(held[0].result, direct.identify(holdout));
  assert.notDeepEqual(held[0].result.f, results[1].result.f, 'fitted to 70 % of the window');
  direct.identify(request);

  // The export is the full result of the request on screen.
  handler.onMessage(exportMessage(3, 10, null, request));
  await handler.idle();
  const json = posted.find((p) => p.type === 'json');
  assert.equal(json.text, direct.resultJson());
  direct.free();
});

test('a bad validation setting is refused naming the field before anything is posted', async () => {
  const { handler, posted } = handlerOn();
  const request = requestOf(TWO_MASS, 'two-mass.csv');
  handler.onMessage(loadMessage(1, 1, TWO_MASS, 'two-mass.csv'));
  await handler.idle();
  // Each with the field the reply names as data (what the page marks) and the bad value.
  const cases = [
    [{ ...request, validation: { kind: 'folds', folds: 1 } }, /^validation\.folds must be between 2 and 20 \(got 1\)/, 'validation.folds', '1'],
    [{ ...request, validation: { kind: 'holdout', horizon: 0 } }, /^validation\.horizon/, 'validation.horizon', '0'],
    [{ ...request, bootstrap: { resamples: 1e6 } }, /bootstrap\.resamples must be between 0 and 5000/, 'bootstrap.resamples', '1000000'],
    [{ ...request, instrumentLag: 51 }, /^instrumentLag must be between 0 and 50/, 'instrumentLag', '51'],
    [{ ...request, poles: [0.5] }, /^poles /, 'poles', undefined],
    [{ ...request, validation: { kind: 'none', __proto__x: 1 } }, /__proto__x/, 'request', undefined],
  ];
  let job = 2;
  for (const [r, message, field, value] of cases) {
    const before = posted.length;
    handler.onMessage(identifyMessage(job, 1, null, r));
    await handler.idle();
    const replies = posted.slice(before).filter((p) => p.type !== 'progress');
    assert.equal(replies.length, 1, JSON.stringify(replies));
    assert.equal(replies[0].type, 'error');
    assert.equal(replies[0].reason, 'failed');
    assert.match(replies[0].message, message);
    const reply = readReply(replies[0]);
    assert.deepEqual([reply.code, reply.field], ['invalid', field], reply.message);
    if (value !== undefined) assert.equal(reply.value, value, reply.message);
    job += 1;
  }
  // A JSON own key "__proto__" reaches the module as a field, and is refused as unknown.
  const before = posted.length;
  handler.onMessage(identifyMessage(job, 1, null, JSON.parse(`{"__proto__": {"states": []}, ${JSON.stringify(request).slice(1)}`)));
  await handler.idle();
  assert.match(posted.slice(before).find((p) => p.type === 'error').message, /__proto__/);
});

test('malformed requests are answered with an error reply, never an exception; an unknown record is "missing"', async () => {
  const { handler, posted } = handlerOn();
  const throwing = new Proxy({}, { getOwnPropertyDescriptor() { throw new Error('boom'); }, get() { throw new Error('boom'); } });
  const good = identifyMessage(4, 1, null, {});
  const bad = [
    null, 42, 'identify', [], {}, throwing, Object.create(good), { ...good, type: 'run' }, { ...good, job: -1 }, { ...good, key: '1' },
    { ...good, validationKey: 'x' }, { ...good, request: [] }, { ...good, trap: 'yes' }, loadMessage(5, 1, 42, 'x.csv'),
    loadMessage(5, 1, 'a,b', 7), loadMessage(5, 1, 'a,b', 'x.csv', 'pipe'), { type: 'drop' },
  ];
  for (const message of bad) assert.doesNotThrow(() => handler.onMessage(message));
  await handler.idle();
  assert.equal(posted.length, bad.length, 'one reply each');
  assert.ok(posted.every((p) => p.type === 'error' && p.reason === 'malformed'), JSON.stringify(posted));
  handler.onMessage(identifyMessage(9, 77, null, {}));
  await handler.idle();
  assert.deepEqual([posted.at(-1).reason, posted.at(-1).job], ['missing', 9]);
  // A file that does not parse names the line and column.
  handler.onMessage(loadMessage(10, 2, 't,x,u\n0,1,2\n0.1,abc,3\n', 'bad.csv'));
  await handler.idle();
  assert.match(posted.at(-1).message, /bad\.csv line 3, column 2 \(x\): "abc" is not a number/);
});

test("a text longer than the module's byte limit is refused before it is copied in, naming the file; one at the limit reaches the module", async () => {
  const { handler, posted } = handlerOn();
  const limit = api.datasetMaxBytes();
  assert.equal(limit, 20 * 1024 * 1024, 'the limit of src/dataset.rs (MAX_BYTES)');
  handler.onMessage(loadMessage(1, 3, 'x'.repeat(limit + 1), 'huge.csv'));
  await handler.idle();
  const reply = posted.at(-1);
  assert.deepEqual([reply.type, reply.reason, reply.field, reply.value], ['error', 'failed', 'huge.csv', `${limit + 1}`]);
  assert.match(reply.message, /^huge\.csv is too large: 20971521 characters, more than the limit of 20 MiB/);
  // At the limit in characters but over it in UTF-8 bytes: the module itself refuses (bytes).
  handler.onMessage(loadMessage(2, 3, 'é'.repeat(limit / 2 + 1), 'wide.csv'));
  await handler.idle();
  assert.match(posted.at(-1).message, /wide\.csv is too large: 20971522 bytes/);
  // The handler still works.
  handler.onMessage(loadMessage(3, 4, RIG, 'rig.csv'));
  await handler.idle();
  assert.equal(posted.at(-1).type, 'loaded');
});

test('a newer job drops the older one before its validation; a trap is a reply and kills the instance', async () => {
  const mod = await instance();
  const { handler, posted } = handlerOn(mod);
  const request = requestOf(RIG, 'rig.csv');
  handler.onMessage(loadMessage(1, 1, RIG, 'rig.csv'));
  handler.onMessage(identifyMessage(2, 1, null, request));
  handler.onMessage(identifyMessage(3, 1, null, { ...request, bootstrap: { resamples: 0 } }));
  handler.onMessage(identifyMessage(4, 1, null, request));
  handler.onMessage(cancelMessage(4));
  await handler.idle();
  const of = (job) => posted.filter((p) => p.job === job && p.type !== 'progress').map((p) => (p.type === 'result' ? `result ${p.final}` : p.type));
  assert.deepEqual(of(2), ['cancelled'], 'job 2 was queued behind the load and superseded');
  assert.deepEqual(of(3), ['cancelled']);
  assert.deepEqual(of(4), ['cancelled']);
  handler.onMessage(identifyMessage(5, 1, null, request, true));
  await handler.idle();
  handler.onMessage(identifyMessage(6, 1, null, request));
  await handler.idle();
  assert.equal(posted.find((p) => p.job === 5 && p.type === 'error')?.reason, 'trap');
  assert.equal(posted.find((p) => p.job === 6 && p.type === 'error').reason, 'trap', 'the instance stays dead');
});

/** Fake workers running the real handler in-process, each on its own module instance. */
function fakeWorkers() {
  const made = [];
  const create = () => {
    const listeners = { message: [], error: [], messageerror: [] };
    const emit = (type, event) => setImmediate(() => {
      if (!worker.terminated) for (const f of listeners[type]) f(event);
    });
    const loaded = instance().then(loadedOf);
    const handler = createOwnHandler({ ready: loaded, post: (reply) => emit('message', { data: structuredClone(reply) }), pause: flush });
    const worker = {
      terminated: false,
      received: [],
      handler,
      addEventListener(type, f) { listeners[type].push(f); },
      postMessage(message) {
        const copy = structuredClone(message);
        worker.received.push(copy);
        setImmediate(() => handler.onMessage(copy));
      },
      terminate() { worker.terminated = true; },
    };
    loaded.then(() => emit('message', { data: { type: 'ready' } }));
    made.push(worker);
    return worker;
  };
  return { create, made };
}

test('the runner: partial then final, supersession, cancel with the record parsed again, a trap retried once', async () => {
  const fakes = fakeWorkers();
  const runner = new OwnRunner({ createWorker: fakes.create });
  const loaded = await runner.load({ text: RIG, name: 'rig.csv' });
  assert.equal(loaded.status, 'done');
  const request = requestOf(RIG, 'rig.csv');
  const partials = [];
  const stages = [];
  const done = await runner.identify({ key: loaded.key, validationKey: null, request }, { onPartial: (p) => partials.push(p), onProgress: (p) => stages.push(p.phase) });
  assert.equal(done.status, 'done');
  assert.equal(partials.length, 1);
  assert.equal(partials[0].result.validation, undefined);
  assert.equal(done.result.validation.kind, 'folds');
  assert.ok(stages.includes(1) && stages.includes(2));

  // A newer job supersedes; only its result arrives.
  const older = runner.identify({ key: loaded.key, validationKey: null, request });
  const newer = runner.identify({ key: loaded.key, validationKey: null, request: { ...request, bootstrap: { resamples: 0 } } });
  assert.equal((await older).status, 'superseded');
  const n = await newer;
  assert.equal(n.status, 'done');
  assert.equal(n.result.bootstrap, undefined);

  // Cancel terminates the worker; the next job parses the record again in a fresh one.
  const cancelled = runner.identify({ key: loaded.key, validationKey: null, request });
  assert.equal(runner.cancel(), true);
  assert.equal((await cancelled).status, 'cancelled');
  assert.equal(fakes.made[0].terminated, true);
  const again = await runner.identify({ key: loaded.key, validationKey: null, request });
  assert.equal(again.status, 'done');
  assert.equal(fakes.made.length, 2);
  assert.equal(fakes.made[1].received[0].type, 'load', 'the fresh worker got the record first');
  assert.deepEqual(again.result, done.result, 'the same result from the fresh worker');

  // A trap: the worker is replaced, the record parsed again, the job sent again once.
  const restarts = [];
  const trapped = await runner.identify({ key: loaded.key, validationKey: null, request, trap: true }, { onRestart: (r) => restarts.push(r) });
  assert.equal(trapped.status, 'done');
  assert.equal(trapped.restarts, 1);
  assert.equal(restarts.length, 1);
  assert.equal(fakes.made.length, 3);
  assert.deepEqual(trapped.result, done.result);

  // A refusal is a failure naming the field, and the worker stays.
  const refused = await runner.identify({ key: loaded.key, validationKey: null, request: { ...request, instrumentLag: 99 } });
  assert.equal(refused.status, 'failed');
  assert.match(refused.error.message, /^instrumentLag must be between 0 and 50/);
  assert.equal(fakes.made.length, 3);
  runner.dispose();
});
