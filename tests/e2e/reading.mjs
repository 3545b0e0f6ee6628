// Lecture-grade reading (issue 15, item 5): projector mode at 1280×720, 150 % zoom at 1280 px,
// the phone (quick bar, touch targets, touch-action, a table that says it scrolls), print, and
// the glossary. Part of e2e.mjs (same server and count); alone: node run-reading.mjs.

import { check, assert, openPage, setValue, settle, until, renderCount, waitForRender, columnTexts } from './lib.mjs';

/** The glossary's terms the issue names, as the page prints them. */
const TERMS = ['δλ(Ad)', 'ΔA', 'ΔB', 'δλ(A)', 'ΔG', 'T', '[X0P2; U0]', 'eq. (46) ratio', 'canonical target', 'nominal target', 'M', 'N', 'σ'];

/** The results tabs, by their tab button id. */
const TABS = ['tab-overview', 'tab-signals', 'tab-model', 'tab-studies', 'tab-plant', 'tab-owndata'];

/** Bounding box {left, top, right, bottom} of `selector` in CSS px of the viewport. */
function box(page, selector) {
  return page.$eval(selector, (e) => {
    const r = e.getBoundingClientRect();
    return { left: r.left, top: r.top, right: r.right, bottom: r.bottom, width: r.width, height: r.height };
  });
}

/** Clicks the projector toggle and waits until the mode is `on` and the figures have redrawn. */
async function toggleProjector(page, on) {
  await page.click('#projector');
  await until(page, (want) => document.documentElement.classList.contains('projector') === want, on);
  await settle(page);
  await settle(page);
}

/** Selects tab `id` and waits until its panel is shown. */
async function showTab(page, id) {
  await page.click(`#${id}`);
  await until(page, (t) => !document.getElementById(document.getElementById(t).getAttribute('aria-controls')).hidden, id);
  await settle(page);
}

/** Smallest computed font size (px) over the elements matching `selector` that render text, with the first offender. */
function smallestFont(page, selector) {
  return page.$$eval(selector, (els) => {
    let min = Infinity;
    let which = '';
    for (const e of els) {
      if (e.getClientRects().length === 0 || e.textContent.trim() === '') continue;
      const cs = getComputedStyle(e);
      if (cs.clip === 'rect(0px, 0px, 0px, 0px)' || e.closest('.sr-only')) continue;
      const size = parseFloat(cs.fontSize);
      if (size < min) {
        min = size;
        which = `${e.tagName.toLowerCase()}${e.id ? `#${e.id}` : ''} "${e.textContent.trim().slice(0, 30)}"`;
      }
    }
    return { min, which };
  });
}

