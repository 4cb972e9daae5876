// Signal: a named event with listeners, the unit of the state hub (three.js editor pattern).
// Each piece of state announces its change through one signal, so views update themselves and
// the viewport can render only when something it shows has changed.

export class Signal {
  #listeners = new Set();

  add(listener) {
    this.#listeners.add(listener);
    return () => this.#listeners.delete(listener);
  }

  dispatch(...args) {
    for (const listener of [...this.#listeners]) listener(...args);
  }
}
