#!/usr/bin/env -S node --experimental-websocket
// Hostile and unlucky clients against tensepose-server (run by tests/load/smoke.sh).
//
// One "good" client edits the "bar" sample at 30/s over its WebSocket the whole time. Each check
// below then does something nasty and asserts that GET /api/v1/health still answers and that the
// good client still gets frames:
//   never-reads      a client on the same session (creature-sized frames) that sends hello and
//                    never reads: server RSS stays bounded (latest-frame-wins slot)
//   vanish           clients that reset the connection mid-frame, and one that sends half a
//                    WebSocket frame and vanishes
//   reconnect-storm  50 connect + hello + disconnect; the ws_connections gauge comes back
//   idle             60 idle connections held open, then closed
//   oversized        a text message over --max-ws-message-bytes: closed with 1009
//   invalid-utf8     a text frame of invalid UTF-8: closed (1007) or an error message
//   binary           a binary message: an `error` message, the connection stays usable
//   wrong-token      wrong token, other session's token, no token: 404/404/401, no upgrade;
//                    the same over HTTP
//   static-escape    ../ and %2e%2e paths outside --web are not served
//   slow-body        HTTP request headers then a stalled body (slowloris, 4 connections): the
//                    server times out (--read-timeout 2) and keeps serving meanwhile
//   heavy-flood      12 creature uploads at once: 201 or 503 server_busy (+ Retry-After) past
//                    the heavy-work slots and queue, /health answering meanwhile
//   stream-ticket    a stream ticket opens the stream once; the second use is 404
//   creation-rate    tetrahedron uploads until 429 rate_limited (--session-rate; run last)
//
//   node --experimental-websocket tests/load/hostile.mjs --spawn build/ci/bin/tensepose-server
// Exit status 0 when every check passed.
import net from 'node:net';
import crypto from 'node:crypto';
import { PROTOCOL, api, parseFrame, procMemory, sleep, spawnServer } from './lib.mjs';

const argv = process.argv.slice(2);
const spawnAt = argv.indexOf('--spawn');
if (spawnAt < 0 || !argv[spawnAt + 1]) {
  console.error('usage: hostile.mjs --spawn PATH_TO_TENSEPOSE_SERVER');
  process.exit(2);
}
const MAX_WS = 256 * 1024;
const server = await spawnServer(argv[spawnAt + 1],
  ['--read-timeout', '2', '--max-ws-message-bytes', String(MAX_WS), '--stats-interval', '200',
    '--heavy-workers', '1', '--heavy-queue', '1']);
const base = server.base;
const results = [];

// ---- raw WebSocket pieces (for what a browser-grade client will not do)
function wsFrame(opcode, payload, { fin = true, lenOverride } = {}) {
  const len = lenOverride ?? payload.length;
  const mask = crypto.randomBytes(4);
  let head;
  if (len < 126) head = Buffer.from([(fin ? 0x80 : 0) | opcode, 0x80 | len]);
  else if (len < 65536) { head = Buffer.alloc(4); head[0] = (fin ? 0x80 : 0) | opcode; head[1] = 0x80 | 126; head.writeUInt16BE(len, 2); }
  else { head = Buffer.alloc(10); head[0] = (fin ? 0x80 : 0) | opcode; head[1] = 0x80 | 127; head.writeBigUInt64BE(BigInt(len), 2); }
  const body = Buffer.from(payload);
  for (let i = 0; i < body.length; ++i) body[i] ^= mask[i & 3];
  return Buffer.concat([head, mask, body]);
}

// Connects and upgrades; resolves {socket, status, rest} (rest: bytes after the HTTP response).
function rawUpgrade(streamUrl) {
  const u = new URL(streamUrl);
  return new Promise((resolve, reject) => {
    const socket = net.connect(Number(u.port), u.hostname);
    let buf = Buffer.alloc(0);
    const onData = (d) => {
      buf = Buffer.concat([buf, d]);
      const end = buf.indexOf('\r\n\r\n');
      if (end < 0) return;
      socket.off('data', onData);
      const status = Number(buf.subarray(0, end).toString().split(' ')[1]);
      resolve({ socket, status, head: buf.subarray(0, end).toString(), rest: buf.subarray(end + 4) });
    };
    socket.on('data', onData);
    socket.on('error', reject);
    socket.on('connect', () => socket.write(
      `GET ${u.pathname}${u.search} HTTP/1.1\r\nHost: ${u.host}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n` +
      `Sec-WebSocket-Key: ${crypto.randomBytes(16).toString('base64')}\r\nSec-WebSocket-Version: 13\r\n\r\n`));
    setTimeout(() => reject(new Error('upgrade timed out')), 5000);
  });
}

