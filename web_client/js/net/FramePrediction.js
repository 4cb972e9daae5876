// FramePrediction: the rotation-aware predictor of codec 3 frames (protocol/README.md section
// 6.1), the same integers as the server's protocol/src/frame_prediction.h. Point k of a payload
// holds d_k minus d_(k-1) + round((R - I) e_k): e_k the rest edge from the previous point in grid
// steps, R the rotation of the joint the walk is in (or none), chosen from the points decoded so
// far. Every value past the rotation matrices is an integer below 2^53, exact in a double; the
// matrices are rounded from the frame's float64 quaternions with the README's expressions.
// Shared by the decoding worker and the unit tests, so it imports nothing.

const ONE = 16384; // 2^14: rotation matrices in units of 2^-14
const HALF = 8192;
const LABEL_TOLERANCE = 4; // steps of quantization noise per edge

// e_k = round((rest[order[k]] - rest[order[k - 1]]) / step) per axis, e_0 = 0 (Int32Array(3V)).
export function restEdges(rest, order, step) {
  const edges = new Int32Array(3 * order.length);
  for (let k = 1; k < order.length; k++) {
    const v = 3 * order[k];
    const u = 3 * order[k - 1];
    for (let a = 0; a < 3; a++) edges[3 * k + a] = Math.floor((rest[v + a] - rest[u + a]) / step + 0.5);
  }
  return edges;
}

// (R - I) * 2^14 rounded, row-major, for "no rotation" then each joint: Float64Array(9 (1 + J)).
export function rotationCandidates(joints) {
  const out = new Float64Array(9 * (1 + joints.length));
  joints.forEach(({ rotation: [x, y, z, w] }, j) => {
    const r = [
      1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - z * w), 2.0 * (x * z + y * w),
      2.0 * (x * y + z * w), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - x * w),
      2.0 * (x * z - y * w), 2.0 * (y * z + x * w), 1.0 - 2.0 * (x * x + y * y)];
    for (let i = 0; i < 9; i++) {
      // As the server: NaN as 0, clamped to [-1, 1] (no-ops for a unit rotation).
      const clamped = Number.isNaN(r[i]) ? 0 : Math.min(1, Math.max(-1, r[i]));
      out[9 * (1 + j) + i] = Math.floor(clamped * ONE + 0.5) - (i % 4 === 0 ? ONE : 0);
    }
  });
  return out;
}

function rotated(candidates, l, edges, k, axis) {
  const c = 9 * l + 3 * axis;
  const e = 3 * k;
  return Math.floor((candidates[c] * edges[e] + candidates[c + 1] * edges[e + 1]
    + candidates[c + 2] * edges[e + 2] + HALF) / ONE);
}

// Positions of a frame: residuals Int32Array(3V) in frame order (the payload), rest
// Float32Array(3V) as the mesh decoded, edges from restEdges, joints the frame's joint states;
// out[3v + a] = rest[3v + a] + d_k[a] * step for v = order[k].
export function applyPredictedFrame(rest, order, edges, residuals, step, joints, out) {
  const candidates = rotationCandidates(joints);
  const labels = candidates.length / 9;
  const d = [0, 0, 0];
  const moved = [0, 0, 0];
  let label = 0;
  for (let k = 0; k < order.length; k++) {
    const v = 3 * order[k];
    let error = 0;
    for (let a = 0; a < 3; a++) {
      const residual = residuals[3 * k + a];
      const next = d[a] + rotated(candidates, label, edges, k, a) + residual;
      moved[a] = next - d[a];
      d[a] = next;
      error += Math.abs(residual);
      out[v + a] = rest[v + a] + next * step;
    }
    if (error > LABEL_TOLERANCE) {
      let best = label;
      let bestError = error;
      for (let l = 0; l < labels; l++) {
        if (l === label) continue;
        let e = 0;
        for (let a = 0; a < 3; a++) e += Math.abs(moved[a] - rotated(candidates, l, edges, k, a));
        if (e < bestError) {
          bestError = e;
          best = l;
        }
      }
      label = best;
    }
  }
  return out;
}
