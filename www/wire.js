// What the three worker protocols and their runners share (protocol.js, worker.js, studies.js:
// the studies; ownprotocol.js, ownworker.js, ownrunner.js: own data; plantprotocol.js,
// plantworker.js, plantrunner.js: the robot tab): reading a message's own properties, describing
// a bad value safely, errors as data, calling a user callback safely, and a worker's pause
// between two phases. No DOM, no timers, no module: it runs in the page, in the workers and in
// node.
//
// An error crosses as data, not as words: the module's Errors carry `code` ('invalid', 'data',
// 'no-solution', 'numerical', 'not-supported', 'internal'), and an input error the `field` it is
// about (`validation.tiltDeg`, `seeds`, `poles`) and the bad `value` its message quotes
// (src/wasm/mod.rs js_err). The checks written here in JavaScript throw the same shape
// (invalid()), every error reply copies it (errorReply()), and a page marks the control of
// `field` without reading the message.

/** Longest `field`, `code` or `value` an error reply carries (characters). */
const MAX_DATUM = 200;

/** True for a plain, non-null, non-array object. */
export function isObject(x) {
  return x !== null && typeof x === 'object' && !Array.isArray(x);
}

/** The own property `key` of `obj`, or undefined (never an inherited one). */
export function own(obj, key) {
  return isObject(obj) && Object.hasOwn(obj, key) ? obj[key] : undefined;
}

/** True for a whole number in [low, high]. */
export function isWhole(x, low, high) {
  return typeof x === 'number' && Number.isSafeInteger(x) && x >= low && x <= high;
}

/** A short, safe description of a value for an error message. */
export function describe(x) {
  if (typeof x === 'string') return JSON.stringify(x.length > 40 ? `${x.slice(0, 40)}…` : x);
  if (typeof x === 'number' || typeof x === 'boolean' || x === null || x === undefined) return String(x);
  if (Array.isArray(x)) return 'an array';
  return typeof x === 'object' ? 'an object' : `a ${typeof x}`;
}

/** The message of an exception (or of a string), as text. */
export function messageOf(e) {
  return typeof e?.message === 'string' ? e.message : String(e);
}

/**
 * An input error as the module makes one: an Error whose message is "`field` `what`", with
 * `code` 'invalid', `field` and (when given) `value`, the bad value as text.
 */
export function invalid(field, what, value) {
  return refusal(field, `${field} ${what}`, value);
}

/** An input error about `field` whose message says it in other words than "`field` …". */
export function refusal(field, message, value) {
  const e = new Error(message);
  e.code = 'invalid';
  e.field = field;
  if (value !== undefined) e.value = String(value).slice(0, MAX_DATUM);
  return e;
}

/** A string datum of an error (own property, bounded), or undefined. */
function datum(e, key) {
  let v;
  try {
    v = e !== null && (typeof e === 'object' || typeof e === 'function') && Object.hasOwn(e, key) ? e[key] : undefined;
  } catch {
    v = undefined;
  }
  return typeof v === 'string' ? v.slice(0, MAX_DATUM) : undefined;
}

/** The data of an error (`code`, `field`, `value`, those it has), for a reply or an outcome. */
export function errorData(e) {
  const out = {};
  for (const key of ['code', 'field', 'value']) {
    const v = datum(e, key);
    if (v !== undefined) out[key] = v;
  }
  return out;
}

/**
 * An error reply `{type: 'error', ...ids, reason, message, code?, field?, value?}`: `error` is
 * an exception (its message and data are taken) or a message.
 */
export function errorReplyOf(ids, reason, error) {
  return { type: 'error', ...ids, reason, message: messageOf(error), ...errorData(error) };
}

/** Reads the error data of a reply (own string properties only; anything else is dropped). */
export function readErrorData(message) {
  return errorData(isObject(message) ? message : null);
}

/**
 * The control an error's `field` names, from `controls` (pairs [field path, control id]): the
 * first whose path is the field itself or a prefix of it (`noiseStd` for `noiseStd[2]`,
 * `validation` for `validation.kind`). Null when none matches.
 */
export function controlOf(field, controls) {
  if (typeof field !== 'string' || field === '') return null;
  for (const [path, id] of controls) {
    if (field === path || field.startsWith(`${path}.`) || field.startsWith(`${path}[`)) return id;
  }
  return null;
}

/**
 * A function that calls a user callback with its arguments; an exception in the callback is
 * logged as "ddpp: `what` threw", not allowed to stop the runner that calls it.
 */
export function notifier(what) {
  return (callback, ...args) => {
    if (typeof callback !== 'function') return;
    try {
      callback(...args);
    } catch (e) {
      console.error(`ddpp: ${what} threw`, e);
    }
  };
}

/**
 * Resolves once the messages already queued for this worker (or page) have been handled: a task
 * of its own through a MessageChannel, without a timer's clamping. The workers pause with it
 * between two phases of a job, so that a newer request can drop the job in progress.
 */
export function nextTask() {
  return new Promise((resolve) => {
    const channel = new MessageChannel();
    channel.port1.onmessage = () => {
      channel.port1.close();
      resolve();
    };
    channel.port2.postMessage(null);
  });
}
