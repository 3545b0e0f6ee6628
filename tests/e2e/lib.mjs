// Shared by e2e.mjs and bench.mjs: start scripts/serve.mjs on a free port and launch the
// system Chromium through playwright-core (which cannot download browsers here).

import { spawn } from 'node:child_process';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

export const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');

export const CHROMIUM_ARGS = [
  '--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
  '--disable-component-update', '--disable-sync', '--disable-dev-shm-usage',
];

/** Starts scripts/serve.mjs with PORT=0 (any free port) and resolves to {url, stop}. */
export function startServer() {
  return new Promise((resolve, reject) => {
    const child = spawn(process.execPath, [path.join(ROOT, 'scripts', 'serve.mjs')], {
      env: { ...process.env, PORT: '0' },
      stdio: ['ignore', 'pipe', 'inherit'],
    });
    process.on('exit', () => child.kill()); // also when the caller dies of an exception
    let out = '';
    const timer = setTimeout(() => reject(new Error(`server did not start: ${out}`)), 10000);
    child.on('exit', (code) => reject(new Error(`server exited with ${code}: ${out}`)));
    child.stdout.on('data', (d) => {
      out += d;
      const m = /running at (http:\/\/\S+)/.exec(out);
      if (m) {
        clearTimeout(timer);
        resolve({ url: m[1], stop: () => child.kill() });
      }
    });
  });
}

/** Launches Debian's Chromium headless. */
export function launchBrowser() {
  return chromium.launch({ executablePath: process.env.CHROMIUM ?? '/usr/bin/chromium', args: CHROMIUM_ARGS, headless: true });
}

/** Resolves once the page has rendered more results than `count` (the page's render counter). */
export async function waitForRender(page, count, timeout = 10000) {
  await page.waitForFunction((n) => window.ddpp && window.ddpp.renderCount > n, count, { timeout });
}

/** The page's render counter (0 before the first result). */
export function renderCount(page) {
  return page.evaluate(() => (window.ddpp ? window.ddpp.renderCount : 0));
}
