#!/usr/bin/env -S node --experimental-websocket
// tensepose-load: a load generator for tensepose-server (protocol/README.md).
//
// Opens N sessions, each with one WebSocket client that sends smooth random pose edits at R per
// second for T seconds: the first two joints of the session's skeleton (GET
// /sessions/{id}/skeleton) are fixed where they are, the last joint moves along a smooth random
// curve (a sum of slow sinusoids, amplitude a fraction of the bounding-box diagonal). Frames are
// matched to edits by the frame header's edit seq (section 6): an edit's latency is the time from
// sending it to the first frame whose edit seq is >= its seq (coalesced edits included).
//
// Reports: edit-to-frame latency p50/p90/p99/max, frames/s delivered, edits coalesced (sent minus
// the distinct seqs reflected by delivered frames), bytes per frame, errors (WebSocket `error`
// messages, bad frames, unexpected closes, HTTP failures, edits never reflected), the server's
// peak RSS (VmHWM from /proc when it spawned the server or was given --pid; the server's
// /metrics has no memory series) and an RSS/latency timeline per window; a table on stdout, or
// JSON with --json.
//
// Against replicas behind nginx (README.md "Cluster") the tool behaves as the contract's clients
// (tests/load/retry.mjs): HTTP calls answered 503 + Retry-After, 502 or 504, or failing to
// connect are retried with backoff for up to --retry-for seconds, and a stream closed with a code
// other than 1000 or 1008 is reopened with the session's token through the same URL. These are
// reported as `retries` and `reconnects` (with the time from the close to the reopened stream,
// `reconnect_ms`, and the edits in flight on the lost stream, `edits_lost_in_reconnects`), not
// as errors; a session whose stream cannot be reopened within the budget is an error and counts
// in `sessions_lost`. `replicas` counts the HTTP responses per X-Tensepose-Replica.
//
// Usage (Node 20):
//   node --experimental-websocket tests/load/tensepose-load.mjs [options]
//     --spawn PATH         start PATH (tensepose-server) on free loopback ports with a temp
//                          data dir, and stop it at the end
//     --server-arg ARG     extra flag for the spawned server (repeatable), e.g. --server-arg=--workers=2
//     --url URL            an already running server (default http://127.0.0.1:8080); loopback only
//     --pid PID            that server's pid, for its peak RSS
//     --sessions N         sessions, 1..64 (default 4)
//     --rate R             edits per second per session, 0.1..1000 (default 30)
//     --duration T         seconds of editing, 1..600 (default 10)
//     --sample NAME        bar | creature (default bar)
//     --mesh FILE          upload FILE instead (format from its extension); needs --skeleton
//     --skeleton FILE      skeleton document (JSON) for --mesh
//     --gen-bar V          upload a generated capped cylinder of about V vertices (OBJ) with a
//                          7-joint skeleton on its axis
//     --window S           timeline window, seconds (default 10)
//     --drain S            after the last edit, wait up to S s for its frame (default 5)
//     --retry-for S        retry budget of one request or reconnection, seconds (default 15:
//                          the default --lease-seconds 10 plus 5)
//     --json               print the JSON report instead of the table
//     --json-file PATH     also write the JSON report to PATH
// Exit status: 0 when errors == 0 and frames arrived on every session, 1 otherwise, 2 on bad usage.
//
// Examples:
//   node --experimental-websocket tests/load/tensepose-load.mjs --spawn build/ci/bin/tensepose-server \
//        --sessions 8 --rate 30 --duration 20 --gen-bar 10000
//   node --experimental-websocket tests/load/tensepose-load.mjs --url http://127.0.0.1:8080 --pid 1234
import fs from 'node:fs';
import path from 'node:path';
import { PROTOCOL, barObj, parseFrame, percentile, procMemory, skinVersion, sleep, spawnServer }
  from './lib.mjs';
import { Retrier, streamLost } from './retry.mjs';

function usage(msg) {
  console.error(`tensepose-load: ${msg}\n(see the comment at the top of tests/load/tensepose-load.mjs)`);
  process.exit(2);
}

