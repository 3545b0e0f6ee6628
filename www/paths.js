// Field paths of the configuration ("experiment.noiseStd[2]"), as the Rust errors name them.
// Only own properties are read or written, and the keys that reach Object.prototype in
// JavaScript are refused, whatever the path's origin.

const FORBIDDEN = new Set(['__proto__', 'constructor', 'prototype']);

/** Splits "a.b[2].c" into ['a', 'b', 2, 'c']; throws for malformed paths and forbidden keys. */
export function splitPath(path) {
  const out = [];
  for (const part of path.split('.')) {
    const m = /^([A-Za-z0-9]*)((?:\[\d+\])*)$/.exec(part);
    if (!m) throw new Error(`bad path "${path}"`);
    if (m[1]) out.push(m[1]);
    for (const idx of m[2].matchAll(/\[(\d+)\]/g)) out.push(Number(idx[1]));
  }
  if (out.some((k) => FORBIDDEN.has(k))) throw new Error(`bad path "${path}"`);
  return out;
}

/** The value at `path` in `obj` (own properties only), or undefined. */
export function getPath(obj, path) {
  let cur = obj;
  for (const key of splitPath(path)) {
    if (cur === null || typeof cur !== 'object' || !Object.hasOwn(cur, key)) return undefined;
    cur = cur[key];
  }
  return cur;
}

/** Sets the value at `path` in `obj`, creating plain objects and arrays on the way (own properties only). */
export function setPath(obj, path, value) {
  const keys = splitPath(path);
  let cur = obj;
  keys.slice(0, -1).forEach((key, i) => {
    if (!Object.hasOwn(cur, key) || cur[key] === null || typeof cur[key] !== 'object') {
      Object.defineProperty(cur, key, { value: typeof keys[i + 1] === 'number' ? [] : {}, writable: true, enumerable: true, configurable: true });
    }
    cur = cur[key];
  });
  Object.defineProperty(cur, keys.at(-1), { value, writable: true, enumerable: true, configurable: true });
}

/** A deep copy of plain JSON data. */
export function clone(value) {
  return JSON.parse(JSON.stringify(value));
}

/** True when two plain JSON values are equal. */
export function sameJson(a, b) {
  return JSON.stringify(a) === JSON.stringify(b);
}
