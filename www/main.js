// Entry point of the page (a module file, so the Content-Security-Policy needs no inline script).

import { loadEngine } from './engine.js';
import { start, showFatal } from './app.js';
import { byId, firstResults, whenShown } from './ui.js';
// Projector mode, the phone's quick bar, scroll regions, the glossary: they start on import, before the lab.
import './reading.js';

let started = false;
try {
  await start(await loadEngine(), loadEngine);
  started = true;
} catch (e) {
  showFatal(e);
}

// The "Own data" tab shares the module instance; it starts after the lab and on its own. Its
// modules (owndata.js, its worker's protocol and runner: ~25 KB gzipped) are imported once the
// first results are on screen, or when the tab is opened before that, so that they do not share a
// slow network with the first result.
let own = null;
const startOwn = () => {
  own ??= import('./owndata.js')
    .then(({ startOwnData }) => startOwnData())
    .catch((e) => console.warn('ddpp: the Own data tab could not start', e));
};
whenShown(byId('panel-owndata')).then(startOwn);
if (started) firstResults().then(startOwn);
else startOwn();
