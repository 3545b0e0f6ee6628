// Browser checks of offline use (www/sw.js, www/offline.js, www/precache.js): after one visit
// the page starts without the network and draws Table 2, runs a Monte Carlo on its workers and
// identifies an own-data sample (the own-data module cached when first used);
// a new version on the server (a new pkg/stamp.json, the manifest rewritten as a deploy does) is
// downloaded at the next online visit, used from the load after it, and the old cache deleted,
// but not while another tab still shows the old version; a
// deploy whose files do not match its manifest is not cached at all. They run on a copy of the
// site in a temporary directory (www/, pkg/ and the two scripts), served by its own copy of
// scripts/serve.mjs, so that the copy can be changed. e2e.mjs calls runOffline(browser);
// `node run-offline.mjs` runs these checks alone.

import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { execFileSync } from 'node:child_process';
import { ROOT, TIMEOUT, WATCH, startServer, check, assert, until, waitForRender } from './lib.mjs';

/** A copy of the site that can be served and changed: {dir, manifest(), write(), remove()}. */
export function copySite() {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'ddpp-offline-'));
  for (const d of ['www', 'pkg']) fs.cpSync(path.join(ROOT, d), path.join(dir, d), { recursive: true });
  fs.mkdirSync(path.join(dir, 'scripts'));
  for (const f of ['serve.mjs', 'precache.mjs']) fs.copyFileSync(path.join(ROOT, 'scripts', f), path.join(dir, 'scripts', f));
  const script = path.join(dir, 'scripts', 'precache.mjs');
  return {
    dir,
    /** Rewrites the copy's www/precache.js from its files, as a deploy does; returns the new version. */
    write() {
      execFileSync(process.execPath, [script, '--write'], { stdio: 'ignore' });
      return this.version();
    },
    /** The version the copy's www/precache.js names. */
    version() {
      return /version: "([0-9a-f]+)"/.exec(fs.readFileSync(path.join(dir, 'www', 'precache.js'), 'utf8'))[1];
    },
    /** The files the copy's manifest precaches (paths from the site root). */
    files() {
      const text = fs.readFileSync(path.join(dir, 'www', 'precache.js'), 'utf8');
      return [...text.slice(text.indexOf('files: ['), text.indexOf('lazy: [')).matchAll(/^ {4}\["([^"]+)", "[0-9a-f]{64}"\],$/gm)].map((m) => m[1]);
    },
    remove() {
      fs.rmSync(dir, { recursive: true, force: true });
    },
  };
}

/** A page in `context` at `url` with the suite's watchers; problems (console errors, failed requests) go to `problems`. */
async function open(context, url, problems) {
  const page = await context.newPage();
  page.setDefaultTimeout(TIMEOUT);
  await page.addInitScript(WATCH);
  page.on('console', (m) => { if (m.type() === 'error') problems.push(`console: ${m.text()}`); });
  page.on('pageerror', (e) => problems.push(`pageerror: ${e.message}`));
  // A reload cuts off the requests of the page it replaces (net::ERR_ABORTED); a file missing
  // offline fails otherwise (ERR_INTERNET_DISCONNECTED from the network, ERR_FAILED from the worker).
  page.on('requestfailed', (r) => {
    const why = r.failure()?.errorText ?? '';
    if (!why.includes('ERR_ABORTED')) problems.push(`request failed: ${r.url()} (${why})`);
  });
  await page.goto(url);
  await waitForRender(page, 0);
  return page;
}

/** Waits until the offline status line is in `state` (and names `version`, when given); a timeout says what it shows instead. */
async function untilState(page, state, version) {
  try {
    await until(page, ([s, v]) => {
      const p = document.getElementById('offline-status');
      return p && p.dataset.state === s && (!v || p.dataset.version === v);
    }, [state, version ?? null]);
  } catch (e) {
    const shown = await page.evaluate(() => {
      const p = document.getElementById('offline-status');
      return p ? `state ${p.dataset.state}, version ${p.dataset.version}: "${p.textContent}"` : 'no status line';
    }).catch((err) => `unreadable (${err.message})`);
    throw new Error(`the offline status is not ${state}${version ? ` of version ${version}` : ''}: it shows ${shown} (${e.message.split('\n')[0]})`);
  }
}

