// Browser checks that a wrong answer never looks right (issue 13, item 2): an identified gain that
// gives the robot an unstable closed loop is marked in the metrics table (in words, with ρ), on
// the pole map (a ring and a label: its layout lists the pole and its pixels differ), in the
// status line (still current, in the warning style) and in the exported JSON, and the Monte
// Carlo says in words where the paper's value lies below every seed. Also the rig options
// (item 5): the measurement and saturation controls, their field errors and the note in the
// results, and the rig sample in the Own data tab. Part of e2e.mjs (same server and count).

import fs from 'node:fs';
import { check, assert, openPage, setValue, setAndRender, settle, renderCount, waitForRender, labelText } from './lib.mjs';
import { cli } from './studies.mjs';

/** Waits until `fn` (evaluated in the page) is truthy. */
function until(page, fn, arg, timeout = 60000) {
  return page.waitForFunction(fn, arg, { timeout, polling: 20 });
}

/** Clicks an export button and returns the downloaded file's text. */
async function downloadText(page, selector) {
  const [download] = await Promise.all([page.waitForEvent('download', { timeout: 10000 }), page.click(selector)]);
  return fs.readFileSync(await download.path(), 'utf8');
}

/** Pixels of a canvas in the pole map's unstable colour (#B00020, give or take anti-aliasing). */
function unstablePixels(page, id) {
  return page.$eval(`#${id}`, (c) => {
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) if (Math.abs(d[i] - 0xb0) < 24 && d[i + 1] < 40 && Math.abs(d[i + 2] - 0x20) < 30) n += 1;
    return n;
  });
}

/** The TLS+PF solve of subsystem 1 of the result on screen. */
function tlsPf(page) {
  return page.evaluate(() => window.ddpp.result.subsystems[0].solves.find((s) => s.label === 'TLS+PF').outcome);
}

/** Clicks preset `id` and waits for its result. */
async function applyPreset(page, id) {
  const n = await renderCount(page);
  await page.click(`#presets button[data-preset="${id}"]`);
  await waitForRender(page, n);
  await settle(page);
}

