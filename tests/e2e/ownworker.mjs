// Browser checks of the Own data tab's worker (www/ownrunner.js, www/ownworker.js,
// www/ownprotocol.js) and its validation: the tab's result equals `ddpp identify --json` on the
// same file (the table, the warnings and the exported JSON); a 200 000-row file gets its
// identification and then its validated result while animation frames keep running and no
// main-thread task takes a large share of the job (PerformanceObserver 'longtask'); Cancel stops the worker and
// keeps the previous result; a bad validation field is refused naming it and the result stays;
// a second file validates. e2e.mjs calls runOwnWorker(browser, url); `node run-own.mjs` runs
// the Own data checks alone.

import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { ROOT, TIMEOUT, check, assert, openPage, settle, until } from './lib.mjs';
import { cli } from './studies.mjs';

/** Relative agreement of the page's (wasm32) and the CLI's (native) numbers: libm may round differently. */
const TOLERANCE = 1e-6;

/** Opens the page on the Own data tab. */
async function openOwn(browser, url, problems, opts) {
  const page = await openPage(browser, url, problems, opts);
  await page.click('#tab-owndata');
  await page.waitForFunction(() => Boolean(window.ddppOwnData), null, { timeout: TIMEOUT });
  return page;
}

/** Waits until the tab has rendered more than `n` final results and drawn their figures. */
function waitForFinal(page, n) {
  return page.waitForFunction((k) => window.ddppOwnData.finalCount > k && window.ddppOwnData.drawn, n, { timeout: TIMEOUT });
}

/** Loads sample `name` and waits for its validated result. */
async function loadSample(page, name) {
  const n = await page.evaluate(() => window.ddppOwnData.finalCount);
  await page.selectOption('#own-sample', name);
  await page.click('#own-load-sample');
  await waitForFinal(page, n);
  await settle(page);
}

/** Everything a refused input must leave as it was: the result's text, tables and pixels. */
function screenState(page) {
  return page.evaluate(() => ({
    count: window.ddppOwnData.renderCount,
    summary: document.getElementById('own-summary').textContent,
    estimators: document.getElementById('own-estimators').textContent,
    validation: document.getElementById('own-validation-table').textContent,
    advice: document.getElementById('own-advice').textContent,
    pixels: [...document.querySelectorAll('#panel-owndata canvas')].map((c) => c.toDataURL()),
  }));
}

/** Asserts that nothing of the result on screen changed. */
function assertSame(before, after, what) {
  assert(after.count === before.count, `${what}: the tab re-rendered`);
  for (const k of ['summary', 'estimators', 'validation', 'advice']) assert(after[k] === before[k], `${what}: ${k} changed`);
  assert(after.pixels.length === before.pixels.length && after.pixels.every((p, i) => p === before.pixels[i]), `${what}: canvas pixels changed`);
}

/**
 * Compares two JSON values number by number (relative `tolerance`, absolute near zero); keys in
 * `skip` are not compared. Returns the number of numbers compared; throws naming the first path
 * that differs.
 */
function compareJson(got, want, at = '', skip = new Set()) {
  if (typeof want === 'number' || typeof got === 'number') {
    assert(typeof got === 'number' && typeof want === 'number', `${at}: ${got} vs ${want}`);
    const scale = Math.max(Math.abs(want), 1e-9);
    assert(Math.abs(got - want) <= TOLERANCE * scale || (!Number.isFinite(got) && got === want), `${at}: ${got} in the page, ${want} from the CLI`);
    return 1;
  }
  if (want === null || typeof want !== 'object') {
    assert(got === want, `${at}: ${JSON.stringify(got)?.slice(0, 300)} in the page, ${JSON.stringify(want)?.slice(0, 300)} from the CLI`);
    return 0;
  }
  assert(got !== null && typeof got === 'object' && Array.isArray(got) === Array.isArray(want), `${at}: the shapes differ`);
  const keys = Object.keys(want).filter((k) => !skip.has(k));
  assert(Array.isArray(want) ? got.length === want.length : keys.every((k) => Object.hasOwn(got, k)), `${at}: lengths or keys differ (${Object.keys(got).length} vs ${Object.keys(want).length})`);
  let n = 0;
  for (const k of keys) n += compareJson(got[k], want[k], `${at}.${k}`, skip);
  return n;
}

