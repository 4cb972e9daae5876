// MeshAppearance: which shape and colours the mesh shows in each step. Skeleton and weights
// steps show the rest shape (joints are placed on it and weights computed on it); the pose step
// shows the streamed shape. The weights step paints regions or the selected joint's heat map.

import { Mode, ColorView, WeightsStatus } from '../app/State.js';

export function mountMeshAppearance(state, meshView, session) {
  const update = () => {
    meshView.showRest(state.mode !== Mode.POSE);
    const weights = state.weights === WeightsStatus.READY || state.weights === WeightsStatus.STALE;
    if (state.mode !== Mode.WEIGHTS || !weights || state.colorView === ColorView.SHADED) {
      meshView.paintUniform();
    } else if (state.colorView === ColorView.REGIONS && state.regions) {
      meshView.paintRegions(state.regions.regions);
    } else if (state.colorView === ColorView.HEAT && state.heat
      && state.heat.joint === state.selectedJoint()?.id) {
      meshView.paintHeat(state.heat.weights);
    } else {
      meshView.paintUniform();
    }
  };
  for (const name of ['modeChanged', 'colorViewChanged', 'weightsChanged', 'sessionChanged']) {
    state.signals[name].add(update);
  }
  state.signals.selectionChanged.add(() => {
    update();
    if (state.mode === Mode.WEIGHTS && state.colorView === ColorView.HEAT) session.refreshColors();
  });
}
