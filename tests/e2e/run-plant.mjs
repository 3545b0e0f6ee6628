// Runs the browser checks of the robot tab's validation alone (e2e.mjs runs them with everything else):
//   node run-plant.mjs        (in tests/e2e; prints one line per check, then N passed, M failed)



import { runChecks } from './lib.mjs';
import { runPlant } from './plant.mjs';

await runChecks(async (browser, url) => {
  await runPlant(browser, url);
});
