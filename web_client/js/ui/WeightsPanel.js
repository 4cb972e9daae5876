// WeightsPanel: step 2, the relationship between skeleton and mesh. Global smoothing gamma,
// the selected joint's alpha (seed range) and beta (growth power), "Compute weights", and the
// colour view: plain, regions (one colour per joint) or the selected joint's weight; and the
// region brush (scene/RegionBrush.js): on/off, the joint it paints into (the selection), paint
// or erase, its radius in screen pixels.

import { el } from './dom.js';
import { ColorView, WeightsStatus } from '../app/State.js';
import { regionCss, heatCssGradient } from '../scene/Colors.js';

const STATUS = {
  [WeightsStatus.NONE]: 'Not computed yet.',
  [WeightsStatus.COMPUTING]: 'Computing…',
  [WeightsStatus.READY]: 'Up to date.',
  [WeightsStatus.STALE]: 'Parameters changed: compute again to apply them.',
};

function numberInput(attributes, onChange) {
  const input = el('input', { type: 'number', ...attributes });
  input.addEventListener('change', () => onChange(Number(input.value)));
  input.addEventListener('keydown', (event) => event.stopPropagation());
  return input;
}

export function mountWeightsPanel(container, state, actions) {
  const status = el('p', { class: 'summary', 'data-testid': 'weights-status' });
  const gamma = numberInput({ min: '0', max: '5', step: '0.1',
    title: 'Smoothing range: Γ = γ × average segment length; 0 = hard region borders' },
  (value) => actions.setWeightParameter('gamma', value));
  const jointBox = el('div', { class: 'detail' });
  const compute = el('button', { class: 'primary', 'data-testid': 'compute-weights',
    onclick: () => actions.computeWeights() }, 'Compute weights');
  const views = [[ColorView.SHADED, 'Plain'], [ColorView.REGIONS, 'Regions'],
    [ColorView.HEAT, 'Selected joint']].map(([view, label]) => el('label', { class: 'radio' },
    el('input', { type: 'radio', name: 'color-view', value: view, 'data-testid': `view-${view}`,
      onchange: () => actions.setColorView(view) }), label));
  const legend = el('div', { class: 'legend' });
  const brush = mountBrushControls(state, actions);
  container.append(
    el('h2', {}, '2 · Weights'),
    el('p', { class: 'help' }, 'Each joint moves a region of the mesh; borders are blended smoothly.'),
    status,
    el('label', { class: 'row' }, 'Smoothing γ', gamma),
    jointBox,
    el('div', { class: 'buttons' }, compute),
    el('fieldset', { class: 'views' }, el('legend', {}, 'Show'), ...views),
    legend,
    brush.element);

  const render = () => {
    brush.render();
    status.textContent = STATUS[state.weights];
    compute.disabled = state.weights === WeightsStatus.COMPUTING;
    gamma.value = String(state.skeleton.gamma);
    for (const label of views) {
      const input = label.querySelector('input');
      input.checked = input.value === state.colorView;
    }
    const joint = state.selectedJoint();
    jointBox.replaceChildren();
    if (joint) {
      jointBox.append(el('p', {}, `Joint ${joint.id}`),
        el('label', { class: 'row' }, 'Seed range α', numberInput({ min: '0.1', max: '10',
          step: '0.1', value: String(joint.alpha), title: 'How far the seed region reaches from the joint' },
        (value) => actions.setWeightParameter('alpha', value, joint.id))),
        el('label', { class: 'row' }, 'Growth β', numberInput({ min: '0.1', max: '10', step: '0.1',
          value: String(joint.beta), title: 'How strongly the region grows against its neighbours' },
        (value) => actions.setWeightParameter('beta', value, joint.id))));
    } else {
      jointBox.append(el('p', { class: 'muted' }, 'Select a joint to tune its α and β.'));
    }
    legend.replaceChildren();
    if (state.colorView === ColorView.REGIONS && state.regions) {
      legend.append(...state.regions.joints.map((id, i) => el('span', { class: 'swatch' },
        el('i', { style: { background: regionCss(i) } }), id)));
    } else if (state.colorView === ColorView.HEAT) {
      legend.append(el('div', { class: 'ramp', style: { background: heatCssGradient() } }),
        el('div', { class: 'ramp-labels' }, el('span', {}, '0'), el('span', {}, '1')));
    }
  };
  for (const name of ['weightsChanged', 'skeletonChanged', 'selectionChanged', 'colorViewChanged',
    'brushChanged']) {
    state.signals[name].add(render);
  }
  render();
}

// The brush's fieldset: {element, render}.
function mountBrushControls(state, actions) {
  const on = el('input', { type: 'checkbox', 'data-testid': 'brush-on',
    onchange: () => actions.setBrush({ on: on.checked }) });
  const joint = el('select', { 'data-testid': 'brush-joint',
    onchange: () => state.select({ kind: 'joint', id: joint.value }) });
  const modes = [[false, 'Paint'], [true, 'Erase']].map(([erase, label]) => el('label',
    { class: 'radio' }, el('input', { type: 'radio', name: 'brush-mode',
      'data-testid': erase ? 'brush-erase' : 'brush-paint',
      onchange: () => actions.setBrush({ erase }) }), label));
  const radius = el('input', { type: 'range', min: '4', max: '120', step: '1',
    'data-testid': 'brush-radius', title: 'Brush radius on screen, in pixels',
    oninput: () => actions.setBrush({ radiusPx: Number(radius.value) }) });
  const radiusLabel = el('span', {});
  const painted = el('p', { class: 'muted', 'data-testid': 'brush-painted' });
  const element = el('fieldset', { class: 'views brush' }, el('legend', {}, 'Region brush'),
    el('label', { class: 'row' }, 'Paint regions by hand', on),
    el('label', { class: 'row' }, 'Into joint', joint),
    ...modes,
    el('label', { class: 'row' }, 'Radius', radius, radiusLabel),
    painted,
    el('p', { class: 'help' }, 'Drag over the model: vertices join the joint\'s region (Erase: back to automatic), then the weights are smoothed again. Undo with Ctrl+Z.'));
  const render = () => {
    const { brush } = state;
    on.checked = brush.on;
    for (const label of modes) {
      const input = label.querySelector('input');
      input.checked = (input.dataset.testid === 'brush-erase') === brush.erase;
    }
    radius.value = String(brush.radiusPx);
    radiusLabel.textContent = `${brush.radiusPx} px`;
    const selected = state.selectedJoint()?.id ?? '';
    joint.replaceChildren(el('option', { value: '' }, '(select a joint)'),
      ...state.skeleton.joints.map((j) => el('option', { value: j.id }, j.id)));
    joint.value = selected;
    const count = (state.skeleton.regions ?? []).reduce((n, r) => n + r.vertices.length, 0);
    painted.textContent = count > 0 ? `${count} vertices painted by hand.` : 'Nothing painted by hand.';
  };
  return { element, render };
}
