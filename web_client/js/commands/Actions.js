// Actions: everything a user can ask for, by name, for the toolbar, the panels, the keyboard and
// the canvas (Interaction's clicks, JointGizmo's drags) alike: the one place commands are made.
// Each action turns the request into a command (undoable edits), a session call, or a state
// change, and reports failures as messages.

import { Mode, WeightsStatus, ColorView, UpAxis } from '../app/State.js';
import { upAxisOfFormat } from '../app/UpAxis.js';
import { describeError, formatFromFileName, UPLOAD_FORMAT_NAMES } from '../net/Protocol.js';
import { SkeletonEditCommand } from './SkeletonEditCommand.js';
import { PoseEditCommand } from './PoseEditCommand.js';
import { RegionPaintCommand } from './RegionPaintCommand.js';
import { saveBlob } from '../ui/dom.js';

const MAX_ID_BYTES = 64;

export class Actions {
  #state;
  #session;
  #history;
  #viewport;

  #confirm;
  #upAxes;

  // confirm(question) resolves to whether the user agreed (ConfirmDialog); upAxes: UpAxisMemory.
  constructor({ state, session, history, viewport, confirm, upAxes }) {
    this.#state = state;
    this.#session = session;
    this.#history = history;
    this.#viewport = viewport;
    this.#confirm = confirm;
    this.#upAxes = upAxes;
  }

