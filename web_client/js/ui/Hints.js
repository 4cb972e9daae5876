// Hints: one line over the viewport that tells a first-time user what to do next in the current
// step, from what is there already (no skeleton yet, joints but no segment, no weights...).

import { Mode, WeightsStatus, ColorView } from '../app/State.js';
import { UPLOAD_FORMAT_NAMES } from '../net/Protocol.js';

function hintFor(state) {
  if (!state.session) return `Open a sample or drop a mesh file (${UPLOAD_FORMAT_NAMES.join(', ')}) to begin.`;
  const { joints, segments } = state.skeleton;
  switch (state.mode) {
    case Mode.SKELETON:
      if (joints.length === 0) return 'Click on the model to place the first joint inside it.';
      if (state.selection?.kind === 'segment') return 'Delete removes this segment. Esc deselects.';
      if (segments.length === 0) return 'Click the model again: each new joint links to the selected one (yellow).';
      return 'Click: add a joint linked to the selected one · Shift+click a joint: link · Drag the arrows: move · Del: delete · Esc: new chain · then step 2.';
    case Mode.WEIGHTS:
      if (state.weights === WeightsStatus.COMPUTING) return 'Computing how strongly each joint moves each part of the mesh…';
      if (state.weights !== WeightsStatus.READY) return 'Press "Compute weights" to bind the mesh to the skeleton.';
      if (state.brush.on) return state.brush.erase
        ? 'Drag over the model to give painted vertices back their automatic region. Ctrl+Z undoes a stroke.'
        : `Drag over the model to paint it into ${state.selectedJoint()?.id ?? 'the joint chosen in "Into joint"'}'s region. Ctrl+Z undoes a stroke.`;
      if (state.colorView === ColorView.REGIONS) return 'Each colour is the region a joint moves. Click a joint or a region to see its weight as a heat map. Then step 3.';
      if (state.colorView === ColorView.HEAT) return state.selectedJoint()
        ? `Red: where ${state.selectedJoint().id} moves the mesh fully; blue: not at all. Click another joint or region. Then step 3.`
        : 'Click a joint or a region to see how strongly it moves each part of the mesh. Then step 3.';
      return 'Weights are ready. Show "Regions" to see which part each joint moves, or go on to step 3.';
    case Mode.POSE:
      if (state.weights !== WeightsStatus.READY) return 'Weights are needed first: they are being computed (step 2).';
      if (!state.selection) return 'Click a joint (or a segment to take its branch), then drag the gizmo. Red joints are pinned and hold; blue ones follow.';
      return 'Drag the gizmo · W move · E turn · P pin/unpin · Ctrl+Z undo · R reset to rest.';
    default:
      return '';
  }
}

export function mountHints(element, state) {
  const update = () => { element.textContent = hintFor(state); };
  for (const name of ['sessionChanged', 'modeChanged', 'skeletonChanged', 'selectionChanged',
    'weightsChanged', 'colorViewChanged', 'brushChanged']) {
    state.signals[name].add(update);
  }
  update();
}