// Resolves when the socket ends/closes or after ms (then 'open').
function closedWithin(socket, ms) {
  return new Promise((resolve) => {
    if (socket.destroyed) return resolve('closed');
    const t = setTimeout(() => resolve('open'), ms);
    socket.once('close', () => { clearTimeout(t); resolve('closed'); });
  });
}

// Global-WebSocket client that collects messages.
function wsClient(url) {
  return new Promise((resolve, reject) => {
    const ws = new WebSocket(url);
    ws.binaryType = 'arraybuffer';
    const c = { ws, texts: [], frames: [], closed: null };
    ws.onopen = () => { ws.send(JSON.stringify({ type: 'hello', protocol: PROTOCOL })); };
    ws.onmessage = (ev) => {
      if (typeof ev.data === 'string') {
        const m = JSON.parse(ev.data);
        c.texts.push(m);
        if (m.type === 'welcome') resolve(c);
      } else c.frames.push(parseFrame(ev.data));
    };
    ws.onclose = (ev) => { c.closed = { code: ev.code, reason: ev.reason }; reject(new Error(`closed ${ev.code}`)); };
    ws.onerror = () => {};
    setTimeout(() => reject(new Error('no welcome')), 5000);
  });
}

async function until(pred, ms, step = 20) {
  const end = Date.now() + ms;
  while (Date.now() < end) { if (await pred()) return true; await sleep(step); }
  return !!(await pred());
}

async function metric(name) {
  const text = await (await fetch(`${base}/api/v1/metrics`)).text();
  const m = text.match(new RegExp(`^${name} (\\S+)$`, 'm'));
  return m ? Number(m[1]) : NaN;
}

// ---- the good client: edits "bar" at 30/s for the whole run
const good = await api(base, 'POST', '/sessions', { body: { sample: 'bar' } });
const goodSkel = await api(base, 'GET', `/sessions/${good.id}/skeleton`, { token: good.token });
const goodClient = await wsClient(good.stream);
let seq = 0;
const last = goodSkel.joints[goodSkel.joints.length - 1];
const editTimer = setInterval(() => {
  if (goodClient.ws.readyState !== 1) return;
  const t = ++seq / 30;
  goodClient.ws.send(JSON.stringify({ type: 'pose', seq, pose: { joints: [
    { id: goodSkel.joints[0].id, fixed: true, position: goodSkel.joints[0].position },
    { id: goodSkel.joints[1].id, fixed: true, position: goodSkel.joints[1].position },
    { id: last.id, fixed: true, position: [last.position[0], 0.5 * Math.sin(t), 0.5 * Math.cos(t) - 0.5] }] } }));
}, 1000 / 30);

async function stillHealthy(label) {
  const problems = [];
  try {
    const r = await fetch(`${base}/api/v1/health`, { signal: AbortSignal.timeout(3000) });
    if (!r.ok) problems.push(`health HTTP ${r.status}`);
  } catch (e) { problems.push(`health: ${e.message}`); }
  const n = goodClient.frames.length;
  if (!(await until(() => goodClient.frames.length >= n + 3, 3000))) problems.push('good client got no frames for 3 s');
  if (goodClient.closed) problems.push(`good client closed ${JSON.stringify(goodClient.closed)}`);
  if (server.exited()) problems.push(`server exited ${JSON.stringify(server.exited())}`);
  if (problems.length) throw new Error(`${label}: ${problems.join('; ')}`);
}

async function check(name, fn) {
  const start = Date.now();
  try {
    const detail = await fn();
    await stillHealthy(name);
    results.push({ name, ok: true, ms: Date.now() - start, detail: detail || '' });
  } catch (e) {
    results.push({ name, ok: false, ms: Date.now() - start, detail: e.message });
  }
  const r = results[results.length - 1];
  console.log(`${r.ok ? 'PASS' : 'FAIL'}  ${name.padEnd(16)} ${String(r.ms).padStart(5)} ms  ${r.detail}`);
}

