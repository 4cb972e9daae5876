// State: the page's one state hub (three.js editor pattern). Holds what the user is working on
// (session, skeleton, mode, selection, solved joints, weights, connection, statistics) and
// announces each change through its own named signal; views listen, nobody polls. Setters
// here change state only; talking to the server is Session's job.

import { Signal } from './Signal.js';

export const Mode = Object.freeze({ SKELETON: 'skeleton', WEIGHTS: 'weights', POSE: 'pose' });
export const WeightsStatus = Object.freeze({
  NONE: 'none', COMPUTING: 'computing', READY: 'ready', STALE: 'stale',
});
export const ColorView = Object.freeze({ SHADED: 'shaded', REGIONS: 'regions', HEAT: 'heat' });
export const UpAxis = Object.freeze({ Y: 'y', Z: 'z' });

// A session's skeleton before one is placed: the server's defaults for stiffness c and gamma
// (protocol/README.md, the skeleton document).
export function emptySkeleton() {
  return { joints: [], segments: [], stiffness: 1, gamma: 1.5, regions: [] };
}

export class State {
  signals = {
    sessionChanged: new Signal(),
    modeChanged: new Signal(),
    skeletonChanged: new Signal(),
    selectionChanged: new Signal(),
    jointStatesChanged: new Signal(),
    weightsChanged: new Signal(),
    colorViewChanged: new Signal(),
    transformModeChanged: new Signal(),
    progressChanged: new Signal(),
    connectionChanged: new Signal(),
    statsChanged: new Signal(),
    historyChanged: new Signal(),
    upAxisChanged: new Signal(),
    editedChanged: new Signal(),
    brushChanged: new Signal(),
    restMeshLoaded: new Signal(), // {positions, normals, indices, bounds} of a model opened
    frameDecoded: new Signal(), // a posed frame from the worker, newer than the one shown
    message: new Signal(),
  };

  session = null; // {id, token, stream, vertices, faces, bbox, quantization, name}
  mode = Mode.SKELETON;
  skeleton = emptySkeleton();
  branches = [];
  selection = null; // {kind: 'joint', id} | {kind: 'segment', pair: [a, b]} | {kind: 'branch', index}
  jointStates = new Map(); // id -> {position, rotation, fixed}, as the last shown frame has them
  weights = WeightsStatus.NONE;
  regions = null; // {joints, regions: Int32Array}
  heat = null; // {joint, weights: Float32Array}
  colorView = ColorView.SHADED;
  transformMode = 'translate'; // the gizmo's: 'translate' | 'rotate'
  progress = null; // {label, fraction} while a long task runs
  connection = { state: 'closed', detail: 'no model loaded' };
  stats = {};
  upAxis = UpAxis.Y; // which model axis is shown pointing up (display only, never sent)
  edited = false; // the session changed since it was opened or saved to a file
  // The region brush of the Weights step: on, painting into the selected joint or erasing back
  // to the automatic regions, radius in screen pixels.
  brush = { on: false, erase: false, radiusPx: 24 };

  setSession(session) {
    this.session = session;
    this.selection = null;
    this.jointStates = new Map();
    this.regions = null;
    this.heat = null;
    this.edited = false;
    this.stats = {}; // the numbers of the previous model mean nothing for this one
    this.signals.sessionChanged.dispatch(session);
    this.signals.statsChanged.dispatch(this.stats);
  }

  setUpAxis(axis) {
    if (axis === this.upAxis) return;
    this.upAxis = axis;
    this.signals.upAxisChanged.dispatch(axis);
  }

  setEdited(edited) {
    if (edited === this.edited) return;
    this.edited = edited;
    this.signals.editedChanged.dispatch(edited);
  }

  setBrush(changes) {
    Object.assign(this.brush, changes);
    this.signals.brushChanged.dispatch(this.brush);
  }

  setMode(mode) {
    if (mode === this.mode) return;
    this.mode = mode;
    this.signals.modeChanged.dispatch(mode);
  }

