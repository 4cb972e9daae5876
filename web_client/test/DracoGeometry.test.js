// Draco decoding with three's examples/jsm/libs/draco decoder under node, on fixtures written by
// the server's own protocol library (testkit/fixtures/make_fixtures.cc): the served mesh with its
// frame order, the skin basis, and frame payloads of residuals of the skin's linear blend.
import test from 'node:test';
import assert from 'node:assert/strict';
import { DracoGeometryDecoder } from '../js/net/DracoGeometry.js';
import { instantiateDraco } from '../js/net/FrameDecoding.js';
import { applySkinFrame, parseSkinBasis } from '../js/net/SkinBasis.js';
import { fixture, fixtureInfo, dracoWrapperSource, dracoWasm } from '../testkit/helpers.js';

const info = fixtureInfo();
const decoder = new DracoGeometryDecoder(await instantiateDraco(dracoWrapperSource(), dracoWasm()));
const count = info.grid.positions.length / 3;

// Quantization to b bits over a range R puts a coordinate at most R / (2^b - 1) / 2 (the grid's
// max_error) from its value; allow float32 rounding of coordinates below 4 on top.
const bound = info.grid.step / 2 + 1e-6;

function near(actual, expected) {
  assert.equal(actual.length, expected.length);
  for (let i = 0; i < expected.length; i++) {
    assert.ok(Math.abs(actual[i] - expected[i]) <= bound,
      `coordinate ${i}: ${actual[i]} vs ${expected[i]}`);
  }
}

test('MeshDecodesPositionsFacesAndFrameOrder', () => {
  const { positions, indices, frameOrder } = decoder.decodeMesh(fixture(info.grid.file));
  assert.deepEqual([...indices], info.grid.indices);
  assert.deepEqual([...frameOrder], info.grid.order);
  near(positions, info.grid.positions);
});

test('MeshWithoutFrameOrderHasNone', () => {
  assert.equal(decoder.decodeMesh(fixture(info.grid.plain)).frameOrder, null);
});

const skin = parseSkinBasis(fixture(info.skin.file).slice().buffer);

function applied(rest, frameOrder, residuals, joints, withSkin = skin) {
  return applySkinFrame(rest, frameOrder, residuals, info.grid.step, withSkin, joints,
    new Float32Array(3 * count));
}

test('FrameDecodesToThePosedPositionsWithinTheQuantizationBound', () => {
  // Any reordering (frame order vs vertex order), axis swap or prediction differing from the
  // server's (protocol/src/skin_prediction.h) would be off by steps, far beyond the bound.
  const { positions: rest, frameOrder } = decoder.decodeMesh(fixture(info.grid.file));
  const residuals = decoder.decodeDisplacements(fixture(info.frame.file), count);
  near(applied(rest, frameOrder, residuals, info.frame.joints), info.frame.positions);
});

test('FrameNeedsItsSkinAndItsOwnJointStatesToDecode', () => {
  // The turned layer is predicted by the blend of joint 1's motion: without the skin, or with
  // the joints at rest, the prediction differs, so the same residuals land elsewhere.
  const { positions: rest, frameOrder } = decoder.decodeMesh(fixture(info.grid.file));
  const residuals = decoder.decodeDisplacements(fixture(info.frame.file), count);
  const atRest = applied(rest, frameOrder, residuals, info.frame.rest_joints);
  const worstAtRest = Math.max(...info.frame.positions.map((p, i) => Math.abs(atRest[i] - p)));
  assert.ok(worstAtRest > 10 * bound, `worst error ${worstAtRest}`);
  const positions = applied(rest, frameOrder, residuals, info.frame.joints, null);
  const worst = Math.max(...info.frame.positions.map((p, i) => Math.abs(positions[i] - p)));
  assert.ok(worst > 10 * bound, `worst error ${worst}`);
});

test('DisplacementsDecodeIntoTheGivenBuffer', () => {
  const out = new Int32Array(count * 3);
  assert.equal(decoder.decodeDisplacements(fixture(info.frame.file), count, out), out);
  assert.ok(out.some((d) => d !== 0));
});

test('RestFrameMovesNoVertex', () => {
  // protocol/README.md section 6: frames count from the served mesh's own positions, so a
  // rest-pose frame is all zeros and decodes to the mesh exactly; no tolerance.
  const { positions: rest, frameOrder } = decoder.decodeMesh(fixture(info.grid.file));
  const residuals = decoder.decodeDisplacements(fixture(info.frame.rest), count);
  assert.ok(residuals.every((d) => d === 0));
  assert.deepEqual([...applied(rest, frameOrder, residuals, info.frame.rest_joints)], [...rest]);
});

test('PointCountDifferentFromTheHeaderIsRefused', () => {
  assert.throws(() => decoder.decodeDisplacements(fixture(info.frame.file), 5), /24 points/);
});

test('GarbageIsRefusedNotCrashed', () => {
  assert.throws(() => decoder.decodeDisplacements(new Uint8Array([1, 2, 3, 4, 5, 6, 7, 8]), 1),
    /Draco/);
});

test('PointCloudIsNotAMesh', () => {
  assert.throws(() => decoder.decodeMesh(fixture(info.frame.file)), /not a mesh/);
});

test('MeshIsNotAFramePayload', () => {
  assert.throws(() => decoder.decodeDisplacements(fixture(info.grid.file), count),
    /not a point cloud/);
});