function parseArgs(argv) {
  const o = { sessions: 4, rate: 30, duration: 10, sample: 'bar', window: 10, drain: 5, retryFor: 15,
    serverArgs: [], json: false, url: 'http://127.0.0.1:8080' };
  for (let i = 0; i < argv.length; ++i) {
    let [k, v] = argv[i].split(/=(.*)/s, 2);
    const need = () => { if (v === undefined) { v = argv[++i]; if (v === undefined) usage(`${k} needs a value`); } return v; };
    switch (k) {
      case '--spawn': o.spawn = need(); break;
      case '--server-arg': o.serverArgs.push(...need().split(/=(.*)/s, 2).filter((x) => x !== '')); break;
      case '--url': o.url = need(); break;
      case '--pid': o.pid = Number(need()); break;
      case '--sessions': o.sessions = Number(need()); break;
      case '--rate': o.rate = Number(need()); break;
      case '--duration': o.duration = Number(need()); break;
      case '--sample': o.sample = need(); break;
      case '--mesh': o.mesh = need(); break;
      case '--skeleton': o.skeleton = need(); break;
      case '--gen-bar': o.genBar = Number(need()); break;
      case '--window': o.window = Number(need()); break;
      case '--drain': o.drain = Number(need()); break;
      case '--retry-for': o.retryFor = Number(need()); break;
      case '--json': o.json = true; break;
      case '--json-file': o.jsonFile = need(); break;
      case '--help': case '-h': usage('help');
      default: usage(`unknown option ${k}`);
    }
  }
  if (!Number.isInteger(o.sessions) || o.sessions < 1 || o.sessions > 64) usage('--sessions must be 1..64');
  if (!(o.rate >= 0.1 && o.rate <= 1000)) usage('--rate must be 0.1..1000');
  if (!(o.duration >= 1 && o.duration <= 600)) usage('--duration must be 1..600 s');
  if (!(o.window >= 1)) usage('--window must be >= 1');
  if (!(o.retryFor >= 0 && o.retryFor <= 600)) usage('--retry-for must be 0..600 s');
  if (o.genBar !== undefined && !(o.genBar >= 100 && o.genBar <= 2e6)) usage('--gen-bar must be 100..2e6');
  if (o.mesh && !o.skeleton) usage('--mesh needs --skeleton');
  return o;
}

// One session + one WebSocket client.
class Client {
  constructor(index, opts, t0, retrier) {
    this.index = index; this.opts = opts; this.t0 = t0; this.retrier = retrier;
    this.sendTimes = new Map();  // seq -> ms
    this.nextSeq = 1; this.matchedUpTo = 0;
    this.latencies = []; this.windowLat = [];
    this.reflected = new Set();
    this.frames = 0; this.frameBytes = 0; this.initialFrames = 0;
    this.errors = []; this.serverStats = null; this.closedUnexpectedly = false;
    this.running = false;
    this.reconnects = 0; this.reconnectMs = []; this.lostInReconnects = 0; this.lost = false;
  }

  error(what) { if (this.errors.length < 50) this.errors.push(what); else this.errors.push('...'); }

  async create(base, upload) {
    const api = (...args) => this.retrier.api(...args);
    this.base = base;
    let created;
    if (upload) {
      created = await api(base, 'POST', `/sessions?format=${upload.format}`, { body: upload.bytes });
      await api(base, 'PUT', `/sessions/${created.id}/skeleton`, { token: created.token, body: upload.skeleton });
      await api(base, 'POST', `/sessions/${created.id}/weights`, { token: created.token, body: {} });
    } else {
      created = await api(base, 'POST', '/sessions', { body: { sample: this.opts.sample } });
    }
    this.id = created.id; this.token = created.token; this.stream = created.stream;
    this.vertices = created.vertices;
    const bb = created.bbox;
    this.diag = Math.hypot(...bb.max.map((m, k) => m - bb.min[k]));
    const sk = await api(base, 'GET', `/sessions/${this.id}/skeleton`, { token: this.token });
    const joints = sk.joints;
    if (joints.length < 3) throw new Error('the skeleton needs >= 3 joints');
    this.jointCount = joints.length;
    this.fixed = [joints[0], joints[1]];
    this.moving = joints[joints.length - 1];
    // Smooth random curve: per axis a sum of two sinusoids, 0.1..0.6 Hz.
    const rnd = () => Math.random();
    this.curve = [0, 1, 2].map((k) => [0, 1].map(() => ({
      amp: this.diag * (k === 0 ? 0.02 : 0.07) * (0.5 + rnd()), f: 0.1 + 0.5 * rnd(), ph: 2 * Math.PI * rnd() })));
  }

