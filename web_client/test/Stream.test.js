// The stream: hello first, edits numbered above everything the server has seen, frames only
// after the welcome, reconnect with growing delays after a drop, and no reconnect when the
// session was deleted or the protocol version was refused; with a URL lookup (stream tickets), a
// new URL per connection, busy/moving/proxy errors retried after Retry-After, a gone session final.
import test from 'node:test';
import assert from 'node:assert/strict';
import { Stream, StreamState } from '../js/net/Stream.js';
import { errorFromResponse } from '../js/net/Protocol.js';

class FakeSocket {
  static all = [];
  constructor(url) {
    this.url = url;
    this.sent = [];
    this.closed = null;
    FakeSocket.all.push(this);
  }
  send(data) { this.sent.push(JSON.parse(data)); }
  close(code, reason) { this.closed = { code, reason }; }
  // Server side of the fake:
  accept() { this.onopen(); }
  say(message) { this.onmessage({ data: JSON.stringify(message) }); }
  binary(buffer) { this.onmessage({ data: buffer }); }
  drop(code = 1006, reason = '') { this.onclose({ code, reason }); }
}

const welcome = (editSeq = 0) => ({ type: 'welcome', protocol: 5, session: 's', vertices: 3,
  faces: 1, codec: 1, frame: 1, edit_seq: editSeq, skeleton: true, weights: false,
  quantization: { bits: 14, origin: [0, 0, 0], range: 1, step: 1e-4, max_error: 5e-5 } });

function harness() {
  FakeSocket.all = [];
  const timers = [];
  const log = { states: [], messages: [], frames: [], invalid: [] };
  const stream = new Stream('ws://h/s?token=t', {
    state: (state, detail) => log.states.push([state, detail]),
    message: (message) => log.messages.push(message),
    frame: (buffer) => log.frames.push(buffer),
    invalid: (error) => log.invalid.push(error),
  }, {
    WebSocketImpl: FakeSocket,
    timers: { set: (f, ms) => { timers.push({ f, ms }); return timers.length; }, clear: () => {} },
    random: () => 1, // no jitter: delays are the upper bound
  });
  return { stream, timers, log, socket: () => FakeSocket.all.at(-1) };
}

test('HelloIsTheFirstMessageAndTheStreamOpensOnWelcome', () => {
  const { stream, socket, log } = harness();
  stream.open();
  assert.equal(socket().url, 'ws://h/s?token=t');
  assert.equal(socket().binaryType, 'arraybuffer');
  assert.equal(stream.state, StreamState.CONNECTING);
  socket().accept();
  assert.deepEqual(socket().sent, [{ type: 'hello', protocol: 5 }]);
  assert.equal(stream.sendPose({ joints: [] }), null, 'no edits before the welcome');
  socket().say(welcome());
  assert.equal(stream.state, StreamState.OPEN);
  assert.equal(log.messages[0].type, 'welcome');
});

test('EditsAreNumberedAboveTheServersEditSeq', () => {
  const { stream, socket } = harness();
  stream.open();
  socket().accept();
  socket().say(welcome(40));
  assert.equal(stream.sendPose({ joints: [] }), 41);
  assert.equal(stream.sendPose({ joints: [] }), 42);
  stream.noteEditSeq(50); // an HTTP edit in between
  assert.equal(stream.sendPose({ joints: [{ id: 'a', fixed: false }] }), 51);
  assert.deepEqual(socket().sent.at(-1),
    { type: 'pose', seq: 51, pose: { joints: [{ id: 'a', fixed: false }] } });
});

test('FramesAreHandedOnOnlyOnceOpen', () => {
  const { stream, socket, log } = harness();
  stream.open();
  socket().accept();
  socket().binary(new ArrayBuffer(4));
  socket().say(welcome());
  socket().binary(new ArrayBuffer(8));
  assert.equal(log.frames.length, 1);
  assert.equal(log.frames[0].byteLength, 8);
});

test('DroppedConnectionReconnectsWithGrowingDelaysAndResetsOnWelcome', () => {
  const { stream, socket, timers } = harness();
  stream.open();
  socket().accept();
  socket().say(welcome());
  socket().drop();
  assert.equal(stream.state, StreamState.RECONNECTING);
  assert.equal(timers.at(-1).ms, 250);
  timers.at(-1).f();
  socket().drop(); // the server is still down
  assert.equal(timers.at(-1).ms, 500);
  timers.at(-1).f();
  socket().drop();
  assert.equal(timers.at(-1).ms, 1000);
  timers.at(-1).f();
  socket().accept();
  socket().say(welcome(7));
  assert.equal(stream.state, StreamState.OPEN);
  assert.equal(FakeSocket.all.length, 4);
  socket().drop();
  assert.equal(timers.at(-1).ms, 250, 'a welcome resets the backoff');
});

test('BackoffIsCappedAndJittered', () => {
  FakeSocket.all = [];
  const timers = [];
  const stream = new Stream('ws://x', { state: () => {}, message: () => {}, frame: () => {} }, {
    WebSocketImpl: FakeSocket,
    timers: { set: (f, ms) => { timers.push({ f, ms }); return 1; }, clear: () => {} },
    random: () => 0, // the smallest jitter: half the nominal delay
  });
  stream.open();
  for (let i = 0; i < 12; i++) {
    FakeSocket.all.at(-1).drop();
    timers.at(-1).f();
  }
  assert.equal(timers[0].ms, 125);
  assert.equal(Math.max(...timers.map((t) => t.ms)), 4000, 'half the 8 s cap');
});

