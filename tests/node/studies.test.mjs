// The page side of the studies (www/studies.js) in node, with in-process fake workers that run
// protocol.js's handler on the real module: dynamic hand-out, merging in seed order, progress
// and partial summaries, cancellation, a trap replaced once and failing twice, and the
// main-thread fallback.   node --test tests/node/

import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { handleMessage, transferList } from '../../www/protocol.js';
import { StudyRunner, poolSize } from '../../www/studies.js';
import { installSchema } from '../../www/schema.js';

const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');
const api = await import(path.join(ROOT, 'pkg', 'ddpp.js'));
api.initSync({ module: fs.readFileSync(path.join(ROOT, 'pkg', 'ddpp_bg.wasm')) });
installSchema(api.schema());
const config = api.defaults();

/**
 * Callbacks scheduled through `later(schedule, f)` are counted until they have run; `idle()`
 * resolves once none is left to run, including any that a counted callback scheduled. What
 * could still happen after idle() has resolved is only what is scheduled later.
 */
function pending() {
  let count = 0;
  let waiting = [];
  const check = () => {
    if (count > 0) return;
    for (const resolve of waiting) resolve();
    waiting = [];
  };
  return {
    later(schedule, f) {
      count += 1;
      schedule(() => {
        try {
          f();
        } finally {
          count -= 1;
          check();
        }
      });
    },
    idle: () => new Promise((resolve) => {
      waiting.push(resolve);
      check();
    }),
  };
}

/**
 * A factory of fake workers: each answers with protocol.js's handler on `api` after `delay(n,
 * w)` ms (n: its request count, w: the worker's number), its replies structured-cloned with their transfer lists as
 * postMessage does. `wrap(api, workerNumber, requestNumber)` may replace the api for one request.
 * `gate(n, w)` may return a promise that a request waits for before its delay starts (a request
 * held until the test lets it go). `idle()` resolves once every reply and event the fakes
 * scheduled has been delivered, or dropped because its worker was terminated.
 */
function fakeWorkers({ delay = () => 0, wrap = (a) => a, ready = true, gate = () => null } = {}) {
  const made = [];
  const replied = []; // chunk numbers in the order the replies were sent
  const scheduled = pending();
  const create = () => {
    const number = made.length;
    const listeners = { message: [], error: [], messageerror: [] };
    let requests = 0;
    const emit = (type, event) => scheduled.later((f) => setTimeout(f, 0), () => {
      if (!worker.terminated) for (const f of listeners[type]) f(event);
    });
    const answer = (n, copy) => scheduled.later((f) => setTimeout(f, delay(n, number)), () => {
      if (worker.terminated) return;
      handleMessage(wrap(api, number, n), copy, (reply, transfer) => {
        replied.push(reply.chunk);
        emit('message', { data: structuredClone(reply, { transfer }) });
      });
    });
    const worker = {
      terminated: false,
      requests: 0,
      addEventListener(type, f) { listeners[type].push(f); },
      postMessage(message) {
        const copy = structuredClone(message);
        const n = requests++;
        worker.requests = requests;
        const held = gate(n, number);
        if (held) held.then(() => answer(n, copy));
        else answer(n, copy);
      },
      terminate() { worker.terminated = true; },
    };
    if (ready === true) emit('message', { data: { type: 'ready' } });
    else if (ready === 'unavailable') emit('message', { data: { type: 'unavailable', message: 'no module here' } });
    else if (ready === 'error') emit('error', { message: 'SyntaxError: Cannot use import statement outside a module', preventDefault() {} });
    made.push(worker);
    return worker;
  };
  return { create, made, replied, idle: scheduled.idle };
}

/** Schedules main-thread slices on the next macrotask (node has no animation frames). */
const frame = (f) => setImmediate(f);

/** A `frame` for the runner whose `idle()` resolves once no slice it was given is left to run. */
function countedFrame() {
  const slices = pending();
  return { frame: (f) => slices.later(setImmediate, f), idle: slices.idle };
}

/** Collects every callback of a study. */
function recorder() {
  const log = { progress: [], summaries: [], ends: [] };
  log.callbacks = {
    onProgress: (p) => log.progress.push(p),
    onSummary: (s, info) => log.summaries.push({ s, info }),
    onEnd: (o) => log.ends.push(o),
  };
  return log;
}

/** The summary of one runSeeds call over every seed. */
function singleMonteCarlo(vary, seeds) {
  const record = api.runSeeds(config, vary, 0, seeds);
  const acc = new api.MonteCarlo(config, vary);
  acc.add(record, record.data);
  const s = acc.summary();
  acc.free();
  return s;
}

