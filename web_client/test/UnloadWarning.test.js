// The leave-page prompt asks exactly when leaving could lose work: the session has changes not
// saved to a file (closing the tab loses its key), or a command is still on its way to the
// server (any unload loses it). Not without a model, not for a model opened or saved unchanged.
import test from 'node:test';
import assert from 'node:assert/strict';
import { workAtRisk, mountUnloadWarning } from '../js/app/UnloadWarning.js';
import { History } from '../js/commands/History.js';

const session = { id: 's', token: 't' };

test('NoPromptWithoutAModelOrWithNothingUnsaved', () => {
  const history = new History(() => {});
  assert.equal(workAtRisk({ session: null, edited: true }, history), false);
  assert.equal(workAtRisk({ session, edited: false }, history), false);
});

test('UnsavedChangesAsk', () => {
  assert.equal(workAtRisk({ session, edited: true }, new History(() => {})), true);
});

test('ACommandOnItsWayAsksUntilItIsAnswered', async () => {
  const history = new History(() => {});
  let answer;
  const running = history.execute({ label: 'x', execute: () => new Promise((r) => { answer = r; }),
    undo: async () => {} });
  assert.equal(workAtRisk({ session, edited: false }, history), true);
  await new Promise((r) => setTimeout(r, 0));
  answer();
  await running;
  assert.equal(workAtRisk({ session, edited: false }, history), false);
});

test('TheBeforeUnloadEventIsCancelledOnlyWhenWorkIsAtRisk', () => {
  const target = new EventTarget();
  const state = { session, edited: false };
  mountUnloadWarning(target, state, new History(() => {}));
  const unload = () => {
    const event = new Event('beforeunload', { cancelable: true });
    target.dispatchEvent(event);
    return event.defaultPrevented;
  };
  assert.equal(unload(), false);
  state.edited = true;
  assert.equal(unload(), true);
});
