// The page's service worker (registered by offline.js, scope www/): it keeps the page and the
// lab module in one cache per version, so that after one visit the page starts without the
// network. precache.js (written by scripts/precache.mjs) lists the files and their SHA-256 and
// names the version; a new pkg/ or page file gives a new precache.js, and the browser then
// installs a new copy of this worker next to the old one.
//
// - Install: every listed file goes into the cache "ddpp <scope> <version>", checked against its
//   SHA-256. A file the previous version's cache holds with the same digest is copied from it, so
//   an update downloads only what changed. Any missing or mismatching file fails the install: the
//   previous version stays in charge, whole, and the browser retries on a later visit.
// - Fetch: a request for a listed file (query ignored: engine.js re-imports ?instance=N) is
//   answered from this version's cache only, so one worker never mixes two versions' files. A
//   "lazy" file (the own-data module) is fetched on first use and cached only when its digest
//   is this version's; otherwise it is refused (the server holds a newer version: the page
//   gets it after the update). Anything unlisted goes to the network untouched.
// - Activate: the caches of other versions of this scope are deleted. A new version waits until
//   the page asks it to take over (offline.js does at the next load, when no other tab uses the
//   old one), so a running lecture never switches version under its feet.

/* global DDPP_PRECACHE */
importScripts('precache.js');

const M = DDPP_PRECACHE;
const SCOPE = self.registration.scope;
const PREFIX = `ddpp ${SCOPE} `;
const CACHE = `${PREFIX}${M.version}`;
const ROOT = new URL('../', self.location.href);
const DIGEST_HEADER = 'x-ddpp-sha256';

/** URL (no query) → {url, sha, lazy}; a directory's URL also maps to its index.html. */
const ENTRIES = new Map();
for (const [list, lazy] of [[M.files, false], [M.lazy, true]]) {
  for (const [file, sha] of list) {
    const url = new URL(file, ROOT).href;
    const entry = { url, sha, lazy };
    ENTRIES.set(url, entry);
    if (url.endsWith('/index.html')) ENTRIES.set(url.slice(0, -'index.html'.length), entry);
  }
}

/** Lower-case hex of an ArrayBuffer. */
function hex(buffer) {
  return [...new Uint8Array(buffer)].map((b) => b.toString(16).padStart(2, '0')).join('');
}

/** A cacheable copy of `res` whose body has the SHA-256 `sha`; throws when it has another. */
async function verified(res, entry) {
  if (!res.ok) throw new Error(`${entry.url}: HTTP ${res.status}`);
  const body = await res.arrayBuffer();
  const got = hex(await crypto.subtle.digest('SHA-256', body));
  if (got !== entry.sha) throw new Error(`${entry.url}: SHA-256 ${got.slice(0, 12)}…, version ${M.version} lists ${entry.sha.slice(0, 12)}…`);
  const headers = new Headers();
  const type = res.headers.get('content-type');
  if (type) headers.set('content-type', type);
  headers.set(DIGEST_HEADER, entry.sha);
  return new Response(body, { status: 200, statusText: 'OK', headers });
}

/** The response for `entry` cached by another version with the same digest, or null. */
async function fromOtherVersion(entry, others) {
  for (const name of others) {
    const hit = await (await caches.open(name)).match(entry.url);
    if (hit && hit.headers.get(DIGEST_HEADER) === entry.sha) return hit;
  }
  return null;
}

/** This scope's caches of other versions. */
async function otherCaches() {
  return (await caches.keys()).filter((k) => k.startsWith(PREFIX) && k !== CACHE);
}

/** Fills this version's cache: every precached file, and the lazy ones other versions hold. */
async function precache() {
  const cache = await caches.open(CACHE);
  const others = await otherCaches();
  const unique = [...new Set(ENTRIES.values())];
  try {
    await Promise.all(unique.map(async (entry) => {
      const have = await cache.match(entry.url);
      if (have && have.headers.get(DIGEST_HEADER) === entry.sha) return;
      const old = await fromOtherVersion(entry, others);
      if (old) return cache.put(entry.url, old);
      if (entry.lazy) return undefined;
      const res = await fetch(entry.url, { cache: 'reload', credentials: 'same-origin' });
      return cache.put(entry.url, await verified(res, entry));
    }));
  } catch (e) {
    // The name is this worker's alone (the version covers sw.js), so no other worker uses it.
    await caches.delete(CACHE);
    throw e;
  }
}

