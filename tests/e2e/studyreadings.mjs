// Browser checks of the studies' plain-language readings on the real page (www/studyreading.js,
// issue 15 item 5): at noise × 10, a Monte Carlo's sentences (which solve has the smallest
// median, whether TLS beats LS over the seeds, TLS+PF against the 2-step baseline) and a prefilter
// sweep's (the best M per subsystem and whether the prefilter helps or hurts at this noise) are
// checked against the numbers of the summaries they come from, computed here independently; the
// sweep's heading, status line, "Best" line and CSV/JSON exports state the setting it ran at.
// e2e.mjs calls runStudyReadings(browser, url); alone: node run-studyreadings.mjs.

import fs from 'node:fs';
import { check, assert, openPage, setValue, until, waitForRender, renderCount } from './lib.mjs';

/** The first number in `text` after `after`, or NaN. */
function numberAfter(text, after) {
  const at = text.indexOf(after);
  if (at < 0) return NaN;
  const m = /-?\d+(\.\d+)?(e-?\d+)?/.exec(text.slice(at + after.length));
  return m ? Number(m[0]) : NaN;
}

/** True when `shown` (3 significant digits) is `x` rounded. */
function near(shown, x) {
  return Number.isFinite(shown) && Math.abs(shown - x) <= 5e-3 * Math.abs(x);
}

/** A download triggered by clicking `selector`: {name, text}. */
async function downloaded(page, selector) {
  const [d] = await Promise.all([page.waitForEvent('download'), page.click(selector)]);
  return { name: d.suggestedFilename(), text: fs.readFileSync(await d.path(), 'utf8') };
}

