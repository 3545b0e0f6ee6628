// Browser checks of the embed that fits its content (www/embedsize.js in the page,
// www/embed-parent.js on the course page): a course page on another origin (a server of this
// file on its own port) holds the snippet's iframe at 700 px and 390 px wide; once the page has
// drawn, the iframe is as tall as its content, so the embedded document does not scroll
// (scrollHeight ≤ the iframe's height, scrollWidth ≤ its width). The parent ignores answers from
// another window or origin and answers of the wrong shape. e2e.mjs calls runEmbed(browser, url)
// with its server's URL of www/; `node run-embed.mjs` runs these checks alone.

import http from 'node:http';
import { TIMEOUT, check, assert } from './lib.mjs';

/** The course page: the snippet's iframe (width `w`, panels `panels`) and the sizing script. */
function parentHtml(pageUrl, w, panels) {
  const src = `${pageUrl}#preset=e&embed=${panels}`;
  const script = new URL('embed-parent.js', pageUrl).href;
  return `<!doctype html><html lang="en"><head><meta charset="utf-8"><title>Lecture 7</title>
<style>body { margin: 8px; font-family: sans-serif; } iframe { display: block; }</style></head>
<body><h1>Lecture 7: pole placement from data</h1>
<iframe id="lab" src="${src}" title="Data-driven pole placement lab" width="${w}" height="300" style="border:0" data-ddpp-autosize></iframe>
<p>Text after the lab.</p>
<script>
  // Every height the sizing script gives the iframe, for the test to read.
  window.heights = [];
  new MutationObserver(() => window.heights.push(document.getElementById('lab').style.height))
    .observe(document.getElementById('lab'), { attributes: true, attributeFilter: ['style'] });
</script>
<script src="${script}" defer></script>
</body></html>`;
}

/** Serves the course page on 127.0.0.1 at a free port; resolves to {origin, stop}. */
function startParent(pageUrl) {
  const server = http.createServer((req, res) => {
    const q = new URL(req.url, 'http://127.0.0.1').searchParams;
    const w = /^\d{2,4}$/.test(q.get('w') ?? '') ? q.get('w') : '700';
    const panels = /^[a-z,]+$/.test(q.get('panels') ?? '') ? q.get('panels') : 'polemap,metrics';
    res.writeHead(200, { 'Content-Type': 'text/html; charset=utf-8' });
    res.end(parentHtml(pageUrl, w, panels));
  });
  return new Promise((resolve) => server.listen(0, '127.0.0.1', () => resolve({ origin: `http://127.0.0.1:${server.address().port}`, stop: () => server.close() })));
}

/** In the embedded page: true once it sizes itself and the iframe is as tall as its content. */
const FITS = () => document.documentElement.hasAttribute('data-embed-sizing')
  && window.ddpp && window.ddpp.renderCount > 0
  && Math.abs(window.innerHeight - Math.ceil(document.documentElement.getBoundingClientRect().height)) <= 1;

/** Opens the course page at width `w` with `panels`; resolves to {host, frame}. */
async function openParent(browser, origin, w, panels, problems) {
  const host = await browser.newPage({ viewport: { width: Math.max(w + 40, 800), height: 900 } });
  host.setDefaultTimeout(TIMEOUT);
  host.on('console', (m) => { if (m.type() === 'error') problems.push(`console: ${m.text()}`); });
  host.on('pageerror', (e) => problems.push(`pageerror: ${e.message}`));
  await host.goto(`${origin}/?w=${w}&panels=${panels}`);
  const handle = await host.waitForSelector('#lab');
  const frame = await handle.contentFrame();
  await frame.waitForFunction(FITS, null, { timeout: TIMEOUT, polling: 20 });
  return { host, frame };
}

/** The embedded document's scroll and client sizes, and the iframe's box in the parent. */
async function sizes(host, frame) {
  const inner = await frame.evaluate(() => {
    const d = document.documentElement;
    return { scrollHeight: d.scrollHeight, clientHeight: d.clientHeight, scrollWidth: d.scrollWidth, clientWidth: d.clientWidth, innerHeight: window.innerHeight };
  });
  const box = await host.$eval('#lab', (f) => ({ height: f.clientHeight, width: f.clientWidth }));
  return { ...inner, iframeHeight: box.height, iframeWidth: box.width };
}

