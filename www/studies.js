// Studies over many seeds on the page: a Monte Carlo study or a sweep, split into chunks of
// seeds (protocol.js) that a pool of Web Workers (worker.js) computes, each with its own
// instance of the module. The main thread only merges the records, in seed order, into a
// MonteCarlo or Sweep accumulator of its own module instance and summarises them (the CLI's
// code, so the same seeds give the same numbers), at most every SUMMARY_INTERVAL_MS while the
// study runs and once at the end.
//
//   const runner = new StudyRunner(api);          // api: the study exports (engine.js loadEngine)
//   const outcome = await runner.runMonteCarlo({config, seeds: 200, vary: 'noise'}, {
//     onProgress: ({done, total, merged}) => …,    // after every chunk (or slice)
//     onSummary: (summary, {seeds, done, total, final}) => …,
//     onEnd: (outcome) => …,                       // also on cancel and failure
//   });
//   runner.cancel();                              // at any moment
//
// Workers are created lazily (one per core, 1 … 8) and reused between studies; a cancelled or
// failed study terminates them and the next one starts fresh ones. A worker whose module traps
// is replaced and its chunk re-run once; a second trap on that chunk fails the study. Without
// workers (no Worker, creation throws, or the worker cannot load its module) the chunks run on
// the main thread in slices of a few milliseconds between animation frames.

import { normalizeStudy, chunkSize, planChunks, chunkMessage, readReply, InOrder } from './protocol.js';
import { isTrap } from './engine.js';
import { messageOf, errorData, notifier } from './wire.js';

/** Most milliseconds between two partial summaries. */
export const SUMMARY_INTERVAL_MS = 150;
/**
 * Partial summaries wait at least this many times as long as the last one took, so that they take
 * at most a tenth of the main thread: a summary of 10 000 seeds takes 50–200 ms (the quantiles of
 * every seed, the clouds crossing to JavaScript), and on two cores the main thread's time is taken
 * from the workers (at 4, a fifth, a 10 000-seed Monte Carlo spent 20 % of its time summarising).
 */
const SUMMARY_COST_FACTOR = 9;
/** Most workers in the pool. */
export const MAX_WORKERS = 8;
/** Milliseconds of main-thread work per animation frame when there are no workers. */
export const SLICE_BUDGET_MS = 8;
/** Most seeds in one main-thread slice. */
const MAX_SLICE_SEEDS = 25;

/** The pool size for `concurrency` logical cores (navigator.hardwareConcurrency): 1 … MAX_WORKERS. */
export function poolSize(concurrency = globalThis.navigator?.hardwareConcurrency) {
  const n = Number.isSafeInteger(concurrency) ? concurrency : 1;
  return Math.min(MAX_WORKERS, Math.max(1, n));
}

/** A module worker running www/worker.js; throws when the browser has none. */
export function createStudyWorker() {
  if (typeof Worker !== 'function') throw new Error('this browser has no Web Workers');
  return new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
}

/** The next animation frame, or a zero timeout where there is none. */
function defaultFrame(callback) {
  if (typeof requestAnimationFrame === 'function') requestAnimationFrame(() => callback());
  else setTimeout(callback, 0);
}

/** Calls a user callback; an exception in it is logged, not allowed to stop the runner. */
const notify = notifier('a study callback');

/** "seeds 20–39" for a chunk. */
function seedText(chunk) {
  return chunk.to - chunk.from === 1 ? `seed ${chunk.from}` : `seeds ${chunk.from}–${chunk.to - 1}`;
}

/** Runs studies on a pool of workers; one study at a time (starting one cancels the running one). */
export class StudyRunner {
  /**
   * `api`: the main thread's study exports ({MonteCarlo, Sweep, runSeeds, sweepChunk, …}, see
   * engine.js loadEngine). `options`: {workers (pool size, default poolSize()), createWorker (a
   * function returning a Worker-like object, default createStudyWorker), chunkSeeds (seeds per
   * chunk, default protocol.chunkSize), summaryIntervalMs,
   * sliceBudgetMs, frame (schedules a callback after the next animation frame), now (ms)}.
   */
  constructor(api, options = {}) {
    this.api = api;
    this.size = poolSize(options.workers ?? undefined);
    this.createWorker = options.createWorker ?? createStudyWorker;
    this.summaryIntervalMs = options.summaryIntervalMs ?? SUMMARY_INTERVAL_MS;
    this.sliceBudgetMs = options.sliceBudgetMs ?? SLICE_BUDGET_MS;
    this.frame = options.frame ?? defaultFrame;
    this.chunkSeeds = options.chunkSeeds ?? null;
    this.now = options.now ?? (() => performance.now());
    this.pool = [];
    this.current = null;
    this.nextId = 1;
    this.workersWork = false; // a worker of this runner has loaded its module
    this.workersBroken = false; // workers cannot be created or cannot load the module here
    this.created = 0;
  }

