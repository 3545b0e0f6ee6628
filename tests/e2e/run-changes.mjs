// Runs the what-changed checks (changes.mjs) alone (e2e.mjs runs them with everything else):
//   node run-changes.mjs        (in tests/e2e; prints one line per check, then N passed, M failed)



import { runChecks } from './lib.mjs';
import { runChanges } from './changes.mjs';

await runChecks(async (browser, url) => {
  await runChanges(browser, url);
});
