// History: undo and redo of command objects (three.js editor pattern). A command has a `label`,
// `execute()` and `undo()`, both async because they change the session on the server. Commands
// run one after another, never interleaved; a command whose execute fails is not recorded.

export class History {
  // Emptied in place, never replaced: a queued undo or redo step holds these arrays.
  #undo = [];
  #redo = [];
  #queue = Promise.resolve();
  #running = 0; // steps queued or running
  #onChange;

  constructor(onChange) {
    this.#onChange = onChange;
  }

  get canUndo() {
    return this.#undo.length > 0;
  }

  get canRedo() {
    return this.#redo.length > 0;
  }

  // A command (or undo, redo) is queued or running: its change may not have reached the server.
  get busy() {
    return this.#running > 0;
  }

  get undoLabel() {
    return this.#undo.at(-1)?.label ?? null;
  }

  get redoLabel() {
    return this.#redo.at(-1)?.label ?? null;
  }

  // Runs the command and records it; rejects with its error (recording nothing) when it fails.
  execute(command) {
    return this.#enqueue(async () => {
      await command.execute();
      this.#undo.push(command);
      this.#redo.length = 0;
    });
  }

  // Records a command whose effect already happened (a gizmo drag streamed live).
  record(command) {
    return this.#enqueue(async () => {
      this.#undo.push(command);
      this.#redo.length = 0;
    });
  }

  undo() {
    return this.#move(this.#undo, this.#redo, (command) => command.undo());
  }

  redo() {
    return this.#move(this.#redo, this.#undo, (command) => command.execute());
  }

  // Runs the newest command of `from` and moves it to `to`; a command that fails stays in `from`.
  #move(from, to, run) {
    return this.#enqueue(async () => {
      const command = from.pop();
      if (!command) return;
      try {
        await run(command);
      } catch (error) {
        from.push(command);
        throw error;
      }
      to.push(command);
    });
  }

  clear() {
    this.#undo.length = 0;
    this.#redo.length = 0;
    this.#onChange();
  }

  #enqueue(step) {
    this.#running += 1;
    const run = this.#queue.then(step).then(() => true);
    this.#queue = run.catch(() => false);
    return run.finally(() => {
      this.#running -= 1;
      this.#onChange();
    });
  }
}
