// A test double of www/worker.js whose module really traps (trapForTesting, a deliberate Rust
// panic) on request number `request` (0-based) or on any chunk holding seed `seed`, both from
// its URL's query; otherwise it answers as worker.js does, with protocol.js's handler.

import { loadEngine } from '../../www/engine.js';
import { handleMessage, studyApi } from '../../www/protocol.js';

const params = new URL(self.location.href).searchParams;
const trapRequest = params.has('request') ? Number(params.get('request')) : -1;
const trapSeed = params.has('seed') ? Number(params.get('seed')) : -1;
let requests = 0;

const ready = loadEngine().then(studyApi).then((api) => {
  self.postMessage({ type: 'ready' });
  return api;
});

/** The api for one request: runSeeds traps when this request or its seeds are the chosen ones. */
function apiFor(api, request) {
  const runSeeds = (config, vary, from, to) => {
    if (request === trapRequest || (from <= trapSeed && trapSeed < to)) api.trapForTesting();
    return api.runSeeds(config, vary, from, to);
  };
  return { ...api, runSeeds };
}

self.addEventListener('message', async (event) => {
  const api = await ready;
  handleMessage(apiFor(api, requests++), event.data, (reply, transfer) => self.postMessage(reply, transfer));
});
