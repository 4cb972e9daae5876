// UnloadWarning: the browser's "leave the page?" prompt, exactly when leaving would lose work.
// Not every unload loses it: a reload resumes the tab's session (TabSession) from the server,
// which keeps it. What only the tab holds is lost, though: the session's key lives in this tab's
// sessionStorage, so closing the tab (or leaving for another site) leaves the session
// unreachable, with every change not saved to a file; and an edit still on its way to the
// server (a command running) is lost by any unload, a reload too. The browser does not tell the
// page whether an unload is a reload, so the prompt shows when either kind of loss is possible:
// the session has changes not saved to a file (what "Open…" asks about too), or a command is
// running. Nothing else asks: no model, a model just opened, resumed unchanged, or just saved.

// state: State; history: History (busy while a command runs).
export function workAtRisk(state, history) {
  return state.session !== null && (state.edited || history.busy);
}

export function mountUnloadWarning(target, state, history) {
  target.addEventListener('beforeunload', (event) => {
    if (!workAtRisk(state, history)) return;
    event.preventDefault();
  });
}
