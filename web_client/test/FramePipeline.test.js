// The main thread's frame slot: one frame in the worker, the newest one waiting, older ones
// dropped; results older than the shown frame dropped; each result carries its joint states; a
// frame naming a skin the worker lacks waits for GET /skin, then goes again.
import test from 'node:test';
import assert from 'node:assert/strict';
import { FramePipeline } from '../js/net/FramePipeline.js';

class FakeWorker {
  posted = [];
  postMessage(message, transfer) { this.posted.push({ message, transfer }); }
  reply(message) { this.onmessage({ data: message }); }
  frames() { return this.posted.filter((p) => p.message.type === 'frame'); }
}

function result(frame) {
  return { type: 'frame', frame, editSeq: frame, vertexCount: 1, positions: new Float32Array(3),
    normals: new Float32Array(3), bounds: null, decodeMs: 1 };
}

function harness(fetchSkin = async () => new ArrayBuffer(8)) {
  const worker = new FakeWorker();
  const shown = [];
  const errors = [];
  const skinFetches = [];
  const pipeline = new FramePipeline(worker, {
    onFrame: (frame) => shown.push({ frame: frame.frame, result: frame }),
    onError: (message) => errors.push(message),
    fetchSkin: () => {
      skinFetches.push(1);
      return fetchSkin();
    },
  });
  return { worker, pipeline, shown, errors, skinFetches };
}

const settle = () => new Promise((resolve) => setImmediate(resolve));

test('InitResolvesOnReadyAndRejectsOnFailure', async () => {
  const a = harness();
  const ready = a.pipeline.init('/d/');
  assert.deepEqual(a.worker.posted[0].message, { type: 'init', decoderPath: '/d/' });
  a.worker.reply({ type: 'ready' });
  await ready;
  const b = harness();
  const failed = b.pipeline.init('/d/');
  b.worker.reply({ type: 'failed', message: 'HTTP 404' });
  await assert.rejects(failed, /HTTP 404/);
});

test('OnlyTheNewestWaitingFrameIsDecoded', () => {
  const { worker, pipeline, shown } = harness();
  const buffers = [1, 2, 3, 4].map(() => new ArrayBuffer(30));
  buffers.forEach((buffer) => pipeline.pushFrame(buffer));
  assert.equal(worker.frames().length, 1, 'one frame in the worker at a time');
  assert.equal(worker.frames()[0].message.buffer, buffers[0]);
  assert.deepEqual(worker.frames()[0].transfer, [buffers[0]], 'transferred, not copied');
  worker.reply(result(1));
  assert.equal(worker.frames().length, 2);
  assert.equal(worker.frames()[1].message.buffer, buffers[3], 'frames 2 and 3 were stale');
  worker.reply(result(4));
  assert.deepEqual(shown.map((s) => s.frame), [1, 4]);
  assert.deepEqual(pipeline.counters, { received: 4, dropped: 2, shown: 2, errors: 0 });
});

test('ResultOlderThanTheShownFrameIsDroppedAndRecycled', () => {
  const { worker, pipeline, shown } = harness();
  pipeline.pushFrame(new ArrayBuffer(1));
  worker.reply(result(5));
  pipeline.pushFrame(new ArrayBuffer(1));
  const old = result(3);
  worker.reply(old);
  assert.deepEqual(shown.map((s) => s.frame), [5]);
  const recycle = worker.posted.at(-1).message;
  assert.equal(recycle.type, 'recycle');
  assert.equal(recycle.positions, old.positions);
});

test('ANewConnectionMayNumberFramesFromOneAgain', () => {
  const { worker, pipeline, shown } = harness();
  pipeline.pushFrame(new ArrayBuffer(1));
  worker.reply(result(9));
  pipeline.resetSequence();
  pipeline.pushFrame(new ArrayBuffer(1));
  worker.reply(result(1));
  assert.deepEqual(shown.map((s) => s.frame), [9, 1]);
});

test('EachFrameIsShownWithItsOwnJointStates', () => {
  const { worker, pipeline, shown } = harness();
  pipeline.pushFrame(new ArrayBuffer(1));
  worker.reply({ ...result(2), joints: ['two'] });
  pipeline.pushFrame(new ArrayBuffer(1));
  worker.reply({ ...result(3), joints: ['three'] });
  assert.deepEqual(shown.map((s) => s.result.joints), [['two'], ['three']]);
});

