// Browser end-to-end test of the ddpp page: `npm install && node e2e.mjs` in tests/e2e.
// Starts scripts/serve.mjs on a free port, drives Debian's Chromium through playwright-core,
// prints one line per check and ends with "N passed, M failed" (exit code 1 if any failed).

import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { spawn } from 'node:child_process';
import { runChecks, waitForRender, renderCount, ROOT, TIMEOUT, check, assert, openPage, columnTexts, setValue, setAndRender, canvasPixels, settle, until, labelText } from './lib.mjs';
import { runHostile } from './hostile.mjs';
import { runFigures } from './figures.mjs';
import { runStudies } from './studies.mjs';
import { runWhatIf } from './whatif.mjs';
import { runPlant } from './plant.mjs';
import { runOwnData } from './owndata.mjs';
import { runOwnWorker } from './ownworker.mjs';
import { runStability } from './stability.mjs';
import { runOffline } from './offline.mjs';
import { runEmbed } from './embed.mjs';
import { runReport } from './report.mjs';
import { runLesson } from './lesson.mjs';
import { runA11y } from './a11y.mjs';
import { runReading } from './reading.mjs';
import { runChanges } from './changes.mjs';
import { runRobotParams } from './robotparams.mjs';
import { runStudyReadings } from './studyreadings.mjs';

const OUT = path.join(ROOT, 'tests', 'e2e', 'out');
const METRIC_KEYS = ['dlAd1', 'dA1', 'dB1', 'dlA1', 'dG1', 'dlAd2', 'dA2', 'dB2', 'dlA2', 'dG2'];
/** Checks that a bad value in `selector` shows an error naming the control by its label (not by its path `field`) and keeps the previous result. */
async function expectRejected(page, selector, value, field, errorSelector, extra) {
  const metrics = await page.$eval('#metrics', (t) => t.textContent);
  const pixels = await canvasPixels(page);
  const n = await renderCount(page);
  await setValue(page, selector, value);
  await page.waitForFunction((sel) => document.querySelector(sel)?.textContent.trim().length > 0, errorSelector, { timeout: TIMEOUT });
  await settle(page);
  const error = await page.textContent(errorSelector);
  // Named by the control's on-screen label, not by the configuration path `field` (issue 15 item 5).
  const name = await labelText(page, selector.slice(1));
  assert(error.includes(name) && !error.includes(field), `error "${error}" does not name "${name}" (or shows the path ${field})`);
  if (extra) assert(extra.test(error), `error "${error}" does not match ${extra}`);
  const status = await page.textContent('#status');
  assert(status.includes(name) && !status.includes(field), `status "${status}" does not name "${name}" (or shows the path ${field})`);
  assert((await page.getAttribute(selector, 'aria-invalid')) === 'true', 'control not marked aria-invalid');
  assert((await renderCount(page)) === n, 'the page re-rendered after a bad input');
  assert((await page.$eval('#metrics', (t) => t.textContent)) === metrics, 'metrics changed after a bad input');
  const after = await canvasPixels(page);
  assert(after.length === pixels.length && after.every((p, i) => p === pixels[i]), 'canvas pixels changed after a bad input');
}

/** Every visible, enabled control that Tab should reach. */
function focusableIds(page) {
  return page.$$eval('#controls input, #controls select, #controls textarea, #controls button, #presets button, #pole-zoom', (els) => els
    .filter((e) => !e.disabled && e.offsetParent !== null && !e.closest('details:not([open])'))
    .map((e) => e.id || `${e.tagName.toLowerCase()}[${e.dataset.preset ?? e.dataset.seed ?? e.getAttribute('aria-label') ?? e.textContent}]`));
}

/** Presses Tab until focus comes back round, collecting what was focused. */
async function tabThrough(page, max = 200) {
  await page.evaluate(() => document.activeElement?.blur());
  const seen = [];
  for (let i = 0; i < max; i++) {
    await page.keyboard.press('Tab');
    const id = await page.evaluate(() => {
      const e = document.activeElement;
      if (!e || e === document.body) return null;
      return e.id || `${e.tagName.toLowerCase()}[${e.dataset.preset ?? e.dataset.seed ?? e.getAttribute('aria-label') ?? e.textContent}]`;
    });
    if (id && seen.includes(id)) break;
    if (id) seen.push(id);
  }
  return seen;
}

