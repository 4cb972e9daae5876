// FrameHeader: the 44-byte little-endian header in front of every binary frame on the WebSocket,
// and the joint section after it. Layout (protocol/README.md section 6): magic "TPFR", u16
// version (5), u16 codec (4), u32 frame number, u32 last edit seq, u32 vertex count, u32 payload
// length, f64 grid step, u32 joint count, u32 joint bytes (60 per joint), u32 skin version (of
// GET /skin, 0: none); then one 60-byte record per joint in the skeleton's order (f64 position
// xyz, f64 rotation xyzw, u32 flags, bit 0 = fixed), then the Draco payload of the residuals of
// the skin's linear blend.
// Shared by the decoding worker and the unit tests, so it imports nothing.

export const FRAME_MAGIC = 'TPFR';
export const FRAME_HEADER_BYTES = 44;
export const FRAME_JOINT_BYTES = 60;
export const FRAME_VERSION = 5;
export const CODEC_DRACO_SKIN_PREDICTED = 4;

export class FrameError extends Error {
  constructor(message) {
    super(message);
    this.name = 'FrameError';
  }
}

// Parses and checks the header of `buffer` (an ArrayBuffer). Returns
// {version, codec, frame, editSeq, vertexCount, jointCount, payloadOffset, payloadLength, step,
// skinVersion};
// throws FrameError for anything a decoder could not trust.
export function parseFrameHeader(buffer) {
  if (!(buffer instanceof ArrayBuffer)) throw new FrameError('frame is not binary');
  if (buffer.byteLength < FRAME_HEADER_BYTES) {
    throw new FrameError(`frame of ${buffer.byteLength} bytes is shorter than its header`);
  }
  const view = new DataView(buffer);
  const magic = String.fromCharCode(
    view.getUint8(0), view.getUint8(1), view.getUint8(2), view.getUint8(3));
  if (magic !== FRAME_MAGIC) throw new FrameError(`bad frame magic "${magic}"`);
  const header = {
    version: view.getUint16(4, true),
    codec: view.getUint16(6, true),
    frame: view.getUint32(8, true),
    editSeq: view.getUint32(12, true),
    vertexCount: view.getUint32(16, true),
    jointCount: view.getUint32(32, true),
    payloadOffset: FRAME_HEADER_BYTES + view.getUint32(36, true),
    payloadLength: view.getUint32(20, true),
    step: view.getFloat64(24, true),
    skinVersion: view.getUint32(40, true),
  };
  const jointBytes = header.payloadOffset - FRAME_HEADER_BYTES;
  if (header.version !== FRAME_VERSION) {
    throw new FrameError(`unsupported frame version ${header.version}`);
  }
  if (header.codec !== CODEC_DRACO_SKIN_PREDICTED) {
    throw new FrameError(`unsupported codec ${header.codec}`);
  }
  if (!(Number.isFinite(header.step) && header.step > 0)) {
    throw new FrameError(`frame step ${header.step} is not positive`);
  }
  if (jointBytes !== FRAME_JOINT_BYTES * header.jointCount) {
    throw new FrameError(`${jointBytes} joint bytes for ${header.jointCount} joints`);
  }
  if (header.payloadOffset + header.payloadLength !== buffer.byteLength) {
    throw new FrameError(
      `joint section and payload lengths ${jointBytes} + ${header.payloadLength} do not match the ${buffer.byteLength - FRAME_HEADER_BYTES} bytes after the header`);
  }
  return header;
}

// The joint states of a frame whose header parseFrameHeader accepted: [{position: [x, y, z],
// rotation: [x, y, z, w], fixed}] in the skeleton's order; throws FrameError for a value that is
// not finite or a flag other than fixed.
export function parseFrameJoints(buffer, header) {
  const view = new DataView(buffer, FRAME_HEADER_BYTES, FRAME_JOINT_BYTES * header.jointCount);
  const joints = [];
  for (let j = 0; j < header.jointCount; j++) {
    const at = j * FRAME_JOINT_BYTES;
    const values = [];
    for (let i = 0; i < 7; i++) values.push(view.getFloat64(at + 8 * i, true));
    if (!values.every(Number.isFinite)) throw new FrameError(`frame joint ${j} is not finite`);
    const flags = view.getUint32(at + 56, true);
    if ((flags & ~1) !== 0) throw new FrameError(`frame joint ${j} has unknown flags ${flags}`);
    joints.push({ position: values.slice(0, 3), rotation: values.slice(3), fixed: flags === 1 });
  }
  return joints;
}
