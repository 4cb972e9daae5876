#!/usr/bin/env -S node --experimental-websocket
// The cluster's properties (issue 16), against a cluster that tests/cluster/up.sh started in DIR
// (PostgreSQL, replica0..2, nginx with docker/nginx-cluster.conf); tests/cluster/run.sh runs it.
// Every client call goes through nginx unless a property needs one replica; each property is
// printed with what it proves. Waits have deadlines (the contract's retry budgets); nothing is
// asserted about how long anything took except the issue's own bound (served elsewhere within
// lease + 2 s of a kill -9), which is the client's retry budget.
//
//   node --experimental-websocket tests/cluster/cluster_test.mjs DIR [--sessions N]
//     spread     N sessions (default 200) created through nginx: each served by the replica
//                whose --id-prefix starts its id, every later request of it too, and every
//                replica's share within 2x of N/3
//     kill       kill -9 of a session's owner in the middle of a drag: another replica serves
//                it within lease + 2 s with its skeleton, weights, the acknowledged HTTP pose,
//                and the drag at most 0.5 s behind what the client had been shown
//     stop       SIGSTOP of an owner past its lease, an edit on another replica, SIGCONT: the
//                stopped replica is fenced (its writes refused, its stream closed) and the
//                session keeps the successor's edit
//     down       a session's home and its backup both stopped: nginx answers 503 server_busy
//                with Retry-After in the wire's JSON, and the session is served again once
//                they are back
//     rolling    tests/load/tensepose-load.mjs (10 sessions) through nginx while replica0..2
//                are restarted one after the other: 0 errors, 0 sessions lost, every stream
//                reopened (reconnects >= sessions); prints the run's p99
import { execFileSync, spawn } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { PROTOCOL, parseFrame, sleep } from '../load/lib.mjs';
import { Retrier } from '../load/retry.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const args = process.argv.slice(2);
const dir = args[0];
const sessionsFlag = args.indexOf('--sessions');
const spreadSessions = sessionsFlag > 0 ? Number(args[sessionsFlag + 1]) : 200;
if (!dir || !(spreadSessions >= 3)) {
  console.error('usage: cluster_test.mjs DIR [--sessions N >= 3]');
  process.exit(2);
}
const cluster = JSON.parse(fs.readFileSync(path.join(dir, 'cluster.json'), 'utf8'));
const lease = cluster.lease_seconds;
const nginx = cluster.url;
const byId = Object.fromEntries(cluster.replicas.map((r) => [r.id, r]));
const names = cluster.replicas.map((r) => r.id);
// Each replica's one backup in docker/nginx-cluster.conf (the next one of the ring).
const nextOf = (name) => names[(names.indexOf(name) + 1) % names.length];
// nginx's edge limits count per client address (docker/nginx-limits.conf), so the test plays
// its clients from distinct loopback addresses, as that many users would come from theirs.
const clientAt = (i) => new Retrier(lease + 5, { localAddress: `127.0.${1 + Math.floor(i / 250)}.${1 + (i % 250)}` });
let failures = 0;

function check(ok, what) {
  console.log(`${ok ? 'ok   ' : 'FAIL '} ${what}`);
  if (!ok) ++failures;
  return ok;
}

function pidOf(name) {
  return Number(fs.readFileSync(path.join(dir, `${name}.pid`), 'utf8'));
}

function replica(name, action) {
  execFileSync(path.join(here, 'replica.sh'), [dir, name, action], { stdio: ['ignore', 'ignore', 'inherit'] });
}

async function createSession(client) {
  const { json, replica: by } = await client.request(nginx, 'POST', '/sessions', { body: { sample: 'bar' } });
  return { id: json.id, token: json.token, bbox: json.bbox, by, client };
}

// A stream of one session, opened with a fresh ticket through `base`; remembers every frame's
// edit seq with the time it arrived.
class Stream {
  static async open(base, s) {
    const { json } = await s.client.request(base, 'POST', `/sessions/${s.id}/stream-ticket`, { token: s.token });
    const st = new Stream();
    st.url = json.stream;
    st.frames = [];
    st.closed = new Promise((resolve) => { st.onClosed = resolve; });
    await new Promise((resolve, reject) => {
      const ws = new WebSocket(json.stream);
      ws.binaryType = 'arraybuffer';
      st.ws = ws;
      ws.onopen = () => ws.send(JSON.stringify({ type: 'hello', protocol: PROTOCOL }));
      ws.onmessage = (ev) => {
        if (typeof ev.data === 'string') {
          if (JSON.parse(ev.data).type === 'welcome') resolve();
          return;
        }
        const h = parseFrame(ev.data);
        if (h) st.frames.push({ seq: h.editSeq, t: performance.now() });
      };
      ws.onclose = (ev) => { st.onClosed(ev.code); reject(new Error(`stream closed ${ev.code}`)); };
    });
    return st;
  }

