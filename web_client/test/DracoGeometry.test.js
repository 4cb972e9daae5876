// Draco decoding with three's examples/jsm/libs/draco decoder under node, on fixtures written by
// libdraco 1.5.5 the way the server encodes (fixtures/testkit/fixtures/make_fixtures.cc).
import test from 'node:test';
import assert from 'node:assert/strict';
import { DracoGeometryDecoder } from '../js/DracoGeometry.js';
import { instantiateDraco } from '../js/FrameDecoding.js';
import { fixture, fixtureInfo, dracoWrapperSource, dracoWasm } from '../testkit/helpers.js';

const info = fixtureInfo();
const decoder = new DracoGeometryDecoder(await instantiateDraco(dracoWrapperSource(), dracoWasm()));

// Quantization to b bits over a range R puts a coordinate at most R / (2^b - 1) / 2 from its
// value; allow a little float slack on top.
const pointsBound = info.points.range / (2 ** info.points.bits - 1) / 2 + 1e-6;

test('PointCloudDecodesInOrderWithinTheQuantizationBound', () => {
  const expected = info.points.positions;
  const positions = decoder.decodePositions(fixture(info.points.file), expected.length / 3);
  assert.equal(positions.length, expected.length);
  for (let i = 0; i < expected.length; i++) {
    assert.ok(Math.abs(positions[i] - expected[i]) <= pointsBound,
      `coordinate ${i}: ${positions[i]} vs ${expected[i]}`);
  }
});

test('PointCloudDecodesIntoTheGivenBuffer', () => {
  const count = info.points.positions.length / 3;
  const out = new Float32Array(count * 3);
  const result = decoder.decodePositions(fixture(info.points.file), count, out);
  assert.equal(result, out);
  assert.ok(Math.abs(out[3] - info.points.positions[3]) <= pointsBound);
});

test('PointCountDifferentFromTheHeaderIsRefused', () => {
  assert.throws(() => decoder.decodePositions(fixture(info.points.file), 5), /24 points/);
});

test('GarbageIsRefusedNotCrashed', () => {
  assert.throws(() => decoder.decodePositions(new Uint8Array([1, 2, 3, 4, 5, 6, 7, 8]), 1),
    /Draco/);
});

test('MeshDecodesPositionsAndFacesInOrder', () => {
  const { positions, indices } = decoder.decodeMesh(fixture(info.grid.file));
  assert.deepEqual([...indices], info.grid.indices);
  assert.equal(positions.length, info.points.positions.length);
  for (let i = 0; i < positions.length; i++) {
    assert.ok(Math.abs(positions[i] - info.points.positions[i]) <= pointsBound);
  }
});

test('RestMeshAndRestFrameOnOneGridDecodeToIdenticalPositions', () => {
  // protocol/README.md section 7: GET /mesh uses the frames' grid, so a rest-pose frame must not
  // move a single vertex; exact equality, no tolerance.
  const mesh = decoder.decodeMesh(fixture(info.grid.file)).positions;
  const frame = decoder.decodePositions(fixture(info.points.file), mesh.length / 3);
  assert.deepEqual([...frame], [...mesh]);
});

test('PointCloudIsNotAMesh', () => {
  assert.throws(() => decoder.decodeMesh(fixture(info.points.file)), /not a mesh/);
});
