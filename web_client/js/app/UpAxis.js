// UpAxis: which of the model's axes the page shows pointing up. Mesh formats mostly say nothing
// about it (OBJ, OFF, PLY, STL, DRC), and files from CAD and scanning tools are often Z-up, which
// shown Y-up lie on their back. A file opens with the axis the user chose for a file
// of that name (kept in the browser's localStorage); else with its format's (glTF's
// specification makes +Y up, so GLB files open Y-up; the server's samples are Y-up); else with
// the user's latest choice for any file (someone whose files are Z-up says so once); else Y.
// The choice turns the view only (Viewport.setUpAxis): the server, the exports and the saved
// sessions keep the file's coordinates.

import { UpAxis } from './State.js';

const STORAGE_KEY = 'tensepose.upAxis';
const REMEMBERED_NAMES = 200; // the oldest names are forgotten past this many

// The up axis a file's format prescribes, or null when the format does not say.
export function upAxisOfFormat(fileName) {
  return /\.(glb|gltf)$/i.test(fileName ?? '') ? UpAxis.Y : null;
}

// The user's choice per file name, in a Storage (localStorage in the page).
export class UpAxisMemory {
  #storage;

  constructor(storage) {
    this.#storage = storage;
  }

  #read() {
    try {
      const value = JSON.parse(this.#storage?.getItem(STORAGE_KEY) ?? '[]');
      return Array.isArray(value) ? value : [];
    } catch {
      return []; // unreadable memory is no memory
    }
  }

  get(name) {
    const found = this.#read().find(([n]) => n === name);
    return found && Object.values(UpAxis).includes(found[1]) ? found[1] : null;
  }

  set(name, axis) {
    if (!name) return;
    const entries = this.#read().filter(([n]) => n !== name);
    entries.push([name, axis]);
    try {
      this.#storage?.setItem(STORAGE_KEY, JSON.stringify(entries.slice(-REMEMBERED_NAMES)));
    } catch {
      // storage full or refused (private mode): the choice holds for this session only
    }
  }

  // The axis a model of this name opens with: remembered for the name, else `prescribed` (the
  // format's), else the latest choice, else Y.
  choose(name, prescribed = null) {
    const latest = this.#read().at(-1)?.[1];
    return this.get(name) ?? prescribed
      ?? (Object.values(UpAxis).includes(latest) ? latest : UpAxis.Y);
  }
}