/** A CSV of a 4-state, 1-input linear plant with noise: `rows` rows, 7 significant digits (10.4 MB for 200 000). */
export function bigRecord(rows) {
  const a = [[0.99, 0.05, 0, 0], [-0.05, 0.98, 0.02, 0], [0, 0, 0.95, 0.1], [0, 0.01, -0.1, 0.93]];
  const b = [0.01, 0.05, 0, 0.08];
  let seed = 12345;
  const random = () => {
    seed = (seed * 1103515245 + 12345) % 2147483648;
    return seed / 2147483648;
  };
  let x = [0, 0, 0, 0];
  let u = 1;
  const lines = ['t_s,x1,x2,x3,x4,u'];
  for (let k = 0; k < rows; k++) {
    if (random() < 0.1) u = -u;
    const noisy = x.map((v) => (v + 1e-3 * (random() - 0.5)).toPrecision(7));
    lines.push(`${(k * 0.01).toFixed(2)},${noisy.join(',')},${u}`);
    x = a.map((row, i) => row.reduce((s, aij, j) => s + aij * x[j], 0) + b[i] * u);
  }
  return `${lines.join('\n')}\n`;
}

/** Writes the big record once per process into a temporary directory (removed at exit); returns its path. */
let bigPath = null;
export function bigFile() {
  if (bigPath) return bigPath;
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'ddpp-own-'));
  process.on('exit', () => fs.rmSync(dir, { recursive: true, force: true }));
  bigPath = path.join(dir, 'big-200000.csv');
  fs.writeFileSync(bigPath, bigRecord(200000));
  return bigPath;
}

/** Starts watching the main thread's long tasks and the animation frames (in the page). */
function watchMainThread(page) {
  return page.evaluate(() => {
    window.__long = [];
    window.__frames = 0;
    window.__observer = new PerformanceObserver((list) => { for (const e of list.getEntries()) window.__long.push(e.duration); });
    window.__observer.observe({ type: 'longtask', buffered: false });
    const tick = () => {
      window.__frames += 1;
      window.__rafId = requestAnimationFrame(tick);
    };
    window.__rafId = requestAnimationFrame(tick);
  });
}

/** Stops watching; resolves to {long: [ms…], frames}. */
function stopWatching(page) {
  return page.evaluate(() => new Promise((resolve) => {
    // Long-task entries are delivered after the task: one more frame lets the last one in.
    requestAnimationFrame(() => {
      window.__observer.takeRecords().forEach((e) => window.__long.push(e.duration));
      window.__observer.disconnect();
      cancelAnimationFrame(window.__rafId);
      resolve({ long: window.__long, frames: window.__frames });
    });
  }));
}

