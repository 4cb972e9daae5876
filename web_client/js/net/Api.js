// Api: the HTTP half of the protocol (protocol/README.md section 4) for one page. Every call
// sends the session's bearer token, turns a failed response into an ApiError with the server's
// code, message and path, and returns checked values (Protocol.js). Uploads go through
// XMLHttpRequest because fetch reports no upload progress.

import {
  API_BASE, ApiError, errorFromResponse, retryAfterMs, parseJointStates, parseJointWeights, parsePick,
  parseBranchChains, parseRegions, parseSamples, parseSessionCreated, parseSessionInfo, parseSkeleton,
  parseStreamTicket, skeletonDocument,
} from './Protocol.js';

export class Api {
  #base;
  #session = null;

  constructor(base = API_BASE) {
    this.#base = base;
  }

  get session() {
    return this.#session;
  }

  // Which session the calls go to (the page switches back when opening another one failed).
  set session(session) {
    this.#session = session;
  }

  async #request(method, path, { body, json, accept = 'application/json', auth = true } = {}) {
    const headers = { Accept: accept };
    if (auth && this.#session) headers.Authorization = `Bearer ${this.#session.token}`;
    let payload = body;
    if (json !== undefined) {
      headers['Content-Type'] = 'application/json';
      payload = JSON.stringify(json);
    }
    let response;
    try {
      response = await fetch(`${this.#base}${path}`, { method, headers, body: payload });
    } catch (error) {
      throw new ApiError({ code: 'network', message: `cannot reach the server (${error.message})` });
    }
    if (!response.ok) {
      throw errorFromResponse(response.status, await response.text(),
        retryAfterMs(response.headers.get('Retry-After')));
    }
    return response;
  }

  #sessionPath(path) {
    if (!this.#session) throw new ApiError({ code: 'conflict', message: 'no model is loaded' });
    return `/sessions/${this.#session.id}${path}`;
  }

  async #json(method, path, options) {
    return (await this.#request(method, this.#sessionPath(path), options)).json();
  }

  async samples() {
    const response = await this.#request('GET', '/samples', { auth: false });
    return parseSamples(await response.json());
  }

  async createFromSample(name) {
    const response = await this.#request('POST', '/sessions', { json: { sample: name }, auth: false });
    return this.#adopt(await response.json());
  }

  // Uploads mesh bytes (a File, Blob or typed array) of `format`; onProgress(fraction) as the
  // bytes go out.
  createFromFile(data, format, onProgress) {
    return new Promise((resolve, reject) => {
      const xhr = new XMLHttpRequest();
      xhr.open('POST', `${this.#base}/sessions?format=${encodeURIComponent(format)}`);
      xhr.setRequestHeader('Content-Type', 'application/octet-stream');
      xhr.upload.onprogress = (event) => {
        if (event.lengthComputable) onProgress?.(event.loaded / event.total);
      };
      xhr.onload = () => {
        if (xhr.status < 200 || xhr.status >= 300) {
          reject(errorFromResponse(xhr.status, xhr.responseText));
          return;
        }
        try {
          resolve(this.#adopt(JSON.parse(xhr.responseText)));
        } catch (error) {
          reject(error);
        }
      };
      xhr.onerror = () => reject(new ApiError({ code: 'network',
        message: 'the upload did not reach the server' }));
      xhr.send(data);
    });
  }

  #adopt(body) {
    this.#session = parseSessionCreated(body);
    return this.#session;
  }

  async info() {
    return parseSessionInfo(await this.#json('GET', ''));
  }

  // A single-use ticket for the next stream connection (protocol/README.md section 4): the
  // stream URL then carries it instead of the bearer token.
  async streamTicket() {
    return parseStreamTicket(await this.#json('POST', '/stream-ticket'));
  }

  // Deletes a session of this page (the one replaced by a newly opened model).
  async deleteSession(session) {
    try {
      const response = await fetch(`${this.#base}/sessions/${session.id}`,
        { method: 'DELETE', headers: { Authorization: `Bearer ${session.token}` } });
      await response.body?.cancel();
    } catch {
      // The server is unreachable: the session expires there by its idle timeout.
    }
    if (this.#session === session) this.#session = null;
  }

  async restMesh() {
    const response = await this.#request('GET', this.#sessionPath('/mesh'),
      { accept: 'application/x-draco' });
    return response.arrayBuffer();
  }

  // The skin basis frames are predicted with (protocol/README.md section 6.2), as bytes.
  async skin() {
    const response = await this.#request('GET', this.#sessionPath('/skin'),
      { accept: 'application/octet-stream' });
    return response.arrayBuffer();
  }

  async pick(origin, direction) {
    return parsePick(await this.#json('POST', '/pick', { json: { origin, direction } }));
  }

  async skeleton() {
    return parseSkeleton(await this.#json('GET', '/skeleton'));
  }

  // Sends the whole skeleton; resolves to {skeleton, branches}: the bound skeleton the server
  // made of it, and its branches (id chains).
  async putSkeleton(skeleton) {
    const body = await this.#json('PUT', '/skeleton', { json: skeletonDocument(skeleton) });
    return { skeleton: parseSkeleton(body.skeleton, '/skeleton'),
      branches: parseBranchChains(body.branches, '/branches') };
  }

  async computeWeights(options) {
    return this.#json('POST', '/weights', { json: options });
  }

  // The region brush (PUT /regions): {joint, vertices} paints (joint null: erases), {regions}
  // replaces every painted region; resolves to the weights response.
  async putRegions(body) {
    return this.#json('PUT', '/regions', { json: body });
  }

  async regions() {
    return parseRegions(await this.#json('GET', '/weights'), this.#session.vertices);
  }

  async jointWeights(id) {
    return parseJointWeights(await this.#json('GET', `/weights?joint=${encodeURIComponent(id)}`),
      this.#session.vertices);
  }

  async pose() {
    const body = await this.#json('GET', '/pose');
    return { joints: parseJointStates(body.joints, '/joints'), editSeq: body.edit_seq };
  }

  async putPose(doc) {
    const body = await this.#json('PUT', '/pose', { json: doc });
    return { joints: parseJointStates(body.joints, '/joints'), editSeq: body.edit_seq };
  }

  // A mesh format, or 'rig': the skinned glTF of GET /rig.
  async exportBlob(format) {
    const path = format === 'rig' ? '/rig' : `/export?format=${encodeURIComponent(format)}`;
    const response = await this.#request('GET', this.#sessionPath(path), { accept: '*/*' });
    return response.blob();
  }

  async document() {
    return this.#json('GET', '/document');
  }

  async putDocument(doc) {
    return this.#json('PUT', '/document', { json: doc });
  }
}
