// The "Own data" tab in the browser: each sample loads and is identified, changing the columns
// and the poles reruns, the figures are drawn and exported, a malformed file and a too-large one
// are refused in words (line and column) while the result and the pixels on screen stay, and a
// file dropped on the zone loads like a picked one. Part of e2e.mjs (same server and count).

import fs from 'node:fs';
import { TIMEOUT, check, assert, openPage, settle } from './lib.mjs';

/** Opens the page on the Own data tab. */
async function openOwn(browser, url, problems, opts) {
  const page = await openPage(browser, url, problems, opts);
  await page.click('#tab-owndata');
  await page.waitForFunction(() => Boolean(window.ddppOwnData), null, { timeout: TIMEOUT });
  return page;
}

/** The number of final (validated) results the tab has rendered. */
function ownCount(page) {
  return page.evaluate(() => window.ddppOwnData.finalCount);
}

/** Waits until the tab has rendered more than `n` final results and drawn their figures. */
function waitForOwn(page, n, timeout = TIMEOUT) {
  return page.waitForFunction((k) => window.ddppOwnData.finalCount > k && window.ddppOwnData.drawn, n, { timeout });
}

/** Loads sample `name` and waits for its result. */
async function loadSample(page, name) {
  const n = await ownCount(page);
  await page.selectOption('#own-sample', name);
  await page.click('#own-load-sample');
  await waitForOwn(page, n);
  await settle(page);
}

/** Everything a refused input must leave as it was: the result's text, tables and pixels. */
function screenState(page) {
  return page.evaluate(() => ({
    count: window.ddppOwnData.renderCount,
    summary: document.getElementById('own-summary').textContent,
    estimators: document.getElementById('own-estimators').textContent,
    matrices: document.getElementById('own-matrices').textContent,
    pixels: [...document.querySelectorAll('#panel-owndata canvas')].map((c) => c.toDataURL()),
  }));
}

/** Asserts that nothing of the result on screen changed. */
function assertSame(before, after, what) {
  assert(after.count === before.count, `${what}: the tab re-rendered`);
  for (const k of ['summary', 'estimators', 'matrices']) assert(after[k] === before[k], `${what}: ${k} changed`);
  assert(after.pixels.length === before.pixels.length && after.pixels.every((p, i) => p === before.pixels[i]), `${what}: canvas pixels changed`);
}

/** True when a canvas holds more than one colour (something was drawn). */
function drawnOn(page, id) {
  return page.$eval(`#${id}`, (c) => {
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    for (let i = 4; i < d.length; i += 4) if (d[i] !== d[0] || d[i + 1] !== d[1] || d[i + 2] !== d[2]) return c.width > 50;
    return false;
  });
}

/** Drops a file built in the page (`text`, or `bytes` zeros) on the drop zone. */
async function dropFile(page, name, { text, bytes }) {
  const dt = await page.evaluateHandle(({ n, t, b }) => {
    const data = new DataTransfer();
    data.items.add(new File([t ?? new Uint8Array(b)], n, { type: 'text/csv' }));
    return data;
  }, { n: name, t: text, b: bytes });
  await page.dispatchEvent('#own-drop', 'drop', { dataTransfer: dt });
}

