// Runs the browser checks of the Own data tab alone (e2e.mjs runs them with everything else):
//   node run-own.mjs        (in tests/e2e; prints one line per check, then N passed, M failed)
//   ONLY=worker             only the checks of the worker and the validation (ownworker.mjs)

import { runChecks } from './lib.mjs';
import { runOwnData } from './owndata.mjs';
import { runOwnWorker } from './ownworker.mjs';

await runChecks(async (browser, url) => {
  if (process.env.ONLY !== 'worker') await runOwnData(browser, url);
  await runOwnWorker(browser, url);
});
