// TabSession keeps the tab's session for a reload: what it stores, what the page opens at start
// from the address and the storage, and the address it writes.
import test from 'node:test';
import assert from 'node:assert/strict';
import { TabSession } from '../js/app/TabSession.js';

class MemoryStorage {
  #items = new Map();
  getItem(key) { return this.#items.has(key) ? this.#items.get(key) : null; }
  setItem(key, value) { this.#items.set(key, String(value)); }
  removeItem(key) { this.#items.delete(key); }
}

function tab(search = '', storage = new MemoryStorage()) {
  const location = { pathname: '/', search, hash: '' };
  const history = {
    calls: [],
    replaceState(_state, _title, url) {
      this.calls.push(url);
      const query = url.indexOf('?');
      location.search = query >= 0 ? url.slice(query) : '';
    },
  };
  return { tab: new TabSession(storage, location, history), storage, location, history };
}

const state = (extra = {}) => ({
  session: { id: 'a'.repeat(32), token: 't0k', stream: 'ws://h:1/s?token=t0k', name: 'fox.ply',
    vertices: 3, bbox: {} },
  mode: 'pose', upAxis: 'z', edited: true, ...extra,
});

test('SavedSessionResumesAfterReload', () => {
  const first = tab();
  first.tab.save(state());
  assert.equal(first.location.search, `?session=${'a'.repeat(32)}`);
  // A reload: same storage, the address as the page left it.
  const reloaded = tab(first.location.search, first.storage);
  assert.deepEqual(reloaded.tab.startup(), { resume: { id: 'a'.repeat(32), token: 't0k',
    name: 'fox.ply', mode: 'pose', upAxis: 'z', edited: true } });
});

// Not the stream URL: the server may listen on another --ws-port after a restart, and gives
// the URL again on resume (GET /sessions/{id}).
test('OnlyTheNeededFieldsAreStored', () => {
  const { tab: t, storage } = tab();
  t.save(state());
  assert.deepEqual(Object.keys(JSON.parse(storage.getItem('tensepose.session'))).sort(),
    ['edited', 'id', 'mode', 'name', 'token', 'upAxis']);
});

test('AddressOfAnotherSessionIsAnOrphan', () => {
  const first = tab();
  first.tab.save(state());
  const other = tab(`?session=${'b'.repeat(32)}`, first.storage);
  assert.deepEqual(other.tab.startup(), { orphan: 'b'.repeat(32) });
  assert.deepEqual(tab(`?session=${'b'.repeat(32)}`).tab.startup(), { orphan: 'b'.repeat(32) });
});

test('SampleAddressOpensTheSampleWhenNothingIsStored', () => {
  assert.deepEqual(tab('?sample=bar').tab.startup(), { sample: 'bar' });
  assert.deepEqual(tab('').tab.startup(), {});
});

test('SavingReplacesTheSampleParameterAndClearingRemovesTheSession', () => {
  const { tab: t, location, storage } = tab('?sample=bar&x=1');
  t.save(state());
  assert.equal(location.search, `?x=1&session=${'a'.repeat(32)}`);
  t.clear();
  assert.equal(location.search, '?x=1');
  assert.equal(storage.getItem('tensepose.session'), null);
});

test('CorruptStorageIsNoSession', () => {
  const storage = new MemoryStorage();
  storage.setItem('tensepose.session', '{not json');
  assert.deepEqual(tab('', storage).tab.startup(), {});
  storage.setItem('tensepose.session', JSON.stringify({ id: 'x' })); // no token
  assert.deepEqual(tab('', storage).tab.startup(), {});
});