  target(tSec) {
    return this.moving.position.map((p, k) =>
      p + this.curve[k].reduce((s, c) => s + c.amp * (Math.sin(2 * Math.PI * c.f * tSec + c.ph) - Math.sin(c.ph)), 0));
  }

  // Opens the stream at `url`; resolves on the welcome and the first frame (while running, on
  // the welcome: frames then count). A stream lost while running is reopened (reconnect).
  connect(url = this.stream, timeoutMs = 10000) {
    return new Promise((resolve, reject) => {
      const ws = new WebSocket(url);
      ws.binaryType = 'arraybuffer';
      this.ws = ws;
      let welcomed = false;
      const timer = setTimeout(() => {
        reject(new Error(`session ${this.index}: no welcome + frame in ${timeoutMs / 1000} s`));
        ws.close();
      }, timeoutMs);
      ws.onopen = () => ws.send(JSON.stringify({ type: 'hello', protocol: PROTOCOL }));
      ws.onmessage = (ev) => {
        const now = performance.now();
        if (typeof ev.data === 'string') {
          let m;
          try { m = JSON.parse(ev.data); } catch { return this.error('non-JSON text message'); }
          if (m.type === 'welcome') {
            welcomed = true;
            if (this.running) { clearTimeout(timer); resolve(); }
          }
          else if (m.type === 'error') this.error(`ws error ${m.error?.code} seq=${m.seq}: ${m.error?.message}`);
          else if (m.type === 'stats') this.serverStats = m;
          return;
        }
        const h = parseFrame(ev.data);
        if (!h) return this.error('bad frame');
        if (h.vertices !== this.vertices) return this.error(`frame with ${h.vertices} vertices, expected ${this.vertices}`);
        if (h.joints !== this.jointCount) return this.error(`frame with ${h.joints} joint states, expected ${this.jointCount}`);
        if (h.skinVersion !== 0 && h.skinVersion !== this.skinVersion) this.fetchSkin(h.skinVersion);
        if (!this.running) {
          ++this.initialFrames;
          if (welcomed) { clearTimeout(timer); resolve(); }
          return;
        }
        this.frames++; this.frameBytes += h.bytes;
        if (h.editSeq > 0) this.reflected.add(h.editSeq);
        for (let s = this.matchedUpTo + 1; s <= h.editSeq && s < this.nextSeq; ++s) {
          const t = this.sendTimes.get(s);
          if (t !== undefined) {
            this.latencies.push(now - t); this.windowLat.push(now - t); this.sendTimes.delete(s);
          }
          this.matchedUpTo = s;
        }
      };
      // An error event is always followed by the close event, which decides.
      ws.onerror = () => {};
      ws.onclose = (ev) => {
        clearTimeout(timer);
        reject(new Error(`session ${this.index}: closed ${ev.code} ${ev.reason}`));
        if (this.stopping || this.reconnecting || ws !== this.ws) return;
        if (this.running && streamLost(ev.code)) this.reconnect(ev.code);
        else { this.closedUnexpectedly = true; this.error(`closed by server: ${ev.code} ${ev.reason}`); }
      };
    });
  }

  // A frame names a skin basis this client does not hold: fetch GET /skin once per version
  // named (as the page does before decoding such a frame).
  async fetchSkin(version) {
    if (this.skinAsked === version) return;
    this.skinAsked = version;
    try {
      const r = await fetch(`${this.base}/api/v1/sessions/${this.id}/skin`,
        { headers: { authorization: `Bearer ${this.token}` } });
      if (!r.ok) return this.error(`GET /skin: HTTP ${r.status}`);
      this.skinVersion = skinVersion(await r.arrayBuffer());
      if (this.skinVersion === null) this.error('GET /skin: not a skin basis');
    } catch (e) {
      this.error(`GET /skin: ${e.message}`);
    }
  }

