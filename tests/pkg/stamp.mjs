// The stamp check must catch a stale or edited pkg/: copies what the check reads into a temporary
// tree, confirms it passes there, then changes a Rust source, a lock file and a built file in turn
// and expects a failure naming the reason each time. Run by scripts/test.sh.

import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');

/** Copies the inputs and outputs of the build into a fresh directory. */
function copyTree() {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'ddpp-stamp-'));
  for (const p of ['src', 'pkg', 'scripts/build.sh', 'scripts/pkg-stamp.mjs', 'scripts/package.json', 'scripts/package-lock.json', 'Cargo.toml', 'Cargo.lock']) {
    fs.cpSync(path.join(ROOT, p), path.join(dir, p), { recursive: true });
  }
  const opt = path.join(ROOT, 'scripts', 'node_modules');
  if (fs.existsSync(opt)) fs.symlinkSync(opt, path.join(dir, 'scripts', 'node_modules'));
  return dir;
}

/** Runs the check in `dir`; returns [exit code, stderr]. */
function check(dir) {
  try {
    execFileSync(process.execPath, [path.join(dir, 'scripts', 'pkg-stamp.mjs'), '--check'], { stdio: ['ignore', 'pipe', 'pipe'], encoding: 'utf8' });
    return [0, ''];
  } catch (e) {
    return [e.status, String(e.stderr)];
  }
}

let failed = 0;
const expect = (cond, what) => {
  console.log(`${cond ? 'ok    ' : 'FAILED'} ${what}`);
  if (!cond) failed += 1;
};

const cases = [
  ['an unchanged copy passes', () => {}, 0, ''],
  ['a changed Rust source is caught', (d) => fs.appendFileSync(path.join(d, 'src', 'lib.rs'), '\n// edited\n'), 1, 'sources or build settings changed'],
  ['a changed Cargo.lock is caught', (d) => fs.appendFileSync(path.join(d, 'Cargo.lock'), '\n'), 1, 'sources or build settings changed'],
  ['a hand-edited pkg/ddpp.js is caught', (d) => fs.appendFileSync(path.join(d, 'pkg', 'ddpp.js'), '\n'), 1, 'pkg/ddpp.js differs'],
  ['a missing stamp is caught', (d) => fs.rmSync(path.join(d, 'pkg', 'stamp.json')), 1, 'stamp.json is missing'],
];
for (const [name, change, code, reason] of cases) {
  const dir = copyTree();
  change(dir);
  const [got, err] = check(dir);
  expect(got === code && err.includes(reason), `${name} (exit ${got}${err ? `: ${err.split('\n')[0]}` : ''})`);
  fs.rmSync(dir, { recursive: true, force: true });
}
process.exit(failed ? 1 : 0);
