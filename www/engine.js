// The computation engine: the ddpp WebAssembly module, loaded and kept alive.
//
// A Rust panic in the module is a trap (WebAssembly.RuntimeError) and leaves that instance
// unusable for the rest of the page's life. No input should cause one (the core validates
// everything), but if one happens anyway the page asks for a fresh instance: the glue module is
// imported again under a new URL (?instance=N), which gives a new module record with its own
// WebAssembly.Instance and memory; the .wasm bytes come from the browser cache.

const GLUE = '../pkg/ddpp.js';
const EXPORTS = [
  'Lab', 'defaults', 'presets', 'paperTable', 'parsePoles', 'version', 'decodeHash', 'encodeHash', 'freshSeed', 'trapForTesting', 'robotPresets',
  // the studies (protocol.js STUDY_EXPORTS)
  'runSeeds', 'sweepChunk', 'noiseValues', 'MonteCarlo', 'Sweep', 'validateConfig',
];

let generation = 0;

/** True when `e` is a trap of the WebAssembly module (a Rust panic), not an input error. */
export function isTrap(e) {
  return typeof WebAssembly !== 'undefined' && e instanceof WebAssembly.RuntimeError;
}

/** Loads a fresh instance of the module; resolves to its exports (only the names the page uses). */
export async function loadEngine() {
  generation += 1;
  const url = generation === 1 ? GLUE : `${GLUE}?instance=${generation}`;
  const mod = await import(url);
  await mod.default();
  const api = {};
  for (const name of EXPORTS) if (Object.hasOwn(mod, name)) api[name] = mod[name];
  api.generation = generation;
  return Object.freeze(api);
}
