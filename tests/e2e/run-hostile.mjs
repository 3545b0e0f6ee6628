// Runs the browser checks of hostile input alone (crafted links, hostile values typed into every control) (e2e.mjs runs them with
// everything else):  node run-hostile.mjs   (in tests/e2e; one line per check, then N passed, M failed)

import { startServer, launchBrowser, results } from './lib.mjs';
import { runHostile } from './hostile.mjs';

const server = await startServer();
let browser;
try {
  browser = await launchBrowser();
  await runHostile(browser, server.url);
} catch (e) {
  results.failed += 1;
  console.log(`FAILED setup: ${e?.message ?? e}`);
} finally {
  await browser?.close();
  server.stop();
}
console.log(`${results.passed} passed, ${results.failed} failed`);
process.exit(results.failed ? 1 : 0);