  /** Replaces the main thread's module API (after the page loaded a fresh instance). */
  setApi(api) {
    this.api = api;
  }

  /** True while a study runs. */
  get busy() {
    return this.current !== null;
  }

  /** 'workers' or 'main-thread' for the running study, null when idle. */
  get mode() {
    return this.current?.mode ?? null;
  }

  /** How many workers are alive. */
  get workerCount() {
    return this.pool.length;
  }

  /** How many workers this runner has created so far. */
  get workersCreated() {
    return this.created;
  }

  /** Runs a Monte Carlo study ({config, seeds = 200, vary = 'noise'}); resolves to its outcome (never rejects). */
  runMonteCarlo(options, callbacks = {}) {
    return this.start('montecarlo', options, callbacks);
  }

  /** Runs a sweep ({config, axis, values, seeds = 100}); resolves to its outcome (never rejects). */
  runSweep(options, callbacks = {}) {
    return this.start('sweep', options, callbacks);
  }

  /** Stops the running study at once: its workers are terminated, no callback but onEnd follows. Returns whether one was running. */
  cancel() {
    const run = this.current;
    if (!run) return false;
    this.end(run, 'cancelled', null);
    return true;
  }

  /** Creates the pool ahead of a study (so that its workers load the module meanwhile); resolves to how many loaded it. */
  prepare() {
    if (!this.workersBroken) {
      while (this.pool.length < this.size) {
        if (!this.addWorker()) break;
      }
    }
    if (this.current) for (const slot of this.pool) this.dispatch(this.current, slot);
    return Promise.all(this.pool.map((slot) => slot.settled)).then((loaded) => loaded.filter(Boolean).length);
  }

  /** Cancels any study and terminates every worker. */
  dispose() {
    this.cancel();
    this.terminateAll();
  }

  /** Checks the options, plans the chunks and starts the study. */
  start(kind, options, callbacks) {
    this.cancel();
    return new Promise((resolve) => {
      const run = this.newRun(kind, callbacks, resolve);
      this.current = run;
      try {
        run.study = normalizeStudy(kind, options);
        run.total = run.study.seeds;
        run.acc = this.accumulator(run.study);
      } catch (e) {
        this.end(run, 'failed', { message: messageOf(e), trap: isTrap(e), ...errorData(e) });
        return;
      }
      const workers = this.workersBroken ? 1 : this.size;
      run.queue = planChunks(run.total, this.chunkSeeds ?? chunkSize(run.study, workers));
      notify(run.callbacks.onProgress, { done: 0, total: run.total, merged: 0 });
      if (this.workersBroken || !this.fillPool(run)) this.runOnMainThread(run);
      else for (const slot of this.pool) this.dispatch(run, slot);
    });
  }

  /** The state of one study. */
  newRun(kind, callbacks, resolve) {
    return {
      id: this.nextId++, kind, callbacks: callbacks ?? {}, resolve, startedAt: this.now(), study: null,
      finished: false, mode: 'workers', total: 0, done: 0, merged: 0, restarts: 0, attempts: new Map(), // chunk index → traps
      queue: [], inOrder: new InOrder(), acc: null, summary: null, timer: 0, lastSummaryAt: -Infinity, summaryMs: 0,
    };
  }

  /** The main thread's accumulator for a checked study (its constructor checks the configuration). */
  accumulator(study) {
    const api = this.api;
    if (study.kind === 'montecarlo') return new api.MonteCarlo(study.config, study.vary);
    if (typeof api.validateConfig === 'function') api.validateConfig(study.config);
    return new api.Sweep(study.config, study.axis, study.values);
  }

  /** Creates workers up to what the study can use; false when not even one could be created. */
  fillPool(run) {
    const need = Math.min(this.size, run.queue.length);
    while (this.pool.length < need) {
      if (!this.addWorker()) break;
    }
    return this.pool.length > 0;
  }

