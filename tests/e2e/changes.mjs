// What changed and what is wrong, said at the right place (issue 15, item 5): ghosts of the
// poles before an edit on Fig. 5 and the changed Table 2 cells marked; a header that does not
// jump on the first edit; the pole markers larger in projector mode; errors in the controls'
// on-screen words at the control just edited; stale results dimmed while a setting is refused
// (and a study's while it is of an earlier setting);
// the reading under Table 2 following its numbers. Part of e2e.mjs (same server and count);
// alone: node run-changes.mjs (in tests/e2e).

import { check, assert, openPage, until, renderCount, waitForRender, settle } from './lib.mjs';

/** A configuration path as the module names fields ("experiment.noiseScale", "desiredPoles.sub1"). */
const DOTTED = /\b[a-z][A-Za-z0-9]*\.[a-z][A-Za-z0-9]*/;

/** Top of the results in the document and height of the header (CSS px; the page may have scrolled to the edited control). */
function headerBox(page) {
  return page.evaluate(() => ({ results: document.getElementById('results').getBoundingClientRect().top + scrollY, header: document.querySelector('header.top').getBoundingClientRect().height }));
}

/** Types `value` into control `selector` as a user would (scrolled into view, its collapsed section opened), then waits two frames. */
async function type(page, selector, value) {
  await page.$eval(selector, (e) => e.closest('details:not([open])')?.setAttribute('open', ''));
  await page.fill(selector, value);
  await settle(page);
  await settle(page);
}

/** Types a valid `value` and waits for the page to render its result. */
async function typeAndRender(page, selector, value) {
  const n = await renderCount(page);
  await type(page, selector, value);
  await waitForRender(page, n);
}

/** Every Table 2 cell's text, keyed `col|metric`. */
function cellTexts(page) {
  return page.$$eval('#metrics td[data-col][data-metric]', (cells) => Object.fromEntries(cells.map((c) => [`${c.dataset.col}|${c.dataset.metric}`, c.textContent])));
}

/** The solve column with the smallest δλ(Ad) of subsystem `sub` (1, 2) as the table shows it: {label, text}. */
function bestInTable(page, sub) {
  return page.$$eval(`#metrics td[data-metric="dlAd${sub}"]`, (cells) => {
    const solves = cells.filter((c) => !['initial', 'paper'].includes(c.dataset.col) && Number.isFinite(Number(c.textContent)));
    solves.sort((a, b) => Number(a.textContent) - Number(b.textContent));
    return solves.length ? { label: solves[0].dataset.col, text: solves[0].textContent } : null;
  });
}

/** The reading's paragraphs under Table 2. */
function reading(page) {
  return page.$$eval('#metrics-reading p', (ps) => ps.map((p) => p.textContent));
}

/** Whether the error line `id` shows text, lies inside the viewport and inside the visible part of the controls' rail. */
function errorInView(page, id) {
  return page.$eval(`#${id}`, (e) => {
    const r = e.getBoundingClientRect();
    const rail = document.getElementById('controls').getBoundingClientRect();
    const inside = (b) => r.top >= b.top - 1 && r.bottom <= b.bottom + 1;
    return { text: e.textContent, height: r.height, inView: r.height > 0 && inside({ top: 0, bottom: innerHeight }) && inside(rail) };
  });
}

/** The on-screen label of control `id`. */
function label(page, id) {
  return page.$eval(`label[for="${id}"]:not(.sr-only)`, (l) => l.textContent.trim());
}

