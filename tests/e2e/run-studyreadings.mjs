// Runs the studies' reading checks alone (e2e.mjs runs them with everything else):
//   node run-studyreadings.mjs        (in tests/e2e; prints one line per check, then N passed, M failed)

import { startServer, launchBrowser, results } from './lib.mjs';
import { runStudyReadings } from './studyreadings.mjs';

const server = await startServer();
let browser;
try {
  browser = await launchBrowser();
  await runStudyReadings(browser, server.url);
} catch (e) {
  results.failed += 1;
  console.log(`FAILED setup: ${e?.message ?? e}`);
} finally {
  await browser?.close();
  server.stop();
}
console.log(`${results.passed} passed, ${results.failed} failed`);
process.exit(results.failed ? 1 : 0);
