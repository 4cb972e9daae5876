// The skin basis of GET /skin, written by the server's protocol library (testkit/fixtures):
// parsed with every check, and the codec 4 prediction computed from it: the same integers as
// the server's, so the fixture frame decodes within the grid bound; corrupt bases refused.
import test from 'node:test';
import assert from 'node:assert/strict';
import { applySkinFrame, jointMotions, parseSkinBasis, SKIN_WEIGHT_ONE } from '../js/net/SkinBasis.js';
import { fixture, fixtureInfo } from '../testkit/helpers.js';

const info = fixtureInfo();
const bytes = () => fixture(info.skin.file).slice().buffer;

test('SkinBasisIsReadWithItsVersionOriginsAndWeightsSummingExactly', () => {
  const skin = parseSkinBasis(bytes());
  assert.equal(skin.version, info.skin.version);
  assert.equal(skin.vertexCount, 24);
  assert.deepEqual([...skin.origins], [0, 0, 0, 0.5, 0.5, 2.6]); // float64: exact
  for (let v = 0; v < 24; v++) {
    let sum = 0;
    for (let e = skin.offsets[v]; e < skin.offsets[v + 1]; e++) sum += skin.weight[e];
    assert.equal(sum, SKIN_WEIGHT_ONE, `vertex ${v}`);
  }
  // The upper layer's first two columns blend both joints (0.7 of joint 1, the largest first).
  assert.deepEqual([...skin.joint.subarray(skin.offsets[12], skin.offsets[13])], [1, 0]);
  // Rounded to 1/65535, the largest taking the remainder so the row sums exactly: within 1.
  assert.ok(Math.abs(skin.weight[skin.offsets[12]] - 0.7 * SKIN_WEIGHT_ONE) <= 1);
});

test('CorruptOrTruncatedSkinIsRefused', () => {
  const cases = [
    [(b) => b.slice(0, b.byteLength - 1), /length does not match/],
    [(b) => b.slice(0, 10), /shorter than its header/],
    [(b) => { new Uint8Array(b)[b.byteLength - 1] ^= 1; return b; }, /not the hash/],
    [(b) => { new Uint8Array(b)[0] = 0x58; return b; }, /bad magic/],
    [(b) => { new Uint8Array(b)[4] = 4; return b; }, /protocol version 4/],
  ];
  for (const [corrupt, why] of cases) assert.throws(() => parseSkinBasis(corrupt(bytes())), why);
});

test('RotationMatrixIsTheQuaternionsAsTheReadmeWritesIt', () => {
  const half = 0.2;
  const m = jointMotions([{ position: [1, 2, 3], rotation: [0, Math.sin(half), 0, Math.cos(half)] }],
    { origins: [4, 5, 6] });
  assert.ok(Math.abs(m[0] - Math.cos(2 * half)) < 1e-15);
  assert.ok(Math.abs(m[2] - Math.sin(2 * half)) < 1e-15);
  assert.ok(Math.abs(m[6] + Math.sin(2 * half)) < 1e-15);
  assert.deepEqual([...m.subarray(9)], [1, 2, 3, 4, 5, 6]);
});

test('AbsurdJointRecordsPredictZeroStepsInsteadOfOverflowing', () => {
  // Infinite or NaN predictions are 0 steps, as in C++: the residuals land at rest + r * step.
  const skin = parseSkinBasis(bytes());
  const rest = new Float32Array(info.grid.positions);
  const order = Uint32Array.from(info.grid.order);
  const residuals = new Int32Array(72).fill(1);
  const joints = [{ position: [1e308, 0, 0], rotation: [1e300, -1e300, 3, 1e200] },
    { position: [0, 0, 0], rotation: [1e300, 1e300, 1e300, 1e300] }];
  const out = applySkinFrame(rest, order, residuals, info.grid.step, skin, joints,
    new Float32Array(72));
  assert.ok(out.every(Number.isFinite));
  for (let i = 0; i < 72; i++) {
    assert.ok(Math.abs(out[i] - (rest[i] + info.grid.step)) < 1e-6, `coordinate ${i}`);
  }
});
