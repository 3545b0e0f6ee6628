// The robot tab's validation off the main thread, in node against the real module: the worker's
// handler (www/plantprotocol.js) and the page's Lab.adoptValidation give exactly what
// Lab.validate gives; the same configuration gives the same gains on two labs; a result of
// another configuration or setting, or a damaged one, is refused; malformed requests, refusals
// and traps are replies; and the page's runner (www/plantrunner.js) with in-process fake workers
// that run the real handler: progress, supersession, cancel, a trap replaced once and failing
// twice, and the main-thread fallback in slices.   node --test tests/node/

import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';
import { trapInstance } from '../../www/testhooks.js';
import { installSchema } from '../../www/schema.js';
import { createWorkerHandler, readRequest, readReply, runValidation, validateMessage, cancelMessage, concatStates } from '../../www/plantprotocol.js';
import { ValidationRunner } from '../../www/plantrunner.js';

const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');
const WASM = fs.readFileSync(path.join(ROOT, 'pkg', 'ddpp_bg.wasm'));
const GLUE = pathToFileURL(path.join(ROOT, 'pkg', 'ddpp.js')).href;
let instances = 0;

/** The raw WebAssembly exports of each instance, for its deliberate trap. */
const raws = new Map();

/** A fresh instance of the module (its own memory: a trap in it leaves the others alive). */
async function instance() {
  instances += 1;
  const mod = await import(`${GLUE}?instance=${instances}`);
  raws.set(mod, mod.initSync({ module: WASM }));
  return mod;
}

/** Traps instance `mod` on purpose (what a request's trap flag asks of the worker). */
const trapOf = (mod) => () => trapInstance(raws.get(mod));

const api = await instance();
installSchema(api.schema());
const config = api.defaults();
const SETTINGS = { tiltDeg: -7, horizon: 30, boundDeg: 30 };

/** A page lab with `c`'s result on screen. */
function pageLab(c = config) {
  const lab = new api.Lab();
  lab.runFast(c);
  return lab;
}

/** What the worker's handler posts for one request, cloned as postMessage would, on a fresh lab of `mod`. */
async function workerReplies(request, { mod = api, lab = new mod.Lab(), wanted, pause } = {}) {
  const posted = [];
  const kind = await runValidation(lab, readRequest(request).request, (reply, transfer) => posted.push(structuredClone(reply, { transfer })), { wanted, pause, trap: trapOf(mod) });
  return { kind, posted, result: posted.find((p) => p.type === 'result') };
}

/** Everything the page shows of a validation: the verdicts, the frames and the SVG of every drawing. */
function shown(lab, verdicts) {
  return { verdicts, frames: lab.frameCount('validation'), svg: lab.validationSvg('TLS+PF,model', 'TLS'), svgAll: lab.validationSvg('', '') };
}

/** Resolves after the callbacks already queued (setImmediate) have run. */
const flush = () => new Promise((resolve) => setImmediate(resolve));

test('the worker\'s handler, then the page\'s adoptValidation, give exactly what validate gives', async () => {
  const { kind, posted, result } = await workerReplies(validateMessage(1, config, SETTINGS));
  assert.equal(kind, 'result');
  const progress = posted.filter((p) => p.type === 'progress');
  const total = progress[0].total;
  assert.deepEqual(progress.map((p) => p.done), Array.from({ length: total + 1 }, (_, i) => i), 'progress 0, 1, …, total');
  assert.ok(progress.every((p) => p.job === 1 && p.total === total));
  assert.equal(posted.at(-1), result, 'the result comes last');
  assert.equal(result.transfer.runs.length, total);
  assert.equal(result.states.length, 6 * result.transfer.runs.reduce((n, r) => n + r.samples, 0));

  const page = pageLab();
  const adopted = shown(page, page.adoptValidation(result.transfer, result.states, SETTINGS));
  const direct = pageLab();
  const computed = shown(direct, direct.validate(SETTINGS));
  assert.deepEqual(adopted, computed);
  assert.equal(adopted.verdicts.runs.length, total);
  assert.deepEqual(page.validationPlan(SETTINGS).labels, adopted.verdicts.runs.map((r) => r.label));
});