  // `chains`: the skeleton's branches as the server derived them (Protocol's
  // parseBranchChains); without them the branches stay as they are, which is right for a
  // skeleton with the same segments (a joint dragged, a weight parameter) and for one without
  // segments.
  setSkeleton(skeleton, chains = null) {
    this.skeleton = skeleton;
    if (chains) this.branches = branchesOfChains(chains, skeleton.segments);
    else if (skeleton.segments.length === 0) this.branches = [];
    const ids = new Set(skeleton.joints.map((joint) => joint.id));
    for (const id of [...this.jointStates.keys()]) if (!ids.has(id)) this.jointStates.delete(id);
    // A selection the new skeleton lacks (a renamed or deleted joint) is dropped before anyone
    // hears of the skeleton: listeners look the selected joints up in it.
    const selectionLost = !this.#selectionValid();
    if (selectionLost) this.selection = null;
    this.signals.skeletonChanged.dispatch(skeleton);
    if (selectionLost) this.signals.selectionChanged.dispatch(null);
  }

  joint(id) {
    return this.skeleton.joints.find((joint) => joint.id === id) ?? null;
  }

  select(selection) {
    this.selection = selection;
    this.signals.selectionChanged.dispatch(selection);
  }

  selectedJoint() {
    return this.selection?.kind === 'joint' ? this.joint(this.selection.id) : null;
  }

  // Joint ids the selection moves as one in pose mode.
  selectedJointIds() {
    if (!this.selection) return [];
    if (this.selection.kind === 'joint') return [this.selection.id];
    if (this.selection.kind === 'branch') return [...this.branches[this.selection.index].joints];
    return [];
  }

  setJointStates(states) {
    for (const state of states) this.jointStates.set(state.id, state);
    this.signals.jointStatesChanged.dispatch(this.jointStates);
  }

  setWeights(status) {
    this.weights = status;
    if (status === WeightsStatus.NONE) {
      this.regions = null;
      this.heat = null;
    }
    this.signals.weightsChanged.dispatch(status);
  }

  setRegions(regions) {
    this.regions = regions;
    this.signals.weightsChanged.dispatch(this.weights);
  }

  setHeat(heat) {
    this.heat = heat;
    this.signals.weightsChanged.dispatch(this.weights);
  }

  setColorView(view) {
    this.colorView = view;
    this.signals.colorViewChanged.dispatch(view);
  }

  setTransformMode(mode) {
    this.transformMode = mode;
    this.signals.transformModeChanged.dispatch(mode);
  }

  setProgress(progress) {
    this.progress = progress;
    this.signals.progressChanged.dispatch(progress);
  }

  setConnection(state, detail) {
    this.connection = { state, detail };
    this.signals.connectionChanged.dispatch(this.connection);
  }

  updateStats(values) {
    Object.assign(this.stats, values);
    this.signals.statsChanged.dispatch(this.stats);
  }

  // level: 'info' | 'error'
  notify(level, text) {
    this.signals.message.dispatch({ level, text });
  }

  #selectionValid() {
    const s = this.selection;
    if (!s) return true;
    if (s.kind === 'joint') return this.joint(s.id) !== null;
    if (s.kind === 'segment') return this.segmentIndex(s.pair) >= 0;
    return false; // branches are renumbered whenever segments change
  }

  // Index of the segment joining the two ids (either order), or -1.
  segmentIndex([a, b]) {
    return this.skeleton.segments.findIndex(([x, y]) => (x === a && y === b) || (x === b && y === a));
  }
}

// The server's branch chains (joint ids in chain order, a cycle repeating its first joint) as
// the page uses them: {joints: each joint once, in chain order; segments: indices into
// `segments` of the chain's links}. A branch is selected to move as one (design/STGM.md
// section 1); the server derives them (tp::branches), the page only looks its segments up.
export function branchesOfChains(chains, segments) {
  const indexOf = (a, b) => segments.findIndex(([x, y]) => (x === a && y === b) || (x === b && y === a));
  return chains.map((chain) => {
    const links = chain.slice(1).map((id, k) => indexOf(chain[k], id));
    if (links.includes(-1)) throw new Error(`branch ${chain.join('-')} is not a chain of segments`);
    const closed = chain.length > 2 && chain[0] === chain.at(-1);
    return { joints: closed ? chain.slice(0, -1) : [...chain], segments: links };
  });
}
