// Protocol: the client's half of the wire contract of protocol/README.md (PROTOCOL_VERSION
// below), as plain functions from local values to request documents and from server JSON to
// checked values. Nothing here touches the network or three.js, so node tests the whole module.
// A bad server message is refused with the JSON pointer of the bad field, like the server does
// for ours.

import { ProtocolError } from './ApiErrors.js';

export {
  ApiError, ProtocolError, describeError, errorFromResponse, isRetryable, retryAfterMs,
} from './ApiErrors.js';

export const PROTOCOL_VERSION = 5;
export const API_BASE = '/api/v1';

// Mesh formats the server accepts on upload, by file extension (sent as ?format=). glTF text
// (.gltf) only when self-contained: a file whose buffers are separate files is refused (415,
// unsupported_format), since an upload carries one file.
export const UPLOAD_FORMATS = ['obj', 'off', 'ply', 'stl', 'drc', 'glb', 'gltf'];
// The same formats as a person reads them, for hints and messages.
export const UPLOAD_FORMAT_NAMES = UPLOAD_FORMATS.map((f) => (f === 'gltf' ? 'glTF' : f.toUpperCase()));
export const EXPORT_FORMATS = ['obj', 'glb', 'drc'];

// The stream URL for a stream ticket: `stream` (from GET /sessions/{id} or POST /sessions)
// with its query replaced by ?ticket=, so the bearer token is never in a URL.
export function ticketStreamUrl(stream, ticket) {
  const base = stream.split('?')[0];
  return `${base}?ticket=${encodeURIComponent(ticket)}`;
}

export function formatFromFileName(name) {
  const match = /\.([a-z0-9]+)$/i.exec(name ?? '');
  const ext = match ? match[1].toLowerCase() : '';
  return UPLOAD_FORMATS.includes(ext) ? ext : null;
}

// ---- checked readers -------------------------------------------------------------------------

function fail(message, path) {
  throw new ProtocolError(message, path);
}

function object(value, path) {
  if (!value || typeof value !== 'object' || Array.isArray(value)) fail('expected an object', path);
  return value;
}

function number(value, path) {
  if (typeof value !== 'number' || !Number.isFinite(value)) fail('expected a finite number', path);
  return value;
}

function integer(value, path) {
  if (!Number.isInteger(value) || value < 0) fail('expected a non-negative integer', path);
  return value;
}

function string(value, path) {
  if (typeof value !== 'string') fail('expected a string', path);
  return value;
}

function boolean(value, path) {
  if (typeof value !== 'boolean') fail('expected a boolean', path);
  return value;
}

function array(value, path) {
  if (!Array.isArray(value)) fail('expected an array', path);
  return value;
}

function vector(value, length, path) {
  array(value, path);
  if (value.length !== length) fail(`expected ${length} numbers`, path);
  return value.map((x, i) => number(x, `${path}/${i}`));
}

function bbox(value, path) {
  object(value, path);
  return { min: vector(value.min, 3, `${path}/min`), max: vector(value.max, 3, `${path}/max`) };
}

function quantization(value, path) {
  object(value, path);
  return {
    bits: integer(value.bits, `${path}/bits`),
    origin: vector(value.origin, 3, `${path}/origin`),
    range: number(value.range, `${path}/range`),
    step: number(value.step, `${path}/step`),
    maxError: number(value.max_error, `${path}/max_error`),
  };
}

// ---- sessions --------------------------------------------------------------------------------

// The answer of POST /sessions.
export function parseSessionCreated(body) {
  object(body, '');
  return {
    id: string(body.id, '/id'),
    token: string(body.token, '/token'),
    vertices: integer(body.vertices, '/vertices'),
    faces: integer(body.faces, '/faces'),
    bbox: bbox(body.bbox, '/bbox'),
    stream: string(body.stream, '/stream'),
    hasSkeleton: body.skeleton === undefined ? false : boolean(body.skeleton, '/skeleton'),
    hasWeights: body.weights === undefined ? false : boolean(body.weights, '/weights'),
  };
}

