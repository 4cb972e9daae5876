// SkeletonView: joints as spheres and segments as rods, drawn over the mesh (no depth test) so
// the skeleton stays visible inside the shape. Shows rest positions in the skeleton and weights
// steps and the solved joints in the pose step; colours tell free (blue) from fixed (red, larger) joints, the
// selection, and (with regions shown) each joint's region colour.

import * as THREE from 'three';
import { regionColor } from './Colors.js';
import { Mode, ColorView } from '../app/State.js';

const COLORS = {
  free: new THREE.Color(0x4aa3ff),
  fixed: new THREE.Color(0xff5a36),
  selected: new THREE.Color(0xffe14d),
  segment: new THREE.Color(0xe8ecf4),
  segmentSelected: new THREE.Color(0xffe14d),
};
const Y = new THREE.Vector3(0, 1, 0);

export class SkeletonView {
  group = new THREE.Group();
  #state;
  #onChange;
  #jointMeshes = new Map();
  #segmentMeshes = [];
  #sphere = new THREE.SphereGeometry(1, 20, 14);
  #rod = new THREE.CylinderGeometry(1, 1, 1, 10, 1);
  #scale = 1;

  constructor(scene, state, onChange) {
    this.#state = state;
    this.#onChange = onChange;
    this.group.renderOrder = 10;
    scene.add(this.group);
    const redraw = () => this.update();
    for (const name of ['skeletonChanged', 'selectionChanged', 'jointStatesChanged', 'modeChanged',
      'weightsChanged', 'colorViewChanged']) {
      state.signals[name].add(redraw);
    }
    state.signals.sessionChanged.add((session) => {
      if (!session) return;
      const [min, max] = [session.bbox.min, session.bbox.max];
      this.#scale = Math.hypot(max[0] - min[0], max[1] - min[1], max[2] - min[2]) * 0.011;
      this.update();
    });
  }

  // Where a joint is drawn: rest position, or its solved position in the pose step.
  displayPosition(id) {
    const state = this.#state;
    const solved = state.mode === Mode.POSE ? state.jointStates.get(id) : null;
    return solved ? solved.position : state.joint(id)?.position ?? null;
  }

  displayRotation(id) {
    const solved = this.#state.mode === Mode.POSE ? this.#state.jointStates.get(id) : null;
    return solved ? solved.rotation : [0, 0, 0, 1];
  }

  // Each joint as drawn: its id, centre in client pixels and sphere radius in pixels.
  screenJoints(viewport) {
    return [...this.#jointMeshes].map(([id, mesh]) => {
      const point = mesh.position.toArray();
      return { id, centre: viewport.project(point), radius: mesh.scale.x * viewport.pixelsPerUnit(point) };
    });
  }

  segmentObjects() {
    return this.#segmentMeshes;
  }

  update() {
    this.#sync();
    const state = this.#state;
    const selectedIds = new Set(state.selectedJointIds());
    const regionIndex = state.colorView === ColorView.REGIONS && state.regions
      ? new Map(state.regions.joints.map((id, i) => [id, i])) : null;
    for (const [id, mesh] of this.#jointMeshes) {
      const p = this.displayPosition(id);
      mesh.position.fromArray(p);
      const fixed = state.mode === Mode.POSE && state.jointStates.get(id)?.fixed;
      mesh.scale.setScalar(this.#scale * (fixed ? 1.35 : 1));
      let color = fixed ? COLORS.fixed : COLORS.free;
      if (regionIndex?.has(id) && state.mode !== Mode.POSE) {
        color = regionColor(regionIndex.get(id), new THREE.Color());
      }
      mesh.material.color.copy(selectedIds.has(id) ? COLORS.selected : color);
    }
    const selectedSegments = this.#selectedSegments();
    this.#segmentMeshes.forEach((mesh, index) => {
      const [a, b] = state.skeleton.segments[index];
      const pa = new THREE.Vector3().fromArray(this.displayPosition(a));
      const pb = new THREE.Vector3().fromArray(this.displayPosition(b));
      const length = pa.distanceTo(pb);
      mesh.position.copy(pa).add(pb).multiplyScalar(0.5);
      mesh.quaternion.setFromUnitVectors(Y, pb.clone().sub(pa).normalize());
      mesh.scale.set(this.#scale * 0.35, Math.max(length, 1e-9), this.#scale * 0.35);
      mesh.material.color.copy(selectedSegments.has(index) ? COLORS.segmentSelected : COLORS.segment);
    });
    this.#onChange();
  }

  #selectedSegments() {
    const s = this.#state.selection;
    if (s?.kind === 'segment') return new Set([this.#state.segmentIndex(s.pair)]);
    if (s?.kind === 'branch') return new Set(this.#state.branches[s.index].segments);
    return new Set();
  }

  // Creates and removes scene objects to match the skeleton.
  #sync() {
    const { joints, segments } = this.#state.skeleton;
    const ids = new Set(joints.map((joint) => joint.id));
    for (const [id, mesh] of this.#jointMeshes) {
      if (!ids.has(id)) {
        this.group.remove(mesh);
        mesh.material.dispose();
        this.#jointMeshes.delete(id);
      }
    }
    for (const joint of joints) {
      if (!this.#jointMeshes.has(joint.id)) this.#jointMeshes.set(joint.id, this.#makeJoint());
      this.#jointMeshes.get(joint.id).userData.jointId = joint.id;
    }
    while (this.#segmentMeshes.length > segments.length) {
      const mesh = this.#segmentMeshes.pop();
      this.group.remove(mesh);
      mesh.material.dispose();
    }
    while (this.#segmentMeshes.length < segments.length) {
      const mesh = new THREE.Mesh(this.#rod, overlayMaterial());
      mesh.renderOrder = 10;
      this.group.add(mesh);
      this.#segmentMeshes.push(mesh);
    }
    this.#segmentMeshes.forEach((mesh, index) => { mesh.userData.segmentIndex = index; });
  }

  #makeJoint() {
    const mesh = new THREE.Mesh(this.#sphere, overlayMaterial());
    mesh.renderOrder = 11;
    this.group.add(mesh);
    return mesh;
  }
}

function overlayMaterial() {
  return new THREE.MeshBasicMaterial({ depthTest: false, depthWrite: false, transparent: true,
    opacity: 0.92 });
}