test('DeletedSessionOrRefusedVersionStopsReconnecting', () => {
  const a = harness();
  a.stream.open();
  a.socket().accept();
  a.socket().say(welcome());
  a.socket().drop(1000, 'deleted');
  assert.equal(a.stream.state, StreamState.CLOSED);
  assert.equal(a.timers.length, 0);

  const b = harness();
  b.stream.open();
  b.socket().accept();
  b.socket().say({ type: 'error', error: { code: 'protocol_version', message: 'no', path: '' } });
  b.socket().drop(1002, '');
  assert.equal(b.stream.state, StreamState.CLOSED);
  assert.equal(b.timers.length, 0);
});

test('CloseByThePageClosesTheSocketAndDoesNotReconnect', () => {
  const { stream, socket, timers } = harness();
  stream.open();
  socket().accept();
  const first = socket();
  stream.close();
  assert.deepEqual(first.closed, { code: 1000, reason: 'client closed' });
  first.drop(1000, 'client closed');
  assert.equal(stream.state, StreamState.CLOSED);
  assert.equal(timers.length, 0);
});

test('InvalidServerMessageIsReportedAndIgnored', () => {
  const { stream, socket, log } = harness();
  stream.open();
  socket().accept();
  socket().onmessage({ data: '{"type":"progress","task":"weights","fraction":"x"}' });
  assert.equal(log.invalid.length, 1);
  assert.equal(log.invalid[0].path, '/fraction');
  assert.equal(log.messages.length, 0);
});

// A stream whose URLs come from `lookup` (the page asks for a stream ticket per connection).
function ticketHarness(lookup) {
  FakeSocket.all = [];
  const timers = [];
  const log = { states: [], failed: [] };
  const stream = new Stream(lookup, {
    state: (state, detail) => log.states.push([state, detail]),
    message: () => {},
    frame: () => {},
    failed: (error) => log.failed.push(error),
  }, {
    WebSocketImpl: FakeSocket,
    timers: { set: (f, ms) => { timers.push({ f, ms }); return timers.length; }, clear: () => {} },
    random: () => 1,
  });
  return { stream, timers, log };
}
const settle = () => new Promise((r) => setImmediate(r));

test('EveryConnectionAndReconnectAsksForItsOwnUrl', async () => {
  let tickets = 0;
  const { stream, timers } = ticketHarness(async () => `ws://h/s?ticket=t${++tickets}`);
  stream.open();
  await settle();
  assert.equal(FakeSocket.all.at(-1).url, 'ws://h/s?ticket=t1');
  FakeSocket.all.at(-1).accept();
  FakeSocket.all.at(-1).say(welcome());
  FakeSocket.all.at(-1).drop(1001, 'going away');
  timers.at(-1).f();
  await settle();
  assert.equal(FakeSocket.all.at(-1).url, 'ws://h/s?ticket=t2', 'a reconnect uses a new ticket');
});

test('BusyOrMovingServersAreRetriedAfterRetryAfterAndStayReconnecting', async () => {
  const answers = [
    errorFromResponse(503, '{"error":{"code":"session_moving","message":"moving","path":""}}', 1000),
    errorFromResponse(502, '<html>bad gateway</html>'),
    errorFromResponse(503, '{"error":{"code":"server_busy","message":"busy","path":""}}', 3000),
  ];
  const { stream, timers, log } = ticketHarness(async () => {
    if (answers.length) throw answers.shift();
    return 'ws://h/s?ticket=ok';
  });
  stream.open();
  await settle();
  assert.equal(stream.state, StreamState.RECONNECTING);
  assert.equal(timers.at(-1).ms, 1000, 'the first retry waits Retry-After');
  timers.at(-1).f();
  await settle();
  assert.equal(timers.at(-1).ms, 500, 'no Retry-After (502): the backoff');
  timers.at(-1).f();
  await settle();
  assert.equal(timers.at(-1).ms, 3000);
  timers.at(-1).f();
  await settle();
  assert.equal(FakeSocket.all.length, 1);
  assert.equal(FakeSocket.all[0].url, 'ws://h/s?ticket=ok');
  assert.deepEqual(log.failed, []);
  assert.ok(log.states.every(([s]) => s !== StreamState.CLOSED), 'never closed meanwhile');
});

test('ASessionThatIsGoneEndsTheRetries', async () => {
  const gone = errorFromResponse(404, '{"error":{"code":"not_found","message":"gone","path":""}}');
  const { stream, timers, log } = ticketHarness(async () => { throw gone; });
  stream.open();
  await settle();
  assert.equal(stream.state, StreamState.CLOSED);
  assert.deepEqual(log.failed, [gone]);
  assert.equal(timers.length, 0);
  assert.equal(FakeSocket.all.length, 0);
});

test('ALookupThatEndsAfterTheStreamClosedOpensNothing', async () => {
  let release;
  const { stream } = ticketHarness(() => new Promise((r) => { release = r; }));
  stream.open();
  stream.close();
  release('ws://h/s?ticket=late');
  await settle();
  assert.equal(FakeSocket.all.length, 0);
  assert.equal(stream.state, StreamState.CLOSED);
});
