// Offline use and the fitting embed, in node: www/precache.js is what scripts/precache.mjs
// writes for the tree; it lists every file the page references (index.html, the manifest's
// icons, each module's imports, workers and the glue's .wasm), and a new stamp gives a new
// version; and the embedded page's side of the sizing exchange (www/embedsize.js) accepts
// only an exact request from its parent's real origin.   node --test tests/node/

import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { manifest, render, EXCLUDED } from '../../scripts/precache.mjs';
import { acceptRequest, sizeMessage, exactly, MAX_HEIGHT } from '../../www/embedsize.js';

const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');
const read = (f) => fs.readFileSync(path.join(ROOT, f), 'utf8');

test('www/precache.js is what scripts/precache.mjs writes for the files of www/ and pkg/ (else: node scripts/precache.mjs --write)', () => {
  assert.equal(read('www/precache.js'), render(manifest(ROOT)));
});

/** Every file (from the site root) that `file` names: src/href, imports, workers, URLs relative to import.meta.url. */
function references(file) {
  const text = read(file);
  const dir = path.posix.dirname(file);
  const out = [];
  const add = (ref) => {
    if (/^(data:|https?:|#|blob:)/.test(ref)) return;
    out.push(path.posix.normalize(path.posix.join(dir, ref.split(/[?#]/)[0])));
  };
  const patterns = file.endsWith('.html')
    ? [/\b(?:src|href)="([^"]+)"/g]
    : file.endsWith('.webmanifest')
      ? [/"src": "([^"]+)"/g]
      : [/\bfrom '(\.{1,2}\/[^']+)'/g, /\bimport\('(\.{1,2}\/[^']+)'\)/g, /new URL\('([^']+)', import\.meta\.url\)/g, /const GLUE = '([^']+)'/g];
  for (const re of patterns) for (const m of text.matchAll(re)) add(m[1]);
  return out;
}

test('the manifest lists every file the page references, and the own-data module as cached on first use', () => {
  const m = manifest(ROOT);
  const listed = new Set([...m.files, ...m.lazy].map(([f]) => f));
  const sources = ['www/index.html', 'www/manifest.webmanifest', ...m.files.map(([f]) => f).filter((f) => f.endsWith('.js')), ...m.lazy.map(([f]) => f).filter((f) => f.endsWith('.js'))];
  const missing = [];
  let count = 0;
  for (const src of sources) {
    for (const ref of references(src)) {
      count += 1;
      if (!listed.has(ref) && !EXCLUDED.includes(ref)) missing.push(`${ref} (named by ${src})`);
    }
  }
  assert.deepEqual(missing, []);
  assert.ok(count > 40, `only ${count} references found: the scan is broken`);
  for (const f of ['www/worker.js', 'www/plantworker.js', 'www/ownworker.js', 'pkg/ddpp.js', 'pkg/ddpp_bg.wasm', 'www/offline.js']) assert.ok(m.files.some(([g]) => g === f), `${f} not precached`);
  assert.deepEqual(m.lazy.map(([f]) => f), ['pkg/ddpp_own.js', 'pkg/ddpp_own_bg.wasm']);
  for (const f of EXCLUDED) assert.ok(!listed.has(f), `${f} is listed`);
  for (const [f, d] of [...m.files, ...m.lazy]) assert.match(d, /^[0-9a-f]{64}$/, f);
});

test('a new pkg/stamp.json, or any changed page file, gives a new version', () => {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'ddpp-precache-'));
  try {
    for (const d of ['www', 'pkg']) fs.cpSync(path.join(ROOT, d), path.join(dir, d), { recursive: true });
    const v0 = manifest(dir).version;
    assert.equal(v0, manifest(ROOT).version);
    const stamp = path.join(dir, 'pkg', 'stamp.json');
    fs.writeFileSync(stamp, fs.readFileSync(stamp, 'utf8').replace(/"inputs": "(.)/, (_, c) => `"inputs": "${c === '0' ? '1' : '0'}`));
    const v1 = manifest(dir).version;
    assert.notEqual(v1, v0);
    fs.appendFileSync(path.join(dir, 'www', 'samples', 'rig.json'), ' ');
    const m2 = manifest(dir);
    assert.notEqual(m2.version, v1);
    assert.notEqual(m2.files.find(([f]) => f === 'www/samples/rig.json')[1], manifest(ROOT).files.find(([f]) => f === 'www/samples/rig.json')[1]);
  } finally {
    fs.rmSync(dir, { recursive: true, force: true });
  }
});

test('embedsize: a request is accepted only from the parent window, from a real http(s) origin, with exactly its keys', () => {
  const parent = {};
  const self = {};
  const good = { type: 'ddpp-embed', version: 1, request: 'size' };
  const ev = (data, over = {}) => ({ source: parent, origin: 'https://course.example.org', data, ...over });
  assert.equal(acceptRequest(ev(good), parent, self), 'https://course.example.org');
  assert.equal(acceptRequest(ev(good, { origin: 'http://127.0.0.1:9000' }), parent, self), 'http://127.0.0.1:9000');
  assert.equal(acceptRequest(ev(good, { source: {} }), parent, self), null, 'another window');
  assert.equal(acceptRequest(ev(good), self, self), null, 'not in a frame');
  for (const origin of ['null', '', 'file://', 'https://a.org/path', 'javascript:alert(1)', undefined]) assert.equal(acceptRequest(ev(good, { origin }), parent, self), null, `origin ${origin}`);
  for (const data of [null, 'size', [good], { ...good, extra: 1 }, { ...good, version: 2 }, { ...good, request: 'height' }, { type: 'ddpp-embed', version: 1 },
    JSON.parse('{"type":"ddpp-embed","version":1,"__proto__":{"request":"size"}}'), Object.assign(Object.create({ polluted: true }), good)]) {
    assert.equal(acceptRequest(ev(data), parent, self), null, `data ${JSON.stringify(data)}`);
  }
});

test('embedsize: the size message has exactly {type, version, height} with a whole, clamped height', () => {
  assert.deepEqual(sizeMessage(812.2), { type: 'ddpp-embed', version: 1, height: 813 });
  assert.deepEqual(sizeMessage(1e9), { type: 'ddpp-embed', version: 1, height: MAX_HEIGHT });
  assert.deepEqual(sizeMessage(-5), { type: 'ddpp-embed', version: 1, height: 0 });
  assert.deepEqual(sizeMessage(NaN), { type: 'ddpp-embed', version: 1, height: 0 });
  assert.equal(exactly({ a: 1 }, { a: (v) => v === 1 }), true);
  assert.equal(exactly({ a: 1, b: 2 }, { a: (v) => v === 1 }), false);
});
