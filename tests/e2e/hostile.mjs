// Hostile input in the browser: crafted links, hostile values typed into every control, the
// Content-Security-Policy, recovery from a trap of the WebAssembly module, and the
// accessibility fixes. Part of e2e.mjs (same server, browser and "N passed" count).

import fs from 'node:fs';
import path from 'node:path';
import { ROOT, TIMEOUT, check, assert, openPage, settle, setValue, renderCount, waitForRender, until } from './lib.mjs';

/** Payload that would set window.__pwned if any markup or handler from it ever ran. */
const XSS = '<img src=x onerror="window.__pwned=1">';

/** Links a stranger could share: prototype paths in several spellings, script in values, junk. */
const HOSTILE_LINKS = [
  ['the issue\'s prototype link', `target.explicit.__proto__.attrs=${encodeURIComponent(JSON.stringify({ onmouseover: 'window.__pwned=1', style: 'position:fixed;inset:0' }))}`],
  ['__proto__ at the top', '__proto__.attrs=%7B%22onclick%22%3A%22window.__pwned%3D1%22%7D'],
  ['percent-encoded __proto__', '%5F%5Fproto%5F%5F.attrs=1'],
  ['constructor.prototype', 'constructor.prototype.attrs=1'],
  ['bracket spelling', 'target[__proto__][attrs]=1'],
  ['__proto__ inside a JSON value', `target.explicit=${encodeURIComponent('{"__proto__":{"attrs":{"onmouseover":"window.__pwned=1"}}}')}`],
  ['markup in the pole list', `desiredPoles.sub1=${encodeURIComponent(JSON.stringify([XSS]))}`],
  ['script in a method name', `solver.method=${encodeURIComponent('<script>window.__pwned=1</script>')}`],
  ['script in a preset name', `preset=${encodeURIComponent('<svg onload="window.__pwned=1">')}`],
  ['a start at 2^64 − 1', 'experiment.window.start=18446744073709551615'],
  ['a broken escape', 'solver.method=%E0%A4%A'],
  ['a 1 MB hash', `experiment.noiseScale=${'9'.repeat(1 << 20)}`],
  ['an encoder of 1e308 counts', 'experiment.measurement.kind=rig&experiment.measurement.countsPerRevolution=1e308'],
  ['an encoder of 8 counts', 'experiment.measurement.kind=rig&experiment.measurement.countsPerRevolution=8'],
  ['markup as the saturation limit', `experiment.saturation.enabled=true&experiment.saturation.limit=${encodeURIComponent(XSS)}`],
  ['a saturation limit of -1 V', 'experiment.saturation.enabled=true&experiment.saturation.limit=-1'],
];

/** Values typed into every control. */
const HOSTILE_VALUES = ['4294967295', '18446744073709551615', '1e308', '-1', 'NaN', XSS];

/** The <script> elements of www/index.html: the page may hold no others. */
const PAGE_SCRIPTS = (fs.readFileSync(path.join(ROOT, 'www', 'index.html'), 'utf8').match(/<script\b/g) ?? []).length;

/** The state a hostile step must leave untouched: no script ran, no prototype changed, no trap. */
async function assertUnharmed(page, what) {
  const s = await page.evaluate(() => ({
    pwned: window.__pwned,
    protoNow: Object.getOwnPropertyNames(Object.prototype).sort().join(','),
    protoStart: window.__protoBaseline,
    attrs: ({}).attrs,
    handlers: [...document.querySelectorAll('*')].flatMap((e) => [...e.attributes].map((a) => a.name)).filter((n) => n.startsWith('on')),
    images: document.querySelectorAll('img, svg, iframe, object, embed').length,
    scripts: document.querySelectorAll('script').length,
    restarts: window.ddpp?.restarts,
  }));
  assert(s.pwned === undefined, `${what}: injected script ran`);
  assert(s.protoNow === s.protoStart && s.attrs === undefined, `${what}: Object.prototype changed (${s.protoNow})`);
  assert(s.handlers.length === 0, `${what}: event-handler attributes appeared: ${s.handlers.join(', ')}`);
  assert(s.images === 0 && s.scripts === PAGE_SCRIPTS, `${what}: ${s.images} injected elements, ${s.scripts} scripts (the page has ${PAGE_SCRIPTS})`);
  assert(s.restarts === 0, `${what}: the module trapped (${s.restarts} restarts)`);
}

/** The controls a user can type into, by id (visible in the default layout). */
const CONTROLS = [
  'poles-sub1', 'poles-sub2', 'method', 'pf-order', 'target-kind', 'sigma-0', 'sigma-1', 'sigma-2', 'sigma-3', 'sigma-4', 'sigma-5',
  'noise-scale', 'exc-kind', 'amp-0', 'amp-1', 'seed-excitation', 'seed-noise', 'window-start', 'window-length', 'samples',
  'gain-sub1', 'gain-sub2', 'inertia', 'feedback', 'meas-kind', 'sat-limit',
];
/** Controls shown only for a chirp, an explicit target and the rig measurement. */
const HIDDEN_CONTROLS = ['chirp-start', 'chirp-end', 'ad-sub1', 'bd-sub1', 'ad-sub2', 'bd-sub2', 'meas-counts'];

