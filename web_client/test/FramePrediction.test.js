// The codec 3 predictor's integer parts (protocol/README.md section 6.1); decoding a frame the
// server's library encoded is tested in DracoGeometry.test.js.
import test from 'node:test';
import assert from 'node:assert/strict';
import { rotationCandidates, restEdges } from '../js/net/FramePrediction.js';

test('CandidateZeroAndTheIdentityRotationPredictNoRotation', () => {
  const candidates = rotationCandidates([{ rotation: [0, 0, 0, 1] }]);
  assert.deepEqual([...candidates], new Array(18).fill(0));
});

test('QuarterTurnAboutZIsRoundedToUnitsOf2To14', () => {
  const h = Math.SQRT1_2;
  const a = [...rotationCandidates([{ rotation: [0, 0, h, h] }]).slice(9)];
  // R - I of x -> (-y, x, z), times 16384: the off-diagonal entries are exact.
  assert.deepEqual(a, [-16384, -16384, 0, 16384, -16384, 0, 0, 0, 0]);
});

test('CorruptRotationGivesBoundedIntegersAsTheServer', () => {
  // inf - inf in the matrix products: NaN taken as 0, everything clamped to [-1, 1].
  const a = rotationCandidates([{ rotation: [1e300, 1e300, 1e300, 1e300] }]);
  assert.ok([...a].every((v) => Number.isInteger(v) && Math.abs(v) <= 32768));
});

test('RestEdgesAreRoundedStepsBetweenConsecutivePointsOfTheOrder', () => {
  const rest = new Float32Array([0, 0, 0, 1, 0, 0, 1, 2, 0]);
  assert.deepEqual([...restEdges(rest, [2, 0, 1], 0.5)], [0, 0, 0, -2, -4, 0, 2, 0, 0]);
});
