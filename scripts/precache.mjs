#!/usr/bin/env node
// The offline manifest of the page: www/precache.js lists every file the page needs (path and
// SHA-256), and the version the service worker (www/sw.js) caches them under. The version is a
// SHA-256 of pkg/stamp.json, of www/sw.js and of every listed file, so a new pkg/ (a new stamp)
// or any changed page file gives a new version, and www/precache.js changes with it: that byte change is what
// makes the browser install the new service worker (docs/deploy.md, "Offline use").
//
//   node scripts/precache.mjs --write   (after changing www/ or pkg/; scripts/build.sh runs it)
//   node scripts/precache.mjs --check   (exit 1 with the reason when www/precache.js is stale)
//
// Listed: every file under www/ except the service worker's own scripts (the browser fetches and
// updates those itself) and the course page's sizing script; the lab module (pkg/ddpp.js and its
// .wasm), precached; the own-data module (pkg/ddpp_own*), "lazy": cached on first use.

import crypto from 'node:crypto';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
/** Under www/ but not for the page: the service worker and its manifest, the parent page's script. */
export const EXCLUDED = ['www/sw.js', 'www/precache.js', 'www/embed-parent.js'];
/** The lab module: fetched at every start. */
export const PKG_PRECACHE = ['pkg/ddpp.js', 'pkg/ddpp_bg.wasm'];
/** The own-data module: loaded when the Own data tab is used, cached then. */
export const PKG_LAZY = ['pkg/ddpp_own.js', 'pkg/ddpp_own_bg.wasm'];
const OUT = 'www/precache.js';

/** Every file under `dir` (relative to `root`, with '/' separators), sorted. */
function walk(root, dir) {
  const out = [];
  for (const e of fs.readdirSync(path.join(root, dir), { withFileTypes: true })) {
    const rel = `${dir}/${e.name}`;
    if (e.name.startsWith('.')) continue;
    if (e.isDirectory()) out.push(...walk(root, rel));
    else out.push(rel);
  }
  return out.sort();
}

const sha256 = (bytes) => crypto.createHash('sha256').update(bytes).digest('hex');

/** The manifest for the tree at `root`: {version, stamp, files: [[path, sha256]], lazy: [[path, sha256]]}. */
export function manifest(root = ROOT) {
  const entry = (f) => [f, sha256(fs.readFileSync(path.join(root, f)))];
  const files = [...walk(root, 'www').filter((f) => !EXCLUDED.includes(f)), ...PKG_PRECACHE].map(entry);
  const lazy = PKG_LAZY.map(entry);
  const stampBytes = fs.readFileSync(path.join(root, 'pkg', 'stamp.json'));
  const stamp = JSON.parse(stampBytes.toString('utf8')).inputs;
  const h = crypto.createHash('sha256');
  h.update(stampBytes);
  // The worker's own code too: a new sw.js caches under a name of its own.
  h.update(fs.readFileSync(path.join(root, 'www', 'sw.js')));
  for (const [f, d] of [...files, ...lazy]) h.update(`${f}\0${d}\n`);
  return { version: h.digest('hex').slice(0, 16), stamp: String(stamp).slice(0, 16), files, lazy };
}

/** The text of www/precache.js for `m`. */
export function render(m) {
  const rows = (list) => list.map(([f, d]) => `    [${JSON.stringify(f)}, ${JSON.stringify(d)}],`).join('\n');
  return `// Written by scripts/precache.mjs --write from the files it lists; do not edit by hand.
// The service worker (sw.js) caches these files under this version (docs/deploy.md, "Offline use").
self.DDPP_PRECACHE = {
  version: ${JSON.stringify(m.version)},
  stamp: ${JSON.stringify(m.stamp)},
  files: [
${rows(m.files)}
  ],
  lazy: [
${rows(m.lazy)}
  ],
};
`;
}

if (process.argv[1] && path.resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  const mode = process.argv[2];
  const text = render(manifest());
  const file = path.join(ROOT, OUT);
  if (mode === '--write') {
    fs.writeFileSync(file, text);
    const m = manifest();
    console.log(`[precache] ${OUT}: version ${m.version}, ${m.files.length} files precached, ${m.lazy.length} cached on first use`);
  } else if (mode === '--check') {
    const now = fs.existsSync(file) ? fs.readFileSync(file, 'utf8') : '';
    if (now !== text) {
      console.error(`${OUT} is stale: the files under www/ or pkg/ changed since it was written.\nRewrite it with  node scripts/precache.mjs --write  and commit it (the service worker caches what it lists).`);
      process.exit(1);
    }
    console.log(`[precache] ${OUT} matches www/ and pkg/`);
  } else {
    console.error('usage: node scripts/precache.mjs --write | --check');
    process.exit(2);
  }
}
