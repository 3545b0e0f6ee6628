// The figures drawn by the module (plotters through a canvas) and the interaction on top of them:
// dragging desired poles with the conjugate, snap and unit-circle rules, the keyboard
// equivalents, the synchronised crosshair, the exports, the tabs and fresh seeds. Part of e2e.mjs.

import fs from 'node:fs';
import { TIMEOUT, check, assert, openPage, setAndRender, renderCount, waitForRender, settle } from './lib.mjs';

/** Device pixel of (x, y) through a layout (as the module's Layout::to_pixel). */
function toPixel(layout, x, y) {
  const frac = (a, v) => (a.log ? (Math.log10(v) - Math.log10(a.min)) / (Math.log10(a.max) - Math.log10(a.min)) : (v - a.min) / (a.max - a.min));
  const p = layout.plot;
  return [p.left + frac(layout.x, x) * (p.right - p.left), p.bottom - frac(layout.y, y) * (p.bottom - p.top)];
}

/** The page coordinates (CSS px) of the z-plane point (re, im) on pole map `id`. */
async function zToPage(page, id, re, im) {
  const fig = await page.evaluate((i) => window.ddpp.figure(i), id);
  const box = await page.locator(`#${id}`).boundingBox();
  const [px, py] = toPixel(fig.layout, re, im);
  return [box.x + px / fig.dpr, box.y + py / fig.dpr];
}

/** Drags on pole map `id` from one z-plane point to another and waits for the rerun. */
async function dragPole(page, id, from, to) {
  const n = await renderCount(page);
  await page.locator(`#${id}`).scrollIntoViewIfNeeded();
  const [x0, y0] = await zToPage(page, id, ...from);
  const [x1, y1] = await zToPage(page, id, ...to);
  await page.mouse.move(x0, y0);
  await page.mouse.down();
  for (let k = 1; k <= 5; k++) await page.mouse.move(x0 + ((x1 - x0) * k) / 5, y0 + ((y1 - y0) * k) / 5);
  await page.mouse.up();
  await waitForRender(page, n);
  await settle(page);
}

/** Parses a pole field's text into [re, im] pairs. */
function parsePoles(text) {
  return text.split(',').map((t) => t.trim()).filter(Boolean).map((t) => {
    const m = /^(-?[\d.e-]+)([+-][\d.e-]+)i$/.exec(t);
    return m ? [Number(m[1]), Number(m[2])] : [Number(t), 0];
  });
}

/** Clicks an export button and returns the downloaded file's name and bytes. */
async function downloadOf(page, selector) {
  const [download] = await Promise.all([page.waitForEvent('download'), page.click(selector)]);
  const file = await download.path();
  return { name: download.suggestedFilename(), bytes: fs.readFileSync(file) };
}

