// The server's branch chains (tp::branches, sent by GET /sessions/{id} and PUT /skeleton) become
// the page's branches: each joint once in chain order, and the indices of the chain's segments
// in the skeleton, for selecting a branch and drawing it highlighted. Checked parsing refuses
// chains that are not arrays of ids.
import test from 'node:test';
import assert from 'node:assert/strict';
import { branchesOfChains } from '../js/app/State.js';
import { parseBranchChains } from '../js/net/Protocol.js';

test('OpenChainKeepsItsJointsAndFindsItsSegmentsInEitherOrder', () => {
  const segments = [['a', 'b'], ['c', 'b'], ['c', 'd']];
  assert.deepEqual(branchesOfChains([['a', 'b', 'c', 'd']], segments),
    [{ joints: ['a', 'b', 'c', 'd'], segments: [0, 1, 2] }]);
});

test('CycleListsEachJointOnceAndAllItsSegments', () => {
  const segments = [['a', 'b'], ['b', 'c'], ['c', 'a']];
  assert.deepEqual(branchesOfChains([['a', 'b', 'c', 'a']], segments),
    [{ joints: ['a', 'b', 'c'], segments: [0, 1, 2] }]);
});

test('ChainThatIsNotMadeOfSegmentsIsRefused', () => {
  assert.throws(() => branchesOfChains([['a', 'c']], [['a', 'b'], ['b', 'c']]), /not a chain/);
});

test('ParsedChainsAreArraysOfAtLeastTwoIds', () => {
  assert.deepEqual(parseBranchChains([['a', 'b'], ['b', 'c', 'd']], '/branches'),
    [['a', 'b'], ['b', 'c', 'd']]);
  assert.throws(() => parseBranchChains([['a']], '/branches'), /\/branches\/0/);
  assert.throws(() => parseBranchChains([['a', 3]], '/branches'), /\/branches\/0\/1/);
  assert.throws(() => parseBranchChains(undefined, '/branches'), /\/branches/);
});