/** Every check of this file. */
export async function runChanges(browser, url) {
  const problems = [];

  await check('what changed: no ghosts or marks after load; after an edit (seed, then preset) the previous poles are ghosts on Fig. 5 and every changed Table 2 cell, and only those, is marked with its old value; the header does not move', async () => {
    const page = await openPage(browser, url, problems, { width: 1400, height: 900 });
    try {
      for (const id of ['fig-pole-sub1', 'fig-pole-sub2']) {
        const f = await page.evaluate((c) => window.ddpp.figure(c), id);
        assert(f.layout.ghosts === 0, `${id} draws ${f.layout.ghosts} ghosts after load`);
      }
      assert((await page.$$('#metrics td.changed')).length === 0, 'cells marked changed after load');
      const before = await cellTexts(page);
      const top0 = await headerBox(page);
      await typeAndRender(page, '#seed-noise', '2');
      const top1 = await headerBox(page);
      assert(Math.abs(top1.results - top0.results) < 2 && Math.abs(top1.header - top0.header) < 2, `the header moved on the first edit: ${JSON.stringify(top0)} → ${JSON.stringify(top1)}`);
      const result = await page.evaluate(() => window.ddpp.result);
      for (const [s, id] of [[0, 'fig-pole-sub1'], [1, 'fig-pole-sub2']]) {
        const f = await page.evaluate((c) => window.ddpp.figure(c), id);
        const n = result.subsystems[s].desiredPoles.length;
        assert(f.layout.ghosts === n, `${id}: ${f.layout.ghosts} ghosts after the edit, ${n} poles before it`);
      }
      const after = await cellTexts(page);
      const marks = await page.$$eval('#metrics td[data-col][data-metric]', (cells) => Object.fromEntries(cells.map((c) => [`${c.dataset.col}|${c.dataset.metric}`, { changed: c.classList.contains('changed'), title: c.title, mark: getComputedStyle(c, '::after').content }])));
      let changed = 0;
      for (const [k, text] of Object.entries(after)) {
        const differs = k in before && before[k] !== text;
        assert(marks[k].changed === differs, `${k}: ${before[k]} → ${text}, marked ${marks[k].changed}`);
        if (!differs) continue;
        changed += 1;
        assert(marks[k].title.includes(`changed from ${before[k]}`), `${k}: title "${marks[k].title}" does not give the old value ${before[k]}`);
        assert(marks[k].mark.includes('•'), `${k}: no visible mark (::after content ${marks[k].mark})`);
      }
      assert(changed > 0 && before['initial|dlAd1'] === after['initial|dlAd1'], `a new noise seed changed ${changed} cells (the initial gain's should stay)`);
      // A preset is an edit too.
      const n = await renderCount(page);
      await page.click('#presets button[data-preset="c"]');
      await waitForRender(page, n);
      const f = await page.evaluate(() => window.ddpp.figure('fig-pole-sub1'));
      assert(f.layout.ghosts > 0, 'no ghosts after a preset change');
      assert((await page.$$('#metrics td.changed')).length > 0, 'no cell marked after a preset change');
    } finally {
      await page.close();
    }
  });

  await check('projector mode at 1280×720 draws the pole markers larger (the figure reports its dot size)', async () => {
    const page = await openPage(browser, url, problems, { width: 1280, height: 720 });
    try {
      const plain = await page.evaluate(() => { const f = window.ddpp.figure('fig-pole-sub1'); return f.layout.markerPx / f.dpr; });
      assert(plain > 0, `marker size ${plain}`);
      await page.click('#projector');
      await until(page, (p) => { const f = window.ddpp.figure('fig-pole-sub1'); return document.documentElement.classList.contains('projector') && f.layout.markerPx / f.dpr > p; }, plain);
      const big = await page.evaluate(() => { const f = window.ddpp.figure('fig-pole-sub1'); return f.layout.markerPx / f.dpr; });
      assert(big >= 1.4 * plain, `markers ${big} CSS px in projector mode, ${plain} without`);
      await page.click('#projector');
      await until(page, () => !document.documentElement.classList.contains('projector'));
    } finally {
      await page.close();
    }
  });

  await check('errors at the edited control, in its on-screen words: N = 3 (< M) at N, in view; a desired pole and the noise factor by their labels; no dotted path; stale results dimmed with a note, undimmed by a valid setting', async () => {
    const page = await openPage(browser, url, problems, { width: 1400, height: 900 });
    try {
      const good = await page.evaluate(() => JSON.stringify(window.ddpp.config));
      const metrics = await cellTexts(page);
      assert(!(await page.$eval('#results', (r) => r.classList.contains('stale'))), 'results dimmed after load');
      const where = () => page.evaluate(() => { const r = document.getElementById('panel-overview').getBoundingClientRect(); return { top: r.top + scrollY, height: r.height, results: document.getElementById('results').getBoundingClientRect().height }; });
      const place0 = await where();
      const renders = await renderCount(page);
      await type(page, '#window-length', '3');
      const n = await errorInView(page, 'window-length-error');
      assert(n.text !== '', 'no error at Length N');
      assert(n.inView, 'the error at Length N is not in view');
      const nLabel = await label(page, 'window-length');
      const mLabel = await label(page, 'pf-order');
      assert(n.text.includes(nLabel) && n.text.includes(mLabel), `"${n.text}" names neither "${nLabel}" nor "${mLabel}"`);
      assert(!DOTTED.test(n.text), `"${n.text}" names an internal path`);
      assert((await page.$eval('#pf-order-error', (e) => e.textContent)) === '', 'the N error is (also) shown at M');
      assert((await page.getAttribute('#window-length', 'aria-invalid')) === 'true', 'Length N not marked invalid');
      const status = await page.$eval('#status', (e) => e.textContent);
      assert(!DOTTED.test(status), `status "${status}" names an internal path`);
      // The last good result stays, dimmed, with the note.
      assert((await page.evaluate(() => JSON.stringify(window.ddpp.config))) === good, 'the result on screen changed');
      const kept = await cellTexts(page);
      const keys = [...new Set([...Object.keys(kept), ...Object.keys(metrics)])];
      const moved = keys.filter((k) => kept[k] !== metrics[k]);
      assert(moved.length === 0, `Table 2 changed: ${moved.map((k) => `${k} ${metrics[k]} → ${kept[k]}`).join(', ')}`);
      const stale = await page.evaluate(() => ({
        cls: document.getElementById('results').classList.contains('stale'),
        note: document.getElementById('stale-note').getClientRects().length > 0 ? document.getElementById('stale-note').textContent : '',
        opacity: Number(getComputedStyle(document.getElementById('panel-overview')).opacity),
      }));
      assert(stale.cls && stale.note.includes('last valid result') && stale.opacity < 1, `not dimmed while refused: ${JSON.stringify(stale)}`);
      const note = await page.$eval('#stale-note', (e) => { const r = e.getBoundingClientRect(); return { top: r.top, bottom: r.bottom, left: r.left, right: r.right }; });
      assert(note.top >= 0 && note.bottom <= 900 && note.left >= 0 && note.right <= 1400, `the note is outside the viewport: ${JSON.stringify(note)}`);
      const place1 = await where();
      assert(JSON.stringify(place1) === JSON.stringify(place0), `the results moved when the note showed: ${JSON.stringify(place0)} → ${JSON.stringify(place1)}`);
      assert((await renderCount(page)) === renders, 'a refused N re-rendered the results');
      await typeAndRender(page, '#window-length', '400');
      const fresh = await page.evaluate(() => ({
        cls: document.getElementById('results').classList.contains('stale'),
        note: document.getElementById('stale-note').getClientRects().length,
        opacity: Number(getComputedStyle(document.getElementById('panel-overview')).opacity),
      }));
      assert(!fresh.cls && fresh.note === 0 && fresh.opacity === 1, `still dimmed after a valid setting: ${JSON.stringify(fresh)}`);
      assert((await page.$eval('#window-length-error', (e) => e.textContent)) === '', 'the N error stays after a valid N');

      for (const [id, bad, ok] of [['poles-sub1', '0.9, 0.8, 0.7, 1.5', null], ['noise-scale', '-1', '1']]) {
        const restore = ok ?? (await page.$eval(`#${id}`, (e) => e.value));
        await type(page, `#${id}`, bad);
        const e = await errorInView(page, `${id}-error`);
        const name = await label(page, id);
        assert(e.text.includes(name), `${id}: "${e.text}" does not name "${name}"`);
        assert(!DOTTED.test(e.text), `${id}: "${e.text}" names an internal path`);
        assert(e.inView, `${id}: the error is not in view`);
        assert(await page.$eval('#results', (r) => r.classList.contains('stale')), `${id}: results not dimmed`);
        await typeAndRender(page, `#${id}`, restore);
      }
    } finally {
      await page.close();
    }
  });

  await check('a Monte Carlo of an earlier setting is dimmed (figures and table) until the setting on screen is that of the study again', async () => {
    const page = await openPage(browser, url, problems, { width: 1400, height: 900 });
    try {
      const dimmed = () => page.$$eval('#card-montecarlo .plots, #card-montecarlo .scroll', (els) => els.map((e) => ({ stale: e.classList.contains('stale'), opacity: Number(getComputedStyle(e).opacity) })));
      await page.click('#tab-studies');
      await page.fill('#mc-seeds', '6');
      await page.click('#mc-run');
      await until(page, () => !document.querySelector('#mc-run').disabled && window.ddpp.studies.studies.montecarlo.outcome?.status === 'done');
      const fresh = await dimmed();
      assert(fresh.length >= 3 && fresh.every((d) => !d.stale && d.opacity === 1), `a fresh Monte Carlo is dimmed: ${JSON.stringify(fresh)}`);
      const seed = await page.$eval('#seed-noise', (e) => e.value);
      await typeAndRender(page, '#seed-noise', String(Number(seed) + 1));
      const earlier = await dimmed();
      assert(earlier.every((d) => d.stale && d.opacity < 1), `the Monte Carlo of an earlier setting is not dimmed: ${JSON.stringify(earlier)}`);
      await typeAndRender(page, '#seed-noise', seed);
      const again = await dimmed();
      assert(again.every((d) => !d.stale && d.opacity === 1), `still dimmed back at the study's setting: ${JSON.stringify(again)}`);
    } finally {
      await page.close();
    }
  });

  await check('the reading under Table 2 follows the cells: the smallest δλ(Ad) per subsystem and its value, the 2-step baseline, the prefilter off and M = 1', async () => {
    const page = await openPage(browser, url, problems, { width: 1400, height: 900 });
    try {
      const follows = async () => {
        const text = await reading(page);
        const best = [];
        for (const sub of [1, 2]) {
          const b = await bestInTable(page, sub);
          const line = text.find((t) => t.startsWith(`Subsystem ${sub}:`)) ?? '';
          assert(b && line.includes(`${b.label} has the smallest δλ(Ad${sub}), ${b.text}`), `subsystem ${sub}: the table's smallest is ${JSON.stringify(b)}, the reading says "${line}"`);
          best.push(b.label);
        }
        return { best, text };
      };
      const first = await follows();
      assert(first.text.some((t) => t.includes('2-step') && t.includes('conventional baseline, not in the paper')), `no 2-step sentence: ${first.text}`);
      await typeAndRender(page, '#seed-noise', '2');
      const second = await follows();
      assert(second.best.join() !== first.best.join(), `the test's seeds give the same best estimators (${first.best}): it could not see a fixed text`);
      assert(!second.text.some((t) => t.includes('prefilter is off') || t.startsWith('M = 1')), 'a prefilter sentence with the prefilter on and M > 1');
      await typeAndRender(page, '#pf-order', '1');
      await follows();
      assert((await reading(page)).some((t) => t.startsWith('M = 1:')), 'no M = 1 sentence');
      const n = await renderCount(page);
      await page.click('#pf-enabled');
      await waitForRender(page, n);
      await follows();
      assert((await reading(page)).some((t) => t.includes('prefilter is off')), 'no sentence for the prefilter off');
      const markup = await page.$eval('#metrics-reading', (e) => [...e.querySelectorAll('*')].every((c) => c.tagName === 'P' && c.children.length === 0));
      assert(markup, 'the reading holds elements other than plain paragraphs');
    } finally {
      await page.close();
    }
  });

  await check('no console errors or page errors during the what-changed checks', async () => {
    assert(problems.length === 0, problems.join('; '));
  });
}
