// FramePipeline: the main thread's side of frame decoding. Keeps at most one frame in the worker
// and one waiting (a newer arrival replaces the waiting one: stale frames are dropped, never
// queued), drops results older than what is shown, and recycles the typed arrays once the view
// has copied them. Each frame carries its own joint states (decoded by the worker). A frame that
// names a skin basis the worker does not hold comes back undecoded: the pipeline fetches GET
// /skin (fetchSkin), hands it to the worker and sends the frame again (or a newer one that came
// meanwhile); a version it already fetched without getting it (the weights changed again) drops
// the frame instead of asking again: a newer frame names the newer skin.

export class FramePipeline {
  #worker;
  #onFrame;
  #onError;
  #ready = null;
  #readyHandlers = null;
  #meshRequests = new Map();
  #nextMeshId = 1;
  #inFlight = false;
  #pending = null;
  #lastShown = 0;
  #fetchSkin;
  #skinAsked = 0; // the skin version last fetched for a frame that needed it
  counters = { received: 0, dropped: 0, shown: 0, errors: 0 };

  // worker: {postMessage(message, transfer), onmessage}; onFrame(result) gets
  // {frame, editSeq, vertexCount, joints, positions, normals, bounds, decodeMs} and must call
  // recycle(result) when done with its arrays; onError(message) for a frame that failed;
  // fetchSkin() resolves to the bytes (ArrayBuffer) of the session's GET /skin.
  constructor(worker, { onFrame, onError, fetchSkin }) {
    this.#worker = worker;
    this.#fetchSkin = fetchSkin;
    this.#onFrame = onFrame;
    this.#onError = onError;
    worker.onmessage = (event) => this.#receive(event.data);
  }

  init(decoderPath) {
    this.#ready = new Promise((resolve, reject) => {
      this.#readyHandlers = { resolve, reject };
    });
    this.#worker.postMessage({ type: 'init', decoderPath }, []);
    return this.#ready;
  }

  // Decodes the rest mesh; resolves to {positions, normals, indices, bounds}. Waits for init: the
  // worker handles a mesh at once, and a mesh that arrives while the decoder is still loading
  // (a model opened right after the page loads) would fail.
  decodeMesh(buffer) {
    const id = this.#nextMeshId++;
    return new Promise((resolve, reject) => {
      this.#meshRequests.set(id, { resolve, reject });
      const post = () => this.#worker.postMessage({ type: 'mesh', id, buffer }, [buffer]);
      if (!this.#ready) {
        post();
        return;
      }
      this.#ready.then(post, (error) => {
        this.#meshRequests.delete(id);
        reject(error);
      });
    });
  }

  // A new connection (or a restarted server) may number frames from 1 again.
  resetSequence() {
    this.#skinAsked = 0;
    this.#lastShown = 0;
  }

  pushFrame(buffer) {
    this.counters.received += 1;
    if (this.#inFlight) {
      if (this.#pending) this.counters.dropped += 1;
      this.#pending = buffer;
      return;
    }
    this.#send(buffer);
  }

  recycle(result) {
    this.#worker.postMessage({ type: 'recycle', positions: result.positions,
      normals: result.normals }, [result.positions.buffer, result.normals.buffer]);
  }

  #send(buffer) {
    this.#inFlight = true;
    this.#worker.postMessage({ type: 'frame', buffer }, [buffer]);
  }

  #next() {
    this.#inFlight = false;
    if (this.#pending) {
      const buffer = this.#pending;
      this.#pending = null;
      this.#send(buffer);
    }
  }

  // Still in flight while the skin is fetched: newer frames wait as #pending, the newest wins.
  #needSkin({ version, buffer }) {
    if (version === this.#skinAsked) {
      this.counters.dropped += 1;
      this.#next();
      return;
    }
    this.#skinAsked = version;
    if (!this.#pending) this.#pending = buffer;
    else this.counters.dropped += 1;
    this.#fetchSkin().then(
      (skin) => this.#worker.postMessage({ type: 'skin', buffer: skin }, [skin]),
      (error) => {
        this.counters.errors += 1;
        this.#onError(`skin basis: ${error.message ?? error}`);
        this.#next();
      });
  }

  #receive(message) {
    switch (message.type) {
      case 'ready':
        this.#readyHandlers?.resolve();
        break;
      case 'failed':
        this.#readyHandlers?.reject(new Error(`frame decoder failed to load: ${message.message}`));
        break;
      case 'mesh':
      case 'meshError': {
        const request = this.#meshRequests.get(message.id);
        this.#meshRequests.delete(message.id);
        if (message.type === 'mesh') request?.resolve(message);
        else request?.reject(new Error(`rest mesh: ${message.message}`));
        break;
      }
      case 'frame':
        this.#next();
        if (message.frame <= this.#lastShown) {
          this.counters.dropped += 1;
          this.recycle(message);
          break;
        }
        this.#lastShown = message.frame;
        this.counters.shown += 1;
        this.#onFrame(message);
        break;
      case 'needSkin':
        this.#needSkin(message);
        break;
      case 'skin':
        this.#next();
        break;
      case 'frameError':
      case 'skinError':
        this.#next();
        this.counters.errors += 1;
        this.#onError(message.message);
        break;
    }
  }
}