  /** Creates one worker and adds it to the pool; null if creation throws (and workers are marked broken when none exists). */
  addWorker() {
    let worker;
    try {
      worker = this.createWorker();
    } catch (e) {
      if (this.pool.length === 0 && !this.workersWork) this.workersBroken = true;
      console.warn('ddpp: cannot create a study worker', e);
      return null;
    }
    this.created += 1;
    const slot = { worker, chunk: null, ready: false, dead: false, settle: null, settled: null };
    slot.settled = new Promise((resolve) => { slot.settle = resolve; }); // true once loaded, false if it cannot be
    worker.addEventListener('message', (event) => this.onReply(slot, event.data));
    worker.addEventListener('error', (event) => this.onWorkerError(slot, event));
    worker.addEventListener('messageerror', (event) => this.onWorkerError(slot, event));
    this.pool.push(slot);
    return slot;
  }

  /** Terminates one worker and removes it from the pool. */
  terminate(slot) {
    slot.settle(slot.ready);
    slot.dead = true;
    slot.chunk = null;
    try {
      slot.worker.terminate();
    } catch {
      // Already gone.
    }
    this.pool = this.pool.filter((s) => s !== slot);
  }

  /** Terminates every worker. */
  terminateAll() {
    for (const slot of [...this.pool]) this.terminate(slot);
  }

  /** Gives an idle worker the next chunk, if any. */
  dispatch(run, slot) {
    if (run.finished || slot.dead || slot.chunk || run.mode !== 'workers') return;
    const chunk = run.queue.shift();
    if (!chunk) return;
    slot.chunk = chunk;
    try {
      slot.worker.postMessage(chunkMessage(run.id, run.study, chunk));
    } catch (e) {
      this.fail(run, `a chunk could not be sent to a worker: ${messageOf(e)}`, false);
    }
  }

  /** Handles a worker's reply. */
  onReply(slot, data) {
    const run = this.current;
    if (slot.dead) return;
    const reply = readReply(data);
    if (reply?.type === 'ready') {
      slot.ready = true;
      this.workersWork = true;
      slot.settle(true);
      return;
    }
    if (!run || run.finished) return this.onIdleFailure(slot, reply?.type === 'unavailable');
    if (reply === null) return this.fail(run, 'internal error (please report): a worker sent a malformed reply', false);
    if (reply.type === 'unavailable') return this.onUnavailable(run, slot, reply.message);
    const chunk = slot.chunk;
    if (reply.study !== null && reply.study !== run.id) return; // from a study that is over
    if (!chunk || (reply.chunk !== null && reply.chunk !== chunk.index)) return this.fail(run, 'internal error (please report): a worker answered a chunk it was not given', false);
    slot.chunk = null;
    if (reply.type === 'result') {
      if (reply.records.length !== (run.kind === 'sweep' ? run.study.values.length : 1)) return this.fail(run, 'internal error (please report): a worker sent the wrong number of records', false);
      this.accept(run, chunk, [{ offset: 0, records: reply.records }], true);
      this.dispatch(run, slot);
    } else if (reply.reason === 'trap') {
      this.restart(run, slot, chunk, reply.message);
    } else if (reply.reason === 'unavailable') {
      slot.chunk = chunk;
      this.onUnavailable(run, slot, reply.message);
    } else {
      this.fail(run, reply.reason === 'malformed' ? `internal error (please report): ${reply.message}` : reply.message, false, 'page', reply.reason === 'failed' ? errorData(reply) : {});
    }
  }

  /** Handles a worker's error event (its script failed, or a message could not be read). */
  onWorkerError(slot, event) {
    event?.preventDefault?.();
    const run = this.current;
    if (slot.dead) return;
    const message = event?.message || 'the worker failed';
    if (!run || run.finished) return this.onIdleFailure(slot, true);
    if (!slot.ready && !this.workersWork) return this.onUnavailable(run, slot, message);
    this.restart(run, slot, slot.chunk, message);
  }

  /** Something went wrong with a worker between studies: it is terminated (and workers marked broken if none ever loaded the module). */
  onIdleFailure(slot, failed) {
    if (!failed) return;
    if (!slot.ready && !this.workersWork) this.workersBroken = true;
    this.terminate(slot);
  }