  // The stream again, with the session's token (valid on every replica: a ticket lives in the
  // memory of the replica that issued it, and nginx may pass the ticket request and the stream
  // to different replicas while one restarts), through the same URL, retried within the
  // budget. The edits in flight on the lost stream are given up: a frame of the new stream
  // reflects the session's state, not those seqs.
  async reconnect(code) {
    const lostAt = performance.now();
    this.reconnecting = true;
    this.lostInReconnects += this.nextSeq - 1 - this.matchedUpTo;
    this.sendTimes.clear();
    this.matchedUpTo = this.nextSeq - 1;
    try {
      await this.retrier.run(async () => {
        if (this.stopping) return;
        try {
          await this.connect(this.stream, 3000);
        } catch (e) {
          throw Object.assign(e, { retryable: true, reason: 'stream' });
        }
      });
      ++this.reconnects;
      this.reconnectMs.push(performance.now() - lostAt);
    } catch (e) {
      this.lost = true;
      this.closedUnexpectedly = true;
      this.error(`stream closed (${code}) and not reopened: ${e.message}`);
    } finally {
      this.reconnecting = false;
    }
  }

  send(tSec) {
    if (this.ws.readyState !== 1) return;
    const seq = this.nextSeq++;
    const joints = [
      { id: this.fixed[0].id, fixed: true, position: this.fixed[0].position },
      { id: this.fixed[1].id, fixed: true, position: this.fixed[1].position },
      { id: this.moving.id, fixed: true, position: this.target(tSec) },
    ];
    this.sendTimes.set(seq, performance.now());
    this.ws.send(JSON.stringify({ type: 'pose', seq, pose: { joints } }));
  }

  start(durationMs) {
    this.running = true;
    const period = 1000 / this.opts.rate;
    const start = performance.now() + Math.random() * period;  // spread the clients' phases
    let k = 0;
    return new Promise((resolve) => {
      const tick = () => {
        const now = performance.now();
        if (now - start >= durationMs) return resolve();
        // catch up if the event loop was late, without bursting more than 3 at once
        let burst = 0;
        while (start + k * period <= now && burst++ < 3) { this.send((now - this.t0) / 1000); ++k; }
        if (start + k * period <= now) k = Math.ceil((now - start) / period);
        setTimeout(tick, Math.max(0, start + k * period - performance.now()));
      };
      setTimeout(tick, Math.max(0, start - performance.now()));
    });
  }

  async drain(ms) {
    const deadline = performance.now() + ms;
    while ((this.reconnecting || this.matchedUpTo < this.nextSeq - 1) && performance.now() < deadline
      && !this.closedUnexpectedly) await sleep(10);
  }

  close() { this.stopping = true; try { this.ws.close(1000, 'done'); } catch { /* gone */ } }
}

function stats(values) {
  const s = Float64Array.from(values).sort();
  const r = (x) => (x === null ? null : Math.round(x * 100) / 100);
  return { count: s.length, p50: r(percentile(s, 50)), p90: r(percentile(s, 90)), p99: r(percentile(s, 99)),
    max: r(s.length ? s[s.length - 1] : null), mean: r(s.length ? s.reduce((a, b) => a + b, 0) / s.length : null) };
}

// The mesh to upload: --gen-bar's generated OBJ, --mesh with --skeleton, or null for --sample.
function readUpload(o) {
  if (o.genBar) {
    const g = barObj(o.genBar);
    return { format: 'obj', bytes: new TextEncoder().encode(g.obj), skeleton: g.skeleton };
  }
  if (o.mesh) {
    return { format: path.extname(o.mesh).slice(1).toLowerCase(), bytes: fs.readFileSync(o.mesh),
      skeleton: JSON.parse(fs.readFileSync(o.skeleton, 'utf8')) };
  }
  return null;
}

// Timeline: every window, server RSS and the window's latency percentiles, into `timeline`
// until the returned function is called.
function sampleTimeline(clients, pid, o, timeline) {
  const runStart = performance.now();
  let lastFrames = 0;
  const sampler = setInterval(() => {
    const lat = clients.flatMap((c) => { const w = c.windowLat; c.windowLat = []; return w; });
    const frames = clients.reduce((a, c) => a + c.frames, 0);
    const mem = pid ? procMemory(pid) : null;
    const s = stats(lat);
    timeline.push({ t_s: Math.round((performance.now() - runStart) / 100) / 10, rss_mib: mem ? Math.round(mem.rssKiB / 102.4) / 10 : null,
      frames_per_s: Math.round((frames - lastFrames) / o.window), p50_ms: s.p50, p99_ms: s.p99, max_ms: s.max });
    lastFrames = frames;
  }, o.window * 1000);
  return () => clearInterval(sampler);
}

