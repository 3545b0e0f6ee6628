// Runs the robot parameters' browser checks alone (e2e.mjs runs them with everything else):
//   node run-robot.mjs        (in tests/e2e; prints one line per check, then N passed, M failed)



import { runChecks } from './lib.mjs';
import { runRobotParams } from './robotparams.mjs';

await runChecks(async (browser, url) => {
  await runRobotParams(browser, url);
});
