// Shared by e2e.mjs and bench.mjs: start scripts/serve.mjs on a free port and launch the
// system Chromium through playwright-core (which cannot download browsers here).

import { spawn } from 'node:child_process';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

export const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');

/**
 * Upper bound of every wait on an event or a condition, in ms. A wait ends as soon as what it
 * waits for happens; this only decides how long a machine loaded by other builds may take
 * before a check fails.
 */
export const TIMEOUT = 60000;

export const CHROMIUM_ARGS = [
  '--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
  '--disable-component-update', '--disable-sync', '--disable-dev-shm-usage',
];

/**
 * Starts scripts/serve.mjs with PORT=0 (any free port) and resolves to {url, stop}: `url` is the
 * page's address with the test flag (`?test-hooks`, see www/testhooks.js), which installs the
 * page's window.ddpp and window.ddppOwnData; `${url}#…` adds a setting.
 */
export function startServer(root = ROOT) {
  return new Promise((resolve, reject) => {
    const child = spawn(process.execPath, [path.join(root, 'scripts', 'serve.mjs')], {
      env: { ...process.env, PORT: '0' },
      stdio: ['ignore', 'pipe', 'inherit'],
    });
    process.on('exit', () => child.kill()); // also when the caller dies of an exception
    let out = '';
    const timer = setTimeout(() => reject(new Error(`server did not start: ${out}`)), TIMEOUT);
    child.on('exit', (code) => reject(new Error(`server exited with ${code}: ${out}`)));
    child.stdout.on('data', (d) => {
      out += d;
      const m = /running at (http:\/\/\S+)/.exec(out);
      if (m) {
        clearTimeout(timer);
        resolve({ url: `${m[1]}?test-hooks`, stop: () => child.kill() });
      }
    });
  });
}

/** Launches Debian's Chromium headless. */
export function launchBrowser() {
  return chromium.launch({ executablePath: process.env.CHROMIUM ?? '/usr/bin/chromium', args: CHROMIUM_ARGS, headless: true });
}

/** Resolves once the page has rendered more results than `count` (the page's render counter). */
export async function waitForRender(page, count, timeout = TIMEOUT) {
  await page.waitForFunction((n) => window.ddpp && window.ddpp.renderCount > n, count, { timeout });
}

/** Waits until `fn` (evaluated in the page with `arg`) is truthy; resolves to its value's handle. */
export function until(page, fn, arg, timeout = TIMEOUT) {
  return page.waitForFunction(fn, arg, { timeout, polling: 20 });
}

/** Rejects with `message` unless `promise` settles within `ms`. */
function within(promise, ms, message) {
  let timer;
  const late = new Promise((_, reject) => { timer = setTimeout(() => reject(new Error(message)), ms); });
  return Promise.race([promise, late]).finally(() => clearTimeout(timer));
}

/**
 * Call before ending a page's workers: returns a function that resolves once every worker alive
 * now has closed (Playwright's 'close' event of each), i.e. no longer runs and can post nothing.
 * The listeners are attached here, so a worker that closes at once is not missed.
 */
export function watchWorkersClose(page) {
  const workers = page.workers();
  const closed = Promise.all(workers.map((w) => new Promise((resolve) => w.once('close', resolve))));
  return (timeout = TIMEOUT) => within(closed, timeout, `${workers.length} workers did not all close within ${timeout} ms`);
}

/** The page's render counter (0 before the first result). */
export function renderCount(page) {
  return page.evaluate(() => (window.ddpp ? window.ddpp.renderCount : 0));
}

/**
 * Runs in every page before its scripts: records Content-Security-Policy violations and the
 * own property names of Object.prototype at start, so tests can tell whether either changed.
 */
export const WATCH = () => {
  window.__csp = [];
  window.__protoBaseline = Object.getOwnPropertyNames(Object.prototype).sort().join(',');
  document.addEventListener('securitypolicyviolation', (e) => window.__csp.push(`${e.violatedDirective} ${e.blockedURI}`));
};

