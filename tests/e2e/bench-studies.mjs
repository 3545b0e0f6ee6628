// Browser benchmark of the studies (not a test; prints figures): `node bench-studies.mjs` in
// tests/e2e. On the studies test page (studies.html) in Chromium, each study from the call to
// its final summary (the runner's onEnd), on the page's pool of workers (one per core):
//   - Monte Carlo, 1000 seeds, noise seed only (the simulation reused within a chunk)  ≤ 1 s
//   - Monte Carlo, 200 seeds, both seeds (every seed re-simulates)                      ≤ 2 s
//   - sweep of M = 1 … 50 × 100 seeds                                                   ≤ 3 s
// and the studies ten times larger (issue 16 item 3):
//   - Monte Carlo, 10 000 seeds, noise seed only                                        ≤ 4 s
//   - Monte Carlo, 2 000 seeds, both seeds                                              ≤ 4 s
//   - sweep of M = 1 … 50 × 1000 seeds                                                  (measured)
// With each, the main thread's module memory (its WebAssembly memory, which only grows: the
// high-water mark of the accumulator and its summaries) and the JS heap (performance.memory,
// precise with --enable-precise-memory-info, after a full collection: --js-flags=--expose-gc) on
// the page after it loaded and after each study:
// flat memory means the growth does not scale with the seeds.
// "cold" is the first study on a fresh page (workers created, module compiled in each), "after
// prepare()" the first study once the page's runner.prepare() has loaded the workers, "workers
// reused" a second study on the same pool. Also printed: the longest gap between animation frames during the run
// (how long the main thread was busy at once). RUNS=n sets the runs per study (default 5),
// ONLY=noise,both,sweep,noise10k,both2k,sweep50k which studies run (default all).

import { chromium } from 'playwright-core';
import { startServer, CHROMIUM_ARGS } from './lib.mjs';

const RUNS = Number(process.env.RUNS ?? 5);

/** Median of numbers. */
function median(xs) {
  const s = [...xs].sort((a, b) => a - b);
  const m = s.length >> 1;
  return s.length % 2 ? s[m] : (s[m - 1] + s[m]) / 2;
}

/** One line of figures. */
function report(name, xs, target, gaps) {
  const verdict = target === undefined ? '' : `  (target ≤ ${target} ms: ${median(xs) <= target ? 'met' : 'NOT met'})`;
  const gap = gaps ? `   longest frame gap median ${median(gaps).toFixed(0)} ms` : '';
  console.log(`${name.padEnd(52)} median ${median(xs).toFixed(0).padStart(6)} ms   min ${Math.min(...xs).toFixed(0).padStart(6)}   max ${Math.max(...xs).toFixed(0).padStart(6)}   n=${xs.length}${verdict}${gap}`);
}

/** MiB of bytes. */
const mib = (bytes) => (bytes / 1048576).toFixed(1);

/** Runs one study on the page's default runner; resolves to {ms, gap, seeds, mode, memory} (memory after the study). */
function timeStudy(page, kind, options) {
  return page.evaluate(async ([k, o]) => {
    let last = performance.now();
    let gap = 0;
    let running = true;
    const tick = (t) => {
      gap = Math.max(gap, t - last);
      last = t;
      if (running) requestAnimationFrame(tick);
    };
    requestAnimationFrame(tick);
    const outcome = await window.studiesTest.run('default', k, { config: window.studiesTest.defaults(), ...o });
    running = false;
    if (outcome.status !== 'done') throw new Error(`${k}: ${outcome.status} ${outcome.error?.message ?? ''}`);
    return { ms: window.studiesTest.log('default').endedAt, gap, seeds: outcome.seeds, mode: outcome.mode, memory: window.studiesTest.memory() };
  }, [kind, options]);
}

const ONLY = (process.env.ONLY ?? 'noise,both,sweep,noise10k,both2k,sweep50k').split(',');
const M50 = Array.from({ length: 50 }, (_, i) => i + 1);
const STUDIES = [
  ['noise', 'Monte Carlo, 1000 seeds, noise only', 'montecarlo', { seeds: 1000, vary: 'noise' }, 1000],
  ['both', 'Monte Carlo, 200 seeds, both seeds (re-simulating)', 'montecarlo', { seeds: 200, vary: 'both' }, 2000],
  ['sweep', 'sweep M = 1…50 × 100 seeds', 'sweep', { axis: 'prefilterOrder', values: M50, seeds: 100 }, 3000],
  ['noise10k', 'Monte Carlo, 10 000 seeds, noise only', 'montecarlo', { seeds: 10000, vary: 'noise' }, 4000],
  ['both2k', 'Monte Carlo, 2 000 seeds, both seeds', 'montecarlo', { seeds: 2000, vary: 'both' }, 4000],
  ['sweep50k', 'sweep M = 1…50 × 1000 seeds', 'sweep', { axis: 'prefilterOrder', values: M50, seeds: 1000 }, undefined],
].filter(([id]) => ONLY.includes(id));

const server = await startServer();
const browser = await chromium.launch({ executablePath: process.env.CHROMIUM ?? '/usr/bin/chromium', args: [...CHROMIUM_ARGS, '--enable-precise-memory-info', '--js-flags=--expose-gc'], headless: true });
try {
  const url = new URL('../tests/e2e/studies.html', server.url).href;
  const probe = await browser.newPage();
  await probe.goto(url);
  await probe.waitForFunction(() => window.ddpp?.renderCount > 0);
  const cores = await probe.evaluate(() => navigator.hardwareConcurrency);
  await probe.close();
  console.log(`Chromium ${browser.version()}, ${cores} logical cores (so ${Math.min(8, cores)} workers), ${RUNS} runs per study; shared machine: figures are noisy`);
  for (const [, name, kind, options, target] of STUDIES) {
    const cold = [];
    const prepared = [];
    const warm = [];
    const gaps = [];
    const memory = [];
    for (let i = 0; i < RUNS; i++) {
      const page = await browser.newPage();
      await page.goto(url);
      await page.waitForFunction(() => window.ddpp?.renderCount > 0);
      const atLoad = await page.evaluate(() => window.studiesTest.memory());
      const first = await timeStudy(page, kind, options);
      const second = await timeStudy(page, kind, options);
      memory.push([atLoad, first.memory, second.memory]);
      if (first.mode !== 'workers' || second.mode !== 'workers') throw new Error(`${name} ran on the ${first.mode}`);
      cold.push(first.ms);
      warm.push(second.ms);
      gaps.push(second.gap);
      await page.close();
      const fresh = await browser.newPage();
      await fresh.goto(url);
      await fresh.waitForFunction(() => window.ddpp?.renderCount > 0);
      const loaded = await fresh.evaluate(() => window.studiesTest.prepare('default'));
      if (loaded !== Math.min(8, cores)) throw new Error(`prepare() loaded ${loaded} workers`);
      prepared.push((await timeStudy(fresh, kind, options)).ms);
      await fresh.close();
    }
    report(`${name}, workers reused`, warm, target, gaps);
    report(`${name}, first study after prepare()`, prepared);
    report(`${name}, cold (workers created)`, cold);
    for (const [loaded, first, second] of memory) {
      console.log(`${''.padEnd(52)} memory: module ${mib(loaded.wasm)} → ${mib(first.wasm)} → ${mib(second.wasm)} MiB, JS heap ${mib(loaded.heap)} → ${mib(first.heap)} → ${mib(second.heap)} MiB (loaded → first study → second)`);
    }
  }
} finally {
  await browser.close();
  server.stop();
}