// The run's totals over all clients (the report's keys from run_s to timeline); the clients'
// errors, edits never reflected and sessions without frames go into `errors`.
function summarize(clients, o, runMs, pid, timeline, errors) {
  const sent = clients.reduce((a, c) => a + c.nextSeq - 1, 0);
  const reflected = clients.reduce((a, c) => a + c.reflected.size, 0);
  const frames = clients.reduce((a, c) => a + c.frames, 0);
  const bytes = clients.reduce((a, c) => a + c.frameBytes, 0);
  const lost = clients.reduce((a, c) => a + (c.nextSeq - 1 - c.matchedUpTo), 0);
  for (const c of clients) for (const e of c.errors) errors.push(`session ${c.index}: ${e}`);
  if (lost) errors.push(`${lost} edits never reflected by a frame within ${o.drain} s`);
  const noFrames = clients.filter((c) => c.frames === 0).length;
  if (noFrames) errors.push(`${noFrames} sessions got no frame during the run`);
  const mem = pid ? procMemory(pid) : null;
  const serverStats = clients.map((c) => c.serverStats).filter(Boolean);
  return {
    run_s: Math.round(runMs) / 1000,
    latency_ms: stats(clients.flatMap((c) => c.latencies)),
    edits_sent: sent,
    edits_per_s: Math.round(sent / (runMs / 1000)),
    frames_delivered: frames,
    frames_per_s: Math.round((frames / (runMs / 1000)) * 10) / 10,
    frames_per_s_per_session: Math.round((frames / (runMs / 1000) / o.sessions) * 10) / 10,
    distinct_seqs_reflected: reflected,
    edits_coalesced: sent - reflected,
    bytes_per_frame: frames ? Math.round(bytes / frames) : null,
    reconnects: clients.reduce((a, c) => a + c.reconnects, 0),
    reconnect_ms: stats(clients.flatMap((c) => c.reconnectMs)),
    edits_lost_in_reconnects: clients.reduce((a, c) => a + c.lostInReconnects, 0),
    sessions_lost: clients.filter((c) => c.lost).length,
    // the servers' own counters, from the last `stats` message of each connection
    server_stats: { frames: serverStats.reduce((a, m) => a + m.frames, 0), sent: serverStats.reduce((a, m) => a + m.sent, 0),
      dropped: serverStats.reduce((a, m) => a + m.dropped, 0), coalesced: serverStats.reduce((a, m) => a + m.coalesced, 0) },
    peak_rss_mib: mem ? Math.round(mem.hwmKiB / 102.4) / 10 : null,
    final_rss_mib: mem ? Math.round(mem.rssKiB / 102.4) / 10 : null,
    timeline,
  };
}

// Creates and connects the sessions, edits for --duration, drains, and adds the setup and the
// run's totals to `report`; the clients go into `clients` so the caller can close them.
async function run(o, base, pid, report, errors, retrier, clients, t0) {
  const upload = readUpload(o);
  const setupStart = performance.now();
  clients.push(...Array.from({ length: o.sessions }, (_, i) => new Client(i, o, t0, retrier)));
  for (const c of clients) await c.create(base, upload);  // one at a time: weights are CPU-heavy
  await Promise.all(clients.map((c) => c.connect()));
  report.setup_s = Math.round(performance.now() - setupStart) / 1000;
  report.vertices = clients[0].vertices;

  const timeline = [];
  const runStart = performance.now();
  const stopSampling = sampleTimeline(clients, pid, o, timeline);
  await Promise.all(clients.map((c) => c.start(o.duration * 1000)));
  const runMs = performance.now() - runStart;
  stopSampling();
  await Promise.all(clients.map((c) => c.drain(o.drain * 1000)));
  await sleep(50);
  Object.assign(report, summarize(clients, o, runMs, pid, timeline, errors));
}

