// Runs the browser checks of "Download report" alone (e2e.mjs runs them with everything else):
//   node run-report.mjs        (in tests/e2e; prints one line per check, then N passed, M failed)

import { runChecks } from './lib.mjs';
import { runReport } from './report.mjs';

await runChecks(async (browser, url) => {
  await runReport(browser, url);
});
