// Session: the page's use case layer. Opens a model (sample, mesh file or session file), keeps the
// state hub in step with the server through Api (HTTP) and Stream (WebSocket), announces the
// meshes the FramePipeline decodes (signals restMeshLoaded and frameDecoded, which the mesh view
// follows), and measures what the status bar shows. Commands and panels call these methods;
// none of them talks to the network directly.
// The name is the page's side of one server session (the server's is server/app/src/session.h:
// mesh, model, frame scheduler, listeners); the command-line tool has no session (RiggedMesh).

import { Stream } from '../net/Stream.js';
import {
  ApiError, describeError, poseDocument, sessionDocumentMesh, ticketStreamUrl,
} from '../net/Protocol.js';
import { Mode, WeightsStatus, ColorView, UpAxis, emptySkeleton } from './State.js';

const FPS_WINDOW_MS = 1000;

export class Session {
  #state;
  #api;
  #pipeline;
  #stream = null;
  #sendTimes = new Map();
  #shownTimes = [];
  #loadTicket = 0;
  // Saved STGM states (protocol/README.md 3.2): the first pose edit after a history step saves
  // the state before it, so the step's command can go back to it exactly.
  #stateNames = 0;
  #stateEpoch = 0; // bumped when the server drops its saved states (new model, new skeleton)
  #saveNext = true;
  #editStart = null;
  #statsFrames = 0; // frames computed, as the last stats message counted them

  constructor(state, api, pipeline) {
    this.#state = state;
    this.#api = api;
    this.#pipeline = pipeline;
  }

  get api() {
    return this.#api;
  }

  // ---- opening a model -----------------------------------------------------------------------

