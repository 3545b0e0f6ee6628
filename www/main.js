// Entry point of the page (a module file, so the Content-Security-Policy needs no inline script).

import { loadEngine } from './engine.js';
import { start, showFatal } from './app.js';
import { startOwnData } from './owndata.js';
// Projector mode, the phone's quick bar, scroll regions, the glossary: they start on import, before the lab.
import './reading.js';

try {
  await start(await loadEngine(), loadEngine);
} catch (e) {
  showFatal(e);
}

// The "Own data" tab shares the module instance; it starts after the lab and on its own.
startOwnData().catch((e) => console.warn('ddpp: the Own data tab could not start', e));
