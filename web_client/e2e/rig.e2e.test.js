// End-to-end: the rig (GET /sessions/{id}/rig, `tensepose rig`) as players see it. For the bar
// and creature samples, a skeleton with a cycle and an isolated joint, and the shared hand
// (skipped when ../shared/meshes is absent), against the real server:
// - the Khronos glTF-Validator (npm gltf-validator, validateBytes) reports no error and no
//   warning;
// - three.js's GLTFLoader, in the browser under test (Debian chromium or Firefox ESR), loads the
//   rig and its SkinnedMesh, skinned on the CPU (getVertexPosition = applyBoneTransform), puts
//   every vertex where the server's frame has it: within 1e-5 of the diagonal (float32 file
//   data; the OBJ export's 9 digits are far below) for vertices with at most 4 influences, and
//   within that plus the documented bound of the dropped influences for the others (d * s: d the
//   weight share cut, s the largest distance between two of the vertex's per-joint positions
//   p'_k + R_k (q - p_k), which the truncation can move it across at most);
// - the animation of a pose sequence from `tensepose rig` plays the poses of
//   `tensepose deform --blend linear` at its keyframe times;
// - round trip: the rig uploaded as a new session offers its skeleton (skin_skeleton); with it
//   the joints are the same to 1e-6 and the recomputed weights are the same.

import test from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { tmpdir } from 'node:os';
import { dirname, join } from 'node:path';
import {
  BROWSER, findServer, launchBrowser, objVertices, repoRoot, skipReason, startServer,
} from './harness.js';

const validator = createRequire(import.meta.url)('gltf-validator');
const skip = skipReason();
const meshes = join(repoRoot, '..', 'shared', 'meshes');
const hasHand = existsSync(join(meshes, 'hand_surface.obj')) && existsSync(join(meshes, 'hand.tgf'));
if (!hasHand) console.log(`# rig: the hand cases skip: no ${join(meshes, 'hand_surface.obj')}`);

const CYCLE = {
  joints: [['a', [1, 0, 0]], ['b', [2, 0.25, 0]], ['c', [3, 0, 0]], ['d', [2, -0.25, 0]],
    ['e', [5, 0, 0]], ['f', [4.2, 0, 0]]].map(([id, position]) => ({ id, position })),
  segments: [['a', 'b'], ['b', 'c'], ['c', 'd'], ['d', 'a'], ['c', 'e']],
};

function tgfSkeleton(path) {
  const [jointText, boneText] = readFileSync(path, 'utf8').split(/^#.*$/m);
  const joints = jointText.trim().split('\n').map((line) => {
    const [index, x, y, z] = line.trim().split(/\s+/).map(Number);
    return { id: `j${index}`, position: [x, y, z] };
  });
  const segments = boneText.trim().split('\n').map((line) => {
    const [a, b] = line.trim().split(/\s+/);
    return [`j${a}`, `j${b}`];
  });
  return { joints, segments };
}

// The first joint fixed at rest, the last moved by a tenth of the diagonal and turned 0.5 rad.
function bendPose(skeleton, diagonal) {
  const first = skeleton.joints[0];
  const last = skeleton.joints[skeleton.joints.length - 1];
  const [x, y, z] = last.position;
  return {
    replace: true,
    joints: [
      { id: first.id, fixed: true, position: first.position, rotation: [0, 0, 0, 1] },
      { id: last.id, fixed: true, position: [x, y + 0.1 * diagonal, z + 0.05 * diagonal],
        rotation: [0, 0, Math.sin(0.25), Math.cos(0.25)] },
    ],
  };
}

async function validate(bytes, what) {
  const report = await validator.validateBytes(new Uint8Array(bytes), { maxIssues: 20 });
  assert.equal(report.issues.numErrors, 0, `${what}: ${JSON.stringify(report.issues.messages)}`);
  assert.equal(report.issues.numWarnings, 0, `${what}: ${JSON.stringify(report.issues.messages)}`);
}

// In the page: GLTFLoader parses the rig; for each time (of the animation, when it has one) the
// SkinnedMesh's CPU-skinned positions, flattened.
async function skinInPage(page, bytes, times) {
  return page.evaluate(async ({ base64, times }) => {
    const THREE = await import('three');
    const { GLTFLoader } = await import('three/addons/loaders/GLTFLoader.js');
    const data = Uint8Array.from(atob(base64), (c) => c.charCodeAt(0)).buffer;
    const gltf = await new GLTFLoader().parseAsync(data, '');
    let mesh = null;
    gltf.scene.traverse((o) => { if (o.isSkinnedMesh) mesh = o; });
    const mixer = gltf.animations.length ? new THREE.AnimationMixer(gltf.scene) : null;
    if (mixer) {
      // Played once and held at its end, so the time of the last key shows the last key.
      const action = mixer.clipAction(gltf.animations[0]).setLoop(THREE.LoopOnce, 1);
      action.clampWhenFinished = true;
      action.play();
    }
    const count = mesh.geometry.attributes.position.count;
    const v = new THREE.Vector3();
    const out = [];
    for (const t of times) {
      if (mixer) mixer.setTime(t);
      gltf.scene.updateMatrixWorld(true);
      const positions = new Array(count * 3);
      for (let i = 0; i < count; ++i) {
        mesh.getVertexPosition(i, v);
        positions[3 * i] = v.x; positions[3 * i + 1] = v.y; positions[3 * i + 2] = v.z;
      }
      out.push(positions);
    }
    return { out, bones: mesh.skeleton.bones.length };
  }, { base64: Buffer.from(bytes).toString('base64'), times });
}

function diagonalOf(points) {
  const lo = [Infinity, Infinity, Infinity];
  const hi = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < points.length; i += 3) {
    for (let c = 0; c < 3; ++c) {
      lo[c] = Math.min(lo[c], points[i + c]);
      hi[c] = Math.max(hi[c], points[i + c]);
    }
  }
  return Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
}

