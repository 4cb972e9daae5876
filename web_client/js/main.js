// main: builds the page. Creates the state hub, the network layer (Api, frame worker pipeline,
// Session), the viewport and its views, the history, and mounts every panel; then resumes the
// tab's session (TabSession: after a reload, or `?session=ID`), or opens the sample named by
// `?sample=`, or waits for the user to open a model. In the page, `window.tensepose` exposes
// these parts to the end-to-end tests (they read the vertex buffer on screen and project joints
// to click on them).

import { State, Mode } from './app/State.js';
import { Api } from './net/Api.js';
import { FramePipeline } from './net/FramePipeline.js';
import { Session } from './app/Session.js';
import { History } from './commands/History.js';
import { Viewport } from './scene/Viewport.js';
import { MeshView } from './scene/MeshView.js';
import { SkeletonView } from './scene/SkeletonView.js';
import { JointGizmo } from './scene/JointGizmo.js';
import { Interaction } from './scene/Interaction.js';
import { RegionBrush } from './scene/RegionBrush.js';
import { Actions } from './commands/Actions.js';
import { mountMeshAppearance } from './scene/MeshAppearance.js';
import { mountToolbar } from './ui/Toolbar.js';
import { mountStartOverlay } from './ui/StartOverlay.js';
import { mountSkeletonPanel } from './ui/SkeletonPanel.js';
import { mountWeightsPanel } from './ui/WeightsPanel.js';
import { mountPosePanel } from './ui/PosePanel.js';
import { mountStatusBar } from './ui/StatusBar.js';
import { mountProgress } from './ui/ProgressView.js';
import { mountHints } from './ui/Hints.js';
import { mountToasts } from './ui/Toasts.js';
import { mountKeyboard } from './ui/Keyboard.js';
import { mountConfirmDialog } from './ui/ConfirmDialog.js';
import { UpAxisMemory } from './app/UpAxis.js';
import { TabSession, mountTabSession } from './app/TabSession.js';
import { mountUnloadWarning } from './app/UnloadWarning.js';

const DRACO_PATH = new URL('../node_modules/three/examples/jsm/libs/draco/', import.meta.url).href;

const $ = (selector) => document.querySelector(selector);

const state = new State();
const api = new Api();
const viewport = new Viewport($('#viewport'));
const render = () => viewport.requestRender();
const meshView = new MeshView(viewport.modelRoot, render);
const skeletonView = new SkeletonView(viewport.modelRoot, state, render);
state.signals.upAxisChanged.add((axis) => viewport.setUpAxis(axis));
state.signals.restMeshLoaded.add((rest) => meshView.setRest(rest));
state.signals.frameDecoded.add((frame) => meshView.applyFrame(frame));

const worker = new Worker(new URL('./net/frameWorker.js', import.meta.url), { type: 'module' });
let session = null;
const pipeline = new FramePipeline(worker, {
  onFrame: (result) => session.showFrame(result),
  onError: (message) => session.frameFailed(message),
  fetchSkin: () => api.skin(),
});
session = new Session(state, api, pipeline);
const history = new History(() => state.signals.historyChanged.dispatch());
const confirm = mountConfirmDialog($('#confirm'));
const actions = new Actions({ state, session, history, viewport, confirm,
  upAxes: new UpAxisMemory(window.localStorage) });
const gizmo = new JointGizmo(state, session, actions, viewport, skeletonView);
new Interaction({ state, actions, viewport, meshView, skeletonView, gizmo });
new RegionBrush({ state, actions, viewport, meshView });

mountMeshAppearance(state, meshView, session);
mountToasts($('#toasts'), state);
mountStatusBar($('#status'), state);
mountProgress($('#progress'), state);
mountHints($('#hint'), state);
mountSkeletonPanel($('[data-panel=skeleton]'), state, actions);
mountWeightsPanel($('[data-panel=weights]'), state, actions);
mountPosePanel($('[data-panel=pose]'), state, actions);
const start = mountStartOverlay($('#start'), state, actions, api);
mountToolbar($('#topbar'), state, actions, history, start.show);
mountKeyboard(state, actions);
mountUnloadWarning(window, state, history);

const showPanel = () => {
  for (const panel of document.querySelectorAll('[data-panel]')) {
    panel.hidden = panel.dataset.panel !== state.mode;
  }
};
state.signals.modeChanged.add(showPanel);
showPanel();
state.signals.sessionChanged.add((current) => {
  history.clear();
  if (current) {
    viewport.frame(current.bbox);
    start.hide();
  }
});

pipeline.init(DRACO_PATH).catch((error) => state.notify('error', error.message));

// The tab's session after a reload; `/?sample=NAME` opens a generated sample at once (the URL
// .ci/serve.sh prints).
const tab = new TabSession(window.sessionStorage, window.location, window.history);
const startup = tab.startup();
mountTabSession(state, tab);
if (startup.resume) {
  start.hide();
  session.resume(startup.resume).then((outcome) => {
    if (outcome === 'gone') tab.clear();
    if (!state.session) start.show();
  });
} else if (startup.orphan) {
  tab.clearAddress();
  state.notify('error', `The address names session ${startup.orphan}, but its key is kept only in the tab that opened it. Open the model again, or a saved session file.`);
} else if (startup.sample) {
  actions.openSample(startup.sample).then(() => {
    if (!state.session) start.show();
  });
}

window.tensepose = { state, session, actions, viewport, meshView, skeletonView, history, Mode };
