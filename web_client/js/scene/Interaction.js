// Interaction: what a click on the canvas means in each step. A click is a press and release
// that barely moved (a drag orbits the camera, or moves the gizmo, which takes a press only on a
// handle it draws: GizmoHandles). Joints are picked first, on screen: the nearest joint whose
// drawn sphere is within JOINT_SLOP_PX of the click (within LINK_SLOP_PX for Shift+click, whose
// only purpose is to hit a joint, and which never grabs the gizmo); then segments (they are drawn
// over the mesh), then the mesh itself, raycast against the shape on screen (rest or posed).
//   Skeleton: click the model -> new joint, placed by the server inside the shape along the ray,
//             linked to the selected joint; click a joint -> select; Shift+click a joint -> link
//             it to the selected one; click a segment -> select it; click empty space -> deselect.
//   Weights:  click a joint or the model -> select that joint (its weights show as a heat map);
//             with the region brush on, a press paints instead (RegionBrush; its joint comes
//             from the panel's list).
//   Pose:     click a joint -> select; click a segment -> select its branch; click the model ->
//             select the joint whose region was hit.

import { Mode } from '../app/State.js';
import { describeError } from '../net/Protocol.js';

const CLICK_SLOP_PX = 5;
const JOINT_SLOP_PX = 3;
const LINK_SLOP_PX = 14;

export class Interaction {
  #state;
  #actions;
  #viewport;
  #meshView;
  #skeletonView;
  #gizmo;
  #down = null;

  constructor({ state, actions, viewport, meshView, skeletonView, gizmo }) {
    this.#state = state;
    this.#actions = actions;
    this.#viewport = viewport;
    this.#meshView = meshView;
    this.#skeletonView = skeletonView;
    this.#gizmo = gizmo;
    const canvas = viewport.canvas;
    // Shift+press in the Skeleton step links joints: the gizmo must not take it. Window capture
    // runs before the gizmo's own listener on the canvas; the bubbling pointerup after it.
    window.addEventListener('pointerdown', (event) => {
      if (event.target === canvas && this.#linking(event)) viewport.gizmo.enabled = false;
    }, true);
    const enableGizmo = () => { viewport.gizmo.enabled = true; };
    window.addEventListener('pointerup', enableGizmo);
    window.addEventListener('pointercancel', enableGizmo);
    canvas.addEventListener('pointerdown', (event) => {
      // The gizmo handles a press on one of its handles.
      this.#down = viewport.gizmo.axis && !this.#linking(event) ? null
        : { x: event.clientX, y: event.clientY, button: event.button };
    });
    canvas.addEventListener('pointerup', (event) => {
      const down = this.#down;
      this.#down = null;
      if (!down || down.button !== 0 || this.#gizmo.dragging) return;
      if (Math.hypot(event.clientX - down.x, event.clientY - down.y) > CLICK_SLOP_PX) return;
      this.#click(event).catch((error) => state.notify('error', describeError(error)));
    });
  }

  #linking(event) {
    return event.shiftKey && event.button === 0 && this.#state.mode === Mode.SKELETON;
  }

  async #click(event) {
    if (!this.#state.session) return;
    const raycaster = this.#viewport.raycasterAt(event.clientX, event.clientY);
    const jointId = this.#jointAt(event.clientX, event.clientY,
      this.#linking(event) ? LINK_SLOP_PX : JOINT_SLOP_PX);
    const segmentHit = jointId ? null
      : raycaster.intersectObjects(this.#skeletonView.segmentObjects(), false)[0];
    const meshHit = this.#meshView.mesh
      ? raycaster.intersectObject(this.#meshView.mesh, false)[0] : null;
    switch (this.#state.mode) {
      case Mode.SKELETON:
        if (jointId) return this.#skeletonJointClick(jointId, event.shiftKey);
        if (segmentHit) {
          const [a, b] = this.#state.skeleton.segments[segmentHit.object.userData.segmentIndex];
          return this.#state.select({ kind: 'segment', pair: [a, b] });
        }
        if (meshHit) return this.#addJoint(this.#viewport.modelRay(raycaster));
        return this.#state.select(null);
      case Mode.WEIGHTS:
        if (this.#state.brush.on) return undefined;
        return this.#state.select(jointId ? { kind: 'joint', id: jointId } : this.#regionJoint(meshHit));
      case Mode.POSE:
        if (jointId) return this.#state.select({ kind: 'joint', id: jointId });
        if (segmentHit) {
          const index = segmentHit.object.userData.segmentIndex;
          const branch = this.#state.branches.findIndex((b) => b.segments.includes(index));
          return this.#state.select(branch >= 0 ? { kind: 'branch', index: branch } : null);
        }
        return this.#state.select(this.#regionJoint(meshHit));
      default:
        return undefined;
    }
  }

  // The joint drawn nearest to the client point, if its sphere on screen is within slopPx of it.
  #jointAt(x, y, slopPx) {
    let best = null;
    let bestGap = Infinity;
    for (const { id, centre, radius } of this.#skeletonView.screenJoints(this.#viewport)) {
      const gap = Math.hypot(centre.x - x, centre.y - y) - radius;
      if (gap <= slopPx && gap < bestGap) {
        best = id;
        bestGap = gap;
      }
    }
    return best;
  }

  // The joint whose weight region holds the hit face's first vertex.
  #regionJoint(meshHit) {
    const regions = this.#state.regions;
    if (!meshHit || !regions) return null;
    const region = regions.regions[meshHit.face.a];
    return region >= 0 ? { kind: 'joint', id: regions.joints[region] } : null;
  }

  #skeletonJointClick(id, link) {
    const selected = this.#state.selectedJoint();
    if (!link || !selected || selected.id === id) {
      this.#state.select({ kind: 'joint', id });
      return undefined;
    }
    return this.#actions.linkJoints(selected.id, id);
  }

  #addJoint(ray) {
    return this.#actions.addJoint({ origin: ray.origin.toArray(), direction: ray.direction.toArray() });
  }
}
