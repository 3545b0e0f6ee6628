// A study worker (a module Web Worker, started by studies.js): loads its own instance of the
// WebAssembly module through engine.js and runs the chunks of seeds the page sends it, one
// message at a time, with protocol.js's handler. It says {type: 'ready'} once the module is
// loaded, or {type: 'unavailable', message} if it cannot be. After a trap its instance is dead:
// every later request is answered with a trap too, until the page replaces the worker.

import { loadEngine } from './engine.js';
import { handleMessage, errorReply, messageIds } from './protocol.js';

/** Posts a message to the page, transferring `transfer`. */
function post(message, transfer = []) {
  self.postMessage(message, transfer);
}

/** The module's study API, or null when it did not load (with the reason in `failure`). */
let failure = '';
const ready = loadEngine()
  .then((api) => {
    warmUp(api);
    post({ type: 'ready' });
    return api;
  }, (e) => {
    failure = e?.message ?? String(e);
    post({ type: 'unavailable', message: failure });
    return null;
  });

/**
 * Seeds of the warm-up run (noise only: one simulation, then a solve stage per seed: 0.1–0.3 s).
 * The engine first runs WebAssembly through a quick baseline compiler and optimises a function
 * only once it has run for a while; without this, the first study on a page spends much of its
 * time in baseline code (a 1000-seed Monte Carlo took 1.04 s instead of 0.6 s).
 */
const WARM_UP_SEEDS = 150;

/** Runs the default configuration over a few seeds before the first study; the result is dropped. */
function warmUp(api) {
  try {
    api.runSeeds({}, 'noise', 0, WARM_UP_SEEDS);
  } catch {
    // A failure here is reported by the first real request instead.
  }
}

/** True once the module has trapped in this worker. */
let trapped = false;

/** Answers one request of the page (in arrival order: every request awaits the same load). */
async function onMessage(event) {
  const api = await ready;
  const message = event.data;
  const { study, chunk } = messageIds(message);
  if (!api) return post(errorReply(study, chunk, 'unavailable', `the computation engine did not load: ${failure}`));
  if (trapped) return post(errorReply(study, chunk, 'trap', 'the computation engine of this worker crashed earlier'));
  if (handleMessage(api, message, post) === 'trap') trapped = true;
}

/** Answers a message that could not be deserialised. */
function onMessageError() {
  post(errorReply(null, null, 'malformed', 'the request could not be read (it did not survive structured cloning)'));
}

self.addEventListener('message', onMessage);
self.addEventListener('messageerror', onMessageError);