/** All checks of the fitting embed; `url` is the page server's URL of www/. */
export async function runEmbed(browser, url) {
  const parent = await startParent(url);
  const problems = [];
  try {
    assert(new URL(url).origin !== parent.origin, 'the course page and the lab share an origin');
    for (const w of [700, 390]) {
      for (const panels of ['polemap,metrics', 'controls,polemap,metrics']) {
        await check(`embed: at ${w} px wide, the iframe with ${panels} is sized to its content (no inner scroll bar)`, async () => {
          const { host, frame } = await openParent(browser, parent.origin, w, panels, problems);
          try {
            const s = await sizes(host, frame);
            assert(s.iframeWidth === w, `iframe is ${s.iframeWidth} px wide`);
            assert(s.iframeHeight > 300, `iframe kept its height attribute (${s.iframeHeight} px)`);
            assert(s.scrollHeight <= s.iframeHeight && s.scrollHeight <= s.clientHeight, `the embedded page scrolls: scrollHeight ${s.scrollHeight} > iframe ${s.iframeHeight} px`);
            assert(s.scrollWidth <= s.clientWidth, `the embedded page scrolls sideways: scrollWidth ${s.scrollWidth} > ${s.clientWidth}`);
            const shown = await frame.evaluate(() => ['card-poles', 'card-metrics', 'controls'].map((id) => document.getElementById(id).getBoundingClientRect().height > 0));
            assert(shown[0] && shown[1] && shown[2] === panels.includes('controls'), `panels shown ${JSON.stringify(shown)}`);
            if (panels.includes('controls')) {
              const c = await frame.evaluate(() => { const e = document.getElementById('controls'); return [e.scrollHeight, e.clientHeight]; });
              assert(c[0] <= c[1], `the controls column scrolls inside the iframe (${c[0]} > ${c[1]})`);
            }
          } finally {
            await host.close();
          }
        });
      }
    }

    await check('embed: the course page ignores size messages from another window, and of the wrong shape from the iframe', async () => {
      const { host, frame } = await openParent(browser, parent.origin, 700, 'polemap,metrics', problems);
      try {
        const before = (await sizes(host, frame)).iframeHeight;
        // From the course page's own window (another source and origin), the right shape.
        await host.evaluate(() => window.postMessage({ type: 'ddpp-embed', version: 1, height: 123 }, '*'));
        // From the iframe, wrong shapes.
        await frame.evaluate(() => {
          for (const m of [{ type: 'ddpp-embed', version: 1, height: '151' }, { type: 'ddpp-embed', version: 1, height: 152, extra: 1 },
            { type: 'ddpp-embed', version: 2, height: 153 }, { type: 'ddpp-embed', version: 1, height: 154.5 }, { type: 'ddpp-embed', version: 1, height: 1e9 },
            JSON.parse('{"type":"ddpp-embed","version":1,"__proto__":{"height":155}}'), [155], 'height=156']) window.parent.postMessage(m, '*');
        });
        // A real change of height, reported after those: once it has arrived they were all handled.
        await frame.evaluate(() => {
          const d = document.createElement('div');
          d.id = 'test-spacer';
          d.style.height = '100px';
          document.body.append(d);
        });
        await frame.waitForFunction((h) => window.innerHeight >= h + 99, before, { timeout: TIMEOUT, polling: 20 });
        const heights = await host.evaluate(() => window.heights);
        const bad = heights.filter((h) => ['123px', '151px', '152px', '153px', '154.5px', '155px', '156px'].includes(h) || parseFloat(h) > 20000);
        assert(bad.length === 0, `the iframe was given ${bad.join(', ')}`);
        assert(await frame.evaluate(() => document.documentElement.scrollHeight <= window.innerHeight), 'the grown page scrolls');
      } finally {
        await host.close();
      }
    });

    await check('embed: no console errors in the course pages', async () => {
      assert(problems.length === 0, problems.join('; '));
    });
  } finally {
    parent.stop();
  }
}