test('two labs running the same configuration find the same gains and trajectories to the last bit, for every preset', () => {
  const settings = { tiltDeg: 5, horizon: 10, boundDeg: 30 };
  for (const preset of api.presets()) {
    const a = pageLab(preset.config);
    const b = pageLab(preset.config);
    const plan = a.validationPlan(settings);
    assert.deepEqual(b.validationPlan(settings), plan, preset.id);
    for (let i = 0; i < plan.total; i++) {
      const x = a.validateGain(settings, i);
      const y = b.validateGain(settings, i);
      assert.equal(x.label, plan.labels[i]);
      assert.ok(x.gains.flat().every((g, k) => Object.is(g, y.gains.flat()[k])), `${preset.id} ${x.label}: gains differ`);
      assert.equal(x.states.length, y.states.length);
      assert.ok(x.states.every((s, k) => Object.is(s, y.states[k])), `${preset.id} ${x.label}: trajectories differ`);
    }
  }
});

test('a result of another configuration or setting, or a damaged one, is refused, and the lab keeps what it showed', async () => {
  const page = pageLab();
  const { result } = await workerReplies(validateMessage(1, config, SETTINGS));
  const before = shown(page, page.adoptValidation(result.transfer, result.states, SETTINGS));
  const copy = () => structuredClone(result);
  const noisy = { ...config, experiment: { ...config.experiment, noiseScale: 10 } };
  const foreign = (await workerReplies(validateMessage(2, noisy, SETTINGS))).result;
  const otherTilt = { ...SETTINGS, tiltDeg: 6 };
  const tilted = (await workerReplies(validateMessage(3, config, otherTilt))).result;
  const cases = [
    ['a result of another configuration', foreign.transfer, foreign.states, SETTINGS, /another configuration than the result on screen/],
    ['another configuration\'s runs said to be of this one', { ...foreign.transfer, config }, foreign.states, SETTINGS, /run LS: its gain F1 is not the one of the result on screen/],
    ['a result of other settings than those on screen', tilted.transfer, tilted.states, SETTINGS, /of other settings than those on screen/],
    ['runs of another tilt said to be of these settings', { ...tilted.transfer, settings: result.transfer.settings }, tilted.states, SETTINGS, /does not start from the tilt of these settings/],
    ['a gain one ulp off', (() => { const t = copy().transfer; const g = t.runs[2].gains[0]; g[0] = g[0] * (1 + Number.EPSILON); return t; })(), result.states, SETTINGS, /its gain F1 is not the one/],
    ['a run missing', (() => { const t = copy().transfer; t.runs.pop(); return t; })(), result.states, SETTINGS, /longer than its runs say/],
    ['trajectories cut short', result.transfer, result.states.slice(0, -6), SETTINGS, /shorter than its runs say/],
    // at a sample the lab integrates again (the middle one of the first run: see ValidationPlan::adopt)
    ['a state changed', result.transfer, (() => { const s = result.states.slice(); s[6 * (Math.floor((result.transfer.runs[0].samples - 2) / 2) + 1) + 1] += 1e-9; return s; })(), SETTINGS, /run model: its trajectory at sample \d+ is not the robot's under this gain/],
    ['an unknown field', { ...result.transfer, extra: 1 }, result.states, SETTINGS, /unknown field `extra`/],
    ['other skipped solves', { ...result.transfer, skipped: [['TLS', 'no gain']] }, result.states, SETTINGS, /skips other solves/],
  ];
  for (const [what, transfer, states, settings, message] of cases) {
    assert.throws(() => page.adoptValidation(transfer, states, settings), message, what);
    assert.deepEqual(shown(page, before.verdicts), before, `${what}: the lab changed what it shows`);
  }
  // A lab with another result on screen refuses this configuration's validation.
  assert.throws(() => pageLab(noisy).adoptValidation(result.transfer, result.states, SETTINGS), /another configuration/);
  assert.throws(() => new api.Lab().adoptValidation(result.transfer, result.states, SETTINGS), /no result yet/);
});

test('malformed requests are answered with an error reply, never an exception', async () => {
  const good = validateMessage(4, config, SETTINGS);
  const throwing = new Proxy({}, { getOwnPropertyDescriptor() { throw new Error('boom'); }, get() { throw new Error('boom'); } });
  const bad = [
    null, undefined, 42, 'validate', [], {}, throwing, Object.create(good),
    { ...good, type: 'run' }, { ...good, job: -1 }, { ...good, job: 1.5 }, { ...good, job: '4' },
    { ...good, config: null }, { ...good, config: [] }, { ...good, settings: 'default' }, { ...good, settings: undefined }, { ...good, trap: 'yes' },
    { type: 'cancel' }, { type: 'cancel', job: null },
  ];
  const posted = [];
  const handler = createWorkerHandler({ ready: Promise.resolve({ api, lab: new api.Lab() }), post: (reply, transfer) => posted.push({ reply, transfer }), pause: flush });
  for (const message of bad) assert.doesNotThrow(() => handler.onMessage(message));
  await handler.idle();
  assert.equal(posted.length, bad.length, 'one reply each');
  for (const { reply, transfer } of posted) {
    assert.deepEqual([reply.type, reply.reason, transfer], ['error', 'malformed', []]);
    assert.ok(reply.message.length > 0);
    assert.doesNotThrow(() => structuredClone(reply));
  }
  assert.equal(posted[9].reply.job, null);
  assert.match(posted[12].reply.message, /config must be an object/);
  assert.deepEqual([posted[12].reply.code, posted[12].reply.field], ['invalid', 'config'], 'the malformed field as data');
  assert.equal(posted[12].reply.job, 4, 'the job of a malformed request is echoed when it is a whole number');
  // The good message works (the bad ones differ from it in one field).
  handler.onMessage(good);
  await handler.idle();
  assert.equal(posted.at(-1).reply.type, 'result');
});

test('settings the module refuses are a "failed" reply naming the field; a trap is a "trap" reply, and so is every later job', async () => {
  const refused = await workerReplies(validateMessage(5, config, { ...SETTINGS, horizon: 1e9 }));
  assert.deepEqual([refused.kind, refused.posted.length, refused.posted[0].reason, refused.posted[0].job], ['failed', 1, 'failed', 5]);
  assert.match(refused.posted[0].message, /^validation\.horizon must be between 0.5 and 120/);
  // The refusal as data, which the robot tab marks its control from.
  const reply = readReply(refused.posted[0]);
  assert.deepEqual([reply.code, reply.field], ['invalid', 'validation.horizon'], reply.message);
  const unknown = await workerReplies(validateMessage(6, { nonsense: 1 }, SETTINGS));
  assert.match(unknown.posted[0].message, /unknown field `nonsense`/);

  const doomed = await instance(); // its own memory: the trap does not reach the other tests' module
  const posted = [];
  const handler = createWorkerHandler({ ready: Promise.resolve({ api: doomed, lab: new doomed.Lab(), trap: trapOf(doomed) }), post: (reply) => posted.push(reply), pause: flush });
  handler.onMessage(validateMessage(7, config, SETTINGS, true));
  await handler.idle();
  handler.onMessage(validateMessage(8, config, SETTINGS));
  await handler.idle();
  assert.deepEqual(posted.map((r) => [r.type, r.reason, r.job]), [['error', 'trap', 7], ['error', 'trap', 8]]);
  assert.match(posted[0].message, /memory access out of bounds/);
  assert.match(posted[1].message, /crashed earlier/);
});

test('a newer job makes the one in progress stop at its next gain; a cancel stops it; only the newer result is posted', async () => {
  const posted = [];
  const handler = createWorkerHandler({ ready: Promise.resolve({ api, lab: new api.Lab() }), post: (reply) => posted.push(reply), pause: flush });
  handler.onMessage(validateMessage(10, config, SETTINGS));
  // Once job 10 has done a gain, job 11 arrives, then job 12 with other settings.
  while (!posted.some((p) => p.job === 10 && p.done === 1)) await flush();
  handler.onMessage(validateMessage(11, config, SETTINGS));
  handler.onMessage(validateMessage(12, config, { ...SETTINGS, tiltDeg: 3 }));
  await handler.idle();
  const ends = posted.filter((p) => p.type !== 'progress').map((p) => [p.type, p.job]);
  assert.deepEqual(ends, [['cancelled', 10], ['cancelled', 11], ['result', 12]]);
  const done10 = posted.filter((p) => p.job === 10 && p.type === 'progress').map((p) => p.done);
  assert.ok(done10.at(-1) < posted.find((p) => p.job === 12).total, `job 10 went on to ${done10.at(-1)} gains`);
  assert.equal(posted.at(-1).transfer.settings.tiltDeg, 3);
  // A cancel stops the job in progress, and a cancel of another job does nothing.
  posted.length = 0;
  handler.onMessage(validateMessage(13, config, SETTINGS));
  while (!posted.some((p) => p.job === 13 && p.done === 2)) await flush();
  handler.onMessage(cancelMessage(99));
  handler.onMessage(cancelMessage(13));
  await handler.idle();
  assert.deepEqual(posted.at(-1), { type: 'cancelled', job: 13 });
  assert.ok(!posted.some((p) => p.type === 'result'));
});

test('readReply accepts the handler\'s replies and refuses malformed ones', async () => {
  const { posted } = await workerReplies(validateMessage(14, config, SETTINGS));
  for (const p of posted) assert.notEqual(readReply(p), null, JSON.stringify(p).slice(0, 80));
  const result = posted.at(-1);
  for (const bad of [null, 5, {}, { type: 'progress', job: 1, done: 3, total: 2 }, { type: 'progress', job: 1, done: 0 }, { type: 'result', job: 1, transfer: {}, states: new Float64Array(1) },
    { ...result, states: Array.from(result.states) }, { ...result, job: 'x' }, { type: 'error', job: 1, reason: 'oops' }, { type: 'cancelled' }]) {
    assert.equal(readReply(bad), null, JSON.stringify(bad)?.slice(0, 80));
  }
  assert.deepEqual(readReply({ type: 'unavailable' }), { type: 'unavailable', message: 'the module did not load' });
  assert.deepEqual(Array.from(concatStates([new Float64Array([1, 2]), new Float64Array([]), new Float64Array([3])])), [1, 2, 3]);
});

// ---- the page's runner, with in-process workers that run the real handler ----

/**
 * A factory of fake workers: each runs plantprotocol.js's worker handler on its own Lab of
 * `mod(n)` (n: the worker's number), answering through structured clones as postMessage does,
 * after a macrotask; a terminated worker posts nothing more. `ready`: true, 'unavailable' or
 * 'error'. `idle()` resolves once every job given to every worker has ended and its replies
 * have been delivered (or dropped).
 */
function fakeWorkers({ mod = () => api, ready = true } = {}) {
  const made = [];
  const create = () => {
    const number = made.length;
    const listeners = { message: [], error: [], messageerror: [] };
    const emit = (type, event) => setImmediate(() => {
      if (!worker.terminated) for (const f of listeners[type]) f(event);
    });
    const m = mod(number);
    const loaded = ready === true ? Promise.resolve({ api: m, lab: new m.Lab(), trap: trapOf(m) }) : Promise.resolve(null);
    const handler = createWorkerHandler({
      ready: loaded,
      post: (reply, transfer) => emit('message', { data: structuredClone(reply, { transfer }) }),
      pause: flush,
      failure: () => 'no module here',
    });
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
    if (ready === true) emit('message', { data: { type: 'ready' } });
    else if (ready === 'unavailable') emit('message', { data: { type: 'unavailable', message: 'no module here' } });
    else if (ready === 'error') emit('error', { message: 'SyntaxError: Cannot use import statement outside a module', preventDefault() {} });
    made.push(worker);
    return worker;
  };
  const idle = async () => {
    await Promise.all(made.map((w) => w.handler.idle()));
    await flush();
    await flush();
  };
  return { create, made, idle };
}

/** Collects every callback of a job. */
function recorder() {
  const log = { progress: [], restarts: [], ends: [] };
  log.callbacks = {
    onProgress: (p) => log.progress.push(p),
    onRestart: (r) => log.restarts.push(r),
    onEnd: (o) => log.ends.push(o),
  };
  return log;
}

/** The verdicts and drawings of `outcome` taken by a page lab, against those of validate. */
function assertSameAsValidate(outcome, settings = SETTINGS) {
  assert.equal(outcome.status, 'done', outcome.error?.message);
  const page = pageLab();
  const direct = pageLab();
  assert.deepEqual(shown(page, page.adoptValidation(outcome.transfer, outcome.states, settings)), shown(direct, direct.validate(settings)));
}

test('a validation on a worker reports every gain and ends with what validate gives', async () => {
  const fakes = fakeWorkers();
  const runner = new ValidationRunner({ createWorker: fakes.create, lab: () => null });
  const log = recorder();
  const outcome = await runner.start({ config, settings: SETTINGS }, log.callbacks);
  assertSameAsValidate(outcome);
  assert.equal(outcome.mode, 'worker');
  const total = outcome.transfer.runs.length;
  assert.deepEqual(log.progress.map((p) => p.done), Array.from({ length: total + 1 }, (_, i) => i));
  assert.deepEqual(log.ends, [outcome]);
  assert.deepEqual([runner.busy, runner.workersCreated, fakes.made[0].terminated], [false, 1, false]);
  // The worker is kept for the next job.
  assertSameAsValidate(await runner.start({ config, settings: { ...SETTINGS, horizon: 12 } }), { ...SETTINGS, horizon: 12 });
  assert.equal(runner.workersCreated, 1);
});

test('a newer validation supersedes the running one: the older ends as superseded, and only the newer result arrives', async () => {
  const fakes = fakeWorkers();
  const runner = new ValidationRunner({ createWorker: fakes.create });
  const first = recorder();
  const older = runner.start({ config, settings: SETTINGS }, first.callbacks);
  while (!first.progress.some((p) => p.done >= 1)) await flush();
  const second = recorder();
  const newer = runner.start({ config, settings: { ...SETTINGS, tiltDeg: 4 } }, second.callbacks);
  const seen = first.progress.length;
  assert.equal((await older).status, 'superseded');
  const outcome = await newer;
  assertSameAsValidate(outcome, { ...SETTINGS, tiltDeg: 4 });
  await fakes.idle();
  assert.equal(first.progress.length, seen, 'progress of the older job after it was superseded');
  assert.deepEqual(first.ends.map((o) => o.status), ['superseded']);
  assert.deepEqual(second.ends.map((o) => o.status), ['done']);
  assert.deepEqual([runner.workersCreated, fakes.made[0].terminated], [1, false], 'superseding keeps the worker');
  // The worker dropped the older job: it never posted its result.
  assert.ok(fakes.made[0].received.length === 2);
});

test('cancel terminates the worker at once: no callback but onEnd, and the next validation gets a fresh worker', async () => {
  const fakes = fakeWorkers();
  const runner = new ValidationRunner({ createWorker: fakes.create });
  const log = recorder();
  const running = runner.start({ config, settings: SETTINGS }, log.callbacks);
  while (!log.progress.some((p) => p.done >= 2)) await flush();
  assert.equal(runner.cancel(), true);
  const outcome = await running;
  assert.deepEqual([outcome.status, outcome.done, fakes.made[0].terminated, runner.hasWorker], ['cancelled', 2, true, false]);
  const seen = log.progress.length;
  await fakes.idle();
  assert.equal(log.progress.length, seen, 'progress after cancel');
  assert.equal(log.ends.length, 1);
  assert.equal(runner.cancel(), false, 'nothing left to cancel');
  assertSameAsValidate(await runner.start({ config, settings: SETTINGS }));
  assert.equal(runner.workersCreated, 2);
});

test('abandon drops the running validation but keeps the worker, which stops at its next gain', async () => {
  const fakes = fakeWorkers();
  const runner = new ValidationRunner({ createWorker: fakes.create });
  const log = recorder();
  const running = runner.start({ config, settings: SETTINGS }, log.callbacks);
  while (!log.progress.some((p) => p.done >= 1)) await flush();
  assert.equal(runner.abandon(), true);
  assert.equal((await running).status, 'superseded');
  await fakes.idle();
  assert.deepEqual(fakes.made[0].received.map((m) => m.type), ['validate', 'cancel']);
  assert.ok(!fakes.made[0].terminated);
  assertSameAsValidate(await runner.start({ config, settings: SETTINGS }));
  assert.equal(runner.workersCreated, 1);
});

test('a worker whose module traps is replaced and the validation run again; the result is unchanged', async () => {
  // Worker 0 gets a module instance of its own, which really traps (the request's test flag).
  const doomed = await instance();
  const fakes = fakeWorkers({ mod: (n) => (n === 0 ? doomed : api) });
  const runner = new ValidationRunner({ createWorker: fakes.create });
  const log = recorder();
  const outcome = await runner.start({ config, settings: SETTINGS, trap: true }, log.callbacks);
  assertSameAsValidate(outcome);
  assert.equal(outcome.restarts, 1);
  assert.equal(log.restarts.length, 1);
  assert.match(log.restarts[0].message, /memory access out of bounds/);
  assert.deepEqual([runner.workersCreated, fakes.made[0].terminated, fakes.made[1].terminated], [2, true, false]);
  assert.deepEqual(fakes.made.map((w) => w.received[0].trap), [true, false], 'the trap was asked of the first attempt only');
});

test('a second trap of the same validation fails it, as a trap of the worker', async () => {
  const trapping = { ...api, Lab: class { runFast() { throw new WebAssembly.RuntimeError('unreachable'); } } };
  const fakes = fakeWorkers({ mod: () => trapping });
  const runner = new ValidationRunner({ createWorker: fakes.create });
  const outcome = await runner.start({ config, settings: SETTINGS });
  assert.equal(outcome.status, 'failed');
  assert.deepEqual([outcome.error.trap, outcome.error.where], [true, 'worker']);
  assert.match(outcome.error.message, /crashed twice/);
  assert.deepEqual([runner.workersCreated, runner.hasWorker, fakes.made.every((w) => w.terminated)], [2, false, true]);
});

test('without workers the validation runs on the page\'s lab in slices between frames, with the same result', async () => {
  const lab = pageLab();
  let frames = 0;
  const frame = (f) => setImmediate(() => { frames += 1; f(); });
  const runner = new ValidationRunner({ createWorker: () => { throw new Error('no Worker here'); }, lab: () => lab, frame, sliceBudgetMs: 0 });
  const log = recorder();
  const outcome = await runner.start({ config, settings: SETTINGS }, log.callbacks);
  assertSameAsValidate(outcome);
  assert.equal(outcome.mode, 'main-thread');
  const total = outcome.transfer.runs.length;
  assert.equal(frames, total, 'one gain per slice with no budget to spare');
  assert.deepEqual(log.progress.map((p) => p.done), Array.from({ length: total + 1 }, (_, i) => i));
  // And it can be cancelled between slices: no gain is computed after that.
  frames = 0;
  const cancelled = recorder();
  const running = runner.start({ config, settings: SETTINGS }, cancelled.callbacks);
  while (cancelled.progress.length < 3) await flush();
  runner.cancel();
  assert.equal((await running).status, 'cancelled');
  const at = frames;
  for (let i = 0; i < 5; i++) await flush();
  assert.ok(frames <= at + 1, 'slices went on after cancel');
  assert.equal(cancelled.progress.length, 3);
});

test('workers that cannot load the module hand the validation to the page, and later ones go there at once', async () => {
  for (const ready of ['unavailable', 'error']) {
    const fakes = fakeWorkers({ ready });
    const lab = pageLab();
    const runner = new ValidationRunner({ createWorker: fakes.create, lab: () => lab, frame: setImmediate });
    const outcome = await runner.start({ config, settings: SETTINGS });
    assertSameAsValidate(outcome);
    assert.equal(outcome.mode, 'main-thread', ready);
    assert.equal((await runner.start({ config, settings: SETTINGS })).mode, 'main-thread');
    assert.equal(runner.workersCreated, 1, 'no second worker was tried');
  }
});
