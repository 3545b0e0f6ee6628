// Runs the studies' reading checks alone (e2e.mjs runs them with everything else):
//   node run-studyreadings.mjs        (in tests/e2e; prints one line per check, then N passed, M failed)

import { runChecks } from './lib.mjs';
import { runStudyReadings } from './studyreadings.mjs';

await runChecks(async (browser, url) => {
  await runStudyReadings(browser, url);
});
