// Shared helpers of the load tool and the hostile-client checks: spawning tensepose-server on
// free loopback ports with a temporary data directory, HTTP JSON calls, frame-header parsing,
// peak memory from /proc and a tiny OBJ generator (capped cylinder "bar" of any size).
// Plain Node 20, no dependencies.
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import net from 'node:net';
import os from 'node:os';
import path from 'node:path';

export const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

export function freePort() {
  return new Promise((resolve, reject) => {
    const srv = net.createServer();
    srv.unref();
    srv.on('error', reject);
    srv.listen(0, '127.0.0.1', () => {
      const { port } = srv.address();
      srv.close(() => resolve(port));
    });
  });
}

// Starts the server; resolves to {base, port, wsPort, pid, child, dataDir, stop(), stderr()}.
export async function spawnServer(binary, extraArgs = []) {
  const dataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'tensepose-load-'));
  let port = await freePort();
  let wsPort = await freePort();
  while (wsPort === port) wsPort = await freePort();
  const args = ['--host', '127.0.0.1', '--port', String(port), '--ws-port', String(wsPort),
    '--data', dataDir, ...extraArgs];
  const child = spawn(binary, args, { stdio: ['ignore', 'ignore', 'pipe'] });
  let log = '';
  child.stderr.on('data', (d) => {
    log += d.toString();
    if (log.length > 1 << 20) log = log.slice(-(1 << 19));
  });
  let exited = null;
  child.on('exit', (code, signal) => { exited = { code, signal }; });
  const base = `http://127.0.0.1:${port}`;
  const deadline = Date.now() + 20000;
  for (;;) {
    if (exited) throw new Error(`server exited at start (${JSON.stringify(exited)}): ${log.slice(-2000)}`);
    try {
      const r = await fetch(`${base}/api/v1/health`);
      if (r.ok) break;
    } catch { /* not up yet */ }
    if (Date.now() > deadline) { child.kill('SIGKILL'); throw new Error('server did not come up'); }
    await sleep(50);
  }
  return {
    base, port, wsPort, pid: child.pid, child, dataDir,
    exited: () => exited,
    stderr: () => log,
    async stop() {
      if (!exited) {
        child.kill('SIGTERM');
        for (let i = 0; i < 100 && !exited; ++i) await sleep(50);
        if (!exited) child.kill('SIGKILL');
      }
      fs.rmSync(dataDir, { recursive: true, force: true });
    },
  };
}

// {hwmKiB, rssKiB} of a local process, or null.
export function procMemory(pid) {
  try {
    const s = fs.readFileSync(`/proc/${pid}/status`, 'utf8');
    const get = (k) => Number((s.match(new RegExp(`^${k}:\\s+(\\d+)`, 'm')) || [])[1]);
    return { hwmKiB: get('VmHWM'), rssKiB: get('VmRSS') };
  } catch { return null; }
}

export async function api(base, method, p, { token, body, contentType, raw } = {}) {
  const headers = {};
  if (token) headers.authorization = `Bearer ${token}`;
  let payload;
  if (body !== undefined) {
    if (body instanceof Uint8Array || typeof body === 'string') {
      payload = body;
      headers['content-type'] = contentType || 'application/octet-stream';
    } else {
      payload = JSON.stringify(body);
      headers['content-type'] = 'application/json';
    }
  }
  const r = await fetch(`${base}/api/v1${p}`, { method, headers, body: payload });
  if (raw) return r;
  const text = await r.text();
  let json = null;
  try { json = text ? JSON.parse(text) : null; } catch { /* not JSON */ }
  if (!r.ok) {
    const e = new Error(`${method} ${p}: HTTP ${r.status} ${text.slice(0, 300)}`);
    e.status = r.status;
    throw e;
  }
  return json;
}

// The WebSocket protocol version this tool speaks (hello), and the frame header it reads.
export const PROTOCOL = 5;
export const FRAME_HEADER_BYTES = 44;
export const FRAME_JOINT_BYTES = 60;