/** All stability and rig checks on one browser. */
export async function runStability(browser, url) {
  const problems = [];
  let page;
  let rig;

  await check('stability: preset (e) marks TLS+PF unstable in the metrics table, in words with its ρ, cells and header too', async () => {
    page = await openPage(browser, `${url}#preset=e`, problems);
    await settle(page);
    const o = await tlsPf(page);
    assert(o.verdict === 'unstable' && o.spectralRadius > 3, `TLS+PF: ${o.verdict}, ρ = ${o.spectralRadius}`);
    const cell = await page.$eval('#metrics td[data-col="TLS+PF"][data-metric="stability-sub1"]', (td) => ({ text: td.textContent, cls: td.className }));
    assert(cell.text === `unstable, ρ = ${o.spectralRadius.toPrecision(3)}`, `the cell says "${cell.text}"`);
    assert(cell.cls.split(' ').includes('unstable'), `the cell's class is "${cell.cls}"`);
    const marked = await page.$$eval('#metrics td[data-col="TLS+PF"].unstable', (cells) => cells.map((c) => c.dataset.metric));
    for (const m of ['dlAd1', 'dA1', 'dB1', 'dlA1', 'dG1', 'stability-sub1']) assert(marked.includes(m), `${m} is not marked: ${marked.join(', ')}`);
    assert(!marked.some((m) => m.endsWith('2')), `a subsystem-2 cell is marked: ${marked.join(', ')}`);
    assert(/unstable: sub\. 1/.test(await page.textContent('#metrics th[data-col="TLS+PF"]')), 'the column header does not say unstable');
    const ls = await page.textContent('#metrics td[data-col="LS"][data-metric="stability-sub1"]');
    assert(/^stable, ρ = 0\.\d{3}$/.test(ls), `LS says "${ls}"`);
  });
  if (!page) return;

  await check('stability: the status line says the results are current and which gain is unstable, in the warning style; a stable preset goes back to "up to date"', async () => {
    const status = await page.textContent('#status');
    assert(/Results are up to date/.test(status) && /unstable/.test(status) && /TLS\+PF \(selected\) and TLS in subsystem 1/.test(status), `status "${status}"`);
    assert((await page.getAttribute('#status', 'data-kind')) === 'warning', 'not in the warning style');
    await applyPreset(page, 'd');
    const stable = await page.textContent('#status');
    assert(/up to date/.test(stable) && !/unstable/.test(stable), `status "${stable}"`);
    assert((await page.getAttribute('#status', 'data-kind')) === 'ok', 'a stable run is not "ok"');
    await applyPreset(page, 'e');
  });

  await check('stability: the pole map rings and labels the unstable pole: its layout lists it, its pixels have the ring, a stable run has neither', async () => {
    const o = await tlsPf(page);
    const marked = await page.evaluate(() => window.ddpp.figure('fig-pole-sub1').layout.unstable);
    const pole = marked.find((p) => p.label === 'TLS+PF');
    assert(pole && Math.abs(pole.modulus - o.spectralRadius) < 1e-9 * o.spectralRadius, `marked: ${JSON.stringify(marked)}`);
    assert(marked.every((p) => p.modulus >= 1), 'a pole inside the unit circle is marked');
    const ringed = await unstablePixels(page, 'fig-pole-sub1');
    assert(ringed > 30, `${ringed} pixels in the unstable colour`);
    assert((await page.evaluate(() => window.ddpp.figure('fig-pole-sub2').layout.unstable.length)) === 0, 'subsystem 2 has marks');
    await applyPreset(page, 'd');
    assert((await page.evaluate(() => window.ddpp.figure('fig-pole-sub1').layout.unstable.length)) === 0, 'a stable run has marks');
    assert((await unstablePixels(page, 'fig-pole-sub1')) === 0, 'a stable run has pixels in the unstable colour');
    await applyPreset(page, 'e');
  });

  await check('stability: the exported result JSON (the link\'s result) carries the verdict, ρ and the warning', async () => {
    const o = await tlsPf(page);
    const json = JSON.parse(await downloadText(page, 'button[data-export="json"]'));
    const exported = json.subsystems[0].solves.find((s) => s.label === 'TLS+PF').outcome;
    assert(exported.verdict === 'unstable' && exported.spectralRadius === o.spectralRadius, `exported ${exported.verdict}, ρ = ${exported.spectralRadius}`);
    assert(json.subsystems[1].solves.every((s) => s.outcome.verdict === 'stable'), 'subsystem 2 is not stable in the export');
    assert(json.warnings.some((w) => w.startsWith("TLS+PF's gain (the selected solve) gives subsystem 1 of the robot an unstable closed loop")), `warnings: ${json.warnings.join(' | ')}`);
  });

  await check('stability: the studies tab says in words that the paper\'s TLS+PF δλ(Ad1) lies below every seed, as ddpp montecarlo does', async () => {
    const want = await cli(['montecarlo', '--seeds', '20', '--json']);
    const main = await openPage(browser, url, problems);
    await main.click('#tab-studies');
    await main.fill('#mc-seeds', '20');
    await main.click('#mc-run');
    await until(main, () => /done/.test(document.getElementById('mc-status').textContent));
    await until(main, () => !document.getElementById('mc-notes').hidden);
    const notes = await main.$$eval('#mc-note-list li', (items) => items.map((li) => li.textContent));
    const words = "The paper prints 0.0466 for TLS+PF's δλ(Ad1) in column (d); every one of the 20 seeds gives more";
    assert(notes.some((n) => n.startsWith(words) && n.endsWith('not reproduced by any seed here.')), `notes: ${notes.join(' | ')}`);
    const cliNotes = want.paperNotes.map((n) => n.text);
    assert(cliNotes.length > 0 && cliNotes.every((t) => notes.includes(t)), `the page's notes differ from ddpp montecarlo's: ${cliNotes.filter((t) => !notes.includes(t)).join(' | ')}`);
    await main.close();
  });

  await check('rig: the measurement control shows the encoder field with its step, a note in the results, and the rig loop in the closed-loop rows', async () => {
    rig = await openPage(browser, url, problems);
    assert(!(await rig.isVisible('#meas-counts')) && (await rig.getAttribute('#rig-note', 'hidden')) !== null, 'rig controls or note shown for the ideal measurement');
    await setAndRender(rig, '#meas-kind', 'rig');
    await settle(rig);
    assert(await rig.isVisible('#meas-counts'), 'no counts field');
    assert((await rig.inputValue('#meas-counts')) === '2048', 'the counts are not the module\'s default');
    assert((await rig.textContent('#meas-counts-step')) === 'step 2π/2048 = 3.07 mrad', `step "${await rig.textContent('#meas-counts-step')}"`);
    const note = await rig.textContent('#rig-note');
    assert(await rig.isVisible('#rig-note') && note.includes('encoders of 2048 counts per revolution') && note.includes('backward difference'), `note "${note}"`);
    const cell = await rig.textContent('#metrics td[data-col="TLS+PF"][data-metric="stability-sub1"]');
    const o = await tlsPf(rig);
    assert(cell.includes(`rig: ${o.rigSpectralRadius < 1 ? 'stable' : 'unstable'}, ρ = ${o.rigSpectralRadius.toPrecision(3)}`), `cell "${cell}"`);
    await until(rig, () => location.hash.includes('experiment.measurement.kind=rig'), null, 5000);
  });

  await check('rig: a count outside 16 … 2^24 and a limit of 0 V are refused beside their fields, naming them; the last result stays', async () => {
    const before = await rig.$eval('#metrics', (t) => t.textContent);
    // The count is checked in the page (a whole number in range), the limit by the module.
    for (const [id, value, field, good] of [['meas-counts', '8', 'experiment.measurement.countsPerRevolution', '2048'], ['sat-limit', '0', 'experiment.saturation.limit', '1']]) {
      await setValue(rig, `#${id}`, value);
      await until(rig, (sel) => document.querySelector(sel).textContent.length > 0, `#${id}-error`, 5000);
      const error = await rig.textContent(`#${id}-error`);
      const name = await labelText(rig, id);
      assert(error.includes(name) && !error.includes(field) && error.includes(value), `#${id} = ${value}: "${error}" (its label "${name}", not its path ${field}, expected)`);
      assert(/Not updated/.test(await rig.textContent('#status')), 'the status does not say it was not updated');
      assert((await rig.$eval('#metrics', (t) => t.textContent)) === before, 'the last result was not kept');
      await setAndRender(rig, `#${id}`, good);
    }
  });

  await check('rig: input saturation clips the inputs and the note says how many samples', async () => {
    const n = await renderCount(rig);
    await rig.check('#sat-enabled');
    await waitForRender(rig, n);
    await setAndRender(rig, '#sat-limit', '0.8');
    const clipped = await rig.evaluate(() => window.ddpp.result.clipped);
    assert(clipped[0] > 0, `clipped ${clipped}`);
    const note = await rig.textContent('#rig-note');
    assert(note.includes(`Inputs clipped to ±0.8 V: ${clipped[0]} samples of u1`), `note "${note}"`);
    const inputs = await rig.evaluate(() => Array.from(window.ddpp.result.inputs));
    assert(inputs.every((u) => Math.abs(u) <= 0.8), 'an input beyond the limit');
    await rig.close();
  });

  await check('own data: the rig sample is offered, loads and is identified with the paper\'s settings', async () => {
    const own = await openPage(browser, url, problems);
    await own.click('#tab-owndata');
    await own.waitForFunction(() => Boolean(window.ddppOwnData), null, { timeout: 10000 });
    const n = await own.evaluate(() => window.ddppOwnData.renderCount);
    await own.selectOption('#own-sample', 'rig.csv');
    await own.click('#own-load-sample');
    await own.waitForFunction((k) => window.ddppOwnData.renderCount > k, n, { timeout: 20000 });
    const label = await own.textContent('#own-result-label');
    assert(/TLS\+PF/.test(label), `result label "${label}"`);
    const status = await own.textContent('#own-file-status');
    assert(/^Loaded rig\.csv: 461 rows, 6 columns/.test(status), `file status "${status}"`);
    await own.close();
  });

  await check('no console errors or page errors during the stability and rig checks', async () => {
    await page?.close();
    assert(problems.length === 0, problems.join('; '));
  });
}
