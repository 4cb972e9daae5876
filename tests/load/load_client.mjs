// The load tool's simulated user (tensepose-load.mjs): one session and its WebSocket stream,
// edits sent at the tool's rate, each edit's latency to the first frame that carries it, the skin
// basis fetched when a frame names a new one, and reconnects through retry.mjs against replicas.
import { PROTOCOL, parseFrame, skinVersion, sleep } from './lib.mjs';
import { streamLost } from './retry.mjs';

// One session + one WebSocket client.
export class Client {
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
