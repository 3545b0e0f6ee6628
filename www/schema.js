// The module's schema: the names, labels and limits the page shows and checks before it asks
// (states and units, metrics, Table 2's rows, estimators, panels, the studies' limits, the
// validation's ranges, an own-data file's limits), read once from the lab module's `schema()`
// (src/schema.rs) by engine.js when the module loads. The page keeps no copy of its own.

let current = null;

/** Freezes `x` and everything in it. */
function deepFreeze(x) {
  if (x !== null && typeof x === 'object') {
    for (const v of Object.values(x)) deepFreeze(v);
    Object.freeze(x);
  }
  return x;
}

/** Takes the schema the module gave (`api.schema()`); the first one stays (every instance gives the same). */
export function installSchema(value) {
  if (current) return current;
  if (value === null || typeof value !== 'object' || !Array.isArray(value.states) || typeof value.studies !== 'object') {
    throw new Error('internal error (please report): the module gave no schema');
  }
  current = deepFreeze(value);
  return current;
}

/** The schema; throws until the module has loaded (engine.js installs it). */
export function schema() {
  if (!current) throw new Error('internal error (please report): the schema is read before the module has loaded');
  return current;
}
