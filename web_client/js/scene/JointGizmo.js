// JointGizmo: what the TransformControls gizmo is attached to and what a drag does.
// Skeleton step: the selected joint's rest position moves (one undoable skeleton edit at the
// end of the drag). Pose step: the selected joint, or every joint of the selected branch, is
// moved or turned as one rigid body about the gizmo; the joints become fixed, edits stream live
// (at most one per display frame, the server coalesces anyway) and the drag is one undoable
// pose edit; Actions makes both commands (moveJointsAtRest, recordPoseDrag). The handle hangs
// under the viewport's model root, so its own (local) matrix is in model coordinates, the
// server's, whichever way up the model is shown.

import * as THREE from 'three';
import { Mode } from '../app/State.js';
import { describeError } from '../net/Protocol.js';

export class JointGizmo {
  #state;
  #session;
  #actions;
  #viewport;
  #skeletonView;
  #handle = new THREE.Object3D();
  #drag = null;
  #sendScheduled = false;

  constructor(state, session, actions, viewport, skeletonView) {
    this.#state = state;
    this.#session = session;
    this.#actions = actions;
    this.#viewport = viewport;
    this.#skeletonView = skeletonView;
    viewport.modelRoot.add(this.#handle);
    const gizmo = viewport.gizmo;
    gizmo.addEventListener('dragging-changed', (event) => {
      if (event.value) this.#begin();
      else this.#end();
    });
    gizmo.addEventListener('objectChange', () => this.#moved());
    const refresh = () => this.#attach();
    for (const name of ['selectionChanged', 'modeChanged', 'jointStatesChanged', 'skeletonChanged',
      'transformModeChanged', 'sessionChanged']) {
      state.signals[name].add(refresh);
    }
  }

  get dragging() {
    return this.#drag !== null;
  }

  // Places the handle on the selection, or detaches the gizmo.
  #attach() {
    if (this.#drag) return; // the user moves the handle; frames must not yank it back
    const gizmo = this.#viewport.gizmo;
    const ids = this.#state.selectedJointIds();
    const mode = this.#state.mode;
    if (ids.length === 0 || mode === Mode.WEIGHTS) {
      gizmo.detach();
      this.#viewport.requestRender();
      return;
    }
    const positions = ids.map((id) => new THREE.Vector3().fromArray(
      this.#skeletonView.displayPosition(id)));
    const pivot = positions.reduce((sum, p) => sum.add(p), new THREE.Vector3())
      .multiplyScalar(1 / positions.length);
    this.#handle.position.copy(pivot);
    this.#handle.quaternion.fromArray(ids.length === 1 && mode === Mode.POSE
      ? this.#skeletonView.displayRotation(ids[0]) : [0, 0, 0, 1]);
    this.#handle.updateMatrixWorld();
    const transformMode = mode === Mode.SKELETON ? 'translate' : this.#state.transformMode;
    gizmo.setMode(transformMode);
    gizmo.setSpace(transformMode === 'rotate' ? 'local' : 'world');
    gizmo.attach(this.#handle);
    this.#viewport.requestRender();
  }

  #begin() {
    const ids = this.#state.selectedJointIds();
    this.#drag = {
      mode: this.#state.mode,
      ids,
      start: this.#handle.matrix.clone(),
      joints: ids.map((id) => ({
        id,
        position: new THREE.Vector3().fromArray(this.#skeletonView.displayPosition(id)),
        rotation: new THREE.Quaternion().fromArray(this.#skeletonView.displayRotation(id)),
      })),
      skeleton: structuredClone(this.#state.skeleton),
      poseBefore: this.#session.poseEntries(ids),
      entries: null,
    };
  }

  // The rigid motion of the handle since the drag began, applied to each dragged joint.
  #entries() {
    const drag = this.#drag;
    this.#handle.updateMatrixWorld();
    const delta = this.#handle.matrix.clone().multiply(drag.start.clone().invert());
    const deltaRotation = new THREE.Quaternion().setFromRotationMatrix(delta);
    return drag.joints.map((joint) => ({
      id: joint.id,
      fixed: true,
      position: joint.position.clone().applyMatrix4(delta).toArray(),
      rotation: deltaRotation.clone().multiply(joint.rotation).normalize().toArray(),
    }));
  }

  #moved() {
    const drag = this.#drag;
    if (!drag) return;
    drag.entries = this.#entries();
    if (drag.mode === Mode.SKELETON) {
      const moved = new Map(drag.entries.map((entry) => [entry.id, entry.position]));
      const skeleton = structuredClone(drag.skeleton);
      for (const joint of skeleton.joints) {
        if (moved.has(joint.id)) {
          joint.position = moved.get(joint.id);
          joint.seedFaces = null; // the server finds new seed faces for the new position
        }
      }
      this.#state.setSkeleton(skeleton); // preview; committed when the drag ends
      return;
    }
    if (this.#sendScheduled) return;
    this.#sendScheduled = true;
    requestAnimationFrame(() => {
      this.#sendScheduled = false;
      if (this.#drag?.entries) this.#send(this.#drag.entries);
    });
  }

  #send(entries) {
    this.#session.sendPose(entries).catch((error) =>
      this.#state.notify('error', `The pose edit failed. ${describeError(error)}`));
  }

  #end() {
    const drag = this.#drag;
    this.#drag = null;
    if (!drag?.entries) {
      this.#attach();
      return;
    }
    if (drag.mode === Mode.SKELETON) {
      this.#actions.moveJointsAtRest(drag.skeleton, structuredClone(this.#state.skeleton));
      return;
    }
    this.#send(drag.entries);
    this.#actions.recordPoseDrag(drag.ids, drag.poseBefore, drag.entries);
    this.#attach();
  }
}
