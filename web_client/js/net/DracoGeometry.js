// DracoGeometry: decodes Draco buffers (frame point clouds and the rest mesh) into typed arrays
// with the decoder from three/examples/jsm/libs/draco/ (the gltf/ build cannot decode point
// clouds). Runs in the frame worker and under node in the unit tests, so it imports nothing and
// receives the initialised decoder module from its caller. Point order is kept as encoded: the
// server encodes sequentially, so mesh point i is session vertex i and frame point k is vertex
// frameOrder[k] (the mesh's "tensepose_frame_order" attribute, protocol/README.md section 6).

export const FRAME_ORDER_ATTRIBUTE = 'tensepose_frame_order';

export class DracoGeometryDecoder {
  #draco;
  #decoder;

  constructor(dracoModule) {
    this.#draco = dracoModule;
    this.#decoder = new dracoModule.Decoder();
  }

  // Decodes a frame payload: a point cloud of `expectedCount` points with one 3 x int32
  // attribute (in grid steps, in frame order: the residuals SkinBasis.js's applySkinFrame turns
  // into displacements). Writes into `out` (Int32Array of expectedCount * 3) when it has the right
  // length; returns the array written.
  decodeDisplacements(bytes, expectedCount, out) {
    const draco = this.#draco;
    const cloud = new draco.PointCloud();
    try {
      this.#decodeInto(bytes, cloud, false);
      const points = cloud.num_points();
      if (points !== expectedCount) {
        throw new Error(`Draco point cloud has ${points} points, the header says ${expectedCount}`);
      }
      if (cloud.num_attributes() !== 1) throw new Error('frame payload must have one attribute');
      const attribute = this.#decoder.GetAttribute(cloud, 0);
      return this.#ints(cloud, attribute, 3, out);
    } finally {
      draco.destroy(cloud);
    }
  }

  // Decodes a triangle mesh: {positions: Float32Array(3V), indices: Uint32Array(3F),
  // frameOrder: Uint32Array(V) or null when the mesh has none}.
  decodeMesh(bytes) {
    const draco = this.#draco;
    const mesh = new draco.Mesh();
    try {
      this.#decodeInto(bytes, mesh, true);
      const positions = this.#positions(mesh, null);
      const frameOrder = this.#frameOrder(mesh, positions.length / 3);
      const faces = mesh.num_faces();
      const length = faces * 3;
      const byteLength = length * 4;
      const ptr = draco._malloc(byteLength);
      try {
        this.#decoder.GetTrianglesUInt32Array(mesh, byteLength, ptr);
        const indices = new Uint32Array(length);
        indices.set(new Uint32Array(draco.HEAPU32.buffer, ptr, length));
        return { positions, indices, frameOrder };
      } finally {
        draco._free(ptr);
      }
    } finally {
      draco.destroy(mesh);
    }
  }

  #decodeInto(bytes, geometry, isMesh) {
    const draco = this.#draco;
    const input = new draco.DecoderBuffer();
    try {
      input.Init(new Int8Array(bytes.buffer, bytes.byteOffset, bytes.byteLength), bytes.byteLength);
      const type = this.#decoder.GetEncodedGeometryType(input);
      if (isMesh && type !== draco.TRIANGULAR_MESH) throw new Error('Draco buffer is not a mesh');
      if (!isMesh && type !== draco.POINT_CLOUD && type !== draco.TRIANGULAR_MESH) {
        throw new Error('Draco buffer is not a point cloud');
      }
      const status = isMesh
        ? this.#decoder.DecodeBufferToMesh(input, geometry)
        : this.#decoder.DecodeBufferToPointCloud(input, geometry);
      if (!status.ok()) throw new Error(`Draco: ${status.error_msg()}`);
    } finally {
      draco.destroy(input);
    }
  }

  #frameOrder(mesh, vertexCount) {
    const id = this.#decoder.GetAttributeIdByMetadataEntry(mesh, 'name', FRAME_ORDER_ATTRIBUTE);
    if (id < 0) return null;
    const ints = this.#ints(mesh, this.#decoder.GetAttribute(mesh, id), 1, null);
    const seen = new Uint8Array(vertexCount);
    for (const v of ints) {
      if (v < 0 || v >= vertexCount || seen[v]) throw new Error('frame order is not a vertex permutation');
      seen[v] = 1;
    }
    return new Uint32Array(ints.buffer, ints.byteOffset, ints.length);
  }

  #ints(geometry, attribute, components, out) {
    const draco = this.#draco;
    if (attribute.num_components() !== components || attribute.data_type() !== draco.DT_INT32) {
      throw new Error(`attribute is not ${components} x int32`);
    }
    const length = geometry.num_points() * components;
    const target = out && out.length === length ? out : new Int32Array(length);
    const byteLength = length * 4;
    const ptr = draco._malloc(byteLength);
    try {
      if (!this.#decoder.GetAttributeDataArrayForAllPoints(
        geometry, attribute, draco.DT_INT32, byteLength, ptr)) {
        throw new Error('Draco could not read the int32 attribute');
      }
      target.set(new Int32Array(draco.HEAP32.buffer, ptr, length));
    } finally {
      draco._free(ptr);
    }
    return target;
  }

  #positions(geometry, out) {
    const draco = this.#draco;
    const attributeId = this.#decoder.GetAttributeId(geometry, draco.POSITION);
    if (attributeId < 0) throw new Error('Draco geometry has no POSITION attribute');
    const attribute = this.#decoder.GetAttribute(geometry, attributeId);
    if (attribute.num_components() !== 3) {
      throw new Error(`POSITION has ${attribute.num_components()} components, expected 3`);
    }
    const length = geometry.num_points() * 3;
    const target = out && out.length === length ? out : new Float32Array(length);
    const byteLength = length * 4;
    const ptr = draco._malloc(byteLength);
    try {
      this.#decoder.GetAttributeDataArrayForAllPoints(
        geometry, attribute, draco.DT_FLOAT32, byteLength, ptr);
      target.set(new Float32Array(draco.HEAPF32.buffer, ptr, length));
    } finally {
      draco._free(ptr);
    }
    return target;
  }
}
