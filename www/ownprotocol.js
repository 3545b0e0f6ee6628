// The Own data tab off the main thread: the messages between the page (ownrunner.js) and its
// worker (ownworker.js), each read field by field, and the worker's handler, which parses
// records, identifies, validates and bootstraps with the own-data module (pkg/ddpp_own.js). No
// DOM and no timers: the pause between two phases is handed in.
//
// Page → worker:
//   {type: 'load', job, key, text, name, delimiter}   parse `text` (a CSV or the CLI's JSON file
//                                                     named `name`: a string, or the File/Blob,
//                                                     read in the worker) into data set `key`,
//                                                     which the worker keeps until dropped
//   {type: 'identify', job, key, validationKey,       identify data set `key` for `request` (a
//    request, trap}                                   DatasetRequest), validated on data set
//                                                     `validationKey` when it is a number; the
//                                                     identification is posted first, then (a
//                                                     second run with the request's validation
//                                                     and bootstrap) the validated result.
//                                                     trap: true only from the tests
//   {type: 'export', job, key, validationKey,         the full result of `request` on `key` as
//    request}                                         the CLI's JSON text (identified again when
//                                                     the data set's last result is of another
//                                                     request)
//   {type: 'drop', key}                               forget data set `key`
//   {type: 'cancel', job}                             drop `job` at its next phase
// Worker → page (for one job: progress…, then one or two results, or one of loaded, json,
// cancelled, error):
//   {type: 'progress', job, phase, stage, fraction}   phase 1 (identification) or 2 (validation
//                                                     and bootstrap); stage of the module
//   {type: 'loaded', job, key, summary}               Dataset.summary() of the parsed file
//   {type: 'result', job, final, result, charts}      the result without its long series and
//                                                     its chart specifications; final: false for
//                                                     the identification alone (phase 1), true
//                                                     for the last one of the job
//   {type: 'json', job, text}                         the export
//   {type: 'cancelled', job}                          dropped (cancelled, or a newer job came)
//   {type: 'error', job, reason, message,             reason: 'malformed', 'failed' (the module
//    code?, field?, value?}                           refused the input: message names the field
//                                                     or the line; code, field and value say it
//                                                     as data, see wire.js), 'missing' (no data set of
//                                                     that key: a fresh worker), 'trap' (the
//                                                     module trapped: replace the worker),
//                                                     'unavailable' (the module did not load)
// and, once: {type: 'ready'} or {type: 'unavailable', message}.

import { isTrap } from './engine.js';
import { own, isObject, isWhole, describe, messageOf, refusal, errorReplyOf, readErrorData } from './wire.js';

/** Reply reasons of an error message. */
export const REASONS = Object.freeze(['malformed', 'failed', 'missing', 'trap', 'unavailable']);
/** Request types. */
export const TYPES = Object.freeze(['load', 'identify', 'export', 'drop', 'cancel']);
/** Delimiter choices a load may name. */
export const DELIMITERS = Object.freeze(['', 'auto', 'comma', 'semicolon', 'tab']);
/** Longest file name (characters). */
export const MAX_NAME = 1000;
/** The smallest step of the fraction between two progress messages of one stage. */
export const PROGRESS_STEP = 0.02;

/** The whole number `key` of a message, or null. */
function wholeOf(message, key) {
  const v = own(message, key);
  return isWhole(v, 0, Number.MAX_SAFE_INTEGER) ? v : null;
}

/** The job number of a message, or null unless it is a whole number. */
export function jobOf(message) {
  return wholeOf(message, 'job');
}

/** The request that parses `text` (named `name`) into data set `key`. */
export function loadMessage(job, key, text, name, delimiter = '') {
  return { type: 'load', job, key, text, name, delimiter };
}

/** The request that identifies data set `key` (validated on `validationKey`, or null). */
export function identifyMessage(job, key, validationKey, request, trap = false) {
  return { type: 'identify', job, key, validationKey, request, trap: trap === true };
}

/** The request for the full JSON of `request`'s result on `key`. */
export function exportMessage(job, key, validationKey, request) {
  return { type: 'export', job, key, validationKey, request };
}

/** The request that forgets data set `key`. */
export function dropMessage(key) {
  return { type: 'drop', key };
}

/** The request that drops job `job`. */
export function cancelMessage(job) {
  return { type: 'cancel', job };
}

