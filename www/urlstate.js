// The configuration in the URL hash, as the differences from the defaults, so that a course page
// can link one setting: `#preset=b`, or `#solver.method=ls&experiment.noiseScale=10`.
// Strings are written as they are, everything else (numbers, booleans, arrays, objects) as JSON.

import { clone, sameJson } from './paths.js';

/** Subtrees that may appear in a hash although the defaults do not have them. */
const OPTIONAL_PATHS = ['target.explicit'];

/** True for a plain object (not an array, not null). */
function isObject(v) {
  return v !== null && typeof v === 'object' && !Array.isArray(v);
}

/** The [path, value] pairs where `config` differs from `base`; arrays and new subtrees are single leaves. */
export function diffLeaves(base, config, prefix = '') {
  const out = [];
  for (const [key, value] of Object.entries(config)) {
    const path = prefix ? `${prefix}.${key}` : key;
    const b = base?.[key];
    if (isObject(value) && isObject(b)) out.push(...diffLeaves(b, value, path));
    else if (!sameJson(b, value)) out.push([path, value]);
  }
  return out;
}

/** Percent-encodes a hash component but keeps the characters JSON arrays need readable. */
function encodePart(s) {
  return encodeURIComponent(s).replace(/%5B/g, '[').replace(/%5D/g, ']').replace(/%2C/g, ',').replace(/%3A/g, ':');
}

/** The hash (without '#') for a configuration: the active preset alone, or the diff from the defaults. */
export function encodeHash(defaults, config, presetId) {
  if (presetId) return `preset=${encodePart(presetId)}`;
  return diffLeaves(defaults, config)
    .map(([path, value]) => `${encodePart(path)}=${encodePart(typeof value === 'string' ? value : JSON.stringify(value))}`)
    .join('&');
}

/** The value a hash entry sets, typed like the default it replaces; throws a message naming the path. */
function parseValue(path, text, current) {
  if (typeof current === 'string') return text;
  let v;
  try {
    v = JSON.parse(text);
  } catch {
    throw new Error(`the link sets ${path} to "${text}", which is not a valid value`);
  }
  const kind = (x) => (Array.isArray(x) ? 'array' : x === null ? 'null' : typeof x);
  if (current !== undefined && kind(v) !== kind(current)) {
    throw new Error(`the link sets ${path} to ${text}, but it must be a ${kind(current)}`);
  }
  return v;
}

/** Sets `path` in `config` from hash text; throws for settings the configuration does not have. */
function applyEntry(config, path, text) {
  const keys = path.split('.');
  const optional = OPTIONAL_PATHS.some((p) => path === p || path.startsWith(`${p}.`));
  let cur = config;
  for (const key of keys.slice(0, -1)) {
    if (!isObject(cur[key])) {
      if (!optional) throw new Error(`the link names an unknown setting "${path}"`);
      cur[key] = {};
    }
    cur = cur[key];
  }
  const last = keys.at(-1);
  if (!(last in cur) && !optional) throw new Error(`the link names an unknown setting "${path}"`);
  cur[last] = parseValue(path, text, cur[last]);
}

/** Decodes a location hash into {config, presetId}; throws an Error whose message says what is wrong. */
export function decodeHash(hash, defaults, presets) {
  const text = hash.replace(/^#/, '');
  const entries = text.split('&').filter(Boolean).map((part) => {
    const eq = part.indexOf('=');
    if (eq < 1) throw new Error(`the link has "${part}", which is not a setting=value pair`);
    try {
      return [decodeURIComponent(part.slice(0, eq)), decodeURIComponent(part.slice(eq + 1))];
    } catch {
      throw new Error(`the link has "${part}", which is not correctly encoded`);
    }
  });
  const presetEntry = entries.find(([k]) => k === 'preset');
  let config = clone(defaults);
  let presetId = null;
  if (presetEntry) {
    const p = presets.find((q) => q.id === presetEntry[1]);
    if (!p) throw new Error(`the link names preset "${presetEntry[1]}"; it must be one of ${presets.map((q) => q.id).join(', ')}`);
    config = clone(p.config);
    presetId = p.id;
  }
  const settings = entries.filter(([k]) => k !== 'preset');
  for (const [path, value] of settings) applyEntry(config, path, value);
  return { config, presetId: settings.length ? null : presetId };
}
