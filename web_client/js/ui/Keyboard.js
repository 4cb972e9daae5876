// Keyboard: the shortcuts. Ctrl+Z undo, Ctrl+Shift+Z or Ctrl+Y redo, 1/2/3 the steps, Del delete,
// Esc deselect (and start a new chain), F frame the model, W/E move/turn, P pin, B branch,
// R reset to rest. They work wherever the focus is (a radio button, a list, a button just
// clicked) except in a field that takes typing: a text or number input, a text area, editable
// content.

import { Mode } from '../app/State.js';

// Input types that take no typed text: keys pressed there are shortcuts.
const NON_TEXT_INPUTS = new Set(['radio', 'checkbox', 'button', 'submit', 'reset', 'range',
  'color', 'file', 'image']);

export function takesTyping(target) {
  if (target instanceof HTMLInputElement) return !NON_TEXT_INPUTS.has(target.type);
  return target instanceof HTMLTextAreaElement || Boolean(target?.isContentEditable);
}

export function mountKeyboard(state, actions) {
  window.addEventListener('keydown', (event) => {
    if (takesTyping(event.target)) return;
    const ctrl = event.ctrlKey || event.metaKey;
    const key = event.key.toLowerCase();
    if (ctrl && key === 'z') {
      event.preventDefault();
      if (event.shiftKey) actions.redo();
      else actions.undo();
      return;
    }
    if (ctrl && key === 'y') {
      event.preventDefault();
      actions.redo();
      return;
    }
    if (ctrl || event.altKey) return;
    const pose = state.mode === Mode.POSE;
    const handlers = {
      1: () => actions.enterMode(Mode.SKELETON),
      2: () => actions.enterMode(Mode.WEIGHTS),
      3: () => actions.enterMode(Mode.POSE),
      delete: () => actions.deleteSelection(),
      backspace: () => actions.deleteSelection(),
      escape: () => state.select(null),
      f: () => actions.frameModel(),
      w: () => pose && actions.setTransformMode('translate'),
      e: () => pose && actions.setTransformMode('rotate'),
      p: () => pose && actions.togglePinned(),
      b: () => pose && actions.selectBranch(),
      r: () => pose && actions.resetPose(),
    };
    const handler = handlers[key];
    if (handler) {
      event.preventDefault();
      handler();
    }
  });
}
