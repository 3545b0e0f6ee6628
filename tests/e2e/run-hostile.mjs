// Runs the browser checks of hostile input alone (crafted links, hostile values typed into every control) (e2e.mjs runs them with
// everything else):  node run-hostile.mjs   (in tests/e2e; one line per check, then N passed, M failed)

import { runChecks } from './lib.mjs';
import { runHostile } from './hostile.mjs';

await runChecks(async (browser, url) => {
  await runHostile(browser, url);
});