await check('never-reads', async () => {
  // Creature-sized frames (about 40 kB), edited over HTTP at full speed while one reader stalls.
  const big = await api(base, 'POST', '/sessions', { body: { sample: 'creature' } });
  const sk = await api(base, 'GET', `/sessions/${big.id}/skeleton`, { token: big.token });
  const reader = await wsClient(big.stream);  // a normal reader on the same session
  const { socket, status } = await rawUpgrade(big.stream);
  if (status !== 101) throw new Error(`upgrade ${status}`);
  socket.write(wsFrame(1, Buffer.from(JSON.stringify({ type: 'hello', protocol: PROTOCOL }))));
  socket.pause();  // never read again: the kernel buffers fill, the server's writes stall
  const before = procMemory(server.pid).rssKiB;
  const j = sk.joints[sk.joints.length - 1];
  const stop = Date.now() + 4000;
  let edits = 0;
  while (Date.now() < stop) {
    const k = ++edits / 10;
    await api(base, 'PUT', `/sessions/${big.id}/pose`, { token: big.token, body: { joints: [
      { id: sk.joints[0].id, fixed: true },
      { id: j.id, fixed: true, position: [j.position[0] + 0.2 * Math.sin(k), j.position[1] + 0.2 * Math.cos(k), j.position[2]] }] } });
  }
  const after = procMemory(server.pid).rssKiB;
  const grew = (after - before) / 1024;
  const dropped = await metric('tensepose_frames_dropped_total');
  const readerFrames = reader.frames.length;
  socket.destroy();
  reader.ws.close();
  await api(base, 'DELETE', `/sessions/${big.id}`, { token: big.token });
  if (grew > 64) throw new Error(`RSS grew ${grew.toFixed(1)} MiB over ${edits} edits`);
  if (readerFrames < 10) throw new Error(`the other reader got only ${readerFrames} frames`);
  return `${edits} edits, RSS +${grew.toFixed(1)} MiB, reader got ${readerFrames} frames, frames dropped ${dropped}`;
});

await check('vanish', async () => {
  for (let i = 0; i < 10; ++i) {
    const { socket, status } = await rawUpgrade(good.stream);
    if (status !== 101) throw new Error(`upgrade ${status}`);
    socket.write(wsFrame(1, Buffer.from(JSON.stringify({ type: 'hello', protocol: PROTOCOL }))));
    // read a little of the stream (welcome, part of a frame), then reset the connection
    await new Promise((r) => { socket.once('data', r); setTimeout(r, 500); });
    if (i % 2) socket.resetAndDestroy(); else socket.destroy();
  }
  // half a frame from the client, then gone
  const { socket } = await rawUpgrade(good.stream);
  socket.write(wsFrame(1, Buffer.from(JSON.stringify({ type: 'hello', protocol: PROTOCOL }))));
  socket.write(wsFrame(1, Buffer.alloc(10, 0x20), { lenOverride: 5000 }).subarray(0, 30));
  await sleep(100);
  socket.resetAndDestroy();
  const back = await until(async () => (await metric('tensepose_ws_connections')) === 1, 3000);
  return `11 clients gone, ws_connections back to 1: ${back}`;
});

await check('reconnect-storm', async () => {
  let ok = 0;
  const one = async () => {
    const c = await wsClient(good.stream);
    c.ws.onclose = () => {};
    c.ws.close();
    ++ok;
  };
  for (let i = 0; i < 50; i += 10) await Promise.all(Array.from({ length: 10 }, one));
  const back = await until(async () => (await metric('tensepose_ws_connections')) === 1, 5000);
  if (!back) throw new Error(`ws_connections stays at ${await metric('tensepose_ws_connections')}`);
  return `${ok} connect/hello/close, gauge back to 1`;
});

await check('idle', async () => {
  const cs = await Promise.all(Array.from({ length: 60 }, () => wsClient(good.stream)));
  const open = await metric('tensepose_ws_connections');
  await sleep(500);
  for (const c of cs) { c.ws.onclose = () => {}; c.ws.close(); }
  const back = await until(async () => (await metric('tensepose_ws_connections')) === 1, 5000);
  if (!back) throw new Error('gauge did not come back to 1');
  return `${open} connections open at once`;
});

await check('oversized', async () => {
  const c = await wsClient(good.stream);
  const closed = new Promise((r) => { c.ws.onclose = (ev) => r(ev.code); });
  c.ws.send(JSON.stringify({ type: 'pose', seq: 1, pose: { joints: [] }, pad: 'x'.repeat(MAX_WS + 10) }));
  const code = await Promise.race([closed, sleep(5000).then(() => 'still open')]);
  if (code !== 1009) throw new Error(`expected close 1009, got ${code}`);
  return `closed with ${code}`;
});