/** The summary of one sweepChunk call over every seed. */
function singleSweep(axis, values, seeds) {
  const records = api.sweepChunk(config, axis, values, 0, seeds);
  const acc = new api.Sweep(config, axis, values);
  records.forEach((r, i) => acc.add(i, r, r.data));
  const s = acc.summary();
  acc.free();
  return s;
}

/** Asserts the progress reports only grow and end at the total. */
function assertProgress(log, total) {
  const done = log.progress.map((p) => p.done);
  assert.equal(done[0], 0);
  for (let i = 1; i < done.length; i++) assert.ok(done[i] >= done[i - 1], `progress went back: ${done}`);
  assert.equal(done.at(-1), total);
  assert.ok(log.progress.every((p) => p.total === total && p.merged <= p.done));
}

test('poolSize follows the cores, 1 … 8', () => {
  assert.deepEqual([undefined, 0, 1, 2, 8, 64, 2.5, '4'].map((n) => poolSize(n)), [1, 1, 1, 2, 8, 8, 1, 1]);
});

test('a Monte Carlo study on 3 workers with uneven delays gives exactly the single call\'s summary', async () => {
  // Worker 0 is slow: later chunks come back before earlier ones.
  const fakes = fakeWorkers({ delay: (n, w) => (w === 0 ? 25 : (n * 7) % 5) });
  const runner = new StudyRunner(api, { workers: 3, createWorker: fakes.create, summaryIntervalMs: 0, frame });
  const log = recorder();
  const outcome = await runner.runMonteCarlo({ config, seeds: 60, vary: 'noise' }, log.callbacks);
  assert.equal(outcome.status, 'done', outcome.error?.message);
  assert.equal(outcome.mode, 'workers');
  assert.deepEqual(outcome.summary, singleMonteCarlo('noise', 60));
  assert.equal(outcome.seeds, 60);
  assertProgress(log, 60);
  assert.equal(fakes.made.length, 3);
  assert.ok(fakes.made.every((w) => w.requests >= 2), 'every worker asked for more chunks');
  assert.ok(fakes.replied.some((c, i) => i > 0 && c < fakes.replied[i - 1]), `the chunks came back in order (${fakes.replied}): the test shows nothing`);
  const partial = log.summaries.filter((x) => !x.info.final);
  assert.ok(partial.length >= 2, 'partial summaries arrived');
  assert.ok(partial.every((x, i) => i === 0 || x.s.seeds >= partial[i - 1].s.seeds));
  assert.deepEqual(log.summaries.filter((x) => x.info.final).length, 1);
  assert.equal(log.summaries.at(-1).info.final, true);
  assert.deepEqual(log.ends, [outcome]);
  // The pool stays for the next study.
  assert.equal(runner.workerCount, 3);
  const again = await runner.runMonteCarlo({ config, seeds: 6, vary: 'both' });
  assert.equal(again.status, 'done');
  assert.deepEqual(again.summary, singleMonteCarlo('both', 6));
  assert.equal(fakes.made.length, 3, 'no new workers for the second study');
});

test('a sweep on 2 workers gives the single call\'s summary and best value', async () => {
  const values = [1, 2, 3, 4, 5, 6, 7, 8];
  const fakes = fakeWorkers({ delay: (n) => (n % 2) * 3 });
  const runner = new StudyRunner(api, { workers: 2, createWorker: fakes.create, frame });
  const log = recorder();
  const outcome = await runner.runSweep({ config, axis: 'prefilterOrder', values, seeds: 10 }, log.callbacks);
  assert.equal(outcome.status, 'done', outcome.error?.message);
  const whole = singleSweep('prefilterOrder', values, 10);
  assert.deepEqual(outcome.summary, whole);
  assert.equal(outcome.summary.best, whole.best);
  assertProgress(log, 10);
});

test('partial summaries are throttled to the interval', async () => {
  const fakes = fakeWorkers({ delay: () => 1 });
  // The runner's own clock, read at the start and at the end of each summary (the last two
  // readings when it reports one): the interval runs from the end of one summary to the start
  // of the next. Stamps taken in the callback would also count any pause of a loaded machine
  // between the runner's reading and the callback, and could come out shorter than that.
  const readings = [];
  const now = () => {
    const t = performance.now();
    readings.push(t);
    return t;
  };
  const runner = new StudyRunner(api, { workers: 2, createWorker: fakes.create, summaryIntervalMs: 60, frame, now });
  const log = recorder();
  const spans = [];
  log.callbacks.onSummary = (s, info) => spans.push({ start: readings.at(-2), end: readings.at(-1), final: info.final });
  const outcome = await runner.runMonteCarlo({ config, seeds: 200, vary: 'noise' }, log.callbacks);
  assert.equal(outcome.status, 'done');
  const partial = spans.filter((x) => !x.final);
  // 59: node's timers count whole milliseconds.
  for (let i = 1; i < partial.length; i++) assert.ok(partial[i].start - partial[i - 1].end >= 59, `summaries ${partial[i].start - partial[i - 1].end} ms apart`);
  assert.equal(spans.filter((x) => x.final).length, 1);
});

