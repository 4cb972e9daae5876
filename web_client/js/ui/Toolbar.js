// Toolbar: the mode bar (the paper's three steps), the up axis, and the file and history
// buttons in the top bar.

export function mountToolbar(root, state, actions, history, openStart) {
  const modeButtons = [...root.querySelectorAll('[data-mode]')];
  for (const button of modeButtons) {
    button.addEventListener('click', () => actions.enterMode(button.dataset.mode));
  }
  const byId = (id) => root.querySelector(`#${id}`);
  const undo = byId('undo');
  const redo = byId('redo');
  undo.addEventListener('click', () => actions.undo());
  redo.addEventListener('click', () => actions.redo());
  byId('open').addEventListener('click', openStart);
  byId('save-session').addEventListener('click', () => actions.saveSession());
  const exportSelect = byId('export');
  exportSelect.addEventListener('change', () => {
    if (exportSelect.value) actions.exportMesh(exportSelect.value);
    exportSelect.value = '';
    exportSelect.blur(); // arrow keys on a focused list would export again
  });
  const upButtons = [...root.querySelectorAll('[data-up]')];
  for (const button of upButtons) {
    button.addEventListener('click', () => actions.setUpAxis(button.dataset.up));
  }
  const showUpAxis = () => {
    for (const button of upButtons) {
      button.classList.toggle('active', button.dataset.up === state.upAxis);
      button.setAttribute('aria-pressed', String(button.dataset.up === state.upAxis));
    }
  };
  state.signals.upAxisChanged.add(showUpAxis);
  showUpAxis();

  const sessionButtons = [...modeButtons, ...upButtons, byId('save-session'), exportSelect];
  const update = () => {
    for (const button of modeButtons) {
      button.classList.toggle('active', button.dataset.mode === state.mode);
      button.setAttribute('aria-pressed', String(button.dataset.mode === state.mode));
    }
    for (const control of sessionButtons) control.disabled = !state.session;
    undo.disabled = !history.canUndo;
    redo.disabled = !history.canRedo;
    undo.title = history.canUndo ? `Undo ${history.undoLabel} (Ctrl+Z)` : 'Nothing to undo';
    redo.title = history.canRedo ? `Redo ${history.redoLabel} (Ctrl+Shift+Z)` : 'Nothing to redo';
  };
  state.signals.modeChanged.add(update);
  state.signals.sessionChanged.add(update);
  state.signals.historyChanged.add(update);
  update();
}
