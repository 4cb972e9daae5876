// Retries and reconnects of the load tool, as clients of a replicated deployment do them
// (README.md "Cluster", protocol/README.md): a request answered 503 with Retry-After (session_moving
// while another replica hands the session over, server_busy), 502 or 504 (nginx found no
// replica), or failing to connect at all is tried again with backoff, the first time after
// Retry-After (or 0.25 s), then doubling up to 2 s, for at most a budget of seconds (a lease
// plus a few seconds: the time a dead replica's sessions take to become claimable elsewhere).
// A stream closed with a code other than 1000 (normal) or 1008 (policy: bad token or ticket)
// is reconnected by the caller (with the session's token) through the same URL; both are counted
// here, apart from errors. Plain Node 20, no dependencies.
import http from 'node:http';
import { sleep } from './lib.mjs';

// Close codes after which a client does not reconnect: a normal close and a policy refusal.
const FINAL_CLOSE_CODES = new Set([1000, 1008]);

export function streamLost(code) {
  return !FINAL_CLOSE_CODES.has(code);
}

// One HTTP request (node:http, no keep-alive, so every attempt is a new connection nginx can
// pass to another replica); resolves to {status, headers, text}.
function send(base, method, p, token, body, localAddress) {
  const headers = {};
  if (token) headers.authorization = `Bearer ${token}`;
  let payload;
  if (body instanceof Uint8Array || typeof body === 'string') {
    payload = body;
    headers['content-type'] = 'application/octet-stream';
  } else if (body !== undefined) {
    payload = JSON.stringify(body);
    headers['content-type'] = 'application/json';
  }
  if (payload !== undefined) headers['content-length'] = Buffer.byteLength(payload);
  return new Promise((resolve, reject) => {
    const req = http.request(`${base}/api/v1${p}`, { method, headers, localAddress, agent: false }, (res) => {
      const chunks = [];
      res.on('data', (c) => chunks.push(c));
      res.on('end', () => resolve({ status: res.statusCode, headers: res.headers, text: Buffer.concat(chunks).toString() }));
      res.on('error', reject);
    });
    req.on('error', reject);
    req.end(payload);
  });
}

export class Retrier {
  // localAddress: the loopback address requests come from (a test plays several clients, as
  // nginx counts its limits per client address); default the system's choice.
  constructor(budgetS, { localAddress } = {}) {
    this.budgetMs = budgetS * 1000;
    this.localAddress = localAddress;
    this.retries = 0;
    this.reasons = {};   // reason -> retries for it (HTTP status or "connect")
    this.replicas = {};  // X-Tensepose-Replica -> responses
  }

  // `fn` until it returns, retrying errors that carry `retryable` (their `retryAfterMs` first),
  // within the budget; the last error is thrown when the budget is spent or it is not retryable.
  async run(fn, budgetMs = this.budgetMs) {
    const start = performance.now();
    let backoff = 250;
    for (;;) {
      try {
        return await fn();
      } catch (e) {
        if (!e.retryable) throw e;
        const delay = e.retryAfterMs ?? backoff;
        if (performance.now() - start + delay > budgetMs) {
          e.message += ` (gave up after ${Math.round(performance.now() - start)} ms of retries)`;
          throw e;
        }
        ++this.retries;
        this.reasons[e.reason] = (this.reasons[e.reason] || 0) + 1;
        await sleep(delay * (1 + 0.2 * Math.random()));
        backoff = Math.min(2000, backoff * 2);
      }
    }
  }

  // One JSON API call (base + /api/v1 + p), retried as the header says; resolves to the JSON
  // body, throws {status, message} on a final failure.
  async api(base, method, p, opts = {}) {
    return (await this.request(base, method, p, opts)).json;
  }

  // As api(), resolving to {json, replica}: the body and the X-Tensepose-Replica that served it;
  // budgetS replaces the retry budget for this call.
  request(base, method, p, { token, body, budgetS } = {}) {
    return this.run(async () => {
      let r;
      try {
        r = await send(base, method, p, token, body, this.localAddress);
      } catch (cause) {
        throw Object.assign(new Error(`${method} ${p}: ${cause.code || cause.message}`),
          { retryable: true, reason: 'connect' });
      }
      const replica = r.headers['x-tensepose-replica'];
      if (replica) this.replicas[replica] = (this.replicas[replica] || 0) + 1;
      const text = r.text;
      if (r.status >= 200 && r.status < 300) return { json: text ? JSON.parse(text) : null, replica };
      const e = new Error(`${method} ${p}: HTTP ${r.status} ${text.slice(0, 300)}`);
      e.status = r.status;
      e.reason = String(r.status);
      const after = Number(r.headers['retry-after']);
      if (r.status === 503 && r.headers['retry-after'] !== undefined) {
        e.retryable = true;
        if (after > 0) e.retryAfterMs = after * 1000;
      } else if (r.status === 502 || r.status === 504) {
        e.retryable = true;
      }
      throw e;
    }, budgetS === undefined ? this.budgetMs : budgetS * 1000);
  }
}