function rotate([x, y, z, w], [px, py, pz]) {
  // v + 2w (u x v) + 2 u x (u x v), u = (x, y, z)
  const cx = y * pz - z * py, cy = z * px - x * pz, cz = x * py - y * px;
  return [px + 2 * (w * cx + y * cz - z * cy), py + 2 * (w * cy + z * cx - x * cz),
    pz + 2 * (w * cz + x * cy - y * cx)];
}

// Per vertex, the allowance beyond 1e-5 of the diagonal: 0 with at most 4 influences, else the
// cut weight share times the spread of the vertex's per-joint positions.
function truncationBounds(rest, weights, restOf, stateOf) {
  const bounds = new Float64Array(weights.offsets.length - 1);
  for (let v = 0; v + 1 < weights.offsets.length; ++v) {
    const begin = weights.offsets[v], end = weights.offsets[v + 1];
    if (end - begin <= 4) continue;
    const entries = [];
    for (let e = begin; e < end; ++e) entries.push([weights.weight[e], weights.joints[weights.joint[e]]]);
    entries.sort((a, b) => b[0] - a[0]);
    const total = entries.reduce((s, [w]) => s + w, 0);
    const cut = entries.slice(4).reduce((s, [w]) => s + w, 0) / total;
    const q = [rest[3 * v], rest[3 * v + 1], rest[3 * v + 2]];
    const moved = entries.map(([, id]) => {
      const p = restOf.get(id), s = stateOf.get(id);
      const r = rotate(s.rotation, [q[0] - p[0], q[1] - p[1], q[2] - p[2]]);
      return [s.position[0] + r[0], s.position[1] + r[1], s.position[2] + r[2]];
    });
    let spread = 0;
    for (const a of moved) for (const b of moved) spread = Math.max(spread, Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]));
    bounds[v] = cut * spread;
  }
  return bounds;
}

// Largest |three - server| / allowed, and the largest motion of a vertex (the pose did something).
function compare(three, server, diagonal, bounds) {
  assert.equal(three.length, server.length);
  let worst = 0, moved = 0, truncated = 0;
  for (let v = 0; v < server.length / 3; ++v) {
    const d = Math.hypot(three[3 * v] - server[3 * v], three[3 * v + 1] - server[3 * v + 1],
      three[3 * v + 2] - server[3 * v + 2]);
    const allowed = 1e-5 * diagonal + (bounds ? bounds[v] : 0);
    worst = Math.max(worst, d / allowed);
    if (bounds && bounds[v] > 0) ++truncated;
    moved = Math.max(moved, d);
  }
  return { worst, truncated };
}