  /** A worker cannot load the module: before any worker ever could, the study moves to the main thread; later, it counts as a crash. */
  onUnavailable(run, slot, message) {
    if (this.workersWork) return this.restart(run, slot, slot.chunk, message);
    this.workersBroken = true;
    this.moveToMainThread(run, message);
  }

  /** Moves the study's remaining chunks (the workers' too) to the main thread and terminates the workers. */
  moveToMainThread(run, message) {
    console.warn(`ddpp: study workers are unavailable (${message}); computing on the main thread`);
    const pending = this.pool.map((s) => s.chunk).filter(Boolean);
    this.terminateAll();
    run.queue = [...pending, ...run.queue].sort((a, b) => a.index - b.index);
    this.runOnMainThread(run);
  }

  /** Replaces a worker whose module trapped (or that died) and re-runs its chunk once; a second failure of that chunk fails the study. */
  restart(run, slot, chunk, message) {
    this.terminate(slot);
    if (chunk) {
      const attempts = (run.attempts.get(chunk.index) ?? 0) + 1;
      run.attempts.set(chunk.index, attempts);
      if (attempts > 1) {
        this.fail(run, `The computation engine crashed twice on ${seedText(chunk)} (an internal error: please report it: ${message}); the study was stopped.`, true, 'worker');
        return;
      }
      run.queue.unshift(chunk);
      run.restarts += 1;
      console.warn(`ddpp: a study worker crashed on ${seedText(chunk)} (${message}); replacing it and running the chunk again`);
    }
    const fresh = this.addWorker();
    if (fresh) this.dispatch(run, fresh);
    else if (this.pool.length === 0) this.moveToMainThread(run, 'no worker could be created');
  }

  /** Takes a computed chunk (as pieces {offset, records}): counts it, and merges whatever is now in seed order. */
  accept(run, chunk, pieces, countDone) {
    if (countDone) {
      run.done += chunk.to - chunk.from;
      notify(run.callbacks.onProgress, { done: run.done, total: run.total, merged: run.merged });
      if (run.finished) return; // the callback cancelled the study
    }
    try {
      for (const ready of run.inOrder.push(chunk.index, { chunk, pieces })) this.merge(run, ready);
    } catch (e) {
      this.fail(run, `the results could not be merged: ${messageOf(e)}`, isTrap(e));
      return;
    }
    if (run.merged === run.total) this.finish(run);
    else this.scheduleSummary(run);
  }

  /** Adds one chunk's records to the accumulator. */
  merge(run, { chunk, pieces }) {
    for (const { offset, records } of pieces) {
      records.forEach((record, k) => {
        if (run.kind === 'sweep') run.acc.add(offset + k, record, record.data);
        else run.acc.add(record, record.data);
      });
    }
    run.merged += chunk.to - chunk.from;
  }

  /** Summarises now if the last summary is old enough, else once the interval has passed (longer when summaries are slow, so that they take at most a tenth of the main thread); not again while no seed was merged since the last one (a chunk that waits for an earlier one adds none). */
  scheduleSummary(run) {
    if (run.merged === 0 || run.timer || run.merged === run.summary?.seeds) return;
    const interval = Math.max(this.summaryIntervalMs, SUMMARY_COST_FACTOR * run.summaryMs);
    const wait = run.lastSummaryAt + interval - this.now();
    if (wait <= 0) this.summarise(run, false);
    else run.timer = setTimeout(() => {
      run.timer = 0;
      if (!run.finished) this.summarise(run, false);
    }, wait);
  }

  /** Summarises the merged seeds and reports them; false (and the study failed) when that throws. */
  summarise(run, final) {
    const t0 = this.now();
    try {
      run.summary = run.acc.summary();
    } catch (e) {
      this.fail(run, `the results could not be summarised: ${messageOf(e)}`, isTrap(e));
      return false;
    }
    run.lastSummaryAt = this.now();
    run.summaryMs = run.lastSummaryAt - t0;
    notify(run.callbacks.onSummary, run.summary, { seeds: run.merged, done: run.done, total: run.total, final, accumulator: run.acc });
    return true;
  }

  /** Every seed is merged: the final summary, then the end. */
  finish(run) {
    if (run.timer) clearTimeout(run.timer);
    run.timer = 0;
    if (this.summarise(run, true)) this.end(run, 'done', null);
  }

  /** Fails the study with `message` (trap: a module trapped; where: 'page' (the main thread's instance) or 'worker'; data: a refusal's code, field and value, wire.js). */
  fail(run, message, trap, where = 'page', data = {}) {
    this.end(run, 'failed', { message, trap, where, ...data });
  }

