// The page's side of the painted regions (protocol/README.md 3.1 `regions`): a stroke moves
// vertices between regions without listing any twice, an erase drops them, the skeleton
// document carries only the paint of joints it still has, and parseSkeleton reads the field.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { paintedRegionsAfter, paintedRegionsDocument, parseSkeleton } from '../js/net/Protocol.js';

test('a stroke moves its vertices into the joint and out of every other region', () => {
  const before = [{ joint: 'a', vertices: [1, 2, 3] }, { joint: 'b', vertices: [7] }];
  assert.deepEqual(paintedRegionsAfter(before, 'b', [3, 5]),
    [{ joint: 'a', vertices: [1, 2] }, { joint: 'b', vertices: [3, 5, 7] }]);
  assert.deepEqual(paintedRegionsAfter(before, 'c', [7]),
    [{ joint: 'a', vertices: [1, 2, 3] }, { joint: 'c', vertices: [7] }]);
  assert.deepEqual(before, [{ joint: 'a', vertices: [1, 2, 3] }, { joint: 'b', vertices: [7] }]);
});

test('an erase drops the vertices, and a region left empty', () => {
  const before = [{ joint: 'a', vertices: [1, 2] }, { joint: 'b', vertices: [7] }];
  assert.deepEqual(paintedRegionsAfter(before, null, [7, 2, 9]), [{ joint: 'a', vertices: [1] }]);
});

test('the skeleton document keeps the paint of the joints it has', () => {
  const skeleton = { joints: [{ id: 'a' }], regions: [{ joint: 'a', vertices: [1] },
    { joint: 'gone', vertices: [2] }] };
  assert.deepEqual(paintedRegionsDocument(skeleton), [{ joint: 'a', vertices: [1] }]);
  assert.deepEqual(paintedRegionsDocument({ joints: [] }), []);
});

test('parseSkeleton reads regions and refuses a joint it lacks or a bad vertex', () => {
  const doc = { joints: [{ id: 'a', position: [0, 0, 0] }], segments: [] };
  assert.deepEqual(parseSkeleton(doc).regions, []);
  assert.deepEqual(parseSkeleton({ ...doc, regions: [{ joint: 'a', vertices: [4, 5] }] }).regions,
    [{ joint: 'a', vertices: [4, 5] }]);
  assert.throws(() => parseSkeleton({ ...doc, regions: [{ joint: 'x', vertices: [1] }] }),
    /no joint/);
  assert.throws(() => parseSkeleton({ ...doc, regions: [{ joint: 'a', vertices: [1.5] }] }),
    /integer/);
});
