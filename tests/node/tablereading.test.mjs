// The reading under Table 2 (www/tablereading.js) on hand-made results whose answer is known:
// node --test tests/node/
import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { installSchema, schema } from '../../www/schema.js';
import { readingOf } from '../../www/tablereading.js';

const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');
const api = await import(path.join(ROOT, 'pkg', 'ddpp.js'));
api.initSync({ module: fs.readFileSync(path.join(ROOT, 'pkg', 'ddpp_bg.wasm')) });
installSchema(api.schema());

/** A result whose δλ(Ad1) and δλ(Ad2) per solve label are `values` ({label: [sub1, sub2]}). */
function result(values) {
  const key = (sub) => schema().table2.find((r) => r.sub === sub && r.paper === `dlAd${sub + 1}`).key;
  return {
    subsystems: [0, 1].map((sub) => ({
      solves: Object.entries(values).map(([label, v]) => ({ label, outcome: v[sub] === null ? null : { metrics: { [key(sub)]: v[sub] } } })),
    })),
  };
}
const config = { solver: { prefilter: { enabled: true, order: 6 } } };

test('the paper\'s estimators are LS and TLS (with or without the prefilter), from the core', () => {
  assert.deepEqual([...schema().paperEstimators].sort(), ['LS', 'TLS']);
});

test('when 2-step is best, the sentence names the closest of the paper\'s estimators, never an estimator beyond the paper', () => {
  const r = readingOf(result({ LS: [0.5, 0.5], 'BC-LS': [0.02, 0.02], TLS: [0.3, 0.3], 'TLS+PF': [0.1, 0.2], '2-step': [0.01, 0.01] }), config);
  assert.ok(r[0].startsWith('Subsystem 1: 2-step has the smallest'), r[0]);
  assert.ok(r[0].includes("Of the paper's estimators, TLS+PF comes closest"), r[0]);
  assert.ok(!r[0].includes('BC-LS comes closest'), r[0]);
  assert.ok(r.some((t) => t.startsWith('2-step (least squares for (A, B), then the poles placed on that model) is the conventional baseline, not in the paper')), r.join(' | '));
});

test('a best value of zero gives no ratio: the next is "larger", not "about the same"', () => {
  const r = readingOf(result({ LS: [0, 0.4], TLS: [0.3, 0.2] }), { solver: { prefilter: { enabled: false, order: 6 } } });
  assert.ok(/^Subsystem 1: LS has the smallest .*; the next, TLS, is larger \(/.test(r[0]), r[0]);
  assert.ok(/^Subsystem 2: TLS has the smallest .*; the next, LS, is 2\.0 times larger \(/.test(r[1]), r[1]);
  assert.ok(r.some((t) => t.startsWith('The prefilter is off')), r.join(' | '));
});