/** Runs the checks of the Own data tab. */
export async function runOwnData(browser, url) {
  const problems = [];

  await check('own data: the robot sample identifies back to the lab\'s own TLS+PF solve, drawn and tabled', async () => {
    const page = await openOwn(browser, url, problems, { width: 1280, height: 720 });
    await loadSample(page, 'robot-run.csv');
    const status = await page.textContent('#own-file-status');
    assert(status.includes('robot-run.csv: 461 rows, 23 columns'), status);
    const r = await page.evaluate(() => window.ddppOwnData.result);
    const lab = await page.evaluate(() => window.ddpp.result.subsystems[0].solves.find((s) => s.label === 'TLS+PF').outcome);
    assert(r.label === 'TLS+PF' && r.data.states.length === 4 && r.data.inputs[0] === 'u1', `${r.label} ${r.data.states}`);
    const worst = Math.max(...r.f[0].map((x, i) => Math.abs(x - lab.f[0][i]) / Math.abs(lab.f[0][i])));
    assert(worst < 1e-9, `F differs from the lab's by ${worst}`);
    assert(await drawnOn(page, 'own-fig-poles') && await drawnOn(page, 'own-fig-residuals'), 'a figure is blank');
    const rows = await page.$$eval('#own-estimators tbody tr', (trs) => trs.length);
    assert(rows === r.estimators.length && rows === 14, `${rows} estimator rows`);
    assert((await page.textContent('#own-diagnostics')).includes('5 of 5 needed'), 'rank not shown');
    console.log(`       (every estimator on the 460-sample robot record in the browser: ${(await page.evaluate(() => window.ddppOwnData.lastMs)).toFixed(1)} ms)`);
    // The figures export as SVG from the same drawing code.
    const [download] = await Promise.all([page.waitForEvent('download'), page.click('button[data-own-export="svg"][data-canvas="own-fig-poles"]')]);
    const svg = fs.readFileSync(await download.path(), 'utf8');
    assert(download.suggestedFilename() === 'ddpp-own-poles.svg' && svg.startsWith('<svg') && svg.includes('desired'), download.suggestedFilename());
    const overflow = await page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
    assert(overflow <= 0, `the page is ${overflow} px wider than the window`);
    await page.close();
  });

  await check('own data: the two-input sample, then other columns and poles rerun', async () => {
    const page = await openOwn(browser, url, problems, { width: 390, height: 800 });
    await loadSample(page, 'two-mass.csv');
    let r = await page.evaluate(() => window.ddppOwnData.result);
    assert(r.data.inputs.length === 2 && r.data.states.length === 4 && r.target.kind === 'data', `${r.data.inputs} ${r.target.kind}`);
    assert(Math.abs(r.data.samplingPeriod - 0.05) < 1e-12, `h = ${r.data.samplingPeriod}`);
    const overflow = await page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
    assert(overflow <= 0, `at 390 px the page is ${overflow} px wider than the window`);
    // Drop a state: n = 3, the pole field is refilled with three poles, the result follows.
    let n = await ownCount(page);
    await page.selectOption('#own-role-4', '');
    await waitForOwn(page, n);
    r = await page.evaluate(() => window.ddppOwnData.result);
    assert(r.data.states.join() === 'p1_m,p2_m,v1_m_s' && r.targetPoles.length === 3, `${r.data.states} ${r.targetPoles.length}`);
    assert((await page.textContent('#own-pole-count')).startsWith('3'), 'pole count not updated');
    // New poles, a complex pair among them.
    n = await ownCount(page);
    await page.fill('#own-poles', '0.2, 0.5+0.1i, 0.5-0.1i');
    await waitForOwn(page, n);
    r = await page.evaluate(() => window.ddppOwnData.result);
    const placed = r.closedLoopPoles.map(([re, im]) => `${re.toFixed(4)}${im.toFixed(4)}`).sort().join();
    assert(placed === ['0.2000'.concat('0.0000'), '0.5000-0.1000', '0.50000.1000'].sort().join(), `placed ${placed}`);
    // Another main method and a prefilter (two edits: each reruns, the last one wins).
    await page.selectOption('#own-method', 'twostep');
    await page.fill('#own-order', '4');
    await page.waitForFunction(() => window.ddppOwnData.result.label === '2-step+PF', null, { timeout: TIMEOUT });
    r = await page.evaluate(() => window.ddppOwnData.result);
    assert(r.prefilterOrder === 4 && r.estimators.length === 14, `${r.prefilterOrder} ${r.estimators.length}`);
    await page.close();
  });

  await check('own data: a malformed file, a too-large file and a bad setting are refused in words; the screen stays', async () => {
    const page = await openOwn(browser, url, problems, { width: 1280, height: 720 });
    await loadSample(page, 'robot-run.csv');
    const before = await screenState(page);
    await page.setInputFiles('#own-file', { name: 'bad.csv', mimeType: 'text/csv', buffer: Buffer.from('t,x,u\n0,1,2\n0.1,abc,3\n') });
    await page.waitForFunction(() => document.getElementById('own-file-status').dataset.kind === 'error', null, { timeout: TIMEOUT });
    let status = await page.textContent('#own-file-status');
    assert(status.includes('bad.csv line 3, column 2 (x): "abc" is not a number') && status.includes('on screen are from the last file'), status);
    await settle(page);
    assertSame(before, await screenState(page), 'malformed file');
    await dropFile(page, 'huge.csv', { bytes: 21 * 1024 * 1024 });
    await page.waitForFunction(() => document.getElementById('own-file-status').textContent.includes('too large'), null, { timeout: TIMEOUT });
    status = await page.textContent('#own-file-status');
    assert(status.includes('huge.csv is too large: 22.0 MB, more than the limit of 20 MiB'), status);
    assertSame(before, await screenState(page), 'too-large file');
    await page.fill('#own-poles', '0.5');
    await page.waitForFunction(() => document.getElementById('own-error').textContent.length > 0, null, { timeout: TIMEOUT });
    await settle(page);
    const poles = (await page.evaluate(() => window.ddppOwnData.result.targetPoles)).map(([re]) => String(re)).join(', ');
    const error = await page.textContent('#own-error');
    assert(error.includes('poles must list exactly 4 poles') && error.includes('last valid setting'), error);
    assert((await page.getAttribute('#own-poles', 'aria-invalid')) === 'true', 'the pole field is not marked invalid');
    assertSame(before, await screenState(page), 'bad poles');
    // The poles back and a start past the data, in one event: only the start is wrong.
    await page.evaluate((p) => {
      document.getElementById('own-poles').value = p;
      const start = document.getElementById('own-start');
      start.value = '999';
      start.dispatchEvent(new Event('input', { bubbles: true }));
    }, poles);
    await page.waitForFunction(() => document.getElementById('own-error').textContent.includes('Start i (row)'), null, { timeout: TIMEOUT });
    assert((await page.getAttribute('#own-start', 'aria-invalid')) === 'true', 'start is not marked invalid');
    assert((await page.getAttribute('#own-poles', 'aria-invalid')) === null, 'the pole field is still marked invalid');
    assertSame(before, await screenState(page), 'bad start');
    // The start back and a fold count the page refuses itself (the module's range): the control
    // its error's field names is marked, the others not.
    // The spinners' bounds are the module's ranges (src/identify/validation.rs: folds 2 … 20,
    // lags 2 … 200; bootstrap resamples 0 … 5000), not copies in the page.
    const bounds = await page.evaluate(() => ['own-folds', 'own-lags', 'own-resamples'].map((id) => [document.getElementById(id).min, document.getElementById(id).max]));
    assert(JSON.stringify(bounds) === JSON.stringify([['2', '20'], ['2', '200'], ['0', '5000']]), `spinner bounds ${JSON.stringify(bounds)}`);
    await page.evaluate(() => {
      document.getElementById('own-start').value = '0';
      const folds = document.getElementById('own-folds');
      folds.value = '1';
      folds.dispatchEvent(new Event('input', { bubbles: true }));
    });
    await page.waitForFunction(() => document.getElementById('own-error').textContent.includes('Folds K must'), null, { timeout: TIMEOUT });
    assert((await page.getAttribute('#own-folds', 'aria-invalid')) === 'true', 'the folds field is not marked invalid');
    assert((await page.getAttribute('#own-start', 'aria-invalid')) === null, 'start is still marked invalid');
    assertSame(before, await screenState(page), 'bad folds');
    const restarts = await page.evaluate(() => window.ddppOwnData.instances);
    assert(restarts === 1, `the module was replaced ${restarts - 1} times`);
    await page.close();
  });

  await check('own data: a file dropped on the zone loads like a picked one (the CLI\'s JSON too)', async () => {
    const page = await openOwn(browser, url, problems);
    const x0 = [];
    const u0 = [];
    let x = [0, 0];
    for (let k = 0; k < 40; k++) {
      const u = Math.sin(1.3 * k) + 0.5 * Math.cos(0.37 * k * k);
      x0.push(x);
      u0.push([u]);
      x = [0.6 * x[0] + 0.2 * x[1], -0.1 * x[0] + 0.5 * x[1] + u];
    }
    x0.push(x);
    const n = await ownCount(page);
    await dropFile(page, 'record.json', { text: JSON.stringify({ x0, u0, poles: [0.2, 0.3], method: 'ls' }) });
    await waitForOwn(page, n);
    const r = await page.evaluate(() => window.ddppOwnData.result);
    assert(r.label === 'LS' && Math.abs(r.a[0][0] - 0.6) < 1e-9 && Math.abs(r.b[1][0] - 1) < 1e-9, `${r.label} ${r.a}`);
    const status = await page.textContent('#own-file-status');
    assert(status.includes('record.json') && status.includes('JSON'), status);
    const csp = await page.evaluate(() => window.__csp);
    assert(csp.length === 0, `CSP violations: ${csp.join('; ')}`);
    await page.close();
  });

  await check('own data: a trap of the worker\'s module is survived: a fresh worker, the record parsed again, the setting computed', async () => {
    // The deliberate panic logs to the console, so this page's messages are not collected.
    const page = await openOwn(browser, url, [], { width: 1280, height: 720 });
    await loadSample(page, 'two-mass.csv');
    const workers = await page.evaluate(() => window.ddppOwnData.workersCreated);
    await page.evaluate(() => window.ddppOwnData.trapOnNextIdentify());
    const n = await ownCount(page);
    await page.fill('#own-poles', '0.3, 0.4, 0.5, 0.6');
    await waitForOwn(page, n);
    assert((await page.evaluate(() => window.ddppOwnData.workersCreated)) === workers + 1, 'the worker was not replaced');
    assert((await page.evaluate(() => window.ddppOwnData.lastOutcome.restarts)) === 1, 'no restart counted');
    assert(/restarted/.test(await page.textContent('#own-file-status')), 'the restart is not said');
    let r = await page.evaluate(() => window.ddppOwnData.result);
    assert(Math.abs(Math.max(...r.closedLoopPoles.map((p) => p[0])) - 0.6) < 1e-9, 'the retried setting was not computed');
    const m = await ownCount(page);
    await page.fill('#own-poles', '0.3, 0.4, 0.5, 0.61');
    await waitForOwn(page, m);
    r = await page.evaluate(() => window.ddppOwnData.result);
    assert(Math.abs(Math.max(...r.closedLoopPoles.map((p) => p[0])) - 0.61) < 1e-9, 'the fresh worker does not compute');
    await page.close();
  });

  await check('own data: no console errors or page errors', async () => {
    assert(problems.length === 0, problems.join('; '));
  });
}
