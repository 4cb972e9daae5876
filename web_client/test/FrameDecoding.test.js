// The frame worker's message protocol, driven without a Worker: init, the skin basis taken,
// frames decoded and transferred (or handed back when they name a skin it does not hold),
// buffers recycled, errors reported as messages (never thrown into the worker).
import test from 'node:test';
import assert from 'node:assert/strict';
import { FrameDecodingCore, instantiateDraco } from '../js/net/FrameDecoding.js';
import { fixture, fixtureInfo, dracoWrapperSource, dracoWasm, frameBytes } from '../testkit/helpers.js';

const info = fixtureInfo();
const count = info.grid.positions.length / 3;

async function readyCore(withSkin = true) {
  const sent = [];
  const core = new FrameDecodingCore((message, transfer) => sent.push({ message, transfer }),
    async (path) => {
      assert.equal(path, '/decoder/');
      return instantiateDraco(dracoWrapperSource(), dracoWasm());
    });
  await core.handle({ type: 'init', decoderPath: '/decoder/' });
  assert.deepEqual(sent.shift().message, { type: 'ready' });
  await core.handle({ type: 'mesh', id: 1, buffer: fixture(info.grid.file).buffer });
  assert.equal(sent.shift().message.type, 'mesh');
  if (withSkin) {
    await core.handle({ type: 'skin', buffer: fixture(info.skin.file).buffer });
    assert.deepEqual(sent.shift().message, { type: 'skin', version: info.skin.version });
  }
  return { core, sent };
}

function pointsFrame(frame, editSeq, skinVersion = info.skin.version) {
  return frameBytes({ frame, editSeq, vertexCount: count, payload: fixture(info.frame.file),
    joints: info.frame.joints, skinVersion });
}

test('FrameIsDecodedAndItsPositionsTransferred', async () => {
  const { core, sent } = await readyCore();
  await core.handle({ type: 'frame', buffer: pointsFrame(7, 3) });
  const [{ message, transfer }] = sent;
  assert.equal(message.type, 'frame');
  assert.equal(message.frame, 7);
  assert.equal(message.editSeq, 3);
  assert.equal(message.vertexCount, count);
  assert.equal(message.positions.length, count * 3);
  assert.ok(message.decodeMs >= 0);
  assert.deepEqual(transfer, [message.positions.buffer, message.normals.buffer]);
  // Every vertex (the upper layer turned by joint 1) within max_error + float32 rounding.
  for (let i = 0; i < 3 * count; i++) {
    assert.ok(Math.abs(message.positions[i] - info.frame.positions[i]) <= info.grid.step / 2 + 1e-6);
  }
  assert.deepEqual(message.joints, info.frame.joints);
  // The grid's first layer is flat in z up to the small x-dependent tilt: normals near +-z.
  assert.ok(Math.abs(message.normals[2]) > 0.99, `normal z ${message.normals[2]}`);
  assert.ok(message.bounds.radius > 0);
});

test('FrameNamingASkinTheWorkerDoesNotHoldIsHandedBackUndecoded', async () => {
  // Before any skin, or after the weights changed (another version): never decoded against the
  // wrong prediction; the frame comes back (transferred) for the main thread to send again.
  for (const [withSkin, version] of [[false, info.skin.version], [true, info.skin.version ^ 1]]) {
    const { core, sent } = await readyCore(withSkin);
    const buffer = pointsFrame(2, 2, version);
    await core.handle({ type: 'frame', buffer });
    const [{ message, transfer }] = sent;
    assert.equal(message.type, 'needSkin');
    assert.equal(message.version, version);
    assert.equal(message.buffer, buffer);
    assert.deepEqual(transfer, [buffer]);
  }
});

test('SkinThatIsCorruptOrOfAnotherMeshIsReported', async () => {
  const { core, sent } = await readyCore(false);
  const bytes = fixture(info.skin.file);
  bytes[bytes.length - 1] ^= 1;
  await core.handle({ type: 'skin', buffer: bytes.buffer });
  assert.equal(sent[0].message.type, 'skinError');
  assert.match(sent[0].message.message, /not the hash/);
});

test('RecycledBuffersAreReusedForTheNextFrame', async () => {
  const { core, sent } = await readyCore();
  const positions = new Float32Array(count * 3);
  const normals = new Float32Array(count * 3);
  await core.handle({ type: 'recycle', positions, normals });
  await core.handle({ type: 'frame', buffer: pointsFrame(1, 1) });
  assert.equal(sent[0].message.positions, positions);
  assert.equal(sent[0].message.normals, normals);
});

test('FrameOfAnotherVertexCountIsRefused', async () => {
  const { core, sent } = await readyCore();
  await core.handle({ type: 'frame', buffer: frameBytes({ frame: 1, editSeq: 0, vertexCount: 5,
    payload: fixture(info.frame.file) }) });
  assert.match(sent[0].message.message, /frame of 5 vertices for a mesh of 24/);
});

test('BadFrameIsReportedAsAMessage', async () => {
  const { core, sent } = await readyCore();
  await core.handle({ type: 'frame', buffer: new ArrayBuffer(10) });
  assert.equal(sent[0].message.type, 'frameError');
  assert.match(sent[0].message.message, /shorter than its header/);
});

test('FrameBeforeInitIsReported', async () => {
  const sent = [];
  const core = new FrameDecodingCore((message) => sent.push(message), async () => null);
  await core.handle({ type: 'frame', buffer: pointsFrame(1, 1) });
  assert.match(sent[0].message, /before the decoder was ready/);
});

test('DecoderThatFailsToLoadIsReported', async () => {
  const sent = [];
  const core = new FrameDecodingCore((message) => sent.push(message), async () => {
    throw new Error('HTTP 404');
  });
  await core.handle({ type: 'init', decoderPath: '/x/' });
  assert.deepEqual(sent, [{ type: 'failed', message: 'HTTP 404' }]);
});

test('RestMeshIsDecodedWithItsRequestId', async () => {
  const { core, sent } = await readyCore();
  await core.handle({ type: 'mesh', id: 5, buffer: fixture(info.grid.file).buffer });
  const { message, transfer } = sent[0];
  assert.equal(message.type, 'mesh');
  assert.equal(message.id, 5);
  assert.deepEqual([...message.indices], info.grid.indices);
  assert.equal(message.normals.length, message.positions.length);
  assert.equal(transfer.length, 3);
  await core.handle({ type: 'mesh', id: 6, buffer: new ArrayBuffer(3) });
  assert.equal(sent[1].message.type, 'meshError');
  assert.equal(sent[1].message.id, 6);
});

test('MeshWithoutFrameOrderIsRefused', async () => {
  // A protocol 1 server's mesh: its frames could not be placed on the vertices.
  const { core, sent } = await readyCore();
  await core.handle({ type: 'mesh', id: 9, buffer: fixture(info.grid.plain).buffer });
  assert.equal(sent[0].message.type, 'meshError');
  assert.match(sent[0].message.message, /no frame order/);
});
