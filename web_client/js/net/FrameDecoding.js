// FrameDecoding: the frame worker's logic, apart from the Worker global so node can test it.
// The worker owns the Draco decoder, the rest mesh (positions, triangles and frame order: a
// frame is each vertex's displacement from rest in grid steps, listed in frame order, as the
// residual of the linear blend the skin basis predicts, SkinBasis.js; protocol/README.md section
// 6) and the skin basis of GET /skin; the main thread sends it binary frames (transferred, not
// copied) and gets back positions, vertex normals and bounds in buffers it hands back for reuse,
// so steady streaming allocates nothing per frame and the main thread only copies arrays into
// the existing geometry. A frame naming a skin version the worker does not hold is handed back
// undecoded (needSkin): the main thread fetches GET /skin, sends it, and sends the frame again.
//
// Messages in:  {type:'init', decoderPath}          load draco_wasm_wrapper.js + draco_decoder.wasm
//               {type:'mesh', id, buffer}           the rest mesh (Draco triangle mesh)
//               {type:'skin', buffer}               GET /skin of the session (after its mesh)
//               {type:'frame', buffer}              a binary WebSocket frame (header + Draco)
//               {type:'recycle', positions, normals} arrays the main thread is done with
// Messages out: {type:'ready'} | {type:'failed', message}
//               {type:'mesh', id, positions, normals, indices, bounds} | {type:'meshError', id, message}
//               {type:'frame', frame, editSeq, vertexCount, joints, positions, normals, bounds,
//                decodeMs}  joints: the frame's joint states in the skeleton's order
//               {type:'skin', version} | {type:'skinError', message}
//               {type:'needSkin', version, buffer}   the frame, undecoded, and the skin it names
//               {type:'frameError', message}

import { parseFrameHeader, parseFrameJoints } from './FrameHeader.js';
import { DracoGeometryDecoder } from './DracoGeometry.js';
import { applySkinFrame, parseSkinBasis } from './SkinBasis.js';
import { computeVertexNormals, computeBounds } from './VertexNormals.js';

// Evaluates three's Emscripten wrapper source and instantiates it on the given wasm bytes.
// `process` and `require` are shadowed so the wrapper takes its web path under node too (the unit
// tests) instead of reaching for node's fs; it needs no file access once it has the wasm bytes.
export async function instantiateDraco(wrapperSource, wasmBinary) {
  const factory = new Function('process', 'require',
    `${wrapperSource}\n;return DracoDecoderModule;`)(undefined, undefined);
  return factory({ wasmBinary });
}

// Fetches the decoder files from `decoderPath` (a URL ending in '/').
export async function fetchDraco(decoderPath) {
  const [source, wasm] = await Promise.all([
    fetch(`${decoderPath}draco_wasm_wrapper.js`).then(checked).then((r) => r.text()),
    fetch(`${decoderPath}draco_decoder.wasm`).then(checked).then((r) => r.arrayBuffer()),
  ]);
  return instantiateDraco(source, wasm);
}

function checked(response) {
  if (!response.ok) throw new Error(`${response.url}: HTTP ${response.status}`);
  return response;
}

const SPARE_SETS = 2;

export class FrameDecodingCore {
  #post;
  #load;
  #decoder = null;
  #indices = null;
  #rest = null;
  #order = null;
  #steps = null;
  #skin = null; // parseSkinBasis of GET /skin, for the rest mesh held
  #vertexCount = 0;
  #spare = [];

  // post(message, transferList) sends to the main thread; load(decoderPath) resolves to an
  // initialised Draco decoder module.
  constructor(post, load) {
    this.#post = post;
    this.#load = load;
  }

