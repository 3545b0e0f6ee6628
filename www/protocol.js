// The studies' protocol, shared by the page (studies.js) and its Web Workers (worker.js): how a
// study is checked and split into chunks of seeds, the messages between the two sides, and the
// worker's handler that runs one chunk with the module's API. Pure functions: no DOM, no timers.
//
// Page → worker (one chunk of one study):
//   {type: 'montecarlo', study, chunk, config, vary, from, to}
//   {type: 'sweep', study, chunk, config, axis, values, from, to}
// Worker → page (exactly one reply per request, in the order the requests arrived):
//   {type: 'result', study, chunk, from, to, records}   records: [record] (Monte Carlo) or one
//                                                       record per value (sweep), each
//                                                       {solves, labels, poleCounts, indices,
//                                                       failedRuns, data: Float64Array}; the
//                                                       data buffers are transferred
//   {type: 'error', study, chunk, reason, message}      reason: 'malformed' (the request was
//                                                       not valid), 'failed' (the module refused
//                                                       it, e.g. a bad setting), 'trap' (the
//                                                       module trapped: this worker's instance
//                                                       is dead, replace the worker),
//                                                       'unavailable' (the module did not load)
// and, once, when the worker has loaded its module instance or failed to:
//   {type: 'ready'}  or  {type: 'unavailable', message}
//
// Seed j of a study is seed index j of the module (run j varies the seed to j, as the CLI does),
// so chunk boundaries never change the numbers: only the order in which chunks are merged could
// (the pole clouds keep the first seeds), and the page merges them in seed order (InOrder).

import { isTrap } from './engine.js';
import { schema } from './schema.js';
import { own, isObject, isWhole, describe, messageOf, invalid, refusal, errorReplyOf, readErrorData } from './wire.js';

/** Reply reasons of an error message. */
export const REASONS = Object.freeze(['malformed', 'failed', 'trap', 'unavailable']);

/** The module's limits of a study (schema().studies: maxSeeds, maxValues, maxSweepRuns (values × seeds of one sweep: the main thread's accumulator keeps ~0.4 KB per run), maxSeedIndex, vary, axes). */
export function studyLimits() {
  return schema().studies;
}

/**
 * Target runs of the pipeline per chunk, by what a run costs: a noise-only run reuses the chunk's
 * simulation (~1 ms per seed after ~6 ms for the simulation, so 50 seeds keep that overhead near
 * 10 %), every other run re-simulates (~3–4 ms), and a sweep runs every value at each seed.
 */
const RUNS_PER_CHUNK = { noise: 50, simulate: 10, sweep: 100 };
/** Chunks per worker at least, so that uneven chunks balance out at the end. */
const CHUNKS_PER_WORKER = 4;

/** Checks the seed count of a study; returns it or throws an Error naming `seeds`. */
export function checkSeeds(seeds) {
  const { maxSeeds } = studyLimits();
  if (!isWhole(seeds, 1, maxSeeds)) throw invalid('seeds', `must be a whole number from 1 to ${maxSeeds} (got ${describe(seeds)})`, seeds);
  return seeds;
}

/** True for an array or a typed array of numbers (noiseValues gives a Float64Array). */
function isList(x) {
  return Array.isArray(x) || x instanceof Float64Array || x instanceof Float32Array || x instanceof Int32Array || x instanceof Uint32Array;
}

/** Checks the values of a sweep along `axis`; returns them as a new plain array or throws an Error naming `values`. */
export function checkValues(axis, values) {
  const { maxValues, maxSeedIndex } = studyLimits();
  if (!isList(values) || values.length < 1 || values.length > maxValues) {
    const got = isList(values) ? `${values.length} values` : describe(values);
    throw invalid('values', `must be a list of 1 to ${maxValues} numbers (got ${got})`, got);
  }
  const copy = Array.from(values);
  copy.forEach((x, i) => {
    const ok = axis === 'prefilterOrder' ? isWhole(x, 1, maxSeedIndex) : typeof x === 'number' && Number.isFinite(x) && x > 0;
    if (!ok) throw invalid(`values[${i}]`, `must be ${axis === 'prefilterOrder' ? 'a whole prefilter order of at least 1' : 'a positive noise factor'} (got ${describe(x)})`, describe(x));
  });
  return copy;
}

