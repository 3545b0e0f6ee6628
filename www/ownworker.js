// The Own data tab's worker (a module Web Worker, started by ownrunner.js): loads the own-data
// module (pkg/ddpp_own.js: records, identification, validation, bootstrap; no canvas), keeps
// the parsed data sets, and runs the page's jobs with ownprotocol.js's handler, one at a time.
// Between the identification and the validation it lets the next message in, so that a newer
// request drops the job in progress (the page terminates the worker when the user cancels). It
// says {type: 'ready'} once the module is loaded, or {type: 'unavailable', message}. After a
// trap its instance is dead: every later request is answered with a trap too, until the page
// replaces the worker.

import { createOwnHandler, errorReply } from './ownprotocol.js';
import { trapInstance } from './testhooks.js';
import { nextTask } from './wire.js';
import { loadOwnModule } from './engine.js';

/** Posts a message to the page. */
function post(message) {
  self.postMessage(message);
}

let failure = '';
const ready = loadOwnModule().then(({ mod, raw }) => {
  post({ type: 'ready' });
  return { api: { parseDataset: mod.parseDataset, ownSettings: mod.ownSettings, datasetMaxBytes: mod.datasetMaxBytes }, trap: () => trapInstance(raw) };
}).catch((e) => {
  failure = e?.message ?? String(e);
  post({ type: 'unavailable', message: failure });
  return null;
});

const handler = createOwnHandler({ ready, post, pause: nextTask, failure: () => failure });
self.addEventListener('message', (event) => handler.onMessage(event.data));
self.addEventListener('messageerror', () => post(errorReply(null, 'malformed', 'the request could not be read (it did not survive structured cloning)')));
