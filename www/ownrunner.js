// The Own data tab's computations on the page side: each runs in one dedicated Web Worker
// (ownworker.js) with the own-data module, which keeps the parsed records; the page keeps only
// the texts (to rebuild them in a fresh worker), the results without their long series and the
// chart specifications, which the lab module draws.
//
//   const runner = new OwnRunner();
//   const loaded = await runner.load({text, name, delimiter});        // {status, key, summary, error}
//   runner.identify({key, validationKey, request}, {
//     onProgress: ({phase, stage, fraction}) => …,  // phase 1: identification, 2: validation
//     onPartial: ({result, charts}) => …,            // the identification, before the validation
//     onRestart: ({message}) => …,                   // the worker's module trapped: a fresh one retries
//   });                                              // resolves to {status, result, charts, error, …}
//   runner.exportJson({key, validationKey, request}); // {status, text}
//   runner.cancel();                                  // terminates the worker: nothing more of this job
//
// A failed outcome's `error` is {message, trap} and, when the module refused an input, the
// refusal as data: {code, field, value} (wire.js), for the page to mark the control of `field`.
//
// One job at a time: starting one supersedes the running one (its outcome says 'superseded'; the
// worker drops it before its next phase, and any reply of an older job is ignored by its
// number). A worker whose module traps (or that dies) is replaced, the records are parsed again
// in the fresh one and the job is sent again once; a second trap fails it. Cancel terminates
// the worker; the next job starts a fresh one the same way.

import { loadMessage, identifyMessage, exportMessage, dropMessage, cancelMessage, readReply } from './ownprotocol.js';
import { messageOf, errorData, notifier } from './wire.js';

/** A module worker running www/ownworker.js; throws when the browser has none. */
export function createOwnWorker() {
  if (typeof Worker !== 'function') throw new Error('this browser has no Web Workers, which the Own data tab needs');
  return new Worker(new URL('./ownworker.js', import.meta.url), { type: 'module' });
}

/** Calls a user callback; an exception in it is logged, not allowed to stop the runner. */
const notify = notifier('an own-data callback');

/** Runs the Own data tab's jobs, one at a time, on a worker. */
export class OwnRunner {
  /** `options`: {createWorker (returns a Worker-like object, default createOwnWorker), now (ms)}. */
  constructor(options = {}) {
    this.createWorker = options.createWorker ?? createOwnWorker;
    this.now = options.now ?? (() => performance.now());
    this.slot = null; // {worker, ready, dead, loaded: Set of keys sent to it}
    this.current = null;
    this.nextJob = 1;
    this.nextKey = 1;
    this.sources = new Map(); // key → {text, name, delimiter} of every record parsed successfully
    this.created = 0;
    this.terminated = 0;
    this.workersWork = false;
  }

  /** True while a job runs. */
  get busy() {
    return this.current !== null;
  }

  /** How many workers this runner has created so far. */
  get workersCreated() {
    return this.created;
  }

  /** Whether a worker is alive. */
  get hasWorker() {
    return this.slot !== null;
  }

  /** Parses a record in the worker; resolves to {status, key, summary, error}. */
  load(source, callbacks = {}) {
    const key = this.nextKey++;
    // A File (or Blob) is posted as it is (cloned by reference) and read in the worker.
    const text = typeof Blob === 'function' && source.text instanceof Blob ? source.text : String(source.text);
    return this.start({ kind: 'load', key, source: { text, name: String(source.name), delimiter: source.delimiter ?? '' } }, callbacks);
  }

  /** Identifies, then validates and bootstraps; resolves to {status, result, charts, error, …}. */
  identify(request, callbacks = {}) {
    return this.start({ kind: 'identify', ...request }, callbacks);
  }

  /** The full result of `request` as the CLI's JSON text; resolves to {status, text, error}. */
  exportJson(request, callbacks = {}) {
    return this.start({ kind: 'export', ...request }, callbacks);
  }