/** All checks of the readings; `url` is the server's URL of www/. */
export async function runStudyReadings(browser, url) {
  const problems = [];
  let page;
  await check('readings: at noise × 10, the Monte Carlo\'s reading says what its medians and bands show', async () => {
    page = await openPage(browser, url, problems, { width: 1400, height: 1000 });
    const n = await renderCount(page);
    await setValue(page, '#noise-scale', '10');
    await waitForRender(page, n);
    await page.click('#tab-studies');
    await page.fill('#mc-seeds', '40');
    await page.selectOption('#mc-vary', 'noise');
    await page.selectOption('#mc-metric', '0');
    await page.click('#mc-run');
    await until(page, () => window.ddpp.studies.studies.montecarlo.outcome?.status === 'done' && document.querySelectorAll('#mc-reading li').length > 0);
    const summary = await page.evaluate(() => window.ddpp.studies.studies.montecarlo.summary);
    const items = await page.$$eval('#mc-reading li', (lis) => lis.map((li) => ({ sub: Number(li.dataset.sub), text: li.textContent })));
    const q = (label, sub) => summary.solves.find((s) => s.label === label)?.subsystems[sub].metrics[0];
    assert(/noise × 10\b/.test(await page.textContent('#mc-setting')) && /40 seeds/.test(await page.textContent('#mc-setting')), `setting "${await page.textContent('#mc-setting')}"`);
    for (const sub of [0, 1]) {
      const name = `δλ(Ad${sub + 1})`;
      const mine = items.filter((i) => i.sub === sub + 1).map((i) => i.text);
      // The smallest median, by the numbers.
      const ranked = summary.solves.filter((s) => s.subsystems[sub].metrics[0]).sort((a, b) => a.subsystems[sub].metrics[0].median - b.subsystems[sub].metrics[0].median);
      const first = mine.find((t) => t.startsWith(`Subsystem ${sub + 1}: over the 40 seeds, the smallest median ${name}`));
      assert(first && first.includes(` is ${ranked[0].label}'s, `) && near(numberAfter(first, `${ranked[0].label}'s, `), ranked[0].subsystems[sub].metrics[0].median), `subsystem ${sub + 1}: "${first}" (smallest: ${ranked[0].label} ${ranked[0].subsystems[sub].metrics[0].median})`);
      // TLS against LS over the seeds.
      const [tls, ls] = [q('TLS', sub), q('LS', sub)];
      const [w, l, wl, ll] = tls.median <= ls.median ? [tls, ls, 'TLS', 'LS'] : [ls, tls, 'LS', 'TLS'];
      const versus = mine.find((t) => t.startsWith(`${wl} beats ${ll}`) || t.startsWith(`${wl}'s median`));
      assert(versus, `subsystem ${sub + 1}: no sentence saying ${wl} is below ${ll}: ${mine.join(' | ')}`);
      assert(versus.startsWith(w.p90 < l.p10 ? `${wl} beats ${ll} over the seeds` : `${wl}'s median ${name} is below ${ll}'s`), `"${versus}" for bands ${w.p10}…${w.p90} and ${l.p10}…${l.p90}`);
      assert(near(numberAfter(versus, w.p90 < l.p10 ? `median ${name} is ` : `below ${ll}'s (`), w.median), `"${versus}" does not quote ${wl}'s median ${w.median}`);
      // The paper's TLS+PF against the 2-step baseline.
      const [pf, two] = [q('TLS+PF', sub), q('2-step', sub)];
      const base = mine.find((t) => t.startsWith('2-step is the conventional baseline, not in the paper'));
      const verdict = pf.median < two.median ? 'wins' : pf.median > two.median ? 'loses' : 'ties';
      assert(base && base.includes(`TLS+PF, which ${verdict} on subsystem ${sub + 1}`) && near(numberAfter(base, `its median ${name} is `), two.median), `"${base}" (TLS+PF ${pf.median}, 2-step ${two.median})`);
    }
    // The reading is of the setting it ran at: another setting dims it with the figures, and
    // the setting it ran at undims it again.
    const dimmed = () => page.$eval('#mc-reading-box', (b) => ({ cls: b.classList.contains('stale'), opacity: Number(getComputedStyle(b).opacity) }));
    assert(!(await dimmed()).cls, 'the reading is dimmed for the setting it ran at');
    let k = await renderCount(page);
    await setValue(page, '#noise-scale', '9');
    await waitForRender(page, k);
    await until(page, () => document.getElementById('mc-reading-box').classList.contains('stale'));
    assert((await dimmed()).opacity < 1, `the stale reading is not dimmed: ${JSON.stringify(await dimmed())}`);
    k = await renderCount(page);
    await setValue(page, '#noise-scale', '10');
    await waitForRender(page, k);
    await until(page, () => !document.getElementById('mc-reading-box').classList.contains('stale'));
  });

  await check('readings: a prefilter sweep at noise × 10 names the best M per subsystem from its medians, says whether the prefilter helps, and states its setting in the heading, status, "Best" and exports', async () => {
    await page.selectOption('#sweep-axis', 'prefilterOrder');
    await page.fill('#sweep-from', '1');
    await page.fill('#sweep-to', '8');
    await page.fill('#sweep-seeds', '12');
    await page.click('#sweep-run');
    await until(page, () => window.ddpp.studies.studies.sweep.outcome?.status === 'done' && document.querySelectorAll('#sweep-reading li').length > 0);
    const summary = await page.evaluate(() => window.ddpp.studies.studies.sweep.summary);
    const items = await page.$$eval('#sweep-reading li', (lis) => lis.map((li) => li.textContent));
    const medians = (label, sub) => summary.points.map((p) => p.curves.find((c) => c.label === label)?.subsystems[sub].metrics[0]?.median ?? Infinity);
    for (const sub of [0, 1]) {
      const pf = medians('TLS+PF', sub);
      const at = pf.indexOf(Math.min(...pf));
      const m = summary.points[at].value;
      if (sub === 0) assert(m === summary.best, `the module's best M ${summary.best}, the smallest median at M = ${m}`);
      const text = items.find((t) => t.startsWith(`Subsystem ${sub + 1}: the smallest median δλ(Ad${sub + 1}) of TLS+PF is at M = ${m} (`));
      assert(text && near(numberAfter(text, `M = ${m} (`), pf[at]), `subsystem ${sub + 1}: no reading of the best M = ${m} (${pf[at]}): ${items.join(' | ')}`);
      const tls = medians('TLS', sub)[at];
      const claim = m === 1 ? 'best M = 1 means the prefilter hurts at this noise (noise × 10)' : pf[at] < tls ? 'the prefilter helps at this noise (noise × 10)' : 'the prefilter does not help at this noise (noise × 10)';
      assert(text.includes(claim), `"${text}" should say "${claim}" (TLS+PF ${pf[at]}, TLS ${tls})`);
    }
    const best = await page.textContent('#sweep-best');
    assert(best.includes(`subsystem 1: M = ${summary.best}`) && best.includes('median δλ(Ad1)') && best.includes('TLS+PF') && best.includes('12 seeds'), `"Best" says "${best}"`);
    const heading = await page.textContent('#sweep-setting');
    const status = await page.textContent('#sweep-status');
    for (const [where, text] of [['heading', heading], ['status', status]]) {
      assert(text.includes('M = 1 … 8 (8 values) × 12 seeds per point at noise × 10;') && text.includes("the setting's M = 6"), `the ${where} says "${text}"`);
    }
    const csv = await downloaded(page, '#sweep-csv');
    const lines = csv.text.trim().split('\n');
    assert(csv.name === 'ddpp-sweep-prefilter.csv' && lines[0].includes('at noise × 10;') && lines[1].includes(`M = ${summary.best}`), `CSV ${csv.name}: ${lines.slice(0, 2).join(' / ')}`);
    const curves = summary.points.reduce((s, p) => s + p.curves.length, 0);
    assert(lines.length === 3 + 2 * curves, `${lines.length} CSV lines for ${curves} curves × 2 subsystems`);
    const row = lines.find((l) => l.startsWith(`${summary.best},TLS+PF,1,`))?.split(',');
    const want = summary.points.find((p) => p.value === summary.best).curves.find((c) => c.label === 'TLS+PF').subsystems[0].metrics[0].median;
    assert(row && Number(row[3]) === want, `CSV row ${row} against the median ${want}`);
    const json = JSON.parse((await downloaded(page, '#sweep-json')).text);
    assert(json.setting?.noiseScale === 10 && json.setting.seedsPerPoint === 12 && json.setting.words.includes('noise × 10') && json.best === summary.best && json.points.length === 8, `JSON setting ${JSON.stringify(json.setting)?.slice(0, 200)}`);
  });

  await check('readings: no console errors or page errors', async () => {
    assert(problems.length === 0, problems.join('; '));
  });
  await page?.close();
}
