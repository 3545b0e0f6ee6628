// Entry point of the page (a module file, so the Content-Security-Policy needs no inline script).

import { loadEngine } from './engine.js';
import { start, showFatal } from './app.js';

try {
  await start(await loadEngine(), loadEngine);
} catch (e) {
  showFatal(e);
}