  send(seq, joints) { this.ws.send(JSON.stringify({ type: 'pose', seq, pose: { joints } })); }

  // The newest edit seq a frame had shown by time t.
  shownBy(t) { return this.frames.filter((f) => f.t <= t).reduce((m, f) => Math.max(m, f.seq), 0); }

  close() { try { this.ws.close(1000, 'done'); } catch { /* gone */ } }
}

const diagOf = (bb) => Math.hypot(...bb.max.map((m, k) => m - bb.min[k]));
const dist = (a, b) => Math.hypot(...a.map((x, k) => x - b[k]));
const jointIn = (poseDoc, id) => poseDoc.pose.joints.find((j) => j.id === id);

// ---- spread ----------------------------------------------------------------------------------
async function spread() {
  console.log(`-- spread: ${spreadSessions} sessions through nginx`);
  const sessions = [];
  const queue = Array.from({ length: spreadSessions }, (_, i) => i);
  await Promise.all(Array.from({ length: 6 }, async () => {
    for (let i = queue.shift(); i !== undefined; i = queue.shift()) sessions.push(await createSession(clientAt(i % 40)));
  }));
  const counts = Object.fromEntries(names.map((n) => [n, 0]));
  let prefixed = 0, routed = 0;
  for (const s of sessions) {
    counts[s.by] = (counts[s.by] ?? 0) + 1;
    if (byId[s.by] && s.id[0] === byId[s.by].prefix) ++prefixed;
    const { replica: again } = await s.client.request(nginx, 'GET', `/sessions/${s.id}`, { token: s.token });
    if (again === s.by) ++routed;
  }
  check(prefixed === sessions.length,
    `every session's id starts with the --id-prefix of the replica that created it (${prefixed}/${sessions.length})`);
  check(routed === sessions.length,
    `nginx sends every later request of a session to that replica, its home (${routed}/${sessions.length})`);
  const even = sessions.length / names.length;
  check(names.every((n) => counts[n] >= even / 2 && counts[n] <= even * 2),
    `new sessions spread over all replicas within 2x of even (${JSON.stringify(counts)}, even ${even.toFixed(1)})`);
  for (const s of sessions) await s.client.request(nginx, 'DELETE', `/sessions/${s.id}`, { token: s.token });
}

