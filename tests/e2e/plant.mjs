// Browser checks of the robot tab's validation off the main thread (www/plant.js,
// plantrunner.js, plantworker.js, plantprotocol.js) on the real page: the verdicts and
// responses come from the worker and equal `ddpp validate --json` (and the page's own
// Lab.validate, to the last digit of the SVG); a 120 s horizon shows progress while animation
// frames keep running; Cancel keeps the previous verdicts; a setting changed mid-run gives the
// newer result only, and the page renders without waiting for the validation; a trap in the
// worker is recovered; without Worker the gains run on the page between frames. e2e.mjs calls
// runPlant(browser, url); `node run-plant.mjs` runs these checks alone.

import fs from 'node:fs';
import path from 'node:path';
import { ROOT, TIMEOUT, check, assert, openPage, setValue, frames, until, waitForRender, renderCount } from './lib.mjs';
import { cli } from './studies.mjs';

const OUT = path.join(ROOT, 'tests', 'e2e', 'out');
/** RK4 substeps per sample for the long runs (the RK4 reference integrator, not the faster default): 120 s at h = 0.1 s is 1200 × 160 = 192 000 steps per gain (the cap is 200 000), so each gain takes more than a frame. */
const SUBSTEPS = 160;
const LONG = `#experiment.integrator=rk4&experiment.substeps=${SUBSTEPS}`;

/** The rows of the verdict table as text. */
function tableRows(page) {
  return page.$$eval('#plant-table tbody tr', (trs) => trs.map((tr) => [...tr.children].map((c) => c.textContent)));
}

/** What a gain's model says beside what the robot does, from the two verdicts (the CLI's words). */
export function readingOf(v) {
  if (v.modelStaysUp) return v.staysUp ? 'the model says it is fine, and the robot stays up' : 'the model says it is fine, the robot falls';
  if (v.modelWithinBound) return `the model's prediction stays within the bound over the horizon, but its closed loop is unstable; the robot ${v.staysUp ? 'stays up' : 'falls'}`;
  return v.staysUp ? 'the model predicts a fall, the robot stays up' : 'the model predicts the fall too';
}

/** Checks the verdict table against the CLI's runs (the words, the settling time, the overshoot, the peak after 1 s and the model's reading, as the page rounds them). */
async function assertTableIs(page, want) {
  const rows = await tableRows(page);
  assert(rows.length === want.runs.length + want.skipped.length, `${rows.length} rows, the CLI has ${want.runs.length} runs`);
  const heads = await page.$$eval('#plant-table thead th', (ths) => ths.map((t) => t.textContent));
  assert(heads[5] === 'Peak |θb| after 1 s' && heads[6] === 'Its model says', `headings ${JSON.stringify(heads)}`);
  want.runs.forEach((r, i) => {
    const v = r.verdict;
    const words = v.staysUp ? 'stays up' : `falls at t = ${v.fallTime.toFixed(2)} s`;
    const late = typeof v.latePeakDeg === 'number' ? `${v.latePeakDeg.toPrecision(3)}°` : '–';
    const expected = [r.label, null, words, typeof v.settlingTime === 'number' ? `${v.settlingTime.toFixed(2)} s` : '–', v.staysUp ? `${v.overshootPercent.toFixed(1)} %` : '–', late, readingOf(v)];
    expected.forEach((cell, k) => assert(cell === null || rows[i][k] === cell, `${r.label}, column ${k}: "${rows[i][k]}", the CLI gives "${cell}"`));
  });
}

