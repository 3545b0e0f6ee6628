// Runs the accessibility checks (a11y.mjs) alone (e2e.mjs runs them with everything else):
//   node run-a11y.mjs          (in tests/e2e; prints one line per check, then N passed, M failed)



import { runChecks } from './lib.mjs';
import { runA11y } from './a11y.mjs';

await runChecks(async (browser, url) => {
  await runA11y(browser, url);
});