/** All figure and interaction checks on one browser. */
export async function runFigures(browser, url) {
  const problems = [];

  await check('figures are drawn by the module: every visible canvas has a layout with units on its axes', async () => {
    const page = await openPage(browser, url, problems, { scale: 2 });
    const fig = await page.evaluate(() => window.ddpp.figure('fig-pole-sub1'));
    assert(fig && fig.kind === 'poles' && fig.dpr === 2, `pole map layout ${JSON.stringify(fig)}`);
    assert(fig.layout.plot.right > fig.layout.plot.left && fig.layout.x.min < 0 && fig.layout.x.max > 1, 'the unit disc is not in view');
    await page.evaluate(() => window.ddpp.showTab('panel-signals'));
    await page.waitForFunction(() => window.ddpp.figure('fig-state-1')?.kind === 'state', null, { timeout: TIMEOUT });
    const state = await page.evaluate(() => window.ddpp.figure('fig-state-1'));
    assert(state.layout.x.min >= 0 && state.layout.x.max >= 45, `time axis ${JSON.stringify(state.layout.x)}`);
    await page.close();
  });

  await check('dragging a real desired pole moves it along the real axis, reruns, and never leaves the unit circle', async () => {
    const page = await openPage(browser, url, problems);
    await setAndRender(page, '#noise-scale', '1');
    // within the snap distance of the axis (8 px; 0.003 is about 1 px): along the axis, no split
    await dragPole(page, 'fig-pole-sub1', [0.763, 0], [0.70, 0.003]);
    const poles = parsePoles(await page.inputValue('#poles-sub1'));
    assert(poles.length === 4 && poles.every(([, im]) => im === 0), `not all real: ${JSON.stringify(poles)}`);
    assert(poles.some(([re]) => Math.abs(re - 0.70) < 0.01), `no pole near 0.70: ${JSON.stringify(poles)}`);
    assert(/up to date/.test(await page.textContent('#status')), 'the drag did not rerun');
    await dragPole(page, 'fig-pole-sub1', [0.70, 0], [1.3, 0]);
    const out = parsePoles(await page.inputValue('#poles-sub1'));
    assert(out.every(([re, im]) => Math.hypot(re, im) < 1), `a pole left the unit circle: ${JSON.stringify(out)}`);
    assert(out.some(([re]) => Math.abs(re - 0.995) < 1e-9), `not clamped to 0.995: ${JSON.stringify(out)}`);
    await page.close();
  });

  await check('dragging a complex pole mirrors its conjugate and snaps onto the real axis', async () => {
    const page = await openPage(browser, url, problems);
    await setAndRender(page, '#poles-sub1', '0.000060355, 0.5253, 0.3+0.2i, 0.3-0.2i');
    await dragPole(page, 'fig-pole-sub1', [0.3, 0.2], [0.45, 0.35]);
    let poles = parsePoles(await page.inputValue('#poles-sub1'));
    const upper = poles.find(([, im]) => im > 0);
    const lower = poles.find(([, im]) => im < 0);
    assert(upper && lower && Math.abs(upper[0] - 0.45) < 0.01 && Math.abs(upper[1] - 0.35) < 0.01, `pair ${JSON.stringify(poles)}`);
    assert(Math.abs(upper[0] - lower[0]) < 1e-12 && Math.abs(upper[1] + lower[1]) < 1e-12, `not conjugate: ${JSON.stringify(poles)}`);
    await dragPole(page, 'fig-pole-sub1', upper, [0.45, 0.004]);
    poles = parsePoles(await page.inputValue('#poles-sub1'));
    assert(poles.every(([, im]) => im === 0) && poles.filter(([re]) => Math.abs(re - 0.45) < 0.01).length === 2, `no snap: ${JSON.stringify(poles)}`);
    await page.close();
  });

  await check('a real desired pole dragged off the axis splits into a complex pair with the nearest real pole; a snapped pair reopens', async () => {
    const page = await openPage(browser, url, problems);
    await setAndRender(page, '#poles-sub1', '0.2, 0.5, 0.6, 0.8');
    // 0.5 splits with 0.6 (the nearest other real pole); 0.2 and 0.8 stay
    await dragPole(page, 'fig-pole-sub1', [0.5, 0], [0.45, 0.3]);
    let poles = parsePoles(await page.inputValue('#poles-sub1'));
    const upper = poles.find(([, im]) => im > 0);
    const lower = poles.find(([, im]) => im < 0);
    assert(upper && lower && Math.abs(upper[0] - 0.45) < 0.01 && Math.abs(upper[1] - 0.3) < 0.01 && upper[0] === lower[0] && upper[1] === -lower[1], `no pair: ${JSON.stringify(poles)}`);
    assert(poles.some(([re, im]) => re === 0.2 && im === 0) && poles.some(([re, im]) => re === 0.8 && im === 0), `the other poles moved: ${JSON.stringify(poles)}`);
    assert(/up to date/.test(await page.textContent('#status')), 'the split did not rerun');
    // snapped onto the axis: two equal real poles
    await dragPole(page, 'fig-pole-sub1', upper, [0.4, 0.002]);
    poles = parsePoles(await page.inputValue('#poles-sub1'));
    assert(poles.every(([, im]) => im === 0) && poles.filter(([re]) => Math.abs(re - 0.4) < 0.01).length === 2, `no snap: ${JSON.stringify(poles)}`);
    // a new drag on the snapped pair reopens it, into the lower half this time
    await dragPole(page, 'fig-pole-sub1', [0.4, 0], [0.35, -0.25]);
    poles = parsePoles(await page.inputValue('#poles-sub1'));
    const pair = poles.filter(([, im]) => im !== 0);
    assert(pair.length === 2 && pair.every(([re]) => Math.abs(re - 0.35) < 0.01) && pair.some(([, im]) => Math.abs(im + 0.25) < 0.01) && pair[0][1] === -pair[1][1], `not reopened: ${JSON.stringify(poles)}`);
    // the keyboard: ↑ on a real pole splits it too
    await setAndRender(page, '#poles-sub2', '0.3, 0.7');
    await page.focus('#fig-pole-sub2');
    const n = await renderCount(page);
    await page.keyboard.press('ArrowUp');
    await waitForRender(page, n);
    const two = parsePoles(await page.inputValue('#poles-sub2'));
    assert(two.length === 2 && two[0][0] === 0.3 && two[1][0] === 0.3 && Math.abs(two[0][1] - 0.01) < 1e-12 && two[1][1] === -two[0][1], `↑ did not split: ${JSON.stringify(two)}`);
    await page.close();
  });

  await check('the pole map\'s cursor is grab over a desired pole and grabbing while dragging', async () => {
    const page = await openPage(browser, url, problems);
    await page.locator('#fig-pole-sub1').scrollIntoViewIfNeeded();
    const cursor = () => page.$eval('#fig-pole-sub1', (c) => getComputedStyle(c).cursor);
    const [x, y] = await zToPage(page, 'fig-pole-sub1', 0.763, 0);
    await page.mouse.move(x, y + 60);
    assert(await cursor() !== 'grab', `away from the poles: ${await cursor()}`);
    await page.mouse.move(x, y);
    assert(await cursor() === 'grab', `over a pole: ${await cursor()}`);
    await page.mouse.down();
    assert(await cursor() === 'grabbing', `pressed: ${await cursor()}`);
    const n = await renderCount(page);
    await page.mouse.move(x - 10, y);
    await page.mouse.up();
    await waitForRender(page, n);
    await page.mouse.move(x, y + 60);
    assert(!['grab', 'grabbing'].includes(await cursor()), `after the drag, away: ${await cursor()}`);
    await page.close();
  });

  await check('crosshair readouts stay whole inside the plot at both edges (wrapped on a narrow plot, never cut)', async () => {
    for (const width of [1400, 390]) {
      const page = await openPage(browser, url, problems, { width, height: 900 });
      await page.evaluate(() => window.ddpp.showTab('panel-signals'));
      await page.waitForFunction(() => window.ddpp.figure('fig-state-1')?.kind === 'state', null, { timeout: TIMEOUT });
      await page.locator('#fig-state-1').scrollIntoViewIfNeeded();
      const fig = await page.evaluate(() => window.ddpp.figure('fig-state-1'));
      const box = await page.locator('#fig-state-1').boundingBox();
      for (const t of [0.2, 45.8]) {
        const [px, py] = toPixel(fig.layout, t, (fig.layout.y.min + fig.layout.y.max) / 2);
        await page.mouse.move(box.x + px / fig.dpr, box.y + py / fig.dpr);
        await settle(page);
        const r = await page.$eval('#fig-state-1 ~ .readout', (el) => ({ hidden: el.hidden, ...el.getBoundingClientRect().toJSON(), scroll: el.scrollWidth, client: el.clientWidth, text: el.textContent }));
        assert(!r.hidden && r.left >= box.x - 0.5 && r.right <= box.x + box.width + 0.5, `${width} px, t = ${t}: the readout [${r.left}, ${r.right}] leaves the plot [${box.x}, ${box.x + box.width}]`);
        assert(r.scroll <= r.client + 1 && /measured/.test(r.text), `${width} px, t = ${t}: the readout is cut (${r.scroll} > ${r.client}): "${r.text}"`);
      }
      await page.close();
    }
  });

  await check('poles typed as ζ and ωn (or a settling time) go in through z = exp(sT), shown; bad values are refused naming the field and the value', async () => {
    const page = await openPage(browser, url, problems);
    await setAndRender(page, '#poles-sub2', '0.3, 0.7');
    await page.click('#damping summary');
    await page.selectOption('#damping-sub', '1');
    await page.fill('#damping-zeta', '0.5');
    await page.fill('#damping-wn', '2');
    const T = await page.evaluate(() => window.ddpp.config.samplingPeriod);
    // s = −1 ± j√3 (ζ = 0.5, ωn = 2), z = e^{−T}(cos √3T ± j sin √3T), written out here
    const zr = Math.exp(-T) * Math.cos(Math.sqrt(3) * T);
    const zi = Math.exp(-T) * Math.sin(Math.sqrt(3) * T);
    const shown = await page.textContent('#damping-map');
    assert(shown.includes('s = -1.000 ± 1.732j rad/s') && shown.includes(`z = exp(sT) = ${zr.toPrecision(4)} ± ${zi.toPrecision(4)}j`) && shown.includes(`T = ${T.toPrecision(4)} s`), `mapping "${shown}"`);
    let n = await renderCount(page);
    await page.click('#damping-set');
    await waitForRender(page, n);
    const poles = parsePoles(await page.inputValue('#poles-sub2'));
    assert(poles.length === 2 && Math.abs(poles[0][0] - zr) < 1e-12 && Math.abs(Math.abs(poles[0][1]) - zi) < 1e-12 && poles[0][1] === -poles[1][1], `poles ${JSON.stringify(poles)}`);
    assert(/up to date/.test(await page.textContent('#status')), 'the pair did not rerun');
    // a settling time instead: ts = 4/(ζωn) = 4 s is the same pair
    await page.fill('#damping-wn', '');
    await page.fill('#damping-ts', '4');
    assert((await page.textContent('#damping-map')).includes(`${zr.toPrecision(4)} ± ${zi.toPrecision(4)}j`), 'the settling time gives another pair');
    // refusals: the field's label and the bad value, at the field, and nothing changes
    const before = await page.inputValue('#poles-sub2');
    for (const [id, value, want] of [['damping-zeta', '0', /^Damping ratio ζ must be above 0 and at most 10 \(got 0\)/], ['damping-zeta', '-2', /Damping ratio ζ .*\(got -2\)/], ['damping-ts', '0', /^Settling time must be a positive time in s \(got 0\)/]]) {
      await page.fill('#damping-zeta', '0.5');
      await page.fill('#damping-ts', '4');
      await page.fill(`#${id}`, value);
      const error = await page.textContent(`#${id}-error`);
      assert(want.test(error) && (await page.getAttribute(`#${id}`, 'aria-invalid')) === 'true', `${id} = ${value}: "${error}"`);
      await page.click('#damping-set');
      assert(await page.inputValue('#poles-sub2') === before, `${id} = ${value} changed the poles`);
    }
    await page.fill('#damping-zeta', '0.5');
    await page.fill('#damping-ts', '');
    await page.fill('#damping-wn', '40');
    assert(/^Natural frequency ωn gives a damped frequency .* Nyquist frequency π\/T .*\(got ωn = 40\)/.test(await page.textContent('#damping-wn-error')), `Nyquist: "${await page.textContent('#damping-wn-error')}"`);
    await page.fill('#damping-wn', '');
    assert(/^Natural frequency ωn is missing/.test(await page.textContent('#damping-wn-error')), `empty: "${await page.textContent('#damping-wn-error')}"`);
    // into Λ1: the selected pole and the nearest other real pole are replaced, the rest stay
    await setAndRender(page, '#poles-sub1', '0.2, 0.5, 0.6, 0.8');
    await page.fill('#damping-wn', '2');
    await page.selectOption('#damping-sub', '0');
    n = await renderCount(page);
    await page.click('#damping-set');
    await waitForRender(page, n);
    const one = parsePoles(await page.inputValue('#poles-sub1'));
    // no pole chosen on the map: the first (0.2), with its nearest real pole 0.5
    assert(one.length === 4 && Math.abs(one[0][0] - zr) < 1e-12 && one[1][0] === one[0][0] && one[1][1] === -one[0][1] && one[0][1] !== 0, `Λ1 ${JSON.stringify(one)}`);
    assert(JSON.stringify(one.slice(2)) === JSON.stringify([[0.6, 0], [0.8, 0]]), `the other poles of Λ1 moved: ${JSON.stringify(one)}`);
    await page.close();
  });

  await check('keyboard: [ ] choose a desired pole, arrow keys move it, and the choice is announced', async () => {
    const page = await openPage(browser, url, problems);
    const before = parsePoles(await page.inputValue('#poles-sub1'));
    await page.focus('#fig-pole-sub1');
    await page.keyboard.press(']');
    await settle(page);
    assert(/Λ1, pole 2 of 4/.test(await page.textContent('#pole-live')), `live region "${await page.textContent('#pole-live')}"`);
    const n = await renderCount(page);
    await page.keyboard.press('ArrowLeft');
    await waitForRender(page, n);
    const after = parsePoles(await page.inputValue('#poles-sub1'));
    assert(Math.abs(after[1][0] - (before[1][0] - 0.01)) < 1e-9 && after[0][0] === before[0][0], `${JSON.stringify(before)} → ${JSON.stringify(after)}`);
    await page.close();
  });

  await check('hover: a crosshair shows the same time in every time plot, with each plot\'s values; the keyboard moves it', async () => {
    const page = await openPage(browser, url, problems);
    await page.evaluate(() => window.ddpp.showTab('panel-signals'));
    await page.waitForFunction(() => window.ddpp.figure('fig-state-1')?.kind === 'state', null, { timeout: TIMEOUT });
    await page.locator('#fig-state-1').scrollIntoViewIfNeeded();
    const fig = await page.evaluate(() => window.ddpp.figure('fig-state-1'));
    const box = await page.locator('#fig-state-1').boundingBox();
    const [px, py] = toPixel(fig.layout, 20, (fig.layout.y.min + fig.layout.y.max) / 2);
    await page.mouse.move(box.x + px / fig.dpr, box.y + py / fig.dpr);
    await settle(page);
    const shown = await page.$$eval('.readout', (els) => els.filter((e) => !e.hidden).map((e) => e.textContent));
    assert(shown.length === 11, `${shown.length} readouts shown`);
    const times = new Set(shown.map((t) => /t = ([^ ]+) s/.exec(t)?.[1]));
    assert(times.size === 1 && Math.abs(Number([...times][0]) - 20) < 0.11, `times ${[...times]}`);
    assert(shown.some((t) => /true .* rad/.test(t)) && shown.some((t) => /prefiltered .* V/.test(t)), shown[0]);
    await page.mouse.move(1, 1);
    await page.focus('#fig-noise-0');
    await page.keyboard.press('End');
    await settle(page);
    const end = await page.$$eval('.readout', (els) => els.filter((e) => !e.hidden).map((e) => e.textContent));
    assert(end.length > 0 && end.every((t) => Math.abs(Number(/t = ([^ ]+) s/.exec(t)?.[1]) - 46) < 1e-9), `after End: ${end[0]}`);
    await page.keyboard.press('Escape');
    await page.close();
  });

  await check('exports: PNG and SVG of a figure, the record as CSV, the result as JSON', async () => {
    const page = await openPage(browser, url, problems);
    const png = await downloadOf(page, 'button[data-export="png"][data-canvas="fig-pole-sub1"]');
    assert(png.name === 'ddpp-fig5-poles-sub1.png' && png.bytes.subarray(1, 4).toString() === 'PNG', `${png.name}`);
    const svg = await downloadOf(page, 'button[data-export="svg"][data-canvas="fig-pole-sub1"]');
    const text = svg.bytes.toString();
    assert(svg.name.endsWith('.svg') && text.startsWith('<svg') && text.includes('Re z') && text.includes('desired'), `${svg.name}: ${text.slice(0, 80)}`);
    const csv = (await downloadOf(page, 'button[data-export="csv"]')).bytes.toString().trim().split('\n');
    assert(csv[0].startsWith('#') && csv[1].startsWith('t_s,theta_w,') && csv.length === 2 + 461, `${csv.length} CSV lines`);
    const json = JSON.parse((await downloadOf(page, 'button[data-export="json"]')).bytes.toString());
    assert(json.subsystems.length === 2 && json.states.length === 461, 'JSON result shape');
    await page.evaluate(() => window.ddpp.showTab('panel-signals'));
    await settle(page);
    const state = (await downloadOf(page, 'button[data-export="svg"][data-canvas="fig-state-1"]')).bytes.toString();
    assert(state.includes('time (s)') && state.includes('(rad)'), 'state SVG lacks units');
    await page.close();
  });

  await check('tabs follow the keyboard (← → Home End) and show one panel at a time', async () => {
    const page = await openPage(browser, url, problems);
    await page.focus('#tab-overview');
    await page.keyboard.press('ArrowRight');
    assert((await page.getAttribute('#tab-signals', 'aria-selected')) === 'true', 'ArrowRight did not select the next tab');
    assert(await page.isVisible('#panel-signals') && !(await page.isVisible('#panel-overview')), 'panels do not follow the tab');
    await page.keyboard.press('End');
    assert((await page.getAttribute('#tab-owndata', 'aria-selected')) === 'true', 'End did not select the last tab');
    await page.keyboard.press('Home');
    assert(await page.isVisible('#panel-overview'), 'Home did not come back');
    await page.close();
  });

  await check('"new" draws a fresh seed from the module, shows it, and the noise changes without re-simulating', async () => {
    const page = await openPage(browser, url, problems);
    const sims = await page.evaluate(() => window.ddpp.simulations());
    const before = await page.inputValue('#seed-noise');
    const n = await renderCount(page);
    await page.click('button[data-seed="seed-noise"]');
    await waitForRender(page, n);
    const after = await page.inputValue('#seed-noise');
    assert(/^\d+$/.test(after) && after !== before && Number(after) <= 4294967295, `seed "${before}" → "${after}"`);
    assert((await page.evaluate(() => window.ddpp.simulations())) === sims, 'a new noise seed re-simulated');
    await page.close();
  });

  await check('embed: the snippet tool writes an iframe that, loaded in a real iframe, shows only the chosen panels', async () => {
    const page = await openPage(browser, `${url}#preset=e`, problems);
    await page.click('#embed-tool summary');
    await page.check('#embed-controls');
    await page.uncheck('#embed-metrics');
    await page.check('#embed-metrics');
    const text = await page.inputValue('#embed-snippet');
    assert(/^<iframe src="http:\/\/127\.0\.0\.1:\d+\/www\/#preset=e&amp;embed=controls,polemap,metrics" /.test(text), `snippet ${text}`);
    await page.close();
    // The snippet, as a course page would hold it (decode &amp; as the browser does).
    const host = await browser.newPage({ viewport: { width: 900, height: 1000 } });
    host.setDefaultTimeout(TIMEOUT);
    host.on('console', (m) => { if (m.type() === 'error') problems.push(`iframe console: ${m.text()}`); });
    // Listening before the content is set: the iframe navigates to the snippet's URL while it loads.
    const navigated = host.waitForEvent('framenavigated', { predicate: (f) => f !== host.mainFrame() && f.url().includes('embed=') });
    await host.setContent(`<!doctype html><h1>Lecture 7</h1>${text.replace('height="700"', 'height="900"')}`);
    const frame = await navigated;
    // The snippet's address has no test flag (www/testhooks.js): the embedded page is the shipped
    // one, without window.ddpp, so its first result is waited for in the table itself.
    await frame.waitForFunction(() => document.querySelectorAll('#metrics td[data-col="TLS+PF"]:not([data-metric^="stability"])').length === 10, null, { timeout: TIMEOUT });
    assert(await frame.evaluate(() => window.ddpp === undefined && window.ddppOwnData === undefined), 'the page without the test flag has test hooks');
    const vis = await frame.evaluate(() => Object.fromEntries(['card-poles', 'card-metrics', 'controls', 'card-noise', 'card-diagnostics', 'card-montecarlo'].map((id) => {
      const e = document.getElementById(id);
      return [id, Boolean(e && e.offsetParent !== null && e.getClientRects().length)];
    })));
    assert(vis['card-poles'] && vis['card-metrics'] && vis.controls, `chosen panels hidden: ${JSON.stringify(vis)}`);
    assert(!vis['card-noise'] && !vis['card-diagnostics'] && !vis['card-montecarlo'], `other panels shown: ${JSON.stringify(vis)}`);
    assert(!(await frame.isVisible('.tabs')), 'tabs shown in embed mode');
    const open = await frame.getAttribute('#embed-open', 'href');
    assert(open.includes('preset=e') && !open.includes('embed='), `open-in-full-lab link ${open}`);
    const [sw, iw] = await frame.evaluate(() => [document.documentElement.scrollWidth, window.innerWidth]);
    assert(sw <= iw, `horizontal scroll in the iframe: ${sw} > ${iw}`);
    const cells = await frame.$$eval('#metrics td[data-col="TLS+PF"]:not([data-metric^="stability"])', (c) => c.map((x) => x.textContent));
    assert(cells.length === 10 && cells.every((t) => Number.isFinite(Number(t))), 'metrics not shown in the iframe');
    await host.close();
  });

  await check('no console errors or page errors during the figure checks', async () => {
    assert(problems.length === 0, problems.join('; '));
  });
}
