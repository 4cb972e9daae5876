// VertexNormals: area-weighted vertex normals of an indexed triangle mesh, computed in the frame
// worker for every frame so the main thread only copies them (it keeps rendering fluid at 100k
// vertices). Same result as three's BufferGeometry.computeVertexNormals.

// positions: Float32Array(3V); indices: Uint32Array(3F); out: Float32Array(3V), overwritten.
export function computeVertexNormals(positions, indices, out) {
  out.fill(0);
  for (let f = 0; f < indices.length; f += 3) {
    const a = 3 * indices[f], b = 3 * indices[f + 1], c = 3 * indices[f + 2];
    const abx = positions[b] - positions[a], aby = positions[b + 1] - positions[a + 1],
      abz = positions[b + 2] - positions[a + 2];
    const acx = positions[c] - positions[a], acy = positions[c + 1] - positions[a + 1],
      acz = positions[c + 2] - positions[a + 2];
    // Unnormalised cross product: its length is twice the face area, which weights the sum.
    const nx = aby * acz - abz * acy, ny = abz * acx - abx * acz, nz = abx * acy - aby * acx;
    out[a] += nx; out[a + 1] += ny; out[a + 2] += nz;
    out[b] += nx; out[b + 1] += ny; out[b + 2] += nz;
    out[c] += nx; out[c + 1] += ny; out[c + 2] += nz;
  }
  for (let v = 0; v < out.length; v += 3) {
    const length = Math.hypot(out[v], out[v + 1], out[v + 2]);
    if (length > 0) {
      out[v] /= length; out[v + 1] /= length; out[v + 2] /= length;
    }
  }
  return out;
}

// Bounding box and sphere of positions, the way three computes them (sphere centred on the box),
// so raycasts against a deformed mesh are culled by its real bounds.
export function computeBounds(positions) {
  const min = [Infinity, Infinity, Infinity];
  const max = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < positions.length; i += 3) {
    for (let k = 0; k < 3; k++) {
      const x = positions[i + k];
      if (x < min[k]) min[k] = x;
      if (x > max[k]) max[k] = x;
    }
  }
  const center = [0, 1, 2].map((k) => (min[k] + max[k]) / 2);
  let radiusSquared = 0;
  for (let i = 0; i < positions.length; i += 3) {
    const dx = positions[i] - center[0], dy = positions[i + 1] - center[1],
      dz = positions[i + 2] - center[2];
    radiusSquared = Math.max(radiusSquared, dx * dx + dy * dy + dz * dz);
  }
  return { min, max, center, radius: Math.sqrt(radiusSquared) };
}