// GET /sessions/{id}: the parts the page uses.
export function parseSessionInfo(body) {
  object(body, '');
  return {
    id: string(body.id, '/id'),
    vertices: integer(body.vertices, '/vertices'),
    faces: integer(body.faces, '/faces'),
    bbox: bbox(body.bbox, '/bbox'),
    quantization: quantization(body.quantization, '/quantization'),
    hasSkeleton: boolean(body.skeleton, '/skeleton'),
    hasWeights: boolean(body.weights, '/weights'),
    branches: parseBranchChains(body.branches, '/branches'),
    stream: string(body.stream, '/stream'),
  };
}

// The skeleton's branches as the server derives them (GET /sessions/{id}, PUT /skeleton): each
// an array of joint ids in chain order, a cycle repeating its first joint at the end.
export function parseBranchChains(value, path) {
  return array(value, path).map((chain, i) => {
    const at = `${path}/${i}`;
    array(chain, at);
    if (chain.length < 2) fail('expected two joint ids at least', at);
    return chain.map((id, k) => string(id, `${at}/${k}`));
  });
}

// POST /sessions/{id}/stream-ticket: the single-use ticket (the stream URL is made from the
// session's `stream`, ticketStreamUrl).
export function parseStreamTicket(body) {
  object(body, '');
  return { ticket: string(body.ticket, '/ticket') };
}

export function parseSamples(body) {
  object(body, '');
  return array(body.samples, '/samples').map((sample, i) => {
    const path = `/samples/${i}`;
    object(sample, path);
    return {
      name: string(sample.name, `${path}/name`),
      description: typeof sample.description === 'string' ? sample.description : '',
      vertices: sample.vertices === undefined ? null : integer(sample.vertices, `${path}/vertices`),
    };
  });
}

// ---- skeleton --------------------------------------------------------------------------------

// Local skeleton: {joints: [{id, position, alpha, beta, seedFaces}], segments: [[a, b]],
// stiffness, gamma}; a joint not placed yet has `ray: {origin, direction}` instead of a
// position, and the server places it. Wire: the skeleton document of protocol section 3.1.
export function skeletonDocument(skeleton) {
  const regions = paintedRegionsDocument(skeleton);
  return {
    joints: skeleton.joints.map((joint) => {
      const wire = { id: joint.id };
      if (joint.ray) {
        wire.ray = { origin: [...joint.ray.origin], direction: [...joint.ray.direction] };
      } else {
        wire.position = [...joint.position];
        if (joint.seedFaces) wire.seed_faces = [...joint.seedFaces];
      }
      wire.alpha = joint.alpha;
      wire.beta = joint.beta;
      return wire;
    }),
    segments: skeleton.segments.map(([a, b]) => [a, b]),
    stiffness: skeleton.stiffness,
    gamma: skeleton.gamma,
    ...(regions.length > 0 ? { regions } : {}),
  };
}

// The painted regions (section 3.1 `regions`) of the joints the skeleton still has: a paint of
// a deleted joint goes with it.
export function paintedRegionsDocument(skeleton) {
  const ids = new Set(skeleton.joints.map((joint) => joint.id));
  return (skeleton.regions ?? []).filter((region) => ids.has(region.joint))
    .map(({ joint, vertices }) => ({ joint, vertices: [...vertices] }));
}

// The painted regions after painting `vertices` into `joint` (null: erased back to automatic).
export function paintedRegionsAfter(regions, joint, vertices) {
  const moved = new Set(vertices);
  const out = [];
  for (const region of regions) {
    const kept = region.vertices.filter((v) => !moved.has(v));
    if (region.joint === joint) kept.push(...moved);
    if (kept.length > 0) out.push({ joint: region.joint, vertices: kept.sort((a, b) => a - b) });
  }
  if (joint !== null && !regions.some((region) => region.joint === joint) && moved.size > 0) {
    out.push({ joint, vertices: [...moved].sort((a, b) => a - b) });
  }
  return out;
}

