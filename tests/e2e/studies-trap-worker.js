// A test double of www/worker.js whose module really traps (www/testhooks.js trapInstance: a
// deliberate out-of-bounds access of its instance) on request number `request` (0-based) or on any chunk holding seed `seed`, both from
// its URL's query; otherwise it answers as worker.js does, with protocol.js's handler.

import { loadEngine, rawExportsOf } from '../../www/engine.js';
import { handleMessage } from '../../www/protocol.js';
import { trapInstance } from '../../www/testhooks.js';

const params = new URL(self.location.href).searchParams;
const trapRequest = params.has('request') ? Number(params.get('request')) : -1;
const trapSeed = params.has('seed') ? Number(params.get('seed')) : -1;
let requests = 0;

const ready = loadEngine().then((api) => {
  self.postMessage({ type: 'ready' });
  return api;
});

/** The api for one request: runSeeds traps when this request or its seeds are the chosen ones. */
function apiFor(api, request) {
  const runSeeds = (config, vary, from, to) => {
    if (request === trapRequest || (from <= trapSeed && trapSeed < to)) trapInstance(rawExportsOf(api));
    return api.runSeeds(config, vary, from, to);
  };
  return { ...api, runSeeds };
}

self.addEventListener('message', async (event) => {
  const api = await ready;
  handleMessage(apiFor(api, requests++), event.data, (reply, transfer) => self.postMessage(reply, transfer));
});
