// SkeletonPanel: step 1. Lists the joints (click to select), lets the user rename or delete the
// selected joint, delete the selected segment, clear the skeleton and set the STGM stiffness c;
// shows how many joints, segments and branches there are.

import { el } from './dom.js';

export function mountSkeletonPanel(container, state, actions) {
  const summary = el('p', { class: 'summary', 'data-testid': 'skeleton-summary' });
  const list = el('ul', { class: 'joint-list' });
  const detail = el('div', { class: 'detail' });
  const stiffness = el('input', { type: 'number', min: '0.1', max: '5', step: '0.1',
    title: 'STGM loop radius factor: r = c × segment length' });
  stiffness.addEventListener('change', () => actions.setStiffness(Number(stiffness.value)));
  container.append(
    el('h2', {}, '1 · Skeleton'),
    el('p', { class: 'help' }, 'Joints go inside the shape, between the two surfaces a click passes through.'),
    summary, list, detail,
    el('label', { class: 'row' }, 'Stiffness c', stiffness),
    el('div', { class: 'buttons' },
      el('button', { onclick: () => actions.clearSkeleton(), title: 'Remove every joint (undoable)' },
        'Clear skeleton')));

  const render = () => {
    const { joints, segments, stiffness: c } = state.skeleton;
    summary.textContent = `${joints.length} joints · ${segments.length} segments · ${state.branches.length} branches`;
    stiffness.value = String(c);
    const selectedId = state.selection?.kind === 'joint' ? state.selection.id : null;
    list.replaceChildren(...joints.map((joint) => el('li', {
      class: joint.id === selectedId ? 'selected' : null,
      onclick: () => state.select({ kind: 'joint', id: joint.id }),
    }, joint.id)));
    detail.replaceChildren();
    const joint = state.selectedJoint();
    if (joint) {
      const name = el('input', { type: 'text', value: joint.id, 'aria-label': 'Joint name',
        'data-testid': 'joint-name' });
      name.addEventListener('keydown', (event) => {
        if (event.key === 'Enter') name.blur();
        event.stopPropagation(); // typing a name is not a shortcut
      });
      name.addEventListener('change', () => actions.renameJoint(joint.id, name.value));
      const p = joint.position.map((x) => x.toFixed(3)).join(', ');
      detail.append(el('label', { class: 'row' }, 'Name', name),
        el('p', { class: 'muted' }, `at (${p})`),
        el('button', { onclick: () => actions.deleteSelection() }, 'Delete joint (Del)'));
    } else if (state.selection?.kind === 'segment') {
      const [a, b] = state.selection.pair;
      detail.append(el('p', {}, `Segment ${a} – ${b}`),
        el('button', { onclick: () => actions.deleteSelection() }, 'Delete segment (Del)'));
    }
  };
  state.signals.skeletonChanged.add(render);
  state.signals.selectionChanged.add(render);
  render();
}
