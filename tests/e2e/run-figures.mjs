// Runs the figure and interaction checks alone (e2e.mjs runs them with everything else):
//   node run-figures.mjs      (in tests/e2e; prints one line per check, then N passed, M failed)

import { runChecks } from './lib.mjs';
import { runFigures } from './figures.mjs';

await runChecks(async (browser, url) => {
  await runFigures(browser, url);
});
