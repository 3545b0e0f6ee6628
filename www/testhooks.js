// What the browser tests need from the page and its workers, and only they: whether the page was
// opened with the test flag (`?test-hooks` in its URL, which tests/e2e/lib.mjs's server address
// carries; the page then installs window.ddpp and window.ddppOwnData, read-only views of its
// state with a few triggers such as a deliberate trap), and the deliberate trap itself. Without
// the flag neither object exists. A student who sets the flag gets the same views: they change
// no setting, and a trap only exercises the recovery the page has anyway.

/** True when the page was opened with `?test-hooks`. */
export function testHooksWanted() {
  try {
    return new URLSearchParams(globalThis.location?.search ?? '').has('test-hooks');
  } catch {
    return false;
  }
}

/** Address far outside any module's memory (which is far smaller than 4 GiB). */
const OUTSIDE = 0xfffffff0;

/**
 * Makes a module instance trap on purpose, for the recovery tests: `raw` is the instance's raw
 * WebAssembly exports (what the glue's init resolves to; engine.js rawExportsOf), and an object
 * of it is freed at an address outside its memory, which the engine stops with a
 * WebAssembly.RuntimeError ("memory access out of bounds"), the same kind of failure as a Rust
 * panic. The instance is dead afterwards, as after any trap. No export of the module does this:
 * the shipped package has no test hook.
 */
export function trapInstance(raw) {
  const free = raw ? Object.keys(raw).find((k) => /^__wbg_\w+_free$/.test(k)) : undefined;
  if (!free) throw new Error('internal error (please report): no module instance to trap');
  raw[free](OUTSIDE, 0);
  throw new Error('internal error (please report): the deliberate trap did not trap');
}