/**
 * Reloads until the offline status has settled on something other than "update-waiting". The
 * browser releases an outgoing document's or a closed tab's window on its own time, and the
 * worker counts windows for a bounded while only: on a loaded machine one reload may still find
 * the old window listed. More than `most` reloads that all wait is a failure: with one tab, the
 * worker's 5 s settling should see the outgoing document leave at the first reload, so a few
 * are allowed there; a closed tab is released on the browser's own time, so twenty there. Says
 * how many it took when it took more than one, so a drift shows in the log before it fails.
 */
async function reloadUntilNotWaiting(page, most, what) {
  for (let tries = 1; ; tries += 1) {
    assert(tries <= most, `the update still waits after ${most} reloads ${what}`);
    await page.reload();
    await waitForRender(page, 0);
    await until(page, () => ['ready', 'update-waiting', 'update-ready', 'failed'].includes(document.getElementById('offline-status')?.dataset.state));
    if ((await page.evaluate(() => document.getElementById('offline-status').dataset.state)) !== 'update-waiting') {
      if (tries > 1) console.log(`       (the update took ${tries} reloads ${what})`);
      return;
    }
  }
}

/** The names of the page origin's caches. */
function cacheNames(page) {
  return page.evaluate(() => caches.keys());
}

/** The paths (from the site root) cached under the version `version`. */
function cachedFiles(page, version) {
  return page.evaluate(async (v) => {
    const name = (await caches.keys()).find((n) => n.endsWith(` ${v}`));
    return name ? (await (await caches.open(name)).keys()).map((r) => new URL(r.url).pathname.slice(1)).sort() : null;
  }, version);
}

/** Opens the Own data tab, loads the sample `name` and waits for its validated result. */
async function ownSample(page, name) {
  await page.click('#tab-owndata');
  await until(page, () => Boolean(window.ddppOwnData));
  const n = await page.evaluate(() => window.ddppOwnData.finalCount);
  await page.selectOption('#own-sample', name);
  await page.click('#own-load-sample');
  await until(page, (k) => window.ddppOwnData.finalCount > k && window.ddppOwnData.drawn, n);
}

/** The δλ(Ad1) cell of the TLS+PF column (the first Table 2 result). */
function firstCell(page) {
  return page.$eval('#metrics td[data-col="TLS+PF"][data-metric="dlAd1"]', (td) => td.textContent);
}

