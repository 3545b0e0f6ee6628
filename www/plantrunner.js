// The robot tab's validations on the page side: each runs in one dedicated Web Worker
// (plantworker.js) with its own instance of the module, which reports every gain done; the
// page's own Lab only takes the finished trajectories (Lab.adoptValidation, in plant.js).
//
//   const runner = new ValidationRunner({ lab: () => pageLab });
//   runner.start({config, settings}, {
//     onProgress: ({done, total, mode}) => …,   // after the plan (done 0) and after every gain
//     onRestart: ({message}) => …,              // the worker's module trapped: a fresh one retries
//     onEnd: (outcome) => …,                    // done, cancelled, superseded or failed
//   });
//   runner.cancel();                            // terminates the worker: nothing more of this job
//   runner.abandon();                           // drops the job, the worker stays for the next
//
// One job at a time: starting one supersedes the running one (its onEnd says 'superseded'; the
// worker drops it at its next gain, so no stale trajectory ever arrives as the newer job's, and
// any reply of an older job is ignored by its number). A worker whose module traps is replaced
// and the job sent again once; a second trap fails it. Without workers (no Worker, creation
// throws, or the worker cannot load its module) the job runs on the page's Lab, as many gains
// per animation frame as fit in a few milliseconds (at least one).

import { validateMessage, cancelMessage, readReply, concatStates } from './plantprotocol.js';
import { isTrap } from './engine.js';
import { messageOf, errorData, notifier } from './wire.js';

/** Milliseconds of main-thread work per animation frame when there are no workers. */
export const SLICE_BUDGET_MS = 8;

/** A module worker running www/plantworker.js; throws when the browser has none. */
export function createValidationWorker() {
  if (typeof Worker !== 'function') throw new Error('this browser has no Web Workers');
  return new Worker(new URL('./plantworker.js', import.meta.url), { type: 'module' });
}

/** The next animation frame, or a zero timeout where there is none. */
function defaultFrame(callback) {
  if (typeof requestAnimationFrame === 'function') requestAnimationFrame(() => callback());
  else setTimeout(callback, 0);
}

/** Calls a user callback; an exception in it is logged, not allowed to stop the runner. */
const notify = notifier('a validation callback');

/** Runs the robot tab's validations, one at a time, on a worker (or the page without one). */
export class ValidationRunner {
  /**
   * `options`: {lab (a function returning the page's Lab, for the main-thread fallback),
   * createWorker (returns a Worker-like object, default createValidationWorker), frame
   * (schedules a callback after the next animation frame), now (ms), sliceBudgetMs}.
   */
  constructor(options = {}) {
    this.lab = options.lab ?? (() => null);
    this.createWorker = options.createWorker ?? createValidationWorker;
    this.frame = options.frame ?? defaultFrame;
    this.now = options.now ?? (() => performance.now());
    this.sliceBudgetMs = options.sliceBudgetMs ?? SLICE_BUDGET_MS;
    this.slot = null; // {worker, ready, dead}
    this.current = null;
    this.nextJob = 1;
    this.workersWork = false; // a worker of this runner has loaded its module
    this.workersBroken = false; // workers cannot be created or cannot load the module here
    this.created = 0;
    this.terminated = 0;
  }

  /** True while a job runs. */
  get busy() {
    return this.current !== null;
  }

  /** 'worker' or 'main-thread' for the running job, null when idle. */
  get mode() {
    return this.current?.mode ?? null;
  }

  /** How many workers this runner has created so far. */
  get workersCreated() {
    return this.created;
  }

  /** Whether a worker is alive. */
  get hasWorker() {
    return this.slot !== null;
  }