/** Reads a request (own properties only); returns {request} or {error, job}: `error` an Error naming the field (wire.js refusal()). */
export function readRequest(message) {
  const bad = (field, text, value, job) => ({ error: refusal(field, text, describe(value)), job });
  if (!isObject(message)) return bad('request', `a request must be an object (got ${describe(message)})`, message, null);
  const job = jobOf(message);
  const type = own(message, 'type');
  if (!TYPES.includes(type)) return bad('type', `unknown request type ${describe(type)}`, type, job);
  const key = wholeOf(message, 'key');
  const badKey = () => bad('key', `key must be a whole number (got ${describe(own(message, 'key'))})`, own(message, 'key'), job);
  if (type === 'drop') return key === null ? badKey() : { request: { type, key } };
  if (job === null) return bad('job', `job must be a whole number (got ${describe(own(message, 'job'))})`, own(message, 'job'), job);
  if (type === 'cancel') return { request: { type, job } };
  if (key === null) return badKey();
  if (type === 'load') {
    const text = own(message, 'text');
    const name = own(message, 'name');
    const delimiter = own(message, 'delimiter') ?? '';
    const blob = typeof Blob === 'function' && text instanceof Blob;
    if (!blob && typeof text !== 'string') return bad('text', `text must be a string or a file (got ${describe(text)})`, text, job);
    if (typeof name !== 'string' || name.length > MAX_NAME) return bad('name', `name must be a string of at most ${MAX_NAME} characters (got ${describe(name)})`, name, job);
    if (!DELIMITERS.includes(delimiter)) return bad('delimiter', `delimiter must be one of ${DELIMITERS.filter(Boolean).join(', ')} (got ${describe(delimiter)})`, delimiter, job);
    return { request: { type, job, key, text, name, delimiter } };
  }
  const raw = own(message, 'validationKey') ?? null;
  const validationKey = raw === null ? null : wholeOf(message, 'validationKey');
  if (raw !== null && validationKey === null) return bad('validationKey', `validationKey must be a whole number or null (got ${describe(raw)})`, raw, job);
  const request = own(message, 'request');
  if (!isObject(request)) return bad('request', `request must be an object (got ${describe(request)})`, request, job);
  if (type === 'export') return { request: { type, job, key, validationKey, request } };
  const trap = own(message, 'trap') ?? false;
  if (typeof trap !== 'boolean') return bad('trap', `trap must be true or false (got ${describe(trap)})`, trap, job);
  return { request: { type, job, key, validationKey, request, trap } };
}

/** An error reply: `error` an exception (its message, code, field and value go with it) or a message. */
export function errorReply(job, reason, error) {
  return errorReplyOf({ job }, reason, error);
}

/**
 * Whether `request`'s identification is posted before its validation and bootstrap (a second
 * run): when it asks for either, unless it holds out a part of the window, which changes the
 * data the estimators are fitted to (folds, a second file and none fit the whole window).
 */
export function wantsSecondPhase(request) {
  const v = own(request, 'validation');
  const b = own(request, 'bootstrap');
  const kind = isObject(v) ? own(v, 'kind') : undefined;
  if (kind === 'holdout') return false;
  const noBootstrap = isObject(b) && own(b, 'resamples') === 0;
  return !(kind === 'none' && noBootstrap);
}

/** Whether the request's bootstrap.resamples (if any) is a whole number in the module's range. */
function resamplesInRange(request, api) {
  const b = own(request, 'bootstrap');
  const n = isObject(b) ? own(b, 'resamples') : undefined;
  if (n === undefined) return true;
  let range = null;
  try {
    range = own(api.ownSettings?.(), 'ranges')?.find?.((x) => Array.isArray(x) && x[0] === 'bootstrap.resamples')?.[1] ?? null;
  } catch {
    range = null;
  }
  return Array.isArray(range) && isWhole(n, range[0], range[1]);
}

/**
 * `request` without validation and bootstrap: the identification alone (phase 1). Their other
 * settings stay, so that the module refuses a bad one (naming it) before anything is shown.
 */
export function identificationOnly(request) {
  const v = own(request, 'validation');
  const b = own(request, 'bootstrap');
  return { ...request, validation: { ...(isObject(v) ? v : {}), kind: 'none' }, bootstrap: { ...(isObject(b) ? b : {}), resamples: 0 } };
}

/** The trap of a handler given none: a request's `trap` flag then fails plainly. */
function noTrap() {
  throw new Error('this worker has no deliberate trap');
}

