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

/** Most seeds of one study (the module's and the CLI's limit). */
export const MAX_SEEDS = 10000;
/** Most values of one sweep (the module's limit). */
export const MAX_VALUES = 200;
/**
 * Most runs (values × seeds) of one sweep: the main thread keeps ~0.9 KB per run and the sweep's
 * summary copies it all, so 100 000 runs already take ~180 MB of the module's memory (and ~45 s
 * on two cores); the module's limits (200 values, 10 000 seeds) would allow 2 million runs,
 * which would exhaust its memory and trap the page's instance.
 */
export const MAX_SWEEP_RUNS = 100000;
/** Largest seed index the module takes (u32). */
export const MAX_SEED_INDEX = 4294967295;
/** Which seed a Monte Carlo study varies. */
export const VARY = Object.freeze(['noise', 'excitation', 'both']);
/** What a sweep moves. */
export const AXES = Object.freeze(['prefilterOrder', 'noiseScale']);
/** Reply reasons of an error message. */
export const REASONS = Object.freeze(['malformed', 'failed', 'trap', 'unavailable']);
/** The module exports the studies use. */
export const STUDY_EXPORTS = Object.freeze(['runSeeds', 'sweepChunk', 'noiseValues', 'MonteCarlo', 'Sweep', 'validateConfig', 'trapForTesting']);

/**
 * Target runs of the pipeline per chunk, by what a run costs: a noise-only run reuses the chunk's
 * simulation (~1 ms per seed after ~6 ms for the simulation, so 50 seeds keep that overhead near
 * 10 %), every other run re-simulates (~3–4 ms), and a sweep runs every value at each seed.
 */
const RUNS_PER_CHUNK = { noise: 50, simulate: 10, sweep: 100 };
/** Chunks per worker at least, so that uneven chunks balance out at the end. */
const CHUNKS_PER_WORKER = 4;

/** True for a plain, non-null, non-array object. */
function isObject(x) {
  return x !== null && typeof x === 'object' && !Array.isArray(x);
}

/** The own property `key` of `obj`, or undefined (never an inherited one). */
export function own(obj, key) {
  return isObject(obj) && Object.hasOwn(obj, key) ? obj[key] : undefined;
}

/** True for a whole number in [low, high]. */
function isWhole(x, low, high) {
  return typeof x === 'number' && Number.isSafeInteger(x) && x >= low && x <= high;
}

/** A short, safe description of a value for an error message. */
function describe(x) {
  if (typeof x === 'string') return JSON.stringify(x.length > 40 ? `${x.slice(0, 40)}…` : x);
  if (typeof x === 'number' || typeof x === 'boolean' || x === null || x === undefined) return String(x);
  if (Array.isArray(x)) return 'an array';
  return typeof x === 'object' ? 'an object' : `a ${typeof x}`;
}

/** Checks the seed count of a study; returns it or throws an Error naming `seeds`. */
export function checkSeeds(seeds) {
  if (!isWhole(seeds, 1, MAX_SEEDS)) throw new Error(`seeds must be a whole number from 1 to ${MAX_SEEDS} (got ${describe(seeds)})`);
  return seeds;
}

/** True for an array or a typed array of numbers (noiseValues gives a Float64Array). */
function isList(x) {
  return Array.isArray(x) || x instanceof Float64Array || x instanceof Float32Array || x instanceof Int32Array || x instanceof Uint32Array;
}

/** Checks the values of a sweep along `axis`; returns them as a new plain array or throws an Error naming `values`. */
export function checkValues(axis, values) {
  if (!isList(values) || values.length < 1 || values.length > MAX_VALUES) {
    throw new Error(`values must be a list of 1 to ${MAX_VALUES} numbers (got ${isList(values) ? `${values.length} values` : describe(values)})`);
  }
  const copy = Array.from(values);
  copy.forEach((x, i) => {
    const ok = axis === 'prefilterOrder' ? isWhole(x, 1, MAX_SEED_INDEX) : typeof x === 'number' && Number.isFinite(x) && x > 0;
    if (!ok) throw new Error(`values[${i}] must be ${axis === 'prefilterOrder' ? 'a whole prefilter order of at least 1' : 'a positive noise factor'} (got ${describe(x)})`);
  });
  return copy;
}

