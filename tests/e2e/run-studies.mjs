// Runs the studies' browser checks alone (e2e.mjs runs them with everything else):
//   node run-studies.mjs        (in tests/e2e; prints one line per check, then N passed, M failed)

import { runChecks } from './lib.mjs';
import { runStudies } from './studies.mjs';

await runChecks(async (browser, url) => {
  await runStudies(browser, url);
});