// ---- kill -9 mid-drag --------------------------------------------------------------------------
async function killMidDrag() {
  console.log('-- kill -9 of a session\'s owner in the middle of a drag');
  const s = await createSession(clientAt(100));
  const call = (...a) => s.client.request(...a);
  const home = s.by;
  const diag = diagOf(s.bbox);
  const skeleton = (await call(nginx, 'GET', `/sessions/${s.id}/skeleton`, { token: s.token })).json;
  const [a, b] = skeleton.joints;
  const moving = skeleton.joints[skeleton.joints.length - 1];
  // The acknowledged HTTP edit: two joints pinned where they are, the last one lifted.
  const p0 = [moving.position[0], moving.position[1] + 0.05 * diag, moving.position[2]];
  const pinned = [{ id: a.id, fixed: true, position: a.position }, { id: b.id, fixed: true, position: b.position }];
  await call(nginx, 'PUT', `/sessions/${s.id}/pose`, { token: s.token, body: { joints: [...pinned, { id: moving.id, fixed: true, position: p0 }] } });
  // The drag: edit k moves the last joint k steps along z.
  const step = 0.002 * diag;
  const at = (k) => [p0[0], p0[1], p0[2] + k * step];
  const st = await Stream.open(nginx, s);
  let k = 0;
  const dragEnd = performance.now() + 2000;
  while (performance.now() < dragEnd) {
    st.send(++k, [{ id: moving.id, fixed: true, position: at(k) }]);
    await sleep(33);
  }
  const killedAt = performance.now();
  process.kill(pidOf(home), 'SIGKILL');
  const shownBefore = st.shownBy(killedAt - 500);
  const budget = lease + 2;
  const served = await call(nginx, 'GET', `/sessions/${s.id}/pose`, { token: s.token, budgetS: budget });
  const servedAfterS = (performance.now() - killedAt) / 1000;
  check(served.replica && served.replica !== home,
    `after kill -9 of ${home}, ${served.replica} serves the session within lease + 2 s (${servedAfterS.toFixed(2)} s, lease ${lease} s)`);
  const pose = served.json;
  check(pinned.every((p) => { const j = jointIn(pose, p.id); return j && dist(j.position, p.position) < 1e-6 * diag; }),
    'the acknowledged HTTP pose (two pinned joints) survived');
  const m = jointIn(pose, moving.id);
  const kRestored = m ? (m.position[2] - p0[2]) / step : NaN;
  check(m && Math.abs(kRestored - Math.round(kRestored)) < 1e-3 && dist([m.position[0], m.position[1]], [p0[0], p0[1]]) < 1e-6 * diag,
    `the dragged joint is at one of the drag's edits (edit ${Math.round(kRestored)} of ${k})`);
  check(Math.round(kRestored) >= shownBefore && Math.round(kRestored) <= k,
    `at most 0.5 s of pose edits lost: the store has edit ${Math.round(kRestored)}, frames had shown edit ${shownBefore} 0.5 s before the kill`);
  const again = await call(nginx, 'GET', `/sessions/${s.id}/skeleton`, { token: s.token });
  check(JSON.stringify(again.json) === JSON.stringify(skeleton), 'the skeleton is the same document');
  const summary = await call(nginx, 'GET', `/sessions/${s.id}`, { token: s.token });
  check(summary.json.weights === true, 'the session has its weights');
  const edit = await call(nginx, 'PUT', `/sessions/${s.id}/pose`, { token: s.token, body: { joints: [{ id: moving.id, fixed: true, position: at(k + 1) }] } });
  check(edit.replica === served.replica, `the next edit is served by ${edit.replica}, the new owner`);
  st.close();
  replica(home, 'start');
}

// ---- SIGSTOP past the lease, fencing -------------------------------------------------------
async function stopPastLease() {
  console.log('-- SIGSTOP of an owner past its lease, an edit elsewhere, SIGCONT');
  const s = await createSession(clientAt(101));
  const call = (...a) => s.client.request(...a);
  const owner = s.by;
  const other = nextOf(owner);
  const diag = diagOf(s.bbox);
  const skeleton = (await call(nginx, 'GET', `/sessions/${s.id}/skeleton`, { token: s.token })).json;
  const moving = skeleton.joints[skeleton.joints.length - 1];
  const pos = (dy) => [moving.position[0], moving.position[1] + dy * diag, moving.position[2]];
  await call(nginx, 'PUT', `/sessions/${s.id}/pose`, { token: s.token, body: { joints: [{ id: moving.id, fixed: true, position: pos(0.03) }] } });
  const st = await Stream.open(nginx, s);
  // A late write: an edit the owner receives as it is stopped, to store after it resumes.
  st.send(1, [{ id: moving.id, fixed: true, position: pos(0.09) }]);
  process.kill(pidOf(owner), 'SIGSTOP');
  let resumed = false;
  try {
    await sleep(lease * 1000 + 500);
    const successor = await call(byId[other].http, 'PUT', `/sessions/${s.id}/pose`,
      { token: s.token, body: { joints: [{ id: moving.id, fixed: true, position: pos(0.06) }] } });
    check(successor.replica === other, `with ${owner} stopped past its lease, ${other} takes the session and serves an edit`);
    process.kill(pidOf(owner), 'SIGCONT');
    resumed = true;
    const code = await Promise.race([st.closed, sleep((lease + 5) * 1000).then(() => null)]);
    check(code !== null && code !== 1000,
      `after SIGCONT ${owner} closes the stream of the session it lost (code ${code})`);
    const metrics = (await (await fetch(`${byId[owner].http}/api/v1/metrics`)).text()).split('\n');
    const fenced = metrics.filter((l) => /^tensepose_\w*fenc\w*(\{[^}]*\})? [1-9]/.test(l));
    check(fenced.length > 0, `the store refused ${owner}'s late writes: ${fenced.join(', ') || 'no fenced series > 0 in /metrics'}`);
    const final = await call(nginx, 'GET', `/sessions/${s.id}/pose`, { token: s.token });
    const m = jointIn(final.json, moving.id);
    check(m && dist(m.position, pos(0.06)) < 1e-6 * diag,
      `the session keeps the successor's edit (served by ${final.replica}), not the stopped owner's`);
  } finally {
    if (!resumed) process.kill(pidOf(owner), 'SIGCONT');
    st.close();
  }
}