/** Checks a study's options and returns the study ({kind, config, seeds, vary} or {kind, config, axis, values, seeds}); throws an Error naming the bad option. */
export function normalizeStudy(kind, options) {
  if (!isObject(options)) throw refusal('options', `the ${kind} options must be an object`, describe(options));
  const config = own(options, 'config') ?? {};
  if (!isObject(config)) throw invalid('config', `must be an object (got ${describe(config)})`, describe(config));
  const { vary: varies, axes } = studyLimits();
  if (kind === 'montecarlo') {
    const vary = own(options, 'vary') ?? 'noise';
    if (!varies.includes(vary)) throw invalid('vary', `must be ${oneOf(varies)} (got ${describe(vary)})`, describe(vary));
    return { kind, config, seeds: checkSeeds(own(options, 'seeds') ?? 200), vary };
  }
  if (kind === 'sweep') {
    const axis = own(options, 'axis');
    if (!axes.includes(axis)) throw invalid('axis', `must be ${oneOf(axes)} (got ${describe(axis)})`, describe(axis));
    const study = { kind, config, axis, values: checkValues(axis, own(options, 'values')), seeds: checkSeeds(own(options, 'seeds') ?? 100) };
    const { maxSweepRuns } = studyLimits();
    if (study.values.length * study.seeds > maxSweepRuns) {
      throw refusal('seeds', `a sweep may run at most ${maxSweepRuns} experiments, values × seeds (got ${study.values.length} × ${study.seeds}): use fewer seeds or values`, `${study.values.length} × ${study.seeds}`);
    }
    return study;
  }
  throw refusal('kind', `unknown study ${describe(kind)}`, describe(kind));
}

/** "a, b or c". */
function oneOf(names) {
  return names.length > 1 ? `${names.slice(0, -1).join(', ')} or ${names.at(-1)}` : names.join('');
}

/** Seeds per chunk for `study` on `workers` workers: a few milliseconds of work, at least a few chunks per worker. */
export function chunkSize(study, workers = 1) {
  let target;
  if (study.kind === 'sweep') target = Math.floor(RUNS_PER_CHUNK.sweep / study.values.length);
  else target = study.vary === 'noise' ? RUNS_PER_CHUNK.noise : RUNS_PER_CHUNK.simulate;
  const balance = Math.ceil(study.seeds / (CHUNKS_PER_WORKER * Math.max(1, workers)));
  return Math.max(1, Math.min(target, balance));
}

/** Splits seeds 0 … total−1 into consecutive chunks {index, from, to} (to exclusive) of at most `size` seeds. */
export function planChunks(total, size) {
  const { maxSeedIndex } = studyLimits();
  if (!isWhole(total, 0, maxSeedIndex) || !isWhole(size, 1, maxSeedIndex)) throw new Error(`cannot plan ${describe(total)} seeds in chunks of ${describe(size)}`);
  const chunks = [];
  for (let from = 0; from < total; from += size) chunks.push({ index: chunks.length, from, to: Math.min(total, from + size) });
  return chunks;
}

/** The request message for one chunk of study number `studyId`. */
export function chunkMessage(studyId, study, chunk) {
  const base = { type: study.kind, study: studyId, chunk: chunk.index, config: study.config, from: chunk.from, to: chunk.to };
  return study.kind === 'sweep' ? { ...base, axis: study.axis, values: study.values } : { ...base, vary: study.vary };
}

/** The study and chunk numbers of a message, each null unless it is a whole number. */
export function messageIds(message) {
  const study = own(message, 'study');
  const chunk = own(message, 'chunk');
  return { study: isWhole(study, 0, Number.MAX_SAFE_INTEGER) ? study : null, chunk: isWhole(chunk, 0, Number.MAX_SAFE_INTEGER) ? chunk : null };
}

/** Reads a request (own properties only); returns {request} or {error, study, chunk}: `error` an Error naming the field (see wire.js invalid()). */
export function readRequest(message) {
  if (!isObject(message)) return { error: refusal('request', `a request must be an object (got ${describe(message)})`, describe(message)), study: null, chunk: null };
  const study = own(message, 'study');
  const chunk = own(message, 'chunk');
  const ids = messageIds(message);
  const fail = (field, what, value) => ({ error: invalid(field, what, describe(value)), ...ids });
  const type = own(message, 'type');
  if (type !== 'montecarlo' && type !== 'sweep') return { error: refusal('type', `unknown request type ${describe(type)}`, describe(type)), ...ids };
  if (ids.study === null) return fail('study', `must be a whole number (got ${describe(study)})`, study);
  if (ids.chunk === null) return fail('chunk', `must be a whole number (got ${describe(chunk)})`, chunk);
  const config = own(message, 'config');
  if (!isObject(config)) return fail('config', `must be an object (got ${describe(config)})`, config);
  const from = own(message, 'from');
  const to = own(message, 'to');
  const { maxSeeds, maxSeedIndex, vary: varies, axes } = studyLimits();
  if (!isWhole(from, 0, maxSeedIndex) || !isWhole(to, 0, maxSeedIndex) || to <= from || to - from > maxSeeds) {
    return { error: invalid('from', `and to must be seed indices with from < to and at most ${maxSeeds} seeds (got ${describe(from)}, ${describe(to)})`, `${describe(from)}, ${describe(to)}`), ...ids };
  }
  const request = { type, ...ids, config, from, to };
  if (type === 'montecarlo') {
    const vary = own(message, 'vary');
    if (!varies.includes(vary)) return fail('vary', `must be ${oneOf(varies)} (got ${describe(vary)})`, vary);
    return { request: { ...request, vary } };
  }
  const axis = own(message, 'axis');
  if (!axes.includes(axis)) return fail('axis', `must be ${oneOf(axes)} (got ${describe(axis)})`, axis);
  try {
    return { request: { ...request, axis, values: checkValues(axis, own(message, 'values')) } };
  } catch (e) {
    return { error: e, ...ids };
  }
}

