// Browser checks of the what-if tabs of the real page (www/index.html): the Monte Carlo and sweep
// controls (progress, cancel, bad fields, the CLI's numbers, the best M and "Use it"), the
// identified controllers on the robot (verdicts equal `ddpp validate --json`), the animation
// (play, pause, scrub, a still frame under prefers-reduced-motion), and the lecture (1280×720)
// and phone (390 px) layouts with screenshots in tests/e2e/out/. e2e.mjs calls
// runWhatIf(browser, url).

import fs from 'node:fs';
import path from 'node:path';
import { ROOT, TIMEOUT, check, assert, openPage, setValue, settle, frames, until, watchWorkersClose, waitForRender, renderCount } from './lib.mjs';
import { cli, compareMedians, NATIVE_TOLERANCE } from './studies.mjs';
import { readingOf } from './plant.mjs';

const OUT = path.join(ROOT, 'tests', 'e2e', 'out');

/** Pixels of the given canvases (data URLs). */
function pixels(page, ids) {
  return page.evaluate((list) => list.map((id) => document.getElementById(id).toDataURL()), ids);
}

/** True when a canvas has drawn something other than one flat colour. */
function painted(page, id) {
  return page.evaluate((cid) => {
    const c = document.getElementById(cid);
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    for (let i = 4; i < d.length; i += 4 * 97) if (d[i] !== d[0] || d[i + 1] !== d[1] || d[i + 2] !== d[2]) return true;
    return false;
  }, id);
}

/** What the canvas `id` shows, as the page recorded it: {kind, layout, index} of a figure, {kind: 'message', text}, or null. */
function shows(page, id) {
  return page.evaluate((cid) => window.ddpp.figure(cid), id);
}

/** The box of an element in the viewport. */
function box(page, id) {
  return page.evaluate((eid) => {
    const r = document.getElementById(eid).getBoundingClientRect();
    return { left: r.left, top: r.top, right: r.right, bottom: r.bottom, width: r.width, height: r.height };
  }, id);
}

const MC_CANVASES = ['fig-mc-dist-sub1', 'fig-mc-dist-sub2', 'fig-mc-cloud-sub1', 'fig-mc-cloud-sub2'];

