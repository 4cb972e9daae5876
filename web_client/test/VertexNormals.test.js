// Normals and bounds computed in the worker agree with what three would compute.
import test from 'node:test';
import assert from 'node:assert/strict';
import { computeVertexNormals, computeBounds } from '../js/net/VertexNormals.js';

test('NormalsOfAFlatCounterClockwiseQuadPointUp', () => {
  const positions = new Float32Array([0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0]);
  const indices = new Uint32Array([0, 1, 2, 0, 2, 3]);
  const normals = computeVertexNormals(positions, indices, new Float32Array(12).fill(7));
  for (let v = 0; v < 4; v++) assert.deepEqual([...normals.subarray(3 * v, 3 * v + 3)], [0, 0, 1]);
});

test('NormalsAreAreaWeighted', () => {
  // Vertex 0 is shared by a large face in the xy plane and a small one in the xz plane.
  const positions = new Float32Array([0, 0, 0, 10, 0, 0, 0, 10, 0, 0, 0, 1, 1, 0, 0]);
  const indices = new Uint32Array([0, 1, 2, 0, 3, 4]);
  const n = computeVertexNormals(positions, indices, new Float32Array(15));
  // Large face: normal +z with weight 100; small face (0,3,4): normal +y with weight 1.
  assert.ok(Math.abs(n[2] - 100 / Math.hypot(100, 1)) < 1e-6);
  assert.ok(Math.abs(n[1] - 1 / Math.hypot(100, 1)) < 1e-6);
});

test('UnreferencedVertexKeepsAZeroNormal', () => {
  const positions = new Float32Array([0, 0, 0, 1, 0, 0, 0, 1, 0, 5, 5, 5]);
  const normals = computeVertexNormals(positions, new Uint32Array([0, 1, 2]), new Float32Array(12));
  assert.deepEqual([...normals.subarray(9)], [0, 0, 0]);
});

test('BoundsAreTheBoxAndTheSphereAroundItsCentre', () => {
  const bounds = computeBounds(new Float32Array([-1, 0, 0, 3, 2, 0, 1, 1, 4]));
  assert.deepEqual(bounds.min, [-1, 0, 0]);
  assert.deepEqual(bounds.max, [3, 2, 4]);
  assert.deepEqual(bounds.center, [1, 1, 2]);
  assert.ok(Math.abs(bounds.radius - Math.hypot(2, 1, 2)) < 1e-12);
});