  #fail(prefix) {
    return (error) => this.#state.notify('error', `${prefix} ${describeError(error)}`);
  }

  #editSkeleton(label, change) {
    return this.#history.execute(new SkeletonEditCommand(this.#session, label,
      { state: this.#state, change })).catch(this.#fail(`${label} failed.`));
  }

  #editPose(label, ids, after, options = {}) {
    const before = this.#session.poseEntries(ids);
    return this.#history.execute(new PoseEditCommand(this.#session, this.#state, label, before,
      after, options)).catch(this.#fail(`${label} failed.`));
  }

  // ---- models and files ----------------------------------------------------------------------

  // Opening another model replaces the current session (the server deletes it): when that
  // would discard work not saved to a file, the user is asked first. Resolves to whether the
  // model opened.
  async openSample(name) {
    if (!(await this.#mayDiscard(`sample "${name}"`))) return false;
    const key = `sample:${name}`; // the server generates its samples Y-up
    return this.#session.loadSample(name, { name: key, upAxis: this.#upAxes.choose(key, UpAxis.Y) });
  }

  // A dropped or chosen file: a mesh, or a session file saved by "Save session".
  async openFile(file) {
    const session = /\.(json|tpsession)$/i.test(file.name);
    const format = formatFromFileName(file.name);
    if (!session && !format) {
      this.#state.notify('error', `${file.name}: unknown file type. Use ${UPLOAD_FORMAT_NAMES.join(', ')}, or a saved session (.json).`);
      return false;
    }
    if (!(await this.#mayDiscard(file.name))) return false;
    const upAxis = (name) => this.#upAxes.choose(name, upAxisOfFormat(name));
    if (session) return this.#session.loadSessionFile(file, upAxis);
    return this.#session.loadFile(file, format, { upAxis: upAxis(file.name) });
  }

  async #mayDiscard(what) {
    if (!this.#state.session || !this.#state.edited) return true;
    return this.#confirm({
      title: `Open ${what}?`,
      text: 'The current model has changes not saved to a file. Opening another model discards them (use "Save session" first to keep them).',
      accept: 'Discard and open',
    });
  }

  // Shows the model with `axis` ('y' or 'z') up, remembered for files of this name.
  setUpAxis(axis) {
    const state = this.#state;
    state.setUpAxis(axis);
    if (state.session) {
      this.#upAxes.set(state.session.name, axis);
      this.#viewport.frame(state.session.bbox);
    }
  }

  async exportMesh(format) {
    try {
      const name = format === 'rig' ? 'tensepose-rig.glb' : `tensepose-pose.${format}`;
      saveBlob(await this.#session.exportMesh(format), name);
    } catch (error) {
      this.#fail('Export failed.')(error);
    }
  }

  async saveSession() {
    try {
      const doc = await this.#session.sessionDocument();
      // The page's own part: which step and which way up to show it in when it is opened again
      // (taken off before the document goes back to the server).
      doc.page = { step: this.#state.mode, up: this.#state.upAxis };
      saveBlob(new Blob([JSON.stringify(doc)], { type: 'application/json' }),
        'tensepose-session.json');
      this.#state.setEdited(false);
    } catch (error) {
      this.#fail('Saving the session failed.')(error);
    }
  }

  frameModel() {
    if (this.#state.session) this.#viewport.frame(this.#state.session.bbox);
  }

  // ---- steps ---------------------------------------------------------------------------------

  async enterMode(mode) {
    const state = this.#state;
    if (!state.session) return;
    state.setMode(mode);
    if (mode !== Mode.POSE) return;
    if (state.weights !== WeightsStatus.READY) {
      if (state.skeleton.segments.length === 0) {
        state.notify('error', 'Build a skeleton first: place joints and link them (step 1).');
        state.setMode(Mode.SKELETON);
        return;
      }
      if (!(await this.computeWeights())) return;
    }
    if (![...state.jointStates.values()].some((joint) => joint.fixed)) {
      const entries = this.#session.pinEndsEntries();
      if (entries.length > 0) {
        await this.#editPose('Pin end joints', entries.map((e) => e.id), entries);
        state.notify('info', `Pinned the ${entries.length} end joints (red) so the model holds still. Drag one, or pin others with P.`);
      }
    }
  }

  undo() {
    return this.#history.undo().catch(this.#fail('Undo failed.'));
  }

  redo() {
    return this.#history.redo().catch(this.#fail('Redo failed.'));
  }

  // ---- skeleton ------------------------------------------------------------------------------

  deleteSelection() {
    const selection = this.#state.selection;
    if (this.#state.mode !== Mode.SKELETON || !selection) return undefined;
    if (selection.kind === 'joint') {
      const id = selection.id;
      return this.#editSkeleton(`Delete ${id}`, (skeleton) => {
        skeleton.joints = skeleton.joints.filter((joint) => joint.id !== id);
        skeleton.segments = skeleton.segments.filter(([a, b]) => a !== id && b !== id);
      });
    }
    if (selection.kind === 'segment') {
      const [a, b] = selection.pair;
      return this.#editSkeleton(`Unlink ${a}-${b}`, (skeleton) => {
        skeleton.segments = skeleton.segments.filter(([x, y]) =>
          !((x === a && y === b) || (x === b && y === a)));
      });
    }
    return undefined;
  }

  async renameJoint(id, name) {
    const newId = name.trim();
    if (newId === id) return;
    if (!newId || new TextEncoder().encode(newId).length > MAX_ID_BYTES) {
      this.#state.notify('error', `A joint name needs 1 to ${MAX_ID_BYTES} bytes.`);
      return;
    }
    if (this.#state.joint(newId)) {
      this.#state.notify('error', `There is a joint named "${newId}" already.`);
      return;
    }
    await this.#editSkeleton(`Rename ${id} to ${newId}`, (skeleton) => {
      const joint = skeleton.joints.find((j) => j.id === id);
      if (joint) joint.id = newId;
      skeleton.segments = skeleton.segments.map((pair) => pair.map((x) => (x === id ? newId : x)));
    });
    if (this.#state.joint(newId)) this.#state.select({ kind: 'joint', id: newId });
  }

  #placing = false; // a joint placement is on its way (addJoint)

  // A click on the model: a new joint where the ray enters the shape (the server places it
  // between the two surfaces the ray crosses), linked to the selected joint, and selected.
  // ray: {origin, direction} in model coordinates.
  async addJoint({ origin, direction }) {
    if (this.#placing) return; // one placement at a time: the next id depends on this one
    this.#placing = true;
    try {
      const state = this.#state;
      const previous = state.selectedJoint()?.id ?? null;
      let placement;
      try {
        const placed = await this.#session.pick(origin, direction);
        placement = { position: placed.position, seedFaces: placed.seedFaces };
      } catch (error) {
        // A server that picks only for a session with a skeleton places the joint from the ray
        // itself when the skeleton arrives.
        if (error.code !== 'conflict') throw error;
        placement = { ray: { origin, direction } };
      }
      let id = null;
      await this.#history.execute(new SkeletonEditCommand(this.#session,
        previous ? `Add a joint linked to ${previous}` : 'Add a joint', {
          state,
          change: (skeleton) => {
            id = nextJointId(skeleton.joints);
            skeleton.joints.push({ id, alpha: 1, beta: 1, ...placement });
            if (previous && skeleton.joints.some((joint) => joint.id === previous)) {
              skeleton.segments.push([previous, id]);
            }
          },
        }));
      state.select({ kind: 'joint', id });
    } finally {
      this.#placing = false;
    }
  }

  // Links two joints by a segment and selects the second.
  async linkJoints(a, b) {
    const state = this.#state;
    if (state.segmentIndex([a, b]) >= 0) {
      state.notify('info', `${a} and ${b} are linked already.`);
      return;
    }
    await this.#history.execute(new SkeletonEditCommand(this.#session, `Link ${a}-${b}`, {
      state,
      change: (skeleton) => {
        const linked = skeleton.segments.some(([x, y]) => (x === a && y === b) || (x === b && y === a));
        if (!linked) skeleton.segments.push([a, b]);
      },
    }));
    state.select({ kind: 'joint', id: b });
  }

  // The end of a gizmo drag in the Skeleton step: `after` (the previewed skeleton) replaces
  // `before`; where the server refuses it the preview goes back to `before`.
  moveJointsAtRest(before, after) {
    const command = new SkeletonEditCommand(this.#session, 'Move joint', { before, after });
    return this.#history.execute(command).catch((error) => {
      this.#state.setSkeleton(before);
      this.#state.notify('error', `The joint cannot go there. ${describeError(error)}`);
    });
  }

  clearSkeleton() {
    if (this.#state.skeleton.joints.length === 0) return undefined;
    return this.#editSkeleton('Clear skeleton', (skeleton) => {
      skeleton.joints = [];
      skeleton.segments = [];
    });
  }

  setStiffness(value) {
    if (!(value > 0)) return undefined;
    return this.#editSkeleton(`Stiffness ${value}`, (skeleton) => {
      skeleton.stiffness = value;
    });
  }

  // ---- weights -------------------------------------------------------------------------------

  // alpha, beta and gamma go to the server with the next weights computation (they are stored in
  // the skeleton there): changing them marks the weights out of date.
  setWeightParameter(key, value, jointId = null) {
    const state = this.#state;
    if (!(value > 0) && !(key === 'gamma' && value === 0)) return;
    const skeleton = structuredClone(state.skeleton);
    if (jointId) skeleton.joints.find((joint) => joint.id === jointId)[key] = value;
    else skeleton[key] = value;
    state.setSkeleton(skeleton);
    state.setEdited(true);
    if (state.weights === WeightsStatus.READY) state.setWeights(WeightsStatus.STALE);
  }

  async computeWeights() {
    this.#state.regions = null;
    this.#state.heat = null;
    return this.#session.computeWeights();
  }

  // The region brush: on shows the regions (what it paints); erase: strokes go back to the
  // automatic regions; radiusPx: its size on screen.
  setBrush(changes) {
    const state = this.#state;
    state.setBrush(changes);
    if (changes.on) this.setColorView(ColorView.REGIONS);
  }

  // One brush stroke over `vertices`: into the region of `joint` (an id), or erased (null, with
  // the brush's Erase).
  paintRegions(joint, vertices) {
    const state = this.#state;
    if (vertices.length === 0) return undefined;
    if (joint === null && !state.brush.erase) {
      state.notify('error', 'Select the joint to paint into first (click it, or its region).');
      return undefined;
    }
    return this.#history.execute(new RegionPaintCommand(this.#session, state, joint, vertices))
      .catch(this.#fail('Painting the regions failed.'));
  }

  setColorView(view) {
    this.#state.setColorView(view);
    if (view !== ColorView.SHADED) this.#session.refreshColors();
  }

  // ---- pose ----------------------------------------------------------------------------------

  setTransformMode(mode) {
    this.#state.setTransformMode(mode);
  }

  // Pins (fixed where they are now) or frees the selected joints.
  setPinned(pinned) {
    const ids = this.#state.selectedJointIds();
    if (this.#state.mode !== Mode.POSE || ids.length === 0) return undefined;
    const after = ids.map((id) => {
      if (!pinned) return { id, fixed: false };
      const solved = this.#state.jointStates.get(id);
      return { id, fixed: true, position: [...(solved?.position ?? this.#state.joint(id).position)],
        rotation: [...(solved?.rotation ?? [0, 0, 0, 1])] };
    });
    return this.#editPose(pinned ? 'Pin' : 'Unpin', ids, after);
  }

  togglePinned() {
    const ids = this.#state.selectedJointIds();
    if (ids.length === 0) return undefined;
    return this.setPinned(!ids.every((id) => this.#state.jointStates.get(id)?.fixed));
  }

  // Selects the next branch through the selected joint (or the branch of the selected segment).
  selectBranch() {
    const state = this.#state;
    const selection = state.selection;
    if (!selection) return;
    if (selection.kind === 'segment') {
      const index = state.segmentIndex(selection.pair);
      state.select({ kind: 'branch', index: state.branches.findIndex((b) => b.segments.includes(index)) });
      return;
    }
    const id = selection.kind === 'joint' ? selection.id : state.branches[selection.index].joints[0];
    const candidates = state.branches.map((b, i) => (b.joints.includes(id) ? i : -1)).filter((i) => i >= 0);
    if (candidates.length === 0) return;
    const current = selection.kind === 'branch' ? candidates.indexOf(selection.index) : -1;
    state.select({ kind: 'branch', index: candidates[(current + 1) % candidates.length] });
  }

  // Pinned joints go back to rest and stay pinned; the whole structure returns to rest, also
  // with nothing pinned.
  resetPose() {
    const entries = this.#session.resetEntries();
    return this.#editPose('Reset to rest', entries.map((e) => e.id), entries, { reset: true });
  }

  // The end of a gizmo drag in the Pose step, whose edits streamed live: recorded for undo.
  recordPoseDrag(ids, before, after) {
    return this.#history.record(new PoseEditCommand(this.#session, this.#state,
      ids.length > 1 ? 'Move branch' : 'Move joint', before, after));
  }

  pinEnds() {
    const entries = this.#session.pinEndsEntries();
    return this.#editPose('Pin end joints', entries.map((e) => e.id), entries);
  }

  unpinAll() {
    const ids = [...this.#state.jointStates.values()].filter((j) => j.fixed).map((j) => j.id);
    if (ids.length === 0) return undefined;
    return this.#editPose('Unpin all', ids, ids.map((id) => ({ id, fixed: false })));
  }
}

// "joint1", "joint2", ...: the first number not taken.
export function nextJointId(joints) {
  const taken = new Set(joints.map((joint) => joint.id));
  let n = 1;
  while (taken.has(`joint${n}`)) n += 1;
  return `joint${n}`;
}