  // Each opening resolves to whether the model opened. `view`: {upAxis, mode, edited} to show
  // it with (mode: the step to open in; edited: it holds work not saved to a file).
  loadSample(name, view) {
    return this.#load(`Opening sample "${name}"`, () => this.#api.createFromSample(name),
      { name, ...view });
  }

  loadFile(file, format, view) {
    return this.#load(`Uploading ${file.name}`, () => this.#api.createFromFile(file, format,
      (fraction) => this.#state.setProgress({ label: `Uploading ${file.name}`, fraction })),
    { name: file.name, ...view });
  }

  // A session file saved by "Save session": its mesh creates the session, the document fills
  // it; the page's own part (`page`: step and up axis) says how to show it.
  async loadSessionFile(file, chooseUpAxis) {
    let doc;
    try {
      doc = JSON.parse(await file.text());
    } catch {
      this.#state.notify('error', `Could not open the model. ${file.name} is not a session file (not JSON).`);
      return false;
    }
    const { page, ...sessionDoc } = doc ?? {};
    const posed = Boolean(sessionDoc.weights) && (sessionDoc.pose?.joints?.length ?? 0) > 0;
    const view = { upAxis: pageUpAxis(page) ?? chooseUpAxis(file.name),
      mode: pageMode(page) ?? (posed ? Mode.POSE : Mode.SKELETON) };
    return this.#load(`Opening ${file.name}`, async () => {
      const mesh = sessionDocumentMesh(sessionDoc);
      const session = await this.#api.createFromFile(mesh, 'drc');
      const summary = await this.#api.putDocument(sessionDoc); // a failure deletes the new session
      return { ...session, hasSkeleton: summary.skeleton === true, hasWeights: summary.weights === true };
    }, { name: file.name, ...view });
  }

  // The session this tab had before a reload (TabSession's record): nothing is created, and a
  // failure deletes nothing.
  // Resolves to 'resumed', 'gone' (the server has no such session, or not with this token) or
  // 'failed' (anything else: the server is down, say; the record is still good).
  async resume(record) {
    let code = null;
    const resumed = await this.#load('Resuming your session', async () => {
      this.#api.session = { id: record.id, token: record.token };
      const info = await this.#api.info().catch((error) => {
        code = error.code;
        throw error;
      });
      // The stream URL of the server as it runs now (its --ws-port may differ from the run
      // that created the session), not the one the tab kept.
      this.#api.session = { id: record.id, token: record.token, stream: info.stream,
        vertices: info.vertices, faces: info.faces, bbox: info.bbox,
        hasSkeleton: info.hasSkeleton, hasWeights: info.hasWeights };
      return this.#api.session;
    }, { name: record.name, upAxis: record.upAxis, mode: record.mode, edited: record.edited,
      resumed: true });
    if (resumed) return 'resumed';
    return code === 'not_found' ? 'gone' : 'failed';
  }

  // Creates the new session first, so a model that fails to open leaves the current one as it
  // was; only then is the previous session closed and deleted.
  async #load(label, create, view) {
    const ticket = ++this.#loadTicket;
    const previous = this.#api.session;
    this.#state.setProgress({ label, fraction: null });
    try {
      const session = await create();
      if (ticket !== this.#loadTicket) return false;
      this.#state.setProgress({ label: 'Loading the mesh', fraction: null });
      const info = await this.#api.info();
      const skeleton = session.hasSkeleton ? await this.#api.skeleton() : emptySkeleton();
      const meshBytes = await this.#api.restMesh();
      this.#stream?.close(); // the worker is about to take the new mesh: no more old frames
      this.#stream = null;
      this.#forgetSavedStates();
      const rest = await this.#pipeline.decodeMesh(meshBytes);
      if (previous) this.#api.deleteSession(previous);
      const mode = openingMode(view.mode, skeleton, session.hasWeights);
      const pose = mode === Mode.POSE ? await this.#api.pose() : null;
      this.#state.signals.restMeshLoaded.dispatch(rest);
      this.#state.setUpAxis(view.upAxis ?? UpAxis.Y);
      this.#state.setSession({ ...session, name: view.name, quantization: info.quantization });
      this.#state.setSkeleton(skeleton, info.branches);
      this.#state.setWeights(session.hasWeights ? WeightsStatus.READY : WeightsStatus.NONE);
      if (pose) this.#state.setJointStates(pose.joints);
      this.#state.setMode(mode);
      this.#state.setEdited(view.edited === true);
      if (session.hasWeights) await this.refreshColors();
      this.#openStream(session);
      this.#state.notify('info', view.resumed
        ? `Resumed the session of this tab (${skeleton.joints.length} joints, ${mode} step), as it was before the reload.`
        : `Loaded: ${session.vertices.toLocaleString()} vertices, ${session.faces.toLocaleString()} faces.`);
      return true;
    } catch (error) {
      const created = this.#api.session;
      if (created && created !== previous && !view.resumed) await this.#api.deleteSession(created);
      this.#api.session = previous;
      this.#state.notify('error', view.resumed
        ? `Could not resume the session of this tab. ${describeError(error)}`
        : `Could not open the model. ${describeError(error)}`);
      return false;
    } finally {
      if (ticket === this.#loadTicket) this.#state.setProgress(null);
    }
  }

  // Every connection opens with a fresh single-use stream ticket, so the bearer token is never in
  // a URL (proxy logs keep URLs). A reconnect first reads the session again (GET /sessions/{id}):
  // its `stream` follows a server restarted on another --ws-port, and a browser, which cannot see
  // why an upgrade failed, learns over HTTP that the session is gone and stops retrying. Busy or
  // moving servers and proxy errors are retried by the Stream (still "reconnecting").
  #openStream(session) {
    let reconnect = false;
    const stream = new Stream(async () => {
      if (reconnect) session.stream = (await this.#api.info()).stream;
      reconnect = true;
      const { ticket } = await this.#api.streamTicket();
      return ticketStreamUrl(session.stream, ticket);
    }, {
      state: (state, detail) => this.#state.setConnection(state, detail),
      message: (message) => this.#onMessage(message),
      frame: (buffer) => this.#pipeline.pushFrame(buffer),
      invalid: (error) => this.#state.notify('error', `Bad message from the server: ${error.message}`),
      failed: (error) => this.#state.notify('error', describeError(error)),
    });
    this.#stream = stream;
    stream.open();
  }

  #onMessage(message) {
    switch (message.type) {
      case 'welcome':
        this.#pipeline.resetSequence();
        this.#sendTimes.clear();
        this.#statsFrames = 0; // stats count from the opening of each connection
        break;
      case 'progress':
        this.#state.setProgress({ label: `Computing ${message.task}`, fraction: message.fraction });
        break;
      case 'error':
        this.#state.notify('error', describeError(new ApiError(message.error)));
        break;
      case 'stats': {
        // The times are means over the frames since the previous stats message, 0 when there
        // were none: an idle second keeps showing the last frames' times.
        const newFrames = message.frames > this.#statsFrames;
        this.#statsFrames = message.frames;
        this.#state.updateStats({ serverDropped: message.dropped, coalesced: message.coalesced,
          ...(newFrames ? { solveMs: message.solveMs, blendMs: message.blendMs,
            encodeMs: message.encodeMs, serverLatencyMs: message.editToFrameMs } : {}) });
        break;
      }
      default:
        break; // skeleton: this page is the one that changed it and has the bound answer
    }
  }

  // A frame's joint states follow the skeleton's joint order; a frame of another skeleton (one
  // computed before this page's skeleton change reached the server) names none of this one's.
  #showJoints(joints) {
    const skeleton = this.#state.skeleton.joints;
    if (joints.length === 0 || joints.length !== skeleton.length) return;
    this.#state.setJointStates(joints.map((joint, i) => ({ id: skeleton[i].id, ...joint })));
  }

  // Called by the pipeline for every frame that is newer than the one shown.
  showFrame(result) {
    this.#state.signals.frameDecoded.dispatch(result);
    this.#pipeline.recycle(result);
    this.#showJoints(result.joints);
    const now = performance.now();
    this.#shownTimes.push(now);
    while (this.#shownTimes[0] < now - FPS_WINDOW_MS) this.#shownTimes.shift();
    const stats = { frame: result.frame, editSeq: result.editSeq, decodeMs: result.decodeMs,
      fps: this.#shownTimes.length, dropped: this.#pipeline.counters.dropped };
    for (const [seq, sent] of this.#sendTimes) {
      if (seq > result.editSeq) continue;
      if (seq === result.editSeq) stats.latencyMs = now - sent;
      this.#sendTimes.delete(seq);
    }
    this.#state.updateStats(stats);
  }

  frameFailed(message) {
    this.#state.notify('error', `A frame could not be decoded: ${message}`);
  }

  // ---- skeleton ------------------------------------------------------------------------------

  async pick(origin, direction) {
    return this.#api.pick(origin, direction);
  }

  // Sends the whole skeleton (the server needs one joint at least) and adopts the bound answer.
  // The server drops the weights and frees every joint, so the page does the same.
  async commitSkeleton(skeleton) {
    const bound = skeleton.joints.length > 0 ? await this.#api.putSkeleton(skeleton)
      : { skeleton, branches: [] };
    this.#forgetSavedStates();
    this.#state.setEdited(true);
    this.#state.jointStates = new Map();
    this.#state.setSkeleton(bound.skeleton, bound.branches);
    this.#state.setWeights(WeightsStatus.NONE);
  }

  // ---- weights -------------------------------------------------------------------------------

  async computeWeights() {
    const { skeleton } = this.#state;
    if (skeleton.segments.length === 0) {
      this.#state.notify('error', 'Link at least two joints by a segment before computing weights.');
      return false;
    }
    this.#state.setWeights(WeightsStatus.COMPUTING);
    this.#state.setProgress({ label: 'Computing weights', fraction: 0 });
    try {
      const result = await this.#api.computeWeights({ gamma: skeleton.gamma,
        joints: skeleton.joints.map(({ id, alpha, beta }) => ({ id, alpha, beta })) });
      this.#state.setWeights(WeightsStatus.READY);
      this.#state.setEdited(true);
      await this.refreshColors();
      this.#state.notify('info', `Weights computed in ${Math.round(result.ms)} ms.`);
      return true;
    } catch (error) {
      this.#state.setWeights(WeightsStatus.NONE);
      this.#state.notify('error', `Weights failed. ${describeError(error)}`);
      return false;
    } finally {
      this.#state.setProgress(null);
    }
  }

  // The region brush: `body` as Api.putRegions takes it; `regions` the painted regions after it,
  // which the page's skeleton then carries (a later skeleton change sends them along).
  async paintRegions(body, regions) {
    this.#state.setProgress({ label: 'Computing weights', fraction: 0 });
    try {
      await this.#api.putRegions(body);
      this.#state.setSkeleton({ ...this.#state.skeleton, regions });
      this.#state.setEdited(true);
      this.#state.regions = null;
      this.#state.heat = null;
      this.#state.setWeights(WeightsStatus.READY);
      await this.refreshColors();
    } finally {
      this.#state.setProgress(null);
    }
  }

  // Fetches what the colour view needs: regions, and the selected joint's weights for the heat map.
  async refreshColors() {
    const state = this.#state;
    if (state.weights !== WeightsStatus.READY && state.weights !== WeightsStatus.STALE) return;
    try {
      if (!state.regions) state.setRegions(await this.#api.regions());
      const joint = state.selectedJoint();
      if (state.colorView === ColorView.HEAT && joint && state.heat?.joint !== joint.id) {
        state.setHeat(await this.#api.jointWeights(joint.id));
      }
    } catch (error) {
      state.notify('error', `Could not fetch the weights. ${describeError(error)}`);
    }
  }

  // ---- pose ----------------------------------------------------------------------------------

  // entries: [{id, fixed, position?, rotation?}]; over the stream when it is open, else HTTP.
  #forgetSavedStates() {
    this.#stateEpoch += 1;
    this.armStateSave();
  }

  // A fresh name for a saved STGM state, and the epoch saved names belong to.
  newStateName() {
    this.#stateNames += 1;
    return `state-${this.#stateNames}`;
  }

  get stateEpoch() {
    return this.#stateEpoch;
  }

  // The name the state before the edits since the last history step was saved under (null if
  // none was sent); the next edit saves again.
  takeEditStart() {
    const name = this.#editStart;
    this.armStateSave();
    return name;
  }

  armStateSave() {
    this.#saveNext = true;
    this.#editStart = null;
  }

  // `stateOps`: { save, restore, reset } of the pose document (protocol/README.md 3.2).
  async sendPose(entries, replace = false, stateOps = {}) {
    const doc = { ...poseDocument(entries, replace), ...stateOps };
    this.#state.setEdited(true);
    if (this.#saveNext && doc.save === undefined && doc.restore === undefined) {
      doc.save = this.newStateName();
      this.#editStart = doc.save;
    }
    this.#saveNext = false;
    const seq = this.#stream?.sendPose(doc) ?? null;
    if (seq !== null) {
      this.#sendTimes.set(seq, performance.now());
      this.#state.updateStats({ lastSentSeq: seq });
      return;
    }
    const answer = await this.#api.putPose(doc);
    this.#stream?.noteEditSeq(answer.editSeq);
    this.#state.setJointStates(answer.joints);
    this.#state.updateStats({ lastSentSeq: answer.editSeq });
  }

  // The pose entries that put `ids` back where they are now (for undo).
  poseEntries(ids) {
    return ids.map((id) => {
      const joint = this.#state.jointStates.get(id);
      return joint?.fixed ? { id, fixed: true, position: [...joint.position],
        rotation: [...joint.rotation] } : { id, fixed: false };
    });
  }

  // Entries that move every fixed joint back to its rest position and orientation; sent with
  // "reset", which puts the whole structure (the free joints too) back at rest.
  resetEntries() {
    return this.#state.skeleton.joints
      .filter((joint) => this.#state.jointStates.get(joint.id)?.fixed)
      .map((joint) => ({ id: joint.id, fixed: true, position: [...joint.position],
        rotation: [0, 0, 0, 1] }));
  }

  // Entries that pin the skeleton's end joints (degree 0 or 1) where they are: a first pose for
  // someone who does not know yet that free joints follow the fixed ones.
  pinEndsEntries() {
    const degree = new Map(this.#state.skeleton.joints.map((joint) => [joint.id, 0]));
    for (const [a, b] of this.#state.skeleton.segments) {
      degree.set(a, degree.get(a) + 1);
      degree.set(b, degree.get(b) + 1);
    }
    return this.#state.skeleton.joints.filter((joint) => degree.get(joint.id) <= 1)
      .map((joint) => {
        const solved = this.#state.jointStates.get(joint.id);
        return { id: joint.id, fixed: true, position: [...(solved?.position ?? joint.position)],
          rotation: [...(solved?.rotation ?? [0, 0, 0, 1])] };
      });
  }

  // ---- keeping -------------------------------------------------------------------------------

  async exportMesh(format) {
    return this.#api.exportBlob(format);
  }

  async sessionDocument() {
    return this.#api.document();
  }
}

// The step a model opens in: the one asked for, where the session allows it (posing needs
// weights; weights need a segment).
function openingMode(wanted, skeleton, hasWeights) {
  if (wanted === Mode.POSE && hasWeights) return Mode.POSE;
  if ((wanted === Mode.WEIGHTS || wanted === Mode.POSE) && skeleton.segments.length > 0) {
    return Mode.WEIGHTS;
  }
  return Mode.SKELETON;
}

function pageMode(page) {
  return Object.values(Mode).includes(page?.step) ? page.step : null;
}

function pageUpAxis(page) {
  return Object.values(UpAxis).includes(page?.up) ? page.up : null;
}
