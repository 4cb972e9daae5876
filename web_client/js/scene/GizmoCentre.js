// GizmoCentre: the centre handle of the move gizmo wins over the axes under the pointer.
// three's TransformControls grabs the nearest handle picker along the pointer ray. The picker of
// an axis that points roughly at the viewer (the framed view looks down -z) lies in front of the
// centre handle, so a press on the middle of the gizmo, where the selected joint is drawn,
// grabbed that depth axis instead of the view-plane move, and dragging up the screen slid the
// joint along the view direction: 120 px threw the tip of the "bar" sample 7.5 lengths deep,
// a pose far outside anything the user saw happening (and beyond the frame quantization grid,
// protocol section 7, so the frames showed its end clamped flat). With this, a press on the centre
// moves in the view plane, as it looks; the arrows are still grabbed away from the centre.

const CENTRE = 'XYZ';

// The invisible picker of the translate centre handle.
function centrePicker(controls) {
  let gizmo = controls._gizmo;
  if (!gizmo?.picker) {
    gizmo = controls.getHelper().children.find((child) => child.picker);
  }
  return gizmo?.picker?.translate?.children.find((child) => child.name === CENTRE) ?? null;
}

// Wraps controls.pointerHover (called on hover and again on press) so that in translate mode a
// pointer over the centre handle selects it whatever lies in front. Returns the controls.
export function preferCentreHandle(controls) {
  const hover = controls.pointerHover.bind(controls);
  controls.pointerHover = (pointer) => {
    hover(pointer);
    if (controls.axis === null || controls.axis === CENTRE || controls.mode !== 'translate') return;
    const centre = centrePicker(controls);
    if (!centre || !centre.visible) return;
    if (controls.getRaycaster().intersectObject(centre, false).length > 0) controls.axis = CENTRE;
  };
  return controls;
}