/** The expected values of the controls for a configuration. */
function expectedControls(config) {
  return {
    method: config.solver.method,
    'exc-kind': config.experiment.excitation.kind,
    'target-kind': config.target.kind,
    feedback: config.experiment.feedback,
    'pf-order': String(config.solver.prefilter.order),
    ...Object.fromEntries(config.experiment.noiseStd.map((s, i) => [`sigma-${i}`, s])),
  };
}

/** Compares the controls with a preset's configuration. */
async function assertControlsMatch(page, config) {
  for (const [id, want] of Object.entries(expectedControls(config))) {
    const got = await page.inputValue(`#${id}`);
    const same = typeof want === 'number' ? Math.abs(Number(got) - want) <= 1e-12 : got === want;
    assert(same, `#${id} is "${got}", expected "${want}"`);
  }
  const pf = await page.isChecked('#pf-enabled');
  assert(pf === config.solver.prefilter.enabled, `prefilter switch is ${pf}, expected ${config.solver.prefilter.enabled}`);
}

/** All checks on one browser. */
async function run(browser, url) {
  const problems = [];
  let page;
  await check('page loads and renders the first results', async () => {
    page = await openPage(browser, url, problems);
    assert(await page.evaluate(() => performance.getEntriesByName('ddpp:first-results').length === 1), 'no ddpp:first-results mark');
    const version = await page.textContent('#version');
    assert(/^v\d+\.\d+\.\d+/.test(version), `footer version is "${version}"`);
  });
  if (!page) return;
  await check('the Own data tab\'s modules are fetched only after the first results (they do not share a slow network with them), and the tab starts', async () => {
    await until(page, () => window.ddppOwnData !== undefined);
    const order = await page.evaluate(() => {
      const mark = performance.getEntriesByName('ddpp:first-results')[0].startTime;
      const own = performance.getEntriesByType('resource').filter((r) => /\/www\/own(data|runner|protocol)\.js$/.test(new URL(r.name).pathname));
      return { mark, own: own.map((r) => [new URL(r.name).pathname, r.startTime]) };
    });
    assert(order.own.length === 3, `own-data modules fetched: ${JSON.stringify(order.own)}`);
    for (const [name, t] of order.own) assert(t >= order.mark, `${name} was fetched at ${t.toFixed(0)} ms, before the first results at ${order.mark.toFixed(0)} ms`);
  });
  await check('no console errors or page errors on load', async () => {
    assert(problems.length === 0, problems.join('; '));
  });
  const wasmUrl = new URL('../pkg/ddpp.js', url).href;
  const paper = await page.evaluate(async (u) => (await import(u)).paperTable(), wasmUrl);
  const presets = await page.evaluate(async (u) => (await import(u)).presets(), wasmUrl);

  await check('default run: every TLS+PF metric cell shows the native run\'s number (tests/fixtures/native_default.json) to its printed digits', async () => {
    const cells = await columnTexts(page, 'TLS+PF');
    const native = JSON.parse(fs.readFileSync(path.join(ROOT, 'tests/fixtures/native_default.json'), 'utf8'));
    // The table's rows (METRIC_KEYS, subsystem last) and the native outcome's metric names.
    const field = { dlAd: 'poleError', dA: 'aError', dB: 'bError', dlA: 'modelPoleError', dG: 'impulseError' };
    for (const k of METRIC_KEYS) {
      const sub = Number(k.slice(-1)) - 1;
      const solve = native.result.subsystems[sub].solves.find((s) => s.label === 'TLS+PF');
      const want = solve.outcome.metrics[field[k.slice(0, -1)]];
      const shown = cells[k];
      const value = Number(shown);
      assert(Number.isFinite(value) && Number.isFinite(want), `${k} shows "${shown}", native ${want}`);
      // Half a unit of the last printed digit (fixed or scientific notation).
      const mantissa = shown.split(/e/i)[0];
      const decimals = mantissa.includes('.') ? mantissa.split('.')[1].length : 0;
      const exponent = /e/i.test(shown) ? Number(shown.split(/e/i)[1]) : 0;
      const half = 0.5 * 10 ** (exponent - decimals) * (1 + 1e-9);
      assert(Math.abs(value - want) <= half, `${k} shows ${shown}, the native run gives ${want}`);
    }
    const selected = await page.$eval('#metrics th[data-col="TLS+PF"]', (th) => th.classList.contains('selected'));
    assert(selected, 'TLS+PF column is not highlighted as selected');
  });

  await check('changing M (number input) changes the metrics without re-simulating', async () => {
    const before = await columnTexts(page, 'TLS+PF');
    const sims = await page.evaluate(() => window.ddpp.simulations());
    await setAndRender(page, '#pf-order', '10');
    const after = await columnTexts(page, 'TLS+PF');
    assert(METRIC_KEYS.some((k) => after[k] !== before[k]), 'metrics did not change');
    assert((await page.inputValue('#pf-order-slider')) === '10', 'slider did not follow the number input');
    assert((await page.evaluate(() => window.ddpp.simulations())) === sims, 'changing M re-simulated');
  });

  await check('moving the M slider updates the number input and the metrics', async () => {
    const before = await columnTexts(page, 'TLS+PF');
    await setAndRender(page, '#pf-order-slider', '3');
    assert((await page.inputValue('#pf-order')) === '3', 'number input did not follow the slider');
    const after = await columnTexts(page, 'TLS+PF');
    assert(METRIC_KEYS.some((k) => after[k] !== before[k]), 'metrics did not change');
  });

  for (const p of presets) {
    await check(`preset ${p.id} sets the controls and shows the paper's column`, async () => {
      const n = await renderCount(page);
      await page.click(`#presets button[data-preset="${p.id}"]`);
      await waitForRender(page, n);
      await assertControlsMatch(page, p.config);
      assert((await page.getAttribute(`#presets button[data-preset="${p.id}"]`, 'aria-pressed')) === 'true', 'preset button not pressed');
      const header = await page.textContent('#metrics th[data-col="paper"]');
      const label = p.id === 'initial' ? '(initial)' : `(${p.id})`;
      assert(header.includes(label), `paper column header is "${header}"`);
      const col = paper.columns.indexOf(p.id);
      const cells = await columnTexts(page, 'paper');
      paper.metrics.forEach((m, k) => assert(Math.abs(Number(cells[m]) - paper.values[col][k]) < 1e-12, `paper ${m} shows "${cells[m]}", expected ${paper.values[col][k]}`));
      const chirpShown = await page.isVisible('#chirp-start');
      assert(chirpShown === (p.config.experiment.excitation.kind === 'chirp'), 'chirp fields visibility does not follow the excitation kind');
    });
  }

  await check('editing a control after a preset marks it modified and hides the paper column', async () => {
    await setAndRender(page, '#noise-scale', '2');
    assert((await page.$$('#presets button[aria-pressed="true"]')).length === 0, 'a preset is still marked active');
    assert((await page.textContent('#preset-status')).includes('modified'), 'no "modified" notice');
    assert((await page.$$('#metrics [data-col="paper"]')).length === 0, 'paper column still shown');
    const slider = Number(await page.inputValue('#noise-scale-slider'));
    assert(Math.abs(slider - Math.log10(2)) < 0.03, `log slider at ${slider}, expected about ${Math.log10(2)}`);
  });

  await check('invalid pole text "0.5, abc" shows an error naming the field and keeps the plots', async () => {
    await expectRejected(page, '#poles-sub1', '0.5, abc', 'desiredPoles.sub1', '#poles-sub1-error', /abc/);
  });

  await check('a pole outside the unit circle shows an error naming the field and keeps the plots', async () => {
    await expectRejected(page, '#poles-sub1', '0.5, 0.5, 0.5, 1.2', 'desiredPoles.sub1', '#poles-sub1-error', /unit circle/);
  });

  await check('a valid pole text again updates the results (complex pair accepted)', async () => {
    const before = await columnTexts(page, 'TLS+PF');
    await setAndRender(page, '#poles-sub1', '0.5, 0.6, 0.3+0.2i, 0.3-0.2i');
    assert((await page.textContent('#poles-sub1-error')) === '', 'error not cleared');
    const after = await columnTexts(page, 'TLS+PF');
    assert(METRIC_KEYS.some((k) => after[k] !== before[k]), 'metrics did not change');
  });

  await check('a run error (window longer than the record) is shown beside experiment.window.length', async () => {
    await expectRejected(page, '#window-length', '5000', 'experiment.window.length', '#window-length-error');
    await setAndRender(page, '#window-length', '400');
  });

  await check('a non-integer seed is rejected locally, naming experiment.seeds.noise', async () => {
    await expectRejected(page, '#seed-noise', '1.5', 'experiment.seeds.noise', '#seed-noise-error');
    await setAndRender(page, '#seed-noise', '1');
  });

  await check('every input, select and text area has a <label for>', async () => {
    const unlabelled = await page.$$eval('input, select, textarea', (els) => els.filter((e) => !document.querySelector(`label[for="${e.id}"]`)).map((e) => e.id || e.outerHTML.slice(0, 60)));
    assert(unlabelled.length === 0, `no label: ${unlabelled.join(', ')}`);
  });

  await check('keyboard: Tab reaches every visible control', async () => {
    const want = await focusableIds(page);
    const seen = await tabThrough(page);
    const missing = want.filter((id) => !seen.includes(id));
    assert(missing.length === 0, `not reached by Tab: ${missing.join(', ')}`);
  });

  await check('keyboard: arrow keys on the M slider change M and the results', async () => {
    const m = Number(await page.inputValue('#pf-order'));
    const n = await renderCount(page);
    await page.focus('#pf-order-slider');
    await page.keyboard.press('ArrowRight');
    await waitForRender(page, n);
    assert(Number(await page.inputValue('#pf-order')) === m + 1, `M is ${await page.inputValue('#pf-order')}, expected ${m + 1}`);
  });

  await check('URL hash: the setting is written to the hash and a link restores it', async () => {
    await setAndRender(page, '#method', 'ls');
    await page.waitForFunction(() => location.hash.includes('solver.method=ls'), null, { timeout: TIMEOUT }).catch(() => {});
    const hash = await page.evaluate(() => location.hash);
    assert(hash.includes('solver.method=ls'), `hash is "${hash}"`);
    const other = await openPage(browser, `${url}${hash}`, problems);
    assert((await other.inputValue('#method')) === 'ls', 'method not restored from the link');
    assert((await other.inputValue('#poles-sub1')).includes('0.3+0.2i'), 'poles not restored from the link');
    await other.close();
    const preset = await openPage(browser, `${url}#preset=b`, problems);
    assert((await preset.getAttribute('#presets button[data-preset="b"]', 'aria-pressed')) === 'true', '#preset=b did not activate preset (b)');
    assert((await preset.textContent('#metrics th[data-col="paper"]')).includes('(b)'), '#preset=b did not show the paper column (b)');
    await preset.close();
  });

  await check('explicit target: Ad, Bd prefilled, editable, and restored from the link', async () => {
    await setAndRender(page, '#target-kind', 'explicit');
    const ad = await page.inputValue('#ad-sub2');
    assert(ad.split('\n').length === 2, `Ad2 prefill is "${ad}"`);
    assert(await page.isDisabled('#poles-sub1'), 'pole fields not disabled for an explicit target');
    await setAndRender(page, '#ad-sub2', '0 1\n-0.1 0.7');
    // The hash holds target.explicit from the kind's change already: wait for the edited Ad2 itself.
    await page.waitForFunction(() => { const h = decodeURIComponent(location.hash); return h.includes('target.explicit') && h.includes('[-0.1,0.7]'); }, null, { timeout: TIMEOUT });
    const hash = await page.evaluate(() => location.hash);
    const other = await openPage(browser, `${url}${hash}`, problems);
    assert((await other.inputValue('#target-kind')) === 'explicit', 'target kind not restored');
    assert((await other.inputValue('#ad-sub2')).replace(/\s+/g, ' ').trim() === '0 1 -0.1 0.7', 'Ad2 not restored');
    await other.close();
    await expectRejected(page, '#ad-sub2', '0 1\n2 0', 'target.explicit.sub2.ad', '#ad-sub2-error', /unit circle/);
    await setAndRender(page, '#target-kind', 'canonical');
  });

  await check('URL hash: a bad link shows an error and falls back to the defaults', async () => {
    const other = await openPage(browser, `${url}#experiment.noiseScale=abc`, problems);
    const status = await other.textContent('#status');
    assert(/not valid/.test(status) && status.includes('experiment.noiseScale'), `status is "${status}"`);
    assert((await other.inputValue('#noise-scale')) === '1', 'controls not reset to the defaults');
    const unknown = await openPage(browser, `${url}#no.such.setting=1`, problems);
    assert((await unknown.textContent('#status')).includes('unknown setting'), 'unknown setting not reported');
    await other.close();
    await unknown.close();
  });

  await check('high-DPI: canvas backing stores are sized by devicePixelRatio', async () => {
    const hi = await openPage(browser, url, problems, { scale: 2 });
    const sizes = await hi.$$eval('canvas.plot', (cs) => cs.filter((c) => c.clientWidth > 0).map((c) => [c.width, c.clientWidth, c.height, c.clientHeight]));
    assert(sizes.length >= 2, 'no visible canvas');
    assert(sizes.every(([w, cw, h, ch]) => w === Math.round(2 * cw) && h === Math.round(2 * ch)), `sizes ${JSON.stringify(sizes.slice(0, 3))}`);
    await hi.close();
  });

  await check('390 px wide viewport has no horizontal scroll', async () => {
    const phone = await openPage(browser, url, problems, { width: 390, height: 844 });
    const [sw, iw] = await phone.evaluate(() => [document.documentElement.scrollWidth, window.innerWidth]);
    assert(sw <= iw, `scrollWidth ${sw} > innerWidth ${iw}`);
    await phone.close();
  });

  // An artefact for people to look at, not a check: nothing is asserted about it.
  {
    const shot = await openPage(browser, url, problems, { width: 1400, height: 900 });
    await settle(shot);
    fs.mkdirSync(OUT, { recursive: true });
    await shot.screenshot({ fullPage: true, path: path.join(OUT, 'screenshot.png') });
    await shot.close();
    console.log(`  (full-page screenshot of the default page at 1400 px: ${path.join(OUT, 'screenshot.png')})`);
  }

  await check('www/ and pkg/ copied alone to a plain static server (python3 -m http.server) work', async () => {
    const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'ddpp-static-'));
    fs.cpSync(path.join(ROOT, 'www'), path.join(dir, 'www'), { recursive: true });
    fs.cpSync(path.join(ROOT, 'pkg'), path.join(dir, 'pkg'), { recursive: true });
    const py = spawn('python3', ['-u', '-m', 'http.server', '0', '--bind', '127.0.0.1', '--directory', dir], { stdio: ['ignore', 'pipe', 'pipe'] });
    try {
      const port = await new Promise((resolve, reject) => {
        const timer = setTimeout(() => reject(new Error('python3 -m http.server did not start')), TIMEOUT);
        py.stdout.on('data', (d) => {
          const m = /port (\d+)/.exec(String(d));
          if (m) { clearTimeout(timer); resolve(m[1]); }
        });
      });
      const own = [];
      const copy = await openPage(browser, `http://127.0.0.1:${port}/www/?test-hooks`, own);
      const cells = await columnTexts(copy, 'TLS+PF');
      assert(Number.isFinite(Number(cells.dlAd1)), `δλ(Ad1) shows "${cells.dlAd1}"`);
      assert(own.length === 0, own.join('; '));
      await copy.close();
    } finally {
      py.kill();
      fs.rmSync(dir, { recursive: true, force: true });
    }
  });

  await check('no console errors or page errors during the whole test', async () => {
    assert(problems.length === 0, problems.join('; '));
  });
}

await runChecks(async (browser, url) => {
  await run(browser, url);
  await runFigures(browser, url);
  await runHostile(browser, url);
  await runStudies(browser, url);
  await runWhatIf(browser, url);
  await runPlant(browser, url);
  await runOwnData(browser, url);
  await runOwnWorker(browser, url);
  await runStability(browser, url);
  await runOffline(browser);
  await runEmbed(browser, url);
  await runReport(browser, url);
  await runLesson(browser, url);
  await runReading(browser, url);
  await runChanges(browser, url);
  await runA11y(browser, url);
  await runRobotParams(browser, url);
  await runStudyReadings(browser, url);
});