test('FrameErrorIsReportedAndTheNextFrameStillGoes', () => {
  const { worker, pipeline, errors } = harness();
  pipeline.pushFrame(new ArrayBuffer(1));
  pipeline.pushFrame(new ArrayBuffer(2));
  worker.reply({ type: 'frameError', message: 'bad frame magic' });
  assert.deepEqual(errors, ['bad frame magic']);
  assert.equal(worker.frames().length, 2);
});

test('FrameNeedingASkinFetchesItThenGoesAgainOrANewerOneDoes', async () => {
  const { worker, pipeline, shown, skinFetches } = harness();
  const first = new ArrayBuffer(10);
  pipeline.pushFrame(first);
  worker.reply({ type: 'needSkin', version: 7, buffer: first });
  await settle();
  assert.equal(skinFetches.length, 1);
  const skin = worker.posted.find((p) => p.message.type === 'skin');
  assert.ok(skin, 'the fetched skin goes to the worker');
  assert.deepEqual(skin.transfer, [skin.message.buffer]);
  const newer = new ArrayBuffer(11);
  pipeline.pushFrame(newer); // arrives while the skin is on its way: it replaces the first
  worker.reply({ type: 'skin', version: 7 });
  assert.equal(worker.frames().length, 2);
  assert.equal(worker.frames()[1].message.buffer, newer);
  worker.reply(result(2));
  assert.deepEqual(shown.map((s) => s.frame), [2]);
  // The same version named again (the fetched skin was already another one): dropped, no loop.
  const stale = new ArrayBuffer(12);
  pipeline.pushFrame(stale);
  worker.reply({ type: 'needSkin', version: 7, buffer: stale });
  await settle();
  assert.equal(skinFetches.length, 1);
  assert.equal(pipeline.counters.dropped, 2);
});

test('SkinThatCannotBeFetchedIsReportedAndStreamingGoesOn', async () => {
  const { worker, pipeline, errors } = harness(async () => {
    throw new Error('HTTP 409');
  });
  const first = new ArrayBuffer(10);
  pipeline.pushFrame(first);
  worker.reply({ type: 'needSkin', version: 3, buffer: first });
  await settle();
  assert.deepEqual(errors, ['skin basis: HTTP 409']);
  assert.equal(worker.frames().length, 2, 'the frame goes again (it will ask no more)');
});

test('RestMeshRequestsResolveByTheirId', async () => {
  const { worker, pipeline } = harness();
  const first = pipeline.decodeMesh(new ArrayBuffer(4));
  const second = pipeline.decodeMesh(new ArrayBuffer(4));
  const [a, b] = worker.posted.map((p) => p.message.id);
  worker.reply({ type: 'meshError', id: b, message: 'not a mesh' });
  worker.reply({ type: 'mesh', id: a, positions: new Float32Array(3) });
  assert.equal((await first).positions.length, 3);
  await assert.rejects(second, /not a mesh/);
});

test('RestMeshWaitsUntilTheDecoderIsReady', async () => {
  const { worker, pipeline } = harness();
  const ready = pipeline.init('/d/');
  const mesh = pipeline.decodeMesh(new ArrayBuffer(4));
  await Promise.resolve();
  assert.deepEqual(worker.posted.map((p) => p.message.type), ['init'], 'no mesh before ready');
  worker.reply({ type: 'ready' });
  await ready;
  await Promise.resolve();
  assert.deepEqual(worker.posted.map((p) => p.message.type), ['init', 'mesh']);
  worker.reply({ type: 'mesh', id: worker.posted[1].message.id, positions: new Float32Array(3) });
  assert.equal((await mesh).positions.length, 3);
});

test('RestMeshFailsWithTheDecoderWhenItCannotLoad', async () => {
  const { worker, pipeline } = harness();
  const ready = pipeline.init('/d/').catch(() => {});
  const mesh = pipeline.decodeMesh(new ArrayBuffer(4));
  worker.reply({ type: 'failed', message: 'HTTP 404' });
  await ready;
  await assert.rejects(mesh, /HTTP 404/);
  assert.deepEqual(worker.posted.map((p) => p.message.type), ['init']);
});
