// Browser checks of the studies (www/studies.js, www/worker.js, www/protocol.js) on the test page
// tests/e2e/studies.html: progress and partial summaries of a Monte Carlo run on Web Workers,
// the studies ten times larger (10 000 noise-only seeds and 2 000 both-seed runs to their end,
// with the module's memory flat; an M sweep of 1…50 × 1000 seeds cancelled midway),
// cancelling it midway, a 60-seed run against `ddpp montecarlo --seeds 60 --json`, an M sweep
// against `ddpp sweep --prefilter-order 1..8 --seeds 20 --json`, a worker whose module traps,
// and the main-thread fallback. e2e.mjs calls runStudies(browser, url) with its server's URL of
// www/; `node run-studies.mjs` runs these checks alone.

import fs from 'node:fs';
import path from 'node:path';
import { execFile } from 'node:child_process';
import { promisify } from 'node:util';
import { ROOT, TIMEOUT, check, assert, openPage, until, frames, watchWorkersClose } from './lib.mjs';

/** Native and wasm32 builds may round a few operations differently (libm); medians agree to this relative difference. */
export const NATIVE_TOLERANCE = 1e-8;

/** Runs the CLI (`cargo run --release --bin ddpp -- ARGS`, built first if need be) from the repository root; resolves to its parsed JSON output. */
export async function cli(args) {
  try {
    const { stdout } = await promisify(execFile)('cargo', ['run', '--quiet', '--release', '--bin', 'ddpp', '--', ...args], { cwd: ROOT, encoding: 'utf8', maxBuffer: 64 << 20, timeout: 30 * 60 * 1000 });
    return JSON.parse(stdout);
  } catch (e) {
    const detail = typeof e.stderr === 'string' && e.stderr.trim() ? e.stderr.trim().split('\n').slice(-3).join(' / ') : e.message;
    throw new Error(`ddpp ${args.join(' ')} failed: ${detail}`);
  }
}

/** The CSP of an HTML file's meta tag. */
function cspOf(file) {
  const m = /http-equiv="Content-Security-Policy" content="([^"]*)"/.exec(fs.readFileSync(file, 'utf8'));
  return m ? m[1] : null;
}

/** Every [path, median] of a Monte Carlo or sweep summary, in a fixed order. */
function medians(summary) {
  const out = [];
  const walk = (x, at) => {
    if (x === null || typeof x !== 'object') return;
    if (Object.hasOwn(x, 'median')) return void out.push([at, x.median]);
    for (const [k, v] of Object.entries(x)) if (k !== 'cloud') walk(v, `${at}.${k}`);
  };
  walk(summary.solves ?? summary.points, '');
  return out;
}

/** Compares the medians of two summaries; returns the largest relative difference, throwing when the structure differs or one exceeds `tolerance`. */
export function compareMedians(got, want, tolerance) {
  const a = medians(got);
  const b = medians(want);
  assert(a.length === b.length && a.length > 0, `${a.length} medians in the page, ${b.length} from the CLI`);
  let worst = 0;
  a.forEach(([at, x], i) => {
    assert(at === b[i][0], `median ${i} is ${at} in the page, ${b[i][0]} from the CLI`);
    const y = b[i][1];
    const rel = x === y ? 0 : Math.abs(x - y) / Math.max(Math.abs(x), Math.abs(y));
    assert(rel <= tolerance, `${at}: page ${x}, CLI ${y} (relative difference ${rel.toExponential(2)})`);
    worst = Math.max(worst, rel);
  });
  return worst;
}

/** Runs a study on the page and returns its outcome (the page's log included). */
async function runOnPage(page, runner, kind, options) {
  const outcome = await page.evaluate(([r, k, o]) => window.studiesTest.run(r, k, o), [runner, kind, options]);
  const log = await page.evaluate((r) => window.studiesTest.log(r), runner);
  return { outcome, log };
}

