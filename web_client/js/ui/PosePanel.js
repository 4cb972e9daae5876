// PosePanel: step 3. Shows what is selected, pins or frees it, switches the gizmo between move
// and turn, selects a whole branch, and resets to rest. The joint list has a pin toggle per joint.

import { el } from './dom.js';

export function mountPosePanel(container, state, actions) {
  const selection = el('p', { class: 'summary', 'data-testid': 'pose-selection' });
  const pin = el('button', { onclick: () => actions.togglePinned(), 'data-testid': 'pin' }, 'Pin (P)');
  const move = el('button', { onclick: () => actions.setTransformMode('translate') }, 'Move (W)');
  const turn = el('button', { onclick: () => actions.setTransformMode('rotate') }, 'Turn (E)');
  const branch = el('button', { onclick: () => actions.selectBranch(),
    title: 'Select the whole branch through the selected joint (again: the next branch)' }, 'Select branch (B)');
  const list = el('ul', { class: 'joint-list' });
  container.append(
    el('h2', {}, '3 · Pose'),
    el('p', { class: 'help' }, 'Pinned joints (red) hold their place; free joints (blue) follow like a flexible rod.'),
    selection,
    el('div', { class: 'buttons' }, pin, branch),
    el('div', { class: 'buttons segmented' }, move, turn),
    list,
    el('div', { class: 'buttons' },
      el('button', { onclick: () => actions.pinEnds() }, 'Pin end joints'),
      el('button', { onclick: () => actions.unpinAll() }, 'Unpin all'),
      el('button', { onclick: () => actions.resetPose(), 'data-testid': 'reset-pose' }, 'Reset to rest (R)')));

  // Frames update joint states many times a second; redraw only when what is shown changes, or
  // a click landing on a list item being replaced would be lost.
  let shown = '';
  const render = () => {
    const s = state.selection;
    const ids = state.selectedJointIds();
    const key = JSON.stringify([s, state.transformMode, state.skeleton.joints.map((joint) =>
      [joint.id, Boolean(state.jointStates.get(joint.id)?.fixed)])]);
    if (key === shown) return;
    shown = key;
    if (!s || ids.length === 0) selection.textContent = 'Nothing selected.';
    else if (s.kind === 'branch') selection.textContent = `Branch ${ids.join(' → ')}`;
    else selection.textContent = `Joint ${s.id} (${state.jointStates.get(s.id)?.fixed ? 'pinned' : 'free'})`;
    const allPinned = ids.length > 0 && ids.every((id) => state.jointStates.get(id)?.fixed);
    pin.textContent = allPinned ? 'Unpin (P)' : 'Pin (P)';
    pin.disabled = branch.disabled = ids.length === 0;
    move.classList.toggle('active', state.transformMode === 'translate');
    turn.classList.toggle('active', state.transformMode === 'rotate');
    const selected = new Set(ids);
    list.replaceChildren(...state.skeleton.joints.map((joint) => {
      const fixed = state.jointStates.get(joint.id)?.fixed;
      return el('li', { class: selected.has(joint.id) ? 'selected' : null,
        onclick: () => state.select({ kind: 'joint', id: joint.id }) },
      el('span', { class: `pin-dot ${fixed ? 'fixed' : 'free'}` }), joint.id);
    }));
  };
  for (const name of ['selectionChanged', 'jointStatesChanged', 'skeletonChanged',
    'transformModeChanged']) {
    state.signals[name].add(render);
  }
  render();
}