// Prints (and with --json-file writes) the report, then exits 0 when there were no errors and
// frames arrived, 1 otherwise.
function finish(report, errors, o) {
  report.errors = errors.length;
  report.error_list = errors.slice(0, 100);
  const text = JSON.stringify(report, null, 2);
  if (o.jsonFile) fs.writeFileSync(o.jsonFile, text + '\n');
  if (o.json) console.log(text);
  else printTable(report);
  const ok = errors.length === 0 && report.frames_delivered > 0;
  process.exit(ok ? 0 : 1);
}

async function main() {
  const o = parseArgs(process.argv.slice(2));
  if (typeof WebSocket === 'undefined') usage('run with node --experimental-websocket (Node >= 20.10)');
  let server = null, base = o.url, pid = o.pid;
  const report = { tool: 'tensepose-load', config: { sessions: o.sessions, rate: o.rate, duration: o.duration,
    mesh: o.genBar ? `gen-bar:${o.genBar}` : o.mesh || `sample:${o.sample}`, serverArgs: o.serverArgs } };
  const errors = [];
  const retrier = new Retrier(o.retryFor);
  const clients = [];
  const t0 = performance.now();
  try {
    if (o.spawn) {
      server = await spawnServer(o.spawn, o.serverArgs);
      base = server.base; pid = server.pid;
    }
    const host = new URL(base).hostname;
    if (!['127.0.0.1', 'localhost', '[::1]', '::1'].includes(host)) usage('loopback servers only');
    await run(o, base, pid, report, errors, retrier, clients, t0);
  } catch (e) {
    errors.push(`fatal: ${e.message}`);
  } finally {
    for (const c of clients) if (c.ws) c.close();
    if (server) {
      await sleep(100);
      if (server.exited()) errors.push(`server exited during the run: ${JSON.stringify(server.exited())}`);
      await server.stop();
    }
  }
  Object.assign(report, { retries: retrier.retries, retry_reasons: retrier.reasons, replicas: retrier.replicas });
  finish(report, errors, o);
}

function printTable(r) {
  const rows = [
    ['mesh', `${r.config.mesh} (${r.vertices ?? '?'} vertices)`],
    ['sessions x rate x time', `${r.config.sessions} x ${r.config.rate}/s x ${r.config.duration} s`],
    ['setup (create + weights + connect)', `${r.setup_s} s`],
    ['edit-to-frame p50 / p90 / p99 / max', r.latency_ms ? `${r.latency_ms.p50} / ${r.latency_ms.p90} / ${r.latency_ms.p99} / ${r.latency_ms.max} ms` : '-'],
    ['edits sent (per s)', `${r.edits_sent} (${r.edits_per_s})`],
    ['frames delivered (per s, per session)', `${r.frames_delivered} (${r.frames_per_s}, ${r.frames_per_s_per_session})`],
    ['edits coalesced', `${r.edits_coalesced}`],
    ['server: frames / dropped / coalesced', r.server_stats ? `${r.server_stats.frames} / ${r.server_stats.dropped} / ${r.server_stats.coalesced}` : '-'],
    ['bytes per frame', `${r.bytes_per_frame}`],
    ['retries / reconnects (p99 ms) / sessions lost', `${r.retries} / ${r.reconnects ?? '-'} (${r.reconnect_ms?.p99 ?? '-'}) / ${r.sessions_lost ?? '-'}`],
    ['responses per replica', Object.entries(r.replicas).map(([k, v]) => `${k} ${v}`).join(', ') || '-'],
    ['server peak RSS (VmHWM)', r.peak_rss_mib === null || r.peak_rss_mib === undefined ? 'n/a (use --spawn or --pid)' : `${r.peak_rss_mib} MiB (now ${r.final_rss_mib})`],
    ['errors', `${r.errors}`],
  ];
  const w = Math.max(...rows.map((x) => x[0].length));
  for (const [k, v] of rows) console.log(`${k.padEnd(w)}  ${v}`);
  if (r.timeline?.length > 1) {
    console.log('\ntimeline:  t_s  rss_mib  frames/s  p50_ms  p99_ms  max_ms');
    for (const t of r.timeline) console.log(`      ${String(t.t_s).padStart(7)}  ${String(t.rss_mib).padStart(7)}  ${String(t.frames_per_s).padStart(8)}  ${String(t.p50_ms).padStart(6)}  ${String(t.p99_ms).padStart(6)}  ${String(t.max_ms).padStart(6)}`);
  }
  for (const e of r.error_list) console.log(`error: ${e}`);
}

main();