/** All checks of the what-if tabs; `url` is the server's URL of www/. */
export async function runWhatIf(browser, url) {
  const problems = [];
  let page;
  let cliMonteCarlo;
  let cliSweep;
  let cliValidate;
  let cliError = null;
  try {
    [cliMonteCarlo, cliSweep, cliValidate] = await Promise.all([
      cli(['montecarlo', '--seeds', '60', '--vary', 'both', '--json']),
      cli(['sweep', '--prefilter-order', '1..8', '--seeds', '20', '--json']),
      cli(['validate', '--json']),
    ]);
  } catch (e) {
    cliError = e;
  }

  await check('what-if: the studies tab opens with placeholders saying what to press, and its controls', async () => {
    page = await openPage(browser, url, problems, { width: 1400, height: 1000 });
    await page.click('#tab-studies');
    await settle(page);
    for (const [ids, press] of [[MC_CANVASES, 'Run Monte Carlo'], [['fig-sweep-0-sub1'], 'Run sweep']]) {
      for (const id of ids) {
        assert(await painted(page, id), `${id} is blank`);
        const f = await shows(page, id);
        assert(f?.kind === 'message' && f.text.includes(`press “${press}”`), `${id} shows ${JSON.stringify(f)}, not the placeholder saying to press ${press}`);
      }
    }
    assert(await page.isEnabled('#mc-run') && !(await page.isEnabled('#mc-cancel')), 'Run enabled, Cancel disabled before a study');
  });
  if (!page) return;

  await check('what-if: a Monte Carlo run from the page shows progress, can be cancelled, and keeps what it had', async () => {
    await page.fill('#mc-seeds', '4000');
    await page.selectOption('#mc-vary', 'both');
    await page.focus('#mc-run');
    await page.keyboard.press('Enter');
    assert(!(await page.isEnabled('#mc-run')) && await page.isEnabled('#mc-cancel'), 'Run not disabled / Cancel not enabled while running');
    assert(!(await page.isEnabled('#sweep-run')), 'a sweep could be started (it would cancel the Monte Carlo)');
    assert(await page.evaluate(() => document.activeElement?.id) === 'mc-cancel', 'focus was lost when Run was disabled');
    await until(page, () => document.querySelector('#mc-progress').value >= 150 && window.ddpp.studies.studies.montecarlo.summary);
    const mid = await page.evaluate(() => ({ value: document.querySelector('#mc-progress').value, max: document.querySelector('#mc-progress').max, text: document.querySelector('#mc-progress-text').textContent }));
    assert(mid.max === 4000 && mid.value < 4000 && /of 4000 seeds/.test(mid.text), `progress ${mid.value}/${mid.max} "${mid.text}"`);
    const workersClosed = watchWorkersClose(page);
    await page.click('#mc-cancel');
    await until(page, () => !document.querySelector('#mc-run').disabled);
    const status = await page.textContent('#mc-status');
    assert(/cancelled after \d+ of 4000 seeds; the results shown are of those seeds/.test(status), `status "${status}"`);
    const summary = await page.evaluate(() => window.ddpp.studies.studies.montecarlo.summary);
    assert(summary.seeds > 0 && summary.seeds < 4000, `the kept summary has ${summary.seeds} seeds`);
    assert(status.includes(`after ${summary.seeds} of 4000`), `the status "${status}" and the summary (${summary.seeds} seeds) disagree`);
    assert((await page.textContent('#mc-table caption')).includes(`over ${summary.seeds} seeds`), 'the medians table is of another count');
    assert(await page.evaluate(() => document.activeElement?.id) === 'mc-run', 'focus did not come back to Run');
    for (const id of MC_CANVASES) assert((await page.evaluate((cid) => window.ddpp.figure(cid)?.kind, id))?.startsWith('montecarlo'), `${id} does not show the study`);
    await workersClosed();
    assert(page.workers().length === 0, `${page.workers().length} workers alive after cancel`);
  });

  await check('what-if: a bad seed count is refused naming the field, and the figures on screen stay as they were', async () => {
    const before = await pixels(page, MC_CANVASES);
    const summary = await page.evaluate(() => JSON.stringify(window.ddpp.studies.studies.montecarlo.summary));
    for (const bad of ['0', '10001', '2.5', '-3', '']) {
      await page.fill('#mc-seeds', bad);
      await page.click('#mc-run');
      const error = await page.textContent('#mc-seeds-error');
      assert(error.includes('Seeds K') && error.includes(`"${bad}"`), `error for "${bad}": "${error}"`);
      assert((await page.getAttribute('#mc-seeds', 'aria-invalid')) === 'true', 'not marked aria-invalid');
      assert((await page.textContent('#mc-status')).startsWith('Not started: Seeds K'), 'the status does not say why');
      assert(await page.isEnabled('#mc-run'), 'a refused study left Run disabled');
    }
    assert(JSON.stringify(await pixels(page, MC_CANVASES)) === JSON.stringify(before), 'the figures changed after a refused study');
    assert(await page.evaluate(() => JSON.stringify(window.ddpp.studies.studies.montecarlo.summary)) === summary, 'the summary changed');
  });

  await check('what-if: 60 seeds varying both seeds from the page equal ddpp montecarlo --seeds 60 --vary both --json', async () => {
    if (cliError) throw cliError;
    await page.fill('#mc-seeds', '60');
    await page.selectOption('#mc-vary', 'both');
    await page.click('#mc-run');
    await until(page, () => !document.querySelector('#mc-run').disabled);
    const outcome = await page.evaluate(() => window.ddpp.studies.studies.montecarlo.outcome);
    assert(outcome.status === 'done', `status ${outcome.status}: ${outcome.error?.message}`);
    const summary = await page.evaluate(() => window.ddpp.studies.studies.montecarlo.summary);
    const worst = compareMedians(summary, cliMonteCarlo, NATIVE_TOLERANCE);
    assert(summary.seeds === 60 && summary.vary === 'both', 'seeds or vary differ');
    assert(/Monte Carlo done: 60 seeds in/.test(await page.textContent('#mc-status')), 'no done message');
    for (const id of MC_CANVASES) {
      const f = await shows(page, id);
      assert(f?.kind?.startsWith('montecarlo') && f.index === (id.endsWith('sub1') ? 1 : 2) && f.layout?.x.max > f.layout?.x.min, `${id} shows ${JSON.stringify(f)?.slice(0, 120)}, not the study's subsystem`);
    }
    // the paper's × and this seed's dot are in the figure the page exports as SVG
    const svg = await page.evaluate(() => window.ddpp.studies.studies.montecarlo.acc.svg('montecarlo.svg', window.ddpp.lab));
    assert(svg.includes('paper (Table 2)') && svg.includes('this seed'), 'the Monte Carlo SVG lacks the paper and this-seed marks');
    console.log(`       (medians of the page equal the CLI's: largest relative difference ${worst.toExponential(2)})`);
  });

  await check('what-if: the distribution panel follows the metric chooser, and the results turn "earlier setting" when the setting changes', async () => {
    const before = await pixels(page, ['fig-mc-dist-sub1']);
    await page.selectOption('#mc-metric', '4');
    await settle(page);
    assert(JSON.stringify(await pixels(page, ['fig-mc-dist-sub1'])) !== JSON.stringify(before), 'choosing ΔG did not redraw the distribution');
    const n = await renderCount(page);
    await setValue(page, '#noise-scale', '2');
    await waitForRender(page, n);
    assert(/earlier setting/.test(await page.textContent('#mc-status')), `status "${await page.textContent('#mc-status')}"`);
    await setValue(page, '#noise-scale', '1');
    await waitForRender(page, n + 1);
    assert(/setting on screen/.test(await page.textContent('#mc-status')), 'back at the study\'s setting, the note did not clear');
  });

  await check('what-if: a sweep of M = 1…8 × 20 seeds marks the best M of ddpp sweep, and "Use it" sets the prefilter order', async () => {
    if (cliError) throw cliError;
    await page.selectOption('#sweep-axis', 'prefilterOrder');
    await page.fill('#sweep-from', '1');
    await page.fill('#sweep-to', '8');
    await page.fill('#sweep-seeds', '20');
    await page.click('#sweep-run');
    await until(page, () => !document.querySelector('#sweep-run').disabled && window.ddpp.studies.studies.sweep.outcome);
    const summary = await page.evaluate(() => window.ddpp.studies.studies.sweep.summary);
    compareMedians(summary, cliSweep, NATIVE_TOLERANCE);
    assert(summary.best === cliSweep.best, `best M ${summary.best} in the page, ${cliSweep.best} from the CLI`);
    const best = await page.textContent('#sweep-best');
    assert(best.includes(`M = ${cliSweep.best}`), `"${best}"`);
    const sweepFigure = await shows(page, 'fig-sweep-0-sub1');
    assert(sweepFigure?.kind?.startsWith('sweep-') && sweepFigure.layout.x.min <= 1 && sweepFigure.layout.x.max >= 8, `the sweep figure shows ${JSON.stringify(sweepFigure)?.slice(0, 160)}, not M = 1…8`);
    // The text alternative: one row per M, the CLI's TLS+PF median of δλ(Ad1), the best M marked.
    const rows = await page.$$eval('#sweep-table tbody tr', (trs) => trs.map((tr) => [...tr.children].map((c) => c.textContent)));
    const heads = await page.$$eval('#sweep-table thead th', (ths) => ths.map((t) => t.textContent));
    assert(rows.length === 8, `${rows.length} table rows for 8 values`);
    const col = heads.indexOf('TLS+PF');
    assert(col > 0, `no TLS+PF column: ${heads}`);
    const bestRow = rows.find((r) => r[0].includes('(best'));
    assert(bestRow && bestRow[0].startsWith(`M = ${cliSweep.best} `), `best row ${bestRow?.[0]}`);
    const cliMedian = cliSweep.points[cliSweep.best - 1].curves.find((c) => c.label === 'TLS+PF').subsystems[0].metrics[0].median;
    const shown = Number(bestRow[col].split(' · ')[0]);
    assert(Math.abs(shown - cliMedian) <= 1e-2 * cliMedian, `table ${bestRow[col]} vs the CLI's ${cliMedian}`);
    const n = await renderCount(page);
    await page.click('#sweep-use-best');
    await waitForRender(page, n);
    assert((await page.inputValue('#pf-order')) === String(cliSweep.best), `#pf-order is ${await page.inputValue('#pf-order')}`);
    assert(await page.evaluate(() => window.ddpp.config.solver.prefilter.order) === cliSweep.best, 'the configuration did not take the best M');
  });

  await check('what-if: sweep fields are checked: From above To, a noise sweep without steps, too many runs', async () => {
    await page.fill('#sweep-from', '9');
    await page.fill('#sweep-to', '3');
    await page.click('#sweep-run');
    assert(/To M must be at least From M/.test(await page.textContent('#sweep-to-error')), 'From > To not refused');
    await page.selectOption('#sweep-axis', 'noiseScale');
    assert(!(await page.isHidden('#sweep-steps')), 'the steps field is hidden for the noise sweep');
    await page.fill('#sweep-steps', '1');
    await page.click('#sweep-run');
    assert(/Steps must be a whole number from 2 to 100 \(got "1"\)/.test(await page.textContent('#sweep-steps-error')), 'one step not refused');
    await page.fill('#sweep-steps', '101');
    await page.click('#sweep-run');
    assert(/Steps must be a whole number from 2 to 100/.test(await page.textContent('#sweep-steps-error')), '101 steps not refused');
    await page.fill('#sweep-steps', '100');
    await page.fill('#sweep-seeds', '10000');
    await page.click('#sweep-run');
    assert(/at most 100 000 runs/.test(await page.textContent('#sweep-seeds-error')), 'too many runs not refused');
    assert(await page.isEnabled('#sweep-run'), 'Run disabled after refusals');
  });

  await check('what-if: the plant tab gives each gain the verdict of ddpp validate --json, with the responses drawn', async () => {
    if (cliError) throw cliError;
    // the CLI validates the default setting: put the page back on it
    await page.evaluate(() => { location.hash = ''; });
    await until(page, () => window.ddpp.config && window.ddpp.config.solver.prefilter.order === 6 && window.ddpp.config.experiment.noiseScale === 1);
    await page.click('#tab-plant');
    await until(page, () => document.querySelectorAll('#plant-table tbody tr').length > 0);
    const rows = await page.$$eval('#plant-table tbody tr', (trs) => trs.map((tr) => [...tr.children].map((c) => c.textContent)));
    assert(rows.length === cliValidate.runs.length + cliValidate.skipped.length, `${rows.length} rows, the CLI has ${cliValidate.runs.length} runs`);
    cliValidate.runs.forEach((r, i) => {
      assert(rows[i][0] === r.label, `row ${i} is ${rows[i][0]}, the CLI's ${r.label}`);
      const words = r.verdict.staysUp ? 'stays up' : `falls at t = ${r.verdict.fallTime.toFixed(2)} s`;
      assert(rows[i][2] === words, `${r.label}: "${rows[i][2]}", the CLI says ${words}`);
      // the peak from 1 s on (the overall peak is the initial tilt), and what its model says
      const late = typeof r.verdict.latePeakDeg === 'number' ? `${r.verdict.latePeakDeg.toPrecision(3)}°` : '–';
      assert(rows[i][5] === late && (!r.verdict.staysUp || r.verdict.latePeakDeg < 5), `${r.label}: peak after 1 s ${rows[i][5]}, the CLI ${late}`);
      assert(rows[i][6] === readingOf(r.verdict), `${r.label}: "${rows[i][6]}"`);
    });
    const responses = await shows(page, 'fig-plant-responses');
    assert(responses?.layout.x.min <= 0 && responses.layout.x.max >= cliValidate.time[cliValidate.time.length - 1] * 0.99, `the responses' time axis ${JSON.stringify(responses?.layout.x)} does not span the CLI's horizon`);
    assert((await page.evaluate(() => window.ddpp.figure('fig-plant-responses')?.kind)) === 'validation', 'the responses canvas has no layout');
  });

  await check('what-if: with ten times the noise some identified gains fall, at the times ddpp validate gives', async () => {
    const file = path.join(OUT, 'noise10.json');
    fs.mkdirSync(OUT, { recursive: true });
    fs.writeFileSync(file, JSON.stringify({ experiment: { noiseScale: 10 } }));
    const want = await cli(['validate', file, '--json']);
    const falls = want.runs.filter((r) => !r.verdict.staysUp);
    assert(falls.length > 0 && want.runs.some((r) => r.verdict.staysUp), 'the CLI finds no fall (or only falls) at 10× noise: pick another setting for this check');
    const n = await renderCount(page);
    await setValue(page, '#noise-scale', '10');
    await waitForRender(page, n);
    await until(page, () => /fall/.test(document.querySelector('#plant-status').textContent) && !/ 0 fall/.test(document.querySelector('#plant-status').textContent));
    const rows = await page.$$eval('#plant-table tbody tr', (trs) => trs.map((tr) => [...tr.children].map((c) => c.textContent)));
    for (const r of want.runs) {
      const row = rows.find((x) => x[0] === r.label);
      const words = r.verdict.staysUp ? 'stays up' : `falls at t = ${r.verdict.fallTime.toFixed(2)} s`;
      assert(row && row[2] === words, `${r.label}: "${row?.[2]}", the CLI says ${words}`);
    }
    // "the model says it is fine, the robot falls", said in words for the gains the numbers give
    const misled = want.runs.filter((r) => r.verdict.modelStaysUp && !r.verdict.staysUp).map((r) => r.label);
    assert(misled.length > 0, 'at 10× noise no identified model says fine while its robot falls: pick another setting');
    const said = await page.textContent('#plant-reading');
    assert(await page.isVisible('#plant-reading') && said.startsWith(`${misled.join(', ')}: the model says it is fine, the robot falls.`), `the page says "${said}", the CLI's numbers give ${misled.join(', ')}`);
    // the animation opens on the selected solve, and its dashed prediction is that solve's model
    const selected = await page.evaluate(() => window.ddpp.result.selected);
    const k = want.runs.findIndex((r) => r.label === selected);
    const run = want.runs[k];
    assert(k >= 0 && !run.verdict.staysUp, `the selected solve ${selected} should fall at 10× noise for this check`);
    assert(await page.inputValue('#anim-source') === `validation:${k}`, `the animation shows ${await page.inputValue('#anim-source')}, not ${selected}`);
    assert(await page.inputValue('#plant-linear') === selected, 'the dashed prediction is not of the selected solve');
    const svg = await page.evaluate((l) => window.ddpp.lab.validationSvg(l, ''), selected);
    assert(svg.includes(`${selected}: its identified model predicts`), 'the prediction is not in the legend');
    // played, it stops at the fall: the last sample of the run (just past it), not the horizon
    const samples = run.states.length;
    const max = await page.$eval('#anim-scrub', (el) => Number(el.max));
    assert(max === samples - 1 && samples < want.time.length, `the scrubber runs to ${max}; the run has ${samples} samples of ${want.time.length}`);
    await page.$eval('#anim-scrub', (el) => { el.value = '0'; el.dispatchEvent(new Event('input', { bubbles: true })); });
    await page.click('#anim-play');
    await until(page, () => !window.ddpp.plant.state.playing);
    const end = await page.evaluate(() => ({ row: window.ddpp.plant.state.row, frame: window.ddpp.figure('fig-robot')?.frame, time: document.querySelector('#anim-time').textContent }));
    const h = want.time[1] - want.time[0];
    assert(end.row === samples - 1 && end.frame === `validation:${k}@${samples - 1}` && (samples - 1) * h >= run.verdict.fallTime, `stopped at ${JSON.stringify(end)}, the fall at ${run.verdict.fallTime} s`);
    assert(end.time === `${((samples - 1) * h).toFixed(2)} s`, `time "${end.time}"`);
    const m = await renderCount(page);
    await setValue(page, '#noise-scale', '1');
    await waitForRender(page, m);
    await until(page, () => / 0 fall/.test(document.querySelector('#plant-status').textContent));
  });

  await check('what-if: a bad plant field, then a new setting: the old verdicts are marked as of an earlier setting, no internal error', async () => {
    await page.fill('#plant-tilt', '100');
    await page.dispatchEvent('#plant-tilt', 'input');
    const n = await renderCount(page);
    await setValue(page, '#noise-scale', '3');
    await waitForRender(page, n);
    await settle(page);
    const main = await page.textContent('#status');
    assert(!/internal error/.test(main) && /up to date/.test(main), `the page's status says "${main}"`);
    assert(/of an earlier setting/.test(await page.textContent('#plant-status')), `plant status "${await page.textContent('#plant-status')}"`);
    assert(await page.$eval('#plant-table', (t) => t.classList.contains('stale')), 'the old verdicts are not marked');
    const downloads = [];
    const listen = (d) => downloads.push(d.suggestedFilename());
    page.on('download', listen);
    await page.click('#card-plant button[data-study-export="svg"]');
    // A sentinel: the card's PNG (of the pixels on screen) comes after any download the SVG click started.
    const png = (d) => d.suggestedFilename() === 'ddpp-validation.png';
    await Promise.all([page.waitForEvent('download', { predicate: png }), page.click('#card-plant button[data-study-export="png"]')]);
    page.off('download', listen);
    assert(downloads.join() === 'ddpp-validation.png', `an SVG of the old verdicts was exported: ${downloads.join(', ')}`);
    await page.fill('#plant-tilt', '5');
    await page.dispatchEvent('#plant-tilt', 'input');
    await until(page, () => !document.querySelector('#plant-table').classList.contains('stale'));
    const [fresh] = await Promise.all([page.waitForEvent('download'), page.click('#card-plant button[data-study-export="svg"]')]);
    assert(fresh.suggestedFilename() === 'ddpp-validation.svg', `the fresh verdicts exported as ${fresh.suggestedFilename()}`);
    const m = await renderCount(page);
    await setValue(page, '#noise-scale', '1');
    await waitForRender(page, m);
    await until(page, () => / 0 fall/.test(document.querySelector('#plant-status').textContent));
  });

  await check('what-if: each PNG button downloads one file', async () => {
    const plant = '#card-plant button[data-study-export="png"]';
    const robot = '#card-animation button[data-study-export="png"]';
    const downloads = [];
    const listen = (d) => downloads.push(d.suggestedFilename());
    page.on('download', listen);
    // One download awaited per click; the third click (the first button again) is a sentinel: a
    // second file from either button, asked for in the same click as the first, comes before the
    // sentinel's file, asked for only once the button's first file has arrived.
    for (const button of [plant, robot, plant]) await Promise.all([page.waitForEvent('download'), page.click(button)]);
    page.off('download', listen);
    const want = ['ddpp-validation.png', 'ddpp-robot.png', 'ddpp-validation.png'];
    assert(downloads.join() === want.join(), `downloads: ${downloads.join(', ')}`);
  });

  await check('what-if: bad plant fields name themselves and keep the verdicts and the responses', async () => {
    const table = await page.textContent('#plant-table');
    const plot = await pixels(page, ['fig-plant-responses']);
    for (const [value, field] of [['', 'Initial body tilt'], ['0', 'Initial body tilt'], ['100', 'Initial body tilt']]) {
      await page.fill('#plant-tilt', value);
      await page.dispatchEvent('#plant-tilt', 'input');
      const error = await page.textContent('#plant-tilt-error');
      assert(error.includes(field), `tilt "${value}": error "${error}"`);
      assert((await page.textContent('#plant-status')).startsWith('Not updated'), 'the status does not say so');
    }
    await page.fill('#plant-bound', '20');
    await page.fill('#plant-tilt', '25');
    await page.dispatchEvent('#plant-tilt', 'input');
    assert(/Fall bound must exceed the initial tilt/.test(await page.textContent('#plant-bound-error')), `bound below the tilt: "${await page.textContent('#plant-bound-error')}"`);
    assert((await page.textContent('#plant-table')) === table, 'the verdict table changed after bad settings');
    assert(JSON.stringify(await pixels(page, ['fig-plant-responses'])) === JSON.stringify(plot), 'the responses changed after bad settings');
    await page.fill('#plant-bound', '30');
    await page.fill('#plant-tilt', '5');
    await page.dispatchEvent('#plant-tilt', 'input');
    await until(page, () => /from a 5° tilt/.test(document.querySelector('#plant-status').textContent));
  });

  await check('what-if: the animation opens on the selected solve, and plays, pauses and scrubs, from the experiment and from a run on the plant', async () => {
    const selected = cliValidate.runs.findIndex((r) => r.label === 'TLS+PF');
    assert(await page.inputValue('#anim-source') === `validation:${selected}`, `the animation opens on ${await page.inputValue('#anim-source')}, not the selected solve TLS+PF`);
    await page.selectOption('#anim-source', 'experiment');
    assert((await shows(page, 'fig-robot'))?.frame?.startsWith('experiment@'), `the robot canvas shows ${JSON.stringify(await shows(page, 'fig-robot'))?.slice(0, 120)}, not the experiment`);
    await page.click('#anim-play');
    assert((await page.textContent('#anim-play')) === 'Pause', 'Play did not turn into Pause');
    await until(page, () => window.ddpp.plant.state.row >= 3).catch(async () => {
      throw new Error(`playing, the robot stays at sample ${await page.evaluate(() => window.ddpp.plant.state.row)}`);
    });
    await page.click('#anim-play');
    const paused = await page.evaluate(() => window.ddpp.plant.state.row);
    // Five frames: at 1× a sample is 10 ms of frame time, so a robot still playing would have moved.
    await frames(page, 5);
    const after = await page.evaluate(() => window.ddpp.plant.state.row);
    assert(after === paused && (await page.textContent('#anim-play')) === 'Play', `Pause did not stop it (sample ${paused}, five frames later ${after})`);
    const before = await pixels(page, ['fig-robot']);
    await page.$eval('#anim-scrub', (s) => { s.value = '40'; s.dispatchEvent(new Event('input', { bubbles: true })); });
    assert(await page.evaluate(() => window.ddpp.plant.state.row) === 40, 'scrub did not move to sample 40');
    assert((await page.textContent('#anim-time')) === '4.00 s', `time "${await page.textContent('#anim-time')}"`);
    assert(JSON.stringify(await pixels(page, ['fig-robot'])) !== JSON.stringify(before), 'scrubbing did not redraw');
    const sources = await page.$$eval('#anim-source option', (os) => os.map((o) => o.value));
    assert(sources[0] === 'experiment' && sources.length === 1 + cliValidate.runs.length, `sources ${sources.join(', ')}`);
    await page.selectOption('#anim-source', 'validation:1');
    const max = await page.$eval('#anim-scrub', (s) => Number(s.max));
    assert(max === cliValidate.time.length - 1, `the scrubber runs to ${max}, the validation has ${cliValidate.time.length} samples`);
    await until(page, () => window.ddpp.figure('fig-robot')?.frame?.startsWith('validation:1@'));
  });

  await check('what-if: no console errors or page errors on the what-if tabs', async () => {
    const unexpected = problems.filter((p) => !/panicked at|memory access out of bounds/.test(p));
    assert(unexpected.length === 0, unexpected.join('; '));
  });
  await page.close();

  await check('what-if: under prefers-reduced-motion the animation is a still frame: Play disabled, the hint says why, the slider steps', async () => {
    const context = await browser.newContext({ viewport: { width: 1400, height: 900 }, reducedMotion: 'reduce' });
    const p = await context.newPage();
    p.setDefaultTimeout(TIMEOUT);
    await p.goto(url);
    await waitForRender(p, 0);
    await p.click('#tab-plant');
    await until(p, () => document.querySelectorAll('#plant-table tbody tr').length > 0);
    assert(!(await p.isEnabled('#anim-play')), 'Play is enabled under reduced motion');
    assert(/Motion is reduced/.test(await p.textContent('#anim-hint')), 'the hint does not say motion is reduced');
    const still = (await p.evaluate(() => window.ddpp.figure('fig-robot')))?.frame;
    assert(/^validation:\d+@0$/.test(still), `no still frame of the selected solve's run at sample 0: ${still}`);
    await p.focus('#anim-scrub');
    await p.keyboard.press('ArrowRight');
    assert(await p.evaluate(() => window.ddpp.plant.state.row) === 1, 'the arrow key did not step the slider');
    await context.close();
  });

  await check('what-if: lecture layout (1280×720): the pole, M and noise controls, the pole map and the metrics are on the first screen together', async () => {
    const p = await openPage(browser, url, [], { width: 1280, height: 720 });
    await p.evaluate(() => window.ddpp.showTab('panel-overview'));
    await settle(p);
    for (const id of ['poles-sub1', 'pf-order', 'noise-scale', 'fig-pole-sub1', 'metrics']) {
      const b = await box(p, id);
      assert(b.width > 0 && b.top >= 0 && b.left >= 0 && b.bottom <= 720 && b.right <= 1280, `${id} is not on the first screen: ${JSON.stringify(b)}`);
    }
    const map = await box(p, 'fig-pole-sub1');
    const metrics = await box(p, 'metrics');
    assert(map.right <= metrics.left + 1, 'the pole map and the metrics overlap');
    fs.mkdirSync(OUT, { recursive: true });
    await p.screenshot({ path: path.join(OUT, 'lecture-1280x720.png') });
    await p.close();
  });

  await check('what-if: phone layout (390 px): the results and their tabs come before the controls, the pole map on the first screen', async () => {
    const p = await openPage(browser, url, [], { width: 390, height: 844, scale: 2 });
    await p.evaluate(() => window.ddpp.showTab('panel-overview'));
    await settle(p);
    const results = await box(p, 'results');
    const controls = await box(p, 'controls');
    assert(results.top < controls.top, `results at ${results.top}, controls at ${controls.top}`);
    const map = await box(p, 'fig-pole-sub1');
    assert(map.top >= 0 && map.bottom <= 844 && map.right <= 390, `the pole map is not on the first screen: ${JSON.stringify(map)}`);
    const tabs = await p.$eval('.tabs', (t) => t.getBoundingClientRect().top);
    assert(tabs < 844 / 2, `the tabs start at ${tabs} px`);
    const overflow = await p.evaluate(() => document.documentElement.scrollWidth - document.documentElement.clientWidth);
    assert(overflow <= 0, `the page is ${overflow} px wider than the phone`);
    await p.screenshot({ path: path.join(OUT, 'phone-390.png') });
    await p.close();
  });
}