  /** Forgets record `key` (here and in the worker). */
  drop(key) {
    this.sources.delete(key);
    if (this.slot?.loaded.has(key)) {
      this.slot.loaded.delete(key);
      try {
        this.slot.worker.postMessage(dropMessage(key));
      } catch {
        // The worker is gone; its records with it.
      }
    }
  }

  /** Starts a job (superseding the running one). */
  start(request, callbacks) {
    if (this.current) this.supersede(this.current);
    return new Promise((resolve) => {
      const job = { id: this.nextJob++, request, callbacks: callbacks ?? {}, resolve, startedAt: this.now(), finished: false, traps: 0, restarts: 0, partial: null, progress: null };
      this.current = job;
      if (!this.ensureWorker(job)) return;
      this.send(job);
    });
  }

  /** Ends the running job as superseded, and tells the worker to drop it. */
  supersede(job) {
    this.end(job, 'superseded', null);
    try {
      this.slot?.worker.postMessage(cancelMessage(job.id));
    } catch {
      this.terminateWorker();
    }
  }

  /** Stops the running job at once, terminating its worker (the next job gets a fresh one). Returns whether one was running. */
  cancel() {
    const job = this.current;
    if (!job) return false;
    this.end(job, 'cancelled', null);
    this.terminateWorker();
    return true;
  }

  /** Cancels any job and terminates the worker. */
  dispose() {
    this.cancel();
    this.terminateWorker();
  }

  /** Creates the worker if there is none; false (the job failed) when it cannot be created. */
  ensureWorker(job) {
    if (this.slot) return true;
    let worker;
    try {
      worker = this.createWorker();
    } catch (e) {
      this.fail(job, messageOf(e), false);
      return false;
    }
    this.created += 1;
    const slot = { worker, ready: false, dead: false, loaded: new Set() };
    worker.addEventListener('message', (event) => this.onReply(slot, event.data));
    worker.addEventListener('error', (event) => this.onWorkerError(slot, event));
    worker.addEventListener('messageerror', (event) => this.onWorkerError(slot, event));
    this.slot = slot;
    return true;
  }

  /** Terminates the worker, if any. */
  terminateWorker() {
    const slot = this.slot;
    if (!slot) return;
    this.slot = null;
    slot.dead = true;
    this.terminated += 1;
    try {
      slot.worker.terminate();
    } catch {
      // Already gone.
    }
  }

  /** Posts the records a job needs that this worker does not have, then the job itself. */
  send(job) {
    const r = job.request;
    const post = (m) => this.slot.worker.postMessage(m);
    try {
      if (r.kind === 'load') {
        post(loadMessage(job.id, r.key, r.source.text, r.source.name, r.source.delimiter));
        return;
      }
      for (const key of [r.key, r.validationKey]) {
        if (key === null || key === undefined || this.slot.loaded.has(key)) continue;
        const s = this.sources.get(key);
        if (!s) return this.fail(job, `internal error (please report): no record ${key} to send to the worker`, false);
        post(loadMessage(job.id, key, s.text, s.name, s.delimiter));
        this.slot.loaded.add(key);
      }
      const validationKey = r.validationKey ?? null;
      if (r.kind === 'export') post(exportMessage(job.id, r.key, validationKey, r.request));
      else post(identifyMessage(job.id, r.key, validationKey, r.request, r.trap === true && job.traps === 0));
    } catch (e) {
      this.fail(job, `the request could not be sent to the worker: ${messageOf(e)}`, false);
    }
  }