test('cancel stops the study at once: no more progress, workers terminated', async () => {
  const fakes = fakeWorkers({ delay: () => 5 });
  const runner = new StudyRunner(api, { workers: 2, createWorker: fakes.create, frame });
  const log = recorder();
  let cancelled = false;
  log.callbacks.onProgress = (p) => {
    log.progress.push(p);
    if (p.done >= 20 && !cancelled) {
      cancelled = true;
      assert.equal(runner.cancel(), true);
    }
  };
  const outcome = await runner.runMonteCarlo({ config, seeds: 400, vary: 'noise' }, log.callbacks);
  assert.equal(outcome.status, 'cancelled');
  assert.ok(outcome.done < 400);
  const count = log.progress.length;
  await fakes.idle(); // every reply the fakes had scheduled has been delivered or dropped
  assert.equal(log.progress.length, count, 'no progress after cancel');
  assert.ok(fakes.made.every((w) => w.terminated));
  assert.equal(runner.workerCount, 0);
  assert.equal(runner.busy, false);
  assert.equal(runner.cancel(), false);
  // The next study creates fresh workers.
  const next = await runner.runMonteCarlo({ config, seeds: 5 });
  assert.equal(next.status, 'done');
  assert.ok(fakes.made.length > 2);
  assert.ok(fakes.made.slice(2).every((w) => !w.terminated));
});

test('starting a study cancels the running one', async () => {
  const fakes = fakeWorkers({ delay: () => 5 });
  const runner = new StudyRunner(api, { workers: 2, createWorker: fakes.create, frame });
  const first = runner.runMonteCarlo({ config, seeds: 300 });
  const second = runner.runMonteCarlo({ config, seeds: 4 });
  assert.equal((await first).status, 'cancelled');
  const s = await second;
  assert.equal(s.status, 'done');
  assert.deepEqual(s.summary, singleMonteCarlo('noise', 4));
});

test('a worker whose module traps is replaced and its chunk re-run: the numbers are unchanged', async () => {
  const trapOnce = (a, worker, request) => (worker === 0 && request === 1 ? { runSeeds() { throw new WebAssembly.RuntimeError('unreachable'); } } : a);
  const fakes = fakeWorkers({ wrap: trapOnce });
  const runner = new StudyRunner(api, { workers: 2, createWorker: fakes.create, frame });
  const outcome = await runner.runMonteCarlo({ config, seeds: 40, vary: 'noise' });
  assert.equal(outcome.status, 'done', outcome.error?.message);
  assert.equal(outcome.restarts, 1);
  assert.equal(fakes.made.length, 3);
  assert.equal(fakes.made[0].terminated, true);
  assert.deepEqual(outcome.summary, singleMonteCarlo('noise', 40));
});

test('a second trap on the same chunk fails the study with a message', async () => {
  let trapped = 0;
  const alwaysOnChunk3 = (a) => ({
    runSeeds(c, vary, from, to) {
      if (from <= 30 && to > 30) {
        trapped += 1;
        throw new WebAssembly.RuntimeError('unreachable');
      }
      return a.runSeeds(c, vary, from, to);
    },
  });
  const fakes = fakeWorkers({ wrap: alwaysOnChunk3 });
  const runner = new StudyRunner(api, { workers: 2, createWorker: fakes.create, frame });
  const log = recorder();
  const outcome = await runner.runMonteCarlo({ config, seeds: 60, vary: 'noise' }, log.callbacks);
  assert.equal(outcome.status, 'failed');
  assert.equal(outcome.error.trap, true);
  assert.match(outcome.error.message, /crashed twice on seeds \d+–\d+/);
  assert.equal(trapped, 2);
  assert.equal(runner.workerCount, 0);
  assert.ok(fakes.made.every((w) => w.terminated));
});

