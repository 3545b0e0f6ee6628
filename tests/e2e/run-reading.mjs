// Runs the reading checks (reading.mjs) alone (e2e.mjs runs them with everything else):
//   node run-reading.mjs        (in tests/e2e; prints one line per check, then N passed, M failed)



import { runChecks } from './lib.mjs';
import { runReading } from './reading.mjs';

await runChecks(async (browser, url) => {
  await runReading(browser, url);
});