/** Checks the page's verdicts (the numbers) against the CLI's: native and wasm32 may round a few library functions differently. */
async function assertVerdictsAre(page, want) {
  const got = await page.evaluate(() => window.ddpp.plant.state.validation);
  assert(got.runs.length === want.runs.length && got.samples === want.time.length, `${got.runs.length} runs of ${got.samples} samples, the CLI has ${want.runs.length} of ${want.time.length}`);
  got.runs.forEach((r, i) => {
    const w = want.runs[i];
    assert(r.label === w.label && r.verdict.staysUp === w.verdict.staysUp, `${r.label}: ${JSON.stringify(r.verdict)}, the CLI ${JSON.stringify(w.verdict)}`);
    assert(r.verdict.modelStaysUp === w.verdict.modelStaysUp, `${r.label} modelStaysUp: ${r.verdict.modelStaysUp}, the CLI ${w.verdict.modelStaysUp}`);
    for (const k of ['fallTime', 'settlingTime', 'overshootPercent', 'latePeakDeg']) {
      const [x, y] = [r.verdict[k], w.verdict[k]];
      const same = x === y || (typeof x === 'number' && typeof y === 'number' && Math.abs(x - y) <= 1e-9 * Math.max(1, Math.abs(y)));
      assert(same, `${r.label} ${k}: ${x}, the CLI ${y}`);
    }
  });
}

/** The page's robot-tab workers (the studies' pool has its own). */
function plantWorkers(page) {
  return page.workers().filter((w) => w.url().endsWith('/plantworker.js'));
}

/** Call before ending the robot tab's worker: returns a function that resolves once it has closed (it runs no more and can post nothing). */
function watchPlantWorkerClose(page) {
  const closed = Promise.all(plantWorkers(page).map((w) => new Promise((resolve) => w.once('close', resolve))));
  return () => Promise.race([closed, new Promise((_, reject) => setTimeout(() => reject(new Error('the robot tab\'s worker did not close')), TIMEOUT))]);
}

/** Sets a plant field as typing would. */
function setPlant(page, id, value) {
  return setValue(page, `#${id}`, value);
}

/**
 * Once the running validation has done a gain (in the animation frame that sees it, so that it
 * is surely still running), sets `selector` to `value` as typing would, or with `selector`
 * 'cancel' focuses Cancel and clicks it. Resolves to the gains done then.
 */
async function midRun(page, selector, value = '') {
  const handle = await page.waitForFunction(([sel, v]) => {
    const p = window.ddpp.plant.state.pending;
    if (!p || p.done < 1) return false;
    const el = document.querySelector(sel === 'cancel' ? '#plant-cancel' : sel);
    if (sel === 'cancel') {
      el.focus();
      el.click();
    } else {
      el.value = v;
      el.dispatchEvent(new Event('input', { bubbles: true }));
    }
    return { done: p.done };
  }, [selector, value], { polling: 'raf', timeout: TIMEOUT });
  return (await handle.jsonValue()).done;
}

/** How many validations the page has taken so far. */
function adoptedCount(page) {
  return page.evaluate(() => window.ddpp.plant.state.adopted.length);
}

/** Waits until the page has taken more than `n` validations; resolves to the last one ({settings, mode, restarts}). */
async function nextAdopted(page, n) {
  await until(page, (k) => window.ddpp.plant.state.adopted.length > k, n);
  return page.evaluate(() => window.ddpp.plant.state.adopted.at(-1));
}

/**
 * Waits, polling once per animation frame, until `frameGoal` frames have each seen more gains
 * done than the frame before, or the validation ended. A main thread held by the validation
 * would let no frame run between its start and its end, so the frames could see at most one
 * change; this holds at any speed of the machine. Resolves to {ended, frames} and, when it did
 * not end, what the tab showed in that frame (the run still going): {bar, value, max, text,
 * stale, cancel, run}.
 */
async function framesSeeingProgress(page, frameGoal) {
  const handle = await page.waitForFunction((goal) => {
    const p = window.ddpp.plant.state.pending;
    const w = (window.__plantFrames ??= { last: -1, frames: 0 });
    if (!p) return { ended: true, frames: w.frames };
    if (p.done > w.last && w.last >= 0) w.frames += 1;
    w.last = p.done;
    if (w.frames < goal) return false;
    const byId = (id) => document.getElementById(id);
    return {
      ended: false, frames: w.frames, bar: !byId('plant-progress').hidden, value: byId('plant-progress').value, max: byId('plant-progress').max,
      text: byId('plant-progress-text').textContent, stale: byId('plant-table').classList.contains('stale'), cancel: !byId('plant-cancel').disabled, run: !byId('plant-run').disabled,
    };
  }, frameGoal, { polling: 'raf', timeout: TIMEOUT });
  const seen = await handle.jsonValue();
  await page.evaluate(() => { delete window.__plantFrames; });
  return seen;
}