/** Every check of this file. */
export async function runReading(browser, url) {
  const problems = [];

  await check('projector mode at 1280×720: Table 2 and labels ≥ 18 px; controls, Fig. 5 and Table 2 inside the viewport; kept across a reload, not in the URL', async () => {
    const page = await openPage(browser, url, problems, { width: 1280, height: 720 });
    try {
      assert((await page.getAttribute('#projector', 'aria-pressed')) === 'false', 'projector pressed before a click');
      const before = await smallestFont(page, '#metrics th, #metrics td, #metrics td *, #metrics th *');
      assert(before.min < 18, `Table 2 is already ${before.min} px without projector mode (the check below could not fail)`);
      const hash = await page.evaluate(() => location.hash);
      await toggleProjector(page, true);
      assert((await page.getAttribute('#projector', 'aria-pressed')) === 'true', 'projector button not pressed');
      const table = await smallestFont(page, '#metrics th, #metrics td, #metrics td *, #metrics th *');
      assert(table.min >= 18, `Table 2 text at ${table.min} px: ${table.which}`);
      const labels = await smallestFont(page, '#controls label, #controls legend, #card-poles label, #presets-label');
      assert(labels.min >= 18, `a label at ${labels.min} px: ${labels.which}`);
      const vw = 1280;
      const vh = 720;
      for (const sel of ['#controls', '#card-poles', '#fig-pole-sub1', '#fig-pole-sub2', '#metrics']) {
        const b = await box(page, sel);
        assert(b.width > 0 && b.left >= 0 && b.top >= 0 && b.right <= vw && b.bottom <= vh, `${sel} at ${JSON.stringify(b)} is not inside 1280×720`);
      }
      // The table shows all its columns: its box does not scroll.
      const [sw, cw] = await page.$eval('#card-metrics .scroll', (s) => [s.scrollWidth, s.clientWidth]);
      assert(sw <= cw + 1, `Table 2 scrolls sideways (${sw} > ${cw})`);
      assert((await page.evaluate(() => location.hash)) === hash, 'projector mode changed the URL');
      await page.reload();
      await waitForRender(page, 0);
      assert(await page.evaluate(() => document.documentElement.classList.contains('projector')), 'projector mode not kept across a reload');
      assert((await page.getAttribute('#projector', 'aria-pressed')) === 'true', 'projector button not pressed after a reload');
      await toggleProjector(page, false);
      assert((await smallestFont(page, '#metrics td')).min < 18, 'turning projector mode off did not restore the type size');
    } finally {
      await page.close();
    }
  });

  await check('projector mode draws the figures larger: the time plots\' margins grow with their text (module scale × 1.5)', async () => {
    const page = await openPage(browser, url, problems, { width: 1280, height: 720 });
    try {
      await showTab(page, 'tab-signals');
      const plain = await page.evaluate(() => window.ddpp.figure('fig-noise-0'));
      const cssPlain = plain.layout.plot.left / plain.dpr;
      await toggleProjector(page, true);
      await until(page, (left) => { const f = window.ddpp.figure('fig-noise-0'); return f && f.layout.plot.left / f.dpr > left; }, cssPlain);
      const big = await page.evaluate(() => window.ddpp.figure('fig-noise-0'));
      const cssBig = big.layout.plot.left / big.dpr;
      assert(cssBig >= 1.3 * cssPlain, `plot margin ${cssBig} CSS px in projector mode, ${cssPlain} without`);
      await toggleProjector(page, false);
    } finally {
      await page.close();
    }
  });

  await check('1280 px at 150 % zoom (853 CSS px, ratio 1.5): the controls stay beside the results, not stacked', async () => {
    const page = await openPage(browser, url, problems, { width: 853, height: 480, scale: 1.5 });
    try {
      const c = await box(page, '#controls');
      const r = await box(page, '#results');
      assert(c.right <= r.left && c.top < r.bottom && r.top < c.bottom, `controls ${JSON.stringify(c)}, results ${JSON.stringify(r)}`);
      const [sw, iw] = await page.evaluate(() => [document.documentElement.scrollWidth, window.innerWidth]);
      assert(sw <= iw, `scrollWidth ${sw} > innerWidth ${iw}`);
    } finally {
      await page.close();
    }
  });

  await check('phone 390×844: the quick bar (preset, M, noise) is above the results, sticks while scrolling, and drives the real controls', async () => {
    const page = await openPage(browser, url, problems, { width: 390, height: 844 });
    try {
      assert(await page.isVisible('#quickbar'), 'quick bar not shown at 390 px');
      const bar = await box(page, '#quickbar');
      const map = await box(page, '#fig-pole-sub1');
      assert(bar.bottom <= map.top, 'quick bar not above the pole map');
      assert((await page.inputValue('#quick-order')) === (await page.inputValue('#pf-order')), 'bar M differs from the control');
      assert((await page.inputValue('#quick-noise')) === (await page.inputValue('#noise-scale')), 'bar noise differs from the control');
      // Typing M in the bar changes the control and the results.
      const before = await columnTexts(page, 'TLS+PF');
      let n = await renderCount(page);
      await page.fill('#quick-order', '9');
      await waitForRender(page, n);
      assert((await page.inputValue('#pf-order')) === '9', `#pf-order is ${await page.inputValue('#pf-order')} after M = 9 in the bar`);
      assert((await page.textContent('#metrics th[data-col="TLS+PF"]')).includes('M = 9'), 'Table 2 does not show M = 9');
      const after = await columnTexts(page, 'TLS+PF');
      assert(Object.keys(after).some((k) => after[k] !== before[k]), 'metrics did not change');
      assert((await page.inputValue('#quick-preset')) === '', 'bar still shows a preset after an edit');
      // A preset from the bar presses the real button; the bar follows the controls it sets.
      n = await renderCount(page);
      await page.selectOption('#quick-preset', 'b');
      await waitForRender(page, n);
      assert((await page.getAttribute('#presets button[data-preset="b"]', 'aria-pressed')) === 'true', 'preset (b) not pressed');
      await until(page, () => document.getElementById('quick-order').value === document.getElementById('pf-order').value && document.getElementById('quick-preset').value === 'b');
      // The noise factor from the bar.
      n = await renderCount(page);
      await page.fill('#quick-noise', '3');
      await waitForRender(page, n);
      assert((await page.inputValue('#noise-scale')) === '3', 'noise factor not set from the bar');
      // A bad M from the bar: the error shows in the bar, the control is marked, the results stay.
      await page.focus('#quick-order');
      await settle(page);
      const metrics = await page.$eval('#metrics', (t) => t.textContent);
      n = await renderCount(page);
      await page.fill('#quick-order', '0');
      await until(page, () => document.getElementById('quick-error').textContent.trim().length > 0);
      const barError = await page.textContent('#quick-error');
      assert(/prefilter order/i.test(barError) && !/\bsolver\./.test(barError), `bar error is "${barError}" (the control's label, not its path, expected)`);
      assert((await page.getAttribute('#quick-order', 'aria-invalid')) === 'true', 'bar M not marked invalid');
      assert((await page.getAttribute('#pf-order', 'aria-invalid')) === 'true', 'control M not marked invalid');
      assert((await renderCount(page)) === n && (await page.$eval('#metrics', (t) => t.textContent)) === metrics, 'a bad M changed the results');
      await page.fill('#quick-order', '6');
      await until(page, () => document.getElementById('quick-error').textContent === '');
      // Sticky: scrolled down to the metrics, the bar is still at the top of the viewport.
      await page.$eval('#card-metrics', (e) => e.scrollIntoView());
      await settle(page);
      const stuck = await box(page, '#quickbar');
      assert(Math.abs(stuck.top) <= 1, `quick bar at top ${stuck.top} after scrolling`);
    } finally {
      await page.close();
    }
    const wide = await openPage(browser, url, problems, { width: 1400, height: 900 });
    assert(!(await wide.isVisible('#quickbar')), 'quick bar shown at 1400 px');
    await wide.close();
  });

  await check('phone 390×844: pole maps set touch-action none; every button, select, input and tab on every tab is at least 44 px', async () => {
    const page = await openPage(browser, url, problems, { width: 390, height: 844 });
    try {
      for (const id of ['fig-pole-sub1', 'fig-pole-sub2']) {
        assert((await page.$eval(`#${id}`, (c) => getComputedStyle(c).touchAction)) === 'none', `#${id} touch-action is not none`);
      }
      const small = [];
      for (const tab of TABS) {
        await showTab(page, tab);
        small.push(...await page.evaluate(() => {
          const out = [];
          const seen = (e) => e.getClientRects().length > 0 && getComputedStyle(e).visibility !== 'hidden' && !e.closest('details:not([open]) > :not(summary)');
          for (const e of document.querySelectorAll('button, select, input, [role="tab"], summary, .own-file-label')) {
            if (!seen(e)) continue;
            const r = e.getBoundingClientRect();
            // A visually hidden file input (its label is the target) and the checkbox (its label is) are measured through their label.
            if (e.type === 'file' && r.width <= 2) continue;
            let target = r;
            if (e.type === 'checkbox' || e.type === 'radio') {
              const label = document.querySelector(`label[for="${e.id}"]`);
              if (!label) { out.push(`${e.id}: checkbox without a label`); continue; }
              const l = label.getBoundingClientRect();
              target = { width: r.width + l.width, height: Math.max(r.height, l.height) };
            }
            if (target.height < 43.5 || target.width < 43.5) out.push(`${e.id || e.tagName.toLowerCase()}[${(e.textContent || e.getAttribute('aria-label') || '').trim().slice(0, 20)}] ${Math.round(target.width)}×${Math.round(target.height)}`);
          }
          return out;
        }));
      }
      assert(small.length === 0, `smaller than 44 px: ${[...new Set(small)].slice(0, 12).join(', ')}`);
    } finally {
      await page.close();
    }
  });

  await check('phone 390 px: the metrics table says that it scrolls (a hint, a focusable named region); at 1400 px it fits and says nothing', async () => {
    const page = await openPage(browser, url, problems, { width: 390, height: 844 });
    try {
      const s = await page.$eval('#card-metrics .scroll', (e) => ({ sw: e.scrollWidth, cw: e.clientWidth, tab: e.tabIndex, role: e.getAttribute('role'), label: e.getAttribute('aria-label'), bg: getComputedStyle(e).backgroundImage, hint: e.nextElementSibling?.classList.contains('scroll-hint') && e.nextElementSibling.getClientRects().length > 0 }));
      assert(s.sw > s.cw, `the table fits at 390 px (${s.sw} ≤ ${s.cw}): nothing to show`);
      assert(s.hint, 'no visible scroll hint under the table');
      assert(s.tab === 0 && s.role === 'region' && /Table 2/.test(s.label ?? ''), `region: tabindex ${s.tab}, role ${s.role}, label "${s.label}"`);
      assert(/gradient/.test(s.bg), 'no edge shadows on the scrolling table');
    } finally {
      await page.close();
    }
    const wide = await openPage(browser, url, problems, { width: 1400, height: 900 });
    try {
      const s = await wide.$eval('#card-metrics .scroll', (e) => ({ sw: e.scrollWidth, cw: e.clientWidth, tab: e.getAttribute('tabindex'), hint: !!e.nextElementSibling?.classList.contains('scroll-hint') && e.nextElementSibling.getClientRects().length > 0 }));
      assert(s.sw <= s.cw + 1, 'Table 2 scrolls at 1400 px');
      assert(s.tab === null && !s.hint, `at 1400 px the fitting table has tabindex ${s.tab} and hint ${s.hint}`);
    } finally {
      await wide.close();
    }
  });

  await check('print: the controls, tabs and buttons are hidden; Table 2 and the figures are shown', async () => {
    const page = await openPage(browser, url, problems, { width: 1400, height: 900 });
    try {
      await page.emulateMedia({ media: 'print' });
      await settle(page);
      for (const sel of ['#controls', '.tabs', '#presets', '#projector', '#card-metrics .actions']) {
        assert(!(await page.isVisible(sel)), `${sel} is visible in print`);
      }
      assert(await page.isVisible('#metrics'), 'Table 2 not visible in print');
      const table = await box(page, '#metrics');
      assert(table.width > 300, `Table 2 is ${table.width} px wide in print`);
      for (const id of ['fig-pole-sub1', 'fig-pole-sub2']) {
        const b = await box(page, `#${id}`);
        assert(b.width > 150 && b.height > 150, `#${id} is ${b.width}×${b.height} in print`);
      }
      await page.emulateMedia({ media: 'screen' });
      assert(await page.isVisible('#controls'), 'controls not back on screen');
    } finally {
      await page.close();
    }
  });

  await check('glossary: every term (δλ, ΔA, ΔB, ΔG, T, [X0P2; U0], eq. (46) ratio, canonical/nominal target, M, N, σ) has a definition with its unit', async () => {
    const page = await openPage(browser, url, problems, { width: 1400, height: 900 });
    try {
      const list = await page.$$eval('#glossary-list dt', (dts) => dts.map((dt) => ({ term: dt.textContent, dd: dt.nextElementSibling?.textContent ?? '' })));
      for (const t of TERMS) {
        const entry = list.find((e) => e.term === t);
        assert(entry, `no glossary entry for ${t}`);
        assert(/Unit: \S/.test(entry.dd) && entry.dd.length > 40, `${t}: "${entry.dd}"`);
      }
      assert(await page.$eval('#glossary', (d) => d.tagName === 'DETAILS'), 'the glossary is not a <details>');
      // Each metric row's header carries its definition (the glossary's text) on hover.
      const rows = await page.$$eval('#metrics tbody tr:not(.group) th[scope="row"]', (ths) => ths.map((th) => ({ text: th.textContent, title: th.title })));
      assert(rows.length === 12, `${rows.length} metric row headers`);
      const dds = Object.fromEntries(list.map((e) => [e.term, e.dd]));
      for (const r of rows) {
        assert(/Unit: \S/.test(r.title), `row ${r.text} has no definition with a unit ("${r.title}")`);
        const term = r.text.startsWith('closed loop') ? 'ρ (closed loop)' : r.text.replace(/[12](\)?)$/, '$1');
        assert(dds[term] && r.title.includes(dds[term].split('. Unit:')[0]), `row ${r.text}: title "${r.title.slice(0, 60)}…" is not the glossary's ${term}`);
      }
      // Symbols on the controls and in the diagnostics.
      for (const sel of ['label[for="pf-order"]', 'label[for="window-length"]', 'label[for="sigma-0"]', '#target-kind option[value="canonical"]', '#target-kind option[value="nominal"]']) {
        assert(/Unit: \S/.test((await page.getAttribute(sel, 'title')) ?? ''), `${sel} has no definition`);
      }
      await showTab(page, 'tab-model');
      const diag = await page.$$eval('#diagnostics th[scope="row"]', (ths) => Object.fromEntries(ths.map((th) => [th.textContent, th.title])));
      for (const [row, term] of [['cond(T)', 'T'], ['rank [X0P2; U0] (n + m needed)', '[X0P2; U0]'], ['eq. (46): RMS(VΦ) / RMS(V)', 'eq. (46) ratio']]) {
        assert((diag[row] ?? '').startsWith(`${term}:`), `diagnostics row "${row}" title is "${diag[row]}"`);
      }
    } finally {
      await page.close();
    }
  });

  await check('no console errors or page errors during the reading checks', async () => {
    assert(problems.length === 0, problems.join('; '));
  });
}