/** All offline checks. */
export async function runOffline(browser) {
  const site = copySite();
  const server = await startServer(site.dir);
  const url = server.url;
  const problems = [];
  const context = await browser.newContext({ viewport: { width: 1400, height: 900 } });
  let page;
  let online;
  const v1 = site.version();
  try {
    await check('offline: the first visit saves every file of the manifest under its version, and the page says so', async () => {
      page = await open(context, url, problems);
      await untilState(page, 'ready', v1);
      await until(page, () => navigator.serviceWorker.controller !== null);
      online = await firstCell(page);
      assert(Number.isFinite(Number(online)), `δλ(Ad1) shows "${online}"`);
      const names = await cacheNames(page);
      assert(names.length === 1 && names[0].endsWith(` ${v1}`), `caches ${JSON.stringify(names)}, expected one of version ${v1}`);
      const cached = await page.evaluate(async (name) => (await (await caches.open(name)).keys()).map((r) => new URL(r.url).pathname.slice(1)).sort(), names[0]);
      const want = site.files().sort();
      assert(JSON.stringify(cached) === JSON.stringify(want), `cached ${cached.length} files, the manifest lists ${want.length}: ${want.filter((f) => !cached.includes(f)).join(', ')} missing`);
      assert(!cached.includes('pkg/ddpp_own_bg.wasm'), 'the own-data module was precached (it is cached on first use)');
      assert(problems.length === 0, problems.join('; '));
    });
    if (!page) return;

    await check('offline: the web app manifest is read without errors, and Chromium reports no installability error but the test\'s incognito profile', async () => {
      const cdp = await context.newCDPSession(page);
      const m = await cdp.send('Page.getAppManifest');
      assert(m.url.endsWith('/www/manifest.webmanifest'), `manifest URL ${m.url}`);
      assert(m.errors.length === 0, `manifest errors: ${m.errors.map((e) => e.message).join('; ')}`);
      const parsed = JSON.parse(m.data);
      assert(parsed.display === 'standalone' && parsed.start_url === './' && /^#[0-9a-f]{6}$/.test(parsed.theme_color), `manifest ${m.data.slice(0, 200)}`);
      // Playwright's contexts are incognito profiles, where Chromium installs nothing: that is
      // the one error allowed (a missing icon, start_url or display would add its own).
      const inst = await cdp.send('Page.getInstallabilityErrors');
      const errors = inst.installabilityErrors.map((e) => e.errorId).filter((id) => id !== 'in-incognito');
      assert(errors.length === 0, `not installable: ${errors.join(', ')}`);
      await cdp.detach();
    });

    await check('offline: the own-data module is not precached, and is cached when the Own data tab first uses it', async () => {
      assert(!(await cachedFiles(page, v1)).includes('pkg/ddpp_own_bg.wasm'), 'the own-data module was cached before its first use');
      await ownSample(page, 'rig.csv');
      const files = await cachedFiles(page, v1);
      assert(files.includes('pkg/ddpp_own.js') && files.includes('pkg/ddpp_own_bg.wasm'), 'the own-data module was not cached on its first use');
      assert(problems.length === 0, problems.join('; '));
    });

    await check('offline: without the network, a reload draws the first Table 2 result from the cache, with no failed request', async () => {
      await context.setOffline(true);
      assert(await page.evaluate(() => fetch('../pkg/stamp.json', { cache: 'no-store' }).then(() => 'reached', () => 'offline')) === 'offline', 'the network is still reachable');
      problems.length = 0;
      await page.reload();
      await waitForRender(page, 0);
      assert(await page.evaluate(() => performance.getEntriesByName('ddpp:first-results').length === 1), 'no ddpp:first-results mark');
      const cell = await firstCell(page);
      assert(cell === online, `δλ(Ad1) shows "${cell}" offline, "${online}" online`);
      await untilState(page, 'ready', v1);
      assert(problems.length === 0, problems.join('; '));
    });

    await check('offline: without the network, a Monte Carlo runs on the workers (their scripts come from the cache)', async () => {
      await page.click('#tab-studies');
      await page.fill('#mc-seeds', '20');
      await page.click('#mc-run');
      await until(page, () => !document.querySelector('#mc-run').disabled && window.ddpp.studies.studies.montecarlo.summary);
      const r = await page.evaluate(() => ({ seeds: window.ddpp.studies.studies.montecarlo.summary.seeds, workers: window.ddpp.studies.runner.workersWork }));
      assert(r.seeds === 20, `the summary is over ${r.seeds} seeds`);
      assert(r.workers === true, 'the study ran without workers (their scripts did not load offline)');
      assert(problems.length === 0, problems.join('; '));
    });

    await check('offline: without the network, the Own data tab identifies a sample (its module and worker from the cache)', async () => {
      await ownSample(page, 'two-mass.csv');
      assert(problems.length === 0, problems.join('; '));
    });

    let v2;
    await check('offline: a new pkg/ (a new stamp) is downloaded at the next online visit, which says an update is ready', async () => {
      await context.setOffline(false);
      const stampFile = path.join(site.dir, 'pkg', 'stamp.json');
      const stamp = JSON.parse(fs.readFileSync(stampFile, 'utf8'));
      stamp.inputs = stamp.inputs.replace(/^./, (c) => (c === '0' ? '1' : '0'));
      fs.writeFileSync(stampFile, `${JSON.stringify(stamp, null, 2)}\n`);
      v2 = site.write();
      assert(v2 !== v1, 'the manifest kept its version after the stamp changed');
      await page.reload();
      await waitForRender(page, 0);
      await untilState(page, 'update-ready');
      assert((await page.$eval('#offline-status', (p) => p.dataset.version)) === v1, 'the visit that found the update switched version under the page');
      const names = await cacheNames(page);
      assert(names.length === 2 && names.some((n) => n.endsWith(` ${v2}`)) && names.some((n) => n.endsWith(` ${v1}`)), `caches ${JSON.stringify(names)}`);
      const files = await cachedFiles(page, v2);
      assert(JSON.stringify(files) === JSON.stringify([...site.files(), 'pkg/ddpp_own.js', 'pkg/ddpp_own_bg.wasm'].sort()), `the new version cached ${files.length} files`);
    });

    await check('offline: the next load runs the new version, the old cache is deleted, and it starts offline too', async () => {
      // the reload's outgoing document may still be listed when the new worker counts the
      // windows (on a loaded machine, past the worker's settling time): reload until it is gone.
      await reloadUntilNotWaiting(page, 3, 'with one tab open');
      await untilState(page, 'ready', v2);
      await waitForRender(page, 0);
      const names = await cacheNames(page);
      assert(names.length === 1 && names[0].endsWith(` ${v2}`), `caches ${JSON.stringify(names)}, expected only version ${v2}`);
      await context.setOffline(true);
      problems.length = 0;
      await page.reload();
      await waitForRender(page, 0);
      await untilState(page, 'ready', v2);
      assert((await firstCell(page)) === online, 'the first result differs under the new version');
      assert(problems.length === 0, problems.join('; '));
      await context.setOffline(false);
    });

    await check('offline: while another tab shows the old version, the update waits and says so; once it is closed, the next load takes it', async () => {
      const other = await open(context, url, problems);
      await untilState(other, 'ready', v2);
      const stampFile = path.join(site.dir, 'pkg', 'stamp.json');
      fs.writeFileSync(stampFile, fs.readFileSync(stampFile, 'utf8').replace(/"inputs": "(.)/, (_, c) => `"inputs": "${c === '2' ? '3' : '2'}`));
      const v3 = site.write();
      assert(v3 !== v2, 'the manifest kept its version after the stamp changed');
      await page.reload();
      await waitForRender(page, 0);
      await untilState(page, 'update-ready');
      await page.reload();
      await waitForRender(page, 0);
      await untilState(page, 'update-waiting', v2);
      assert((await cacheNames(page)).length === 2, 'the old cache was deleted while a tab uses it');
      await other.close();
      // Chromium lets go of the closed tab's client on its own time: the update may still wait at
      // the first reload after the close. Reload until the page's state is no longer "waiting".
      await reloadUntilNotWaiting(page, 20, 'with the other tab closed');
      await untilState(page, 'ready', v3);
      const names = await cacheNames(page);
      assert(names.length === 1 && names[0].endsWith(` ${v3}`), `caches ${JSON.stringify(names)}, expected only version ${v3}`);
      assert(problems.length === 0, problems.join('; '));
    });

    await check('offline: a deploy whose files do not match its manifest is not cached (the page works online, says so)', async () => {
      fs.appendFileSync(path.join(site.dir, 'www', 'format.js'), '\n// changed after the manifest was written\n');
      const fresh = await browser.newContext({ viewport: { width: 1400, height: 900 } });
      try {
        const own = [];
        const p = await open(fresh, url, own);
        await untilState(p, 'failed');
        assert((await cacheNames(p)).length === 0, 'a cache of the mismatching version was kept');
        assert(Number.isFinite(Number(await firstCell(p))), 'the page did not work online');
        assert(own.length === 0, own.join('; '));
      } finally {
        await fresh.close();
      }
    });
  } finally {
    await context.close();
    server.stop();
    site.remove();
  }
}
