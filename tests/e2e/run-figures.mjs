// Runs the figure and interaction checks alone (e2e.mjs runs them with everything else):
//   node run-figures.mjs      (in tests/e2e; prints one line per check, then N passed, M failed)

import { startServer, launchBrowser, results } from './lib.mjs';
import { runFigures } from './figures.mjs';

const server = await startServer();
let browser;
try {
  browser = await launchBrowser();
  await runFigures(browser, server.url);
} catch (e) {
  results.failed += 1;
  console.log(`FAILED setup: ${e?.message ?? e}`);
} finally {
  await browser?.close();
  server.stop();
}
console.log(`${results.passed} passed, ${results.failed} failed`);
process.exit(results.failed ? 1 : 0);
