// Viewport: renderer, camera, lights, orbit controls and the transform gizmo. Renders only when
// something asked for it (requestRender, coalesced to one frame per display refresh), so an idle
// page costs nothing and a streamed frame costs one draw.
// The model (mesh, skeleton, gizmo handle) hangs under `modelRoot`, whose only transform is the
// up axis: a Z-up file is shown turned so that its +z points up the screen. That rotation is for
// display only: everything under the root, and everything sent to the server, stays in the
// file's own coordinates (modelRay and project convert at the edge).

import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { TransformControls } from 'three/addons/controls/TransformControls.js';
import { preferCentreHandle } from './GizmoCentre.js';
import { grabOnlyVisibleHandles, placeBeforeHitTest } from './GizmoHandles.js';

const X_AXIS = new THREE.Vector3(1, 0, 0);

export class Viewport {
  #pending = false;
  #raycaster = new THREE.Raycaster();

  constructor(container) {
    this.container = container;
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    this.renderer.setClearColor(0x1d2230);
    container.appendChild(this.renderer.domElement);
    this.canvas = this.renderer.domElement;

    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(40, 1, 0.01, 1000);
    this.camera.position.set(0, 0, 5);
    this.scene.add(new THREE.HemisphereLight(0xf2f4ff, 0x3a3228, 1.6));
    const key = new THREE.DirectionalLight(0xffffff, 1.6);
    key.position.set(1, 2, 1.5);
    this.camera.add(key); // light from over the viewer's shoulder wherever they orbit
    this.scene.add(this.camera);
    this.modelRoot = new THREE.Group();
    this.modelRoot.name = 'model-root';
    this.scene.add(this.modelRoot);

    this.orbit = new OrbitControls(this.camera, this.canvas);
    this.orbit.enableDamping = false;
    this.orbit.addEventListener('change', () => this.requestRender());

    // A press on the middle of the gizmo moves in the view plane, never along the depth axis;
    // a press grabs the move gizmo only on a handle it draws (not on its wide invisible pickers),
    // where it is drawn for the current selection and camera, even before the next frame.
    this.gizmo = grabOnlyVisibleHandles(preferCentreHandle(placeBeforeHitTest(
      new TransformControls(this.camera, this.canvas))));
    this.gizmo.setSize(0.9);
    this.gizmo.addEventListener('change', () => this.requestRender());
    this.gizmo.addEventListener('dragging-changed', (event) => {
      this.orbit.enabled = !event.value;
    });
    this.scene.add(this.gizmo.getHelper());

    new ResizeObserver(() => this.#resize()).observe(container);
    this.#resize();
  }

  requestRender() {
    if (this.#pending) return;
    this.#pending = true;
    requestAnimationFrame(() => {
      this.#pending = false;
      this.renderer.render(this.scene, this.camera);
    });
  }

  // 'y': the model is shown as it is; 'z': turned -90 degrees about x, so its +z is up.
  setUpAxis(axis) {
    this.modelRoot.quaternion.setFromAxisAngle(X_AXIS, axis === 'z' ? -Math.PI / 2 : 0);
    this.modelRoot.updateMatrixWorld(true);
    this.requestRender();
  }

  // Points the camera at a model bounding box {min, max} from the front, a little above.
  frame({ min, max }) {
    const box = new THREE.Box3(new THREE.Vector3().fromArray(min), new THREE.Vector3().fromArray(max))
      .applyMatrix4(this.modelRoot.matrixWorld);
    const center = box.getCenter(new THREE.Vector3());
    const radius = box.getSize(new THREE.Vector3()).length() / 2 || 1;
    const distance = radius / Math.sin(THREE.MathUtils.degToRad(this.camera.fov / 2)) * 1.05;
    this.camera.near = distance / 100;
    this.camera.far = distance * 100;
    this.camera.position.copy(center).add(new THREE.Vector3(0.15, 0.25, 1).normalize()
      .multiplyScalar(distance));
    this.camera.updateProjectionMatrix();
    this.orbit.target.copy(center);
    this.orbit.update();
    this.requestRender();
  }

  // A raycaster through the client point (clientX, clientY).
  raycasterAt(clientX, clientY) {
    const rect = this.canvas.getBoundingClientRect();
    const ndc = new THREE.Vector2(((clientX - rect.left) / rect.width) * 2 - 1,
      -((clientY - rect.top) / rect.height) * 2 + 1);
    this.#raycaster.setFromCamera(ndc, this.camera);
    return this.#raycaster;
  }

  // The raycaster's ray in model coordinates (what the server's pick takes).
  modelRay(raycaster) {
    return raycaster.ray.clone().applyMatrix4(this.modelRoot.matrixWorld.clone().invert());
  }

  // Client coordinates of a point in model coordinates (what the end-to-end tests click on).
  project(point) {
    const rect = this.canvas.getBoundingClientRect();
    const v = this.modelRoot.localToWorld(new THREE.Vector3().fromArray(point)).project(this.camera);
    return { x: rect.left + (v.x + 1) / 2 * rect.width, y: rect.top + (1 - v.y) / 2 * rect.height };
  }

  // Screen pixels per model unit at a model point (how large something drawn there looks).
  pixelsPerUnit(point) {
    const world = this.modelRoot.localToWorld(new THREE.Vector3().fromArray(point));
    const distance = world.distanceTo(this.camera.position) || 1;
    const rect = this.canvas.getBoundingClientRect();
    return rect.height / (2 * distance * Math.tan(THREE.MathUtils.degToRad(this.camera.fov / 2)));
  }

  #resize() {
    const width = this.container.clientWidth || 1;
    const height = this.container.clientHeight || 1;
    this.renderer.setSize(width, height, false);
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
    this.requestRender();
  }
}
