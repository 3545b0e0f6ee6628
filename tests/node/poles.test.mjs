// The pole maps' rules on their own (www/interact.js, www/damping.js): a real pole splits with
// the nearest real pole into a pair, a snapped pair reopens, a drag back to the axis closes the
// pair and puts the other pole back; a typed pair replaces the selected pole and its partner.

import test from 'node:test';
import assert from 'node:assert/strict';
import { movePole, partnerOf, splitPartnerOf } from '../../www/interact.js';
import { placePair, readDamping } from '../../www/damping.js';

const SNAP = 0.01;

test('a real pole dragged off the axis splits with the nearest other real pole', () => {
  const poles = [[0.2, 0], [0.5, 0], [0.6, 0], [0.8, 0]];
  assert.equal(splitPartnerOf(poles, 1), 2);
  assert.equal(splitPartnerOf(poles, 0), 1);
  const split = movePole(poles, 1, partnerOf(poles, 1), [0.45, 0.3], SNAP, splitPartnerOf(poles, 1));
  assert.deepEqual(split, [[0.2, 0], [0.45, 0.3], [0.45, -0.3], [0.8, 0]]);
  // dragged below the axis: the dragged pole is the lower one
  assert.deepEqual(movePole(poles, 1, -1, [0.45, -0.3], SNAP, 2), [[0.2, 0], [0.45, -0.3], [0.45, 0.3], [0.8, 0]]);
  // within the snap distance it moves along the axis and the other pole stays where it was
  assert.deepEqual(movePole(poles, 1, -1, [0.45, 0.005], SNAP, 2), [[0.2, 0], [0.45, 0], [0.6, 0], [0.8, 0]]);
  // without another real pole it stays on the axis
  const lone = [[0.5, 0], [0.3, 0.2], [0.3, -0.2]];
  assert.equal(splitPartnerOf(lone, 0), -1);
  assert.deepEqual(movePole(lone, 0, -1, [0.4, 0.3], SNAP, -1), [[0.4, 0], [0.3, 0.2], [0.3, -0.2]]);
});

test('a snapped pair is two equal real poles and reopens', () => {
  const pair = [[0.1, 0], [0.3, 0.2], [0.3, -0.2], [0.9, 0]];
  const snapped = movePole(pair, 1, partnerOf(pair, 1), [0.4, 0.004], SNAP);
  assert.deepEqual(snapped, [[0.1, 0], [0.4, 0], [0.4, 0], [0.9, 0]]);
  assert.equal(splitPartnerOf(snapped, 1), 2, 'the twin, not 0.1 or 0.9');
  assert.deepEqual(movePole(snapped, 1, -1, [0.35, 0.25], SNAP, splitPartnerOf(snapped, 1)), [[0.1, 0], [0.35, 0.25], [0.35, -0.25], [0.9, 0]]);
});

test('a typed pair replaces the selected pole and its conjugate or nearest real pole', () => {
  const z = [[0.8, 0.1], [0.8, -0.1]];
  assert.deepEqual(placePair([[0.2, 0], [0.5, 0], [0.6, 0], [0.8, 0]], 3, z), [[0.2, 0], [0.5, 0], [0.8, -0.1], [0.8, 0.1]]);
  assert.deepEqual(placePair([[0.2, 0], [0.3, 0.2], [0.3, -0.2], [0.9, 0]], 2, z), [[0.2, 0], [0.8, -0.1], [0.8, 0.1], [0.9, 0]]);
  assert.deepEqual(placePair([[0.2, 0], [0.3, 0]], -1, z), [[0.8, 0.1], [0.8, -0.1]]);
  assert.equal(placePair([[0.2, 0]], 0, z), null);
});

test('the ζ, ωn fields: ωn wins over a settling time; a missing or non-numeric value names its field', () => {
  assert.deepEqual(readDamping({ 'damping-zeta': '0.5', 'damping-wn': '2', 'damping-ts': '9' }), { zeta: 0.5, wn: 2, settling: undefined });
  assert.deepEqual(readDamping({ 'damping-zeta': '0.5', 'damping-wn': ' ', 'damping-ts': '4' }), { zeta: 0.5, wn: undefined, settling: 4 });
  assert.match(readDamping({ 'damping-zeta': '0.5x', 'damping-wn': '2' }).error.message, /^Damping ratio ζ must be a number \(got "0.5x"\)$/);
  assert.equal(readDamping({ 'damping-zeta': '0.5' }).error.id, 'damping-wn');
});
