// Entry point of the page (a module file, so the Content-Security-Policy needs no inline script).

import { loadEngine } from './engine.js';
import { start, showFatal } from './app.js';
import { startOwnData } from './owndata.js';

try {
  await start(await loadEngine(), loadEngine);
} catch (e) {
  showFatal(e);
}

// The "Own data" tab shares the module instance; it starts after the lab and on its own.
startOwnData().catch((e) => console.warn('ddpp: the Own data tab could not start', e));