  /** Handles a reply of the worker. */
  onReply(slot, data) {
    if (slot.dead) return;
    const reply = readReply(data);
    if (reply?.type === 'ready') {
      slot.ready = true;
      this.workersWork = true;
      return;
    }
    const job = this.current;
    if (reply?.type === 'unavailable') {
      this.terminateWorker();
      if (job && !job.finished) this.fail(job, `the computation engine did not load: ${reply.message}`, false);
      return;
    }
    if (!job || job.finished) return; // a reply to a job that is over
    if (reply === null) return this.fail(job, 'internal error (please report): the worker sent a malformed reply', false);
    if (reply.job !== null && reply.job !== job.id) return; // an older job's
    const r = job.request;
    if (reply.type === 'progress') {
      job.progress = { phase: reply.phase, stage: reply.stage, fraction: reply.fraction };
      notify(job.callbacks.onProgress, job.progress);
    } else if (reply.type === 'loaded') {
      if (r.kind !== 'load' || reply.key !== r.key) return; // a record replayed for this job
      this.sources.set(r.key, r.source);
      slot.loaded.add(r.key);
      this.end(job, 'done', null, { key: r.key, summary: reply.summary });
    } else if (reply.type === 'result') {
      if (r.kind !== 'identify') return this.fail(job, 'internal error (please report): the worker sent a result to another request', false);
      if (!reply.final) {
        job.partial = { result: reply.result, charts: reply.charts };
        notify(job.callbacks.onPartial, job.partial);
        return;
      }
      this.end(job, 'done', null, { result: reply.result, charts: reply.charts });
    } else if (reply.type === 'json') {
      if (r.kind !== 'export') return this.fail(job, 'internal error (please report): the worker sent JSON to another request', false);
      this.end(job, 'done', null, { text: reply.text });
    } else if (reply.type === 'cancelled') {
      this.fail(job, 'internal error (please report): the worker dropped the job being waited for', false);
    } else if (reply.reason === 'trap') {
      this.restart(job, reply.message);
    } else if (reply.reason === 'unavailable') {
      this.terminateWorker();
      this.fail(job, reply.message, false);
    } else {
      this.fail(job, reply.reason === 'failed' ? reply.message : `internal error (please report): ${reply.message}`, false, reply.reason === 'failed' ? errorData(reply) : {});
    }
  }

  /** Handles the worker's error event (its script failed, or a message could not be read). */
  onWorkerError(slot, event) {
    event?.preventDefault?.();
    if (slot.dead) return;
    const message = event?.message || 'the worker failed';
    const job = this.current;
    if (!slot.ready && !this.workersWork) {
      this.terminateWorker();
      if (job && !job.finished) this.fail(job, `the computation engine did not start: ${message}`, false);
      return;
    }
    if (!job || job.finished) return this.terminateWorker();
    this.restart(job, message);
  }

  /** Replaces a worker whose module trapped (or that died) and sends the job again once; a second failure fails it. */
  restart(job, message) {
    this.terminateWorker();
    job.traps += 1;
    if (job.traps > 1) {
      this.fail(job, `The computation engine of the Own data tab crashed twice on this request (an internal error: please report it: ${message})`, true);
      return;
    }
    job.restarts += 1;
    console.warn(`ddpp: the own-data worker crashed (${message}); replacing it and running the job again`);
    notify(job.callbacks.onRestart, { message });
    if (job.finished) return; // the callback started another job
    if (!this.ensureWorker(job)) return;
    this.send(job);
  }

  /** Fails the job with `message` (trap: a module trapped; `data`: the refusal's code, field and value, when the module refused an input). */
  fail(job, message, trap, data = {}) {
    this.end(job, 'failed', { message, trap, ...data });
  }

  /** Ends the job and resolves its outcome. */
  end(job, status, error, result = {}) {
    if (job.finished) return;
    job.finished = true;
    if (this.current === job) this.current = null;
    const outcome = {
      status, job: job.id, kind: job.request.kind, key: result.key ?? job.request.key ?? null, summary: result.summary ?? null,
      result: result.result ?? null, charts: result.charts ?? null, text: result.text ?? null, partial: job.partial,
      restarts: job.restarts, elapsedMs: this.now() - job.startedAt, error,
    };
    job.resolve(outcome);
  }
}