test('a setting the module refuses fails the study with its message', async () => {
  const fakes = fakeWorkers();
  const runner = new StudyRunner(api, { workers: 2, createWorker: fakes.create, frame });
  const bad = await runner.runSweep({ config, axis: 'prefilterOrder', values: [1, 100000], seeds: 4 });
  assert.equal(bad.status, 'failed');
  assert.equal(bad.error.trap, false);
  assert.match(bad.error.message, /prefilter/);
  const badConfig = await runner.runMonteCarlo({ config: { ...config, experiment: { ...config.experiment, noiseScale: -1 } } });
  assert.equal(badConfig.status, 'failed');
  assert.match(badConfig.error.message, /experiment\.noiseScale/);
  const badSeeds = await runner.runMonteCarlo({ config, seeds: 10001 });
  assert.match(badSeeds.error.message, /seeds must be a whole number from 1 to 10000/);
});

test('without workers the study runs on the main thread in slices, with the same numbers', async () => {
  const runner = new StudyRunner(api, { workers: 2, createWorker: () => { throw new Error('no Worker here'); }, frame, sliceBudgetMs: 4 });
  const log = recorder();
  const outcome = await runner.runMonteCarlo({ config, seeds: 30, vary: 'both' }, log.callbacks);
  assert.equal(outcome.status, 'done', outcome.error?.message);
  assert.equal(outcome.mode, 'main-thread');
  assert.deepEqual(outcome.summary, singleMonteCarlo('both', 30));
  assertProgress(log, 30);
  assert.ok(log.progress.length > 4, 'progress in slices');
  const values = [1, 3, 6];
  const sweep = await runner.runSweep({ config, axis: 'prefilterOrder', values, seeds: 5 });
  assert.deepEqual(sweep.summary, singleSweep('prefilterOrder', values, 5));
  const noise = api.noiseValues(0.5, 2, 4);
  const sweepNoise = await runner.runSweep({ config, axis: 'noiseScale', values: noise, seeds: 3 });
  assert.deepEqual(sweepNoise.summary, singleSweep('noiseScale', Array.from(noise), 3));
});

test('the main-thread fallback can be cancelled', async () => {
  const slices = countedFrame();
  const runner = new StudyRunner(api, { workers: 1, createWorker: () => { throw new Error('no Worker here'); }, frame: slices.frame, sliceBudgetMs: 2 });
  const log = recorder();
  log.callbacks.onProgress = (p) => {
    log.progress.push(p);
    if (p.done >= 3) runner.cancel();
  };
  const outcome = await runner.runMonteCarlo({ config, seeds: 200, vary: 'both' }, log.callbacks);
  assert.equal(outcome.status, 'cancelled');
  const count = log.progress.length;
  await slices.idle(); // every slice the runner had scheduled has run
  assert.equal(log.progress.length, count);
});

test('workers that cannot load the module hand the study to the main thread', async () => {
  for (const ready of ['unavailable', 'error']) {
    const fakes = fakeWorkers({ ready, delay: () => 50 });
    const runner = new StudyRunner(api, { workers: 2, createWorker: fakes.create, frame });
    const outcome = await runner.runMonteCarlo({ config, seeds: 12 });
    assert.equal(outcome.status, 'done', outcome.error?.message);
    assert.equal(outcome.mode, 'main-thread', ready);
    assert.deepEqual(outcome.summary, singleMonteCarlo('noise', 12));
    assert.ok(fakes.made.every((w) => w.terminated));
    // The runner remembers: the next study does not try workers again.
    const before = fakes.made.length;
    assert.equal((await runner.runMonteCarlo({ config, seeds: 2 })).mode, 'main-thread');
    assert.equal(fakes.made.length, before);
  }
});

test('prepare() creates the pool ahead of a study, which then uses it', async () => {
  const fakes = fakeWorkers();
  const runner = new StudyRunner(api, { workers: 3, createWorker: fakes.create, frame });
  assert.equal(await runner.prepare(), 3);
  assert.equal(runner.workerCount, 3);
  const outcome = await runner.runMonteCarlo({ config, seeds: 30 });
  assert.equal(outcome.mode, 'workers');
  assert.equal(fakes.made.length, 3);
  assert.equal(await runner.prepare(), 3, 'a second prepare() creates nothing');
  assert.equal(fakes.made.length, 3);
  for (const ready of ['unavailable', 'error']) {
    const broken = fakeWorkers({ ready });
    const r = new StudyRunner(api, { workers: 2, createWorker: broken.create, frame });
    assert.equal(await r.prepare(), 0);
    assert.equal(r.workerCount, 0);
    assert.equal((await r.runMonteCarlo({ config, seeds: 3 })).mode, 'main-thread', ready);
    assert.equal(broken.made.length, 2);
  }
});

