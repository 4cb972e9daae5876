// Frame header and joint section parsing: every field read little-endian at its offset, and every
// header or joint record a decoder must not trust refused with a reason.
import test from 'node:test';
import assert from 'node:assert/strict';
import { parseFrameHeader, parseFrameJoints, FrameError, FRAME_HEADER_BYTES }
  from '../js/net/FrameHeader.js';
import { frameBytes } from '../testkit/helpers.js';

const payload = new Uint8Array([1, 2, 3, 4, 5]);

test('HeaderFieldsAreReadLittleEndianAtTheirOffsets', () => {
  const buffer = frameBytes({ frame: 0x01020304, editSeq: 77, vertexCount: 100000, payload,
    step: 0.125, skinVersion: 0x0a0b0c0d });
  const bytes = new Uint8Array(buffer);
  assert.deepEqual([...bytes.subarray(0, 4)], [0x54, 0x50, 0x46, 0x52]); // "TPFR"
  assert.equal(bytes[8], 0x04); // low byte first
  const header = parseFrameHeader(buffer);
  assert.deepEqual(header, {
    version: 5, codec: 4, frame: 0x01020304, editSeq: 77, vertexCount: 100000, jointCount: 0,
    payloadOffset: FRAME_HEADER_BYTES, payloadLength: payload.byteLength, step: 0.125,
    skinVersion: 0x0a0b0c0d,
  });
  assert.deepEqual([...bytes.subarray(40, 44)], [0x0d, 0x0c, 0x0b, 0x0a]);
});

test('StepIsTheLittleEndianDoubleAtOffset24', () => {
  const bytes = new Uint8Array(frameBytes({ frame: 1, editSeq: 0, vertexCount: 1, payload,
    step: 0.5 }));
  assert.deepEqual([...bytes.subarray(24, 32)], [0, 0, 0, 0, 0, 0, 0xe0, 0x3f]);
});

test('StepThatIsNotPositiveIsRefused', () => {
  for (const step of [0, -1, NaN, Infinity]) {
    assert.throws(() => parseFrameHeader(frameBytes({ frame: 1, editSeq: 0, vertexCount: 1,
      payload, step })), /step/);
  }
});

test('HeaderIsFortyFourBytes', () => {
  assert.equal(FRAME_HEADER_BYTES, 44);
  const header = parseFrameHeader(frameBytes({ frame: 1, editSeq: 0, vertexCount: 0,
    payload: new Uint8Array() }));
  assert.equal(header.payloadLength, 0);
});

test('ShortBufferIsRefused', () => {
  assert.throws(() => parseFrameHeader(new ArrayBuffer(43)), FrameError);
});

test('NonBinaryFrameIsRefused', () => {
  assert.throws(() => parseFrameHeader('TPFR'), /not binary/);
});

test('WrongMagicIsRefused', () => {
  const buffer = frameBytes({ frame: 1, editSeq: 0, vertexCount: 1, payload });
  new Uint8Array(buffer)[0] = 0x58;
  assert.throws(() => parseFrameHeader(buffer), /magic/);
});

test('UnknownVersionOrCodecIsRefused', () => {
  assert.throws(() => parseFrameHeader(frameBytes({ frame: 1, editSeq: 0, vertexCount: 1,
    payload, version: 3 })), /version 3/);
  assert.throws(() => parseFrameHeader(frameBytes({ frame: 1, editSeq: 0, vertexCount: 1,
    payload, codec: 2 })), /codec 2/);
});

test('PayloadLengthMustMatchTheBytesAfterTheHeader', () => {
  const buffer = frameBytes({ frame: 1, editSeq: 0, vertexCount: 1, payload });
  const truncated = buffer.slice(0, buffer.byteLength - 1);
  assert.throws(() => parseFrameHeader(truncated), /0 \+ 5 do not match/);
});

const joints = [
  { position: [0.1, -2.5e-7, 3], rotation: [0, 0, 0, 1], fixed: true },
  { position: [1 / 3, 2 / 3, -7.25], rotation: [0.5, -0.5, 0.5, 0.5], fixed: false },
];

test('JointStatesAreReadAsFloat64InSkeletonOrderWithThePayloadAfterThem', () => {
  const buffer = frameBytes({ frame: 1, editSeq: 0, vertexCount: 1, payload, joints });
  const header = parseFrameHeader(buffer);
  assert.equal(header.jointCount, 2);
  assert.equal(header.payloadOffset, FRAME_HEADER_BYTES + 120);
  assert.deepEqual(parseFrameJoints(buffer, header), joints); // float64: bit for bit
  assert.deepEqual([...new Uint8Array(buffer, header.payloadOffset)], [...payload]);
});

test('JointCountThatDisagreesWithTheJointBytesIsRefused', () => {
  const buffer = frameBytes({ frame: 1, editSeq: 0, vertexCount: 1, payload, joints });
  new DataView(buffer).setUint32(32, 3, true);
  assert.throws(() => parseFrameHeader(buffer), /120 joint bytes for 3 joints/);
});

test('TruncatedJointSectionIsRefused', () => {
  const buffer = frameBytes({ frame: 1, editSeq: 0, vertexCount: 1, payload: new Uint8Array(),
    joints });
  assert.throws(() => parseFrameHeader(buffer.slice(0, buffer.byteLength - 1)), /do not match/);
});

test('JointThatIsNotFiniteOrHasUnknownFlagsIsRefused', () => {
  const nan = frameBytes({ frame: 1, editSeq: 0, vertexCount: 1, payload,
    joints: [joints[0], { ...joints[1], position: [0, NaN, 0] }] });
  assert.throws(() => parseFrameJoints(nan, parseFrameHeader(nan)), /joint 1 is not finite/);
  const flags = frameBytes({ frame: 1, editSeq: 0, vertexCount: 1, payload,
    joints: [{ ...joints[0], flags: 2 }] });
  assert.throws(() => parseFrameJoints(flags, parseFrameHeader(flags)), /joint 0 has unknown flags/);
});
