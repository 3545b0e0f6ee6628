// Updates the README's pictures in docs/ (not a test; the tests never write tracked files):
//   bash scripts/screenshots.sh
// Each shot opens the page at a size and device-pixel ratio, waits for the results and saves a
// PNG. SHOTS lists them; add one here when the README shows a new view.

import path from 'node:path';
import { startServer, launchBrowser, waitForRender, ROOT } from './lib.mjs';

const SHOTS = [
  { file: 'screenshot.png', width: 1400, height: 900, scale: 1, fullPage: true, hash: '' },
  { file: 'screenshot-phone.png', width: 390, height: 844, scale: 2, fullPage: false, hash: '' },
];

const server = await startServer();
const browser = await launchBrowser();
try {
  for (const shot of SHOTS) {
    const page = await browser.newPage({ viewport: { width: shot.width, height: shot.height }, deviceScaleFactor: shot.scale });
    await page.goto(`${server.url}${shot.hash ? `#${shot.hash}` : ''}`);
    await waitForRender(page, 0, 20000);
    await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
    const file = path.join(ROOT, 'docs', shot.file);
    await page.screenshot({ path: file, fullPage: shot.fullPage });
    console.log(`[screenshots] ${path.relative(ROOT, file)} (${shot.width}×${shot.height} @${shot.scale}x)`);
    await page.close();
  }
} finally {
  await browser.close();
  server.stop();
}
