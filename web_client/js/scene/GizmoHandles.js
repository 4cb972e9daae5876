// GizmoHandles: the move gizmo grabs a press only on a handle it draws.
// three's TransformControls decides what a press grabs by raycasting invisible "picker" shapes
// that are far wider than the arrows on screen: a cone of radius 0.2 gizmo units around each
// arrow, against a drawn arrow head of radius 0.04. Framed as the page frames a model, that is a
// region about 80 px long and 50 px wide on each side of the selected joint, exactly where the
// next joint of a limb is clicked in the Skeleton step; such a click grabbed the gizmo (and did
// nothing) instead of placing the joint. With this, in translate mode, a press grabs the gizmo
// only when a drawn handle (arrow, plane square, centre) lies within HIT_TOLERANCE_PX of the
// pointer, tested by a small bundle of rays around it; elsewhere the press is the page's.
// Rotate mode keeps three's pickers: its rings are thin and its pickers hug them.
//
// Both tests, three's and this one, raycast the gizmo's pickers and handles where a frame last
// placed them: three moves and scales them onto the attached object, for the camera, only when
// the scene is drawn. A press between a selection change (or a camera move) and the next frame
// would meet the gizmo where it last was: at the joint selected before, so a click on the model
// there, say for the next joint of a limb, would be taken as a press on the gizmo and place
// nothing. Firefox under software rendering draws that frame late enough for a quick click to
// fall in between.
// placeBeforeHitTest puts the gizmo where it is now before every hit test.

import * as THREE from 'three';

// How near the pointer must be to a drawn handle to grab it: the arrow shafts are about 1 px
// wide on screen, so "on the handle" needs some slack; 6 px is well under the 30+ px between
// the drawn arrows and a neighbouring joint at the framed zoom.
export const HIT_TOLERANCE_PX = 6;
const RINGS_PX = [2, 4, HIT_TOLERANCE_PX];
const DIRECTIONS = 8;
const CENTRE = 'XYZ';

// The drawn (visible) handles of a mode: three's TransformControlsGizmo keeps them in `gizmo`.
function drawnHandles(controls, mode) {
  let gizmo = controls._gizmo;
  if (!gizmo?.gizmo) gizmo = controls.getHelper().children.find((child) => child.gizmo);
  return gizmo?.gizmo?.[mode] ?? null;
}

// Offsets in normalized device coordinates of the ray bundle around the pointer, nearest first.
function bundleOffsets(element) {
  const rect = element.getBoundingClientRect();
  const offsets = [[0, 0]];
  RINGS_PX.forEach((radius, ring) => {
    for (let k = 0; k < DIRECTIONS; k++) {
      const angle = (2 * Math.PI * (k + ring / RINGS_PX.length)) / DIRECTIONS;
      offsets.push([(2 * radius * Math.cos(angle)) / (rect.width || 1),
        (2 * radius * Math.sin(angle)) / (rect.height || 1)]);
    }
  });
  return offsets;
}

// Names of the drawn handles near the pointer (NDC), nearest ray first.
export function handlesNear(controls, pointer) {
  const handles = drawnHandles(controls, controls.mode);
  if (!handles) return [];
  const visible = handles.children.filter((child) => child.visible);
  const raycaster = new THREE.Raycaster();
  const names = [];
  for (const [dx, dy] of bundleOffsets(controls.domElement)) {
    raycaster.setFromCamera(new THREE.Vector2(pointer.x + dx, pointer.y + dy), controls.camera);
    for (const hit of raycaster.intersectObjects(visible, false)) {
      if (!names.includes(hit.object.name)) names.push(hit.object.name);
    }
  }
  return names;
}

// Wraps controls.pointerHover (called on hover and again on press) so that its hit test sees the
// gizmo placed for the attached object and the camera as they are, drawn or not yet. Returns the
// controls.
export function placeBeforeHitTest(controls) {
  const hover = controls.pointerHover.bind(controls);
  controls.pointerHover = (pointer) => {
    if (controls.object !== undefined) controls.getHelper().updateMatrixWorld(true);
    hover(pointer);
  };
  return controls;
}

// Wraps controls.pointerHover (called on hover and again on press) so that in translate mode the
// axis it chose stands only when a drawn handle is near the pointer. Returns the controls.
export function grabOnlyVisibleHandles(controls) {
  const hover = controls.pointerHover.bind(controls);
  controls.pointerHover = (pointer) => {
    hover(pointer);
    if (controls.axis === null || controls.mode !== 'translate' || pointer === null) return;
    const near = handlesNear(controls, pointer);
    if (near.length === 0) controls.axis = null;
    // The centre was preferred over an arrow drawn in front of it (GizmoCentre): keep it.
    else if (controls.axis !== CENTRE && !near.includes(controls.axis)) controls.axis = near[0];
  };
  return controls;
}