/** A progress callback for the module that posts at most one message per stage and PROGRESS_STEP. */
function progressPoster(post, job, phase) {
  let lastStage = null;
  let lastFraction = -1;
  return (stage, fraction) => {
    const f = typeof fraction === 'number' && Number.isFinite(fraction) ? Math.min(1, Math.max(0, fraction)) : 0;
    const s = typeof stage === 'string' ? stage.slice(0, 40) : 'working';
    if (s === lastStage && f - lastFraction < PROGRESS_STEP && f < 1) return;
    lastStage = s;
    lastFraction = f;
    send(post, { type: 'progress', job, phase, stage: s, fraction: f });
  };
}

/**
 * The worker's side of the page's messages: `ready` resolves to {api, trap} (the own-data module's
 * exports, and what a request's `trap` flag calls: a deliberate trap, testhooks.js) once it has loaded, or to null (`failure()` saying why); `post(reply)` posts to the
 * page; `pause()` resolves once the messages already queued for the worker have been handled.
 * Jobs run one after the other; a newer job or a 'cancel' makes the job in progress stop before
 * its next phase ('cancelled'). After a trap the module instance is dead: every later job is
 * answered with a trap too. Returns the handler of one message (it never throws) and `idle()`,
 * which resolves once every job so far has ended, and `keys()`, the data sets held.
 */