export const results = { passed: 0, failed: 0 };

/** Runs one named check and prints its outcome. */
export async function check(name, fn) {
  // Each line ends with the check's wall time, so a slow suite shows which checks to look at.
  const began = performance.now();
  const took = () => `  [${((performance.now() - began) / 1000).toFixed(1)} s]`;
  try {
    await fn();
    results.passed += 1;
    console.log(`ok     ${name}${took()}`);
  } catch (e) {
    results.failed += 1;
    console.log(`FAILED ${name}: ${e?.message ?? e}${took()}`);
  }
}

/** Throws with `message` unless `cond` holds. */
export function assert(cond, message) {
  if (!cond) throw new Error(message);
}

/** The on-screen label of control `id` (not a screen-reader-only one): the words the page's errors name it by. */
export function labelText(page, id) {
  return page.$eval(`label[for="${id}"]:not(.sr-only)`, (l) => l.textContent.trim());
}

/** Opens a page at `hash`, collecting console errors and page errors into `problems`. */
export async function openPage(browser, url, problems, opts = {}) {
  const page = await browser.newPage({ viewport: { width: opts.width ?? 1400, height: opts.height ?? 900 }, deviceScaleFactor: opts.scale ?? 1 });
  page.setDefaultTimeout(TIMEOUT);
  await page.addInitScript(WATCH);
  page.on('console', (m) => { if (m.type() === 'error') problems.push(`console: ${m.text()}`); });
  page.on('pageerror', (e) => problems.push(`pageerror: ${e.message}`));
  page.on('requestfailed', (r) => problems.push(`request failed: ${r.url()}`));
  await page.goto(url);
  await waitForRender(page, 0);
  return page;
}

/** The text of every metric cell of one column, keyed by metric. */
export function columnTexts(page, col) {
  return page.$$eval(`#metrics td[data-col="${col}"]`, (cells) => Object.fromEntries(cells.map((c) => [c.dataset.metric, c.textContent])));
}

/** Sets a control's value and dispatches an input event, as typing would. */
export function setValue(page, selector, value) {
  return page.$eval(selector, (el, v) => {
    el.value = v;
    el.dispatchEvent(new Event('input', { bubbles: true }));
  }, value);
}

/** Sets a control and waits for the page to render the new result. */
export async function setAndRender(page, selector, value) {
  const n = await renderCount(page);
  await setValue(page, selector, value);
  await waitForRender(page, n);
}

/** Pixels of the canvases that must survive a bad input. */
export function canvasPixels(page) {
  return page.$$eval('canvas.plot', (cs) => cs.map((c) => c.toDataURL()));
}

/**
 * Waits `n` animation frames of the page (each callback requests the next). Whatever the page
 * had requested for an earlier frame has run by then: requestAnimationFrame callbacks run in
 * the order they were requested.
 */
export function frames(page, n) {
  return page.evaluate((k) => new Promise((resolve) => {
    const step = (left) => (left === 0 ? resolve() : requestAnimationFrame(() => step(left - 1)));
    step(k);
  }), n);
}

/** Waits two animation frames so that a coalesced update has happened. */
export function settle(page) {
  return frames(page, 2);
}


/**
 * Runs `checks(browser, url)` with one server of the checkout and one Chromium, then prints
 * "N passed, M failed" and exits (1 if any failed; a setup error counts as a failure): the body
 * of e2e.mjs and of every run-*.mjs subset runner.
 */
export async function runChecks(checks) {
  const server = await startServer();
  let browser;
  try {
    browser = await launchBrowser();
    await checks(browser, server.url);
  } catch (e) {
    results.failed += 1;
    console.log(`FAILED setup: ${e?.message ?? e}`);
  } finally {
    await browser?.close();
    server.stop();
  }
  console.log(`${results.passed} passed, ${results.failed} failed`);
  process.exit(results.failed ? 1 : 0);
}
