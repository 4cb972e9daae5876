// FrameHeader: the 32-byte little-endian header in front of every binary frame on the WebSocket.
// Layout (protocol/README.md section 6): magic "TPFR", u16 version (2), u16 codec (2), u32 frame
// number, u32 last edit seq, u32 vertex count, u32 payload length, f64 grid step; the Draco
// payload of displacements follows.
// Shared by the decoding worker and the unit tests, so it imports nothing.

export const FRAME_MAGIC = 'TPFR';
export const FRAME_HEADER_BYTES = 32;
export const FRAME_VERSION = 2;
export const CODEC_DRACO_DISPLACEMENTS = 2;

export class FrameError extends Error {
  constructor(message) {
    super(message);
    this.name = 'FrameError';
  }
}

// Parses and checks the header of `buffer` (an ArrayBuffer). Returns
// {version, codec, frame, editSeq, vertexCount, payloadOffset, payloadLength, step}; throws FrameError
// for anything a decoder could not trust.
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
    payloadOffset: FRAME_HEADER_BYTES,
    payloadLength: view.getUint32(20, true),
    step: view.getFloat64(24, true),
  };
  if (header.version !== FRAME_VERSION) {
    throw new FrameError(`unsupported frame version ${header.version}`);
  }
  if (header.codec !== CODEC_DRACO_DISPLACEMENTS) {
    throw new FrameError(`unsupported codec ${header.codec}`);
  }
  if (!(Number.isFinite(header.step) && header.step > 0)) {
    throw new FrameError(`frame step ${header.step} is not positive`);
  }
  if (FRAME_HEADER_BYTES + header.payloadLength !== buffer.byteLength) {
    throw new FrameError(
      `payload length ${header.payloadLength} does not match the ${buffer.byteLength - FRAME_HEADER_BYTES} bytes after the header`);
  }
  return header;
}
