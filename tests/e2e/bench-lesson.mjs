// Browser benchmark of the lesson player's step change (not a test; prints figures): `node
// bench-lesson.mjs` in tests/e2e. For every step of the built-in lesson, at 1280×720, in the
// page: the time from the Next click to the first animation frame after the step's results are
// rendered (setting loaded, module run, tables and figures drawn, highlight placed), the
// module's run alone (ddpp.lastRunMs), and the rest (the page's own work and the frame wait).
//   RUNS=n   passes through the lesson (default 3)

import { TIMEOUT, startServer, launchBrowser } from './lib.mjs';

const RUNS = Number(process.env.RUNS ?? 3);
const server = await startServer();
const browser = await launchBrowser();
const rows = [];
try {
  const page = await browser.newPage({ viewport: { width: 1280, height: 720 } });
  page.setDefaultTimeout(TIMEOUT);
  for (let run = 0; run < RUNS; run++) {
    await page.goto(`${server.url}#lesson=paper&step=1`);
    await page.waitForFunction(() => window.ddpp?.lesson?.current?.step === 1 && window.ddpp.renderCount > 0);
    const steps = await page.evaluate(() => window.ddpp.lesson.current.steps);
    for (let n = 2; n <= steps; n++) {
      // Let the previous step's Monte Carlo (if any) finish first: it shares the main thread's frames.
      await page.waitForFunction(() => !document.getElementById('mc-cancel') || document.getElementById('mc-cancel').disabled, null, { timeout: 120000 });
      const t = await page.evaluate(() => new Promise((resolve) => {
        const before = window.ddpp.renderCount;
        const t0 = performance.now();
        document.getElementById('lesson-next').click();
        const wait = () => requestAnimationFrame(() => {
          if (window.ddpp.renderCount === before) return wait();
          requestAnimationFrame(() => resolve({ total: performance.now() - t0, module: window.ddpp.lastRunMs }));
        });
        wait();
      }));
      rows.push({ step: n, ...t });
    }
  }
} finally {
  await browser.close();
  server.stop();
}
const median = (xs) => { const s = [...xs].sort((a, b) => a - b); return s[Math.floor(s.length / 2)]; };
console.log('step  click → drawn (ms)  module run (ms)  rest (ms), median of', RUNS, 'passes');
const steps = [...new Set(rows.map((r) => r.step))];
for (const n of steps) {
  const here = rows.filter((r) => r.step === n);
  const total = median(here.map((r) => r.total));
  const module = median(here.map((r) => r.module));
  console.log(`${String(n).padStart(4)}  ${total.toFixed(1).padStart(18)}  ${module.toFixed(1).padStart(15)}  ${(total - module).toFixed(1).padStart(9)}`);
}
const rest = rows.map((r) => r.total - r.module);
console.log(`all steps: rest median ${median(rest).toFixed(1)} ms, max ${Math.max(...rest).toFixed(1)} ms`);
