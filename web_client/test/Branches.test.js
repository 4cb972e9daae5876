// Branches are maximal chains between joints of degree other than 2; loops are branches too.
import test from 'node:test';
import assert from 'node:assert/strict';
import { computeBranches } from '../js/app/Branches.js';

const sorted = (branches) => branches.map((b) => b.joints.join('-')).sort();

test('StraightChainIsOneBranch', () => {
  const branches = computeBranches(['a', 'b', 'c', 'd'], [['a', 'b'], ['b', 'c'], ['c', 'd']]);
  assert.deepEqual(sorted(branches), ['a-b-c-d']);
  assert.deepEqual(branches[0].segments, [0, 1, 2]);
  assert.equal(branches[0].closed, false);
});

test('JunctionSplitsBranches', () => {
  // A "Y": hip joins spine, left leg and right leg.
  const joints = ['neck', 'hip', 'lknee', 'lfoot', 'rknee', 'rfoot'];
  const segments = [['neck', 'hip'], ['hip', 'lknee'], ['lknee', 'lfoot'], ['hip', 'rknee'],
    ['rknee', 'rfoot']];
  assert.deepEqual(sorted(computeBranches(joints, segments)),
    ['hip-lknee-lfoot', 'hip-rknee-rfoot', 'neck-hip']);
});

test('LoopOfDegreeTwoJointsIsOneClosedBranch', () => {
  const branches = computeBranches(['a', 'b', 'c'], [['a', 'b'], ['b', 'c'], ['c', 'a']]);
  assert.equal(branches.length, 1);
  assert.deepEqual(branches[0].joints, ['a', 'b', 'c']);
  assert.equal(branches[0].closed, true);
  assert.equal(branches[0].segments.length, 3);
});

test('EverySegmentBelongsToExactlyOneBranch', () => {
  // A lasso: a tail into a loop, plus an isolated joint that makes no branch.
  const segments = [['t', 'j'], ['j', 'a'], ['a', 'b'], ['b', 'j']];
  const branches = computeBranches(['t', 'j', 'a', 'b', 'lonely'], segments);
  const all = branches.flatMap((b) => b.segments).sort();
  assert.deepEqual(all, [0, 1, 2, 3]);
  assert.ok(branches.some((b) => b.closed && b.joints[0] === 'j'));
});