  /** Ends the study: stops its timer, frees the accumulator, terminates the workers unless it is done, and resolves. */
  end(run, status, error) {
    if (run.finished) return;
    run.finished = true;
    if (run.timer) clearTimeout(run.timer);
    run.timer = 0;
    if (this.current === run) this.current = null;
    if (status !== 'done') this.terminateAll();
    // With callbacks.keepAccumulator the caller owns the accumulator of a study that has a
    // summary (it draws from it) and frees it; otherwise it is freed here.
    const keep = Boolean(run.callbacks.keepAccumulator) && run.summary !== null && !(error?.trap && error.where !== 'worker');
    // Seeds merged after the last (throttled) summary: the kept accumulator draws all of them,
    // so the outcome's summary must count them too.
    if (keep && status !== 'done' && run.summary.seeds !== run.merged) {
      try {
        run.summary = run.acc.summary();
      } catch {
        // keep the last summary; the accumulator still draws what it has
      }
    }
    if (!keep) {
      try {
        run.acc?.free?.();
      } catch {
        // A trapped instance cannot free; the page replaces it.
      }
    }
    const accumulator = keep ? run.acc : null;
    run.acc = null;
    const outcome = { status, kind: run.kind, summary: run.summary, seeds: run.merged, done: run.done, total: run.total, elapsedMs: this.now() - run.startedAt, mode: run.mode, restarts: run.restarts, error, accumulator };
    notify(run.callbacks.onEnd, outcome);
    run.resolve(outcome);
  }

  /** Runs the remaining chunks on the main thread, a few milliseconds per animation frame. */
  runOnMainThread(run) {
    run.mode = 'main-thread';
    run.slice = { chunk: null, pieces: [], seed: 0, value: 0, seeds: 1, values: 1 };
    const step = () => {
      if (run.finished) return;
      const start = this.now();
      do this.runSlice(run);
      while (!run.finished && this.now() - start < this.sliceBudgetMs);
      if (!run.finished) this.frame(step);
    };
    this.frame(step);
  }

  /** Runs one slice of the current chunk on the main thread (a few seeds; for a sweep, one seed at a few values). */
  runSlice(run) {
    const s = run.slice;
    if (!s.chunk) {
      s.chunk = run.queue.shift();
      if (!s.chunk) return this.fail(run, 'internal error (please report): no chunk left to compute', false);
      s.pieces = [];
      s.seed = s.chunk.from;
      s.value = 0;
    }
    const study = run.study;
    const t0 = this.now();
    let seedsDone = 0;
    try {
      if (run.kind === 'montecarlo') {
        const n = Math.min(s.seeds, s.chunk.to - s.seed);
        s.pieces.push({ offset: 0, records: [this.api.runSeeds(study.config, study.vary, s.seed, s.seed + n)] });
        seedsDone = n;
        s.seeds = this.nextSliceSize(this.now() - t0, n, MAX_SLICE_SEEDS);
      } else {
        const n = Math.min(s.values, study.values.length - s.value);
        const records = Array.from(this.api.sweepChunk(study.config, study.axis, study.values.slice(s.value, s.value + n), s.seed, s.seed + 1));
        s.pieces.push({ offset: s.value, records });
        s.value += n;
        if (s.value === study.values.length) {
          s.value = 0;
          seedsDone = 1;
        }
        s.values = this.nextSliceSize(this.now() - t0, n, study.values.length);
      }
    } catch (e) {
      return this.fail(run, messageOf(e), isTrap(e), 'page', errorData(e));
    }
    if (seedsDone === 0) return;
    s.seed += seedsDone;
    run.done += seedsDone;
    notify(run.callbacks.onProgress, { done: run.done, total: run.total, merged: run.merged });
    if (!run.finished && s.seed === s.chunk.to) {
      const { chunk, pieces } = s;
      s.chunk = null;
      this.accept(run, chunk, pieces, false);
    }
  }

  /** The next slice size: what fits in half the frame budget at the speed just measured, 1 … max. */
  nextSliceSize(ms, units, max) {
    const perUnit = ms / Math.max(1, units);
    if (!(perUnit > 0)) return Math.min(max, units * 2);
    return Math.max(1, Math.min(max, Math.floor(this.sliceBudgetMs / 2 / perUnit)));
  }
}
