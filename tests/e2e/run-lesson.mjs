// Runs the lesson player's browser checks alone (e2e.mjs runs them with everything else):
//   node run-lesson.mjs        (in tests/e2e; prints one line per check, then N passed, M failed)



import { runChecks } from './lib.mjs';
import { runLesson } from './lesson.mjs';

await runChecks(async (browser, url) => {
  await runLesson(browser, url);
});