await check('invalid-utf8', async () => {
  const { socket, status } = await rawUpgrade(good.stream);
  if (status !== 101) throw new Error(`upgrade ${status}`);
  socket.write(wsFrame(1, Buffer.from(JSON.stringify({ type: 'hello', protocol: PROTOCOL }))));
  let got = Buffer.alloc(0);
  socket.on('data', (d) => { got = Buffer.concat([got, d]); });
  socket.write(wsFrame(1, Buffer.from([0x7b, 0x22, 0xff, 0xfe, 0xc3, 0x28, 0x22, 0x7d])));
  const state = await closedWithin(socket, 3000);
  socket.destroy();
  // Beast fails the read on invalid UTF-8 and closes (1007); either that or an error message.
  const closeAt = got.lastIndexOf(Buffer.from([0x88]));
  const code = closeAt >= 0 && got.length >= closeAt + 4 ? got.readUInt16BE(closeAt + 2) : null;
  if (state !== 'closed' && !got.includes('parse_error')) throw new Error('neither closed nor an error message');
  return `connection ${state}${code ? `, close code ${code}` : ''}`;
});

await check('binary', async () => {
  const c = await wsClient(good.stream);
  c.ws.send(new Uint8Array([1, 2, 3, 4, 0xff]));
  const err = await until(() => c.texts.some((m) => m.type === 'error'), 3000);
  if (!err) throw new Error('no error message');
  const e = c.texts.find((m) => m.type === 'error');
  // still usable: a valid edit gets its frame
  const n = c.frames.length;
  c.ws.send(JSON.stringify({ type: 'pose', seq: 4000000000, pose: { joints: [{ id: goodSkel.joints[0].id, fixed: true }] } }));
  const more = await until(() => c.frames.length > n, 3000);
  c.ws.onclose = () => {};
  c.ws.close();
  if (c.closed) throw new Error('closed after the binary message');
  if (!more) throw new Error('no frames after the binary message');
  return `error ${e.error.code}, connection still streams`;
});

await check('wrong-token', async () => {
  const other = await api(base, 'POST', '/sessions', { body: { sample: 'bar' } });
  const u = new URL(good.stream);
  const variants = {
    'wrong token': good.stream.replace(/token=[^&]+/, `token=${'A'.repeat(43)}`),
    "other session's token": good.stream.replace(/token=[^&]+/, `token=${other.token}`),
    'no token': `${u.origin}${u.pathname}`,
  };
  const seen = [];
  for (const [what, url] of Object.entries(variants)) {
    const { socket, status, head } = await rawUpgrade(url);
    socket.destroy();
    const want = what === 'no token' ? 401 : 404;
    if (status !== want || head.toLowerCase().includes('upgrade: websocket')) throw new Error(`${what}: HTTP ${status}`);
    seen.push(status);
  }
  for (const [token, want] of [['A'.repeat(43), 404], [other.token, 404]]) {
    const r = await api(base, 'GET', `/sessions/${good.id}`, { token, raw: true });
    if (r.status !== want) throw new Error(`HTTP with a bad token: ${r.status}`);
  }
  const r = await api(base, 'GET', `/sessions/${good.id}`, { raw: true });
  if (r.status !== 401) throw new Error(`HTTP without a token: ${r.status}`);
  await api(base, 'DELETE', `/sessions/${other.id}`, { token: other.token });
  return `WebSocket ${seen.join('/')}, HTTP 404/404/401`;
});

await check('slow-body', async () => {
  const socks = [];
  const start = Date.now();
  for (let i = 0; i < 4; ++i) {
    const s = net.connect(server.port, '127.0.0.1');
    s.on('error', () => {});
    let resp = '';
    s.on('data', (d) => { resp += d; });
    s.write(`PUT /api/v1/sessions/${good.id}/pose HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer ${good.token}\r\n` +
      'Content-Type: application/json\r\nContent-Length: 1000\r\n\r\n{"joints":[');
    socks.push({ s, resp: () => resp });
  }
  // while they stall, the server answers others
  const t = Date.now();
  const h = await fetch(`${base}/api/v1/health`, { signal: AbortSignal.timeout(5000) });
  const healthMs = Date.now() - t;
  if (!h.ok) throw new Error('health failed during the stall');
  const states = await Promise.all(socks.map(({ s }) => closedWithin(s, 8000)));
  const took = Date.now() - start;
  const codes = socks.map(({ resp }) => (resp().match(/^HTTP\/1\.1 (\d+)/) || [])[1] || 'none');
  if (states.some((x) => x !== 'closed')) throw new Error(`stalled connections not closed after ${took} ms`);
  return `health in ${healthMs} ms during the stall; stalled bodies closed after ${took} ms, responses ${codes.join(',')}`;
});

