// The studies' protocol (www/protocol.js) against the real module in node:
//   node --test tests/node/
// The chunk planner covers every seed once, in order; the worker's handler, fed messages
// directly, returns records that merged in any order give the summary of one call over every
// seed (to the last bit); malformed messages and traps are replies, never exceptions.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import {
  planChunks, chunkSize, normalizeStudy, chunkMessage, readRequest, handleMessage, readReply, transferList, InOrder,
} from '../../www/protocol.js';
import { installSchema } from '../../www/schema.js';

const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');
const api = await import(path.join(ROOT, 'pkg', 'ddpp.js'));
api.initSync({ module: fs.readFileSync(path.join(ROOT, 'pkg', 'ddpp_bg.wasm')) });
const config = api.defaults();
const { maxSeeds: MAX_SEEDS, maxValues: MAX_VALUES, maxSweepRuns: MAX_SWEEP_RUNS } = installSchema(api.schema()).studies;

/** A deterministic pseudo-random generator (for shuffles). */
function rng(seed) {
  let s = seed >>> 0;
  return () => {
    s = (s + 0x6d2b79f5) >>> 0;
    let t = s;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

/** A shuffled copy of `xs`. */
function shuffle(xs, seed) {
  const r = rng(seed);
  const out = [...xs];
  for (let i = out.length - 1; i > 0; i--) {
    const j = Math.floor(r() * (i + 1));
    [out[i], out[j]] = [out[j], out[i]];
  }
  return out;
}

/** Runs every chunk of `study` through the handler; returns the replies with their transfer lists. */
function runChunks(study, size, studyId = 7) {
  const replies = [];
  for (const chunk of planChunks(study.seeds, size)) {
    const reason = handleMessage(api, chunkMessage(studyId, study, chunk), (reply, transfer) => replies.push({ reply, transfer }));
    assert.equal(reason, 'result');
  }
  return replies;
}

/** Every number of a summary's quantiles, with its path, in a fixed order. */
function quantileNumbers(summary) {
  const out = [];
  const walk = (x, at) => {
    if (x === null || typeof x !== 'object') return void out.push([at, x]);
    for (const [k, v] of Object.entries(x)) if (k !== 'cloud') walk(v, `${at}.${k}`);
  };
  walk(summary.solves ?? summary.points, '');
  return out;
}

/** The pole clouds of a Monte Carlo summary as sorted lists of "re,im" (a multiset per subsystem). */
function cloudSets(summary) {
  return summary.solves.map((s) => s.subsystems.map((sub) => sub.cloud.map((z) => `${z[0]},${z[1]}`).sort()));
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

/** What the page receives of a reply: a structured clone moving the transfer list, as postMessage does (on a copy, so that each reply can be delivered again). */
function deliver({ reply }) {
  const copy = structuredClone(reply);
  return structuredClone(copy, { transfer: transferList(copy.records) });
}

/** Asserts two numbers are the same double (NaN equal to NaN). */
function sameBits(a, b, where) {
  assert.ok(Object.is(a, b), `${where}: ${a} !== ${b}`);
}

test('planChunks covers every seed exactly once, in order, for many (K, chunk) pairs', () => {
  const totals = [0, 1, 2, 3, 7, 10, 24, 25, 26, 60, 99, 100, 101, 199, 200, 201, 999, 1000, 1001, 4999, 10000];
  const sizes = [1, 2, 3, 4, 7, 10, 16, 24, 25, 26, 100, 999, 10000, 20000];
  for (const total of totals) {
    for (const size of sizes) {
      const chunks = planChunks(total, size);
      const seeds = chunks.flatMap((c) => Array.from({ length: c.to - c.from }, (_, i) => c.from + i));
      assert.deepEqual(seeds, Array.from({ length: total }, (_, i) => i), `K ${total}, chunk ${size}`);
      chunks.forEach((c, i) => {
        assert.equal(c.index, i);
        assert.ok(c.to > c.from && c.to - c.from <= size, `K ${total}, chunk ${size}: ${c.from}..${c.to}`);
        if (i > 0) assert.equal(c.from, chunks[i - 1].to);
      });
      assert.equal(chunks.length, Math.ceil(total / size));
    }
  }
  for (const [total, size] of [[-1, 5], [5, 0], [2.5, 1], [5, 1.5], [NaN, 1], [5, Infinity], ['5', 1]]) {
    assert.throws(() => planChunks(total, size), /cannot plan/);
  }
});

test('chunkSize gives a few seeds per chunk and at least a few chunks per worker', () => {
  for (const workers of [1, 2, 4, 8]) {
    for (const seeds of [1, 5, 60, 200, 1000, 10000]) {
      for (const vary of ['noise', 'excitation', 'both']) {
        const n = chunkSize({ kind: 'montecarlo', seeds, vary }, workers);
        assert.ok(Number.isInteger(n) && n >= 1 && n <= (vary === 'noise' ? 50 : 10), `${vary} ${seeds} on ${workers}: ${n}`);
        if (seeds >= 4 * workers * n) assert.ok(Math.ceil(seeds / n) >= 4 * workers);
      }
      for (const m of [1, 8, 50, 200]) {
        const n = chunkSize({ kind: 'sweep', seeds, values: Array(m).fill(1) }, workers);
        assert.ok(Number.isInteger(n) && n >= 1 && n * m <= Math.max(100, m), `sweep ${m} × ${seeds} on ${workers}: ${n}`);
      }
    }
  }
});

test('normalizeStudy fills the defaults and names a bad option', () => {
  assert.deepEqual(normalizeStudy('montecarlo', { config }), { kind: 'montecarlo', config, seeds: 200, vary: 'noise' });
  assert.deepEqual(normalizeStudy('sweep', { config, axis: 'prefilterOrder', values: [1, 2] }), { kind: 'sweep', config, axis: 'prefilterOrder', values: [1, 2], seeds: 100 });
  const bad = [
    ['montecarlo', { seeds: 0 }, /seeds must be a whole number from 1 to 10000 \(got 0\)/],
    ['montecarlo', { seeds: MAX_SEEDS + 1 }, /seeds/],
    ['montecarlo', { seeds: 2.5 }, /seeds/],
    ['montecarlo', { seeds: '20' }, /seeds.*"20"/],
    ['montecarlo', { vary: 'all' }, /vary must be noise, excitation or both/],
    ['montecarlo', { config: [] }, /config must be an object/],
    ['montecarlo', null, /options must be an object/],
    ['sweep', { axis: 'method', values: [1] }, /axis must be prefilterOrder or noiseScale/],
    ['sweep', { axis: 'prefilterOrder', values: [] }, /values must be a list of 1 to 200/],
    ['sweep', { axis: 'prefilterOrder', values: [1, 2.5] }, /values\[1\] must be a whole prefilter order/],
    ['sweep', { axis: 'noiseScale', values: [1, -1] }, /values\[1\] must be a positive noise factor/],
    ['sweep', { axis: 'noiseScale', values: Array(MAX_VALUES + 1).fill(1) }, /values must be a list/],
    ['sweep', { axis: 'prefilterOrder', values: Array.from({ length: 20 }, (_, i) => i + 1), seeds: 5001 }, /at most 100000 experiments, values × seeds \(got 20 × 5001\)/],
    ['table', {}, /unknown study/],
  ];
  for (const [kind, options, pattern] of bad) assert.throws(() => normalizeStudy(kind, options), pattern, JSON.stringify(options));
  assert.equal(normalizeStudy('sweep', { axis: 'noiseScale', values: Array(20).fill(1), seeds: MAX_SWEEP_RUNS / 20 }).seeds, 5000);
  // Inherited options are not read.
  assert.equal(normalizeStudy('montecarlo', Object.create({ seeds: 5 })).seeds, 200);
});

test('Monte Carlo chunks from the handler, merged in any order, give the summary of one call (noise seed)', () => {
  const study = normalizeStudy('montecarlo', { config, seeds: 60, vary: 'noise' });
  const whole = singleMonteCarlo('noise', 60);
  const replies = runChunks(study, 7);
  assert.equal(replies.length, 9);
  for (const { reply, transfer } of replies) {
    assert.equal(reply.type, 'result');
    assert.equal(reply.study, 7);
    assert.equal(reply.records.length, 1);
    assert.ok(reply.records[0].data instanceof Float64Array);
    assert.deepEqual(transfer, [reply.records[0].data.buffer], 'the data buffer is transferred');
    assert.deepEqual(reply.records[0].indices, Array.from({ length: reply.to - reply.from }, (_, i) => reply.from + i));
  }
  {
    // The transfer list moves the numbers: the sender's buffer is detached, the receiver has them.
    const { reply, transfer } = runChunks(study, 5)[0];
    const numbers = Array.from(reply.records[0].data);
    const received = structuredClone(reply, { transfer });
    assert.equal(reply.records[0].data.byteLength, 0);
    assert.deepEqual(Array.from(received.records[0].data), numbers);
  }
  for (const seed of [1, 2, 3, 4]) {
    const acc = new api.MonteCarlo(config, 'noise');
    const order = seed === 1 ? replies : shuffle(replies, seed);
    for (const posted of order) {
      const r = deliver(posted);
      acc.add(r.records[0], r.records[0].data);
    }
    const merged = acc.summary();
    acc.free();
    const a = quantileNumbers(merged);
    const b = quantileNumbers(whole);
    assert.equal(a.length, b.length);
    a.forEach(([at, x], i) => {
      assert.equal(at, b[i][0]);
      sameBits(x, b[i][1], at);
    });
    assert.deepEqual(cloudSets(merged), cloudSets(whole), 'the pole clouds hold the same points');
    assert.equal(merged.seeds, 60);
    if (seed === 1) assert.deepEqual(merged, whole, 'in seed order the whole summary is identical');
  }
});

test('merged through InOrder, chunks arriving in any order give exactly the single call\'s summary (both seeds)', () => {
  const study = normalizeStudy('montecarlo', { config, seeds: 23, vary: 'both' });
  const whole = singleMonteCarlo('both', 23);
  const replies = runChunks(study, 4);
  for (const seed of [5, 6]) {
    const acc = new api.MonteCarlo(config, 'both');
    const buffer = new InOrder();
    for (const posted of shuffle(replies, seed)) {
      const r = deliver(posted);
      for (const ready of buffer.push(r.chunk, r)) acc.add(ready.records[0], ready.records[0].data);
    }
    assert.equal(buffer.pending, 0);
    assert.deepEqual(acc.summary(), whole);
    acc.free();
  }
});

test('the excitation seed: chunks of one seed give the single call\'s summary', () => {
  const study = normalizeStudy('montecarlo', { config, seeds: 6, vary: 'excitation' });
  const acc = new api.MonteCarlo(config, 'excitation');
  for (const { reply } of runChunks(study, 1)) acc.add(reply.records[0], reply.records[0].data);
  assert.deepEqual(acc.summary(), singleMonteCarlo('excitation', 6));
  acc.free();
});

test('sweep chunks from the handler, merged in any order, give the summary of one call (M and noise axes)', () => {
  const cases = [
    ['prefilterOrder', [1, 2, 3, 4, 5, 6], 13, 3],
    ['noiseScale', api.noiseValues(0.5, 2, 3), 9, 2],
  ];
  for (const [axis, values, seeds, size] of cases) {
    const study = normalizeStudy('sweep', { config, axis, values, seeds });
    const whole = singleSweep(axis, values, seeds);
    const replies = runChunks(study, size);
    for (const { reply, transfer } of replies) {
      assert.equal(reply.records.length, values.length);
      assert.equal(transfer.length, values.length);
    }
    for (const seed of [1, 9]) {
      const acc = new api.Sweep(config, axis, values);
      for (const posted of shuffle(replies, seed)) {
        const r = deliver(posted);
        r.records.forEach((rec, i) => acc.add(i, rec, rec.data));
      }
      const merged = acc.summary();
      acc.free();
      // Quantiles do not depend on the order, and a sweep's summary has no pole clouds.
      assert.deepEqual(merged, whole, `${axis}, shuffle ${seed}`);
      quantileNumbers(merged).forEach(([at, x], i) => sameBits(x, quantileNumbers(whole)[i][1], at));
    }
    assert.equal(whole.seeds, seeds);
  }
});

test('malformed messages are answered with an error message, never an exception', () => {
  const good = { type: 'montecarlo', study: 1, chunk: 0, config, vary: 'noise', from: 0, to: 2 };
  const goodSweep = { type: 'sweep', study: 1, chunk: 0, config, axis: 'prefilterOrder', values: [1, 2], from: 0, to: 1 };
  const throwing = new Proxy({}, { getOwnPropertyDescriptor() { throw new Error('boom'); }, get() { throw new Error('boom'); } });
  const bad = [
    null, undefined, 42, 'montecarlo', [], true, {}, throwing,
    { type: 'table2', study: 1, chunk: 0 },
    { ...good, type: undefined },
    Object.create(good), // every field inherited, none own
    JSON.parse('{"__proto__": {"type": "montecarlo"}, "study": 1, "chunk": 0}'),
    { ...good, study: -1 }, { ...good, study: 1.5 }, { ...good, study: '1' },
    { ...good, chunk: null }, { ...good, chunk: NaN },
    { ...good, config: null }, { ...good, config: [] }, { ...good, config: 'defaults' },
    { ...good, from: 2, to: 2 }, { ...good, from: 3, to: 2 }, { ...good, from: -1 }, { ...good, from: 0.5 }, { ...good, to: 2 ** 32 },
    { ...good, from: 0, to: MAX_SEEDS + 1 }, { ...good, to: '2' },
    { ...good, vary: 'everything' }, { ...good, vary: undefined },
    { ...goodSweep, axis: 'order' }, { ...goodSweep, values: [] }, { ...goodSweep, values: [1, NaN] }, { ...goodSweep, values: '1,2' },
    { ...goodSweep, values: Array(MAX_VALUES + 1).fill(1) }, { ...goodSweep, axis: 'noiseScale', values: [0] }, { ...goodSweep, values: [0] },
  ];
  for (const message of bad) {
    const posted = [];
    let reason;
    assert.doesNotThrow(() => { reason = handleMessage(api, message, (reply, transfer) => posted.push({ reply, transfer })); });
    assert.equal(posted.length, 1, 'exactly one reply');
    const { reply, transfer } = posted[0];
    assert.equal(reason, 'malformed');
    assert.equal(reply.type, 'error');
    assert.equal(reply.reason, 'malformed');
    assert.equal(typeof reply.message, 'string');
    assert.ok(reply.message.length > 0);
    assert.deepEqual(transfer, []);
    assert.doesNotThrow(() => structuredClone(reply), 'the reply can be posted');
  }
  // The ids of a malformed request are echoed when they are whole numbers, else null.
  const replies = [];
  handleMessage(api, { ...good, study: 4, chunk: 9, vary: 'x' }, (r) => replies.push(r));
  handleMessage(api, { ...good, study: { evil: 1 }, chunk: '9', vary: 'x' }, (r) => replies.push(r));
  assert.deepEqual([replies[0].study, replies[0].chunk, replies[1].study, replies[1].chunk], [4, 9, null, null]);
  assert.match(replies[0].message, /vary must be noise, excitation or both/);
  // The good messages work (the bad ones differ from them in one field).
  for (const message of [good, goodSweep]) assert.equal(handleMessage(api, message, () => {}), 'result');
});

test('a setting the module refuses is a "failed" reply naming the field', () => {
  const posted = [];
  const bad = { ...config, experiment: { ...config.experiment, noiseScale: 1e308 } };
  handleMessage(api, { type: 'montecarlo', study: 2, chunk: 3, config: bad, vary: 'noise', from: 0, to: 2 }, (r) => posted.push(r));
  handleMessage(api, { type: 'montecarlo', study: 2, chunk: 4, config: { unknown: 1 }, vary: 'noise', from: 0, to: 2 }, (r) => posted.push(r));
  handleMessage(api, { type: 'sweep', study: 2, chunk: 5, config, axis: 'prefilterOrder', values: [1, 100000], from: 0, to: 1 }, (r) => posted.push(r));
  assert.deepEqual(posted.map((r) => [r.type, r.reason, r.study, r.chunk]), [['error', 'failed', 2, 3], ['error', 'failed', 2, 4], ['error', 'failed', 2, 5]]);
  assert.match(posted[0].message, /experiment\.noiseScale/);
  assert.match(posted[1].message, /unknown field `unknown`/);
  assert.match(posted[2].message, /prefilter/);
});

test('a trap of the module is reported as a trap; other exceptions as failures', () => {
  const message = { type: 'montecarlo', study: 3, chunk: 1, config, vary: 'noise', from: 0, to: 5 };
  const trapping = { runSeeds() { throw new WebAssembly.RuntimeError('unreachable'); }, sweepChunk() { throw new WebAssembly.RuntimeError('unreachable'); } };
  const throwing = { runSeeds() { throw new Error('something else'); }, sweepChunk() { throw new TypeError('nope'); } };
  const sweep = { type: 'sweep', study: 3, chunk: 2, config, axis: 'noiseScale', values: [1, 2], from: 0, to: 5 };
  for (const [fake, msg, want] of [[trapping, message, 'trap'], [trapping, sweep, 'trap'], [throwing, message, 'failed'], [throwing, sweep, 'failed']]) {
    const posted = [];
    assert.equal(handleMessage(fake, msg, (r, t) => posted.push([r, t])), want);
    assert.equal(posted.length, 1);
    const [reply, transfer] = posted[0];
    assert.deepEqual([reply.type, reply.reason, reply.study, reply.chunk], ['error', want, 3, msg.chunk]);
    assert.deepEqual(transfer, []);
    assert.match(reply.message, want === 'trap' ? /unreachable/ : /something else|nope/);
  }
});

test('a reply that cannot be posted becomes an error reply', () => {
  const posted = [];
  let calls = 0;
  const post = (reply, transfer) => {
    calls += 1;
    if (calls === 1) throw new DOMException('could not clone', 'DataCloneError');
    posted.push([reply, transfer]);
  };
  const reason = handleMessage(api, { type: 'montecarlo', study: 1, chunk: 0, config, vary: 'noise', from: 0, to: 1 }, post);
  assert.equal(reason, 'failed');
  assert.equal(posted[0][0].reason, 'failed');
  assert.match(posted[0][0].message, /could not be sent: could not clone/);
  // A post that always throws is survived too.
  assert.doesNotThrow(() => handleMessage(api, { type: 'x' }, () => { throw new Error('gone'); }));
});

test('readReply accepts the handler\'s replies and refuses malformed ones', () => {
  const replies = [];
  handleMessage(api, { type: 'montecarlo', study: 1, chunk: 0, config, vary: 'noise', from: 0, to: 1 }, (r) => replies.push(r));
  handleMessage(api, { type: 'nope', study: 1, chunk: 0 }, (r) => replies.push(r));
  assert.equal(readReply(replies[0]).type, 'result');
  assert.deepEqual(readReply(replies[1]), { type: 'error', study: 1, chunk: 0, reason: 'malformed', message: replies[1].message, code: 'invalid', field: 'type', value: '"nope"' });
  assert.deepEqual(readReply({ type: 'ready' }), { type: 'ready' });
  assert.equal(readReply({ type: 'unavailable', message: 'x' }).message, 'x');
  for (const bad of [null, 1, {}, { type: 'result', study: 1, chunk: 0, records: [] }, { type: 'result', study: 1, chunk: 0, records: [{ data: [1] }] },
    { type: 'error', study: 1, chunk: 0, reason: 'other' }, Object.create({ type: 'ready' }), { type: 'result', study: -1, chunk: 0, records: replies[0].records }]) {
    assert.equal(readReply(bad), null, JSON.stringify(bad));
  }
});

test('readRequest reads only own properties and copies the values', () => {
  const values = [1, 2];
  const { request } = readRequest({ type: 'sweep', study: 0, chunk: 0, config, axis: 'prefilterOrder', values, from: 0, to: 3 });
  assert.notEqual(request.values, values);
  assert.deepEqual(request.values, values);
  assert.deepEqual(transferList([{ data: new Float64Array(2) }, { data: [1] }, null]).length, 1);
});

test('InOrder releases values in index order and refuses repeats', () => {
  const b = new InOrder();
  assert.deepEqual(b.push(2, 'c'), []);
  assert.deepEqual(b.push(1, 'b'), []);
  assert.equal(b.pending, 2);
  assert.deepEqual(b.push(0, 'a'), ['a', 'b', 'c']);
  assert.throws(() => b.push(1, 'again'));
  assert.deepEqual(b.push(3, 'd'), ['d']);
  assert.throws(() => b.push(5, 'e') && b.push(5, 'f'));
});

test('error replies carry the field and the bad value as data, whether protocol.js or the module refused', () => {
  const good = { type: 'montecarlo', study: 1, chunk: 0, config, vary: 'noise', from: 0, to: 2 };
  const goodSweep = { type: 'sweep', study: 1, chunk: 0, config, axis: 'prefilterOrder', values: [1, 2], from: 0, to: 1 };
  const cases = [
    // refused by protocol.js
    [{ ...good, vary: 'all' }, 'malformed', 'vary', '"all"'],
    [{ ...goodSweep, axis: 'order' }, 'malformed', 'axis', '"order"'],
    [{ ...goodSweep, values: [1, 2.5] }, 'malformed', 'values[1]', '2.5'],
    [{ ...good, config: 'defaults' }, 'malformed', 'config', '"defaults"'],
    // refused by the module (js_err: code, field, value)
    [{ ...good, config: { ...config, experiment: { ...config.experiment, noiseScale: -1 } } }, 'failed', 'experiment.noiseScale', '-1'],
    [{ ...goodSweep, values: [1, 100000] }, 'failed', 'solver.prefilter.order', '100000'],
  ];
  for (const [message, reason, field, value] of cases) {
    const posted = [];
    handleMessage(api, message, (reply) => posted.push(structuredClone(reply)));
    const reply = readReply(posted[0]);
    assert.equal(reply.reason, reason, JSON.stringify(posted[0]));
    assert.equal(reply.code, 'invalid', reply.message);
    assert.equal(reply.field, field, reply.message);
    assert.equal(reply.value, value, reply.message);
    assert.ok(reply.message.startsWith(field), reply.message);
  }
  // The boundary's own refusals name their field too (they never reach the core).
  const refusal = (fn) => { try { fn(); } catch (e) { return { code: e.code, field: e.field, value: e.value, message: e.message }; } return null; };
  assert.deepEqual(refusal(() => api.sweepChunk(config, 'method', [1], 0, 1)), { code: 'invalid', field: 'axis', value: 'method', message: 'axis must be prefilterOrder or noiseScale (got "method")' });
  assert.deepEqual(refusal(() => api.runSeeds(config, 'noise', 0, MAX_SEEDS + 1)), { code: 'invalid', field: 'seeds', value: `0..${MAX_SEEDS + 1}`, message: `seeds must be a range FROM..TO of at most ${MAX_SEEDS} seeds (got 0..${MAX_SEEDS + 1})` });
  assert.equal(refusal(() => api.sweepChunk(config, 'noiseScale', Array(MAX_VALUES + 1).fill(1), 0, 1))?.field, 'values');
  assert.deepEqual(refusal(() => new api.Sweep(config, 'noiseScale', Array(MAX_VALUES + 1).fill(1))), { code: 'invalid', field: 'values', value: String(MAX_VALUES + 1), message: `values must hold at most ${MAX_VALUES} values (got ${MAX_VALUES + 1})` });
  assert.equal(refusal(() => new api.Sweep(config, 'noiseScale', Array(MAX_VALUES).fill(1))), null, 'the limit itself is allowed');
  // A reply's data are read as strings only (a malformed reply's are dropped).
  const forged = readReply({ type: 'error', study: 1, chunk: 0, reason: 'failed', message: 'x', field: { evil: 1 }, value: 3, code: 'invalid' });
  assert.deepEqual([forged.field, forged.value, forged.code], [undefined, undefined, 'invalid']);
});

test('the schema holds what the page reads from it, from the rules that own it', () => {
  const s = api.schema();
  assert.deepEqual(s.studies.vary, ['noise', 'excitation', 'both']);
  assert.deepEqual(s.studies.axes, ['prefilterOrder', 'noiseScale']);
  // Every vary and axis the schema lists is one the module takes, and the next count is refused.
  for (const vary of s.studies.vary) assert.ok(api.runSeeds(config, vary, 0, 1).indices.length === 1, vary);
  assert.throws(() => normalizeStudy('montecarlo', { config, seeds: s.studies.maxSeeds + 1 }), /seeds must be a whole number from 1 to 10000/);
  assert.throws(() => api.noiseValues(0.1, 10, s.studies.maxNoiseSteps + 1), /needs between 2 and 100 steps/);
  assert.equal(api.noiseValues(0.1, 10, s.studies.maxNoiseSteps).length, s.studies.maxNoiseSteps);
  // Table 2's rows name the keys of a result's metrics and of paperTable().
  const paper = api.paperTable();
  const lab = new api.Lab();
  const result = lab.run(config);
  assert.deepEqual(s.table2.map((r) => r.paper), paper.metrics);
  for (const row of s.table2) assert.equal(typeof result.subsystems[row.sub].initial[row.key], 'number', row.key);
  assert.deepEqual(s.table2.map((r) => r.label), ['δλ(Ad1)', 'ΔA1', 'ΔB1', 'δλ(A1)', 'ΔG1', 'δλ(Ad2)', 'ΔA2', 'ΔB2', 'δλ(A2)', 'ΔG2']);
  lab.free();
  assert.deepEqual(s.states.map((x) => x.name), ['θw', 'θb', 'θ̇w', 'θ̇b', 'φ', 'φ̇']);
  assert.deepEqual(s.subsystems, [[0, 1, 2, 3], [4, 5]]);
  assert.equal(config.experiment.noiseStd.length, s.states.length);
  assert.deepEqual(s.validation.map((v) => v.key), ['tiltDeg', 'horizon', 'boundDeg']);
  assert.ok(s.estimators.some((e) => e.label === 'TLS' && e.name === 'tls'));
});

test('the page\'s Sweep refuses runs beyond schema().studies.maxSweepRuns in all, naming seeds', () => {
  const { maxSweepRuns, maxValues } = api.schema().studies;
  // A record of one solve (22 numbers a seed), as many seeds per value as just fits 200 values.
  const per = Math.floor(maxSweepRuns / maxValues);
  const one = api.runSeeds(config, 'noise', 0, 1);
  const record = () => {
    const width = one.data.length / one.solves.length; // numbers of one solve of one seed
    return { solves: [one.solves[0]], labels: [one.labels[0]], poleCounts: one.poleCounts, indices: Array.from({ length: per }, (_, i) => i), failedRuns: [], data: new Float64Array(per * width) };
  };
  const acc = new api.Sweep(config, 'noiseScale', Array(maxValues).fill(1));
  try {
    for (let i = 0; i < maxValues; i++) {
      const r = record();
      acc.add(i, r, r.data);
    }
    assert.equal(acc.summary().seeds, per, 'the limit itself is allowed');
    const r = record();
    assert.throws(() => acc.add(0, r, r.data), (e) => e.field === 'seeds' && new RegExp(`at most ${maxSweepRuns} experiments`).test(e.message));
  } finally {
    acc.free();
  }
});
