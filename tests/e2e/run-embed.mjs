// Runs the browser checks of the embed that fits its content alone (e2e.mjs runs them with
// everything else):  node run-embed.mjs   (in tests/e2e; one line per check, then N passed, M failed)

import { runChecks } from './lib.mjs';
import { runEmbed } from './embed.mjs';

await runChecks(async (browser, url) => {
  await runEmbed(browser, url);
});
