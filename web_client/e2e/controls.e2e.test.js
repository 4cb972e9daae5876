// End-to-end: clicks, keys, numbers and words land where the user means them (issue 15, items
// 2, 6, 7 and 8). In the Skeleton step a click on the model next to the selected joint places a
// joint even where the gizmo's wide invisible picker lies, while a press on a drawn arrow still
// moves the joint; Shift+click links to a joint close to the selected one, every time.
// Shortcuts work after clicking a radio button or with the export list focused, not in a text
// field. The status bar keeps the last frames' server times while idle and starts afresh with
// each model. The hint matches the colour view; the file chooser offers what the server takes:
// a self-contained glTF (made here from the bar's GLB export) opens and its mesh is drawn, and
// one whose buffer is the file x.bin shows the server's 415 error and changes nothing.

import test from 'node:test';
import assert from 'node:assert/strict';
import { writeFileSync } from 'node:fs';
import { basename } from 'node:path';
import { BROWSER, artifactPath, skipReason, startServer } from './harness.js';
import { WAIT, openPage } from './page.js';

// The self-contained glTF text of a GLB: its JSON chunk with the BIN chunk as buffer 0's base64
// data: URI (glTF 2.0 section 4.4: a GLB's buffer 0 without uri is the BIN chunk).
function gltfOfGlb(bytes) {
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  assert.equal(view.getUint32(0, true), 0x46546c67, 'GLB magic');
  const jsonLength = view.getUint32(12, true);
  const doc = JSON.parse(new TextDecoder().decode(bytes.subarray(20, 20 + jsonLength)));
  const binStart = 20 + jsonLength;
  const binLength = view.getUint32(binStart, true);
  const bin = bytes.subarray(binStart + 8, binStart + 8 + binLength);
  doc.buffers[0].uri = `data:application/octet-stream;base64,${Buffer.from(bin).toString('base64')}`;
  return doc;
}

const skip = skipReason();
if (skip) console.log(`# e2e skipped: ${skip}`);

// A stats message every 200 ms, so "idle for a few stats messages" takes under a second.
const STATS_INTERVAL_MS = 200;