  /**
   * Validates `request` ({config, settings, trap}: the configuration on screen, the settings,
   * and for the tests a trap of the worker's module first); supersedes the running job.
   * Resolves to the outcome (never rejects): {status: 'done' | 'cancelled' | 'superseded' |
   * 'failed', job, transfer, states (done: what Lab.adoptValidation takes), done, total, mode,
   * restarts, elapsedMs, error: {message, trap, where: 'worker' | 'page', and for a refused input
   * code, field, value (wire.js)}}.
   */
  start(request, callbacks = {}) {
    if (this.current) this.end(this.current, 'superseded', null);
    return new Promise((resolve) => {
      const job = {
        id: this.nextJob++, request, callbacks: callbacks ?? {}, resolve, mode: 'worker', startedAt: this.now(),
        finished: false, done: 0, total: 0, traps: 0, restarts: 0,
      };
      this.current = job;
      if (this.workersBroken || !this.ensureWorker()) this.runOnMainThread(job);
      else this.send(job);
    });
  }

  /** Stops the running job at once, terminating its worker (the next job gets a fresh one). Returns whether one was running. */
  cancel() {
    const job = this.current;
    if (!job) return false;
    this.end(job, 'cancelled', null);
    if (job.mode === 'worker') this.terminateWorker();
    return true;
  }

  /** Drops the running job (its result is no longer wanted) but keeps the worker, which stops it at its next gain. Returns whether one was running. */
  abandon() {
    const job = this.current;
    if (!job) return false;
    this.end(job, 'superseded', null);
    if (job.mode === 'worker' && this.slot) {
      try {
        this.slot.worker.postMessage(cancelMessage(job.id));
      } catch {
        this.terminateWorker();
      }
    }
    return true;
  }

  /** Cancels any job and terminates the worker. */
  dispose() {
    this.cancel();
    this.terminateWorker();
  }

