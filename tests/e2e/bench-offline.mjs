// Browser benchmark of the offline start (not a test; prints figures): `node bench-offline.mjs`
// in tests/e2e. One online visit saves the page for offline use (www/sw.js); then the browser
// context goes offline (Playwright's context.setOffline) and the page is opened RUNS times in new
// tabs, each time reading the page's `ddpp:first-results` mark (the first Table 2 numbers and
// figures on screen), in ms from the navigation's start, and whether the service worker
// answered the navigation. For comparison, the same with the network but a cold HTTP cache and no
// service worker (the first visit).
//   RUNS=n   loads per case (default 5; the median is printed with the range)

import os from 'node:os';
import { TIMEOUT, startServer, launchBrowser } from './lib.mjs';

const RUNS = Number(process.env.RUNS ?? 5);
const median = (xs) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];

/** Opens `url` in a new tab of `context`; resolves to the first-results time (ms) and whether a service worker served the page. */
async function firstResults(context, url) {
  const page = await context.newPage();
  await page.goto(url, { waitUntil: 'commit', timeout: TIMEOUT });
  await page.waitForFunction(() => performance.getEntriesByName('ddpp:first-results').length === 1, null, { timeout: TIMEOUT, polling: 20 });
  const out = await page.evaluate(() => ({
    first: performance.getEntriesByName('ddpp:first-results')[0].startTime,
    controlled: navigator.serviceWorker.controller !== null,
  }));
  await page.close();
  return out;
}

const line = (label, runs) => {
  const t = runs.map((r) => r.first);
  console.log(`${label.padEnd(44)} first result median ${Math.round(median(t))} ms (${Math.round(Math.min(...t))}–${Math.round(Math.max(...t))} ms), served by the service worker: ${runs.filter((r) => r.controlled).length}/${runs.length}`);
};

const server = await startServer();
const browser = await launchBrowser();
try {
  console.log(`offline start of ${server.url}, ${RUNS} loads per case, load average ${os.loadavg()[0].toFixed(1)}`);
  const cold = [];
  for (let i = 0; i < RUNS; i++) {
    const c = await browser.newContext({ viewport: { width: 1400, height: 900 }, serviceWorkers: 'block' });
    cold.push(await firstResults(c, server.url));
    await c.close();
  }
  line('online, first visit (cold cache, no worker)', cold);
  const context = await browser.newContext({ viewport: { width: 1400, height: 900 } });
  const first = await context.newPage();
  await first.goto(server.url);
  await first.waitForFunction(() => document.getElementById('offline-status')?.dataset.state === 'ready', null, { timeout: TIMEOUT, polling: 20 });
  await first.close();
  await context.setOffline(true);
  const offline = [];
  for (let i = 0; i < RUNS; i++) offline.push(await firstResults(context, server.url));
  line('offline, after one visit', offline);
  await context.close();
} finally {
  await browser.close();
  server.stop();
}
