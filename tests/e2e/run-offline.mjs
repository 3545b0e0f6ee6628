// Runs the browser checks of offline use alone (e2e.mjs runs them with everything else):
//   node run-offline.mjs        (in tests/e2e; prints one line per check, then N passed, M failed)

import { launchBrowser, results } from './lib.mjs';
import { runOffline } from './offline.mjs';

let browser;
try {
  browser = await launchBrowser();
  await runOffline(browser);
} catch (e) {
  results.failed += 1;
  console.log(`FAILED setup: ${e?.message ?? e}`);
} finally {
  await browser?.close();
}
console.log(`${results.passed} passed, ${results.failed} failed`);
process.exit(results.failed ? 1 : 0);