// One browser, server and page shared by the named subtests below: the body is longer than 80
// lines on purpose; no subtest is.
test(`RigPlaysInThreeJsAsTheServerPosesIt (${BROWSER})`, { skip: skip ?? false, timeout: 300000 }, async (t) => {
  const server = await startServer({ logName: 'rig-server.log' });
  const browser = await launchBrowser();
  const page = await browser.newPage();
  const work = mkdtempSync(join(tmpdir(), 'tensepose-rig-'));
  const call = async (method, path, { token, json, body, type } = {}) => {
    const headers = {};
    if (token) headers.Authorization = `Bearer ${token}`;
    if (json !== undefined) headers['Content-Type'] = 'application/json';
    if (type) headers['Content-Type'] = type;
    const response = await fetch(`${server.base}/api/v1${path}`,
      { method, headers, body: json !== undefined ? JSON.stringify(json) : body });
    assert.ok(response.ok, `${method} ${path}: ${response.status} ${response.ok ? '' : await response.text()}`);
    return response;
  };
  const open = async (create, skeleton) => {
    const s = await (await call('POST', '/sessions', create)).json();
    const at = (path) => `/sessions/${s.id}${path}`;
    if (skeleton) {
      await call('PUT', at('/skeleton'), { token: s.token, json: skeleton });
      await call('POST', at('/weights'), { token: s.token, json: {} });
    }
    return { ...s, at, get: async (path) => call('GET', at(path), { token: s.token }) };
  };

  // Poses the session, fetches its rig, validates it and skins it in the page.
  const checkRig = async (session, what) => {
    const skeleton = await (await session.get('/skeleton')).json();
    const rest = objVertices(await (await session.get('/export?format=obj')).text());
    const diagonal = diagonalOf(rest);
    const posed = await (await call('PUT', session.at('/pose'),
      { token: session.token, json: bendPose(skeleton, diagonal) })).json();
    const expected = objVertices(await (await session.get('/export?format=obj')).text());
    const weights = await (await session.get('/weights')).json();
    const rig = Buffer.from(await (await session.get('/rig')).arrayBuffer());
    await validate(rig, what);
    const { out: [three], bones } = await skinInPage(page, rig, [0]);
    assert.equal(bones, skeleton.joints.length + 1, `${what}: a bone per joint and the root`);
    const restOf = new Map(skeleton.joints.map((j) => [j.id, j.position]));
    const stateOf = new Map(posed.joints.map((j) => [j.id, j]));
    const bounds = truncationBounds(rest, weights, restOf, stateOf);
    const { worst, truncated } = compare(three, expected, diagonal, bounds);
    const motion = compare(expected, rest, diagonal, null);
    t.diagnostic(`${what}: worst |three - server| / allowed = ${worst.toExponential(2)}, ` +
      `${truncated} vertices with more than 4 influences, motion ${motion.worst.toExponential(2)} x 1e-5 diag`);
    assert.ok(motion.worst > 100, `${what}: the pose moves the mesh (else the check proves nothing)`);
    assert.ok(worst <= 1, `${what}: three.js skinning is off the server frame by ${worst} x the allowance`);
    return { session, skeleton, weights, rig };
  };

  try {
    await page.goto(server.base, { timeout: 90000 });
    await t.test('bar sample', async () => {
      await checkRig(await open({ json: { sample: 'bar' } }), 'bar');
    });
    let creature;
    await t.test('creature sample', async () => {
      const sample = await checkRig(await open({ json: { sample: 'creature' } }), 'creature');
      // The same creature as a mesh file (float32 positions, as the rig stores them) with the
      // sample's skeleton by position: the session the round trip below starts from.
      await call('PUT', sample.session.at('/pose'), { token: sample.session.token, json: { replace: true, joints: [] } });
      const obj = Buffer.from(await (await sample.session.get('/export?format=obj')).arrayBuffer());
      const skeleton = {
        joints: sample.skeleton.joints.map(({ id, position }) => ({ id, position })),
        segments: sample.skeleton.segments,
      };
      creature = await checkRig(await open({ body: obj, type: 'model/obj' }, skeleton), 'creature from OBJ');
    });
    await t.test('a skeleton with a cycle and an isolated joint', async () => {
      await checkRig(await open({ json: { sample: 'bar' } }, CYCLE), 'cycle');
    });
    await t.test('hand (shared mesh, unreferenced vertices)', { skip: !hasHand && 'no hand mesh' }, async () => {
      const obj = readFileSync(join(meshes, 'hand_surface.obj'));
      await checkRig(await open({ body: obj, type: 'model/obj' }, tgfSkeleton(join(meshes, 'hand.tgf'))), 'hand');
    });

    await t.test('round trip: the rig as a new session has the same joints and weights', async () => {
      const again = await open({ body: creature.rig, type: 'model/gltf-binary' });
      assert.ok(again.skin_skeleton, 'a skinned GLB upload offers its skeleton');
      await call('PUT', again.at('/skeleton'), { token: again.token, json: again.skin_skeleton });
      await call('POST', again.at('/weights'), { token: again.token, json: {} });
      const skeleton = await (await again.get('/skeleton')).json();
      assert.deepEqual(skeleton.joints.map((j) => j.id), creature.skeleton.joints.map((j) => j.id));
      skeleton.joints.forEach((j, i) => {
        const p = creature.skeleton.joints[i].position;
        assert.ok(Math.hypot(j.position[0] - p[0], j.position[1] - p[1], j.position[2] - p[2]) <= 1e-6, j.id);
      });
      const weights = await (await again.get('/weights')).json();
      assert.deepEqual(weights.joints, creature.weights.joints);
      assert.deepEqual(weights.offsets, creature.weights.offsets);
      assert.deepEqual(weights.joint, creature.weights.joint);
      const worst = weights.weight.reduce((m, w, i) => Math.max(m, Math.abs(w - creature.weights.weight[i])), 0);
      assert.ok(worst <= 1e-12, `weights differ by ${worst}`);
    });

    await t.test('tensepose rig: a pose sequence plays the poses of tensepose deform --blend linear', { skip: !hasHand && 'no hand mesh' }, async () => {
      const bin = dirname(findServer());
      const cli = (...args) => execFileSync(join(bin, 'tensepose'), args, { encoding: 'utf8' });
      const mesh = join(meshes, 'hand_surface.obj');
      const tgf = join(meshes, 'hand.tgf');
      const skeleton = tgfSkeleton(tgf);
      const rest = objVertices(readFileSync(mesh, 'utf8'));
      const diagonal = diagonalOf(rest);
      const pose = bendPose(skeleton, diagonal);
      writeFileSync(join(work, 'pose.json'), JSON.stringify(pose));
      writeFileSync(join(work, 'poses.json'), JSON.stringify([{ joints: [] }, { time: 2.5, pose }]));
      cli('rig', mesh, '--skeleton', tgf, '--pose', join(work, 'poses.json'), '-o', join(work, 'rig.glb'));
      cli('deform', mesh, '--skeleton', tgf, '--pose', join(work, 'pose.json'), '--blend', 'linear', '-o', join(work, 'posed.obj'));
      cli('weights', mesh, '--skeleton', tgf, '-o', join(work, 'w.csv'));
      const influences = new Int32Array(rest.length / 3);
      for (const line of readFileSync(join(work, 'w.csv'), 'utf8').trim().split('\n').slice(1)) ++influences[Number(line.split(',')[0])];
      const rig = readFileSync(join(work, 'rig.glb'));
      await validate(rig, 'hand pose sequence');
      const { out: [atRest, atPose] } = await skinInPage(page, rig, [0, 2.5]);
      const posed = objVertices(readFileSync(join(work, 'posed.obj'), 'utf8'));
      // Only vertices the file reproduces exactly (<= 4 influences): the CLI does not report
      // the joint states the bound of the others needs (checked over HTTP above).
      const exact = Float64Array.from(influences, (n) => (n <= 4 ? 0 : Infinity));
      assert.ok(compare(atRest, rest, diagonal, exact).worst <= 1, 'the first keyframe is the rest pose');
      assert.ok(compare(atPose, posed, diagonal, exact).worst <= 1, 'the keyframe at 2.5 s is the pose');
    });
  } finally {
    await browser.close();
    await server.stop();
    rmSync(work, { recursive: true, force: true });
  }
});