  async handle(message) {
    switch (message.type) {
      case 'init':
        try {
          this.#decoder = new DracoGeometryDecoder(await this.#load(message.decoderPath));
          this.#post({ type: 'ready' }, []);
        } catch (error) {
          this.#post({ type: 'failed', message: String(error.message ?? error) }, []);
        }
        break;
      case 'mesh':
        this.#decodeMesh(message.id, message.buffer);
        break;
      case 'skin':
        this.#takeSkin(message.buffer);
        break;
      case 'frame':
        this.#decodeFrame(message.buffer);
        break;
      case 'recycle':
        if (this.#spare.length < SPARE_SETS) {
          this.#spare.push({ positions: message.positions, normals: message.normals });
        }
        break;
      default:
        this.#post({ type: 'frameError', message: `unknown worker message "${message.type}"` }, []);
    }
  }

  #decodeMesh(id, buffer) {
    try {
      if (!this.#decoder) throw new Error('mesh before the decoder was ready');
      const { positions, indices, frameOrder } = this.#decoder.decodeMesh(new Uint8Array(buffer));
      if (!frameOrder) throw new Error('the mesh has no frame order (a protocol 1 server?)');
      const normals = computeVertexNormals(positions, indices, new Float32Array(positions.length));
      this.#indices = indices.slice();
      this.#rest = positions.slice();
      this.#order = frameOrder;
      this.#steps = null;
      this.#skin = null;
      this.#vertexCount = positions.length / 3;
      this.#spare = [];
      this.#post({ type: 'mesh', id, positions, normals, indices, bounds: computeBounds(positions) },
        [positions.buffer, normals.buffer, indices.buffer]);
    } catch (error) {
      this.#post({ type: 'meshError', id, message: String(error.message ?? error) }, []);
    }
  }

  #takeSkin(buffer) {
    try {
      const skin = parseSkinBasis(buffer);
      if (skin.vertexCount !== this.#vertexCount) {
        throw new Error(`skin of ${skin.vertexCount} vertices for a mesh of ${this.#vertexCount}`);
      }
      this.#skin = skin;
      this.#post({ type: 'skin', version: skin.version }, []);
    } catch (error) {
      this.#post({ type: 'skinError', message: String(error.message ?? error) }, []);
    }
  }

  #decodeFrame(buffer) {
    const started = performance.now();
    try {
      if (!this.#decoder) throw new Error('frame before the decoder was ready');
      if (!this.#indices) throw new Error('frame before the rest mesh');
      const header = parseFrameHeader(buffer);
      if (header.vertexCount !== this.#vertexCount) {
        throw new Error(`frame of ${header.vertexCount} vertices for a mesh of ${this.#vertexCount}`);
      }
      const joints = parseFrameJoints(buffer, header);
      const skin = header.skinVersion === 0 ? null : this.#skin;
      if (header.skinVersion !== 0 && skin?.version !== header.skinVersion) {
        this.#post({ type: 'needSkin', version: header.skinVersion, buffer }, [buffer]);
        return;
      }
      if (skin && skin.jointCount !== header.jointCount) {
        throw new Error(`frame of ${header.jointCount} joints for a skin of ${skin.jointCount}`);
      }
      const payload = new Uint8Array(buffer, header.payloadOffset, header.payloadLength);
      const length = header.vertexCount * 3;
      const index = this.#spare.findIndex((set) => set.positions.length === length);
      const reuse = index >= 0 ? this.#spare.splice(index, 1)[0] : null;
      this.#steps = this.#decoder.decodeDisplacements(payload, header.vertexCount, this.#steps);
      const positions = applySkinFrame(this.#rest, this.#order, this.#steps, header.step, skin,
        joints, reuse?.positions ?? new Float32Array(length));
      const normals = computeVertexNormals(positions, this.#indices,
        reuse?.normals ?? new Float32Array(length));
      this.#post({
        type: 'frame', frame: header.frame, editSeq: header.editSeq,
        vertexCount: header.vertexCount, joints, positions, normals,
        bounds: computeBounds(positions),
        decodeMs: performance.now() - started,
      }, [positions.buffer, normals.buffer]);
    } catch (error) {
      this.#post({ type: 'frameError', message: String(error.message ?? error) }, []);
    }
  }
}
