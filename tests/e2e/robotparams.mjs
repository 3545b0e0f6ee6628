// Browser checks of the robot's parameters in the real page (www/robotparams.js): the Table 1
// section and its presets, the nominal model beside the true plant, a refused value shown at its
// control with the last good result kept, and that the link, Table 2, a Monte Carlo (against
// `ddpp montecarlo --robot heavier`) and the robot tab's verdicts (against `ddpp validate
// --robot heavier`) follow the body mass. e2e.mjs calls runRobotParams(browser, url);
// `node run-robot.mjs` runs these checks alone.

import { check, assert, openPage, setValue, settle, until, waitForRender, renderCount, columnTexts, labelText } from './lib.mjs';
import { cli, compareMedians, NATIVE_TOLERANCE } from './studies.mjs';

/** The rows (cell texts) of the nominal-vs-true table of subsystem `s`. */
function modelRows(page, s) {
  return page.$$eval(`#robot-models-sub${s} tbody tr`, (trs) => trs.map((tr) => [...tr.children].map((c) => c.textContent)));
}

/** Picks robot preset `id` in the select and waits for the page to render its result. */
async function pickRobot(page, id) {
  const n = await renderCount(page);
  await page.selectOption('#robot-preset', id);
  await waitForRender(page, n);
}

/** All checks of the robot's parameters; `url` is the server's URL of www/. */
export async function runRobotParams(browser, url) {
  const problems = [];
  let page;
  let cliMc;
  let cliMcPaper;
  let cliValidate;
  let cliError = null;
  try {
    [cliMc, cliMcPaper, cliValidate] = await Promise.all([
      cli(['montecarlo', '--robot', 'heavier', '--seeds', '20', '--json']),
      cli(['montecarlo', '--seeds', '20', '--json']),
      cli(['validate', '--robot', 'heavier', '--json']),
    ]);
  } catch (e) {
    cliError = e;
  }

  await check('robot: the Table 1 section lists every parameter with symbol and unit, the presets, and the nominal model beside the true plant', async () => {
    page = await openPage(browser, url, problems, { width: 1400, height: 1000 });
    assert(!(await page.$eval('#robot-section', (d) => d.open)), 'the section is open before it is asked for');
    await page.click('#robot-section > summary');
    const labels = await page.$$eval('#robot-grid label', (ls) => ls.map((l) => l.textContent));
    assert(labels.length === 16, `${labels.length} parameters, Table 1 has 16`);
    for (const want of ['M_b mass of the body (kg)', 'r wheel radius (m)', 'l wheel axle', 'g_r gear ratio (–)', 'R_m DC motor resistance (Ω)']) {
      assert(labels.some((l) => l.startsWith(want)), `no label "${want}…" in ${labels.join(' | ')}`);
    }
    assert((await page.inputValue('#robot-bodyMass')) === '0.5', 'M_b is not the paper\'s 0.5 kg');
    const options = await page.$$eval('#robot-preset option', (os) => os.map((o) => o.value));
    assert(options.join() === 'paper,heavier,smaller-wheels,taller,', `options ${options}`);
    assert((await page.inputValue('#robot-preset')) === 'paper', 'the paper\'s robot is not selected at the defaults');
    const rows = await modelRows(page, 1);
    assert(rows.length === 8, `${rows.length} rows for subsystem 1 (4 poles, 4 B entries)`);
    // The nominal model divides the inertias: its outermost pole is not the true one; each is the
    // result's, and s = ln(z)/h (h = 0.1 s) of it.
    assert(rows[0][1] !== rows[0][3], `true and nominal poles agree: ${rows[0]}`);
    const r = await page.evaluate(() => window.ddpp.result.subsystems[0]);
    const outer = (poles) => poles.reduce((a, b) => (Math.hypot(...b) > Math.hypot(...a) ? b : a));
    for (const [col, poles] of [[1, r.truePoles], [3, r.nominalPoles]]) {
      const z = outer(poles);
      assert(z[1] === 0 && Math.abs(Number(rows[0][col]) - z[0]) <= 1e-3 * z[0], `column ${col} shows ${rows[0][col]}, the result's outermost pole is ${z}`);
      const s = Number(rows[0][col + 1]);
      assert(Math.abs(s - Math.log(z[0]) / 0.1) <= 1e-3 * Math.abs(s), `s = ${s} is not ln(${z[0]})/h`);
    }
    assert(rows[4][0].includes('rad/V') && Number(rows[4][1]) === Number(rows[4][1].trim()), `B row ${rows[4]}`);
  });
  if (!page) return;

  await check('robot: the heavier body changes the link, the Table 2 numbers and the models; the link reopens on it', async () => {
    const before = { initial: await columnTexts(page, 'initial'), pf: await columnTexts(page, 'TLS+PF'), rows: await modelRows(page, 1) };
    await pickRobot(page, 'heavier');
    assert(await page.evaluate(() => window.ddpp.config.robot.bodyMass) === 1, 'the configuration did not take M_b = 1 kg');
    assert((await page.inputValue('#robot-bodyMass')) === '1', 'the M_b field does not show 1');
    assert(/up to date/.test(await page.textContent('#status')), `status "${await page.textContent('#status')}"`);
    await until(page, () => /robot\.bodyMass=1(&|$)/.test(location.hash));
    const hash = await page.evaluate(() => location.hash);
    assert(hash.includes('robot.bodyPitchInertia=') && !hash.includes('initialGain'), `hash ${hash}`);
    const after = { initial: await columnTexts(page, 'initial'), pf: await columnTexts(page, 'TLS+PF'), rows: await modelRows(page, 1) };
    assert(JSON.stringify(after.initial) !== JSON.stringify(before.initial), 'the (initial) column did not change');
    assert(JSON.stringify(after.pf) !== JSON.stringify(before.pf), 'the TLS+PF column did not change');
    assert(after.rows[0][1] !== before.rows[0][1], 'the true model\'s poles did not change');
    const second = await openPage(browser, `${url}${hash}`, problems);
    assert((await second.inputValue('#robot-preset')) === 'heavier', 'the link did not reopen on the heavier body');
    assert(await second.evaluate(() => window.ddpp.config.robot.bodyMass) === 1, 'the link\'s configuration lost M_b');
    assert(JSON.stringify(await columnTexts(second, 'TLS+PF')) === JSON.stringify(after.pf), 'the link gives other Table 2 numbers');
    await second.close();
  });

  await check('robot: a Monte Carlo of the heavier body equals ddpp montecarlo --robot heavier --seeds 20 --json, not the paper robot\'s', async () => {
    if (cliError) throw cliError;
    await page.click('#tab-studies');
    await page.fill('#mc-seeds', '20');
    await page.selectOption('#mc-vary', 'noise');
    await page.click('#mc-run');
    await until(page, () => !document.querySelector('#mc-run').disabled && window.ddpp.studies.studies.montecarlo.outcome);
    const outcome = await page.evaluate(() => window.ddpp.studies.studies.montecarlo.outcome);
    assert(outcome.status === 'done', `status ${outcome.status}: ${outcome.error?.message}`);
    const summary = await page.evaluate(() => window.ddpp.studies.studies.montecarlo.summary);
    const worst = compareMedians(summary, cliMc, NATIVE_TOLERANCE);
    let differs = false;
    try { compareMedians(summary, cliMcPaper, 1e-6); } catch { differs = true; }
    assert(differs, 'the heavier body\'s Monte Carlo equals the paper robot\'s');
    console.log(`       (largest relative difference to the CLI ${worst.toExponential(2)})`);
  });

  await check('robot: the robot tab\'s verdicts for the heavier body are those of ddpp validate --robot heavier --json', async () => {
    if (cliError) throw cliError;
    await page.click('#tab-plant');
    await until(page, () => document.querySelectorAll('#plant-table tbody tr').length > 0 && !document.querySelector('#plant-table').classList.contains('stale'));
    const rows = await page.$$eval('#plant-table tbody tr', (trs) => trs.map((tr) => [...tr.children].map((c) => c.textContent)));
    assert(rows.length === cliValidate.runs.length + cliValidate.skipped.length, `${rows.length} rows, the CLI has ${cliValidate.runs.length} runs`);
    cliValidate.runs.forEach((r, i) => {
      assert(rows[i][0] === r.label, `row ${i} is ${rows[i][0]}, the CLI's ${r.label}`);
      const words = r.verdict.staysUp ? 'stays up' : `falls at t = ${r.verdict.fallTime.toFixed(2)} s`;
      assert(rows[i][2] === words, `${r.label}: "${rows[i][2]}", the CLI says ${words}`);
    });
    await page.click('#tab-overview');
  });

  await check('robot: the taller body runs with the LQR gain the core designed for it, and says so', async () => {
    await pickRobot(page, 'taller');
    const gain = await page.inputValue('#gain-sub1');
    assert(!gain.startsWith('1.5216,'), `the gain is still the paper's: ${gain}`);
    assert(/LQR design on its nominal model/.test(await page.textContent('#robot-preset-note')), `note "${await page.textContent('#robot-preset-note')}"`);
    assert(/up to date/.test(await page.textContent('#status')), `status "${await page.textContent('#status')}"`);
    const poles = await page.evaluate(() => window.ddpp.result.subsystems[0].initialPoles);
    assert(poles.every(([re, im]) => Math.hypot(re, im) < 1), `the taller body's initial closed loop is unstable: ${JSON.stringify(poles)}`);
    await pickRobot(page, 'paper');
    assert((await page.inputValue('#gain-sub1')).startsWith('1.5216,'), 'the paper\'s robot did not restore the paper\'s gain');
  });

  await check('robot: an unphysical value is refused at its field, naming it, with the last good result kept', async () => {
    await page.evaluate(() => { document.getElementById('robot-section').open = false; });
    for (const [value, pattern] of [['-1', /must be a positive number \(got -1\)/], ['0', /positive/], ['1e9', /between/]]) {
      const metrics = await page.$eval('#metrics', (t) => t.textContent);
      const n = await renderCount(page);
      await setValue(page, '#robot-bodyMass', value);
      await until(page, () => document.querySelector('#robot-bodyMass-error').textContent.trim().length > 0);
      await settle(page);
      const error = await page.textContent('#robot-bodyMass-error');
      const name = await labelText(page, 'robot-bodyMass');
      assert(error.includes(name) && !error.includes('robot.bodyMass') && pattern.test(error), `error for ${value}: "${error}" (its label "${name}", not its path, expected)`);
      const status = await page.textContent('#status');
      assert(status.includes(name) && !status.includes('robot.bodyMass'), `the status "${status}" does not name the field by its label`);
      assert((await page.getAttribute('#robot-bodyMass', 'aria-invalid')) === 'true', 'not marked aria-invalid');
      assert(await page.$eval('#robot-section', (d) => d.open), 'the error is hidden in a closed section');
      assert((await renderCount(page)) === n && (await page.$eval('#metrics', (t) => t.textContent)) === metrics, 'the result changed after a bad value');
      assert((await page.inputValue('#robot-preset')) === '', 'an edited robot still claims a preset');
    }
    const n = await renderCount(page);
    await setValue(page, '#robot-bodyMass', '0.5');
    await waitForRender(page, n);
    assert((await page.textContent('#robot-bodyMass-error')) === '' && (await page.inputValue('#robot-preset')) === 'paper', 'back at 0.5 kg, the error or the select did not follow');
    assert(problems.length === 0, problems.join('; '));
  });
  await page.close();
}
