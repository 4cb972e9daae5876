// The up axis a model opens with: remembered per name, else its format's, else the latest
// choice, else Y; the memory survives bad storage.
import test from 'node:test';
import assert from 'node:assert/strict';
import { UpAxisMemory, upAxisOfFormat } from '../js/app/UpAxis.js';

class MemoryStorage {
  items = new Map();
  getItem(key) { return this.items.has(key) ? this.items.get(key) : null; }
  setItem(key, value) { this.items.set(key, String(value)); }
}

test('GltfPrescribesYAndOtherFormatsSayNothing', () => {
  assert.equal(upAxisOfFormat('Fox.GLB'), 'y');
  assert.equal(upAxisOfFormat('scene.gltf'), 'y');
  for (const name of ['fox.ply', 'spot.obj', 'part.stl', 'm.off', 'm.drc', 'noext']) {
    assert.equal(upAxisOfFormat(name), null, name);
  }
});

test('ChoiceOrderIsNameThenFormatThenLatestThenY', () => {
  const memory = new UpAxisMemory(new MemoryStorage());
  assert.equal(memory.choose('fox.ply'), 'y', 'nothing known');
  memory.set('fox.ply', 'z');
  assert.equal(memory.choose('fox.ply'), 'z', 'remembered');
  assert.equal(memory.choose('cow.off'), 'z', 'a new name takes the latest choice');
  assert.equal(memory.choose('horse.glb', upAxisOfFormat('horse.glb')), 'y', 'the format wins over the latest');
  memory.set('horse.glb', 'z');
  assert.equal(memory.choose('horse.glb', upAxisOfFormat('horse.glb')), 'z', 'the name wins over the format');
  memory.set('cow.off', 'y');
  assert.equal(memory.choose('fox.ply'), 'z', 'still remembered after other choices');
  assert.equal(memory.choose('new.obj'), 'y', 'latest is now y');
});

test('MemoryKeepsTheNewest200Names', () => {
  const storage = new MemoryStorage();
  const memory = new UpAxisMemory(storage);
  for (let i = 0; i < 250; i++) memory.set(`m${i}.obj`, i % 2 ? 'z' : 'y');
  assert.equal(memory.get('m0.obj'), null);
  assert.equal(memory.get('m249.obj'), 'z');
  assert.equal(JSON.parse(storage.getItem('tensepose.upAxis')).length, 200);
});

test('BadOrMissingStorageIsNoMemory', () => {
  const storage = new MemoryStorage();
  storage.setItem('tensepose.upAxis', 'garbage');
  assert.equal(new UpAxisMemory(storage).choose('a.obj'), 'y');
  storage.setItem('tensepose.upAxis', JSON.stringify([['a.obj', 'x']]));
  assert.equal(new UpAxisMemory(storage).get('a.obj'), null, 'not an axis');
  const none = new UpAxisMemory(null);
  none.set('a.obj', 'z');
  assert.equal(none.choose('a.obj'), 'y');
  const full = new UpAxisMemory({ getItem: () => null, setItem: () => { throw new Error('quota'); } });
  assert.doesNotThrow(() => full.set('a.obj', 'z'));
});