// ---- home and backup down -------------------------------------------------------------------
async function homeAndBackupDown() {
  const s = await createSession(clientAt(102));
  const home = s.by, backup = nextOf(home);
  console.log(`-- ${home} and its backup ${backup} stopped`);
  replica(home, 'stop');
  replica(backup, 'stop');
  try {
    const r = await fetch(`${nginx}/api/v1/sessions/${s.id}`, { headers: { Authorization: `Bearer ${s.token}` } });
    const text = await r.text();
    let code = null;
    try { code = JSON.parse(text).error.code; } catch { /* not the wire's JSON */ }
    check(r.status === 503 && code === 'server_busy' && Number(r.headers.get('retry-after')) > 0,
      `nginx answers 503 server_busy with Retry-After (got ${r.status} ${r.headers.get('retry-after')} ${text.slice(0, 120)})`);
  } finally {
    replica(home, 'start');
    replica(backup, 'start');
  }
  const again = await s.client.request(nginx, 'GET', `/sessions/${s.id}/skeleton`, { token: s.token });
  check(again.json && again.json.joints.length > 0, `back up, the session is served again (by ${again.replica})`);
}

// ---- rolling restart under the load tool ----------------------------------------------------
async function rollingRestart() {
  const sessions = 10;
  console.log(`-- rolling restart of ${names.join(', ')} under the load tool (${sessions} sessions)`);
  const report = path.join(dir, 'rolling.json');
  // nginx logs a request when it ends (a stream when it closes): the load tool's setup is done
  // when its sessions' skeletons were fetched, its streams open right after.
  const accessLog = path.join(dir, 'nginx', 'access.log');
  const skeletonsFetched = () => (fs.readFileSync(accessLog, 'utf8').match(/"GET \/api\/v1\/sessions\/\w+\/skeleton HTTP\/1\.1" 200 /g) || []).length;
  const before = skeletonsFetched();
  const load = spawn(process.execPath, ['--experimental-websocket', '--no-warnings',
    path.join(here, '..', 'load', 'tensepose-load.mjs'), '--url', nginx, '--sessions', String(sessions),
    '--rate', '15', '--duration', '45', '--window', '5', '--retry-for', String(lease + 5), '--json-file', report],
  { stdio: ['ignore', 'ignore', 'inherit'] });
  const exited = new Promise((resolve) => load.on('exit', (code) => resolve(code)));
  const setupDeadline = performance.now() + 60000;
  while (skeletonsFetched() - before < sessions && performance.now() < setupDeadline) await sleep(200);
  check(skeletonsFetched() - before >= sessions, `the load tool set up its ${sessions} sessions through nginx`);
  await sleep(3000);
  for (const name of names) {
    replica(name, 'restart');
    console.log(`      restarted ${name} (pid ${pidOf(name)})`);
    await sleep(3000);
  }
  const code = await exited;
  const r = JSON.parse(fs.readFileSync(report, 'utf8'));
  check(code === 0 && r.errors === 0, `the load tool reports 0 errors (exit ${code}; ${JSON.stringify(r.error_list.slice(0, 5))})`);
  check(r.sessions_lost === 0, `0 sessions lost (${r.sessions_lost})`);
  check(r.reconnects >= sessions,
    `every session's stream was closed by its home's restart and reopened (reconnects ${r.reconnects}, retries ${r.retries} ${JSON.stringify(r.retry_reasons)})`);
  console.log(`      edit-to-frame during the restarts: p50 ${r.latency_ms.p50} / p99 ${r.latency_ms.p99} / max ${r.latency_ms.max} ms;`
    + ` reconnect p50 ${r.reconnect_ms.p50} / p99 ${r.reconnect_ms.p99} ms; edits lost in reconnects ${r.edits_lost_in_reconnects} of ${r.edits_sent};`
    + ` responses per replica ${JSON.stringify(r.replicas)}`);
}

const tests = { spread, kill: killMidDrag, stop: stopPastLease, down: homeAndBackupDown, rolling: rollingRestart };
const only = args.filter((a, i) => i > 0 && a in tests);
for (const [name, fn] of Object.entries(tests)) {
  if (only.length && !only.includes(name)) continue;
  try {
    await fn();
  } catch (e) {
    check(false, `${name}: ${e.stack || e.message}`);
  }
}
console.log(failures ? `cluster tests: ${failures} FAILED` : 'cluster tests: PASS');
process.exit(failures ? 1 : 0);
