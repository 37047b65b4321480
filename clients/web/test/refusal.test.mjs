// Tests where the Build view puts a server refusal: on the photo it names,
// under both photos for the pair, and only in the status line otherwise.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { ApiError } from '../api.js';
import { placeFailure } from '../refusal.js';

const refused = (view, detail) =>
  new ApiError(422, { type: '/problems/refused', status: 422, detail, refusal: 'no_face', view });

test('a refusal about one photo goes on that photo', () => {
  const p = placeFailure(refused('profile', 'no face found in the profile photo'), 'build failed');
  assert.deepEqual(p, {
    front: null,
    profile: 'no face found in the profile photo',
    status: 'build failed: no face found in the profile photo',
  });
  assert.equal(placeFailure(refused('front', 'x'), 'detection failed').front, 'x');
  assert.equal(placeFailure(refused('front', 'x'), 'detection failed').profile, null);
});

test('a refusal of the pair goes under both photos', () => {
  const text = 'the two photos do not look like one person (heights disagree)';
  const p = placeFailure(refused(null, text), 'point detection failed');
  assert.equal(p.front, text);
  assert.equal(p.profile, text);
});

test('other failures stay in the status line', () => {
  const tooBig = new ApiError(413, { status: 413, detail: 'front: 9000×9000 exceeds the limit' });
  assert.deepEqual(placeFailure(tooBig, 'build failed'), {
    front: null, profile: null, status: 'build failed: front: 9000×9000 exceeds the limit',
  });
  assert.equal(placeFailure(new Error('offline'), 'rebuild failed').status, 'rebuild failed: offline');
  assert.equal(placeFailure(new ApiError(502, null), 'x').status, 'x: HTTP 502');
});
