// The studies test page (studies.html): loads the module through engine.js, makes StudyRunners
// over www/worker.js (and over a trapping test double) and exposes window.studiesTest for
// tests/e2e/studies.mjs and bench-studies.mjs. window.ddpp.renderCount becomes 1 once the module
// is ready, which is what lib.mjs's openPage waits for.

import { loadEngine, rawExportsOf } from '../../www/engine.js';
import { StudyRunner, createStudyWorker } from '../../www/studies.js';

const status = document.getElementById('status');
const bar = document.getElementById('progress');
const barText = document.getElementById('progress-text');

/** Every worker the runners created, and whether it was terminated. */
const created = [];

/** Wraps a worker factory so that the page knows which workers exist and which were terminated. */
function tracked(factory, runner) {
  return () => {
    const worker = factory();
    const entry = { runner, terminated: false };
    const terminate = worker.terminate.bind(worker);
    worker.terminate = () => {
      entry.terminated = true;
      terminate();
    };
    created.push(entry);
    return worker;
  };
}

/** A module worker running the trapping test double with `params` (see studies-trap-worker.js). */
function trapWorker(params) {
  const url = new URL('./studies-trap-worker.js', import.meta.url);
  url.search = new URLSearchParams(params).toString();
  return new Worker(url, { type: 'module' });
}

/** Factories by runner name: the real workers, a first worker that traps once, workers that always trap on seed 30, none. */
function factories() {
  let trapOnceMade = 0;
  return {
    default: createStudyWorker,
    trapOnce: () => (trapOnceMade++ === 0 ? trapWorker({ request: '1' }) : createStudyWorker()),
    trapAlways: () => trapWorker({ seed: '30' }),
    noWorkers: () => { throw new Error('workers are switched off on this runner'); },
  };
}

const api = await loadEngine();
const runners = {};
for (const [name, factory] of Object.entries(factories())) runners[name] = new StudyRunner(api, { createWorker: tracked(factory, name) });

/** The log of the last study on each runner. */
const logs = {};

/** Starts a study on a runner; its callbacks go to logs[runner] (and to the progress bar). */
function start(runnerName, kind, options) {
  const runner = runners[runnerName];
  const log = { progress: [], summaries: [], outcome: null, startedAt: performance.now(), endedAt: null };
  logs[runnerName] = log;
  const callbacks = {
    onProgress: (p) => {
      log.progress.push({ ...p, t: performance.now() - log.startedAt });
      bar.value = p.done / p.total;
      barText.textContent = `${p.done} / ${p.total} seeds`;
    },
    onSummary: (summary, info) => {
      log.summaries.push({ ...info, t: performance.now() - log.startedAt });
      log.last = summary;
    },
    onEnd: (outcome) => {
      log.endedAt = performance.now() - log.startedAt;
      log.outcome = outcome;
      status.textContent = `${outcome.kind} ${outcome.status}: ${outcome.seeds} seeds in ${outcome.elapsedMs.toFixed(0)} ms (${outcome.mode})`;
    },
  };
  const promise = kind === 'sweep' ? runner.runSweep(options, callbacks) : runner.runMonteCarlo(options, callbacks);
  log.promise = promise;
  return promise;
}

/** What a test reads of a log (no promises, no functions). */
function digest(log) {
  if (!log) return null;
  return { progress: log.progress, summaries: log.summaries, outcome: log.outcome, endedAt: log.endedAt };
}

/** The summary of one runSeeds call over seeds 0 … seeds−1 on the main thread (the reference of the chunked runs). */
function singleMonteCarlo(config, vary, seeds) {
  const record = api.runSeeds(config, vary, 0, seeds);
  const acc = new api.MonteCarlo(config, vary);
  acc.add(record, record.data);
  const s = acc.summary();
  acc.free();
  return s;
}

window.studiesTest = Object.freeze({
  defaults: () => api.defaults(),
  /** Runs a study to its end; resolves to its outcome. */
  run: (runnerName, kind, options) => start(runnerName, kind, options),
  /** Starts a study without waiting. */
  start: (runnerName, kind, options) => void start(runnerName, kind, options),
  /** Creates a runner's workers ahead of a study; resolves to how many loaded the module. */
  prepare: (runnerName) => runners[runnerName].prepare(),
  /** Cancels the study of a runner. */
  cancel: (runnerName) => runners[runnerName].cancel(),
  /** The last study's log on a runner. */
  log: (runnerName) => digest(logs[runnerName]),
  /** The runner's state and the workers it created. */
  state: (runnerName) => ({
    busy: runners[runnerName].busy,
    mode: runners[runnerName].mode,
    workerCount: runners[runnerName].workerCount,
    created: created.filter((w) => w.runner === runnerName).length,
    terminated: created.filter((w) => w.runner === runnerName && w.terminated).length,
  }),
  singleMonteCarlo,
  /**
   * The main thread's module memory in bytes (it only grows: its high-water mark) and the JS heap
   * in use (performance.memory, Chromium; null elsewhere), after a full garbage collection when
   * the browser exposes one (--js-flags=--expose-gc, as bench-studies.mjs launches it).
   */
  memory: () => {
    globalThis.gc?.();
    return { wasm: rawExportsOf(api)?.memory?.buffer?.byteLength ?? null, heap: performance.memory?.usedJSHeapSize ?? null, collected: typeof globalThis.gc === 'function' };
  },
  hardwareConcurrency: () => navigator.hardwareConcurrency,
});
status.textContent = 'Ready.';
window.ddpp = Object.freeze({ renderCount: 1 });
