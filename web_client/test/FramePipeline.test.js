// The main thread's frame slot: one frame in the worker, the newest one waiting, older ones
// dropped; results older than the shown frame dropped; each result carries its joint states.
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

function harness() {
  const worker = new FakeWorker();
  const shown = [];
  const errors = [];
  const pipeline = new FramePipeline(worker, {
    onFrame: (frame) => shown.push({ frame: frame.frame, result: frame }),
    onError: (message) => errors.push(message),
  });
  return { worker, pipeline, shown, errors };
}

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
