// The robot tab's validation off the main thread: the messages between the page
// (plantrunner.js) and its worker (plantworker.js), each read field by field, and the worker's
// handler, which runs one validation with the module's Lab a gain at a time. No DOM and no
// timers: the pause between two gains is handed in.
//
// Page → worker:
//   {type: 'validate', job, config, settings, trap}   validate the gains of `config`'s result on
//                                                     the robot with `settings` ({tiltDeg,
//                                                     horizon, boundDeg}); a newer job makes
//                                                     the worker drop this one at its next gain.
//                                                     trap: true only from the tests (the
//                                                     module traps on purpose first)
//   {type: 'cancel', job}                             drop `job` at its next gain
// Worker → page (for one job: progress…, then exactly one of result, cancelled, error):
//   {type: 'progress', job, done, total}              gains done of total (done 0 after the plan)
//   {type: 'result', job, transfer, states}           transfer: {config, settings, runs: [{label,
//                                                     kind, gains, samples}], skipped}, what
//                                                     Lab.adoptValidation takes; states: every
//                                                     run's trajectory in one Float64Array
//                                                     (transferred, not copied)
//   {type: 'cancelled', job}                          dropped (cancelled, or a newer job came)
//   {type: 'error', job, reason, message,             reason: 'malformed' (the request was not
//    code?, field?, value?}                           valid), 'failed' (the module refused it;
//                                                     code, field and value say how, as data:
//                                                     see wire.js),
//                                                     'trap' (the module trapped: this worker's
//                                                     instance is dead, replace the worker),
//                                                     'unavailable' (the module did not load)
// and, once, when the worker has loaded its module instance or failed to:
//   {type: 'ready'}  or  {type: 'unavailable', message}
//
// The worker runs the configuration again (Lab.runFast): the pipeline is deterministic, so it
// finds the gains of the result on screen to the last bit, and the page's lab checks that it
// did before it takes the trajectories (Lab.adoptValidation refuses any other).

import { isTrap } from './engine.js';
import { own, isObject, isWhole, describe, messageOf, refusal, errorReplyOf, readErrorData } from './wire.js';

/** Reply reasons of an error message. */
export const REASONS = Object.freeze(['malformed', 'failed', 'trap', 'unavailable']);
/** Most gains of one validation (the module applies the model gain, F0 and a handful of solves). */
export const MAX_GAINS = 64;

/** The job number of a message, or null unless it is a whole number. */
export function jobOf(message) {
  const job = own(message, 'job');
  return isWhole(job, 0, Number.MAX_SAFE_INTEGER) ? job : null;
}

/** The request that asks for job `job`: validate `config`'s gains with `settings`. */
export function validateMessage(job, config, settings, trap = false) {
  return { type: 'validate', job, config, settings, trap: trap === true };
}

/** The request that drops job `job`. */
export function cancelMessage(job) {
  return { type: 'cancel', job };
}

/** Reads a request (own properties only); returns {request} or {error, job}: `error` an Error naming the field (wire.js refusal()). */
export function readRequest(message) {
  const job = jobOf(message);
  const bad = (field, text, value, at = job) => ({ error: refusal(field, text, describe(value)), job: at });
  if (!isObject(message)) return bad('request', `a request must be an object (got ${describe(message)})`, message, null);
  const type = own(message, 'type');
  if (type !== 'validate' && type !== 'cancel') return bad('type', `unknown request type ${describe(type)}`, type);
  if (job === null) return bad('job', `job must be a whole number (got ${describe(own(message, 'job'))})`, own(message, 'job'));
  if (type === 'cancel') return { request: { type, job } };
  const config = own(message, 'config');
  if (!isObject(config)) return bad('config', `config must be an object (got ${describe(config)})`, config);
  const settings = own(message, 'settings');
  if (!isObject(settings)) return bad('settings', `settings must be an object (got ${describe(settings)})`, settings);
  const trap = own(message, 'trap') ?? false;
  if (typeof trap !== 'boolean') return bad('trap', `trap must be true or false (got ${describe(trap)})`, trap);
  return { request: { type, job, config, settings, trap } };
}

/** An error reply: `error` an exception (its message, code, field and value go with it) or a message. */
export function errorReply(job, reason, error) {
  return errorReplyOf({ job }, reason, error);
}

/** Every trajectory one after the other, in one array. */
export function concatStates(parts) {
  const out = new Float64Array(parts.reduce((n, p) => n + p.length, 0));
  let at = 0;
  for (const p of parts) {
    out.set(p, at);
    at += p.length;
  }
  return out;
}

/**
 * The worker's handler for one checked 'validate' request: runs `request.config` on `lab` (the
 * worker's Lab), posts the plan's progress, then for each gain waits for `pause()`, stops with
 * 'cancelled' if `wanted()` is false, computes the gain and posts progress; at the end posts the
 * result, transferring the trajectories. `trap()` (a deliberate trap of the module, testhooks.js) is called first
 * when the request asks for it. Never throws: a refusal of the module and a trap are replies.
 * Resolves to the reply's kind ('result', 'cancelled' or the error reason).
 */