/** Runs the checks of the Own data tab's worker and validation. */
export async function runOwnWorker(browser, url) {
  const problems = [];

  await check('own data worker: the rig sample in the page equals ddpp identify --json (validation table, warnings, export)', async () => {
    const file = path.join(ROOT, 'www', 'samples', 'rig.csv');
    const [want, page] = await Promise.all([cli(['identify', file, '--json']), openOwn(browser, url, problems, { width: 1280, height: 900 })]);
    await loadSample(page, 'rig.csv');
    const r = await page.evaluate(() => window.ddppOwnData.result);
    // The page keeps the result without its long series (residuals, prediction samples, clouds).
    const compared = compareJson(r, want, 'result', new Set(['residuals', 'predictions', 'poles']));
    assert(compared > 1000, `only ${compared} numbers compared`);
    assert(r.validation.kind === 'folds' && r.recommendation.label === want.recommendation.label, `${r.validation.kind} ${r.recommendation.label}`);
    // What the page says: the recommendation, every warning and its remedy, and the table.
    const advice = await page.textContent('#own-advice');
    for (const a of want.advice) assert(advice.includes(a.message) && advice.includes(a.remedy), `warning missing: ${a.message.slice(0, 60)}`);
    assert((await page.textContent('#own-recommendation')).includes(want.recommendation.reason), 'the recommendation\'s reason is not shown');
    const rows = await page.$$eval('#own-validation-table tbody tr', (trs) => trs.map((tr) => tr.textContent));
    assert(rows.length === want.estimators.length, `${rows.length} validation rows`);
    const unstable = want.estimators.filter((e) => e.verdict && !e.verdict.stable).map((e) => e.label);
    assert(unstable.length > 0, 'the rig sample should have a destabilising gain');
    for (const label of unstable) assert(rows.some((t) => t.startsWith(label) && t.includes('UNSTABLE')), `${label} is not marked unstable`);
    const danger = await page.$$eval('#own-advice li.danger', (lis) => lis.length);
    assert(danger >= 1, 'the destabilising warning is not prominent');
    // The figures: predictions on the validation data and the closed loops with a cloud.
    const charts = await page.evaluate(() => window.ddppOwnData.charts);
    assert(charts.predictions.length === 4 && charts.clouds.length > 0, `${charts.predictions.length} prediction charts, ${charts.clouds.length} clouds`);
    const drawn = await page.$$eval(['own-fig-predictions', 'own-fig-loops'].map((id) => `#${id}`).join(','), (cs) => cs.map((c) => {
      const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
      for (let i = 4; i < d.length; i += 4) if (d[i] !== d[0] || d[i + 1] !== d[1]) return c.width > 50;
      return false;
    }));
    assert(drawn.every(Boolean), `blank figure: ${drawn}`);
    const [svgDownload] = await Promise.all([page.waitForEvent('download'), page.click('button[data-own-export="svg"][data-canvas="own-fig-loops"]')]);
    const svg = fs.readFileSync(await svgDownload.path(), 'utf8');
    assert(svgDownload.suggestedFilename() === 'ddpp-own-closed-loops.svg' && svg.includes('validation model'), svgDownload.suggestedFilename());
    const [predSvg] = await Promise.all([page.waitForEvent('download'), page.click('button[data-own-export="svg"][data-canvas="own-fig-predictions"]')]);
    assert(fs.readFileSync(await predSvg.path(), 'utf8').includes('measured'), 'the prediction SVG has no measured line');
    // The exported JSON is the CLI's, every series included.
    const [download] = await Promise.all([page.waitForEvent('download'), page.click('#own-export-json')]);
    const exported = JSON.parse(fs.readFileSync(await download.path(), 'utf8'));
    const all = compareJson(exported, want, 'export');
    assert(all > compared, `${all} numbers in the export`);
    await page.close();
  });

  await check('own data worker: a 200 000-row file is identified, then validated, while frames run and no main-thread task takes a large share of the job', async () => {
    const file = bigFile();
    const page = await openOwn(browser, url, problems, { width: 1280, height: 900 });
    await loadSample(page, 'robot-run.csv');
    await watchMainThread(page);
    const n = await page.evaluate(() => window.ddppOwnData.finalCount);
    const rendered = await page.evaluate(() => window.ddppOwnData.renderCount);
    await page.setInputFiles('#own-file', file);
    await page.waitForFunction((k) => window.ddppOwnData.renderCount > k && window.ddppOwnData.result?.data.rows === 200000, rendered, { timeout: TIMEOUT });
    const first = await page.evaluate(() => ({ final: window.ddppOwnData.final, ms: window.ddppOwnData.firstMs, framesSoFar: window.__frames }));
    await waitForFinal(page, n);
    const { long, frames } = await stopWatching(page);
    const r = await page.evaluate(() => window.ddppOwnData.result);
    assert(r.data.rows === 200000 && r.validation?.kind === 'folds' && r.bootstrap?.resamples > 0, `${r.data.rows} rows, ${r.validation?.kind}, ${r.bootstrap?.resamples}`);
    assert(first.final === false, 'the identification did not come before the validation');
    const worst = long.length ? Math.max(...long) : 0;
    const ms = await page.evaluate(() => window.ddppOwnData.lastMs);
    // The work is the worker's: the page kept drawing frames, and no main-thread task took a
    // large share of the job (a parse or solve on the main thread would be one task spanning
    // most of it). A share, not a fixed number of ms: both scale with the machine's load; the
    // absolute figures are bench-own.mjs's.
    assert(frames >= 10, `only ${frames} animation frames ran meanwhile`);
    assert(worst <= 0.25 * ms, `a main-thread task of ${worst.toFixed(0)} ms in a job of ${ms.toFixed(0)} ms (tasks ${long.map((x) => x.toFixed(0)).join(', ')} ms)`);
    console.log(`       (200 000 rows: identification on screen after ${first.ms.toFixed(0)} ms, validated after ${ms.toFixed(0)} ms; ${frames} frames; ${long.length} tasks ≥ 50 ms, longest ${worst.toFixed(0)} ms)`);
    await page.close();
  });

  await check('own data worker: Cancel stops the worker and keeps the previous result; the next setting computes in a fresh one', async () => {
    const page = await openOwn(browser, url, problems, { width: 1280, height: 900 });
    await loadSample(page, 'rig.csv');
    const before = await screenState(page);
    const workers = await page.evaluate(() => window.ddppOwnData.workersCreated);
    await page.fill('#own-resamples', '5000');
    await until(page, () => window.ddppOwnData.busy && !document.getElementById('own-progress-row').hidden);
    await page.click('#own-cancel');
    await until(page, () => !window.ddppOwnData.busy && window.ddppOwnData.lastOutcome?.status === 'cancelled');
    await settle(page);
    assert(!(await page.evaluate(() => window.ddppOwnData.hasWorker)), 'the worker is still alive');
    assert((await page.textContent('#own-error')).startsWith('Cancelled'), await page.textContent('#own-error'));
    assert(await page.isHidden('#own-progress-row'), 'the progress row is still shown');
    const after = await screenState(page);
    // A partial result of the cancelled job may have been shown: the previous one is back.
    for (const k of ['summary', 'estimators', 'validation', 'advice']) assert(after[k] === before[k], `after Cancel: ${k} changed`);
    const n = await page.evaluate(() => window.ddppOwnData.finalCount);
    await page.fill('#own-resamples', '20');
    await waitForFinal(page, n);
    const r = await page.evaluate(() => window.ddppOwnData.result);
    assert(r.bootstrap.resamples === 20, `${r.bootstrap.resamples} resamples`);
    assert((await page.evaluate(() => window.ddppOwnData.workersCreated)) === workers + 1, 'no fresh worker');
    await page.close();
  });

  await check('own data worker: a bad validation field is refused naming it, and the result stays', async () => {
    const page = await openOwn(browser, url, problems, { width: 1280, height: 900 });
    await loadSample(page, 'two-mass.csv');
    const before = await screenState(page);
    const cases = [
      // Named by the controls' labels, not the request's paths.
      ['#own-folds', '1', 'Folds K must be a whole number between 2 and 20 (got "1")'],
      ['#own-horizon', '2.5', 'k-step horizon k (samples) must be a whole number'],
      ['#own-resamples', '99999', 'Bootstrap resamples must be a whole number between 0 and 5000'],
      ['#own-instrument-lag', '-1', 'IV instrument lag (samples) must be a whole number between 0 and 50'],
      ['#own-block', '0', 'Block length (rows) must be'],
    ];
    for (const [selector, value, message] of cases) {
      const old = await page.inputValue(selector);
      await page.fill(selector, value);
      await until(page, (m) => document.getElementById('own-error').textContent.includes(m), message);
      await settle(page);
      const error = await page.textContent('#own-error');
      assert(error.includes('last valid setting') && !/validation\.|bootstrap\.|instrumentLag/.test(error), error);
      assert((await page.getAttribute(selector, 'aria-invalid')) === 'true', `${selector} is not marked invalid`);
      assertSame(before, await screenState(page), `${selector} = ${value}`);
      await page.evaluate(([s, v]) => { document.querySelector(s).value = v; }, [selector, old]);
    }
    // A data-dependent refusal comes from the worker's second run: the previous result comes back.
    const n = await page.evaluate(() => window.ddppOwnData.renderCount);
    await page.fill('#own-block', '100000');
    await until(page, () => document.getElementById('own-error').textContent.includes('Block length (rows)'));
    await until(page, () => !window.ddppOwnData.busy);
    await settle(page);
    const after = await screenState(page);
    for (const k of ['summary', 'estimators', 'validation', 'advice']) assert(after[k] === before[k], `block length 100000: ${k} changed`);
    assert(after.count > n, 'the first run\'s partial result was not shown and then replaced by the previous one');
    assert((await page.getAttribute('#own-block', 'aria-invalid')) === 'true', 'the block length is not marked invalid');
    // The validation kind "file" without a file says so.
    await page.fill('#own-block', '');
    await page.selectOption('#own-validation', 'file');
    await until(page, () => document.getElementById('own-error').textContent.includes('no validation file'));
    await page.close();
  });

  await check('own data worker: a second file validates the first', async () => {
    const page = await openOwn(browser, url, problems, { width: 1280, height: 900 });
    await loadSample(page, 'two-mass.csv');
    const text = fs.readFileSync(path.join(ROOT, 'www', 'samples', 'two-mass.csv'), 'utf8');
    const lines = text.split('\n');
    const header = lines.findIndex((l) => !l.startsWith('#'));
    const body = lines.slice(header + 1).filter(Boolean);
    const second = [lines[header], ...body.slice(body.length / 2)].join('\n');
    const n = await page.evaluate(() => window.ddppOwnData.finalCount);
    await page.setInputFiles('#own-validate-file', { name: 'second.csv', mimeType: 'text/csv', buffer: Buffer.from(second) });
    await waitForFinal(page, n);
    const r = await page.evaluate(() => window.ddppOwnData.result);
    assert(r.validation.kind === 'file' && r.validation.description.startsWith('a second record'), r.validation.description);
    assert((await page.textContent('#own-validation-description')).includes('a second record'), 'the description is not shown');
    await page.close();
  });

  await check('own data worker: no console errors or page errors', async () => {
    assert(problems.length === 0, problems.join('; '));
  });
}