/** All checks of the robot tab's validation; `url` is the server's URL of www/. */
export async function runPlant(browser, url) {
  const problems = [];
  let want = {};
  let cliError = null;
  try {
    fs.mkdirSync(OUT, { recursive: true });
    const file = path.join(OUT, 'substeps.json');
    fs.writeFileSync(file, JSON.stringify({ experiment: { integrator: 'rk4', substeps: SUBSTEPS } }));
    const [base, long5, long6, long8, long9] = await Promise.all([
      cli(['validate', '--json']),
      cli(['validate', file, '--horizon', '120', '--json']),
      cli(['validate', file, '--horizon', '120', '--tilt', '6', '--json']),
      cli(['validate', file, '--horizon', '120', '--tilt', '8', '--json']),
      cli(['validate', file, '--horizon', '120', '--tilt', '9', '--json']),
    ]);
    want = { base, long5, long6, long8, long9 };
  } catch (e) {
    cliError = e;
  }
  let page;

  await check('plant: the verdicts and responses come from a worker and equal ddpp validate --json and the page\'s own validate', async () => {
    if (cliError) throw cliError;
    page = await openPage(browser, url, problems);
    assert(plantWorkers(page).length === 0, 'the robot tab\'s worker runs before the tab was shown');
    await page.click('#tab-plant');
    const taken = await nextAdopted(page, 0);
    assert(taken.mode === 'worker' && taken.restarts === 0, `taken from ${taken.mode} after ${taken.restarts} restarts`);
    assert(plantWorkers(page).length === 1, `${plantWorkers(page).length} robot-tab workers`);
    await assertTableIs(page, want.base);
    await assertVerdictsAre(page, want.base);
    assert(/in a worker/.test(await page.textContent('#plant-timing')), 'the timing does not say where it ran');
    assert((await page.evaluate(() => window.ddpp.figure('fig-plant-responses')?.kind)) === 'validation', 'no responses drawn');
    // The trajectories the worker computed are those of the page's own Lab.validate: the
    // figures drawn from them are the same to the last digit.
    const same = await page.evaluate(() => {
      const Lab = window.ddpp.lab.constructor;
      const own = new Lab();
      own.runFast(window.ddpp.config);
      own.validate(window.ddpp.plant.state.validation.settings);
      const svgs = (lab) => [lab.validationSvg('', ''), lab.validationSvg('TLS+PF,model', 'TLS'), lab.frameCount('validation')];
      const result = JSON.stringify(svgs(own)) === JSON.stringify(svgs(window.ddpp.lab));
      own.free();
      return result;
    });
    assert(same, 'the adopted validation draws differently from the page\'s own validate');
    assert(await page.isEnabled('#plant-run') && !(await page.isEnabled('#plant-cancel')), 'Simulate disabled or Cancel enabled when idle');
  });
  if (page) await page.close();

  await check('plant: a 120 s horizon shows progress while animation frames keep running, then the verdicts of ddpp validate --horizon 120', async () => {
    if (cliError) throw cliError;
    page = await openPage(browser, `${url}${LONG}`, problems);
    await page.click('#tab-plant');
    await nextAdopted(page, 0);
    const n = await adoptedCount(page);
    await setPlant(page, 'plant-horizon', '120');
    // The validation starts at the page's next render (not inside the input event): wait for it.
    await until(page, () => window.ddpp.plant.state.pending !== null || window.ddpp.plant.state.adopted.length > 0 && window.ddpp.plant.state.adopted.at(-1).settings.horizon === 120);
    assert(await page.evaluate(() => window.ddpp.plant.state.pending !== null), 'no validation started');
    const mid = await framesSeeingProgress(page, 3);
    assert(!mid.ended, `the validation ended after progress in only ${mid.frames} animation frames`);
    assert(mid.bar && mid.max === want.long5.runs.length && mid.value >= 1, `progress ${JSON.stringify(mid)}`);
    assert(/gains done, in a worker/.test(mid.text) && /earlier setting/.test(mid.text), `progress text "${mid.text}"`);
    assert(mid.stale && mid.cancel && !mid.run, `while running: ${JSON.stringify(mid)}`);
    const taken = await nextAdopted(page, n);
    assert(taken.settings.horizon === 120 && taken.mode === 'worker', JSON.stringify(taken));
    await assertTableIs(page, want.long5);
    await assertVerdictsAre(page, want.long5);
    assert(!(await page.$eval('#plant-table', (t) => t.classList.contains('stale'))), 'still marked stale');
    assert(await page.isHidden('#plant-progress'), 'the progress bar stays after the end');
  });

  await check('plant: Cancel stops the run and terminates its worker; the previous verdicts stay, marked as of an earlier setting', async () => {
    if (!page) throw new Error('no page');
    const before = await tableRows(page);
    const n = await adoptedCount(page);
    assert(plantWorkers(page).length === 1, `${plantWorkers(page).length} robot-tab workers`);
    const workersClosed = watchPlantWorkerClose(page);
    await setPlant(page, 'plant-tilt', '6');
    const done = await midRun(page, 'cancel');
    const status = await page.textContent('#plant-status');
    assert(status.startsWith(`Cancelled after ${done} of 7 gains.`), `cancelled after ${done} gains, the status says "${status}"`);
    assert(/^Cancelled after \d of 7 gains\. The verdicts and responses shown are of an earlier setting/.test(status), `status "${status}"`);
    assert(await page.$eval('#plant-table', (t) => t.classList.contains('stale')), 'the kept verdicts are not marked');
    assert(/for an earlier setting/.test(await page.textContent('#plant-table caption')), 'the table caption does not say so');
    assert(JSON.stringify(await tableRows(page)) === JSON.stringify(before), 'the verdicts changed on cancel');
    assert(await page.evaluate(() => document.activeElement?.id) === 'plant-run', 'focus did not move to Simulate');
    await workersClosed();
    assert(plantWorkers(page).length === 0, 'the robot tab\'s worker is alive after cancel');
    await frames(page, 5);
    assert(await adoptedCount(page) === n && await page.evaluate(() => window.ddpp.plant.state.pending === null), 'a validation was taken or started after cancel');
    // A redraw of the page does not start it again; Simulate does.
    await page.evaluate(() => window.ddpp.redraw());
    assert(await page.evaluate(() => window.ddpp.plant.state.pending === null), 'a redraw restarted the cancelled validation');
    await page.keyboard.press('Enter');
    const taken = await nextAdopted(page, n);
    assert(taken.settings.tiltDeg === 6, JSON.stringify(taken));
    await assertTableIs(page, want.long6);
  });

  await check('plant: a setting changed mid-run gives the newer result only, and the page renders without waiting for the validation', async () => {
    if (!page) throw new Error('no page');
    const n = await adoptedCount(page);
    await setPlant(page, 'plant-tilt', '7');
    await midRun(page, '#plant-tilt', '8');
    const taken = await nextAdopted(page, n);
    const all = await page.evaluate((k) => window.ddpp.plant.state.adopted.slice(k), n);
    assert(all.length === 1 && taken.settings.tiltDeg === 8, `taken: ${JSON.stringify(all)}`);
    await assertTableIs(page, want.long8);
    assert(/from a 8° tilt/.test(await page.textContent('#plant-status')), 'the status is not of the 8° tilt');
    // The result on screen changes mid-run (M): the page renders at once, the running validation
    // is dropped and one of the new result is taken, once.
    const m = await adoptedCount(page);
    await setPlant(page, 'plant-tilt', '9');
    await midRun(page, '#pf-order', '7');
    // The render of M = 7 itself (another render, e.g. of the tilt's adoption, may come first).
    await until(page, () => window.ddpp.config?.solver?.prefilter?.order === 7 && window.ddpp.plant.state.pending !== null);
    // Rendered in the frame after the input, with the validation of the new result started
    // and running (its first gain takes more than a frame).
    const during = await page.evaluate(() => ({ pending: window.ddpp.plant.state.pending?.done ?? null, m: window.ddpp.config.solver.prefilter.order }));
    assert(during.m === 7 && during.pending !== null && during.pending < 7, `after the render: ${JSON.stringify(during)}`);
    const last = await nextAdopted(page, m);
    const since = await page.evaluate((k) => window.ddpp.plant.state.adopted.slice(k), m);
    assert(since.length === 1 && last.settings.tiltDeg === 9, `taken: ${JSON.stringify(since)}`);
    assert(await page.evaluate(() => window.ddpp.config.solver.prefilter.order) === 7, 'M is not 7');
    const svgOfM7 = await page.evaluate(() => {
      const Lab = window.ddpp.lab.constructor;
      const own = new Lab();
      own.runFast(window.ddpp.config);
      own.validate(window.ddpp.plant.state.validation.settings);
      const same = own.validationSvg('', '') === window.ddpp.lab.validationSvg('', '');
      own.free();
      return same;
    });
    assert(svgOfM7, 'the verdicts taken are not of the result on screen (M = 7)');
    const k = await renderCount(page);
    await setValue(page, '#pf-order', '6');
    await waitForRender(page, k);
    const back = await nextAdopted(page, m + 1);
    assert(back.settings.tiltDeg === 9, JSON.stringify(back));
    await assertTableIs(page, want.long9);
  });

  await check('plant: a trap in the worker is recovered: a fresh worker, the crash in the status line, the verdicts of the setting on screen', async () => {
    if (!page) throw new Error('no page');
    const created = await page.evaluate(() => window.ddpp.plant.runner.workersCreated);
    const n = await adoptedCount(page);
    await page.evaluate(() => window.ddpp.plant.trapNextValidation());
    await setPlant(page, 'plant-tilt', '5');
    const taken = await nextAdopted(page, n);
    assert(taken.restarts === 1 && taken.settings.tiltDeg === 5, JSON.stringify(taken));
    assert(await page.evaluate(() => window.ddpp.plant.runner.workersCreated) === created + 1, 'no fresh worker');
    const status = await page.textContent('#plant-status');
    assert(/crashed and was restarted/.test(status) && /7 gains on the nonlinear robot from a 5° tilt/.test(status), `status "${status}"`);
    await assertTableIs(page, want.long5);
    assert(await page.evaluate(() => window.ddpp.restarts) === 0, 'the page\'s own module was restarted');
    assert(/up to date/.test(await page.textContent('#status')), 'the page\'s status line is not "up to date"');
  });

  await check('plant: no console errors or page errors besides the deliberate panic', async () => {
    const unexpected = problems.filter((p) => !/panicked at|memory access out of bounds/.test(p));
    assert(unexpected.length === 0, unexpected.join('; '));
  });
  await page?.close();

  await check('plant: without Worker the gains run on the page between animation frames, with the same verdicts', async () => {
    if (cliError) throw cliError;
    const context = await browser.newContext({ viewport: { width: 1400, height: 900 } });
    await context.addInitScript(() => { Object.defineProperty(window, 'Worker', { value: undefined }); });
    const own = [];
    const p = await openPage(context, `${url}${LONG}`, own);
    await p.click('#tab-plant');
    await nextAdopted(p, 0);
    const n = await adoptedCount(p);
    await setPlant(p, 'plant-horizon', '120');
    const seen = await framesSeeingProgress(p, 3);
    assert(!seen.ended, `the validation ended after progress in only ${seen.frames} animation frames`);
    assert(/gains done, on the page/.test(seen.text) && seen.cancel, `while running: ${JSON.stringify(seen)}`);
    const taken = await nextAdopted(p, n);
    assert(taken.mode === 'main-thread', `taken from ${taken.mode}`);
    await assertTableIs(p, want.long5);
    await assertVerdictsAre(p, want.long5);
    assert(/on the page/.test(await p.textContent('#plant-timing')), 'the timing does not say where it ran');
    assert(p.workers().length === 0, 'a worker runs where there is no Worker');
    assert(own.length === 0, own.join('; '));
    await context.close();
  });
}
