// Updates the pictures of README.md and docs/*.md in docs/ (not a test; the tests never write tracked files):
//   bash scripts/screenshots.sh
// Each shot opens the page at a size and device-pixel ratio, waits for the results and saves a
// PNG. SHOTS lists them; add one here when the README or a docs page shows a new view.
// `ONLY=screenshot-projector.png node tests/e2e/screenshots.mjs` takes only the shots named.

import path from 'node:path';
import { startServer, launchBrowser, waitForRender, ROOT } from './lib.mjs';

/** Waits until a study started by clicking `button` has finished. */
async function runStudy(page, button) {
  await page.click(button);
  await page.waitForFunction((b) => !document.querySelector(b).disabled, button, { timeout: 120000 });
}

const SHOTS = [
  { file: 'screenshot.png', width: 1400, height: 900, scale: 1, fullPage: true, hash: '' },
  { file: 'screenshot-phone.png', width: 390, height: 844, scale: 2, fullPage: false, hash: '' },
  { file: 'screenshot-lecture.png', width: 1280, height: 720, scale: 1, fullPage: false, hash: '' },
  {
    file: 'lesson.png', width: 1280, height: 720, scale: 1, fullPage: false, hash: 'lesson=paper&step=6',
    async prepare(page) {
      await page.waitForFunction(() => window.ddpp.lesson.current?.step === 6 && document.querySelector('#metrics td.lesson-highlight'));
    },
  },
  {
    file: 'screenshot-projector.png', width: 1280, height: 720, scale: 1, fullPage: false, hash: '',
    async prepare(page) {
      await page.click('#projector');
      await page.waitForFunction(() => document.documentElement.classList.contains('projector'));
    },
  },
  {
    file: 'montecarlo.png', width: 1400, height: 900, scale: 1, element: '#card-montecarlo', hash: '',
    async prepare(page) {
      await page.click('#tab-studies');
      await page.fill('#mc-seeds', '200');
      await runStudy(page, '#mc-run');
    },
  },
  {
    file: 'sweep.png', width: 1400, height: 900, scale: 1, element: '#card-sweep', hash: '',
    async prepare(page) {
      await page.click('#tab-studies');
      await page.fill('#sweep-to', '30');
      await page.fill('#sweep-seeds', '50');
      await runStudy(page, '#sweep-run');
    },
  },
  {
    file: 'validation.png', width: 1400, height: 900, scale: 1, element: '#card-plant', hash: '',
    async prepare(page) {
      await page.click('#tab-plant');
      await page.waitForFunction(() => document.querySelectorAll('#plant-table tbody tr').length > 0);
    },
  },
  {
    file: 'animation.png', width: 1400, height: 900, scale: 1, element: '#card-animation', hash: '',
    async prepare(page) {
      await page.click('#tab-plant');
      await page.waitForFunction(() => document.querySelectorAll('#anim-source option').length > 1);
      const last = await page.$$eval('#anim-source option', (os) => os.at(-1).value);
      await page.selectOption('#anim-source', last);
      await page.$eval('#anim-scrub', (s) => { s.value = '2'; s.dispatchEvent(new Event('input', { bubbles: true })); });
    },
  },
  {
    file: 'owndata.png', width: 1400, height: 900, scale: 1, element: '#panel-owndata', hash: '',
    async prepare(page) {
      await page.click('#tab-owndata');
      await page.selectOption('#own-sample', 'two-mass.csv');
      await page.click('#own-load-sample');
      await page.waitForFunction(() => !document.querySelector('#card-own-result').hidden, null, { timeout: 20000 });
    },
  },
];

const server = await startServer();
const browser = await launchBrowser();
try {
  // ONLY=a.png,b.png takes just those shots.
  const only = process.env.ONLY ? process.env.ONLY.split(',') : null;
  for (const shot of SHOTS.filter((s) => !only || only.includes(s.file))) {
    const page = await browser.newPage({ viewport: { width: shot.width, height: shot.height }, deviceScaleFactor: shot.scale });
    await page.goto(`${server.url}${shot.hash ? `#${shot.hash}` : ''}`);
    await waitForRender(page, 0, 20000);
    await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
    if (shot.prepare) {
      await shot.prepare(page);
      await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
    }
    const file = path.join(ROOT, 'docs', shot.file);
    if (shot.element) await page.locator(shot.element).screenshot({ path: file });
    else await page.screenshot({ path: file, fullPage: shot.fullPage });
    console.log(`[screenshots] ${path.relative(ROOT, file)} (${shot.width}×${shot.height} @${shot.scale}x)`);
    await page.close();
  }
} finally {
  await browser.close();
  server.stop();
}
