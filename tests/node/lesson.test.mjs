// The lesson link (www/lessonplayer.js, parseLessonHash): a name is a file of www/lessons/, a relative
// path stays on the page's site and below the page, and anything else is refused with the reason.
//   node --test tests/node/

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { parseLessonHash, isLessonHash } from '../../www/lessonplayer.js';

const PAGE = 'https://course.example/lab/www/index.html';

test('a lesson name and a relative path resolve next to the page', () => {
  assert.deepEqual(parseLessonHash('lesson=paper&step=4', PAGE), { id: 'paper', url: 'https://course.example/lab/www/lessons/paper.json', step: 4 });
  assert.deepEqual(parseLessonHash('lesson=week3%2Fpoles.json', PAGE), { id: 'week3/poles.json', url: 'https://course.example/lab/www/week3/poles.json', step: 1 });
  assert.deepEqual(parseLessonHash('step=2&lesson=local', PAGE), { id: 'local', url: null, step: 2 });
  assert.equal(isLessonHash('lesson=paper'), true);
  assert.equal(isLessonHash('preset=b&experiment.noiseScale=10'), false);
});

test('links that leave the site or the page, or are malformed, are refused with the reason', () => {
  for (const [hash, why] of [
    ['lesson=https%3A%2F%2Fevil.example%2Fl.json', /neither a lesson name nor a relative path/],
    ['lesson=%2F%2Fevil.example%2Fl.json', /neither/],
    ['lesson=..%2F..%2Fsecret.json', /neither/],
    ['lesson=a%2F.%2Fb.json', /neither/],
    ['lesson=%2Fabs.json', /neither/],
    ['lesson=notes.txt', /neither/],
    ['lesson=Paper', /neither/],
    ['lesson=paper&step=0', /step must be a whole number/],
    ['lesson=paper&step=1e3', /step must be a whole number/],
    ['lesson=paper&lesson=other', /set twice/],
    ['lesson=paper&preset=b', /not part of a lesson link/],
    ['lesson=%E0%A4', /not correctly encoded/],
    ['step=2', /lesson is empty/],
  ]) {
    assert.throws(() => parseLessonHash(hash, PAGE), why, hash);
  }
});