test('transferList is what the fake workers move', () => {
  const r = api.runSeeds(config, 'noise', 0, 1);
  assert.deepEqual(transferList([r]), [r.data.buffer]);
});

test('keepAccumulator hands the accumulator of a finished or cancelled study to the caller, unfreed', async () => {
  const fakes = fakeWorkers();
  const runner = new StudyRunner(api, { workers: 2, createWorker: fakes.create, frame, chunkSeeds: 5 });
  let seen = null;
  const done = await runner.runMonteCarlo({ config, seeds: 12, vary: 'noise' }, {
    keepAccumulator: true,
    onSummary: (_, info) => { seen = info.accumulator; },
  });
  assert.equal(done.status, 'done');
  assert.ok(done.accumulator, 'the outcome carries the accumulator');
  assert.equal(done.accumulator, seen, 'the one the summaries came from');
  // still alive: it summarises the same 12 seeds again
  assert.equal(done.accumulator.summary().seeds, 12);
  done.accumulator.free();
  // without the option the runner frees it and hands out nothing
  const plain = await runner.runMonteCarlo({ config, seeds: 4, vary: 'noise' });
  assert.equal(plain.accumulator, null);
  // a sweep cancelled after its first summary keeps what it has (the worker holds every later
  // request until the end of the test, so the cancel comes first however slow the machine)
  let release;
  const held = new Promise((resolve) => { release = resolve; });
  const slow = fakeWorkers({ gate: (n) => (n === 0 ? null : held) });
  const r2 = new StudyRunner(api, { workers: 1, createWorker: slow.create, frame, chunkSeeds: 2, summaryIntervalMs: 0 });
  let summaries = 0;
  const pending = r2.runSweep({ config, axis: 'prefilterOrder', values: [2, 6], seeds: 8 }, {
    keepAccumulator: true,
    onSummary: () => {
      summaries += 1;
      if (summaries === 1) setTimeout(() => r2.cancel(), 0);
    },
  });
  const cancelled = await pending;
  assert.equal(cancelled.status, 'cancelled');
  assert.ok(cancelled.accumulator && cancelled.seeds > 0 && cancelled.seeds < 8, `kept ${cancelled.seeds} seeds`);
  assert.equal(cancelled.summary.seeds, cancelled.seeds, 'the outcome summarises every seed the kept accumulator holds');
  assert.equal(cancelled.accumulator.summary().points.length, 2);
  cancelled.accumulator.free();
  release(); // the held requests go to a terminated worker, which drops them
  await slow.idle();
});

test('a chunk that traps twice in workers is reported as a worker trap, not the page\'s', async () => {
  const wrap = (a) => ({
    runSeeds(c, vary, from, to) {
      if (from === 0) throw new WebAssembly.RuntimeError('unreachable');
      return a.runSeeds(c, vary, from, to);
    },
  });
  const fakes = fakeWorkers({ wrap });
  const runner = new StudyRunner(api, { workers: 2, createWorker: fakes.create, frame, chunkSeeds: 5 });
  const outcome = await runner.runMonteCarlo({ config, seeds: 10, vary: 'noise' }, { keepAccumulator: true });
  assert.equal(outcome.status, 'failed');
  assert.equal(outcome.error.trap, true);
  assert.equal(outcome.error.where, 'worker');
});

test('a cancelled study\'s outcome counts the seeds merged after its last throttled summary', async () => {
  const fakes = fakeWorkers();
  // one summary at the first merge, then none for a minute: later chunks are merged unsummarised
  const runner = new StudyRunner(api, { workers: 1, createWorker: fakes.create, frame, chunkSeeds: 2, summaryIntervalMs: 60000 });
  let summaries = 0;
  const pending = runner.runMonteCarlo({ config, seeds: 40, vary: 'noise' }, {
    keepAccumulator: true,
    onSummary: () => { summaries += 1; },
    onProgress: ({ merged }) => { if (merged >= 8) runner.cancel(); },
  });
  const outcome = await pending;
  assert.equal(outcome.status, 'cancelled');
  assert.equal(summaries, 1, 'only the first merge was summarised while running');
  assert.ok(outcome.seeds >= 8, `${outcome.seeds} seeds merged`);
  assert.equal(outcome.summary.seeds, outcome.seeds, 'the outcome\'s summary is of every merged seed');
  assert.equal(outcome.accumulator.summary().seeds, outcome.seeds);
  outcome.accumulator.free();
});
