// Runs the browser checks of offline use alone (e2e.mjs runs them with everything else):
//   node run-offline.mjs        (in tests/e2e; prints one line per check, then N passed, M failed)

import { runChecks } from './lib.mjs';
import { runOffline } from './offline.mjs';

await runChecks((browser) => runOffline(browser));
