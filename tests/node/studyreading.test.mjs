// The studies' plain-language readings (www/studyreading.js) on hand-made summaries whose answer
// is known: node --test tests/node/
import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { installSchema } from '../../www/schema.js';
import { monteCarloReading, sweepReading, sweepCsv, bestWords, sweepSettingWords, metricLabel } from '../../www/studyreading.js';

const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');
const api = await import(path.join(ROOT, 'pkg', 'ddpp.js'));
api.initSync({ module: fs.readFileSync(path.join(ROOT, 'pkg', 'ddpp_bg.wasm')) });
installSchema(api.schema());

/** Quantiles with the given median and band. */
const q = (median, p10 = median * 0.8, p90 = median * 1.2) => ({ n: 10, min: p10 * 0.9, p10, p25: median * 0.9, median, p75: median * 1.1, p90, max: p90 * 1.1 });
/** A solve of a Monte Carlo summary with metric 0 of each subsystem given. */
const solve = (label, a, b) => ({ label, subsystems: [a, b].map((m) => ({ metrics: [m, null, null, null, null], failures: 0, unstable: 0, cloud: [] })) });

test('the Monte Carlo reading names the smallest median, TLS against LS with their bands, and the 2-step baseline against TLS+PF', () => {
  const summary = { seeds: 10, solves: [solve('LS', q(1.0), q(0.5)), solve('TLS', q(0.1), q(0.45)), solve('TLS+PF', q(0.05), q(0.6)), solve('2-step', q(0.08), q(0.4))] };
  const r = monteCarloReading(summary, 0);
  const of = (sub) => r.filter((x) => x.sub === sub).map((x) => x.text);
  assert.match(of(0)[0], /^Subsystem 1: over the 10 seeds, the smallest median δλ\(Ad1\) \(achieved-pole error\) is TLS\+PF's, 0\.0500; the largest is LS's, 1\.00\.$/);
  // Bands 0.08 … 0.12 and 0.8 … 1.2 do not overlap; 0.36 … 0.54 and 0.4 … 0.6 do.
  assert.ok(of(0)[1].startsWith('TLS beats LS over the seeds: its median δλ(Ad1) is 0.100 against 1.00 (10.0× smaller)'), of(0)[1]);
  assert.ok(of(1)[1].startsWith("TLS's median δλ(Ad2) is below LS's (0.450 against 0.500), but their 10–90 % bands overlap"), of(1)[1]);
  assert.ok(of(0)[2].includes('which wins on subsystem 1') && of(1)[2].includes('which loses on subsystem 2'), `${of(0)[2]} / ${of(1)[2]}`);
  assert.ok(of(0)[3].startsWith("Spread: TLS+PF's δλ(Ad1) lies between 0.0400 and 0.0600 for 80 % of the seeds (a factor of 1.50"), of(0)[3]);
  assert.equal(metricLabel(4, 1), 'ΔG2');
});

