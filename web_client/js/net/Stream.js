// Stream: the session's WebSocket (protocol/README.md section 5). Says hello, hands text messages
// (checked by Protocol) and binary frames to its owner, numbers pose edits, and reconnects by
// itself with exponential backoff and jitter when the connection drops (a server restart keeps
// the session, so the page just carries on). The URL of each connection comes from an async
// function (the page asks for a single-use stream ticket each time); when that fails in a way a
// retry can cure (isRetryable: busy, session moving, proxy or network errors) the stream waits
// the server's Retry-After, or its backoff, and tries again, still "reconnecting"; any other
// failure (the session is gone) closes it for good. The WebSocket class and timers are injected
// so node tests drive it without a network.

import { helloMessage, isRetryable, poseMessage, parseServerMessage } from './Protocol.js';

export const StreamState = Object.freeze({
  CONNECTING: 'connecting',
  OPEN: 'open',
  RECONNECTING: 'reconnecting',
  CLOSED: 'closed',
});

const FIRST_DELAY_MS = 250;
const MAX_DELAY_MS = 8000;
const MAX_SEQ = 2 ** 32 - 1;

export class Stream {
  #url;
  #WebSocket;
  #timers;
  #random;
  #handlers;
  #socket = null;
  #timer = null;
  #attempt = 0;
  #state = StreamState.CLOSED;
  #nextSeq = 1;
  #final = false;
  #connection = 0; // counts connection attempts: a stale URL lookup is dropped

  // url: the stream URL, or an async function resolving to the URL of the next connection.
  // handlers: {state(state, detail, attempt), message(parsed), frame(ArrayBuffer), invalid(error),
  // failed(error): the URL lookup failed for good}; attempt counts the reconnects since the last
  // welcome.
  constructor(url, handlers, { WebSocketImpl = globalThis.WebSocket,
    timers = { set: (f, ms) => setTimeout(f, ms), clear: (id) => clearTimeout(id) },
    random = Math.random } = {}) {
    this.#url = url;
    this.#handlers = handlers;
    this.#WebSocket = WebSocketImpl;
    this.#timers = timers;
    this.#random = random;
  }

  get state() {
    return this.#state;
  }

  open() {
    this.#final = false;
    this.#connect();
  }

  // Closes for good: no reconnect.
  close() {
    this.#final = true;
    if (this.#timer !== null) this.#timers.clear(this.#timer);
    this.#timer = null;
    const socket = this.#socket;
    this.#socket = null;
    if (socket) socket.close(1000, 'client closed');
    this.#setState(StreamState.CLOSED, 'closed by the page');
  }

  // Sends a pose edit; returns its seq, or null when the connection is not open.
  sendPose(pose) {
    if (this.#state !== StreamState.OPEN) return null;
    const seq = this.#nextSeq;
    this.#nextSeq = seq >= MAX_SEQ ? 1 : seq + 1;
    this.#socket.send(poseMessage(seq, pose));
    return seq;
  }

  // Edits made over HTTP get their number from the server; later stream edits must be above it.
  noteEditSeq(editSeq) {
    if (editSeq + 1 > this.#nextSeq) this.#nextSeq = Math.min(editSeq + 1, MAX_SEQ);
  }

  async #connect() {
    this.#timer = null;
    const connection = ++this.#connection;
    this.#setState(this.#attempt === 0 ? StreamState.CONNECTING : StreamState.RECONNECTING,
      this.#attempt === 0 ? 'connecting' : `reconnecting (attempt ${this.#attempt})`);
    let url = this.#url;
    if (typeof url === 'function') {
      try {
        url = await url();
      } catch (error) {
        this.#lookupFailed(connection, error);
        return;
      }
      if (this.#final || connection !== this.#connection) return;
    }
    let socket;
    try {
      socket = new this.#WebSocket(url);
    } catch (error) {
      this.#handlers.invalid?.(error);
      this.#scheduleReconnect();
      return;
    }
    socket.binaryType = 'arraybuffer';
    this.#socket = socket;
    socket.onopen = () => socket.send(helloMessage());
    socket.onmessage = (event) => this.#receive(socket, event.data);
    socket.onclose = (event) => this.#closed(socket, event);
    socket.onerror = () => {}; // a close event follows and carries what we act on
  }

  #receive(socket, data) {
    if (socket !== this.#socket) return;
    if (typeof data !== 'string') {
      if (this.#state === StreamState.OPEN) this.#handlers.frame(data);
      return;
    }
    let message;
    try {
      message = parseServerMessage(data);
    } catch (error) {
      this.#handlers.invalid?.(error);
      return;
    }
    if (message.type === 'welcome') {
      this.#attempt = 0;
      this.noteEditSeq(message.editSeq);
      this.#setState(StreamState.OPEN, 'connected');
    } else if (message.type === 'error' && message.error.code === 'protocol_version') {
      this.#final = true; // the server closes; retrying cannot help
    }
    this.#handlers.message(message);
  }

  #closed(socket, event) {
    if (socket !== this.#socket) return;
    this.#socket = null;
    if (event.code === 1000 && event.reason === 'deleted') this.#final = true;
    if (this.#final) {
      this.#setState(StreamState.CLOSED,
        event.reason === 'deleted' ? 'the session was deleted' : 'closed');
      return;
    }
    this.#scheduleReconnect();
  }

  #lookupFailed(connection, error) {
    if (this.#final || connection !== this.#connection) return;
    if (isRetryable(error)) {
      this.#scheduleReconnect(error.retryAfterMs, `the server is not ready (${error.message})`);
      return;
    }
    this.#final = true;
    this.#setState(StreamState.CLOSED, error.message);
    this.#handlers.failed?.(error);
  }

  // Retries after the server's Retry-After when it gave one, else after the backoff.
  #scheduleReconnect(retryAfterMs = null, why = 'connection lost') {
    const backoff = Math.min(MAX_DELAY_MS, FIRST_DELAY_MS * 2 ** this.#attempt)
      * (0.5 + 0.5 * this.#random());
    const delay = retryAfterMs ?? backoff;
    this.#attempt += 1;
    this.#setState(StreamState.RECONNECTING, `${why}; retrying in ${(delay / 1000).toFixed(1)} s`);
    this.#timer = this.#timers.set(() => this.#connect(), delay);
  }

  #setState(state, detail) {
    this.#state = state;
    this.#handlers.state(state, detail, this.#attempt);
  }
}
