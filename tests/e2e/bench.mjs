// Browser benchmarks of the ddpp page (not a test; prints figures): `node bench.mjs` in tests/e2e.
//   - load → first results: navigation start to the page's performance.mark('ddpp:first-results')
//   - full redraw of every table and plot from the current result (window.ddpp.redraw())
//   - one update while dragging the M slider: read controls, Lab.run on cached data, redraw
//   - one frame of dragging a desired pole: the new target identified on the cached record, redrawn
// Every figure of the paper is on the page at once (embed mode), so "full redraw" draws them all.
// Targets: redraw ≤ 16 ms, a pole-drag frame ≤ 33 ms, load → first results ≤ 1 s. Canvas rasterisation and compositing
// happen after the script and are not in these figures.

import { startServer, launchBrowser, waitForRender } from './lib.mjs';

const LOADS = Number(process.env.LOADS ?? 9);
const REDRAWS = Number(process.env.REDRAWS ?? 50);

/** Median of numbers. */
function median(xs) {
  const s = [...xs].sort((a, b) => a - b);
  const m = s.length >> 1;
  return s.length % 2 ? s[m] : (s[m - 1] + s[m]) / 2;
}

/** One line of figures: median, min and max in ms. */
function report(name, xs, target) {
  const verdict = target === undefined ? '' : median(xs) <= target ? `  (target ≤ ${target} ms: met)` : `  (target ≤ ${target} ms: NOT met)`;
  console.log(`${name.padEnd(66)} median ${median(xs).toFixed(2).padStart(8)} ms   min ${Math.min(...xs).toFixed(2).padStart(8)}   max ${Math.max(...xs).toFixed(2).padStart(8)}   n=${xs.length}${verdict}`);
}

/** Navigation start → first results, over fresh pages. */
async function loadTimes(browser, url, scale) {
  const times = [];
  for (let i = 0; i < LOADS; i++) {
    const context = await browser.newContext({ viewport: { width: 1400, height: 900 }, deviceScaleFactor: scale });
    const page = await context.newPage();
    await page.goto(url);
    await waitForRender(page, 0, 20000);
    times.push(await page.evaluate(() => performance.getEntriesByName('ddpp:first-results')[0].startTime));
    await context.close();
  }
  return times;
}

/** Every panel of the paper's figures on one page (embed mode shows them all, without tabs). */
const ALL_FIGURES = '#embed=polemap,metrics,diagnostics,model,poles,noise,excitation,response';

/** Redraw and update timings on one page. */
async function pageTimes(browser, url, scale) {
  const page = await browser.newPage({ viewport: { width: 1400, height: 900 }, deviceScaleFactor: scale });
  await page.goto(`${url}${ALL_FIGURES}`);
  await waitForRender(page, 0, 20000);
  return page.evaluate(async (n) => {
    const frame = () => new Promise((r) => requestAnimationFrame(r));
    const redraw = [];
    const redrawLayout = [];
    for (let i = 0; i < n; i++) {
      await frame();
      const t = performance.now();
      redraw.push(window.ddpp.redraw());
      void document.body.offsetHeight; // the style and layout the new tables need
      redrawLayout.push(performance.now() - t);
    }
    const update = [];
    const updateRun = [];
    const order = document.getElementById('pf-order');
    for (let i = 0; i < n; i++) {
      await frame();
      order.value = String(i % 2 ? 6 : 7);
      const t = performance.now();
      window.ddpp.update();
      void document.body.offsetHeight;
      update.push(performance.now() - t);
      updateRun.push(window.ddpp.lastRunMs);
    }
    const full = [];
    const fullRun = [];
    const seed = document.getElementById('seed-excitation');
    for (let i = 0; i < Math.min(n, 20); i++) {
      await frame();
      seed.value = String(100 + i);
      const t = performance.now();
      window.ddpp.update();
      void document.body.offsetHeight;
      full.push(performance.now() - t);
      fullRun.push(window.ddpp.lastRunMs);
    }
    // Dragging a desired pole: each frame writes the moved pole into the field (as the drag
    // does), identifies with the new target on the cached record and redraws.
    const drag = [];
    const dragRun = [];
    const poles = document.getElementById('poles-sub1');
    const base = poles.value.split(',').map((x) => Number(x));
    for (let i = 0; i < n; i++) {
      await frame();
      const moved = [...base];
      moved[1] = base[1] + 0.002 * (i % 10);
      poles.value = moved.join(', ');
      const t = performance.now();
      window.ddpp.update();
      void document.body.offsetHeight;
      drag.push(performance.now() - t);
      dragRun.push(window.ddpp.lastRunMs);
    }
    const canvases = [...document.querySelectorAll('canvas.plot')].filter((c) => c.clientWidth > 0).length;
    return { redraw, redrawLayout, update, updateRun, full, fullRun, drag, dragRun, canvases };
  }, REDRAWS);
}

const server = await startServer();
const browser = await launchBrowser();
try {
  console.log(`Chromium ${browser.version()}, page at ${server.url}, viewport 1400 × 900`);
  for (const scale of [1, 2]) {
    const loads = await loadTimes(browser, server.url, scale);
    const t = await pageTimes(browser, server.url, scale);
    report(`[dpr ${scale}] load → first results`, loads, 1000);
    report(`[dpr ${scale}] full redraw (4 tables, ${t.canvases} canvases)`, t.redraw, 16);
    report(`[dpr ${scale}] full redraw + forced style/layout`, t.redrawLayout, 16);
    report(`[dpr ${scale}] M changed: read + run (cached sim) + redraw + layout`, t.update, 16);
    report(`[dpr ${scale}]   of which the Lab call (runFast) alone`, t.updateRun);
    report(`[dpr ${scale}] seed changed: read + run (re-simulate) + redraw + layout`, t.full, 16);
    report(`[dpr ${scale}]   of which the Lab call (runFast) alone`, t.fullRun);
    report(`[dpr ${scale}] pole dragged: read + identify (new target) + redraw + layout`, t.drag, 33);
    report(`[dpr ${scale}]   of which the Lab call (runFast) alone`, t.dragRun);
  }
} finally {
  await browser.close();
  server.stop();
}