/** All checks of the studies on one browser; `url` is the server's URL of www/. */
export async function runStudies(browser, url) {
  const pageUrl = new URL('../tests/e2e/studies.html', url).href;
  const problems = [];
  let page;
  let cliMonteCarlo = null;
  let cliSweep = null;
  let cliError = null;
  try {
    cliMonteCarlo = await cli(['montecarlo', '--seeds', '60', '--json']);
    cliSweep = await cli(['sweep', '--prefilter-order', '1..8', '--seeds', '20', '--json']);
  } catch (e) {
    cliError = e;
  }

  await check('studies: the test page loads with the CSP of www/index.html (workers from worker-src \'self\')', async () => {
    const csp = cspOf(path.join(ROOT, 'tests', 'e2e', 'studies.html'));
    assert(csp !== null && csp === cspOf(path.join(ROOT, 'www', 'index.html')), `the test page's CSP "${csp}" differs from www/index.html's`);
    assert(csp.includes("worker-src 'self'"), 'no worker-src in the CSP');
    page = await openPage(browser, pageUrl, problems);
  });
  if (!page) return;

  await check('studies: a 1000-seed Monte Carlo run on workers shows growing progress and partial summaries before the end', async () => {
    const config = await page.evaluate(() => window.studiesTest.defaults());
    const { outcome, log } = await runOnPage(page, 'default', 'montecarlo', { config, seeds: 1000, vary: 'noise' });
    assert(outcome.status === 'done', `status ${outcome.status}: ${outcome.error?.message}`);
    assert(outcome.mode === 'workers', `mode ${outcome.mode}`);
    const done = log.progress.map((p) => p.done);
    assert(done[0] === 0 && done.at(-1) === 1000, `progress from ${done[0]} to ${done.at(-1)}`);
    assert(done.every((d, i) => i === 0 || d > done[i - 1]), `progress did not increase at every step: ${done.join(',')}`);
    assert(done.length >= 10, `only ${done.length} progress reports`);
    const partial = log.summaries.filter((s) => !s.final);
    assert(partial.length >= 1, 'no partial summary');
    assert(partial.every((s) => s.seeds < 1000 && s.t < log.endedAt), 'a partial summary came with every seed, or after the end');
    assert(log.summaries.filter((s) => s.final).length === 1 && log.summaries.at(-1).final, 'not exactly one final summary, last');
    assert(outcome.summary.seeds === 1000, `final summary of ${outcome.summary.seeds} seeds`);
    const cores = await page.evaluate(() => window.studiesTest.hardwareConcurrency());
    const state = await page.evaluate(() => window.studiesTest.state('default'));
    assert(state.created === Math.min(8, Math.max(1, cores)) && state.workerCount === state.created, `${state.created} workers created, ${state.workerCount} alive, ${cores} cores`);
  });

  /** Runs a big Monte Carlo to its end and checks its progress events and summaries; resolves to the module's memory {before, after} (bytes). */
  const bigMonteCarlo = async (seeds, vary) => {
    const config = await page.evaluate(() => window.studiesTest.defaults());
    const before = await page.evaluate(() => window.studiesTest.memory());
    const { outcome, log } = await runOnPage(page, 'default', 'montecarlo', { config, seeds, vary });
    const after = await page.evaluate(() => window.studiesTest.memory());
    assert(outcome.status === 'done' && outcome.mode === 'workers', `status ${outcome.status} (${outcome.mode}): ${outcome.error?.message}`);
    const done = log.progress.map((p) => p.done);
    assert(done[0] === 0 && done.at(-1) === seeds, `progress from ${done[0]} to ${done.at(-1)}`);
    assert(done.every((d, i) => i === 0 || d > done[i - 1]), 'progress did not increase at every step');
    assert(log.progress.every((p) => p.total === seeds), 'a progress event with another total');
    // One event per chunk: at least 4 chunks per worker, so dozens of events at this size.
    assert(done.length >= 40, `only ${done.length} progress events`);
    const partial = log.summaries.filter((x) => !x.final);
    assert(partial.length >= 2 && partial.every((x, i) => x.seeds < seeds && (i === 0 || x.seeds > partial[i - 1].seeds)), `${partial.length} partial summaries, seeds ${partial.map((x) => x.seeds)}`);
    assert(log.summaries.at(-1).final && outcome.summary.seeds === seeds, `final summary of ${outcome.summary.seeds} seeds`);
    // The quantiles count every seed whose solve succeeded; the cloud keeps the first 2000 seeds' poles only.
    for (const sv of outcome.summary.solves) {
      sv.subsystems.forEach((x, sub) => {
        const n = x.metrics[0]?.n ?? 0;
        assert(n + x.failures === seeds, `${sv.label} subsystem ${sub + 1}: ${n} solved + ${x.failures} failed ≠ ${seeds}`);
        const poles = sub === 0 ? 4 : 2;
        const want = Math.min(seeds, 2000) * poles;
        assert(x.failures > 0 ? x.cloud.length <= want : x.cloud.length === want, `${sv.label} subsystem ${sub + 1}: a cloud of ${x.cloud.length} poles (${x.failures} failures; the first 2000 seeds' poles are ${want})`);
      });
    }
    return { before: before.wasm, after: after.wasm, outcome };
  };

  await check('studies: a 10 000-seed noise-only Monte Carlo runs to its end on workers with progress and partial summaries; the module\'s memory stays flat (a second run takes none more)', async () => {
    const first = await bigMonteCarlo(10000, 'noise');
    const second = await bigMonteCarlo(10000, 'noise');
    assert(JSON.stringify(first.outcome.summary) === JSON.stringify(second.outcome.summary), 'the same 10 000 seeds gave another summary the second time');
    // The module's memory only grows: the first run may grow it, the second reuses what the first
    // freed (up to the allocator's fragmentation, which the arrival order of the chunks and the
    // timing of the partial summaries change: at most a tenth of the first run's growth, or 1 MiB).
    const again = second.after - first.after;
    assert(again <= Math.max(1 << 20, 0.1 * (first.after - first.before)), `the module's memory grew by ${again} bytes more on the second run (${first.before} → ${first.after} → ${second.after})`);
    // Every record kept whole would be 10 000 × 110 numbers (8.8 MB) in the accumulator alone.
    const grown = first.after - first.before;
    console.log(`       (module memory ${(first.before / 1048576).toFixed(1)} → ${(first.after / 1048576).toFixed(1)} → ${(second.after / 1048576).toFixed(1)} MiB: before, after the first run, after the second)`);
    assert(grown < 8.8e6, `the module's memory grew by ${grown} bytes: more than every record kept whole`);
  });

  await check('studies: a 2 000-seed both-seed Monte Carlo (every seed re-simulates) runs to its end on workers with progress and partial summaries', async () => {
    await bigMonteCarlo(2000, 'both');
  });

  await check('studies: a sweep of M = 1…50 × 1000 seeds shows progress and cancels midway: no more events, workers terminated', async () => {
    const config = await page.evaluate(() => window.studiesTest.defaults());
    const values = Array.from({ length: 50 }, (_, i) => i + 1);
    await page.evaluate(([c, v]) => window.studiesTest.start('default', 'sweep', { config: c, axis: 'prefilterOrder', values: v, seeds: 1000 }), [config, values]);
    // Some seeds merged and summarised: the partial figures exist before the cancel.
    await until(page, () => (window.studiesTest.log('default').summaries.length ?? 0) >= 1);
    const workersClosed = watchWorkersClose(page);
    assert(await page.evaluate(() => window.studiesTest.cancel('default')) === true, 'cancel() found no running sweep');
    const log = await page.evaluateHandle(() => window.studiesTest.log('default'));
    const at = await log.evaluate((l) => ({ status: l.outcome?.status, done: l.outcome?.done, total: l.outcome?.total, seeds: l.outcome?.summary?.seeds, progress: l.progress.length, summaries: l.summaries.length }));
    assert(at.status === 'cancelled' && at.total === 1000 && at.done < 1000, `outcome ${JSON.stringify(at)}`);
    assert(at.seeds >= 1 && at.progress >= 2, `a cancelled sweep with ${at.seeds} seeds summarised, ${at.progress} progress events`);
    const state = await page.evaluate(() => window.studiesTest.state('default'));
    assert(!state.busy && state.workerCount === 0 && state.terminated === state.created, `busy ${state.busy}, ${state.workerCount} workers alive, ${state.created} created, ${state.terminated} terminated`);
    await workersClosed();
    // A later study runs to its end; the cancelled sweep's log got nothing more.
    const next = await page.evaluate((c) => window.studiesTest.run('default', 'montecarlo', { config: c, seeds: 8, vary: 'noise' }), config);
    assert(next.status === 'done', `the next study: ${next.status}`);
    const later = await log.evaluate((l) => ({ progress: l.progress.length, summaries: l.summaries.length }));
    assert(later.progress === at.progress && later.summaries === at.summaries, 'progress or a summary after cancel');
    await log.dispose();
  });

  await check('studies: a run can be cancelled midway: the runner stops, no more progress, workers terminated', async () => {
    const config = await page.evaluate(() => window.studiesTest.defaults());
    await page.evaluate((c) => window.studiesTest.start('default', 'montecarlo', { config: c, seeds: 4000, vary: 'both' }), config);
    await until(page, () => (window.studiesTest.log('default').progress.at(-1)?.done ?? 0) >= 100);
    const workersClosed = watchWorkersClose(page);
    const cancelled = await page.evaluate(() => window.studiesTest.cancel('default'));
    assert(cancelled === true, 'cancel() found no running study');
    // A handle on this study's log: its arrays are the live ones, still read after the next study replaces the page's log.
    const cancelledLog = await page.evaluateHandle(() => window.studiesTest.log('default'));
    const at = await cancelledLog.evaluate((l) => ({ status: l.outcome?.status, done: l.outcome?.done, progress: l.progress.length, summaries: l.summaries.length }));
    assert(at.status === 'cancelled', `outcome ${at.status}`);
    assert(at.done < 4000, `${at.done} seeds done`);
    const state = await page.evaluate(() => window.studiesTest.state('default'));
    assert(!state.busy && state.workerCount === 0, `runner busy ${state.busy}, ${state.workerCount} workers alive`);
    assert(state.terminated === state.created, `${state.created} workers created, ${state.terminated} terminated`);
    // Every worker of the study has closed (it can post nothing more), then a later study on the
    // same runner has run to its end: its workers' replies come through the same queue as any
    // reply the old workers had sent before they closed.
    await workersClosed();
    assert(page.workers().length === 0, `${page.workers().length} workers still alive in the page`);
    const next = await page.evaluate((c) => window.studiesTest.run('default', 'montecarlo', { config: c, seeds: 8, vary: 'noise' }), config);
    assert(next.status === 'done', `the next study: ${next.status}`);
    const later = await cancelledLog.evaluate((l) => ({ progress: l.progress.length, summaries: l.summaries.length }));
    assert(later.progress === at.progress, `${later.progress - at.progress} progress reports after cancel`);
    assert(later.summaries === at.summaries, 'a summary after cancel');
    await cancelledLog.dispose();
  });

  await check('studies: 60 seeds on workers equal one call over every seed to the last bit, and ddpp montecarlo --seeds 60 --json', async () => {
    if (cliError) throw cliError;
    const config = await page.evaluate(() => window.studiesTest.defaults());
    const { outcome } = await runOnPage(page, 'default', 'montecarlo', { config, seeds: 60, vary: 'noise' });
    assert(outcome.status === 'done', `status ${outcome.status}: ${outcome.error?.message}`);
    const state = await page.evaluate(() => window.studiesTest.state('default'));
    assert(state.workerCount > 0 && state.created > state.terminated, 'the cancelled study\'s workers were not replaced by fresh ones');
    const single = await page.evaluate((c) => window.studiesTest.singleMonteCarlo(c, 'noise', 60), config);
    assert(JSON.stringify(outcome.summary) === JSON.stringify(single), 'the chunked summary differs from one runSeeds call over seeds 0…59');
    const worst = compareMedians(outcome.summary, cliMonteCarlo, NATIVE_TOLERANCE);
    assert(outcome.summary.seeds === cliMonteCarlo.seeds && outcome.summary.vary === cliMonteCarlo.vary, 'seeds or vary differ from the CLI');
    console.log(`       (50 medians; largest relative difference from the native CLI ${worst.toExponential(2)})`);
  });

  await check('studies: a sweep over M = 1…8 with 20 seeds marks the same best M as ddpp sweep --prefilter-order 1..8 --seeds 20 --json', async () => {
    if (cliError) throw cliError;
    const config = await page.evaluate(() => window.studiesTest.defaults());
    const values = [1, 2, 3, 4, 5, 6, 7, 8];
    const { outcome, log } = await runOnPage(page, 'default', 'sweep', { config, axis: 'prefilterOrder', values, seeds: 20 });
    assert(outcome.status === 'done', `status ${outcome.status}: ${outcome.error?.message}`);
    assert(outcome.summary.best === cliSweep.best, `best M ${outcome.summary.best} in the page, ${cliSweep.best} from the CLI`);
    assert(outcome.summary.points.map((p) => p.value).join() === values.join(), 'sweep values differ');
    compareMedians(outcome.summary, cliSweep, NATIVE_TOLERANCE);
    assert(log.progress.at(-1).done === 20, 'progress did not reach 20 seeds');
  });

  await check('studies: no console errors or page errors on the studies page', async () => {
    assert(problems.length === 0, problems.join('; '));
  });

  const trapProblems = [];
  let trapPage;
  await check('studies: a worker whose module traps is replaced and its chunk re-run; the numbers are unchanged', async () => {
    trapPage = await openPage(browser, pageUrl, trapProblems);
    const config = await trapPage.evaluate(() => window.studiesTest.defaults());
    const { outcome } = await runOnPage(trapPage, 'trapOnce', 'montecarlo', { config, seeds: 60, vary: 'noise' });
    assert(outcome.status === 'done', `status ${outcome.status}: ${outcome.error?.message}`);
    assert(outcome.restarts === 1, `${outcome.restarts} restarts`);
    const single = await trapPage.evaluate((c) => window.studiesTest.singleMonteCarlo(c, 'noise', 60), config);
    assert(JSON.stringify(outcome.summary) === JSON.stringify(single), 'the summary after the restart differs from one call over every seed');
    const state = await trapPage.evaluate(() => window.studiesTest.state('trapOnce'));
    assert(state.terminated === 1 && state.created === state.workerCount + 1, `${state.created} created, ${state.terminated} terminated, ${state.workerCount} alive`);
  });

  await check('studies: a second trap on the same chunk fails the study with a message', async () => {
    const config = await trapPage.evaluate(() => window.studiesTest.defaults());
    const { outcome } = await runOnPage(trapPage, 'trapAlways', 'montecarlo', { config, seeds: 60, vary: 'noise' });
    assert(outcome.status === 'failed', `status ${outcome.status}`);
    assert(outcome.error?.trap === true && /crashed twice on seeds \d+–\d+/.test(outcome.error.message), `error ${JSON.stringify(outcome.error)}`);
    const state = await trapPage.evaluate(() => window.studiesTest.state('trapAlways'));
    assert(state.workerCount === 0 && state.terminated === state.created, `${state.workerCount} workers alive after the failure`);
    // The only console errors, if any, are the traps' own messages in the trapping workers.
    const unexpected = trapProblems.filter((p) => !/memory access out of bounds|panicked at/.test(p));
    assert(unexpected.length === 0, unexpected.join('; '));
  });

  await check('studies: without workers the study runs on the main thread between frames: same numbers, progress, cancellable', async () => {
    const config = await trapPage.evaluate(() => window.studiesTest.defaults());
    const { outcome, log } = await runOnPage(trapPage, 'noWorkers', 'montecarlo', { config, seeds: 30, vary: 'noise' });
    assert(outcome.status === 'done' && outcome.mode === 'main-thread', `status ${outcome.status}, mode ${outcome.mode}`);
    const single = await trapPage.evaluate((c) => window.studiesTest.singleMonteCarlo(c, 'noise', 30), config);
    assert(JSON.stringify(outcome.summary) === JSON.stringify(single), 'the main-thread summary differs from one call over every seed');
    assert(log.progress.length > 3, `${log.progress.length} progress reports`);
    // Frames keep coming while it computes: animation frames and slices interleave, so a
    // requestAnimationFrame callback sees more progress than in the frame before, ten times
    // over, before the study ends (one that held the main thread would let no frame run until
    // it was over). This holds at any speed of the machine; then cancel stops it.
    await trapPage.evaluate((c) => window.studiesTest.start('noWorkers', 'montecarlo', { config: c, seeds: 10000, vary: 'both' }), config);
    const seen = await (await trapPage.waitForFunction(() => {
      const log = window.studiesTest.log('noWorkers');
      const w = (window.__interleaved ??= { last: log.progress.length, frames: 0 });
      if (log.outcome) return { ended: true, frames: w.frames };
      if (log.progress.length > w.last) w.frames += 1;
      w.last = log.progress.length;
      return w.frames >= 10 && { ended: false, frames: w.frames };
    }, null, { polling: 'raf', timeout: TIMEOUT })).jsonValue();
    assert(!seen.ended, `the main-thread study ended after progress in only ${seen.frames} animation frames`);
    const at = await trapPage.evaluate(() => {
      window.studiesTest.cancel('noWorkers');
      return window.studiesTest.log('noWorkers');
    });
    // The runner schedules its slices with requestAnimationFrame: two frames requested after the
    // cancel come after any slice it had requested before.
    await frames(trapPage, 2);
    const later = await trapPage.evaluate(() => window.studiesTest.log('noWorkers'));
    assert(at.outcome?.status === 'cancelled' && later.progress.length === at.progress.length, 'the main-thread study went on after cancel');
    assert(at.progress.at(-1).done < 10000, 'it had finished before the cancel');
  });
  await trapPage?.close();
  await page.close();
}
