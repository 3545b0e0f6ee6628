// The computation engine: the ddpp WebAssembly module, loaded and kept alive.
//
// A Rust panic in the module is a trap (WebAssembly.RuntimeError) and leaves that instance
// unusable for the rest of the page's life. No input should cause one (the core validates
// everything), but if one happens anyway the page asks for a fresh instance: the glue module is
// imported again under a new URL (?instance=N), which gives a new module record with its own
// WebAssembly.Instance and memory; the .wasm bytes come from the browser cache.
//
// It is the only place that loads a module: the lab module for the page, its study and robot
// workers and the Own data tab, and the own-data module (pkg/ddpp_own.js) for the own-data
// worker. Each load of the lab module installs its schema (schema.js: the first one stays),
// which the page and the workers read instead of keeping copies.

import { installSchema } from './schema.js';

const GLUE = '../pkg/ddpp.js';
const EXPORTS = [
  'Lab', 'defaults', 'presets', 'paperTable', 'parsePoles', 'version', 'decodeHash', 'encodeHash', 'freshSeed', 'schema', 'robotPresets', 'dampedPair',
  // the studies (protocol.js)
  'runSeeds', 'sweepChunk', 'noiseValues', 'MonteCarlo', 'Sweep', 'validateConfig',
];

let generation = 0;

/** The raw WebAssembly exports of each loaded instance (by its API object), for testhooks.js's deliberate trap. */
const rawExports = new WeakMap();

/** The raw WebAssembly exports of the instance behind `api` (what loadEngine resolved to), or undefined. */
export function rawExportsOf(api) {
  return rawExports.get(api);
}

/** True when `e` is a trap of the WebAssembly module (a Rust panic), not an input error. */
export function isTrap(e) {
  return typeof WebAssembly !== 'undefined' && e instanceof WebAssembly.RuntimeError;
}

/**
 * The lab module's exports for the Own data tab, which draws its charts and parses its poles on
 * the main thread: the page's instance (`fresh` false), or after a trap an instance of its own
 * (`?owndata=N`, counted by `instance`), so that the lab's recovery and the tab's are separate.
 */
export async function loadOwnDataModule(fresh, instance) {
  const mod = await import(fresh ? `${GLUE}?owndata=${instance}` : GLUE);
  await mod.default();
  installSchema(mod.schema());
  return mod;
}

/** The own-data module (pkg/ddpp_own.js, for the own-data worker): resolves to {mod, raw} (its exports and its raw WebAssembly exports). */
export async function loadOwnModule() {
  const mod = await import('../pkg/ddpp_own.js');
  const raw = await mod.default();
  return { mod, raw };
}

/** Loads a fresh instance of the module; resolves to its exports (only the names the page uses). */
export async function loadEngine() {
  generation += 1;
  const url = generation === 1 ? GLUE : `${GLUE}?instance=${generation}`;
  const mod = await import(url);
  const raw = await mod.default();
  installSchema(mod.schema());
  const api = {};
  for (const name of EXPORTS) if (Object.hasOwn(mod, name)) api[name] = mod[name];
  api.generation = generation;
  const frozen = Object.freeze(api);
  rawExports.set(frozen, raw);
  return frozen;
}
