// SkinBasis: the session's skin basis (GET /sessions/{id}/skin, protocol/README.md section 6.2)
// and the prediction of codec 4 frames from it (section 6.1), the same doubles as the server's
// protocol/src/skin_prediction.h: vertex v's predicted displacement in grid steps is
// floor((sum_i W_i (p'_j + R_j (rest_v - c_j)) / 65535 - rest_v) / step + 0.5), each operation
// in the README's order (JavaScript doubles are IEEE binary64 without fused multiply-add, as the
// C++ side is compiled), so both sides round to the same integers and the residual in the
// payload restores the server's position exactly.
// Shared by the decoding worker and the unit tests, so it imports nothing.

export const SKIN_MAGIC = 'TPSK';
export const SKIN_VERSION = 5; // the protocol version the basis is written for
export const SKIN_HEADER_BYTES = 24;
export const SKIN_INFLUENCES = 8;
export const SKIN_WEIGHT_ONE = 65535;

export class SkinError extends Error {
  constructor(message) {
    super(`skin basis: ${message}`);
    this.name = 'SkinError';
  }
}

// FNV-1a of bytes, never 0 (the skin version of a basis is the hash of everything after it).
function fnv1a(bytes) {
  let h = 2166136261;
  for (let i = 0; i < bytes.length; i++) h = Math.imul(h ^ bytes[i], 16777619) >>> 0;
  return h === 0 ? 1 : h;
}

// Parses and checks GET /skin bytes (an ArrayBuffer): {version, vertexCount, jointCount,
// origins: Float64Array(3J), offsets: Uint32Array(V + 1), joint: Uint16Array, weight:
// Uint16Array}; throws SkinError for anything a decoder could not trust.
export function parseSkinBasis(buffer) {
  if (!(buffer instanceof ArrayBuffer) || buffer.byteLength < SKIN_HEADER_BYTES) {
    throw new SkinError('shorter than its header');
  }
  const view = new DataView(buffer);
  const bytes = new Uint8Array(buffer);
  const magic = String.fromCharCode(...bytes.subarray(0, 4));
  if (magic !== SKIN_MAGIC) throw new SkinError(`bad magic "${magic}"`);
  if (view.getUint16(4, true) !== SKIN_VERSION) {
    throw new SkinError(`protocol version ${view.getUint16(4, true)}`);
  }
  if (view.getUint16(6, true) !== SKIN_INFLUENCES) throw new SkinError('unsupported influence count');
  const version = view.getUint32(8, true);
  const vertexCount = view.getUint32(12, true);
  const jointCount = view.getUint32(16, true);
  const vertexBytes = view.getUint32(20, true);
  if (buffer.byteLength !== SKIN_HEADER_BYTES + 24 * jointCount + vertexBytes) {
    throw new SkinError('length does not match its joint and vertex sections');
  }
  if (fnv1a(bytes.subarray(12)) !== version) throw new SkinError('version is not the hash of its contents');
  const origins = new Float64Array(3 * jointCount);
  let at = SKIN_HEADER_BYTES;
  for (let i = 0; i < origins.length; i++, at += 8) {
    origins[i] = view.getFloat64(at, true);
    if (!Number.isFinite(origins[i])) throw new SkinError('a joint origin is not finite');
  }
  const indexBytes = jointCount <= 256 ? 1 : 2;
  const offsets = new Uint32Array(vertexCount + 1);
  const joint = [];
  const weight = [];
  for (let v = 0; v < vertexCount; v++) {
    if (at >= buffer.byteLength) throw new SkinError('vertex section ends early');
    const n = bytes[at++];
    if (n > SKIN_INFLUENCES) throw new SkinError(`vertex ${v} has too many influences`);
    if (buffer.byteLength - at < n * indexBytes + (n > 0 ? 2 * (n - 1) : 0)) {
      throw new SkinError('vertex section ends early');
    }
    for (let i = 0; i < n; i++, at += indexBytes) {
      const j = indexBytes === 1 ? bytes[at] : view.getUint16(at, true);
      if (j >= jointCount) throw new SkinError(`vertex ${v} names no joint`);
      joint.push(j);
    }
    let sum = 0;
    for (let i = 0; i + 1 < n; i++, at += 2) {
      weight.push(view.getUint16(at, true));
      sum += weight[weight.length - 1];
    }
    if (n > 0) {
      if (sum > SKIN_WEIGHT_ONE) throw new SkinError(`vertex ${v} sums over 1`);
      weight.push(SKIN_WEIGHT_ONE - sum);
    }
    offsets[v + 1] = joint.length;
  }
  if (at !== buffer.byteLength) throw new SkinError('vertex section is longer than its vertices');
  return { version, vertexCount, jointCount, origins, offsets,
    joint: Uint16Array.from(joint), weight: Uint16Array.from(weight) };
}

// Per joint record: R (row-major, from the record's quaternion exactly as the README writes it),
// p' and c: Float64Array(15 J).
export function jointMotions(joints, skin) {
  const out = new Float64Array(15 * joints.length);
  joints.forEach(({ position, rotation: [x, y, z, w] }, j) => {
    out.set([
      1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - z * w), 2.0 * (x * z + y * w),
      2.0 * (x * y + z * w), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - x * w),
      2.0 * (x * z - y * w), 2.0 * (y * z + x * w), 1.0 - 2.0 * (x * x + y * y),
      position[0], position[1], position[2],
      skin.origins[3 * j], skin.origins[3 * j + 1], skin.origins[3 * j + 2],
    ], 15 * j);
  });
  return out;
}

// floor(x + 0.5), 0 when x is NaN or beyond +-2^30 (a corrupt frame's joints).
function roundSteps(x) {
  if (!(Math.abs(x) < 1073741824)) return 0;
  return Math.floor(x + 0.5);
}

// The frame's positions: point k of `residuals` (Int32Array(3V), frame order) is vertex order[k]
// whose displacement is its prediction (0 without a skin) plus the residual; position = rest +
// d * step, stored in `out` (Float32Array(3V), vertex order).
export function applySkinFrame(rest, order, residuals, step, skin, joints, out) {
  const motions = skin ? jointMotions(joints, skin) : null;
  for (let k = 0; k < order.length; k++) {
    const v = order[k];
    const x = rest[3 * v], y = rest[3 * v + 1], z = rest[3 * v + 2];
    const begin = skin ? skin.offsets[v] : 0;
    const end = skin ? skin.offsets[v + 1] : 0;
    for (let a = 0; a < 3; a++) {
      let d = residuals[3 * k + a];
      if (begin !== end) {
        let s = 0.0;
        for (let e = begin; e < end; e++) {
          const m = 15 * skin.joint[e];
          const dx = x - motions[m + 12], dy = y - motions[m + 13], dz = z - motions[m + 14];
          const moved = motions[m + 9 + a] +
            ((motions[m + 3 * a] * dx + motions[m + 3 * a + 1] * dy) + motions[m + 3 * a + 2] * dz);
          s = s + skin.weight[e] * moved;
        }
        d += roundSteps((s / SKIN_WEIGHT_ONE - rest[3 * v + a]) / step);
      }
      out[3 * v + a] = rest[3 * v + a] + d * step;
    }
  }
  return out;
}