  /** Creates the worker if there is none; false when it cannot be created. */
  ensureWorker() {
    if (this.slot) return true;
    let worker;
    try {
      worker = this.createWorker();
    } catch (e) {
      if (!this.workersWork) this.workersBroken = true;
      console.warn('ddpp: cannot create the robot tab\'s worker', e);
      return false;
    }
    this.created += 1;
    const slot = { worker, ready: false, dead: false };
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

  /** Posts a job to the worker (asking for the test trap on its first attempt only). */
  send(job) {
    const { config, settings, trap } = job.request;
    try {
      this.slot.worker.postMessage(validateMessage(job.id, config, settings, trap === true && job.traps === 0));
    } catch (e) {
      this.fail(job, `the request could not be sent to the worker: ${messageOf(e)}`, false, 'worker');
    }
  }

  /** Handles a reply of the worker. */
  onReply(slot, data) {
    if (slot.dead) return;
    const reply = readReply(data);
    const job = this.current;
    if (reply?.type === 'ready') {
      slot.ready = true;
      this.workersWork = true;
      return;
    }
    if (reply?.type === 'unavailable') return this.onUnavailable(slot, reply.message);
    if (!job || job.finished || job.mode !== 'worker') return; // a reply to a job that is over
    if (reply === null) return this.fail(job, 'internal error (please report): the worker sent a malformed reply', false, 'worker');
    if (reply.job !== null && reply.job !== job.id) return; // an older job's
    if (reply.type === 'progress') {
      job.done = reply.done;
      job.total = reply.total;
      notify(job.callbacks.onProgress, { done: reply.done, total: reply.total, mode: job.mode });
    } else if (reply.type === 'result') {
      this.end(job, 'done', null, { transfer: reply.transfer, states: reply.states });
    } else if (reply.type === 'cancelled') {
      this.fail(job, 'internal error (please report): the worker dropped the job being waited for', false, 'worker');
    } else if (reply.reason === 'trap') {
      this.restart(job, reply.message);
    } else if (reply.reason === 'unavailable') {
      this.onUnavailable(slot, reply.message);
    } else {
      this.fail(job, reply.reason === 'malformed' ? `internal error (please report): ${reply.message}` : reply.message, false, 'worker', reply.reason === 'failed' ? errorData(reply) : {});
    }
  }

  /** Handles the worker's error event (its script failed, or a message could not be read). */
  onWorkerError(slot, event) {
    event?.preventDefault?.();
    if (slot.dead) return;
    const message = event?.message || 'the worker failed';
    if (!slot.ready && !this.workersWork) return this.onUnavailable(slot, message);
    const job = this.current;
    if (!job || job.finished || job.mode !== 'worker') return this.terminateWorker();
    this.restart(job, message);
  }

  /** The worker cannot load the module: before any worker ever could, the job moves to the main thread; later, it counts as a crash. */
  onUnavailable(slot, message) {
    const job = this.current;
    if (this.workersWork) {
      if (job && !job.finished && job.mode === 'worker') return this.restart(job, message);
      return this.terminateWorker();
    }
    this.workersBroken = true;
    this.terminateWorker();
    console.warn(`ddpp: the robot tab's worker is unavailable (${message}); computing on the page`);
    if (job && !job.finished && job.mode === 'worker') this.runOnMainThread(job);
  }

  /** Replaces a worker whose module trapped (or that died) and sends the job again once; a second failure fails it. */
  restart(job, message) {
    this.terminateWorker();
    job.traps += 1;
    if (job.traps > 1) {
      this.fail(job, `The computation engine of the robot tab crashed twice on this setting (an internal error: please report it: ${message})`, true, 'worker');
      return;
    }
    job.restarts += 1;
    console.warn(`ddpp: the robot tab's worker crashed (${message}); replacing it and running the validation again`);
    notify(job.callbacks.onRestart, { message });
    if (job.finished) return; // the callback started another job
    if (!this.ensureWorker()) return this.runOnMainThread(job);
    this.send(job);
  }

  /** Fails the job with `message` (trap: a module trapped; where: 'page' (the page's instance) or 'worker'; data: a refusal's code, field and value). */
  fail(job, message, trap, where = 'page', data = {}) {
    this.end(job, 'failed', { message, trap, where, ...data });
  }

  /** Ends the job and resolves its outcome. */
  end(job, status, error, result = {}) {
    if (job.finished) return;
    job.finished = true;
    if (this.current === job) this.current = null;
    const outcome = {
      status, job: job.id, transfer: result.transfer ?? null, states: result.states ?? null, done: job.done, total: job.total,
      mode: job.mode, restarts: job.restarts, elapsedMs: this.now() - job.startedAt, error,
    };
    notify(job.callbacks.onEnd, outcome);
    job.resolve(outcome);
  }

  /** Runs the job on the page's Lab, as many gains per animation frame as fit in the budget (at least one). */
  runOnMainThread(job) {
    job.mode = 'main-thread';
    const { config, settings } = job.request;
    const lab = this.lab();
    let plan;
    try {
      if (!lab) throw new Error('internal error (please report): no lab to validate on');
      plan = lab.validationPlan(settings);
    } catch (e) {
      return this.fail(job, messageOf(e), isTrap(e), 'page', errorData(e));
    }
    job.total = plan.total;
    notify(job.callbacks.onProgress, { done: 0, total: job.total, mode: job.mode });
    const runs = [];
    const parts = [];
    const step = () => {
      if (job.finished) return;
      const start = this.now();
      try {
        while (!job.finished && runs.length < job.total) {
          const gain = lab.validateGain(settings, runs.length);
          runs.push({ label: gain.label, kind: gain.kind, gains: gain.gains, samples: gain.samples });
          parts.push(gain.states);
          job.done = runs.length;
          notify(job.callbacks.onProgress, { done: job.done, total: job.total, mode: job.mode });
          if (this.now() - start >= this.sliceBudgetMs) break;
        }
      } catch (e) {
        return this.fail(job, messageOf(e), isTrap(e), 'page', errorData(e));
      }
      if (job.finished) return;
      if (runs.length < job.total) return this.frame(step);
      this.end(job, 'done', null, { transfer: { config, settings: plan.settings, runs, skipped: plan.skipped }, states: concatStates(parts) });
    };
    this.frame(step);
  }
}