/** Checks a study's options and returns the study ({kind, config, seeds, vary} or {kind, config, axis, values, seeds}); throws an Error naming the bad option. */
export function normalizeStudy(kind, options) {
  if (!isObject(options)) throw new Error(`the ${kind} options must be an object`);
  const config = own(options, 'config') ?? {};
  if (!isObject(config)) throw new Error('config must be an object');
  if (kind === 'montecarlo') {
    const vary = own(options, 'vary') ?? 'noise';
    if (!VARY.includes(vary)) throw new Error(`vary must be noise, excitation or both (got ${describe(vary)})`);
    return { kind, config, seeds: checkSeeds(own(options, 'seeds') ?? 200), vary };
  }
  if (kind === 'sweep') {
    const axis = own(options, 'axis');
    if (!AXES.includes(axis)) throw new Error(`axis must be prefilterOrder or noiseScale (got ${describe(axis)})`);
    const study = { kind, config, axis, values: checkValues(axis, own(options, 'values')), seeds: checkSeeds(own(options, 'seeds') ?? 100) };
    if (study.values.length * study.seeds > MAX_SWEEP_RUNS) {
      throw new Error(`a sweep may run at most ${MAX_SWEEP_RUNS} experiments, values × seeds (got ${study.values.length} × ${study.seeds}): use fewer seeds or values`);
    }
    return study;
  }
  throw new Error(`unknown study ${describe(kind)}`);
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
  if (!isWhole(total, 0, MAX_SEED_INDEX) || !isWhole(size, 1, MAX_SEED_INDEX)) throw new Error(`cannot plan ${describe(total)} seeds in chunks of ${describe(size)}`);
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

/** Reads a request (own properties only); returns {request} or {error, study, chunk} naming what is wrong. */
export function readRequest(message) {
  if (!isObject(message)) return { error: `a request must be an object (got ${describe(message)})`, study: null, chunk: null };
  const study = own(message, 'study');
  const chunk = own(message, 'chunk');
  const ids = messageIds(message);
  const fail = (error) => ({ error, ...ids });
  const type = own(message, 'type');
  if (type !== 'montecarlo' && type !== 'sweep') return fail(`unknown request type ${describe(type)}`);
  if (ids.study === null) return fail(`study must be a whole number (got ${describe(study)})`);
  if (ids.chunk === null) return fail(`chunk must be a whole number (got ${describe(chunk)})`);
  const config = own(message, 'config');
  if (!isObject(config)) return fail(`config must be an object (got ${describe(config)})`);
  const from = own(message, 'from');
  const to = own(message, 'to');
  if (!isWhole(from, 0, MAX_SEED_INDEX) || !isWhole(to, 0, MAX_SEED_INDEX) || to <= from || to - from > MAX_SEEDS) {
    return fail(`from and to must be seed indices with from < to and at most ${MAX_SEEDS} seeds (got ${describe(from)}, ${describe(to)})`);
  }
  const request = { type, ...ids, config, from, to };
  if (type === 'montecarlo') {
    const vary = own(message, 'vary');
    if (!VARY.includes(vary)) return fail(`vary must be noise, excitation or both (got ${describe(vary)})`);
    return { request: { ...request, vary } };
  }
  const axis = own(message, 'axis');
  if (!AXES.includes(axis)) return fail(`axis must be prefilterOrder or noiseScale (got ${describe(axis)})`);
  try {
    return { request: { ...request, axis, values: checkValues(axis, own(message, 'values')) } };
  } catch (e) {
    return fail(e.message);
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

/** An error reply. */
export function errorReply(study, chunk, reason, message) {
  return { type: 'error', study, chunk, reason, message: String(message) };
}

/** The message of an exception, as text. */
function messageOf(e) {
  return typeof e?.message === 'string' ? e.message : String(e);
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
    return send(post, errorReply(request.study, request.chunk, reason, messageOf(e)));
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
    return REASONS.includes(reason) ? { type, ...ids, reason, message: String(own(message, 'message') ?? '') } : null;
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

/**
 * `engine` (what engine.js's loadEngine() resolved to) with the study exports of the same module
 * instance added. engine.js passes on only the names the page used before the studies existed,
 * so the rest are taken from the same glue module record: the URL loadEngine imported for that
 * generation, already initialised (importing it again gives the same instance, not a new one).
 */
export async function studyApi(engine) {
  if (STUDY_EXPORTS.every((name) => typeof own(engine, name) === 'function')) return engine;
  const generation = own(engine, 'generation');
  if (!isWhole(generation, 1, Number.MAX_SAFE_INTEGER)) throw new Error('studyApi needs the exports that loadEngine() resolved to');
  const url = new URL('../pkg/ddpp.js', import.meta.url);
  if (generation > 1) url.search = `?instance=${generation}`;
  const mod = await import(url.href);
  const api = { ...engine };
  for (const name of STUDY_EXPORTS) {
    const value = own(engine, name) ?? (Object.hasOwn(mod, name) ? mod[name] : undefined);
    if (typeof value !== 'function') throw new Error(`the module has no ${name} export: pkg/ is older than the studies`);
    api[name] = value;
  }
  return Object.freeze(api);
}
