// Side-by-side pictures of the page before and after a change (not a test):
//   BEFORE=/dir/with/page-1400.png,page-390.png node tests/e2e/compare-shots.mjs
// Takes the current page at 1400 px (devicePixelRatio 2) and 390 px (devicePixelRatio 2), and
// writes docs/compare-1400.png and docs/compare-390.png: the first screen of the old page on the
// left, the new one on the right, each labelled. The "before" pictures are full-page PNGs taken
// the same way from the older build (BEFORE names their directory).

import fs from 'node:fs';
import path from 'node:path';
import { startServer, launchBrowser, waitForRender, ROOT } from './lib.mjs';

const BEFORE = process.env.BEFORE;
if (!BEFORE) throw new Error('BEFORE=/directory/of/page-1400.png and page-390.png is required');
const LABEL = process.env.BEFORE_LABEL ?? 'before';

const SIZES = [
  { name: '1400', width: 1400, height: 900 },
  { name: '390', width: 390, height: 844 },
];

const server = await startServer();
const browser = await launchBrowser();
try {
  for (const s of SIZES) {
    const page = await browser.newPage({ viewport: { width: s.width, height: s.height }, deviceScaleFactor: 2 });
    await page.goto(server.url);
    await waitForRender(page, 0, 20000);
    await page.evaluate(() => window.ddpp.showTab('panel-overview'));
    await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
    const after = await page.screenshot({ type: 'png' });
    await page.close();
    const before = fs.readFileSync(path.join(BEFORE, `page-${s.name}.png`));
    // Both at their CSS size (the 2x pixels stay: crisp text is what is being compared).
    const gap = 16;
    const sheet = await browser.newPage({ viewport: { width: 2 * s.width + gap, height: s.height + 28 }, deviceScaleFactor: 2 });
    const img = (png) => `data:image/png;base64,${png.toString('base64')}`;
    await sheet.setContent(`<!doctype html><style>
      body { margin: 0; display: flex; gap: ${gap}px; font: 600 14px system-ui, sans-serif; background: #888; }
      figure { margin: 0; width: ${s.width}px; height: ${s.height + 28}px; overflow: hidden; background: #fff; }
      figcaption { height: 28px; line-height: 28px; padding: 0 8px; background: #222; color: #fff; }
      img { display: block; width: ${s.width}px; }
    </style><figure><figcaption>${LABEL}</figcaption><img src="${img(before)}"></figure><figure><figcaption>after</figcaption><img src="${img(after)}"></figure>`);
    await sheet.waitForFunction(() => [...document.images].every((i) => i.complete));
    const file = path.join(ROOT, 'docs', `compare-${s.name}.png`);
    await sheet.screenshot({ path: file });
    console.log(`[compare] ${path.relative(ROOT, file)}`);
    await sheet.close();
  }
} finally {
  await browser.close();
  server.stop();
}
