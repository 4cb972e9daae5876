// Frame header parsing: every field read little-endian at its offset, and every header a decoder
// must not trust refused with a reason.
import test from 'node:test';
import assert from 'node:assert/strict';
import { parseFrameHeader, FrameError, FRAME_HEADER_BYTES } from '../js/net/FrameHeader.js';
import { frameBytes } from '../testkit/helpers.js';

const payload = new Uint8Array([1, 2, 3, 4, 5]);

test('HeaderFieldsAreReadLittleEndianAtTheirOffsets', () => {
  const buffer = frameBytes({ frame: 0x01020304, editSeq: 77, vertexCount: 100000, payload,
    step: 0.125 });
  const bytes = new Uint8Array(buffer);
  assert.deepEqual([...bytes.subarray(0, 4)], [0x54, 0x50, 0x46, 0x52]); // "TPFR"
  assert.equal(bytes[8], 0x04); // low byte first
  const header = parseFrameHeader(buffer);
  assert.deepEqual(header, {
    version: 2, codec: 2, frame: 0x01020304, editSeq: 77, vertexCount: 100000,
    payloadOffset: FRAME_HEADER_BYTES, payloadLength: payload.byteLength, step: 0.125,
  });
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

test('HeaderIsThirtyTwoBytes', () => {
  assert.equal(FRAME_HEADER_BYTES, 32);
  const header = parseFrameHeader(frameBytes({ frame: 1, editSeq: 0, vertexCount: 0,
    payload: new Uint8Array() }));
  assert.equal(header.payloadLength, 0);
});

test('ShortBufferIsRefused', () => {
  assert.throws(() => parseFrameHeader(new ArrayBuffer(31)), FrameError);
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
    payload, version: 1 })), /version 1/);
  assert.throws(() => parseFrameHeader(frameBytes({ frame: 1, editSeq: 0, vertexCount: 1,
    payload, codec: 1 })), /codec 1/);
});

test('PayloadLengthMustMatchTheBytesAfterTheHeader', () => {
  const buffer = frameBytes({ frame: 1, editSeq: 0, vertexCount: 1, payload });
  const truncated = buffer.slice(0, buffer.byteLength - 1);
  assert.throws(() => parseFrameHeader(truncated), /payload length 5/);
});