/** Types each hostile value into each control; a refused value must keep the result, and restoring the value must compute again. */
async function typeHostileValues(page, ids) {
  for (const id of ids) {
    const original = await page.inputValue(`#${id}`);
    const metrics = await page.$eval('#metrics', (t) => t.textContent);
    let last = metrics; // the last good result on screen
    for (const value of HOSTILE_VALUES) {
      const n = await renderCount(page);
      await setValue(page, `#${id}`, value);
      await settle(page);
      await settle(page);
      await assertUnharmed(page, `#${id} = ${value.slice(0, 24)}`);
      const rendered = (await renderCount(page)) > n;
      const status = await page.textContent('#status');
      const shown = await page.$eval('#metrics', (t) => t.textContent);
      if (rendered) {
        last = shown;
      } else {
        assert(/Not updated/.test(status), `#${id} = ${value}: neither computed nor refused (status "${status}")`);
        assert(shown === last, `#${id} = ${value}: the last good result was not kept`);
      }
    }
    const n = await renderCount(page);
    await setValue(page, `#${id}`, original);
    await waitForRender(page, n);
    assert((await page.$eval('#metrics', (t) => t.textContent)) === metrics, `#${id}: restoring "${original}" did not bring the result back`);
  }
}

/** All hostile-input checks on one browser. */
export async function runHostile(browser, url) {
  const problems = [];

  await check('hostile links: no script runs, Object.prototype stays clean, each bad link is refused with the defaults shown', async () => {
    const page = await openPage(browser, url, problems);
    const defaults = await page.$eval('#metrics', (t) => t.textContent);
    for (const [name, hash] of HOSTILE_LINKS) {
      // Once as a fresh page, once as a hashchange on an open page.
      const fresh = await openPage(browser, `${url}#${hash}`, problems);
      await fresh.mouse.move(400, 500);
      await fresh.mouse.move(700, 300);
      await assertUnharmed(fresh, name);
      const status = await fresh.textContent('#status');
      assert(/not valid/.test(status) && status.length < 600, `${name}: status "${status.slice(0, 200)}"`);
      assert((await fresh.$eval('#metrics', (t) => t.textContent)) === defaults, `${name}: the defaults are not shown`);
      await fresh.close();
      const n = await renderCount(page);
      await page.evaluate((h) => { location.hash = h; }, hash);
      await waitForRender(page, n);
      await page.mouse.move(500, 400);
      await assertUnharmed(page, `${name} (hashchange)`);
      assert(/not valid/.test(await page.textContent('#status')), `${name} (hashchange): not refused`);
    }
    await page.close();
  });

  await check('hostile values typed into every control: refused or computed, never a trap, the last good result kept, computing again once restored', async () => {
    const page = await openPage(browser, url, problems);
    // A first edit leaves the preset (its paper column would otherwise vanish at the first value).
    const n0 = await renderCount(page);
    await setValue(page, '#noise-scale', '1');
    await waitForRender(page, n0);
    // A count's message states no range it does not have: beyond what a number holds it is
    // "far too large"; within it, the module gives the setting's own range. The control is named
    // by its label, not by its path (experiment.samples).
    for (const [value, want] of [['18446744073709551615', 'Samples K is far too large'], ['200000', 'Samples K must be between 10 and 100000']]) {
      await setValue(page, '#samples', value);
      await settle(page);
      const text = `${await page.textContent('#samples-error')} ${await page.textContent('#status')}`;
      assert(text.includes(want), `#samples = ${value}: "${text.slice(0, 300)}"`);
    }
    const n1 = await renderCount(page);
    await setValue(page, '#samples', '460');
    await waitForRender(page, n1);
    // Typed by the keyboard, a number beyond what a double holds is text the browser cannot read
    // (it passes "" and says badInput): the message says which, the last result stays.
    const before = await page.$eval('#metrics', (t) => t.textContent);
    await page.fill('#noise-scale', '1e400');
    await page.press('#noise-scale', 'Tab');
    await until(page, () => document.getElementById('noise-scale').getAttribute('aria-invalid') === 'true');
    const huge = await page.textContent('#noise-scale-error');
    assert(huge.startsWith('Noise × is not a number the browser can read') && huge.includes('beyond ±1.8e308'), `#noise-scale = 1e400: "${huge}"`);
    assert((await page.$eval('#metrics', (t) => t.textContent)) === before, '#noise-scale = 1e400: the last good result was not kept');
    await setValue(page, '#noise-scale', '1');
    await until(page, () => document.getElementById('noise-scale').getAttribute('aria-invalid') !== 'true');
    await typeHostileValues(page, CONTROLS);
    for (const [id, value] of [['exc-kind', 'chirp'], ['target-kind', 'explicit'], ['meas-kind', 'rig']]) {
      const n = await renderCount(page);
      await setValue(page, `#${id}`, value);
      await waitForRender(page, n);
    }
    await typeHostileValues(page, HIDDEN_CONTROLS);
    await page.close();
  });

  await check('Content-Security-Policy: the page runs under it with no violation, and an injected inline script is blocked', async () => {
    const own = []; // the deliberate violation is logged as a console error
    const page = await openPage(browser, url, own);
    assert((await page.evaluate(() => window.__csp)).length === 0, `violations: ${await page.evaluate(() => window.__csp.join('; '))}`);
    const policy = await page.getAttribute('meta[http-equiv="Content-Security-Policy"]', 'content');
    for (const part of ["script-src 'self' 'wasm-unsafe-eval'", "object-src 'none'", "base-uri 'none'"]) assert(policy.includes(part), `policy lacks ${part}`);
    await page.evaluate(() => {
      const s = document.createElement('script');
      s.textContent = 'window.__inline = 1';
      document.body.append(s);
    });
    // The violation is reported by an event the browser queues: wait for it rather than for a while.
    await page.waitForFunction(() => window.__csp.some((v) => v.startsWith('script-src')), null, { timeout: TIMEOUT })
      .catch(async () => { throw new Error(`no violation reported: ${await page.evaluate(() => window.__csp)}`); });
    assert((await page.evaluate(() => window.__inline)) === undefined, 'an inline script ran');
    const unexpected = own.filter((p) => !/Content Security Policy/.test(p));
    assert(unexpected.length === 0, unexpected.join('; '));
    await page.close();
  });

  await check('a trap of the module: the page loads a fresh instance, restores the last good setting, says so, and computes again', async () => {
    const page = await openPage(browser, url, []);
    const before = await page.$eval('#metrics', (t) => t.textContent);
    const m = await page.inputValue('#pf-order');
    await page.evaluate(() => window.ddpp.trapOnNextRun());
    await setValue(page, '#pf-order', '9');
    await page.waitForFunction(() => window.ddpp.restarts === 1 && !window.ddpp.restarting, null, { timeout: TIMEOUT });
    await page.waitForFunction(() => /restarted/.test(document.getElementById('status').textContent), null, { timeout: TIMEOUT });
    assert((await page.inputValue('#pf-order')) === m, `M is ${await page.inputValue('#pf-order')}, not back at ${m}`);
    assert((await page.$eval('#metrics', (t) => t.textContent)) === before, 'the results do not match the restored controls');
    const status = await page.textContent('#status');
    assert(/crashed/.test(status) && /last setting that worked/.test(status), `status "${status}"`);
    const n = await renderCount(page);
    await setValue(page, '#pf-order', '7');
    await waitForRender(page, n);
    assert((await page.$eval('#metrics', (t) => t.textContent)) !== before, 'the fresh instance does not compute');
    assert((await page.evaluate(() => window.ddpp.restarts)) === 1, 'more than one restart');
    await page.close();
  });

  await check('accessibility: skip link first, error regions rendered while empty, status not re-announced on slider steps', async () => {
    const page = await openPage(browser, url, problems);
    await page.keyboard.press('Tab');
    assert((await page.evaluate(() => document.activeElement.className)) === 'skip-link', 'the first Tab stop is not the skip link');
    await page.keyboard.press('Enter');
    assert((await page.evaluate(() => document.activeElement.id)) === 'results', 'the skip link does not move focus to the results');
    const hidden = await page.$$eval('.error', (els) => els.filter((e) => getComputedStyle(e).display === 'none').map((e) => e.id));
    assert(hidden.length === 0, `display:none error regions: ${hidden.join(', ')}`);
    await page.evaluate(() => {
      window.__statusChanges = [];
      const s = document.getElementById('status');
      new MutationObserver(() => { window.__statusChanges.push(s.textContent); }).observe(s, { childList: true, characterData: true, subtree: true });
    });
    await page.focus('#pf-order-slider');
    for (let i = 0; i < 5; i++) {
      const n = await renderCount(page);
      await page.keyboard.press(i % 2 ? 'ArrowLeft' : 'ArrowRight');
      await waitForRender(page, n);
    }
    const changes = await page.evaluate(() => window.__statusChanges);
    assert(changes.length === 0, `the status line changed ${changes.length} times on 5 slider steps: ${changes.join(' | ')}`);
    assert((await page.textContent('#timing')).includes('ms'), 'timing line empty');
    await page.close();
  });

  await check('accessibility: text follows the reader\'s default font size (no px root)', async () => {
    const page = await browser.newPage();
    page.setDefaultTimeout(TIMEOUT);
    const cdp = await page.context().newCDPSession(page);
    await cdp.send('Page.enable');
    await cdp.send('Page.setFontSizes', { fontSizes: { standard: 24 } });
    await page.goto(url);
    await waitForRender(page, 0);
    const size = await page.evaluate(() => getComputedStyle(document.documentElement).fontSize);
    assert(size === '21px', `root font size ${size}, expected 87.5 % of 24 px`);
    await page.close();
  });

  await check('no console errors, page errors or CSP violations during the hostile checks', async () => {
    assert(problems.length === 0, problems.join('; '));
  });
}