test('the Monte Carlo reading says when TLS and LS tie, and over how many seeds a median is when some solves failed', () => {
  const failedSome = { ...q(0.05), n: 7 };
  const summary = { seeds: 10, solves: [solve('LS', q(0.3), q(0.5)), solve('TLS', q(0.3), q(0.4)), solve('TLS+PF', failedSome, q(0.6)), solve('2-step', q(0.08), q(0.4))] };
  const r = monteCarloReading(summary, 0);
  const of = (sub) => r.filter((x) => x.sub === sub).map((x) => x.text);
  assert.match(of(0)[0], /is TLS\+PF's, 0\.0500 \(over the 7 of 10 seeds where it succeeded\); the largest is T?LS's, 0\.300\.$/);
  assert.ok(of(0).includes('TLS and LS have the same median δλ(Ad1), 0.300.'), of(0).join(' | '));
  assert.ok(!of(0).some((t) => /^T?LS (beats|'s median)/.test(t) || /^T?LS's median/.test(t)), of(0).join(' | '));
  assert.ok(!of(1)[0].includes('seeds where it succeeded'), of(1)[0]);
  // medians that print the same (0.300 and 0.3000001) are a tie in words too
  const near = monteCarloReading({ seeds: 10, solves: [solve('LS', q(0.3000001), q(0.5)), solve('TLS', q(0.3), q(0.4))] }, 0);
  assert.ok(near.some((x) => x.text === 'TLS and LS have the same median δλ(Ad1), 0.300.'), near.map((x) => x.text).join(' | '));
  // a median of 0 gives no ratio: no "( smaller)"
  const zero = monteCarloReading({ seeds: 10, solves: [solve('LS', q(1.0, 0.9, 1.1), q(0.5)), solve('TLS', q(0, 0, 0), q(0.4))] }, 0);
  const beats = zero.find((x) => x.text.startsWith('TLS beats LS'));
  assert.ok(beats && beats.text.includes('is 0 against 1.00, and its') && !beats.text.includes('smaller)'), beats?.text);
});

/** A prefilter-sweep summary: TLS+PF's δλ(Ad1) medians per M (and TLS's, constant), subsystem 2 the same scaled. */
function sweep(pf, tls, best) {
  return {
    axis: 'prefilterOrder', seeds: 20, current: 6, best,
    points: pf.map((m, i) => ({ value: i + 1, failedRuns: 0, curves: [['TLS', tls], ['TLS+PF', m]].map(([label, x]) => ({ label, subsystems: [x, 2 * x].map((v) => ({ metrics: [q(v), q(v), null, null, q(v)], failures: 0, unstable: 0, cloud: [] })) })) })),
  };
}

test('the sweep reading says best M = 1 means the prefilter hurts, and when it helps by how much', () => {
  const hurts = sweepReading(sweep([0.2, 0.3, 0.4], 0.2, 1), { noiseScale: 10, order: 2, prefilter: true });
  assert.ok(hurts[0].startsWith('Subsystem 1: the smallest median δλ(Ad1) of TLS+PF is at M = 1 (0.200): best M = 1 means the prefilter hurts at this noise (noise × 10)'), hurts[0]);
  assert.equal(hurts[1], "The setting's M = 2 gives 0.300 on subsystem 1, 1.50× the best.");
  // With the prefilter off the setting has no M of its own: no sentence about it.
  const off = sweepReading(sweep([0.2, 0.3, 0.4], 0.2, 1), { noiseScale: 10, order: 2, prefilter: false });
  assert.ok(off.length === 2 && off.every((t) => !t.startsWith("The setting's M")), off.join(' | '));
  const helps = sweepReading(sweep([0.2, 0.05, 0.1], 0.2, 2), { noiseScale: 1, order: 2, prefilter: true });
  assert.ok(helps[0].endsWith('against 0.200 for TLS without a prefilter (M = 1): the prefilter helps at this noise (noise × 1), 4.00× smaller.'), helps[0]);
  assert.equal(helps.length, 2, 'the setting is at the best M: no sentence about it');
  const perfect = sweepReading(sweep([0.2, 0, 0.1], 0.2, 2), { noiseScale: 1, order: 2, prefilter: true });
  assert.ok(perfect[0].endsWith('the prefilter helps at this noise (noise × 1).'), perfect[0]);
  assert.equal(bestWords({ best: 2, seeds: 20 }), 'Best prefilter order for subsystem 1: M = 2, the smallest median δλ(Ad1) (achieved-pole error) of TLS+PF over 20 seeds per point.');
});

test('the sweep\'s setting words and CSV state the noise factor, the seeds and the setting\'s M', () => {
  const config = api.defaults();
  config.experiment.noiseScale = 2.5;
  const words = sweepSettingWords({ axis: 'prefilterOrder', values: [1, 2, 3], seeds: 20, config });
  assert.ok(words.startsWith('M = 1 … 3 (3 values) × 20 seeds per point at noise × 2.5; excitation and noise seed j for run j (j = 0 … 19); the setting\'s M = 6 (prefilter on)'), words);
  const csv = sweepCsv(sweep([0.2, 0.3, 0.4], 0.2, 1), words).trim().split('\n');
  assert.ok(csv[0].includes('noise × 2.5') && csv[1].includes('M = 1'), csv.slice(0, 2).join('\n'));
  assert.equal(csv.length, 3 + 3 * 2 * 2);
  assert.equal(csv[2].split(',').slice(0, 6).join(), 'value,curve,subsystem,poleError_median,poleError_p10,poleError_p90');
  assert.equal(csv[5].split(',').slice(0, 4).join(), '1,TLS+PF,1,0.2');
});
