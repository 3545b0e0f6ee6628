// Runs the what-if tabs' browser checks alone (e2e.mjs runs them with everything else):
//   node run-whatif.mjs        (in tests/e2e; prints one line per check, then N passed, M failed)



import { runChecks } from './lib.mjs';
import { runWhatIf } from './whatif.mjs';

await runChecks(async (browser, url) => {
  await runWhatIf(browser, url);
});