test(`ClicksKeysStatusAndHintsLand (${BROWSER})`, { skip: skip ?? false, timeout: 180000 }, async (t) => {
  const server = await startServer({ logName: 'controls-server.log',
    args: ['--stats-interval', String(STATS_INTERVAL_MS)] });
  const kit = await openPage(server);
  const { page, app, waitFor } = kit;
  const joints = () => app(() => window.tensepose.state.skeleton.joints);
  const segments = () => app(() => window.tensepose.state.skeleton.segments);
  // Screen point of the bar's axis at fraction f of its length.
  const barPoint = async (f) => {
    const { min, max } = await app(() => window.tensepose.state.session.bbox);
    return kit.screenOf([min[0] + f * (max[0] - min[0]), (min[1] + max[1]) / 2, (min[2] + max[2]) / 2]);
  };
  const placeJoint = async ({ x, y }) => {
    const before = (await joints()).length;
    await page.mouse.click(x, y);
    await waitFor((n) => window.tensepose.state.skeleton.joints.length === n, before + 1);
    return app(() => window.tensepose.state.selection.id);
  };
  // What the gizmo sees at a client point: whether three's invisible picker is there (what
  // grabbed clicks before), whether a drawn handle is near, whether the model is under it.
  const gizmoAt = (point) => app(async ({ x, y }) => {
    const { viewport, meshView } = window.tensepose;
    const gizmo = viewport.gizmo;
    const raycaster = viewport.raycasterAt(x, y);
    const picker = raycaster.intersectObject(gizmo._gizmo.picker[gizmo.mode], true)
      .some((hit) => hit.object.visible);
    const mesh = raycaster.intersectObject(meshView.mesh, false).length > 0;
    const rect = viewport.canvas.getBoundingClientRect();
    const ndc = { x: ((x - rect.left) / rect.width) * 2 - 1, y: -((y - rect.top) / rect.height) * 2 + 1 };
    const drawn = await import('/js/scene/GizmoHandles.js').then((m) => m.handlesNear(gizmo, ndc), () => []);
    return { picker, drawn, mesh };
  }, point);

  // Client points of the move gizmo's drawn x arrow heads, as the last frame drew them.
  const drawnArrowHeads = () => app(() => {
    const { viewport } = window.tensepose;
    return viewport.gizmo._gizmo.gizmo.translate.children.filter((child) => child.name === 'X'
      && child.visible).map((child) => {
      child.geometry.computeBoundingSphere();
      return { r: child.geometry.boundingSphere.radius,
        centre: child.geometry.boundingSphere.center.clone().applyMatrix4(child.matrixWorld) };
    }).filter(({ r }) => r < 0.1).map(({ centre }) => {
      const v = centre.clone().project(viewport.camera);
      const rect = viewport.canvas.getBoundingClientRect();
      return { x: rect.left + (v.x + 1) / 2 * rect.width, y: rect.top + (1 - v.y) / 2 * rect.height };
    });
  });

  try {
    await t.test('setup: the bar sample, skeleton cleared', async () => {
      await page.goto(server.base);
      await page.waitForSelector('[data-sample=bar]', WAIT);
      await kit.openSample('bar');
      await page.click('text=Clear skeleton');
      await waitFor(() => window.tensepose.state.skeleton.joints.length === 0);
    });

    let first;
    await t.test('a click on the model beside the selected joint places a joint (not the gizmo)', async () => {
      first = await placeJoint(await barPoint(0.3));
      await kit.rendered(); // the gizmo is drawn on the new joint
      const at = await kit.jointScreen(first);
      // A point on the model inside the gizmo's picker but off its drawn handles (a limb's
      // next joint, in the words).
      let target = null;
      for (const dx of [50, 60, 70, 40, 80]) {
        for (const dy of [14, -14, 20, -20, 26, -26]) {
          const point = { x: at.x + dx, y: at.y + dy };
          const seen = await gizmoAt(point);
          if (seen.picker && seen.mesh && seen.drawn.length === 0) {
            target = point;
            break;
          }
        }
        if (target) break;
      }
      assert.ok(target, 'a point of the model under the gizmo picker, off its drawn handles');
      const placed = await placeJoint(target);
      assert.notEqual(placed, first);
      assert.deepEqual(await segments(), [[first, placed]], 'linked to the selected joint');
      await kit.shot('controls-01-joint-beside-gizmo');
    });

    await t.test('a click before the next frame is drawn meets the gizmo where it is now', async () => {
      // Firefox under software rendering draws the frame after a selection change later than
      // chromium: a click in between met three's gizmo pickers where the last frame had put
      // them, at the joint selected before, and was taken as a press on the gizmo. Frames are
      // held back here, so every click of this step comes before the next frame.
      await kit.rendered();
      const head = (await drawnArrowHeads()).reduce((a, b) => (b.x > a.x ? b : a));
      assert.ok((await gizmoAt(head)).mesh, 'the drawn +x arrow head lies over the model');
      await app(() => {
        const { renderer } = window.tensepose.viewport;
        renderer.heldRender = renderer.render;
        renderer.render = () => {};
      });
      try {
        await page.keyboard.press('Escape'); // a new chain: the next joint links to nothing
        const far = await placeJoint(await barPoint(0.85)); // the gizmo moves to it, not drawn
        const placed = await placeJoint(head); // where the old frame drew the gizmo's arrow
        assert.ok((await segments()).some(([a, b]) => a === far && b === placed),
          'a joint, linked to the selected one');
      } finally {
        await app(() => {
          const { renderer } = window.tensepose.viewport;
          renderer.render = renderer.heldRender;
          window.tensepose.viewport.requestRender();
        });
      }
    });

    await t.test('the issue\'s case: a knee selected, a click on the leg below it adds a joint', async () => {
      await kit.openSample('creature', { discard: true });
      const knee = 'front_right_knee'; // the leg nearest the viewer
      const [pk, pf] = await app(() => ['front_right_knee', 'front_right_foot']
        .map((id) => window.tensepose.state.joint(id).position));
      // The legs below the front knees are bare, as when the skeleton is being built: the front
      // feet go (the far leg's foot is drawn through the near leg, and would take the click).
      for (const id of ['front_right_foot', 'front_left_foot']) {
        const foot = await kit.jointScreen(id);
        await page.mouse.click(foot.x, foot.y);
        await waitFor((joint) => window.tensepose.state.selection?.id === joint, id);
        await page.keyboard.press('Delete');
        await waitFor((joint) => !window.tensepose.state.joint(joint), id);
      }
      const at = await kit.jointScreen(knee);
      await page.mouse.click(at.x, at.y);
      await waitFor((id) => window.tensepose.state.selection?.id === id, knee);
      await kit.rendered();
      let target = null;
      for (const f of [0.5, 0.4, 0.6, 0.3, 0.7]) {
        const point = await kit.screenOf(pk.map((x, k) => x + f * (pf[k] - x)));
        const seen = await gizmoAt(point);
        if (seen.picker && seen.mesh && seen.drawn.length === 0) {
          target = point;
          break;
        }
      }
      assert.ok(target, 'a point of the leg under the gizmo picker, off its drawn handles');
      assert.ok(target.y - at.y > 30, `below the knee on screen (${target.y - at.y} px)`);
      const placed = await placeJoint(target);
      assert.ok((await segments()).some(([a, b]) => a === knee && b === placed), 'linked to the knee');
      await kit.shot('controls-02-creature-leg');
      await kit.openSample('bar', { discard: true });
      await page.click('text=Clear skeleton');
      await waitFor(() => window.tensepose.state.skeleton.joints.length === 0);
      first = await placeJoint(await barPoint(0.3));
    });

    await t.test('a press on a drawn arrow still moves the joint', async () => {
      const at = await kit.jointScreen(first);
      await page.mouse.click(at.x, at.y);
      await waitFor((id) => window.tensepose.state.selection?.id === id, first);
      await kit.rendered(); // the gizmo is drawn on the joint
      // The drawn heads of the x arrow; the one on the +x side of the joint.
      const heads = await drawnArrowHeads();
      assert.equal(heads.length, 2, 'two drawn heads on the x axis');
      const head = heads.reduce((a, b) => (b.x > a.x ? b : a));
      const count = (await joints()).length;
      const x0 = (await joints()).find((joint) => joint.id === first).position[0];
      await page.mouse.move(head.x, head.y);
      await waitFor(() => window.tensepose.viewport.gizmo.axis === 'X'); // hovering the x arrow
      await kit.drag(head, 40, 0);
      await waitFor(([id, x]) => window.tensepose.state.skeleton.joints.find((j) => j.id === id)
        .position[0] > x + 0.05, [first, x0]);
      assert.equal((await joints()).length, count, 'the press placed no joint');
    });

    await t.test('Shift+click links to a joint close to the selected one, every time', async () => {
      await page.click('text=Clear skeleton');
      await waitFor(() => window.tensepose.state.skeleton.joints.length === 0);
      const a = await placeJoint(await barPoint(0.3));
      const pa = await kit.jointScreen(a);
      // The second joint ~45 px away, inside the first one's gizmo picker.
      let f = 0.3;
      let pb;
      do {
        f += 0.005;
        pb = await barPoint(f);
      } while (Math.hypot(pb.x - pa.x, pb.y - pa.y) < 45);
      await page.keyboard.press('Escape');
      const b = await placeJoint(pb);
      const centre = await kit.jointScreen(b);
      const radius = await app((id) => window.tensepose.skeletonView.screenJoints(window.tensepose.viewport)
        .find((joint) => joint.id === id).radius, b);
      for (let attempt = 0; attempt < 3; attempt++) {
        await page.click(`.joint-list li:text-is("${a}")`);
        await waitFor((id) => window.tensepose.state.selection?.id === id, a);
        await kit.rendered();
        assert.ok((await gizmoAt(centre)).picker, 'the other joint lies under the gizmo picker');
        // Off the drawn sphere, as a hurried click is.
        await page.keyboard.down('Shift');
        await page.mouse.click(centre.x, centre.y + radius + 6);
        await page.keyboard.up('Shift');
        await waitFor(() => window.tensepose.state.skeleton.segments.length === 1);
        assert.deepEqual(await segments(), [[a, b]]);
        assert.equal((await joints()).length, 2);
        await page.keyboard.press('Control+z');
        await waitFor(() => window.tensepose.state.skeleton.segments.length === 0);
      }
    });

    await t.test('shortcuts work after a radio button or the export list, not in a text field', async () => {
      await kit.openSample('bar', { discard: true });
      await page.click('[data-mode=weights]');
      await page.click('[data-testid=view-regions]');
      await page.keyboard.press('3');
      await waitFor(() => window.tensepose.state.mode === 'pose' && window.tensepose.history.canUndo);
      await page.keyboard.press('Control+z'); // undoes "Pin end joints"
      await waitFor(() => !window.tensepose.history.canUndo
        && ![...window.tensepose.state.jointStates.values()].some((joint) => joint.fixed));
      await page.focus('#export');
      await page.keyboard.press('1');
      await waitFor(() => window.tensepose.state.mode === 'skeleton');
      const first = await app(() => window.tensepose.state.skeleton.joints[0].id);
      await page.click('.joint-list li');
      await page.focus('[data-testid=joint-name]');
      await page.keyboard.press('End');
      await page.keyboard.press('3');
      assert.equal(await app(() => window.tensepose.state.mode), 'skeleton', 'typing is not a shortcut');
      // Enter renames the selected joint (which keeps it selected under its new name).
      await page.keyboard.press('Enter');
      await waitFor((id) => window.tensepose.state.selection?.id === id, `${first}3`);
      assert.ok(await app((id) => window.tensepose.state.joint(id) !== null, `${first}3`));
      assert.equal(await page.$('.toast-error'), null, 'no error');
    });

    await t.test('the status bar keeps the last frames\' times while idle, and starts afresh per model', async () => {
      await kit.openSample('bar', { discard: true });
      await page.click('[data-mode=pose]');
      const tip = await app(() => window.tensepose.state.skeleton.joints
        .reduce((a, b) => (b.position[0] > a.position[0] ? b : a)).id);
      await waitFor((id) => window.tensepose.state.jointStates.get(id)?.fixed === true, tip);
      const at = await kit.jointScreen(tip);
      await page.mouse.click(at.x, at.y);
      await waitFor((id) => window.tensepose.state.selection?.id === id, tip);
      await kit.drag(at, 0, -80);
      await kit.caughtUp();
      await app(() => {
        window.statsUpdates = 0;
        window.tensepose.state.signals.statsChanged.add(() => { window.statsUpdates += 1; });
      });
      const fields = ['solve', 'encode', 'server'];
      const read = () => Promise.all(fields.map((key) => page.textContent(`[data-testid=stat-${key}]`)));
      await waitFor(() => window.statsUpdates >= 2); // the drag's last frames are counted
      const afterDrag = await read();
      await app(() => { window.statsUpdates = 0; });
      await waitFor(() => window.statsUpdates >= 3); // three stats messages with no frame
      const idle = await read();
      assert.deepEqual(idle, afterDrag, 'idle stats keep the values');
      for (const text of idle) assert.match(text, /^\d+\.\d ms$/);
      assert.ok(idle.some((text) => text !== '0.0 ms'), `frames took time (${idle})`);
      assert.match(await page.textContent('[data-testid=stat-latency]'), /ms$/);
      await kit.openSample('bar', { discard: true });
      assert.equal(await page.textContent('[data-testid=stat-latency]'), '–',
        'no latency for a model that has had no edit');
    });

    await t.test('the hint matches the colour view; the chooser offers what the server takes', async () => {
      await page.click('[data-mode=weights]');
      await page.click('[data-testid=view-shaded]');
      const plain = await page.textContent('[data-testid=hint]');
      assert.doesNotMatch(plain, /colou?r/i, plain);
      assert.match(plain, /Regions/);
      await page.click('[data-testid=view-regions]');
      assert.match(await page.textContent('[data-testid=hint]'), /colou?r/i);
      const accept = await page.getAttribute('[data-testid=file-input]', 'accept');
      assert.deepEqual(accept.split(',').sort(),
        ['.drc', '.glb', '.gltf', '.json', '.obj', '.off', '.ply', '.stl', '.tpsession']);
    });

    await t.test('a self-contained glTF uploads and shows its mesh; one naming x.bin shows the 415 error', async () => {
      const glb = await kit.serverFetch('/export?format=glb');
      assert.equal(glb.status, 200);
      const doc = gltfOfGlb(new Uint8Array(await glb.arrayBuffer()));
      const position = doc.accessors[doc.meshes[0].primitives[0].attributes.POSITION];
      const selfContained = artifactPath('controls-bar.gltf');
      writeFileSync(selfContained, JSON.stringify(doc));
      await kit.openFile(selfContained, { discard: true });
      const shown = await app(() => {
        const { meshView, state } = window.tensepose;
        return { vertices: state.session.vertices, name: state.session.name,
          positions: [...meshView.shownPositions()], maxError: state.session.quantization.maxError };
      });
      assert.equal(shown.name, basename(selfContained));
      assert.equal(shown.vertices, position.count);
      assert.equal(shown.positions.length, 3 * position.count, 'every vertex of the glTF is drawn');
      // The drawn mesh spans the glTF's POSITION bounds, to the stream's quantization (protocol
      // section 7: max_error, plus float32 rounding).
      const bound = shown.maxError * 1.01 + 1e-5;
      for (let axis = 0; axis < 3; axis++) {
        const coords = shown.positions.filter((_, i) => i % 3 === axis);
        assert.ok(Math.abs(Math.min(...coords) - position.min[axis]) <= bound, `min ${axis}`);
        assert.ok(Math.abs(Math.max(...coords) - position.max[axis]) <= bound, `max ${axis}`);
      }

      doc.buffers[0].uri = 'x.bin';
      const external = artifactPath('controls-external.gltf');
      writeFileSync(external, JSON.stringify(doc));
      const before = await kit.sessionId();
      await page.evaluate(() => document.querySelectorAll('.toast-error').forEach((toast) => toast.remove()));
      await page.click('#open');
      await page.setInputFiles('[data-testid=file-input]', external);
      await page.waitForSelector('.toast-error', WAIT);
      const message = await page.textContent('.toast-error');
      assert.match(message, /Could not open the model\. The glTF refers to an external file \('x\.bin'\).*pack it as GLB/, message);
      assert.match(message, /self-contained glTF/, message);
      assert.equal(await kit.sessionId(), before, 'the refused file leaves the session as it was');
    });

    assert.deepEqual(kit.problems, [], 'no script errors in the page');
  } finally {
    await kit.close();
    await server.stop();
  }
});
