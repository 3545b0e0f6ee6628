// Field paths of the configuration ("experiment.noiseStd[2]"), as the Rust errors name them.

/** Splits "a.b[2].c" into ['a', 'b', 2, 'c']. */
export function splitPath(path) {
  const out = [];
  for (const part of path.split('.')) {
    const m = /^([^[\]]*)((?:\[\d+\])*)$/.exec(part);
    if (!m) throw new Error(`bad path "${path}"`);
    if (m[1]) out.push(m[1]);
    for (const idx of m[2].matchAll(/\[(\d+)\]/g)) out.push(Number(idx[1]));
  }
  return out;
}

/** The value at `path` in `obj`, or undefined. */
export function getPath(obj, path) {
  let cur = obj;
  for (const key of splitPath(path)) {
    if (cur === null || typeof cur !== 'object') return undefined;
    cur = cur[key];
  }
  return cur;
}

/** Sets the value at `path` in `obj`, creating objects on the way. */
export function setPath(obj, path, value) {
  const keys = splitPath(path);
  let cur = obj;
  keys.slice(0, -1).forEach((key, i) => {
    if (cur[key] === null || typeof cur[key] !== 'object') cur[key] = typeof keys[i + 1] === 'number' ? [] : {};
    cur = cur[key];
  });
  cur[keys.at(-1)] = value;
}

/** A deep copy of plain JSON data. */
export function clone(value) {
  return JSON.parse(JSON.stringify(value));
}

/** True when two plain JSON values are equal. */
export function sameJson(a, b) {
  return JSON.stringify(a) === JSON.stringify(b);
}