self.addEventListener('install', (event) => event.waitUntil(precache()));

self.addEventListener('activate', (event) => event.waitUntil((async () => {
  await Promise.all((await otherCaches()).map((k) => caches.delete(k)));
  await self.clients.claim();
})()));

/** The answer to a request for `entry`: from this version's cache, or fetched, checked and cached. */
async function respond(entry) {
  const cache = await caches.open(CACHE);
  const hit = await cache.match(entry.url);
  if (hit) return hit;
  let res;
  try {
    res = await fetch(entry.url, { cache: 'reload', credentials: 'same-origin' });
  } catch (e) {
    return Response.error(); // offline and not cached: as the network would fail
  }
  try {
    const copy = await verified(res, entry);
    await cache.put(entry.url, copy.clone());
    return copy;
  } catch (e) {
    // The server holds another version of this file than this worker's: serving it would mix
    // versions. The update check finds the new version; until then the request fails.
    self.registration.update().catch(() => {});
    return new Response(`ddpp: ${e.message}; reload the page once the update is ready`, { status: 503, headers: { 'content-type': 'text/plain; charset=utf-8' } });
  }
}

self.addEventListener('fetch', (event) => {
  const request = event.request;
  if (request.method !== 'GET') return;
  const url = new URL(request.url);
  url.search = '';
  url.hash = '';
  const entry = ENTRIES.get(url.href);
  if (entry) event.respondWith(respond(entry));
});

/** The number of windows of this scope (controlled or not). */
async function windowsInScope() {
  const all = await self.clients.matchAll({ type: 'window', includeUncontrolled: true });
  return all.filter((c) => c.url.startsWith(SCOPE)).length;
}

/**
 * How long a window that is going away may still be listed (a reload's outgoing document, a tab
 * just closed). While one lingers the answer waits, so the switch to a new version can come up
 * to this long after the page has drawn its results; 2 s was too short on a loaded machine.
 */
const SETTLE_MS = 5000;

/**
 * The number of windows of this scope once the ones going away are gone: counted again every
 * 100 ms while more than one is listed, for at most SETTLE_MS. A reload lists the outgoing
 * document beside the incoming one for a moment, and a closed tab's window is released on the
 * browser's own time; a tab that stays open is still counted at the end.
 */
async function settledWindows() {
  const end = Date.now() + SETTLE_MS;
  let windows = await windowsInScope();
  while (windows > 1 && Date.now() < end) {
    await new Promise((resolve) => { setTimeout(resolve, 100); });
    windows = await windowsInScope();
  }
  return windows;
}

// Messages from offline.js, each with a MessageChannel port for the answer:
//   {type: 'ddpp-sw', request: 'version'}   → {version, stamp, state}
//   {type: 'ddpp-sw', request: 'activate'}  → {activating: true} (this worker takes over) or
//                                              {activating: false, windows} (other tabs use the old one)
self.addEventListener('message', (event) => {
  const d = event.data;
  const port = event.ports[0];
  if (!port || d === null || typeof d !== 'object' || Array.isArray(d)) return;
  const keys = Object.keys(d);
  if (keys.length !== 2 || d.type !== 'ddpp-sw' || !['version', 'activate'].includes(d.request)) return;
  if (d.request === 'version') {
    port.postMessage({ version: M.version, stamp: M.stamp, state: self.serviceWorker ? self.serviceWorker.state : '' });
    return;
  }
  event.waitUntil((async () => {
    const windows = await settledWindows();
    if (windows <= 1) {
      await self.skipWaiting();
      port.postMessage({ activating: true, windows });
    } else {
      port.postMessage({ activating: false, windows });
    }
  })());
});