// Frame header (protocol/README.md section 6: version 5, codec 4 = Draco residuals of the skin
// basis' linear blend, 44 bytes, `skinVersion` the GET /skin it was predicted with, 0: none;
// then `joints` joint records of 60 bytes) or null when it is not a valid frame.
export function parseFrame(buf) {
  if (buf.byteLength < FRAME_HEADER_BYTES) return null;
  const dv = new DataView(buf);
  if (dv.getUint32(0, true) !== 0x52465054) return null;
  const h = {
    version: dv.getUint16(4, true), codec: dv.getUint16(6, true), frame: dv.getUint32(8, true),
    editSeq: dv.getUint32(12, true), vertices: dv.getUint32(16, true),
    payload: dv.getUint32(20, true), step: dv.getFloat64(24, true),
    joints: dv.getUint32(32, true), jointBytes: dv.getUint32(36, true),
    skinVersion: dv.getUint32(40, true), bytes: buf.byteLength,
  };
  if (h.version !== PROTOCOL || h.codec !== 4 || !(h.step > 0)
    || h.jointBytes !== FRAME_JOINT_BYTES * h.joints
    || FRAME_HEADER_BYTES + h.jointBytes + h.payload !== buf.byteLength) return null;
  return h;
}

// The skin version of GET /skin bytes (protocol/README.md section 6.2: "TPSK", u16 protocol, u16
// influences, u32 version), or null when they are not a skin basis of this protocol.
export function skinVersion(buf) {
  if (buf.byteLength < 24) return null;
  const dv = new DataView(buf);
  if (dv.getUint32(0, true) !== 0x4b535054 || dv.getUint16(4, true) !== PROTOCOL) return null;
  return dv.getUint32(8, true);
}

// A capped cylinder along +x (length 6, radius 0.5, like the "bar" sample) with about `target`
// vertices, as OBJ text, and a straight skeleton of `joints` joints on its axis.
export function barObj(target, joints = 7) {
  const around = Math.max(12, Math.round(Math.sqrt(target / 2.4)));
  const rings = Math.max(2, Math.ceil((target - 2) / around));
  const L = 6, R = 0.5;
  const lines = [];
  for (let i = 0; i < rings; ++i) {
    const x = (L * i) / (rings - 1);
    for (let j = 0; j < around; ++j) {
      const a = (2 * Math.PI * j) / around;
      lines.push(`v ${x.toFixed(6)} ${(R * Math.cos(a)).toFixed(6)} ${(R * Math.sin(a)).toFixed(6)}`);
    }
  }
  const c0 = rings * around + 1, c1 = c0 + 1;  // cap centres (1-based)
  lines.push('v 0 0 0', `v ${L} 0 0`);
  const idx = (i, j) => i * around + (j % around) + 1;
  for (let i = 0; i + 1 < rings; ++i) {
    for (let j = 0; j < around; ++j) {
      const a = idx(i, j), b = idx(i, j + 1), c = idx(i + 1, j + 1), d = idx(i + 1, j);
      lines.push(`f ${a} ${b} ${c}`, `f ${a} ${c} ${d}`);  // outward
    }
  }
  for (let j = 0; j < around; ++j) {
    lines.push(`f ${c0} ${idx(0, j + 1)} ${idx(0, j)}`);
    lines.push(`f ${c1} ${idx(rings - 1, j)} ${idx(rings - 1, j + 1)}`);
  }
  const skeleton = { joints: [], segments: [] };
  for (let k = 0; k < joints; ++k) {
    skeleton.joints.push({ id: `j${k}`, position: [0.3 + ((L - 0.6) * k) / (joints - 1), 0, 0] });
    if (k) skeleton.segments.push([`j${k - 1}`, `j${k}`]);
  }
  return { obj: lines.join('\n') + '\n', vertices: rings * around + 2, skeleton };
}

export function percentile(sorted, p) {
  if (!sorted.length) return null;
  const i = Math.min(sorted.length - 1, Math.max(0, Math.ceil((p / 100) * sorted.length) - 1));
  return sorted[i];
}