export function createOwnHandler({ ready, post, pause = () => Promise.resolve(), failure = () => '' }) {
  let wanted = null; // the newest job asked for (null once cancelled)
  let trapped = false;
  let queue = Promise.resolve();
  const datasets = new Map(); // key → {dataset, last: JSON text of the request of its last result}

  /** Runs `fn` on the module; a refusal or a trap becomes an error reply (returns its kind). */
  function attempt(job, fn) {
    try {
      return { value: fn() };
    } catch (e) {
      if (isTrap(e)) trapped = true;
      return { kind: send(post, errorReply(job, isTrap(e) ? 'trap' : 'failed', e)) };
    }
  }

  /** The data set `key` and the validation data set, or an error reply's kind. */
  function lookup(job, key, validationKey) {
    const entry = datasets.get(key);
    if (!entry) return { kind: send(post, errorReply(job, 'missing', `no data set ${key} in this worker`)) };
    if (validationKey === null) return { entry, validation: null };
    const v = datasets.get(validationKey);
    if (!v) return { kind: send(post, errorReply(job, 'missing', `no data set ${validationKey} in this worker`)) };
    return { entry, validation: v.dataset };
  }

  /** One run of `request` on `entry` (with the validation data set, if any). */
  function run(entry, validation, request, progress, validationKey) {
    const out = validation ? entry.dataset.identifyWith(request, validation, progress) : entry.dataset.identify(request, progress);
    // The export reuses this result only for the same request on the same validation data.
    entry.last = JSON.stringify([request, validationKey]);
    return out;
  }

  /** Handles a checked job (the loaded module in `api`). */
  async function runJob({ api, trap = noTrap }, r) {
    const { job } = r;
    if (r.type === 'load') {
      // The module's limit, before the text is copied into its memory: a string's length in
      // UTF-16 units is at most its length in UTF-8 bytes, so a longer one is surely too large
      // (a shorter one that is too large in bytes is refused by the module, naming the file).
      const size = typeof r.text === 'string' ? r.text.length : r.text.size;
      const maxBytes = api.datasetMaxBytes();
      if (size > maxBytes) {
        const unit = typeof r.text === 'string' ? 'characters' : 'bytes';
        const name = r.name || 'data';
        return send(post, errorReply(job, 'failed', refusal(name, `${name} is too large: ${size} ${unit}, more than the limit of ${maxBytes / (1024 * 1024)} MiB; use a shorter record`, `${size}`)));
      }
      // A file is read here, not on the page: decoding 15 MB of text takes a hundred milliseconds.
      let text = r.text;
      if (typeof text !== 'string') {
        try {
          text = await text.text();
        } catch (e) {
          return send(post, errorReply(job, 'failed', `${r.name} could not be read: ${messageOf(e)}`));
        }
      }
      const parsed = attempt(job, () => {
        const dataset = api.parseDataset(text, r.name, r.delimiter);
        return { dataset, summary: dataset.summary() };
      });
      if (!parsed.value) return parsed.kind;
      datasets.get(r.key)?.dataset.free();
      datasets.set(r.key, { dataset: parsed.value.dataset, last: null });
      return send(post, { type: 'loaded', job, key: r.key, summary: parsed.value.summary });
    }
    const found = lookup(job, r.key, r.validationKey);
    if (!found.entry) return found.kind;
    const { entry, validation } = found;
    if (r.type === 'export') {
      const text = attempt(job, () => {
        if (entry.last !== JSON.stringify([r.request, r.validationKey]) || !entry.dataset.hasResult()) run(entry, validation, r.request, undefined, r.validationKey);
        return entry.dataset.resultJson();
      });
      return text.value === undefined ? text.kind : send(post, { type: 'json', job, text: text.value });
    }
    if (r.trap) {
      const t = attempt(job, () => trap());
      if (t.kind) return t.kind;
    }
    // A bootstrap setting out of range is left to the module to refuse (naming it) in one run.
    const twoPhases = wantsSecondPhase(r.request) && resamplesInRange(r.request, api);
    const phases = twoPhases ? [identificationOnly(r.request), r.request] : [r.request];
    for (let i = 0; i < phases.length; i++) {
      if (i > 0) {
        await pause();
        if (wanted !== job) return send(post, { type: 'cancelled', job });
      }
      const out = attempt(job, () => {
        // Phase 1 never sees the validation record: its request asks for no validation.
        const result = run(entry, i === phases.length - 1 ? validation : null, phases[i], progressPoster(post, job, i + 1), i === phases.length - 1 ? r.validationKey : null);
        return { result, charts: entry.dataset.charts() };
      });
      if (!out.value) return out.kind;
      send(post, { type: 'result', job, final: i === phases.length - 1, result: out.value.result, charts: out.value.charts });
    }
    return 'result';
  }

  /** Queues a checked job. */
  function enqueue(request) {
    wanted = request.job;
    queue = queue.then(async () => {
      const loaded = await ready;
      if (!loaded) return send(post, errorReply(request.job, 'unavailable', `the computation engine did not load: ${failure()}`));
      if (trapped) return send(post, errorReply(request.job, 'trap', 'the computation engine of this worker crashed earlier'));
      // A load is never skipped: a later job may need its data set.
      if (wanted !== request.job && request.type !== 'load') return send(post, { type: 'cancelled', job: request.job });
      return runJob(loaded, request);
    }).catch((e) => {
      // Only posting can throw here; the chain must go on for the next job all the same.
      console.error('ddpp: the own-data worker could not answer', e);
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
    const r = read.request;
    if (r.type === 'cancel') {
      if (wanted === r.job) wanted = null;
      return;
    }
    if (r.type === 'drop') {
      queue = queue.then(() => {
        const entry = datasets.get(r.key);
        datasets.delete(r.key);
        try {
          entry?.dataset.free();
        } catch {
          // A trapped instance: nothing to free.
        }
      });
      return;
    }
    enqueue(r);
  }

  return { onMessage, idle: () => queue, keys: () => [...datasets.keys()] };
}

/** Posts a reply; when posting fails (a value cannot be cloned), posts an error instead. Returns the reply's kind. */
function send(post, reply) {
  const kind = reply.type === 'error' ? reply.reason : reply.type;
  try {
    post(reply);
    return kind;
  } catch (e) {
    if (reply.type === 'error') return kind;
    try {
      post(errorReply(reply.job, 'failed', `the reply could not be sent: ${messageOf(e)}`));
    } catch {
      // The channel itself is gone; the page notices the worker's silence or its error event.
    }
    return 'failed';
  }
}

/** Reads a worker's reply on the page (own properties only); returns it normalised, or null when it is malformed. */
export function readReply(message) {
  if (!isObject(message)) return null;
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
    const phase = own(message, 'phase');
    const stage = own(message, 'stage');
    const fraction = own(message, 'fraction');
    if ((phase !== 1 && phase !== 2) || typeof stage !== 'string' || typeof fraction !== 'number' || !(fraction >= 0 && fraction <= 1)) return null;
    return { type, job, phase, stage, fraction };
  }
  if (type === 'loaded') {
    const key = wholeOf(message, 'key');
    const summary = own(message, 'summary');
    if (key === null || !isObject(summary) || !Array.isArray(own(summary, 'columns')) || !isObject(own(summary, 'suggestion'))) return null;
    return { type, job, key, summary };
  }
  if (type === 'json') {
    const text = own(message, 'text');
    return typeof text === 'string' ? { type, job, text } : null;
  }
  if (type !== 'result') return null;
  const final = own(message, 'final');
  const result = own(message, 'result');
  const charts = own(message, 'charts');
  if (typeof final !== 'boolean' || !isObject(result) || !isObject(charts)) return null;
  if (!Array.isArray(own(result, 'estimators')) || !isObject(own(result, 'data')) || !isObject(own(charts, 'poleMap')) || !Array.isArray(own(charts, 'residuals'))) return null;
  return { type, job, final, result, charts };
}
