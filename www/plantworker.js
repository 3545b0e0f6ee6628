// The robot tab's worker (a module Web Worker, started by plantrunner.js): loads its own instance
// of the WebAssembly module through engine.js, keeps one Lab, and runs the validations the page
// asks for with plantprotocol.js's handler, one at a time. Between two gains it lets the next
// message in, so that a newer request or a cancel drops the job in progress at once (the page
// terminates the worker only when the user cancels). It says {type: 'ready'} once the module is
// loaded, or {type: 'unavailable', message} if it cannot be. After a trap its instance is dead:
// every later request is answered with a trap too, until the page replaces the worker.

import { loadEngine, rawExportsOf } from './engine.js';
import { trapInstance } from './testhooks.js';
import { nextTask } from './wire.js';
import { createWorkerHandler, errorReply } from './plantprotocol.js';

/** Posts a message to the page, transferring `transfer`. */
function post(message, transfer = []) {
  self.postMessage(message, transfer);
}

let failure = '';
const ready = loadEngine().then((api) => {
  const lab = new api.Lab();
  post({ type: 'ready' });
  return { api, lab, trap: () => trapInstance(rawExportsOf(api)) };
}, (e) => {
  failure = e?.message ?? String(e);
  post({ type: 'unavailable', message: failure });
  return null;
});

const handler = createWorkerHandler({ ready, post, pause: nextTask, failure: () => failure });
self.addEventListener('message', (event) => handler.onMessage(event.data));
self.addEventListener('messageerror', () => post(errorReply(null, 'malformed', 'the request could not be read (it did not survive structured cloning)')));