// The bound skeleton document the server returns (GET /skeleton, PUT /skeleton's `skeleton`,
// the `skeleton` stream message).
export function parseSkeleton(doc, path = '') {
  object(doc, path);
  const joints = array(doc.joints, `${path}/joints`).map((joint, i) => {
    const at = `${path}/joints/${i}`;
    object(joint, at);
    return {
      id: string(joint.id, `${at}/id`),
      position: vector(joint.position, 3, `${at}/position`),
      alpha: joint.alpha === undefined ? 1 : number(joint.alpha, `${at}/alpha`),
      beta: joint.beta === undefined ? 1 : number(joint.beta, `${at}/beta`),
      seedFaces: joint.seed_faces === undefined ? null
        : vector(joint.seed_faces, 2, `${at}/seed_faces`),
    };
  });
  const ids = new Set(joints.map((joint) => joint.id));
  const segments = array(doc.segments, `${path}/segments`).map((segment, i) => {
    const at = `${path}/segments/${i}`;
    array(segment, at);
    if (segment.length !== 2) fail('expected two joint ids', at);
    segment.forEach((id, k) => {
      string(id, `${at}/${k}`);
      if (!ids.has(id)) fail(`no joint "${id}"`, `${at}/${k}`);
    });
    return [segment[0], segment[1]];
  });
  const regions = doc.regions === undefined ? [] : array(doc.regions, `${path}/regions`)
    .map((region, i) => {
      const at = `${path}/regions/${i}`;
      object(region, at);
      const joint = string(region.joint, `${at}/joint`);
      if (!ids.has(joint)) fail(`no joint "${joint}"`, `${at}/joint`);
      return { joint, vertices: array(region.vertices, `${at}/vertices`)
        .map((v, k) => integer(v, `${at}/vertices/${k}`)) };
    });
  return {
    joints,
    segments,
    stiffness: doc.stiffness === undefined ? 1 : number(doc.stiffness, `${path}/stiffness`),
    gamma: doc.gamma === undefined ? 1.5 : number(doc.gamma, `${path}/gamma`),
    regions,
  };
}

export function parsePick(body) {
  object(body, '');
  return {
    position: vector(body.position, 3, '/position'),
    seedFaces: vector(body.seed_faces, 2, '/seed_faces'),
  };
}

// ---- pose ------------------------------------------------------------------------------------

// entries: [{id, fixed, position?, rotation?}] -> pose document (section 3.2), a partial update
// unless `replace`.
export function poseDocument(entries, replace = false) {
  const doc = {
    joints: entries.map(({ id, fixed, position, rotation }) => {
      const wire = { id, fixed };
      if (fixed && position) wire.position = [...position];
      if (fixed && rotation) wire.rotation = [...rotation];
      return wire;
    }),
  };
  if (replace) doc.replace = true;
  return doc;
}

// A joint state (section 3.3).
function jointState(value, path) {
  object(value, path);
  return {
    id: string(value.id, `${path}/id`),
    position: vector(value.position, 3, `${path}/position`),
    rotation: vector(value.rotation, 4, `${path}/rotation`),
    fixed: boolean(value.fixed, `${path}/fixed`),
  };
}

export function parseJointStates(value, path) {
  return array(value, path).map((joint, i) => jointState(joint, `${path}/${i}`));
}

// ---- weights ---------------------------------------------------------------------------------

// GET /weights without parameters: {joints, region} (the CSR rows are not needed for colours).
export function parseRegions(body, vertexCount) {
  object(body, '');
  const joints = array(body.joints, '/joints').map((id, i) => string(id, `/joints/${i}`));
  const region = array(body.region, '/region');
  if (region.length !== vertexCount) fail(`expected ${vertexCount} regions`, '/region');
  const regions = new Int32Array(vertexCount);
  for (let v = 0; v < vertexCount; v++) {
    const r = region[v];
    if (!Number.isInteger(r) || r < -1 || r >= joints.length) fail('bad region index', `/region/${v}`);
    regions[v] = r;
  }
  return { joints, regions };
}