await check('static-escape', async () => {
  // raw requests: fetch() would normalise the dots away
  const get = (p) => new Promise((resolve) => {
    const s = net.connect(server.port, '127.0.0.1');
    let resp = '';
    s.on('data', (d) => { resp += d; });
    s.on('error', () => resolve('error'));
    s.on('close', () => resolve((resp.match(/^HTTP\/1\.1 (\d+)/) || [])[1] || 'none'));
    s.write(`GET ${p} HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n`);
  });
  const paths = ['/../CMakeLists.txt', '/%2e%2e/CMakeLists.txt', '/..%2fCMakeLists.txt',
    '/js/../../CMakeLists.txt', '/%2e%2e%2f%2e%2e%2fetc%2fpasswd', '/..\\CMakeLists.txt'];
  const codes = [];
  for (const p of paths) {
    const c = await get(p);
    if (c === '200') throw new Error(`${p} was served`);
    codes.push(c);
  }
  return `${paths.length} traversal paths refused (${[...new Set(codes)].join('/')})`;
});

await check('heavy-flood', async () => {
  // 12 creature uploads at once (weights computed at creation) against 1 heavy slot + 1 queue
  // place: every answer is 201 or 503 server_busy with Retry-After, /health answers meanwhile.
  const flood = Array.from({ length: 12 }, () =>
    api(base, 'POST', '/sessions', { body: { sample: 'creature' }, raw: true }));
  const t = Date.now();
  const h = await fetch(`${base}/api/v1/health`, { signal: AbortSignal.timeout(3000) });
  const healthMs = Date.now() - t;
  if (!h.ok) throw new Error(`health HTTP ${h.status} during the flood`);
  const answers = await Promise.all(flood);
  const codes = {};
  for (const r of answers) {
    const body = await r.json();
    if (r.status === 201) {
      await api(base, 'DELETE', `/sessions/${body.id}`, { token: body.token });
    } else if (r.status !== 503 || body.error.code !== 'server_busy' || !r.headers.get('retry-after')) {
      throw new Error(`HTTP ${r.status} ${JSON.stringify(body)}`);
    }
    codes[r.status] = (codes[r.status] || 0) + 1;
  }
  if (!codes[503]) throw new Error(`no server_busy among ${JSON.stringify(codes)}`);
  return `${JSON.stringify(codes)}; health in ${healthMs} ms during the flood`;
});

await check('stream-ticket', async () => {
  const issued = await api(base, 'POST', `/sessions/${good.id}/stream-ticket`, { token: good.token });
  if (issued.stream.includes(good.token)) throw new Error('the ticket URL carries the token');
  const first = await rawUpgrade(issued.stream);
  first.socket.destroy();
  const second = await rawUpgrade(issued.stream);
  second.socket.destroy();
  if (first.status !== 101 || second.status !== 404) {
    throw new Error(`first use HTTP ${first.status}, second use HTTP ${second.status}`);
  }
  return 'first use 101, second 404';
});

await check('creation-rate', async () => {
  // Last: it spends this client's creations (--session-rate per minute per address).
  // Each one is deleted at once, so --max-sessions is never what refuses.
  let made = 0;
  let refused = null;
  for (let i = 0; i < 200 && !refused; ++i) {
    const r = await api(base, 'POST', '/sessions?format=obj', {
      body: 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n',
      contentType: 'model/obj', raw: true });
    const body = await r.json();
    if (r.status === 201) {
      ++made;
      await api(base, 'DELETE', `/sessions/${body.id}`, { token: body.token });
    } else if (r.status === 429 && body.error.code === 'rate_limited') {
      refused = r;
    } else {
      throw new Error(`HTTP ${r.status} ${JSON.stringify(body)}`);
    }
  }
  if (!refused) throw new Error('200 creations, none refused');
  return `429 rate_limited after ${made} creations, Retry-After ${refused.headers.get('retry-after')} s`;
});

clearInterval(editTimer);
goodClient.ws.onclose = () => {};
goodClient.ws.close();
const peak = procMemory(server.pid);
await sleep(100);
const exited = server.exited();
await server.stop();
const failed = results.filter((r) => !r.ok);
console.log(`hostile: ${results.length - failed.length}/${results.length} passed; server peak RSS ${(peak.hwmKiB / 1024).toFixed(1)} MiB${exited ? `; server EXITED ${JSON.stringify(exited)}` : ''}`);
process.exit(failed.length || exited ? 1 : 0);
