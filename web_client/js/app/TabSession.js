// TabSession: the session this browser tab works on survives a reload. Its id and bearer token,
// with what the page needs to show it as it was (file name, step, up axis, whether it holds work
// not saved to a file), live in the tab's sessionStorage (not the stream URL: the server gives it
// again on resume, for the port it listens on then), and the address bar
// shows `?session=ID`. At start the page resumes the stored session when the address names it
// (or names none). sessionStorage belongs to the tab, so the token never leaves it: a
// `?session=` link opened in another tab has no key, and the page says so.

const STORAGE_KEY = 'tensepose.session';
const FIELDS = ['id', 'token', 'name', 'mode', 'upAxis', 'edited'];

export class TabSession {
  #storage;
  #location;
  #history;

  // storage: sessionStorage; location and history: the window's (fakes in node tests).
  constructor(storage, location, history) {
    this.#storage = storage;
    this.#location = location;
    this.#history = history;
  }

  stored() {
    try {
      const record = JSON.parse(this.#storage.getItem(STORAGE_KEY) ?? 'null');
      return record && typeof record.id === 'string' && typeof record.token === 'string'
        ? record : null;
    } catch {
      return null;
    }
  }

  // What the page should open at start:
  //   {resume: record}   the tab's session (the address names it, or names no session);
  //   {orphan: id}       the address names a session this tab holds no key for;
  //   {sample: name}     `?sample=NAME` and no session to resume;
  //   {}                 nothing: the start panel.
  startup() {
    const params = new URLSearchParams(this.#location.search);
    const wanted = params.get('session');
    const record = this.stored();
    if (wanted) return record?.id === wanted ? { resume: record } : { orphan: wanted };
    if (params.get('sample')) return { sample: params.get('sample') };
    return record ? { resume: record } : {};
  }

  // Keeps the state's current session (or forgets it) and puts its id in the address.
  save(state) {
    const session = state.session;
    if (!session) {
      this.clear();
      return;
    }
    const record = { id: session.id, token: session.token,
      name: session.name ?? '', mode: state.mode, upAxis: state.upAxis, edited: state.edited };
    try {
      this.#storage.setItem(STORAGE_KEY, JSON.stringify(record, FIELDS));
    } catch {
      // storage refused: the session works, a reload just cannot resume it
    }
    this.#setAddress(session.id);
  }

  clear() {
    this.#storage.removeItem(STORAGE_KEY);
    this.#setAddress(null);
  }

  // Takes `?session=` out of the address, keeping the stored session (the address named
  // another one).
  clearAddress() {
    this.#setAddress(null);
  }

  #setAddress(id) {
    const params = new URLSearchParams(this.#location.search);
    params.delete('sample');
    if (id) params.set('session', id);
    else params.delete('session');
    const query = params.toString();
    const url = `${this.#location.pathname}${query ? `?${query}` : ''}${this.#location.hash}`;
    if (url !== `${this.#location.pathname}${this.#location.search}${this.#location.hash}`) {
      this.#history.replaceState(null, '', url);
    }
  }
}

// Saves the session whenever what a reload needs changes.
export function mountTabSession(state, tab) {
  const save = () => tab.save(state);
  for (const name of ['sessionChanged', 'modeChanged', 'upAxisChanged', 'editedChanged']) {
    state.signals[name].add(save);
  }
}