// GET /weights?joint=ID: the dense weights of one joint.
export function parseJointWeights(body, vertexCount) {
  object(body, '');
  const weights = array(body.weights, '/weights');
  if (weights.length !== vertexCount) fail(`expected ${vertexCount} weights`, '/weights');
  const out = new Float32Array(vertexCount);
  for (let v = 0; v < vertexCount; v++) out[v] = number(weights[v], `/weights/${v}`);
  return { joint: string(body.joint, '/joint'), weights: out };
}

// ---- session document ------------------------------------------------------------------------

// Checks a session file (section 3.4) before it is sent, and returns its Draco mesh bytes, which
// create the session the document is then PUT into.
export function sessionDocumentMesh(doc) {
  object(doc, '');
  if (doc.format !== 'tensepose-session') fail('not a Tensepose session file', '/format');
  if (doc.version !== 1) fail(`session file version ${doc.version} is not supported`, '/version');
  object(doc.mesh, '/mesh');
  if (doc.mesh.encoding !== 'draco') fail('expected a Draco mesh', '/mesh/encoding');
  const data = string(doc.mesh.data, '/mesh/data');
  let binary;
  try {
    binary = atob(data);
  } catch {
    fail('mesh data is not base64', '/mesh/data');
  }
  const bytes = new Uint8Array(binary.length);
  for (let i = 0; i < binary.length; i++) bytes[i] = binary.charCodeAt(i);
  return bytes;
}

// ---- WebSocket -------------------------------------------------------------------------------

export function helloMessage() {
  return JSON.stringify({ type: 'hello', protocol: PROTOCOL_VERSION });
}

export function poseMessage(seq, pose) {
  return JSON.stringify({ type: 'pose', seq, pose });
}

function errorBody(value, path) {
  object(value, path);
  return {
    code: string(value.code, `${path}/code`),
    message: string(value.message, `${path}/message`),
    path: value.path === undefined ? '' : string(value.path, `${path}/path`),
  };
}

const STAT_FIELDS = ['frames', 'sent', 'dropped', 'edits', 'coalesced', 'solve_ms', 'blend_ms',
  'encode_ms', 'edit_to_frame_ms'];

// A text message from the server -> a checked value with a `type`. Unknown types are returned as
// {type: 'unknown', name} so a newer server does not break an older page.
export function parseServerMessage(text) {
  let message;
  try {
    message = JSON.parse(text);
  } catch {
    fail('server message is not JSON', '');
  }
  object(message, '');
  switch (message.type) {
    case 'welcome':
      if (message.protocol !== PROTOCOL_VERSION) {
        fail(`server speaks protocol ${message.protocol}`, '/protocol');
      }
      return {
        type: 'welcome',
        session: string(message.session, '/session'),
        vertices: integer(message.vertices, '/vertices'),
        frame: integer(message.frame, '/frame'),
        editSeq: integer(message.edit_seq, '/edit_seq'),
        hasSkeleton: boolean(message.skeleton, '/skeleton'),
        hasWeights: boolean(message.weights, '/weights'),
        quantization: quantization(message.quantization, '/quantization'),
      };
    case 'skeleton':
      return { type: 'skeleton', skeleton: parseSkeleton(message.skeleton, '/skeleton') };
    case 'progress': {
      const fraction = number(message.fraction, '/fraction');
      return { type: 'progress', task: string(message.task, '/task'),
        fraction: Math.min(1, Math.max(0, fraction)) };
    }
    case 'error':
      return {
        type: 'error',
        seq: message.seq === undefined ? null : integer(message.seq, '/seq'),
        error: errorBody(message.error, '/error'),
      };
    case 'stats': {
      const stats = { type: 'stats' };
      for (const field of STAT_FIELDS) {
        const key = field.replace(/_([a-z])/g, (_, c) => c.toUpperCase());
        stats[key] = message[field] === undefined ? 0 : number(message[field], `/${field}`);
      }
      return stats;
    }
    default:
      return { type: 'unknown', name: String(message.type) };
  }
}
