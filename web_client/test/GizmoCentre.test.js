// The move gizmo's centre handle is grabbed by a press on the middle of the gizmo, even where the
// picker of an axis pointing at the viewer lies in front of it (the view the page frames the
// "bar" sample in, with the gizmo on its end joint: what the end-to-end drag does).
import test from 'node:test';
import assert from 'node:assert/strict';
import * as THREE from 'three';
import { TransformControls } from 'three/addons/controls/TransformControls.js';
import { preferCentreHandle } from '../js/scene/GizmoCentre.js';

// Viewport.frame() of the bar's box [0,6]x[-0.5,0.5]^2, the gizmo on the joint at (5.1, 0, 0).
function scene({ prefer }) {
  const camera = new THREE.PerspectiveCamera(40, 980 / 720, 0.01, 1000);
  const center = new THREE.Vector3(3, 0, 0);
  const distance = Math.sqrt(38) / 2 / Math.sin(THREE.MathUtils.degToRad(20)) * 1.05;
  camera.position.copy(center)
    .add(new THREE.Vector3(0.15, 0.25, 1).normalize().multiplyScalar(distance));
  camera.lookAt(center);
  const controls = new TransformControls(camera);
  if (prefer) preferCentreHandle(controls);
  controls.setSize(0.9);
  const root = new THREE.Scene();
  const handle = new THREE.Object3D();
  handle.position.set(5.1, 0, 0);
  root.add(camera, handle, controls.getHelper());
  controls.attach(handle);
  root.updateMatrixWorld(true);
  const pointerAt = (world) => {
    const p = world.clone().project(camera);
    return { x: p.x, y: p.y, button: 0 };
  };
  return { controls, handle, pointerAt };
}

// A world point on an arrow's handle, 0.45 gizmo units from the centre (the centre handle
// reaches 0.2, an arrow's picker 0.6).
function onArrow(controls, name) {
  const picker = controls._gizmo.picker.translate.children.find((child) => child.name === name);
  const local = { X: [0.45, 0, 0], Y: [0, 0.45, 0] }[name];
  return picker.localToWorld(new THREE.Vector3(...local));
}

test('WithoutTheFixAPressOnTheCentreGrabsTheDepthAxis', () => {
  const { controls, handle, pointerAt } = scene({ prefer: false });
  controls.pointerHover(pointerAt(handle.position));
  assert.equal(controls.axis, 'Z'); // three's behaviour the wrapper corrects
});

test('APressOnTheCentreGrabsTheViewPlaneMove', () => {
  const { controls, handle, pointerAt } = scene({ prefer: true });
  controls.pointerHover(pointerAt(handle.position));
  assert.equal(controls.axis, 'XYZ');
});

test('TheArrowsAreStillGrabbedAwayFromTheCentre', () => {
  const { controls, pointerAt } = scene({ prefer: true });
  for (const axis of ['X', 'Y']) {
    controls.pointerHover(pointerAt(onArrow(controls, axis)));
    assert.equal(controls.axis, axis);
  }
});

test('RotateModeIsUnchanged', () => {
  const plain = scene({ prefer: false });
  const wrapped = scene({ prefer: true });
  for (const { controls } of [plain, wrapped]) controls.setMode('rotate');
  for (const s of [plain, wrapped]) s.controls.getHelper().updateMatrixWorld(true);
  plain.controls.pointerHover(plain.pointerAt(plain.handle.position));
  wrapped.controls.pointerHover(wrapped.pointerAt(wrapped.handle.position));
  assert.equal(wrapped.controls.axis, plain.controls.axis);
});
