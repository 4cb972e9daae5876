// Undo and redo: commands run in order, a failed command is not recorded, undo and redo move
// commands between the stacks, and pose undo skips joints that no longer exist.
import test from 'node:test';
import assert from 'node:assert/strict';
import { History } from '../js/commands/History.js';
import { PoseEditCommand } from '../js/commands/PoseEditCommand.js';
import { SkeletonEditCommand } from '../js/commands/SkeletonEditCommand.js';
import { nextJointId } from '../js/commands/Actions.js';

function counter(log, name, { failOn } = {}) {
  return {
    label: name,
    async execute() {
      await new Promise((r) => setTimeout(r, 1));
      if (failOn === 'execute') throw new Error(`${name} refused`);
      log.push(`do ${name}`);
    },
    async undo() {
      if (failOn === 'undo') throw new Error(`${name} cannot undo`);
      log.push(`undo ${name}`);
    },
  };
}

test('CommandsRunInOrderAndUndoRedoWalkTheStacks', async () => {
  const log = [];
  let changes = 0;
  const history = new History(() => { changes += 1; });
  history.execute(counter(log, 'a'));
  await history.execute(counter(log, 'b')); // queued behind a, never interleaved
  assert.deepEqual(log, ['do a', 'do b']);
  assert.equal(history.undoLabel, 'b');
  await history.undo();
  await history.undo();
  assert.equal(history.canUndo, false);
  assert.equal(history.redoLabel, 'a');
  await history.redo();
  assert.deepEqual(log, ['do a', 'do b', 'undo b', 'undo a', 'do a']);
  await history.execute(counter(log, 'c'));
  assert.equal(history.canRedo, false, 'a new command clears the redo stack');
  assert.ok(changes >= 6);
});

test('FailedCommandIsNotRecordedAndTheQueueGoesOn', async () => {
  const log = [];
  const history = new History(() => {});
  await assert.rejects(history.execute(counter(log, 'bad', { failOn: 'execute' })), /refused/);
  assert.equal(history.canUndo, false);
  await history.execute(counter(log, 'good'));
  assert.deepEqual(log, ['do good']);
});

test('FailedUndoKeepsTheCommandUndoable', async () => {
  const history = new History(() => {});
  await history.execute(counter([], 'x', { failOn: 'undo' }));
  await assert.rejects(history.undo(), /cannot undo/);
  assert.equal(history.undoLabel, 'x');
});

test('RecordedCommandIsUndoneWithoutRunningItFirst', async () => {
  const log = [];
  const history = new History(() => {});
  await history.record(counter(log, 'drag'));
  assert.deepEqual(log, []);
  await history.undo();
  assert.deepEqual(log, ['undo drag']);
});

test('SkeletonEditSendsTheWholeSkeletonBeforeAndAfter', async () => {
  const sent = [];
  const session = { commitSkeleton: async (skeleton) => sent.push(skeleton) };
  const before = { joints: [], segments: [], stiffness: 1, gamma: 1.5 };
  const after = { joints: [{ id: 'a', position: [0, 0, 0], alpha: 1, beta: 1, seedFaces: null }],
    segments: [], stiffness: 1, gamma: 1.5 };
  const command = new SkeletonEditCommand(session, 'Add a', { before, after });
  after.joints[0].id = 'mutated later';
  await command.execute();
  await command.undo();
  assert.equal(sent[0].joints[0].id, 'a', 'the command keeps its own copy');
  assert.deepEqual(sent[1], before);
});

test('SkeletonChangeBuildsOnTheSkeletonCurrentWhenItRuns', async () => {
  // Two links clicked quickly: the second must not be computed from the skeleton before the first.
  const state = { skeleton: { joints: [], segments: [], stiffness: 1, gamma: 1.5 } };
  const session = { commitSkeleton: async (skeleton) => {
    await new Promise((r) => setTimeout(r, 5)); // the server's round trip
    state.skeleton = skeleton;
  } };
  const history = new History(() => {});
  const link = (a, b) => new SkeletonEditCommand(session, `Link ${a}-${b}`,
    { state, change: (skeleton) => skeleton.segments.push([a, b]) });
  history.execute(link('a', 'b'));
  await history.execute(link('b', 'c'));
  assert.deepEqual(state.skeleton.segments, [['a', 'b'], ['b', 'c']]);
  await history.undo();
  assert.deepEqual(state.skeleton.segments, [['a', 'b']]);
  await history.redo();
  assert.deepEqual(state.skeleton.segments, [['a', 'b'], ['b', 'c']]);
});

// The session side of saved STGM states (Session.js), recording what is sent.
function fakeSession(sent, editStart = null) {
  let names = 0;
  return {
    stateEpoch: 0,
    sendPose: async (entries, replace, ops) => sent.push({ entries, ops }),
    takeEditStart: () => editStart,
    newStateName: () => `s${++names}`,
    armStateSave: () => {},
  };
}

test('PoseUndoSkipsJointsTheSkeletonNoLongerHas', async () => {
  const sent = [];
  const session = fakeSession(sent);
  const state = { joint: (id) => (id === 'gone' ? null : { id }) };
  const command = new PoseEditCommand(session, state, 'Move',
    [{ id: 'knee', fixed: false }, { id: 'gone', fixed: false }],
    [{ id: 'knee', fixed: true, position: [1, 2, 3], rotation: [0, 0, 0, 1] }]);
  await command.undo();
  assert.deepEqual(sent[0].entries, [{ id: 'knee', fixed: false }]);
});

test('PoseUndoAndRedoRestoreTheStatesSavedAroundTheEdit', async () => {
  const sent = [];
  const session = fakeSession(sent);
  const state = { joint: (id) => ({ id }) };
  const command = new PoseEditCommand(session, state, 'Reset to rest', [], [], { reset: true });
  await command.execute(); // saves the state before it, resets
  await command.undo(); // saves the state after it, restores the one before
  await command.execute(); // redo: restores the state after it
  assert.deepEqual(sent.map((s) => s.ops), [
    { save: 's1', reset: true }, { save: 's2', restore: 's1' }, { restore: 's2' }]);
  session.stateEpoch = 1; // a new skeleton: the server dropped its saved states
  await command.undo();
  assert.deepEqual(sent.at(-1).ops, {});
});

test('AStreamedDragIsUndoneToTheStateItsFirstEditSaved', async () => {
  const sent = [];
  const command = new PoseEditCommand(fakeSession(sent, 'drag-start'), { joint: (id) => ({ id }) },
    'Move joint', [{ id: 'head', fixed: false }], [{ id: 'head', fixed: true, position: [1, 0, 0] }]);
  await command.undo();
  assert.deepEqual(sent[0].ops, { save: 's1', restore: 'drag-start' });
});

test('NewJointsTakeTheFirstFreeNumber', () => {
  assert.equal(nextJointId([]), 'joint1');
  assert.equal(nextJointId([{ id: 'joint1' }, { id: 'joint3' }]), 'joint2');
});