/** Runs one checked request with the module's API; returns its records (one, or one per value). */
export function runRequest(api, request) {
  if (request.type === 'montecarlo') return [api.runSeeds(request.config, request.vary, request.from, request.to)];
  return Array.from(api.sweepChunk(request.config, request.axis, request.values, request.from, request.to));
}

/** The transfer list of records: each record's data buffer, once. */
export function transferList(records) {
  const buffers = new Set();
  for (const r of records) {
    const data = own(r, 'data');
    if (data instanceof Float64Array) buffers.add(data.buffer);
  }
  return [...buffers];
}

/** An error reply: `error` an exception (its message, code, field and value go with it) or a message. */
export function errorReply(study, chunk, reason, error) {
  return errorReplyOf({ study, chunk }, reason, error);
}

/**
 * The worker's handler: checks `message`, runs its chunk with `api` and calls `post(reply,
 * transfer)` exactly once, transferring the records' buffers. Never throws: a malformed request,
 * a refusal by the module and a trap of the module (reason 'trap': replace this worker) are
 * replies. Returns the reply's reason ('result' when it worked).
 */
export function handleMessage(api, message, post) {
  let read;
  try {
    read = readRequest(message);
  } catch (e) {
    read = { error: `the request could not be read: ${messageOf(e)}`, study: null, chunk: null };
  }
  if (read.error !== undefined) return send(post, errorReply(read.study, read.chunk, 'malformed', read.error));
  const { request } = read;
  let records;
  try {
    records = runRequest(api, request);
  } catch (e) {
    const reason = isTrap(e) ? 'trap' : 'failed';
    return send(post, errorReply(request.study, request.chunk, reason, e));
  }
  const reply = { type: 'result', study: request.study, chunk: request.chunk, from: request.from, to: request.to, records };
  return send(post, reply, transferList(records));
}

/** Posts a reply; when posting fails (e.g. a value cannot be cloned), posts an error instead. Returns the reply's reason. */
function send(post, reply, transfer = []) {
  try {
    post(reply, transfer);
    return reply.type === 'result' ? 'result' : reply.reason;
  } catch (e) {
    if (reply.type !== 'result') return reply.reason; // nothing more can be said
    const error = errorReply(reply.study, reply.chunk, 'failed', `the result could not be sent: ${messageOf(e)}`);
    try {
      post(error, []);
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
  const ids = messageIds(message);
  if (type === 'error') {
    const reason = own(message, 'reason');
    return REASONS.includes(reason) ? { type, ...ids, reason, message: String(own(message, 'message') ?? ''), ...readErrorData(message) } : null;
  }
  if (type !== 'result' || ids.study === null || ids.chunk === null) return null;
  const records = own(message, 'records');
  if (!Array.isArray(records) || records.length === 0 || !records.every((r) => own(r, 'data') instanceof Float64Array)) return null;
  return { type, ...ids, from: own(message, 'from'), to: own(message, 'to'), records };
}

/** Releases values pushed under consecutive indices 0, 1, 2, … in index order, whatever order they arrive in. */
export class InOrder {
  /** An empty buffer expecting index 0 first. */
  constructor() {
    this.next = 0;
    this.waiting = new Map();
  }

  /** Adds the value of `index`; returns the values now releasable, in order (empty when an earlier index is missing). */
  push(index, value) {
    if (!isWhole(index, this.next, Number.MAX_SAFE_INTEGER) || this.waiting.has(index)) throw new Error(`index ${describe(index)} was already released or is pending`);
    this.waiting.set(index, value);
    const out = [];
    while (this.waiting.has(this.next)) {
      out.push(this.waiting.get(this.next));
      this.waiting.delete(this.next);
      this.next += 1;
    }
    return out;
  }

  /** How many values wait for an earlier index. */
  get pending() {
    return this.waiting.size;
  }
}
