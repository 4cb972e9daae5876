// End-to-end: a Z-up file can be shown upright (issue 15, item 3). A tower standing along +z
// opens lying down (OBJ does not say which way is up); "Up: Z" stands it up; then a click on it
// places the joint where it was clicked and dragging the gizmo up the screen moves the joint
// up +z, so the display-only turn and the file's coordinates stay consistent; the choice is
// remembered per file name, a new name takes the latest choice, a GLB opens Y-up (glTF says
// so), and a reload keeps it. With the shared test meshes present, fox.ply too.

import test from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { BROWSER, artifactPath, repoRoot, skipReason, startServer } from './harness.js';
import { WAIT, openPage } from './page.js';

const skip = skipReason();
if (skip) console.log(`# e2e skipped: ${skip}`);

const HEIGHT = 6;
const RINGS = 13;

// A closed 1 x 1 x 6 box standing on z = 0, in rings every 0.5 along z; faces wound outwards.
function towerObj() {
  const corners = [[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]];
  const lines = [];
  for (let k = 0; k < RINGS; k++) {
    for (const [x, y] of corners) lines.push(`v ${x} ${y} ${(k * HEIGHT) / (RINGS - 1)}`);
  }
  const v = (k, i) => 4 * k + (i % 4) + 1;
  for (let k = 0; k + 1 < RINGS; k++) {
    for (let i = 0; i < 4; i++) {
      lines.push(`f ${v(k, i)} ${v(k, i + 1)} ${v(k + 1, i + 1)}`, `f ${v(k, i)} ${v(k + 1, i + 1)} ${v(k + 1, i)}`);
    }
  }
  const top = RINGS - 1;
  lines.push(`f ${v(0, 0)} ${v(0, 2)} ${v(0, 1)}`, `f ${v(0, 0)} ${v(0, 3)} ${v(0, 2)}`,
    `f ${v(top, 0)} ${v(top, 1)} ${v(top, 2)}`, `f ${v(top, 0)} ${v(top, 2)} ${v(top, 3)}`);
  return `${lines.join('\n')}\n`;
}

// One browser, server and page shared by the named subtests below: the body is longer than 80
// lines on purpose; no subtest is.
test(`ZUpFilesStandUpright (${BROWSER})`, { skip: skip ?? false, timeout: 180000 }, async (t) => {
  const server = await startServer({ logName: 'upaxis-server.log' });
  const kit = await openPage(server);
  const { page, app, waitFor } = kit;
  const tower = artifactPath('tower.obj');
  writeFileSync(tower, towerObj());
  const upAxis = () => app(() => window.tensepose.state.upAxis);
  // How far the top of the tower's axis is above its foot on screen, in viewport heights.
  const rise = async () => {
    const foot = await kit.screenOf([0, 0, 0]);
    const top = await kit.screenOf([0, 0, HEIGHT]);
    const height = await app(() => window.tensepose.viewport.canvas.getBoundingClientRect().height);
    return { rise: (foot.y - top.y) / height, lean: Math.abs(foot.x - top.x) / height };
  };

  try {
    await t.test('an OBJ standing along +z opens lying down; "Up: Z" stands it up', async () => {
      await page.goto(server.base);
      await page.waitForSelector('[data-sample=bar]', WAIT);
      await kit.openFile(tower);
      assert.equal(await upAxis(), 'y', 'OBJ says nothing: Y-up');
      assert.ok((await rise()).rise < 0, 'Y-up: the top of the tower points at the viewer, below its foot');
      await kit.shot('upaxis-01-lying');
      await page.click('[data-testid=up-z]');
      assert.equal(await upAxis(), 'z');
      const { rise: up, lean } = await rise();
      assert.ok(up > 0.5 && lean < 0.1 * up, `Z-up: upright and framed (rise ${up}, lean ${lean})`);
      await kit.shot('upaxis-02-upright');
    });

    let joint;
    await t.test('a click places the joint where it was clicked, in the file\'s coordinates', async () => {
      const at = await kit.screenOf([0, 0, 4.5]);
      await page.mouse.click(at.x, at.y);
      await waitFor(() => window.tensepose.state.skeleton.joints.length === 1);
      joint = (await app(() => window.tensepose.state.skeleton.joints))[0];
      const [x, y, z] = joint.position;
      // The server puts the joint midway between the two surfaces the click ray crosses; the
      // ray is tilted by the view, so the midpoint is near, not at, the clicked axis point.
      assert.ok(Math.abs(x) < 0.5 && Math.abs(y) < 0.5, `inside the tower (${joint.position})`);
      assert.ok(Math.abs(z - 4.5) < 0.4, `at the clicked height (${joint.position})`);
    });

    await t.test('dragging the gizmo up the screen moves the joint up +z', async () => {
      const at = await kit.jointScreen(joint.id);
      await kit.drag(at, 0, -60);
      await waitFor(([id, z]) => window.tensepose.state.skeleton.joints.find((j) => j.id === id)
        .position[2] > z + 0.1, [joint.id, joint.position[2]]);
      const moved = (await app(() => window.tensepose.state.skeleton.joints))[0].position;
      const [dx, dy, dz] = moved.map((value, k) => value - joint.position[k]);
      assert.ok(dz > 3 * Math.max(Math.abs(dx), Math.abs(dy)), `mostly up +z (${dx}, ${dy}, ${dz})`);
    });

    await t.test('remembered per file name; a new name takes the latest choice; GLB is Y-up', async () => {
      const other = artifactPath('other-tower.obj');
      writeFileSync(other, towerObj());
      await kit.openFile(other, { discard: true });
      assert.equal(await upAxis(), 'z', 'a new name: the latest choice');
      await page.click('[data-testid=up-y]');
      const glb = artifactPath('tower.glb');
      writeFileSync(glb, Buffer.from(await (await kit.serverFetch('/export?format=glb')).arrayBuffer()));
      await kit.openFile(tower, { discard: true });
      assert.equal(await upAxis(), 'z', 'tower.obj as chosen for it');
      await kit.openFile(glb, { discard: true });
      assert.equal(await upAxis(), 'y', 'glTF prescribes Y-up');
      await kit.openFile(tower, { discard: true });
      await page.reload();
      await waitFor(() => window.tensepose?.state.connection.state === 'open');
      assert.equal(await upAxis(), 'z', 'a reload keeps it');
      assert.ok((await rise()).rise > 0.5);
    });

    const fox = join(repoRoot, '..', 'shared', 'meshes', 'fox.ply');
    await t.test('fox.ply (Z-up, from geometry-central) stands up and takes a joint inside', {
      skip: existsSync(fox) ? false : `no ${fox} (the shared test meshes)`,
    }, async () => {
      await kit.openFile(fox, { discard: true });
      await page.click('[data-testid=up-z]');
      const { min, max } = await app(() => window.tensepose.state.session.bbox);
      const centre = min.map((x, k) => (x + max[k]) / 2);
      const at = await kit.screenOf(centre);
      await page.mouse.click(at.x, at.y);
      await waitFor(() => window.tensepose.state.skeleton.joints.length === 1);
      const [placed] = await app(() => window.tensepose.state.skeleton.joints);
      for (let k = 0; k < 3; k++) {
        assert.ok(placed.position[k] >= min[k] && placed.position[k] <= max[k], `inside (${placed.position})`);
      }
      await kit.shot('upaxis-03-fox');
    });

    assert.deepEqual(kit.problems, [], 'no script errors in the page');
  } finally {
    await kit.close();
    await server.stop();
  }
});