export async function runValidation(lab, request, post, { wanted = () => true, pause = () => Promise.resolve(), trap = null } = {}) {
  const { job, config, settings } = request;
  let plan;
  try {
    if (request.trap && typeof trap === 'function') trap();
    lab.runFast(config);
    plan = lab.validationPlan(settings);
  } catch (e) {
    return send(post, errorReply(job, isTrap(e) ? 'trap' : 'failed', e));
  }
  const total = plan.total;
  if (!isWhole(total, 0, MAX_GAINS)) return send(post, errorReply(job, 'failed', `internal error (please report): a plan of ${describe(total)} gains`));
  send(post, { type: 'progress', job, done: 0, total });
  const runs = [];
  const parts = [];
  for (let i = 0; i < total; i++) {
    await pause();
    if (!wanted()) return send(post, { type: 'cancelled', job });
    let gain;
    try {
      gain = lab.validateGain(settings, i);
    } catch (e) {
      return send(post, errorReply(job, isTrap(e) ? 'trap' : 'failed', e));
    }
    runs.push({ label: gain.label, kind: gain.kind, gains: gain.gains, samples: gain.samples });
    parts.push(gain.states);
    send(post, { type: 'progress', job, done: i + 1, total });
  }
  const states = concatStates(parts);
  const transfer = { config, settings: plan.settings, runs, skipped: plan.skipped };
  return send(post, { type: 'result', job, transfer, states }, [states.buffer]);
}

/**
 * The worker's side of the page's messages: `ready` resolves to {api, lab, trap} (trap: what a
 * request's `trap` flag calls, a deliberate trap of the module, testhooks.js) once the module has
 * loaded (or to null, `failure()` saying why); `post(reply, transfer)` posts to the page;
 * `pause()` resolves once the messages already queued for the worker have been handled. Jobs
 * run one after the other, each waiting for the one before to stop; a newer 'validate' or a
 * 'cancel' makes the job in progress stop at its next gain ('cancelled'). After a trap the
 * module instance is dead: every later job is answered with a trap too. Returns the handler of
 * one message (it never throws) and `idle()`, which resolves once every job so far has ended.
 */
export function createWorkerHandler({ ready, post, pause, failure = () => '' }) {
  let wanted = null; // the newest job asked for (null once cancelled)
  let trapped = false;
  let queue = Promise.resolve();

  /** Queues a checked 'validate' request. */
  function onValidate(request) {
    wanted = request.job;
    queue = queue.then(async () => {
      const loaded = await ready;
      if (!loaded) return send(post, errorReply(request.job, 'unavailable', `the computation engine did not load: ${failure()}`));
      if (trapped) return send(post, errorReply(request.job, 'trap', 'the computation engine of this worker crashed earlier'));
      if (wanted !== request.job) return send(post, { type: 'cancelled', job: request.job });
      const kind = await runValidation(loaded.lab, request, post, {
        wanted: () => wanted === request.job,
        pause,
        trap: loaded.trap,
      });
      if (kind === 'trap') trapped = true;
      return kind;
    }).catch((e) => {
      // Only posting can throw here; the chain must go on for the next job all the same.
      console.error('ddpp: the robot tab\'s worker could not answer', e);
    });
  }

  /** Handles one message of the page. */
  function onMessage(message) {
    let read;
    try {
      read = readRequest(message);
    } catch (e) {
      read = { error: `the request could not be read: ${messageOf(e)}`, job: null };
    }
    if (read.error !== undefined) return void send(post, errorReply(read.job, 'malformed', read.error));
    if (read.request.type === 'cancel') {
      if (wanted === read.request.job) wanted = null;
      return;
    }
    onValidate(read.request);
  }

  return { onMessage, idle: () => queue };
}

/** Posts a reply; when posting fails (a value cannot be cloned), posts an error instead. Returns the reply's kind. */
function send(post, reply, transfer = []) {
  const kind = reply.type === 'error' ? reply.reason : reply.type;
  try {
    post(reply, transfer);
    return kind;
  } catch (e) {
    if (reply.type === 'error') return kind; // nothing more can be said
    try {
      post(errorReply(reply.job, 'failed', `the reply could not be sent: ${messageOf(e)}`), []);
    } catch {
      // The channel itself is gone; the page notices the worker's silence or its error event.
    }
    return 'failed';
  }
}

/** Reads a worker's reply on the page (own properties only); returns it normalised, or null when it is malformed. */
export function readReply(message) {
  const type = own(message, 'type');
  if (type === 'ready') return { type };
  if (type === 'unavailable') return { type, message: String(own(message, 'message') ?? 'the module did not load') };
  const job = jobOf(message);
  if (type === 'error') {
    const reason = own(message, 'reason');
    return REASONS.includes(reason) ? { type, job, reason, message: String(own(message, 'message') ?? ''), ...readErrorData(message) } : null;
  }
  if (job === null) return null;
  if (type === 'cancelled') return { type, job };
  if (type === 'progress') {
    const done = own(message, 'done');
    const total = own(message, 'total');
    return isWhole(total, 0, MAX_GAINS) && isWhole(done, 0, total) ? { type, job, done, total } : null;
  }
  if (type !== 'result') return null;
  const transfer = own(message, 'transfer');
  const states = own(message, 'states');
  const runs = own(transfer, 'runs');
  if (!isObject(transfer) || !Array.isArray(runs) || runs.length > MAX_GAINS || !(states instanceof Float64Array)) return null;
  return { type, job, transfer, states };
}
